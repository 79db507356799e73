//! The Ferrari-Canny epsilon quality, computed exactly without building the full 6D convex
//! hull, for an explicit wrench set (the L1 grasp wrench space, [`epsilon_l1`]) or for any
//! polytope given by a support function ([`epsilon_support`], used for the L-infinity grasp
//! wrench space in [`super::linf`]).
//!
//! # Definition
//!
//! Let `H` be a convex polytope in R^6: `H = conv(W)` for the pyramid-edge wrenches
//! `W = {w_1 .. w_N}` of a grasp (see [`super::wrench`]), or any polytope with support function
//! `h(u) = max over x in H of u . x`. The grasp has force closure when the origin lies strictly
//! inside `H`; then
//!
//! ```text
//!     epsilon = dist(0, boundary of H) = min over facets F of H of d_F = min over unit u of h(u),
//! ```
//!
//! where facet `F` lies in the hyperplane `{x : n_F . x = d_F}` with outward unit normal `n_F`.
//! Without force closure `epsilon = 0` (GraspIt reports -1).
//!
//! # Algorithm: an expanding inner polytope (beneath-beyond restricted to support points)
//!
//! 1. **Initial simplex.** Seven affinely independent points of `H`. For an explicit set they
//!    are chosen greedily: the wrench farthest from the mean, then repeatedly the one farthest
//!    from the affine hull of those chosen so far (Gram-Schmidt with pivoting on the residual).
//!    For a support function, the first is a support point, and each next one is the support
//!    point in `+u` or `-u` farther from the affine hull, `u` a unit vector orthogonal to it (a
//!    full-dimensional set has positive width along every such `u`). If at some step no point
//!    is farther than the rank tolerance, `H` lies (numerically) in a hyperplane, has no
//!    interior and the result is 0; the hyperplane normal, oriented so that no point has a
//!    positive component along it, is reported as the separating direction.
//! 2. **Inner polytope.** `P` is a simplicial polytope whose vertices are points of `H` (input
//!    wrenches or support points), kept as facets (6 vertex indices, outward unit normal `n`,
//!    offset `d`, so that `n . x <= d` on `P`) with their adjacency (the crate-private `hull`
//!    module, `quality/hull.rs`). Normals are oriented with a fixed interior point, the centroid
//!    of the initial simplex, which stays inside `P` because `P` only grows. A binary heap keyed
//!    by offset gives the nearest facet.
//! 3. **Loop.** Take the facet `F` of `P` with the smallest `d` (negative while the origin is
//!    still outside `P`) and find a support point `w*` of `H` in direction `n_F`: for an
//!    explicit set the wrench maximising `n_F . w` among those that are not yet vertices of `P`,
//!    for a support function `w* = argmax h(n_F)`.
//!    * If `n_F . w* - d_F <= tol`, the plane of `F` supports all of `H`: return `d_F` with `n_F`
//!      as the weakest direction, or 0 if `d_F <= tol_fc` (the origin is on or outside the
//!      boundary: no force closure) with `n_F` as the separating direction.
//!    * Otherwise `w*` lies beyond `F`: add it to `P` (beneath-beyond step). The facets that see
//!      `w*` are found by a breadth-first search from `F` over the adjacency; the ridges between
//!      a visible and a kept facet form the horizon; each horizon ridge together with `w*` forms
//!      a new facet, whose normal is a positive combination of the two normals at its ridge (see
//!      `quality/hull.rs` for the visibility rule, this construction, its accuracy check and
//!      the global fallback for near-degenerate input).
//! 4. **Certificate.** When the loop stops, the plane of `F` is checked once more against every
//!    point, the vertices of `P` included (`O(N)`; for a support function the support point
//!    already is the maximum over all of `H`). See "Robustness" for what happens if it fails.
//!
//! # Why the answer is exact
//!
//! Suppose the loop stops at facet `F` with `d_F > 0`.
//! * *Upper bound.* The plane `n_F . x = d_F` has all of `H` on its inner side (every wrench
//!   passed the certificate of step 4), so `H ⊆ {n_F . x <= d_F}` and `dist(0, ∂H) <= d_F`.
//! * *Lower bound.* `P ⊆ H` (its vertices are points of `H`), the origin is inside `P` because
//!   every facet has `d >= d_F > 0`, and `dist(0, ∂P) = min_F d_F` for a convex polytope. Hence
//!   `dist(0, ∂H) >= dist(0, ∂P) = d_F`. (More directly: the ray from the origin towards the
//!   nearest point of `∂H` leaves `P` through some facet, whose plane then passes within that
//!   distance of the origin; this argument only needs the facets to pass through their own
//!   vertices and to close up around the origin, which the horizon construction guarantees.)
//!
//! So `epsilon = d_F`: the nearest facet of `P` *is* the nearest facet of `H`, found without
//! computing the other facets of `H`. If instead the loop stops with `d_F <= tol_fc`, the
//! supporting plane separates the origin from the interior of `H` (or touches it), which is
//! exactly the absence of force closure. The force-closure test [`is_force_closure`] runs the
//! same loop but stops as soon as the nearest facet of `P` has `d > tol_fc`: then the origin is
//! strictly inside `P ⊆ H`, and otherwise the loop ends with the certificate above.
//!
//! # Why it terminates
//!
//! Every expansion turns a point that is not yet a vertex of `P` into one: for an explicit set
//! the support search skips vertices, and a support point beyond a facet of `P` is not on or
//! beneath it, so it is not a vertex either (a support function returning a vertex of `P` again
//! ends the search, uncertified). Support points come from a finite set: the `N` wrenches, or
//! for a support function the candidates it can return (the vertices of `H`, or for
//! [`MinkowskiSum`](super::linf::MinkowskiSum) the sums of one vertex per summand). So there are
//! at most `N - 7` expansions for an explicit set; once all wrenches are vertices the support
//! test passes trivially. Each expansion costs `O(N)` for the support point plus
//! `O(visible + new facets)`.
//!
//! # Robustness
//!
//! Floating-point beneath-beyond fails in one known way: points nearly coplanar with facets at
//! about the scale of the visibility tolerance can make visibility decisions that exact
//! arithmetic would not, and bend the surface so that a vertex of `P` ends up beyond a facet.
//! The certificate of step 4 detects exactly this (it is also what the upper bound needs), and
//! then the search is run again, from the same initial simplex:
//!
//! 1. with the visibility tolerance at the support tolerance (`1e-11 s`), the normal case;
//! 2. with a visibility tolerance 1000 times smaller, which moves the sensitive band of
//!    near-coplanarity away from where the input has it;
//! 3. (explicit sets only) on the input moved by a deterministic pseudo-random perturbation of
//!    at most `1e-12 s` per coordinate, which leaves no exact or near-exact coplanarity at that
//!    scale; the result is then exact for the perturbed set, within about `1e-12 s` of the
//!    input's.
//!
//! The first certified attempt is returned (the last one if none is). On grasp, random and
//! lattice sets the first attempt is certified; lattice sets moved by `1e-10` to `1e-12` need the
//! second one in a few percent of cases (see the `quality_epsilon` tests and
//! `tests/test_quality_qhull.py`, which compare such sets with qhull).
//!
//! # Numerics
//!
//! All tolerances are relative to the scale `s` of the set (`max_i |w_i|`, or the bound of
//! [`SupportMap::radius`]) and live in [`Tolerances`]; the points are first divided by a power
//! of two near `max |w_ij|` (exact), so any units work. Facet planes either combine the two
//! normals at the horizon ridge and are verified against all six vertices, or come from
//! pivoted (backward-stable) elimination, so every plane passes through its six vertices to
//! rounding accuracy even for badly shaped facets, which is all the exactness argument needs.
//! Points are added only when they lie beyond a facet by more than the support tolerance, so
//! every new facet has a height of at least that tolerance above its horizon ridge; exactly
//! coplanar points (common in grasp wrench sets) are therefore never split into degenerate
//! slivers. The computation is deterministic: no randomness (the hash table only pairs exact
//! keys, the perturbation of attempt 3 is a fixed sequence), first index on ties.
//!
//! Results agree with an exhaustive facet enumeration and with qhull to about `1e-12` relative
//! on random, lattice and grasp sets (see the `quality_epsilon` tests and
//! `tests/test_quality_qhull.py`). The reported epsilon may differ from the true one by up to
//! the support tolerance in near-degenerate configurations (a wrench within `support * s` of the
//! nearest facet's plane).

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::atomic::{AtomicBool, Ordering};

