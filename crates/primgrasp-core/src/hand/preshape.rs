//! Grasp preshapes of the Barrett hand (paper section 3, figure 2).
//!
//! A preshape fixes the spread angle; all flexions start at 0 (fingers open).

use crate::math::deg;

/// One of the four Barrett preshapes of the paper. Only `Spherical` and `Cylindrical` are used
/// by the generation rules.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Preshape {
    /// Spread 60 deg: the three fingers 120 deg apart (GraspIt "circle").
    Spherical,
    /// Spread 0 deg: two fingers opposing the thumb (GraspIt "two-opposing-one").
    Cylindrical,
    /// Spread 90 deg (GraspIt "t-shape").
    PrecisionTip,
    /// Spread 180 deg (GraspIt "three-opposing-palm").
    Hook,
}

impl Preshape {
    /// All preshapes, in the paper's order.
    pub const ALL: [Preshape; 4] = [Self::Spherical, Self::Cylindrical, Self::PrecisionTip, Self::Hook];

    /// The spread angle in radians.
    pub fn spread(self) -> f64 {
        match self {
            Self::Spherical => deg(60.0),
            Self::Cylindrical => 0.0,
            Self::PrecisionTip => deg(90.0),
            Self::Hook => deg(180.0),
        }
    }

    /// The snake_case name used in files and the Python API.
    pub fn name(self) -> &'static str {
        match self {
            Self::Spherical => "spherical",
            Self::Cylindrical => "cylindrical",
            Self::PrecisionTip => "precision_tip",
            Self::Hook => "hook",
        }
    }

    /// Parse a name written by [`Preshape::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}
