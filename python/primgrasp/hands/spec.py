"""Hand spec dicts (docs/hand-spec.md): builders, a structural check and reference kinematics.

The loaders build their output with these helpers so every spec has the same shape. Units are SI
(m, rad); quaternions are (w, x, y, z). :func:`spec_link_poses` is a plain numpy forward
kinematics of a spec, ``child = parent @ origin @ M(q)``; it exists to test the loaders against
independent kinematics (yourdfpy, MuJoCo) and is not what the planner uses (the Rust core is).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from os import PathLike
from typing import Any

import numpy as np

from primgrasp.hands.errors import hand_error
from primgrasp.poses import matrix_to_wxyz, quat_to_matrix

__all__ = [
    "box_piece",
    "capsule_piece",
    "convex_piece",
    "cylinder_piece",
    "dof_limits",
    "joint_value",
    "matrix_from_pose",
    "matrix_to_wxyz",
    "pose_dict",
    "pose_from_matrix",
    "quat_to_matrix",
    "spec_link_poses",
    "sphere_piece",
    "validate_spec",
    "visual_mesh",
]

JOINT_TYPES = ("revolute", "prismatic", "fixed")
PIECE_TYPES = ("box", "sphere", "capsule", "cylinder", "convex")


def _vec(values: Iterable[float], n: int, what: str) -> list[float]:
    arr = np.asarray(list(values), dtype=float).reshape(-1)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{what}: expected {n} finite numbers, got {list(arr)}")
    return [float(v) for v in arr]


def pose_dict(
    position: Sequence[float] = (0.0, 0.0, 0.0), wxyz: Sequence[float] = (1.0, 0.0, 0.0, 0.0)
) -> dict[str, list[float]]:
    """A spec ``POSE``: ``{"position": [x, y, z], "wxyz": [w, x, y, z]}``.

    Parameters
    ----------
    position : (3,) translation, m.
    wxyz : (4,) rotation quaternion, normalised here (a zero quaternion is an error); the sign
        is made canonical (w >= 0).
    """
    q = np.asarray(_vec(wxyz, 4, "wxyz"))
    n = float(np.linalg.norm(q))
    if n < 1e-12:
        raise ValueError("wxyz: expected a non-zero quaternion")
    q = q / n
    if q[0] < 0.0:
        q = -q
    return {"position": _vec(position, 3, "position"), "wxyz": [float(v) for v in q]}


def matrix_from_pose(pose: Mapping[str, Sequence[float]]) -> np.ndarray:
    """(4, 4) homogeneous transform of a spec ``POSE`` dict."""
    t = np.eye(4)
    t[:3, :3] = quat_to_matrix(pose["wxyz"])
    t[:3, 3] = np.asarray(pose["position"], dtype=float)
    return t


def pose_from_matrix(t: np.ndarray) -> dict[str, list[float]]:
    """Spec ``POSE`` dict of a (4, 4) homogeneous transform (its rotation part must be proper)."""
    t = np.asarray(t, dtype=float)
    return pose_dict(t[:3, 3], matrix_to_wxyz(t[:3, :3]))


def _pose(pose: Mapping[str, Sequence[float]] | None) -> dict[str, list[float]]:
    return pose_dict() if pose is None else pose_dict(pose["position"], pose["wxyz"])


def _positive(value: float, what: str) -> float:
    v = float(value)
    if not np.isfinite(v) or v <= 0.0:
        raise ValueError(f"{what}: expected a positive length (m), got {v}")
    return v


def box_piece(half_extents: Sequence[float], pose: Mapping[str, Any] | None = None) -> dict:
    """A ``box`` piece; ``half_extents`` (3,) m, ``pose`` in the link frame (default identity)."""
    he = [_positive(v, "box half_extents") for v in _vec(half_extents, 3, "box half_extents")]
    return {"type": "box", "half_extents": he, "pose": _pose(pose)}


def sphere_piece(radius: float, pose: Mapping[str, Any] | None = None) -> dict:
    """A ``sphere`` piece of ``radius`` m centred at ``pose``'s origin."""
    return {"type": "sphere", "radius": _positive(radius, "sphere radius"), "pose": _pose(pose)}


