//! End-to-end planning on analytic objects.

mod common;

use std::sync::atomic::AtomicUsize;

use primgrasp_core::plan::{plan, PlanOptions};
use primgrasp_core::simulate::Outcome;

#[test]
fn cylinder_plan_finds_force_closure_grasps() {
    let scene = common::cylinder_scene(0.04, 0.10, "glass");
    let t = std::time::Instant::now();
    let r = plan(&scene, &PlanOptions { threads: 1, ..Default::default() }, &AtomicUsize::new(0)).unwrap();
    eprintln!("{:?} in {:?}", r.summary, t.elapsed());
    for &i in r.ranking.iter().take(5) {
        let g = r.trials[i].grasp.as_ref().unwrap();
        eprintln!("cand {i} {:?} q={:.4} contacts={} backoff={} stops={:?}", r.candidates[i].preshape, g.quality, g.contacts.len(), r.trials[i].backoff_steps, g.finger_stops);
    }
    assert!(r.summary.force_closure > 0);
    assert_eq!(r.summary.tested, r.candidates.len());
    let ok = r.summary.outcomes.iter().find(|(o, _)| *o == Outcome::Ok).unwrap().1;
    assert_eq!(ok, r.ranking.len());
}
