"""Evaluating many designs: serially, in worker processes, or on Dask (a local cluster, or a running scheduler).

:func:`run_designs` is the one path every study stage takes: it skips designs the journal already
holds (looked up by hash), sends the rest in chunks to the executor, writes each result to the
journal as its chunk finishes and reports progress (done / running / failed).

A design whose evaluation kills its worker (a segfault, the out-of-memory killer) is a failed
design with that reason, and the study goes on: in worker processes
(:class:`~roadload.study._processes.ProcessExecutor`) the dead process names the design; on Dask
the scheduler gives up on a task after ``distributed.scheduler.allowed-failures`` worker deaths
(:data:`ALLOWED_FAILURES` on a local cluster) with ``KilledWorker``, and the designs of such a
task are tried again one at a time, alone on the cluster, so that the one that kills its worker
again is the one recorded as failed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from roadload.errors import InputError, require
from roadload.study._journal import Journal
from roadload.study._problem import FAILED, Problem, Record, evaluate_many
from roadload.study._processes import ProcessExecutor
from roadload.study._space import design_hash

#: worker deaths a local Dask cluster allows a task before it raises KilledWorker (Dask's default: 3).
#: 0: the first death fails every task the worker held, and :meth:`DaskExecutor.map_chunks` retries
#: each of their designs alone, which is the retry that tells the killer from its neighbours
ALLOWED_FAILURES = 0

Progress = Callable[[str, int, int, int, int], None]  # stage, done, running, failed, total


class SerialExecutor:
    """Evaluate in this process, one chunk after the other."""

    workers = 1

    def map_chunks(self, function, shared, chunks, extra, crashed=None):
        """``function(shared, chunk, *extra)`` for each chunk in turn, yielded in order.

        Parameters
        ----------
        function : callable
            Called as ``function(shared, chunk, *extra)``; returns one chunk's results.
        shared : object
            The object every call shares (the problem).
        chunks : iterable of list
            The chunks of work (lists of designs).
        extra : tuple
            Further arguments of every call.
        crashed : callable, optional
            Not used: in this process an evaluation that kills it ends the study too (the other
            executors survive it).
        """
        for chunk in chunks:
            yield function(shared, chunk, *extra)

    def close(self) -> None:
        pass


class DaskExecutor:
    """Evaluate on Dask: a local cluster (``processes`` workers, one thread each) or ``address``.

    The shared object (the problem) is scattered to every worker once; each chunk is one task.

    Parameters
    ----------
    address : str, optional
        Address of a running Dask scheduler (e.g. ``'tcp://host:8786'``); default a local cluster.
    workers : int
        Workers of the local cluster, one thread each (>= 1); ignored with ``address``.
    processes : bool
        Local workers as processes (True) or threads.
    """

    def __init__(self, address: str | None = None, workers: int = 2, processes: bool = True) -> None:
        require("distributed", "study", "parallel studies on Dask")
        from distributed import Client, LocalCluster

        if workers < 1:
            raise InputError(f"workers must be >= 1, got {workers}")
        self._cluster = None
        if address:
            try:
                self.client = Client(address, timeout="10s")
            except OSError as exc:
                raise InputError(f"cannot reach the Dask scheduler at '{address}': {exc}") from None
        else:
            import dask

            with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}):
                self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=processes,
                                             dashboard_address=None)
            self.client = Client(self._cluster)
        self.workers = max(len(self.client.scheduler_info().get("workers", {})), 1)
        self._scattered: dict[int, tuple] = {}

    def map_chunks(self, function, shared, chunks, extra, crashed=None):
        """``function(shared, chunk, *extra)`` for each chunk as one Dask task, yielded as they finish (not in order).

        Parameters
        ----------
        function : callable
            Called as ``function(shared, chunk, *extra)`` on a worker; returns one chunk's results (a list).
        shared : object
            The object every call shares (the problem), scattered to the workers once.
        chunks : iterable of list
            The chunks of work (lists of designs).
        extra : tuple
            Further arguments of every call.
        crashed : callable, optional
            ``crashed(item, reason, *extra)`` -> the list standing for the results of an item whose
            evaluation killed its worker (``KilledWorker`` when tried alone); without it
            ``KilledWorker`` is raised.
        """
        from concurrent.futures import CancelledError

        from distributed import KilledWorker, as_completed

        remote = self._remote(shared)
        futures = {self.client.submit(function, remote, chunk, *extra, pure=False): chunk for chunk in chunks}
        again = []
        for future in as_completed(futures):
            try:
                result = future.result()
            # a worker died running it, or beside it, or with the last copy of the scattered problem:
            # each of its designs alone, below
            except (KilledWorker, CancelledError):
                if crashed is None:
                    raise
                again.extend(futures[future])
                continue
            yield result
        for item in again:  # one task on the cluster at a time: a death now is this design's doing
            future = self.client.submit(function, shared, [item], *extra, pure=False)
            try:
                result = future.result()
            except KilledWorker as exc:
                result = crashed(item, f"WorkerDied: the evaluation killed its Dask worker "
                                       f"{self.allowed_failures + 1} time(s) (KilledWorker: {exc})", *extra)
            yield result

    @property
    def allowed_failures(self) -> int:
        """The scheduler's ``allowed-failures`` (worker deaths a task may cause before KilledWorker)."""
        try:
            return int(self.client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.allowed_failures))
        except Exception:  # noqa: BLE001 - a scheduler that does not say: its documented default
            return 3

    def _remote(self, shared):
        """The shared object on the workers, scattered once and held for the executor's life
        (scattering it again per batch races with the release of the previous copy); scattered
        again when every worker holding it has died."""
        key = id(shared)
        if key in self._scattered and self._scattered[key][1].status != "finished":
            del self._scattered[key]
        if key not in self._scattered:
            self._scattered[key] = (shared, self.client.scatter(shared, broadcast=True, hash=False))
        return self._scattered[key][1]

    def close(self) -> None:
        self._scattered.clear()
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(scheduler: str | None = None, workers: int = 2, processes: bool = True):
    """One worker process when ``workers == 1`` and no scheduler is given (serial, and a design that
    kills its process is a failed design), otherwise Dask.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running Dask scheduler (e.g. ``'tcp://host:8786'``); default a local cluster
        (or serial for one worker).
    workers : int
        Number of local Dask workers, one thread each (>= 1); 1 without a scheduler runs serially.
    processes : bool
        Local Dask workers as processes (True) or threads in this process.
    """
    if scheduler is None and workers == 1:
        return ProcessExecutor(1)
    return DaskExecutor(scheduler, workers, processes)


