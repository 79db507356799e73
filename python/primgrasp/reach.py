"""The reach planner (the paper's section 7, future work): a collision-free arm motion from the
arm's current configuration to each planned grasp, then the approach, the lift and a path
back, for workcell scenes with an arm.

    >>> result = pg.plan(pg.example_scene("mug-workcell"), reach=True)
    >>> result.grasps[0].reach.found, result.grasps[0].reach.duration

Per grasp, in the arm's joint space (rad), five phases:

1. ``to_start``: from ``home`` (the scene's ``arm.home``, or the arm model's home) to the
   grasp's start configuration (the collision-free IK solution nearest home of the palm at the
   candidate's start), planned by OMPL (RRT-Connect by default, any OMPL geometric planner by
   name), shortened by OMPL's path simplifier;
2. ``approach``: the palm's straight line from the start to the grasp pose (known: the
   planner's approach), IK nearest the previous configuration every ``line_step`` metres;
3. the hand closes (the arm stands still; not timed);
4. ``lift``: with the object held, the palm straight up by ``lift`` metres (world +z);
5. ``home``: with the object held, from the top of the lift back to ``home`` (OMPL again).

Validity checks come from the compiled core (``_core.ReachChecker``, see
crates/primgrasp-core/src/arm/reach.rs): arm links, hand and carried object against the
obstacles (and the object, while the hand is open), the arm against itself, the hand and object
against the arm. OMPL asks one core call per motion (a custom motion validator), never one per
state; a motion is checked at ``joint_step`` rad of joint motion and ``palm_step`` m of palm
travel. Timing: ruckig, rest to rest at each planned waypoint with phase synchronisation (the
motion stays on the checked straight segment), and along the approach and lift lines a
one-dimensional ruckig profile on the palm's travel whose limits keep every joint within its
own (docs/reach.md).

A grasp without a path gets the outcome ``no_path`` (in its grasp record, its candidate and
the summary's counts; one planned again with a path found gets ``ok`` back). It stays in the
ranked grasps: it is still force closure.

Deterministic: OMPL's random generator is seeded with ``seed`` before each query, the
simplification runs a fixed number of steps, and timing is analytic; the same seed, scene and
settings give the same path, bit for bit (as long as each query finishes within ``time``).
"""

from __future__ import annotations

import itertools
import math
import statistics
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from primgrasp import _core
from primgrasp.arms import arm_model
from primgrasp.arms import timing_limits as arm_timing_limits
from primgrasp.errors import PlanError, SceneError
from primgrasp.reach_record import ReachRecord, ReachSummaryRecord
from primgrasp.typed import OUTCOMES

if TYPE_CHECKING:
    from primgrasp.results import Grasp, PlanResult

#: OMPL geometric planners that can be named (any of OMPL's with a (SpaceInformation) constructor).
PLANNERS: tuple[str, ...] = (
    "RRTConnect",
    "RRT",
    "RRTstar",
    "PRM",
    "PRMstar",
    "KPIECE1",
    "BKPIECE1",
    "LBKPIECE1",
    "BITstar",
    "AORRTC",
    "FMT",
    "BFMT",
    "InformedRRTstar",
    "SORRTstar",
)

#: Puma 560 joint limits used for timing (assumptions, docs/reach.md): velocity (rad/s),
#: acceleration (rad/s^2) and jerk (rad/s^3) per joint.
PUMA560_VELOCITY: tuple[float, ...] = (1.0, 1.0, 1.0, 2.0, 2.0, 2.0)
PUMA560_ACCELERATION: tuple[float, ...] = (2.0, 2.0, 2.0, 4.0, 4.0, 4.0)
PUMA560_JERK: tuple[float, ...] = (20.0, 20.0, 20.0, 40.0, 40.0, 40.0)

PHASES: tuple[str, ...] = ("to_start", "approach", "lift", "home")


class ReachError(PlanError):
    """A reach request that cannot run: no arm in the scene, a bad setting, OMPL missing."""


