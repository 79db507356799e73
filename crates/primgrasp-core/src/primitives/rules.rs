//! The paper's grasp generation rules (section 4), with GraspIt's size gates and sample
//! placement (docs/generation.md).
//!
//! Every candidate starts [`START_DISTANCE`] out from a point `q` of the primitive's surface:
//! `position = q - START_DISTANCE * approach`, where `approach` points into the primitive and lies
//! in the surface's normal cone at `q`, so the start is exactly `START_DISTANCE` from the
//! primitive and the approach ray first meets it at `q`. The hand pose is palm z = approach,
//! palm y = -thumb ([`Candidate::hand_pose`]). Rules are applied in the primitive's local frame
//! (cylinder and cone axis local +z, cone base at z = -h/2, apex at z = +h/2) and the result is
//! mapped to the object frame by `primitive.pose`. `n` = divisions, `p` = planes,
//! `R` = rotations, `F` = flips; "gate" means the grasps are made only when the size test holds.
//!
//! **Box** (cylindrical preshape, fingers and thumb on two opposite faces): for each face, in
//! the order +x, -x, +y, -y, +z, -z, with edges `u < v` the two other local axes, a grid of
//! `p_u x p_v` points `q = (+-w_n/2) e_n + (-w_u/2 + i w_u/(p_u+1)) e_u + (-w_v/2 + j w_v/(p_v+1)) e_v`,
//! `i = 1..p_u` (outer loop), `j = 1..p_v`; approach = -(outward face normal); the palm is then
//! parallel to the face. Thumb `+e_u`, then `+e_v` (each perpendicular to the pair of faces it
//! will contact), each gated by that box edge `<= BOX_THUMB_MAX_SPAN`; with `F = 2` each is
//! followed by its negative.
//!
//! **Sphere** (spherical preshape, gate `r <= SPHERE_MAX_RADIUS`): elevation
//! `theta_i = i pi/(n/2)`, `i = 0..=n/2` (both poles included); azimuth count
//! `m_i = (int)(n sin(theta_i)) + 1`, `phi_j = j 2 pi/m_i`, `j = 0..m_i`; outward direction
//! `d = (sin theta cos phi, sin theta sin phi, cos theta)`, approach = -d (through the centre),
//! `q = r d`. Thumb: `e_theta = (cos theta cos phi, cos theta sin phi, -sin theta)` rotated
//! about the approach by `k 2 pi/R`, `k = 0..R`. Spreading over 360 deg (not 120 deg) keeps the
//! `R` grasps distinct modulo the preshape's 120-deg symmetry whenever 3 does not divide `R`.
//!
//! **Cylinder** (radius r, height h):
//! - side grasps (cylindrical preshape): planes `z_k = -h/2 + k h/(p+1)`, `k = 1..=p`; around
//!   each, `phi_j = j 2 pi/n`, `j = 0..n`; outward normal `N = (cos phi, sin phi, 0)`,
//!   approach = -N (perpendicular to the side, through the axis), `q = (r N_x, r N_y, z_k)`.
//!   Thumb choices, in this order: wrapping `t = (-sin phi, cos phi, 0)` (perpendicular to the
//!   axis), gate `r <= SIDE_WRAP_MAX_RADIUS` and `h >= SIDE_WRAP_MIN_HEIGHT`; pinching the ends
//!   `+z` (in the plane of approach and axis), gate `h <= SIDE_AXIAL_MAX_HEIGHT`. With `F = 2`
//!   each thumb is followed by its negative (the 180-degree rotated grasp).
//! - end grasps (spherical preshape, gate `CYLINDER_END_MIN_RADIUS <= r <=
//!   CYLINDER_END_MAX_RADIUS`): the top, `q = (0, 0, h/2)`, approach -z, then the bottom,
//!   `q = (0, 0, -h/2)`, approach +z: the palm is parallel to the end face and centred on the
//!   axis. Thumb `+x` rotated about the approach by `k 2 pi/R`, `k = 0..R`.
//!
//! **Cone** (base radius r, height h, slant `s = sqrt(r^2 + h^2)`), as a cylinder plus a rim:
//! - side grasps (cylindrical preshape): planes `z_k` as for the cylinder (even steps along the
//!   slant too), radius there `rho_k = r (1 - k/(p+1))`; outward side normal
//!   `N = (h cos phi, h sin phi, r)/s`, approach = -N, `q = (rho_k cos phi, rho_k sin phi, z_k)`.
//!   Thumbs: wrapping `t = (-sin phi, cos phi, 0)`, then along the slant towards the apex
//!   `(-r cos phi, -r sin phi, h)/s` (the axis projected perpendicular to the approach, i.e. in
//!   the plane of approach and axis), each followed by its negative when `F = 2`. GraspIt!
//!   gives no gate for these, nor for the apex grasp: none is applied.
//! - apex end grasp (spherical preshape): `q = (0, 0, h/2)`, approach -z, `R` thumb rotations.
//! - bottom end grasp (spherical preshape, gate `r <= CONE_BOTTOM_MAX_RADIUS`):
//!   `q = (0, 0, -h/2)`, approach +z, `R` thumb rotations.
//! - bottom-rim grasps (cylindrical preshape, gate `r <= CONE_BOTTOM_MAX_RADIUS`): around the
//!   rim, `phi_j = j 2 pi/n`, `q = (r cos phi, r sin phi, -h/2)`; approach = -B with
//!   `B = normalize(N - z)` the bisector of the outward base and side normals (B lies in the
//!   rim's normal cone, so the ray meets the cone first at the rim). The paper says cones are
//!   grasped "in the same ways as a cylinder", so the rim gets both cylinder thumb choices:
//!   wrapping `t = (-sin phi, cos phi, 0)` (along the rim), then the meridian thumb
//!   `normalize(z - (z.a) a)` that pinches the rim between the base and the side, each followed
//!   by its negative when `F = 2`.
//!
//! Order of a cone's candidates: side grasps, apex, bottom end, rim. Loops nest in the order
//! written above (planes, then divisions, then thumb choice, then flip; ends then rotations).
//!
//! **GraspIt! conventions** ([`Conventions::Graspit`], via [`generate_with`] and
//! [`generate_all_with`]) change three choices and keep the counts, the order and everything
//! else: a cylinder side grasp's axial thumb is `-z` (then `+z` when `F = 2`); a box face's
//! start is `START_DISTANCE + w_n/2` from the face; and a box face's thumbs, for an approach
//! along axis `k` with sign `s` (`s = +1` when the approach is `+e_k`, onto the `-k` face),
//! are: `k = x`: `s e_z`, `-e_y`; `k = y`: `-s e_z`, `-e_x`; `k = z`: `s e_y`, `-e_x`; each
//! gated by the box edge along it `<= BOX_THUMB_MAX_SPAN` and followed by its negative when
//! `F = 2`. GraspIt lists its candidates in another order (ends before sides, divisions the
//! other way round); the sets agree.

