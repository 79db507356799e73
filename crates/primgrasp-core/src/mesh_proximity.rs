//! Closest points between a convex piece and a triangle mesh within a margin, with the mesh
//! triangles culled by separating axes of the piece's oriented box before any GJK query.
//!
//! This is the query that dominates grasp simulation: near contact, every closing step asks for
//! the exact distance from each link piece to the object's mesh, within a margin of a few
//! millimetres. A BVH of axis-aligned boxes alone is a loose filter for a rotated link piece
//! (its axis-aligned box in the mesh frame can be up to `sqrt(3)` times larger), so many
//! triangles that are nowhere near the piece would each get a GJK query. Here:
//!
//! 1. **Broad phase.** The piece's local bounding box `B` (centre `c`, orthonormal axes
//!    `e_1..e_3`, half-extents `h_1..h_3`, all in the mesh frame) is enclosed in an axis-aligned
//!    box, grown by the margin `m`, and the mesh BVH lists the triangles whose boxes meet it;
//!    a BVH node is also pruned when its box and `B` are more than `m` apart along one of
//!    `e_1..e_3` (the gap between their projections, as in step 2).
//! 2. **Separating-axis bound.** For a triangle `T` and a unit axis `a`, the gap between the
//!    projections `a . T` and `a . B` is a lower bound of `dist(T, B)`, and `B` contains the
//!    piece, so it bounds `dist(T, piece)` too:
//!
//!    ```text
//!    lb(T) = max( 0, max over a in {e_1, e_2, e_3, n_T} of gap_a ),
//!    gap_a = max( min over v in T of a.(v - c) - r_a,  -r_a - max over v in T of a.(v - c) ),
//!    r_a   = sum_k h_k |a . e_k|   (the half-width of B along a; r_{e_k} = h_k),
//!    ```
//!
//!    with `n_T` the triangle's unit normal. Triangles with `lb > m` are dropped.
//! 3. **Best first.** The rest are visited in increasing `lb`; each gets the exact convex
//!    closest-points query (parry's GJK) with the margin lowered to the best distance so far,
//!    and the visit stops once `lb` reaches it: no later triangle can be nearer.
//!
//! The result is the minimum over the same triangles as a plain margin-limited query over the
//! whole mesh (every triangle within `m` of the piece passes both filters), so it is the same
//! distance and the same closest points, only with far fewer GJK queries.
//!
//! 4. **Certified distance.** GJK's answer is the distance between two points of the shapes, so
//!    it can only be too large, and it is on exactly parallel faces (a box pad against a box
//!    face, the parallel jaw's common case: 10.8 mm for a true 10 mm). Conservative advancement
//!    needs a lower bound, so every answer is checked ([`certified_distance`]): with `n` the
//!    unit vector between the witness points, the shapes' support points along `n` give the
//!    separation `L` of their projections on `n`, a lower bound; when GJK has converged, `L`
//!    equals its distance (to rounding), and the distance stands. Otherwise the larger of `L`
//!    and the separating-axis bound `lb` of step 2 is used instead. A box piece and a triangle
//!    parallel to one of its faces get their exact distance
//!    ([`PieceBox::parallel_triangle_distance`]). And GJK is never asked with a margin: its
//!    early "disjoint" verdict was wrong where a face closes on a parallel mesh edge.
//! 5. **The last direction.** Any unit direction `n` separates two convex sets by no more than
//!    their distance: `dist(T, piece) >= min over v in T of n . v - max over x in the piece of
//!    n . x`. After each triangle's GJK, `n` is taken from the piece's closest point to the
//!    triangle's ([`SeparatingAxis`]); near a convex surface the triangles around that one
//!    curve away along it, so those whose gap along `n` exceeds what they must beat (the best
//!    distance so far, or the margin) are passed over without their GJK. Their distances, and
//!    their certificates (both at least that gap), are above it, so neither the closest points
//!    nor the certified distance change; the one exception is a triangle whose GJK has not
//!    converged, whose own certificate (the fallback of step 4) can fall below its gap: there
//!    the answer is the larger of the two bounds, still certified. (With the best triangle's
//!    direction instead of the last one's, the mug's plan took 2.400 G instructions against
//!    2.236 G; with both, 2.228 G: bench/README.md.)

