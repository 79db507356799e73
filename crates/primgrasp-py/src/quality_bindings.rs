//! Bindings of the quality measures for `primgrasp.quality`: wrench sets from contacts (with the
//! soft-finger option), the exact L1 and L-infinity epsilons, force closure and the hull volume.
//!
//! Arrays are validated here (shapes, finiteness) so that errors name the argument; the GIL is
//! released while a measure is computed. Registered into `primgrasp._core` by [`register`] with
//! `quality_`-prefixed names; `python/primgrasp/quality.py` is the documented front.

use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use primgrasp_core::nalgebra::{Point3, Vector3};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use primgrasp_core::primitives::Conventions;
use primgrasp_core::quality::{
    contact_wrenches_with_tangent, epsilon_l1_cancellable, epsilon_support, graspit_tangent, grasp_wrenches, hull_volume_cancellable,
    is_force_closure_cancellable, tangent_basis, Cancelled, ContactPoint, EpsilonResult, MinkowskiSum, QualityMeasure, TangentRule, Tolerances, Wrench,
    WrenchParams,
};

/// (epsilon, weakest direction or None, separating direction or None, inner-polytope vertices).
type EpsilonTuple = (f64, Option<Vec<f64>>, Option<Vec<f64>>, usize);

/// Every error of the quality bindings: a `primgrasp.errors.QualityError` (a `ValueError`).
fn value_error(msg: impl Into<String>) -> PyErr {
    crate::QualityError::new_err(msg.into())
}

fn epsilon_tuple(r: &EpsilonResult) -> EpsilonTuple {
    let v = |d: &Option<Wrench>| d.map(|d| d.iter().copied().collect());
    (
        r.epsilon,
        v(&r.weakest_direction),
        v(&r.separating_direction),
        r.vertices_used,
    )
}

