//! Grasp quality: the Ferrari-Canny epsilon of the L1 grasp wrench space (Miller et al.,
//! ICRA 2003, section 5.1).
//!
//! A grasp is a set of point contacts with friction ([`ContactPoint`]). Each friction cone is
//! linearised by a pyramid of unit-height edge forces, and each edge force becomes a 6D wrench
//! about the object's centre of gravity, with torques divided by the object's maximum radius
//! ([`wrench`]). The convex hull of these wrenches is the L1 grasp wrench space: the wrenches
//! the grasp can apply when the contact normal forces sum to one. The quality is the radius of
//! the largest origin-centred ball inside it, i.e. the distance from the origin to its nearest
//! facet, and 0 when the origin is not strictly inside (no force closure) ([`epsilon`]).
//!
//! The epsilon is computed exactly by an expanding inner polytope that only ever adds support
//! wrenches towards the nearest facet, instead of a full 6D hull (see [`epsilon`] for the
//! argument). [`QualityMeasure`] is the interface the planner uses, so other measures can be
//! added behind it.

pub mod epsilon;
pub mod wrench;

pub use epsilon::{epsilon_l1, epsilon_l1_with, is_force_closure, EpsilonResult, Tolerances};
pub use wrench::{
    contact_wrenches, contact_wrenches_with_tangent, grasp_wrenches, tangent_basis, ContactPoint,
    Wrench, WrenchParams,
};

/// A scalar grasp quality measure; larger is better, 0 means no force closure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum QualityMeasure {
    /// Ferrari-Canny epsilon of the L1 grasp wrench space ([`epsilon_l1`]).
    #[default]
    EpsilonL1,
}

impl QualityMeasure {
    /// The quality of the grasp formed by `contacts` on an object described by `params`.
    pub fn evaluate(&self, contacts: &[ContactPoint], params: &WrenchParams) -> f64 {
        match self {
            QualityMeasure::EpsilonL1 => epsilon_l1(&grasp_wrenches(contacts, params)).epsilon,
        }
    }

    /// A short human-readable name of the measure.
    pub fn name(&self) -> &'static str {
        match self {
            QualityMeasure::EpsilonL1 => "epsilon-L1",
        }
    }
}