use super::hull::{complement, dot, initial_simplex, norm, sub, Hull, Start, V6};
use super::wrench::Wrench;
use super::Cancelled;
use nalgebra::Vector6;

/// A cancel flag that is never set: the plain (non-cancellable) functions pass it.
pub(crate) static NEVER: AtomicBool = AtomicBool::new(false);

/// Numerical tolerances of [`epsilon_l1_with`], **relative** to the wrench-set scale
/// `s = max_i |w_i|` (they are multiplied by `s` before use).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Affine-rank test of the initial simplex: if no wrench is farther than `rank * s` from the
    /// affine hull of the wrenches picked so far, the set is treated as lower-dimensional
    /// (no interior, epsilon 0).
    pub rank: f64,
    /// Support / visibility test: a wrench is beyond a facet when it exceeds the facet plane by
    /// more than `support * s`; the loop stops when the support wrench does not.
    pub support: f64,
    /// Force-closure threshold: a supporting facet at distance `d <= force_closure * s` from the
    /// origin means the origin is not strictly inside (epsilon 0).
    pub force_closure: f64,
}

impl Tolerances {
    /// The default relative tolerances.
    pub const DEFAULT: Tolerances = Tolerances {
        rank: 1e-10,
        support: 1e-11,
        force_closure: 1e-10,
    };
}