def capsule_piece(radius: float, half_length: float, pose: Mapping[str, Any] | None = None) -> dict:
    """A ``capsule`` piece: axis along the piece's z, ``half_length`` m of the cylinder part."""
    return {
        "type": "capsule",
        "radius": _positive(radius, "capsule radius"),
        "half_length": _positive(half_length, "capsule half_length"),
        "pose": _pose(pose),
    }


def cylinder_piece(
    radius: float, half_length: float, pose: Mapping[str, Any] | None = None
) -> dict:
    """A ``cylinder`` piece: axis along the piece's z, ``half_length`` m (half its height)."""
    return {
        "type": "cylinder",
        "radius": _positive(radius, "cylinder radius"),
        "half_length": _positive(half_length, "cylinder half_length"),
        "pose": _pose(pose),
    }


def convex_piece(vertices: np.ndarray, pose: Mapping[str, Any] | None = None) -> dict:
    """A ``convex`` piece: the hull of ``vertices`` (N, 3) m, N >= 4, given in the piece frame."""
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 4 or not np.all(np.isfinite(v)):
        raise ValueError(f"convex vertices: expected (N >= 4, 3) finite points, got {v.shape}")
    return {"type": "convex", "vertices": v.tolist(), "pose": _pose(pose)}


def visual_mesh(
    vertices: np.ndarray, faces: np.ndarray, pose: Mapping[str, Any] | None = None
) -> dict:
    """A ``visual`` entry: triangle mesh ``vertices`` (N, 3) m, ``faces`` (M, 3) int indices."""
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    return {"vertices": v.tolist(), "faces": f.tolist(), "pose": _pose(pose)}


def fixed_joint(
    name: str, parent: str, child: str, origin: Mapping[str, Any], kind: str = "fixed"
) -> dict[str, Any]:
    """A spec joint of type ``kind`` with the neutral fields of a fixed joint (no DOF, zero
    limits, unit scale): a loader fills in the motion of a moving one."""
    return {
        "name": name,
        "type": kind,
        "parent": parent,
        "child": child,
        "origin": dict(origin),
        "axis": [1.0, 0.0, 0.0],
        "lower": 0.0,
        "upper": 0.0,
        "dof": None,
        "scale": 1.0,
        "offset": 0.0,
        "breakaway": False,
    }


def joint_value(joint: Mapping[str, Any], q_dof: float) -> float:
    """The joint's value (rad or m) for its DOF at ``q_dof``: ``scale * q_dof + offset``."""
    return float(joint["scale"]) * float(q_dof) + float(joint["offset"])


def dof_limits(spec: Mapping[str, Any], dof: str) -> tuple[float, float]:
    """The DOF values that keep every joint it drives within its limits (lower, upper).

    An empty interval (lower > upper) means the coupling cannot satisfy all limits at once.
    """
    lo, hi = -np.inf, np.inf
    for j in spec["joints"]:
        if j["type"] == "fixed" or j["dof"] != dof:
            continue
        s, o = float(j["scale"]), float(j["offset"])
        if s == 0.0:
            continue
        a, b = (float(j["lower"]) - o) / s, (float(j["upper"]) - o) / s
        lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    return float(lo), float(hi)


def _motion(joint: Mapping[str, Any], q: float) -> np.ndarray:
    m = np.eye(4)
    if joint["type"] == "fixed":
        return m
    axis = np.asarray(joint["axis"], dtype=float)
    axis = axis / np.linalg.norm(axis)
    if joint["type"] == "prismatic":
        m[:3, 3] = q * axis
        return m
    x, y, z = axis
    c, s = np.cos(q), np.sin(q)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    m[:3, :3] = np.eye(3) + s * k + (1.0 - c) * (k @ k)
    return m


