"""Which points lie inside a triangle mesh: signed ray crossings, accelerated by a 2-D grid.

For a closed mesh with outward normals the winding number of a point is the signed count of the
triangles that a ray from it crosses (+1 where the ray leaves through a face, -1 where it
enters). It is 1 inside and 0 outside, whatever the ray; where closed components overlap it is 2
or more, so the union of overlapping shells (a mesh concatenated from closed parts) is handled
exactly. For an open mesh (holes, missing triangles) the count depends on the ray, so the
fallback casts rays along all six axis directions and takes the majority vote: points seen
inside by at least four of the six rays are inside. Nothing here needs rtree or embree.
"""

from __future__ import annotations

import numpy as np
import trimesh

__all__ = ["contains", "is_closed"]


def is_closed(mesh: trimesh.Trimesh) -> bool:
    """True when every edge is shared by exactly two consistently wound faces."""
    return bool(mesh.is_watertight and mesh.is_winding_consistent)


def _ray_winding(
    triangles: np.ndarray, points: np.ndarray, axis: int, sign: float, cells: int
) -> np.ndarray:
    """Signed crossing counts (n,) of rays from ``points`` along ``sign`` * e_axis."""
    u_ax, v_ax = [(1, 2), (2, 0), (0, 1)][axis]
    tri_uv = triangles[:, :, [u_ax, v_ax]]
    tri_w = triangles[:, :, axis]
    pts_uv = points[:, [u_ax, v_ax]]
    pts_w = points[:, axis]
    # Projected signed area: its sign is the normal's component along the axis.
    e1 = tri_uv[:, 1] - tri_uv[:, 0]
    e2 = tri_uv[:, 2] - tri_uv[:, 0]
    area2 = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    keep = np.abs(area2) > 1e-18
    tri_uv, tri_w, area2 = tri_uv[keep], tri_w[keep], area2[keep]
    lo = np.minimum(pts_uv.min(axis=0), tri_uv.min(axis=(0, 1)))
    hi = np.maximum(pts_uv.max(axis=0), tri_uv.max(axis=(0, 1)))
    size = np.maximum(hi - lo, 1e-12) / cells
    # Grid cells of every triangle's bounding box, as (cell, triangle) pairs.
    c0 = np.clip(((tri_uv.min(axis=1) - lo) / size).astype(np.int64), 0, cells - 1)
    c1 = np.clip(((tri_uv.max(axis=1) - lo) / size).astype(np.int64), 0, cells - 1)
    span = c1 - c0 + 1
    count = span[:, 0] * span[:, 1]
    tri_of = np.repeat(np.arange(len(tri_uv)), count)
    k = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    cu = c0[tri_of, 0] + k % span[tri_of, 0]
    cv = c0[tri_of, 1] + k // span[tri_of, 0]
    pair_cell = cu * cells + cv
    # Points sorted by cell; each (cell, triangle) pair meets every point of its cell.
    pc = np.clip(((pts_uv - lo) / size).astype(np.int64), 0, cells - 1)
    pcell = pc[:, 0] * cells + pc[:, 1]
    order = np.argsort(pcell, kind="stable")
    starts = np.searchsorted(pcell[order], np.arange(cells * cells), side="left")
    ends = np.searchsorted(pcell[order], np.arange(cells * cells), side="right")
    n_in = ends[pair_cell] - starts[pair_cell]
    winding = np.zeros(len(points), dtype=np.int64)
    chunk = 2_000_000
    pair_ids = np.repeat(np.arange(len(pair_cell)), n_in)
    offs = np.arange(n_in.sum()) - np.repeat(np.cumsum(n_in) - n_in, n_in)
    for s in range(0, len(pair_ids), chunk):
        pid = pair_ids[s : s + chunk]
        ti = tri_of[pid]
        pi = order[starts[pair_cell[pid]] + offs[s : s + chunk]]
        p = pts_uv[pi]
        a, b, c = tri_uv[ti, 0], tri_uv[ti, 1], tri_uv[ti, 2]
        # Barycentric coordinates in the projection (signed by the projected area).
        l1 = (b[:, 0] - p[:, 0]) * (c[:, 1] - p[:, 1]) - (b[:, 1] - p[:, 1]) * (c[:, 0] - p[:, 0])
        l2 = (c[:, 0] - p[:, 0]) * (a[:, 1] - p[:, 1]) - (c[:, 1] - p[:, 1]) * (a[:, 0] - p[:, 0])
        l3 = area2[ti] - l1 - l2
        sa = np.sign(area2[ti])
        inside = (l1 * sa >= 0) & (l2 * sa > 0) & (l3 * sa > 0)
        inside |= (l1 * sa > 0) & (l2 * sa >= 0) & (l3 * sa > 0)
        w_hit = (l1 * tri_w[ti, 0] + l2 * tri_w[ti, 1] + l3 * tri_w[ti, 2]) / area2[ti]
        ahead = (w_hit - pts_w[pi]) * sign > 0
        hit = inside & ahead
        np.add.at(winding, pi[hit], (sa[hit] * sign).astype(np.int64))
    return winding


def contains(
    mesh: trimesh.Trimesh, points: np.ndarray, *, closed: bool | None = None
) -> np.ndarray:
    """Boolean mask (n,): which ``points`` (object frame, m) are inside ``mesh``.

    Closed meshes (``is_closed``) use one ray per point, exact up to points on the surface.
    Open meshes use the six-ray majority vote described in the module docstring. ``closed``
    overrides the test of the mesh.
    """
    pts = np.ascontiguousarray(points, dtype=float)
    tris = np.asarray(mesh.triangles, dtype=float)
    if len(pts) == 0:
        return np.zeros(0, dtype=bool)
    cells = int(np.clip(np.sqrt(len(tris)) * 1.5, 8, 256))
    if closed is None:
        closed = is_closed(mesh)
    if closed:
        return _ray_winding(tris, pts, 2, 1.0, cells) > 0
    votes = np.zeros(len(pts), dtype=np.int64)
    for axis in range(3):
        for sign in (1.0, -1.0):
            votes += _ray_winding(tris, pts, axis, sign, cells) > 0
    return votes >= 4
