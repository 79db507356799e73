//! Collision and proximity queries between hand links and the bodies of a scene (the object and
//! any obstacles), over parry3d.
//!
//! Every body is placed in the plan frame (the object frame); its query structures (the mesh
//! BVH) are built once, when the body is made, never per candidate. Hand links are unions of
//! convex pieces, so every query is convex-vs-body:
//! - `intersects`: any piece overlaps any body;
//! - `distance`: the smallest distance from a link to any body (0 when overlapping);
//! - `sweep`: the first time of impact of a link moving in a straight line (parry's linear
//!   shape cast, exact up to `target_distance`; against a mesh with tighter culling,
//!   `mesh_sweep`);
//! - `contacts`: every mesh triangle within a threshold of a link, with the closest points.

use parry3d_f64::query::{self, ClosestPoints, ShapeCastOptions};
use parry3d_f64::shape::{SharedShape, TriMesh};

use crate::hand::Link;
use crate::mesh_proximity::{box_axes_lower_bound, certified_distance, distance_piece_mesh_within, piece_intersects_mesh, triangles_near, PieceBox, SeparatingAxis, TriangleNormals};
use crate::math::{Pose, Pt3, Vec3};
use crate::mesh_sweep::cast_piece_mesh;
use crate::support::OctantSupport;

/// What a body is in the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BodyKind {
    /// The object being grasped.
    Object,
    /// An obstacle (index among the obstacles).
    Obstacle(usize),
}

/// A static body: a shape with a pose in the plan frame.
#[derive(Clone)]
pub struct Body {
    /// What it is.
    pub kind: BodyKind,
    /// Its shape (a triangle mesh or any parry shape).
    pub shape: SharedShape,
    /// Body frame to plan frame.
    pub pose: Pose,
    /// A closed, oriented copy of the mesh for inside tests (a link wholly inside a solid body
    /// touches none of its surface but still collides).
    pub solid: Option<std::sync::Arc<TriMesh>>,
    /// A convex polytope containing the body (its 26-DOP), when the body is not itself convex:
    /// a cheap lower bound of distances far from the body.
    pub hull: Option<SharedShape>,
    /// The support function of `hull`'s vertices by octant ([`OctantSupport`]): the points the
    /// hull's own support function gives, from fewer vertices.
    pub hull_support: Option<std::sync::Arc<OctantSupport>>,
    /// The 26 half-spaces `n . x <= d` (body frame) whose intersection is that polytope
    /// (empty when there is none): a yet cheaper lower bound, used to skip pieces that cannot
    /// be the nearest.
    pub hull_planes: Vec<(Vec3, f64)>,
    /// The unit normals of the mesh's triangles, when the body is a triangle mesh.
    pub normals: Option<std::sync::Arc<TriangleNormals>>,
}

impl Body {
    /// The unit normals of `mesh` (this body's mesh): the ones kept with the body, or computed
    /// now for a body made without them.
    fn triangle_normals(&self, mesh: &TriMesh) -> std::borrow::Cow<'_, TriangleNormals> {
        match &self.normals {
            Some(n) => std::borrow::Cow::Borrowed(n.as_ref()),
            None => std::borrow::Cow::Owned(TriangleNormals::of(mesh)),
        }
    }
}

/// A contact between one piece of a link and a body, in the plan frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawContact {
    /// Which body.
    pub body: BodyKind,
    /// The point on the body's surface (m).
    pub point: Pt3,
    /// Unit normal pointing from the link into the body.
    pub normal: Vec3,
    /// Separation distance (m; <= 0 when touching or overlapping).
    pub distance: f64,
}

/// The clearance of a link: distance to the nearest body (exact below the threshold it was
/// asked with, a lower bound above), which body, and where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearance {
    /// Distance (m); 0 when overlapping.
    pub distance: f64,
    /// The nearest body, if any.
    pub body: Option<BodyKind>,
    /// The closest points (on the link, on the body) in the plan frame, when the distance is
    /// exact and positive.
    pub witness: Option<(Pt3, Pt3)>,
    /// True when every piece's distance was its distance to the bodies' hulls (their 26-DOPs),
    /// each beyond the threshold, so that no mesh or other shape was asked. Such a distance `d`,
    /// less how far any point of the link then moves, stays below the link's answer as long as
    /// that bound is beyond the threshold: every piece is then still beyond it from the hulls,
    /// so the answer is a hull distance too (up to GJK's tolerance, `1e-9 (1 + d)`). Answers
    /// from a mesh need not be: beyond the threshold they may be any lower bound above it
    /// (`node_bound` in a hollow), and a later answer may be smaller.
    pub hulls_only: bool,
}

