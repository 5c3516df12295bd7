"""Measures of a batch of trajectories: crossing times, speed at x = 0, speed profile, CIs."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from scipy import stats

Array = npt.NDArray[np.float64]

SPEED_WINDOW_S = 3.0  # speed at x = 0: travel over the first three 1 Hz turns after crossing 0
PROFILE_BIN_MM = 4.0
PROFILE_MAX_MM = 60.0


def crossing_times(t_s: Array, x_mm: Array, level_mm: float) -> Array:
    """First time each trial reaches level_mm (linear interpolation); NaN if never."""
    above = x_mm >= level_mm
    hit = above.any(axis=1)
    i = np.argmax(above, axis=1)
    out = np.full(x_mm.shape[0], np.nan)
    rows = np.nonzero(hit)[0]
    for r in rows:
        k = i[r]
        if k == 0:
            out[r] = t_s[0]
            continue
        x0, x1 = x_mm[r, k - 1], x_mm[r, k]
        frac = (level_mm - x0) / (x1 - x0) if x1 != x0 else 0.0
        out[r] = t_s[k - 1] + frac * (t_s[k] - t_s[k - 1])
    return out


def speed_at_x0(t_s: Array, x_mm: Array, window_s: float = SPEED_WINDOW_S) -> Array:
    """mm/s over `window_s` after each trial first crosses x = 0 (NaN if it never does)."""
    t0 = crossing_times(t_s, x_mm, 0.0)
    out = np.full(len(t0), np.nan)
    for r, t in enumerate(t0):
        if np.isfinite(t) and t + window_s <= t_s[-1]:
            out[r] = (np.interp(t + window_s, t_s, x_mm[r]) - 0.0) / window_s
    return out


def speed_profile(
    t_s: Array, x_mm: Array, bin_mm: float = PROFILE_BIN_MM, max_mm: float = PROFILE_MAX_MM
) -> tuple[Array, Array]:
    """Speed against distance: bin width / time between first crossings of its edges."""
    edges = np.arange(0.0, max_mm + 1e-9, bin_mm)
    tc = np.stack([crossing_times(t_s, x_mm, e) for e in edges], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        sp = bin_mm / np.diff(tc, axis=1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    return centres, sp


def mean_ci95(values: Array) -> dict[str, float | int | None]:
    """Mean and half-width of the 95% t-interval over the finite values."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return {"mean": None, "ci95": None, "n": 0}
    if len(v) == 1:
        return {"mean": float(v[0]), "ci95": None, "n": 1}
    half = stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v))
    return {"mean": float(v.mean()), "ci95": float(half), "n": len(v)}


def anova_p(groups: list[Array]) -> float | None:
    """One-way ANOVA p over groups of finite values (None if it cannot be computed)."""
    clean = [np.asarray(g, float)[np.isfinite(g)] for g in groups]
    if any(len(g) < 2 for g in clean):
        return None
    if all(np.ptp(g) == 0 for g in clean):
        return None
    return float(stats.f_oneway(*clean).pvalue)
