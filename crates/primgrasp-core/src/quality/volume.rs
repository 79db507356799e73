//! The volume of the 6D convex hull of a wrench set (GraspIt's second quality measure: the
//! size of the L1 grasp wrench space as a whole, rather than its weakest direction).
//!
//! Unlike epsilon, the volume needs every facet, so the full hull is built: Quickhull (Barber,
//! Dobkin and Huhdanpaa 1996) on the facet machinery of the crate-private `hull` module
//! (`quality/hull.rs`). Starting from the initial simplex, every point is assigned to the outside
//! set of one facet it lies beyond (by more than the support tolerance); repeatedly, the farthest
//! point of a non-empty outside set is added by a beneath-beyond step, and the outside points of
//! the removed facets are reassigned to the new facets (a point beyond a removed facet but beneath
//! every new facet is inside the new hull). When all outside sets are empty the surface is the
//! hull.
//!
//! The volume is the sum over the facets of the simplices they span with the interior point
//! `c`: `V = |sum over F of det(v_1 - c, ..., v_6 - c)| / 6!`, each determinant by pivoted
//! elimination, with every facet's vertices in the surface's consistent orientation (see
//! `quality/hull.rs`), so that the determinants of a convex surface all have one sign and a
//! surface folded over itself by rounding would not count the fold twice. Points within the
//! support tolerance (`1e-11` of the scale) of the hull are treated as inside, which changes the
//! volume by a relative amount of that order.
//!
//! The result is certified when every ridge is convex within the visibility tolerance and the
//! determinants have one sign (up to `1e-12` of their sum); otherwise it is built once more,
//! from the input perturbed by at most `1e-12` of the scale and with a visibility tolerance
//! 1000 times smaller, as in the last attempt for epsilon (epsilon module, "Robustness"). The
//! volume is then exact for the perturbed set, whose points are within `2.5e-12` of the scale of
//! the input's: it differs from the input's by at most that times the hull's surface area
//! (about `1e-11` relative on grasp sets). Among the benchmark's grasp sets only some with many
//! contacts on boxes, whose wrenches have many exact coplanarities, need it.

use std::sync::atomic::{AtomicBool, Ordering};

use super::epsilon::{joggle, scaled_points, Tolerances, JOGGLE, NEVER, VISIBILITY};
use super::hull::{det6, initial_simplex, sub, Hull, Start, NONE, V6};
use super::wrench::Wrench;
use super::Cancelled;

/// The 6D volume of the convex hull of `wrenches` (in the wrench units to the sixth power);
/// 0 for sets that do not span 6D (fewer than 7 wrenches, flat sets), for all-zero and for
/// non-finite input. It does not require force closure (see
/// [`QualityMeasure::Volume`](super::QualityMeasure::Volume) for the planner's measure, which
/// does).
///
/// # Panics
///
/// If there are `2^25` (about 33 million) wrenches or more.
pub fn hull_volume(wrenches: &[Wrench]) -> f64 {
    hull_volume_with(wrenches, &Tolerances::DEFAULT)
}

/// [`hull_volume`] with explicit relative tolerances (`rank` and `support` are used).
pub fn hull_volume_with(wrenches: &[Wrench], tol: &Tolerances) -> f64 {
    match volume_via(wrenches, tol, true, &NEVER) {
        Ok(v) => v,
        Err(Cancelled) => unreachable!("NEVER is never set"),
    }
}

/// [`hull_volume`] that stops with [`Cancelled`] soon after `cancel` is set (from another
/// thread; it is checked before every point the hull adds). When not cancelled the result is
/// bit-identical to [`hull_volume`]'s. Same panics as [`hull_volume`].
pub fn hull_volume_cancellable(wrenches: &[Wrench], cancel: &AtomicBool) -> Result<f64, Cancelled> {
    volume_via(wrenches, &Tolerances::DEFAULT, true, cancel)
}

/// [`hull_volume_with`], with the local (adjacency) insertion or only the global one.
fn volume_via(
    wrenches: &[Wrench],
    tol: &Tolerances,
    local: bool,
    cancel: &AtomicBool,
) -> Result<f64, Cancelled> {
    assert!(
        wrenches.len() < 1 << 25,
        "hull_volume supports at most 2^25 - 1 wrenches"
    );
    let Some((mut pts, unit, scale)) = scaled_points(wrenches) else {
        return Ok(0.0);
    };
    let simplex = match initial_simplex(&pts, tol.rank * scale) {
        Start::Flat(_) => return Ok(0.0),
        Start::Simplex(s) => s,
    };
    let sup_tol = tol.support * scale;
    let mut vol = 0.0;
    // Attempts 1 and 3 of the epsilon module's "Robustness" (the smaller visibility tolerance
    // alone makes things worse on the many exact coplanarities of a full grasp hull).
    for (attempt, vis) in VISIBILITY.iter().enumerate().step_by(2) {
        if attempt == 2 {
            joggle(&mut pts, JOGGLE * scale);
        }
        let mut hull = Hull::new(pts, simplex, vis * sup_tol, scale);
        hull.local = local;
        quickhull(&mut hull, &simplex, sup_tol, cancel)?;
        let (v, same_sign) = facet_volume_sum(&hull);
        vol = v;
        // The certificate: every ridge convex and every simplex oriented alike. (The global-only
        // test path keeps no adjacency to check.)
        if same_sign && (!local || hull.locally_convex(2.0 * vis * sup_tol + 1e-12 * scale)) {
            break;
        }
        pts = hull.pts;
    }
    // Undo the power-of-two scaling (unit^6, exact) and divide by 6! = 720.
    Ok(vol / 720.0 * unit.powi(6))
}