/// The bodies of a scene with their query structures.
#[derive(Clone)]
pub struct World {
    /// All bodies; the object first.
    pub bodies: Vec<Body>,
}

impl World {
    /// True when any piece of `link` at `pose` overlaps any body: crosses its surface, or lies
    /// wholly inside a solid body.
    ///
    /// A piece that does not cross the surface lies wholly inside or wholly outside, so one of
    /// its points decides. A point outside one of the body's half-spaces (`hull_planes`, whose
    /// intersection contains the body) is outside the body: only the others need the mesh's
    /// point-inside query, the costly part of the start checks.
    pub fn intersects(&self, link: &Link, pose: &Pose) -> bool {
        use parry3d_f64::query::PointQuery;
        link.pieces.iter().any(|p| {
            let pp = pose * p.local;
            self.bodies.iter().any(|b| {
                let crosses = match b.shape.as_trimesh() {
                    // parry's verdict, from fewer triangle tests.
                    Some(mesh) => piece_intersects_mesh(&pp, p.shape.as_ref(), &b.pose, mesh, &b.triangle_normals(mesh)),
                    None => query::intersection_test(&pp, p.shape.as_ref(), &b.pose, b.shape.as_ref()).unwrap_or(true),
                };
                crosses
                    || b.solid.as_ref().is_some_and(|s| {
                        let inside = pose * p.inside;
                        let local = b.pose.inverse_transform_point(&inside);
                        b.hull_planes.iter().all(|(n, d)| n.dot(&local.coords) <= *d) && s.contains_point(&b.pose, &inside)
                    })
            })
        })
    }

    /// The clearance of `link` at `pose`: the smallest distance to any body, that body, and the
    /// closest points when the distance is exact.
    ///
    /// Exact when it is below `exact_below` (m); above, it may be any lower bound of the true
    /// distance that is itself above `exact_below`. A body's convex hull contains the body, so
    /// the distance to the hull never exceeds the distance to the body: far from the body one
    /// convex-convex query replaces a search over the mesh triangles, which is what makes
    /// conservative advancement cheap. The polytope used is the body's 26-DOP (see
    /// `dop26_vertices`): it contains the hull, so the bound still holds, and its few vertices
    /// keep each support-point search short.
    ///
    /// A piece in a hollow of a body (inside its 26-DOP, but with no triangle within
    /// `exact_below`: in a mug, between an airplane's wings) would otherwise get `exact_below`
    /// itself, and closing would move it by that much per round. There the BVH's boxes give a
    /// larger bound instead (`node_bound`, up to four margins): every triangle lies in a box,
    /// so the smallest gap between the piece's box and a cut of the tree bounds them all.
    ///
    /// The pieces are asked nearest first by their boxes' gaps from each body's half-spaces
    /// (`HalfspaceGaps`), and a piece whose gap already reaches the best distance is passed
    /// over: the gap is below its distance, so it cannot be nearer. The answer is the smallest
    /// of the pieces' own, but where two pieces lie at one distance (faces parallel to a
    /// body's), GJK's distances for them differ in the last bits, and the order decides which
    /// of the two is answered: up to 2.2e-14 m either way against asking them in the link's
    /// order, in the plans compared (bench/README.md, "Closing: the nearest piece first";
    /// tests/clearance_nearest_first.rs holds the answer against the pieces' own).
    pub fn clearance(&self, link: &Link, pose: &Pose, exact_below: f64) -> Clearance {
        self.clearance_within(link, pose, exact_below, f64::INFINITY)
    }

