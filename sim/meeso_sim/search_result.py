"""What a law search found: per-law scores, evaluations with their seeds, the result with its
Pareto front (search.py runs it, search_plots.py draws it)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from meeso.table_law import TABLE_POINTS_MAX


@dataclass
class Score:
    """One law on a set of trials."""

    speed_mm_s: dict[str, Any]  # mean_ci95 of the speed at x = 0
    time_to_60mm_s: dict[str, Any]
    energy_mj_per_rev: float
    active_s_per_rev: float
    objective: float  # the objective's value (speed: mm/s, time: s), penalties included
    fitness: float  # what CMA-ES minimises

    def brief(self) -> str:
        sp = self.speed_mm_s
        ci = "" if sp["ci95"] is None else f" ± {sp['ci95']:.3f}"
        mean = float("nan") if sp["mean"] is None else sp["mean"]
        return (
            f"speed {mean:.3f}{ci} mm/s ({sp['n']} trials), IPMC {self.energy_mj_per_rev:.1f} "
            f"mJ/rev, {self.active_s_per_rev:.2f} s/rev above 1 V"
        )


@dataclass
class Evaluation:
    index: int
    generation: int  # -1: a baseline, not a search point
    name: str
    coeffs_v: list[float] | None
    table_mv: list[int] | None
    trial_seeds: list[int]
    score: Score


@dataclass
class SearchResult:
    objective: str
    energy_weight: float
    model: str
    budget: int
    trials: int
    seed: int
    evaluations: list[Evaluation] = field(default_factory=list)
    baselines: list[Evaluation] = field(default_factory=list)
    verification: list[dict[str, Any]] = field(default_factory=list)
    wall_s: float = 0.0
    cpu_s: float = 0.0
    duration_s: float = 0.0  # simulated time of each trial

    @property
    def best(self) -> Evaluation:
        return min(self.evaluations, key=lambda e: e.score.fitness)

    def pareto(self) -> list[Evaluation]:
        """Non-dominated search points: no other is both better on the objective and cheaper."""
        pts = self.evaluations + self.baselines
        sign = -1.0 if self.objective == "speed_x0" else 1.0  # lower is better after sign

        def better(a: Evaluation, b: Evaluation) -> bool:  # a dominates b
            oa, ob = sign * a.score.objective, sign * b.score.objective
            ea, eb = a.score.energy_mj_per_rev, b.score.energy_mj_per_rev
            return oa <= ob and ea <= eb and (oa < ob or ea < eb)

        front = [p for p in pts if not any(better(q, p) for q in pts)]
        return sorted(front, key=lambda e: e.score.energy_mj_per_rev)

    def as_dict(self) -> dict[str, Any]:
        d = {
            "objective": self.objective,
            "energy_weight": self.energy_weight,
            "model": self.model,
            "budget": self.budget,
            "trials": self.trials,
            "seed": self.seed,
            "duration_s": self.duration_s,
            "law": "V = clip(c0 + sum_k a_k cos k theta + b_k sin k theta, -3, 3) V on "
            f"{TABLE_POINTS_MAX} table points; coeffs_v = [c0, a1, b1, ...]",
            "optimiser": "CMA-ES (cma package)",
            "wall_s": self.wall_s,
            "cpu_s": self.cpu_s,
            "best_index": self.best.index,
            "pareto": [e.name for e in self.pareto()],
            "evaluations": [asdict(e) for e in self.evaluations],
            "baselines": [asdict(e) for e in self.baselines],
            "verification": self.verification,
        }
        return d
