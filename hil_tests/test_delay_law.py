"""The paper's DELAY law (Eq. 13, k = 250) at 1 Hz equals Eq. 11 with phi = 3 pi / 2.

Compared tick by tick at the DAC edges: Eq. 11 is evaluated on the magnet
angle at each edge time ((n + 2) ms for frame n) and every edge of the
firmware's output must lie within one tick of Eq. 11's, with no extra edge.
On the bench the magnet starts half a tick of angle past 0, so no Eq. 11 edge
falls on a tick (at exactly 1 Hz from angle 0 every one would: a tie the DAC may
resolve to that tick or the next) and every edge must land on exactly the tick
Eq. 11 puts it: zero ticks of error. On a rig the reference is the sensor
stream's own angle, which lags by the age of the latest sample
(`reference_slack_ticks`), and the magnet's start angle is unknown: one tick
plus that slack.
Time base: 1 kHz telemetry, one frame per tick (a gap fails the test).
"""

from __future__ import annotations

import math

import pytest
from meeso_sim.bench_model import BenchModel

from .conftest import DutFactory
from .support.phase import reference

K_SAMPLES = 250
HALF_TICK_AT_1HZ_RAD = 2 * math.pi * 0.0005


def _edges(levels: list[bool], ticks: list[int]) -> list[tuple[int, bool]]:
    return [(ticks[i], levels[i]) for i in range(1, len(levels)) if levels[i] != levels[i - 1]]


@pytest.mark.rig_magnet
@pytest.mark.rig_ipmc
def test_delay_law_at_1hz_matches_eq11_at_three_halves_pi(dut_factory: DutFactory) -> None:
    dut = dut_factory(BenchModel(1.0, angle_offset_rad=HALF_TICK_AT_1HZ_RAD))
    dut.apply_geometry_calibration()
    dut.rig.delay(samples=K_SAMPLES, amplitude_v=3.0)
    rec = dut.record(3000, skip_ticks=K_SAMPLES + 50)
    assert rec.seq_gaps == 0 and rec.host_drops == 0, "need every tick"
    ticks = [f.tick for f in rec.frames]
    assert ticks == list(range(ticks[0], ticks[0] + len(ticks))), "frames not one per tick"
    angle_at = reference(dut, rec.frames)
    got = [f.v_cmd_v > 1.5 for f in rec.frames]
    want = [math.sin(angle_at(t) + 1.5 * math.pi) >= 0.0 for t in ticks]
    got_edges = _edges(got, ticks)
    want_edges = _edges(want, ticks)
    print(f"\nEq. 11 edges at ticks {want_edges}\nDELAY edges at ticks  {got_edges}")
    assert len(want_edges) >= 5, "fewer than 2.5 turns recorded"
    assert len(got_edges) == len(want_edges), "the DELAY output has extra or missing edges"
    for (tw, rise_w), (tg, rise_g) in zip(want_edges, got_edges, strict=True):
        assert rise_w == rise_g
        slack = 0 if dut.is_bench else 1 + dut.reference_slack_ticks
        assert abs(tg - tw) <= slack, (
            f"edge at tick {tg}, Eq. 11 puts it at {tw} (allowed: {slack} ticks)"
        )
    # levels: exactly 0 V and 3 V (the 0 V code of the default calibration is 0.7 mV)
    assert {round(f.v_cmd_v, 2) for f in rec.frames} == {0.0, 3.0}
