"""Serial arms from URDF files (docs/arms.md): the chain from the root link to a named flange
link, as an arm spec the core compiles (``crates/primgrasp-core/src/arm/spec.rs``).

The XML is parsed by yourdfpy (as for URDF hands, :mod:`primgrasp.hands.urdf`), which also
resolves ``package://`` and relative mesh paths. This module turns its model into a spec:

- the chain: the root link (the one link that is no joint's child), the joints on the way from
  it down to ``flange``, and their child links, in order;
- joints ``revolute``, ``continuous`` (limits -2 pi..2 pi, set by the core) and ``prismatic``
  move; ``fixed`` joints are folded away by the core (docs/arms.md); ``floating``, ``planar``
  and ``<mimic>`` joints on the chain are errors;
- a link of the chain may carry other links through fixed joints only (a base plate, a cable
  guide): their collision pieces join it, placed by the fixed transforms. A moving joint that
  branches off the chain between the root and the flange makes the file no serial arm (an
  error). What hangs below the flange is left out: the scene's hand takes its place;
- collision geometry: box, cylinder (URDF's axis is z), sphere, and mesh files (trimesh, scaled
  by the URDF ``scale``) as the convex hull of their vertices, as for hands
  (:func:`primgrasp.hands.urdf.collision_pieces`);
- limits: position (``<limit lower upper>``) and velocity (``<limit velocity>``, rad/s or m/s;
  a missing or non-positive one is recorded as None, and the reach planner refuses to time a
  path without it). URDF has no acceleration limits: the reach planner takes
  :data:`DEFAULT_ACCELERATION` and :data:`DEFAULT_JERK` (see :func:`timing_limits`).

Frames: the arm's base is the root link's frame, placed in the world by the scene's
``arm.base``. The palm frame of the hand is ``flange * tool * mount``: the flange link's frame,
the scene's optional ``arm.tool`` (an adapter plate, default the identity) and the hand
profile's ``mount`` (docs/grasp-profile.md).
"""

from __future__ import annotations

import functools
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from primgrasp import _core
from primgrasp.errors import HandError, SceneError
from primgrasp.excerpt import excerpt
from primgrasp.hands.spec import matrix_from_pose, pose_dict, pose_from_matrix
from primgrasp.urdf_file import read_urdf

if TYPE_CHECKING:
    from primgrasp.scene_record import ArmRecord

__all__ = [
    "DEFAULT_ACCELERATION",
    "DEFAULT_JERK",
    "ArmFileError",
    "UrdfArm",
    "arm_model",
    "load_urdf_arm",
    "timing_limits",
]

#: Acceleration limit (rad/s^2, or m/s^2 for a prismatic joint) of a joint whose file gives
#: none (URDF never does): MoveIt's default for joints without acceleration limits
#: (``DEFAULT_ACCEL_MAX``, moveit_core/trajectory_processing/iterative_time_parameterization.cpp).
DEFAULT_ACCELERATION: float = 1.0
#: Jerk limit (rad/s^3 or m/s^3) for ruckig when the file gives none: ten times the
#: acceleration, the ratio of the Puma 560's assumed limits (docs/reach.md).
DEFAULT_JERK: float = 10.0 * DEFAULT_ACCELERATION

_MOVING = ("revolute", "continuous", "prismatic")
_EXPECTED = "expected revolute, continuous, prismatic or fixed"


