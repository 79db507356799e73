"""Shared helpers for building the example meshes, watertight by construction.

Every example object is assembled from a few *structured* surface patches:

* a surface of revolution of a closed (r, z) profile (:func:`revolve`),
* a loft through a sequence of rings with the same vertex count (swept tubes, wings,
  fuselages; :func:`loft`),
* a bevelled extrusion of a closed 2D outline (:func:`bevelled_extrusion`).

Each patch is an index grid of vertices (rows x columns). Rows that collapse to a single vertex
(poles on an axis) are allowed; their degenerate triangles are dropped. Patches are fused without
boolean operations: a rectangular block of grid cells is left out of one patch
(:func:`grid_faces` with ``skip``), which opens a hole whose rim is a loop of grid vertices
(:func:`grid_rect_loop`), and a ring of the attached part with the same number of vertices is
stitched to that rim (:func:`bridge_loops`). The stitched band doubles as a small fillet. Because
every edge of the result is shared by exactly two triangles with opposite directions, the result is
watertight and consistently wound; :func:`finish` checks this and that the volume is positive.

All lengths are in metres, angles in radians. Everything here is deterministic: no random numbers,
no set iteration order, no dependence on floating-point summation order beyond plain numpy.
"""

from __future__ import annotations

import numpy as np
import trimesh

__all__ = [
    "MeshBuilder",
    "arc_length_resample",
    "bevelled_extrusion",
    "bridge_loops",
    "ear_clip",
    "fan_cap",
    "finish",
    "grid_faces",
    "grid_rect_loop",
    "loft",
    "offset_polyline",
    "orient_loop",
    "outward_fraction",
    "revolve",
    "rounded_polyline",
    "sample_star_curve",
    "signed_volume",
    "subdivide_polyline",
]


# --------------------------------------------------------------------------------------------
# Assembly
# --------------------------------------------------------------------------------------------


class MeshBuilder:
    """Accumulates vertices (m) and triangles (vertex indices) of a mesh under construction."""

    def __init__(self) -> None:
        self._vertices: list[np.ndarray] = []
        self._faces: list[np.ndarray] = []
        self._count = 0

    @property
    def vertices(self) -> np.ndarray:
        """All vertices added so far, shape (n, 3), metres."""
        if not self._vertices:
            return np.zeros((0, 3))
        return np.concatenate(self._vertices, axis=0)

    @property
    def faces(self) -> np.ndarray:
        """All triangles added so far, shape (m, 3), int64."""
        if not self._faces:
            return np.zeros((0, 3), dtype=np.int64)
        return np.concatenate(self._faces, axis=0)

    def add_vertices(self, points: np.ndarray) -> np.ndarray:
        """Append points of shape (..., 3); return their indices with shape (...)."""
        pts = np.asarray(points, dtype=float)
        flat = pts.reshape(-1, 3)
        idx = np.arange(self._count, self._count + len(flat), dtype=np.int64)
        self._vertices.append(flat)
        self._count += len(flat)
        return idx.reshape(pts.shape[:-1])

    def add_faces(self, faces: np.ndarray) -> None:
        """Append triangles of shape (m, 3)."""
        f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        if len(f):
            self._faces.append(f)


def finish(builder: MeshBuilder, *, single_body: bool = True) -> trimesh.Trimesh:
    """Turn a builder into a ``trimesh.Trimesh`` and check it is a valid closed solid.

    Raises ``RuntimeError`` if the mesh is not watertight, not consistently wound, has a
    non-positive volume, has degenerate (zero-area) triangles or, when ``single_body`` is set,
    has more than one connected component. Vertices no triangle uses (the insides of the holes
    cut for stitching) are dropped; the others are neither merged nor reordered.
    """
    verts, faces = builder.vertices, builder.faces
    used = np.zeros(len(verts), dtype=bool)
    used[faces.ravel()] = True
    remap = np.cumsum(used) - 1
    mesh = trimesh.Trimesh(verts[used], remap[faces], process=False, validate=False)
    areas = mesh.area_faces
    if not np.all(areas > 1e-14):
        raise RuntimeError(f"{int(np.sum(areas <= 1e-14))} degenerate triangles")
    if not mesh.is_watertight:
        raise RuntimeError("mesh is not watertight")
    if not mesh.is_winding_consistent:
        raise RuntimeError("mesh winding is not consistent")
    if not mesh.volume > 0.0:
        raise RuntimeError(f"mesh volume is not positive: {mesh.volume}")
    if single_body and mesh.body_count != 1:
        raise RuntimeError(f"expected one body, got {mesh.body_count}")
    return mesh