    /// [`World::clearance`] of a link known to be within `upper` (m) of some body (an upper
    /// bound of its distance, such as the distance between a point of the link and a point of
    /// a body): the same answer from fewer mesh triangles when `upper` is well below
    /// `exact_below`.
    ///
    /// The nearest piece is within `upper` of its body, so a piece farther than that from a
    /// mesh body cannot be the nearest. Each piece's exact mesh query is asked for the
    /// triangles within a cut-off `c = 1.25 upper` only
    /// (`mesh_proximity::distance_piece_mesh_within`: the full query's answer whenever the
    /// distance it finds is at most `c`), with no hull distance first (the cut-off prunes
    /// sooner), and a piece that finds nothing within `c`, every triangle certified at least
    /// `c` away, is passed over. Where a piece finds nothing within `c` but some triangle's
    /// certificate is below it (GJK's distance overstated near parallel features), or where no
    /// piece comes within `c` at all (a wrong bound), the plain query answers. So the nearest
    /// piece, whose nearest triangle is certified at most `upper < c` away, is never passed
    /// over, whatever `c` above `upper` is: the factor only trades the triangles kept against
    /// how often GJK's overstatement sends the query back. Bodies that are not meshes are asked as by
    /// the plain query. One difference remains, and it errs low: the plain query passes over a
    /// piece whose 26-DOP distance reaches the best so far, and that distance may exceed the
    /// truth by GJK's tolerance (1e-9 relative), so with two pieces within that of each other
    /// this query may answer the other one, up to 1e-9 nearer. And where a triangle's GJK has
    /// not converged, the two queries, which pass over different triangles by their last
    /// separating direction (`mesh_proximity`, step 5), may certify different bounds, both
    /// valid. tests/clearance_within.rs finds no difference, bit for bit; bench/README.md lists
    /// what the plans compared there showed ("Closing: clearances within the last closest
    /// points"; "Closing: the last separating direction").
    pub fn clearance_within(&self, link: &Link, pose: &Pose, exact_below: f64, upper: f64) -> Clearance {
        // A quarter above the bound: GJK overstates distances near parallel faces, and a nearest
        // piece it puts beyond the cut-off sends the query back to the plain one (measured
        // against 1 and 2: bench/README.md).
        let cutoff = exact_below.min(1.25 * upper + 1e-12);
        let bounded = cutoff < exact_below;
        let mut best = Clearance { distance: f64::INFINITY, body: None, witness: None, hulls_only: true };
        let mut hulls_only = true;
        let gaps = HalfspaceGaps::new(self, link, pose);
        for pi in gaps.nearest_first() {
            let p = &link.pieces[pi];
            let pp = pose * p.local;
            for (bi, b) in self.bodies.iter().enumerate() {
                // A piece whose separation from the body's half-spaces already reaches the best
                // distance cannot be nearer (the half-spaces' bound is below the hull's distance,
                // which is below the body's): skipping it changes nothing.
                if best.distance.is_finite() && gaps.gap(pi, bi) >= best.distance {
                    continue;
                }
                // The hull's distance first; the exact one only where the hull is near. (With a
                // cut-off, a mesh's exact query comes at once: it prunes sooner.)
                let mesh = b.shape.as_trimesh();
                let mut d = match &b.hull {
                    Some(_) if bounded && mesh.is_some() => f64::NEG_INFINITY,
                    Some(h) => convex_distance_with(&pp, p.shape.as_ref(), &b.pose, h.as_ref(), b.hull_support.as_deref()),
                    None => f64::NEG_INFINITY,
                };
                let mut witness = None;
                if d <= exact_below && d < best.distance {
                    hulls_only = false;
                    // Closest points within the margin prune every BVH node farther than it.
                    d = match mesh {
                        Some(mesh) => {
                            let (cp, dist) = distance_piece_mesh_within(&pp, p.shape.as_ref(), &b.pose, mesh, &b.triangle_normals(mesh), exact_below, cutoff);
                            match cp {
                                ClosestPoints::WithinMargin(a, c) => {
                                    witness = Some((a, c));
                                    dist
                                }
                                // Nothing within the cut-off, and every triangle certified
                                // at least that far: the piece is not the nearest.
                                ClosestPoints::Disjoint if bounded && dist >= cutoff => continue,
                                // Some triangle's certificate is below the cut-off though GJK
                                // put it beyond (GJK overstates near parallel features): the
                                // plain query, whose answer holds that certificate.
                                ClosestPoints::Disjoint if bounded => return self.clearance(link, pose, exact_below),
                                // Nothing within the margin, where the hull's bound is no help
                                // (the piece is in a hollow of the body): the mesh's BVH boxes
                                // give a lower bound farther out.
                                ClosestPoints::Disjoint => {
                                    let bx = PieceBox::new(p.shape.as_ref(), &b.pose.inv_mul(&pp));
                                    node_bound(&bx, mesh, HOLLOW_REACH * exact_below, HOLLOW_NODE * exact_below).max(dist)
                                }
                                ClosestPoints::Intersecting => dist,
                            }
                        }
                        None => match query::closest_points(&pp, p.shape.as_ref(), &b.pose, b.shape.as_ref(), exact_below) {
                            Ok(ClosestPoints::Intersecting) | Err(_) => 0.0,
                            Ok(ClosestPoints::WithinMargin(a, c)) => {
                                witness = Some((a, c));
                                let lb = box_axes_lower_bound(&pp, p.shape.as_ref(), &b.pose, b.shape.as_ref());
                                certified_distance(&pp, p.shape.as_ref(), &b.pose, b.shape.as_ref(), &a, &c, lb)
                            }
                            Ok(ClosestPoints::Disjoint) => exact_below,
                        },
                    };
                }
                if d < best.distance {
                    best = Clearance { distance: d, body: Some(b.kind), witness, hulls_only: true };
                }
            }
        }
        let found = best.distance <= cutoff;
        if bounded && !found {
            return self.clearance(link, pose, exact_below);
        }
        best.hulls_only = hulls_only;
        best
    }

