//! The closing rule on analytic cases: a parallel jaw on boxes and on nothing (the jaws stop at
//! each other), and a DOF shared by two chains stopping chain by chain.

mod common;

use std::sync::Arc;

use parry3d_f64::shape::TriMesh;
use primgrasp_core::closing::{Stop, Touched};
use primgrasp_core::collision::{mesh_body, BodyKind, World};
use primgrasp_core::hand::{parallel_jaw, LinkId, ParallelJawParams, Preshape};
use primgrasp_core::math::{Pose, Pt3};
use primgrasp_core::quality::{QualityMeasure, WrenchParams};
use primgrasp_core::simulate::{SimSettings, TrialContext};

fn world_with_box(size: [f64; 3], pose: Pose) -> World {
    let (v, t) = common::box_mesh(size);
    World { bodies: vec![mesh_body(BodyKind::Object, Arc::new(TriMesh::new(v, t).unwrap()), None, pose)] }
}

fn close(world: &World) -> (Vec<f64>, Vec<Stop>, f64) {
    let hand = parallel_jaw(&ParallelJawParams::default()).unwrap();
    let mu = |_: LinkId, _: BodyKind| 1.0;
    let settings = SimSettings::default();
    let c = TrialContext::new(&hand, world, &mu, WrenchParams::new(Pt3::origin(), 0.1), QualityMeasure::EpsilonL1, settings, None);
    let (st, stops) = c.close(&Pose::identity(), hand.open_state(Preshape::Cylindrical), Preshape::Cylindrical);
    (st.q, stops, settings.gap)
}

#[test]
fn jaws_stop_at_the_faces_of_a_centred_box() {
    // A 40 mm box between the pads (pads span z 20..55 mm above the palm): each pad's inner
    // face (y = +-q) stops between gap/2 and gap from the box face at y = +-20 mm.
    let world = world_with_box([0.03, 0.04, 0.03], Pose::translation(0.0, 0.0, 0.04));
    let (q, stops, gap) = close(&world);
    for (j, &v) in q.iter().enumerate() {
        let d = v - 0.02;
        assert!(d > 0.4 * gap && d <= gap * 1.0001, "jaw {j}: clearance {d}");
    }
    for l in [1, 2] {
        assert!(stops.contains(&Stop::Touch { link: LinkId(l), touched: Touched::Body(BodyKind::Object) }), "{stops:?}");
    }
}

#[test]
fn a_shared_dof_stops_chain_by_chain_on_an_off_centre_box() {
    // The box spans y in [-5, 25] mm: the left jaw stops at 25 mm, the right one goes on to 5 mm
    // (the object static, the wrist compliant).
    let world = world_with_box([0.03, 0.03, 0.03], Pose::translation(0.0, 0.01, 0.04));
    let (q, _, gap) = close(&world);
    assert!(q[0] - 0.025 > 0.4 * gap && q[0] - 0.025 <= gap * 1.0001, "left {}", q[0]);
    assert!(q[1] - 0.005 > 0.4 * gap && q[1] - 0.005 <= gap * 1.0001, "right {}", q[1]);
}

#[test]
fn jaws_closing_on_nothing_stop_a_gap_apart() {
    let world = World { bodies: vec![] };
    let (q, stops, gap) = close(&world);
    let opening = q[0] + q[1];
    assert!(opening > 0.0 && opening <= gap * 1.0001, "pads {opening} apart");
    // They meet in the middle: the jaws share the DOF and close at one speed.
    assert!((q[0] - q[1]).abs() < 1e-12, "{q:?}");
    assert!(stops.contains(&Stop::Touch { link: LinkId(1), touched: Touched::Link(LinkId(2)) }), "{stops:?}");
}

#[test]
fn fingers_sliding_along_a_face_do_not_run_out_of_rounds() {
    // Boxes of a phone's proportions, whose fingers close along their long faces: with the
    // safe step alone where no near link approaches the mesh, fingers of these plans stopped
    // part-way when their 400 rounds ran out (bench/README.md, "twice the safe step where
    // nothing approaches"). No closing of the final grasps ends on the budget.
    use primgrasp_core::plan::{plan, PlanOptions};
    for size in [[0.056, 0.198, 0.026], [0.056, 0.2, 0.05], [0.03, 0.12, 0.02]] {
        let scene = common::box_scene(size, "glass");
        let r = plan(&scene, &PlanOptions { threads: 1, ..Default::default() }).unwrap();
        let out: Vec<usize> = (0..r.trials.len())
            .filter(|&i| r.trials[i].grasp.as_ref().is_some_and(|g| g.stops.iter().any(|s| matches!(s, Stop::Budget { .. }))))
            .collect();
        eprintln!("{size:?}: {} trials, budget stops in {out:?}", r.trials.len());
        assert!(out.is_empty(), "{size:?}: candidates {out:?} ran out of closing rounds");
    }
}