class ArmFileError(SceneError):
    """A URDF arm that cannot be used: one line naming the file, the element and what was
    expected. ``key`` is the scene field it belongs to: ``urdf`` (the file, its joints and
    links) or ``flange``."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(message)
        self.key = key


@dataclass(frozen=True, eq=False)
class UrdfArm:
    """A serial arm read from a URDF file: its chain as an arm spec (docs/arms.md).

    Attributes:
        name: the URDF robot's name.
        source: the URDF file (absolute path).
        flange: the link the hand is mounted on (the chain's last link).
        spec: the arm spec the core compiles and a results file records (JSON-able): ``links``
            (root first), ``joints`` (each ``name``, ``type``, ``origin``, ``axis``, ``lower``,
            ``upper`` in rad or m, ``velocity``), ``tool`` and ``home``.
    """

    name: str
    source: str
    flange: str
    spec: dict[str, Any] = field(repr=False)

    @functools.cached_property
    def core(self) -> Any:
        """The compiled arm (``_core.ArmModel``), its base at the origin."""
        return _compiled(json.dumps(self.spec, sort_keys=True))

    @property
    def moving_joints(self) -> list[dict[str, Any]]:
        """The spec's moving joints, in chain order (one per joint value)."""
        return [j for j in self.spec["joints"] if j["type"] != "fixed"]

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The names of the moving joints (a trajectory's ``joint_names``)."""
        return tuple(j["name"] for j in self.moving_joints)

    @property
    def dof(self) -> int:
        """Number of moving joints."""
        return len(self.moving_joints)

    @property
    def limits(self) -> np.ndarray:
        """(dof, 2) lower and upper position limits (rad, or m for a prismatic joint), as the
        core compiled them (continuous joints: -2 pi..2 pi)."""
        return np.array(self.core.limits, dtype=np.float64)

    @property
    def home(self) -> tuple[float, ...]:
        """The home configuration (dof,): the spec's, or zero clamped into the limits."""
        return tuple(self.core.home)

    def describe(self) -> dict[str, Any]:
        """What a results file records (with the scene's ``base`` and ``home``): ``urdf`` (the
        file), ``flange`` and ``spec``, enough to rebuild the arm without the file."""
        return {"urdf": self.source, "flange": self.flange, "spec": self.spec}

    def __repr__(self) -> str:
        return (
            f"UrdfArm({self.name!r}, {self.dof} joints, flange={self.flange!r},"
            f" source={self.source!r})"
        )


@functools.lru_cache(maxsize=16)
def _compiled(spec_json: str) -> Any:
    return _core.compile_arm(spec_json)


def arm_model(record: ArmRecord | None) -> Any:
    """The core arm model of a results' ``scene.workcell.arm`` record: the compiled recorded
    ``spec`` of a URDF arm (cached), or the built-in arm's name (``puma560`` when None)."""
    if record is None:
        return "puma560"
    if record.spec is not None:
        try:
            return _compiled(json.dumps(record.spec, sort_keys=True))
        except SceneError as e:
            raise SceneError(f"results: scene.workcell.arm.spec: {e}") from None
    return record.name


def timing_limits(record: ArmRecord) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Velocity, acceleration and jerk limits (dof,) of a recorded URDF arm's moving joints
    (rad/s, rad/s^2, rad/s^3; m for prismatic joints): the spec's velocity and acceleration
    (:data:`DEFAULT_ACCELERATION` where it gives none) and a jerk of ten times the acceleration
    (:data:`DEFAULT_JERK` for the default). None for a built-in arm (the caller has its
    limits). Raises SceneError naming the first joint without a velocity limit."""
    spec = record.spec
    if spec is None:
        return None
    moving = [j for j in spec["joints"] if j["type"] != "fixed"]
    vel, acc = [], []
    for j in moving:
        v = j.get("velocity")
        if v is None:
            raise SceneError(
                f"{record.urdf or spec.get('source', 'arm')}: joint '{j['name']}': no "
                "velocity limit (<limit velocity> > 0); the path cannot be timed"
            )
        vel.append(float(v))
        a = j.get("acceleration")
        acc.append(DEFAULT_ACCELERATION if a is None else float(a))
    a_arr = np.array(acc)
    return np.array(vel), a_arr, a_arr * (DEFAULT_JERK / DEFAULT_ACCELERATION)


def _fail(shown: str, where: str, what: str, key: str = "urdf") -> ArmFileError:
    return ArmFileError(key, f"{shown}: {where}: {what}" if where else f"{shown}: {what}")


def _chain(robot: Any, flange: str, shown: str) -> tuple[list[Any], dict[str, list[Any]]]:
    """The joints from the root link down to ``flange``, and each link's child joints."""
    names = [lk.name for lk in robot.links]
    known = set(names)
    parent_of: dict[str, Any] = {}
    children: dict[str, list[Any]] = {n: [] for n in names}
    for j in robot.joints:
        for role, link in (("parent", j.parent), ("child", j.child)):
            if link not in known:
                raise _fail(shown, f"joint '{j.name}'", f"{role} link '{link}' is not defined")
        if j.child in parent_of:
            raise _fail(
                shown,
                f"link '{j.child}'",
                f"child of joints '{parent_of[j.child].name}' and '{j.name}' (a closed loop); "
                "expected a tree",
            )
        parent_of[j.child] = j
        children[j.parent].append(j)
    roots = [n for n in names if n not in parent_of]
    if len(roots) != 1:
        what = "none (a closed loop)" if not roots else ", ".join(roots)
        raise _fail(shown, "links", f"expected one root link, found {what}")
    if flange not in known:
        raise _fail(shown, "", f"no link '{flange}'; links: {', '.join(names)}", key="flange")
    path: list[Any] = []
    link, seen = flange, set()
    while link in parent_of:
        if link in seen:
            raise _fail(shown, f"link '{link}'", "a closed loop; expected a tree")
        seen.add(link)
        path.append(parent_of[link])
        link = parent_of[link].parent
    if link != roots[0]:
        raise _fail(shown, f"link '{link}'", "a closed loop: not reachable from the root")
    path.reverse()
    if not any(j.type in _MOVING for j in path):
        raise _fail(
            shown,
            "",
            f"no moving joint between the root '{roots[0]}' and '{flange}'; {_EXPECTED}",
            key="flange",
        )
    return path, children


def _fixed_subtree(
    start: Any, children: Mapping[str, list[Any]], on_path: Any, shown: str, root: str, flange: str
) -> list[tuple[Any, np.ndarray]]:
    """The links hanging off the chain at joint ``start`` through fixed joints only, each with
    its frame in the chain link's (``start``'s parent): a moving joint there is an error."""
    out: list[tuple[Any, np.ndarray]] = []
    stack = [(start, np.eye(4))]
    while stack:
        j, above = stack.pop()
        if j.type != "fixed":
            moves = (
                f"'{j.name}' is {j.type}" if j is start else f"joint '{j.name}' on it is {j.type}"
            )
            raise _fail(
                shown,
                f"link '{start.parent}'",
                f"not a serial chain: it branches into joints '{on_path.name}' (towards the "
                f"flange) and '{start.name}', and that branch moves ({moves}); expected one "
                f"chain from the root '{root}' to the flange '{flange}', with fixed side "
                "branches only",
            )
        t = above @ (np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float))
        out.append((j.child, t))
        stack.extend((c, t) for c in children[j.child])
    return out


def _joint_spec(j: Any, shown: str) -> dict[str, Any]:
    where = f"joint '{j.name}'"
    if j.type not in (*_MOVING, "fixed"):
        raise _fail(shown, where, f"unsupported type '{j.type}'; {_EXPECTED}")
    if j.mimic is not None:
        raise _fail(shown, where, "a <mimic> joint in the arm's chain is not supported")
    out: dict[str, Any] = {
        "name": j.name,
        "type": j.type,
        "origin": pose_from_matrix(np.eye(4) if j.origin is None else np.asarray(j.origin, float)),
    }
    if j.type == "fixed":
        return out
    axis = np.asarray([1.0, 0.0, 0.0] if j.axis is None else j.axis, dtype=float).reshape(-1)
    if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) < 1e-12:
        raise _fail(shown, f"{where} axis", f"expected a non-zero vector, got {axis.tolist()}")
    out["axis"] = [float(v) for v in axis / np.linalg.norm(axis)]
    lim = j.limit
    if j.type != "continuous":
        if lim is None or lim.lower is None or lim.upper is None:
            raise _fail(shown, f"{where} limit", f"a {j.type} joint needs <limit lower upper>")
        lo, hi = float(lim.lower), float(lim.upper)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise _fail(shown, f"{where} limit", f"expected lower <= upper, got {lo} and {hi}")
        out["lower"], out["upper"] = lo, hi
    v = None if lim is None or lim.velocity is None else float(lim.velocity)
    out["velocity"] = v if v is not None and math.isfinite(v) and v > 0 else None
    return out


