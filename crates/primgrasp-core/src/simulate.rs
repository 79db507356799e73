//! Testing one grasp candidate (paper section 5): place the hand, reject on collision, approach
//! until contact, close the fingers with the Barrett breakaway clutch, evaluate, and back off
//! and retry when that fails.
//!
//! **Approach.** Each link is swept along palm +z against every body (parry's exact linear
//! shape cast); the hand moves by the smallest time of impact, stopping `gap` (0.1 mm) short of
//! the first body hit, or by `max_approach` when nothing is in the way.
//!
//! **Closing (conservative advancement).** A finger's flexion `q` moves its proximal link about
//! the proximal axis and its distal link about the proximal axis plus, through the coupling,
//! `ratio * dq` about the distal axis. No point of the proximal link moves further than
//! `r_p * dq`, with `r_p` the link's largest distance from its axis; no point of the distal link
//! moves further than `((a_p + r_d) + ratio * r_d) * dq`, with `a_p` the proximal length and
//! `r_d` the distal link's largest distance from the distal axis. With `d` the distance to the
//! nearest body, the step `dq = (d - gap/2) / bound` therefore cannot make the link touch, and
//! the finger advances until a link is within `gap` of a body or the joint limit is reached.
//!
//! **Breakaway.** A proximal-link contact stops the proximal joint; the distal joint then keeps
//! closing alone (bound `r_d * dq`) until it touches or reaches its limit. A distal-link
//! contact stops the whole finger. Palm contacts stop nothing. The spread never moves. Fingers
//! do not interact, so each closes on its own.
//!
//! **Back-off** (graspit-facts.md section 4). When no link touches the object after closing, or
//! the quality is 0, the hand backs off `backoff_step` (4 mm) along -approach from the approach
//! stop, re-opens to the preshape, is rejected on collision, and closes again; up to
//! `backoff_max_steps` (20) times, accepting the first grasp with quality > 0.

use crate::collision::{BodyKind, Clearance, World};
use crate::contacts::{find_contacts, ContactSettings, GraspContact};
use crate::hand::{FingerFrames, Hand, HandState, LinkId, Preshape};
use crate::math::{Pose, Vec3};
use crate::quality::{ContactPoint, QualityMeasure, WrenchParams};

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

/// Why a finger stopped closing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FingerStop {
    /// A link of the finger touched a body.
    Contact {
        /// The link that touched last (the distal link, or the proximal one if the distal then
        /// reached its limit).
        link: LinkId,
        /// The body touched.
        body: BodyKind,
    },
    /// The joints reached their limits without a distal contact.
    Limit,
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
}

impl Outcome {
    /// Every outcome, in a fixed order.
    pub const ALL: [Outcome; 6] =
        [Self::Ok, Self::StartCollision, Self::NoContact, Self::NotForceClosure, Self::Unreachable, Self::BlockedByObstacle];

    /// The snake_case name used in results files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::StartCollision => "start_collision",
            Self::NoContact => "no_contact",
            Self::NotForceClosure => "not_force_closure",
            Self::Unreachable => "unreachable",
            Self::BlockedByObstacle => "blocked_by_obstacle",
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
    /// Why each finger stopped.
    pub finger_stops: Vec<FingerStop>,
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
}

/// The arm check: the arm joint values that put the palm at a pose (plan frame), or `None`.
pub type ReachFn<'a> = dyn Fn(&Pose) -> Option<Vec<f64>> + Sync + 'a;

/// What one trial needs from the scene: immutable and shared by all candidates.
pub struct TrialContext<'a> {
    /// The hand.
    pub hand: &'a Hand,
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
}

/// Velocity (m per rad) of the point `p` when the frame `axis` turns about its own z axis.
fn rotation_velocity(axis: &Pose, p: &crate::math::Pt3) -> Vec3 {
    (axis.rotation * Vec3::z()).cross(&(p.coords - axis.translation.vector))
}

/// The joint step that would close the gap `gap` between the closest points `(on link, on body)`
/// if the link point kept its current velocity toward the body (a Newton step on the distance);
/// `None` when the point is not approaching.
fn newton_step(witness: &(crate::math::Pt3, crate::math::Pt3), gap: f64, velocity: impl Fn(&crate::math::Pt3) -> Vec3) -> Option<f64> {
    let (a, c) = witness;
    let n = (c - a).try_normalize(1e-15)?;
    let rate = velocity(a).dot(&n);
    (rate > 1e-9).then(|| gap / rate)
}

