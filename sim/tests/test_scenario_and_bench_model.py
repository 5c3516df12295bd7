"""`meeso bench run` scenarios and the virtual bench's field model."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from meeso_sim import bench_model
from meeso_sim.scenario import COLUMNS, ScenarioError, load, run_scenario
from meeso_sim.sensor import SensorGeometry

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def test_every_example_scenario_loads() -> None:
    files = sorted(SCENARIOS.glob("*.json"))
    assert len(files) >= 3
    for f in files:
        sc = load(f)
        assert sc["duration_s"] > 0


def test_unknown_keys_are_refused_by_name() -> None:
    with pytest.raises(ScenarioError, match="frimware"):
        load({"frimware": {"mode": "dc"}})
    with pytest.raises(ScenarioError, match=r"firmware\.phase"):
        load({"firmware": {"phase": 90}})
    with pytest.raises(ScenarioError, match="mode"):
        load({"firmware": {"mode": "turbo"}})


def test_run_scenario_writes_one_row_per_tick(
    tmp_path: Path, native_firmware_available: bool
) -> None:
    sc = {
        "duration_s": 3.0,
        "seed": 4,
        "magnet": {
            "frequency_hz": [[0, 1.0], [1.5, 2.0]],
            "angle_noise_deg": 0.0,
            "position_noise_mm": 0.0,
        },
        "robot": {"start_x_mm": -1.0},
        "firmware": {"mode": "dc", "voltage_v": 1.5},
    }
    path = run_scenario(sc, tmp_path, progress=False)
    with path.open() as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == COLUMNS
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (3000, len(COLUMNS))
    t, ang = data[:, 0], data[:, 1]
    # 1 Hz for 1.5 s then 2 Hz: the angle is continuous and turns 2π(1.5 + 3.0) in total
    np.testing.assert_allclose(ang[-1] + 2 * np.pi * 2.0 * 0.001, 2 * np.pi * 4.5, atol=1e-3)
    np.testing.assert_allclose(data[100:, 6], 1.5, atol=2e-3)  # v_act_v
    assert data[-1, 7] > data[0, 7]  # the robot moved forward
    field = SensorGeometry().field_ut(ang[:5])
    np.testing.assert_allclose(data[:5, 2:5], field, atol=0.01)
    assert json.loads((tmp_path / "scenario.json").read_text())["firmware"]["voltage_v"] == 1.5
    assert t[1] - t[0] == pytest.approx(0.001)


def test_bench_model_matches_the_sensor_geometry() -> None:
    geo = SensorGeometry()
    for t in (0.0, 0.123, 1.7, 5.25):
        np.testing.assert_allclose(
            bench_model.field_at(t), geo.field_ut(2 * np.pi * t), rtol=1e-9, atol=1e-9
        )
        assert bench_model.magnet_angle_rad(t) == pytest.approx(2 * np.pi * t)
    stepped = bench_model.BenchModel([[0.0, 1.0], [2.0, 0.5]])
    assert stepped.magnet_angle_rad(3.0) == pytest.approx(2 * np.pi * (2.0 + 0.5))
