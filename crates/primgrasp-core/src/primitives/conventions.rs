//! Which conventions the candidate generator follows: the paper's (default) or GraspIt!'s.
//!
//! Both give the same number of candidates from the same primitives; they differ in a few
//! choices the paper leaves open (docs/generation.md):
//!
//! - cylinder side grasps with the thumb along the axis: `+axis` (paper) or `-axis` (GraspIt);
//!   with two 180-degree rotations both give `+axis` and `-axis`;
//! - box faces: the thumb directions (GraspIt's fixed table per approach axis and sign) and the
//!   start distance, [`START_DISTANCE`](super::START_DISTANCE) from the face (paper) or that
//!   plus half the box's extent along the approach (GraspIt);
//! - the friction pyramid's orientation at each contact (the planner's quality).

/// The candidate generator's conventions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Conventions {
    /// The paper's choices, as documented in [`super::rules`] (the default).
    #[default]
    Paper,
    /// GraspIt!'s choices: its exact candidate set, and its friction pyramid orientation.
    Graspit,
}

impl Conventions {
    /// All conventions, the default first.
    pub const ALL: [Conventions; 2] = [Self::Paper, Self::Graspit];

    /// Their names, in [`Conventions::ALL`] order.
    pub const NAMES: [&'static str; 2] = ["paper", "graspit"];

    /// The name used in files and the Python API: "paper" or "graspit".
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => Self::NAMES[0],
            Self::Graspit => Self::NAMES[1],
        }
    }

    /// Parse a name written by [`Conventions::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for c in Conventions::ALL {
            assert_eq!(Conventions::from_name(c.name()), Some(c));
        }
        assert_eq!(Conventions::default(), Conventions::Paper);
        assert_eq!(Conventions::from_name("GraspIt"), None);
    }
}
