"""Evaluating designs in worker processes of this machine, so that a design that kills its process
does not kill the study.

An evaluation can end its process where no Python ``except`` reaches: a segfault in compiled
code, the kernel's out-of-memory killer (SIGKILL), ``os._exit`` in a plug-in evaluator. Run in the
study's own process (:class:`~roadload.study.SerialExecutor`), that is the end of the study; here
each design goes alone to a worker process, the parent waits on the worker's pipe and its process
sentinel together, and a worker that dies is known to have died on the one design it held. That
design becomes a failed result with the reason (the signal or exit code), the worker is replaced,
and the other designs go on. Workers are forked from the study process where the platform allows
it, so compiled kernels and registered evaluators come with them.
"""

from __future__ import annotations

import multiprocessing
import signal
import sys
from collections import deque
from multiprocessing.connection import wait

from roadload.errors import InputError, RoadloadError


def death_reason(exitcode: int | None) -> str:
    """Why a worker process ended, in words: its signal (SIGSEGV, SIGKILL, ...) or exit code.

    Parameters
    ----------
    exitcode : int or None
        ``multiprocessing.Process.exitcode``: negative for a signal.

    Returns
    -------
    str
        One sentence for the journal's reason column.
    """
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        hint = {"SIGKILL": " (as the out-of-memory killer sends)", "SIGSEGV": " (a segmentation fault)",
                "SIGABRT": " (an abort in compiled code)"}.get(name, "")
        return f"WorkerDied: the evaluation killed its worker process with {name}{hint}"
    return f"WorkerDied: the evaluation ended its worker process (exit code {exitcode})"


def _serve(conn, function, shared, extra) -> None:
    """The worker's loop: one item at a time from the pipe, its result (or its exception) back."""
    while True:
        task = conn.recv()
        if task is None:
            return
        ticket, item = task
        try:
            reply = ("ok", ticket, function(shared, [item], *extra))
        except Exception as exc:  # noqa: BLE001 - sent back and raised in the study's process
            reply = ("error", ticket, exc)
        try:
            conn.send(reply)
        except Exception as exc:  # noqa: BLE001 - a result that cannot be pickled
            conn.send(("error", ticket, RoadloadError(f"{type(exc).__name__}: {exc}")))


class _Worker:
    def __init__(self, context, function, shared, extra) -> None:
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child, function, shared, extra), daemon=True)
        self.process.start()
        child.close()
        self.ticket = None  # (chunk index, position) of the item it holds
        self.item = None

    def stop(self) -> None:
        try:
            self.conn.send(None)
        except OSError:
            pass
        self.process.join(timeout=5)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.conn.close()


class ProcessExecutor:
    """Evaluate in ``workers`` processes of this machine, each item of a chunk on its own.

    A design whose evaluation kills its worker (segfault, out-of-memory kill, ``os._exit``) is
    returned as ``crashed(item, reason, *extra)`` and the others go on; ``workers=1`` is the
    serial study that survives such a design.

    Parameters
    ----------
    workers : int
        Worker processes (>= 1).
    """

    def __init__(self, workers: int = 1) -> None:
        if workers < 1:
            raise InputError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        methods = multiprocessing.get_all_start_methods()
        self._context = multiprocessing.get_context("fork" if "fork" in methods and sys.platform != "darwin"
                                                    else "spawn")

    def map_chunks(self, function, shared, chunks, extra, crashed=None):
        """``function(shared, [item], *extra)`` for each item, gathered per chunk, yielded as chunks complete.

        Parameters
        ----------
        function : callable
            Called as ``function(shared, [item], *extra)`` in a worker; returns a list (the item's results).
        shared : object
            The object every call shares (the problem).
        chunks : iterable of list
            The chunks of work (lists of items, e.g. designs).
        extra : tuple
            Further arguments of every call.
        crashed : callable, optional
            ``crashed(item, reason, *extra)`` -> the list standing for the results of an item whose
            evaluation killed its worker; without it such a death raises
            :class:`~roadload.errors.RoadloadError`.
        """
        chunks = [list(c) for c in chunks]
        results = [[None] * len(c) for c in chunks]
        missing = [len(c) for c in chunks]
        queue = deque((i, j) for i, c in enumerate(chunks) for j in range(len(c)))
        pool: list[_Worker] = []
        try:
            while queue or any(w.ticket is not None for w in pool):
                while queue and len(pool) < min(self.workers, len(queue) + len(pool)):
                    pool.append(_Worker(self._context, function, shared, extra))
                for k, worker in enumerate(pool):
                    if worker.ticket is None and queue and not worker.process.is_alive():  # died between items
                        worker.stop()
                        pool[k] = worker = _Worker(self._context, function, shared, extra)
                    if worker.ticket is None and queue:
                        worker.ticket = queue.popleft()
                        worker.item = chunks[worker.ticket[0]][worker.ticket[1]]
                        worker.conn.send((worker.ticket, worker.item))
                busy = [w for w in pool if w.ticket is not None]
                ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
                for worker in busy:
                    if worker.conn not in ready and worker.process.sentinel not in ready:
                        continue
                    reply = self._reply(worker)
                    i, j = worker.ticket
                    if reply is None:  # the process died holding this item
                        worker.process.join()
                        reason = death_reason(worker.process.exitcode)
                        if crashed is None:
                            raise RoadloadError(f"{reason}; item {worker.item!r}")
                        pool.remove(worker)
                        worker.conn.close()
                        results[i][j] = crashed(worker.item, reason, *extra)
                    else:
                        kind, _, value = reply
                        if kind == "error":
                            raise value
                        results[i][j] = value
                        worker.ticket = worker.item = None
                    missing[i] -= 1
                    if missing[i] == 0:
                        yield [r for part in results[i] for r in part]
        finally:
            for worker in pool:
                if worker.ticket is not None:  # abandoned mid-item (the consumer stopped): no waiting
                    worker.process.kill()
                worker.stop()

    @staticmethod
    def _reply(worker: _Worker):
        """The worker's reply, or None when its process died without one."""
        try:
            if worker.conn.poll():
                return worker.conn.recv()
        except (EOFError, OSError):
            return None
        return None

    def close(self) -> None:
        """Nothing to release: the workers live for one ``map_chunks`` call."""