impl Default for Tolerances {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Result of [`epsilon_l1`] and [`epsilon_support`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpsilonResult {
    /// The Ferrari-Canny epsilon: distance from the origin to the nearest facet of the convex
    /// hull of the wrenches; 0 without force closure.
    pub epsilon: f64,
    /// With force closure, the outward unit normal `n` of the nearest facet: the wrench
    /// direction the grasp is weakest in (the largest wrench it can apply along `n` with unit
    /// total normal force is `epsilon`, and every input wrench satisfies `n . w <= epsilon` up to
    /// the tolerance); the hardest disturbance to resist is along `-n`. `None` without force
    /// closure.
    pub weakest_direction: Option<Vector6<f64>>,
    /// Without force closure, a unit direction `u` with `u . w <= 0` (up to the tolerance) for
    /// every wrench: the grasp cannot apply any wrench with a positive component along `u`, so a
    /// disturbance along `-u` cannot be resisted at all. `None` with force closure, and for
    /// empty, all-zero or non-finite input.
    pub separating_direction: Option<Vector6<f64>>,
    /// Number of points that became vertices of the inner polytope (7 for the initial simplex
    /// plus one per expansion; 0 if no simplex was built). A measure of the work done.
    pub vertices_used: usize,
}

impl EpsilonResult {
    /// Whether the grasp has force closure (`epsilon > 0`).
    pub fn is_force_closure(&self) -> bool {
        self.epsilon > 0.0
    }

    fn zero(dir: Option<Vector6<f64>>, vertices_used: usize) -> Self {
        Self {
            epsilon: 0.0,
            weakest_direction: None,
            separating_direction: dir,
            vertices_used,
        }
    }
}

/// Ferrari-Canny epsilon of the L1 grasp wrench space `conv(wrenches)`, with the default
/// [`Tolerances`]. See the module documentation for the algorithm and its exactness.
///
/// Non-finite input, no wrenches, fewer than 7 or all-zero wrenches give epsilon 0.
///
/// # Panics
///
/// If there are `2^25` (about 33 million) wrenches or more.
pub fn epsilon_l1(wrenches: &[Wrench]) -> EpsilonResult {
    epsilon_l1_with(wrenches, &Tolerances::DEFAULT)
}

/// [`epsilon_l1`] with explicit relative tolerances (same panics).
pub fn epsilon_l1_with(wrenches: &[Wrench], tol: &Tolerances) -> EpsilonResult {
    solve_points(wrenches, tol, false)
}

/// [`epsilon_l1`] that stops with [`Cancelled`] soon after `cancel` is set (from another
/// thread; it is checked before every expansion of the inner polytope, i.e. at least once per
/// scan of the wrenches). When not cancelled the result is bit-identical to [`epsilon_l1`]'s.
/// Same panics as [`epsilon_l1`].
pub fn epsilon_l1_cancellable(
    wrenches: &[Wrench],
    cancel: &AtomicBool,
) -> Result<EpsilonResult, Cancelled> {
    solve_points_via(wrenches, &Tolerances::DEFAULT, false, true, cancel)
}

/// [`is_force_closure`] that stops with [`Cancelled`] soon after `cancel` is set (as
/// [`epsilon_l1_cancellable`]).
pub fn is_force_closure_cancellable(
    wrenches: &[Wrench],
    cancel: &AtomicBool,
) -> Result<bool, Cancelled> {
    Ok(solve_points_via(wrenches, &Tolerances::DEFAULT, true, true, cancel)?.epsilon > 0.0)
}

/// Whether the origin lies strictly inside the convex hull of the wrenches (force closure).
///
/// Same search as [`epsilon_l1`], but it stops as soon as the inner polytope contains the
/// origin with margin, which is usually much earlier. Same panics as [`epsilon_l1`].
pub fn is_force_closure(wrenches: &[Wrench]) -> bool {
    solve_points(wrenches, &Tolerances::DEFAULT, true).epsilon > 0.0
}

/// A convex polytope in wrench space given by its support function, for [`epsilon_support`].
///
/// The polytope must have finitely many vertices, and [`support_point`](Self::support_point)
/// must return a point of a fixed finite set (such as the vertices) that maximises `u . x` over
/// the polytope; this guarantees termination (see the module documentation).
pub trait SupportMap {
    /// A point `x` of the polytope maximising `u . x` (`u` is a unit vector), from a fixed finite
    /// set of candidates (a vertex, ideally).
    fn support_point(&self, u: &Wrench) -> Wrench;
    /// An upper bound on `|x|` over the polytope, of the order of the largest one: the scale
    /// that the relative [`Tolerances`] are multiplied by.
    fn radius(&self) -> f64;
}

/// Epsilon (distance from the origin to the nearest facet, 0 unless the origin is strictly
/// inside) of a polytope given by its support function, by the same exact expanding search as
/// [`epsilon_l1`] with support queries instead of a scan of explicit points.
///
/// A non-finite or zero radius, or non-finite support points, give epsilon 0. The search adds at
/// most `2^25 - 8` support points and then stops with the nearest facet found so far (a lower
/// bound); this only matters for polytopes with tens of millions of vertices near the origin.
pub fn epsilon_support<S: SupportMap + ?Sized>(set: &S, tol: &Tolerances) -> EpsilonResult {
    let r = set.radius();
    if !(r.is_finite() && r > 0.0) {
        return EpsilonResult::zero(None, 0);
    }
    let unit = unit_of(r);
    let mut src = OracleSource {
        set,
        unit,
        pts_finite: true,
    };
    let scale = r / unit;
    let rank_tol = tol.rank * scale;
    let mut pts = Vec::with_capacity(64);
    let simplex = match src.initial_simplex(&mut pts, rank_tol) {
        Some(Start::Flat(u)) => return EpsilonResult::zero(Some(to_vector(&u)), 0),
        Some(Start::Simplex(s)) => s,
        None => return EpsilonResult::zero(None, 0),
    };
    let (sup_tol, fc_tol) = (tol.support * scale, tol.force_closure * scale);
    let start = pts;
    let mut r = EpsilonResult::zero(None, 0);
    for vis in &VISIBILITY[..2] {
        let hull = Hull::new(start.clone(), simplex, vis * sup_tol, scale);
        let out = search(&mut src, hull, unit, sup_tol, fc_tol, false, &NEVER);
        r = out.result;
        if out.certified || !src.pts_finite {
            break;
        }
    }
    if src.pts_finite {
        r
    } else {
        EpsilonResult::zero(None, r.vertices_used)
    }
}

fn to_vector(a: &V6) -> Vector6<f64> {
    Vector6::from_column_slice(a)
}

/// A power of two near `x > 0` (dividing by it is exact and brings `x` to O(1)).
fn unit_of(x: f64) -> f64 {
    2.0_f64.powi((x.log2().floor() as i32).clamp(-1000, 1000))
}

/// Where the search gets its support points from.
trait Source {
    type Cand: Copy;
    /// Support value and point in direction `u` (among the points that are not vertices yet,
    /// where the source can tell); `None` if there is none left.
    fn support(&mut self, u: &V6) -> Option<(f64, Self::Cand)>;
    /// Makes a candidate a vertex: its index in `pts` (`None` if it already is one).
    fn commit(&mut self, c: Self::Cand, pts: &mut Vec<V6>) -> Option<u32>;
}

/// An explicit point set: the points live in the hull's `pts` from the start; the non-vertices
/// are kept in a structure-of-arrays layout (vectorisable support scan) and removed as they
/// become vertices.
struct PointSource {
    xs: [Vec<f64>; 6],
    ids: Vec<u32>,
    pos: Vec<u32>,
    active: usize,
}

impl PointSource {
    fn new(pts: &[V6], vertices: &[u32]) -> Self {
        let n = pts.len();
        let mut s = PointSource {
            xs: std::array::from_fn(|k| pts.iter().map(|p| p[k]).collect()),
            ids: (0..n as u32).collect(),
            pos: (0..n as u32).collect(),
            active: n,
        };
        for &v in vertices {
            s.remove(v);
        }
        s
    }

    fn remove(&mut self, id: u32) {
        let p = self.pos[id as usize] as usize;
        let last = self.active - 1;
        for x in self.xs.iter_mut() {
            x.swap(p, last);
        }
        self.ids.swap(p, last);
        self.pos[self.ids[p] as usize] = p as u32;
        self.pos[self.ids[last] as usize] = last as u32;
        self.active = last;
    }
}

impl Source for PointSource {
    type Cand = u32;

    fn support(&mut self, u: &V6) -> Option<(f64, u32)> {
        let n = self.active;
        let [x0, x1, x2, x3, x4, x5] = &self.xs;
        let (x0, x1, x2, x3, x4, x5) = (&x0[..n], &x1[..n], &x2[..n], &x3[..n], &x4[..n], &x5[..n]);
        let mut best = (usize::MAX, f64::NEG_INFINITY);
        for j in 0..n {
            let h = u[0] * x0[j]
                + u[1] * x1[j]
                + u[2] * x2[j]
                + u[3] * x3[j]
                + u[4] * x4[j]
                + u[5] * x5[j];
            if h > best.1 {
                best = (j, h);
            }
        }
        (best.0 != usize::MAX).then(|| (best.1, self.ids[best.0]))
    }

    fn commit(&mut self, id: u32, _pts: &mut Vec<V6>) -> Option<u32> {
        self.remove(id);
        Some(id)
    }
}

/// A support function: support points are appended to the hull's points as they are found.
struct OracleSource<'a, S: SupportMap + ?Sized> {
    set: &'a S,
    unit: f64,
    pts_finite: bool,
}

impl<S: SupportMap + ?Sized> OracleSource<'_, S> {
    fn query(&mut self, u: &V6) -> V6 {
        let x = self.set.support_point(&to_vector(u));
        let p: V6 = std::array::from_fn(|k| x[k] / self.unit);
        if !p.iter().all(|v| v.is_finite()) {
            self.pts_finite = false;
        }
        p
    }