    /// The first time of impact (distance travelled, m) of `link` at `pose` moving along the unit
    /// direction `dir`, up to `max_distance`, stopping at `target_distance` from a body. `None`
    /// when nothing is hit.
    pub fn sweep(&self, link: &Link, pose: &Pose, dir: &Vec3, max_distance: f64, target_distance: f64) -> Option<(f64, BodyKind)> {
        let options = ShapeCastOptions {
            max_time_of_impact: max_distance,
            target_distance,
            stop_at_penetration: true,
            compute_impact_geometry_on_penetration: false,
        };
        let mut best: Option<(f64, BodyKind)> = None;
        for p in &link.pieces {
            let pp = pose * p.local;
            for b in &self.bodies {
                let toi = match b.shape.as_trimesh() {
                    // parry's time, bit for bit, from fewer triangle casts.
                    Some(mesh) => cast_piece_mesh(&pp, dir, p.shape.as_ref(), &b.pose, mesh, &b.triangle_normals(mesh), options),
                    None => query::cast_shapes(&pp, dir, p.shape.as_ref(), &b.pose, &Vec3::zeros(), b.shape.as_ref(), options).ok().flatten().map(|h| h.time_of_impact),
                };
                if let Some(t) = toi {
                    if best.is_none_or(|(bt, _)| t < bt) {
                        best = Some((t, b.kind));
                    }
                }
            }
        }
        best
    }

    /// Every contact between `link` at `pose` and a body within `threshold` (m). Mesh bodies give
    /// one contact per triangle within the threshold (closest points of the piece and the
    /// triangle); other shapes give one per piece.
    pub fn contacts(&self, link: &Link, pose: &Pose, threshold: f64, out: &mut Vec<RawContact>) {
        for p in &link.pieces {
            let pp = pose * p.local;
            for b in &self.bodies {
                let rel = b.pose.inv_mul(&pp);
                if let Some(mesh) = b.shape.as_trimesh() {
                    self.mesh_contacts(mesh, b, &rel, p.shape.as_ref(), threshold, out);
                } else if let Ok(Some(c)) = query::contact(&b.pose, b.shape.as_ref(), &pp, p.shape.as_ref(), threshold) {
                    out.push(RawContact { body: b.kind, point: c.point1, normal: c.normal2.into_inner(), distance: c.dist });
                }
            }
        }
    }