@dataclass(frozen=True)
class ReachSettings:
    """How the reach planner runs.

    ``planner``: an OMPL geometric planner name (``PLANNERS``); ``time``: seconds each OMPL query
    may take (two per grasp); ``seed``: OMPL's random seed; ``lift``: lift height (m, world +z);
    ``joint_step`` (rad) and ``palm_step`` (m): the motion-check resolution; ``line_step`` (m):
    IK spacing along the approach and lift lines; ``simplify_steps``: OMPL shortcut attempts;
    ``home``: the start configuration (rad; None: the arm model's home)."""

    planner: str = "RRTConnect"
    time: float = 1.0
    seed: int = 1
    lift: float = 0.10
    joint_step: float = math.radians(0.5)
    palm_step: float = 1e-3
    line_step: float = 1e-3
    simplify_steps: int = 100
    home: tuple[float, ...] | None = None

    def check(self, dof: int) -> None:
        """Raise ReachError naming the setting that is out of range."""
        if self.planner not in PLANNERS:
            raise ReachError(
                f"planner: expected one of {', '.join(PLANNERS)}, got {self.planner!r}"
            )
        for name in ("time", "joint_step", "palm_step", "line_step"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ReachError(f"{name}: must be a finite number > 0, got {v!r}")
        if not (math.isfinite(self.lift) and self.lift >= 0):
            raise ReachError(f"lift: must be a finite number >= 0 (m), got {self.lift!r}")
        if (
            isinstance(self.seed, bool)
            or not isinstance(self.seed, int)
            or not 0 < self.seed < 2**32
        ):
            raise ReachError(f"seed: expected an integer 1 to 2**32 - 1, got {self.seed!r}")
        if self.home is not None and (
            len(self.home) != dof or not all(math.isfinite(x) for x in self.home)
        ):
            raise ReachError(f"home: expected {dof} finite joint values (rad), got {self.home!r}")


def _ompl() -> tuple[Any, Any, Any]:
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError as e:
        raise ReachError(
            "the reach planner needs OMPL and ruckig: pip install 'primgrasp[reach]'"
        ) from e
    return ob, og, ou


def checker_for(result: PlanResult, results_path: str | Path | None = None) -> Any:
    """The core's ReachChecker of a result's recorded scene (object mesh, obstacles, arm,
    hand). Raises ReachError when the scene has no arm."""
    from primgrasp.drawing import hand_model, object_mesh

    cell = result.scene.workcell
    arm = result.scene.arm
    if cell is None or arm is None:
        raise ReachError("the scene has no arm: the reach planner needs a workcell with an arm")
    mesh = object_mesh(result, results_path)
    pose = cell.object_pose
    obstacles = [
        (
            o.name,
            np.ascontiguousarray(o.vertices, dtype=np.float64),
            np.ascontiguousarray(o.faces, dtype=np.int64),
            list(o.pose.position),
            list(o.pose.wxyz),
            o.material,
        )
        for o in cell.obstacles
    ]
    base = arm.base
    try:
        model = arm_model(arm)
    except SceneError as e:
        raise ReachError(str(e)) from None
    return _core.reach_checker(
        np.ascontiguousarray(mesh.vertices, dtype=np.float64),
        np.ascontiguousarray(mesh.faces, dtype=np.int64),
        object_pose=(list(pose.position), list(pose.wxyz)),
        obstacles=obstacles,
        arm=(model, list(base.position), list(base.wxyz)),
        hand=hand_model(result).hand.core,
    )


def _plan_query(
    checker: Any, load: Any, a: np.ndarray, b: np.ndarray, s: ReachSettings
) -> list[list[float]] | None:
    """One OMPL query a -> b under ``load``: the simplified waypoints, or None."""
    ob, og, ou = _ompl()
    dof = checker.dof
    ou.setLogLevel(ou.LogLevel.LOG_NONE)  # (setSeed complains after the first query)
    ou.RNG.setSeed(s.seed)
    space = ob.RealVectorStateSpace(dof)
    bounds = ob.RealVectorBounds(dof)
    for i, (lo, hi) in enumerate(checker.limits):
        bounds.setLow(i, lo)
        bounds.setHigh(i, hi)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)

    def row(state: Any) -> np.ndarray:
        return np.array([[state[i] for i in range(dof)]], dtype=np.float64)

    ss.setStateValidityChecker(lambda state: bool(checker.valid(load, row(state))[0]))
    si = ss.getSpaceInformation()

    class Motion(ob.MotionValidator):  # type: ignore[misc, name-defined]
        def checkMotion(self, s1: Any, s2: Any, *last: Any) -> bool:  # noqa: N802 (OMPL's name)
            return bool(checker.motions(load, row(s1), row(s2), s.joint_step, s.palm_step)[0])

    validator = Motion(si)
    si.setMotionValidator(validator)
    start, goal = space.allocState(), space.allocState()
    for i in range(dof):
        start[i], goal[i] = float(a[i]), float(b[i])
    ss.setStartAndGoalStates(start, goal)
    ss.setPlanner(getattr(og, s.planner)(si))
    ss.solve(s.time)
    if not ss.haveExactSolutionPath():
        return None
    path = ss.getSolutionPath()
    # A fixed number of shortcut steps (not a time budget), so the result is deterministic.
    simplifier = og.PathSimplifier(si)
    simplifier.reduceVertices(path, s.simplify_steps)
    simplifier.ropeShortcutPath(path)
    out = [[path.getState(i)[j] for j in range(dof)] for i in range(path.getStateCount())]
    out[0], out[-1] = [float(x) for x in a], [float(x) for x in b]
    return out


