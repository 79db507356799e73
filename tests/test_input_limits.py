"""Input at the edges of what the API accepts: too large, of the wrong kind, or at extreme
magnitudes. Each is either refused with an error naming the argument and what was expected, or
handled exactly; never a crash, a Rust panic or a silently wrong result."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import primgrasp as pg
from primgrasp import _core, quality
from primgrasp.typed import MAX_FRICTION_EDGES, MAX_THREADS

P = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
N = -P
C = [0.0, 0.0, 0.0]


def test_the_python_limits_mirror_the_core() -> None:
    assert MAX_FRICTION_EDGES == _core.MAX_FRICTION_EDGES
    assert MAX_THREADS == _core.MAX_THREADS


@pytest.mark.parametrize("edges", [2, -1, MAX_FRICTION_EDGES + 1, 2**40])
def test_edge_counts_out_of_range_are_refused(edges: int) -> None:
    with pytest.raises(ValueError, match=rf"edges: expected 3 to {MAX_FRICTION_EDGES}"):
        quality.grasp_wrenches(P, N, 0.5, C, 1.0, edges)
    with pytest.raises(ValueError, match="edges: expected 3 to"):
        quality.grasp_quality(P, N, 0.5, C, 1.0, edges)


@pytest.mark.parametrize("edges", [3.7, "8", True])
def test_edge_counts_must_be_integers(edges: object) -> None:
    with pytest.raises(TypeError, match="edges: expected an integer"):
        quality.grasp_wrenches(P, N, 0.5, C, 1.0, edges)  # type: ignore[arg-type]


def test_the_most_edges_still_work() -> None:
    w = quality.grasp_wrenches(P, N, 0.5, C, 1.0, MAX_FRICTION_EDGES)
    assert w.shape == (6 * MAX_FRICTION_EDGES, 6)
    # The finer pyramid contains the 8-edge one (same first edge, every 128th edge in common).
    assert quality.epsilon(w) >= quality.epsilon(quality.grasp_wrenches(P, N, 0.5, C, 1.0)) > 0


def test_complex_and_text_input_is_a_type_error() -> None:
    w = quality.grasp_wrenches(P, N, 0.5, C, 1.0)
    with pytest.raises(TypeError, match="wrenches: expected real numbers"):
        quality.epsilon(w + 1j)
    with pytest.raises(TypeError, match="points: expected real numbers"):
        quality.grasp_wrenches(P.astype(str), N, 0.5, C, 1.0)
    with pytest.raises(TypeError, match="friction: expected real numbers"):
        quality.grasp_wrenches(P, N, "0.5", C, 1.0)  # type: ignore[arg-type]
    # Integer and boolean arrays are real numbers.
    assert quality.epsilon(np.vstack([np.eye(6, dtype=int), -np.eye(6, dtype=int)])) > 0


@pytest.mark.parametrize("size", [1e-200, 1e200])
def test_normals_of_any_magnitude_are_normalised(size: float) -> None:
    ref = quality.grasp_wrenches(P, N, 0.5, C, 1.0)
    np.testing.assert_allclose(quality.grasp_wrenches(P, N * size, 0.5, C, 1.0), ref, atol=1e-15)


@pytest.mark.parametrize("k", [1e-300, 1e200])
def test_linf_epsilon_scales_with_extreme_wrenches(k: float) -> None:
    # epsilon is homogeneous of degree 1 in the wrenches, down to 1e-300 and up to 1e200.
    rng = np.random.default_rng(3)
    groups = [rng.normal(size=(4, 6)) for _ in range(4)]
    e = quality.minkowski_epsilon(groups)
    assert e > 0
    assert quality.minkowski_epsilon([g * k for g in groups]) == pytest.approx(e * k, rel=1e-9)


def test_linf_is_at_least_l1_at_huge_friction() -> None:
    mu = 1e154
    l1 = quality.grasp_quality(P, N, mu, C, 1.0)
    assert l1 > 0
    assert quality.epsilon_linf(P, N, mu, C, 1.0) >= l1 * (1 - 1e-9)


def test_wrench_sets_beyond_the_index_limit_are_refused() -> None:
    p = np.tile(P, (2**13, 1))  # 49 152 contacts x 1024 edges > 2^25 wrenches
    with pytest.raises(ValueError, match="at most 33554431"):
        quality.grasp_wrenches(p, -p, 0.5, C, 1.0, MAX_FRICTION_EDGES)
    # (a measure refuses far fewer, up front: see test_hostile_quality.py)
    with pytest.raises(ValueError, match="more than the 65536 this measure accepts"):
        quality.grasp_quality(p, -p, 0.5, C, 1.0, MAX_FRICTION_EDGES)


def _mug_with(**changes: object) -> pg.Scene:
    s = pg.example_scene("mug")
    prim = dataclasses.replace(s.object.primitives[0], **changes)
    obj = dataclasses.replace(s.object, primitives=(prim, *s.object.primitives[1:]))
    return dataclasses.replace(s, object=obj)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {"wxyz": (0.0, 0.0, 0.0, 0.0)},
            r"example:mug: object\.primitives\[0\]\.pose\.wxyz: expected a unit quaternion",
        ),
        (
            {"wxyz": (np.nan, 0.0, 0.0, 0.0)},
            r"example:mug: object\.primitives\[0\]\.pose\.wxyz: expected a unit quaternion",
        ),
        (
            {"position": (np.nan, 0.0, 0.0)},
            r"example:mug: object\.primitives\[0\]\.pose\.position: expected finite metres",
        ),
        (
            {"position": (1e300, 0.0, 0.0)},
            r"example:mug: object\.primitives\[0\]\.pose\.position: expected finite metres",
        ),
    ],
)
def test_bad_poses_of_code_built_scenes_are_value_errors(changes: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        pg.plan(_mug_with(**changes), threads=1)
    with pytest.raises(ValueError, match=message):
        pg.generate_candidates(_mug_with(**changes))


def test_bad_cog_and_obstacle_are_value_errors() -> None:
    s = pg.example_scene("mug")
    with pytest.raises(ValueError, match=r"cog: expected finite metres"):
        pg.plan(dataclasses.replace(s, object=dataclasses.replace(s.object, cog=(np.nan, 0, 0))))
    w = pg.example_scene("mug-workcell")
    ob = w.workcell.obstacles[0]
    bad = dataclasses.replace(ob, wxyz=(0.0, 0.0, 0.0, 0.0))
    cell = dataclasses.replace(w.workcell, obstacles=(bad, *w.workcell.obstacles[1:]))
    with pytest.raises(
        ValueError,
        match=r"example:mug-workcell: obstacles\[0\]\.pose\.wxyz: expected a unit quaternion",
    ):
        pg.plan(dataclasses.replace(w, workcell=cell), threads=1)


def test_huge_sampling_is_refused_before_it_is_generated() -> None:
    huge = pg.Sampling(planes=4001, divisions=4000, rotations=4000, flips=2)
    with pytest.raises(ValueError, match="at most 1000000 are accepted"):
        pg.generate_candidates(_mug_with(sampling=huge))
    with pytest.raises(ValueError, match="at most 1000000 are accepted"):
        pg.plan(_mug_with(sampling=huge), threads=1)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"threads": MAX_THREADS + 1}, "threads: expected 0 .one per core. to 1024"),
        ({"threads": 2.0}, "threads: expected an integer"),
        ({"friction_edges": 2**40}, "friction_edges: expected 3 to 1024"),
        ({"friction_edges": -1}, "friction_edges: must be >= 0"),
        ({"threads": -1}, "threads: must be >= 0"),
    ],
)
def test_bad_plan_options_name_the_option(kwargs: dict, message: str) -> None:
    # An option is the planner's, not the scene's: a PlanError (a PrimgraspError, a ValueError).
    with pytest.raises(pg.PlanError, match=message) as e:
        pg.plan(pg.example_scene("mug"), **kwargs)
    assert not isinstance(e.value, pg.SceneError)


def test_bad_sampling_counts_name_the_field() -> None:
    bad = pg.Sampling(planes=-1, divisions=8, rotations=4, flips=2)
    with pytest.raises(pg.SceneError, match=r"primitives\[0\]\.sampling\.planes: must be >= 0"):
        pg.plan(_mug_with(sampling=bad))


def test_a_failing_progress_callback_hands_its_error_back_and_is_not_called_again() -> None:
    # (That the workers stop early is plan_cancellable's test in the Rust core.)
    calls = []

    def progress(done: int, total: int) -> None:
        calls.append(done)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        pg.plan(pg.example_scene("flask"), threads=2, progress=progress)
    assert len(calls) == 1