# --------------------------------------------------------------------------------------------
# Structured grids
# --------------------------------------------------------------------------------------------


def grid_faces(
    grid: np.ndarray, *, periodic: bool = True, skip: np.ndarray | None = None
) -> np.ndarray:
    """Triangulate an index grid of shape (rows, cols) into two triangles per cell.

    Cell (i, j) is the quad ``grid[i, j], grid[i, j+1], grid[i+1, j+1], grid[i+1, j]`` (columns
    wrap around when ``periodic``), split along the diagonal from ``grid[i, j]``. Triangles with a
    repeated vertex (at poles, where a whole row is one vertex) are dropped. ``skip`` is a boolean
    array of shape (rows - 1, n_cells_per_row) whose true cells are left out (holes).

    For a surface of revolution whose (r, z) profile runs counter-clockwise around the solid
    (solid on the left) and whose columns increase with the angle about +z, the triangles face
    outwards.
    """
    g = np.asarray(grid, dtype=np.int64)
    rows, cols = g.shape
    ncell = cols if periodic else cols - 1
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(ncell), indexing="ij")
    jn = (j + 1) % cols
    a, b, c, d = g[i, j], g[i, jn], g[i + 1, jn], g[i + 1, j]
    keep = np.ones(i.shape, dtype=bool) if skip is None else ~np.asarray(skip, dtype=bool)
    t1 = np.stack([a, b, c], axis=-1)[keep]
    t2 = np.stack([a, c, d], axis=-1)[keep]
    tris = np.stack([t1, t2], axis=1).reshape(-1, 3)
    ok = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
    return tris[ok]


def grid_rect_loop(grid: np.ndarray, i0: int, i1: int, j0: int, j1: int) -> np.ndarray:
    """The vertex loop around the block of cells rows ``i0..i1`` x columns ``j0..j1`` (grid points).

    Column indices may exceed the column count; they wrap around. The loop has
    ``2 * ((i1 - i0) + (j1 - j0))`` vertices; its direction is not specified (use
    :func:`orient_loop`).
    """
    g = np.asarray(grid, dtype=np.int64)
    cols = g.shape[1]
    js = [j % cols for j in range(j0, j1 + 1)]
    top = [g[i0, j] for j in js]
    right = [g[i, js[-1]] for i in range(i0 + 1, i1 + 1)]
    bottom = [g[i1, j] for j in reversed(js[:-1])]
    left = [g[i, js[0]] for i in range(i1 - 1, i0, -1)]
    return np.array(top + right + bottom + left, dtype=np.int64)


def orient_loop(loop: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Return ``loop`` (a closed vertex loop on the boundary of ``faces``) in the direction in
    which its edges appear in ``faces`` (so that a patch stitched to it must run the other way).
    """
    lp = np.asarray(loop, dtype=np.int64)
    f = np.asarray(faces, dtype=np.int64)
    u, v = lp[0], lp[1]
    fwd = np.any((f == u) & (np.roll(f, -1, axis=1) == v))
    bwd = np.any((f == v) & (np.roll(f, -1, axis=1) == u))
    if fwd == bwd:
        raise ValueError("loop edge is not a boundary edge of the faces")
    return lp if fwd else lp[::-1].copy()


def bridge_loops(
    vertices: np.ndarray,
    loop_a: np.ndarray,
    faces_a: np.ndarray,
    loop_b: np.ndarray,
    faces_b: np.ndarray,
) -> np.ndarray:
    """Triangles of a band joining two boundary loops with the same vertex count.

    ``loop_a`` lies on the boundary of ``faces_a`` and ``loop_b`` on that of ``faces_b``; both
    patches must be outward facing. The band is wound consistently with both, and the vertices are
    paired with the cyclic shift that minimises the summed squared distance of the pairs.
    """
    a = orient_loop(loop_a, faces_a)
    b = orient_loop(loop_b, faces_b)[::-1]
    if len(a) != len(b):
        raise ValueError(f"loops differ in length: {len(a)} vs {len(b)}")
    v = np.asarray(vertices, dtype=float)
    pa, pb = v[a], v[b]
    costs = [float(np.sum((pa - np.roll(pb, -s, axis=0)) ** 2)) for s in range(len(b))]
    b = np.roll(b, -int(np.argmin(costs)))
    an, bn = np.roll(a, -1), np.roll(b, -1)
    t1 = np.stack([an, a, b], axis=1)
    t2 = np.stack([an, b, bn], axis=1)
    return np.stack([t1, t2], axis=1).reshape(-1, 3)


def fan_cap(builder: MeshBuilder, loop: np.ndarray, faces: np.ndarray, apex: np.ndarray) -> None:
    """Close the boundary ``loop`` of ``faces`` with a fan of triangles around a new vertex."""
    lp = orient_loop(loop, faces)
    c = int(builder.add_vertices(np.asarray(apex, dtype=float)[None, :])[0])
    builder.add_faces(np.stack([np.full(len(lp), c), np.roll(lp, -1), lp], axis=1))


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Signed volume (m^3) enclosed by closed triangles; positive when they face outwards."""
    t = np.asarray(vertices, dtype=float)[np.asarray(faces)]
    return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)


