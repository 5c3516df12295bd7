"""Figures for a lab notebook: what every meeso plot shares, and the check the tests apply.

Every figure says what it shows in its title (mode and parameters), gives units on
every axis (µT, V, rad, mm, s), shares its time axis or labels each one, and keeps
legends outside the data. `layout_problems(fig)` finds a figure that breaks these,
with matplotlib's own layout queries (rendered extents), so a test can check each
figure meeso writes.
"""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

UNITS = ("(µT)", "(V)", "(rad)", "(mm)", "(s)", "(mm/s)", "(Hz)", "(deg)", "(code)", "(-)", "(%)")


def legend_outside(ax: Axes, **kwargs: Any) -> None:
    """A legend to the right of the axes, where it can hide no data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kwargs)


def new_figure(rows: int, *, width_in: float = 10.0, row_in: float = 2.1, **kw: Any) -> Any:
    fig, axes = plt.subplots(
        rows, 1, figsize=(width_in, 1.0 + row_in * rows), layout="constrained", **kw
    )
    return fig, (list(axes) if rows > 1 else [axes])


def save(fig: Figure, path: Any, dpi: int = 110) -> None:
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def _title(fig: Figure) -> str:
    sup = fig.get_suptitle() if hasattr(fig, "get_suptitle") else ""
    old = getattr(fig, "_suptitle", None)  # matplotlib before get_suptitle()
    if not sup and old is not None:
        sup = old.get_text()
    return sup or " ".join(ax.get_title() for ax in fig.axes if ax.get_title())


def layout_problems(fig: Figure) -> list[str]:
    """What keeps this figure from being a notebook figure (empty: none).

    Checks: a title; a y label with a unit on every axes (or on one sharing its y);
    an x label with a unit on every axes that does not share the x axis of a
    labelled one;
    no legend box covering a plotted point (both in display coordinates, after a
    draw, so constrained layout has placed everything)."""
    problems: list[str] = []
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    if not _title(fig).strip():
        problems.append("no title")
    axes = [ax for ax in fig.axes if ax.get_visible() and ax.has_data()]
    for i, ax in enumerate(axes):
        name = ax.get_title() or f"axes {i}"
        ylabel = ax.get_ylabel()
        shared_y = [o for o in ax.get_shared_y_axes().get_siblings(ax) if o is not ax]
        if not ylabel:
            if not any(o.get_ylabel() for o in shared_y):
                problems.append(f"{name}: no y label and no labelled shared y axis")
        elif not any(u in ylabel for u in UNITS):
            problems.append(f"{name}: y label {ylabel!r} has no unit")
        shared = [o for o in ax.get_shared_x_axes().get_siblings(ax) if o is not ax]
        xlabel = ax.get_xlabel()
        if xlabel:
            if not any(u in xlabel for u in UNITS):
                problems.append(f"{name}: x label {xlabel!r} has no unit")
        elif not any(o.get_xlabel() for o in shared):
            problems.append(f"{name}: no x label and no labelled shared x axis")
        own = ax.get_legend()
        legends = [own] if own is not None else []
        legends += [lg for lg in fig.legends]
        for legend in legends:
            box = legend.get_window_extent(renderer)
            for line in ax.get_lines():
                if not line.get_visible() or not np.size(line.get_xdata()):
                    continue
                xy = line.get_transform().transform(line.get_xydata())
                inside = (
                    (xy[:, 0] > box.x0)
                    & (xy[:, 0] < box.x1)
                    & (xy[:, 1] > box.y0)
                    & (xy[:, 1] < box.y1)
                )
                if inside.any():
                    problems.append(f"{name}: the legend covers data of {line.get_label()!r}")
                    break
            shapes = [
                c.get_transform().transform(p.vertices)
                for c in ax.collections
                for p in c.get_paths()
            ]
            shapes += [pt.get_transform().transform(pt.get_path().vertices) for pt in ax.patches]
            for verts in shapes:
                if (
                    (verts[:, 0] > box.x0)
                    & (verts[:, 0] < box.x1)
                    & (verts[:, 1] > box.y0)
                    & (verts[:, 1] < box.y1)
                ).any():
                    problems.append(f"{name}: the legend covers a band or bar")
                    break
    return problems