    fn mesh_contacts(
        &self,
        mesh: &TriMesh,
        body: &Body,
        piece_in_body: &Pose,
        shape: &dyn parry3d_f64::shape::Shape,
        threshold: f64,
        out: &mut Vec<RawContact>,
    ) {
        // Only triangles that the separating-axis bound does not put beyond the threshold: the
        // contact query would find no contact with the others.
        let mut near = Vec::new();
        triangles_near(&PieceBox::new(shape, piece_in_body), mesh, &body.triangle_normals(mesh), threshold, &mut near);
        // Nor the triangles that the last contact's normal puts beyond it (`mesh_proximity`,
        // step 5): they are farther than the threshold too.
        let mut axis: Option<SeparatingAxis> = None;
        for &(_, tri) in &near {
            let t = mesh.triangle(tri);
            if axis.is_some_and(|a| a.beyond(&t, threshold)) {
                continue;
            }
            // Closest points of the triangle (shape 1) and the piece (shape 2), in the body frame.
            if let Ok(Some(c)) = query::contact(&Pose::identity(), &t, piece_in_body, shape, threshold) {
                // normal1 points out of the triangle, toward the piece.
                axis = SeparatingAxis::along(piece_in_body, shape, &-c.normal1.into_inner());
                out.push(RawContact {
                    body: body.kind,
                    point: body.pose * c.point1,
                    // normal2 points out of the piece, toward the triangle: into the body.
                    normal: body.pose.rotation * c.normal2.into_inner(),
                    distance: c.dist,
                });
            }
        }
    }
}

/// How many (piece, body) gaps [`HalfspaceGaps`] keeps without allocating: a Barrett link has
/// three pieces and a scene one to three bodies.
const INLINE_GAPS: usize = 16;

/// Each piece's separation from each body's half-spaces (`PieceBox::halfspace_gap`, a lower
/// bound of its distance to the body; minus infinity for a body without half-spaces), and the
/// pieces ordered by their smallest, nearest first (ties in the link's order).
///
/// Asked in that order, the nearest piece tends to come first, and its distance then passes
/// over the pieces whose gaps already reach it, where the link's order asked them first (a
/// Barrett link's pieces run from its joint to its tip, and the tip is most often nearest).
/// A link of one piece has nothing to order, and its gap from the first body is never asked
/// for (nothing is best yet when it is asked), so that one is not computed (an Allegro link is
/// one hull).
struct HalfspaceGaps {
    bodies: usize,
    pieces: usize,
    /// `gap(k, b)` at `k * bodies + b`, inline when every gap fits.
    gaps_inline: [f64; INLINE_GAPS],
    gaps_heap: Vec<f64>,
    /// The pieces nearest first, inline when the gaps are.
    order_inline: [u16; INLINE_GAPS],
    order_heap: Vec<usize>,
}

impl HalfspaceGaps {
    fn new(world: &World, link: &Link, pose: &Pose) -> Self {
        let (n, m) = (link.pieces.len(), world.bodies.len());
        let inline = n * m <= INLINE_GAPS;
        let mut out = Self { bodies: m, pieces: n, gaps_inline: [f64::NEG_INFINITY; INLINE_GAPS], gaps_heap: Vec::new(), order_inline: [0; INLINE_GAPS], order_heap: Vec::new() };
        if !inline {
            out.gaps_heap = vec![f64::NEG_INFINITY; n * m];
            out.order_heap = (0..n).collect();
        }
        let gaps = if inline { &mut out.gaps_inline[..n * m] } else { &mut out.gaps_heap[..] };
        for (k, p) in link.pieces.iter().enumerate() {
            let pp = pose * p.local;
            for (b, body) in world.bodies.iter().enumerate().skip(if n == 1 { 1 } else { 0 }) {
                if !body.hull_planes.is_empty() {
                    gaps[k * m + b] = PieceBox::new(p.shape.as_ref(), &body.pose.inv_mul(&pp)).halfspace_gap(&body.hull_planes);
                }
            }
        }
        if n == 1 {
            return out;
        }
        let nearest = |k: usize| gaps[k * m..(k + 1) * m].iter().copied().fold(f64::INFINITY, f64::min);
        if inline {
            // Insertion sort: stable, without allocating, for a handful of pieces.
            for k in 0..n {
                let mut i = k;
                while i > 0 && nearest(out.order_inline[i - 1] as usize) > nearest(k) {
                    out.order_inline[i] = out.order_inline[i - 1];
                    i -= 1;
                }
                out.order_inline[i] = k as u16;
            }
        } else {
            out.order_heap.sort_by(|&a, &b| nearest(a).total_cmp(&nearest(b)));
        }
        out
    }

