//! A multi-fingered hand: a palm, fingers as short serial chains, and the joint state.
//!
//! Each finger is an optional spread joint carrying a knuckle link, then a proximal flexion
//! joint and a distal flexion joint, each carrying a link. The distal joint is coupled to the
//! proximal one, `distal = ratio * proximal` while both move; the breakaway clutch lets the
//! distal keep closing alone once the proximal link is stopped. All fingers with a spread joint
//! share one spread value (the Barrett's synchronous spread).
//!
//! Frames: everything here is in the palm frame; the approach direction is palm +z.

use crate::hand::link::Link;
use crate::kinematics::RevoluteJoint;
use crate::math::Pose;

/// One finger of a hand.
#[derive(Clone, Debug)]
pub struct Finger {
    /// Name, e.g. `finger1` or `thumb`.
    pub name: String,
    /// Palm frame to the finger's base frame.
    pub base: Pose,
    /// The spread joint and the knuckle link it carries, if the finger spreads.
    pub spread: Option<(RevoluteJoint, Link)>,
    /// The proximal flexion joint.
    pub proximal: RevoluteJoint,
    /// The link the proximal joint carries.
    pub proximal_link: Link,
    /// The distal flexion joint.
    pub distal: RevoluteJoint,
    /// The link the distal joint carries (ends at the fingertip, the origin of its frame).
    pub distal_link: Link,
    /// Coupling while both flexion joints move: distal = ratio * proximal.
    pub distal_ratio: f64,
}

/// A hand model: immutable during a plan.
#[derive(Clone, Debug)]
pub struct Hand {
    /// Name of the model.
    pub name: String,
    /// The palm link (palm frame = link frame).
    pub palm: Link,
    /// The fingers.
    pub fingers: Vec<Finger>,
}

/// The joint values of a hand (radians).
#[derive(Clone, Debug, PartialEq)]
pub struct HandState {
    /// The shared spread value.
    pub spread: f64,
    /// Proximal joint value per finger.
    pub proximal: Vec<f64>,
    /// Distal joint value per finger.
    pub distal: Vec<f64>,
}

/// The frames of one finger at a state, in the palm frame.
#[derive(Clone, Copy, Debug)]
pub struct FingerFrames {
    /// The knuckle link frame (frame after the spread joint), when the finger spreads.
    pub knuckle: Option<Pose>,
    /// The frame whose z axis is the proximal joint axis.
    pub before_proximal: Pose,
    /// The proximal link frame (its z axis is the distal joint axis).
    pub proximal: Pose,
    /// The distal link frame (its origin is the fingertip).
    pub distal: Pose,
}

/// Which link of the hand: the palm, or a segment of a finger.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LinkId {
    /// The palm.
    Palm,
    /// The knuckle link of finger `f` (moved only by the spread).
    Knuckle(usize),
    /// The proximal link of finger `f`.
    Proximal(usize),
    /// The distal link of finger `f`.
    Distal(usize),
}

impl Hand {
    /// The open state at a spread value: all flexions at 0.
    pub fn open_state(&self, spread: f64) -> HandState {
        let n = self.fingers.len();
        HandState { spread, proximal: vec![0.0; n], distal: vec![0.0; n] }
    }

    /// Forward kinematics of finger `f` at `state`, in the palm frame.
    pub fn finger_frames(&self, f: usize, state: &HandState) -> FingerFrames {
        let finger = &self.fingers[f];
        let (knuckle, before_proximal) = match &finger.spread {
            Some((joint, _)) => {
                let k = finger.base * joint.dh.transform(state.spread);
                (Some(k), k)
            }
            None => (None, finger.base),
        };
        let proximal = before_proximal * finger.proximal.dh.transform(state.proximal[f]);
        let distal = proximal * finger.distal.dh.transform(state.distal[f]);
        FingerFrames { knuckle, before_proximal, proximal, distal }
    }

    /// The link with id `id`.
    pub fn link(&self, id: LinkId) -> &Link {
        match id {
            LinkId::Palm => &self.palm,
            LinkId::Knuckle(f) => &self.fingers[f].spread.as_ref().expect("finger has no knuckle").1,
            LinkId::Proximal(f) => &self.fingers[f].proximal_link,
            LinkId::Distal(f) => &self.fingers[f].distal_link,
        }
    }

    /// Every link with its pose in the palm frame at `state`, palm first, then finger by finger
    /// (knuckle, proximal, distal).
    pub fn link_poses(&self, state: &HandState) -> Vec<(LinkId, Pose)> {
        let mut out = vec![(LinkId::Palm, Pose::identity())];
        for f in 0..self.fingers.len() {
            let fr = self.finger_frames(f, state);
            if let Some(k) = fr.knuckle {
                out.push((LinkId::Knuckle(f), k));
            }
            out.push((LinkId::Proximal(f), fr.proximal));
            out.push((LinkId::Distal(f), fr.distal));
        }
        out
    }

    /// Joint names and values at `state`, in a fixed order: `spread`, then per finger
    /// `<finger>.proximal`, `<finger>.distal`.
    pub fn joint_values(&self, state: &HandState) -> Vec<(String, f64)> {
        let mut out = vec![("spread".to_owned(), state.spread)];
        for (f, finger) in self.fingers.iter().enumerate() {
            out.push((format!("{}.proximal", finger.name), state.proximal[f]));
            out.push((format!("{}.distal", finger.name), state.distal[f]));
        }
        out
    }

    /// The link name for `id`.
    pub fn link_name(&self, id: LinkId) -> &str {
        &self.link(id).name
    }

    /// Set the material of every link (palm included).
    pub fn set_material(&mut self, material: &str) {
        self.palm.material = material.to_owned();
        for f in &mut self.fingers {
            if let Some((_, k)) = &mut f.spread {
                k.material = material.to_owned();
            }
            f.proximal_link.material = material.to_owned();
            f.distal_link.material = material.to_owned();
        }
    }

    /// Mutable access to the link called `name`, if any.
    pub fn link_by_name_mut(&mut self, name: &str) -> Option<&mut Link> {
        if self.palm.name == name {
            return Some(&mut self.palm);
        }
        for f in &mut self.fingers {
            if let Some((_, k)) = &mut f.spread {
                if k.name == name {
                    return Some(k);
                }
            }
            if f.proximal_link.name == name {
                return Some(&mut f.proximal_link);
            }
            if f.distal_link.name == name {
                return Some(&mut f.distal_link);
            }
        }
        None
    }

    /// The names of all links, in [`Hand::link_poses`] order.
    pub fn link_names(&self) -> Vec<String> {
        self.link_poses(&self.open_state(0.0)).into_iter().map(|(id, _)| self.link_name(id).to_owned()).collect()
    }
}
