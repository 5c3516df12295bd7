"""`meeso bench run SCENARIO.json --out DIR`: one trial, as fast as simulated time allows.

Writes DIR/trace.csv, one row per 1 ms tick. The scenario format and its defaults are in
docs/scenario-format.md; unknown keys are refused (a typo would otherwise pass silently).
"""

from __future__ import annotations

import copy
import dataclasses as dc
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .actuator_chain import ActuatorChain
from .batch import control_trace
from .controllers import MODES, LawSpec
from .gait import GaitModel
from .magnet import FrequencySchedule, draw_trials
from .params import DEFAULT, SimParams
from .progress import Progress
from .sensor import SensorGeometry

DEFAULTS: dict[str, Any] = {
    "duration_s": 10.0,
    "seed": 1,
    "controller": "firmware",
    "magnet": {"frequency_hz": [[0.0, 1.0]], "angle_noise_deg": 2.0, "position_noise_mm": 2.0},
    "robot": {"start_x_mm": -2.0},
    "firmware": {
        "mode": "off",
        "voltage_v": None,
        "amplitude_v": 3.0,
        "offset_v": 0.0,
        "phase_deg": 270.0,
        "duty": 0.5,
        "delay_samples": 250,
        "table_file": None,
        "table_mv": None,
    },
}
COLUMNS = ("t_s", "magnet_angle_rad", "bx_ut", "by_ut", "bz_ut", "v_cmd_v", "v_act_v", "robot_x_mm")


class ScenarioError(ValueError):
    pass


def load(scenario: dict[str, Any] | Path | str) -> dict[str, Any]:
    """Scenario with every default filled in; raises ScenarioError on unknown/bad keys."""
    if isinstance(scenario, (str, Path)):
        path = Path(scenario)
        try:
            raw = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ScenarioError(f"cannot read scenario {path}: {exc}") from exc
    else:
        raw = scenario
    if not isinstance(raw, dict):
        raise ScenarioError("a scenario is a JSON object, see docs/scenario-format.md")
    out = copy.deepcopy(DEFAULTS)
    for key, value in raw.items():
        if key.startswith("_") or key == "description":
            continue
        if key not in DEFAULTS:
            raise ScenarioError(f"unknown scenario key {key!r}; known: {', '.join(DEFAULTS)}")
        if isinstance(DEFAULTS[key], dict):
            if not isinstance(value, dict):
                raise ScenarioError(f"scenario key {key!r} must be an object")
            for sub, v in value.items():
                if sub not in DEFAULTS[key]:
                    raise ScenarioError(
                        f"unknown key {key}.{sub}; known: {', '.join(DEFAULTS[key])}"
                    )
                out[key][sub] = v
        else:
            out[key] = value
    mode = out["firmware"]["mode"]
    if mode not in MODES:
        raise ScenarioError(f"firmware.mode {mode!r}: use one of {', '.join(MODES)}")
    if float(out["duration_s"]) <= 0:
        raise ScenarioError("duration_s must be > 0")
    if mode == "table":
        out["firmware"]["table_mv"] = list(_table_of(out["firmware"], path_base(scenario)))
    return out


def path_base(scenario: dict[str, Any] | Path | str) -> Path:
    """Where a relative table_file is looked for: beside the scenario file (else the cwd)."""
    return Path(scenario).parent if isinstance(scenario, (str, Path)) else Path.cwd()


def _table_of(fw: dict[str, Any], base: Path) -> tuple[int, ...]:
    """firmware.table_file (CSV angle_deg,volts, as `meeso table`) -> the table in mV."""
    from meeso.table_law import TableError, check_table_mv, load_table

    if fw.get("table_mv"):  # given inline (a filled-in scenario.json carries it too)
        try:
            return check_table_mv([int(v) for v in fw["table_mv"]])
        except (TableError, TypeError, ValueError) as exc:
            raise ScenarioError(f"firmware.table_mv: {exc}") from exc
    name = fw.get("table_file")
    if not name:
        raise ScenarioError("firmware.mode table needs firmware.table_file (CSV angle_deg,volts)")
    path = Path(name) if Path(name).is_absolute() else base / name
    try:
        got = load_table(path)
    except TableError as exc:
        raise ScenarioError(str(exc)) from exc
    if got.warning:
        print(got.warning, file=sys.stderr)
    return got.table_mv


def law_of(sc: dict[str, Any]) -> LawSpec:
    fw = sc["firmware"]
    volts = fw["voltage_v"] if fw["voltage_v"] is not None else fw["amplitude_v"]
    return LawSpec(
        mode=fw["mode"],
        dc_voltage_v=float(volts),
        amplitude_v=float(fw["amplitude_v"]),
        offset_v=float(fw["offset_v"]),
        phase_deg=float(fw["phase_deg"]),
        duty=float(fw["duty"]),
        delay_samples=int(fw["delay_samples"]),
        table_mv=tuple(fw.get("table_mv") or ()),
    )


def run_scenario(
    scenario: dict[str, Any] | Path, out_dir: Path, progress: bool, params: SimParams = DEFAULT
) -> Path:
    sc = load(scenario)
    mag = sc["magnet"]
    p = dc.replace(
        params,
        noise=dc.replace(
            params.noise,
            angle_deg=float(mag["angle_noise_deg"]),
            position_mm=float(mag["position_noise_mm"]),
        ),
    )
    sched = FrequencySchedule(mag["frequency_hz"])
    seed = int(sc["seed"])
    rng = np.random.default_rng(seed)
    trials = draw_trials(1, rng, p.actuator, p.noise, robot_axis_z_m=p.foot.radius_m)
    t_ticks = np.arange(round(float(sc["duration_s"]) / p.tick_s), dtype=np.float64) * p.tick_s
    trace = control_trace(
        law_of(sc), str(sc["controller"]), t_ticks, sched, trials.phase_rad, p, [seed]
    )
    stride = max(round(p.dt_gait_s / p.tick_s), 1)
    t_gait = t_ticks[::stride]
    chain = ActuatorChain(p.stage, p.ipmc, p.body, p.tick_s)
    moment = chain.moment_n_m(trace.v_act_v)[:, ::stride]
    angle_ticks = sched.angle_rad(t_ticks) + trials.phase_rad[0]
    bar = Progress("bench run", len(t_gait), enabled=progress)
    gait = GaitModel(p).run(
        t_gait,
        angle_ticks[None, ::stride],
        moment,
        trials,
        np.array([float(sc["robot"]["start_x_mm"]) * 1e-3]),
        rng,
        on_step=bar.update,
    )
    bar.close()
    field = SensorGeometry(p.sensor, p.actuator.moment_am2).field_ut(angle_ticks)
    x_ticks = np.interp(t_ticks, gait.t_s, gait.x_mm[0])
    table = np.column_stack(
        [t_ticks, angle_ticks, field, trace.v_cmd_v[0], trace.v_act_v[0], x_ticks]
    )
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "trace.csv"
    np.savetxt(
        path,
        table,
        delimiter=",",
        header=",".join(COLUMNS),
        comments="",
        fmt=["%.3f", "%.6f", "%.2f", "%.2f", "%.2f", "%.4f", "%.4f", "%.4f"],
    )
    (out_dir / "scenario.json").write_text(json.dumps(sc, indent=2))
    return path
