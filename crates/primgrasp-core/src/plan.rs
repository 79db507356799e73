//! The planner: generate candidates from the object's primitives, test each on the real mesh in
//! parallel, and rank the force-closure grasps (the whole system of the paper).
//!
//! The [`Scene`] is never mutated while a plan runs and each candidate owns its state, so the
//! parallel loop needs no locks; results are collected in candidate order, and the ranking breaks
//! quality ties by candidate index, so a plan gives the same answer with 1 thread or 16.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use crate::collision::BodyKind;
use crate::hand::{HandModel, LinkId};
use crate::material::{FrictionTable, UnknownMaterialPair};
use crate::object::GraspObject;
use crate::phase_clock::PhaseClock;
use crate::primitives::rules::{generate_all_with, START_DISTANCE};
use crate::primitives::Conventions;
use crate::primitives::sampling::{Density, SamplingError, SamplingParams};
use crate::primitives::Candidate;
use crate::quality::{QualityMeasure, TangentRule, WrenchParams};
use crate::simulate::{Outcome, SimSettings, TrialContext, TrialResult};
use crate::sized_preshape::{SizedPreshapeMode, DEFAULT_MARGIN};
use crate::workcell::Workcell;

/// Everything a plan reads: fixed during the plan.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The hand model.
    pub hand: HandModel,
    /// The object (its frame is the plan frame).
    pub object: GraspObject,
    /// Friction coefficients by material pair.
    pub friction: FrictionTable,
    /// Obstacles, the object's world pose and the arm (default: the isolated object).
    pub workcell: Workcell,
}

impl Scene {
    /// An isolated object: no obstacle, no arm.
    pub fn isolated(hand: HandModel, object: GraspObject, friction: FrictionTable) -> Self {
        Self { hand, object, friction, workcell: Workcell::default() }
    }
}

/// Options of a plan.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOptions {
    /// Sampling density for the automatic sampling parameters.
    pub density: Density,
    /// The candidate generator's conventions (default: the paper's); GraspIt's also orient the
    /// friction pyramids as GraspIt does ([`TangentRule::Graspit`]).
    pub conventions: Conventions,
    /// Per-primitive sampling parameters replacing the automatic ones (same length as the
    /// primitives, or empty).
    pub sampling_overrides: Vec<Option<SamplingParams>>,
    /// Worker threads (0: rayon's default, one per core).
    pub threads: usize,
    /// Friction pyramid edges per contact.
    pub friction_edges: usize,
    /// The measure candidates are scored and ranked by (default: the paper's L1 epsilon).
    pub measure: QualityMeasure,
    /// Grasp test settings. `max_approach` is replaced by the start distance plus the object's
    /// bounding diameter when it is not finite.
    pub sim: SimSettings,
    /// The most candidates a plan tests ([`DEFAULT_MAX_CANDIDATES`]); a plan with more is
    /// refused before it starts, with [`PlanError::TooMuchWork`] giving the estimate.
    pub max_candidates: usize,
    /// The rejected candidates (in candidate order) that keep their full grasp for inspection
    /// ([`KEPT_REJECTED_GRASPS`]); later rejected ones keep outcome, start and back-off only.
    pub kept_rejected_grasps: usize,
    /// When a candidate whose open hand fails is tried again from a preshape closed to its
    /// primitive's size ([`crate::sized_preshape`]; default [`SizedPreshapeMode::Auto`]: in
    /// scenes with obstacles).
    pub sized_preshape: SizedPreshapeMode,
    /// The margin (m) of a size-aware preshape over the primitive's width
    /// ([`crate::sized_preshape::DEFAULT_MARGIN`], 15 mm).
    pub sized_margin: f64,
}

/// The default of [`PlanOptions::max_candidates`]. Default-density plans of the built-in
/// objects have 52 to 128 candidates (fine density: 360 to 1232), so they pass easily; 10 000
/// candidates take at most about 100 CPU seconds and 0.5 GB (the constants below).
pub const DEFAULT_MAX_CANDIDATES: usize = 10_000;

/// The default of [`PlanOptions::kept_rejected_grasps`].
pub const KEPT_REJECTED_GRASPS: usize = 1000;

// How the constants of the estimate were measured: `scripts/measure_plan_cost.py` (peak RSS
// and CPU time from `getrusage`, each size in a fresh process) on a 2-core x86-64 machine, a
// can-sized cylinder (radius 3 cm, height 12 cm, metal) sampled `planes: 1, divisions: 5000,
// rotations: 1, flips: 2`: 20 002 candidates that all start clear and close the hand (the slow
// kind). All of them force closure: 106 s of planning on 2 threads (at most 10.6 ms of CPU
// per candidate), 1057 MiB peak, a 317 MB results file (before the rejected grasps were
// dropped; they are kept for force closure). The same candidates beside the mesh (`--offset
// 0.3`, all rejected, no contact): 5.56 ms of CPU per candidate; 185 MiB peak and 11.4 MB of
// results with 1000 full grasps kept (422 MiB and 74 MB when every rejected grasp was kept).

