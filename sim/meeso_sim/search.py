"""`meeso sim search`: look for the best angle-synchronised law V(theta) with CMA-ES.

The law is a short Fourier series on the magnet angle, clipped to ±3 V and sampled onto the
TABLE law's 64 points (table_law.py), so every candidate is a table the firmware can run as
it is:  V(theta) = clip(c0 + sum_k a_k cos(k theta) + b_k sin(k theta), -3 V, +3 V).

Each candidate runs on the same M trials (common random numbers: differences between
candidates come from the law, not from the draws), with the ideal controller; CMA-ES (the
`cma` package) minimises the fitness

  speed_x0:      -(mean speed at x = 0, mm/s)          + W * (IPMC energy, mJ per revolution)
  time_to_60mm:  (mean time from x = 0 to 60 mm, s)    + W * (IPMC energy, mJ per revolution)

(a trial with no speed counts as 0 mm/s; one that never reaches 60 mm as the run's length).
The IPMC energy and the time above 1 V come from the actuator chain (ipmc_cost.py). The
winner is then re-run on fresh trials with the firmware in the loop (TABLE mode) next to
DC +3 V and the square law at its four phases. Every evaluation's trial seeds are recorded
in history.json, so any point can be re-run.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from meeso.table_law import TABLE_LIMIT_MV, TABLE_POINTS_MAX, write_table_csv

from .controllers import LawSpec
from .executor import Executor, cpu_seconds, make_executor, run_trials
from .metrics import crossing_times, mean_ci95, speed_at_x0
from .params import DEFAULT, SimParams
from .search_result import Evaluation, Score, SearchResult

Array = npt.NDArray[np.float64]
OBJECTIVES = ("speed_x0", "time_to_60mm")
SEARCH_MODELS = ("reduced", "3d")
HARMONICS = 3  # [A] c0 + 3 harmonics: 7 numbers, enough for square-like edges after clipping
COEFF_BOUND_V = 6.0  # [A] beyond twice the clip a coefficient changes nothing
SIGMA0_V = 1.5  # [A] CMA-ES initial step: half the voltage range
RUN_S = {"speed_x0": 10.0, "time_to_60mm": 60.0}  # enough to cross 0 and measure 3 s / 60 mm
FRESH_SEED_OFFSET = 500  # fresh trials never share a seed with the search's
SQUARE_PHASES_DEG = (0.0, 90.0, 180.0, 270.0)


# ------------------------------------------------------------ parameterisation --
def fourier_table_mv(
    coeffs: Sequence[float] | npt.NDArray[np.float64], points: int = TABLE_POINTS_MAX
) -> tuple[int, ...]:
    """The clipped Fourier law on `points` table points, in whole mV."""
    c = np.asarray(coeffs, dtype=float)
    if len(c) % 2 != 1:
        raise ValueError("coefficients are c0, a1, b1, a2, b2, ...: an odd count")
    th = 2 * np.pi * np.arange(points) / points
    v = np.full(points, c[0])
    for k in range(1, (len(c) - 1) // 2 + 1):
        v += c[2 * k - 1] * np.cos(k * th) + c[2 * k] * np.sin(k * th)
    mv = np.clip(np.rint(v * 1000.0), -TABLE_LIMIT_MV, TABLE_LIMIT_MV)
    return tuple(int(x) for x in mv)


def table_law(table_mv: Sequence[int]) -> LawSpec:
    return LawSpec("table", table_mv=tuple(table_mv), phase_deg=0.0)


def baselines() -> list[tuple[str, LawSpec]]:
    out = [("DC +3 V", LawSpec("dc", dc_voltage_v=3.0))]
    out += [
        (f"square 3 V φ={p:g}°", LawSpec("square", amplitude_v=3.0, phase_deg=p))
        for p in SQUARE_PHASES_DEG
    ]
    return out


# ----------------------------------------------------------------- evaluation --
def score_laws(
    laws: Sequence[LawSpec],
    seeds: Sequence[int],
    objective: str,
    energy_weight: float,
    *,
    controller: str = "ideal",
    executor: Executor | None = None,
    params: SimParams = DEFAULT,
    model: str = "reduced",
    progress: bool = False,
    label: str = "search",
    duration_s: float | None = None,
) -> list[Score]:
    duration = duration_s or RUN_S[objective]
    res = run_trials(
        laws,
        seeds,
        controller,
        executor=executor,
        params=params,
        duration_s=duration,
        stop_x_mm=62.0 if objective == "time_to_60mm" else None,
        model=model,
        with_cost=True,
        progress=progress,
        label=label,
    )
    assert res.energy_j_per_rev is not None and res.active_s_per_rev is not None
    g = res.gait
    out = []
    for i, sl in enumerate(res.slices):
        x = g.x_mm[sl]
        speed = speed_at_x0(g.t_s, x)
        t60 = crossing_times(g.t_s, x, 60.0) - crossing_times(g.t_s, x, 0.0)
        energy_mj = float(np.mean(res.energy_j_per_rev[i])) * 1e3
        active = float(np.mean(res.active_s_per_rev[i]))
        if objective == "speed_x0":
            value = float(np.mean(np.where(np.isfinite(speed), speed, 0.0)))
            fitness = -value + energy_weight * energy_mj
        else:
            value = float(np.mean(np.where(np.isfinite(t60), t60, duration)))
            fitness = value + energy_weight * energy_mj
        out.append(
            Score(
                speed_mm_s=mean_ci95(speed),
                time_to_60mm_s=mean_ci95(t60),
                energy_mj_per_rev=energy_mj,
                active_s_per_rev=active,
                objective=value,
                fitness=fitness,
            )
        )
    return out


def _name(i: int) -> str:
    return f"eval {i:03d}"


def search(
    objective: str = "speed_x0",
    *,
    budget: int = 200,
    trials: int = 10,
    energy_weight: float = 0.0,
    seed: int = 1,
    model: str = "reduced",
    executor: Executor | None = None,
    params: SimParams = DEFAULT,
    progress: bool = False,
    say: Any = None,
    duration_s: float | None = None,
) -> SearchResult:
    """CMA-ES over the Fourier law with `budget` evaluations of `trials` trials each
    (duration_s: shorter runs than the objective's default, for tests)."""
    import cma

    if objective not in OBJECTIVES:
        raise ValueError(f"objective {objective!r}: use one of {', '.join(OBJECTIVES)}")
    if model not in SEARCH_MODELS:
        raise ValueError(f"model {model!r}: use one of {', '.join(SEARCH_MODELS)}")
    if budget < 1 or trials < 1:
        raise ValueError("--budget and --trials must be at least 1")
    t_wall, t_cpu = time.perf_counter(), cpu_seconds()
    seeds = [seed * 1000 + j for j in range(trials)]
    out = SearchResult(objective, energy_weight, model, budget, trials, seed)
    kw: dict[str, Any] = {
        "executor": executor,
        "params": params,
        "model": model,
        "duration_s": duration_s,
    }
    out.duration_s = duration_s or RUN_S[objective]

    base = baselines()
    scores = score_laws([law for _, law in base], seeds, objective, energy_weight, **kw)
    for (name, _), sc in zip(base, scores, strict=True):
        out.baselines.append(Evaluation(-1, -1, name, None, None, seeds, sc))

    dims = 1 + 2 * HARMONICS
    opts = {
        "seed": seed,
        "bounds": [-COEFF_BOUND_V, COEFF_BOUND_V],
        "verbose": -9,
    }
    es = cma.CMAEvolutionStrategy(np.zeros(dims), SIGMA0_V, opts)
    gen = 0
    while len(out.evaluations) < budget:
        left = budget - len(out.evaluations)
        if left >= es.popsize:
            xs = [np.asarray(x, dtype=float) for x in es.ask()]
        else:  # too few left for a generation: spend them on the distribution's mean
            xs = [np.clip(np.asarray(es.mean, dtype=float), -COEFF_BOUND_V, COEFF_BOUND_V)]
            xs = xs * left
        tables = [fourier_table_mv(x) for x in xs]
        scores = score_laws(
            [table_law(t) for t in tables],
            seeds,
            objective,
            energy_weight,
            progress=False,
            label=f"search gen {gen}",
            **kw,
        )
        for x, t, sc in zip(xs, tables, scores, strict=True):
            i = len(out.evaluations)
            out.evaluations.append(
                Evaluation(i, gen, _name(i), [float(v) for v in x], list(t), seeds, sc)
            )
        if len(xs) == es.popsize:
            es.tell(xs, [s.fitness for s in scores])
        best = out.best
        if say is not None:
            say(
                f"search: generation {gen:2d}, {len(out.evaluations):3d}/{budget} evaluations, "
                f"best fitness {best.score.fitness:+.4f} ({best.score.brief()})"
            )
        gen += 1
    out.wall_s = time.perf_counter() - t_wall
    out.cpu_s = cpu_seconds() - t_cpu
    return out


def verify(
    result: SearchResult,
    fresh_trials: int = 30,
    *,
    controller: str = "firmware",
    executor: Executor | None = None,
    params: SimParams = DEFAULT,
    progress: bool = False,
) -> list[dict[str, Any]]:
    """The winner (ideal and `controller`) and the baselines (`controller`) on fresh trials."""
    seed = result.seed
    fresh = [seed * 1000 + FRESH_SEED_OFFSET + j for j in range(fresh_trials)]
    kw: dict[str, Any] = {
        "executor": executor,
        "params": params,
        "model": result.model,
        "duration_s": result.duration_s,
    }
    best = result.best
    assert best.table_mv is not None
    names = ["best law", *[n for n, _ in baselines()]]
    laws = [table_law(best.table_mv), *[law for _, law in baselines()]]
    rows: list[dict[str, Any]] = []
    if controller != "ideal":  # the winner as the search saw it, then as the firmware runs it
        ideal = score_laws(
            [laws[0]], fresh, result.objective, result.energy_weight, controller="ideal", **kw
        )
        rows.append({"law": names[0], "controller": "ideal", "score": asdict(ideal[0])})
    scores = score_laws(
        laws,
        fresh,
        result.objective,
        result.energy_weight,
        controller=controller,
        progress=progress,
        label="verify",
        **kw,
    )
    for n, sc in zip(names, scores, strict=True):
        rows.append({"law": n, "controller": controller, "score": asdict(sc)})
    for r in rows:
        r["trial_seeds"] = fresh
    result.verification = rows
    return rows


def write_outputs(result: SearchResult, out_dir: Path) -> dict[str, Path]:
    from .search_plots import plot_best_law, plot_convergence, plot_pareto

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    best = result.best
    assert best.table_mv is not None
    paths = {
        "best": write_table_csv(out_dir / "best.csv", best.table_mv),
        "history": out_dir / "history.json",
        "convergence": plot_convergence(result, out_dir / "convergence.png"),
        "best_law": plot_best_law(result, out_dir / "best_law.png", baselines()),
        "pareto": plot_pareto(result, out_dir / "pareto.png"),
    }
    paths["history"].write_text(json.dumps(result.as_dict(), indent=2, allow_nan=False))
    return paths


def format_verification(result: SearchResult) -> str:
    lines = [f"fresh trials ({len(result.verification[0]['trial_seeds'])}):"]
    for r in result.verification:
        sc = Score(**r["score"])
        obj = (
            ""
            if result.objective == "speed_x0"
            else f", to 60 mm {_fmt_ci(sc.time_to_60mm_s, 's')}"
        )
        lines.append(f"  {r['law']:<22} {r['controller']:<8} {sc.brief()}{obj}")
    return "\n".join(lines)


def _fmt_ci(st: dict[str, Any], unit: str) -> str:
    if st["mean"] is None:
        return "not reached"
    ci = "" if st["ci95"] is None else f" ± {st['ci95']:.2f}"
    return f"{st['mean']:.2f}{ci} {unit}"


def run(
    objective: str,
    budget: int,
    trials: int,
    out_dir: Path,
    *,
    energy_weight: float = 0.0,
    seed: int = 1,
    model: str = "reduced",
    executor: Executor | None = None,
    fresh_trials: int = 30,
    verify_controller: str = "firmware",
    progress: bool = True,
    say: Any = None,
) -> SearchResult:
    """The whole job of `meeso sim search`: search, verify, write DIR/*."""
    say = say or (lambda m: print(m, file=sys.stderr))
    res = search(
        objective,
        budget=budget,
        trials=trials,
        energy_weight=energy_weight,
        seed=seed,
        model=model,
        executor=executor,
        progress=progress,
        say=say,
    )
    for b in res.baselines:
        say(f"search trials, {b.name:<20}: {b.score.brief()}")
    say(f"best of {len(res.evaluations)}: {res.best.name}: {res.best.score.brief()}")
    t_wall, t_cpu = time.perf_counter(), cpu_seconds()
    verify(res, fresh_trials, controller=verify_controller, executor=executor, progress=progress)
    res.wall_s += time.perf_counter() - t_wall
    res.cpu_s += cpu_seconds() - t_cpu
    write_outputs(res, out_dir)
    return res


def run_from_args(args: argparse.Namespace) -> int:
    """`meeso sim search` (host/meeso/cli/bench.py defines its options)."""
    say = (lambda m: None) if args.quiet else (lambda m: print(m, file=sys.stderr))
    with make_executor(args.executor, scheduler=args.scheduler, workers=args.workers) as ex:
        res = run(
            args.objective,
            args.budget,
            args.trials,
            Path(args.out),
            energy_weight=args.energy_weight,
            seed=args.seed,
            model=args.model,
            executor=ex,
            fresh_trials=args.fresh_trials,
            verify_controller=args.verify_controller,
            progress=not args.quiet,
            say=say,
        )
    print(format_verification(res))
    print(
        f"search: {len(res.evaluations)} evaluations x {res.trials} trials, "
        f"{res.wall_s:.1f} s wall, {res.cpu_s:.1f} s CPU (this process and its workers); "
        f"wrote {Path(args.out) / 'best.csv'}, history.json, convergence.png, best_law.png, "
        "pareto.png"
    )
    return 0
