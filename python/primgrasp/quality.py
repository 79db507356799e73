"""Grasp quality for anyone's contacts: wrench sets and the Ferrari-Canny epsilon.

Conventions: a contact is a point (3,) in metres, a unit normal (3,) pointing *into* the
object and a friction coefficient. Each friction cone is a pyramid of ``edges`` force vectors
with unit normal component (the L1 grasp wrench space); a wrench is (force (3,), torque (3,)),
the torque taken about ``center`` and divided by ``max_radius`` so both parts are
dimensionless. A wrench set is an array (n, 6).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from primgrasp import _core


def _wrench_array(wrenches: ArrayLike) -> np.ndarray:
    w = np.ascontiguousarray(wrenches, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != 6:
        raise ValueError(f"wrenches: expected shape (n, 6), got {w.shape}")
    return w


def grasp_wrenches(
    points: ArrayLike,
    normals: ArrayLike,
    friction: ArrayLike | float,
    center: ArrayLike,
    max_radius: float,
    edges: int = 8,
) -> np.ndarray:
    """The contact wrenches (n * edges, 6) of contacts at ``points`` (n, 3) with inward
    ``normals`` (n, 3) and ``friction`` (n,) or a scalar; torques about ``center`` (3,) divided
    by ``max_radius`` (m). A frictionless contact gives its single normal wrench."""
    p = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    n = np.ascontiguousarray(normals, dtype=np.float64).reshape(-1, 3)
    mu = np.broadcast_to(np.asarray(friction, dtype=np.float64), (len(p),)).copy()
    c = np.asarray(center, dtype=np.float64).reshape(3)
    return _core.grasp_wrenches(p, n, mu, [float(x) for x in c], float(max_radius), int(edges))


def epsilon(wrenches: ArrayLike) -> float:
    """Ferrari-Canny epsilon of a wrench set (n, 6): the distance from the origin to the nearest
    facet of its convex hull, 0 when the origin is not strictly inside (no force closure)."""
    w = _wrench_array(wrenches)
    return _core.epsilon(w)[0]


def weakest_wrench(wrenches: ArrayLike) -> np.ndarray | None:
    """The unit direction (6,) of the hull facet nearest the origin (the hardest wrench to
    resist), or None without force closure."""
    w = _wrench_array(wrenches)
    d = _core.epsilon(w)[1]
    return None if d is None else np.asarray(d)


def is_force_closure(wrenches: ArrayLike) -> bool:
    """True when the origin is strictly inside the convex hull of the wrenches."""
    return epsilon(wrenches) > 0.0