def outward_fraction(vertices: np.ndarray, faces: np.ndarray, centres: np.ndarray) -> float:
    """Area-weighted fraction of triangles whose normal points away from the given per-face
    reference points (e.g. the centre of the ring each face belongs to)."""
    tri = np.asarray(vertices)[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    out = np.einsum("ij,ij->i", n, tri.mean(axis=1) - centres)
    w = np.linalg.norm(n, axis=1)
    return float(np.sum(w[out > 0]) / np.sum(w))


def loft(
    builder: MeshBuilder, rings: np.ndarray, centres: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Add an open tube through ``rings`` (shape (n_rings, n, 3)) and return (grid, faces).

    Ring ``k`` vertex ``m`` is joined to ring ``k + 1`` vertex ``m``. ``centres`` (n_rings, 3) are
    points inside each ring, used to orient the tube outwards. The faces are added to the builder.
    """
    grid = builder.add_vertices(rings)
    faces = grid_faces(grid, periodic=True)
    v = builder.vertices
    row = np.repeat(np.arange(len(rings) - 1), 2 * rings.shape[1])
    if outward_fraction(v, faces, np.asarray(centres)[row]) < 0.5:
        faces = faces[:, ::-1].copy()
    builder.add_faces(faces)
    return grid, faces


# --------------------------------------------------------------------------------------------
# Curves
# --------------------------------------------------------------------------------------------


def rounded_polyline(
    corners: np.ndarray, radii: np.ndarray, *, closed: bool, max_step: float = np.radians(12.0)
) -> np.ndarray:
    """Replace the corners of a 2D polyline by circular fillets.

    ``radii[k]`` is the fillet radius at ``corners[k]`` (0: keep the sharp corner; for an open
    polyline the end points are always kept). Each fillet is split into arcs of at most
    ``max_step`` radians. Adjacent fillets must fit on their shared edge.
    """
    pts = np.asarray(corners, dtype=float)
    rad = np.asarray(radii, dtype=float)
    n = len(pts)
    out: list[np.ndarray] = []
    for k in range(n):
        p = pts[k]
        if (not closed and (k == 0 or k == n - 1)) or rad[k] <= 0.0:
            out.append(p[None, :])
            continue
        u1 = pts[(k - 1) % n] - p
        u2 = pts[(k + 1) % n] - p
        l1, l2 = np.linalg.norm(u1), np.linalg.norm(u2)
        u1, u2 = u1 / l1, u2 / l2
        half = 0.5 * np.arccos(np.clip(np.dot(u1, u2), -1.0, 1.0))
        dist = rad[k] / np.tan(half)
        if dist > min(l1, l2):
            raise ValueError(f"fillet {k} (r={rad[k]}) does not fit")
        bis = (u1 + u2) / np.linalg.norm(u1 + u2)
        centre = p + bis * rad[k] / np.sin(half)
        t1, t2 = p + u1 * dist, p + u2 * dist
        a1 = np.arctan2(*(t1 - centre)[::-1])
        a2 = np.arctan2(*(t2 - centre)[::-1])
        sweep = (a2 - a1 + np.pi) % (2.0 * np.pi) - np.pi
        steps = max(1, int(np.ceil(abs(sweep) / max_step)))
        ang = a1 + sweep * np.linspace(0.0, 1.0, steps + 1)
        out.append(centre + rad[k] * np.stack([np.cos(ang), np.sin(ang)], axis=1))
    return np.concatenate(out, axis=0)


def subdivide_polyline(points: np.ndarray, max_len: float, *, closed: bool) -> np.ndarray:
    """Split every segment longer than ``max_len`` into equal pieces."""
    pts = np.asarray(points, dtype=float)
    n = len(pts)
    out: list[np.ndarray] = []
    for k in range(n if closed else n - 1):
        p, q = pts[k], pts[(k + 1) % n]
        m = max(1, int(np.ceil(np.linalg.norm(q - p) / max_len)))
        out.append(p + (q - p) * (np.arange(m) / m)[:, None])
    if not closed:
        out.append(pts[-1:])
    return np.concatenate(out, axis=0)


def offset_polyline(points: np.ndarray, dist: float, *, closed: bool) -> np.ndarray:
    """Offset a 2D polyline by ``dist`` to its left (mitred joints).

    For a counter-clockwise polygon the left side is the inside. The polyline must be smooth
    enough (fillet radii larger than ``dist`` on the side it shrinks) for the offset to stay simple.
    """
    p = np.asarray(points, dtype=float)
    if closed:
        e = np.roll(p, -1, axis=0) - p
    else:
        e = np.diff(p, axis=0)
    e = e / np.linalg.norm(e, axis=1)[:, None]
    nrm = np.stack([-e[:, 1], e[:, 0]], axis=1)
    if closed:
        n_prev, n_next = np.roll(nrm, 1, axis=0), nrm
    else:
        n_prev = np.concatenate([nrm[:1], nrm], axis=0)
        n_next = np.concatenate([nrm, nrm[-1:]], axis=0)
    m = n_prev + n_next
    m = m / np.linalg.norm(m, axis=1)[:, None]
    scale = 1.0 / np.einsum("ij,ij->i", m, n_next)
    return p + dist * m * scale[:, None]


def arc_length_resample(points: np.ndarray, n: int) -> np.ndarray:
    """Resample an open polyline (k, d) at ``n`` points equally spaced in arc length."""
    p = np.asarray(points, dtype=float)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, p[:, k]) for k in range(p.shape[1])], axis=1)


def sample_star_curve(curve: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Points of a closed 2D curve, star-shaped about the origin, at the given polar angles.

    ``curve`` is a dense counter-clockwise sampling (k, 2); the result (len(angles), 2) is linear
    interpolation along the curve at the polar angles ``angles`` (radians).
    """
    c = np.asarray(curve, dtype=float)
    phi = np.unwrap(np.arctan2(c[:, 1], c[:, 0]))
    if not np.all(np.diff(phi) > 0):
        raise ValueError("curve is not star-shaped counter-clockwise about the origin")
    phi = np.concatenate([phi, [phi[0] + 2.0 * np.pi]])
    c = np.concatenate([c, c[:1]], axis=0)
    a = phi[0] + np.mod(np.asarray(angles, dtype=float) - phi[0], 2.0 * np.pi)
    return np.stack([np.interp(a, phi, c[:, 0]), np.interp(a, phi, c[:, 1])], axis=1)


# --------------------------------------------------------------------------------------------
# Surfaces
# --------------------------------------------------------------------------------------------


def revolve(
    builder: MeshBuilder, profile: np.ndarray, thetas: np.ndarray, *, axis_tol: float = 1e-12
) -> np.ndarray:
    """Add the vertices of a surface of revolution about +z; return the index grid.

    ``profile`` (n, 2) holds (r, z) points; a point with r <= ``axis_tol`` becomes a single pole
    vertex. ``thetas`` (m,) are the column angles, increasing in [0, 2 pi). Grid row i is profile
    point i; triangulate with :func:`grid_faces` (outward when the profile runs counter-clockwise
    around the solid).
    """
    prof = np.asarray(profile, dtype=float)
    th = np.asarray(thetas, dtype=float)
    grid = np.zeros((len(prof), len(th)), dtype=np.int64)
    for i, (r, z) in enumerate(prof):
        if r <= axis_tol:
            grid[i, :] = builder.add_vertices(np.array([[0.0, 0.0, z]]))[0]
        else:
            ring = np.stack([r * np.cos(th), r * np.sin(th), np.full_like(th, z)], axis=1)
            grid[i, :] = builder.add_vertices(ring)
    return grid


def _polygon_area(p: np.ndarray) -> float:
    return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))


