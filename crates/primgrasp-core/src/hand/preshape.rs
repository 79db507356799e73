//! The four grasp preshapes of the paper (section 3, figure 2), as the generation rules ask for
//! them. What a preshape is for a given hand (its joint values) is that hand's data
//! ([`crate::hand::HandModel::preshapes`]); the Barrett's spreads are given here.
//!
//! A rule that asks for a preshape the hand lacks gets the first the hand has in
//! [`Preshape::fallback_order`].

use crate::math::deg;

/// One of the four preshapes of the paper. Only `Spherical` and `Cylindrical` are used by the
/// generation rules.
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

    /// The position of this preshape in [`Preshape::ALL`].
    pub fn index(self) -> usize {
        match self {
            Self::Spherical => 0,
            Self::Cylindrical => 1,
            Self::PrecisionTip => 2,
            Self::Hook => 3,
        }
    }

    /// The order in which a missing preshape is replaced: cylindrical, spherical, precision,
    /// hook.
    pub fn fallback_order() -> [Preshape; 4] {
        [Self::Cylindrical, Self::Spherical, Self::PrecisionTip, Self::Hook]
    }

    /// The Barrett BH8's spread angle for this preshape, in radians.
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

    /// Parse a name written by [`Preshape::name`]; `precision` (the grasp profile's key) is
    /// `precision_tip`.
    pub fn from_name(name: &str) -> Option<Self> {
        if name == "precision" {
            return Some(Self::PrecisionTip);
        }
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}
