"""Do two models rank a set of scenarios in the same order? Judged on paired trials.

Two means a few percent apart are a tie when their trials scatter by tens of percent, and a
tie has no order to agree with. So every pair of scenarios is compared by its paired
difference (the same trial seeds in both scenarios): resolved when the 95 % interval of the
difference excludes zero. The models agree on the order when no pair is resolved in both with
opposite signs, and every pair the reference resolves the candidate resolves the same way
(docs/simulation.md §9).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import stats

from .metrics import mean_ci95

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class PairDiff:
    mean: float  # a - b, over the trials finite in both
    ci95: float  # half-width of its 95 % t-interval (inf with fewer than 2 trials)
    n: int

    @property
    def sign(self) -> int:
        """+1 or -1 when the interval excludes zero, 0 for a tie."""
        if not np.isfinite(self.ci95) or abs(self.mean) <= self.ci95:
            return 0
        return 1 if self.mean > 0 else -1


@dataclass(frozen=True)
class RankComparison:
    names: tuple[str, ...]
    reference: dict[tuple[str, str], PairDiff]
    candidate: dict[tuple[str, str], PairDiff]
    spearman_rho: float

    @property
    def contradictions(self) -> list[tuple[str, str]]:
        """Pairs both models resolve, in opposite orders."""
        return [k for k, d in self.reference.items() if d.sign * self.candidate[k].sign < 0]

    @property
    def missed(self) -> list[tuple[str, str]]:
        """Pairs the reference resolves and the candidate calls a tie."""
        return [k for k, d in self.reference.items() if d.sign and not self.candidate[k].sign]

    @property
    def same_order(self) -> bool:
        return not self.contradictions and not self.missed


def paired_difference(a: Array, b: Array) -> PairDiff:
    """a - b trial by trial (a trial lost in either is left out: NaN - x is NaN)."""
    st = mean_ci95(np.asarray(a, float) - np.asarray(b, float))
    mean, half = st["mean"], st["ci95"]
    return PairDiff(
        float("nan") if mean is None else float(mean),
        float("inf") if half is None else float(half),
        int(st["n"] or 0),
    )


def _pairs(speeds: Mapping[str, Array], names: tuple[str, ...]) -> dict[tuple[str, str], PairDiff]:
    return {
        (a, b): paired_difference(speeds[a], speeds[b]) for a, b in itertools.combinations(names, 2)
    }


def compare(reference: Mapping[str, Array], candidate: Mapping[str, Array]) -> RankComparison:
    """Per-trial speeds by scenario name (trial j paired across scenarios within a model)."""
    names = tuple(reference)
    if set(candidate) != set(names):
        raise ValueError(f"scenarios differ: {sorted(reference)} against {sorted(candidate)}")
    means_r = [float(np.nanmean(reference[k])) for k in names]
    means_c = [float(np.nanmean(candidate[k])) for k in names]
    rho = float(stats.spearmanr(means_r, means_c).statistic)
    return RankComparison(names, _pairs(reference, names), _pairs(candidate, names), rho)


def report(cmp: RankComparison, ref_label: str = "3D", cand_label: str = "reduced") -> str:
    """A markdown table of every pair, then the verdict."""
    lines = [
        f"| pair (a − b, mm/s) | {ref_label} | {cand_label} | |",
        "|---|---|---|---|",
    ]
    for k, d in cmp.reference.items():
        c = cmp.candidate[k]
        mark = "**opposite**" if d.sign * c.sign < 0 else ""
        mark = mark or ("missed" if d.sign and not c.sign else "")
        ref, cand = f"{d.mean:+.2f} ± {d.ci95:.2f}", f"{c.mean:+.2f} ± {c.ci95:.2f}"
        lines.append(f"| {k[0]} − {k[1]} | {ref} | {cand} | {mark} |")
    resolved = sum(1 for d in cmp.reference.values() if d.sign)
    lines += [
        "",
        f"{ref_label} resolves {resolved} of {len(cmp.reference)} pairs; opposite: "
        f"{len(cmp.contradictions)}, missed: {len(cmp.missed)}; Spearman rho of the means "
        f"{cmp.spearman_rho:.2f}; same order: {'yes' if cmp.same_order else 'no'}",
    ]
    return "\n".join(lines)
