//! Testing one grasp candidate (paper section 5): place the hand, reject on collision, approach
//! until contact, close the fingers (any hand, [`crate::closing`]), evaluate, and back off and
//! retry when that fails.
//!
//! **Approach.** Each link is swept along palm +z against every body (parry's exact linear
//! shape cast); the hand moves by the smallest time of impact, stopping `gap` (0.1 mm) short of
//! the first body hit, or by `max_approach` when nothing is in the way.
//!
//! **Closing.** Every hand closes by one rule, written out in [`crate::closing`]: each DOF moves
//! its joints in their closing direction by conservative advancement, a touching link stops the
//! joints before it, breakaway joints go on, and the hand's links are bodies for each other.
//!
//! **Back-off** (docs/test-procedure.md). When no link touches the object after closing, or
//! the quality is 0, the hand backs off `backoff_step` (4 mm) along -approach from the approach
//! stop, re-opens to the preshape, is rejected on collision, and closes again; up to
//! `backoff_max_steps` (20) times, accepting the first grasp with quality > 0. Each step's
//! closing depends only on its palm pose, so inside a pool of several threads the steps after
//! the first are offered to idle threads (rayon's `find_first`: in order on a busy pool,
//! speculatively ahead on an idle one) and read back in order: the same verdict for any
//! thread count, and a long candidate no longer holds up the end of a plan alone. The closings
//! of a candidate share a [`SeparationHint`]: a retry whose wrenches the last separating
//! direction still separates from the origin gets its quality 0 without the epsilon search.

use crate::closing::{ClosingModel, Stop, Touched};
use crate::collision::{BodyKind, World};
use crate::contacts::{find_contacts, ContactSettings, GraspContact};
use crate::hand::{HandModel, HandState, LinkId, Preshape};
use crate::math::{Pose, Vec3};
use crate::phase_clock::{timed, Phase, PhaseClock};
use crate::quality::{ContactPoint, QualityMeasure, SeparationHint, WrenchParams};
use crate::primitives::Primitive;
use crate::sized_preshape::Outline;

/// Settings of the grasp test, SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimSettings {
    /// Target gap of a contact during approach and closing (m). GraspIt!: 0.1 mm.
    pub gap: f64,
    /// Longest approach (m) when nothing is hit.
    pub max_approach: f64,
    /// Back-off step along -approach (m). GraspIt!: 4 mm.
    pub backoff_step: f64,
    /// Maximum number of back-off steps. GraspIt!: 20.
    pub backoff_max_steps: u32,
    /// Safety cap on conservative-advancement iterations per finger phase.
    pub max_close_iterations: u32,
    /// Below this clearance (m) closing uses exact mesh distances; above it, the distance to
    /// the body's convex hull (a lower bound) is enough to choose a safe step.
    pub exact_clearance: f64,
    /// Contact search and merging.
    pub contacts: ContactSettings,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self { gap: 1e-4, max_approach: 0.5, backoff_step: 4e-3, backoff_max_steps: 20, max_close_iterations: 400, exact_clearance: 3e-3, contacts: ContactSettings::default() }
    }
}

/// The outcome of testing a candidate. Every rejected candidate says why.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    /// A force-closure grasp (quality > 0).
    Ok,
    /// The hand collides at the starting pose.
    StartCollision,
    /// No link touches the object after closing, at any back-off step.
    NoContact,
    /// The object is touched but no back-off step gives quality > 0.
    NotForceClosure,
    /// No collision-free arm configuration reaches the start or the approach stop.
    Unreachable,
    /// The retries ran out with the fingers stopped by an obstacle.
    BlockedByObstacle,
    /// A force-closure grasp that inverse kinematics reaches, but the reach planner found no
    /// collision-free arm path to it within its time limit (docs/reach.md). The reach planner
    /// sets it on a finished plan; the grasp test never does.
    NoPath,
}

impl Outcome {
    /// Every outcome, in a fixed order.
    pub const ALL: [Outcome; 7] =
        [Self::Ok, Self::StartCollision, Self::NoContact, Self::NotForceClosure, Self::Unreachable, Self::BlockedByObstacle, Self::NoPath];

