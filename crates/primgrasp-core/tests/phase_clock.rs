//! The phase clock of a plan (`PlanHooks::phases`): it counts every phase of every trial, its
//! times add up to no more than the plan's, and it does not change the plan.

mod common;

use primgrasp_core::phase_clock::{Phase, PhaseClock};
use primgrasp_core::plan::{plan, plan_with, PlanHooks, PlanOptions};
use primgrasp_core::simulate::Outcome;

#[test]
fn the_phase_clock_counts_every_phase_and_leaves_the_plan_unchanged() {
    // A box on which candidates back off, so every phase but the arm's runs.
    let scene = common::box_scene([0.03, 0.05, 0.09], "glass");
    let options = PlanOptions { threads: 1, ..Default::default() };
    let plain = plan(&scene, &options).unwrap();
    let clock = PhaseClock::new();
    let t0 = std::time::Instant::now();
    let timed = plan_with(&scene, &options, PlanHooks { phases: Some(&clock), ..Default::default() }).unwrap();
    let wall = t0.elapsed();

    assert_eq!(timed.ranking, plain.ranking);
    for (a, b) in plain.trials.iter().zip(&timed.trials) {
        assert_eq!((a.outcome, a.backoff_steps), (b.outcome, b.backoff_steps));
        assert_eq!(a.grasp, b.grasp);
    }

    // Every candidate is checked at its start; those that do not collide approach, and close
    // at least once, and once more per back-off step of an accepted grasp.
    let n = timed.trials.len() as u64;
    let started = timed.trials.iter().filter(|t| t.outcome != Outcome::StartCollision).count() as u64;
    let accepted_retries: u64 = timed.trials.iter().filter(|t| t.outcome == Outcome::Ok).map(|t| t.backoff_steps as u64).sum();
    assert!(started > 0, "no candidate passes the start check");
    assert!(accepted_retries > 0, "no accepted grasp backed off");
    assert!(clock.calls(Phase::StartCheck) >= n);
    assert!(clock.calls(Phase::Approach) >= started);
    let closings = clock.calls(Phase::Closing);
    assert!(closings >= started + accepted_retries, "{closings} closings for {started} started trials and {accepted_retries} accepted retries");
    // Every closing is followed by its contacts, and a closing with contacts on the object by
    // its quality.
    assert_eq!(clock.calls(Phase::Contacts), closings);
    assert!(clock.calls(Phase::Quality) >= timed.summary.force_closure as u64 && clock.calls(Phase::Quality) <= closings);
    assert_eq!(clock.calls(Phase::Arm), 0, "an isolated object has no arm");

    // On one thread the phases do not overlap, so their sum is at most the plan's wall time.
    let sum: std::time::Duration = Phase::ALL.iter().map(|&p| clock.total(p)).sum();
    assert!(sum <= wall, "phases {sum:?} against the plan's {wall:?}");
    assert!(clock.total(Phase::Closing) > std::time::Duration::ZERO);
}
