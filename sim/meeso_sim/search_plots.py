"""The law search's figures: convergence, the best law against the baselines, Pareto front."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from meeso.table_law import table_volts

from .controllers import LawSpec, ideal_volts
from .search_result import SearchResult

_OBJ_LABEL = {
    "speed_x0": "speed at x = 0 (mm/s, mean of trials)",
    "time_to_60mm": "time from x = 0 to 60 mm (s, mean of trials)",
}


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def plot_convergence(res: SearchResult, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    n = np.arange(len(res.evaluations))
    fit = np.array([e.score.fitness for e in res.evaluations])
    ax.plot(n, fit, ".", color="0.6", ms=4, label="each evaluation")
    ax.plot(n, np.minimum.accumulate(fit), "-", color="k", lw=2, label="best so far")
    for k, b in enumerate(res.baselines):
        if b.name.startswith("DC") or k == 1 + _best_square(res):
            ax.axhline(b.score.fitness, ls="--", lw=1, color=f"C{k}", label=b.name)
    ax.set_xlabel("evaluation")
    ax.set_ylabel("fitness (CMA-ES minimises)")
    w = f", energy weight {res.energy_weight:g} per mJ/rev" if res.energy_weight else ""
    ax.set_title(f"law search: {res.objective}{w}, {res.trials} trials per evaluation")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def _best_square(res: SearchResult) -> int:
    """Index (among the square baselines) of the best one."""
    squares = [b for b in res.baselines if b.name.startswith("square")]
    return int(np.argmin([b.score.fitness for b in squares]))


def plot_best_law(res: SearchResult, path: Path, laws: Sequence[tuple[str, LawSpec]]) -> Path:
    """The best law against the baselines (`laws`, in res.baselines' order)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    deg = np.linspace(0.0, 360.0, 721)
    th = np.deg2rad(deg)
    best = res.best
    assert best.table_mv is not None
    ax.plot(deg, table_volts(best.table_mv, th, 0.0), color="k", lw=2.2, label="best law")
    pts = np.arange(len(best.table_mv)) * 360.0 / len(best.table_mv)
    ax.plot(pts, np.asarray(best.table_mv) / 1000.0, ".", color="k", ms=4)
    k_sq = 1 + _best_square(res)
    for k in (0, k_sq):
        name, law = laws[k]
        v = ideal_volts(law, th, np.zeros_like(th), 0.0)
        ax.plot(deg, v, "--", lw=1.4, color=f"C{k}", label=name)
    ax.set_xlabel("magnet angle θ (deg; the law's phase is 0)")
    ax.set_ylabel("IPMC voltage (V)")
    ax.set_xlim(0, 360)
    ax.set_xticks(np.arange(0, 361, 45))
    ax.set_ylim(-3.3, 3.3)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"best of {len(res.evaluations)} laws ({best.score.brief().split(',')[0]})")
    return _save(fig, path)


def plot_pareto(res: SearchResult, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    e = np.array([x.score.energy_mj_per_rev for x in res.evaluations])
    o = np.array([x.score.objective for x in res.evaluations])
    act = np.array([x.score.active_s_per_rev for x in res.evaluations])
    pts = ax.scatter(e, o, c=act, s=10, cmap="viridis", vmin=0.0, vmax=1.0, label="search points")
    fig.colorbar(pts, ax=ax, label="time above 1 V (s per revolution)")
    front = res.pareto()
    ax.plot(
        [x.score.energy_mj_per_rev for x in front],
        [x.score.objective for x in front],
        "-o",
        color="k",
        ms=6,
        mfc="none",
        lw=1.5,
        zorder=5,
        label=f"Pareto front, {len(front)} point{'s' if len(front) != 1 else ''}",
    )
    b = res.best
    ax.plot(
        b.score.energy_mj_per_rev,
        b.score.objective,
        "*",
        color="crimson",
        ms=12,
        zorder=6,
        label="best law",
    )
    for k, b in enumerate(res.baselines):
        ax.plot(b.score.energy_mj_per_rev, b.score.objective, "s", color=f"C{k}", label=b.name)
    ax.set_xlabel("IPMC electrical energy (mJ per revolution)")
    ax.set_ylabel(_OBJ_LABEL[res.objective])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("speed against IPMC energy" if res.objective == "speed_x0" else "time vs energy")
    return _save(fig, path)