    /// The snake_case name used in results files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::StartCollision => "start_collision",
            Self::NoContact => "no_contact",
            Self::NotForceClosure => "not_force_closure",
            Self::Unreachable => "unreachable",
            Self::BlockedByObstacle => "blocked_by_obstacle",
            Self::NoPath => "no_path",
        }
    }
}

/// The hand at the end of one closing: pose, joints, contacts and quality.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspState {
    /// Palm pose in the plan frame.
    pub palm_pose: Pose,
    /// Joint values.
    pub joints: HandState,
    /// Every contact with every body (merged).
    pub contacts: Vec<GraspContact>,
    /// Quality (0 without force closure).
    pub quality: f64,
    /// Why joints stopped while closing.
    pub stops: Vec<Stop>,
    /// The arm's joint values (rad) at this pose, when the scene has an arm.
    pub arm_joints: Option<Vec<f64>>,
}

/// The result of testing one candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialResult {
    /// Why it was accepted or rejected.
    pub outcome: Outcome,
    /// Back-off steps used: for an accepted grasp the step that was accepted (0 for the first
    /// closing), for a rejected one the last step tried.
    pub backoff_steps: u32,
    /// Distance moved during the approach (m).
    pub approach_distance: f64,
    /// The accepted grasp, or for a rejected candidate that got past the start the first
    /// closing (at the approach stop), for inspection.
    pub grasp: Option<GraspState>,
    /// The aperture (m) of the size-aware preshape the grasp started from
    /// ([`crate::sized_preshape`]), or `None` for the preshape's open state.
    pub preshape_aperture: Option<f64>,
}

/// One closing of a trial: its grasp and whether an obstacle stopped a finger.
struct Attempt {
    blocked: bool,
    grasp: GraspState,
}

/// The arm check: the arm joint values that put the palm at a pose (plan frame), or `None`.
pub type ReachFn<'a> = dyn Fn(&Pose) -> Option<Vec<f64>> + Sync + 'a;

/// What one trial needs from the scene: immutable and shared by all candidates.
pub struct TrialContext<'a> {
    /// The hand.
    pub hand: &'a HandModel,
    /// The bodies (object first).
    pub world: &'a World,
    /// Friction of each (link, body) pair.
    pub friction: &'a (dyn Fn(LinkId, BodyKind) -> f64 + Sync),
    /// Torque reference and friction pyramid for the quality.
    pub wrench_params: WrenchParams,
    /// The quality measure.
    pub measure: QualityMeasure,
    /// Settings.
    pub settings: SimSettings,
    /// With an arm: the collision-free arm configuration (nearest home) that puts the palm at a
    /// pose, or `None` when no configuration does.
    pub reach: Option<&'a ReachFn<'a>>,
    /// The hand's closing constants ([`ClosingModel::new`]).
    pub closing: ClosingModel,
    /// When given, the time of each phase of every trial is added to it ([`PhaseClock`]).
    pub phases: Option<&'a PhaseClock>,
}

impl<'a> TrialContext<'a> {
    /// A context for `hand` in `world`; the closing constants are computed here, once.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        hand: &'a HandModel,
        world: &'a World,
        friction: &'a (dyn Fn(LinkId, BodyKind) -> f64 + Sync),
        wrench_params: WrenchParams,
        measure: QualityMeasure,
        settings: SimSettings,
        reach: Option<&'a ReachFn<'a>>,
    ) -> Self {
        let closing = ClosingModel::new(hand, settings.gap);
        Self { hand, world, friction, wrench_params, measure, settings, reach, closing, phases: None }
    }
}