/// CPU seconds to test one candidate, an upper-end figure for the estimate of
/// [`PlanError::TooMuchWork`] (see the measurement above); the built-in objects' plans cost
/// less per candidate because many start in collision.
pub const SECONDS_PER_CANDIDATE: f64 = 0.01;

/// Bytes of memory per candidate without a full grasp (outcome, start, back-off), for the
/// estimate (see the measurement above).
pub const BYTES_PER_CANDIDATE: f64 = 2_000.0;
/// Bytes of memory per full grasp (contacts, link poses; Python objects, the results file's
/// text while it is written): (1057 - 126) MiB over 20 002 grasps (126 MiB: the interpreter with primgrasp loaded), rounded up.
pub const BYTES_PER_GRASP: f64 = 50_000.0;

/// Candidates tested per parallel batch: after each batch the rejected candidates beyond
/// [`PlanOptions::kept_rejected_grasps`] drop their grasp, so memory stays flat in the number
/// of candidates.
const BATCH: usize = 4096;

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            density: Density::Default,
            conventions: Conventions::Paper,
            sampling_overrides: Vec::new(),
            threads: 0,
            friction_edges: 8,
            measure: QualityMeasure::EpsilonL1,
            sim: SimSettings { max_approach: f64::INFINITY, ..SimSettings::default() },
            max_candidates: DEFAULT_MAX_CANDIDATES,
            kept_rejected_grasps: KEPT_REJECTED_GRASPS,
            sized_preshape: SizedPreshapeMode::Auto,
            sized_margin: DEFAULT_MARGIN,
        }
    }
}

/// Why a plan could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// Bad sampling parameters.
    #[error(transparent)]
    Sampling(#[from] SamplingError),
    /// A material pair missing from the friction table.
    #[error(transparent)]
    Material(#[from] UnknownMaterialPair),
    /// An option outside the values it accepts.
    #[error("invalid option {option}: expected {expected}, got {got}")]
    BadOption {
        /// The option's name (as in [`PlanOptions`]).
        option: &'static str,
        /// What it accepts.
        expected: String,
        /// What it was given.
        got: String,
    },
    /// The worker threads could not be started.
    #[error("invalid option threads: {reason}")]
    ThreadPool {
        /// The operating system's reason.
        reason: String,
    },
    /// The plan was cancelled before every candidate was tested ([`PlanHooks::cancel`]).
    #[error("the plan was cancelled")]
    Cancelled,
    /// More candidates than [`PlanOptions::max_candidates`].
    #[error(
        "the plan has {candidates} candidates, more than the limit of {limit}: it would take \
         up to about {seconds:.0} s on {threads} threads and {megabytes:.0} MB of memory \
         (estimate); lower the sampling (density or the sampling block) or raise the limit \
         with --max-candidates {candidates} (primgrasp plan) or max_candidates={candidates} \
         (pg.plan)"
    )]
    TooMuchWork {
        /// Candidates of the plan.
        candidates: usize,
        /// The limit.
        limit: usize,
        /// Estimated wall time (s).
        seconds: f64,
        /// Threads the estimate assumes.
        threads: usize,
        /// Estimated memory (MB).
        megabytes: f64,
    },
}

/// The estimate of [`PlanError::TooMuchWork`]: (wall seconds, megabytes of memory) of testing
/// `n` candidates on `threads` threads, an upper bound (every candidate counted as the slow
/// kind and as force closure, which keeps its full grasp).
pub fn estimate(n: usize, threads: usize) -> (f64, f64) {
    let seconds = n as f64 * SECONDS_PER_CANDIDATE / threads.max(1) as f64;
    let bytes = n as f64 * (BYTES_PER_CANDIDATE + BYTES_PER_GRASP);
    (seconds, bytes / 1e6)
}

/// Counts of a plan, like the paper's Table 1.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSummary {
    /// Candidates tested.
    pub tested: usize,
    /// Force-closure grasps found.
    pub force_closure: usize,
    /// Wall time of generation and testing (s).
    pub seconds: f64,
    /// Count per outcome, in [`Outcome::ALL`] order.
    pub outcomes: Vec<(Outcome, usize)>,
    /// Whether size-aware preshapes were tried ([`PlanOptions::sized_preshape`] for this scene).
    pub sized_tried: bool,
    /// Force-closure grasps found from a size-aware preshape after the open hand failed.
    pub sized_rescued: usize,
}

