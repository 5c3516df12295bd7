"""`phase.latency_ms` predicts theta ahead: the output edges move earlier by
2 pi f L (here 2 Hz x 20 ms = 14.4 deg), measured against the magnet angle."""

from __future__ import annotations

import pytest
from meeso_sim.bench_model import BenchModel

from .conftest import DutFactory
from .support.phase import analyse_square, first_locked_tick, reference

FREQ_HZ = 2.0
PHASE_DEG = 270.0


def _mean(values: list[float]) -> float:
    assert values, "no output edges"
    return sum(values) / len(values)


@pytest.mark.rig_magnet
@pytest.mark.rig_ipmc
def test_latency_shifts_edges_by_the_expected_angle(dut_factory: DutFactory) -> None:
    dut = dut_factory(BenchModel(FREQ_HZ))
    dut.apply_geometry_calibration()
    dut.rig.square(amplitude_v=3.0, phase_deg=PHASE_DEG)
    shifts: dict[float, float] = {}
    speeds: list[float] = []
    for latency_ms in (0.0, 20.0, 5.0):
        assert dut.rig.set("phase.latency_ms", latency_ms) == pytest.approx(latency_ms)
        rec = dut.record(1300, skip_ticks=300)  # the tracker keeps its lock: no reset
        assert first_locked_tick(rec.frames) == rec.frames[0].tick, "lock lost"
        report = analyse_square(rec.frames, reference(dut, rec.frames), PHASE_DEG)
        shifts[latency_ms] = _mean(report.edge_errors_deg)
        speeds += [abs(f.freq_hz) for f in rec.frames]
    # the bench turns at FREQ_HZ; a rig turns as it turns: use the tracker's speed
    f_hz = FREQ_HZ if dut.model is not None else sorted(speeds)[len(speeds) // 2]
    tick_deg = 360.0 * f_hz / 1000.0
    for latency_ms in (20.0, 5.0):
        expected = -360.0 * f_hz * latency_ms / 1000.0  # earlier = negative angle
        moved = shifts[latency_ms] - shifts[0.0]
        print(f"\nlatency {latency_ms} ms: edges moved {moved:.2f} deg (expected {expected:.2f})")
        assert moved == pytest.approx(expected, abs=tick_deg)
