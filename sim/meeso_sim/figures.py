"""Figures laid out like the paper's Fig. 4: speed against distance travelled."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


class Curve(Protocol):
    """What a figure needs of one scenario (experiments.ScenarioSpec has it). Figures
    draw results and import nothing of the experiments that make them."""

    @property
    def scheme(self) -> str: ...

    @property
    def value_v(self) -> float: ...

    @property
    def label(self) -> str: ...


def plot_sweep(results: dict[str, Any], specs: Sequence[Curve], path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    cmap = plt.get_cmap("coolwarm")
    values = [s.value_v for s in specs if s.scheme == "dc"]
    vmax = max((abs(v) for v in values), default=3.0) or 3.0
    for spec, row in zip(specs, results["scenarios"], strict=True):
        xs = row["speed_profile"]["x_mm"]
        ys = [float("nan") if v is None else v for v in row["speed_profile"]["mean_mm_s"]]
        reference = spec.scheme == "dc" and spec.value_v == 0.0
        if reference:
            style: dict[str, Any] = {"color": "k", "ls": "--", "lw": 2.0}
        elif spec.scheme == "dc":
            style = {"color": cmap(0.5 + 0.5 * spec.value_v / vmax), "lw": 1.5}
        else:
            style = {"lw": 1.5, "marker": "o", "ms": 3}
        ax.plot(xs, ys, label=spec.label + (" (reference)" if reference else ""), **style)
    ax.set_xlabel("distance travelled x (mm)")
    ax.set_ylabel("speed (mm/s)")
    ax.set_xlim(0, 60)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(f"simulated speed vs distance ({results['controller']}, mean of trials)")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path