    /// Step 1 of the module documentation for a support function; the chosen points are
    /// appended to `pts`. `None` on non-finite support points.
    fn initial_simplex(&mut self, pts: &mut Vec<V6>, rank_tol: f64) -> Option<Start> {
        let mut first = [0.0; 6];
        first[0] = 1.0;
        let base = self.query(&first);
        pts.push(base);
        let mut basis: Vec<V6> = Vec::with_capacity(6);
        let mut chosen = [0_u32; 7];
        for slot in chosen.iter_mut().skip(1) {
            let u = complement(&basis);
            let a = self.query(&u);
            let b = self.query(&u.map(|x| -x));
            if !self.pts_finite {
                return None;
            }
            let (ha, hb) = (dot(&u, &sub(&a, &base)), dot(&u, &sub(&base, &b)));
            let p = if ha >= hb { a } else { b };
            if ha.max(hb) <= rank_tol {
                let mut u = u;
                if dot(&u, &base) > 0.0 {
                    u = u.map(|x| -x);
                }
                return Some(Start::Flat(u));
            }
            let mut q = sub(&p, &base);
            for _ in 0..2 {
                for e in &basis {
                    let c = dot(e, &q);
                    for k in 0..6 {
                        q[k] -= c * e[k];
                    }
                }
            }
            let ql = norm(&q);
            basis.push(q.map(|x| x / ql));
            *slot = pts.len() as u32;
            pts.push(p);
        }
        Some(Start::Simplex(chosen))
    }
}

