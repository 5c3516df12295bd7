"""`python -m meeso_sim.pulse_response --out DIR`: where in the turn does a voltage help?

A +3 V pulse of the IPMC, 90° of magnet angle wide (0 V elsewhere), is placed at eight
centres around the turn, and each model's speed at x = 0 is compared with its own 0 V run on
the same trials (paired). The gain against the pulse's centre is the model's response to the
voltage over the gait cycle: a law designer's map, and the sharpest check of the reduced model
against the 3D one (docs/simulation.md §9). The pulses are TABLE laws, so the firmware can run
them too. Writes DIR/pulse_response.json and DIR/pulse_response.png, prints a table.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from .batch import run_batch
from .controllers import LawSpec
from .metrics import mean_ci95, speed_at_x0
from .params import DEFAULT, SimParams

CENTRES_DEG = tuple(float(c) for c in range(0, 360, 45))
TABLE_POINTS = 48  # 7.5° a point: a 90° pulse is 12 points


def pulse_law(
    centre_deg: float, width_deg: float = 90.0, amplitude_v: float = 3.0, points: int = TABLE_POINTS
) -> LawSpec:
    """amplitude_v for width_deg of magnet angle centred on centre_deg, 0 V elsewhere.

    The table holds the pulse on its first n = width/step points; the law's linear
    interpolation ramps over one step at each edge, so the pulse is at half height exactly
    width_deg wide, centred (n - 1)·step/2 into the table. The law's phase (V = table(theta +
    phase)) moves that centre to centre_deg."""
    step = 360.0 / points
    n_on = round(width_deg / step)
    if not 1 <= n_on < points:
        raise ValueError(f"a {width_deg:g}° pulse needs 1 to {points - 1} of {points} points")
    table = tuple(round(amplitude_v * 1000) if i < n_on else 0 for i in range(points))
    phase = ((n_on - 1) * step / 2.0 - centre_deg) % 360.0
    return LawSpec("table", table_mv=table, phase_deg=phase)


def response(
    model: str,
    trials: int,
    *,
    params: SimParams = DEFAULT,
    duration_s: float = 8.0,
    medium: str = "paper",
    amplitude_v: float = 3.0,
) -> dict[str, Any]:
    """Speed gain (% of the 0 V speed at x = 0) of each pulse, mean and 95 % CI over the
    paired trials."""
    laws = [LawSpec("dc", dc_voltage_v=0.0)] + [
        pulse_law(c, amplitude_v=amplitude_v) for c in CENTRES_DEG
    ]
    res = run_batch(
        laws,
        trials,
        "ideal",
        params=params,
        duration_s=duration_s,
        stop_x_mm=None,
        model=model,
        medium=medium,
    )
    g = res.gait
    speeds = [speed_at_x0(g.t_s, g.x_mm[sl]) for sl in res.slices]
    base = float(np.nanmean(speeds[0]))
    gains = {
        f"{c:g}": mean_ci95(100.0 * (s - speeds[0]) / base)
        for c, s in zip(CENTRES_DEG, speeds[1:], strict=True)
    }
    return {"speed_0v_mm_s": mean_ci95(speeds[0]), "gain_pct": gains, "trials": trials}


def figure(results: dict[str, dict[str, Any]], path: Path, amplitude_v: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.0), dpi=100, layout="constrained")
    styles = {"3d": ("k", "o", "3D"), "reduced": ("tab:orange", "s", "reduced")}
    for model, r in results.items():
        colour, marker, name = styles.get(model, ("tab:blue", "^", model))
        mean = [r["gain_pct"][f"{c:g}"]["mean"] for c in CENTRES_DEG]
        ci = [r["gain_pct"][f"{c:g}"]["ci95"] or 0.0 for c in CENTRES_DEG]
        ax.errorbar(
            CENTRES_DEG,
            mean,
            yerr=ci,
            color=colour,
            marker=marker,
            capsize=3,
            label=f"{name} ({r['trials']} trials, 0 V: {r['speed_0v_mm_s']['mean']:.2f} mm/s)",
        )
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xticks(CENTRES_DEG)
    ax.set_xlabel("centre of the 90° pulse: magnet angle θ (deg)")
    ax.set_ylabel("speed at x = 0 vs 0 V (%)")
    ax.set_title(f"Gain from a {amplitude_v:+g} V pulse of the IPMC, medium paper (± 95 % CI)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.savefig(path)
    plt.close(fig)


def table(results: dict[str, dict[str, Any]]) -> str:
    head = " | ".join(f"{c:g}°" for c in CENTRES_DEG)
    lines = [f"| model | {head} |", "|---|" + "---|" * len(CENTRES_DEG)]
    for model, r in results.items():
        cells = []
        for c in CENTRES_DEG:
            st = r["gain_pct"][f"{c:g}"]
            cells.append("n/a" if st["mean"] is None else f"{st['mean']:+.0f} ± {st['ci95']:.0f}")
        lines.append(f"| {model} | {' | '.join(cells)} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--models", default="reduced,3d", help="comma-separated: reduced, 3d")
    ap.add_argument("--duration", type=float, default=8.0, help="simulated s per trial")
    ap.add_argument("--amplitude", type=float, default=3.0, help="pulse voltage (V)")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    results = {
        m: response(m, args.trials, duration_s=args.duration, amplitude_v=args.amplitude)
        for m in args.models.split(",")
    }
    (args.out / "pulse_response.json").write_text(json.dumps(results, indent=2))
    figure(results, args.out / "pulse_response.png", args.amplitude)
    print(table(results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
