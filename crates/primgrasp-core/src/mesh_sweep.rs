//! The first time of impact of a convex piece moving in a straight line with a triangle mesh:
//! parry's linear shape cast on each triangle, with the triangles and the BVH's boxes culled by
//! separating-axis time bounds (the approach, and the closing of prismatic jaws).
//!
//! parry's cast against a mesh walks the BVH best first, bounding each box's time of impact by
//! a ray cast against the box grown by the piece's axis-aligned box, and casts every triangle
//! whose box bound is below the best time so far. A rotated piece's axis-aligned box is much
//! larger than the piece, so on a long approach most triangles in front of the hand get the
//! full cast (about 3 900 GJK iterations per approach of the Barrett on the built-in mug). Here
//! the walk is the same, with a tighter bound (a tenth of the iterations: bench/README.md,
//! "The approach's sweep").
//!
//! **The bound.** The piece moves by `t v` (`v` the velocity in the mesh frame, `t` the time,
//! m for a unit `v`). Along a unit axis `a` its box `B` (centre `c`, half-width `r_a`) projects
//! to `[a.c - r_a, a.c + r_a] + t (a.v)`; a static set `S` (a triangle, a BVH box) projects to
//! `[lo, hi]`. Distance at most `g` (the cast's target distance) needs the projections within
//! `g` of each other, `|mid_S - a.c - t (a.v)| <= r_a + half_S + g`, which holds for `t` in one
//! interval `[t_in(a), t_out(a)]` (every `t`, or none, when `a.v = 0`). `B` contains the piece, so
//! the piece can come within `g` of `S` only at times in every axis's interval:
//!
//! ```text
//! toi(piece, S) >= max over a of t_in(a),   and no impact at all if that exceeds min t_out(a)
//! ```
//!
//! The axes are the box's own three and, for a triangle, its normal (where the triangle is a
//! point); for a BVH box, the box's three world axes are parry's own bound, and both are used.
//!
//! **Why the result is parry's.** The walk is parry's `find_best` with the same leaf query (the
//! same triangle cast, on the same relative pose, as parry's composite cast computes it), so
//! the answer is the least time over the triangles cast. A triangle or box is skipped only
//! when its bound is at least the best time so far plus [`SLACK`]: none of its triangles can
//! give a smaller time, since GJK's times agree with the true time far closer than 0.1 um. So
//! the time is parry's, bit for bit (`mesh_sweep_tests` compares them on random poses, and the
//! plans of bench/README.md are unchanged).

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::BvhNode;
use parry3d_f64::query::{DefaultQueryDispatcher, QueryDispatcher, Ray, RayCast, ShapeCastOptions};
use parry3d_f64::shape::{Shape, TriMesh};

use crate::math::{Pose, Pt3, Vec3};
use crate::mesh_proximity::{PieceBox, TriangleNormals};

/// How much later than the best time so far a bound must be for its triangles to be skipped
/// (m of travel): far above the error of GJK's times, far below any gap that matters.
pub const SLACK: f64 = 1e-7;

/// The time interval `[t_in, t_out]` in which the projection `[m - r, m + r] + t w` (the moving
/// box along an axis, `m` its centre's projection, `w` its speed along the axis) is within
/// `g` of the static projection `[lo, hi]`: every time when `w = 0` and they are, none when
/// `w = 0` and they are not.
#[inline]
fn axis_window(m: f64, r: f64, w: f64, lo: f64, hi: f64, g: f64) -> (f64, f64) {
    let delta = 0.5 * (lo + hi) - m;
    let s = r + 0.5 * (hi - lo) + g;
    if w == 0.0 {
        return if delta.abs() <= s { (f64::NEG_INFINITY, f64::INFINITY) } else { (f64::INFINITY, f64::NEG_INFINITY) };
    }
    let (a, b) = ((delta - s) / w, (delta + s) / w);
    if a <= b {
        (a, b)
    } else {
        (b, a)
    }
}

/// A piece's box moving along a straight line in a mesh's frame, for bounding its times of
/// impact with the mesh's triangles and BVH boxes (module docs, "The bound").
#[derive(Clone, Copy, Debug)]
pub struct MovingBox {
    bx: PieceBox,
    /// Per box axis: the centre's projection and the speed along it.
    along: [(f64, f64); 3],
    velocity: Vec3,
    target: f64,
}

impl MovingBox {
    /// The box of `piece` at `piece_in_mesh`, moving with velocity `velocity` (mesh frame),
    /// bounding times to come within `target` (m).
    pub fn new(piece: &dyn Shape, piece_in_mesh: &Pose, velocity: &Vec3, target: f64) -> Self {
        let bx = PieceBox::new(piece, piece_in_mesh);
        let along = [0, 1, 2].map(|k| (bx.axis(k).dot(&bx.centre().coords), bx.axis(k).dot(velocity)));
        Self { bx, along, velocity: *velocity, target }
    }

    /// A lower bound of the time at which the piece comes within the target distance of the
    /// points whose projection on the box's axis `k` spans `[lo, hi]`, combined with `(t_in,
    /// t_out)` so far.
    #[inline]
    fn box_axis(&self, k: usize, lo: f64, hi: f64, (t_in, t_out): (f64, f64)) -> (f64, f64) {
        let (m, w) = self.along[k];
        let (a, b) = axis_window(m, self.bx.half_extent(k), w, lo, hi, self.target);
        (t_in.max(a), t_out.min(b))
    }