impl<S: SupportMap + ?Sized> Source for OracleSource<'_, S> {
    type Cand = V6;

    fn support(&mut self, u: &V6) -> Option<(f64, V6)> {
        let p = self.query(u);
        if !self.pts_finite {
            return None;
        }
        Some((dot(u, &p), p))
    }

    fn commit(&mut self, p: V6, pts: &mut Vec<V6>) -> Option<u32> {
        if pts.len() >= (1 << 25) - 1 || pts.contains(&p) {
            return None;
        }
        pts.push(p);
        Some((pts.len() - 1) as u32)
    }
}

/// The epsilon of an explicit wrench set.
fn solve_points(wrenches: &[Wrench], tol: &Tolerances, stop_when_inside: bool) -> EpsilonResult {
    match solve_points_via(wrenches, tol, stop_when_inside, true, &NEVER) {
        Ok(r) => r,
        Err(Cancelled) => unreachable!("NEVER is never set"),
    }
}

/// [`solve_points`], with the local (adjacency) insertion or only the global one.
fn solve_points_via(
    wrenches: &[Wrench],
    tol: &Tolerances,
    stop_when_inside: bool,
    local: bool,
    cancel: &AtomicBool,
) -> Result<EpsilonResult, Cancelled> {
    assert!(
        wrenches.len() < 1 << 25,
        "epsilon_l1 supports at most 2^25 - 1 wrenches"
    );
    let Some((pts, unit, scale)) = scaled_points(wrenches) else {
        return Ok(EpsilonResult::zero(None, 0));
    };
    // (Fewer than 7 wrenches always end in the `Flat` branch below.)
    let simplex = match initial_simplex(&pts, tol.rank * scale) {
        Start::Flat(u) => return Ok(EpsilonResult::zero(Some(to_vector(&u)), 0)),
        Start::Simplex(s) => s,
    };
    let (sup_tol, fc_tol) = (tol.support * scale, tol.force_closure * scale);
    let mut pts = pts;
    let mut last = EpsilonResult::zero(None, 0);
    for (attempt, vis) in VISIBILITY.iter().enumerate() {
        if attempt == 2 {
            joggle(&mut pts, JOGGLE * scale);
        }
        let mut src = PointSource::new(&pts, &simplex);
        let mut hull = Hull::new(pts, simplex, vis * sup_tol, scale);
        hull.local = local;
        let out = search(&mut src, hull, unit, sup_tol, fc_tol, stop_when_inside, cancel);
        if out.cancelled {
            return Err(Cancelled);
        }
        if out.certified {
            return Ok(out.result);
        }
        (pts, last) = (out.pts, out.result);
    }
    Ok(last)
}

