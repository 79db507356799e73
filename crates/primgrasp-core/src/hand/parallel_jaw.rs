//! `parallel_jaw`: a parallel-jaw gripper of our own design, sized by a few parameters. The
//! defaults are those of a common 85 mm two-finger gripper.
//!
//! Palm frame (the rules' candidate frame): approach along +z, the palm face at z = 0, the jaws
//! closing along y (the paper's thumb direction, -y, points at the right jaw). The palm is the
//! box `|x| <= palm_size.x / 2`, `|y| <= palm_size.y / 2`, `-palm_size.z <= z <= 0`.
//!
//! Each jaw is a prismatic joint along its own +y: `left_jaw` at `y = +q`, `right_jaw` turned by
//! 180 deg about z, at `y = -q`, a mimic of the left (`scale = 1`). `q` is half the opening:
//! `0 ..= stroke / 2`, open at `stroke / 2`, and the one DOF (`opening`) closes at speed -1.
//! A finger is a stem `finger_length - pad_length` long rising from the palm face, and at its
//! tip a pad `pad_width` wide (x) and `pad_length` long (z), whose inner face lies at the
//! joint's `y = q`; the stem stands back from that face by 2 mm, so that only the pad grips.
//! Pads are rubber, the palm and the stems plastic.

use crate::hand::joint::{Joint, JointMotion};
use crate::hand::link::{ConvexPiece, Link};
use crate::hand::model::{Dof, HandModel, HandState};
use crate::hand::preshape::Preshape;
use crate::math::Pose;

/// The name of the built-in parallel-jaw gripper.
pub const NAME: &str = "parallel_jaw";

/// A parameter of the gripper outside its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct ParamError {
    /// The parameter's name (`stroke`, `palm_size[1]`, ...).
    pub field: &'static str,
    /// What was expected and what was given.
    pub reason: String,
}

/// The sizes of the gripper (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParallelJawParams {
    /// Largest opening between the pads.
    pub stroke: f64,
    /// Height of a finger above the palm face.
    pub finger_length: f64,
    /// Width of a pad (and a finger) across the closing direction.
    pub pad_width: f64,
    /// Length of a pad along the approach.
    pub pad_length: f64,
    /// Thickness of a finger along the closing direction.
    pub finger_thickness: f64,
    /// Palm box: width (x), depth along the closing direction (y), height (z).
    pub palm_size: [f64; 3],
}

impl Default for ParallelJawParams {
    fn default() -> Self {
        Self { stroke: 0.085, finger_length: 0.055, pad_width: 0.022, pad_length: 0.035, finger_thickness: 0.01, palm_size: [0.075, 0.125, 0.06] }
    }
}

impl ParallelJawParams {
    /// Check every size: finite, positive, and a pad no longer than its finger.
    pub fn validate(&self) -> Result<(), ParamError> {
        let named = [
            ("stroke", self.stroke),
            ("finger_length", self.finger_length),
            ("pad_width", self.pad_width),
            ("pad_length", self.pad_length),
            ("finger_thickness", self.finger_thickness),
            ("palm_size[0]", self.palm_size[0]),
            ("palm_size[1]", self.palm_size[1]),
            ("palm_size[2]", self.palm_size[2]),
        ];
        for (n, v) in named {
            if !(v.is_finite() && v > 0.0 && v < 10.0) {
                return Err(ParamError { field: n, reason: format!("expected a size in (0, 10) m, got {v}") });
            }
        }
        if self.pad_length > self.finger_length {
            return Err(ParamError { field: "pad_length", reason: format!("expected at most finger_length ({}), got {}", self.finger_length, self.pad_length) });
        }
        Ok(())
    }
}

