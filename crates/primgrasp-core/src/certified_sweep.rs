//! Certified sweeps: is a link clear of every body over a whole closing step?
//!
//! Conservative advancement steps a link by `(d - gap/2) / B`, with `B` the fastest speed of any
//! of its points: a first-order bound that ignores where the points go. A finger sliding along
//! a face at 1 mm, or turning towards a surface it will reach in 10 steps, is held to steps of
//! its clearance. This module certifies a much longer step in one query per piece and body.
//!
//! **The bulge.** Let a point `x(s)` of the link move with the joints over a step
//! `s in [0, D]`. When `|x''(s)| <= A` everywhere on the step, `x(s)` lies within
//! `A s (D - s) / 2 <= A D^2 / 8` of the chord point `x(0) + (s / D)(x(D) - x(0))` (the
//! deviation `e(s) = x(s) - chord(s)` vanishes at both ends and `|e''| <= A`; compare with
//! the parabola). The chord point is a convex combination of the point at the start pose and
//! at the end pose, so it lies in the convex hull `H` of the piece at the two poses. Hence the
//! whole sweep of a convex piece lies in `H` grown by `e = A D^2 / 8`, and
//!
//! ```text
//! dist(H, body) >= gap/2 + e   =>   the piece stays at least gap/2 from the body over the step.
//! ```
//!
//! **The acceleration bound** (`A`, computed in `closing.rs`). For a chain of revolute joints
//! with parallel axes (a Barrett or Allegro finger's flexion, one jaw's hinge), moving at
//! constant rates `r_k` (no joint reaches a limit during the step), a point of the link is
//! `x = o_1 + sum_i R(phi_i(s)) w_i + R(phi_m(s)) w`, with `w_i` the rigid segment from joint
//! `i`'s axis to joint `i+1`'s and `w` from the last joint's axis to the point, and
//! `phi_i' = Omega_i = sum_{k <= i} sigma_k r_k` (`sigma_k = +-1`, the axis's sense). Each term's
//! second derivative is `-Omega_i^2` times its component across the axis, so
//!
//! ```text
//! A = sum_{i < m} Omega_i^2 |w_i, across| + Omega_m^2 rho,
//! ```
//!
//! with `rho` the largest distance of the link's vertices from the last joint's axis (a convex
//! piece lies in the hull of its vertices).
//!
//! **The query** ([`World::sweep_clear`]). `H`'s support function is the larger of the piece's
//! at the two poses ([`SweptPiece`]; [`SweptBox`] for a box, without the frame changes). Per
//! body, cheapest first, the first test that reaches the threshold settles it:
//! 1. the box with the start box's axes that holds both poses' boxes, against the body's 26
//!    half-spaces (their intersection holds the body), then `H` itself against them (its
//!    support point along each half-space's inward normal);
//! 2. GJK between `H` and the body's 26-DOP, unless `H` meets every half-space;
//! 3. for a mesh, every triangle that the box's separating-axis bound does not already put
//!    beyond the threshold (`mesh_proximity::triangles_near`): its plane against `H`'s extent
//!    along its normal, then its gap along the direction that separated the last triangle
//!    GJK was asked for (near a convex surface its neighbours curve away along it), then GJK
//!    against `H`.
//!
//! GJK's closest points are not trusted as they are: the separation of the two shapes'
//! projections on the line between them (their support points along it) is a lower bound of
//! their distance whatever GJK's accuracy, and it is that bound, less [`SLACK`] for rounding,
//! that must reach the threshold. So a `true` answer is a proof; a `false` one only means the
//! step is not certified, and closing takes its ordinary step instead.

use parry3d_f64::query::details::closest_points_support_map_support_map;
use parry3d_f64::query::ClosestPoints;
use parry3d_f64::shape::SupportMap;

use crate::collision::World;
use crate::hand::Link;
use crate::math::{Pose, Pt3, Vec3};
use crate::mesh_proximity::{triangles_near, PieceBox};

/// What every separation bound gives up for rounding (m): far below the gap (0.1 mm), far
/// above the rounding of coordinates of a few metres.
pub const SLACK: f64 = 1e-9;

/// The convex hull of one convex piece at two poses (both in the frame the hull is asked in).
pub struct SweptPiece<'a> {
    shape: &'a dyn SupportMap,
    start: Pose,
    end: Pose,
}