def ear_clip(polygon: np.ndarray) -> np.ndarray:
    """Triangulate a simple 2D polygon (k, 2) by ear clipping.

    Returns index triples into ``polygon`` with the same orientation as the polygon's vertex
    order. Among the valid ears the one with the largest smallest angle is cut first, which avoids
    slivers along straight runs of collinear vertices.
    """
    p = np.asarray(polygon, dtype=float)
    sign = 1.0 if _polygon_area(p) > 0 else -1.0
    idx = list(range(len(p)))
    tris: list[tuple[int, int, int]] = []
    while len(idx) > 3:
        q = p[idx]
        prv, nxt = np.roll(q, 1, axis=0), np.roll(q, -1, axis=0)
        e1, e2 = q - prv, nxt - q
        cross = sign * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        best, best_q = -1, -1.0
        for k in np.nonzero(cross > 1e-16)[0]:
            a, b, c = prv[k], q[k], nxt[k]
            others = np.delete(q, [(k - 1) % len(q), k, (k + 1) % len(q)], axis=0)
            if len(others):
                d1 = sign * _cross2(b - a, others - a)
                d2 = sign * _cross2(c - b, others - b)
                d3 = sign * _cross2(a - c, others - c)
                if np.any((d1 >= -1e-18) & (d2 >= -1e-18) & (d3 >= -1e-18)):
                    continue
            quality = _min_angle(a, b, c)
            if quality > best_q:
                best, best_q = int(k), quality
        if best < 0:
            raise ValueError("ear clipping failed: polygon not simple")
        n = len(idx)
        tris.append((idx[(best - 1) % n], idx[best], idx[(best + 1) % n]))
        del idx[best]
    tris.append((idx[0], idx[1], idx[2]))
    return np.array(tris, dtype=np.int64)


