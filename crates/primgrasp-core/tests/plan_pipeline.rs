//! End-to-end planning on analytic objects.

mod common;

use std::sync::atomic::AtomicUsize;

use primgrasp_core::plan::{plan, PlanOptions};
use primgrasp_core::simulate::Outcome;

#[test]
fn cylinder_plan_finds_force_closure_grasps() {
    let scene = common::cylinder_scene(0.04, 0.10, "glass");
    let t = std::time::Instant::now();
    let r = plan(&scene, &PlanOptions { threads: 1, ..Default::default() }).unwrap();
    eprintln!("{:?} in {:?}", r.summary, t.elapsed());
    for &i in r.ranking.iter().take(5) {
        let g = r.trials[i].grasp.as_ref().unwrap();
        eprintln!("cand {i} {:?} q={:.4} contacts={} backoff={} stops={:?}", r.candidates[i].preshape, g.quality, g.contacts.len(), r.trials[i].backoff_steps, g.stops);
    }
    assert!(r.summary.force_closure > 0);
    assert_eq!(r.summary.tested, r.candidates.len());
    let ok = r.summary.outcomes.iter().find(|(o, _)| *o == Outcome::Ok).unwrap().1;
    assert_eq!(ok, r.ranking.len());
}

#[test]
fn a_cancelled_plan_stops_and_says_so() {
    use primgrasp_core::plan::{plan_with, PlanError, PlanHooks};
    use std::sync::atomic::{AtomicBool, Ordering};
    let scene = common::cylinder_scene(0.04, 0.10, "glass");
    for threads in [1, 2] {
        let options = PlanOptions { threads, ..Default::default() };
        // Cancelled before it starts: nothing is tested.
        let done = AtomicUsize::new(0);
        let count = |n: usize| done.store(n, Ordering::Relaxed);
        let r = plan_with(&scene, &options, PlanHooks { progress: Some(&count), cancel: Some(&AtomicBool::new(true)), phases: None });
        assert!(matches!(r, Err(PlanError::Cancelled)), "{threads} threads");
        assert_eq!(done.load(Ordering::Relaxed), 0);
        // Cancelled from another thread after a few candidates: it stops short of all. (A
        // watcher descheduled for the whole plan could miss it, so up to five tries.)
        let total = plan(&scene, &options).unwrap().summary.tested;
        let stopped_early = (0..5).any(|_| {
            let (done, cancel, returned) = (AtomicUsize::new(0), AtomicBool::new(false), AtomicBool::new(false));
            let r = std::thread::scope(|s| {
                s.spawn(|| {
                    // (also ends if the plan returns first, so that a failing plan cannot hang
                    // the test)
                    while done.load(Ordering::Relaxed) < 3 && !returned.load(Ordering::Relaxed) {
                        std::thread::yield_now();
                    }
                    cancel.store(true, Ordering::Relaxed);
                });
                let count = |n: usize| done.store(n, Ordering::Relaxed);
                let r = plan_with(&scene, &options, PlanHooks { progress: Some(&count), cancel: Some(&cancel), phases: None });
                returned.store(true, Ordering::Relaxed);
                r
            });
            matches!(r, Err(PlanError::Cancelled)) && done.load(Ordering::Relaxed) < total
        });
        assert!(stopped_early, "{threads} threads: the plan ran to the end every time");
    }
}

#[test]
fn out_of_range_options_are_refused() {
    let scene = common::cylinder_scene(0.04, 0.10, "glass");
    let run = |o: PlanOptions| plan(&scene, &o).unwrap_err().to_string();
    let e = run(PlanOptions { friction_edges: 1025, ..Default::default() });
    assert!(e.contains("friction_edges: expected 3 to 1024, got 1025"), "{e}");
    let e = run(PlanOptions { friction_edges: 2, ..Default::default() });
    assert!(e.contains("friction_edges: expected 3 to 1024, got 2"), "{e}");
    let e = run(PlanOptions { threads: 1025, ..Default::default() });
    assert!(e.contains("threads: expected 0 (one per core) to 1024"), "{e}");
}

#[test]
fn a_hand_standoff_moves_every_start_along_its_approach() {
    // The rules start 80 mm out; a profile's standoff of 50 mm starts 30 mm further in.
    let mut scene = common::cylinder_scene(0.035, 0.12, "glass");
    let base = primgrasp_core::plan::candidates(&scene, &Default::default()).unwrap();
    scene.hand.standoff = Some(0.05);
    let moved = primgrasp_core::plan::candidates(&scene, &Default::default()).unwrap();
    assert_eq!(base.len(), moved.len());
    assert!(!base.is_empty());
    for (a, b) in base.iter().zip(&moved) {
        assert!(((b.position - a.position) - a.approach.into_inner() * 0.03).norm() < 1e-12);
    }
}