impl<'a> SweptPiece<'a> {
    /// The hull of `shape` at `start` and at `end`.
    pub fn new(shape: &'a dyn SupportMap, start: Pose, end: Pose) -> Self {
        Self { shape, start, end }
    }
}

impl SupportMap for SweptPiece<'_> {
    #[inline]
    fn local_support_point(&self, dir: &Vec3) -> Pt3 {
        let a = self.start * self.shape.local_support_point(&self.start.inverse_transform_vector(dir));
        let b = self.end * self.shape.local_support_point(&self.end.inverse_transform_vector(dir));
        if dir.dot(&b.coords) > dir.dot(&a.coords) {
            b
        } else {
            a
        }
    }
}

/// The convex hull of one box at two poses: each pose's centre and half-extent vectors (its
/// axes scaled by the half extents), in the frame the hull is asked in. The same support
/// function as [`SweptPiece`] of a cuboid, without the frame changes.
pub struct SweptBox {
    centres: [Vec3; 2],
    axes: [[Vec3; 3]; 2],
}

impl SweptBox {
    /// The hull of the cuboid of half extents `half` at `start` and at `end`.
    pub fn new(half: &Vec3, start: &Pose, end: &Pose) -> Self {
        let axes = |p: &Pose| {
            let m = p.rotation.to_rotation_matrix().into_inner();
            [m.column(0) * half.x, m.column(1) * half.y, m.column(2) * half.z]
        };
        Self { centres: [start.translation.vector, end.translation.vector], axes: [axes(start), axes(end)] }
    }
}

impl SupportMap for SweptBox {
    #[inline]
    fn local_support_point(&self, dir: &Vec3) -> Pt3 {
        let one = |i: usize| {
            let mut p = self.centres[i];
            for a in &self.axes[i] {
                if a.dot(dir) >= 0.0 {
                    p += a;
                } else {
                    p -= a;
                }
            }
            p
        };
        let (a, b) = (one(0), one(1));
        Pt3::from(if dir.dot(&b) > dir.dot(&a) { b } else { a })
    }
}

/// The acceleration bound `A` (m per unit of the step parameter squared) of the points of a
/// link moved by a chain of revolute joints with parallel axes (module docs): `chain` lists the
/// moving joints between the palm and the link, root first, as (a point of the axis, the unit
/// axis, the rate), all in one frame; `points` are the link's vertices in that frame. `None`
/// when the chain is empty or its axes are not parallel (within 1e-9).
pub fn chain_acceleration(chain: &[(Vec3, Vec3, f64)], points: impl Iterator<Item = Pt3>) -> Option<f64> {
    let (_, u, _) = *chain.first()?;
    let mut omega = 0.0;
    let mut a = 0.0;
    for (i, &(origin, axis, rate)) in chain.iter().enumerate() {
        if u.cross(&axis).norm() > 1e-9 {
            return None;
        }
        if i > 0 {
            let (o, w, _) = chain[i - 1];
            let seg = origin - o;
            a += omega * omega * (seg - w * w.dot(&seg)).norm();
        }
        omega += u.dot(&axis).signum() * rate;
    }
    let (o, w, _) = chain[chain.len() - 1];
    let rho = points
        .map(|v| {
            let p = v.coords - o;
            (p - w * w.dot(&p)).norm()
        })
        .fold(0.0, f64::max);
    Some(a + omega * omega * rho)
}

/// A lower bound of the distance between convex `g1` and `g2` (one frame): the separation of
/// their projections on the line through GJK's closest points (0 or less when they overlap).
pub fn separation(g1: &(impl SupportMap + ?Sized), g2: &(impl SupportMap + ?Sized)) -> f64 {
    separation_along(g1, g2).0
}

/// [`separation`], with the unit direction it projects on (from `g1` toward `g2`) and `g1`'s
/// reach along it (`max over g1 of n . x`), when GJK gave one.
fn separation_along(g1: &(impl SupportMap + ?Sized), g2: &(impl SupportMap + ?Sized)) -> (f64, Option<(Vec3, f64)>) {
    match closest_points_support_map_support_map(&Pose::identity(), g1, g2, f64::MAX) {
        ClosestPoints::WithinMargin(p1, p2) => match (p2 - p1).try_normalize(1e-300) {
            Some(n) => {
                let on_g1 = g1.local_support_point(&n);
                (n.dot(&(g2.local_support_point(&-n) - on_g1)), Some((n, n.dot(&on_g1.coords))))
            }
            None => (0.0, None),
        },
        _ => (0.0, None),
    }
}

