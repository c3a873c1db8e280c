"""Bulk jobs keep Python's garbage collector off the objects that existed before they started.

A full collection scans every tracked object: with numpy, pyarrow, duckdb and numba loaded that is
about 150,000 objects and 70-90 ms, and it comes round every few tests of an ingestion, longer than
the test's own parsing. None of those objects (modules, functions, types, caches) becomes garbage
during a job, so :func:`long_lived_frozen` moves them out of the collector's sight for the job's
duration (:func:`gc.freeze`) and gives them back afterwards (:func:`gc.unfreeze`); objects the job
creates are collected as usual. Nested and concurrent uses (threads of one worker) share one freeze:
the first to enter freezes, the last to leave unfreezes.

Public API (stable): :func:`long_lived_frozen`.
"""

from __future__ import annotations

import gc
import threading
from collections.abc import Iterator
from contextlib import contextmanager

_LOCK = threading.Lock()
_DEPTH = 0


@contextmanager
def long_lived_frozen() -> Iterator[None]:
    """Context in which the objects tracked at entry are not scanned by the garbage collector."""
    global _DEPTH
    with _LOCK:
        if _DEPTH == 0:
            gc.freeze()
        _DEPTH += 1
    try:
        yield
    finally:
        with _LOCK:
            _DEPTH -= 1
            if _DEPTH == 0:
                gc.unfreeze()