    /// The pieces' indices, nearest first.
    fn nearest_first(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.pieces).map(|i| if self.order_heap.is_empty() { self.order_inline[i] as usize } else { self.order_heap[i] })
    }

    /// The gap (m) of piece `k` from body `b`.
    fn gap(&self, k: usize, b: usize) -> f64 {
        let i = k * self.bodies + b;
        if self.gaps_heap.is_empty() {
            self.gaps_inline[i]
        } else {
            self.gaps_heap[i]
        }
    }
}

/// In a hollow ([`World::clearance`]): how far out, in margins (`exact_below`), the BVH's boxes
/// are searched for a lower bound. Chosen by measurement (bench/README.md, "Closing, step 2"):
/// 4 against 8.
const HOLLOW_REACH: f64 = 4.0;
/// In a hollow: the half extent, in margins, below which a BVH box is taken whole rather than
/// searched further. Chosen by measurement: 4 against 1, 2 and 8.
const HOLLOW_NODE: f64 = 4.0;

/// A lower bound, at most `reach`, of the distance from the piece in `bx` to the triangles of
/// `mesh`: the smallest gap between the piece's box and the BVH boxes of a cut of the tree,
/// descending only into boxes nearer than the bound so far and larger than `size` (half
/// extent, m). Every triangle lies in a box of the cut, so none is nearer than the bound.
fn node_bound(bx: &PieceBox, mesh: &TriMesh, reach: f64, size: f64) -> f64 {
    use parry3d_f64::partitioning::TraversalAction;
    let query = bx.query_aabb(0.0);
    let mut lb = reach;
    mesh.bvh().traverse(|node| {
        let aabb = node.aabb();
        let mut g = bx.aabb_gap(&aabb);
        for k in 0..3 {
            g = g.max(aabb.mins[k] - query.maxs[k]).max(query.mins[k] - aabb.maxs[k]);
        }
        if g >= lb {
            TraversalAction::Prune
        } else if node.is_leaf() || aabb.half_extents().max() <= size {
            lb = g.max(0.0);
            TraversalAction::Prune
        } else {
            TraversalAction::Continue
        }
    });
    lb
}

/// A certified lower bound of the distance between two convex shapes (0 when they overlap):
/// GJK's answer checked by `mesh_proximity::certified_distance`.
pub fn convex_distance(pa: &Pose, a: &dyn parry3d_f64::shape::Shape, pb: &Pose, b: &dyn parry3d_f64::shape::Shape) -> f64 {
    convex_distance_with(pa, a, pb, b, None)
}

/// [`convex_distance`] with `b_support`, when given, answering `b`'s support queries (it must
/// give the very points `b`'s own support function gives, as [`OctantSupport`] does for a
/// polytope's vertices): the same distance, bit for bit, in fewer instructions.
///
/// parry's dispatcher sends every pair of support-mapped shapes but a ball or a half-space
/// against a polytope to its GJK on support maps, and so does this, with `b_support` in `b`'s
/// place; the others take the dispatcher.
pub fn convex_distance_with(pa: &Pose, a: &dyn parry3d_f64::shape::Shape, pb: &Pose, b: &dyn parry3d_f64::shape::Shape, b_support: Option<&OctantSupport>) -> f64 {
    use parry3d_f64::shape::{HalfSpace, SupportMap};
    let direct = match (b_support, a.as_support_map()) {
        (Some(sb), Some(sa)) if a.as_ball().is_none() && a.as_shape::<HalfSpace>().is_none() && b.as_support_map().is_some() => Some((sa, sb)),
        _ => None,
    };
    let cp = match direct {
        Some((sa, sb)) => Ok(query::details::closest_points_support_map_support_map(&pa.inv_mul(pb), sa, sb, f64::MAX).transform_by(pa, pb)),
        None => query::closest_points(pa, a, pb, b, f64::MAX),
    };
    match cp {
        Ok(ClosestPoints::WithinMargin(wa, wb)) => {
            let d = (wb - wa).norm();
            let n = (wb - wa).try_normalize(1e-300);
            // Only when GJK has not converged is the box bound needed (it costs more).
            let quick = match (n, a.as_support_map(), b.as_support_map()) {
                (Some(n), Some(sa), Some(sb)) => {
                    let on_b = match direct {
                        Some((_, fast)) => fast.support_point(pb, &-n),
                        None => sb.support_point(pb, &-n),
                    };
                    n.dot(&(on_b - sa.support_point(pa, &n))) >= d - 1e-9 * (1.0 + d)
                }
                _ => true,
            };
            if quick {
                d
            } else {
                certified_distance(pa, a, pb, b, &wa, &wb, box_axes_lower_bound(pa, a, pb, b))
            }
        }
        Ok(ClosestPoints::Disjoint) => f64::MAX,
        _ => 0.0,
    }
}