use std::f64::consts::PI;

use nalgebra::{Unit, UnitQuaternion};

use crate::hand::preshape::Preshape;
use crate::math::{Pt3, Vec3};
use crate::primitives::candidate::Candidate;
use crate::primitives::conventions::Conventions;
use crate::primitives::sampling::{Density, SamplingError, SamplingParams, MAX_CANDIDATES};
use crate::primitives::shape::{Primitive, PrimitiveShape};

/// Distance (m) of every start position from the primitive surface, along -approach (80 mm).
pub const START_DISTANCE: f64 = 0.080;
/// Cylinder end grasps need a radius of at least this (m).
pub const CYLINDER_END_MIN_RADIUS: f64 = 0.005;
/// Cylinder end grasps need a radius of at most this (m).
pub const CYLINDER_END_MAX_RADIUS: f64 = 0.180;
/// Cylinder side grasps with the wrapping thumb need a radius of at most this (m).
pub const SIDE_WRAP_MAX_RADIUS: f64 = 0.180;
/// Cylinder side grasps with the wrapping thumb need a height of at least this (m).
pub const SIDE_WRAP_MIN_HEIGHT: f64 = 0.028;
/// Cylinder side grasps with the thumb along the axis need a height of at most this (m).
pub const SIDE_AXIAL_MAX_HEIGHT: f64 = 0.200;
/// A box thumb direction is used only where the box edge along it is at most this (m).
pub const BOX_THUMB_MAX_SPAN: f64 = 0.200;
/// Spheres are grasped only up to this radius (m).
pub const SPHERE_MAX_RADIUS: f64 = 0.180;
/// Cone bottom-end and bottom-rim grasps need a base radius of at most this (m).
pub const CONE_BOTTOM_MAX_RADIUS: f64 = 0.180;

/// Which rule made a candidate (used to check each rule's geometry).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    BoxFace,
    Sphere,
    CylinderSideWrap,
    CylinderSideAxial,
    CylinderEnd,
    ConeSideWrap,
    ConeSideSlant,
    ConeEnd,
    ConeRimWrap,
    ConeRimMeridian,
}

/// A candidate in the primitive's local frame, with the surface point it aims at.
#[derive(Clone, Copy, Debug)]
struct Local {
    // Read only by the tests, which check each rule's geometry.
    #[cfg_attr(not(test), allow(dead_code))]
    kind: Kind,
    preshape: Preshape,
    surface: Pt3,
    approach: Vec3,
    thumb: Vec3,
    /// Start distance beyond [`START_DISTANCE`] (GraspIt's boxes: half the box's extent).
    extra: f64,
}

/// Collects local candidates.
struct Out {
    items: Vec<Local>,
    flips: u32,
    conventions: Conventions,
}

impl Out {
    /// One grasp of the cylindrical preshape and, when flips >= 2, its 180-degree copy.
    fn cylindrical(&mut self, kind: Kind, surface: Pt3, approach: Vec3, thumb: Vec3) {
        self.cylindrical_at(kind, surface, approach, thumb, 0.0);
    }

    /// [`Out::cylindrical`] starting `extra` further out than [`START_DISTANCE`].
    fn cylindrical_at(&mut self, kind: Kind, surface: Pt3, approach: Vec3, thumb: Vec3, extra: f64) {
        let preshape = Preshape::Cylindrical;
        self.items.push(Local { kind, preshape, surface, approach, thumb, extra });
        if self.flips >= 2 {
            self.items.push(Local { kind, preshape, surface, approach, thumb: -thumb, extra });
        }
    }

    /// `rotations` spherical-preshape grasps: `thumb0` turned about the approach by k 2pi/R.
    fn spherical(&mut self, kind: Kind, surface: Pt3, approach: Vec3, thumb0: Vec3, rotations: u32) {
        let axis = Unit::new_normalize(approach);
        for k in 0..rotations {
            let angle = k as f64 * 2.0 * PI / rotations as f64;
            let thumb = UnitQuaternion::from_axis_angle(&axis, angle) * thumb0;
            self.items.push(Local { kind, preshape: Preshape::Spherical, surface, approach, thumb, extra: 0.0 });
        }
    }
}

/// Unit local axis `i` (0 = x, 1 = y, 2 = z).
fn axis(i: usize) -> Vec3 {
    let mut v = Vec3::zeros();
    v[i] = 1.0;
    v
}

