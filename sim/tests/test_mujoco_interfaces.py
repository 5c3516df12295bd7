"""The 3D model behind the existing interfaces: sweep's results.json, a scenario file with
"model": "3d" and the firmware in the loop, the rig medium, and the render (short runs)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from meeso_sim.experiments import sweep
from meeso_sim.scenario import COLUMNS, run_scenario


def _keys(d: object) -> object:
    """The nested key structure of a results.json (values dropped)."""
    if isinstance(d, dict):
        return {k: _keys(v) for k, v in d.items()}
    if isinstance(d, list) and d and isinstance(d[0], dict):
        return [_keys(d[0])]
    return None


def test_sweep_with_the_3d_model_writes_results_json_in_the_reduced_format(
    tmp_path: Path,
) -> None:
    kw = {"trials": 2, "controller": "ideal", "progress": False, "duration_s": 4.0}
    red = sweep("square", None, [270.0], out_dir=tmp_path / "r", **kw)  # type: ignore[arg-type]
    d3 = sweep("square", None, [270.0], out_dir=tmp_path / "d", model="3d", **kw)  # type: ignore[arg-type]
    on_disk = json.loads((tmp_path / "d" / "results.json").read_text())
    assert on_disk["model"] == "3d" and on_disk["medium"] == "paper"
    del on_disk["model"], on_disk["medium"]
    assert _keys(on_disk) == _keys(json.loads((tmp_path / "r" / "results.json").read_text()))
    assert [s["phase_deg"] for s in d3["scenarios"]] == [s["phase_deg"] for s in red["scenarios"]]
    assert all(s["speed_x0_mm_s"]["mean"] > 1.0 for s in d3["scenarios"])  # it walks
    assert (tmp_path / "d" / "fig4_square.png").stat().st_size > 1000


def test_a_3d_scenario_with_the_firmware_in_the_loop(
    tmp_path: Path, native_firmware_available: bool
) -> None:
    sc = {
        "duration_s": 3.0,
        "model": "3d",
        "controller": "firmware",
        "firmware": {"mode": "dc", "voltage_v": 3.0},
    }
    path = run_scenario(sc, tmp_path, progress=False)
    with path.open() as f:
        assert f.readline().strip() == ",".join(COLUMNS)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    col = {c: data[:, i] for i, c in enumerate(COLUMNS)}
    assert np.all(np.abs(col["v_act_v"][100:] - 3.0) < 0.01)  # the firmware's dc 3
    assert col["robot_x_mm"][-1] - col["robot_x_mm"][0] > 5.0
    # the robot's position is the mean of its feet; they are ~34 mm apart
    mid = 0.5 * (col["rear_x_mm"] + col["front_x_mm"])
    np.testing.assert_allclose(col["robot_x_mm"], mid, atol=2e-4)  # the CSV rounds to 0.1 µm
    assert np.all(col["front_x_mm"] - col["rear_x_mm"] > 25.0)
    assert np.ptp(col["rear_pitch_rad"]) > 0.2  # the feet rock each turn


def test_the_rig_medium_water_and_tether_slow_the_robot(tmp_path: Path) -> None:
    kw = {"trials": 3, "controller": "ideal", "progress": False, "duration_s": 5.0}
    paper = sweep("dc", [0.0], None, out_dir=tmp_path / "p", model="3d", **kw)  # type: ignore[arg-type]
    rig = sweep("dc", [0.0], None, out_dir=tmp_path / "g", model="3d", medium="rig", **kw)  # type: ignore[arg-type]
    v_paper = paper["scenarios"][0]["speed_x0_mm_s"]["mean"]
    v_rig = rig["scenarios"][0]["speed_x0_mm_s"]["mean"]
    assert v_rig < 0.8 * v_paper, (v_rig, v_paper)
    assert v_rig > 0.3


def test_render_writes_a_still_and_an_animation(tmp_path: Path) -> None:
    from meeso_sim.render import render_scenario

    sc = {"duration_s": 1.0, "controller": "ideal", "firmware": {"mode": "dc", "voltage_v": 3.0}}
    paths = render_scenario(sc, tmp_path, cycles=0.5)
    from PIL import Image

    still = Image.open(paths["still"])
    assert still.size == (640, 400)
    px = np.asarray(still.convert("RGB"), dtype=float)
    assert px.std() > 10.0  # a picture, not a blank frame
    gif = Image.open(paths["animation"])
    assert gif.n_frames >= 7


def test_the_reduced_model_path_does_not_import_mujoco(tmp_path: Path) -> None:
    import subprocess

    code = (
        "import sys, meeso_sim.experiments as e; "
        "e.sweep('dc', [0.0], None, 1, 'ideal', sys.argv[1], False, duration_s=2.0); "
        "print('mujoco' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("bad", [{"model": "4d"}, {"medium": "air"}])
def test_a_scenario_refuses_an_unknown_model_or_medium(bad: dict[str, str]) -> None:
    from meeso_sim.scenario import ScenarioError, load

    with pytest.raises(ScenarioError):
        load(bad)
