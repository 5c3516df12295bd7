"""The executor layer: the same results in this process, in chunks, and on a Dask LocalCluster
(bound to 127.0.0.1, closed by the test), also when a worker is killed mid-run."""

from __future__ import annotations

import json
import os
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from meeso_sim.controllers import LawSpec
from meeso_sim.executor import (
    DaskExecutor,
    LocalExecutor,
    chunks,
    local_cluster,
    make_executor,
    run_trials,
    trial_seeds_for,
)
from meeso_sim.experiments import sweep

LAWS = [
    LawSpec("dc", dc_voltage_v=3.0),
    LawSpec("square", amplitude_v=3.0, phase_deg=90.0),
    LawSpec("off"),
]
SEEDS = trial_seeds_for(7, 4)
RUN = {"duration_s": 3.0, "stop_x_mm": None}


@pytest.fixture(scope="module")
def cluster() -> Iterator[Any]:
    """Two worker processes; shared by the tests below (the kill test last: it leaves a
    restarted worker behind)."""
    import distributed  # pinned in requirements.txt: a missing one fails, never skips

    cl = local_cluster(2)
    client = distributed.Client(cl)
    try:
        assert all(
            addr.startswith("tcp://127.0.0.1:") for addr in client.scheduler_info()["workers"]
        )
        yield client
    finally:
        client.close()
        cl.close()


@pytest.fixture(scope="module")
def reference() -> Any:
    """All trials in one vectorised chunk, in this process."""
    return run_trials(LAWS, SEEDS, "ideal", executor=LocalExecutor(1), **RUN)


def test_chunks_cover_every_seed_once() -> None:
    seeds = list(range(10))
    for n in (1, 3, 4, 10, 25):
        got = chunks(seeds, n)
        assert [s for ch in got for s in ch] == seeds
        assert all(ch for ch in got) and len(got) <= min(n, 10)


def test_chunking_does_not_change_a_trial(reference: Any) -> None:
    again = run_trials(LAWS, SEEDS, "ideal", executor=LocalExecutor(1), chunk_trials=3, **RUN)
    assert again.tasks == 2
    assert np.array_equal(again.gait.x_mm, reference.gait.x_mm)
    # and the trials differ from each other (the seeds are used)
    assert np.ptp(reference.gait.x_mm[:, -1]) > 0.01


def test_dask_local_cluster_gives_identical_results(
    cluster: Any, reference: Any, tmp_path: Path
) -> None:
    with DaskExecutor(client=cluster) as ex:
        assert ex.workers == 2
        got = run_trials(LAWS, SEEDS, "ideal", executor=ex, chunk_trials=1, **RUN)
        assert got.tasks == len(SEEDS)
        assert np.array_equal(got.gait.x_mm, reference.gait.x_mm)
        assert np.array_equal(got.gait.t_s, reference.gait.t_s)
        # the sweep front-end too: results.json byte for byte
        kw: dict[str, Any] = {"seed": 3, "duration_s": 5.0}
        a = sweep("dc", [0.0, 3.0], None, 4, "ideal", tmp_path / "a", False, **kw)
        b = sweep("dc", [0.0, 3.0], None, 4, "ideal", tmp_path / "b", False, executor=ex, **kw)
    assert json.dumps(a) == json.dumps(b)
    assert a["scenarios"][1]["speed_x0_mm_s"]["n"] == 4


def test_a_killed_worker_changes_nothing(cluster: Any, reference: Any) -> None:
    killed: dict[str, Any] = {}

    def kill_one_busy_worker(done: int, total: int) -> None:
        if killed or done < 1:
            return
        busy = {w: keys for w, keys in cluster.processing().items() if keys}
        if not busy:
            return  # nothing running right now: try after the next task
        victim = sorted(busy)[0]
        pid = cluster.run(os.getpid, workers=[victim])[victim]
        killed.update(worker=victim, pid=pid, running=len(busy[victim]), at=done)
        os.kill(pid, signal.SIGKILL)

    with DaskExecutor(client=cluster, on_progress=kill_one_busy_worker) as ex:
        got = run_trials(LAWS, SEEDS, "ideal", executor=ex, chunk_trials=1, **RUN)
    assert killed, "no worker was busy after the first task: the test did not kill anything"
    assert killed["running"] >= 1 and killed["at"] < len(SEEDS)
    with pytest.raises(ProcessLookupError):
        os.kill(killed["pid"], 0)  # it is really gone
    assert np.array_equal(got.gait.x_mm, reference.gait.x_mm)


def test_dask_without_a_scheduler_says_how(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("MEESO_DASK_SCHEDULER", raising=False)
    with pytest.raises(ValueError, match="--scheduler ADDRESS"):
        DaskExecutor(None)
    with pytest.raises(ValueError, match="executor 'ray'"):
        make_executor("ray")
