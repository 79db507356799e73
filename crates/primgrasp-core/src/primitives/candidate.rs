//! A grasp starting position (paper section 4): palm position, approach, thumb direction and
//! preshape, generated from one primitive.

use nalgebra::Unit;

use crate::hand::preshape::Preshape;
use crate::math::{pose_from_axes, Pose, Pt3, Vec3};

/// One grasp starting position, in the object frame.
///
/// The hand pose it implies has palm +z along `approach`, palm +y along `-thumb` and
/// palm +x = y cross z (GraspIt's convention, docs/generation.md).
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// Index of the primitive (in the object's list) that generated it.
    pub primitive: usize,
    /// The hand preshape.
    pub preshape: Preshape,
    /// The palm origin (the centre of the palm contact face) at the start, metres.
    pub position: Pt3,
    /// Unit approach direction (palm +z).
    pub approach: Unit<Vec3>,
    /// Unit thumb direction, perpendicular to `approach` (palm -y).
    pub thumb: Unit<Vec3>,
}

impl Candidate {
    /// The palm pose in the object frame.
    pub fn hand_pose(&self) -> Pose {
        let z = self.approach.into_inner();
        let y = -self.thumb.into_inner();
        let x = y.cross(&z);
        pose_from_axes(self.position, x, y, z)
    }
}