/// The result of a plan.
#[derive(Clone, Debug)]
pub struct PlanResult {
    /// Every candidate, in generation order.
    pub candidates: Vec<Candidate>,
    /// The test result of each candidate (same order).
    pub trials: Vec<TrialResult>,
    /// Indices of the force-closure candidates, best quality first (ties: lower index first).
    pub ranking: Vec<usize>,
    /// Counts and time.
    pub summary: PlanSummary,
}

/// The friction coefficient of every (link, body) pair, looked up once per plan.
fn friction_lookup(scene: &Scene) -> Result<Vec<(LinkId, BodyKind, f64)>, UnknownMaterialPair> {
    let mut bodies = vec![(BodyKind::Object, scene.object.material.as_str())];
    bodies.extend(scene.workcell.obstacles.iter().enumerate().map(|(i, o)| (BodyKind::Obstacle(i), o.material.as_str())));
    let mut out = Vec::new();
    for (i, link) in scene.hand.links.iter().enumerate() {
        for &(body, material) in &bodies {
            out.push((LinkId(i), body, scene.friction.get(&link.material, material)?));
        }
    }
    Ok(out)
}

/// Generate the candidates of `scene` for `options` (paper section 4).
pub fn candidates(scene: &Scene, options: &PlanOptions) -> Result<Vec<Candidate>, PlanError> {
    let n = scene.object.primitives.len();
    if !options.sampling_overrides.is_empty() && options.sampling_overrides.len() != n {
        return Err(PlanError::BadOption {
            option: "sampling_overrides",
            expected: format!("{n} entries (one per primitive) or none"),
            got: options.sampling_overrides.len().to_string(),
        });
    }
    let overrides = if options.sampling_overrides.is_empty() { vec![None; n] } else { options.sampling_overrides.clone() };
    let mut out = generate_all_with(&scene.object.primitives, options.density, &overrides, options.conventions)?;
    // A hand whose profile asks for another start distance starts that far from the surface,
    // on the same approach line.
    if let Some(standoff) = scene.hand.standoff {
        for c in &mut out {
            c.position += c.approach.into_inner() * (START_DISTANCE - standoff);
        }
    }
    Ok(out)
}

/// What a running plan reports and obeys, both optional: a progress callback and a cancel flag.
#[derive(Clone, Copy, Default)]
pub struct PlanHooks<'a> {
    /// Called after each tested candidate with the number tested so far (from the worker
    /// threads, so it must be cheap and thread-safe: a progress bar's counter, for example).
    pub progress: Option<&'a (dyn Fn(usize) + Sync)>,
    /// Once set (from another thread: a Ctrl-C, a failed progress callback), no new candidate
    /// starts and the plan returns [`PlanError::Cancelled`]. Candidates already running finish,
    /// so the plan stops within about one candidate's time per thread.
    pub cancel: Option<&'a AtomicBool>,
    /// When given, every trial adds the time of each of its phases to it (the profile of
    /// bench/README.md; `examples/profile_phases.rs`).
    pub phases: Option<&'a PhaseClock>,
}

impl std::fmt::Debug for PlanHooks<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlanHooks").field("progress", &self.progress.is_some()).field("cancel", &self.cancel).field("phases", &self.phases.is_some()).finish()
    }
}

/// Plan grasps of `scene`: generate, test every candidate in parallel, rank.
pub fn plan(scene: &Scene, options: &PlanOptions) -> Result<PlanResult, PlanError> {
    plan_with(scene, options, PlanHooks::default())
}

/// The most worker threads a plan accepts (`threads = 0` means one per core).
pub const MAX_THREADS: usize = 1024;

/// The largest [`PlanOptions::sized_margin`] a plan accepts (m): wider than any hand opens.
pub const MAX_SIZED_MARGIN: f64 = 1.0;

