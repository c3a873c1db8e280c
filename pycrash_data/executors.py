"""The one Executor seam: run a function over many items serially, in a process pool, or on Dask.

Every bulk operation of the package (ingestion, population reconstructions) goes through
:func:`make_executor`, so the same code runs in this process, on the cores of one machine or on a
Dask distributed cluster::

    with make_executor("process", workers=4) as ex:
        for result in ex.map(parse_one, paths):              # as they complete
            ...
        results = list(ex.map(simulate, cases, ordered=True))  # in input order

``fn`` must be picklable (a module-level function) and so must the items and results; ``fn`` runs in
another process for ``process`` and ``dask``. An exception raised by ``fn`` is re-raised when its
result is reached in the iteration. Kinds:

``serial``
    In this process, one item after another (deterministic, easiest to debug).
``process``
    A local pool of ``workers`` processes (default: the number of CPU cores), started with the
    ``forkserver`` method where available so that workers never inherit open database handles.
``dask``
    A Dask distributed cluster: the scheduler at ``scheduler`` (``tcp://host:8786``), else a
    ``LocalCluster`` of ``workers`` single-threaded worker processes started for the executor's
    lifetime. Functions that write files must then write to storage the workers share.

Every kind runs ``fn`` with the objects that existed before it out of the garbage collector's sight
(:func:`~pycrash_data.gc_scope.long_lived_frozen`): a full collection of a worker with the numeric
stack loaded costs 70-120 ms, and would otherwise come round every few items.
"""

from __future__ import annotations

import multiprocessing
import os
from abc import ABC, abstractmethod
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from functools import partial
from types import TracebackType
from typing import Any

from pycrash_data.gc_scope import long_lived_frozen

EXECUTOR_KINDS = ("serial", "process", "dask")


def _frozen_call(fn: Callable[[Any], Any], item: Any) -> Any:
    """``fn(item)`` with the worker's long-lived objects frozen (module level: picklable)."""
    with long_lived_frozen():
        return fn(item)


class Executor(ABC):
    """Runs ``fn`` over items; use as a context manager so workers are shut down."""

    kind: str = ""

    def __init__(self, workers: int | None = None):
        self.workers = workers or os.cpu_count() or 1

    @abstractmethod
    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], *, ordered: bool = False) -> Iterator[Any]:
        """Yield ``fn(item)`` for every item: as they complete, or in input order if ``ordered``."""

    def close(self) -> None:
        """Release the workers."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, exc_type: type | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.close()


class SerialExecutor(Executor):
    """Runs everything in the calling process, in input order."""

    kind = "serial"

    def __init__(self, workers: int | None = None):
        super().__init__(1)

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], *, ordered: bool = False) -> Iterator[Any]:
        with long_lived_frozen():  # also over the caller's work between items
            for item in items:
                yield fn(item)


class ProcessExecutor(Executor):
    """A pool of local worker processes."""

    kind = "process"

    def __init__(self, workers: int | None = None):
        super().__init__(workers)
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
        self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=context)

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], *, ordered: bool = False) -> Iterator[Any]:
        # A future is dropped once its result is yielded, so memory holds the results not yet
        # consumed rather than every result of the run.
        queue = deque(self._pool.submit(_frozen_call, fn, item) for item in items)
        remaining = set(queue)
        stream = (queue.popleft() for _ in range(len(queue))) if ordered else as_completed(remaining)
        if not ordered:
            queue.clear()
        try:
            for future in stream:
                remaining.discard(future)
                yield future.result()
        finally:
            for future in remaining:
                future.cancel()

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor(Executor):
    """A Dask distributed client: to ``scheduler``, or to a LocalCluster it starts."""

    kind = "dask"

    def __init__(self, workers: int | None = None, scheduler: str | None = None):
        super().__init__(workers)
        try:
            import logging

            from distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - dask is a declared extra
            raise RuntimeError("--executor dask needs dask[distributed]: pip install 'pycrash-data[dask]'") from exc
        self._cluster = None
        if scheduler:
            self._client = Client(scheduler)
        else:
            # dashboard_address=None does not switch the HTTP server off (dask/distributed#8136):
            # ":0" takes a free port, so two local clusters never fight over 8787
            self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                         dashboard_address=":0", silence_logs=logging.ERROR)
            self._client = Client(self._cluster)

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], *, ordered: bool = False) -> Iterator[Any]:
        from distributed import as_completed as dask_as_completed

        futures = self._client.map(partial(_frozen_call, fn), list(items), pure=False)
        pending = set(futures)
        try:
            for future in (futures if ordered else dask_as_completed(futures)):
                result = future.result()
                # released once consumed, so the cluster holds only the results not yet yielded
                pending.discard(future)
                future.release()
                yield result
        finally:
            if pending:
                self._client.cancel(list(pending))

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(kind: str = "process", *, workers: int | None = None, scheduler: str | None = None) -> Executor:
    """Create an executor.

    Parameters
    ----------
    kind : str
        ``"serial"``, ``"process"`` or ``"dask"``.
    workers : int, optional
        Number of worker processes (default: the number of CPU cores; ignored for ``serial``).
    scheduler : str, optional
        Dask scheduler address; only for ``kind="dask"`` (default: start a LocalCluster).

    Returns
    -------
    Executor
    """
    if kind not in EXECUTOR_KINDS:
        raise ValueError(f"executor must be one of {', '.join(EXECUTOR_KINDS)}, got {kind!r}")
    if scheduler and kind != "dask":
        raise ValueError("a scheduler address is only used with the dask executor")
    if kind == "serial":
        return SerialExecutor()
    if kind == "process":
        return ProcessExecutor(workers)
    return DaskExecutor(workers, scheduler)