impl World {
    /// True when it is certain that every piece of `link`, over any motion between `start` and
    /// `end` (link poses in the plan frame) that stays inside the pieces' hulls of the two poses,
    /// keeps at least `threshold` (m) from every body (module docs). `false` when that cannot be
    /// shown: the pieces may or may not come nearer.
    pub fn sweep_clear(&self, link: &Link, start: &Pose, end: &Pose, threshold: f64) -> bool {
        let need = threshold + SLACK;
        let mut near = Vec::new();
        for p in &link.pieces {
            let Some(support) = p.shape.as_support_map() else { return false };
            for b in &self.bodies {
                let (a, c) = (b.pose.inv_mul(&(start * p.local)), b.pose.inv_mul(&(end * p.local)));
                let bx = PieceBox::new(p.shape.as_ref(), &a).enclosing(&PieceBox::new(p.shape.as_ref(), &c));
                if !b.hull_planes.is_empty() && bx.halfspace_gap(&b.hull_planes) >= need {
                    continue;
                }
                let clear = match p.shape.as_cuboid() {
                    Some(cuboid) => body_clear(&SweptBox::new(&cuboid.half_extents, &a, &c), &bx, b, need, &mut near),
                    None => body_clear(&SweptPiece::new(support, a, c), &bx, b, need, &mut near),
                };
                if !clear {
                    return false;
                }
            }
        }
        true
    }
}

/// Whether the hull `swept` (body frame, inside the box `bx`) is certified at least `need` from
/// body `b`: the hull's own gap to the 26-DOP's half-spaces, then its 26-DOP by GJK, then the
/// triangles the box's bound keeps, each by its gap along the triangle's normal and, where that
/// is not enough, by GJK (`near` is scratch).
fn body_clear(swept: &impl SupportMap, bx: &PieceBox, b: &crate::collision::Body, need: f64, near: &mut Vec<(f64, u32)>) -> bool {
    // The hull's gap to each half-space `n . x <= d` that holds the body: `min over the hull of
    // n . x - d`, the hull's support point along `-n`.
    let mut inside_all = !b.hull_planes.is_empty();
    for (n, d) in &b.hull_planes {
        let g = n.dot(&swept.local_support_point(&-n).coords) - d;
        if g >= need {
            return true;
        }
        inside_all &= g < 0.0;
    }
    // A hull that meets every half-space is, but for slivers, inside the DOP, where GJK against
    // the DOP finds nothing; skipping it only sends the hull to the triangles.
    let far = !inside_all
        && match (&b.hull_support, &b.hull) {
            (Some(s), _) => separation(swept, s.as_ref()) >= need,
            (None, Some(h)) => h.as_support_map().is_some_and(|s| separation(swept, s) >= need),
            _ => false,
        };
    if far {
        return true;
    }
    match (b.shape.as_trimesh(), &b.normals) {
        (Some(mesh), Some(normals)) => {
            near.clear();
            triangles_near(bx, mesh, normals, need, near);
            // The direction of the last triangle's separation, and the hull's reach along it:
            // a neighbouring triangle is often as far along it, which settles it without GJK.
            let mut last: Option<(Vec3, f64)> = None;
            near.iter().all(|&(lb, i)| {
                if lb >= need {
                    return true;
                }
                let tri = mesh.triangle(i);
                if let Some((n, reach)) = last {
                    let lo = n.dot(&tri.a.coords).min(n.dot(&tri.b.coords)).min(n.dot(&tri.c.coords));
                    if lo - reach >= need {
                        return true;
                    }
                }
                // The gap along the triangle's normal: its plane against the hull's extent.
                if let Some(n) = normals.get(i) {
                    let plane = n.dot(&tri.a.coords);
                    let lo = n.dot(&swept.local_support_point(&-n).coords);
                    let hi = n.dot(&swept.local_support_point(&n).coords);
                    if (lo - plane).max(plane - hi) >= need {
                        return true;
                    }
                }
                let (gap, along) = separation_along(swept, &tri);
                last = along.or(last);
                gap >= need
            })
        }
        (Some(_), None) => false,
        (None, _) => b.shape.as_support_map().is_some_and(|s| separation(swept, s) >= need),
    }
}
