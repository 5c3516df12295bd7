"""`python -m meeso_sim.calibration_scan_3d --out docs/img`: the 3D model's calibration.

Same rule as the reduced model (docs/simulation.md §3): only the constant-voltage results
(Fig. 4a, medium `paper`: +32 % at +3 V, -57 % at -3 V at x = 0, monotone) and the
experiment's ~2 mm step per turn with the IPMC off (medium `rig`) may choose a parameter.

- medium paper: the actuator height h (the field strength at the robot) against the +-3 V
  effects and the 0 V step;
- medium rig: the tether's lumped drag against the 0 V step (the water drag is MuJoCo's
  inertia-box model with water's density and viscosity, not a free parameter);
- the time step: the speed (0 V) on a ladder of steps, the same trials at each (paired).

Prints the tables and writes calibration_scan_3d.png.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from .batch import run_batch
from .controllers import LawSpec
from .metrics import mean_ci95, speed_at_x0
from .params import DEFAULT, SimParams

HEIGHTS_M = (0.20, 0.21, 0.22, 0.23, 0.24, 0.26)
TETHER_N_S_M = (0.0, 0.05, 0.1, 0.2, 0.4)


def _speeds(
    p: SimParams,
    volts: tuple[float, ...],
    trials: int,
    medium: str,
    dur: float = 10.0,
    seed: int = 1,
) -> list[dict[str, float | int | None]]:
    laws = [LawSpec("dc", dc_voltage_v=v) for v in volts]
    res = run_batch(
        laws,
        trials,
        "ideal",
        params=p,
        duration_s=dur,
        stop_x_mm=None,
        model="3d",
        medium=medium,
        seed=seed,
    )
    return [mean_ci95(speed_at_x0(res.gait.t_s, res.gait.x_mm[s])) for s in res.slices]


def _mean(r: dict[str, float | int | None]) -> tuple[float, float, int]:
    """(mean, ci95, n) with NaN for what could not be computed (e.g. every trial unstable)."""
    nan = float("nan")
    m, ci = r["mean"], r["ci95"]
    return (nan if m is None else float(m), nan if ci is None else float(ci), int(r["n"] or 0))


def scan_height(trials: int, p: SimParams = DEFAULT) -> list[dict[str, Any]]:
    rows = []
    for h in HEIGHTS_M:
        q = dc.replace(p, actuator=dc.replace(p.actuator, height_m=h))
        m3, z0, p3 = (_mean(r) for r in _speeds(q, (-3.0, 0.0, 3.0), trials, "paper"))
        rows.append(
            {
                "height_m": h,
                "step_mm": z0[0],
                "step_ci95": z0[1],
                "trials_used": [m3[2], z0[2], p3[2]],
                "minus3_pct": 100 * (m3[0] / z0[0] - 1),
                "plus3_pct": 100 * (p3[0] / z0[0] - 1),
            }
        )
        print(_fmt_h(rows[-1]), flush=True)
    return rows


def scan_tether(trials: int, p: SimParams = DEFAULT) -> list[dict[str, Any]]:
    rows = []
    for c in TETHER_N_S_M:
        q = dc.replace(p, model3d=dc.replace(p.model3d, tether_drag_n_s_m=c))
        (z0,) = _speeds(q, (0.0,), trials, "rig")
        rows.append({"tether_n_s_m": c, "step_mm": z0["mean"], "step_ci95": z0["ci95"]})
        print(
            f" tether {c:5.2f} N·s/m | step {z0['mean']:.2f} ± {z0['ci95']:.2f} mm/turn", flush=True
        )
    return rows


def paired_change(coarse: np.ndarray, fine: np.ndarray) -> tuple[float, float, int]:
    """What halving the step does to the mean speed, mean(fine)/mean(coarse) - 1, and its
    standard error from the per-trial differences (the same trials at both steps:
    common random numbers, so the trial-to-trial spread cancels), over the trials finite in
    both. Returns (change, se, n)."""
    ok = np.isfinite(coarse) & np.isfinite(fine)
    c, f = coarse[ok], fine[ok]
    if len(c) < 2:
        return float("nan"), float("nan"), len(c)
    diff = f - c
    se = float(diff.std(ddof=1) / np.sqrt(len(c)) / c.mean())
    return float(f.mean() / c.mean() - 1.0), se, len(c)


def convergence(
    trials: int,
    seed: int = 1,
    dts_s: tuple[float, ...] = (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4),
    duration_s: float = 8.0,
    p: SimParams = DEFAULT,
) -> list[dict[str, Any]]:
    """The time-step ladder, 0 V, medium paper: the same trials (seed, pose errors, start
    positions, friction draws) at every step, two metrics per trial: the speed at x = 0 (the
    sweeps' metric, three turns) and the mean speed from t = 1 s to the end (more turns, less
    turn-to-turn noise). Each row after the first has the paired change against the next
    finer step."""
    rows: list[dict[str, Any]] = []
    prev: tuple[np.ndarray, np.ndarray] | None = None
    for dt in dts_s:
        q = dc.replace(p, model3d=dc.replace(p.model3d, dt_s=dt))
        c0 = time.process_time()
        res = run_batch(
            [LawSpec("off")],
            trials,
            "ideal",
            params=q,
            duration_s=duration_s,
            stop_x_mm=None,
            model="3d",
            medium="paper",
            seed=seed,
        )
        t, x = res.gait.t_s, res.gait.x_mm
        v0 = speed_at_x0(t, x)
        i1 = int(np.searchsorted(t, 1.0))
        vl = (x[:, -1] - x[:, i1]) / (t[-1] - t[i1])
        row: dict[str, Any] = {
            "dt_s": dt,
            "speed_x0": mean_ci95(v0),
            "speed_long": mean_ci95(vl),
            # a 3D batch (Gait3dResult) counts the trials MuJoCo had to reset
            "unstable": int(np.sum(getattr(res.gait, "unstable", 0))),
            "cpu_s": time.process_time() - c0,
        }
        msg = (
            f" dt {dt * 1e3:5.3g} ms | speed at x=0 {np.nanmean(v0):.3f} mm/s | "
            f"mean speed 1-{duration_s:g} s {np.nanmean(vl):.3f} mm/s | unstable {row['unstable']}"
        )
        if prev is not None:
            # the previous (coarser) step against this one: halving the step
            for key, a, b in (("x0", prev[0], v0), ("long", prev[1], vl)):
                ch, se, n = paired_change(a, b)
                rows[-1][f"halving_{key}"] = {"change": ch, "se": se, "n": n}
            h0, hl = rows[-1]["halving_x0"], rows[-1]["halving_long"]
            msg += (
                f"\n   halving {rows[-1]['dt_s'] * 1e3:g} -> {dt * 1e3:g} ms changes the speed by "
                f"{100 * h0['change']:+.1f} % (paired SE {100 * h0['se']:.1f} %) at x=0, "
                f"{100 * hl['change']:+.1f} % (paired SE {100 * hl['se']:.1f} %) "
                f"over 1-{duration_s:g} s"
            )
        rows.append(row)
        prev = (v0, vl)
        print(msg, flush=True)
    return rows


def _fmt_h(r: dict[str, Any]) -> str:
    return (
        f" h {r['height_m'] * 100:4.0f} cm | step {r['step_mm']:.2f} ± {r['step_ci95']:.2f}"
        f" mm/turn | -3 V {r['minus3_pct']:+.0f} % | +3 V {r['plus3_pct']:+.0f} %"
        f" | trials used {r['trials_used']}"
    )


def plot(hrows: list[dict[str, Any]], trows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(11.0, 3.2), dpi=100)
    h = [r["height_m"] * 100 for r in hrows]
    a1.errorbar(h, [r["step_mm"] for r in hrows], [r["step_ci95"] for r in hrows], fmt="o-k")
    a1.set_xlabel("actuator height h (cm)")
    a1.set_ylabel("step at x=0, 0 V (mm/turn)")
    a1.set_title("medium paper", fontsize=9)
    a2.plot(h, [r["plus3_pct"] for r in hrows], "o-r", label="+3 V")
    a2.plot(h, [r["minus3_pct"] for r in hrows], "o-b", label="-3 V")
    a2.axhline(32, color="r", ls="--", lw=0.8, label="paper +32 %")
    a2.axhline(-57, color="b", ls="--", lw=0.8, label="paper -57 %")
    a2.axhspan(15, 60, color="r", alpha=0.07)
    a2.axhspan(-80, -30, color="b", alpha=0.07)
    a2.set_xlabel("actuator height h (cm)")
    a2.set_ylabel("speed change at x=0 vs 0 V (%)")
    a2.set_title("medium paper", fontsize=9)
    a2.legend(fontsize=7)
    c = [r["tether_n_s_m"] for r in trows]
    a3.errorbar(c, [r["step_mm"] for r in trows], [r["step_ci95"] for r in trows], fmt="o-k")
    a3.axhspan(1, 4, color="g", alpha=0.1, label="issue band 1-4 mm")
    a3.axhline(2.0, color="g", ls="--", label="rig ~2 mm")
    a3.set_xlabel("tether drag (N·s/m)")
    a3.set_ylabel("step at x=0, 0 V (mm/turn)")
    a3.set_title("medium rig", fontsize=9)
    a3.legend(fontsize=7)
    for ax in (a1, a2):
        ax.axvline(DEFAULT.actuator.height_m * 100, color="0.5", lw=0.8)
    a3.axvline(DEFAULT.model3d.tether_drag_n_s_m, color="0.5", lw=0.8)
    for ax in (a1, a2, a3):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=Path("."))
    ap.add_argument("--trials", type=int, default=12)
    ap.add_argument("--convergence-trials", type=int, default=30)
    ap.add_argument("--convergence-seed", type=int, default=1)
    ap.add_argument("--convergence-dts-ms", default="4,2,1,0.5,0.25")
    ap.add_argument("--convergence-duration", type=float, default=8.0)
    ap.add_argument("--skip", default="", help="comma list of: height,tether,convergence")
    args = ap.parse_args(argv)
    skip = set(args.skip.split(","))
    args.out.mkdir(parents=True, exist_ok=True)
    out: dict[str, Any] = {}
    if "convergence" not in skip:
        print("time-step convergence (medium paper, 0 V):")
        dts = tuple(float(v) * 1e-3 for v in args.convergence_dts_ms.split(","))
        out["convergence"] = convergence(
            args.convergence_trials, args.convergence_seed, dts, args.convergence_duration
        )
    hrows = trows = []
    if "height" not in skip:
        print("actuator height (medium paper):")
        hrows = out["height"] = scan_height(args.trials)
    if "tether" not in skip:
        print("tether drag (medium rig, 0 V):")
        trows = out["tether"] = scan_tether(args.trials)
    (args.out / "calibration_scan_3d.json").write_text(json.dumps(out, indent=2))
    if hrows and trows:
        plot(hrows, trows, args.out / "calibration_scan_3d.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