def spec_link_poses(
    spec: Mapping[str, Any], joint_values: Mapping[str, float] | None = None
) -> dict[str, np.ndarray]:
    """Reference forward kinematics of a hand spec: every link's (4, 4) pose in the root frame.

    Parameters
    ----------
    spec : a hand spec dict (docs/hand-spec.md).
    joint_values : DOF values (rad or m) by DOF name. A joint driven by a given DOF takes
        ``scale * q + offset`` as is (no clamping, to compare with other kinematics); a joint
        whose DOF is not given takes ``scale * 0 + offset`` clamped into its limits.

    Returns
    -------
    dict link name -> (4, 4) transform; the root link is the identity and each child is
    ``parent @ origin @ M(q)`` (``M``: rotation by q about ``axis``, or translation q * axis).
    """
    values = dict(joint_values or {})
    unknown = sorted(set(values) - set(spec["dofs"]))
    if unknown:
        raise KeyError(f"joint_values: no DOF named {', '.join(unknown)}")
    poses: dict[str, np.ndarray] = {spec["links"][0]["name"]: np.eye(4)}
    for j in spec["joints"]:
        if j["type"] == "fixed":
            q = 0.0
        elif j["dof"] in values:
            q = joint_value(j, values[j["dof"]])
        else:
            q = float(np.clip(joint_value(j, 0.0), j["lower"], j["upper"]))
        poses[j["child"]] = poses[j["parent"]] @ matrix_from_pose(j["origin"]) @ _motion(j, q)
    return poses


def validate_spec(spec: Mapping[str, Any], path: str | PathLike[str] = "<spec>") -> None:
    """Check a spec's structure (docs/hand-spec.md); a :class:`HandError` names the first fault.

    Checks: unique link/joint/DOF names; the first link is the root; every other link is the
    child of exactly one joint, whose parent is listed before it (in links and in joints);
    known joint and piece types; unit axes; ``lower <= upper``; each movable joint's DOF is
    listed and each DOF drives a joint; exclude pairs name links.
    """
    links = [lk["name"] for lk in spec["links"]]
    if not links:
        raise hand_error(path, "links", "expected at least one link")
    if len(set(links)) != len(links):
        dup = sorted({n for n in links if links.count(n) > 1})
        raise hand_error(path, f"link '{dup[0]}'", "duplicate link name")
    index = {n: i for i, n in enumerate(links)}
    for lk in spec["links"]:
        for piece in lk.get("pieces", []):
            if piece["type"] not in PIECE_TYPES:
                raise hand_error(
                    path, f"link '{lk['name']}'", f"unknown piece type {piece['type']!r}"
                )
    names = [j["name"] for j in spec["joints"]]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise hand_error(path, f"joint '{dup[0]}'", "duplicate joint name")
    dofs = list(spec["dofs"])
    if len(set(dofs)) != len(dofs):
        raise hand_error(path, "dofs", "duplicate DOF name")
    children: set[str] = set()
    placed = {links[0]}
    driven: set[str] = set()
    for j in spec["joints"]:
        where = f"joint '{j['name']}'"
        if j["type"] not in JOINT_TYPES:
            raise hand_error(path, where, f"unknown type {j['type']!r}")
        if j["parent"] not in index or j["child"] not in index:
            raise hand_error(path, where, "parent and child must be links of the spec")
        if j["child"] == links[0]:
            raise hand_error(path, where, f"its child '{j['child']}' is the root (first) link")
        if j["child"] in children:
            raise hand_error(path, where, f"link '{j['child']}' has two parents")
        if j["parent"] not in placed or index[j["parent"]] >= index[j["child"]]:
            raise hand_error(path, where, "its parent link must be listed before its child")
        children.add(j["child"])
        placed.add(j["child"])
        if j["type"] != "fixed":
            axis = np.asarray(j["axis"], dtype=float)
            if abs(float(np.linalg.norm(axis)) - 1.0) > 1e-9:
                raise hand_error(path, where, f"axis {list(axis)} is not a unit vector")
            if not float(j["lower"]) <= float(j["upper"]):
                raise hand_error(path, where, f"lower {j['lower']} > upper {j['upper']}")
            if j["dof"] not in dofs:
                raise hand_error(path, where, f"DOF {j['dof']!r} is not in dofs")
            driven.add(j["dof"])
    orphans = [n for n in links[1:] if n not in children]
    if orphans:
        raise hand_error(path, f"link '{orphans[0]}'", "is the child of no joint")
    idle = [d for d in dofs if d not in driven]
    if idle:
        raise hand_error(path, f"dof '{idle[0]}'", "drives no joint")
    for pair in spec.get("exclude", []):
        if len(pair) != 2 or any(n not in index for n in pair):
            raise hand_error(path, "exclude", f"{list(pair)}: expected a pair of link names")
