//! `primgrasp._core`: thin PyO3 bindings over primgrasp-core.
//!
//! numpy arrays in, plain Python dicts, lists and numpy arrays out. Python validates scene files
//! and builds the arguments; this module only converts and calls the core. The GIL is released
//! while a plan runs: the plan runs on a worker thread and the calling thread wakes every few
//! milliseconds, with the GIL, to report progress and to notice Ctrl-C.

mod quality_bindings;

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use numpy::PyReadonlyArray2;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use primgrasp_core::hand::{barrett_bh8, HandModel, HandSpec, HandState, Preshape};
use primgrasp_core::material::FrictionTable;
use primgrasp_core::math::{pose_from_wxyz, pose_to_wxyz, Pose, Pt3, Vec3};
use primgrasp_core::object::GraspObject;
use primgrasp_core::plan::{self as core_plan, PlanOptions, PlanResult, Scene};
use primgrasp_core::primitives::sampling::{Density, SamplingParams};
use primgrasp_core::primitives::{Candidate, Conventions, Primitive, PrimitiveShape};
use primgrasp_core::simulate::GraspState;
use primgrasp_core::sized_preshape::SizedPreshapeMode;
use primgrasp_core::workcell::{Obstacle, Workcell};

/// An obstacle as Python passes it: (name, vertices (n, 3), triangles (m, 3), position, wxyz,
/// material).
type ObstacleArg<'py> = (String, PyReadonlyArray2<'py, f64>, PyReadonlyArray2<'py, i64>, [f64; 3], [f64; 4], String);

fn triangles_from(a: &PyReadonlyArray2<i64>, n: usize, what: &str) -> PyResult<Vec<[u32; 3]>> {
    let tris = a.as_array();
    if tris.ncols() != 3 {
        return Err(scene_error(format!("{what}: expected shape (m, 3), got {:?}", tris.shape())));
    }
    let mut faces = Vec::with_capacity(tris.nrows());
    for r in tris.rows() {
        if r.iter().any(|&i| i < 0 || i >= n as i64) {
            return Err(scene_error(format!("{what}: index out of range 0..{n} in {:?}", r.to_vec())));
        }
        faces.push([r[0] as u32, r[1] as u32, r[2] as u32]);
    }
    Ok(faces)
}

/// An arm as Python passes it: its model (a built-in name or a compiled `ArmModel`), and the
/// world pose of its base frame (position, wxyz).
type ArmArg<'py> = (ArmModelArg<'py>, [f64; 3], [f64; 4]);

/// An arm model: a built-in arm's name (`primgrasp_core::arm::BUILTIN_ARMS`) or an arm compiled
/// from a spec (`compile_arm`).
#[derive(FromPyObject)]
enum ArmModelArg<'py> {
    /// A built-in arm.
    Builtin(String),
    /// A compiled arm spec.
    Compiled(PyRef<'py, PyArm>),
}

impl ArmModelArg<'_> {
    /// The arm with its base frame at `base` (world).
    fn arm(&self, base: Pose, what: &str) -> PyResult<primgrasp_core::arm::SerialArm> {
        match self {
            ArmModelArg::Builtin(name) => builtin_arm(name, base, what),
            ArmModelArg::Compiled(a) => {
                let mut arm = (*a.arm).clone();
                arm.base = base;
                Ok(arm)
            }
        }
    }
}

fn build_workcell(object_pose: Option<([f64; 3], [f64; 4])>, obstacles: Vec<ObstacleArg<'_>>, arm: Option<ArmArg<'_>>) -> PyResult<Workcell> {
    let mut w = Workcell::default();
    if let Some((p, q)) = object_pose {
        w.object_pose = pose_arg(p, q, "object_pose")?;
    }
    for (i, (name, v, t, p, q, material)) in obstacles.into_iter().enumerate() {
        let verts = vertices_from(&v, &format!("obstacles[{i}].vertices"))?;
        let faces = triangles_from(&t, verts.len(), &format!("obstacles[{i}].triangles"))?;
        let pose = pose_arg(p, q, &format!("obstacles[{i}]"))?;
        w.obstacles.push(Obstacle::new(&name, verts, faces, pose, &material).map_err(|e| scene_error(e.to_string()))?);
    }
    if let Some((model, p, q)) = arm {
        w.arm = Some(model.arm(pose_arg(p, q, "arm")?, "arm.name")?);
    }
    Ok(w)
}

/// The largest coordinate (m) accepted for positions and vertices: 10 km, far beyond any
/// workcell, and small enough that squared distances stay exact to well under a micrometre.
const MAX_COORDINATE: f64 = 1e4;

/// How far from 1 a quaternion's norm may be (it is then normalised), as in the scene files:
/// enough for values written with four decimals.
const QUATERNION_NORM_TOL: f64 = 1e-3;

/// A pose from Python's (position, wxyz), checked as the scene files are: finite coordinates
/// within [`MAX_COORDINATE`], a unit quaternion within [`QUATERNION_NORM_TOL`].
fn pose_arg(position: [f64; 3], wxyz: [f64; 4], what: &str) -> PyResult<Pose> {
    if !position.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE) {
        return Err(scene_error(format!("{what}.position: expected finite metres within {MAX_COORDINATE:e} of the origin, got {position:?}")));
    }
    Ok(pose_from_wxyz(position, unit_wxyz(wxyz, &format!("{what}.wxyz"))?))
}

/// `wxyz` normalised, with w >= 0 (q and -q are one rotation), when its norm is within
/// [`QUATERNION_NORM_TOL`] of 1: the one quaternion check of the bindings and the scene files.
fn unit_wxyz(wxyz: [f64; 4], what: &str) -> PyResult<[f64; 4]> {
    let norm = wxyz.iter().map(|c| c * c).sum::<f64>().sqrt();
    if !(norm - 1.0).abs().le(&QUATERNION_NORM_TOL) {
        return Err(scene_error(format!(
            "{what}: expected a unit quaternion (w, x, y, z), norm within {QUATERNION_NORM_TOL} of 1 (it is then normalised), got norm {norm:.6}"
        )));
    }
    let sign = if wxyz[0] < 0.0 { -1.0 } else { 1.0 };
    Ok(wxyz.map(|c| sign * c / norm))
}

/// `wxyz` (w, x, y, z) normalised with w >= 0; a SceneError naming `what` unless its norm is
/// within `QUATERNION_NORM_TOL` of 1.
#[pyfunction]
#[pyo3(name = "unit_quaternion", signature = (wxyz, what = "wxyz"))]
fn py_unit_quaternion(wxyz: [f64; 4], what: &str) -> PyResult<[f64; 4]> {
    unit_wxyz(wxyz, what)
}

