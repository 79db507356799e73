"""The Ray engine: each object is a Ray task (one CPU), on a local Ray instance or an
existing cluster. Ray schedules, ships and retries; nothing here is a scheduler of our own.

Workers get the objects' files as bytes when they may not see the driver's disk (a cluster
address was given), else their paths; they return rows, and the driver alone writes.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from primgrasp.batch.inputs import ObjectTask
from primgrasp.batch.job import ObjectOutcome, plan_object
from primgrasp.batch.local import failed_outcome
from primgrasp.batch.settings import BatchSettings

__all__ = ["import_ray", "run_ray"]

_WINDOW = 4  # tasks in flight per CPU of the cluster


def import_ray() -> Any:
    """The ``ray`` module, or an ImportError with the command that installs it."""
    try:
        import ray
    except ImportError as e:
        raise ImportError(
            "--ray needs Ray: pip install 'primgrasp[ray]' (or pip install 'ray[default]')"
        ) from e
    return ray


def run_ray(
    tasks: list[ObjectTask],
    settings: BatchSettings,
    key: str,
    *,
    address: str | None,
    num_cpus: int | None,
    ship_bytes: bool,
) -> Iterator[ObjectOutcome]:
    """Plan ``tasks`` as Ray tasks; yields each outcome as it completes.

    ``address`` None starts a local instance with ``num_cpus`` CPUs (unless Ray is already
    initialised in this process, which is then used as it is); else it is the cluster's
    address (``auto``, ``ray://HOST:PORT``, ``HOST:PORT``)."""
    ray = import_ray()
    started = False
    if not ray.is_initialized():
        if address is None:
            ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
        started = True
    try:
        remote = ray.remote(num_cpus=1, max_retries=1)(plan_object)
        settings_ref = ray.put(settings)
        cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        queue = list(reversed(tasks))
        running: dict[Any, ObjectTask] = {}
        while queue or running:
            while queue and len(running) < _WINDOW * cpus:
                t = queue.pop()
                t = t.with_payload() if ship_bytes else t
                running[remote.remote(t, settings_ref, key)] = t
            ready, _ = ray.wait(list(running), num_returns=1)
            for ref in ready:
                t = running.pop(ref)
                try:
                    yield ray.get(ref)
                except ray.exceptions.RayError as e:  # the worker died (twice: max_retries)
                    msg = " ".join(str(e).split())[:300]
                    yield failed_outcome(t, settings, key, f"worker: {type(e).__name__}: {msg}")
    finally:
        if started:
            ray.shutdown()
