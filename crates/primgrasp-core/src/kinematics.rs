//! Serial-chain kinematics: standard Denavit-Hartenberg transforms and revolute joints with
//! limits.
//!
//! A joint with DH parameters (theta0, d, a, alpha) at joint value `q` contributes
//!
//! ```text
//! T(q) = Rz(q + theta0) * Tz(d) * Tx(a) * Rx(alpha)
//! ```
//!
//! so a chain's frame k is `base * T_1(q_1) * ... * T_k(q_k)`. The joint rotates about the z axis
//! of the frame *before* it; the link it carries is expressed in the frame *after* it (GraspIt's
//! and the classic convention).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::math::{Pose, Vec3};

/// Standard Denavit-Hartenberg parameters of one revolute joint (metres, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dh {
    /// Constant added to the joint value: theta = q + theta0.
    pub theta0: f64,
    /// Offset along the previous z.
    pub d: f64,
    /// Length along the new x.
    pub a: f64,
    /// Twist about the new x.
    pub alpha: f64,
}

impl Dh {
    /// The transform `Rz(q + theta0) Tz(d) Tx(a) Rx(alpha)` at joint value `q`.
    pub fn transform(&self, q: f64) -> Pose {
        let theta = q + self.theta0;
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta);
        // Tz(d) then Tx(a) in the rotated frame: translation rz * (a, 0, d).
        let t = rz * Vector3::new(self.a, 0.0, self.d);
        // Without a twist Rx is the identity (exactly: its quaternion is (1, 0, 0, 0)).
        let r = if self.alpha == 0.0 { rz } else { rz * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.alpha) };
        Isometry3::from_parts(Translation3::from(t), r)
    }
}

/// A revolute joint: DH parameters and the limits of its value (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RevoluteJoint {
    /// DH parameters.
    pub dh: Dh,
    /// Lowest joint value.
    pub lower: f64,
    /// Highest joint value.
    pub upper: f64,
}

impl RevoluteJoint {
    /// The joint value clamped into its limits.
    pub fn clamp(&self, q: f64) -> f64 {
        q.clamp(self.lower, self.upper)
    }
}

/// The unit axis (z of `frame_before`) and a point on it, for a joint whose parent frame is
/// `frame_before`.
pub fn joint_axis(frame_before: &Pose) -> (Vec3, Vec3) {
    (frame_before.rotation * Vec3::z(), frame_before.translation.vector)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::deg;

    #[test]
    fn dh_matches_the_product_of_elementary_transforms() {
        let dh = Dh { theta0: deg(5.0), d: 0.02, a: 0.07, alpha: deg(-90.0) };
        let q = 0.3;
        let rz = Isometry3::rotation(Vector3::z() * (q + dh.theta0));
        let tz = Isometry3::translation(0.0, 0.0, dh.d);
        let tx = Isometry3::translation(dh.a, 0.0, 0.0);
        let rx = Isometry3::rotation(Vector3::x() * dh.alpha);
        let expected = rz * tz * tx * rx;
        assert!((dh.transform(q).to_homogeneous() - expected.to_homogeneous()).norm() < 1e-12);
    }
}
