//! Grasp quality: the Ferrari-Canny epsilon of the L1 grasp wrench space (Miller et al.,
//! ICRA 2003, section 5.1), and GraspIt's other measures.
//!
//! A grasp is a set of point contacts with friction ([`ContactPoint`]). Each friction cone is
//! linearised by a pyramid of unit-height edge forces, and each edge force becomes a 6D wrench
//! about the object's centre of gravity, with torques divided by the object's maximum radius
//! ([`wrench`]; optionally soft-finger contacts, which add torsional friction about the
//! normal). The convex hull of these wrenches is the L1 grasp wrench space: the wrenches the
//! grasp can apply when the contact normal forces sum to one. Its quality is the radius of the
//! largest origin-centred ball inside it, i.e. the distance from the origin to its nearest
//! facet, and 0 when the origin is not strictly inside (no force closure) ([`epsilon`]).
//!
//! The epsilon is computed exactly by an expanding inner polytope that only ever adds support
//! points towards the nearest facet, instead of a full 6D hull (see [`epsilon`] for the
//! algorithm and the argument). The search only needs a support function, so the same exact
//! search gives the epsilon of the L-infinity grasp wrench space, the Minkowski sum of the
//! contacts' cones ([`linf`]), without forming that sum. The hull volume ([`volume`]) needs the
//! full hull and builds it; [`full_hull`] computes epsilon from it too, as a reference. [`QualityMeasure`] selects a measure for the planner.

pub mod epsilon;
pub mod full_hull;
mod hull;
pub mod linf;
pub mod separation_hint;
pub mod volume;
pub mod wrench;

pub use epsilon::{
    epsilon_l1, epsilon_l1_cancellable, epsilon_l1_with, epsilon_support, is_force_closure,
    is_force_closure_cancellable, EpsilonResult, SupportMap, Tolerances,
};
pub use full_hull::{epsilon_full_hull, epsilon_full_hull_with};
pub use linf::{epsilon_linf, MinkowskiSum};
pub use separation_hint::SeparationHint;
pub use volume::{hull_volume, hull_volume_cancellable, hull_volume_with};

/// The error of the `_cancellable` quality functions: their cancel flag was set before they
/// finished.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cancelled;

impl std::fmt::Display for Cancelled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("cancelled")
    }
}

impl std::error::Error for Cancelled {}
pub use wrench::{
    contact_wrenches, contact_wrenches_with_tangent, grasp_wrenches, graspit_tangent, tangent_basis,
    ContactPoint, TangentRule, Wrench, WrenchParams,
};

/// A scalar grasp quality measure; larger is better, 0 means no force closure.
///
/// All measures use the wrenches of [`grasp_wrenches`] with the given [`WrenchParams`]
/// (pyramid edges, torque scale, soft-finger option).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum QualityMeasure {
    /// Ferrari-Canny epsilon of the L1 grasp wrench space ([`epsilon_l1`]): contact normal
    /// forces summing to one. The paper's measure and the default.
    #[default]
    EpsilonL1,
    /// Ferrari-Canny epsilon of the L-infinity grasp wrench space ([`epsilon_linf`]): every
    /// contact's normal force up to one, independently. Never below
    /// [`EpsilonL1`](Self::EpsilonL1), zero for the same grasps.
    EpsilonLinf,
    /// The 6D volume of the L1 grasp wrench space ([`hull_volume`]) for force-closure grasps,
    /// 0 otherwise (so that 0 keeps meaning "no force closure").
    Volume,
    /// The same value as [`EpsilonL1`](Self::EpsilonL1), computed from the full hull
    /// ([`epsilon_full_hull`]) as GraspIt! does: a reference path for cross-checks and for
    /// measuring what the expanding search saves in a plan. Slower; not for everyday use.
    EpsilonL1FullHull,
}

impl QualityMeasure {
    /// Every measure, in declaration order.
    pub const ALL: [QualityMeasure; 4] = [
        QualityMeasure::EpsilonL1,
        QualityMeasure::EpsilonLinf,
        QualityMeasure::Volume,
        QualityMeasure::EpsilonL1FullHull,
    ];

    /// The quality of the grasp formed by `contacts` on an object described by `params`.
    pub fn evaluate(&self, contacts: &[ContactPoint], params: &WrenchParams) -> f64 {
        match self {
            QualityMeasure::EpsilonL1 => epsilon_l1(&grasp_wrenches(contacts, params)).epsilon,
            QualityMeasure::EpsilonLinf => epsilon_linf(contacts, params).epsilon,
            QualityMeasure::Volume => {
                let w = grasp_wrenches(contacts, params);
                if is_force_closure(&w) {
                    hull_volume(&w)
                } else {
                    0.0
                }
            }
            QualityMeasure::EpsilonL1FullHull => {
                epsilon_full_hull(&grasp_wrenches(contacts, params)).epsilon
            }
        }
    }

    /// [`evaluate`](Self::evaluate) with a [`SeparationHint`] from earlier grasps: the same
    /// value. For [`EpsilonL1`](Self::EpsilonL1), a grasp whose wrenches the hint's direction
    /// separates from the origin gets its 0 without the search, and a grasp the search finds
    /// without force closure leaves its separating direction in the hint; the other measures
    /// ignore the hint.
    pub fn evaluate_hinted(&self, contacts: &[ContactPoint], params: &WrenchParams, hint: &SeparationHint) -> f64 {
        if *self != QualityMeasure::EpsilonL1 {
            return self.evaluate(contacts, params);
        }
        let w = grasp_wrenches(contacts, params);
        if hint.rules_out(&w) {
            return 0.0;
        }
        let r = epsilon_l1(&w);
        if let (0.0, Some(u)) = (r.epsilon, r.separating_direction) {
            hint.remember(u);
        }
        r.epsilon
    }

    /// A short human-readable name of the measure.
    pub fn name(&self) -> &'static str {
        match self {
            QualityMeasure::EpsilonL1 => "epsilon-L1",
            QualityMeasure::EpsilonLinf => "epsilon-Linf",
            QualityMeasure::Volume => "volume",
            QualityMeasure::EpsilonL1FullHull => "epsilon-L1-full-hull",
        }
    }

    /// The measure called `name`: its [`name`](Self::name), or the same with `_` for `-` and
    /// in any case (`"epsilon_l1"`, `"EPSILON-LINF"`, `"volume"`).
    pub fn from_name(name: &str) -> Option<Self> {
        let key = name.to_ascii_lowercase().replace('_', "-");
        Self::ALL
            .into_iter()
            .find(|m| m.name().to_ascii_lowercase() == key)
    }
}
