//! The Ferrari-Canny epsilon quality of the L1 grasp wrench space, computed exactly without
//! building the full 6D convex hull.
//!
//! # Definition
//!
//! Let `W = {w_1 .. w_N}` be the pyramid-edge wrenches of a grasp (see [`super::wrench`]) and
//! `H = conv(W)` the L1 grasp wrench space. The grasp has force closure when the origin lies
//! strictly inside `H`; then
//!
//! ```text
//!     epsilon = dist(0, boundary of H) = min over facets F of H of  d_F,
//! ```
//!
//! where facet `F` lies in the hyperplane `{x : n_F . x = d_F}` with outward unit normal `n_F`.
//! Equivalently `epsilon = min over unit u of h(u)`, `h(u) = max_i u . w_i` the support function.
//! Without force closure `epsilon = 0` (GraspIt reports -1).
//!
//! # Algorithm: an expanding inner polytope (beneath-beyond restricted to support points)
//!
//! 1. **Initial simplex.** Seven affinely independent wrenches are chosen greedily: the one
//!    farthest from the mean, then repeatedly the one farthest from the affine hull of those
//!    chosen so far (Gram-Schmidt with pivoting on the residual). If at some step every residual
//!    is below the rank tolerance, `W` lies (numerically) in a hyperplane, `H` has no interior
//!    and the result is 0; the hyperplane normal, oriented so that no wrench has a positive
//!    component along it, is reported as the separating direction.
//! 2. **Inner polytope.** `P` is a simplicial polytope whose vertices are input wrenches, kept
//!    as a list of facets (6 vertex indices, outward unit normal `n`, offset `d`, so that
//!    `n . x <= d` on `P`). Normals are oriented with a fixed interior point, the centroid of the
//!    initial simplex, which stays inside `P` because `P` only grows.
//! 3. **Loop.** Take the facet `F` of `P` with the smallest `d` (negative while the origin is
//!    still outside `P`) and find the support wrench `w* = argmax_i n_F . w_i` among the wrenches
//!    that are not yet vertices of `P`.
//!    * If `n_F . w* - d_F <= tol`, the plane of `F` supports all of `H`: return `d_F` with
//!      `n_F` as the weakest direction, or 0 if `d_F <= tol_fc` (the origin is on or outside the
//!      boundary: no force closure) with `n_F` as the separating direction.
//!    * Otherwise `w*` lies beyond `F`: add it to `P` (beneath-beyond step). Every facet that
//!      sees `w*` (`n . w* - d > tol`, and `F` itself) is removed; the horizon is the set of
//!      ridges (5-vertex faces) that occur in an odd number (in exact arithmetic: exactly one)
//!      of the removed facets; each horizon ridge together with `w*` forms a new facet.
//!
//! # Why the answer is exact
//!
//! Suppose the loop stops at facet `F` with `d_F > 0`.
//! * *Upper bound.* The plane `n_F . x = d_F` has every wrench on its inner side, so
//!   `H ⊆ {n_F . x <= d_F}` and `dist(0, ∂H) <= d_F`.
//! * *Lower bound.* `P ⊆ H` (its vertices are input wrenches), the origin is inside `P` because
//!   every facet has `d >= d_F > 0`, and `dist(0, ∂P) = min_F d_F` for a convex polytope. Hence
//!   `dist(0, ∂H) >= dist(0, ∂P) = d_F`. (More directly: the ray from the origin towards the
//!   nearest point of `∂H` leaves `P` through some facet, whose plane then passes within that
//!   distance of the origin; this argument only needs the facets to pass through their own
//!   vertices and to close up around the origin, which the horizon construction guarantees.)
//!
//! So `epsilon = d_F`: the nearest facet of `P` *is* the nearest facet of `H`, found without
//! computing the other facets of `H`. If instead the loop stops with `d_F <= tol_fc`, the
//! supporting plane separates the origin from the interior of `H` (or touches it), which is
//! exactly the absence of force closure.
//!
//! # Why it terminates
//!
//! Every expansion turns a wrench that is not yet a vertex of `P` into one (the support search
//! skips vertices, which lie on or beneath every facet of `P`), so there are at most `N - 7`
//! expansions; once all wrenches are vertices the support test passes trivially. Each expansion
//! costs `O(N + #facets)`.
//!
//! # Numerics
//!
//! All tolerances are relative to the scale `s = max_i |w_i|` of the wrench set and live in
//! [`Tolerances`]. A facet's hyperplane is the null vector of the 5x6 matrix of vertex
//! differences, found by Gaussian elimination with pivoting: the free coordinate is the one in
//! which the replaced facet's normal is largest, with complete pivoting and then Gram-Schmidt as
//! fallbacks below a fixed relative pivot size of `1e-14`. Pivoted elimination is backward
//! stable, so the computed plane passes through its six vertices to rounding accuracy even for
//! badly shaped facets, which is all the exactness argument needs. Points are added only when
//! they lie beyond a facet by more than the support tolerance, so every new facet has a height of
//! at least that tolerance above its horizon ridge; exactly coplanar points (common in grasp
//! wrench sets) are therefore never split into degenerate slivers. The computation is
//! deterministic: no hashing, stable facet order, first index on ties.
//!
//! Results agree with an exhaustive facet enumeration to about `1e-12` relative on random and
//! lattice sets (see the `quality_epsilon` tests). The reported epsilon may differ from the true
//! one by up to the support tolerance in near-degenerate configurations (a wrench within
//! `support * s` of the nearest facet's plane).

