"""`python -m meeso_sim.bench` (run by `make bench`): wall time of the full DC sweep
(-3...+3 V in 1 V steps, 30 trials) with the ideal controller and with the firmware in the
loop, then the same ideal sweep on each executor (this process, local processes, a
two-worker Dask LocalCluster on 127.0.0.1) with wall and CPU time and the speed-up.
Figures are printed, not asserted (targets: <= 30 s and <= 3 min on 2 cores)."""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from .executor import DaskExecutor, Executor, LocalExecutor, cpu_seconds, local_cluster
from .experiments import sweep


def _one(controller: str, trials: int, out: Path) -> tuple[float, dict[str, object]]:
    t0 = time.perf_counter()
    res = sweep("dc", None, None, trials, controller, out / controller, progress=False)
    return time.perf_counter() - t0, res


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
    ap.add_argument("--executor-trials", type=int, default=30, help="0: skip the executor part")
    args = ap.parse_args(argv)
    targets = {"ideal": 30.0, "firmware": 180.0}
    with tempfile.TemporaryDirectory(prefix="meeso-sim-bench-") as tmp:
        for controller in filter(None, args.controllers.split(",")):
            try:
                wall, res = _one(controller, args.trials, Path(tmp))
            except RuntimeError as exc:
                print(f"sim bench: DC sweep, {controller}: skipped ({exc})")
                continue
            rows = res["scenarios"]
            assert isinstance(rows, list)
            speeds = ", ".join(
                f"{r['value_v']:+g} V {r['speed_x0_mm_s']['mean']:.2f}" for r in rows
            )
            print(
                f"sim bench: DC sweep -3..+3 V x {args.trials} trials, {controller:8s}: "
                f"{wall:6.1f} s wall (target <= {targets.get(controller, 0):.0f} s); "
                f"speed at x=0 mm/s: {speeds}"
            )
        if args.executor_trials > 0:
            _executors(args.executor_trials, Path(tmp))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