def _line_timing(
    qs: np.ndarray, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Times (k,) and joint velocities (k, dof) along dense waypoints ``qs`` (k, dof): a
    one-dimensional ruckig profile on the path parameter s (cumulative joint distance), whose
    limits are the joints' divided by the largest |dq/ds| on the line (the curvature term of
    the acceleration is neglected: the lines are short and slow)."""
    from ruckig import InputParameter, Ruckig, Trajectory

    d = np.diff(qs, axis=0)
    ds = np.linalg.norm(d, axis=1)
    total = float(ds.sum())
    if total <= 0:
        return np.zeros(len(qs)), np.zeros_like(qs)
    s = np.concatenate([[0.0], np.cumsum(ds)])
    slope = np.abs(d / np.maximum(ds, 1e-300)[:, None]).max(axis=0)  # max |dq_j/ds|
    scale = np.where(slope > 0, 1.0 / np.maximum(slope, 1e-300), np.inf)
    inp = InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [total]
    inp.max_velocity = [float(np.min(vmax * scale))]
    inp.max_acceleration = [float(np.min(amax * scale))]
    inp.max_jerk = [float(np.min(jmax * scale))]
    traj = Trajectory(1)
    Ruckig(1).calculate(inp, traj)
    # Invert s(t) on a fine time grid (s is monotone), then the velocity at each waypoint.
    ts = np.linspace(0.0, traj.duration, max(200, 4 * len(qs)))
    st = np.array([traj.at_time(float(t))[0][0] for t in ts])
    st = np.maximum.accumulate(st)
    times = np.interp(s, st, ts)
    sdot = np.array([traj.at_time(float(t))[1][0] for t in times])
    tangent = np.vstack([d / np.maximum(ds, 1e-300)[:, None], d[-1:] / max(ds[-1], 1e-300)])
    vel = tangent * sdot[:, None]
    return times, vel


def _segment_time(a: np.ndarray, b: np.ndarray, vmax: Any, amax: Any, jmax: Any) -> float:
    """Duration (s) of the rest-to-rest, phase-synchronised ruckig motion a -> b."""
    from ruckig import InputParameter, Ruckig, Synchronization, Trajectory

    n = len(a)
    inp = InputParameter(n)
    inp.current_position, inp.target_position = list(map(float, a)), list(map(float, b))
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(vmax), list(amax), list(jmax)
    inp.synchronization = Synchronization.Phase
    traj = Trajectory(n)
    Ruckig(n).calculate(inp, traj)
    return float(traj.duration)


Limits = tuple[np.ndarray, np.ndarray, np.ndarray]


def timing_limits(result: PlanResult) -> Limits:
    """The velocity (rad/s), acceleration (rad/s^2) and jerk (rad/s^3) limits (dof,) each that
    time a path: for a URDF arm its file's velocities and the documented defaults
    (:func:`primgrasp.arms.timing_limits`), for the Puma 560 the assumed ``PUMA560_*`` values.
    Raises ReachError when a URDF arm's joint has no velocity limit."""
    arm = result.scene.arm
    try:
        urdf = None if arm is None else arm_timing_limits(arm)
    except SceneError as e:
        raise ReachError(f"timing: {e}") from None
    if urdf is not None:
        return urdf
    return np.array(PUMA560_VELOCITY), np.array(PUMA560_ACCELERATION), np.array(PUMA560_JERK)


