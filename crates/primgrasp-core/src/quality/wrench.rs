//! Contact wrenches: linearised friction cones mapped into the 6D wrench space.
//!
//! # The model
//!
//! A contact is a point contact with Coulomb friction: a point `p` on the object surface, the
//! unit surface normal `n` pointing **into** the object (the direction in which the finger
//! pushes) and a friction coefficient `mu`. The friction cone
//! `{ f : |f - (f.n) n| <= mu (f.n) }` is approximated by the pyramid spanned by `m` edge forces
//!
//! ```text
//!     f_k = n + mu (cos(t_k) t1 + sin(t_k) t2),      t_k = 2 pi k / m,   k = 0 .. m-1
//! ```
//!
//! where `(t1, t2, n)` is a right-handed orthonormal frame (`t2 = n x t1`). Every edge has
//! normal component `f_k . n = 1`: the cones have unit height, which is the convention of the
//! L1 grasp wrench space of Ferrari and Canny used by Miller et al. (ICRA 2003, section 5.1),
//! i.e. the set of wrenches the grasp can apply when the normal forces sum to one.
//!
//! Each edge force is turned into a wrench about the object's centre of gravity `c`:
//!
//! ```text
//!     w_k = ( f_k ,  (p - c) x f_k / r_max )  in R^6
//! ```
//!
//! `r_max` (the largest distance from `c` to any object vertex) makes the torque part
//! dimensionless and commensurate with the force part, so the quality does not depend on the
//! object's size in metres.
//!
//! A frictionless contact (`mu = 0`) produces the single wrench `(n, (p - c) x n / r_max)`
//! rather than `m` copies of it.
//!
//! # Soft-finger contacts (optional)
//!
//! A soft finger (a fingertip pad with a contact patch) can also resist torsion about the
//! contact normal. The usual linearised soft-finger model bounds the torsional moment
//! independently of the tangential force, both proportionally to the normal force:
//!
//! ```text
//!     |f_t| <= mu f_n,      |tau_n| <= gamma f_n,
//! ```
//!
//! with `gamma` the **torsional friction coefficient**, a length in the units of the contact
//! points (metres): the largest torque about the normal per newton of normal force (for a
//! uniformly loaded circular patch of radius `a` and friction `mu`, `gamma = 2 mu a / 3`). With
//! unit normal force the contact's wrench set is the product of the friction pyramid and the
//! torsion interval, whose vertices are the `2m` wrenches
//!
//! ```text
//!     w_k(+/-) = ( f_k ,  ((p - c) x f_k  +/-  gamma n) / r_max ),
//! ```
//!
//! the pyramid edges combined with a pure torque of `+/- gamma` about the normal, scaled by
//! `1 / r_max` like the other torques. It is enabled per object by
//! [`WrenchParams::soft_finger`] (`Some(gamma)`, off by default: point contacts with friction,
//! as in the paper and GraspIt). Torsional friction is friction: frictionless contacts stay
//! single normal wrenches, and `gamma <= 0` means point contacts. Since each point-contact edge
//! is the midpoint of its two soft-finger wrenches, the soft-finger wrench space contains the
//! point-contact one: no measure can decrease.
//!
//! # Tangent basis
//!
//! `t1` is chosen deterministically from `n` alone ([`tangent_basis`]). No rule of this kind can
//! be continuous and rotation-equivariant on the whole sphere of normals, so rotating a grasp
//! rotates each pyramid about its normal by some angle and can change the (linearised) quality
//! slightly. [`contact_wrenches_with_tangent`] takes an explicit tangent when the caller owns a
//! contact frame (and wants exact frame-independence). [`WrenchParams::tangents`] chooses the
//! rule: [`TangentRule::Basis`] ([`tangent_basis`], the default) or [`TangentRule::Graspit`]
//! ([`graspit_tangent`], GraspIt!'s, used by the planner under GraspIt conventions).

use nalgebra::{Point3, Vector3, Vector6};

/// A wrench `(force, torque / r_max)` in the object's frame, centred at its centre of gravity.
pub type Wrench = Vector6<f64>;

