//! The Ferrari-Canny epsilon the way GraspIt! and a qhull call compute it: build the whole 6D
//! convex hull of the wrenches, then take its nearest facet. A reference path, for cross-checks
//! of [`epsilon_l1`](super::epsilon_l1) and for measuring what the expanding search saves inside
//! the planner ([`QualityMeasure::EpsilonL1FullHull`](super::QualityMeasure::EpsilonL1FullHull)).
//!
//! # Definition
//!
//! With `H = conv(W)` built by Quickhull (the `volume` module's, on the facet machinery of
//! `quality/hull.rs`), every facet `F` has an outward unit normal `n_F` and offset `d_F` with
//! `n_F . x <= d_F` on `H`, oriented by a point inside `H`. The origin is strictly inside `H`
//! exactly when every `d_F > 0`, and then
//!
//! ```text
//!     epsilon = min over facets F of d_F,
//! ```
//!
//! the distance from the origin to the boundary; otherwise epsilon is 0. The same relative
//! [`Tolerances`] as [`epsilon_l1_with`](super::epsilon_l1_with) apply (force closure needs
//! `min d_F > force_closure * s`), and the same robustness scheme as the hull volume: a hull
//! whose ridges are not all convex within the visibility tolerance is rebuilt once from the input
//! moved by at most `1e-12` of the scale.
//!
//! Its cost is that of the whole hull, which grows with the number of its facets, while the
//! expanding search only builds the facets near the nearest one; both give the same epsilon to
//! about `1e-12` relative (`tests/quality_epsilon.rs`).

use super::epsilon::{
    joggle, scaled_points, EpsilonResult, Tolerances, JOGGLE, NEVER, VISIBILITY,
};
use super::hull::{initial_simplex, Hull, Start};
use super::volume::quickhull;
use super::wrench::Wrench;
use nalgebra::Vector6;

/// Epsilon of `conv(wrenches)` from its full hull (module documentation), with the default
/// [`Tolerances`]; 0 without force closure, for fewer than 7, flat, all-zero or non-finite
/// wrenches. The result's `weakest_direction` is the nearest facet's normal (with force
/// closure), `separating_direction` a facet normal with `d_F <= 0` or the normal of the flat
/// set's hyperplane (without); `vertices_used` counts the hull's vertices.
///
/// # Panics
///
/// If there are `2^25` (about 33 million) wrenches or more.
pub fn epsilon_full_hull(wrenches: &[Wrench]) -> EpsilonResult {
    epsilon_full_hull_with(wrenches, &Tolerances::DEFAULT)
}

/// [`epsilon_full_hull`] with explicit relative tolerances (same panics).
pub fn epsilon_full_hull_with(wrenches: &[Wrench], tol: &Tolerances) -> EpsilonResult {
    assert!(
        wrenches.len() < 1 << 25,
        "epsilon_full_hull supports at most 2^25 - 1 wrenches"
    );
    let none = EpsilonResult {
        epsilon: 0.0,
        weakest_direction: None,
        separating_direction: None,
        vertices_used: 0,
    };
    let Some((mut pts, unit, scale)) = scaled_points(wrenches) else {
        return none;
    };
    let simplex = match initial_simplex(&pts, tol.rank * scale) {
        Start::Flat(u) => {
            return EpsilonResult {
                separating_direction: Some(Vector6::from_column_slice(&u)),
                ..none
            }
        }
        Start::Simplex(s) => s,
    };
    let sup_tol = tol.support * scale;
    let mut nearest = (f64::INFINITY, [0.0; 6], 0);
    for (attempt, vis) in VISIBILITY.iter().enumerate().step_by(2) {
        if attempt == 2 {
            joggle(&mut pts, JOGGLE * scale);
        }
        let mut hull = Hull::new(pts, simplex, vis * sup_tol, scale);
        if quickhull(&mut hull, &simplex, sup_tol, &NEVER).is_err() {
            unreachable!("NEVER is never set");
        }
        nearest = (f64::INFINITY, [0.0; 6], 0);
        for f in hull.alive_facets() {
            let g = &hull.facets[f as usize];
            if g.offset < nearest.0 {
                nearest = (g.offset, g.normal, 0);
            }
        }
        let mut used = vec![false; hull.pts.len()];
        for f in hull.alive_facets() {
            for &v in &hull.facets[f as usize].verts {
                used[v as usize] = true;
            }
        }
        nearest.2 = used.iter().filter(|&&u| u).count();
        if hull.locally_convex(2.0 * vis * sup_tol + 1e-12 * scale) {
            break;
        }
        pts = hull.pts;
    }
    let (d, n, vertices_used) = nearest;
    let n = Some(Vector6::from_column_slice(&n));
    if d > tol.force_closure * scale {
        EpsilonResult {
            epsilon: d * unit,
            weakest_direction: n,
            separating_direction: None,
            vertices_used,
        }
    } else {
        EpsilonResult {
            separating_direction: n,
            vertices_used,
            ..none
        }
    }
}