def _timed(phases: list[tuple[str, np.ndarray, bool]], limits: Limits) -> dict[str, Any]:
    """Concatenate the phases (name, waypoints (k, dof), dense line?) into one timed path under
    the joint ``limits`` (velocity, acceleration, jerk; (dof,) each)."""
    dof = phases[0][1].shape[1]
    vmax, amax, jmax = limits
    if len(vmax) != dof:
        raise ReachError(f"timing: {len(vmax)} joint limits for a {dof}-joint path")
    path: list[np.ndarray] = []
    times: list[float] = []
    vels: list[np.ndarray] = []
    marks: dict[str, list[int]] = {}
    t0 = 0.0
    for name, qs, dense in phases:
        first = len(path) - 1 if path else 0
        if dense:
            ts, vs = _line_timing(qs, vmax, amax, jmax)
        else:
            ts = np.concatenate(
                [
                    [0.0],
                    np.cumsum(
                        [_segment_time(a, b, vmax, amax, jmax) for a, b in itertools.pairwise(qs)]
                    ),
                ]
            )
            vs = np.zeros_like(qs)
        skip = 1 if path else 0  # the joint waypoint between two phases is listed once
        for q, t, v in zip(qs[skip:], ts[skip:], vs[skip:], strict=False):
            path.append(q)
            times.append(t0 + float(t))
            vels.append(v)
        if skip and dense:
            vels[first] = np.zeros(dof)
        t0 = times[-1]
        marks[name] = [first, len(path) - 1]
    p = np.array(path)
    return {
        "path": p.tolist(),
        "times": times,
        "velocities": np.array(vels).tolist(),
        "phases": marks,
        "length": float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()),
        "duration": float(times[-1]),
    }


def reach_grasp(
    checker: Any, result: PlanResult, grasp: Grasp, settings: ReachSettings
) -> ReachRecord:
    """The reach record of one grasp (see the module docs; :class:`ReachRecord`): ``found``,
    ``verdict`` (``found`` or ``no_path``), ``reason`` when not found, ``planner``, ``seed``,
    ``path`` (k, dof) rad, ``times`` (k,) s, ``velocities`` (k, dof) rad/s, ``phases`` (name ->
    [first, last] waypoint index), ``length`` (rad, summed joint-space distance), ``duration``
    (s) and ``planning_time`` (s)."""
    return ReachRecord.from_dict(_reach_grasp(checker, result, grasp, settings))