use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::partitioning::BvhNode;
use parry3d_f64::query::{ClosestPoints, DefaultQueryDispatcher, QueryDispatcher};
use parry3d_f64::shape::{Shape, TriMesh, Triangle};

use crate::math::{Pose, Pt3, Vec3};

/// The unit normal of every triangle of a mesh (its frame; `None` for a degenerate triangle),
/// computed once per mesh: the separating-axis bound of step 2 and the parallel-face test of
/// step 4 use them for every candidate triangle of every query.
#[derive(Clone, Debug)]
pub struct TriangleNormals(Vec<Option<Vec3>>);

impl TriangleNormals {
    /// The normals of `mesh`'s triangles, in triangle order.
    pub fn of(mesh: &TriMesh) -> Self {
        Self((0..mesh.num_triangles() as u32).map(|i| unit_normal(&mesh.triangle(i))).collect())
    }

    /// The unit normal of triangle `i`.
    #[inline]
    pub fn get(&self, i: u32) -> Option<Vec3> {
        self.0[i as usize]
    }
}

/// The unit normal of `t` (the right-handed one of its vertex order), `None` when degenerate.
#[inline]
fn unit_normal(t: &Triangle) -> Option<Vec3> {
    (t.b - t.a).cross(&(t.c - t.a)).try_normalize(0.0)
}

/// A convex piece's bounding box in a mesh's frame, for culling the mesh's triangles: step 1
/// and the bound of step 2 of the module documentation.
#[derive(Clone, Copy, Debug)]
pub struct PieceBox {
    centre: Pt3,
    axes: [Vec3; 3],
    half: Vec3,
}

impl PieceBox {
    /// The bounding box of `piece` (its local axis-aligned box) placed by `piece_in_mesh`.
    pub fn new(piece: &dyn Shape, piece_in_mesh: &Pose) -> Self {
        let local = piece.compute_local_aabb();
        let m = piece_in_mesh.rotation.to_rotation_matrix().into_inner();
        Self {
            centre: piece_in_mesh * local.center(),
            axes: [m.column(0).into_owned(), m.column(1).into_owned(), m.column(2).into_owned()],
            half: local.half_extents(),
        }
    }

    /// The box with this box's axes that holds both this box and `other`: along each axis `a`,
    /// the union of the two projections (`other`'s is `a . c' +- sum_k h'_k |a . e'_k|`), grown
    /// by a relative 1e-12 so that rounding cannot leave a corner outside.
    pub fn enclosing(&self, other: &PieceBox) -> Self {
        let d = other.centre - self.centre;
        let mut centre = self.centre;
        let mut half = Vec3::zeros();
        for k in 0..3 {
            let a = self.axes[k];
            let c = a.dot(&d);
            let r = (0..3).map(|j| other.half[j] * a.dot(&other.axes[j]).abs()).sum::<f64>();
            let (lo, hi) = ((-self.half[k]).min(c - r), self.half[k].max(c + r));
            centre += a * (0.5 * (lo + hi));
            half[k] = 0.5 * (hi - lo) * (1.0 + 1e-12) + 1e-15;
        }
        Self { centre, axes: self.axes, half }
    }

    /// The box's centre (mesh frame).
    #[inline]
    pub fn centre(&self) -> Pt3 {
        self.centre
    }

    /// The box's axis `k` (unit, mesh frame).
    #[inline]
    pub fn axis(&self, k: usize) -> Vec3 {
        self.axes[k]
    }

    /// The box's half extent along its axis `k` (m).
    #[inline]
    pub fn half_extent(&self, k: usize) -> f64 {
        self.half[k]
    }

    /// The axis-aligned box (mesh frame) around the piece's box grown by `margin`.
    pub fn query_aabb(&self, margin: f64) -> Aabb {
        let [a, b, c] = &self.axes;
        let ext = a.abs() * self.half.x + b.abs() * self.half.y + c.abs() * self.half.z + Vec3::repeat(margin);
        Aabb::new(self.centre - ext, self.centre + ext)
    }