fn wrenches_from(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<Wrench>> {
    let a = a.as_array();
    if a.ncols() != 6 {
        return Err(value_error(format!(
            "{what}: expected shape (n, 6), got {:?}",
            a.shape()
        )));
    }
    if a.len() >= 6 << 25 {
        return Err(value_error(format!(
            "{what}: at most 2^25 - 1 wrenches, got {}",
            a.nrows()
        )));
    }
    let w: Vec<Wrench> = a
        .rows()
        .into_iter()
        .map(|r| Wrench::from_iterator(r.iter().copied()))
        .collect();
    if w.iter().any(|w| !w.iter().all(|x| x.is_finite())) {
        return Err(value_error(format!("{what}: every entry must be finite")));
    }
    Ok(w)
}

fn rows3(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<Vector3<f64>>> {
    let a = a.as_array();
    if a.ncols() != 3 {
        return Err(value_error(format!(
            "{what}: expected shape (n, 3), got {:?}",
            a.shape()
        )));
    }
    let v: Vec<Vector3<f64>> = a
        .rows()
        .into_iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect();
    if let Some(i) = v.iter().position(|x| !x.iter().all(|c| c.is_finite())) {
        return Err(value_error(format!(
            "{what}[{i}]: every entry must be finite"
        )));
    }
    Ok(v)
}

/// `normals[i]` made unit (through its largest component when too large or small to square).
fn unit_normal_of(v: &Vector3<f64>, i: usize) -> PyResult<Vector3<f64>> {
    let (mut unit, mut len) = (*v, v.norm());
    if !(len.is_finite() && len > 1e-150) {
        // Too large or small to square: divided by the largest component first.
        let big = v.amax();
        if big == 0.0 {
            return Err(value_error(format!("normals[{i}]: must be non-zero")));
        }
        unit = v / big;
        len = unit.norm();
    }
    Ok(unit / len)
}

fn contacts_from(
    points: &PyReadonlyArray2<'_, f64>,
    normals: &PyReadonlyArray2<'_, f64>,
    friction: &PyReadonlyArray1<'_, f64>,
) -> PyResult<Vec<ContactPoint>> {
    let p = rows3(points, "points")?;
    let n = rows3(normals, "normals")?;
    let mu = friction.as_array();
    if n.len() != p.len() || mu.len() != p.len() {
        return Err(value_error(format!(
            "points, normals and friction need the same length, got {}, {}, {}",
            p.len(),
            n.len(),
            mu.len()
        )));
    }
    let mut out = Vec::with_capacity(p.len());
    for i in 0..p.len() {
        let unit = unit_normal_of(&n[i], i)?;
        if !(mu[i].is_finite() && mu[i] >= 0.0) {
            return Err(value_error(format!(
                "friction[{i}]: must be finite and >= 0, got {}",
                mu[i]
            )));
        }
        out.push(ContactPoint::new(Point3::from(p[i]), unit, mu[i]));
    }
    Ok(out)
}

fn params_from(
    center: [f64; 3],
    max_radius: f64,
    edges: usize,
    soft_finger: Option<f64>,
) -> PyResult<WrenchParams> {
    if !center.iter().all(|c| c.is_finite()) {
        return Err(value_error(format!(
            "center: must be finite, got {center:?}"
        )));
    }
    if !(max_radius.is_finite() && max_radius > 0.0) {
        return Err(value_error(format!(
            "max_radius: must be finite and > 0, got {max_radius}"
        )));
    }
    let range = WrenchParams::MIN_EDGES..=WrenchParams::MAX_EDGES;
    if !range.contains(&edges) {
        return Err(value_error(format!(
            "edges: expected {} to {}, got {edges}",
            range.start(),
            range.end()
        )));
    }
    if let Some(g) = soft_finger {
        if !(g.is_finite() && g >= 0.0) {
            return Err(value_error(format!(
                "soft_finger: must be finite and >= 0, got {g}"
            )));
        }
    }
    Ok(WrenchParams::new(Point3::from(center), max_radius)
        .with_edges(edges)
        .with_soft_finger(soft_finger))
}

/// The most wrenches one set may have (the epsilon search indexes them with 25 bits).
const MAX_WRENCHES: usize = (1 << 25) - 1;

/// Refuses contact sets whose wrench set would exceed [`MAX_WRENCHES`].
fn check_wrench_count(contacts: &[ContactPoint], params: &WrenchParams) -> PyResult<()> {
    let per = params.edges * if params.torsion() > 0.0 { 2 } else { 1 };
    let n = contacts.len().saturating_mul(per);
    if n > MAX_WRENCHES {
        return Err(value_error(format!(
            "points: {} contacts with {per} wrenches each make {n} wrenches, at most {MAX_WRENCHES}",
            contacts.len()
        )));
    }
    Ok(())
}

fn wrench_array<'py>(py: Python<'py>, w: &[Wrench]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = w.iter().flat_map(|w| w.iter().copied()).collect();
    numpy::PyArray1::from_vec(py, flat)
        .reshape([w.len(), 6])
        .map_err(|e| value_error(e.to_string()))
}

/// The unit first-edge directions `tangents` (n, 3) of `contacts`: finite, non-zero and, once
/// normalised, perpendicular to each unit normal within 1e-6.
fn tangents_from(a: &PyReadonlyArray2<'_, f64>, contacts: &[ContactPoint]) -> PyResult<Vec<Vector3<f64>>> {
    let t = rows3(a, "tangents")?;
    if t.len() != contacts.len() {
        return Err(value_error(format!(
            "tangents: expected shape ({}, 3) like points, got {:?}",
            contacts.len(),
            a.as_array().shape()
        )));
    }
    t.iter()
        .zip(contacts)
        .enumerate()
        .map(|(i, (t, c))| {
            let big = t.amax();
            let unit = if (t.norm() - 1.0).abs() <= 1e-14 {
                *t // already unit: kept as given (the core's own tangents reproduce exactly)
            } else if big > 0.0 {
                (t / big).normalize()
            } else {
                Vector3::zeros()
            };
            if big == 0.0 || !unit.iter().all(|x| x.is_finite()) {
                return Err(value_error(format!("tangents[{i}]: must be non-zero")));
            }
            let dot = unit.dot(&c.normal);
            if dot.abs() > 1e-6 {
                return Err(value_error(format!(
                    "tangents[{i}]: must be perpendicular to normals[{i}] (unit dot product {dot:.3e}, at most 1e-6)"
                )));
            }
            Ok(unit)
        })
        .collect()
}

/// The pyramid rule of a conventions name ("paper": the tangent basis, "graspit": GraspIt's).
fn tangent_rule_from(conventions: &str) -> PyResult<TangentRule> {
    match Conventions::from_name(conventions) {
        Some(Conventions::Paper) => Ok(TangentRule::Basis),
        Some(Conventions::Graspit) => Ok(TangentRule::Graspit),
        None => Err(value_error(format!(
            "conventions: expected {}, got {conventions:?}",
            Conventions::NAMES.join(" or ")
        ))),
    }
}

/// The first pyramid edge the planner uses under `conventions` for each of `normals` (n, 3),
/// normalised as the contacts are: (n, 3).
#[pyfunction]
#[pyo3(signature = (normals, conventions="paper"))]
fn quality_pyramid_tangents<'py>(
    py: Python<'py>,
    normals: PyReadonlyArray2<'py, f64>,
    conventions: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rule = tangent_rule_from(conventions)?;
    let n = rows3(&normals, "normals")?;
    let flat = n
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let u = unit_normal_of(v, i)?;
            Ok(match rule {
                TangentRule::Basis => tangent_basis(&u).0,
                TangentRule::Graspit => graspit_tangent(&u),
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let flat: Vec<f64> = flat.iter().flat_map(|t| [t.x, t.y, t.z]).collect();
    numpy::PyArray1::from_vec(py, flat).reshape([n.len(), 3]).map_err(|e| value_error(e.to_string()))
}

/// Contact wrenches (k, 6) of contacts at `points` (n, 3) with inward `normals` (n, 3) and
/// `friction` (n,), torques about `center` (3,) divided by `max_radius`; `soft_finger` is the
/// torsional friction coefficient (length) or None for point contacts; `tangents` (n, 3) or
/// None: each contact's first pyramid edge direction (default: the core's tangent basis).
#[pyfunction]
#[pyo3(signature = (points, normals, friction, center, max_radius, edges=8, soft_finger=None, tangents=None))]
#[allow(clippy::too_many_arguments)]
fn quality_grasp_wrenches<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    friction: PyReadonlyArray1<'py, f64>,
    center: [f64; 3],
    max_radius: f64,
    edges: usize,
    soft_finger: Option<f64>,
    tangents: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let contacts = contacts_from(&points, &normals, &friction)?;
    let params = params_from(center, max_radius, edges, soft_finger)?;
    check_wrench_count(&contacts, &params)?;
    let Some(tangents) = tangents else {
        return wrench_array(py, &grasp_wrenches(&contacts, &params));
    };
    let tangents = tangents_from(&tangents, &contacts)?;
    let mut out = Vec::new();
    for (c, t) in contacts.iter().zip(&tangents) {
        contact_wrenches_with_tangent(c, t, &params, &mut out);
    }
    wrench_array(py, &out)
}

/// Sets up to this size are computed on the calling thread (with the GIL released): they take
/// milliseconds, and a worker thread per call would cost more than it saves.
const INLINE_WRENCHES: usize = 1024;

/// Runs `work` on a worker thread while the calling thread wakes every 5 ms with the GIL to
/// check for signals (as `plan` does): a Ctrl-C (or any signal handler raising) sets the cancel
/// flag, waits for the worker to notice it, and hands the handler's exception back.
fn interruptible<T: Send>(
    py: Python<'_>,
    n: usize,
    work: impl FnOnce(&AtomicBool) -> Result<T, Cancelled> + Send,
) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    if n <= INLINE_WRENCHES {
        return Ok(py.detach(|| work(&cancel)).expect("the flag is never set"));
    }
    std::thread::scope(|scope| {
        let (tx, mut rx) = mpsc::channel();
        let cancel = &cancel;
        let worker = scope.spawn(move || {
            // (The receiver is gone only after a signal; the result is dropped then.)
            tx.send(work(cancel)).ok();
        });
        loop {
            // (The receiver is moved in and out: it is Send but not Sync.)
            let got;
            (got, rx) = py.detach(move || (rx.recv_timeout(Duration::from_millis(5)), rx));
            match got {
                Ok(Ok(r)) => return Ok(r),
                Ok(Err(Cancelled)) => unreachable!("only this thread sets the flag"),
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    // The worker panicked: hand the panic on.
                    match py.detach(|| worker.join()) {
                        Err(p) => std::panic::resume_unwind(p),
                        Ok(()) => unreachable!("the worker sends before it ends"),
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            }
            if let Err(e) = py.check_signals() {
                cancel.store(true, Ordering::Relaxed);
                py.detach(|| worker.join()).ok();
                return Err(e);
            }
        }
    })
}

/// Exact L1 epsilon of a wrench set (n, 6): (epsilon, weakest direction, separating direction,
/// vertices used).
#[pyfunction]
fn quality_epsilon(py: Python<'_>, wrenches: PyReadonlyArray2<'_, f64>) -> PyResult<EpsilonTuple> {
    let w = wrenches_from(&wrenches, "wrenches")?;
    let r = interruptible(py, w.len(), |c| epsilon_l1_cancellable(&w, c))?;
    Ok(epsilon_tuple(&r))
}

/// Whether the origin is strictly inside the convex hull of the wrenches (n, 6).
#[pyfunction]
fn quality_is_force_closure(py: Python<'_>, wrenches: PyReadonlyArray2<'_, f64>) -> PyResult<bool> {
    let w = wrenches_from(&wrenches, "wrenches")?;
    interruptible(py, w.len(), |c| is_force_closure_cancellable(&w, c))
}

/// 6D volume of the convex hull of the wrenches (n, 6); 0 if they do not span 6D.
#[pyfunction]
fn quality_volume(py: Python<'_>, wrenches: PyReadonlyArray2<'_, f64>) -> PyResult<f64> {
    let w = wrenches_from(&wrenches, "wrenches")?;
    interruptible(py, w.len(), |c| hull_volume_cancellable(&w, c))
}

/// Exact epsilon of the Minkowski sum of conv({0} ∪ group) over consecutive groups of the
/// wrenches (n, 6) with the given sizes (summing to n).
#[pyfunction]
fn quality_minkowski_epsilon(
    py: Python<'_>,
    wrenches: PyReadonlyArray2<'_, f64>,
    group_sizes: Vec<usize>,
) -> PyResult<EpsilonTuple> {
    let w = wrenches_from(&wrenches, "wrenches")?;
    let total = group_sizes.iter().try_fold(0_usize, |a, &s| a.checked_add(s));
    if total != Some(w.len()) {
        return Err(value_error(format!(
            "group sizes {group_sizes:?} do not add up to the {} wrenches",
            w.len()
        )));
    }
    let mut groups = Vec::with_capacity(group_sizes.len());
    let mut start = 0;
    for s in group_sizes {
        groups.push(&w[start..start + s]);
        start += s;
    }
    let sum = MinkowskiSum::new(&groups);
    Ok(epsilon_tuple(
        &py.detach(|| epsilon_support(&sum, &Tolerances::DEFAULT)),
    ))
}

/// The quality measure called `name` (`epsilon_l1`, `epsilon_linf`, `volume`,
/// `epsilon_l1_full_hull`); a `ValueError` naming `field` otherwise.
pub(crate) fn measure_from(name: &str, field: &str) -> PyResult<QualityMeasure> {
    QualityMeasure::from_name(name).ok_or_else(|| {
        let names: Vec<String> = QualityMeasure::ALL
            .iter()
            .map(|m| m.name().to_ascii_lowercase().replace('-', "_"))
            .collect();
        value_error(format!("{field}: expected one of {}, got {name:?}", names.join(", ")))
    })
}

/// The quality `measure` (epsilon_l1, epsilon_linf, volume or epsilon_l1_full_hull) of
/// contacts given as for `quality_grasp_wrenches`.
#[pyfunction]
#[pyo3(signature = (
    points, normals, friction, center, max_radius, edges=8, soft_finger=None, measure="epsilon_l1",
    conventions="paper"
))]
#[allow(clippy::too_many_arguments)]
fn quality_evaluate(
    py: Python<'_>,
    points: PyReadonlyArray2<'_, f64>,
    normals: PyReadonlyArray2<'_, f64>,
    friction: PyReadonlyArray1<'_, f64>,
    center: [f64; 3],
    max_radius: f64,
    edges: usize,
    soft_finger: Option<f64>,
    measure: &str,
    conventions: &str,
) -> PyResult<f64> {
    let m = measure_from(measure, "measure")?;
    let rule = tangent_rule_from(conventions)?;
    let contacts = contacts_from(&points, &normals, &friction)?;
    let params = params_from(center, max_radius, edges, soft_finger)?.with_tangents(rule);
    check_wrench_count(&contacts, &params)?;
    Ok(py.detach(|| m.evaluate(&contacts, &params)))
}

/// Adds the quality functions to the `_core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(quality_grasp_wrenches, m)?)?;
    m.add_function(wrap_pyfunction!(quality_pyramid_tangents, m)?)?;
    m.add_function(wrap_pyfunction!(quality_epsilon, m)?)?;
    m.add_function(wrap_pyfunction!(quality_is_force_closure, m)?)?;
    m.add_function(wrap_pyfunction!(quality_volume, m)?)?;
    m.add_function(wrap_pyfunction!(quality_minkowski_epsilon, m)?)?;
    m.add_function(wrap_pyfunction!(quality_evaluate, m)?)?;
    Ok(())
}
