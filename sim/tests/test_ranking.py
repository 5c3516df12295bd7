"""The order comparison judges pairs on paired trials: ties impose no order."""

from __future__ import annotations

import numpy as np
import pytest
from meeso_sim.ranking import compare, paired_difference

N = 30
# each trial's own speed (shared by its scenarios: the pairing) and a zero-mean wobble
BASE = 5.0 + np.random.default_rng(7).normal(0.0, 1.0, N)
WOBBLE = np.tile([0.1, -0.1], N // 2)


def _models(a_minus_b: float, c_minus_b: float) -> dict[str, np.ndarray]:
    return {"a": BASE + a_minus_b, "b": BASE.copy(), "c": BASE + c_minus_b + WOBBLE}


def test_a_paired_difference_is_resolved_despite_a_large_trial_spread() -> None:
    d = paired_difference(BASE + 0.2 + WOBBLE, BASE)
    # the trials scatter by sd 1 mm/s, the pairs by 0.1: a 0.2 mm/s gap is resolved
    assert d.sign == 1 and d.n == N
    assert d.ci95 == pytest.approx(2.045 * 0.1017 / np.sqrt(N), rel=0.01)
    assert paired_difference(BASE + WOBBLE, BASE).sign == 0  # mean exactly 0: a tie


def test_lost_trials_are_left_out_of_the_pairs() -> None:
    a = BASE + 1.0
    a[:5] = np.nan
    assert paired_difference(a, BASE).n == N - 5


def test_same_order_where_the_reference_resolves_and_any_order_in_its_ties() -> None:
    ref = _models(1.0, 0.0)  # a > b, a > c resolved; b ~ c a tie
    cand = _models(2.0, 0.5)  # candidate puts c above b: the reference has no order there
    cmp = compare(ref, cand)
    assert cmp.same_order, (cmp.contradictions, cmp.missed)


def test_an_opposite_resolved_pair_is_a_contradiction() -> None:
    cmp = compare(_models(1.0, 0.0), _models(-1.0, -2.0))
    assert ("a", "b") in cmp.contradictions and not cmp.same_order


def test_a_pair_the_candidate_cannot_tell_apart_is_missed() -> None:
    cand = _models(0.0, 0.0)
    cand["a"] = cand["a"] + WOBBLE  # a - b: mean 0, a tie
    cmp = compare(_models(1.0, 0.0), cand)
    assert ("a", "b") in cmp.missed and not cmp.contradictions and not cmp.same_order


def test_the_scenario_sets_must_match() -> None:
    with pytest.raises(ValueError, match="scenarios differ"):
        compare(_models(1.0, 0.0), {"a": BASE, "b": BASE})


def test_cross_check_ranks_the_eight_periodic_laws_from_the_per_trial_speeds() -> None:
    from meeso_sim.cross_check import paper_laws, periodic_ranking

    names = [n for n, law in paper_laws() if law.mode != "dc"]
    assert len(names) == 8
    rows = {n: {"speed_x0_trials_mm_s": list(BASE + i + WOBBLE)} for i, n in enumerate(names)}
    flipped = {n: {"speed_x0_trials_mm_s": list(BASE - i)} for i, n in enumerate(names)}
    same = periodic_ranking({"3d": {"paper": rows}, "reduced": {"paper": rows}})
    assert same.endswith("same order: yes") and "opposite: 0" in same
    other = periodic_ranking({"3d": {"paper": rows}, "reduced": {"paper": flipped}})
    assert "opposite: 28" in other and other.endswith("same order: no")
