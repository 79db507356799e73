"""Epsilon quality against scipy's qhull (an independent implementation) and analytic cases."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from primgrasp import quality


def qhull_epsilon(w: np.ndarray) -> float | None:
    """Distance from the origin to the nearest hull facet (qhull, no joggling); 0 when the origin
    is not strictly inside; None when qhull fails on the set."""
    try:
        hull = ConvexHull(w)
    except QhullError:
        return None
    offsets = -hull.equations[:, -1]  # facet: n.x + c = 0 with n outward: origin distance = -c
    return float(max(offsets.min(), 0.0))


def random_grasp(rng: np.random.Generator, n: int, mu: float) -> tuple[np.ndarray, np.ndarray]:
    """Contacts on a unit sphere with inward normals."""
    p = rng.normal(size=(n, 3))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    return p * 0.05, -p


def test_cross_polytope_epsilon_is_one_over_sqrt_six() -> None:
    w = np.vstack([np.eye(6), -np.eye(6)])
    assert quality.epsilon(w) == pytest.approx(1 / np.sqrt(6), rel=1e-12)


@pytest.mark.parametrize("seed", range(40))
def test_epsilon_equals_qhull_on_grasp_like_sets(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 12))
    mu = float(rng.uniform(0.1, 1.5))
    edges = int(rng.integers(4, 12))
    p, nrm = random_grasp(rng, n, mu)
    w = quality.grasp_wrenches(p, nrm, mu, [0, 0, 0], 0.05, edges)
    assert w.shape == (n * edges, 6)
    ref = qhull_epsilon(w)
    if ref is None:
        pytest.skip("qhull could not build this hull")
    ours = quality.epsilon(w)
    assert ours == pytest.approx(ref, rel=1e-9, abs=1e-12)
    assert (ours > 0) == (ref > 0)


def test_epsilon_is_invariant_under_translation_of_the_grasp() -> None:
    rng = np.random.default_rng(5)
    p, n = random_grasp(rng, 5, 0.5)
    cog = np.array([0.01, -0.02, 0.0])
    t = np.array([0.3, -1.0, 2.0])
    e0 = quality.epsilon(quality.grasp_wrenches(p, n, 0.5, cog, 0.07))
    e1 = quality.epsilon(quality.grasp_wrenches(p + t, n, 0.5, cog + t, 0.07))
    assert e0 > 0
    assert e1 == pytest.approx(e0, rel=1e-9)


def test_epsilon_is_nearly_invariant_under_rotation_of_the_grasp() -> None:
    # The pyramid's tangent basis is chosen per normal, so a rotated grasp gets a differently
    # rotated pyramid; with many edges the pyramid approaches the cone and the difference
    # vanishes (exact invariance with a co-rotated basis is tested in the Rust core).
    rng = np.random.default_rng(7)
    p, n = random_grasp(rng, 5, 0.5)
    cog = np.array([0.01, -0.02, 0.0])
    e0 = quality.epsilon(quality.grasp_wrenches(p, n, 0.5, cog, 0.07, edges=64))
    a = rng.normal(size=3)
    a /= np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    r = np.eye(3) + np.sin(0.7) * k + (1 - np.cos(0.7)) * k @ k
    t = np.array([0.3, -1.0, 2.0])
    e1 = quality.epsilon(
        quality.grasp_wrenches(p @ r.T + t, n @ r.T, 0.5, r @ cog + t, 0.07, edges=64)
    )
    assert e0 > 0
    assert e1 == pytest.approx(e0, rel=5e-3)


def test_contacts_on_one_face_give_zero() -> None:
    p = np.array([[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0, 0.02, 0.0], [0.01, 0.01, 0.0]])
    n = np.tile([0.0, 0.0, -1.0], (4, 1))
    assert quality.epsilon(quality.grasp_wrenches(p, n, 0.8, [0, 0, 0.03], 0.05)) == 0.0


def test_adding_a_contact_never_lowers_epsilon() -> None:
    rng = np.random.default_rng(3)
    p, n = random_grasp(rng, 8, 0.4)
    prev = 0.0
    for k in range(3, 9):
        e = quality.epsilon(quality.grasp_wrenches(p[:k], n[:k], 0.4, [0, 0, 0], 0.05))
        assert e >= prev - 1e-12
        prev = e


def test_bad_wrench_shape_is_an_error() -> None:
    with pytest.raises(ValueError, match=r"\(n, 6\)"):
        quality.epsilon(np.zeros((4, 5)))