fn finger(name: &str, p: &ParallelJawParams) -> Result<Link, ParamError> {
    let aabb = |min, max| ConvexPiece::aabb(min, max).map_err(|e| ParamError { field: "finger", reason: e.to_string() });
    let w = p.pad_width / 2.0;
    let t = p.finger_thickness;
    let stem_top = p.finger_length - p.pad_length;
    let mut pieces = vec![aabb([-w, 0.0, stem_top], [w, t, p.finger_length])?];
    if stem_top > 1e-6 {
        pieces.insert(0, aabb([-w, 0.002_f64.min(t / 2.0), 0.0], [w, t, stem_top])?);
    }
    Ok(Link { name: name.to_owned(), pieces, material: "rubber".to_owned() })
}

/// The gripper with sizes `p`, checked first ([`ParallelJawParams::validate`]).
pub fn parallel_jaw(p: &ParallelJawParams) -> Result<HandModel, ParamError> {
    p.validate()?;
    let [px, py, pz] = p.palm_size;
    let palm_box = ConvexPiece::aabb([-px / 2.0, -py / 2.0, -pz], [px / 2.0, py / 2.0, 0.0]).map_err(|e| ParamError { field: "palm_size", reason: e.to_string() })?;
    let palm = Link { name: "palm".to_owned(), pieces: vec![palm_box], material: "plastic".to_owned() };
    let half = p.stroke / 2.0;
    let jaw = |name: &str, child: usize, origin: Option<Pose>, scale: f64| Joint {
        name: name.to_owned(),
        parent: 0,
        child,
        origin,
        motion: JointMotion::Prismatic(nalgebra::Vector3::y_axis()),
        lower: 0.0,
        upper: half,
        dof: Some(0),
        scale,
        offset: 0.0,
        breakaway: false,
    };
    let turned = Pose::rotation(nalgebra::Vector3::z() * std::f64::consts::PI);
    let joints = vec![jaw("left_jaw", 1, None, 1.0), jaw("right_jaw", 2, Some(turned), 1.0)];
    let links = vec![palm, finger("left_finger", p)?, finger("right_finger", p)?];
    let dofs = vec![Dof { name: "opening".to_owned(), close_speed: -1.0 }];
    let open = HandState { q: vec![half, half] };
    let mut preshapes: [Option<HandState>; 4] = [None, None, None, None];
    preshapes[Preshape::Cylindrical.index()] = Some(open.clone());
    preshapes[Preshape::Spherical.index()] = Some(open);
    Ok(HandModel::from_parts(NAME.to_owned(), format!("builtin:{NAME}"), links, joints, dofs, None, preshapes, Vec::new()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_pads_are_a_stroke_apart_and_the_jaws_mirror() {
        let p = ParallelJawParams::default();
        let hand = parallel_jaw(&p).unwrap();
        let open = hand.open_state(Preshape::Cylindrical).clone();
        let poses = hand.link_poses(&open);
        // The pad's inner face lies at the link frame's y = 0: +q for the left, -q for the right.
        assert!((poses[1].1.translation.y - p.stroke / 2.0).abs() < 1e-15);
        assert!((poses[2].1.translation.y + p.stroke / 2.0).abs() < 1e-12);
        let inner_left = (poses[1].1 * nalgebra::Point3::new(0.0, 0.0, 0.05)).y;
        let inner_right = (poses[2].1 * nalgebra::Point3::new(0.0, 0.0, 0.05)).y;
        assert!((inner_left - inner_right - p.stroke).abs() < 1e-12);
        // Closing (q -> 0) brings both pads to y = 0.
        let shut = hand.state_from_dofs(&[0.0]);
        let poses = hand.link_poses(&shut);
        assert!(poses[1].1.translation.y.abs() < 1e-15 && poses[2].1.translation.y.abs() < 1e-15);
    }

    #[test]
    fn bad_sizes_are_refused_by_name() {
        let p = ParallelJawParams { pad_length: 0.1, ..Default::default() };
        assert!(p.validate().unwrap_err().field == "pad_length");
        let p = ParallelJawParams { stroke: f64::NAN, ..Default::default() };
        assert!(p.validate().unwrap_err().field == "stroke");
    }
}