/// `"a, b or c"`: a list of names as the error messages write it.
fn or_list(names: &[&str]) -> String {
    match names.split_last() {
        Some((last, [])) => (*last).to_owned(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// A primitive as Python passes it: (type, dimensions, position, wxyz).
type PrimitiveArg = (String, Vec<f64>, [f64; 3], [f64; 4]);
/// Sampling parameters as Python passes them: (planes, divisions, rotations, flips, box planes).
type SamplingArg = (u32, u32, u32, u32, Option<[u32; 3]>);

// The error classes of `primgrasp.errors` (each a `PrimgraspError`, a `ValueError`), imported
// when first raised: every error of these bindings is one of them, by domain.
pyo3::import_exception!(primgrasp.errors, SceneError);
pyo3::import_exception!(primgrasp.errors, HandError);
pyo3::import_exception!(primgrasp.errors, PlanError);
pyo3::import_exception!(primgrasp.errors, QualityError);

/// A scene input (mesh, primitives, sampling, materials, workcell, arm) that is not valid.
fn scene_error(msg: impl Into<String>) -> PyErr {
    SceneError::new_err(msg.into())
}

/// A hand (built-in name and parameters, spec, preshape name) that is not valid.
fn hand_error(msg: impl Into<String>) -> PyErr {
    HandError::new_err(msg.into())
}

/// A planner option (density, conventions, threads, friction edges, limits) that is not valid.
fn plan_error(msg: impl Into<String>) -> PyErr {
    PlanError::new_err(msg.into())
}

/// A core plan error as its domain's class: sampling and materials belong to the scene, the
/// rest (options, the candidate limit, a cancelled plan) to the planner.
fn from_plan_error(e: core_plan::PlanError) -> PyErr {
    use core_plan::PlanError as E;
    match e {
        E::Sampling(_) | E::Material(_) => scene_error(e.to_string()),
        _ => plan_error(e.to_string()),
    }
}

fn primitive_from_arg(i: usize, (kind, dims, position, wxyz): &PrimitiveArg) -> PyResult<Primitive> {
    let need = |n: usize| -> PyResult<()> {
        if dims.len() == n {
            Ok(())
        } else {
            Err(scene_error(format!("primitives[{i}]: a {kind} takes {n} dimensions, got {}", dims.len())))
        }
    };
    let shape = match kind.as_str() {
        "box" => {
            need(3)?;
            PrimitiveShape::Box { size: [dims[0], dims[1], dims[2]] }
        }
        "sphere" => {
            need(1)?;
            PrimitiveShape::Sphere { radius: dims[0] }
        }
        "cylinder" => {
            need(2)?;
            PrimitiveShape::Cylinder { radius: dims[0], height: dims[1] }
        }
        "cone" => {
            need(2)?;
            PrimitiveShape::Cone { radius: dims[0], height: dims[1] }
        }
        other => return Err(scene_error(format!("primitives[{i}].type: expected {}, got {other:?}", or_list(&PrimitiveShape::KINDS)))),
    };
    if let Some(d) = dims.iter().find(|d| !(d.is_finite() && **d > 0.0 && **d <= MAX_COORDINATE)) {
        return Err(scene_error(format!("primitives[{i}]: dimensions must be finite, > 0 and at most {MAX_COORDINATE:e} m, got {d}")));
    }
    Ok(Primitive { shape, pose: pose_arg(*position, *wxyz, &format!("primitives[{i}]"))? })
}

fn density_from(name: &str) -> PyResult<Density> {
    Density::from_name(name).ok_or_else(|| plan_error(format!("density: expected {}, got {name:?}", or_list(&Density::ALL.map(Density::name)))))
}

fn conventions_from(name: &str) -> PyResult<Conventions> {
    Conventions::from_name(name).ok_or_else(|| plan_error(format!("conventions: expected {}, got {name:?}", Conventions::NAMES.join(" or "))))
}

fn overrides_from(overrides: Vec<Option<SamplingArg>>) -> Vec<Option<SamplingParams>> {
    overrides
        .into_iter()
        .map(|o| {
            o.map(|(p, d, r, f, b)| {
                let s = SamplingParams::new(p, d, r, f);
                match b {
                    Some(b) => s.with_box_planes(b),
                    None => s,
                }
            })
        })
        .collect()
}

fn pose_dict<'py>(py: Python<'py>, pose: &Pose) -> PyResult<Bound<'py, PyDict>> {
    let (p, q) = pose_to_wxyz(pose);
    let d = PyDict::new(py);
    d.set_item("position", p.to_vec())?;
    d.set_item("wxyz", q.to_vec())?;
    Ok(d)
}

fn v3(v: &Vec3) -> Vec<f64> {
    vec![v.x, v.y, v.z]
}

fn candidate_dict<'py>(py: Python<'py>, c: &Candidate) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("primitive", c.primitive)?;
    d.set_item("preshape", c.preshape.name())?;
    let start = PyDict::new(py);
    start.set_item("position", v3(&c.position.coords))?;
    start.set_item("approach", v3(&c.approach))?;
    start.set_item("thumb", v3(&c.thumb))?;
    d.set_item("start", start)?;
    Ok(d)
}

fn link_poses_dict<'py>(py: Python<'py>, hand: &HandModel, palm: &Pose, joints: &HandState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (id, local) in hand.link_poses(joints) {
        d.set_item(hand.link_name(id), pose_dict(py, &(palm * local))?)?;
    }
    Ok(d)
}

fn grasp_dict<'py>(py: Python<'py>, hand: &HandModel, g: &GraspState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("quality", g.quality)?;
    d.set_item("pose", pose_dict(py, &g.palm_pose)?)?;
    let joints = PyDict::new(py);
    for (name, value) in hand.joint_values(&g.joints) {
        joints.set_item(name, value)?;
    }
    d.set_item("joints", joints)?;
    let contacts = PyList::empty(py);
    for c in &g.contacts {
        let cd = PyDict::new(py);
        cd.set_item("link", hand.link_name(c.link))?;
        cd.set_item(
            "body",
            match c.body {
                primgrasp_core::collision::BodyKind::Object => "object".to_owned(),
                primgrasp_core::collision::BodyKind::Obstacle(i) => format!("obstacle{i}"),
            },
        )?;
        cd.set_item("point", v3(&c.point.coords))?;
        cd.set_item("normal", v3(&c.normal))?;
        cd.set_item("friction", c.friction)?;
        contacts.append(cd)?;
    }
    d.set_item("contacts", contacts)?;
    d.set_item("link_poses", link_poses_dict(py, hand, &g.palm_pose, &g.joints)?)?;
    d.set_item("arm_joints", g.arm_joints.clone())?;
    Ok(d)
}

fn result_dict<'py>(py: Python<'py>, hand: &HandModel, r: &PlanResult) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let cands = PyList::empty(py);
    for (c, t) in r.candidates.iter().zip(&r.trials) {
        let d = candidate_dict(py, c)?;
        d.set_item("outcome", t.outcome.name())?;
        d.set_item("backoff_steps", t.backoff_steps)?;
        d.set_item("approach_distance", t.approach_distance)?;
        d.set_item("preshape_aperture", t.preshape_aperture)?;
        match &t.grasp {
            Some(g) => d.set_item("grasp", grasp_dict(py, hand, g)?)?,
            None => d.set_item("grasp", py.None())?,
        }
        cands.append(d)?;
    }
    out.set_item("candidates", cands)?;
    out.set_item("ranking", r.ranking.clone())?;
    let s = PyDict::new(py);
    s.set_item("tested", r.summary.tested)?;
    s.set_item("force_closure", r.summary.force_closure)?;
    s.set_item("seconds", r.summary.seconds)?;
    let outcomes = PyDict::new(py);
    for (o, n) in &r.summary.outcomes {
        outcomes.set_item(o.name(), n)?;
    }
    s.set_item("outcomes", outcomes)?;
    s.set_item("sized_tried", r.summary.sized_tried)?;
    s.set_item("sized_rescued", r.summary.sized_rescued)?;
    out.set_item("summary", s)?;
    Ok(out)
}