/// Box faces: grid of start points, thumb along the face's edges (module docs).
fn box_rules(size: [f64; 3], params: &SamplingParams, out: &mut Out) {
    let planes = params.box_planes();
    for n in 0..3 {
        let (u, v) = match n {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        if size[u] > BOX_THUMB_MAX_SPAN && size[v] > BOX_THUMB_MAX_SPAN {
            continue; // no edge of this face pair that the hand spans
        }
        for sign in [1.0, -1.0] {
            let approach = -sign * axis(n);
            // The grid on the face, u outer, v inner.
            for i in 1..=planes[u] {
                let cu = -size[u] / 2.0 + i as f64 * size[u] / (planes[u] + 1) as f64;
                for j in 1..=planes[v] {
                    let cv = -size[v] / 2.0 + j as f64 * size[v] / (planes[v] + 1) as f64;
                    let q = Pt3::from(sign * size[n] / 2.0 * axis(n) + cu * axis(u) + cv * axis(v));
                    // Thumb along an edge the hand can span.
                    match out.conventions {
                        Conventions::Paper => {
                            for t in [u, v] {
                                if size[t] <= BOX_THUMB_MAX_SPAN {
                                    out.cylindrical(Kind::BoxFace, q, approach, axis(t));
                                }
                            }
                        }
                        Conventions::Graspit => {
                            for (t, thumb) in graspit_box_thumbs(n, -sign) {
                                if size[t] <= BOX_THUMB_MAX_SPAN {
                                    out.cylindrical_at(Kind::BoxFace, q, approach, thumb, size[n] / 2.0);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

/// GraspIt's two box thumbs (axis index, direction) for an approach along axis `k` with sign `s`
/// (`+1`: along `+e_k`), module docs.
fn graspit_box_thumbs(k: usize, s: f64) -> [(usize, Vec3); 2] {
    match k {
        0 => [(2, s * axis(2)), (1, -axis(1))],
        1 => [(2, -s * axis(2)), (0, -axis(0))],
        _ => [(1, s * axis(1)), (0, -axis(0))],
    }
}

/// Sphere: directions on an elevation/azimuth grid through the centre (module docs).
fn sphere_rules(radius: f64, params: &SamplingParams, out: &mut Out) {
    let n = params.divisions;
    let half = n / 2;
    if radius > SPHERE_MAX_RADIUS || half == 0 {
        return;
    }
    for i in 0..=half {
        let theta = i as f64 * PI / half as f64;
        let (st, ct) = theta.sin_cos();
        // (int) truncation as GraspIt; sin(pi) is 1e-16, giving one direction at both poles.
        let count = (n as f64 * st) as u32 + 1;
        for j in 0..count {
            let phi = j as f64 * 2.0 * PI / count as f64;
            let (sp, cp) = phi.sin_cos();
            let d = Vec3::new(st * cp, st * sp, ct).normalize();
            let e_theta = Vec3::new(ct * cp, ct * sp, -st).normalize();
            out.spherical(Kind::Sphere, Pt3::from(radius * d), -d, e_theta, params.rotations);
        }
    }
}

/// Heights of the side-grasp planes, `z_k = -h/2 + k h/(p+1)`, with k/(p+1).
fn side_planes(height: f64, planes: u32) -> impl Iterator<Item = (f64, f64)> {
    (1..=planes).map(move |k| {
        let f = k as f64 / (planes + 1) as f64;
        (-height / 2.0 + f * height, f)
    })
}

/// Angles `phi_j = j 2pi/n`, j = 0..n, as (sin, cos).
fn divisions(n: u32) -> impl Iterator<Item = (f64, f64)> {
    (0..n).map(move |j| (j as f64 * 2.0 * PI / n as f64).sin_cos())
}

/// Cylinder: side grasps on planes and circles, then the two end grasps (module docs).
fn cylinder_rules(r: f64, h: f64, params: &SamplingParams, out: &mut Out) {
    let wrap = cylinder_wraps(r, h);
    let axial = h <= SIDE_AXIAL_MAX_HEIGHT;
    // The axial thumb: +axis (paper) or -axis (GraspIt).
    let axial_thumb = match out.conventions {
        Conventions::Paper => Vec3::z(),
        Conventions::Graspit => -Vec3::z(),
    };
    // Side grasps: approach along the inward radial normal (no loop when neither applies).
    let planes = if wrap || axial { params.planes } else { 0 };
    for (z, _) in side_planes(h, planes) {
        for (sp, cp) in divisions(params.divisions) {
            let normal = Vec3::new(cp, sp, 0.0);
            let q = Pt3::new(r * cp, r * sp, z);
            if wrap {
                out.cylindrical(Kind::CylinderSideWrap, q, -normal, Vec3::new(-sp, cp, 0.0));
            }
            if axial {
                out.cylindrical(Kind::CylinderSideAxial, q, -normal, axial_thumb);
            }
        }
    }
    // End grasps: top then bottom, palm on the axis.
    if (CYLINDER_END_MIN_RADIUS..=CYLINDER_END_MAX_RADIUS).contains(&r) {
        for s in [1.0, -1.0] {
            let q = Pt3::new(0.0, 0.0, s * h / 2.0);
            out.spherical(Kind::CylinderEnd, q, -s * Vec3::z(), Vec3::x(), params.rotations);
        }
    }
}

/// Cone: side grasps, apex, bottom end, bottom rim (module docs).
fn cone_rules(r: f64, h: f64, params: &SamplingParams, out: &mut Out) {
    let s = r.hypot(h);
    // Side grasps: approach along the inward normal of the slanted surface.
    for (z, f) in side_planes(h, params.planes) {
        let rho = r * (1.0 - f);
        for (sp, cp) in divisions(params.divisions) {
            let normal = Vec3::new(h * cp, h * sp, r) / s;
            let q = Pt3::new(rho * cp, rho * sp, z);
            let slant = Vec3::new(-r * cp, -r * sp, h) / s;
            out.cylindrical(Kind::ConeSideWrap, q, -normal, Vec3::new(-sp, cp, 0.0));
            out.cylindrical(Kind::ConeSideSlant, q, -normal, slant);
        }
    }
    // Apex end grasp, from above.
    out.spherical(Kind::ConeEnd, Pt3::new(0.0, 0.0, h / 2.0), -Vec3::z(), Vec3::x(), params.rotations);
    if r > CONE_BOTTOM_MAX_RADIUS {
        return;
    }
    // Bottom end grasp, from below.
    out.spherical(Kind::ConeEnd, Pt3::new(0.0, 0.0, -h / 2.0), Vec3::z(), Vec3::x(), params.rotations);
    // Bottom rim: approach along the bisector of the base and side normals.
    for (sp, cp) in divisions(params.divisions) {
        let side = Vec3::new(h * cp, h * sp, r) / s;
        let approach = -(side - Vec3::z()).normalize();
        let q = Pt3::new(r * cp, r * sp, -h / 2.0);
        let meridian = (Vec3::z() - Vec3::z().dot(&approach) * approach).normalize();
        out.cylindrical(Kind::ConeRimWrap, q, approach, Vec3::new(-sp, cp, 0.0));
        out.cylindrical(Kind::ConeRimMeridian, q, approach, meridian);
    }
}

/// All rules for one shape, in its local frame, in the documented order.
fn generate_local(shape: &PrimitiveShape, params: &SamplingParams, conventions: Conventions) -> Vec<Local> {
    let mut out = Out { items: Vec::new(), flips: params.flips, conventions };
    match *shape {
        PrimitiveShape::Box { size } => box_rules(size, params, &mut out),
        PrimitiveShape::Sphere { radius } => sphere_rules(radius, params, &mut out),
        PrimitiveShape::Cylinder { radius, height } => cylinder_rules(radius, height, params, &mut out),
        PrimitiveShape::Cone { radius, height } => cone_rules(radius, height, params, &mut out),
    }
    out.items
}

/// The grasp candidates of one primitive (the rules in the module docs), in the object frame,
/// each tagged with `index` as its primitive.
///
/// `params` should pass [`SamplingParams::validate`] for the shape; if not, a zero count
/// samples nothing, flips above 2 act as 2 and rotations divisible by 3 repeat grasps.
pub fn generate(primitive: &Primitive, index: usize, params: &SamplingParams) -> Vec<Candidate> {
    generate_with(primitive, index, params, Conventions::Paper)
}

/// [`generate`] with the given conventions (module docs; [`Conventions::Paper`] is
/// [`generate`]).
pub fn generate_with(
    primitive: &Primitive,
    index: usize,
    params: &SamplingParams,
    conventions: Conventions,
) -> Vec<Candidate> {
    let pose = &primitive.pose;
    generate_local(&primitive.shape, params, conventions)
        .into_iter()
        .map(|l| Candidate {
            primitive: index,
            preshape: l.preshape,
            position: pose * (l.surface - (START_DISTANCE + l.extra) * l.approach),
            approach: Unit::new_normalize(pose.rotation * l.approach),
            thumb: Unit::new_normalize(pose.rotation * l.thumb),
        })
        .collect()
}

/// The number of candidates [`generate`] gives for `shape` with `params`, or for a sphere an
/// upper bound on it, computed without generating them (so a huge request can be refused
/// first). With `P` planes (`Pu, Pv` on a box face), `D` divisions, `R` rotations and `F` flips
/// (1 or 2), and the size rules of the module docs:
///
/// * box: per face pair `2 Pu Pv F` times the number of its two edges the hand can span;
/// * sphere: `(D/2 + 1)(D + 1) R` (elevations times at most `D + 1` azimuths), 0 if too large;
/// * cylinder: `P D F` per side kind that applies (wrap, axial), plus `2 R` for the ends;
/// * cone: `2 P D F` for the sides, `R` for the apex, and for a small base `R + 2 D F`.
pub fn candidate_bound(shape: &PrimitiveShape, params: &SamplingParams) -> u128 {
    let f = u128::from(params.flips.clamp(1, 2));
    let (p, d, r) = (u128::from(params.planes), u128::from(params.divisions), u128::from(params.rotations));
    match *shape {
        PrimitiveShape::Box { size } => {
            let planes = params.box_planes().map(u128::from);
            let thumbs = |u: usize, v: usize| [u, v].iter().filter(|&&t| size[t] <= BOX_THUMB_MAX_SPAN).count() as u128;
            [(1, 2), (0, 2), (0, 1)].iter().map(|&(u, v)| 2 * planes[u] * planes[v] * thumbs(u, v) * f).sum()
        }
        PrimitiveShape::Sphere { radius } => {
            if radius > SPHERE_MAX_RADIUS || d / 2 == 0 {
                0
            } else {
                (d / 2 + 1) * (d + 1) * r
            }
        }
        PrimitiveShape::Cylinder { radius, height } => {
            let kinds = u128::from(cylinder_wraps(radius, height)) + u128::from(height <= SIDE_AXIAL_MAX_HEIGHT);
            let ends = if (CYLINDER_END_MIN_RADIUS..=CYLINDER_END_MAX_RADIUS).contains(&radius) { 2 * r } else { 0 };
            p * d * f * kinds + ends
        }
        PrimitiveShape::Cone { radius, .. } => {
            let bottom = if radius > CONE_BOTTOM_MAX_RADIUS { 0 } else { r + 2 * d * f };
            2 * p * d * f + r + bottom
        }
    }
}

/// Whether a cylinder takes side wraps (thin and tall enough).
fn cylinder_wraps(radius: f64, height: f64) -> bool {
    radius <= SIDE_WRAP_MAX_RADIUS && height >= SIDE_WRAP_MIN_HEIGHT
}

/// The candidates of all primitives, in order. Primitive `i` uses `overrides[i]` when it is
/// `Some` (after [`SamplingParams::validate`]) and [`SamplingParams::automatic`] at `density`
/// otherwise; `overrides` may be shorter than `primitives` (missing entries are `None`).
///
/// # Errors
/// [`SamplingError::TooManyOverrides`] when there are more overrides than primitives;
/// [`SamplingError::InPrimitive`] wrapping the first invalid override;
/// [`SamplingError::TooManyCandidates`] when the bounds of [`candidate_bound`] add up to more
/// than [`MAX_CANDIDATES`] (checked before anything is generated).
pub fn generate_all(
    primitives: &[Primitive],
    density: Density,
    overrides: &[Option<SamplingParams>],
) -> Result<Vec<Candidate>, SamplingError> {
    generate_all_with(primitives, density, overrides, Conventions::Paper)
}

/// [`generate_all`] with the given conventions (module docs; [`Conventions::Paper`] is
/// [`generate_all`]). The counts, and so the errors, do not depend on the conventions.
///
/// # Errors
/// As [`generate_all`].
pub fn generate_all_with(
    primitives: &[Primitive],
    density: Density,
    overrides: &[Option<SamplingParams>],
    conventions: Conventions,
) -> Result<Vec<Candidate>, SamplingError> {
    if overrides.len() > primitives.len() {
        return Err(SamplingError::TooManyOverrides {
            overrides: overrides.len(),
            primitives: primitives.len(),
        });
    }
    let mut params = Vec::with_capacity(primitives.len());
    let mut bound = 0_u128;
    for (index, primitive) in primitives.iter().enumerate() {
        let p = match overrides.get(index).copied().flatten() {
            Some(p) => {
                p.validate(&primitive.shape)
                    .map_err(|e| SamplingError::InPrimitive { index, source: Box::new(e) })?;
                p
            }
            None => SamplingParams::automatic(&primitive.shape, density),
        };
        bound += candidate_bound(&primitive.shape, &p);
        if bound > MAX_CANDIDATES as u128 {
            return Err(SamplingError::TooManyCandidates { bound, max: MAX_CANDIDATES });
        }
        params.push(p);
    }
    let mut all = Vec::new();
    for (index, (primitive, p)) in primitives.iter().zip(&params).enumerate() {
        all.extend(generate_with(primitive, index, p, conventions));
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{deg, Pose};
    use nalgebra::{Isometry3, Translation3};

    const EPS: f64 = 1e-9;

    fn prim(shape: PrimitiveShape, pose: Pose) -> Primitive {
        Primitive { shape, pose }
    }

    fn cyl(r: f64, h: f64) -> PrimitiveShape {
        PrimitiveShape::Cylinder { radius: r, height: h }
    }

    /// A pose with a non-trivial rotation and translation.
    fn tilted() -> Pose {
        Isometry3::from_parts(
            Translation3::new(0.12, -0.31, 0.07),
            UnitQuaternion::from_euler_angles(deg(25.0), deg(-40.0), deg(110.0)),
        )
    }

    fn count(shape: PrimitiveShape, density: Density) -> usize {
        let p = SamplingParams::automatic(&shape, density);
        generate(&prim(shape, Pose::identity()), 0, &p).len()
    }

    fn kinds(shape: PrimitiveShape, density: Density) -> Vec<Kind> {
        generate_local(&shape, &SamplingParams::automatic(&shape, density), Conventions::Paper).iter().map(|l| l.kind).collect()
    }

    fn n_of(ks: &[Kind], k: Kind) -> usize {
        ks.iter().filter(|&&x| x == k).count()
    }

    #[test]
    fn mug_counts_match_graspit() {
        // Default. Body r 50 h 100: planes 2*(int)(100/100)+1 = 3, divisions (int)(50/100)*8+8
        // = 8, flips 1, rotations 4. Both side thumbs pass their gates (r 50 <= 180, h 100 >= 28;
        // h 100 <= 200): 3 planes * 8 divisions * 2 thumbs = 48; ends (5 <= 50 <= 180): 2 * 4 = 8;
        // 48 + 8 = 56.
        let body = cyl(0.050, 0.100);
        let k = kinds(body, Density::Default);
        assert_eq!(n_of(&k, Kind::CylinderSideWrap), 24);
        assert_eq!(n_of(&k, Kind::CylinderSideAxial), 24);
        assert_eq!(n_of(&k, Kind::CylinderEnd), 8);
        assert_eq!(count(body, Density::Default), 56);
        // Handle r 25 h 18: planes 1, divisions 8. h 18 < 28 removes the wrapping thumb; the
        // axial thumb stays (18 <= 200): 1 * 8 * 1 = 8; ends (5 <= 25 <= 180): 2 * 4 = 8; 16.
        let handle = cyl(0.025, 0.018);
        let k = kinds(handle, Density::Default);
        assert_eq!(n_of(&k, Kind::CylinderSideWrap), 0);
        assert_eq!(n_of(&k, Kind::CylinderSideAxial), 8);
        assert_eq!(count(handle, Density::Default), 16);
        // Mug: 56 + 16 = 72.
        let mug = [prim(body, Pose::identity()), prim(handle, tilted())];
        assert_eq!(generate_all(&mug, Density::Default, &[]).unwrap().len(), 72);
        // Coarse: planes 1, divisions 0*4+4 = 4, rotations 2, flips 1. Body 1*4*2 + 2*2 = 12;
        // handle 1*4*1 + 2*2 = 8; 20 (GraspIt's coarse mug: 20).
        assert_eq!(count(body, Density::Coarse), 12);
        assert_eq!(count(handle, Density::Coarse), 8);
        assert_eq!(generate_all(&mug, Density::Coarse, &[]).unwrap().len(), 20);
        // Fine: flips 2, rotations 4. Body planes 2*(int)(100/80)+3 = 5, divisions
        // (int)(50/50)*16+16 = 32: 5*32*2*2 + 2*4 = 648; handle planes 3, divisions 16:
        // 3*16*1*2 + 2*4 = 104; 752 (GraspIt's fine mug: 752).
        assert_eq!(count(body, Density::Fine), 648);
        assert_eq!(count(handle, Density::Fine), 104);
        assert_eq!(generate_all(&mug, Density::Fine, &[]).unwrap().len(), 752);
    }

    #[test]
    fn other_shape_counts() {
        // Sphere r 50, n = 8: theta 0, 45, 90, 135, 180 deg give 1, (int)(8*0.707)+1 = 6, 9, 6, 1
        // = 23 directions, times 4 rotations = 92.
        assert_eq!(count(PrimitiveShape::Sphere { radius: 0.05 }, Density::Default), 92);
        // Coarse n = 4: 1 + 5 + 1 = 7 directions * 2 rotations.
        assert_eq!(count(PrimitiveShape::Sphere { radius: 0.05 }, Density::Coarse), 14);
        assert_eq!(count(PrimitiveShape::Sphere { radius: 0.19 }, Density::Default), 0);
        // Box 50 x 50 x 100, planes [1, 1, 3]: faces +-x (grid 1x3, thumbs y, z) 6 each, +-y
        // (grid 1x3) 6 each, +-z (grid 1x1) 2 each: 28.
        assert_eq!(count(PrimitiveShape::Box { size: [0.05, 0.05, 0.1] }, Density::Default), 28);
        // An edge of 250 mm is never a thumb direction: +-x faces (grid 1x5) thumbs y only: 5
        // each; +-y (1x5) 5 each; +-z (1x1, thumbs x, y) 2 each: 24.
        assert_eq!(count(PrimitiveShape::Box { size: [0.05, 0.05, 0.25] }, Density::Default), 24);
        // Cone r 50 h 100: slant 111.8 -> planes 3, divisions 8: side 3*8*2 = 48, apex 4,
        // bottom 4, rim 8*2 = 16: 72.
        assert_eq!(count(PrimitiveShape::Cone { radius: 0.05, height: 0.1 }, Density::Default), 72);
        // Cone r 200 h 50: no bottom or rim grasps; slant 206 -> planes 5, divisions 2*8+8 = 24:
        // 5*24*2 + 4 = 244.
        let k = kinds(PrimitiveShape::Cone { radius: 0.2, height: 0.05 }, Density::Default);
        assert_eq!(k.len(), 244);
        assert_eq!(n_of(&k, Kind::ConeRimWrap) + n_of(&k, Kind::ConeRimMeridian), 0);
        // Wide cylinder r 200 h 100: no wrap, no ends; planes 3, divisions 24, axial: 72.
        let k = kinds(cyl(0.2, 0.1), Density::Default);
        assert_eq!((k.len(), n_of(&k, Kind::CylinderSideAxial)), (72, 72));
        // Tall cylinder r 30 h 300: no axial thumb; planes 7, divisions 8, wrap 56 + ends 8.
        let k = kinds(cyl(0.03, 0.3), Density::Default);
        assert_eq!((k.len(), n_of(&k, Kind::CylinderSideWrap)), (64, 56));
        // Thin rod r 4: no end grasps.
        assert_eq!(n_of(&kinds(cyl(0.004, 0.1), Density::Default), Kind::CylinderEnd), 0);
    }

    #[test]
    fn first_candidate_and_order_are_fixed() {
        let body = prim(cyl(0.05, 0.1), Pose::identity());
        let c = generate_all(&[body], Density::Default, &[]).unwrap();
        // Plane k = 1 (z = -h/4), phi = 0, wrapping thumb, then the axial thumb.
        assert!((c[0].position - Pt3::new(0.13, 0.0, -0.025)).norm() < EPS);
        assert!((c[0].approach.into_inner() + Vec3::x()).norm() < EPS);
        assert!((c[0].thumb.into_inner() - Vec3::y()).norm() < EPS);
        assert!((c[1].thumb.into_inner() - Vec3::z()).norm() < EPS);
        // The last eight are the end grasps: top (approach -z) then bottom.
        assert!((c[48].position - Pt3::new(0.0, 0.0, 0.13)).norm() < EPS);
        assert!((c[52].position - Pt3::new(0.0, 0.0, -0.13)).norm() < EPS);
        assert_eq!(c, generate_all(&[body], Density::Default, &[]).unwrap());
    }

    /// Euclidean distance from a local point to the solid shape (0 inside).
    fn distance_outside(shape: &PrimitiveShape, p: &Pt3) -> f64 {
        match *shape {
            PrimitiveShape::Box { size } => {
                Vec3::from_fn(|i, _| (p[i].abs() - size[i] / 2.0).max(0.0)).norm()
            }
            PrimitiveShape::Sphere { radius } => (p.coords.norm() - radius).max(0.0),
            PrimitiveShape::Cylinder { radius, height } => {
                let rho = p.x.hypot(p.y);
                (rho - radius).max(0.0).hypot((p.z.abs() - height / 2.0).max(0.0))
            }
            PrimitiveShape::Cone { radius, height } => {
                // The meridian half-section is the triangle (0,-h/2), (r,-h/2), (0,h/2).
                let (rho, z) = (p.x.hypot(p.y), p.z);
                if z >= -height / 2.0 && rho * height <= radius * (height / 2.0 - z) {
                    return 0.0;
                }
                let seg = |a: (f64, f64), b: (f64, f64)| {
                    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                    let t = (((rho - a.0) * dx + (z - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
                    (rho - a.0 - t * dx).hypot(z - a.1 - t * dy)
                };
                let base = seg((0.0, -height / 2.0), (radius, -height / 2.0));
                let side = seg((radius, -height / 2.0), (0.0, height / 2.0));
                base.min(side)
            }
        }
    }

    fn test_shapes() -> Vec<PrimitiveShape> {
        vec![
            PrimitiveShape::Box { size: [0.05, 0.08, 0.12] },
            PrimitiveShape::Box { size: [0.3, 0.04, 0.16] },
            PrimitiveShape::Sphere { radius: 0.04 },
            PrimitiveShape::Sphere { radius: 0.12 },
            cyl(0.05, 0.1),
            cyl(0.025, 0.018),
            cyl(0.11, 0.25),
            PrimitiveShape::Cone { radius: 0.05, height: 0.1 },
            PrimitiveShape::Cone { radius: 0.15, height: 0.03 },
            PrimitiveShape::Cone { radius: 0.02, height: 0.2 },
        ]
    }

    #[test]
    fn every_candidate_obeys_its_rule() {
        for shape in test_shapes() {
            for density in Density::ALL {
                for pose in [Pose::identity(), tilted()] {
                    let params = SamplingParams::automatic(&shape, density);
                    let local = generate_local(&shape, &params, Conventions::Paper);
                    let cands = generate(&prim(shape, pose), 7, &params);
                    assert!(!cands.is_empty());
                    assert_eq!(local.len(), cands.len());
                    for (l, c) in local.iter().zip(&cands) {
                        check_candidate(&shape, &pose, l, c);
                    }
                    check_distinct(&cands);
                }
            }
        }
    }

    fn check_candidate(shape: &PrimitiveShape, pose: &Pose, l: &Local, c: &Candidate) {
        let ctx = format!("{shape:?} {l:?}");
        let (a_obj, t_obj) = (c.approach.into_inner(), c.thumb.into_inner());
        // Unit approach and thumb, perpendicular.
        assert_eq!(c.primitive, 7);
        assert!((a_obj.norm() - 1.0).abs() < EPS && (t_obj.norm() - 1.0).abs() < EPS, "{ctx}");
        assert!(a_obj.dot(&t_obj).abs() < EPS, "{ctx}");
        // Back in the local frame.
        let p = pose.inverse_transform_point(&c.position);
        let a = pose.inverse_transform_vector(&a_obj);
        let t = pose.inverse_transform_vector(&t_obj);
        // The start is exactly START_DISTANCE from the solid, and START_DISTANCE along the
        // approach reaches it: the ray first meets the surface there.
        assert!((distance_outside(shape, &p) - START_DISTANCE).abs() < EPS, "{ctx}");
        let hit = p + START_DISTANCE * a;
        assert!(distance_outside(shape, &hit) < EPS, "{ctx}");
        assert!((hit - l.surface).norm() < EPS, "{ctx}");
        // The approach line passes through the axis (cylinders, cones) or the centre (spheres).
        let on_meridian = (p.x * a.y - p.y * a.x).abs() < EPS;
        let expect = match l.kind {
            Kind::BoxFace | Kind::CylinderSideWrap | Kind::CylinderSideAxial => Preshape::Cylindrical,
            Kind::ConeSideWrap | Kind::ConeSideSlant | Kind::ConeRimWrap | Kind::ConeRimMeridian => {
                Preshape::Cylindrical
            }
            Kind::Sphere | Kind::CylinderEnd | Kind::ConeEnd => Preshape::Spherical,
        };
        assert_eq!(c.preshape, expect, "{ctx}");
        match l.kind {
            Kind::BoxFace => {
                // Approach along a face normal, thumb along another box axis with a small span.
                let PrimitiveShape::Box { size } = *shape else { unreachable!() };
                let n = (0..3).find(|&i| (a[i].abs() - 1.0).abs() < EPS).expect("face normal");
                let e = (0..3).find(|&i| (t[i].abs() - 1.0).abs() < EPS).expect("edge direction");
                assert!(n != e && size[e] <= BOX_THUMB_MAX_SPAN, "{ctx}");
                assert!((p[n] * a[n] + size[n] / 2.0 + START_DISTANCE).abs() < EPS, "{ctx}");
            }
            Kind::Sphere => {
                // The approach line passes through the centre, towards it.
                assert!(p.coords.cross(&a).norm() < EPS && p.coords.dot(&a) < 0.0, "{ctx}");
            }
            Kind::CylinderSideWrap | Kind::CylinderSideAxial => {
                // Perpendicular to the axis and through it.
                assert!(a.z.abs() < EPS && on_meridian && p.coords.xy().dot(&a.xy()) < 0.0, "{ctx}");
                if l.kind == Kind::CylinderSideWrap {
                    assert!(t.z.abs() < EPS, "{ctx}");
                } else {
                    assert!((t.z.abs() - 1.0).abs() < EPS, "{ctx}");
                }
            }
            Kind::CylinderEnd | Kind::ConeEnd => {
                // Along the axis, palm centred on it.
                assert!((a.z.abs() - 1.0).abs() < EPS && p.coords.xy().norm() < EPS, "{ctx}");
            }
            Kind::ConeSideWrap | Kind::ConeSideSlant | Kind::ConeRimWrap | Kind::ConeRimMeridian => {
                let PrimitiveShape::Cone { radius: r, height: h } = *shape else { unreachable!() };
                let s = r.hypot(h);
                let rho = l.surface.coords.xy();
                let outward = rho.normalize();
                // The approach lies in the meridian plane, pointing inwards.
                assert!(on_meridian && a.xy().dot(&outward) < 0.0, "{ctx}");
                let side = Vec3::new(h * outward.x, h * outward.y, r) / s;
                if matches!(l.kind, Kind::ConeSideWrap | Kind::ConeSideSlant) {
                    // Along the inward side normal.
                    assert!((a + side).norm() < EPS, "{ctx}");
                } else {
                    // Bisector of the base and side normals, aimed at the rim.
                    assert!((a.dot(&side) - a.dot(&-Vec3::z())).abs() < EPS, "{ctx}");
                    assert!((rho.norm() - r).abs() < EPS && (l.surface.z + h / 2.0).abs() < EPS, "{ctx}");
                }
                if matches!(l.kind, Kind::ConeSideWrap | Kind::ConeRimWrap) {
                    // Thumb perpendicular to the axis.
                    assert!(t.z.abs() < EPS, "{ctx}");
                } else {
                    // Thumb in the plane of approach and axis.
                    assert!(t.xy().perp(&outward).abs() < EPS, "{ctx}");
                }
            }
        }
    }

    /// No two candidates are the same grasp; spherical ones are not 120-degree copies either.
    fn check_distinct(cands: &[Candidate]) {
        for (i, c) in cands.iter().enumerate() {
            for d in &cands[i + 1..] {
                let same_place =
                    (c.position - d.position).norm() < 1e-9 && c.approach.dot(&d.approach) > 1.0 - 1e-9;
                if !same_place {
                    continue;
                }
                assert!(c.thumb.dot(&d.thumb) < 1.0 - 1e-9, "duplicate {c:?}");
                if c.preshape == Preshape::Spherical {
                    let angle = c.thumb.angle(&d.thumb);
                    assert!((angle - deg(120.0)).abs() > 1e-6, "120-degree copy {c:?} {d:?}");
                }
            }
        }
    }

    #[test]
    fn graspit_conventions_keep_counts_and_leave_paper_unchanged() {
        for shape in test_shapes() {
            for density in Density::ALL {
                for pose in [Pose::identity(), tilted()] {
                    let params = SamplingParams::automatic(&shape, density);
                    let pr = prim(shape, pose);
                    let paper = generate(&pr, 2, &params);
                    assert_eq!(generate_with(&pr, 2, &params, Conventions::Paper), paper);
                    let graspit = generate_with(&pr, 2, &params, Conventions::Graspit);
                    assert_eq!(graspit.len(), paper.len(), "{shape:?} {density:?}");
                    check_distinct(&graspit);
                    for (g, p) in graspit.iter().zip(&paper) {
                        // Same preshape and approach, candidate by candidate.
                        assert_eq!((g.primitive, g.preshape), (p.primitive, p.preshape));
                        assert!((g.approach.into_inner() - p.approach.into_inner()).norm() < EPS);
                        assert!(g.approach.dot(&g.thumb).abs() < EPS);
                    }
                }
            }
        }
        let mug = [prim(cyl(0.05, 0.1), Pose::identity()), prim(cyl(0.025, 0.018), tilted())];
        let g = generate_all_with(&mug, Density::Default, &[], Conventions::Graspit).unwrap();
        assert_eq!(g.len(), 72);
        assert_eq!(generate_all_with(&mug, Density::Default, &[], Conventions::Paper).unwrap(), generate_all(&mug, Density::Default, &[]).unwrap());
    }

    #[test]
    fn graspit_box_starts_further_out_with_graspit_thumbs() {
        // The table of the module docs: approach along axis k with sign s gives these thumbs.
        let table = |k: usize, s: f64| -> [(usize, Vec3); 2] {
            match k {
                0 => [(2, s * Vec3::z()), (1, -Vec3::y())],
                1 => [(2, -s * Vec3::z()), (0, -Vec3::x())],
                _ => [(1, s * Vec3::y()), (0, -Vec3::x())],
            }
        };
        let boxes = [[0.05, 0.08, 0.12], [0.3, 0.04, 0.16], [0.3556, 0.1016, 0.0401], [0.25, 0.3, 0.02]];
        for size in boxes {
            let shape = PrimitiveShape::Box { size };
            for flips in [1, 2] {
                let params = SamplingParams::new(3, 8, 4, flips);
                for pose in [Pose::identity(), tilted()] {
                    let cands = generate_with(&prim(shape, pose), 0, &params, Conventions::Graspit);
                    assert_eq!(cands.len(), generate(&prim(shape, pose), 0, &params).len());
                    // Group by start position: the thumbs at each start are the table's.
                    let mut seen = 0;
                    for c in &cands {
                        let p = pose.inverse_transform_point(&c.position);
                        let a = pose.inverse_transform_vector(&c.approach.into_inner());
                        let k = (0..3).find(|&i| (a[i].abs() - 1.0).abs() < EPS).expect("face normal");
                        let s = a[k].signum();
                        // The -s k face is at -s w/2; the start is 80 mm + w/2 beyond it.
                        assert!((p[k] + s * (size[k] + START_DISTANCE)).abs() < EPS, "{size:?} {c:?}");
                        let mut want: Vec<Vec3> = Vec::new();
                        for (t, d) in table(k, s) {
                            if size[t] <= BOX_THUMB_MAX_SPAN {
                                want.push(d);
                                if flips == 2 {
                                    want.push(-d);
                                }
                            }
                        }
                        let here: Vec<Vec3> = cands
                            .iter()
                            .filter(|d| (d.position - c.position).norm() < EPS && d.approach.dot(&c.approach) > 1.0 - EPS)
                            .map(|d| pose.inverse_transform_vector(&d.thumb.into_inner()))
                            .collect();
                        assert_eq!(here.len(), want.len(), "{size:?} {c:?}");
                        for w in &want {
                            assert!(here.iter().any(|h| (h - w).norm() < EPS), "{size:?} {k} {s} {w:?}");
                        }
                        seen += 1;
                    }
                    assert_eq!(seen, cands.len());
                }
            }
        }
        // The P51's fuselage: 100.05 mm from its 40.1 mm-deep face.
        let f = PrimitiveShape::Box { size: [0.3556, 0.1016, 0.0401] };
        let c = generate_with(&prim(f, Pose::identity()), 0, &SamplingParams::new(1, 8, 4, 1), Conventions::Graspit);
        let top = c.iter().find(|c| (c.approach.into_inner() + Vec3::z()).norm() < EPS).unwrap();
        assert!((top.position.z - (0.0401 / 2.0 + 0.10005)).abs() < EPS);
    }

    #[test]
    fn graspit_cylinder_side_axial_thumb_is_minus_axis() {
        for shape in [cyl(0.05, 0.1), cyl(0.025, 0.018)] {
            for flips in [1, 2] {
                let params = SamplingParams::new(3, 8, 4, flips);
                let c = generate_with(&prim(shape, tilted()), 0, &params, Conventions::Graspit);
                let paper = generate(&prim(shape, tilted()), 0, &params);
                let axis = tilted().rotation * Vec3::z();
                for (g, p) in c.iter().zip(&paper) {
                    // Everything but the axial thumb's sign (flips 1) or order (flips 2) is paper's.
                    assert!((g.position - p.position).norm() < EPS);
                    let axial = g.thumb.dot(&axis).abs() > 1.0 - EPS;
                    if axial && g.preshape == Preshape::Cylindrical {
                        assert!((g.thumb.into_inner() + p.thumb.into_inner()).norm() < EPS);
                    } else {
                        assert!((g.thumb.into_inner() - p.thumb.into_inner()).norm() < EPS);
                    }
                }
                // With one 180-degree rotation, no side grasp has its thumb along +axis.
                let plus = c.iter().filter(|g| g.preshape == Preshape::Cylindrical && g.thumb.dot(&axis) > 1.0 - EPS).count();
                let minus = c.iter().filter(|g| g.preshape == Preshape::Cylindrical && g.thumb.dot(&axis) < -1.0 + EPS).count();
                assert_eq!(plus, if flips == 1 { 0 } else { minus });
                assert!(minus > 0);
                // The wrapping thumb is approach x axis.
                for g in c.iter().filter(|g| g.preshape == Preshape::Cylindrical && g.thumb.dot(&axis).abs() < EPS) {
                    let w = g.approach.cross(&axis);
                    assert!((g.thumb.into_inner() - w).norm() < EPS || (flips == 2 && (g.thumb.into_inner() + w).norm() < EPS));
                }
            }
        }
    }

    #[test]
    fn moving_the_primitive_moves_the_candidates_rigidly() {
        let pose = tilted();
        for shape in test_shapes() {
            let params = SamplingParams::automatic(&shape, Density::Default);
            let here = generate(&prim(shape, Pose::identity()), 3, &params);
            let there = generate(&prim(shape, pose), 3, &params);
            assert_eq!(here.len(), there.len());
            for (a, b) in here.iter().zip(&there) {
                assert_eq!(a.preshape, b.preshape);
                assert!((pose * a.position - b.position).norm() < EPS);
                assert!((pose * a.approach.into_inner() - b.approach.into_inner()).norm() < EPS);
                assert!((pose * a.thumb.into_inner() - b.thumb.into_inner()).norm() < EPS);
                let h = pose * a.hand_pose();
                assert!((h.to_homogeneous() - b.hand_pose().to_homogeneous()).norm() < 1e-8);
            }
        }
    }

    #[test]
    fn overrides_replace_and_are_validated() {
        let mug = [prim(cyl(0.05, 0.1), Pose::identity()), prim(cyl(0.025, 0.018), tilted())];
        // The body at coarse (12), the handle automatic default (16).
        let coarse = Some(SamplingParams::new(1, 4, 2, 1));
        let c = generate_all(&mug, Density::Default, &[coarse]).unwrap();
        assert_eq!(c.len(), 12 + 16);
        assert!(c[..12].iter().all(|c| c.primitive == 0) && c[12..].iter().all(|c| c.primitive == 1));
        let c = generate_all(&mug, Density::Default, &[None, coarse]).unwrap();
        assert_eq!(c.len(), 56 + 8);
        // Invalid overrides name the primitive and the rule.
        let err =
            generate_all(&mug, Density::Default, &[None, Some(SamplingParams::new(2, 8, 4, 1))]).unwrap_err();
        assert_eq!(err, SamplingError::InPrimitive { index: 1, source: Box::new(SamplingError::Planes(2)) });
        assert_eq!(err.to_string(), "primitive 1: planes must be odd and >= 1 (got 2)");
        let err = generate_all(&mug, Density::Default, &[Some(SamplingParams::new(1, 8, 4, 3))]).unwrap_err();
        assert_eq!(err, SamplingError::InPrimitive { index: 0, source: Box::new(SamplingError::Flips(3)) });
        let sphere = [prim(PrimitiveShape::Sphere { radius: 0.05 }, Pose::identity())];
        let err =
            generate_all(&sphere, Density::Default, &[Some(SamplingParams::new(1, 8, 3, 1))]).unwrap_err();
        assert!(err.to_string().contains("multiple of 3"));
        let err = generate_all(&sphere, Density::Default, &[None, None]).unwrap_err();
        assert_eq!(err, SamplingError::TooManyOverrides { overrides: 2, primitives: 1 });
    }

    #[test]
    fn candidate_bound_counts_the_candidates_exactly_except_on_spheres() {
        // Sizes where every rule applies (hand-sized box, a cylinder that takes wraps, axial
        // grasps and both ends, a small cone with its bottom), then sizes where some rules skip;
        // a sphere's rings have fewer than D + 1 azimuths away from the equator, so its bound
        // is only an upper bound.
        let all_rules = [
            PrimitiveShape::Box { size: [0.05, 0.06, 0.07] },
            cyl(0.03, 0.1),
            PrimitiveShape::Cone { radius: 0.03, height: 0.1 },
        ];
        let others = [
            PrimitiveShape::Box { size: [0.5, 0.06, 0.07] },
            PrimitiveShape::Sphere { radius: 0.04 },
            PrimitiveShape::Sphere { radius: 0.5 },
            PrimitiveShape::Box { size: [0.5, 0.4, 0.07] },
            PrimitiveShape::Box { size: [0.5, 0.4, 0.3] },
            cyl(0.3, 0.5),
            cyl(0.3, 0.15),
            cyl(0.1, 0.5),
            cyl(0.01, 0.02),
            cyl(0.003, 0.1),
            PrimitiveShape::Cone { radius: 0.3, height: 0.2 },
        ];
        for (p, d, r, f) in [(1, 2, 1, 1), (3, 8, 4, 2), (5, 6, 5, 1), (7, 12, 7, 2)] {
            let params = SamplingParams::new(p, d, r, f);
            for shape in all_rules.iter().chain(&others) {
                let n = generate(&prim(*shape, Pose::identity()), 0, &params).len() as u128;
                let bound = candidate_bound(shape, &params);
                if matches!(shape, PrimitiveShape::Sphere { .. }) {
                    assert!(bound >= n, "{shape:?} {params:?}");
                } else {
                    assert_eq!(bound, n, "{shape:?} {params:?}");
                }
            }
        }
        let b = SamplingParams::new(3, 2, 1, 2).with_box_planes([1, 3, 5]);
        let shape = all_rules[0];
        let n = generate(&prim(shape, Pose::identity()), 0, &b).len() as u128;
        assert_eq!(candidate_bound(&shape, &b), n);
    }

    #[test]
    fn huge_sampling_is_refused_before_anything_is_generated() {
        let c = [prim(cyl(0.03, 0.1), Pose::identity())];
        let huge = SamplingParams::new(4001, 4000, 4000, 2);
        let err = generate_all(&c, Density::Default, &[Some(huge)]).unwrap_err();
        let bound = 2 * 2 * 4001_u128 * 4000 + 2 * 4000;
        assert_eq!(err, SamplingError::TooManyCandidates { bound, max: MAX_CANDIDATES });
        assert!(err.to_string().contains("at most 1000000"), "{err}");
        // The fine density of a hand-sized object stays far below the limit.
        assert!(generate_all(&c, Density::Fine, &[]).unwrap().len() < MAX_CANDIDATES / 100);
        // Primitives too large for every rule give no candidates, whatever their (automatic or
        // huge) counts, and quickly: a model in millimetres is not refused as "too many".
        let mm = [prim(cyl(30.0, 120.0), Pose::identity()), prim(PrimitiveShape::Box { size: [500.0, 400.0, 300.0] }, Pose::identity())];
        assert!(generate_all(&mm, Density::Fine, &[]).unwrap().is_empty());
        let counts = SamplingParams::new(4001, 4000, 4000, 2);
        assert_eq!(candidate_bound(&mm[0].shape, &counts), 0);
        assert!(generate_all(&mm, Density::Default, &[Some(counts), Some(counts)]).unwrap().is_empty());
    }
}
