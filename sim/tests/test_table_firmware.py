"""The TABLE law with the native firmware in the loop: uploaded through the protocol during
the pre-roll, run on the tracked angle, compared with the table evaluated independently on
the true angle; and a table holding the square law runs as fast as the square law."""

from __future__ import annotations

import numpy as np
from meeso.table_law import square_table_mv
from meeso_sim.actuator_chain import ActuatorChain
from meeso_sim.controllers import LawSpec, run_firmware
from meeso_sim.executor import run_trials, trial_seeds_for
from meeso_sim.magnet import FrequencySchedule
from meeso_sim.metrics import speed_at_x0
from meeso_sim.params import DEFAULT
from meeso_sim.sensor import SensorGeometry

T = np.arange(0.0, 6.0, 0.001)
SCHED = FrequencySchedule(1.0)
GEO = SensorGeometry()
CHAIN = ActuatorChain(DEFAULT.stage, DEFAULT.ipmc, DEFAULT.body, DEFAULT.tick_s)
# 16 points, four flat levels with one-point ramps between them
LEVELS_MV = (0, 3000, -1500, 2000)
TABLE = tuple(v for v in LEVELS_MV for _ in range(4))
PHASE_DEG = 37.0


def _expected(angle_rad: np.ndarray) -> np.ndarray:
    """The table on an angle, written out here (periodic np.interp), not the code under test."""
    deg = np.mod(np.rad2deg(angle_rad) + PHASE_DEG, 360.0)
    pts = np.arange(17) * 360.0 / 16
    return np.interp(deg, pts, [*TABLE, TABLE[0]]) / 1000.0


def test_firmware_table_law_levels_and_edges_on_the_true_angle(
    native_firmware_available: bool,
) -> None:
    offset_s = 0.0004  # the magnet is not at a tick-aligned angle: no ties

    def field(tt: np.ndarray) -> np.ndarray:
        return GEO.field_ut(SCHED.angle_rad(tt + offset_s))[None]

    law = LawSpec("table", table_mv=TABLE, phase_deg=PHASE_DEG)
    tr = run_firmware(law, T, field, [21])
    assert tr.dac_code is not None
    want_v = _expected(SCHED.angle_rad(T + offset_s))
    want_code = CHAIN.code_for_volts(want_v)
    got = tr.dac_code[0].astype(int)
    settled = T > 1.0
    # levels: away from the ramps (the expected value flat over +-2 ticks) within 1 code
    flat = np.ones_like(settled)
    for k in (-2, -1, 1, 2):
        flat &= np.roll(want_v, k) == want_v
    sel = settled & flat
    assert sel.sum() > 3000
    assert np.max(np.abs(got[sel] - want_code[sel])) <= 1
    # edges: every ramp crosses its midpoint within one tick of the expected crossing
    errs = []
    for lo, hi in zip(LEVELS_MV, LEVELS_MV[1:] + LEVELS_MV[:1], strict=True):
        mid = (lo + hi) / 2000.0
        up = hi > lo
        side_w = (want_v > mid) if up else (want_v < mid)
        side_g = (tr.v_act_v[0] > mid) if up else (tr.v_act_v[0] < mid)
        ew = np.nonzero(np.diff(side_w.astype(int)) == 1)[0] + 1
        eg = np.nonzero(np.diff(side_g.astype(int)) == 1)[0] + 1
        ew = ew[ew > 1000]
        assert len(ew) >= 4
        errs += [int(eg[np.argmin(np.abs(eg - x))] - x) for x in ew]
    assert max(abs(e) for e in errs) <= 1, errs


def test_a_square_table_runs_as_fast_as_the_square_law(native_firmware_available: bool) -> None:
    laws = [
        LawSpec("square", amplitude_v=3.0, phase_deg=270.0),
        LawSpec("table", table_mv=square_table_mv(3.0, 270.0), phase_deg=0.0),
    ]
    # 8 trials of 12 s: the two-pitch model's stick-slip is chaotic enough that 4 trials of
    # 8 s differ by 1.6 % between two equal laws. With shape friction (the arch held, then
    # a snap) the gait feels when in the turn the voltage switches: the table's one-point
    # ramps (5.6 deg) at the two edges make it 1.4 % faster on these 8 trials, 1.0 % on 16
    # others (paired per trial: -1.7 ... +3.3 %). At 3 % this catches a table one point
    # late (+4.8 %) but not one point early (-1.9 %) nor a level 10 % low (+0.2 %): the
    # table's exact output is checked against its independent evaluation above
    res = run_trials(laws, trial_seeds_for(5, 8), "firmware", duration_s=12.0, stop_x_mm=None)
    sq, tab = (np.mean(speed_at_x0(res.gait.t_s, res.gait.x_mm[sl])) for sl in res.slices)
    assert np.isfinite(sq) and sq > 1.5
    assert abs(tab - sq) / sq < 0.03, (sq, tab)