    /// A lower bound of the distance from the piece's box to the axis-aligned box `aabb`: the
    /// largest gap along the piece box's own axes (the axis-aligned ones are the BVH's test).
    pub fn aabb_gap(&self, aabb: &Aabb) -> f64 {
        let (c, h) = (aabb.center() - self.centre, aabb.half_extents());
        let mut g = f64::NEG_INFINITY;
        for (k, a) in self.axes.iter().enumerate() {
            let r = a.x.abs() * h.x + a.y.abs() * h.y + a.z.abs() * h.z;
            g = g.max(a.dot(&c).abs() - r - self.half[k]);
        }
        g
    }

    /// A lower bound of the distance from the piece's box to the intersection of the
    /// half-spaces `n . x <= d` (unit `n`, mesh frame): the largest `n . c - r_n - d`, with `r_n`
    /// the box's half-width along `n` (negative when the box meets every half-space).
    pub fn halfspace_gap(&self, planes: &[(Vec3, f64)]) -> f64 {
        planes.iter().fold(f64::NEG_INFINITY, |g, (n, d)| {
            let r = (0..3).map(|k| self.half[k] * n.dot(&self.axes[k]).abs()).sum::<f64>();
            g.max(n.dot(&self.centre.coords) - r - d)
        })
    }

    /// The box axis a triangle's unit normal `n` lies along (within 1e-9), if any: a face of
    /// the box parallel to the triangle.
    pub fn parallel_axis(&self, n: Option<Vec3>) -> Option<usize> {
        let n = n?;
        self.axes.iter().position(|a| n.dot(a).abs() > 1.0 - 1e-9)
    }

    /// True when the triangle and this box have parallel features (within 1e-9): the
    /// triangle's normal along a box axis or perpendicular to one, or a triangle edge
    /// perpendicular to a box axis (parallel to a box face). These are the ties where GJK can
    /// stop early on a wrong answer.
    pub fn degenerate_with(&self, t: &Triangle) -> bool {
        const EPS: f64 = 1e-9;
        let edges = [t.b - t.a, t.c - t.b, t.a - t.c];
        let lengths = edges.map(|e| e.norm());
        let n = edges[0].cross(&edges[1]);
        let nn = n.norm();
        self.axes.iter().any(|a| {
            let c = n.dot(a).abs();
            c <= EPS * nn || c >= (1.0 - EPS) * nn || edges.iter().zip(&lengths).any(|(e, l)| e.dot(a).abs() <= EPS * l)
        })
    }

    /// The exact distance from this box (when it is the piece itself, a cuboid) to a triangle
    /// parallel to its faces across axis `k`: with `h` the gap along that axis and `d` the
    /// distance, in the plane of the other two axes, between the box's rectangle and the
    /// triangle's projection, `sqrt(h^2 + d^2)` (the box's cross-section is the same rectangle
    /// at every height, so the two parts are independent).
    pub fn parallel_triangle_distance(&self, k: usize, t: &Triangle) -> f64 {
        let v = [t.a - self.centre, t.b - self.centre, t.c - self.centre];
        let h = gap(&self.axes[k], &v, self.half[k]).max(0.0);
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let p = v.map(|w| nalgebra::Vector2::new(self.axes[i].dot(&w), self.axes[j].dot(&w)));
        let d = rectangle_triangle_distance(self.half[i], self.half[j], &p);
        (h * h + d * d).sqrt()
    }

    /// The separating-axis lower bound `lb(T) >= 0` of the distance from the piece to the
    /// triangle `t` (mesh frame) with unit normal `n` ([`TriangleNormals`]).
    pub fn lower_bound(&self, t: &Triangle, n: Option<Vec3>) -> f64 {
        let v = [t.a - self.centre, t.b - self.centre, t.c - self.centre];
        let mut lb = 0.0_f64;
        for (k, a) in self.axes.iter().enumerate() {
            lb = lb.max(gap(a, &v, self.half[k]));
        }
        if let Some(n) = n {
            let r = (0..3).map(|k| self.half[k] * n.dot(&self.axes[k]).abs()).sum::<f64>();
            lb = lb.max(gap(&n, &v, r));
        }
        lb
    }
}