fn build_hand(base: Option<&PyHand>, link_materials: Vec<(String, String)>) -> PyResult<HandModel> {
    let mut hand = match base {
        Some(h) => (*h.model).clone(),
        None => barrett_bh8(),
    };
    for (link, material) in link_materials {
        if link == "*" {
            hand.set_material(&material);
            continue;
        }
        let names = hand.link_names().join(", ");
        let l = hand.link_by_name_mut(&link).ok_or_else(|| scene_error(format!("hand.materials: no link {link:?}; links: {names}")))?;
        l.material = material;
    }
    Ok(hand)
}

/// A hand model compiled by the core: immutable, shared by every plan that uses it.
#[pyclass(name = "Hand", frozen, module = "primgrasp._core")]
struct PyHand {
    model: Arc<HandModel>,
}

fn piece_dict<'py>(py: Python<'py>, p: &primgrasp_core::hand::ConvexPiece) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let shape = p.shape.as_ref();
    let mut pose = p.local;
    if let Some(c) = shape.as_cuboid() {
        d.set_item("type", "box")?;
        d.set_item("half_extents", v3(&c.half_extents))?;
    } else if let Some(b) = shape.as_ball() {
        d.set_item("type", "sphere")?;
        d.set_item("radius", b.radius)?;
    } else if let Some(c) = shape.as_capsule() {
        d.set_item("type", "capsule")?;
        d.set_item("radius", c.radius)?;
        d.set_item("half_length", c.half_height())?;
    } else if let Some(c) = shape.as_cylinder() {
        // parry's cylinder runs along its y; the spec's along z (link.rs turned it by +90 deg).
        d.set_item("type", "cylinder")?;
        d.set_item("radius", c.radius)?;
        d.set_item("half_length", c.half_height)?;
        pose *= Pose::rotation(Vec3::x() * -std::f64::consts::FRAC_PI_2);
    } else {
        d.set_item("type", "convex")?;
        d.set_item("vertices", p.vertices.iter().map(|v| v3(&(pose.inverse() * v).coords)).collect::<Vec<_>>())?;
    }
    d.set_item("pose", pose_dict(py, &pose)?)?;
    Ok(d)
}

#[pymethods]
impl PyHand {
    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }

    /// Where it came from (`builtin:NAME` or a file).
    #[getter]
    fn source(&self) -> String {
        self.model.source.clone()
    }

    /// Link names, in link order (the root first).
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.model.link_names()
    }

    /// Names of the moving joints, in joint order (the keys of a grasp's `joints`).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joints.iter().filter(|j| j.moves()).map(|j| j.name.clone()).collect()
    }

    /// The joint table, in joint order (fixed joints included): each a dict with `name`,
    /// `type` (revolute, prismatic or fixed; the Barrett's DH joints are revolute), `parent` and
    /// `child` link names, `lower` and `upper` (rad or m), `dof` (name or None), `scale`,
    /// `offset` (`q = scale * q_dof + offset`) and `breakaway`.
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        use primgrasp_core::hand::JointMotion;
        let m = &self.model;
        let out = PyList::empty(py);
        for j in &m.joints {
            let d = PyDict::new(py);
            d.set_item("name", &j.name)?;
            let kind = match j.motion {
                JointMotion::Revolute(_) | JointMotion::Dh(_) => "revolute",
                JointMotion::Prismatic(_) => "prismatic",
                JointMotion::Fixed => "fixed",
            };
            d.set_item("type", kind)?;
            d.set_item("parent", &m.links[j.parent].name)?;
            d.set_item("child", &m.links[j.child].name)?;
            d.set_item("lower", j.lower)?;
            d.set_item("upper", j.upper)?;
            d.set_item("dof", j.dof.map(|k| m.dofs[k].name.clone()))?;
            d.set_item("scale", j.scale)?;
            d.set_item("offset", j.offset)?;
            d.set_item("breakaway", j.breakaway)?;
            // the joint frame in the parent link frame, and the motion in that frame: child =
            // parent @ origin @ M(q), M a rotation about / translation along `axis`, or DH
            match &j.origin {
                Some(o) => d.set_item("origin", pose_dict(py, o)?)?,
                None => d.set_item("origin", py.None())?,
            }
            match &j.motion {
                JointMotion::Revolute(a) | JointMotion::Prismatic(a) => {
                    d.set_item("axis", v3(a.as_ref()))?;
                }
                JointMotion::Dh(dh) => {
                    let t = PyDict::new(py);
                    t.set_item("theta0", dh.theta0)?;
                    t.set_item("d", dh.d)?;
                    t.set_item("a", dh.a)?;
                    t.set_item("alpha", dh.alpha)?;
                    d.set_item("dh", t)?;
                }
                JointMotion::Fixed => {}
            }
            out.append(d)?;
        }
        Ok(out)
    }

    /// DOF names.
    #[getter]
    fn dof_names(&self) -> Vec<String> {
        self.model.dofs.iter().map(|d| d.name.clone()).collect()
    }

    /// Closing speed per DOF (name -> speed; 0: does not close).
    #[getter]
    fn close_speeds(&self) -> Vec<(String, f64)> {
        self.model.dofs.iter().map(|d| (d.name.clone(), d.close_speed)).collect()
    }

    /// The preshapes the hand has (names of `Preshape`), in the paper's order.
    #[getter]
    fn preshape_names(&self) -> Vec<&'static str> {
        Preshape::ALL.iter().filter(|p| self.model.preshapes[p.index()].is_some()).map(|p| p.name()).collect()
    }

    /// The start distance from the primitive (m) the hand asks for, if any.
    #[getter]
    fn standoff(&self) -> Option<f64> {
        self.model.standoff
    }

    /// Every link's material, in link order.
    #[getter]
    fn link_materials(&self) -> Vec<(String, String)> {
        self.model.links.iter().map(|l| (l.name.clone(), l.material.clone())).collect()
    }

    /// The preshape a rule asking for `name` gets on this hand (itself, or its fallback).
    fn preshape_used(&self, name: &str) -> PyResult<&'static str> {
        let p = Preshape::from_name(name).ok_or_else(|| hand_error(format!("preshape: unknown {name:?}")))?;
        Ok(self.model.preshape_used(p).unwrap_or(p).name())
    }

    /// Joint values (name -> rad or m) of the open state of preshape `name`.
    fn preshape_joints(&self, name: &str) -> PyResult<Vec<(String, f64)>> {
        let p = Preshape::from_name(name).ok_or_else(|| hand_error(format!("preshape: unknown {name:?}")))?;
        Ok(self.model.joint_values(self.model.open_state(p)))
    }

    /// Each link's collision pieces: a list of (link name, [piece dict]) in link order; a piece
    /// dict has `type` (box, sphere, capsule, cylinder, convex), its sizes (m) and `pose` in
    /// the link frame, as in the hand spec.
    fn geometry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for l in &self.model.links {
            let pieces = PyList::empty(py);
            for p in &l.pieces {
                pieces.append(piece_dict(py, p)?)?;
            }
            out.append((l.name.clone(), pieces))?;
        }
        Ok(out)
    }

    /// Link poses (name -> {position, wxyz}) with the palm frame at (`position`, `wxyz`) and
    /// joint values `joints` (name -> rad or m; missing joints take the open value of the
    /// hand's first preshape).
    fn link_poses<'py>(&self, py: Python<'py>, position: [f64; 3], wxyz: [f64; 4], joints: std::collections::HashMap<String, f64>) -> PyResult<Bound<'py, PyDict>> {
        let base = self.model.open_state(Preshape::Cylindrical);
        let st = self.model.state_with(base, &joints);
        link_poses_dict(py, &self.model, &pose_arg(position, wxyz, "pose")?, &st)
    }

    /// The number of link pairs checked against each other while closing from preshape `name`
    /// (pairs joined by a joint, excluded by the file, or touching when open are not).
    fn self_collision_pairs(&self, name: &str) -> PyResult<Vec<(String, String)>> {
        let p = Preshape::from_name(name).ok_or_else(|| hand_error(format!("preshape: unknown {name:?}")))?;
        let cm = primgrasp_core::closing::ClosingModel::new(&self.model, primgrasp_core::simulate::SimSettings::default().gap);
        let names = self.model.link_names();
        Ok(cm.pairs(self.model.preshape_used(p).unwrap_or(p)).iter().map(|&(a, b)| (names[a].clone(), names[b].clone())).collect())
    }

    fn __repr__(&self) -> String {
        format!("Hand({:?}, {} links, {} DOFs)", self.model.name, self.model.links.len(), self.model.dofs.len())
    }
}

