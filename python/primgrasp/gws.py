"""Grasp wrench space analysis: 3D slices of the 6D wrench hull, the origin and the weakest
wrench, as numbers (:mod:`primgrasp.gws_plot` draws them: the projections GraspIt! offers).

A grasp's wrench set ``W`` (n, 6) comes from :func:`primgrasp.quality.grasp_wrenches`: each
contact's friction cone as a pyramid of unit-normal-force edges (the L1 grasp wrench space),
wrench = (force fx, fy, fz; torque tx, ty, tz about the centre of gravity divided by the object's
largest radius ``max_radius``), so all six coordinates are dimensionless. Its convex hull ``H``
is a 6D polytope; the grasp is force closure when the origin is strictly inside ``H``, and the
Ferrari-Canny epsilon is the distance from the origin to the nearest facet of ``H``.

A 6D polytope is shown in 3D by a *slice*: three coordinates are free and the other three are
held at fixed values (0 by default), ``S = {x in R^3 : embed(x, fixed) in H}``. The force space
slice is ``{f : (f, 0) in H}`` (wrenches with zero torque the grasp can resist) and the torque
space slice ``{t : (0, t) in H}``. Each slice is computed exactly from the facet inequalities
``a . w + b <= 0`` of ``H`` (qhull through scipy): restricted to the free coordinates they are
the slice's half-spaces, intersected by ``scipy.spatial.HalfspaceIntersection`` from an
interior point (the origin under force closure, else the Chebyshev centre by linear
programming). The slice contains a ball of radius epsilon about the origin exactly when the
grasp is force closure, and no point of it when the fixed coordinates are outside ``H``.

The weakest wrench is ``epsilon * d`` with ``d`` the unit outward normal of the nearest facet
(:func:`primgrasp.quality.weakest_wrench`): the hardest disturbance to resist, a 6D vector of
length epsilon. A slice plot (:mod:`primgrasp.gws_plot`) marks its projection on the three
free coordinates.

Example::

    import primgrasp as pg
    from primgrasp import gws

    result = pg.load_results("results.json")
    space = gws.grasp_wrench_space(result, result.grasps[0])
    force = gws.hull_slice(space, ("fx", "fy", "fz"))     # torque held at 0
    force.contains_origin, force.origin_margin          # inside, and how far from a face
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from primgrasp import quality
from primgrasp.errors import QualityError
from primgrasp.excerpt import excerpt

if TYPE_CHECKING:
    import trimesh

    from primgrasp.results import Grasp, PlanResult

#: Names of the six wrench coordinates, in the order of a wrench vector.
AXES: tuple[str, ...] = ("fx", "fy", "fz", "tx", "ty", "tz")
#: The two standard slices: force space at zero torque and torque space at zero force.
FORCE_AXES: tuple[str, str, str] = ("fx", "fy", "fz")
TORQUE_AXES: tuple[str, str, str] = ("tx", "ty", "tz")

_TOL = 1e-9


class WrenchSpaceError(QualityError):
    """An axis choice or wrench set that a slice cannot be computed for (a
    :class:`~primgrasp.errors.QualityError`)."""


@dataclass(frozen=True)
class WrenchSpace:
    """The 6D grasp wrench space of one grasp.

    Attributes:
        wrenches: the wrench set (n, 6), dimensionless (forces per unit normal force, torques
            divided by ``max_radius``).
        epsilon: Ferrari-Canny epsilon (0 without force closure), from the compiled core.
        direction: unit outward normal (6,) of the hull facet nearest the origin, or None
            without force closure.
        weakest: the weakest wrench ``epsilon * direction`` (6,): the point of the nearest
            facet closest to the origin, of length epsilon; None without force closure.
        equations: the hull's facet inequalities (k, 7), rows ``(a, b)`` with unit ``a`` and
            ``a . w + b <= 0`` inside; empty (0, 7) when the set does not span 6D.
        rank: dimension of the affine span of the wrench set (6 for a full hull).
        joggled: True when qhull needed joggling (``QJ``, perturbation ~1e-10) to build the
            hull of a nearly degenerate set; False for the exact hull.
        center: the torque reference point (3,) in metres (the object's centre of gravity).
        max_radius: the torque scale in metres (largest distance from ``center`` to the mesh).
    """

    wrenches: np.ndarray
    epsilon: float
    direction: np.ndarray | None
    weakest: np.ndarray | None
    equations: np.ndarray
    rank: int
    joggled: bool
    center: np.ndarray = field(default_factory=lambda: np.zeros(3))
    max_radius: float = 1.0

    @property
    def force_closure(self) -> bool:
        """True when the origin is strictly inside the hull (epsilon > 0)."""
        return self.epsilon > 0.0


@dataclass(frozen=True)
class HullSlice:
    """A 3D slice of the 6D wrench hull: the free ``axes`` vary, the others are ``fixed``.

    Attributes:
        axes: names of the three free coordinates (from :data:`AXES`).
        fixed: the held coordinates, name -> value.
        vertices: (p, 3) vertices of the slice polytope in the free coordinates; (0, 3) when
            the slice is empty or flat (no interior).
        faces: (q, 3) triangles over ``vertices``, outward wound; (0, 3) when empty.
        halfspaces: (k, 4) rows ``(a, b)``, the slice is ``{x : a . x + b <= 0}``.
        origin_margin: the smallest signed distance from the origin to the slice's face planes:
            positive exactly when the origin is inside, and then its distance to the boundary
            (at least epsilon under force closure); ``-inf`` when the slice is empty.
        contains_origin: True when the origin of the free coordinates is strictly inside the
            slice (at distance > 1e-9 from every face).
        weakest: the space's weakest wrench projected on ``axes`` (3,), or None.
    """

    axes: tuple[str, str, str]
    fixed: dict[str, float]
    vertices: np.ndarray
    faces: np.ndarray
    halfspaces: np.ndarray
    origin_margin: float
    contains_origin: bool
    weakest: np.ndarray | None

    @property
    def empty(self) -> bool:
        """True when the slice has no interior (nothing to draw)."""
        return len(self.vertices) == 0


def _hull_equations(w: np.ndarray) -> tuple[np.ndarray, int, bool]:
    """Facet inequalities of the hull of ``w`` (n, 6), the affine rank, and whether qhull had to
    joggle. Returns empty equations when the set spans fewer than 6 dimensions."""
    from scipy.spatial import ConvexHull, QhullError

    if len(w) == 0:
        return np.zeros((0, 7)), 0, False
    centred = w - w.mean(axis=0)
    s = np.linalg.svd(centred, compute_uv=False) if len(w) > 1 else np.zeros(1)
    scale = max(float(s[0]) if len(s) else 0.0, 1e-300)
    rank = int((s > 1e-10 * scale).sum()) if len(w) > 1 else 0
    if rank < 6:
        return np.zeros((0, 7)), rank, False
    for options, joggled in (("Qt Q12", False), ("QJ", True)):
        try:
            return ConvexHull(w, qhull_options=options).equations, rank, joggled
        except QhullError:
            continue
    raise WrenchSpaceError("qhull could not build the hull of this wrench set")


def wrench_space(
    wrenches: ArrayLike, *, center: ArrayLike = (0.0, 0.0, 0.0), max_radius: float = 1.0
) -> WrenchSpace:
    """The wrench space of any wrench set (n, 6): hull facets, epsilon and weakest wrench.

    ``center`` (3,) and ``max_radius`` (m) only record how the torques were formed."""
    w = np.ascontiguousarray(wrenches, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != 6:
        raise WrenchSpaceError(f"wrenches: expected shape (n, 6), got {w.shape}")
    eps = quality.epsilon(w) if len(w) else 0.0
    d = quality.weakest_wrench(w) if eps > 0 else None
    eq, rank, joggled = _hull_equations(w)
    direction = None if d is None else np.asarray(d, dtype=np.float64)
    weakest = None if direction is None else eps * direction
    return WrenchSpace(
        wrenches=w,
        epsilon=float(eps),
        direction=direction,
        weakest=weakest,
        equations=eq,
        rank=rank,
        joggled=joggled,
        center=np.asarray(center, dtype=np.float64).reshape(3),
        max_radius=float(max_radius),
    )


def contact_wrench_space(
    points: ArrayLike,
    normals: ArrayLike,
    friction: ArrayLike | float,
    center: ArrayLike,
    max_radius: float,
    edges: int = 8,
    conventions: str = "paper",
) -> WrenchSpace:
    """The wrench space of contacts at ``points`` (n, 3) m with inward unit ``normals`` (n, 3)
    and ``friction`` (n,) or a scalar, torques about ``center`` (3,) m divided by
    ``max_radius`` (m), each friction cone an ``edges``-sided pyramid oriented as the planner
    does under ``conventions`` (``paper`` or ``graspit``)."""
    tangents = None
    if conventions != "paper":
        tangents = quality.pyramid_tangents(normals, conventions)
    w = quality.grasp_wrenches(
        points, normals, friction, center, max_radius, edges, tangents=tangents
    )
    return wrench_space(w, center=center, max_radius=max_radius)


def recorded_settings(result: PlanResult) -> tuple[int, float | None, str]:
    """The settings a plan recorded that decide its quality numbers: friction-pyramid edges,
    the torque scale (m; None when not recorded) and the quality measure, from
    ``scene.planner`` (with ``scene.quality``); results written before they were recorded get
    the planner's defaults then: 8 edges, the measure ``epsilon_l1``."""
    planner = result.scene.planner
    edges = planner.friction_edges if planner is not None else None
    scale = planner.torque_scale if planner is not None else None
    measure = result.scene.measure
    return 8 if edges is None else edges, None if scale is None else float(scale), measure


def grasp_wrench_space(
    result: PlanResult,
    grasp: Grasp,
    *,
    mesh: trimesh.Trimesh | None = None,
    edges: int | None = None,
) -> WrenchSpace:
    """The wrench space of a grasp of a plan result, as the planner scored it: the contacts on
    the object (not those on workcell obstacles), torques about ``result.scene.object.cog``
    divided by the recorded torque scale (``scene.planner.torque_scale``; for older results,
    the largest distance from the centre of gravity to the object mesh, loaded from the
    results' scene unless ``mesh`` is given), friction pyramids of the recorded
    ``friction_edges`` (8 for older results) unless ``edges`` is given.

    The grasp's recorded quality is recomputed by the recorded measure (``epsilon_l1``,
    ``epsilon_linf``, ``volume``...; see :func:`recorded_settings`) and a warning is given
    when it differs."""
    rec_edges, scale, measure = recorded_settings(result)
    edges = rec_edges if edges is None else edges
    cog = np.asarray(result.scene.object.cog or (0.0, 0.0, 0.0), dtype=float)
    if scale is None:
        from primgrasp.drawing import object_mesh

        m = mesh if mesh is not None else object_mesh(result)
        scale = quality.object_max_radius(m.vertices, cog)
    r = scale
    on_object = [c for c in grasp.contacts if c.body in ("object", "")]
    if not on_object:
        return wrench_space(np.zeros((0, 6)), center=cog, max_radius=r)
    p = np.array([c.point for c in on_object], dtype=np.float64)
    n = np.array([c.normal for c in on_object], dtype=np.float64)
    mu = np.array([c.friction for c in on_object], dtype=np.float64)
    planner = result.scene.planner
    conventions = planner.conventions if planner is not None and planner.conventions else "paper"
    space = contact_wrench_space(p, n, mu, cog, r, edges, conventions)
    if measure in ("epsilon_l1", "epsilon_l1_full_hull"):
        value = space.epsilon
    else:
        value = quality.grasp_quality(
            p,
            n,
            mu,
            cog,
            r,
            edges,
            measure=measure,  # type: ignore[arg-type]
            conventions=conventions,
        )
    if abs(value - grasp.quality) > 1e-6 * max(1.0, grasp.quality):
        warnings.warn(
            f"grasp {grasp.candidate}: the wrench space gives {measure} {value:.6g}, the "
            f"results say {grasp.quality:.6g} (another mesh, scale or friction_edges?)",
            stacklevel=2,
        )
    return space


def parse_axes(spec: str | Sequence[str]) -> tuple[str, str, str]:
    """Three distinct free coordinates from ``"fx,fy,tz"`` or a sequence of names; also accepts
    ``"force"`` and ``"torque"`` for the two standard slices."""
    if isinstance(spec, str):
        key = spec.strip().lower()
        if key in ("force", "f"):
            return FORCE_AXES
        if key in ("torque", "t"):
            return TORQUE_AXES
        names = [s.strip().lower() for s in spec.replace(" ", ",").split(",") if s.strip()]
    else:
        names = [str(s).strip().lower() for s in spec]
    if len(names) != 3 or len(set(names)) != 3 or any(n not in AXES for n in names):
        raise WrenchSpaceError(
            f"axes: expected three distinct names of {', '.join(AXES)} (or force, torque), "
            f"got {excerpt(spec)}"
        )
    return (names[0], names[1], names[2])


def _chebyshev_center(hs: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre and radius of the largest ball in ``{x : A x + b <= 0}`` (linear programming)."""
    from scipy.optimize import linprog

    a, b = hs[:, :3], hs[:, 3]
    norms = np.linalg.norm(a, axis=1)
    # maximise r subject to A x + r |a_i| <= -b, r >= 0, |x| bounded by the hull's extent
    c = np.array([0.0, 0.0, 0.0, -1.0])
    res = linprog(
        c,
        A_ub=np.hstack([a, norms[:, None]]),
        b_ub=-b,
        bounds=[(None, None)] * 3 + [(0, None)],
        method="highs",
    )
    if res.status != 0 or res.x is None:
        return np.zeros(3), 0.0
    return np.asarray(res.x[:3]), float(res.x[3])


def hull_slice(
    space: WrenchSpace,
    axes: str | Sequence[str] = FORCE_AXES,
    fixed: Mapping[str, float] | None = None,
) -> HullSlice:
    """The 3D slice of the wrench hull with ``axes`` free and the other three coordinates held
    at ``fixed`` (name -> value, default 0): exact, from the hull's facet inequalities.

    Raises WrenchSpaceError for bad axes or a ``fixed`` name that is not a held coordinate.
    """
    from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

    free = parse_axes(axes)
    held = [a for a in AXES if a not in free]
    vals = {a: 0.0 for a in held}
    for k, v in (fixed or {}).items():
        if k not in held:
            raise WrenchSpaceError(
                f"fixed: {excerpt(k)} is not one of the held coordinates {', '.join(held)}"
            )
        vals[k] = float(v)
    fi = [AXES.index(a) for a in free]
    hi = [AXES.index(a) for a in held]
    weakest = None if space.weakest is None else space.weakest[fi].copy()
    none3 = np.zeros((0, 3))
    nofaces = np.zeros((0, 3), dtype=np.int64)
    inf = float("-inf")
    empty = HullSlice(free, vals, none3, nofaces, np.zeros((0, 4)), inf, False, weakest)
    eq = space.equations
    if len(eq) == 0:
        return empty
    a_free = eq[:, fi]
    b = eq[:, 6] + eq[:, hi] @ np.array([vals[a] for a in held])
    norms = np.linalg.norm(a_free, axis=1)
    flat = norms < 1e-12
    if np.any(b[flat] > _TOL):
        return empty  # a facet parallel to the slice excludes it entirely
    hs = np.hstack([a_free[~flat], b[~flat, None]])
    if len(hs) == 0:
        return empty
    # Normalise rows so that -b is the distance from the origin of the slice to each plane, and
    # drop repeats (qhull splits each flat facet into simplices with the same plane).
    hs = hs / np.linalg.norm(hs[:, :3], axis=1, keepdims=True)
    _, first = np.unique(np.round(hs, 11), axis=0, return_index=True)
    hs = hs[np.sort(first)]
    margin = float((-hs[:, 3]).min())
    if margin > _TOL:
        interior = np.zeros(3)
    else:
        interior, radius = _chebyshev_center(hs)
        if radius <= _TOL:  # empty, or flat (no interior): nothing to draw
            return HullSlice(free, vals, none3, nofaces, hs, margin, False, weakest)
    try:
        inter = HalfspaceIntersection(hs, interior)
        verts = inter.intersections
        verts = verts[np.all(np.isfinite(verts), axis=1)]
        hull = ConvexHull(verts)
    except QhullError:
        return HullSlice(free, vals, none3, nofaces, hs, margin, False, weakest)
    verts = hull.points[hull.vertices]
    remap = -np.ones(len(hull.points), dtype=np.int64)
    remap[hull.vertices] = np.arange(len(hull.vertices))
    faces = remap[hull.simplices]
    # Orient every triangle outward (qhull's simplices are not consistently wound).
    tri = verts[faces]
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    outward = np.einsum("ij,ij->i", nrm, tri.mean(axis=1) - verts.mean(axis=0)) < 0
    faces[outward] = faces[outward][:, ::-1]
    return HullSlice(free, vals, verts, faces, hs, margin, margin > _TOL, weakest)


def feature_edges(sl: HullSlice, angle_deg: float = 3.0) -> np.ndarray:
    """The edges of a slice worth drawing, (e, 2, 3): between triangles whose normals differ by
    more than ``angle_deg`` degrees (qhull triangulates each flat face, and friction cones give
    many nearly coplanar faces; the edges inside them are left out)."""
    if sl.empty:
        return np.zeros((0, 2, 3))
    tri = sl.vertices[sl.faces]
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)
    cos_tol = float(np.cos(np.radians(angle_deg)))
    owners: dict[tuple[int, int], list[int]] = {}
    for k, f in enumerate(sl.faces):
        for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])):
            owners.setdefault((min(a, b), max(a, b)), []).append(k)
    keep = [
        e for e, fs in owners.items() if len(fs) != 2 or float(nrm[fs[0]] @ nrm[fs[1]]) < cos_tol
    ]
    if not keep:
        return np.zeros((0, 2, 3))
    return sl.vertices[np.array(keep)]


def summary(space: WrenchSpace) -> dict[str, Any]:
    """Plain numbers of a wrench space, for reports and JSON: epsilon, force closure, rank,
    the weakest wrench (6,) and its direction, the number of wrenches and hull facets."""
    return {
        "epsilon": space.epsilon,
        "force_closure": space.force_closure,
        "rank": space.rank,
        "wrenches": len(space.wrenches),
        "facets": len(space.equations),
        "joggled": space.joggled,
        "weakest": None if space.weakest is None else [float(x) for x in space.weakest],
        "direction": None if space.direction is None else [float(x) for x in space.direction],
        "max_radius": space.max_radius,
    }


# The figures moved to primgrasp.gws_plot; their old names here still reach them (lazily, so
# that this module imports no plotting and no cycle).
_MOVED_TO_GWS_PLOT = ("slice_figure", "slices_png", "save_slices_png")


def __getattr__(name: str) -> Any:
    if name in _MOVED_TO_GWS_PLOT:
        from primgrasp import gws_plot

        return getattr(gws_plot, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