/// Appends to `out` the triangles of `mesh` that may lie within `margin` of the piece in `bx`:
/// the BVH's leaves under nodes that meet the grown box and are not separated from the piece's
/// box by more than `margin` along its axes, whose separating-axis bound is at most `margin`,
/// with that bound, in BVH order. Every triangle within `margin` of the piece is among them.
pub fn triangles_near(bx: &PieceBox, mesh: &TriMesh, normals: &TriangleNormals, margin: f64, out: &mut Vec<(f64, u32)>) {
    triangles_near_within(bx, mesh, normals, margin, margin, out);
}

/// [`triangles_near`] for `margin` (the box grown by it is what the BVH's boxes must meet), of
/// which only the triangles whose separating-axis bound is at most `cutoff` (at most `margin`)
/// are kept, BVH nodes farther than `cutoff` along the piece box's axes pruned: exactly those
/// of `triangles_near(margin)` with a bound at most `cutoff` (a triangle's box holds the
/// triangle, so its gap along an axis is at most the triangle's), from fewer nodes.
pub fn triangles_near_within(bx: &PieceBox, mesh: &TriMesh, normals: &TriangleNormals, margin: f64, cutoff: f64, out: &mut Vec<(f64, u32)>) {
    let query = bx.query_aabb(margin);
    let keep = |node: &BvhNode| {
        let aabb = node.aabb();
        aabb.intersects(&query) && bx.aabb_gap(&aabb) <= cutoff
    };
    for i in mesh.bvh().leaves(keep) {
        let lb = bx.lower_bound(&mesh.triangle(i), normals.get(i));
        if lb <= cutoff {
            out.push((lb, i));
        }
    }
}

/// A triangle is skipped by [`piece_intersects_mesh`] only when the separating-axis bound puts
/// the piece at least this far from it (m): far above the tolerance of parry's GJK verdicts.
pub const INTERSECTION_SLACK: f64 = 1e-9;

/// Whether the convex `piece` at `piece_pose` overlaps `mesh` at `mesh_pose` (both in one
/// frame): `query::intersection_test(piece_pose, piece, mesh_pose, mesh)`'s verdict, from fewer
/// triangle tests. parry tests every triangle whose box meets the piece's axis-aligned box; here
/// a BVH box farther than [`INTERSECTION_SLACK`] from the piece's own box along its axes, and a
/// triangle whose separating-axis bound (step 2) exceeds it, are skipped: the piece's box, which
/// contains the piece, is apart from them, so parry's test would find no overlap there either.
/// The piece's pose in the mesh's frame is composed as parry's query composes it, so each
/// remaining triangle's test is parry's own computation.
pub fn piece_intersects_mesh(piece_pose: &Pose, piece: &dyn Shape, mesh_pose: &Pose, mesh: &TriMesh, normals: &TriangleNormals) -> bool {
    let rel = piece_pose.inv_mul(mesh_pose).inverse();
    let aabb = piece.compute_aabb(&rel);
    let bx = PieceBox::new(piece, &rel);
    let keep = |node: &BvhNode| {
        let b = node.aabb();
        b.intersects(&aabb) && bx.aabb_gap(&b) <= INTERSECTION_SLACK
    };
    mesh.bvh().leaves(keep).any(|i| {
        let tri = mesh.triangle(i);
        bx.lower_bound(&tri, normals.get(i)) <= INTERSECTION_SLACK && DefaultQueryDispatcher.intersection_test(&rel, &tri, piece) == Ok(true)
    })
}

