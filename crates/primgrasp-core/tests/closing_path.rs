//! The closing against brute force: the Barrett closes from random palm poses around meshes,
//! and the path each finger took (its joints move together on the coupling until the proximal
//! one stops, then the distal alone) is replayed at dense samples with parry's exact distances.
//! No sampled state of the path before a link's final pose comes nearer the object than the
//! closing's target (`gap/2`), and no final pose overlaps it: the closing, with its certified
//! long steps (`closing.rs`, "Certified steps"), never stops later than the first sampled
//! contact. And a link that stopped on the object stopped within the gap of it: never earlier
//! than the tolerance allows. (Taking every long step without its certificate fails the test:
//! a finger passes 4 um from the object.)

mod common;

use std::sync::Arc;

use common::rng::Rng;
use parry3d_f64::query;
use parry3d_f64::shape::TriMesh;
use primgrasp_core::closing::{Stop, Touched};
use primgrasp_core::collision::{mesh_body, BodyKind, World};
use primgrasp_core::hand::{barrett_bh8, HandModel, HandState, LinkId, Preshape};
use primgrasp_core::math::{Pose, Pt3, Vec3};
use primgrasp_core::nalgebra::{Rotation3, Translation3, Unit, UnitQuaternion};
use primgrasp_core::quality::{QualityMeasure, WrenchParams};
use primgrasp_core::simulate::{SimSettings, TrialContext};

// Barrett indices (hand/barrett.rs): joints 2, 3, 4 are the proximals and 5, 6, 7 the distals
// of finger 1, finger 2 and the thumb; links 3, 4, 5 the proximal and 6, 7, 8 the distal links.
const PROXIMAL: [usize; 3] = [2, 3, 4];
const DISTAL: [usize; 3] = [5, 6, 7];

/// The exact distance from link `l` of `hand` at `state` (palm at `palm`) to the mesh.
fn link_distance(hand: &HandModel, state: &HandState, palm: &Pose, l: usize, mesh: &TriMesh) -> f64 {
    let pose = palm * hand.link_poses(state)[l].1;
    hand.links[l].pieces.iter().map(|p| query::distance(&(pose * p.local), p.shape.as_ref(), &Pose::identity(), mesh).unwrap()).fold(f64::INFINITY, f64::min)
}

/// A palm `range` from the origin along `-dir`, its approach (z) along `dir`, rolled by `roll`.
fn palm_facing(dir: Vec3, range: f64, roll: f64) -> Pose {
    let to = Rotation3::rotation_between(&Vec3::z(), &dir).unwrap_or_else(|| Rotation3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI));
    let rot = UnitQuaternion::from_rotation_matrix(&to) * UnitQuaternion::from_axis_angle(&Unit::new_normalize(Vec3::z()), roll);
    Pose::from_parts(Translation3::from(-dir * range), rot)
}

#[test]
fn no_finger_passes_nearer_than_the_target_and_touches_stop_within_the_gap() {
    let meshes = [common::cylinder_mesh(0.035, 0.12, 48), common::box_mesh([0.05, 0.08, 0.12])].map(|(v, t)| Arc::new(TriMesh::new(v, t).unwrap()));
    let hand = barrett_bh8();
    let mu = |_: LinkId, _: BodyKind| 0.3;
    let settings = SimSettings::default();
    let (gap, target) = (settings.gap, 0.5 * settings.gap);
    let open = hand.open_state(Preshape::Cylindrical).clone();
    let mut rng = Rng(91);
    let (mut closings, mut touches, mut sampled) = (0, 0, 0);
    for case in 0..48 {
        let mesh = &meshes[case % 2];
        let world = World { bodies: vec![mesh_body(BodyKind::Object, mesh.clone(), None, Pose::identity())] };
        let c = TrialContext::new(&hand, &world, &mu, WrenchParams::new(Pt3::origin(), 0.1), QualityMeasure::EpsilonL1, settings, None);
        let palm = palm_facing(rng.unit3(), rng.range(0.07, 0.1), rng.range(0.0, std::f64::consts::TAU));
        if c.hand_collides(&palm, &open) {
            continue;
        }
        closings += 1;
        let (fin, stops) = c.close(&palm, &open, Preshape::Cylindrical);
        for f in 0..3 {
            let (jp, jd) = (PROXIMAL[f], DISTAL[f]);
            let ratio = hand.joints[jd].scale / hand.joints[jp].scale;
            // The coupled segment to the proximal joint's stop, then the distal joint alone.
            let coupled = open.q[jd] + (fin.q[jp] - open.q[jp]) * ratio;
            assert!(coupled <= fin.q[jd] + 1e-9, "case {case}, finger {f}: distal {} short of the coupling {coupled}", fin.q[jd]);
            let at = |p: f64, d: f64| {
                let mut s = fin.clone();
                s.q[jp] = p;
                s.q[jd] = d;
                s
            };
            let n = 150;
            let path = (0..=n)
                .map(|k| {
                    let t = k as f64 / n as f64;
                    at(open.q[jp] + (fin.q[jp] - open.q[jp]) * t, open.q[jd] + (coupled - open.q[jd]) * t)
                })
                .chain((1..=n).map(|k| at(fin.q[jp], coupled + (fin.q[jd] - coupled) * k as f64 / n as f64)));
            // Every state the path passed before a link's final pose keeps the target; the
            // final pose itself may end anywhere in (0, gap] (an accelerated step stops a link
            // where the next query finds it touching, module docs).
            let final_poses = hand.link_poses(&fin);
            for state in path {
                let poses = hand.link_poses(&state);
                for l in [3 + f, 6 + f] {
                    let d = link_distance(&hand, &state, &palm, l, mesh);
                    sampled += 1;
                    if (poses[l].1.translation.vector - final_poses[l].1.translation.vector).norm() < 1e-12 && poses[l].1.rotation.angle_to(&final_poses[l].1.rotation) < 1e-12 {
                        assert!(d > 0.0, "case {case}, finger {f}: link {l} ends overlapping the object");
                        continue;
                    }
                    assert!(d >= target * (1.0 - 1e-6), "case {case}, finger {f}, link {l}: {d} from the object on the path (target {target})");
                }
            }
        }
        for s in &stops {
            if let Stop::Touch { link, touched: Touched::Body(BodyKind::Object) } = s {
                let d = link_distance(&hand, &fin, &palm, link.0, mesh);
                assert!(d <= gap * (1.0 + 1e-6), "case {case}: link {} stopped {d} from the object (gap {gap})", link.0);
                touches += 1;
            }
        }
    }
    eprintln!("{closings} closings, {touches} touches, {sampled} sampled link states");
    assert!(closings >= 30 && touches >= 30, "{closings} closings, {touches} touches");
}
