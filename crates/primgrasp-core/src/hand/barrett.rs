//! The Barrett BH8 hand (paper section 3), built from the numbers in docs/barrett.md (GraspIt!'s
//! Barrett model).
//!
//! Palm frame: approach along +z, the palm contact face at z = 0, the thumb on the -y side.
//! Finger bases (mm, composed left to right): finger 1 `T(25, 0, -1) Ry(180)`, finger 2
//! `T(-25, 0, -1)`, thumb `T(0, -50, -1) Ry(-90) Rz(-90)`. Standard DH per joint
//! (theta0, d, a, alpha):
//!
//! | joint | theta | a (mm) | alpha | range |
//! |---|---|---|---|---|
//! | spread (fingers 1, 2) | s + 90 | 50 | -90 / +90 | s in 0..180 deg |
//! | proximal | q + 5 | 70 | 0 | q in 0..144 deg |
//! | distal | q/3 + 40 | 55 | 0 | coupled value 0..48 deg |
//!
//! The distal joint follows q/3 while the finger closes freely. docs/barrett.md gives its range
//! as 0..144 deg of the flexion DOF, which through the 1/3 coupling is a distal joint range of
//! 0..48 deg: the real BH8's fingertip range. Breakaway moves the distal within that range.
//!
//! Link geometry is ours: convex boxes and hulls sized to the bounding boxes of docs/barrett.md
//! (palm 89.0 x 108.9 x 95.7 mm, knuckle 76.3 x 47.3 x 24.8, proximal 91.8 x 26.7 x 18.9,
//! distal 67.5 x 19.9 x 23.0) within 0.15 mm, each in its link's DH frame. The knuckle's box
//! stops at x = -30 mm (44.4 mm long): the rest of the sheet's 76.3 mm is the knuckle's base,
//! which at every spread lies inside the palm block (below its contact face), where nothing
//! else can be. Links whose DH frame sits at the far
//! joint extend along -x from it; a link's inner (closing) face is its +y side.

use nalgebra::{Isometry3, Vector3};

use crate::hand::joint::{Joint, JointMotion};
use crate::hand::link::{ConvexPiece, Link};
use crate::hand::model::{Dof, HandModel, HandState};
use crate::hand::preshape::Preshape;
use crate::kinematics::Dh;
use crate::math::{deg, mm, Pose, Pt3};

/// The default link material (the paper: "the links of the Barrett hand are plastic").
pub const DEFAULT_MATERIAL: &str = "plastic";

/// The name of the built-in Barrett hand.
pub const NAME: &str = "barrett_bh8";

fn box_mm(min: [f64; 3], max: [f64; 3]) -> ConvexPiece {
    ConvexPiece::aabb(min.map(mm), max.map(mm)).expect("the built-in boxes have positive extents")
}

fn link(name: String, pieces: Vec<ConvexPiece>) -> Link {
    Link { name, pieces, material: DEFAULT_MATERIAL.to_owned() }
}

/// The palm: the main block under the contact face and the thumb's fixed knuckle housing.
fn palm() -> Link {
    link(
        "palm".to_owned(),
        vec![
            box_mm([-44.5, -44.5, -82.9], [44.5, 44.5, 0.0]),
            box_mm([-12.4, -64.4, -34.5], [12.4, -20.0, 12.8]),
        ],
    )
}

/// The knuckle (link 1): the housing around the proximal joint, carried by the spread joint.
fn knuckle(name: &str) -> Link {
    link(format!("{name}.knuckle"), vec![box_mm([-30.0, -33.5, -12.4], [14.4, 13.8, 12.4])])
}

/// The proximal link (link 2): joint axis at x = -70 mm, distal joint at the origin.
fn proximal(name: &str) -> Link {
    // Three boxes along the link rather than one: the same solid, but each piece's bounding box
    // stays small when the link is tilted, which keeps mesh queries short.
    let cuts = [-84.0, -53.4, -22.8, 7.7];
    let pieces = cuts.windows(2).map(|w| box_mm([w[0], -11.75, -9.4], [w[1], 15.0, 9.4])).collect();
    link(format!("{name}.proximal"), pieces)
}

/// The distal link (link 3): joint axis at x = -55 mm, the fingertip at the origin, tapered
/// toward the tip.
fn distal(name: &str) -> Link {
    let mut tip = Vec::new();
    for (x, y0, y1, z) in [(-20.0, -9.1, 10.7, 11.5), (2.0, -2.0, 8.0, 8.0)] {
        for y in [y0, y1] {
            for zz in [-z, z] {
                tip.push(Pt3::new(mm(x), mm(y), mm(zz)));
            }
        }
    }
    let pieces = vec![
        box_mm([-65.5, -9.1, -11.5], [-42.75, 10.7, 11.5]),
        box_mm([-42.75, -9.1, -11.5], [-20.0, 10.7, 11.5]),
        ConvexPiece::hull(&tip, &Pose::identity()).expect("the fingertip's 8 corners span a volume"),
    ];
    link(format!("{name}.distal"), pieces)
}