/// A point contact with friction, as seen by the quality measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// Contact location (same frame as [`WrenchParams::center`]).
    pub point: Point3<f64>,
    /// Unit surface normal pointing **into** the object (the direction the finger pushes).
    pub normal: Vector3<f64>,
    /// Coulomb friction coefficient `mu >= 0` (negative values are treated as 0).
    pub friction: f64,
}

impl ContactPoint {
    /// A contact at `point` with inward normal `normal` and friction coefficient `friction`.
    pub fn new(point: Point3<f64>, normal: Vector3<f64>, friction: f64) -> Self {
        Self {
            point,
            normal,
            friction,
        }
    }
}

/// Object-dependent parameters of the contact-to-wrench map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WrenchParams {
    /// The object's centre of gravity: the reference point of all torques.
    pub center: Point3<f64>,
    /// Torque scale: the largest distance from [`center`](Self::center) to any object vertex.
    pub max_radius: f64,
    /// Number of edges of the friction pyramid (default [`WrenchParams::DEFAULT_EDGES`]);
    /// values below 3 are raised to 3 for frictional contacts.
    pub edges: usize,
    /// Soft-finger contacts with this torsional friction coefficient `gamma` (a length, same
    /// units as the points: the largest torque about the normal per unit normal force), or
    /// `None` (the default) for point contacts with friction. See the module documentation.
    pub soft_finger: Option<f64>,
    /// How the first pyramid edge of each contact is chosen from its normal (default
    /// [`TangentRule::Basis`]).
    pub tangents: TangentRule,
}

/// How [`contact_wrenches`] orients each friction pyramid about its normal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TangentRule {
    /// [`tangent_basis`]: the coordinate axis least aligned with the normal, projected.
    #[default]
    Basis,
    /// [`graspit_tangent`]: GraspIt!'s `unit(n x e_x)` (or `unit(n x e_z)`).
    Graspit,
}

impl WrenchParams {
    /// Default number of friction pyramid edges (45 degree steps, as in GraspIt).
    pub const DEFAULT_EDGES: usize = 8;

    /// The fewest pyramid edges (a triangle).
    pub const MIN_EDGES: usize = 3;

    /// The most pyramid edges the planner and the bindings accept: 1024 edges approximate the
    /// cone to a friction of `mu cos(pi / 1024)`, 5e-6 relative, far beyond any use, while a
    /// grasp's wrench set stays small enough to hold and to hull.
    pub const MAX_EDGES: usize = 1024;

    /// Parameters with the given centre of gravity and torque scale, 8 pyramid edges and point
    /// contacts (no soft finger).
    pub fn new(center: Point3<f64>, max_radius: f64) -> Self {
        Self {
            center,
            max_radius,
            edges: Self::DEFAULT_EDGES,
            soft_finger: None,
            tangents: TangentRule::Basis,
        }
    }

    /// Parameters for an object with centre of gravity `center` and the given vertices:
    /// `max_radius` is the largest vertex distance from `center` (1 if there are no vertices
    /// or they all coincide with the centre).
    pub fn from_vertices(center: Point3<f64>, vertices: &[Point3<f64>]) -> Self {
        let r = vertices
            .iter()
            .map(|v| (v - center).norm())
            .fold(0.0_f64, f64::max);
        let r = if r.is_finite() && r > 0.0 { r } else { 1.0 };
        Self::new(center, r)
    }

    /// The same parameters with a different number of pyramid edges.
    pub fn with_edges(mut self, edges: usize) -> Self {
        self.edges = edges;
        self
    }

    /// The same parameters with another rule for the pyramids' orientation.
    pub fn with_tangents(mut self, tangents: TangentRule) -> Self {
        self.tangents = tangents;
        self
    }

    /// The same parameters with soft-finger contacts of torsional friction coefficient `gamma`
    /// (`None`: point contacts).
    pub fn with_soft_finger(mut self, gamma: Option<f64>) -> Self {
        self.soft_finger = gamma;
        self
    }

