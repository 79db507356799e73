"""Batches on Ray (primgrasp.batch.ray_pool): a local instance with 2 CPUs gives the local
pool's rows, with the workers reading the objects' files or receiving them as bytes."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
import ray  # a test dependency (the ray extra, in test): missing, these tests fail

import primgrasp as pg
from conftest import BATCH_OBJECTS, BATCH_SETTINGS, comparable


@pytest.fixture(scope="module")
def ray_local() -> Iterator[None]:
    """One local Ray instance with 2 CPUs for this module."""
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.mark.parametrize("ship", ["paths", "bytes"])
def test_ray_gives_the_local_pools_rows(
    ray_local: None, tmp_path: Path, batch_inputs: list[str], local_dataset: Path, ship: str
) -> None:
    out = tmp_path / "ray"
    r = pg.batch.run(batch_inputs, out, ray=True, ship=ship, **BATCH_SETTINGS)
    assert (r.planned, r.failed) == (BATCH_OBJECTS + 1, 1) and r.engine.startswith("ray")
    a, b = pg.dataset.load(out), pg.dataset.load(local_dataset)
    assert a.grasps.num_rows == b.grasps.num_rows > 0
    assert comparable(a.grasps) == comparable(b.grasps)
    assert comparable(a.objects) == comparable(b.objects)
    assert a.objects["error"].to_pylist()[-1].startswith("load: ")