/// A built-in hand by name (`barrett_bh8`, `parallel_jaw`); `parallel_jaw` takes sizes (m):
/// `stroke`, `finger_length`, `pad_width`, `pad_length`, `finger_thickness`, `palm_size`.
#[pyfunction]
#[pyo3(signature = (name, *, params=None))]
fn builtin_hand(name: &str, params: Option<std::collections::HashMap<String, Vec<f64>>>) -> PyResult<PyHand> {
    use primgrasp_core::hand::{parallel_jaw, ParallelJawParams};
    let params = params.unwrap_or_default();
    if name == primgrasp_core::hand::parallel_jaw::NAME && !params.is_empty() {
        let mut p = ParallelJawParams::default();
        for (k, v) in &params {
            let one = || -> PyResult<f64> {
                if v.len() == 1 {
                    Ok(v[0])
                } else {
                    Err(hand_error(format!("{k}: expected one number, got {}", v.len())))
                }
            };
            match k.as_str() {
                "stroke" => p.stroke = one()?,
                "finger_length" => p.finger_length = one()?,
                "pad_width" => p.pad_width = one()?,
                "pad_length" => p.pad_length = one()?,
                "finger_thickness" => p.finger_thickness = one()?,
                "palm_size" if v.len() == 3 => p.palm_size = [v[0], v[1], v[2]],
                "palm_size" => return Err(hand_error(format!("palm_size: expected 3 numbers, got {}", v.len()))),
                other => {
                    return Err(hand_error(format!(
                        "{other}: unknown parallel_jaw parameter; expected stroke, finger_length, pad_width, pad_length, finger_thickness or palm_size"
                    )))
                }
            }
        }
        return Ok(PyHand { model: Arc::new(parallel_jaw(&p).map_err(|e| hand_error(e.to_string()))?) });
    }
    if !params.is_empty() {
        return Err(hand_error(format!("hand {name:?} takes no parameters")));
    }
    primgrasp_core::hand::builtin(name)
        .map(|m| PyHand { model: Arc::new(m) })
        .ok_or_else(|| hand_error(format!("no built-in hand {name:?}; expected one of {}", primgrasp_core::hand::BUILTIN_HANDS.join(", "))))
}

/// Compile a hand spec (`docs/hand-spec.md`) given as JSON text. Errors name the field.
#[pyfunction]
fn compile_hand(spec_json: &str) -> PyResult<PyHand> {
    let spec = HandSpec::from_json(spec_json).map_err(|e| hand_error(e.to_string()))?;
    let model = spec.compile().map_err(|e| hand_error(e.to_string()))?;
    Ok(PyHand { model: Arc::new(model) })
}

fn vertices_from(a: &PyReadonlyArray2<f64>, what: &str) -> PyResult<Vec<Pt3>> {
    let a = a.as_array();
    if a.ncols() != 3 {
        return Err(scene_error(format!("{what}: expected shape (n, 3), got {:?}", a.shape())));
    }
    if let Some((i, r)) = a.rows().into_iter().enumerate().find(|(_, r)| !r.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE)) {
        return Err(scene_error(format!("{what}[{i}]: expected finite metres within {MAX_COORDINATE:e} of the origin, got {:?}", r.to_vec())));
    }
    Ok(a.rows().into_iter().map(|r| Pt3::new(r[0], r[1], r[2])).collect())
}

/// A scene compiled once for the core, as MuJoCo compiles an `MjModel`: the object's mesh
/// (with its bounding-volume hierarchy and normals), its primitives, material, mass and centre
/// of gravity, the hand with its link materials, the friction table and the workcell. Immutable;
/// plan it any number of times with [`plan_scene`].
#[pyclass(name = "CompiledScene", module = "primgrasp._core", frozen)]
struct PyCompiledScene {
    scene: Arc<Scene>,
}

#[pymethods]
impl PyCompiledScene {
    /// Vertices of the object's mesh.
    #[getter]
    fn n_vertices(&self) -> usize {
        self.scene.object.mesh.vertices().len()
    }

    /// Triangles of the object's mesh.
    #[getter]
    fn n_triangles(&self) -> usize {
        self.scene.object.mesh.indices().len()
    }

    /// Primitives of the object.
    #[getter]
    fn n_primitives(&self) -> usize {
        self.scene.object.primitives.len()
    }

    /// Obstacles of the workcell (a table is one).
    #[getter]
    fn n_obstacles(&self) -> usize {
        self.scene.workcell.obstacles.len()
    }

    /// The hand's model name.
    #[getter]
    fn hand_name(&self) -> String {
        self.scene.hand.name.clone()
    }

    /// Whether the workcell has an arm.
    #[getter]
    fn has_arm(&self) -> bool {
        self.scene.workcell.arm.is_some()
    }

    fn __repr__(&self) -> String {
        format!(
            "CompiledScene({} vertices, {} triangles, {} primitives, hand {}, {} obstacles, {})",
            self.n_vertices(),
            self.n_triangles(),
            self.n_primitives(),
            self.hand_name(),
            self.n_obstacles(),
            if self.has_arm() { "an arm" } else { "no arm" }
        )
    }
}

/// Compile a scene for the core (see `CompiledScene`): every check of the mesh, the
/// primitives, the friction table, the workcell and the hand happens here, once.
#[pyfunction]
#[pyo3(signature = (vertices, triangles, primitives, material, mass, cog, *, link_materials=vec![], friction_pairs=vec![], object_pose=None, obstacles=vec![], arm=None, hand=None))]
#[allow(clippy::too_many_arguments)]
fn compile_scene<'py>(
    vertices: PyReadonlyArray2<'py, f64>,
    triangles: PyReadonlyArray2<'py, i64>,
    primitives: Vec<PrimitiveArg>,
    material: String,
    mass: f64,
    cog: [f64; 3],
    link_materials: Vec<(String, String)>,
    friction_pairs: Vec<(String, String, f64)>,
    object_pose: Option<([f64; 3], [f64; 4])>,
    obstacles: Vec<ObstacleArg<'py>>,
    arm: Option<ArmArg<'py>>,
    hand: Option<PyRef<'py, PyHand>>,
) -> PyResult<PyCompiledScene> {
    let verts = vertices_from(&vertices, "vertices")?;
    let faces = triangles_from(&triangles, verts.len(), "triangles")?;
    let prims = primitives.iter().enumerate().map(|(i, p)| primitive_from_arg(i, p)).collect::<PyResult<Vec<_>>>()?;
    if !cog.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE) {
        return Err(scene_error(format!("cog: expected finite metres within {MAX_COORDINATE:e} of the origin, got {cog:?}")));
    }
    let object = GraspObject::new("object", verts, faces, prims, &material, mass, Pt3::new(cog[0], cog[1], cog[2]))
        .map_err(|e| scene_error(e.to_string()))?;
    let mut friction = FrictionTable::default();
    for (a, b, mu) in friction_pairs {
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(scene_error(format!("friction ({a}, {b}): must be finite and >= 0, got {mu}")));
        }
        friction.set(&a, &b, mu);
    }
    let workcell = build_workcell(object_pose, obstacles, arm)?;
    let scene = Arc::new(Scene { hand: build_hand(hand.as_deref(), link_materials)?, object, friction, workcell });
    Ok(PyCompiledScene { scene })
}

