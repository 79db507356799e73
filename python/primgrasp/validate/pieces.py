"""The object as convex pieces for MuJoCo, which collides meshes through their convex hulls.

A convex mesh (its volume within ``CONVEX_TOLERANCE`` of its hull's) is its own single piece;
any other is split by CoACD with the settings the primitive fitting uses
(:func:`primgrasp.fitting.decompose.decompose`, seeded: the same pieces on every run). The
pieces are cached per mesh (a hash of its vertices and faces) in memory and, when
``PRIMGRASP_CACHE`` or ``~/.cache/primgrasp`` is writable, on disk, since a decomposition takes
seconds and every grasp of a result shares it. Each piece is (vertices (n, 3) m, object frame).
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

import numpy as np
import trimesh

__all__ = ["CONVEX_TOLERANCE", "convex_pieces"]

#: A mesh whose volume is within this fraction of its convex hull's is taken as convex.
CONVEX_TOLERANCE: float = 0.002

#: Bump when the decomposition settings change, so that cached pieces are recomputed.
_CACHE_VERSION = 1


def _key(mesh: trimesh.Trimesh) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    h.update(str(_CACHE_VERSION).encode())
    return h.hexdigest()[:32]


def _cache_dir() -> Path | None:
    root = os.environ.get("PRIMGRASP_CACHE")
    base = Path(root) if root else Path.home() / ".cache" / "primgrasp"
    d = base / "validate-pieces"
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return d if os.access(d, os.W_OK) else None


def _is_convex(mesh: trimesh.Trimesh) -> bool:
    if not mesh.is_watertight:
        return False
    hull = mesh.convex_hull.volume
    return hull > 0 and abs(hull - abs(mesh.volume)) <= CONVEX_TOLERANCE * hull


def _decompose(mesh: trimesh.Trimesh) -> list[np.ndarray]:
    if _is_convex(mesh):
        return [np.asarray(mesh.vertices, dtype=np.float64)]
    from primgrasp.fitting.decompose import decompose

    return [np.asarray(v, dtype=np.float64) for v, _ in decompose(mesh)]


@functools.lru_cache(maxsize=16)
def _cached(key: str, vertices: bytes, faces: bytes) -> tuple[np.ndarray, ...]:
    d = _cache_dir()
    path = None if d is None else d / f"{key}.npz"
    if path is not None and path.is_file():
        try:
            with np.load(path) as z:
                return tuple(z[k] for k in sorted(z.files, key=lambda s: int(s[1:])))
        except (OSError, ValueError, KeyError):
            pass  # a damaged cache entry: recompute it
    v = np.frombuffer(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.frombuffer(faces, dtype=np.int64).reshape(-1, 3)
    pieces = tuple(_decompose(trimesh.Trimesh(v, f, process=False)))
    if path is not None:
        tmp = path.with_suffix(f".{os.getpid()}.tmp.npz")
        try:
            np.savez(tmp, **{f"p{i}": p for i, p in enumerate(pieces)})
            os.replace(tmp, path)
        except OSError:
            tmp.unlink(missing_ok=True)
    return pieces


def convex_pieces(mesh: trimesh.Trimesh) -> tuple[np.ndarray, ...]:
    """The object's convex pieces (each a vertex array (n, 3), m), cached per mesh."""
    v = np.ascontiguousarray(mesh.vertices, dtype=np.float64)
    f = np.ascontiguousarray(mesh.faces, dtype=np.int64)
    return _cached(_key(mesh), v.tobytes(), f.tobytes())
