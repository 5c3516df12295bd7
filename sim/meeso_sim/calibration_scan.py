"""`python -m meeso_sim.calibration_scan --out docs/img`: the calibration of docs/simulation.md.

Scans the actuator height (the field strength at the robot, the one free scale) and reports,
for each, the no-actuation step per turn and the speed change at +-3 V DC relative to 0 V:
the only targets the calibration may use (the paper's constant-voltage results and step
sizes). Writes calibration_scan.png and prints the table.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
from pathlib import Path

import numpy as np

from .batch import run_batch
from .controllers import LawSpec
from .metrics import speed_at_x0
from .params import DEFAULT, SimParams

HEIGHTS_M = (0.19, 0.20, 0.21, 0.22, 0.23, 0.24)


def scan(
    heights: tuple[float, ...], trials: int, params: SimParams = DEFAULT
) -> list[dict[str, float]]:
    rows = []
    laws = [LawSpec("dc", dc_voltage_v=v) for v in (-3.0, 0.0, 3.0)]
    for h in heights:
        p = dc.replace(params, actuator=dc.replace(params.actuator, height_m=h))
        res = run_batch(laws, trials, "ideal", params=p, duration_s=12.0, stop_x_mm=None)
        sp = [np.nanmean(speed_at_x0(res.gait.t_s, res.gait.x_mm[s])) for s in res.slices]
        rows.append(
            {
                "height_m": h,
                "step_mm": float(sp[1]),
                "minus3_pct": float(100 * (sp[0] / sp[1] - 1)),
                "plus3_pct": float(100 * (sp[2] / sp[1] - 1)),
            }
        )
    return rows


def plot(rows: list[dict[str, float]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = [r["height_m"] * 100 for r in rows]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.0, 3.2), dpi=100)
    a1.plot(h, [r["step_mm"] for r in rows], "o-k")
    a1.axhspan(1, 4, color="g", alpha=0.1, label="issue band 1-4 mm")
    a1.axhline(2.0, color="g", ls="--", label="paper ~2 mm")
    a1.set_xlabel("actuator height h (cm)")
    a1.set_ylabel("step at x=0, IPMC off (mm/turn)")
    a1.legend(fontsize=7)
    a2.plot(h, [r["plus3_pct"] for r in rows], "o-r", label="+3 V")
    a2.plot(h, [r["minus3_pct"] for r in rows], "o-b", label="-3 V")
    a2.axhline(32, color="r", ls="--", lw=0.8)
    a2.axhline(-57, color="b", ls="--", lw=0.8)
    a2.axhspan(15, 60, color="r", alpha=0.07)
    a2.axhspan(-80, -30, color="b", alpha=0.07)
    a2.set_xlabel("actuator height h (cm)")
    a2.set_ylabel("speed change at x=0 vs 0 V (%)")
    a2.legend(fontsize=7)
    for ax in (a1, a2):
        ax.axvline(DEFAULT.actuator.height_m * 100, color="0.5", lw=0.8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=Path("."))
    ap.add_argument("--trials", type=int, default=12)
    args = ap.parse_args(argv)
    rows = scan(HEIGHTS_M, args.trials)
    print(" h (cm) | step (mm/turn) | -3 V (%) | +3 V (%)")
    for r in rows:
        print(
            f" {r['height_m'] * 100:6.1f} | {r['step_mm']:14.2f} | {r['minus3_pct']:8.0f} |"
            f" {r['plus3_pct']:8.0f}"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    plot(rows, args.out / "calibration_scan.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