/// The step taken: the safe one, lengthened toward the Newton estimate by at most a factor of
/// `ACCELERATION`. A lengthened step moves the link at most `ACCELERATION` times the clearance,
/// far less than any link's thickness, so it cannot pass through a body unseen: an overlap is
/// found by the next clearance query and the step is taken back.
fn accelerated_step(safe: f64, newton: Option<f64>) -> f64 {
    const ACCELERATION: f64 = 2.0;
    match newton {
        Some(n) if n > safe => n.min(ACCELERATION * safe),
        _ => safe,
    }
}

/// Per-finger constants of the closing bound.
struct FingerBounds {
    /// Largest distance of the proximal link from the proximal axis.
    r_proximal: f64,
    /// Bound on the distal link's distance from the proximal axis.
    r_distal_about_proximal: f64,
    /// Largest distance of the distal link from the distal axis.
    r_distal: f64,
}

fn finger_bounds(hand: &Hand, f: usize) -> FingerBounds {
    let finger = &hand.fingers[f];
    let axis_in = |t: Pose| {
        let inv = t.inverse();
        (inv.translation.vector, inv.rotation * Vec3::z())
    };
    let (pp, pa) = axis_in(finger.proximal.dh.transform(0.0));
    let (dp, da) = axis_in(finger.distal.dh.transform(0.0));
    let r_proximal = finger.proximal_link.max_radius_about(&pp, &pa);
    let r_distal = finger.distal_link.max_radius_about(&dp, &da);
    let link_length = (finger.proximal.dh.a.powi(2) + finger.proximal.dh.d.powi(2)).sqrt();
    FingerBounds { r_proximal, r_distal_about_proximal: link_length + r_distal, r_distal }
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

    /// Close every finger from `state` with breakaway; returns the final state and why each
    /// finger stopped.
    pub fn close(&self, palm: &Pose, state: &HandState) -> (HandState, Vec<FingerStop>) {
        let mut st = state.clone();
        let stops = (0..self.hand.fingers.len()).map(|f| self.close_finger(f, palm, &mut st)).collect();
        (st, stops)
    }

    fn close_finger(&self, f: usize, palm: &Pose, st: &mut HandState) -> FingerStop {
        let finger = &self.hand.fingers[f];
        let b = finger_bounds(self.hand, f);
        let s = &self.settings;
        let target = 0.5 * s.gap;
        // Phase 1: proximal and distal move together through the coupling.
        let mut breakaway = false;
        let mut undo: Option<(f64, f64)> = None;
        for _ in 0..s.max_close_iterations {
            let fr = self.hand.finger_frames(f, st);
            let cd = self.world.clearance(&finger.distal_link, &(palm * fr.distal), s.exact_clearance);
            let cp = self.world.clearance(&finger.proximal_link, &(palm * fr.proximal), s.exact_clearance);
            // An accelerated step that overlapped a body is taken back and replaced by a safe one.
            if let (Some((p0, d0)), true) = (undo, cd.distance <= 0.0 || cp.distance <= 0.0) {
                st.proximal[f] = p0;
                st.distal[f] = d0;
                undo = None;
                let fr0 = self.hand.finger_frames(f, st);
                let dq = self.safe_phase1_step(f, palm, &fr0, &b, target);
                st.proximal[f] += dq.min(finger.proximal.upper - st.proximal[f]);
                st.distal[f] = finger.distal.clamp(st.distal[f] + finger.distal_ratio * dq);
                continue;
            }
            if cd.distance <= s.gap {
                return FingerStop::Contact { link: LinkId::Distal(f), body: cd.body.unwrap_or(BodyKind::Object) };
            }
            if cp.distance <= s.gap {
                breakaway = true;
                break;
            }
            let room = finger.proximal.upper - st.proximal[f];
            if room <= 1e-12 {
                return FingerStop::Limit;
            }
            let (dq, accelerated) = self.phase1_step_from(f, palm, &fr, &b, target, &cp, &cd);
            undo = accelerated.then_some((st.proximal[f], st.distal[f]));
            st.proximal[f] += dq.min(room);
            st.distal[f] = finger.distal.clamp(st.distal[f] + finger.distal_ratio * dq.min(room));
        }
        if !breakaway {
            return FingerStop::Limit;
        }
        // Phase 2 (breakaway): the distal joint closes alone.
        let mut last_body = BodyKind::Object;
        let mut undo: Option<f64> = None;
        for _ in 0..s.max_close_iterations {
            let fr = self.hand.finger_frames(f, st);
            let distal_pose = palm * fr.distal;
            let cd = self.world.clearance(&finger.distal_link, &distal_pose, s.exact_clearance);
            if let (Some(d0), true) = (undo, cd.distance <= 0.0) {
                st.distal[f] = d0;
                undo = None;
                let fr0 = self.hand.finger_frames(f, st);
                let c0 = self.world.clearance(&finger.distal_link, &(palm * fr0.distal), s.exact_clearance);
                st.distal[f] += ((c0.distance - target) / b.r_distal).max(0.0).min(finger.distal.upper - st.distal[f]);
                continue;
            }
            if cd.distance <= s.gap {
                return FingerStop::Contact { link: LinkId::Distal(f), body: cd.body.unwrap_or(BodyKind::Object) };
            }
            last_body = cd.body.unwrap_or(last_body);
            let room = finger.distal.upper - st.distal[f];
            if room <= 1e-12 {
                return FingerStop::Contact { link: LinkId::Proximal(f), body: last_body };
            }
            let safe = (cd.distance - target) / b.r_distal;
            let axis = palm * fr.proximal;
            let newton = cd.witness.and_then(|w| newton_step(&w, cd.distance - target, |p| rotation_velocity(&axis, p)));
            let dq = accelerated_step(safe, newton);
            undo = (dq > safe).then_some(st.distal[f]);
            st.distal[f] += dq.min(room);
        }
        FingerStop::Contact { link: LinkId::Proximal(f), body: last_body }
    }

    /// The safe (conservative-advancement) phase-1 step from the clearances at `fr`.
    fn safe_phase1_step(&self, f: usize, palm: &Pose, fr: &FingerFrames, b: &FingerBounds, target: f64) -> f64 {
        let finger = &self.hand.fingers[f];
        let s = &self.settings;
        let cd = self.world.clearance(&finger.distal_link, &(palm * fr.distal), s.exact_clearance);
        let cp = self.world.clearance(&finger.proximal_link, &(palm * fr.proximal), s.exact_clearance);
        self.phase1_bounds(f, fr, b, target, &cp, &cd).0.max(0.0)
    }

    /// The safe step and the per-link limits of phase 1.
    fn phase1_bounds(&self, f: usize, fr: &FingerFrames, b: &FingerBounds, target: f64, cp: &Clearance, cd: &Clearance) -> (f64, f64) {
        let finger = &self.hand.fingers[f];
        // The distal link's farthest point from the proximal axis, at this state.
        let distal_in_base = fr.before_proximal.inv_mul(&fr.distal);
        let r_dp = finger.distal_link.vertices().map(|v| (distal_in_base * v).coords.xy().norm()).fold(0.0, f64::max);
        let bound_d = r_dp.min(b.r_distal_about_proximal) + finger.distal_ratio * b.r_distal;
        let safe_p = (cp.distance - target) / b.r_proximal;
        let safe_d = (cd.distance - target) / bound_d;
        (safe_p.min(safe_d), bound_d)
    }

    /// The phase-1 step: the safe step, or up to twice it when the closest points predict that
    /// a longer one still stops short of contact. Returns the step and whether it is longer than
    /// the safe one (and so must be checked).
    #[allow(clippy::too_many_arguments)]
    fn phase1_step_from(&self, f: usize, palm: &Pose, fr: &FingerFrames, b: &FingerBounds, target: f64, cp: &Clearance, cd: &Clearance) -> (f64, bool) {
        let finger = &self.hand.fingers[f];
        let (safe, bound_d) = self.phase1_bounds(f, fr, b, target, cp, cd);
        let ax_p = palm * fr.before_proximal;
        let ax_d = palm * fr.proximal;
        let ratio = finger.distal_ratio;
        let newton_p = match cp.witness {
            Some(w) => newton_step(&w, cp.distance - target, |p| rotation_velocity(&ax_p, p)),
            None => Some((cp.distance - target) / b.r_proximal),
        };
        let newton_d = match cd.witness {
            Some(w) => newton_step(&w, cd.distance - target, |p| rotation_velocity(&ax_p, p) + rotation_velocity(&ax_d, p) * ratio),
            None => Some((cd.distance - target) / bound_d),
        };
        let newton = match (newton_p, newton_d) {
            (Some(a), Some(c)) => Some(a.min(c)),
            (Some(a), None) | (None, Some(a)) => Some(a),
            (None, None) => None,
        };
        let dq = accelerated_step(safe, newton);
        (dq, dq > safe)
    }

    /// Contacts and quality of the hand at `palm` and `state`.
    pub fn evaluate(&self, palm: &Pose, state: HandState, finger_stops: Vec<FingerStop>) -> GraspState {
        let contacts = find_contacts(self.hand, &state, palm, self.world, &self.settings.contacts, self.friction);
        let on_object: Vec<ContactPoint> = contacts
            .iter()
            .filter(|c| c.body == BodyKind::Object)
            .map(|c| ContactPoint::new(c.point, c.normal, c.friction))
            .collect();
        let quality = if on_object.is_empty() { 0.0 } else { self.measure.evaluate(&on_object, &self.wrench_params) };
        GraspState { palm_pose: *palm, joints: state, contacts, quality, finger_stops, arm_joints: None }
    }

    /// Test one candidate starting at palm pose `start` with `preshape` (paper section 5).
    ///
    /// With an arm, every stop of the hand (the start, the approach stop, each back-off step)
    /// must be reachable by a collision-free arm configuration: an unreachable start or
    /// approach stop rejects the candidate (`Unreachable`), an unreachable back-off step ends
    /// the retries. When the retries run out and some closing had a finger stopped by an
    /// obstacle, the candidate is `BlockedByObstacle`.
    pub fn run(&self, start: &Pose, preshape: Preshape) -> TrialResult {
        let reject = |outcome| TrialResult { outcome, backoff_steps: 0, approach_distance: 0.0, grasp: None };
        let open = self.hand.open_state(preshape.spread());
        if self.reach.is_some() && self.arm_joints(start).is_none() {
            return reject(Outcome::Unreachable);
        }
        if self.hand_collides(start, &open) {
            return reject(Outcome::StartCollision);
        }
        let (stop, approach_distance) = self.approach(start, &open);
        let dir = stop.rotation * Vec3::z();
        let mut first: Option<GraspState> = None;
        let (mut touched, mut blocked) = (false, false);
        let mut tried = 0;
        for k in 0..=self.settings.backoff_max_steps {
            let palm = Pose::from_parts((stop.translation.vector - dir * (k as f64 * self.settings.backoff_step)).into(), stop.rotation);
            if k > 0 && self.hand_collides(&palm, &open) {
                break;
            }
            let arm_joints = self.arm_joints(&palm);
            if self.reach.is_some() && arm_joints.is_none() {
                if k == 0 {
                    return TrialResult { outcome: Outcome::Unreachable, backoff_steps: 0, approach_distance, grasp: None };
                }
                break;
            }
            tried = k;
            let (closed, stops) = self.close(&palm, &open);
            blocked |= stops.iter().any(|s| matches!(s, FingerStop::Contact { body: BodyKind::Obstacle(_), .. }));
            let mut g = self.evaluate(&palm, closed, stops);
            g.arm_joints = arm_joints;
            touched |= g.contacts.iter().any(|c| c.body == BodyKind::Object);
            if g.quality > 0.0 {
                return TrialResult { outcome: Outcome::Ok, backoff_steps: k, approach_distance, grasp: Some(g) };
            }
            if first.is_none() {
                first = Some(g);
            }
        }
        let outcome = if blocked {
            Outcome::BlockedByObstacle
        } else if touched {
            Outcome::NotForceClosure
        } else {
            Outcome::NoContact
        };
        TrialResult { outcome, backoff_steps: tried, approach_distance, grasp: first }
    }

    /// The arm configuration chosen for palm pose `palm`, when the scene has an arm.
    fn arm_joints(&self, palm: &Pose) -> Option<Vec<f64>> {
        self.reach.and_then(|r| r(palm))
    }
}