use super::wrench::Wrench;
use nalgebra::Vector6;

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
    pub const DEFAULT: Tolerances =
        Tolerances { rank: 1e-10, support: 1e-11, force_closure: 1e-10 };
}

impl Default for Tolerances {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Relative size (against the largest entry) below which a pivot or Gram-Schmidt residual of a
/// facet-hyperplane solve counts as zero, switching to the next, more robust solver. This only
/// guards the linear algebra; the geometric decisions use [`Tolerances`].
const PIVOT_REL: f64 = 1e-14;

/// Result of [`epsilon_l1`].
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
    /// Number of wrenches that became vertices of the inner polytope (7 for the initial simplex
    /// plus one per expansion; 0 if no simplex was built). A measure of the work done.
    pub vertices_used: usize,
}

impl EpsilonResult {
    /// Whether the grasp has force closure (`epsilon > 0`).
    pub fn is_force_closure(&self) -> bool {
        self.epsilon > 0.0
    }

    fn zero(dir: Option<Vector6<f64>>, vertices_used: usize) -> Self {
        Self { epsilon: 0.0, weakest_direction: None, separating_direction: dir, vertices_used }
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
    solve(wrenches, tol, false)
}

/// Whether the origin lies strictly inside the convex hull of the wrenches (force closure).
///
/// Same search as [`epsilon_l1`], but it stops as soon as the inner polytope contains the
/// origin with margin, which is usually much earlier. Same panics as [`epsilon_l1`].
pub fn is_force_closure(wrenches: &[Wrench]) -> bool {
    solve(wrenches, &Tolerances::DEFAULT, true).epsilon > 0.0
}

type V6 = [f64; 6];

#[inline]
fn dot(a: &V6, b: &V6) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

#[inline]
fn sub(a: &V6, b: &V6) -> V6 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3], a[4] - b[4], a[5] - b[5]]
}

/// `u -= (q . u) q`
#[inline]
fn project_out(u: &mut V6, q: &V6) {
    let c = dot(q, u);
    for k in 0..6 {
        u[k] -= c * q[k];
    }
}

fn norm(a: &V6) -> f64 {
    dot(a, a).sqrt()
}

fn to_vector(a: &V6) -> Vector6<f64> {
    Vector6::from_column_slice(a)
}

/// A unit vector orthogonal to the orthonormal vectors `basis` (fewer than 6 of them): the
/// coordinate axis with the largest residual, projected twice and normalised.
fn complement(basis: &[V6]) -> V6 {
    let mut best = (0, -1.0);
    for j in 0..6 {
        let r = 1.0 - basis.iter().map(|q| q[j] * q[j]).sum::<f64>();
        if r > best.1 {
            best = (j, r);
        }
    }
    let mut u = [0.0; 6];
    u[best.0] = 1.0;
    for _ in 0..2 {
        for q in basis {
            project_out(&mut u, q);
        }
    }
    let l = norm(&u);
    u.map(|x| x / l)
}