/// [`plan`] with a progress callback and a cancel flag ([`PlanHooks`]).
pub fn plan_with(scene: &Scene, options: &PlanOptions, hooks: PlanHooks<'_>) -> Result<PlanResult, PlanError> {
    let t0 = Instant::now();
    if options.threads > MAX_THREADS {
        return Err(PlanError::BadOption { option: "threads", expected: format!("0 (one per core) to {MAX_THREADS}"), got: options.threads.to_string() });
    }
    let edges = WrenchParams::MIN_EDGES..=WrenchParams::MAX_EDGES;
    if !edges.contains(&options.friction_edges) {
        return Err(PlanError::BadOption {
            option: "friction_edges",
            expected: format!("{} to {}", edges.start(), edges.end()),
            got: options.friction_edges.to_string(),
        });
    }
    if !(options.sized_margin.is_finite() && (0.0..=MAX_SIZED_MARGIN).contains(&options.sized_margin)) {
        return Err(PlanError::BadOption { option: "sized_margin", expected: format!("0 to {MAX_SIZED_MARGIN} m"), got: options.sized_margin.to_string() });
    }
    let candidates = candidates(scene, options)?;
    if candidates.len() > options.max_candidates {
        let threads = if options.threads == 0 { rayon::current_num_threads() } else { options.threads };
        let (seconds, megabytes) = estimate(candidates.len(), threads);
        return Err(PlanError::TooMuchWork { candidates: candidates.len(), limit: options.max_candidates, seconds, threads, megabytes });
    }
    let frictions = friction_lookup(scene)?;
    let friction = move |link: LinkId, body: BodyKind| -> f64 {
        frictions.iter().find(|(id, b, _)| *id == link && *b == body).map_or(0.0, |(_, _, mu)| *mu)
    };
    let world = scene.workcell.world(&scene.object);
    // The arm carries the hand's palm frame at the profile's mount on its tool frame.
    let mount_inv = scene.hand.mount.map(|m| m.inverse());
    let world_ref = &world;
    let reach = move |palm: &crate::math::Pose| match mount_inv {
        Some(m) => scene.workcell.reach(world_ref, &(palm * m)),
        None => scene.workcell.reach(world_ref, palm),
    };
    let mut sim = options.sim;
    if !sim.max_approach.is_finite() {
        sim.max_approach = START_DISTANCE + 2.0 * scene.object.bounding_radius();
    }
    let mut ctx = TrialContext::new(
        &scene.hand,
        &world,
        &friction,
        WrenchParams::new(scene.object.cog, scene.object.max_radius()).with_edges(options.friction_edges).with_tangents(
            match options.conventions {
                Conventions::Paper => TangentRule::Basis,
                Conventions::Graspit => TangentRule::Graspit,
            },
        ),
        options.measure,
        sim,
        if scene.workcell.arm.is_some() { Some(&reach) } else { None },
    );
    ctx.phases = hooks.phases;
    let sized = options.sized_preshape.applies(scene.workcell.obstacles.len());
    let tested = AtomicUsize::new(0);
    let run = |c: &Candidate| {
        if hooks.cancel.is_some_and(|f| f.load(Ordering::Relaxed)) {
            return None;
        }
        let start = c.hand_pose();
        // A failed candidate is tried again with the fingers closed onto its primitive's outline.
        let r = ctx.run_sized(&start, c.preshape, sized.then(|| (&scene.object.primitives[c.primitive], options.sized_margin)));
        let n = tested.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(progress) = hooks.progress {
            progress(n);
        }
        Some(r)
    };
    let pool = if options.threads == 1 {
        None
    } else {
        Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(options.threads)
                .build()
                .map_err(|e| PlanError::ThreadPool { reason: e.to_string() })?,
        )
    };
    let mut trials: Vec<TrialResult> = Vec::with_capacity(candidates.len());
    let mut kept = 0;
    for batch in candidates.chunks(BATCH) {
        let done: Option<Vec<TrialResult>> = match &pool {
            None => batch.iter().map(run).collect(),
            // One candidate per job: rayon's default splits a plan's few dozen candidates into
            // runs that a thread folds alone, and the last run held up the end (bench/README.md,
            // "Two threads").
            Some(pool) => pool.install(|| batch.par_iter().with_max_len(1).map(run).collect()),
        };
        for mut t in done.ok_or(PlanError::Cancelled)? {
            if t.outcome != Outcome::Ok && t.grasp.is_some() {
                if kept < options.kept_rejected_grasps {
                    kept += 1;
                } else {
                    t.grasp = None;
                }
            }
            trials.push(t);
        }
    }
    let mut ranking: Vec<usize> = (0..trials.len()).filter(|&i| trials[i].outcome == Outcome::Ok).collect();
    let q = |i: usize| trials[i].grasp.as_ref().map_or(0.0, |g| g.quality);
    ranking.sort_by(|&a, &b| q(b).total_cmp(&q(a)).then(a.cmp(&b)));
    let outcomes = Outcome::ALL.iter().map(|&o| (o, trials.iter().filter(|t| t.outcome == o).count())).collect();
    let sized_rescued = trials.iter().filter(|t| t.outcome == Outcome::Ok && t.preshape_aperture.is_some()).count();
    let summary = PlanSummary { tested: trials.len(), force_closure: ranking.len(), seconds: t0.elapsed().as_secs_f64(), outcomes, sized_tried: sized, sized_rescued };
    Ok(PlanResult { candidates, trials, ranking, summary })
}
