"""The ideal SINE and SQUARE laws of the sweeps (the paper's Fig. 4) against Eq. 10 / 11.

The oracle is written here from the paper's equations, not from the code under test:
Eq. 10  V = A sin(2π f t + φ),
Eq. 11  V = (A / 2) (sign(sin(2π f t + φ)) + 1), with sign(0) = +1 (Eq. 12),
on the 1 ms tick grid. The laws are taken the way the sweeps take them
(`experiments.scenarios_for`), at every phase of the sweep, and must agree within one tick:
every SQUARE edge and every SINE zero crossing within one tick of the oracle's, every SINE
value within what the sine moves in one tick. The rest of the ideal controller is checked the
same way against docs/protocol.md and docs/safety.md: OFF, DC and the sine's offset within
±3 V, the square's duty, the DELAY line's start and levels, the command lines it sends.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
import pytest
from meeso_sim.controllers import ControlTrace, LawSpec, run_ideal
from meeso_sim.experiments import DEFAULT_PHASES_DEG, scenarios_for
from meeso_sim.magnet import FrequencySchedule
from meeso_sim.params import DEFAULT, SimParams

TICK_S = 0.001
AMPLITUDE_V = 3.0
PAPER_PHASES_DEG = [0.0, 90.0, 180.0, 270.0]  # the paper's phase shifts 0, π/2, π, 3π/2
FREQS_HZ = [1.0, 1.37]  # the paper's 1 Hz, and one whose edges fall between ticks


def _eq10(t_s: np.ndarray, f_hz: float, phi_rad: float) -> np.ndarray:
    return AMPLITUDE_V * np.sin(2 * np.pi * f_hz * t_s + phi_rad)


def _eq11(t_s: np.ndarray, f_hz: float, phi_rad: float) -> np.ndarray:
    s = np.sin(2 * np.pi * f_hz * t_s + phi_rad)
    sign = np.where(s >= 0.0, 1.0, -1.0)
    return AMPLITUDE_V / 2 * (sign + 1.0)


def _crossings(v: np.ndarray, threshold: float) -> list[tuple[int, bool]]:
    """(first tick of the new side, rising?) for every crossing of `threshold`."""
    above = v >= threshold
    idx = np.nonzero(np.diff(above.astype(int)))[0] + 1
    return [(int(i), bool(above[i])) for i in idx]


def _assert_same_crossings(
    got: list[tuple[int, bool]], want: list[tuple[int, bool]], what: str
) -> None:
    assert len(want) >= 6, f"{what}: fewer than three turns of crossings in the oracle"
    assert len(got) == len(want), f"{what}: {len(got)} crossings, Eq. says {len(want)}"
    for (tg, rg), (tw, rw) in zip(got, want, strict=True):
        assert rg == rw, f"{what}: a {'rising' if rg else 'falling'} crossing at tick {tg}, "
        f"Eq. has a {'rising' if rw else 'falling'} one at tick {tw}"
        assert abs(tg - tw) <= 1, f"{what}: crossing at tick {tg}, the equation puts it at {tw}"


def _sweep_law(scheme: str, phase_deg: float) -> LawSpec:
    specs = [s for s in scenarios_for(scheme, [AMPLITUDE_V], None) if s.scheme == scheme]
    (spec,) = [s for s in specs if s.phase_deg == phase_deg]
    return spec.law()


def _run(spec: LawSpec, f_hz: float) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(0.0, 4.0, TICK_S)
    sched = FrequencySchedule(f_hz)
    tr = run_ideal(spec, t, sched, sched.angle_rad(t)[None])
    return t, tr.v_act_v[0]


def test_the_sweeps_use_the_papers_four_phases() -> None:
    assert sorted(DEFAULT_PHASES_DEG) == PAPER_PHASES_DEG


@pytest.mark.parametrize("f_hz", FREQS_HZ)
@pytest.mark.parametrize("phase_deg", PAPER_PHASES_DEG)
def test_ideal_square_is_eq11(phase_deg: float, f_hz: float) -> None:
    """Every tick's level is Eq. 11's at some instant within one tick of it. (At φ = 0 and
    π the magnet starts exactly on an edge, where Eq. 12's sign(0) = +1 and a half-open
    interval may differ for that one instant: the one-tick window absorbs it.)"""
    t, v = _run(_sweep_law("square", phase_deg), f_hz)
    phi = np.deg2rad(phase_deg)
    what = f"square φ={phase_deg:g}° at {f_hz} Hz"
    assert set(np.round(v, 9)) <= {0.0, AMPLITUDE_V}, f"{what}: levels are not 0 V and A"
    window = np.stack([_eq11(t + d, f_hz, phi) for d in (-TICK_S, 0.0, TICK_S)])
    bad = np.nonzero(~np.any(np.abs(window - v) < 1e-9, axis=0))[0]
    assert len(bad) == 0, (
        f"{what}: {len(bad)} ticks differ from Eq. 11 by more than one tick, "
        f"first at t = {t[bad[0]]:.3f} s: {v[bad[0]]:g} V, Eq. 11 {window[1, bad[0]]:g} V"
    )
    # ...and every edge of Eq. 11 has one in the law within a tick (none is missing).
    got = [i for i, _ in _crossings(v, AMPLITUDE_V / 2)]
    want = [i for i, _ in _crossings(window[1], AMPLITUDE_V / 2) if i > 1]
    assert len(want) >= 6, f"{what}: fewer than three turns of edges in the oracle"
    missing = [i for i in want if not any(abs(i - g) <= 1 for g in got)]
    assert not missing, f"{what}: no edge within a tick of Eq. 11's at ticks {missing}"


@pytest.mark.parametrize("f_hz", FREQS_HZ)
@pytest.mark.parametrize("phase_deg", PAPER_PHASES_DEG)
def test_ideal_sine_is_eq10(phase_deg: float, f_hz: float) -> None:
    t, v = _run(_sweep_law("sine", phase_deg), f_hz)
    want = _eq10(t, f_hz, np.deg2rad(phase_deg))
    what = f"sine φ={phase_deg:g}° at {f_hz} Hz"
    one_tick_v = AMPLITUDE_V * 2 * np.pi * f_hz * TICK_S  # the most the sine moves in a tick
    worst = float(np.max(np.abs(v - want)))
    assert worst <= one_tick_v, f"{what}: {worst:.3f} V from Eq. 10 (one tick is {one_tick_v:.3f})"
    _assert_same_crossings(_crossings(v, 0.0), _crossings(want, 0.0), what)


# ------------------------------------------------ the other laws and the trace itself ---
def _trace(spec: LawSpec, params: SimParams = DEFAULT) -> tuple[np.ndarray, ControlTrace]:
    t = np.arange(0.0, 3.0, TICK_S)
    sched = FrequencySchedule(1.0)
    true = np.ascontiguousarray(np.broadcast_to(sched.angle_rad(t), (2, len(t))))
    return t, run_ideal(spec, t, sched, true, params)


def _assert_trace(t: np.ndarray, tr: ControlTrace) -> None:
    """Two trials on the tick grid; the ideal controller feeds the IPMC directly."""
    assert tr.t_s is t
    assert tr.v_act_v.shape == (2, len(t)) and tr.v_act_v.dtype == np.float64
    np.testing.assert_array_equal(tr.v_cmd_v, tr.v_act_v)
    assert tr.dac_code is None


def test_off_is_zero_volts() -> None:
    t, tr = _trace(LawSpec("off"))
    _assert_trace(t, tr)
    assert not np.any(tr.v_act_v)


@pytest.mark.parametrize(("dc_v", "want_v"), [(2.0, 2.0), (-1.25, -1.25), (5.0, 3.0), (-7.0, -3.0)])
def test_dc_is_the_constant_within_three_volts(dc_v: float, want_v: float) -> None:
    t, tr = _trace(LawSpec("dc", dc_voltage_v=dc_v))
    _assert_trace(t, tr)
    assert np.all(tr.v_act_v == want_v)


@pytest.mark.parametrize(("amplitude_v", "offset_v"), [(2.0, 0.5), (3.0, 1.0), (3.0, -1.0)])
def test_sine_adds_its_offset_and_is_clipped_at_three_volts(
    amplitude_v: float, offset_v: float
) -> None:
    """Eq. 10 with the firmware's offset (docs/protocol.md), never beyond ±3 V (the IPMC's
    limit, docs/safety.md)."""
    t, tr = _trace(LawSpec("sine", amplitude_v=amplitude_v, phase_deg=90.0, offset_v=offset_v))
    _assert_trace(t, tr)
    want = np.clip(offset_v + amplitude_v * np.sin(2 * np.pi * t + np.pi / 2), -3.0, 3.0)
    one_tick_v = amplitude_v * 2 * np.pi * TICK_S
    assert float(np.max(np.abs(tr.v_act_v[0] - want))) <= one_tick_v
    assert float(np.max(tr.v_act_v)) == pytest.approx(min(3.0, offset_v + amplitude_v), abs=1e-4)
    assert float(np.min(tr.v_act_v)) == pytest.approx(max(-3.0, offset_v - amplitude_v), abs=1e-4)


def test_square_duty_is_the_high_fraction_of_a_turn() -> None:
    """The firmware's duty (docs/protocol.md): high while (θ + φ) mod 2π < duty · 2π."""
    duty, amp = 0.25, 2.5
    t, tr = _trace(LawSpec("square", amplitude_v=amp, phase_deg=270.0, duty=duty))
    _assert_trace(t, tr)
    v = tr.v_act_v[0]
    assert set(np.round(v, 9)) == {0.0, amp}

    def law(tt: np.ndarray) -> np.ndarray:
        frac = np.mod(2 * np.pi * tt + 1.5 * np.pi, 2 * np.pi) / (2 * np.pi)
        return np.where(frac < duty, amp, 0.0)

    window = np.stack([law(t + d) for d in (-TICK_S, 0.0, TICK_S)])
    assert np.all(np.any(np.abs(window - v) < 1e-9, axis=0))
    assert np.mean(v > 0) == pytest.approx(duty, abs=0.002)