/// A facet of the inner polytope: sorted vertex indices and its plane `normal . x = offset`
/// (outward unit normal).
#[derive(Clone, Copy)]
struct Facet {
    verts: [u32; 6],
    normal: V6,
    offset: f64,
}

/// Hyperplane through the six points `pts[verts]`, oriented so that `interior` is beneath it.
///
/// `hint` is a coordinate in which the normal is expected to be large (that of the facet being
/// replaced); it selects the fast partial-pivoting solve, with complete pivoting and then
/// Gram-Schmidt as fallbacks when a pivot is negligible.
fn make_facet(pts: &[V6], verts: [u32; 6], interior: &V6, hint: Option<usize>) -> Facet {
    let base = &pts[verts[0] as usize];
    let mut rows = [[0.0; 6]; 5];
    for (row, &v) in rows.iter_mut().zip(&verts[1..]) {
        *row = sub(&pts[v as usize], base);
    }
    let mut n = hint
        .and_then(|h| null_vector_hint(&rows, h))
        .or_else(|| null_vector_lu(rows))
        .unwrap_or_else(|| null_vector_gs(&rows));
    let mut d = verts.iter().map(|&v| dot(&n, &pts[v as usize])).sum::<f64>() / 6.0;
    if dot(&n, interior) > d {
        n = n.map(|x| -x);
        d = -d;
    }
    Facet { verts, normal: n, offset: d }
}

/// Unit null vector of the 5x6 matrix `a` by Gaussian elimination with complete pivoting
/// (backward stable: the hyperplane passes through the rows to rounding accuracy). `None` when a
/// pivot is negligible, i.e. the rows are (numerically) dependent.
fn null_vector_lu(mut a: [V6; 5]) -> Option<V6> {
    let amax = a.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    if amax.is_nan() || amax <= 0.0 {
        return None;
    }
    let mut cols = [0_usize, 1, 2, 3, 4, 5];
    for k in 0..5 {
        let (mut pr, mut pc, mut pv) = (k, k, 0.0);
        for (r, row) in a.iter().enumerate().skip(k) {
            for (c, x) in row.iter().enumerate().skip(k) {
                if x.abs() > pv {
                    (pr, pc, pv) = (r, c, x.abs());
                }
            }
        }
        if pv <= PIVOT_REL * amax {
            return None;
        }
        a.swap(k, pr);
        if pc != k {
            for row in a.iter_mut() {
                row.swap(k, pc);
            }
            cols.swap(k, pc);
        }
        let pivot_row = a[k];
        for row in a.iter_mut().skip(k + 1) {
            let f = row[k] / pivot_row[k];
            for c in k + 1..6 {
                row[c] -= f * pivot_row[c];
            }
        }
    }
    // Upper-trapezoidal system U x = 0 with the last (free) permuted coordinate set to 1.
    let mut x = [0.0; 6];
    x[5] = 1.0;
    for k in (0..5).rev() {
        let mut s = a[k][5];
        for c in k + 1..5 {
            s += a[k][c] * x[c];
        }
        x[k] = -s / a[k][k];
    }
    let mut n = [0.0; 6];
    for k in 0..6 {
        n[cols[k]] = x[k];
    }
    let l = norm(&n);
    (l.is_finite() && l > 0.0).then(|| n.map(|v| v / l))
}