/// Margin-limited closest points between the convex `piece` at `piece_pose` and `mesh` at
/// `mesh_pose` (both in the plan frame): `Intersecting`, `WithinMargin(on piece, on mesh)` in
/// the plan frame when the distance is at most `margin` (m), or `Disjoint`. See the module
/// documentation for the culling and why the answer equals the unculled query's. The planner
/// uses [`distance_piece_mesh`]; this form is the one the tests hold against parry's query.
#[cfg(test)]
pub fn closest_points_piece_mesh(
    piece_pose: &Pose,
    piece: &dyn Shape,
    mesh_pose: &Pose,
    mesh: &TriMesh,
    normals: &TriangleNormals,
    margin: f64,
) -> ClosestPoints {
    // The piece in the mesh frame (composed as parry's own piece-vs-mesh query does, so that
    // every per-triangle query below sees bit-identical input), and its oriented box there.
    let rel = piece_pose.inv_mul(mesh_pose).inverse();
    let bx = PieceBox::new(piece, &rel);
    let mut candidates = Vec::new();
    triangles_near(&bx, mesh, normals, margin, &mut candidates);
    candidates.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));

    closest_points_certified(&rel, piece, &bx, mesh, normals, margin, &candidates, piece_pose, mesh_pose).0
}

/// [`closest_points_piece_mesh`] with a certified lower bound of the distance (module docs,
/// step 4): `(closest points, distance)`, the distance `0` when intersecting and `margin` when
/// disjoint. The planner asks [`distance_piece_mesh_within`]; this is its full form.
#[cfg(test)]
pub fn distance_piece_mesh(piece_pose: &Pose, piece: &dyn Shape, mesh_pose: &Pose, mesh: &TriMesh, normals: &TriangleNormals, margin: f64) -> (ClosestPoints, f64) {
    distance_piece_mesh_within(piece_pose, piece, mesh_pose, mesh, normals, margin, margin)
}

/// [`distance_piece_mesh`] with `margin`, when the piece is known to be within `cutoff`
/// (at most `margin`) of the mesh: the same answer from the triangles of
/// [`triangles_near_within`]. The candidates of the full query are visited in increasing
/// separating-axis bound and the visit ends once the bound exceeds the best distance so far;
/// with that distance at most `cutoff`, the triangles past `cutoff` are never reached, and the
/// ones before it see the same margins (the best so far, or `cutoff` where the full query has a
/// provisional best beyond it that a later triangle replaces). When GJK finds nothing within
/// `cutoff`, returns `Disjoint` with the full query's certified distance capped at `cutoff`
/// (below it only where a triangle's certificate is).
#[allow(clippy::too_many_arguments)]
pub fn distance_piece_mesh_within(piece_pose: &Pose, piece: &dyn Shape, mesh_pose: &Pose, mesh: &TriMesh, normals: &TriangleNormals, margin: f64, cutoff: f64) -> (ClosestPoints, f64) {
    let rel = piece_pose.inv_mul(mesh_pose).inverse();
    let bx = PieceBox::new(piece, &rel);
    let mut candidates = Vec::new();
    triangles_near_within(&bx, mesh, normals, margin, cutoff, &mut candidates);
    candidates.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    closest_points_certified(&rel, piece, &bx, mesh, normals, cutoff, &candidates, piece_pose, mesh_pose)
}

/// A lower bound of the distance between convex shapes `a` at `pa` and `b` at `pb` whose GJK
/// closest points are `wa` and `wb` (module docs, step 4); `fallback` is another lower bound,
/// used when GJK has not converged.
pub fn certified_distance(pa: &Pose, a: &dyn Shape, pb: &Pose, b: &dyn Shape, wa: &Pt3, wb: &Pt3, fallback: f64) -> f64 {
    let d = (wb - wa).norm();
    let (Some(sa), Some(sb)) = (a.as_support_map(), b.as_support_map()) else { return d };
    let Some(n) = (wb - wa).try_normalize(1e-300) else { return d };
    let pa_n = sa.support_point(pa, &n);
    let pb_n = sb.support_point(pb, &-n);
    let l = n.dot(&(pb_n - pa_n));
    if l >= d - 1e-9 * (1.0 + d) {
        d
    } else {
        l.max(fallback).clamp(0.0, d)
    }
}