/// The wrenches divided by a power of two (exact) so that all coordinates are O(1), the power
/// of two and the scale `max |p|` of the result; `None` for non-finite or all-zero input.
pub(crate) fn scaled_points(wrenches: &[Wrench]) -> Option<(Vec<V6>, f64, f64)> {
    let max_abs = wrenches
        .iter()
        .flat_map(|w| w.iter())
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    if !max_abs.is_finite()
        || max_abs == 0.0
        || wrenches.iter().any(|w| w.iter().any(|x| x.is_nan()))
    {
        return None;
    }
    let unit = unit_of(max_abs);
    let pts: Vec<V6> = wrenches
        .iter()
        .map(|w| [w[0], w[1], w[2], w[3], w[4], w[5]].map(|x| x / unit))
        .collect();
    let scale = pts.iter().map(norm).fold(0.0_f64, f64::max);
    Some((pts, unit, scale))
}

/// A total order on `f64` as `u64` (for the heap).
#[inline]
fn order_key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

/// What [`search`] found, whether the final plane was checked against every point (including
/// the vertices of the inner polytope), and the points back for another attempt.
struct Outcome {
    result: EpsilonResult,
    certified: bool,
    pts: Vec<V6>,
    /// Stopped because the cancel flag was set (`result` is then meaningless).
    cancelled: bool,
}