    /// A lower bound of the piece's time of impact with the triangle `(a, b, c)` (unit normal
    /// `n`); infinite when the piece's box never comes within the target distance of it.
    pub fn triangle_bound(&self, tri: [&Pt3; 3], n: Option<Vec3>) -> f64 {
        let mut win = (0.0_f64, f64::INFINITY);
        for k in 0..3 {
            let e = self.bx.axis(k);
            let p = tri.map(|v| e.dot(&v.coords));
            win = self.box_axis(k, p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]), win);
        }
        if let Some(n) = n {
            let r = (0..3).map(|k| self.bx.half_extent(k) * n.dot(&self.bx.axis(k)).abs()).sum::<f64>();
            let d = n.dot(&tri[0].coords);
            let (a, b) = axis_window(n.dot(&self.bx.centre().coords), r, n.dot(&self.velocity), d, d, self.target);
            win = (win.0.max(a), win.1.min(b));
        }
        if win.0 > win.1 {
            f64::INFINITY
        } else {
            win.0
        }
    }

    /// A lower bound of the piece's time of impact with anything inside `aabb`, along the box's
    /// own axes (parry's ray cast gives the bound along the world axes); infinite when never.
    pub fn aabb_bound(&self, aabb: &Aabb) -> f64 {
        let (c, h) = (aabb.center(), aabb.half_extents());
        let mut win = (0.0_f64, f64::INFINITY);
        for k in 0..3 {
            let e = self.bx.axis(k);
            let (m, r) = (e.dot(&c.coords), e.x.abs() * h.x + e.y.abs() * h.y + e.z.abs() * h.z);
            win = self.box_axis(k, m - r, m + r, win);
        }
        if win.0 > win.1 {
            f64::INFINITY
        } else {
            win.0
        }
    }
}

/// The first time of impact (travel, m) of the convex `piece` at `piece_pose` moving along the
/// unit `dir` with `mesh` at `mesh_pose` (both in one frame), up to `options.max_time_of_impact`:
/// `query::cast_shapes(piece_pose, dir, piece, mesh_pose, 0, mesh, options)`'s time, bit for
/// bit, from fewer triangle casts. The pose and velocity of the piece in the mesh's frame are
/// derived as parry's cast derives them (`query::cast_shapes`, then its composite cast), so
/// that every triangle's cast is parry's own computation.
pub fn cast_piece_mesh(piece_pose: &Pose, dir: &Vec3, piece: &dyn Shape, mesh_pose: &Pose, mesh: &TriMesh, normals: &TriangleNormals, options: ShapeCastOptions) -> Option<f64> {
    let pos12 = piece_pose.inv_mul(mesh_pose);
    let vel12 = piece_pose.inverse_transform_vector(&(Vec3::zeros() - dir));
    let velocity = -pos12.inverse_transform_vector(&vel12);
    mesh_time_of_impact(piece, &pos12.inverse(), &velocity, mesh, normals, options)
}

/// The first time of impact (travel along `velocity`, m, for a unit velocity) of the convex
/// `piece` at `piece_in_mesh` with `mesh`, as parry's cast of the piece against the mesh
/// computes it: `piece_in_mesh` and `velocity` are the pose and velocity of the piece in the
/// mesh's frame *as parry's composite cast derives them* (so that each triangle's cast is the
/// same computation), and `None` when no triangle is hit within `options.max_time_of_impact`.
pub fn mesh_time_of_impact(piece: &dyn Shape, piece_in_mesh: &Pose, velocity: &Vec3, mesh: &TriMesh, normals: &TriangleNormals, options: ShapeCastOptions) -> Option<f64> {
    let moving = MovingBox::new(piece, piece_in_mesh, velocity, options.target_distance);
    // parry's box bound: a ray against the node's box grown by the piece's axis-aligned box.
    let piece_aabb = piece.compute_aabb(piece_in_mesh);
    let ray = Ray::new(Pt3::origin(), *velocity);
    let shift = -piece_aabb.center().coords;
    let grow = piece_aabb.half_extents() + Vec3::repeat(options.target_distance);
    let node_cost = |node: &BvhNode, best: f64| -> f64 {
        let msum = Aabb { mins: node.mins() + shift - grow, maxs: node.maxs() + shift + grow };
        let Some(t) = msum.cast_local_ray(&ray, best, true) else { return f64::MAX };
        // Both bounds hold, so the larger orders and prunes the walk (less the slack, so that a
        // box is pruned only when its own bound is at least the best time plus the slack).
        t.max(moving.aabb_bound(&node.aabb()) - SLACK)
    };
    let leaf_cost = |i: u32, best: f64| -> Option<parry3d_f64::query::ShapeCastHit> {
        let tri = mesh.triangle(i);
        if moving.triangle_bound([&tri.a, &tri.b, &tri.c], normals.get(i)) >= best + SLACK {
            return None;
        }
        DefaultQueryDispatcher.cast_shapes(piece_in_mesh, velocity, &tri, piece, options).ok().flatten()
    };
    mesh.bvh().find_best(options.max_time_of_impact, node_cost, leaf_cost).map(|(_, hit)| hit.time_of_impact)
}
