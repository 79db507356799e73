//! The four shape primitives of the paper, each with its dimensions and a pose in the object
//! frame.
//!
//! Local frames: a box is centred with full extents `size` along its local x, y, z. A cylinder
//! and a cone have their axis along local **+z** (the robotics convention, as in URDF), are
//! centred at the local origin and span z in [-h/2, h/2]; the cone's base disk (radius r) is at
//! z = -h/2 and its apex at z = +h/2. A sphere is centred. (GraspIt/Inventor put the axis along
//! +y: a GraspIt pose `P` becomes `P * Rx(-90 deg)` here.)

use crate::math::Pose;

/// The geometry of a primitive, in its local frame (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PrimitiveShape {
    /// A box with full extents (x, y, z).
    Box {
        /// Full extents along local x, y, z.
        size: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A cylinder with axis local z.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Full height along local z.
        height: f64,
    },
    /// A cone with axis local z, base at z = -h/2, apex at z = +h/2.
    Cone {
        /// Radius of the base disk.
        radius: f64,
        /// Full height along local z.
        height: f64,
    },
}

/// A primitive placed in the object frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primitive {
    /// Its geometry in the local frame.
    pub shape: PrimitiveShape,
    /// Local frame to object frame.
    pub pose: Pose,
}

impl PrimitiveShape {
    /// Every type name [`PrimitiveShape::kind`] gives, in the order of the scene files' docs.
    pub const KINDS: [&'static str; 4] = ["box", "sphere", "cylinder", "cone"];

    /// The type name used in files: `box`, `sphere`, `cylinder`, `cone`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Box { .. } => "box",
            Self::Sphere { .. } => "sphere",
            Self::Cylinder { .. } => "cylinder",
            Self::Cone { .. } => "cone",
        }
    }
}