/// Plan grasps of a compiled scene. Returns a dict with `candidates` (each with its start,
/// outcome, back-off steps and grasp), `ranking` (indices of the force-closure candidates,
/// best first) and `summary`. The GIL is released while the candidates are tested.
#[pyfunction]
#[pyo3(signature = (scene, *, density="default", conventions="paper", overrides=vec![], threads=0, friction_edges=8, quality="epsilon_l1", progress=None, max_candidates=None, sized_preshape="auto", sized_margin=primgrasp_core::sized_preshape::DEFAULT_MARGIN))]
#[allow(clippy::too_many_arguments)]
fn plan_scene<'py>(
    py: Python<'py>,
    scene: &PyCompiledScene,
    density: &str,
    conventions: &str,
    overrides: Vec<Option<SamplingArg>>,
    threads: usize,
    friction_edges: usize,
    quality: &str,
    progress: Option<Py<PyAny>>,
    max_candidates: Option<usize>,
    sized_preshape: &str,
    sized_margin: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let measure = quality_bindings::measure_from(quality, "quality")?;
    let sized_preshape = SizedPreshapeMode::from_name(sized_preshape)
        .ok_or_else(|| plan_error(format!("sized_preshape: expected {}, got {sized_preshape:?}", or_list(&SizedPreshapeMode::ALL.map(SizedPreshapeMode::name)))))?;
    let conventions = conventions_from(conventions)?;
    let scene = scene.scene.clone();
    let options = PlanOptions { density: density_from(density)?, conventions, sampling_overrides: overrides_from(overrides), threads, friction_edges, measure, max_candidates: max_candidates.unwrap_or(core_plan::DEFAULT_MAX_CANDIDATES), sized_preshape, sized_margin, ..Default::default() };
    let total = core_plan::candidates(&scene, &options).map_err(from_plan_error)?.len();
    let counter = Arc::new(AtomicUsize::new(0));
    let cancel = Arc::new(AtomicBool::new(false));
    let worker = {
        let (scene, counter, cancel, options) = (scene.clone(), counter.clone(), cancel.clone(), options.clone());
        std::thread::spawn(move || {
            let progress = |n: usize| counter.store(n, Ordering::Relaxed);
            core_plan::plan_with(&scene, &options, core_plan::PlanHooks { progress: Some(&progress), cancel: Some(&cancel), phases: None })
        })
    };
    let mut reported = usize::MAX;
    while !worker.is_finished() {
        py.detach(|| std::thread::sleep(Duration::from_millis(20)));
        let done = counter.load(Ordering::Relaxed);
        let step = py.check_signals().and_then(|_| match (&progress, done != reported) {
            (Some(cb), true) => cb.call1(py, (done, total)).map(|_| ()),
            _ => Ok(()),
        });
        if let Err(e) = step {
            // A Ctrl-C or a failing progress callback: stop the workers (each finishes the
            // candidate it is on) before handing the error back.
            cancel.store(true, Ordering::Relaxed);
            py.detach(|| worker.join()).ok();
            return Err(e);
        }
        reported = done;
    }
    let result = worker.join().map_err(|_| PyRuntimeError::new_err("the planner thread panicked"))?.map_err(from_plan_error)?;
    if let Some(cb) = &progress {
        cb.call1(py, (total, total))?;
    }
    result_dict(py, &scene.hand, &result)
}

/// The grasp candidates the rules generate for `primitives` at `density` (paper section 4).
#[pyfunction]
#[pyo3(signature = (primitives, *, density="default", overrides=vec![], conventions="paper"))]
fn generate_candidates<'py>(py: Python<'py>, primitives: Vec<PrimitiveArg>, density: &str, overrides: Vec<Option<SamplingArg>>, conventions: &str) -> PyResult<Bound<'py, PyList>> {
    let conventions = conventions_from(conventions)?;
    let prims = primitives.iter().enumerate().map(|(i, p)| primitive_from_arg(i, p)).collect::<PyResult<Vec<_>>>()?;
    let mut ov = overrides_from(overrides);
    if ov.is_empty() {
        ov = vec![None; prims.len()];
    }
    if ov.len() != prims.len() {
        return Err(scene_error(format!("overrides: expected {} entries, got {}", prims.len(), ov.len())));
    }
    let cands = primgrasp_core::primitives::rules::generate_all_with(&prims, density_from(density)?, &ov, conventions).map_err(|e| scene_error(e.to_string()))?;
    let out = PyList::empty(py);
    for c in &cands {
        out.append(candidate_dict(py, c)?)?;
    }
    Ok(out)
}

/// The paper's sampling rules (`SamplingParams::validate`) for a primitive of type `kind`:
/// None when the counts are valid, else (field, rule) for the first that breaks a rule
/// (`field` is `planes`, `box_planes[i]`, `divisions`, `rotations` or `flips`). Counts
/// outside 0..2^32 are checked as 0, which breaks every rule.
#[pyfunction]
#[pyo3(signature = (kind, planes, divisions, rotations, flips, box_planes=None))]
fn sampling_rule_error(kind: &str, planes: i64, divisions: i64, rotations: i64, flips: i64, box_planes: Option<[i64; 3]>) -> PyResult<Option<(String, String)>> {
    use primgrasp_core::primitives::sampling::SamplingError as E;
    let count = |v: i64| u32::try_from(v).unwrap_or(0);
    // Only the kind matters to the rules (the multiple-of-3 rule); the sizes are placeholders.
    let shape = match kind {
        "box" => PrimitiveShape::Box { size: [1.0; 3] },
        "sphere" => PrimitiveShape::Sphere { radius: 1.0 },
        "cylinder" => PrimitiveShape::Cylinder { radius: 1.0, height: 1.0 },
        "cone" => PrimitiveShape::Cone { radius: 1.0, height: 1.0 },
        other => return Err(scene_error(format!("type: expected {}, got {other:?}", or_list(&PrimitiveShape::KINDS)))),
    };
    let mut s = SamplingParams::new(count(planes), count(divisions), count(rotations), count(flips));
    if let Some(b) = box_planes {
        s = s.with_box_planes(b.map(count));
    }
    let Err(e) = s.validate(&shape) else { return Ok(None) };
    let axis = |a: &str| ["x", "y", "z"].iter().position(|x| *x == a).unwrap_or(0);
    let (field, raw) = match &e {
        E::Planes(_) => ("planes".to_owned(), planes),
        E::BoxPlanes { axis: a, .. } => (format!("box_planes[{}]", axis(a)), box_planes.map_or(planes, |b| b[axis(a)])),
        E::Divisions(_) => ("divisions".to_owned(), divisions),
        E::Rotations(_) | E::RotationsMultipleOfThree { .. } => ("rotations".to_owned(), rotations),
        _ => ("flips".to_owned(), flips),
    };
    // The rule alone ("must be odd and >= 1, got 2"): the field is named apart, and the core's
    // message quotes the u32 it checked where the count as written is wanted.
    let msg = e.to_string();
    let rule = msg.find("must").map_or(msg.as_str(), |i| &msg[i..]);
    let msg = rule.rsplit_once(" (got ").map_or(rule.to_owned(), |(head, _)| format!("{head}, got {raw}"));
    Ok(Some((field, msg)))
}

