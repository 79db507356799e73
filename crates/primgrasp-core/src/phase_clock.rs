//! Where a plan's time goes: a clock per phase of the grasp test (paper section 5), summed over
//! every trial of a plan.
//!
//! A plan given a [`PhaseClock`] (through [`crate::plan::PlanHooks::phases`]) times each call
//! of the test's phases and adds it to that phase's total. The totals are thread time summed
//! over the plan's threads (atomics, so parallel trials share one clock); on one thread they
//! add up to the plan's wall time less candidate generation, the world's query structures and
//! the ranking. Without a clock nothing is timed. A clock reads the time twice per call, some
//! five calls per closing: plans with and without it differ by 0 to 2 %, within the machine's
//! noise (bench/README.md, "Closing: the time per phase").

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// A phase of the grasp test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// The hand's collision checks: at the start and at every back-off step.
    StartCheck,
    /// The approach along the palm's +z (linear shape casts).
    Approach,
    /// Closing the fingers ([`crate::closing`]).
    Closing,
    /// The contacts of the closed hand ([`crate::contacts::find_contacts`]).
    Contacts,
    /// The grasp's quality (the measure on the object's contacts).
    Quality,
    /// The arm: a collision-free inverse-kinematics solution per palm pose, when there is an arm.
    Arm,
}

impl Phase {
    /// Every phase, in the test's order.
    pub const ALL: [Phase; 6] = [Self::StartCheck, Self::Approach, Self::Closing, Self::Contacts, Self::Quality, Self::Arm];

    /// A short snake_case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::StartCheck => "start_check",
            Self::Approach => "approach",
            Self::Closing => "closing",
            Self::Contacts => "contacts",
            Self::Quality => "quality",
            Self::Arm => "arm",
        }
    }
}

/// Time and calls per [`Phase`], summed over the trials that share it.
#[derive(Debug, Default)]
pub struct PhaseClock {
    nanos: [AtomicU64; 6],
    calls: [AtomicU64; 6],
}

impl PhaseClock {
    /// A clock at zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Runs `f`, adding its time to `phase`.
    pub fn time<T>(&self, phase: Phase, f: impl FnOnce() -> T) -> T {
        let t0 = Instant::now();
        let out = f();
        let k = phase as usize;
        self.nanos[k].fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
        self.calls[k].fetch_add(1, Ordering::Relaxed);
        out
    }

    /// The total time of `phase` so far.
    pub fn total(&self, phase: Phase) -> Duration {
        Duration::from_nanos(self.nanos[phase as usize].load(Ordering::Relaxed))
    }

    /// How many times `phase` was timed so far.
    pub fn calls(&self, phase: Phase) -> u64 {
        self.calls[phase as usize].load(Ordering::Relaxed)
    }
}

/// Runs `f` under `clock`'s `phase` when there is a clock, else just runs it.
#[inline]
pub fn timed<T>(clock: Option<&PhaseClock>, phase: Phase, f: impl FnOnce() -> T) -> T {
    match clock {
        Some(c) => c.time(phase, f),
        None => f(),
    }
}
