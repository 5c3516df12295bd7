"""`python -m meeso_sim.bench` (run by `make bench`): wall time of the full DC sweep
(-3...+3 V in 1 V steps, 30 trials) with the ideal controller and with the firmware in the
loop. Figures are printed, not asserted (targets: <= 30 s and <= 3 min on 2 cores)."""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from .experiments import sweep


def _one(controller: str, trials: int, out: Path) -> tuple[float, dict[str, object]]:
    t0 = time.perf_counter()
    res = sweep("dc", None, None, trials, controller, out / controller, progress=False)
    return time.perf_counter() - t0, res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--controllers", default="ideal,firmware")
    args = ap.parse_args(argv)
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
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