def killed_record(design: dict, reason: str, stage: str = "") -> list[Record]:
    """The failed record of a design whose evaluation killed its worker (what an executor returns for it).

    Parameters
    ----------
    design : dict of str to float
        The design.
    reason : str
        How the worker died (signal, exit code, KilledWorker).
    stage : str
        The stage that asked for the design.

    Returns
    -------
    list of Record
        One failed record, as :func:`evaluate_many` returns for a chunk of one.
    """
    return [Record(design_hash(design), dict(design), FAILED, {}, reason, 0.0, stage)]


@dataclass
class Counts:
    done: int = 0
    failed: int = 0


def chunked(items: list, executor, chunk: int | None) -> list[list]:
    if chunk is None:
        chunk = max(1, math.ceil(len(items) / (4 * executor.workers)))
        chunk = min(chunk, 8)
    return [items[i:i + chunk] for i in range(0, len(items), chunk)]


def run_designs(problem: Problem, designs: list[dict], journal: Journal, executor, *, stage: str = "",
                progress: Progress | None = None, chunk: int | None = None) -> list[Record]:
    """Records of ``designs`` (same order), evaluating only those the journal does not hold.

    Parameters
    ----------
    problem : Problem
        The design problem (variables, evaluators, goals).
    designs : list of dict
        Designs to evaluate, each variable name -> value; ``{}`` is the baseline.
    journal : Journal
        Holds finished records; designs already in it are not evaluated again, new records are added.
    executor : SerialExecutor, ProcessExecutor or DaskExecutor
        Where the evaluations run (:func:`make_executor`).
    stage : str
        Name of the stage (``'baseline'``, ``'doe'``, ...), kept in the records and passed to ``progress``.
    progress : callable, optional
        Called as ``progress(stage, done, running, failed, total)`` as chunks finish; default silent.
    chunk : int, optional
        Designs per task; default ``ceil(n / (4 workers))``, at most 8.
    """
    keys = [design_hash(d) for d in designs]
    pending, seen = [], set()
    for key, design in zip(keys, designs):
        if key not in journal and key not in seen:
            seen.add(key)
            pending.append(design)
    total = len(set(keys))
    counts = Counts(done=total - len(pending))
    counts.failed = sum(journal.get(k).status == FAILED for k in set(keys) if k in journal)
    report = progress or (lambda *_: None)
    report(stage, counts.done, 0, counts.failed, total)
    for records in executor.map_chunks(evaluate_many, problem, chunked(pending, executor, chunk), (stage,),
                                       crashed=killed_record):
        for record in records:
            journal.add(record)
            counts.done += 1
            counts.failed += record.status == FAILED
        report(stage, counts.done, total - counts.done, counts.failed, total)
    return [journal.get(k) for k in keys]