/// Unit null vector of the 5x6 matrix `a`, with the coordinate `free` (where the normal is
/// expected to be large) set to 1 before normalising: the remaining 5x5 system is solved by
/// Gaussian elimination with partial (row) pivoting. `None` on a negligible pivot.
fn null_vector_hint(a: &[V6; 5], free: usize) -> Option<V6> {
    let amax = a.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    // m = [A without column `free` | -A[:, free]]
    let mut m = [[0.0; 6]; 5];
    for (mr, ar) in m.iter_mut().zip(a) {
        let mut c = 0;
        for (j, &x) in ar.iter().enumerate() {
            if j != free {
                mr[c] = x;
                c += 1;
            }
        }
        mr[5] = -ar[free];
    }
    for k in 0..5 {
        let mut pr = k;
        for r in k + 1..5 {
            if m[r][k].abs() > m[pr][k].abs() {
                pr = r;
            }
        }
        if m[pr][k].abs() <= PIVOT_REL * amax {
            return None;
        }
        m.swap(k, pr);
        let pivot_row = m[k];
        let inv = 1.0 / pivot_row[k];
        for row in m.iter_mut().skip(k + 1) {
            let f = row[k] * inv;
            for c in k + 1..6 {
                row[c] -= f * pivot_row[c];
            }
        }
    }
    let mut y = [0.0; 5];
    for k in (0..5).rev() {
        let mut s = m[k][5];
        for c in k + 1..5 {
            s -= m[k][c] * y[c];
        }
        y[k] = s / m[k][k];
    }
    let mut n = [0.0; 6];
    let mut c = 0;
    for (j, nj) in n.iter_mut().enumerate() {
        if j == free {
            *nj = 1.0;
        } else {
            *nj = y[c];
            c += 1;
        }
    }
    let l = norm(&n);
    (l.is_finite() && l > 0.0).then(|| n.map(|v| v / l))
}

/// Unit vector orthogonal to the rows of `rows` by twice-iterated modified Gram-Schmidt and
/// completion with the best coordinate axis. Works for dependent rows too (any of the normals
/// is returned); used as the fallback of [`null_vector_lu`].
fn null_vector_gs(rows: &[V6; 5]) -> V6 {
    let mut basis: [V6; 5] = [[0.0; 6]; 5];
    let mut k = 0;
    for row in rows {
        let mut u = *row;
        let len0 = norm(&u);
        for _ in 0..2 {
            for q in &basis[..k] {
                project_out(&mut u, q);
            }
        }
        let len = norm(&u);
        // A (numerically) dependent difference adds no direction; `complement` then picks one
        // of the remaining normals, which still passes through all six points.
        if len > PIVOT_REL * len0 && len > 0.0 {
            basis[k] = u.map(|x| x / len);
            k += 1;
        }
    }
    complement(&basis[..k])
}

enum Start {
    /// Seven affinely independent wrench indices.
    Simplex([u32; 7]),
    /// The wrenches lie in a hyperplane; a normal of it with `n . w <= 0` for all wrenches.
    Flat(V6),
}

/// Greedy pivoted choice of seven affinely independent points (see module docs, step 1).
fn initial_simplex(pts: &[V6], rank_tol: f64) -> Start {
    let n = pts.len() as f64;
    let mut mean = [0.0; 6];
    for p in pts {
        for k in 0..6 {
            mean[k] += p[k] / n;
        }
    }
    let mut chosen = [0_u32; 7];
    let first = argmax(pts.iter().map(|p| norm(&sub(p, &mean))));
    chosen[0] = first as u32;
    let base = pts[first];
    let mut residual: Vec<V6> = pts.iter().map(|p| sub(p, &base)).collect();
    let mut basis: Vec<V6> = Vec::with_capacity(6);
    for slot in chosen.iter_mut().skip(1) {
        let best = argmax(residual.iter().map(norm));
        let len = norm(&residual[best]);
        if len <= rank_tol {
            let mut u = complement(&basis);
            if dot(&u, &base) > 0.0 {
                u = u.map(|x| -x);
            }
            return Start::Flat(u);
        }
        // Re-orthogonalise the pivot against the exact basis before adding it.
        let mut q = sub(&pts[best], &base);
        for _ in 0..2 {
            for b in &basis {
                project_out(&mut q, b);
            }
        }
        let ql = norm(&q);
        let q = q.map(|x| x / ql);
        for r in residual.iter_mut() {
            project_out(r, &q);
        }
        basis.push(q);
        *slot = best as u32;
    }
    Start::Simplex(chosen)
}

fn argmax(it: impl Iterator<Item = f64>) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, v) in it.enumerate() {
        if v > best.1 {
            best = (i, v);
        }
    }
    best.0
}

/// Bits per vertex index in a packed ridge key (5 sorted indices in one `u128`).
const RIDGE_BITS: u32 = 25;
const RIDGE_MASK: u128 = (1 << RIDGE_BITS) - 1;
/// Low bits of a ridge key holding the pivot hint (a coordinate index 0..6).
const HINT_BITS: u32 = 3;
const HINT_MASK: u128 = (1 << HINT_BITS) - 1;

