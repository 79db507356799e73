"""The local engine: a pool of worker processes on this machine, one plan (one thread) each.

Tasks go out through a bounded window (a few per worker), so memory stays flat however many
objects there are. A worker that dies (a crash in native code, out of memory) breaks the pool:
the objects it held are tried once more in a fresh pool, and an object that kills a worker
twice is recorded as that error.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from primgrasp.batch.inputs import ObjectTask
from primgrasp.batch.job import ObjectOutcome, plan_object
from primgrasp.batch.settings import BatchSettings

__all__ = ["default_workers", "failed_outcome", "run_local"]

_WINDOW = 4  # tasks in flight per worker


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


def failed_outcome(
    task: ObjectTask, settings: BatchSettings, key: str, error: str
) -> ObjectOutcome:
    """The outcome of an object whose worker never returned."""
    from primgrasp.batch.job import base_row
    from primgrasp.batch.schema import GRASP_SCHEMA

    row = base_row(task, settings, key)
    row.update(error=error, hand=settings.hand, worker=None)
    return ObjectOutcome(task, row, GRASP_SCHEMA.empty_table())


def _pool(workers: int) -> ProcessPoolExecutor:
    # forkserver: workers start from a clean process that has imported the planner once, not
    # from a fork of a driver with threads (rich's refresh, pyarrow's pools).
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(["primgrasp.batch.job", "primgrasp.fitting"])
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx)


def run_local(
    tasks: list[ObjectTask], settings: BatchSettings, key: str, *, workers: int
) -> Iterator[ObjectOutcome]:
    """Plan ``tasks`` on ``workers`` processes; yields each outcome as it completes."""
    queue = list(reversed(tasks))
    tries: dict[int, int] = {}
    pool = _pool(workers)
    running: dict[Future[ObjectOutcome], ObjectTask] = {}
    try:
        while queue or running:
            while queue and len(running) < _WINDOW * workers:
                t = queue.pop()
                running[pool.submit(plan_object, t, settings, key)] = t
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            broken = False
            for f in done:
                t = running.pop(f)
                try:
                    yield f.result()
                except BrokenProcessPool:
                    broken = True
                    tries[t.index] = tries.get(t.index, 0) + 1
                    if tries[t.index] >= 2:
                        yield failed_outcome(
                            t,
                            settings,
                            key,
                            "worker: the worker process died twice while planning this object"
                            " (a crash in native code, or out of memory)",
                        )
                    else:
                        queue.append(t)
            if broken:
                for f, t in running.items():  # (all of them fail with the pool)
                    f.cancel()
                    queue.append(t)
                running.clear()
                pool.shutdown(wait=False, cancel_futures=True)
                pool = _pool(workers)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