/// A DH joint of the hand.
#[allow(clippy::too_many_arguments)]
fn dh_joint(name: String, parent: usize, child: usize, origin: Option<Pose>, dh: Dh, upper_deg: f64, dof: usize, scale: f64, breakaway: bool) -> Joint {
    Joint { name, parent, child, origin, motion: JointMotion::Dh(dh), lower: 0.0, upper: deg(upper_deg), dof: Some(dof), scale, offset: 0.0, breakaway }
}

/// The Barrett BH8 hand with every link in [`DEFAULT_MATERIAL`].
///
/// Links, in this order: `palm`, `finger1.knuckle`, `finger2.knuckle`, `finger1.proximal`,
/// `finger2.proximal`, `thumb.proximal`, `finger1.distal`, `finger2.distal`, `thumb.distal`.
/// DOFs: `spread` (shared by both spread joints; it does not move while closing) and one
/// flexion DOF per finger (`finger1`, `finger2`, `thumb`), which drives the proximal joint
/// (`q`) and the breakaway distal joint (`q / 3`).
pub fn barrett_bh8() -> HandModel {
    let y = Vector3::y_axis();
    let z = Vector3::z_axis();
    let f1_base = Isometry3::translation(mm(25.0), 0.0, mm(-1.0)) * Isometry3::rotation(y.into_inner() * deg(180.0));
    let f2_base = Isometry3::translation(mm(-25.0), 0.0, mm(-1.0));
    let thumb_base = Isometry3::translation(0.0, mm(-50.0), mm(-1.0))
        * Isometry3::rotation(y.into_inner() * deg(-90.0))
        * Isometry3::rotation(z.into_inner() * deg(-90.0));
    let links = vec![
        palm(),
        knuckle("finger1"),
        knuckle("finger2"),
        proximal("finger1"),
        proximal("finger2"),
        proximal("thumb"),
        distal("finger1"),
        distal("finger2"),
        distal("thumb"),
    ];
    let spread = |alpha: f64| Dh { theta0: deg(90.0), d: 0.0, a: mm(50.0), alpha };
    let prox = Dh { theta0: deg(5.0), d: 0.0, a: mm(70.0), alpha: 0.0 };
    let dist = Dh { theta0: deg(40.0), d: 0.0, a: mm(55.0), alpha: 0.0 };
    let third = 1.0 / 3.0;
    let joints = vec![
        dh_joint("finger1.spread".into(), 0, 1, Some(f1_base), spread(deg(-90.0)), 180.0, 0, 1.0, false),
        dh_joint("finger2.spread".into(), 0, 2, Some(f2_base), spread(deg(90.0)), 180.0, 0, 1.0, false),
        dh_joint("finger1.proximal".into(), 1, 3, None, prox, 144.0, 1, 1.0, false),
        dh_joint("finger2.proximal".into(), 2, 4, None, prox, 144.0, 2, 1.0, false),
        dh_joint("thumb.proximal".into(), 0, 5, Some(thumb_base), prox, 144.0, 3, 1.0, false),
        dh_joint("finger1.distal".into(), 3, 6, None, dist, 48.0, 1, third, true),
        dh_joint("finger2.distal".into(), 4, 7, None, dist, 48.0, 2, third, true),
        dh_joint("thumb.distal".into(), 5, 8, None, dist, 48.0, 3, third, true),
    ];
    let dofs = vec![
        Dof { name: "spread".into(), close_speed: 0.0 },
        Dof { name: "finger1".into(), close_speed: 1.0 },
        Dof { name: "finger2".into(), close_speed: 1.0 },
        Dof { name: "thumb".into(), close_speed: 1.0 },
    ];
    let preshape = |p: Preshape| {
        let s = p.spread();
        Some(HandState { q: joints.iter().map(|j| if j.dof == Some(0) { s } else { 0.0 }).collect() })
    };
    let preshapes = Preshape::ALL.map(preshape);
    HandModel::from_parts(NAME.to_owned(), format!("builtin:{NAME}"), links, joints, dofs, None, preshapes, Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::model::LinkId;

    /// Fingertip of finger `f` (0, 1: fingers 1 and 2; 2: thumb) in mm.
    fn tip(hand: &HandModel, f: usize, state: &HandState) -> Vector3<f64> {
        hand.link_poses(state)[6 + f].1.translation.vector / 1e-3
    }

    fn open(hand: &HandModel, spread: f64) -> HandState {
        let mut s = hand.open_state(Preshape::Cylindrical).clone();
        s.q[0] = spread;
        s.q[1] = spread;
        s
    }

    #[test]
    fn fingertips_at_rest_match_graspit() {
        // docs/barrett.md: (+-25, 158.6, 44.0) and the thumb at
        // (0, -158.6, 44.0) mm.
        let hand = barrett_bh8();
        let s = open(&hand, 0.0);
        let expect = [Vector3::new(25.0, 158.6, 44.0), Vector3::new(-25.0, 158.6, 44.0), Vector3::new(0.0, -158.6, 44.0)];
        for (f, e) in expect.iter().enumerate() {
            let t = tip(&hand, f, &s);
            assert!((t - e).norm() < 0.06, "finger {f}: {t:?} vs {e:?}");
        }
    }

    #[test]
    fn fingertip_follows_the_planar_two_link_formula() {
        // In its flexion plane a finger is a planar 2R chain: with the 5 and 40 deg offsets,
        // reach = 50 + 70 cos(q + 5) + 55 cos(q + 5 + d + 40), height = -1 + 70 sin(..) + 55 sin(..).
        let hand = barrett_bh8();
        for &(q, d) in &[(0.3, 0.1), (1.2, 0.4), (2.0, 0.8)] {
            let mut s = open(&hand, 0.0);
            s.q[3] = q;
            s.q[6] = d;
            let t = tip(&hand, 1, &s);
            let a1 = q + deg(5.0);
            let a2 = a1 + d + deg(40.0);
            assert!((t.y - (50.0 + 70.0 * a1.cos() + 55.0 * a2.cos())).abs() < 1e-9);
            assert!((t.z - (-1.0 + 70.0 * a1.sin() + 55.0 * a2.sin())).abs() < 1e-9);
            assert!((t.x + 25.0).abs() < 1e-9);
        }
    }

    #[test]
    fn spherical_preshape_spaces_the_fingers_120_degrees_apart() {
        let hand = barrett_bh8();
        let s = hand.open_state(Preshape::Spherical).clone();
        let poses = hand.link_poses_opt(&s);
        let dirs: Vec<f64> = (0..3)
            .map(|f| {
                let k = hand.joint_frame(2 + f, &poses).translation.vector;
                let t = poses[6 + f].expect("moved").translation.vector;
                let d = t - k;
                d.y.atan2(d.x).to_degrees()
            })
            .collect();
        let mut a = dirs.clone();
        a.sort_by(f64::total_cmp);
        let gaps = [a[1] - a[0], a[2] - a[1], 360.0 + a[0] - a[2]];
        for g in gaps {
            assert!((g - 120.0).abs() < 1e-6, "angles {dirs:?}");
        }
    }

    #[test]
    fn spread_moves_fingers_1_and_2_symmetrically() {
        let hand = barrett_bh8();
        let s = open(&hand, deg(37.0));
        let t1 = tip(&hand, 0, &s);
        let t2 = tip(&hand, 1, &s);
        assert!((t1.x + t2.x).abs() < 1e-9 && (t1.y - t2.y).abs() < 1e-9 && (t1.z - t2.z).abs() < 1e-9);
    }

    #[test]
    fn closing_moves_the_fingertips_toward_the_approach_direction() {
        let hand = barrett_bh8();
        let open = open(&hand, 0.0);
        let mut closed = open.clone();
        for f in 0..3 {
            closed.q[2 + f] = deg(60.0);
            closed.q[5 + f] = deg(20.0);
        }
        for f in 0..3 {
            assert!(tip(&hand, f, &closed).z > tip(&hand, f, &open).z + 40.0);
            assert!(tip(&hand, f, &closed).y.abs() < tip(&hand, f, &open).y.abs());
        }
    }

    #[test]
    fn distal_follows_a_third_of_the_flexion_dof() {
        let hand = barrett_bh8();
        let s = hand.state_from_dofs(&[0.0, deg(90.0), deg(30.0), deg(144.0)]);
        // Joints: 0, 1 spreads; 2, 3, 4 proximals; 5, 6, 7 distals (fingers 1, 2, thumb).
        assert!((s.q[2] - deg(90.0)).abs() < 1e-15 && (s.q[5] - deg(30.0)).abs() < 1e-15);
        assert!((s.q[7] - deg(48.0)).abs() < 1e-15 && (s.q[3] - deg(30.0)).abs() < 1e-15);
    }

    #[test]
    fn link_boxes_match_the_facts_sheet_sizes() {
        let hand = barrett_bh8();
        let size = |l: &Link| {
            let mut lo = Vector3::repeat(f64::INFINITY);
            let mut hi = -lo;
            for v in l.vertices() {
                lo = lo.inf(&v.coords);
                hi = hi.sup(&v.coords);
            }
            (hi - lo) / 1e-3
        };
        // GraspIt!'s sizes (mm, docs/barrett.md), rounded there to 0.1 mm; our boxes may
        // differ from them by up to 0.15 mm (the rounding plus 0.1 mm of our own).
        let close = |got: Vector3<f64>, want: [f64; 3]| (0..3).all(|i| (got[i] - want[i]).abs() <= 0.15);
        let p = size(hand.link(LinkId(0)));
        assert!(close(p, [89.0, 108.9, 95.7]), "{p:?}");
        // The knuckle's box leaves out the part of GraspIt's knuckle below x = -30 mm, which
        // lies inside the palm block (module docs): the sheet's 47.3 x 24.8 across, 44.4 along.
        let l1 = size(hand.link(LinkId(1)));
        assert!(close(l1, [44.4, 47.3, 24.8]), "{l1:?}");
        let l2 = size(hand.link(LinkId(3)));
        assert!(close(l2, [91.8, 26.7, 18.9]), "{l2:?}");
        let l3 = size(hand.link(LinkId(6)));
        assert!(close(l3, [67.5, 19.9, 23.0]), "{l3:?}");
    }
}