    /// The torsional friction coefficient in effect: `gamma` if soft fingers are on with a
    /// finite `gamma > 0`, else 0.
    pub fn torsion(&self) -> f64 {
        match self.soft_finger {
            Some(g) if g.is_finite() && g > 0.0 => g,
            _ => 0.0,
        }
    }
}

impl Default for WrenchParams {
    /// Centre at the origin, `max_radius = 1`, 8 edges, point contacts.
    fn default() -> Self {
        Self::new(Point3::origin(), 1.0)
    }
}

/// A deterministic orthonormal tangent basis `(t1, t2)` of the unit vector `n`, with
/// `(t1, t2, n)` right-handed (`t2 = n x t1`).
///
/// `t1` is the coordinate axis least aligned with `n`, with its `n` component removed, then
/// normalised. `n` must be (close to) unit length and non-zero.
pub fn tangent_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let a = n.abs();
    let axis = if a.x <= a.y && a.x <= a.z {
        Vector3::x()
    } else if a.y <= a.z {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let t1 = (axis - n * n.dot(&axis)).normalize();
    let t2 = n.cross(&t1);
    (t1, t2)
}

/// GraspIt!'s first pyramid edge for the unit inward normal `n` (in the object's frame):
/// `unit(n x e_x)`, or `unit(n x e_z)` when `n` is parallel to `e_x`; the second tangent is
/// `n x t1` as for [`tangent_basis`].
pub fn graspit_tangent(n: &Vector3<f64>) -> Vector3<f64> {
    let t = n.cross(&Vector3::x());
    if t.norm() > 1e-9 * n.norm() {
        t.normalize()
    } else {
        n.cross(&Vector3::z()).normalize()
    }
}

/// Appends the pyramid-edge wrenches of one contact to `out`, with the deterministic tangent
/// of [`WrenchParams::tangents`] ([`tangent_basis`] by default, or [`graspit_tangent`]).
///
/// For `mu > 0` this appends `m = max(p.edges, 3)` wrenches
/// `w_k = (f_k, (x - c) x f_k / r_max)` with `f_k = n + mu (cos(2 pi k/m) t1 + sin(2 pi k/m) t2)`
/// (see the module documentation), or with a soft finger ([`WrenchParams::soft_finger`]) the
/// `2m` wrenches `w_k` with `+gamma n / r_max` and then `-gamma n / r_max` added to the torque,
/// for each `k` in turn; for `mu = 0` the single wrench of the normal force.
/// The normal is normalised first; a zero or non-finite normal contributes nothing.
pub fn contact_wrenches(c: &ContactPoint, p: &WrenchParams, out: &mut Vec<Wrench>) {
    let Some(n) = unit_normal(&c.normal) else {
        return;
    };
    let t1 = match p.tangents {
        TangentRule::Basis => tangent_basis(&n).0,
        TangentRule::Graspit => graspit_tangent(&n),
    };
    push_pyramid(c, &n, &t1, p, out);
}

/// Like [`contact_wrenches`], but with the first pyramid edge in the direction of the given
/// tangent `t1` (its component along the normal is removed and it is normalised; if it is
/// parallel to the normal the deterministic [`tangent_basis`] is used instead).
///
/// With a tangent carried along by a rigid motion, the wrench set of a moved grasp is exactly
/// the rotated wrench set of the original grasp. A tangent that is already unit and
/// perpendicular to the unit normal (within 1e-14) is used as it is, so passing
/// [`tangent_basis`]'s `t1` gives exactly the wrenches of [`contact_wrenches`].
pub fn contact_wrenches_with_tangent(
    c: &ContactPoint,
    t1: &Vector3<f64>,
    p: &WrenchParams,
    out: &mut Vec<Wrench>,
) {
    let Some(n) = unit_normal(&c.normal) else {
        return;
    };
    if (t1.norm() - 1.0).abs() <= 1e-14 && n.dot(t1).abs() <= 1e-14 {
        push_pyramid(c, &n, t1, p, out);
        return;
    }
    let t = t1 - n * n.dot(t1);
    let t1 = match t.try_normalize(1e-9 * t1.norm().max(f64::MIN_POSITIVE)) {
        Some(t) if t.iter().all(|x| x.is_finite()) => t,
        _ => tangent_basis(&n).0,
    };
    push_pyramid(c, &n, &t1, p, out);
}

