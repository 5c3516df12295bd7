"""Run many scenarios x trials at once: controller traces per scenario, one vectorised gait run.

Trials are paired across scenarios: trial j of every scenario shares its actuator pose error,
start position and foot friction draws, so differences between scenarios come from the law.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .actuator_chain import ActuatorChain
from .controllers import ControlTrace, LawSpec, run_firmware, run_ideal
from .gait import GaitModel, GaitResult
from .magnet import FrequencySchedule, MagnetTrials, draw_trials
from .params import DEFAULT, SimParams
from .progress import Progress
from .sensor import SensorGeometry

Array = npt.NDArray[np.float64]
CONTROLLERS = ("ideal", "firmware")
MODELS = ("reduced", "3d")


@dataclass(frozen=True)
class BatchResult:
    gait: GaitResult
    slices: list[slice]  # rows of each scenario in the gait arrays
    traces: list[ControlTrace]  # per scenario (kept only when asked)


def _tile_trials(tr: MagnetTrials, reps: int) -> MagnetTrials:
    return MagnetTrials(
        position_m=np.tile(tr.position_m, (reps, 1)),
        phase_rad=np.tile(tr.phase_rad, reps),
        tilt_rad=np.tile(tr.tilt_rad, reps),
        jitter_pos_m=tr.jitter_pos_m,
        jitter_angle_rad=tr.jitter_angle_rad,
    )


def control_trace(
    law: LawSpec,
    controller: str,
    t_ticks: Array,
    schedule: FrequencySchedule,
    phase_rad: Array,
    params: SimParams,
    seeds: list[int],
) -> ControlTrace:
    """V_act per tick for each trial; the sensor sees the true (offset) magnet angle."""
    if controller not in CONTROLLERS:
        raise ValueError(f"controller {controller!r}: use one of {', '.join(CONTROLLERS)}")
    if controller == "ideal":
        true = schedule.angle_rad(t_ticks)[None, :] + phase_rad[:, None]
        return run_ideal(law, t_ticks, schedule, true, params)
    geo = SensorGeometry(params.sensor, params.actuator.moment_am2)

    def field_fn(tt: Array) -> Array:
        return geo.field_ut(schedule.angle_rad(tt)[None, :] + phase_rad[:, None])

    return run_firmware(law, t_ticks, field_fn, seeds, params)


def model_grid(t_ticks: Array, tick_s: float, dt_s: float) -> tuple[Array, npt.NDArray[np.intp]]:
    """The model's time grid over the run and, per model step, the control tick in effect
    (every stride-th tick when dt is a multiple of the tick; repeated ticks when finer)."""
    if dt_s >= tick_s:
        idx = np.arange(0, len(t_ticks), max(round(dt_s / tick_s), 1))
        return t_ticks[idx], idx
    t = np.arange(round(len(t_ticks) * tick_s / dt_s), dtype=np.float64) * dt_s
    idx = np.minimum(np.floor(t / tick_s + 1e-9).astype(np.intp), len(t_ticks) - 1)
    return t, idx


def _model(params: SimParams, model: str, medium: str | None) -> GaitModel:
    """The reduced model, or the 3D one (imported only when asked: it loads MuJoCo)."""
    if model == "3d":
        from .mujoco_sim import Mujoco3dModel

        return Mujoco3dModel(params, medium=medium)  # type: ignore[return-value]
    return GaitModel(params, medium=medium)


def draw_seeded_trials(
    trial_seeds: Sequence[int], params: SimParams = DEFAULT
) -> tuple[MagnetTrials, Array, Array]:
    """Pose error, start x (m) and friction scatter of each trial from its own seed alone, so
    a trial's draws do not depend on which other trials run with it (any chunking of a sweep
    gives the same trials)."""
    poses, starts, scatters = [], [], []
    lo, hi = params.noise.start_x_mm
    for s in trial_seeds:
        rng = np.random.default_rng(int(s))
        poses.append(
            draw_trials(1, rng, params.actuator, params.noise, robot_axis_z_m=params.foot.radius_m)
        )
        starts.append(rng.uniform(lo, hi) * 1e-3)
        scatters.append(rng.standard_normal(2))
    base = MagnetTrials(
        position_m=np.concatenate([p.position_m for p in poses], axis=0),
        phase_rad=np.concatenate([p.phase_rad for p in poses]),
        tilt_rad=np.concatenate([p.tilt_rad for p in poses]),
        jitter_pos_m=poses[0].jitter_pos_m,
        jitter_angle_rad=poses[0].jitter_angle_rad,
    )
    return base, np.array(starts, dtype=float), np.stack(scatters)


def run_batch(
    laws: Sequence[LawSpec],
    trials: int,
    controller: str,
    *,
    params: SimParams = DEFAULT,
    seed: int = 1,
    duration_s: float = 60.0,
    stop_x_mm: float | None = 62.0,
    schedule: FrequencySchedule | None = None,
    progress: bool = False,
    keep_traces: bool = False,
    label: str = "sim",
    model: str = "reduced",
    medium: str | None = None,
    trial_seeds: Sequence[int] | None = None,
) -> BatchResult:
    """model "3d" runs the MuJoCo model (medium "paper" or "rig", default params.model3d's).
    trial_seeds: one seed per trial (trials is then len(trial_seeds)); each trial's draws
    and its firmware come from its seed alone (draw_seeded_trials). Without it, the trials
    are drawn together from `seed`."""
    if model not in MODELS:
        raise ValueError(f"model {model!r}: use one of {', '.join(MODELS)}")
    sched = schedule or FrequencySchedule(1.0)
    rng = np.random.default_rng(seed)
    if trial_seeds is not None:
        trials = len(trial_seeds)
        base, start, scatter = draw_seeded_trials(trial_seeds, params)
        seeds = [int(s) for s in trial_seeds]
        # the gait's own draws (per-step jitter, off by default) come from the first trial's
        rng = np.random.default_rng([seeds[0], 1])
    else:
        base = draw_trials(
            trials, rng, params.actuator, params.noise, robot_axis_z_m=params.foot.radius_m
        )
        lo, hi = params.noise.start_x_mm
        start = rng.uniform(lo, hi, trials) * 1e-3
        scatter = rng.standard_normal((trials, 2))
        seeds = [seed * 1000 + j for j in range(trials)]

    tick = params.tick_s
    dt_model = params.model3d.dt_s if model == "3d" else params.dt_gait_s
    t_ticks = np.arange(round(duration_s / tick), dtype=np.float64) * tick
    t_gait, at_tick = model_grid(t_ticks, tick, dt_model)
    chain = ActuatorChain(params.stage, params.ipmc, params.body, tick)

    bar = Progress(f"{label}: control", len(laws), enabled=progress)
    moments, traces = [], []
    for i, law in enumerate(laws):
        tr = control_trace(law, controller, t_ticks, sched, base.phase_rad, params, seeds)
        moments.append(chain.moment_n_m(tr.v_act_v)[:, at_tick])
        if keep_traces:
            traces.append(tr)
        bar.update(i + 1)
    bar.close()

    reps = len(laws)
    allt = _tile_trials(base, reps)
    angle = sched.angle_rad(t_gait)[None, :] + allt.phase_rad[:, None]
    moment = np.concatenate(moments, axis=0)
    gbar = Progress(f"{label}: gait   ", len(t_gait), enabled=progress)
    gait = _model(params, model, medium).run(
        t_gait,
        angle,
        moment,
        allt,
        np.tile(start, reps),
        rng,
        stop_x_mm=stop_x_mm,
        on_step=gbar.update,
        friction_scatter=np.tile(scatter, (reps, 1)),
    )
    gbar.close()
    slices = [slice(i * trials, (i + 1) * trials) for i in range(reps)]
    return BatchResult(gait=gait, slices=slices, traces=traces)