/// The largest distance (m) from `cog` (3,) to a vertex of `vertices` (n, 3): the object's
/// torque scale (`GraspObject::max_radius`, the `max_radius` of the quality functions).
#[pyfunction]
fn object_max_radius(vertices: PyReadonlyArray2<'_, f64>, cog: [f64; 3]) -> PyResult<f64> {
    let verts = vertices_from(&vertices, "vertices")?;
    Ok(primgrasp_core::object::max_radius(&verts, &Pt3::new(cog[0], cog[1], cog[2])))
}

/// The automatic sampling parameters of one primitive: a dict with `planes`, `divisions`,
/// `rotations`, `flips` and `box_planes`.
#[pyfunction]
#[pyo3(signature = (primitive, *, density="default"))]
fn automatic_sampling<'py>(py: Python<'py>, primitive: PrimitiveArg, density: &str) -> PyResult<Bound<'py, PyDict>> {
    let p = primitive_from_arg(0, &primitive)?;
    let s = SamplingParams::automatic(&p.shape, density_from(density)?);
    let d = PyDict::new(py);
    d.set_item("planes", s.planes)?;
    d.set_item("divisions", s.divisions)?;
    d.set_item("rotations", s.rotations)?;
    d.set_item("flips", s.flips)?;
    d.set_item("box_planes", s.box_planes.map(|b| b.to_vec()))?;
    Ok(d)
}

/// A built-in arm (`primgrasp_core::arm::BUILTIN_ARMS`) with its base at `base`.
fn builtin_arm(name: &str, base: Pose, what: &str) -> PyResult<primgrasp_core::arm::SerialArm> {
    match name {
        primgrasp_core::arm::puma560::NAME => Ok(primgrasp_core::arm::puma560(base)),
        other => Err(scene_error(format!("{what}: expected {}, got {other:?}", or_list(&primgrasp_core::arm::BUILTIN_ARMS)))),
    }
}

fn arm_joints_checked(arm: &primgrasp_core::arm::SerialArm, q: &[f64]) -> PyResult<()> {
    if q.len() != arm.dof() {
        return Err(scene_error(format!("joints: {} takes {} values, got {}", arm.name, arm.dof(), q.len())));
    }
    Ok(())
}

/// A serial arm compiled from an arm spec (docs/arms.md), its base frame at the origin (the
/// scene places it): pass it wherever an arm's name goes (`plan`, `reach_checker`, `arm_links`,
/// `arm_palm_pose`, `arm_inverse`).
#[pyclass(name = "ArmModel", frozen, module = "primgrasp._core")]
struct PyArm {
    arm: Arc<primgrasp_core::arm::SerialArm>,
}

#[pymethods]
impl PyArm {
    /// The arm's name.
    #[getter]
    fn name(&self) -> String {
        self.arm.name.clone()
    }

    /// Number of moving joints.
    #[getter]
    fn dof(&self) -> usize {
        self.arm.dof()
    }

    /// The home configuration (rad or m per joint).
    #[getter]
    fn home(&self) -> Vec<f64> {
        self.arm.home.clone()
    }

    /// The joint limits (lower, upper) per joint (rad, or m for a prismatic joint).
    #[getter]
    fn limits(&self) -> Vec<(f64, f64)> {
        self.arm.joints.iter().map(|j| (j.lower, j.upper)).collect()
    }

    /// The names of the arm's links: the root, then each moving joint's child (fixed links are
    /// merged into them).
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.arm.links.iter().map(|l| l.name.clone()).collect()
    }

    /// The flange (last link) to the tool frame: (position, wxyz).
    #[getter]
    fn tool(&self) -> ([f64; 3], [f64; 4]) {
        pose_to_wxyz(&self.arm.tool)
    }

    fn __repr__(&self) -> String {
        format!("ArmModel({:?}, {} joints)", self.arm.name, self.arm.dof())
    }
}

/// Compile an arm spec (JSON text, docs/arms.md); errors name the spec field.
#[pyfunction]
fn compile_arm(spec_json: &str) -> PyResult<PyArm> {
    let spec = primgrasp_core::arm::ArmSpec::from_json(spec_json).map_err(|e| scene_error(e.to_string()))?;
    let arm = spec.compile(Pose::identity()).map_err(|e| scene_error(e.to_string()))?;
    Ok(PyArm { arm: Arc::new(arm) })
}

/// World pose (position, wxyz) of an arm's tool frame (the palm frame before the hand's mount)
/// with base pose (`position`, `wxyz`) at joint values `q` (rad).
#[pyfunction]
fn arm_palm_pose(model: ArmModelArg<'_>, position: [f64; 3], wxyz: [f64; 4], q: Vec<f64>) -> PyResult<([f64; 3], [f64; 4])> {
    let arm = model.arm(pose_from_wxyz(position, wxyz), "arm")?;
    arm_joints_checked(&arm, &q)?;
    Ok(pose_to_wxyz(&arm.tool_pose(&q)))
}

/// The links of an arm at joint values `q`: a list of (name, pieces, position, wxyz), each
/// piece a vertex list (link frame, m), poses in the world.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn arm_links(model: ArmModelArg<'_>, position: [f64; 3], wxyz: [f64; 4], q: Vec<f64>) -> PyResult<Vec<(String, Vec<Vec<Vec<f64>>>, [f64; 3], [f64; 4])>> {
    let arm = model.arm(pose_from_wxyz(position, wxyz), "arm")?;
    arm_joints_checked(&arm, &q)?;
    let frames = arm.forward(&q);
    Ok(arm
        .links
        .iter()
        .zip(&frames)
        .map(|(l, f)| {
            let (p, r) = pose_to_wxyz(f);
            (l.name.clone(), l.pieces.iter().map(|pc| pc.vertices.iter().map(|v| v3(&v.coords)).collect()).collect(), p, r)
        })
        .collect())
}

/// Every inverse-kinematics solution (rad) of an arm for a world tool pose, within the limits
/// and deduplicated, in lexicographic order (the closed form for the Puma; for other arms the
/// numeric solver from `reference` (default: home), home and random seeds).
#[pyfunction]
#[pyo3(signature = (model, position, wxyz, palm_position, palm_wxyz, reference=None))]
fn arm_inverse(model: ArmModelArg<'_>, position: [f64; 3], wxyz: [f64; 4], palm_position: [f64; 3], palm_wxyz: [f64; 4], reference: Option<Vec<f64>>) -> PyResult<Vec<Vec<f64>>> {
    let arm = model.arm(pose_from_wxyz(position, wxyz), "arm")?;
    let target = pose_from_wxyz(palm_position, palm_wxyz);
    match reference {
        Some(r) => {
            arm_joints_checked(&arm, &r)?;
            Ok(arm.inverse_near(&target, &r))
        }
        None => Ok(arm.inverse(&target)),
    }
}