def _reach_grasp(
    checker: Any, result: PlanResult, grasp: Grasp, settings: ReachSettings
) -> dict[str, Any]:
    """:func:`reach_grasp`'s record in its JSON form (read into the record, and so checked)."""
    t_start = time.perf_counter()
    s = settings
    cand = result.candidates[grasp.candidate]
    home = np.array(s.home if s.home is not None else checker.home, dtype=np.float64)
    record: dict[str, Any] = {
        "found": False,
        "verdict": "no_path",
        "planner": s.planner,
        "seed": s.seed,
        "lift": s.lift,
        "home": home.tolist(),
    }

    def fail(reason: str) -> dict[str, Any]:
        return {**record, "reason": reason, "planning_time": time.perf_counter() - t_start}

    free = checker.free_load(cand.preshape)
    if not checker.valid(free, home[None, :])[0]:
        return fail("home: the arm is in collision at home")
    # The start: the collision-free IK solution nearest home.
    q_start = checker.configuration(
        free, list(cand.start_position), list(grasp.wxyz), home.tolist()
    )
    if q_start is None:
        return fail("start: no collision-free arm configuration with the hand at the start")
    q_start = np.array(q_start)
    approach = checker.line(q_start.tolist(), list(grasp.position), list(grasp.wxyz), s.line_step)
    if (
        approach is None
        or checker.first_invalid(free, approach, s.joint_step, s.palm_step) is not None
    ):
        return fail("approach: the straight approach leaves the arm's reach or collides")
    q_grasp = approach[-1]
    lifting = checker.carry_load(
        cand.preshape,
        grasp.joints,
        list(grasp.position),
        list(grasp.wxyz),
        lifting=q_grasp.tolist(),
    )
    carry = checker.carry_load(cand.preshape, grasp.joints, list(grasp.position), list(grasp.wxyz))
    # The lift: the palm straight up along world +z, object held.
    palm_w = checker.palm_poses(q_grasp[None, :], world=True)[0]
    up = _to_object(checker, q_grasp, palm_w[:3] + np.array([0.0, 0.0, s.lift]))
    lift = (
        checker.line(q_grasp.tolist(), up, list(grasp.wxyz), s.line_step)
        if s.lift > 0
        else q_grasp[None, :]
    )
    if lift is None or checker.first_invalid(lifting, lift, s.joint_step, s.palm_step) is not None:
        return fail("lift: the straight lift leaves the arm's reach or collides")
    if not checker.valid(carry, lift[-1:])[0]:
        return fail("lift: the top of the lift is in collision with every obstacle checked")
    to_start = _plan_query(checker, free, home, q_start, s)
    if to_start is None:
        return fail(f"to_start: no path within {s.time:g} s")
    back = _plan_query(checker, carry, lift[-1], home, s)
    if back is None:
        return fail(f"home: no path within {s.time:g} s")
    planning = time.perf_counter() - t_start
    timed = _timed(
        [
            ("to_start", np.array(to_start), False),
            ("approach", np.asarray(approach), True),
            ("lift", np.asarray(lift), True),
            ("home", np.array(back), False),
        ],
        timing_limits(result),
    )
    return {**record, "found": True, "verdict": "found", **timed, "planning_time": planning}


def _to_object(checker: Any, q: np.ndarray, world_point: np.ndarray) -> list[float]:
    """A world point in the object frame (from the palm's pose in both frames at ``q``)."""
    w = checker.palm_poses(q[None, :], world=True)[0]
    o = checker.palm_poses(q[None, :], world=False)[0]
    rw, ro = _rot(w[3:]), _rot(o[3:])
    # T_obj<-world = T_obj<-palm * T_palm<-world
    r = ro @ rw.T
    return (r @ (world_point - w[:3]) + o[:3]).tolist()


