//! A joint of a hand: how a child link moves relative to its parent, its limits, and the
//! degree of freedom (DOF) that drives it.
//!
//! The child link frame of a joint at value `q` is
//!
//! ```text
//! T_child = T_parent * origin * M(q)
//! ```
//!
//! with `M` one of
//! - **revolute** about a unit `axis` of the joint frame: `M(q) = Rot(axis, q)` (URDF, MJCF hinge);
//! - **prismatic** along a unit `axis`: `M(q) = Trans(q * axis)` (URDF, MJCF slide);
//! - **Denavit-Hartenberg** (standard DH, revolute about the joint frame's z):
//!   `M(q) = Rz(q + theta0) Tz(d) Tx(a) Rx(alpha)` (the Barrett's published kinematics);
//! - **fixed**: `M = I`.
//!
//! Every moving joint is a linear function of one DOF, `q = scale * q_dof + offset`: URDF
//! `mimic`, MJCF joint equalities and the Barrett's distal coupling (`q/3`) are all this. A
//! `breakaway` joint may keep moving after the joints before it in its chain have stopped (the
//! Barrett's clutch, see `closing.rs`).

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion};

use crate::kinematics::Dh;
use crate::math::{Pose, Vec3};

/// How a joint moves its child.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointMotion {
    /// Rotation by `q` about a unit axis of the joint frame.
    Revolute(Unit<Vec3>),
    /// Translation by `q` along a unit axis of the joint frame.
    Prismatic(Unit<Vec3>),
    /// Standard DH: `Rz(q + theta0) Tz(d) Tx(a) Rx(alpha)`, revolute about the joint frame's z.
    Dh(Dh),
    /// No motion.
    Fixed,
}

/// A joint between two links of a hand.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The name used in results and files (the file's own joint name).
    pub name: String,
    /// Index of the parent link.
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// The joint frame in the parent link frame (`None`: the identity, kept apart so that the
    /// composition is exact).
    pub origin: Option<Pose>,
    /// The motion.
    pub motion: JointMotion,
    /// Lowest value (rad or m).
    pub lower: f64,
    /// Highest value (rad or m).
    pub upper: f64,
    /// The DOF that drives the joint (`None` for fixed joints).
    pub dof: Option<usize>,
    /// `q = scale * q_dof + offset`.
    pub scale: f64,
    /// `q = scale * q_dof + offset`.
    pub offset: f64,
    /// May keep moving after an earlier joint of its chain has stopped.
    pub breakaway: bool,
}

impl Joint {
    /// The motion `M(q)` (joint frame to child link frame).
    pub fn motion_transform(&self, q: f64) -> Pose {
        match self.motion {
            JointMotion::Revolute(axis) => Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&axis, q)),
            JointMotion::Prismatic(axis) => Isometry3::from_parts(Translation3::from(axis.into_inner() * q), UnitQuaternion::identity()),
            JointMotion::Dh(dh) => dh.transform(q),
            JointMotion::Fixed => Pose::identity(),
        }
    }

    /// True unless the joint is fixed.
    pub fn moves(&self) -> bool {
        !matches!(self.motion, JointMotion::Fixed)
    }

    /// True for a prismatic joint.
    pub fn is_prismatic(&self) -> bool {
        matches!(self.motion, JointMotion::Prismatic(_))
    }

    /// The motion axis in the joint frame (z for DH); `None` for fixed joints.
    pub fn axis(&self) -> Option<Vec3> {
        match self.motion {
            JointMotion::Revolute(a) | JointMotion::Prismatic(a) => Some(a.into_inner()),
            JointMotion::Dh(_) => Some(Vec3::z()),
            JointMotion::Fixed => None,
        }
    }

    /// The value clamped into the limits.
    pub fn clamp(&self, q: f64) -> f64 {
        q.clamp(self.lower, self.upper)
    }

    /// The joint's value for a DOF value, clamped into its limits.
    pub fn value_for_dof(&self, q_dof: f64) -> f64 {
        self.clamp(self.scale * q_dof + self.offset)
    }

    /// The largest distance of any point of `vertices` (child link frame) from the joint's axis
    /// line, for a revolute or DH joint: the axis expressed in the child frame does not depend on
    /// `q`, so this is a constant of the link. Every point of a convex piece lies in the hull of
    /// its vertices, so the maximum over vertices bounds the whole link.
    pub fn radius_in_child<'a>(&self, vertices: impl Iterator<Item = &'a crate::math::Pt3>) -> f64 {
        let inv = self.motion_transform(0.0).inverse();
        let (point, axis) = match self.motion {
            JointMotion::Revolute(a) => (inv.translation.vector, inv.rotation * a.into_inner()),
            JointMotion::Dh(_) => (inv.translation.vector, inv.rotation * Vec3::z()),
            _ => return 0.0,
        };
        vertices
            .map(|v| {
                let r = v.coords - point;
                (r - axis * r.dot(&axis)).norm()
            })
            .fold(0.0, f64::max)
    }
}