fn solve(wrenches: &[Wrench], tol: &Tolerances, stop_when_inside: bool) -> EpsilonResult {
    assert!(
        wrenches.len() < 1 << RIDGE_BITS,
        "epsilon_l1 supports at most 2^{RIDGE_BITS} - 1 wrenches"
    );
    let max_abs = wrenches.iter().flat_map(|w| w.iter()).fold(0.0_f64, |m, x| m.max(x.abs()));
    if !max_abs.is_finite() || wrenches.iter().any(|w| w.iter().any(|x| x.is_nan())) {
        return EpsilonResult::zero(None, 0);
    }
    if max_abs == 0.0 {
        return EpsilonResult::zero(None, 0);
    }
    // Work on the wrenches scaled by a power of two (exact) so that all coordinates are O(1):
    // no overflow or underflow in the geometry, whatever the units.
    let unit = 2.0_f64.powi((max_abs.log2().floor() as i32).clamp(-1000, 1000));
    let pts: Vec<V6> =
        wrenches.iter().map(|w| [w[0], w[1], w[2], w[3], w[4], w[5]].map(|x| x / unit)).collect();
    let scale = pts.iter().map(norm).fold(0.0_f64, f64::max);
    // (Fewer than 7 wrenches always end in the `Flat` branch below.)
    let rank_tol = tol.rank * scale;
    let sup_tol = tol.support * scale;
    let fc_tol = tol.force_closure * scale;

    let simplex = match initial_simplex(&pts, rank_tol) {
        Start::Flat(u) => return EpsilonResult::zero(Some(to_vector(&u)), 0),
        Start::Simplex(s) => s,
    };
    let mut poly = InnerPolytope::new(&pts, simplex, sup_tol);
    let mut vertices_used = 7;
    let mut fi = poly.nearest();
    loop {
        let f = poly.facets[fi];
        if stop_when_inside && f.offset > fc_tol {
            return EpsilonResult {
                epsilon: f.offset * unit,
                weakest_direction: None,
                separating_direction: None,
                vertices_used,
            };
        }
        // Support wrench among the non-vertices.
        let mut best = (usize::MAX, f64::NEG_INFINITY);
        for (i, p) in pts.iter().enumerate() {
            if !poly.is_vertex[i] {
                let h = dot(&f.normal, p);
                if h > best.1 {
                    best = (i, h);
                }
            }
        }
        if best.0 == usize::MAX || best.1 - f.offset <= sup_tol {
            let dir = Some(to_vector(&f.normal));
            return if f.offset > fc_tol {
                EpsilonResult {
                    epsilon: f.offset * unit,
                    weakest_direction: dir,
                    separating_direction: None,
                    vertices_used,
                }
            } else {
                EpsilonResult::zero(dir, vertices_used)
            };
        }
        vertices_used += 1;
        match poly.insert(best.0, fi) {
            Some(next) => fi = next,
            // Cannot happen for a bounded polytope around its interior point; fail safe.
            None => return EpsilonResult::zero(None, vertices_used),
        }
    }
}

/// The inner polytope `P`: a closed simplicial surface of facets around `interior`.
struct InnerPolytope<'a> {
    pts: &'a [V6],
    facets: Vec<Facet>,
    is_vertex: Vec<bool>,
    /// Centroid of the initial simplex, used to orient every facet.
    interior: V6,
    /// Visibility threshold (absolute).
    sup_tol: f64,
    /// Scratch buffer of ridge keys.
    ridges: Vec<u128>,
}

impl<'a> InnerPolytope<'a> {
    /// The simplex on seven affinely independent points.
    fn new(pts: &'a [V6], simplex: [u32; 7], sup_tol: f64) -> Self {
        let mut interior = [0.0; 6];
        for &i in &simplex {
            for k in 0..6 {
                interior[k] += pts[i as usize][k] / 7.0;
            }
        }
        let mut sorted = simplex;
        sorted.sort_unstable();
        let facets = (0..7)
            .map(|skip| {
                let mut v = [0_u32; 6];
                let mut k = 0;
                for (j, &idx) in sorted.iter().enumerate() {
                    if j != skip {
                        v[k] = idx;
                        k += 1;
                    }
                }
                make_facet(pts, v, &interior, None)
            })
            .collect();
        let mut is_vertex = vec![false; pts.len()];
        for &i in &simplex {
            is_vertex[i as usize] = true;
        }
        Self { pts, facets, is_vertex, interior, sup_tol, ridges: Vec::new() }
    }

