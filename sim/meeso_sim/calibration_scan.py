"""`python -m meeso_sim.calibration_scan --out docs/img`: the reduced model's calibration scan.

Same rule as the 3D model (docs/simulation.md §3): only the constant-voltage results (Fig. 4a,
medium `paper`: +32 % at +3 V, -57 % at -3 V at x = 0, monotone) and the experiment's ~2 mm
step per turn with the IPMC off (medium `rig`) may choose a parameter.

- medium paper: the actuator height h (shared with the 3D model, which sets it) against the
  +-3 V effects, to show where the reduced model alone would put it;
- medium rig: the reduced model's own tether drag against the 0 V step.

Prints both tables and writes calibration_scan.png.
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

HEIGHTS_M = (0.18, 0.20, 0.22, 0.24, 0.26)
TETHER_N_S_M = (0.1, 0.2, 0.25, 0.3, 0.5)
DURATION_S = 15.0


def _speeds(p: SimParams, volts: tuple[float, ...], trials: int, medium: str) -> list[float]:
    laws = [LawSpec("dc", dc_voltage_v=v) for v in volts]
    res = run_batch(
        laws, trials, "ideal", params=p, duration_s=DURATION_S, stop_x_mm=None, medium=medium
    )
    g = res.gait
    return [float(np.nanmean(speed_at_x0(g.t_s, g.x_mm[s]))) for s in res.slices]


def scan_height(trials: int, params: SimParams = DEFAULT) -> list[dict[str, float]]:
    rows = []
    for h in HEIGHTS_M:
        p = dc.replace(params, actuator=dc.replace(params.actuator, height_m=h))
        m3, z, p3 = _speeds(p, (-3.0, 0.0, 3.0), trials, "paper")
        rows.append(
            {
                "height_m": h,
                "step_mm": z,
                "minus3_pct": 100 * (m3 / z - 1),
                "plus3_pct": 100 * (p3 / z - 1),
            }
        )
    return rows


def scan_tether(trials: int, params: SimParams = DEFAULT) -> list[dict[str, float]]:
    rows = []
    for c in TETHER_N_S_M:
        p = dc.replace(params, friction=dc.replace(params.friction, tether_drag_n_s_m=c))
        (z,) = _speeds(p, (0.0,), trials, "rig")
        rows.append({"tether_n_s_m": c, "step_mm": z})
    return rows


def plot(heights: list[dict[str, float]], tethers: list[dict[str, float]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.0, 3.2), dpi=100)
    h = [r["height_m"] * 100 for r in heights]
    a1.plot(h, [r["plus3_pct"] for r in heights], "o-r", label="+3 V")
    a1.plot(h, [r["minus3_pct"] for r in heights], "o-b", label="-3 V")
    a1.axhline(32, color="r", ls="--", lw=0.8)
    a1.axhline(-57, color="b", ls="--", lw=0.8)
    a1.axvline(DEFAULT.actuator.height_m * 100, color="0.5", lw=0.8)
    a1.set_xlabel("actuator height h (cm)")
    a1.set_ylabel("speed change at x=0 vs 0 V (%)")
    a1.set_title("medium paper", fontsize=9)
    a1.legend(fontsize=7)
    c = [r["tether_n_s_m"] for r in tethers]
    a2.plot(c, [r["step_mm"] for r in tethers], "o-k")
    a2.axhspan(1, 4, color="g", alpha=0.1, label="issue band 1-4 mm")
    a2.axhline(2.0, color="g", ls="--", label="paper ~2 mm")
    a2.axvline(DEFAULT.friction.tether_drag_n_s_m, color="0.5", lw=0.8)
    a2.set_xlabel("tether drag on the rear foot (N s/m)")
    a2.set_ylabel("step at x=0, IPMC off (mm/turn)")
    a2.set_title("medium rig", fontsize=9)
    a2.legend(fontsize=7)
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=Path("."))
    ap.add_argument("--trials", type=int, default=16)
    args = ap.parse_args(argv)
    heights = scan_height(args.trials)
    print(" medium paper: h (cm) | step (mm/turn) | -3 V (%) | +3 V (%)")
    for r in heights:
        print(
            f" {r['height_m'] * 100:6.1f} | {r['step_mm']:14.2f} | {r['minus3_pct']:8.0f} |"
            f" {r['plus3_pct']:8.0f}"
        )
    tethers = scan_tether(args.trials)
    print(" medium rig: tether (N s/m) | step at 0 V (mm/turn)")
    for r in tethers:
        print(f" {r['tether_n_s_m']:6.2f} | {r['step_mm']:6.2f}")
    args.out.mkdir(parents=True, exist_ok=True)
    plot(heights, tethers, args.out / "calibration_scan.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
