"""`python -m meeso_sim.bench` (run by `make bench`): wall time of the full DC sweep
(-3...+3 V in 1 V steps, 30 trials) with the ideal controller and with the firmware in the
loop. Figures are printed, not asserted (targets: <= 30 s and <= 3 min on 2 cores).

The 3D model (--models 3d): its real-time factor per core (one thread, simulated trial
seconds per CPU second) and the full DC sweep (7 x 30 trials x 60 s simulated, no early stop,
ideal controller, all threads) wall and CPU time (target <= 10 min on 2 cores)."""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from .experiments import sweep


def _one(controller: str, trials: int, out: Path) -> tuple[float, dict[str, object]]:
    t0 = time.perf_counter()
    res = sweep("dc", None, None, trials, controller, out / controller, progress=False)
    return time.perf_counter() - t0, res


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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--controllers", default="ideal,firmware")
    ap.add_argument("--models", default="reduced,3d")
    args = ap.parse_args(argv)
    models = args.models.split(",")
    if "reduced" in models:
        bench_reduced(args)
    if "3d" in models:
        bench_3d(args.trials)
    return 0


def bench_reduced(args: argparse.Namespace) -> None:
    targets = {"ideal": 30.0, "firmware": 180.0}
    with tempfile.TemporaryDirectory(prefix="meeso-sim-bench-") as tmp:
        for controller in args.controllers.split(","):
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


if __name__ == "__main__":
    raise SystemExit(main())