/// Step 3 of the module documentation, from the initial simplex in `hull`.
fn search<S: Source>(
    src: &mut S,
    mut hull: Hull,
    unit: f64,
    sup_tol: f64,
    fc_tol: f64,
    stop_when_inside: bool,
    cancel: &AtomicBool,
) -> Outcome {
    // Min-heap of (offset, facet, generation); stale entries are skipped when popped.
    let mut heap: BinaryHeap<Reverse<(u64, u32, u32)>> = BinaryHeap::with_capacity(1024);
    let push = |heap: &mut BinaryHeap<_>, hull: &Hull| {
        for &f in &hull.created {
            let fi = f as usize;
            heap.push(Reverse((
                order_key(hull.facets[fi].offset),
                f,
                hull.facets[fi].generation,
            )));
        }
    };
    let fail = |hull: Hull, vertices_used| Outcome {
        result: EpsilonResult::zero(None, vertices_used),
        certified: false,
        pts: hull.pts,
        cancelled: false,
    };
    push(&mut heap, &hull);
    let mut vertices_used = 7;
    loop {
        // Before each support scan (the O(n) step): a relaxed load, no effect on the result.
        if cancel.load(Ordering::Relaxed) {
            return Outcome {
                cancelled: true,
                ..fail(hull, vertices_used)
            };
        }
        let fi = loop {
            match heap.pop() {
                Some(Reverse((_, f, g))) => {
                    if hull.is_current(f, g) {
                        break f;
                    }
                }
                // Cannot happen for a closed surface; fail safe.
                None => return fail(hull, vertices_used),
            }
        };
        let f = hull.facets[fi as usize];
        if stop_when_inside && f.offset > fc_tol {
            let result = EpsilonResult {
                epsilon: f.offset * unit,
                weakest_direction: None,
                separating_direction: None,
                vertices_used,
            };
            return Outcome {
                result,
                certified: true,
                pts: hull.pts,
                cancelled: false,
            };
        }
        let best = src.support(&f.normal);
        let beyond = matches!(best, Some((h, _)) if h - f.offset > sup_tol);
        let next = match best {
            Some((_, c)) if beyond => src.commit(c, &mut hull.pts),
            _ => None,
        };
        let Some(wi) = next else {
            // The certificate: the plane supports every point, the inner polytope's vertices
            // included (they are beneath it unless rounding has bent the surface; a support
            // point that is already a vertex means the same).
            let certified = !beyond
                && hull
                    .pts
                    .iter()
                    .all(|p| dot(&f.normal, p) - f.offset <= sup_tol);
            let dir = Some(to_vector(&f.normal));
            let result = if f.offset > fc_tol {
                EpsilonResult {
                    epsilon: f.offset * unit,
                    weakest_direction: dir,
                    separating_direction: None,
                    vertices_used,
                }
            } else {
                EpsilonResult::zero(dir, vertices_used)
            };
            return Outcome {
                result,
                certified,
                pts: hull.pts,
                cancelled: false,
            };
        };
        vertices_used += 1;
        if !hull.insert(wi, fi) {
            // Cannot happen for a bounded polytope around its interior point; fail safe.
            return fail(hull, vertices_used);
        }
        push(&mut heap, &hull);
    }
}

/// Visibility tolerances of the successive attempts, relative to the support tolerance (see
/// the module documentation, "Robustness").
pub(crate) const VISIBILITY: [f64; 3] = [1.0, 1e-3, 1e-3];

/// Relative size (against the scale) of the deterministic perturbation of the last attempt.
pub(crate) const JOGGLE: f64 = 1e-12;

