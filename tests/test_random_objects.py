"""Procedural objects (primgrasp.examples.random_objects): deterministic, closed, hand-sized,
every kind, each with a primitive model that plans."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import primgrasp as pg
from primgrasp.examples import random_objects, write_scenes
from primgrasp.examples.random_objects import KINDS


def test_deterministic_and_prefix_stable() -> None:
    a, b = random_objects(12, seed=3), random_objects(5, seed=3)
    for x, y in zip(a, b, strict=False):
        assert x.name == y.name and x.primitives == y.primitives
        assert np.array_equal(x.mesh.vertices, y.mesh.vertices)
        assert np.array_equal(x.mesh.faces, y.mesh.faces)
    other = random_objects(5, seed=4)
    assert [o.name for o in other] != [o.name for o in b] or any(
        not np.array_equal(x.mesh.vertices, y.mesh.vertices) for x, y in zip(other, b, strict=True)
    )


def test_closed_hand_sized_every_kind() -> None:
    objs = random_objects(40, seed=0)
    assert {o.kind for o in objs} == set(KINDS)
    for o in objs:
        assert o.mesh.is_watertight and o.mesh.is_winding_consistent and o.mesh.volume > 0, o
        assert 0.02 <= o.mesh.extents.min() and o.mesh.extents.max() <= 0.2, o
        assert o.mass > 0 and o.primitives
    with pytest.raises(ValueError, match="n: expected a count"):
        random_objects(-1)


def test_scene_files_load_and_plan(tmp_path: Path) -> None:
    objs = random_objects(4, seed=1)
    paths = write_scenes(objs, tmp_path)
    for o, p in zip(objs, paths, strict=True):
        scene = pg.load_scene(p)
        assert scene.object.name == o.name and len(scene.object.primitives) == len(o.primitives)
        assert np.allclose(scene.object.mesh.vertices, o.mesh.vertices, atol=1e-7)
        r = pg.plan(scene, hand="parallel_jaw", density="coarse", threads=1)
        assert r.summary.tested > 0