def _rot(wxyz: Sequence[float]) -> np.ndarray:
    w, x, y, z = wxyz
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def reach(
    result: PlanResult,
    *,
    top: int | None = None,
    settings: ReachSettings | None = None,
    results_path: str | Path | None = None,
    **options: Any,
) -> PlanResult:
    """Add reach paths to the ``top`` ranked grasps of ``result`` (all when None): a copy of
    the result whose grasps carry ``reach`` records (see :func:`reach_grasp`) and whose
    ``reach`` summary counts ``tried``, ``found`` and ``no_path``, with the median planning
    time and path length. ``options`` override ``settings``' fields (``planner``, ``time``,
    ``seed``, ``lift``, ``home``, ...)."""
    s = replace(settings or ReachSettings(), **options)
    if s.home is None:
        arm = result.scene.arm
        home = None if arm is None else arm.home
        if home is not None:
            s = replace(s, home=tuple(float(x) for x in home))
    checker = checker_for(result, results_path)
    s.check(checker.dof)
    timing_limits(result)  # (a URDF arm without velocity limits fails here, before planning)
    _ompl()
    n = len(result.grasps) if top is None else max(0, min(top, len(result.grasps)))
    t = time.perf_counter()
    grasps = list(result.grasps)
    candidates = list(result.candidates)
    for i in range(n):
        rec = reach_grasp(checker, result, grasps[i], s)
        outcome = "ok" if rec.found else "no_path"
        grasps[i] = replace(grasps[i], reach=rec, outcome=outcome)
        c = candidates[grasps[i].candidate]
        candidates[grasps[i].candidate] = replace(
            c, outcome=outcome, grasp=None if c.grasp is None else grasps[i]
        )
    recs = [g.reach for g in grasps[:n] if g.reach is not None]
    found = [r for r in recs if r.found]
    summary = ReachSummaryRecord(
        settings={k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(s).items()},
        tried=len(recs),
        found=len(found),
        no_path=len(recs) - len(found),
        median_planning_time=statistics.median(r.planning_time for r in recs) if recs else None,
        median_length=statistics.median(r.length for r in found if r.length is not None)
        if found
        else None,
        seconds=time.perf_counter() - t,
    )
    counts = {o: sum(1 for c in candidates if c.outcome == o) for o in OUTCOMES}
    return replace(
        result,
        grasps=tuple(grasps),
        candidates=tuple(candidates),
        summary=replace(result.summary, outcomes=counts),
        reach=summary,
    )


#: Joint names of the built-in arms, as a trajectory lists them (a URDF arm's are its file's).
JOINT_NAMES: dict[str, tuple[str, ...]] = {"puma560": tuple(f"joint{i}" for i in range(1, 7))}


def joint_trajectory(result: PlanResult, rank: int = 1) -> dict[str, Any]:
    """The reach path of the grasp ranked ``rank`` (1: the best) in the layout of ROS's
    ``trajectory_msgs/JointTrajectory``: ``joint_names`` and ``points``, each with
    ``positions`` (rad), ``velocities`` (rad/s), ``accelerations`` (empty) and
    ``time_from_start`` ({``sec``, ``nanosec``}). Raises ReachError when that grasp has no path."""
    if not 1 <= rank <= len(result.grasps):
        raise ReachError(f"rank: expected 1 to {len(result.grasps)}, got {rank}")
    g = result.grasps[rank - 1]
    rec = g.reach
    if rec is None or not rec.found or rec.path is None:
        why = "was not reach-planned" if rec is None else f"has no path ({rec.reason})"
        raise ReachError(f"grasp ranked {rank} {why}: run primgrasp reach first")
    arm = result.scene.arm
    spec = None if arm is None else arm.spec
    if spec is not None:
        names = tuple(str(j["name"]) for j in spec["joints"] if j["type"] != "fixed")
    else:
        names = JOINT_NAMES.get(
            "puma560" if arm is None else arm.name,
            tuple(f"joint{i + 1}" for i in range(len(rec.path[0]))),
        )
    points = []
    for q, v, t in zip(rec.path, rec.velocities or (), rec.times or (), strict=False):
        sec = math.floor(t)
        points.append(
            {
                "positions": [float(x) for x in q],
                "velocities": [float(x) for x in v],
                "accelerations": [],
                "effort": [],
                "time_from_start": {"sec": sec, "nanosec": round((t - sec) * 1e9)},
            }
        )
    for p in points:  # (rounding up to a whole second)
        ts = p["time_from_start"]
        if ts["nanosec"] >= 1_000_000_000:
            ts["sec"], ts["nanosec"] = ts["sec"] + 1, ts["nanosec"] - 1_000_000_000
    return {
        "header": {"frame_id": "world"},
        "joint_names": list(names),
        "points": points,
        "primgrasp": {
            "candidate": g.candidate,
            "rank": rank,
            "phases": {k: list(v) for k, v in (rec.phases or {}).items()},
        },
    }