/// Moves every coordinate by a deterministic pseudo-random amount of at most `size`.
pub(crate) fn joggle(pts: &mut [V6], size: f64) {
    let mut s = 0x9E37_79B9_7F4A_7C15_u64;
    for p in pts.iter_mut() {
        for x in p.iter_mut() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *x += size * ((s >> 11) as f64 / (1u64 << 52) as f64 - 1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(a: [f64; 6]) -> Wrench {
        Wrench::from_column_slice(&a)
    }

    #[test]
    fn cross_polytope() {
        let mut ws = Vec::new();
        for i in 0..6 {
            let mut a = [0.0; 6];
            a[i] = 1.0;
            ws.push(w(a));
            a[i] = -1.0;
            ws.push(w(a));
        }
        let r = epsilon_l1(&ws);
        assert!((r.epsilon - 1.0 / 6f64.sqrt()).abs() < 1e-14, "{r:?}");
        assert!(is_force_closure(&ws));
    }

    #[test]
    fn shifted_simplex_is_not_force_closure() {
        let mut ws = Vec::new();
        for i in 0..6 {
            let mut a = [1.0; 6];
            a[i] = 2.0;
            ws.push(w(a));
        }
        ws.push(w([1.0; 6]));
        ws.push(w([1.5; 6]));
        let r = epsilon_l1(&ws);
        assert_eq!(r.epsilon, 0.0);
        let n = r.separating_direction.unwrap();
        assert!(ws.iter().all(|x| n.dot(x) <= 1e-12));
        assert!(!is_force_closure(&ws));
    }

    #[test]
    fn too_few_or_flat_inputs() {
        assert_eq!(epsilon_l1(&[]).epsilon, 0.0);
        assert_eq!(epsilon_l1(&[]).separating_direction, None);
        let ws: Vec<Wrench> = (0..5)
            .map(|i| w([i as f64, 1.0, -1.0, 0.0, 2.0, 0.5]))
            .collect();
        let r = epsilon_l1(&ws);
        assert_eq!(r.epsilon, 0.0);
        let n = r.separating_direction.unwrap();
        assert!(ws.iter().all(|x| n.dot(x) <= 1e-12));
        assert_eq!(epsilon_l1(&[w([f64::NAN; 6]); 8]).epsilon, 0.0);
    }

    /// The explicit set as a support function: same answer as the point search.
    struct Points(Vec<Wrench>);

    impl SupportMap for Points {
        fn support_point(&self, u: &Wrench) -> Wrench {
            let i = super::super::hull::argmax(self.0.iter().map(|w| u.dot(w)));
            self.0[i]
        }
        fn radius(&self) -> f64 {
            self.0.iter().map(|w| w.norm()).fold(0.0, f64::max)
        }
    }

    #[test]
    fn global_insertion_alone_gives_the_same_epsilon() {
        // The fallback path (remove every visible facet, cone the odd ridges) on its own.
        let mut s = 7_u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for case in 0..150 {
            let n = 10 + case % 50;
            let shift = rnd() * 0.4;
            let lattice = case % 3 == 0;
            let ws: Vec<Wrench> = (0..n)
                .map(|_| {
                    Wrench::from_fn(|_, _| {
                        if lattice {
                            (3.0 * rnd()).round()
                        } else {
                            rnd() + shift
                        }
                    })
                })
                .collect();
            let a = epsilon_l1(&ws);
            let b = solve_points_via(&ws, &Tolerances::DEFAULT, false, false, &NEVER).unwrap();
            assert!(
                (a.epsilon - b.epsilon).abs() <= 1e-12,
                "case {case}: {a:?} vs {b:?}"
            );
        }
    }

    #[test]
    fn support_function_search_matches_point_search() {
        let mut s = 1_u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for case in 0..200 {
            let n = 10 + case % 40;
            let shift = rnd() * 0.4;
            let ws: Vec<Wrench> = (0..n)
                .map(|_| Wrench::from_fn(|_, _| rnd() + shift))
                .collect();
            let a = epsilon_l1(&ws);
            let b = epsilon_support(&Points(ws.clone()), &Tolerances::DEFAULT);
            assert!(
                (a.epsilon - b.epsilon).abs() <= 1e-12,
                "case {case}: {a:?} vs {b:?}"
            );
            assert_eq!(a.is_force_closure(), b.is_force_closure());
        }
        let flat: Vec<Wrench> = (0..20)
            .map(|i| w([i as f64, 1.0, 2.0, 0.0, -1.0, 3.0]))
            .collect();
        let r = epsilon_support(&Points(flat.clone()), &Tolerances::DEFAULT);
        assert_eq!(r.epsilon, 0.0);
        let u = r.separating_direction.unwrap();
        assert!(flat.iter().all(|x| u.dot(x) <= 1e-9));
    }
}