/// Quickhull from the initial simplex in `hull` (module documentation); [`Cancelled`] (with
/// `hull` half built) once `cancel` is set, checked before every point added.
pub(crate) fn quickhull(
    hull: &mut Hull,
    simplex: &[u32; 7],
    sup_tol: f64,
    cancel: &AtomicBool,
) -> Result<(), Cancelled> {
    let n = hull.pts.len();
    let mut is_vertex = vec![false; n];
    for &v in simplex {
        is_vertex[v as usize] = true;
    }
    // Outside sets as singly linked lists: `head[facet]`, `next[point]`.
    let mut head: Vec<u32> = vec![NONE; hull.facets.len()];
    let mut next: Vec<u32> = vec![NONE; n];
    let mut queue: Vec<(u32, u32)> = Vec::new();
    for p in 0..n as u32 {
        if !is_vertex[p as usize] {
            assign(hull, &hull.created, p, sup_tol, &mut head, &mut next);
        }
    }
    for &f in &hull.created {
        if head[f as usize] != NONE {
            queue.push((f, hull.facets[f as usize].generation));
        }
    }
    let mut scratch = Vec::new();
    while let Some((f, gen)) = queue.pop() {
        if cancel.load(Ordering::Relaxed) {
            return Err(Cancelled);
        }
        let fi = f as usize;
        if !hull.is_current(f, gen) || head[fi] == NONE {
            continue;
        }
        // The farthest outside point of `f`.
        let mut best = (NONE, f64::NEG_INFINITY);
        let mut p = head[fi];
        while p != NONE {
            let h = hull.height(f, &hull.pts[p as usize]);
            if h > best.1 {
                best = (p, h);
            }
            p = next[p as usize];
        }
        if !hull.insert(best.0, f) {
            break;
        }
        if head.len() < hull.facets.len() {
            head.resize(hull.facets.len(), NONE);
        }
        // Reassign the outside points of the removed facets to the new ones.
        scratch.clear();
        for &r in &hull.removed {
            let mut p = head[r as usize];
            head[r as usize] = NONE;
            while p != NONE {
                if p != best.0 {
                    scratch.push(p);
                }
                p = next[p as usize];
            }
        }
        for &c in &hull.created {
            head[c as usize] = NONE;
        }
        for &p in &scratch {
            assign(hull, &hull.created, p, sup_tol, &mut head, &mut next);
        }
        for &c in &hull.created {
            if head[c as usize] != NONE {
                queue.push((c, hull.facets[c as usize].generation));
            }
        }
    }
    Ok(())
}

/// `|sum over the facets of det(v_1 - c, ..., v_6 - c)|` with the facets' vertices in their
/// (consistently oriented) order: 6! times the volume; and whether the determinants all have
/// one sign (as on the boundary of a convex polytope around `c`) up to `1e-12` of the total:
/// degenerate facets of exactly coplanar points have determinants of rounding size and either
/// sign.
fn facet_volume_sum(hull: &Hull) -> (f64, bool) {
    let c = hull.interior;
    let (mut pos, mut neg) = (0.0, 0.0);
    for f in hull.alive_facets() {
        let verts = &hull.facets[f as usize].verts;
        let m: [V6; 6] = std::array::from_fn(|k| sub(&hull.pts[verts[k] as usize], &c));
        let d = det6(m);
        if d > 0.0 {
            pos += d;
        } else {
            neg -= d;
        }
    }
    ((pos - neg).abs(), pos.min(neg) <= 1e-12 * (pos + neg))
}

/// Puts point `p` on the outside set of the first facet of `facets` it lies beyond, if any.
fn assign(hull: &Hull, facets: &[u32], p: u32, tol: f64, head: &mut [u32], next: &mut [u32]) {
    let x = &hull.pts[p as usize];
    for &f in facets {
        if hull.height(f, x) > tol {
            next[p as usize] = head[f as usize];
            head[f as usize] = p;
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rnd_set(seed: u64, n: usize, lattice: bool) -> Vec<Wrench> {
        let mut s = seed;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..n)
            .map(|_| {
                Wrench::from_fn(|_, _| {
                    if lattice {
                        (3.0 * rnd()).round()
                    } else {
                        rnd()
                    }
                })
            })
            .collect()
    }

    #[test]
    fn cube_cross_polytope_and_simplex() {
        let cube: Vec<Wrench> = (0..64_u32)
            .map(|b| Wrench::from_fn(|i, _| if b >> i & 1 == 1 { 1.0 } else { -1.0 }))
            .collect();
        assert!((hull_volume(&cube) - 64.0).abs() < 1e-12);
        let mut cross = Vec::new();
        for i in 0..6 {
            for s in [1.0, -1.0] {
                let mut w = Wrench::zeros();
                w[i] = s;
                cross.push(w);
            }
        }
        assert!((hull_volume(&cross) - 64.0 / 720.0).abs() < 1e-15);
        let mut simplex = vec![Wrench::zeros()];
        simplex.extend(cross.iter().step_by(2).copied());
        assert!((hull_volume(&simplex) - 1.0 / 720.0).abs() < 1e-16);
        assert_eq!(hull_volume(&simplex[..6]), 0.0);
        assert_eq!(hull_volume(&[]), 0.0);
    }

    #[test]
    fn global_insertion_alone_gives_the_same_volume() {
        for case in 0..60 {
            let ws = rnd_set(case, 10 + case as usize % 40, case % 3 == 0);
            let a = hull_volume(&ws);
            let b = volume_via(&ws, &Tolerances::DEFAULT, false, &NEVER).unwrap();
            assert!(
                (a - b).abs() <= 1e-12 * a.max(1e-300),
                "case {case}: {a:e} vs {b:e}"
            );
        }
    }
}
