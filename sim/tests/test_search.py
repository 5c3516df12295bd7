"""The law search on a tiny budget: outputs, recorded seeds, re-runs, the Pareto front."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from meeso.table_law import load_table
from meeso_sim.search import (
    fourier_table_mv,
    score_laws,
    search,
    table_law,
    verify,
    write_outputs,
)

SQUARES = [f"square 3 V φ={p}°" for p in (0, 90, 180, 270)]


def test_fourier_law_is_clipped_to_the_ipmc_limit() -> None:
    assert fourier_table_mv([3.0, 0, 0]) == (3000,) * 64
    tab = fourier_table_mv([0.0, 10.0, 0.0], points=8)  # 10 cos(theta), clipped
    assert tab == (3000, 3000, 0, -3000, -3000, -3000, 0, 3000)
    with pytest.raises(ValueError, match="odd"):
        fourier_table_mv([1.0, 2.0])


def test_a_small_search_writes_its_outputs_and_can_be_rerun(tmp_path: Path) -> None:
    res = search("speed_x0", budget=10, trials=2, seed=4, duration_s=6.0)
    assert len(res.evaluations) == 10
    assert [b.name for b in res.baselines][:2] == ["DC +3 V", "square 3 V φ=0°"]
    best = res.best
    assert best.score.fitness == min(e.score.fitness for e in res.evaluations)
    # every point on the front is dominated by none of the others
    front = res.pareto()
    everyone = res.evaluations + res.baselines
    for p in front:
        for q in everyone:
            assert not (
                q.score.objective > p.score.objective
                and q.score.energy_mj_per_rev < p.score.energy_mj_per_rev
            )
    verify(res, 2, controller="ideal")
    assert [r["law"] for r in res.verification] == ["best law", "DC +3 V", *SQUARES]
    assert res.verification[0]["trial_seeds"] != best.trial_seeds  # fresh trials
    paths = write_outputs(res, tmp_path)
    for name in ("best.csv", "history.json", "convergence.png", "best_law.png", "pareto.png"):
        assert (tmp_path / name).stat().st_size > 100, name
    assert load_table(paths["best"]).table_mv == tuple(best.table_mv or ())
    hist = json.loads((tmp_path / "history.json").read_text())
    row = hist["evaluations"][best.index]
    assert row["trial_seeds"] == [4000, 4001] and hist["best_index"] == best.index
    # any point can be re-run from what history.json holds
    again = score_laws(
        [table_law(row["table_mv"])], row["trial_seeds"], "speed_x0", 0.0, duration_s=6.0
    )
    assert again[0].fitness == row["score"]["fitness"]
    assert np.isfinite(row["score"]["energy_mj_per_rev"])