/// The arm, hand and bodies of one workcell scene for reach planning (core
/// `arm::reach::ReachWorld`): built once, then asked about many configurations and whole motions
/// in one call each. Joint arrays are (n, dof) float64, rad; poses are (position, wxyz), the
/// palm's in the object frame unless a method says world.
#[pyclass(name = "ReachChecker", frozen, module = "primgrasp._core")]
struct PyReachChecker {
    inner: Arc<primgrasp_core::arm::reach::ReachWorld>,
}

/// What the arm carries, made by `ReachChecker.free_load` or `ReachChecker.carry_load`.
#[pyclass(name = "ReachLoad", frozen, module = "primgrasp._core")]
struct PyReachLoad {
    inner: primgrasp_core::arm::reach::Load,
}

fn joint_rows(a: &PyReadonlyArray2<f64>, dof: usize, what: &str) -> PyResult<Vec<Vec<f64>>> {
    let a = a.as_array();
    if a.ncols() != dof {
        return Err(plan_error(format!("{what}: expected shape (n, {dof}), got {:?}", a.shape())));
    }
    if !a.iter().all(|x| x.is_finite()) {
        return Err(plan_error(format!("{what}: expected finite joint values (rad)")));
    }
    Ok(a.rows().into_iter().map(|r| r.to_vec()).collect())
}

fn steps_checked(joint_step: f64, palm_step: f64) -> PyResult<()> {
    if !(joint_step.is_finite() && joint_step > 0.0 && palm_step.is_finite() && palm_step > 0.0) {
        return Err(plan_error(format!("joint_step, palm_step: must be finite and > 0, got {joint_step}, {palm_step}")));
    }
    Ok(())
}

fn rows_array<'py>(py: Python<'py>, rows: &[Vec<f64>], cols: usize) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    use numpy::PyArrayMethods;
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    numpy::PyArray1::from_vec(py, flat).reshape([rows.len(), cols]).map_err(|e| plan_error(e.to_string()))
}

#[pymethods]
impl PyReachChecker {
    /// Number of arm joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.arm.dof()
    }

    /// The arm model's home configuration (rad).
    #[getter]
    fn home(&self) -> Vec<f64> {
        self.inner.arm.home.clone()
    }

    /// The joint limits (lower, upper) per joint (rad).
    #[getter]
    fn limits(&self) -> Vec<(f64, f64)> {
        self.inner.arm.joints.iter().map(|j| (j.lower, j.upper)).collect()
    }

    /// The arm link pairs (indices) checked for self-collision.
    #[getter]
    fn self_pairs(&self) -> Vec<(usize, usize)> {
        self.inner.self_pairs().to_vec()
    }

    /// The load of the hand open at `preshape` with joint overrides `joints` (name -> value),
    /// checked against the object and every obstacle.
    #[pyo3(signature = (preshape, joints=std::collections::HashMap::new()))]
    fn free_load(&self, preshape: &str, joints: std::collections::HashMap<String, f64>) -> PyResult<PyReachLoad> {
        let p = Preshape::from_name(preshape).ok_or_else(|| plan_error(format!("preshape: unknown {preshape:?}")))?;
        let hand = &self.inner.hand;
        let st = hand.state_with(hand.open_state(p), &joints);
        Ok(PyReachLoad { inner: self.inner.free(st) })
    }

    /// The load of the hand at `joints` (name -> value; others at the open `preshape`) holding
    /// the object grasped with the palm at (`position`, `wxyz`) (object frame). With `lifting`
    /// (the grasp configuration), obstacles touched there by the hand or the object are left out.
    #[pyo3(signature = (preshape, joints, position, wxyz, lifting=None))]
    fn carry_load(&self, preshape: &str, joints: std::collections::HashMap<String, f64>, position: [f64; 3], wxyz: [f64; 4], lifting: Option<Vec<f64>>) -> PyResult<PyReachLoad> {
        let p = Preshape::from_name(preshape).ok_or_else(|| plan_error(format!("preshape: unknown {preshape:?}")))?;
        let hand = &self.inner.hand;
        let st = hand.state_with(hand.open_state(p), &joints);
        if let Some(q) = &lifting {
            arm_joints_checked(&self.inner.arm, q)?;
        }
        Ok(PyReachLoad { inner: self.inner.carrying(st, &pose_arg(position, wxyz, "grasp")?, lifting.as_deref()) })
    }

    /// Whether each configuration (row of `q`, (n, dof)) is collision-free under `load`: (n,) bools.
    fn valid(&self, load: &PyReachLoad, q: PyReadonlyArray2<'_, f64>) -> PyResult<Vec<bool>> {
        let rows = joint_rows(&q, self.inner.arm.dof(), "q")?;
        Ok(rows.iter().map(|r| self.inner.valid(&load.inner, r)).collect())
    }

    /// What collides at configuration `q` under `load`: "a / b" pairs of link or body names
    /// (empty when `q` is valid; "joint limits" when outside them).
    fn collisions(&self, load: &PyReachLoad, q: Vec<f64>) -> PyResult<Vec<String>> {
        arm_joints_checked(&self.inner.arm, &q)?;
        Ok(self.inner.collisions(&load.inner, &q))
    }

    /// Whether each straight motion `a[i] -> b[i]` ((m, dof) each) is collision-free at joint
    /// steps of at most `joint_step` (rad) and palm steps of at most `palm_step` (m): (m,) bools.
    fn motions(&self, load: &PyReachLoad, a: PyReadonlyArray2<'_, f64>, b: PyReadonlyArray2<'_, f64>, joint_step: f64, palm_step: f64) -> PyResult<Vec<bool>> {
        steps_checked(joint_step, palm_step)?;
        let (a, b) = (joint_rows(&a, self.inner.arm.dof(), "a")?, joint_rows(&b, self.inner.arm.dof(), "b")?);
        if a.len() != b.len() {
            return Err(plan_error(format!("a, b: expected the same number of rows, got {} and {}", a.len(), b.len())));
        }
        Ok(a.iter().zip(&b).map(|(x, y)| self.inner.motion_valid(&load.inner, x, y, joint_step, palm_step)).collect())
    }

    /// The index of the first segment of the waypoints `path` ((k, dof)) that is not
    /// collision-free at that resolution, or None when the whole path is.
    fn first_invalid(&self, load: &PyReachLoad, path: PyReadonlyArray2<'_, f64>, joint_step: f64, palm_step: f64) -> PyResult<Option<usize>> {
        steps_checked(joint_step, palm_step)?;
        let rows = joint_rows(&path, self.inner.arm.dof(), "path")?;
        Ok(self.inner.first_invalid(&load.inner, &rows, joint_step, palm_step))
    }

    /// The waypoints `path` ((k, dof)) with every segment subdivided to that resolution: (N, dof).
    fn interpolate<'py>(&self, py: Python<'py>, path: PyReadonlyArray2<'py, f64>, joint_step: f64, palm_step: f64) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        steps_checked(joint_step, palm_step)?;
        let rows = joint_rows(&path, self.inner.arm.dof(), "path")?;
        let mut out: Vec<Vec<f64>> = rows.first().cloned().into_iter().collect();
        for w in rows.windows(2) {
            out.extend(self.inner.interpolate(&w[0], &w[1], joint_step, palm_step).into_iter().skip(1));
        }
        rows_array(py, &out, self.inner.arm.dof())
    }

    /// The palm poses at each configuration ((n, dof)): (n, 7) rows of position (m) and wxyz, in
    /// the world (`world=True`) or the object frame.
    #[pyo3(signature = (q, world=true))]
    fn palm_poses<'py>(&self, py: Python<'py>, q: PyReadonlyArray2<'py, f64>, world: bool) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let rows = joint_rows(&q, self.inner.arm.dof(), "q")?;
        let out: Vec<Vec<f64>> = rows
            .iter()
            .map(|r| {
                let p = if world { self.inner.palm(r) } else { self.inner.palm_in_object(r) };
                let (t, w) = pose_to_wxyz(&p);
                t.iter().chain(&w).copied().collect()
            })
            .collect();
        rows_array(py, &out, 7)
    }

    /// The collision-free (under `load`) IK solution nearest `reference` for the palm at
    /// (`position`, `wxyz`) (object frame), or None.
    fn configuration(&self, load: &PyReachLoad, position: [f64; 3], wxyz: [f64; 4], reference: Vec<f64>) -> PyResult<Option<Vec<f64>>> {
        arm_joints_checked(&self.inner.arm, &reference)?;
        let palm = self.inner.to_object().inverse() * pose_arg(position, wxyz, "palm")?;
        let mut sols = self.inner.arm.inverse_near(&(palm * self.inner.mount.inverse()), &reference);
        sols.retain(|q| self.inner.valid(&load.inner, q));
        Ok(self.inner.arm.nearest(&sols, &reference))
    }

    /// The straight palm line from the palm at `start` to the palm at (`position`, `wxyz`)
    /// (object frame), in steps of at most `step` (m), by IK nearest the previous configuration:
    /// (k, dof) with `start` first, or None when IK fails or jumps on the way.
    fn line<'py>(&self, py: Python<'py>, start: Vec<f64>, position: [f64; 3], wxyz: [f64; 4], step: f64) -> PyResult<Option<Bound<'py, numpy::PyArray2<f64>>>> {
        arm_joints_checked(&self.inner.arm, &start)?;
        if !(step.is_finite() && step > 0.0) {
            return Err(plan_error(format!("step: must be finite and > 0, got {step}")));
        }
        let to = self.inner.to_object().inverse() * pose_arg(position, wxyz, "palm")?;
        match self.inner.line(&start, &to, step) {
            Some(rows) => Ok(Some(rows_array(py, &rows, self.inner.arm.dof())?)),
            None => Ok(None),
        }
    }
}

