"""Figures laid out like the paper's Fig. 4: speed against distance travelled, with the
95 % CI of each distance bin's mean as a band (results.json holds both)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from meeso.notebook_figures import legend_outside, save


class Curve(Protocol):
    """What a figure needs of one scenario (experiments.ScenarioSpec has it). Figures
    draw results and import nothing of the experiments that make them."""

    @property
    def scheme(self) -> str: ...

    @property
    def value_v(self) -> float: ...

    @property
    def phase_deg(self) -> float | None: ...

    @property
    def label(self) -> str: ...


SCHEME_TITLES = {
    "dc": "constant voltage (DC law)",
    "sine": "sine law, Eq. 10",
    "square": "square law, Eq. 11",
}


def _none_nan(values: Sequence[float | None]) -> list[float]:
    return [float("nan") if v is None else float(v) for v in values]


def sweep_title(results: dict[str, Any], specs: Sequence[Curve]) -> str:
    # sine/square sweeps carry a DC 0 V reference first: the sweep's scheme is the other one
    scheme = next((s.scheme for s in specs if s.scheme != "dc"), "dc")
    trials = results["scenarios"][0]["trials"] if results.get("scenarios") else "?"
    if scheme == "dc":
        vs = sorted({s.value_v for s in specs})
        what = f"V = {', '.join(f'{v:g}' for v in vs)} V"
    else:
        phases = sorted({s.phase_deg for s in specs if s.phase_deg is not None})
        amp = max((s.value_v for s in specs if s.scheme == scheme), default=3.0)
        what = f"amplitude {amp:g} V, φ = {', '.join(f'{p:g}' for p in phases)} deg"
    model = (
        f"3D MuJoCo model, medium {results.get('medium', '?')}\n"
        if results.get("model") == "3d"
        else ""
    )
    return (
        f"Fig. 4-style: {SCHEME_TITLES.get(scheme, scheme)}, {what}\n"
        f"{model}{trials} trials per curve, {results['controller']} controller, "
        f"{float(results.get('duration_s', 0)):.0f} s simulated; bands: 95 % CI of the mean"
    )


def plot_sweep(results: dict[str, Any], specs: Sequence[Curve], path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(8.4, 4.4), dpi=100, layout="constrained")
    cmap = plt.get_cmap("coolwarm")
    values = [s.value_v for s in specs if s.scheme == "dc"]
    vmax = max((abs(v) for v in values), default=3.0) or 3.0
    for i, (spec, row) in enumerate(zip(specs, results["scenarios"], strict=True)):
        prof = row["speed_profile"]
        xs = prof["x_mm"]
        ys = _none_nan(prof["mean_mm_s"])
        reference = spec.scheme == "dc" and spec.value_v == 0.0
        if reference:
            style: dict[str, Any] = {"color": "k", "ls": "--", "lw": 2.0}
        elif spec.scheme == "dc":
            style = {"color": cmap(0.5 + 0.5 * spec.value_v / vmax), "lw": 1.5}
        else:
            style = {"color": f"C{i}", "lw": 1.5, "marker": "o", "ms": 3}
        (line,) = ax.plot(xs, ys, label=spec.label + (" (reference)" if reference else ""), **style)
        ci = _none_nan(prof.get("ci95_mm_s") or [None] * len(xs))
        lo = [y - c for y, c in zip(ys, ci, strict=True)]
        hi = [y + c for y, c in zip(ys, ci, strict=True)]
        ax.fill_between(xs, lo, hi, color=line.get_color(), alpha=0.15, lw=0)
    ax.set_xlabel("distance travelled x (mm)")
    ax.set_ylabel("speed (mm/s)")
    ax.set_xlim(0, 60)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    legend_outside(ax, fontsize=8)
    ax.set_title(sweep_title(results, specs), fontsize=9)
    path = Path(path)
    save(fig, path, dpi=100)
    return path