impl TrialContext<'_> {
    /// True when any link of the hand at `palm` and `state` overlaps a body.
    pub fn hand_collides(&self, palm: &Pose, state: &HandState) -> bool {
        self.hand.link_poses(state).into_iter().any(|(id, local)| self.world.intersects(self.hand.link(id), &(palm * local)))
    }

    /// Move the open hand along palm +z until the first link comes within `gap` of a body.
    /// Returns the new palm pose and the distance moved.
    pub fn approach(&self, palm: &Pose, state: &HandState) -> (Pose, f64) {
        let dir = palm.rotation * Vec3::z();
        let s = &self.settings;
        let mut travel = s.max_approach;
        for (id, local) in self.hand.link_poses(state) {
            if let Some((t, _)) = self.world.sweep(self.hand.link(id), &(palm * local), &dir, travel, s.gap) {
                travel = travel.min(t);
            }
        }
        (Pose::from_parts((palm.translation.vector + dir * travel).into(), palm.rotation), travel)
    }

    /// Contacts and quality of the hand at `palm` and `state`.
    pub fn evaluate(&self, palm: &Pose, state: HandState, stops: Vec<Stop>) -> GraspState {
        self.evaluate_hinted(palm, state, stops, &SeparationHint::new())
    }

    /// [`TrialContext::evaluate`] with a [`SeparationHint`] from the candidate's earlier
    /// closings: the same grasp, its quality found without a search where the hint shows at
    /// once that it has no force closure ([`QualityMeasure::evaluate_hinted`]).
    pub fn evaluate_hinted(&self, palm: &Pose, state: HandState, stops: Vec<Stop>, hint: &SeparationHint) -> GraspState {
        let contacts = timed(self.phases, Phase::Contacts, || find_contacts(self.hand, &state, palm, self.world, &self.settings.contacts, self.friction));
        let on_object: Vec<ContactPoint> = contacts
            .iter()
            .filter(|c| c.body == BodyKind::Object)
            .map(|c| ContactPoint::new(c.point, c.normal, c.friction))
            .collect();
        let quality = if on_object.is_empty() { 0.0 } else { timed(self.phases, Phase::Quality, || self.measure.evaluate_hinted(&on_object, &self.wrench_params, hint)) };
        GraspState { palm_pose: *palm, joints: state, contacts, quality, stops, arm_joints: None }
    }

    /// Test one candidate starting at palm pose `start` with `preshape` (paper section 5).
    ///
    /// With an arm, every stop of the hand (the start, the approach stop, each back-off step)
    /// must be reachable by a collision-free arm configuration: an unreachable start or
    /// approach stop rejects the candidate (`Unreachable`), an unreachable back-off step ends
    /// the retries. When the retries run out and some closing had a finger stopped by an
    /// obstacle, the candidate is `BlockedByObstacle`.
    pub fn run(&self, start: &Pose, preshape: Preshape) -> TrialResult {
        self.run_from(start, preshape, self.hand.open_state(preshape))
    }

    /// [`TrialContext::run`], and when the open hand fails and `sized` is given (the
    /// candidate's primitive and the margin, m), the test again from the preshape closed onto
    /// the primitive's outline grown by half the margin ([`crate::sized_preshape`]): its grasp when it is force
    /// closure (with its `preshape_aperture`), else the open hand's result. The open hand is
    /// tried first, so a grasp it finds is the paper's grasp; a candidate whose open hand
    /// starts in collision has cost one collision check when the size-aware one is tried, and
    /// one whose start the arm cannot reach is not tried again.
    pub fn run_sized(&self, start: &Pose, preshape: Preshape, sized: Option<(&Primitive, f64)>) -> TrialResult {
        let open = self.run(start, preshape);
        // An arm that cannot reach the start (rejected before any approach) cannot reach it with
        // other finger joints either: the arm check depends on the palm pose alone.
        let start_unreachable = open.outcome == Outcome::Unreachable && open.approach_distance == 0.0;
        let Some((primitive, margin)) = sized.filter(|_| open.outcome != Outcome::Ok && !start_unreachable) else { return open };
        let outline = Outline::new(primitive, start, margin);
        let Some(sized) = self.closing.sized_state(self.hand, preshape, &outline, self.settings.gap) else { return open };
        let r = self.run_from(start, preshape, &sized.state);
        if r.outcome == Outcome::Ok {
            TrialResult { preshape_aperture: Some(sized.aperture), ..r }
        } else {
            open
        }
    }

    /// [`TrialContext::run`] with the hand opened to `open` (a state of `preshape`) at the
    /// start and at every back-off step.
    pub fn run_from(&self, start: &Pose, preshape: Preshape, open: &HandState) -> TrialResult {
        let reject = |outcome| TrialResult { outcome, backoff_steps: 0, approach_distance: 0.0, grasp: None, preshape_aperture: None };
        if self.reach.is_some() && self.arm_joints(start).is_none() {
            return reject(Outcome::Unreachable);
        }
        if timed(self.phases, Phase::StartCheck, || self.hand_collides(start, open)) {
            return reject(Outcome::StartCollision);
        }
        let (stop, approach_distance) = timed(self.phases, Phase::Approach, || self.approach(start, open));
        let dir = stop.rotation * Vec3::z();
        let max = self.settings.backoff_max_steps;
        // The closings of one candidate share what they learn of its wrenches (the same
        // verdicts, in less time).
        let hint = SeparationHint::new();
        // One closing at back-off step k (module docs, "Back-off"): `None` where the retries end
        // (the hand collides, or the arm cannot reach the step).
        let attempt = |k: u32| -> Option<Attempt> {
            let palm = Pose::from_parts((stop.translation.vector - dir * (k as f64 * self.settings.backoff_step)).into(), stop.rotation);
            if k > 0 && timed(self.phases, Phase::StartCheck, || self.hand_collides(&palm, open)) {
                return None;
            }
            let arm_joints = self.arm_joints(&palm);
            if self.reach.is_some() && arm_joints.is_none() {
                return None;
            }
            let (closed, stops) = timed(self.phases, Phase::Closing, || self.close(&palm, open, preshape));
            let blocked = stops.iter().any(|s| matches!(s, Stop::Touch { touched: Touched::Body(BodyKind::Obstacle(_)), .. }));
            let mut g = self.evaluate_hinted(&palm, closed, stops, &hint);
            g.arm_joints = arm_joints;
            Some(Attempt { blocked, grasp: g })
        };
        let Some(at_stop) = attempt(0) else {
            // Step 0 never collides (the approach stops short of every body), so only the arm
            // ends it.
            return TrialResult { outcome: Outcome::Unreachable, backoff_steps: 0, approach_distance, grasp: None, preshape_aperture: None };
        };
        let mut first: Option<GraspState> = None;
        let (mut touched, mut blocked) = (false, false);
        let mut tried = 0;
        let mut take = |k: u32, a: Attempt| -> Option<TrialResult> {
            tried = k;
            blocked |= a.blocked;
            touched |= a.grasp.contacts.iter().any(|c| c.body == BodyKind::Object);
            if a.grasp.quality > 0.0 {
                return Some(TrialResult { outcome: Outcome::Ok, backoff_steps: k, approach_distance, grasp: Some(a.grasp), preshape_aperture: None });
            }
            if first.is_none() {
                first = Some(a.grasp);
            }
            None
        };
        if let Some(done) = take(0, at_stop) {
            return done;
        }
        // The retries, in order, up to the first that is accepted or ends them. Inside a pool of
        // several threads they are offered to idle threads (rayon's `find_first` runs them in
        // order on a busy pool, and another thread takes later ones only when it has nothing
        // else to do); the verdict is read in order either way, so it is the same.
        if rayon::current_thread_index().is_some() && rayon::current_num_threads() > 1 && max > 0 {
            use rayon::prelude::*;
            let slots: Vec<std::sync::OnceLock<Option<Attempt>>> = (0..max).map(|_| std::sync::OnceLock::new()).collect();
            let end = (1..=max)
                .into_par_iter()
                .find_first(|&k| {
                    let a = attempt(k);
                    let ends = a.as_ref().is_none_or(|a| a.grasp.quality > 0.0);
                    let _ = slots[k as usize - 1].set(a);
                    ends
                })
                .unwrap_or(max);
            for (i, slot) in slots.into_iter().enumerate().take(end as usize) {
                let a = slot.into_inner().expect("find_first examined every step before the one it found");
                let Some(a) = a else { break };
                if let Some(done) = take(i as u32 + 1, a) {
                    return done;
                }
            }
        } else {
            for k in 1..=max {
                let Some(a) = attempt(k) else { break };
                if let Some(done) = take(k, a) {
                    return done;
                }
            }
        }
        let outcome = if blocked {
            Outcome::BlockedByObstacle
        } else if touched {
            Outcome::NotForceClosure
        } else {
            Outcome::NoContact
        };
        TrialResult { outcome, backoff_steps: tried, approach_distance, grasp: first, preshape_aperture: None }
    }

    /// The arm configuration chosen for palm pose `palm`, when the scene has an arm.
    fn arm_joints(&self, palm: &Pose) -> Option<Vec<f64>> {
        self.reach.and_then(|r| timed(self.phases, Phase::Arm, || r(palm)))
    }
}