    /// Index of the facet with the smallest offset (the first one on ties).
    fn nearest(&self) -> usize {
        let mut fi = 0;
        for (j, f) in self.facets.iter().enumerate() {
            if f.offset < self.facets[fi].offset {
                fi = j;
            }
        }
        fi
    }

    /// Beneath-beyond step: add point `wi`, which lies beyond facet `seed`. Removes every
    /// facet that sees it (and `seed`), cones the horizon to it, and returns the index of the
    /// nearest facet afterwards (`None` if the polytope vanished, which cannot happen for a
    /// point outside a bounded polytope).
    fn insert(&mut self, wi: usize, seed: usize) -> Option<usize> {
        let w = self.pts[wi];
        let sup_tol = self.sup_tol;
        self.is_vertex[wi] = true;
        self.ridges.clear();
        let ridges = &mut self.ridges;
        // One pass over the facets removes the visible ones (collecting their ridges) and finds
        // the nearest remaining facet.
        let mut j = 0;
        let mut kept = 0;
        let mut nearest = (usize::MAX, f64::INFINITY);
        self.facets.retain(|g| {
            let vis = j == seed || dot(&g.normal, &w) - g.offset > sup_tol;
            j += 1;
            if vis {
                // Ridge keys: the 5 sorted vertex indices, then 3 bits naming the coordinate in
                // which the removed facet's normal is largest (a pivot hint for the new facet).
                let hint = argmax(g.normal.iter().map(|x| x.abs())) as u128;
                for skip in 0..6 {
                    let mut key = 0_u128;
                    for (m, &idx) in g.verts.iter().enumerate() {
                        if m != skip {
                            key = key << RIDGE_BITS | idx as u128;
                        }
                    }
                    ridges.push(key << HINT_BITS | hint);
                }
            } else {
                if g.offset < nearest.1 {
                    nearest = (kept, g.offset);
                }
                kept += 1;
            }
            !vis
        });
        // Horizon = ridges occurring an odd number of times (once, in exact arithmetic).
        self.ridges.sort_unstable();
        let mut j = 0;
        while j < self.ridges.len() {
            let ridge = self.ridges[j] >> HINT_BITS;
            let mut e = j + 1;
            while e < self.ridges.len() && self.ridges[e] >> HINT_BITS == ridge {
                e += 1;
            }
            if (e - j) % 2 == 1 {
                // The new facet is the ridge plus `w` (indices kept sorted).
                let hint = (self.ridges[j] & HINT_MASK) as usize;
                let r: [u32; 5] = std::array::from_fn(|k| {
                    (ridge >> (RIDGE_BITS * (4 - k as u32)) & RIDGE_MASK) as u32
                });
                let mut v = [0_u32; 6];
                let mut k = 0;
                let mut placed = false;
                for &idx in &r {
                    if !placed && (wi as u32) < idx {
                        v[k] = wi as u32;
                        k += 1;
                        placed = true;
                    }
                    v[k] = idx;
                    k += 1;
                }
                if !placed {
                    v[5] = wi as u32;
                }
                let g = make_facet(self.pts, v, &self.interior, Some(hint));
                if g.offset < nearest.1 {
                    nearest = (self.facets.len(), g.offset);
                }
                self.facets.push(g);
            }
            j = e;
        }
        debug_assert!(self.facets.len() > kept, "empty horizon");
        (nearest.0 != usize::MAX).then_some(nearest.0)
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
        let ws: Vec<Wrench> = (0..5).map(|i| w([i as f64, 1.0, -1.0, 0.0, 2.0, 0.5])).collect();
        let r = epsilon_l1(&ws);
        assert_eq!(r.epsilon, 0.0);
        let n = r.separating_direction.unwrap();
        assert!(ws.iter().all(|x| n.dot(x) <= 1e-12));
        assert_eq!(epsilon_l1(&[w([f64::NAN; 6]); 8]).epsilon, 0.0);
    }
}