/// A reach checker for an object mesh (object frame) in a workcell with an arm, carrying `hand`
/// (None: the Barrett) on its flange. Arguments as for `plan`.
#[pyfunction]
#[pyo3(signature = (vertices, triangles, *, object_pose=None, obstacles=vec![], arm, hand=None))]
fn reach_checker<'py>(
    vertices: PyReadonlyArray2<'py, f64>,
    triangles: PyReadonlyArray2<'py, i64>,
    object_pose: Option<([f64; 3], [f64; 4])>,
    obstacles: Vec<ObstacleArg<'py>>,
    arm: ArmArg<'py>,
    hand: Option<PyRef<'py, PyHand>>,
) -> PyResult<PyReachChecker> {
    let verts = vertices_from(&vertices, "vertices")?;
    let faces = triangles_from(&triangles, verts.len(), "triangles")?;
    let workcell = build_workcell(object_pose, obstacles, Some(arm))?;
    let hand = build_hand(hand.as_deref(), vec![])?;
    let inner = primgrasp_core::arm::reach::ReachWorld::new(&workcell, hand, verts, faces).map_err(|e| plan_error(e.to_string()))?;
    Ok(PyReachChecker { inner: Arc::new(inner) })
}

/// The compiled core of primgrasp.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MAX_THREADS", core_plan::MAX_THREADS)?;
    m.add("DEFAULT_MAX_CANDIDATES", core_plan::DEFAULT_MAX_CANDIDATES)?;
    m.add("KEPT_REJECTED_GRASPS", core_plan::KEPT_REJECTED_GRASPS)?;
    m.add("MAX_FRICTION_EDGES", primgrasp_core::quality::WrenchParams::MAX_EDGES)?;
    m.add_function(wrap_pyfunction!(compile_scene, m)?)?;
    m.add_function(wrap_pyfunction!(plan_scene, m)?)?;
    m.add_class::<PyCompiledScene>()?;
    m.add_function(wrap_pyfunction!(generate_candidates, m)?)?;
    m.add_function(wrap_pyfunction!(automatic_sampling, m)?)?;
    m.add_class::<PyHand>()?;
    m.add_function(wrap_pyfunction!(builtin_hand, m)?)?;
    m.add_function(wrap_pyfunction!(compile_hand, m)?)?;
    m.add("CONVENTIONS", Conventions::NAMES.to_vec())?;
    // Every name list and limit Python checks against: the core is their one home.
    m.add("DENSITIES", Density::ALL.map(Density::name).to_vec())?;
    m.add("PRIMITIVE_TYPES", PrimitiveShape::KINDS.to_vec())?;
    m.add("OUTCOMES", primgrasp_core::simulate::Outcome::ALL.map(|o| o.name()).to_vec())?;
    m.add("PRESHAPES", Preshape::ALL.map(Preshape::name).to_vec())?;
    m.add("MATERIALS", primgrasp_core::material::DEFAULT_MATERIALS.to_vec())?;
    m.add("FRICTION_TABLE", FrictionTable::default().pairs().map(|(a, b, mu)| (a.to_owned(), b.to_owned(), mu)).collect::<Vec<_>>())?;
    m.add("BUILTIN_ARMS", primgrasp_core::arm::BUILTIN_ARMS.to_vec())?;
    m.add("SIZED_PRESHAPE_MODES", SizedPreshapeMode::ALL.map(SizedPreshapeMode::name).to_vec())?;
    m.add("DEFAULT_SIZED_MARGIN", primgrasp_core::sized_preshape::DEFAULT_MARGIN)?;
    m.add("MAX_SIZED_MARGIN", core_plan::MAX_SIZED_MARGIN)?;
    m.add("MIN_FRICTION_EDGES", primgrasp_core::quality::WrenchParams::MIN_EDGES)?;
    m.add("DEFAULT_FRICTION_EDGES", primgrasp_core::quality::WrenchParams::DEFAULT_EDGES)?;
    m.add("QUATERNION_NORM_TOL", QUATERNION_NORM_TOL)?;
    m.add("MAX_COORDINATE", MAX_COORDINATE)?;
    m.add("MAX_SAMPLING_CANDIDATES", primgrasp_core::primitives::sampling::MAX_CANDIDATES)?;
    m.add_function(wrap_pyfunction!(py_unit_quaternion, m)?)?;
    m.add_function(wrap_pyfunction!(sampling_rule_error, m)?)?;
    m.add_function(wrap_pyfunction!(object_max_radius, m)?)?;
    m.add("BUILTIN_HANDS", primgrasp_core::hand::BUILTIN_HANDS.to_vec())?;
    m.add_class::<PyArm>()?;
    m.add_function(wrap_pyfunction!(compile_arm, m)?)?;
    m.add_function(wrap_pyfunction!(arm_palm_pose, m)?)?;
    m.add_function(wrap_pyfunction!(arm_links, m)?)?;
    m.add_function(wrap_pyfunction!(arm_inverse, m)?)?;
    m.add_class::<PyReachChecker>()?;
    m.add_class::<PyReachLoad>()?;
    m.add_function(wrap_pyfunction!(reach_checker, m)?)?;
    quality_bindings::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