#[test]
fn the_arm_carries_the_palm_at_the_profile_mount() {
    // With a mount of 30 mm along the tool's z, every reached grasp's arm configuration puts the
    // tool frame 30 mm behind the palm: tool_pose(q) * mount = palm (world).
    use primgrasp_core::math::Pose;
    let mut scene = common::cylinder_scene(0.035, 0.12, "glass");
    scene.workcell.arm = Some(primgrasp_core::arm::puma560(Pose::translation(-0.45, 0.1, -0.3)));
    let mount = Pose::translation(0.0, 0.0, 0.03);
    scene.hand.mount = Some(mount);
    let r = primgrasp_core::plan::plan(&scene, &Default::default()).unwrap();
    let arm = scene.workcell.arm.as_ref().unwrap();
    let mut checked = 0;
    for t in &r.trials {
        let Some(g) = &t.grasp else { continue };
        let Some(q) = &g.arm_joints else { continue };
        let palm = scene.workcell.object_pose * g.palm_pose;
        let held = arm.tool_pose(q) * mount;
        assert!((held.translation.vector - palm.translation.vector).norm() < 1e-6);
        assert!(held.rotation.angle_to(&palm.rotation) < 1e-6);
        checked += 1;
    }
    assert!(checked > 5, "only {checked} grasps reached");
}

#[test]
fn a_plan_over_the_candidate_limit_is_refused_with_an_estimate() {
    let scene = common::cylinder_scene(0.04, 0.10, "glass");
    let n = primgrasp_core::plan::candidates(&scene, &PlanOptions::default()).unwrap().len();
    let o = PlanOptions { threads: 2, max_candidates: n - 1, ..Default::default() };
    let e = plan(&scene, &o).unwrap_err().to_string();
    assert!(e.contains(&format!("the plan has {n} candidates, more than the limit of {}", n - 1)), "{e}");
    assert!(e.contains(" s on 2 threads and ") && e.contains(" MB of memory (estimate)") && e.contains(&format!("--max-candidates {n}")), "{e}");
    let o = PlanOptions { threads: 2, max_candidates: n, ..Default::default() };
    assert_eq!(plan(&scene, &o).unwrap().trials.len(), n);
}

#[test]
fn only_the_first_rejected_grasps_are_kept_whatever_the_threads() {
    // A frictionless object: many candidates past the start are rejected with a closing.
    let scene = common::cylinder_scene(0.04, 0.10, "frictionless");
    let full = plan(&scene, &PlanOptions { threads: 1, kept_rejected_grasps: usize::MAX, ..Default::default() }).unwrap();
    let with_grasp: Vec<usize> = (0..full.trials.len()).filter(|&i| full.trials[i].outcome != Outcome::Ok && full.trials[i].grasp.is_some()).collect();
    assert!(with_grasp.len() > 3, "{:?}", full.summary);
    for threads in [1, 3] {
        let r = plan(&scene, &PlanOptions { threads, kept_rejected_grasps: 3, ..Default::default() }).unwrap();
        for (i, (a, b)) in full.trials.iter().zip(&r.trials).enumerate() {
            assert_eq!((a.outcome, a.backoff_steps, a.approach_distance), (b.outcome, b.backoff_steps, b.approach_distance));
            let kept = a.outcome == Outcome::Ok || with_grasp[..3].contains(&i);
            assert_eq!(b.grasp.as_ref(), if kept { a.grasp.as_ref() } else { None }, "candidate {i}");
        }
        assert_eq!(r.ranking, full.ranking);
    }
}

#[test]
fn retries_offered_to_idle_threads_give_the_same_plan_for_any_thread_count() {
    // A box on which many candidates back off (so the retries run, in parallel when a pool
    // thread is idle): every trial is the same, bit for bit, for 1, 2 and 3 threads.
    let scene = common::box_scene([0.03, 0.05, 0.09], "glass");
    let run = |threads| plan(&scene, &PlanOptions { threads, ..Default::default() }).unwrap();
    let one = run(1);
    let retries: u32 = one.trials.iter().map(|t| t.backoff_steps).sum();
    assert!(retries >= 20, "only {retries} retries: the parallel retries are not exercised");
    for threads in [2, 3] {
        let r = run(threads);
        assert_eq!(r.ranking, one.ranking, "{threads} threads");
        for (a, b) in one.trials.iter().zip(&r.trials) {
            assert_eq!((a.outcome, a.backoff_steps), (b.outcome, b.backoff_steps), "{threads} threads");
            assert_eq!(a.grasp, b.grasp, "{threads} threads");
        }
    }
}