def test_delay_starts_low_and_has_two_levels() -> None:
    k, amp = 250, 2.0
    t, tr = _trace(LawSpec("delay", amplitude_v=amp, delay_samples=k))
    _assert_trace(t, tr)
    assert not np.any(tr.v_act_v[:, :k]), "the delay line is empty for the first k ticks"
    assert set(np.round(tr.v_act_v[0, k:], 9)) == {0.0, amp}


def test_delay_thresholds_at_this_sensors_midpoint() -> None:
    """A sensor with another background field (the Y offset 150 µT higher) still gives
    Eq. 11 at φ = 3π/2 within one tick: the threshold is that sensor's midpoint."""
    bg = DEFAULT.sensor.background_ut
    params = dc.replace(
        DEFAULT, sensor=dc.replace(DEFAULT.sensor, background_ut=(bg[0], bg[1] + 150.0, bg[2]))
    )
    t, tr = _trace(LawSpec("delay"), params)
    v = tr.v_act_v[0]
    want = _eq11(t, 1.0, 1.5 * np.pi)
    got = [i for i, _ in _crossings(v, 1.5)]
    edges = [i for i, _ in _crossings(want, 1.5) if i > 300]
    assert len(edges) >= 4
    assert all(any(abs(i - g) <= 1 for g in got) for i in edges), (got, edges)


def test_law_commands_are_the_protocols() -> None:
    """The lines the firmware controller sends, in docs/protocol.md's syntax."""
    assert LawSpec("off").command() == "off"
    assert LawSpec("dc", dc_voltage_v=2.0).command() == "dc 2"
    assert (
        LawSpec("sine", amplitude_v=2.0, phase_deg=90.0, offset_v=0.5).command()
        == "sine amplitude_v=2 phase_deg=90 offset_v=0.5"
    )
    assert (
        LawSpec("square", amplitude_v=3.0, phase_deg=270.0, duty=0.25).command()
        == "square amplitude_v=3 phase_deg=270 duty=0.25"
    )
    assert LawSpec("delay", delay_samples=250).command() == "delay samples=250 amplitude_v=3"


def test_unknown_mode_is_refused_naming_the_modes() -> None:
    with pytest.raises(ValueError, match=r"'triangle' is not one of off, dc, sine, square, delay"):
        LawSpec("triangle")