def load_urdf_arm(
    path: str | PathLike[str],
    flange: str,
    *,
    tool: Mapping[str, Sequence[float]] | None = None,
    home: Sequence[float] | None = None,
) -> UrdfArm:
    """Load the serial arm of a URDF file, from its root link to ``flange``.

    Args:
        path: the ``.urdf`` file; mesh paths resolve relative to it (or via ``package://``).
        flange: the link the hand is mounted on.
        tool: the flange frame to the tool frame (``{position: (3,) m, wxyz: (4,)}``; default
            the identity), e.g. an adapter plate; the hand's palm sits at its ``mount`` on it.
        home: the home configuration (dof,) (rad, or m for a prismatic joint; default zero,
            clamped into the limits): the reference of inverse kinematics and of the
            self-collision pairs (docs/reach.md).

    Raises:
        ArmFileError: one line naming the file and the element: missing or unreadable file,
            unknown flange link, a chain that is not serial, an unsupported joint type, missing
            limits, an unreadable or flat collision mesh, a bad ``home``.
    """
    shown = str(path)
    file = Path(path).expanduser().resolve()
    robot = read_urdf(file, "a URDF arm", lambda msg: _fail(shown, "", msg))
    joints, children = _chain(robot, flange, shown)
    root = joints[0].parent
    by_name = {lk.name: lk for lk in robot.links}
    from primgrasp.hands.urdf import collision_pieces

    def pieces(link_name: str, frame: np.ndarray | None = None) -> list[dict[str, Any]]:
        try:
            own = collision_pieces(by_name[link_name], file.parent, shown)
        except HandError as e:
            raise ArmFileError("urdf", str(e)) from None
        if frame is None:
            return own
        for p in own:
            p["pose"] = pose_from_matrix(frame @ matrix_from_pose(p["pose"]))
        return own

    chain_links = [root] + [j.child for j in joints]
    links: list[dict[str, Any]] = []
    for k, name in enumerate(chain_links):
        entry = {"name": name, "pieces": pieces(name)}
        if k < len(joints):  # side branches (fixed only); below the flange is left out
            for c in children[name]:
                if c is joints[k]:
                    continue
                for side, frame in _fixed_subtree(c, children, joints[k], shown, root, flange):
                    entry["pieces"].extend(pieces(side, frame))
        links.append(entry)
    spec: dict[str, Any] = {
        "name": robot.name or file.stem,
        "source": str(file),
        "links": links,
        "joints": [_joint_spec(j, shown) for j in joints],
    }
    if tool is not None:
        spec["tool"] = pose_dict(
            tool.get("position", (0.0, 0.0, 0.0)), tool.get("wxyz", (1, 0, 0, 0))
        )
    if home is not None:
        spec["home"] = [float(v) for v in home]
    arm = UrdfArm(spec["name"], str(file), flange, spec)
    try:
        arm.core  # noqa: B018 (compiled now, so that a bad spec fails here, naming the field)
    except SceneError as e:
        raise _spec_error(str(e), spec, shown) from None
    return arm


