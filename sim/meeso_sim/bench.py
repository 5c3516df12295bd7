"""`python -m meeso_sim.bench` (run by `make bench`): wall and CPU time of the reduced model's
full DC sweep (-3...+3 V in 1 V steps, 30 trials) with the ideal controller and with the
firmware in the loop, as `meeso sim sweep` runs it (it stops once every robot is past 62 mm),
and with the ideal controller over the whole 60 s. Figures are printed, not asserted
(targets: <= 30 s and <= 3 min on 2 cores; CPU time is the figure on a busy machine).

The 3D model (--models 3d): its real-time factor per core (one thread, simulated trial
seconds per CPU second) and the full DC sweep (7 x 30 trials x 60 s simulated, no early stop,
ideal controller, all threads) wall and CPU time (target <= 10 min on 2 cores).

Executors: the same ideal reduced sweep on each executor (this process, local processes, a
two-worker Dask LocalCluster on 127.0.0.1) with wall and CPU time and the speed-up."""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from .executor import DaskExecutor, Executor, LocalExecutor, cpu_seconds, local_cluster
from .experiments import sweep


def _one(controller: str, trials: int, out: Path) -> tuple[float, float, dict[str, object]]:
    t0, c0 = time.perf_counter(), time.process_time()
    res = sweep("dc", None, None, trials, controller, out / controller, progress=False)
    return time.perf_counter() - t0, time.process_time() - c0, res


def bench_reduced_full(trials: int) -> None:
    """The reduced DC sweep over the whole 60 s (no early stop at 62 mm), ideal controller."""
    from .batch import run_batch
    from .controllers import LawSpec

    laws = [LawSpec("dc", dc_voltage_v=float(v)) for v in range(-3, 4)]
    c0, w0 = time.process_time(), time.perf_counter()
    run_batch(laws, trials, "ideal", duration_s=60.0, stop_x_mm=None)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    print(
        f"sim bench: reduced DC sweep -3..+3 V x {trials} trials x 60 s (no early stop), ideal: "
        f"{wall:6.1f} s wall, {cpu:6.1f} s CPU (for reference: the <= 30 s target is the "
        "sweep's as `meeso sim sweep` runs it, the first line)"
    )


def bench_3d(trials: int) -> None:
    from .batch import run_batch
    from .controllers import LawSpec
    from .metrics import speed_at_x0

    old = os.environ.get("MEESO_SIM_THREADS")
    os.environ["MEESO_SIM_THREADS"] = "1"
    try:
        c0 = time.process_time()
        run_batch([LawSpec("off")], 8, "ideal", duration_s=5.0, stop_x_mm=None, model="3d")
        cpu = time.process_time() - c0
    finally:
        if old is None:
            del os.environ["MEESO_SIM_THREADS"]
        else:
            os.environ["MEESO_SIM_THREADS"] = old
    print(f"sim bench: 3D model real-time factor per core: {8 * 5.0 / cpu:.1f} (8 trials x 5 s)")
    laws = [LawSpec("dc", dc_voltage_v=float(v)) for v in range(-3, 4)]
    c0, w0 = time.process_time(), time.perf_counter()
    res = run_batch(laws, trials, "ideal", duration_s=60.0, stop_x_mm=None, model="3d")
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    g = res.gait
    speeds = ", ".join(
        f"{law.dc_voltage_v:+g} V {float(np.nanmean(speed_at_x0(g.t_s, g.x_mm[sl]))):.2f}"
        for law, sl in zip(laws, res.slices, strict=True)
    )
    print(
        f"sim bench: 3D DC sweep -3..+3 V x {trials} trials x 60 s, ideal: {wall:6.1f} s wall, "
        f"{cpu:6.1f} s CPU (target <= 600 s wall on 2 cores); speed at x=0 mm/s: {speeds}"
    )


def _executors(trials: int, out: Path) -> None:
    """The ideal DC sweep on each executor: wall, CPU (this process + its workers), speed-up."""
    runs: list[tuple[str, float, float, str]] = []

    def timed(name: str, ex: Executor) -> None:
        c0, t0 = cpu_seconds(), time.perf_counter()
        res = sweep("dc", None, None, trials, "ideal", out / name, False, executor=ex)
        wall, cpu = time.perf_counter() - t0, cpu_seconds() - c0
        runs.append((name, wall, cpu, json.dumps(res["scenarios"])))

    with LocalExecutor(1) as ex1:
        timed("local, 1 process", ex1)
    with LocalExecutor(2) as ex2:
        timed("local, 2 processes", ex2)
    cluster = local_cluster(2)
    try:
        with DaskExecutor(cluster.scheduler_address) as exd:
            timed("dask LocalCluster, 2 workers", exd)
    finally:
        cluster.close()
    base = runs[0][1]
    for name, wall, cpu, rows in runs:
        same = "identical results" if rows == runs[0][3] else "RESULTS DIFFER"
        print(
            f"sim bench: DC sweep x {trials} trials, ideal, {name:<28}: {wall:6.1f} s wall, "
            f"{cpu:6.1f} s CPU, speed-up {base / wall:4.2f}x vs 1 process ({same})"
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--controllers", default="ideal,firmware")
    ap.add_argument("--models", default="reduced,3d")
    ap.add_argument("--executor-trials", type=int, default=30, help="0: skip the executor part")
    args = ap.parse_args(argv)
    models = args.models.split(",")
    if "reduced" in models:
        bench_reduced(args)
        bench_reduced_full(args.trials)
    if "3d" in models:
        bench_3d(args.trials)
    return 0


def bench_reduced(args: argparse.Namespace) -> None:
    targets = {"ideal": 30.0, "firmware": 180.0}
    with tempfile.TemporaryDirectory(prefix="meeso-sim-bench-") as tmp:
        for controller in filter(None, args.controllers.split(",")):
            try:
                wall, cpu, res = _one(controller, args.trials, Path(tmp))
            except RuntimeError as exc:
                print(f"sim bench: DC sweep, {controller}: skipped ({exc})")
                continue
            rows = res["scenarios"]
            assert isinstance(rows, list)
            speeds = ", ".join(
                f"{r['value_v']:+g} V {r['speed_x0_mm_s']['mean']:.2f}" for r in rows
            )
            print(
                f"sim bench: reduced DC sweep -3..+3 V x {args.trials} trials, {controller:8s}: "
                f"{wall:6.1f} s wall, {cpu:6.1f} s CPU "
                f"(target <= {targets.get(controller, 0):.0f} s); "
                f"speed at x=0 mm/s: {speeds}"
            )
        if args.executor_trials > 0:
            _executors(args.executor_trials, Path(tmp))


if __name__ == "__main__":
    raise SystemExit(main())
