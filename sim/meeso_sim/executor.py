"""One executor layer under `sim sweep`, `sim table1` and `sim search`.

A run of laws x trials is split into tasks, each a chunk of trials with explicit per-trial
seeds (batch.draw_seeded_trials): a trial's draws and its firmware seed come from its own
seed, and the trials of one chunk are still run vectorised together. So the results do not
depend on the executor, the number of workers or the chunking (a test compares them).

- `local`: this machine; 1 worker runs the tasks in this process, N > 1 in N spawned processes.
- `dask`: an existing dask.distributed scheduler (`--scheduler tcp://host:8786`, default
  $MEESO_DASK_SCHEDULER), or `--scheduler local[:N]` for a LocalCluster of N worker processes
  on 127.0.0.1 that lives as long as the executor. Dask reruns the tasks of a worker that
  dies; the results are unchanged because each task is a pure function of its inputs.

docs/scaling.md: starting schedulers and workers (by hand, SLURM, Kubernetes), task costs.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, replace
from typing import Any, Protocol, TypeVar

import numpy as np
import numpy.typing as npt

from .actuator_chain import ActuatorChain
from .batch import run_batch
from .controllers import LawSpec
from .ipmc_cost import ipmc_cost
from .magnet import FrequencySchedule
from .params import DEFAULT, SimParams
from .progress import Progress

Array = npt.NDArray[np.float64]
EXECUTORS = ("local", "dask")
SCHEDULER_ENV = "MEESO_DASK_SCHEDULER"

T = TypeVar("T")
R = TypeVar("R")
ProgressFn = Callable[[int, int], None]


# ---------------------------------------------------------------------- tasks --
@dataclass(frozen=True)
class BatchTask:
    """Every input of one chunk: the laws, the chunk's trial seeds and the run's settings."""

    laws: tuple[LawSpec, ...]
    trial_seeds: tuple[int, ...]
    controller: str
    params: SimParams = DEFAULT
    duration_s: float = 60.0
    stop_x_mm: float | None = 62.0
    frequency_hz: float = 1.0
    model: str = "reduced"
    medium: str | None = None  # "paper" or "rig" (None: the model's default)
    with_cost: bool = False  # also the IPMC energy / active time per revolution
    progress: bool = False  # inner progress bars (only when run in this process)
    label: str = "sim"


@dataclass(frozen=True)
class TaskResult:
    t_s: Array  # (steps,) gait time grid, cut where every trial of the chunk was done
    x_mm: Array  # (laws, trials, steps)
    energy_j_per_rev: Array | None  # (laws, trials)
    active_s_per_rev: Array | None


def run_task(task: BatchTask) -> TaskResult:
    """Pure: the same task gives the same result on any machine or worker."""
    sched = FrequencySchedule(task.frequency_hz)
    # both models take the medium (the reduced one too: water drag and the tether in "rig")
    model_kw: dict[str, Any] = {"model": task.model, "medium": task.medium}
    res = run_batch(
        list(task.laws),
        len(task.trial_seeds),
        task.controller,
        params=task.params,
        duration_s=task.duration_s,
        stop_x_mm=task.stop_x_mm,
        schedule=sched,
        progress=task.progress,
        keep_traces=task.with_cost,
        label=task.label,
        trial_seeds=task.trial_seeds,
        **model_kw,
    )
    n_laws, n_trials = len(task.laws), len(task.trial_seeds)
    x = res.gait.x_mm.reshape(n_laws, n_trials, -1)
    energy = active = None
    if task.with_cost:
        p = task.params
        chain = ActuatorChain(p.stage, p.ipmc, p.body, p.tick_s)
        costs = [ipmc_cost(tr.v_act_v, tr.t_s, chain, sched) for tr in res.traces]
        energy = np.stack([c.energy_j_per_rev for c in costs])
        active = np.stack([c.active_s_per_rev for c in costs])
    return TaskResult(t_s=res.gait.t_s, x_mm=x, energy_j_per_rev=energy, active_s_per_rev=active)


# ------------------------------------------------------------------ executors --
class Executor(Protocol):
    name: str

    @property
    def workers(self) -> int: ...

    @property
    def inline(self) -> bool: ...  # tasks run in this process (inner progress bars work)

    def map(
        self, fn: Callable[[T], R], items: Sequence[T], *, label: str, progress: bool
    ) -> list[R]: ...

    def close(self) -> None: ...


class _TaskBar:
    """Tasks done across the workers, as a progress bar and/or a callback."""

    def __init__(self, label: str, total: int, progress: bool, hook: ProgressFn | None) -> None:
        self.bar = Progress(f"{label}: tasks", total, enabled=progress, unit="tasks")
        self.total = total
        self.hook = hook
        self.count = 0

    def done(self) -> None:
        self.count += 1
        self.bar.update(self.count)
        if self.hook is not None:
            self.hook(self.count, self.total)

    def close(self) -> None:
        self.bar.close()


class LocalExecutor:
    """Processes on this machine (1 worker: this process)."""

    name = "local"

    def __init__(self, workers: int | None = None, on_progress: ProgressFn | None = None) -> None:
        n = workers if workers is not None else (os.cpu_count() or 1)
        if n < 1:
            raise ValueError(f"--workers {n}: need at least 1")
        self._workers = n
        self.on_progress = on_progress
        self._pool: ProcessPoolExecutor | None = None

    @property
    def workers(self) -> int:
        return self._workers

    @property
    def inline(self) -> bool:
        return self._workers == 1

    def map(
        self, fn: Callable[[T], R], items: Sequence[T], *, label: str, progress: bool
    ) -> list[R]:
        ticks = _TaskBar(label, len(items), progress and not self.inline, self.on_progress)
        out: list[Any] = [None] * len(items)
        try:
            if self.inline:
                for i, item in enumerate(items):
                    out[i] = fn(item)
                    ticks.done()
                return out
            pool = self._get_pool()
            futs = {pool.submit(fn, item): i for i, item in enumerate(items)}
            for fut in as_completed(futs):
                out[futs[fut]] = fut.result()
                ticks.done()
            return out
        finally:
            ticks.close()

    def _get_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            import multiprocessing as mp

            # spawn: a forked child of a process with threads (BLAS, Dask) can deadlock; the
            # pool is kept for later maps (a search maps once per generation)
            ctx = mp.get_context("spawn")
            self._pool = ProcessPoolExecutor(max_workers=self._workers, mp_context=ctx)
        return self._pool

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __enter__(self) -> LocalExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class DaskExecutor:
    """Tasks on a dask.distributed cluster: an address, `local[:N]`, or a given Client."""

    name = "dask"

    def __init__(
        self,
        scheduler: str | None = None,
        *,
        client: Any = None,
        workers: int | None = None,
        on_progress: ProgressFn | None = None,
    ) -> None:
        try:
            import distributed
        except ImportError as exc:  # pragma: no cover - pinned in requirements.txt
            raise RuntimeError("--executor dask needs dask.distributed (make setup)") from exc
        self.on_progress = on_progress
        self._cluster: Any = None
        self._own_client = client is None
        if client is not None:
            self.client = client
            return
        address = scheduler or os.environ.get(SCHEDULER_ENV)
        if not address:
            raise ValueError(
                f"--executor dask needs --scheduler ADDRESS (or ${SCHEDULER_ENV}); "
                "`--scheduler local:2` starts a two-worker cluster on this machine "
                "(docs/scaling.md)"
            )
        if address == "local" or address.startswith("local:"):
            n = int(address.split(":", 1)[1]) if ":" in address else (workers or 2)
            self._cluster = local_cluster(n)
            address = self._cluster.scheduler_address
        try:
            self.client = distributed.Client(address, timeout="20s")
        except (OSError, TimeoutError) as exc:
            self._close_cluster()
            raise RuntimeError(f"cannot reach the Dask scheduler at {address}: {exc}") from exc

    @property
    def workers(self) -> int:
        return max(len(self.client.scheduler_info().get("workers", {})), 1)

    @property
    def inline(self) -> bool:
        return False

    def map(
        self, fn: Callable[[T], R], items: Sequence[T], *, label: str, progress: bool
    ) -> list[R]:
        from distributed import as_completed as dask_completed

        ticks = _TaskBar(label, len(items), progress, self.on_progress)
        try:
            # pure=False: every call is run (no reuse of a key from an earlier sweep);
            # retries=0: an exception in a task is a bug, not bad luck. Dask still reruns
            # the tasks of a worker that dies (its `allowed-failures`).
            futs = self.client.map(fn, list(items), pure=False, retries=0)
            index = {f.key: i for i, f in enumerate(futs)}
            out: list[Any] = [None] * len(items)
            for fut in dask_completed(futs):
                out[index[fut.key]] = fut.result()
                ticks.done()
            return out
        finally:
            ticks.close()

    def _close_cluster(self) -> None:
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def close(self) -> None:
        if self._own_client:
            self.client.close()
        self._close_cluster()

    def __enter__(self) -> DaskExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def cpu_seconds() -> float:
    """CPU time of this process and every process it started (live or ended): workers of a
    local pool or of a LocalCluster included, not those of a remote cluster."""
    import resource

    import psutil

    own = resource.getrusage(resource.RUSAGE_SELF)
    ended = resource.getrusage(resource.RUSAGE_CHILDREN)
    total = own.ru_utime + own.ru_stime + ended.ru_utime + ended.ru_stime
    for child in psutil.Process().children(recursive=True):
        try:
            t = child.cpu_times()
        except psutil.Error:
            continue  # ended meanwhile
        total += t.user + t.system
    return float(total)


def local_cluster(workers: int = 2) -> Any:
    """A LocalCluster of `workers` single-threaded processes on 127.0.0.1 (no dashboard).
    The caller closes it."""
    import logging

    from distributed import LocalCluster

    return LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        scheduler_port=0,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )


def make_executor(
    name: str = "local", *, scheduler: str | None = None, workers: int | None = None
) -> LocalExecutor | DaskExecutor:
    if name == "local":
        return LocalExecutor(workers)
    if name == "dask":
        return DaskExecutor(scheduler, workers=workers)
    raise ValueError(f"executor {name!r}: use one of {', '.join(EXECUTORS)}")


# ---------------------------------------------------------------- a whole run --
@dataclass(frozen=True)
class Trajectories:
    t_s: Array  # (steps,)
    x_mm: Array  # (laws * trials, steps); NaN after a chunk stopped early


@dataclass(frozen=True)
class TrialsResult:
    gait: Trajectories
    slices: list[slice]  # rows of each law in gait.x_mm
    trial_seeds: tuple[int, ...]
    energy_j_per_rev: Array | None  # (laws, trials)
    active_s_per_rev: Array | None
    tasks: int


def trial_seeds_for(seed: int, trials: int, offset: int = 0) -> tuple[int, ...]:
    """The seeds of trials offset ... offset + trials - 1 of a run with base `seed`."""
    return tuple(seed * 1000 + offset + j for j in range(trials))


def chunks(seeds: Sequence[int], n_chunks: int) -> list[tuple[int, ...]]:
    """Split seeds into n_chunks contiguous, near-equal chunks (none empty)."""
    n = max(min(n_chunks, len(seeds)), 1)
    size = math.ceil(len(seeds) / n)
    return [tuple(seeds[i : i + size]) for i in range(0, len(seeds), size)]


def run_trials(
    laws: Sequence[LawSpec],
    trial_seeds: Sequence[int],
    controller: str,
    *,
    executor: Executor | None = None,
    chunk_trials: int | None = None,
    params: SimParams = DEFAULT,
    duration_s: float = 60.0,
    stop_x_mm: float | None = 62.0,
    frequency_hz: float = 1.0,
    model: str = "reduced",
    medium: str | None = None,
    with_cost: bool = False,
    progress: bool = False,
    label: str = "sim",
) -> TrialsResult:
    """Every law on every trial, through `executor` (default: this process), in chunks of
    chunk_trials trials (default: one chunk per worker)."""
    ex: Executor = executor if executor is not None else LocalExecutor(1)
    seeds = tuple(int(s) for s in trial_seeds)
    if not seeds:
        raise ValueError("no trials to run")
    if chunk_trials is None:
        # One chunk per worker: a task's gait step has a fixed cost (~0.5 ms of numpy calls)
        # whatever its trial count, so smaller chunks cost more in all (docs/scaling.md).
        n_chunks = 1 if ex.inline else ex.workers
    else:
        n_chunks = math.ceil(len(seeds) / max(chunk_trials, 1))
    base = BatchTask(
        laws=tuple(laws),
        trial_seeds=(),
        controller=controller,
        params=params,
        duration_s=duration_s,
        stop_x_mm=stop_x_mm,
        frequency_hz=frequency_hz,
        model=model,
        medium=medium,
        with_cost=with_cost,
        progress=progress and ex.inline,
        label=label,
    )
    tasks = [replace(base, trial_seeds=ch) for ch in chunks(seeds, n_chunks)]
    results = ex.map(run_task, tasks, label=label, progress=progress)
    return replace(combine(results, len(laws)), trial_seeds=seeds)


def combine(results: Sequence[TaskResult], n_laws: int) -> TrialsResult:
    """Chunks back into one run: trials in chunk order, padded with NaN to the longest."""
    steps = max(r.x_mm.shape[2] for r in results)
    t_s = next(r.t_s for r in results if r.x_mm.shape[2] == steps)
    parts = []
    for r in results:
        pad = np.full((n_laws, r.x_mm.shape[1], steps), np.nan)
        pad[:, :, : r.x_mm.shape[2]] = r.x_mm
        parts.append(pad)
    x = np.concatenate(parts, axis=1)
    n_trials = x.shape[1]

    def costs(name: str) -> Array | None:
        got = [getattr(r, name) for r in results]
        return None if any(g is None for g in got) else np.concatenate(got, axis=1)

    return TrialsResult(
        gait=Trajectories(t_s=t_s, x_mm=x.reshape(n_laws * n_trials, steps)),
        slices=[slice(i * n_trials, (i + 1) * n_trials) for i in range(n_laws)],
        trial_seeds=(),
        energy_j_per_rev=costs("energy_j_per_rev"),
        active_s_per_rev=costs("active_s_per_rev"),
        tasks=len(results),
    )
