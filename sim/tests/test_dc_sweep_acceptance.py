"""The issue's acceptance figures for the constant-voltage sweep (the calibration targets)."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from meeso_sim.experiments import sweep


@pytest.fixture(scope="module")
def dc_results(tmp_path_factory: pytest.TempPathFactory) -> dict:
    out = tmp_path_factory.mktemp("dc")
    res = sweep("dc", None, None, 12, "ideal", out, progress=False, duration_s=45.0)
    res["_out"] = str(out)
    return res


@pytest.fixture(scope="module")
def rig_step_results(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The 2 mm step is the experiment's: medium rig (water and the tether)."""
    out = tmp_path_factory.mktemp("dc_rig")
    return sweep("dc", [0.0], None, 12, "ideal", out, progress=False, duration_s=20.0, medium="rig")


def _speeds(res: dict) -> dict[float, float]:
    return {r["value_v"]: r["speed_x0_mm_s"]["mean"] for r in res["scenarios"]}


def test_speed_at_x0_rises_monotonically_with_voltage(dc_results: dict) -> None:
    sp = _speeds(dc_results)
    volts = sorted(sp)
    assert volts == [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]
    assert all(sp[a] < sp[b] for a, b in itertools.pairwise(volts)), sp


def test_plus_and_minus_3_v_effects_are_in_the_issue_bands(dc_results: dict) -> None:
    sp = _speeds(dc_results)
    up = sp[3.0] / sp[0.0] - 1
    down = sp[-3.0] / sp[0.0] - 1
    assert 0.15 <= up <= 0.60, up  # paper +32 %
    assert -0.80 <= down <= -0.30, down  # paper -57 %


def test_no_actuation_step_is_1_to_4_mm_per_turn(rig_step_results: dict) -> None:
    step = _speeds(rig_step_results)[0.0] * 1.0  # mm/s at 1 Hz = mm per revolution
    assert 1.0 <= step <= 4.0, step


def test_speed_falls_with_distance_from_the_magnet(dc_results: dict) -> None:
    for row in dc_results["scenarios"]:
        prof = [v for v in row["speed_profile"]["mean_mm_s"] if v is not None]
        assert len(prof) >= 4, row["value_v"]
        near, far = np.mean(prof[:2]), np.mean(prof[-2:])
        assert far < 0.9 * near, (row["value_v"], prof)


def test_results_json_and_figure_are_written(dc_results: dict) -> None:
    out = Path(dc_results["_out"])
    on_disk = json.loads((out / "results.json").read_text())
    row = on_disk["scenarios"][0]
    assert set(row) >= {
        "scheme",
        "value_v",
        "phase_deg",
        "trials",
        "speed_x0_mm_s",
        "speed_profile",
        "time_to_mm",
    }
    assert set(row["time_to_mm"]) == {"20", "40", "60"}
    assert {"mean", "ci95"} <= set(row["speed_x0_mm_s"])
    png = out / "fig4_dc.png"
    assert png.stat().st_size > 10_000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
