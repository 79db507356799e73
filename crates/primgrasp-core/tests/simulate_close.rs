//! Closing with breakaway, approach, and the no-penetration guarantee, on analytic worlds.

mod common;

use std::sync::Arc;

use parry3d_f64::shape::TriMesh;
use primgrasp_core::collision::{mesh_body, BodyKind, World};
use primgrasp_core::hand::{barrett_bh8, LinkId, Preshape};
use primgrasp_core::math::{Pose, Pt3, Vec3};
use primgrasp_core::quality::{QualityMeasure, WrenchParams};
use primgrasp_core::closing::{Stop, Touched};
use primgrasp_core::simulate::{SimSettings, TrialContext};

fn world_with_box(size: [f64; 3], pose: Pose) -> World {
    let (v, t) = common::box_mesh(size);
    let mesh = Arc::new(TriMesh::new(v, t).unwrap());
    World { bodies: vec![mesh_body(BodyKind::Object, mesh, None, pose)] }
}

fn ctx<'a>(hand: &'a primgrasp_core::hand::HandModel, world: &'a World, friction: &'a (dyn Fn(LinkId, BodyKind) -> f64 + Sync)) -> TrialContext<'a> {
    let settings = SimSettings { max_approach: 0.3, ..SimSettings::default() };
    TrialContext::new(hand, world, friction, WrenchParams::new(Pt3::origin(), 0.1), QualityMeasure::EpsilonL1, settings, None)
}

// Barrett indices (hand/barrett.rs): joints 2, 3, 4 are the proximals and 5, 6, 7 the distals of
// finger 1, finger 2 and the thumb; links 3, 4, 5 the proximal and 6, 7, 8 the distal links.
const PROXIMAL: [usize; 3] = [2, 3, 4];
const DISTAL: [usize; 3] = [5, 6, 7];

fn link_pose(hand: &primgrasp_core::hand::HandModel, st: &primgrasp_core::hand::HandState, link: usize) -> Pose {
    hand.link_poses(st)[link].1
}

#[test]
fn a_blocked_proximal_link_lets_the_distal_close_alone() {
    // A slab above finger 2's proximal link, 35 mm out from its joint (palm y = 50 mm): the
    // proximal link hits it first, then the distal link keeps curling (breakaway).
    let hand = barrett_bh8();
    let world = world_with_box([0.04, 0.02, 0.01], Pose::translation(-0.025, 0.085, 0.030));
    let mu = |_: LinkId, _: BodyKind| 0.3;
    let c = ctx(&hand, &world, &mu);
    let open = hand.open_state(Preshape::Cylindrical).clone();
    let (st, stops) = c.close(&Pose::identity(), &open, Preshape::Cylindrical);
    let (p, d) = (st.q[PROXIMAL[1]], st.q[DISTAL[1]]);
    assert!(p > 0.05 && p < 1.5, "proximal stopped by the slab: {p}");
    assert!(d > p / 3.0 + 0.05, "distal {d} beyond coupling {}", p / 3.0);
    assert!(stops.contains(&Stop::Touch { link: LinkId(4), touched: Touched::Body(BodyKind::Object) }), "{stops:?}");
    // The proximal link rests within the contact gap of the slab, without overlapping it.
    let gap = world.clearance(hand.link(LinkId(4)), &link_pose(&hand, &st, 4), 0.01).distance;
    assert!(gap > 0.0 && gap <= c.settings.gap, "proximal clearance {gap}");
    // Finger 1 touches nothing but the hand: it curls until its distal link meets the palm,
    // and stops a gap short of it.
    assert!(stops.contains(&Stop::Touch { link: LinkId(6), touched: Touched::Link(LinkId(0)) }), "{stops:?}");
    let pieces_gap = |a: usize, b: usize| {
        let poses = hand.link_poses(&st);
        let mut best = f64::INFINITY;
        for x in &hand.links[a].pieces {
            for y in &hand.links[b].pieces {
                let d = parry3d_f64::query::distance(&(poses[a].1 * x.local), x.shape.as_ref(), &(poses[b].1 * y.local), y.shape.as_ref()).unwrap();
                best = best.min(d);
            }
        }
        best
    };
    let g = pieces_gap(6, 0);
    assert!(g > 0.0 && g <= c.settings.gap, "finger 1 distal to palm {g}");
}

#[test]
fn a_distal_contact_stops_the_whole_finger_on_the_coupling() {
    // A tall box in front of finger 2's tip: the distal link touches first.
    let hand = barrett_bh8();
    let world = world_with_box([0.04, 0.02, 0.2], Pose::translation(-0.025, 0.13, 0.15));
    let mu = |_: LinkId, _: BodyKind| 0.3;
    let c = ctx(&hand, &world, &mu);
    let (st, stops) = c.close(&Pose::identity(), hand.open_state(Preshape::Cylindrical), Preshape::Cylindrical);
    assert!(stops.contains(&Stop::Touch { link: LinkId(7), touched: Touched::Body(BodyKind::Object) }), "{stops:?}");
    assert!((st.q[DISTAL[1]] - st.q[PROXIMAL[1]] / 3.0).abs() < 1e-12);
    let d = world.clearance(hand.link(LinkId(7)), &link_pose(&hand, &st, 7), 0.01).distance;
    assert!(d > 0.0 && d <= c.settings.gap, "distal clearance {d}");
}

#[test]
fn approach_stops_within_the_gap_of_the_object() {
    let hand = barrett_bh8();
    let world = world_with_box([0.5, 0.5, 0.1], Pose::translation(0.0, 0.0, 0.2));
    let mu = |_: LinkId, _: BodyKind| 0.3;
    let c = ctx(&hand, &world, &mu);
    let open = hand.open_state(Preshape::Cylindrical).clone();
    let (stop, travel) = c.approach(&Pose::identity(), &open);
    // The box's face is at z = 0.15: the hand stops with its highest point one gap below it.
    let top = hand
        .link_poses(&open)
        .into_iter()
        .flat_map(|(id, pose)| hand.link(id).vertices().map(move |v| (pose * v).z).collect::<Vec<_>>())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((travel - (0.15 - top - c.settings.gap)).abs() < 1e-6, "travel {travel}, top {top}");
    assert!(!c.hand_collides(&stop, &open));
    let back = Pose::from_parts((stop.translation.vector + Vec3::z() * 1e-3).into(), stop.rotation);
    assert!(c.hand_collides(&back, &open), "1 mm further must collide");
}

#[test]
fn no_trial_ends_overlapping_the_object() {
    let scene = common::cylinder_scene(0.035, 0.12, "glass");
    let r = primgrasp_core::plan::plan(&scene, &Default::default()).unwrap();
    let world = World { bodies: vec![mesh_body(BodyKind::Object, scene.object.mesh.clone(), scene.object.solid().cloned(), Pose::identity())] };
    let mu = |_: LinkId, _: BodyKind| 0.2;
    let c = ctx(&scene.hand, &world, &mu);
    let mut checked = 0;
    for t in &r.trials {
        if let Some(g) = &t.grasp {
            assert!(!c.hand_collides(&g.palm_pose, &g.joints), "a grasp overlaps the object");
            checked += 1;
        }
    }
    assert!(checked > 20, "only {checked} trials ended with a grasp");
}

#[test]
fn plans_are_identical_for_any_thread_count() {
    let scene = common::box_scene([0.06, 0.05, 0.2], "plastic");
    let run = |threads| {
        let o = primgrasp_core::plan::PlanOptions { threads, ..Default::default() };
        primgrasp_core::plan::plan(&scene, &o).unwrap()
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.ranking, b.ranking);
    assert_eq!(a.trials, b.trials);
}
