"""`python -m meeso_sim.cross_check --out DIR`: the reduced model against the 3D model.

The same scenarios through both models, trials paired (same seeds, actuator pose errors,
start positions and foot friction draws): the DC sweep and the sine and square laws at four
phases (medium paper, Fig. 4 is the paper's simulation), and Table 1's three methods (medium
rig, the experiment's; ideal controller, the DELAY law on the true sensor signal). Prints a
markdown table of docs/simulation.md §9, the two models' order of the eight periodic laws pair
by pair (paired differences, ranking.py), and writes DIR/cross_check.json and
DIR/cross_check_gait.png (both models' foot pitches and positions over two turns).

The 3D runs are the expensive part: --trials-3d and --duration-3d keep them small on a busy
machine (the table says what was run).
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
from .metrics import crossing_times, mean_ci95, speed_at_x0
from .params import DEFAULT, SimParams
from .ranking import compare, report

PHASES_DEG = (0.0, 90.0, 180.0, 270.0)
DC_V = (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)
DISTANCES_MM = (20.0, 40.0, 60.0)


def paper_laws() -> list[tuple[str, LawSpec]]:
    laws = [(f"dc {v:+g} V", LawSpec("dc", dc_voltage_v=v)) for v in DC_V]
    for scheme in ("sine", "square"):
        laws += [
            (f"{scheme} φ={p:g}°", LawSpec(scheme, amplitude_v=3.0, phase_deg=p))
            for p in PHASES_DEG
        ]
    return laws


TABLE1_LAWS = [
    ("No Act.", LawSpec("off")),
    ("DC Act.", LawSpec("dc", dc_voltage_v=3.0)),
    ("SQW Act.", LawSpec("delay", amplitude_v=3.0, delay_samples=250)),
]


def _run(
    model: str,
    laws: list[tuple[str, LawSpec]],
    trials: int,
    duration_s: float,
    medium: str,
    params: SimParams = DEFAULT,
) -> tuple[dict[str, Any], Any, list[slice], float]:
    c0 = time.process_time()
    res = run_batch(
        [law for _, law in laws],
        trials,
        "ideal",
        params=params,
        duration_s=duration_s,
        stop_x_mm=62.0,
        model=model,
        medium=medium,
    )
    cpu = time.process_time() - c0
    g = res.gait
    out: dict[str, Any] = {}
    for (name, _), sl in zip(laws, res.slices, strict=True):
        x = g.x_mm[sl]
        t0 = crossing_times(g.t_s, x, 0.0)
        v0 = speed_at_x0(g.t_s, x)
        out[name] = {
            "speed_x0_mm_s": mean_ci95(v0),
            # per trial (None: never crossed, or the trial was lost), for paired comparisons
            "speed_x0_trials_mm_s": [float(v) if np.isfinite(v) else None for v in v0],
            "time_to_mm": {
                f"{d:g}": mean_ci95(crossing_times(g.t_s, x, d) - t0) for d in DISTANCES_MM
            },
        }
    return out, g, res.slices, cpu


def _gait_figure(traces: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from meeso.notebook_figures import legend_outside

    fig, axes = plt.subplots(2, 3, figsize=(12.0, 5.6), dpi=100, sharex=True, layout="constrained")
    for col, (label, per_model) in enumerate(traces.items()):
        for model, (t, pr, pf, xr, xf) in per_model.items():
            ls = "-" if model == "3d" else "--"
            name = "3D" if model == "3d" else "reduced"
            a1, a2 = axes[0, col], axes[1, col]
            a1.plot(t, pr, "r" + ls, lw=1.2, label=f"rear foot, {name}")
            a1.plot(t, pf, "b" + ls, lw=1.2, label=f"front foot, {name}")
            a2.plot(t, xr - xr[0], "r" + ls, lw=1.2)
            a2.plot(t, xf - xf[0], "b" + ls, lw=1.2)
        axes[0, col].set_title(label, fontsize=9)
        axes[1, col].set_xlabel("time (s) = magnet turns")
    axes[0, 0].set_ylabel("foot pitch (rad)")
    axes[1, 0].set_ylabel("foot centre travel (mm)")
    legend_outside(axes[0, -1], fontsize=8)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    fig.suptitle(
        "Reduced (dashed) vs 3D (solid) model: foot pitches and travel, trial 1 of each "
        "(paired), medium paper, t = 3-5 s (the 4th and 5th turn)",
        fontsize=10,
    )
    fig.savefig(path)
    plt.close(fig)


TRACE_FROM_S, TRACE_S = 3.0, 2.0  # the trace figure's window: the 4th and 5th turn


def _window(g: Any, row: int, t_from: float) -> tuple[np.ndarray, ...]:
    k = (g.t_s >= t_from) & (g.t_s < t_from + TRACE_S)
    return (
        g.t_s[k],
        g.pitch_rear_rad[row, k],
        g.pitch_front_rad[row, k],
        g.x_rear_mm[row, k],
        g.x_front_mm[row, k],
    )


def _fmt(st: dict[str, Any], ref: float | None = None) -> str:
    if st["mean"] is None:
        return "n/a"
    txt = f"{st['mean']:.2f}"
    if ref:
        txt += f" ({100 * (st['mean'] / ref - 1):+.0f} %)"
    return txt


def _t(st: dict[str, Any]) -> str:
    return "not reached" if st["mean"] is None else f"{st['mean']:.1f} s"


def table(res: dict[str, dict[str, Any]], meta: dict[str, Any]) -> str:
    red, d3 = res["reduced"], res["3d"]
    lines = [
        f"reduced: {meta['reduced']}; 3D: {meta['3d']}",
        "",
        "| scenario (medium paper) | reduced mm/s (vs 0 V) | 3D mm/s (vs 0 V) |",
        "|---|---|---|",
    ]
    r0 = red["paper"]["dc +0 V"]["speed_x0_mm_s"]["mean"]
    d0 = d3["paper"]["dc +0 V"]["speed_x0_mm_s"]["mean"]
    for name, _ in paper_laws():
        a = _fmt(red["paper"][name]["speed_x0_mm_s"], None if name == "dc +0 V" else r0)
        b = _fmt(d3["paper"][name]["speed_x0_mm_s"], None if name == "dc +0 V" else d0)
        lines.append(f"| {name} | {a} | {b} |")
    lines += [
        "",
        "| Table 1 (medium rig), time to | reduced No / DC / SQW | 3D No / DC / SQW |",
        "|---|---|---|",
    ]
    for d in DISTANCES_MM:
        key = f"{d:g}"
        a = " / ".join(_t(red["rig"][m]["time_to_mm"][key]) for m, _ in TABLE1_LAWS)
        b = " / ".join(_t(d3["rig"][m]["time_to_mm"][key]) for m, _ in TABLE1_LAWS)
        lines.append(f"| {key} mm | {a} | {b} |")
    a = _fmt(red["rig"]["No Act."]["speed_x0_mm_s"])
    b = _fmt(d3["rig"]["No Act."]["speed_x0_mm_s"])
    lines.append(f"| step at x = 0, IPMC off (mm/turn) | {a} | {b} |")
    return "\n".join(lines)


def periodic_ranking(res: dict[str, dict[str, Any]]) -> str:
    """Both models' order of the eight periodic laws, pair by pair (ranking.py)."""
    names = [name for name, law in paper_laws() if law.mode != "dc"]

    def speeds(model: str) -> dict[str, np.ndarray]:
        rows = res[model]["paper"]
        return {k: np.array(rows[k]["speed_x0_trials_mm_s"], dtype=float) for k in names}

    return report(compare(speeds("3d"), speeds("reduced")))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--trials", type=int, default=30, help="reduced model trials")
    ap.add_argument("--trials-3d", type=int, default=30)
    ap.add_argument("--duration-3d", type=float, default=60.0)
    ap.add_argument(
        "--no-shape-friction",
        action="store_true",
        help="the reduced model with its shape from the energy alone (shape friction off)",
    )
    ap.add_argument(
        "--flat-floor",
        action="store_true",
        help="the reduced model on a flat floor, not the trough",
    )
    args = ap.parse_args(argv)
    params = DEFAULT
    if args.no_shape_friction:
        params = dc.replace(params, shape_friction=False)
    if args.flat_floor:
        params = dc.replace(params, trough=False)
    args.out.mkdir(parents=True, exist_ok=True)
    res: dict[str, dict[str, Any]] = {}
    meta: dict[str, str] = {}
    traces: dict[str, dict[str, Any]] = {"dc -3 V": {}, "dc +0 V": {}, "dc +3 V": {}}
    runs = {"reduced": (args.trials, 60.0), "3d": (args.trials_3d, args.duration_3d)}
    for model, (n, dur) in runs.items():
        paper, g, slices, cpu_p = _run(model, paper_laws(), n, dur, "paper", params)
        names = [name for name, _ in paper_laws()]
        for label in traces:
            row = slices[names.index(label)].start
            traces[label][model] = _window(g, row, TRACE_FROM_S)
        rig, _, _, cpu_r = _run(model, TABLE1_LAWS, n, dur, "rig", params)
        res[model] = {"paper": paper, "rig": rig}
        meta[model] = f"{n} trials x {dur:g} s, {cpu_p + cpu_r:.0f} s CPU"
        print(f"{model}: done ({meta[model]})", flush=True)
    (args.out / "cross_check.json").write_text(json.dumps({"meta": meta, "results": res}, indent=2))
    print(table(res, meta))
    print()
    print(periodic_ranking(res))
    short = [m for m, (_, dur) in runs.items() if dur < TRACE_FROM_S + TRACE_S]
    if short:
        print(
            f"\nno trace figure: it shows t = {TRACE_FROM_S:g}-{TRACE_FROM_S + TRACE_S:g} s of "
            f"each model, and {', '.join(short)} ran shorter (--duration-3d)"
        )
    else:
        _gait_figure(traces, args.out / "cross_check_gait.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