/// All pyramid-edge wrenches of a grasp: the concatenation of [`contact_wrenches`] over the
/// contacts, in order (`m` wrenches per frictional contact, `2m` with soft fingers, one per
/// frictionless contact).
pub fn grasp_wrenches(contacts: &[ContactPoint], p: &WrenchParams) -> Vec<Wrench> {
    let per = if p.torsion() > 0.0 { 2 } else { 1 } * p.edges.max(3);
    let mut out = Vec::with_capacity(contacts.len() * per);
    for c in contacts {
        contact_wrenches(c, p, &mut out);
    }
    out
}

fn unit_normal(n: &Vector3<f64>) -> Option<Vector3<f64>> {
    let len = n.norm();
    (len.is_finite() && len > 0.0).then(|| n / len)
}

/// Shared body of the two public constructors; `n` and `t1` are unit and orthogonal.
fn push_pyramid(
    c: &ContactPoint,
    n: &Vector3<f64>,
    t1: &Vector3<f64>,
    p: &WrenchParams,
    out: &mut Vec<Wrench>,
) {
    let t2 = n.cross(t1);
    let arm = (c.point - p.center) / p.max_radius;
    let mu = if c.friction > 0.0 { c.friction } else { 0.0 };
    let wrench = |f: Vector3<f64>| {
        let tau = arm.cross(&f);
        Wrench::new(f.x, f.y, f.z, tau.x, tau.y, tau.z)
    };
    if mu == 0.0 {
        out.push(wrench(*n));
        return;
    }
    let m = p.edges.max(3);
    let twist = n * (p.torsion() / p.max_radius);
    for k in 0..m {
        let t = std::f64::consts::TAU * k as f64 / m as f64;
        let (s, co) = t.sin_cos();
        let w = wrench(n + (t1 * co + t2 * s) * mu);
        if p.torsion() > 0.0 {
            out.push(w + Wrench::new(0.0, 0.0, 0.0, twist.x, twist.y, twist.z));
            out.push(w - Wrench::new(0.0, 0.0, 0.0, twist.x, twist.y, twist.z));
        } else {
            out.push(w);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn graspit_tangent_follows_its_rule() {
        // n = +z: t1 = z x x = y. n = -y: t1 = -y x x = z. n = +-x: t1 = x x z = -y (or y).
        let cases = [
            (Vector3::z(), Vector3::y()),
            (-Vector3::y(), Vector3::z()),
            (Vector3::x(), -Vector3::y()),
            (-Vector3::x(), Vector3::y()),
        ];
        for (n, t1) in cases {
            assert!((graspit_tangent(&n) - t1).norm() < 1e-15, "{n:?}");
        }
        let n = Vector3::new(1.0, 2.0, -3.0).normalize();
        let t = graspit_tangent(&n);
        assert!(t.dot(&n).abs() < 1e-15 && (t.norm() - 1.0).abs() < 1e-15 && t.x.abs() < 1e-15);
        // The rule reaches the wrenches: the first edge is n + mu t1.
        let c = ContactPoint::new(Point3::origin(), n, 0.5);
        let p = WrenchParams::default().with_tangents(TangentRule::Graspit);
        let mut w = Vec::new();
        contact_wrenches(&c, &p, &mut w);
        let f = n + 0.5 * t;
        assert!((w[0].fixed_rows::<3>(0) - f).norm() < 1e-15);
    }

    #[test]
    fn tangent_basis_is_orthonormal_right_handed() {
        for n in [
            Vector3::x(),
            -Vector3::z(),
            Vector3::new(1.0, 2.0, -3.0).normalize(),
            Vector3::new(1e-12, 1.0, 0.0).normalize(),
        ] {
            let (t1, t2) = tangent_basis(&n);
            assert!((t1.norm() - 1.0).abs() < 1e-14);
            assert!((t2.norm() - 1.0).abs() < 1e-14);
            assert!(t1.dot(&n).abs() < 1e-14 && t2.dot(&n).abs() < 1e-14);
            assert!(t1.dot(&t2).abs() < 1e-14);
            assert!((t1.cross(&t2) - n).norm() < 1e-14);
        }
    }

    #[test]
    fn edges_have_unit_normal_component_and_friction_radius() {
        let c = ContactPoint::new(
            Point3::new(0.3, -0.2, 0.5),
            Vector3::new(-1.0, 0.5, 0.2).normalize(),
            0.4,
        );
        let p = WrenchParams::new(Point3::new(0.1, 0.0, 0.0), 2.0);
        let mut w = Vec::new();
        contact_wrenches(&c, &p, &mut w);
        assert_eq!(w.len(), 8);
        for wk in &w {
            let f = Vector3::new(wk[0], wk[1], wk[2]);
            let tau = Vector3::new(wk[3], wk[4], wk[5]);
            assert!((f.dot(&c.normal) - 1.0).abs() < 1e-14);
            assert!(((f - c.normal).norm() - 0.4).abs() < 1e-14);
            let expect = (c.point - p.center).cross(&f) / 2.0;
            assert!((tau - expect).norm() < 1e-14);
        }
        // The tangential parts sum to zero (symmetric pyramid).
        let sum: Wrench = w.iter().sum();
        let f_sum = Vector3::new(sum[0], sum[1], sum[2]);
        assert!((f_sum - c.normal * 8.0).norm() < 1e-13);
    }

    #[test]
    fn frictionless_contact_gives_one_wrench() {
        let c = ContactPoint::new(Point3::new(1.0, 0.0, 0.0), -Vector3::x(), 0.0);
        let w = grasp_wrenches(&[c, c], &WrenchParams::default());
        assert_eq!(w.len(), 2);
        assert_eq!(w[0], Wrench::new(-1.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn soft_finger_adds_a_torsion_pair_per_edge() {
        let n = Vector3::new(0.0, 0.6, 0.8);
        let c = ContactPoint::new(Point3::new(0.2, 0.1, -0.3), n, 0.5);
        let p = WrenchParams::new(Point3::new(0.0, 0.0, 0.1), 2.0);
        let point = grasp_wrenches(&[c], &p);
        let soft = grasp_wrenches(&[c], &p.with_soft_finger(Some(0.01)));
        assert_eq!(point.len(), 8);
        assert_eq!(soft.len(), 16);
        for (k, w) in point.iter().enumerate() {
            let (a, b) = (soft[2 * k], soft[2 * k + 1]);
            assert!(((a + b) / 2.0 - w).norm() < 1e-15);
            let tau = Vector3::new(a[3] - w[3], a[4] - w[4], a[5] - w[5]);
            assert!((tau - n * (0.01 / 2.0)).norm() < 1e-15);
        }
        // Off, zero or frictionless: point-contact wrenches.
        assert_eq!(grasp_wrenches(&[c], &p.with_soft_finger(Some(0.0))), point);
        let c0 = ContactPoint::new(c.point, n, 0.0);
        assert_eq!(
            grasp_wrenches(&[c0], &p.with_soft_finger(Some(0.01))).len(),
            1
        );
    }

    #[test]
    fn explicit_tangent_sets_first_edge() {
        let n = Vector3::new(0.0, 0.0, 1.0);
        let c = ContactPoint::new(Point3::new(0.0, 1.0, 0.0), n, 0.5);
        let mut w = Vec::new();
        contact_wrenches_with_tangent(
            &c,
            &Vector3::new(1.0, 1.0, 7.0),
            &WrenchParams::default(),
            &mut w,
        );
        let f0 = Vector3::new(w[0][0], w[0][1], w[0][2]);
        let expect = n + Vector3::new(1.0, 1.0, 0.0).normalize() * 0.5;
        assert!((f0 - expect).norm() < 1e-14);
    }
}
