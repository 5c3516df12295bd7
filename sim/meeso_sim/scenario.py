"""`meeso bench run SCENARIO.json --out DIR`: one trial, as fast as simulated time allows.

Writes DIR/trace.csv, one row per 1 ms tick. The scenario format and its defaults are in
docs/scenario-format.md; unknown keys are refused (a typo would otherwise pass silently).
"""

from __future__ import annotations

import copy
import dataclasses as dc
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .actuator_chain import ActuatorChain
from .batch import control_trace, model_grid
from .controllers import MODES, ControlTrace, LawSpec
from .gait import GaitModel
from .magnet import FrequencySchedule, draw_trials
from .params import DEFAULT, SimParams
from .progress import Progress
from .sensor import SensorGeometry

DEFAULTS: dict[str, Any] = {
    "duration_s": 10.0,
    "seed": 1,
    "controller": "firmware",
    "model": "reduced",
    "medium": "paper",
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
COLUMNS = (
    "t_s",
    "magnet_angle_rad",
    "bx_ut",
    "by_ut",
    "bz_ut",
    "v_cmd_v",
    "v_act_v",
    "robot_x_mm",
    "rear_x_mm",
    "front_x_mm",
    "rear_pitch_rad",
    "front_pitch_rad",
)


Array = npt.NDArray[np.float64]
FEET_FMT = ("%.4f", "%.4f", "%.5f", "%.5f")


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
    if out["model"] not in ("reduced", "3d"):
        raise ScenarioError(f"model {out['model']!r}: use 'reduced' or '3d'")
    if out["medium"] not in ("paper", "rig"):
        raise ScenarioError(f"medium {out['medium']!r}: use 'paper' or 'rig' (3d model)")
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


@dataclass(frozen=True)
class ScenarioRun:
    scenario: dict[str, Any]
    params: SimParams
    t_ticks: Array
    angle_ticks: Array
    trace: ControlTrace
    gait: Any  # gait.GaitResult or mujoco_sim.Gait3dResult


def simulate(
    scenario: dict[str, Any] | Path,
    progress: bool,
    params: SimParams = DEFAULT,
    *,
    model: str | None = None,
    medium: str | None = None,
    qpos_every_s: float | None = None,
) -> ScenarioRun:
    """One trial of a scenario; model/medium override the scenario's keys."""
    sc = load(scenario)
    if model is not None:
        sc["model"] = model
    if medium is not None:
        sc["medium"] = medium
    sc = load(sc)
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
    is_3d = sc["model"] == "3d"
    dt_model = p.model3d.dt_s if is_3d else p.dt_gait_s
    t_gait, at_tick = model_grid(t_ticks, p.tick_s, dt_model)
    chain = ActuatorChain(p.stage, p.ipmc, p.body, p.tick_s)
    moment = chain.moment_n_m(trace.v_act_v)[:, at_tick]
    angle_ticks = sched.angle_rad(t_ticks) + trials.phase_rad[0]
    bar = Progress("bench run", len(t_gait), enabled=progress)
    start = np.array([float(sc["robot"]["start_x_mm"]) * 1e-3])
    angle_gait = sched.angle_rad(t_gait) + trials.phase_rad[0]
    args = (t_gait, angle_gait[None, :], moment, trials, start, rng)
    if is_3d:
        from .mujoco_sim import Mujoco3dModel

        gait: Any = Mujoco3dModel(p, medium=sc["medium"]).run(
            *args, on_step=bar.update, qpos_every_s=qpos_every_s
        )
    else:
        gait = GaitModel(p, medium=sc["medium"]).run(*args, on_step=bar.update)
    bar.close()
    return ScenarioRun(sc, p, t_ticks, angle_ticks, trace, gait)


def _feet(run: ScenarioRun) -> tuple[Array, Array, Array, Array]:
    """(rear x, front x, rear pitch, front pitch) on the gait's time grid; pitch = elevation
    of the foot's axis (both models report it)."""
    g = run.gait
    return g.x_rear_mm[0], g.x_front_mm[0], g.pitch_rear_rad[0], g.pitch_front_rad[0]


def run_scenario(
    scenario: dict[str, Any] | Path,
    out_dir: Path,
    progress: bool,
    params: SimParams = DEFAULT,
    *,
    model: str | None = None,
    medium: str | None = None,
) -> Path:
    run = simulate(scenario, progress, params, model=model, medium=medium)
    sc, p, t_ticks, gait = run.scenario, run.params, run.t_ticks, run.gait
    field = SensorGeometry(p.sensor, p.actuator.moment_am2).field_ut(run.angle_ticks)

    def on_ticks(y: Array) -> Array:
        return np.interp(t_ticks, gait.t_s, y)

    feet = [on_ticks(y) for y in _feet(run)]
    table = np.column_stack(
        [
            t_ticks,
            run.angle_ticks,
            field,
            run.trace.v_cmd_v[0],
            run.trace.v_act_v[0],
            on_ticks(gait.x_mm[0]),
            *feet,
        ]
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
        fmt=[*("%.3f", "%.6f", "%.2f", "%.2f", "%.2f", "%.4f", "%.4f", "%.4f"), *FEET_FMT],
    )
    (out_dir / "scenario.json").write_text(json.dumps(sc, indent=2))
    return path