/// The separating-axis lower bound of the distance between two convex shapes from their
/// bounding boxes' face axes (which contain them): `max over those axes of the projections'
/// gap`, at least 0.
pub fn box_axes_lower_bound(pa: &Pose, a: &dyn Shape, pb: &Pose, b: &dyn Shape) -> f64 {
    let ba = PieceBox::new(a, pa);
    let bb = PieceBox::new(b, pb);
    let mut lb = 0.0_f64;
    let d = bb.centre - ba.centre;
    for axis in ba.axes.iter().chain(bb.axes.iter()) {
        let ra: f64 = (0..3).map(|k| ba.half[k] * axis.dot(&ba.axes[k]).abs()).sum();
        let rb: f64 = (0..3).map(|k| bb.half[k] * axis.dot(&bb.axes[k]).abs()).sum();
        lb = lb.max(axis.dot(&d).abs() - ra - rb);
    }
    lb
}

#[allow(clippy::too_many_arguments)]
fn closest_points_certified(
    rel: &Pose,
    piece: &dyn Shape,
    bx: &PieceBox,
    mesh: &TriMesh,
    normals: &TriangleNormals,
    margin: f64,
    candidates: &[(f64, u32)],
    piece_pose: &Pose,
    mesh_pose: &Pose,
) -> (ClosestPoints, f64) {
    let rel = *rel;
    // (distance, point on the piece in its frame, point on the mesh in the mesh frame)
    let mut best: Option<(f64, Pt3, Pt3)> = None;
    let mut certified = f64::INFINITY;
    // The last closest points' direction (step 5) and the piece's reach along it.
    let mut axis: Option<SeparatingAxis> = None;
    for &(lb, i) in candidates {
        let cut = best.map_or(margin, |b| b.0);
        if lb > cut {
            break;
        }
        // Triangle first, piece second, in the mesh frame: parry's per-part query.
        let tri = mesh.triangle(i);
        if axis.is_some_and(|a| a.beyond(&tri, cut)) {
            continue;
        }
        // GJK can overstate a distance (step 4): its answers are certified, and a triangle
        // parallel to a face of a box piece, where it fails, gets its exact distance whatever
        // GJK says. GJK is asked without a margin: its margin-limited "disjoint" was wrong for
        // a face closing on a parallel mesh edge (3 mm or more for a true 15 um).
        // A box piece in general position against the triangle (no face, edge or normal of
        // one parallel to the other's) is where GJK converges: it is asked with the margin and
        // trusted. Every other pairing takes the guarded path.
        let cuboid = piece.as_cuboid().is_some();
        let guarded = !cuboid || bx.degenerate_with(&tri);
        let exact = match (bx.parallel_axis(normals.get(i)), cuboid) {
            (Some(k), true) => Some(bx.parallel_triangle_distance(k, &tri)),
            _ => None,
        };
        if let Some(e) = exact {
            certified = certified.min(e);
        }
        match DefaultQueryDispatcher.closest_points(&rel, &tri, piece, if guarded { f64::MAX } else { cut }) {
            Ok(ClosestPoints::Intersecting) => return (ClosestPoints::Intersecting, 0.0),
            Ok(ClosestPoints::WithinMargin(on_tri, on_piece)) => {
                let d = (on_tri - rel * on_piece).norm();
                if !guarded {
                    certified = certified.min(d);
                } else if exact.is_none() {
                    let c = certified_distance(&Pose::identity(), &tri, &rel, piece, &on_tri, &(rel * on_piece), lb);
                    certified = certified.min(c);
                }
                if d <= cut && best.is_none_or(|b| d < b.0) {
                    best = Some((d, on_piece, on_tri));
                }
                axis = SeparatingAxis::new(&rel, piece, &(rel * on_piece), &on_tri).or(axis);
            }
            _ => {}
        }
    }
    match best {
        Some((d, on_piece, on_tri)) => (ClosestPoints::WithinMargin(piece_pose * on_piece, mesh_pose * on_tri), certified.min(d)),
        None => (ClosestPoints::Disjoint, certified.min(margin)),
    }
}

/// A unit direction `n` from a convex piece toward a mesh (the mesh's frame) and the piece's
/// reach along it, `h = max over the piece of n . x`: a triangle whose vertices all lie beyond
/// `h + s` along `n` is more than `s` from the piece (step 5).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SeparatingAxis {
    n: Vec3,
    h: f64,
}