def _cross2(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    return u[0] * w[:, 1] - u[1] * w[:, 0]


def _min_angle(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    def ang(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> float:
        u, w = q - p, r - p
        return float(np.arccos(np.clip(u @ w / np.linalg.norm(u) / np.linalg.norm(w), -1, 1)))

    return min(ang(a, b, c), ang(b, c, a), ang(c, a, b))


def bevelled_extrusion(
    builder: MeshBuilder,
    outline: np.ndarray,
    width: float,
    bevel: float,
    *,
    bevel_steps: int = 4,
) -> None:
    """Add a closed slab: the 2D ``outline`` (in the y-z plane) extruded along x over
    ``[-width/2, width/2]`` with all edges of the two end faces rounded by quarter circles of
    radius ``bevel`` (m).

    ``outline`` is a closed, simple polygon (k, 2) of (y, z) points, counter-clockwise, with
    convex fillet radii larger than ``bevel``.
    """
    poly = np.asarray(outline, dtype=float)
    if _polygon_area(poly) < 0:
        poly = poly[::-1].copy()
    psi = np.linspace(0.0, 0.5 * np.pi, bevel_steps + 1)
    half = 0.5 * width
    # (x, inset) for each layer from -x to +x.
    xs = np.concatenate(
        [-half + bevel - bevel * np.sin(psi[::-1]), half - bevel + bevel * np.sin(psi)]
    )
    insets = np.concatenate([bevel * (1 - np.cos(psi[::-1])), bevel * (1 - np.cos(psi))])
    rings = []
    for x, d in zip(xs, insets, strict=True):
        yz = poly if d <= 0.0 else offset_polyline(poly, d, closed=True)
        rings.append(np.column_stack([np.full(len(yz), x), yz]))
    rings_arr = np.asarray(rings)
    grid = builder.add_vertices(rings_arr)
    # Counter-clockwise outline in (y, z), layers advancing along +x: the quads face outwards.
    side = grid_faces(grid, periodic=True)
    builder.add_faces(side)
    for end in (0, len(rings_arr) - 1):
        loop = orient_loop(grid[end], side)[::-1]
        yz = builder.vertices[loop][:, 1:]
        builder.add_faces(loop[ear_clip(yz)])