def _spec_error(msg: str, spec: Mapping[str, Any], shown: str) -> ArmFileError:
    """The core's spec error in the file's terms: ``joints[1].lower`` is the URDF joint's name."""
    m = re.match(r"(joints|links)\[(\d+)\]\.?([\w.\[\]]*): (.*)", msg, re.S)
    if m is None:
        return ArmFileError("home" if msg.startswith("home") else "urdf", f"{shown}: {msg}")
    kind, i, rest, what = m.groups()
    name = spec[kind][int(i)]["name"]
    where = f"{kind[:-1]} '{name}'" + (f" {rest}" if rest else "")
    return _fail(shown, where, what)


class SceneReader(Protocol):
    """What :func:`arm_from_scene` asks of the scene reader (``primgrasp.scene.reader.Reader``):
    errors that name the scene file and the field, and its checks of poses and number lists."""

    def fail(self, where: str, msg: str) -> SceneError: ...

    def unknown_keys(self, m: Mapping[str, Any], allowed: Sequence[str], where: str) -> None: ...

    def pose(self, value: Any, where: str) -> tuple[tuple[float, ...], tuple[float, ...]]: ...

    def vector(self, value: Any, n: int, where: str) -> tuple[float, ...]: ...


def arm_from_scene(
    r: SceneReader, a: Mapping[str, Any], base_dir: Path
) -> tuple[UrdfArm, tuple[float, ...], tuple[float, ...], tuple[float, ...] | None]:
    """The scene's ``arm: {urdf: FILE, flange: LINK, base, home, tool}`` (the file relative to
    the scene's folder): the arm, its base position (3,) m and wxyz (4,), and its home (dof,)
    or None; every error names its field."""
    r.unknown_keys(a, ("urdf", "flange", "tool", "base", "home"), "arm")
    value, flange = a.get("urdf"), a.get("flange")
    if not isinstance(value, str) or not value:
        raise r.fail("arm.urdf", f"expected a path to a .urdf file, got {excerpt(value)}")
    if Path(value).suffix.lower() != ".urdf":
        raise r.fail("arm.urdf", f"expected a .urdf file, got {value!r}")
    if not isinstance(flange, str) or not flange:
        raise r.fail(
            "arm.flange",
            f"expected the name of the link the hand is mounted on, got {excerpt(flange)}",
        )
    tool = None
    if a.get("tool") is not None:
        tpos, tq = r.pose(a["tool"], "arm.tool")
        tool = {"position": tpos, "wxyz": tq}
    apos, aq = r.pose(a.get("base"), "arm.base")
    home = None
    if a.get("home") is not None:
        raw = a["home"]
        if not isinstance(raw, Sequence) or isinstance(raw, str):
            raise r.fail("arm.home", f"expected a list of joint values, got {excerpt(raw)}")
        home = r.vector(raw, len(raw), "arm.home")
    path = Path(value) if Path(value).is_absolute() else base_dir / value
    try:
        model = load_urdf_arm(path, flange, tool=tool, home=home)
    except ArmFileError as e:
        raise r.fail(f"arm.{e.key}", str(e)) from None
    return model, apos, aq, home