/// Slack (m) of [`SeparatingAxis::beyond`] over its rounding: the gap it computes is within
/// about `1e-16` m of the exact one at the scale of a hand.
const AXIS_SLACK: f64 = 1e-12;

impl SeparatingAxis {
    /// The direction from `from` (a point of the piece, placed by `pose`) to `to` (mesh frame),
    /// with the piece's reach along it; `None` when the points coincide or the piece has no
    /// support function.
    pub(crate) fn new(pose: &Pose, piece: &dyn Shape, from: &Pt3, to: &Pt3) -> Option<Self> {
        Self::along(pose, piece, &(to - from).try_normalize(1e-300)?)
    }

    /// The unit direction `n` with the piece's reach along it (`None` when the piece has no
    /// support function).
    pub(crate) fn along(pose: &Pose, piece: &dyn Shape, n: &Vec3) -> Option<Self> {
        let support = piece.as_support_map()?;
        Some(Self { n: *n, h: n.dot(&support.support_point(pose, n).coords) })
    }

    /// Whether triangle `t` is certainly farther than `s` from the piece: the gap between the
    /// piece's reach and the triangle's nearest vertex along the axis exceeds `s` (by
    /// [`AXIS_SLACK`]).
    #[inline]
    pub(crate) fn beyond(&self, t: &Triangle, s: f64) -> bool {
        let lo = self.n.dot(&t.a.coords).min(self.n.dot(&t.b.coords)).min(self.n.dot(&t.c.coords));
        lo - self.h > s + AXIS_SLACK
    }
}

/// The gap along the unit axis `a` between the points `v` (relative to the box centre) and a
/// box of half-width `r` along `a` centred at the origin (negative when the projections overlap).
#[inline]
fn gap(a: &Vec3, v: &[Vec3; 3], r: f64) -> f64 {
    let p = [a.dot(&v[0]), a.dot(&v[1]), a.dot(&v[2])];
    let lo = p[0].min(p[1]).min(p[2]);
    let hi = p[0].max(p[1]).max(p[2]);
    (lo - r).max(-r - hi)
}

/// The distance between the rectangle `|x| <= hx, |y| <= hy` and the triangle `p` in the plane
/// (0 when they meet): between disjoint convex polygons it is reached at a vertex of one and an
/// edge of the other, and they meet when no axis of the rectangle or normal of the triangle
/// separates them.
fn rectangle_triangle_distance(hx: f64, hy: f64, p: &[nalgebra::Vector2<f64>; 3]) -> f64 {
    use nalgebra::Vector2;
    let separation = |axis: Vector2<f64>| {
        let r = hx * axis.x.abs() + hy * axis.y.abs();
        let pr = p.map(|q| axis.dot(&q));
        let (lo, hi) = (pr[0].min(pr[1]).min(pr[2]), pr[0].max(pr[1]).max(pr[2]));
        (lo - r).max(-r - hi)
    };
    let mut axes = vec![Vector2::x(), Vector2::y()];
    for e in 0..3 {
        let d = p[(e + 1) % 3] - p[e];
        if let Some(n) = Vector2::new(-d.y, d.x).try_normalize(0.0) {
            axes.push(n);
        }
    }
    if axes.into_iter().all(|a| separation(a) <= 0.0) {
        return 0.0;
    }
    let to_rect = |q: &Vector2<f64>| Vector2::new((q.x.abs() - hx).max(0.0), (q.y.abs() - hy).max(0.0)).norm();
    let to_segment = |c: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>| {
        let ab = b - a;
        let t = if ab.norm_squared() > 0.0 { ((c - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
        (a + ab * t - c).norm()
    };
    let mut best = p.iter().map(to_rect).fold(f64::INFINITY, f64::min);
    for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
        let c = Vector2::new(sx * hx, sy * hy);
        for e in 0..3 {
            best = best.min(to_segment(c, p[e], p[(e + 1) % 3]));
        }
    }
    best
}
