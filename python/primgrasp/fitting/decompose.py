"""Approximate convex decomposition of a mesh into parts, through CoACD or V-HACD (PyPI).

Both backends are deterministic: CoACD is seeded, V-HACD runs synchronously. Each part is the
convex hull of a piece of the mesh, returned as (vertices (n, 3), faces (m, 3)). The parts only
seed the primitive fits (``primgrasp.fitting.fit_primitives``), so fast settings are used.
"""

from __future__ import annotations

import numpy as np
import trimesh

from primgrasp.extras import require

__all__ = ["BACKENDS", "decompose"]

#: Decomposition backends: ``coacd`` (the dependency) and ``vhacd`` (optional, vhacdx).
BACKENDS: tuple[str, ...] = ("coacd", "vhacd")

Part = tuple[np.ndarray, np.ndarray]


def _coacd(mesh: trimesh.Trimesh, seed: int, threshold: float) -> list[Part]:
    coacd = require("coacd", "fitting primitives to a mesh")

    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=int)),
        threshold=threshold,
        preprocess_mode="off",
        resolution=1000,
        mcts_nodes=12,
        mcts_iterations=60,
        mcts_max_depth=2,
        seed=seed,
    )
    return [(np.asarray(v, dtype=float), np.asarray(f, dtype=np.int64)) for v, f in parts]


def _vhacd(mesh: trimesh.Trimesh, max_parts: int) -> list[Part]:
    import vhacdx

    hulls = vhacdx.compute_vhacd(
        np.asarray(mesh.vertices, dtype=float),
        np.asarray(mesh.faces, dtype=np.uint32),
        maxConvexHulls=max_parts,
        resolution=50_000,
        minimumVolumePercentErrorAllowed=2.0,
        asyncACD=False,
    )
    return [(np.asarray(v, dtype=float), np.asarray(f, dtype=np.int64)) for v, f in hulls]


def decompose(
    mesh: trimesh.Trimesh,
    *,
    backend: str = "coacd",
    seed: int = 0,
    threshold: float = 0.08,
    max_parts: int = 24,
) -> list[Part]:
    """Split ``mesh`` into nearly convex parts, each as its hull's (vertices, faces).

    Args:
        mesh: the object's triangle mesh (m).
        backend: ``coacd`` or ``vhacd``.
        seed: CoACD's random seed (the result is the same on every run for a seed).
        threshold: CoACD's concavity threshold (a fraction of the mesh's size): larger, fewer parts.
        max_parts: V-HACD's number of hulls.

    Raises:
        ValueError: for an unknown backend.
        ImportError: when the backend's package is not installed.
    """
    if backend == "coacd":
        return _coacd(mesh, seed, threshold)
    if backend == "vhacd":
        return _vhacd(mesh, max_parts)
    raise ValueError(f"backend: expected one of {', '.join(BACKENDS)}, got {backend!r}")