/// Wrap a triangle mesh (and its solid copy, if closed) as a body at `pose`.
pub fn mesh_body(kind: BodyKind, mesh: std::sync::Arc<TriMesh>, solid: Option<std::sync::Arc<TriMesh>>, pose: Pose) -> Body {
    let hull = parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&dop26_vertices(mesh.vertices())).map(|h| SharedShape(std::sync::Arc::new(h)));
    let hull_planes = if hull.is_some() { dop26_planes(mesh.vertices()) } else { Vec::new() };
    let normals = Some(std::sync::Arc::new(TriangleNormals::of(&mesh)));
    let hull_support = hull.as_ref().and_then(|h| h.as_convex_polyhedron()).map(|p| std::sync::Arc::new(OctantSupport::new(p.points())));
    Body { kind, shape: SharedShape(mesh), pose, solid, hull, hull_support, hull_planes, normals }
}

/// The 26 half-spaces `d . x <= max_p d . p` of the 26-DOP of `points`, for the unit
/// directions `d` along `{-1, 0, 1}^3 \ {0}` (see [`dop26_vertices`]).
pub(crate) fn dop26_planes(points: &[Pt3]) -> Vec<(Vec3, f64)> {
    let mut planes = Vec::with_capacity(26);
    for a in -1i32..=1 {
        for b in -1i32..=1 {
            for c in -1i32..=1 {
                if (a, b, c) != (0, 0, 0) {
                    let d = Vec3::new(a as f64, b as f64, c as f64).normalize();
                    planes.push((d, points.iter().map(|p| d.dot(&p.coords)).fold(f64::NEG_INFINITY, f64::max)));
                }
            }
        }
    }
    planes
}

/// The vertices of the 26-DOP of `points`: the intersection of the 26 half-spaces
/// `d . x <= max_p d . p` for the directions `d` in `{-1, 0, 1}^3 \ {0}`. It contains the convex
/// hull of the points (each half-space does), has at most 48 vertices, and exceeds a circle's
/// hull by at most `r (1 / cos(22.5 deg) - 1)`, about 8 % of the radius.
pub(crate) fn dop26_vertices(points: &[Pt3]) -> Vec<Pt3> {
    let planes = dop26_planes(points);
    let (dirs, h): (Vec<Vec3>, Vec<f64>) = planes.into_iter().unzip();
    let scale = h.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
    let mut out: Vec<Pt3> = Vec::new();
    for i in 0..26 {
        for j in i + 1..26 {
            for k in j + 1..26 {
                let m = nalgebra::Matrix3::from_rows(&[dirs[i].transpose(), dirs[j].transpose(), dirs[k].transpose()]);
                if m.determinant().abs() < 1e-9 {
                    continue;
                }
                let Some(x) = m.lu().solve(&Vec3::new(h[i], h[j], h[k])) else { continue };
                let inside = dirs.iter().zip(&h).all(|(d, hh)| d.dot(&x) <= hh + 1e-9 * scale);
                if inside && !out.iter().any(|q| (q.coords - x).norm() <= 1e-9 * scale) {
                    out.push(Pt3::from(x));
                }
            }
        }
    }
    out
}
