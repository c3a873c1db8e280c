"""long_lived_frozen: objects older than a bulk job are out of the collector's sight during it, and only then."""

from __future__ import annotations

import gc
import threading
import weakref

from pycrash_data.executors import make_executor
from pycrash_data.gc_scope import long_lived_frozen


class _Node:
    def __init__(self) -> None:
        self.me = self  # a reference cycle: only the cyclic collector frees it


def _cycle() -> weakref.ref:
    return weakref.ref(_Node())


def test_old_objects_frozen_for_the_scope_new_garbage_still_collected():
    assert gc.get_freeze_count() == 0
    old = _Node()
    old_ref = weakref.ref(old)
    with long_lived_frozen():
        assert gc.get_freeze_count() > 0
        del old  # garbage now, but it existed at entry: frozen, not collected
        gc.collect()
        assert old_ref() is not None
        new_ref = _cycle()  # garbage made inside the scope is collected as usual
        gc.collect()
        assert new_ref() is None
    assert gc.get_freeze_count() == 0
    gc.collect()
    assert old_ref() is None


def test_nested_and_concurrent_scopes_share_one_freeze():
    entered, leave = threading.Event(), threading.Event()

    def other() -> None:
        with long_lived_frozen():
            entered.set()
            leave.wait(10)

    with long_lived_frozen():
        with long_lived_frozen():
            pass
        assert gc.get_freeze_count() > 0  # the inner exit did not unfreeze
        thread = threading.Thread(target=other)
        thread.start()
        assert entered.wait(10)
    assert gc.get_freeze_count() > 0  # the other thread is still inside
    leave.set()
    thread.join(10)
    assert gc.get_freeze_count() == 0


def _frozen_in_worker(_: int) -> bool:
    return gc.get_freeze_count() > 0


def test_every_executor_runs_its_items_frozen():
    assert gc.get_freeze_count() == 0
    for kind in ("serial", "process"):
        with make_executor(kind, workers=1) as ex:
            assert list(ex.map(_frozen_in_worker, [1, 2], ordered=True)) == [True, True]
    assert gc.get_freeze_count() == 0
