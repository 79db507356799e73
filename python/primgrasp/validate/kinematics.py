"""The hand's kinematic tree as MuJoCo needs it.

The joint table records each joint's frame in its parent link (``origin``) and its motion in
that frame (``axis`` of a revolute or prismatic joint, or the ``dh`` parameters
``Rz(q + theta0) Tz(d) Tx(a) Rx(alpha)``): the core's own definitions, so the tree is built
from them exactly (:func:`exact_tree`; ``child = parent @ origin @ M(q)``). A results file
records that table (``scene.hand.joint_frames``). Results written before it (and a core
without the fields) fall back to the recovery below (:func:`probed_tree`).

Recovery: the tree is recovered from :meth:`primgrasp.hands.Hand.link_poses`, the planner's own
kinematics. Whatever the convention (the hand spec's ``parent @ origin @ M(q)``, or the
Barrett's Denavit-Hartenberg chain, whose link frames sit on the *next* joint's axis), a
joint moves its child relative to its parent by a rotation about, or a translation along, a
line fixed in the child frame. With ``T(q) = parent^-1 @ child`` at the reference values
``q_ref`` (the middle of each joint's range) and ``D = T(q_ref)^-1 T(q_ref + e) = [R | t]``:

- revolute: ``R = rot(a, e)`` gives the axis ``a``; a point ``c`` on it solves
  ``(I - R) c = t`` (least squares: the point nearest the child's origin);
- prismatic: ``R = I`` and ``t = e a``.

Each MuJoCo body is defined at ``T(q_ref)`` with the joint's ``ref`` = ``q_ref``, so MuJoCo's
``qpos`` is the planner's joint value itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from primgrasp.hands.spec import matrix_to_wxyz, quat_to_matrix

__all__ = ["Joint", "Tree", "exact_tree", "hand_tree", "probed_tree"]

#: The probing step (rad or m): the relations above are exact for any step.
_PROBE = 0.05


@dataclass(frozen=True)
class Joint:
    """A joint as the MJCF scene declares it: ``kind`` revolute, prismatic or fixed; the child
    body's ``position`` (3,) m and ``wxyz`` in the parent at ``ref``; ``axis`` (3,) unit in
    the child frame; ``lower``/``upper`` limits; ``dof``, ``scale``, ``offset``
    (``q = scale * q_dof + offset``)."""

    name: str
    kind: str
    parent: str
    child: str
    position: tuple[float, float, float]
    wxyz: tuple[float, float, float, float]
    axis: tuple[float, float, float]
    anchor: tuple[float, float, float]
    ref: float
    lower: float
    upper: float
    dof: str
    scale: float
    offset: float


@dataclass(frozen=True)
class Tree:
    """The hand's links (root first), its joints (parents before children) and the closing
    sign per DOF (+1 or -1: the direction of the DOF that closes the hand; 0 for none)."""

    root: str
    links: tuple[str, ...]
    joints: tuple[Joint, ...]
    closing: dict[str, float]


def _matrix(pose: dict[str, Any]) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = quat_to_matrix(pose["wxyz"])
    m[:3, 3] = pose["position"]
    return m


def _relative(poses: dict[str, Any], parent: str, child: str) -> np.ndarray:
    return np.linalg.inv(_matrix(poses[parent])) @ _matrix(poses[child])


def _rotation_axis(r: np.ndarray) -> np.ndarray:
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return v / np.linalg.norm(v)


def _has_frames(table: Any) -> bool:
    return all("origin" in j and (j["type"] == "fixed" or "axis" in j or "dh" in j) for j in table)


def hand_tree(hand: Any, table: Any = None) -> Tree:
    """The kinematic tree of ``hand`` (a :class:`primgrasp.hands.Hand`): exact from the joint
    table (``table``, as a results file records it, else the hand's own) when it has the
    joint frames, else recovered from the forward kinematics."""
    for t in (table, hand.joints):
        if t and _has_frames(t):
            return exact_tree(hand, t)
    return probed_tree(hand)


def _motion(j: Any, q: float) -> np.ndarray:
    m = np.eye(4)
    if "dh" in j:
        dh = j["dh"]
        th, al = q + float(dh["theta0"]), float(dh["alpha"])
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
        m[:3, :3] = [[ct, -st * ca, st * sa], [st, ct * ca, -ct * sa], [0.0, sa, ca]]
        m[:3, 3] = [float(dh["a"]) * ct, float(dh["a"]) * st, float(dh["d"])]
    elif j["type"] == "revolute":
        a = np.asarray(j["axis"], dtype=float)
        k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        m[:3, :3] = np.eye(3) + np.sin(q) * k + (1 - np.cos(q)) * (k @ k)
    elif j["type"] == "prismatic":
        m[:3, 3] = q * np.asarray(j["axis"], dtype=float)
    return m


def _joint(j: Any, t: np.ndarray, axis: np.ndarray, anchor: np.ndarray, ref: float) -> Joint:
    """A :class:`Joint` from a row of the hand's joint table, its frame ``t`` in the parent link
    at ``ref`` and its motion's ``axis`` and ``anchor`` (child frame)."""
    return Joint(
        name=j["name"],
        kind=j["type"],
        parent=j["parent"],
        child=j["child"],
        position=tuple(float(x) for x in t[:3, 3]),  # type: ignore[arg-type]
        wxyz=tuple(float(x) for x in matrix_to_wxyz(t[:3, :3])),  # type: ignore[arg-type]
        axis=tuple(float(x) for x in axis),  # type: ignore[arg-type]
        anchor=tuple(float(x) for x in anchor),  # type: ignore[arg-type]
        ref=ref,
        lower=float(j["lower"]),
        upper=float(j["upper"]),
        dof=str(j["dof"]),
        scale=float(j["scale"]),
        offset=float(j["offset"]),
    )


def exact_tree(hand: Any, table: Any) -> Tree:
    """The tree from a joint table with frames (``origin``, ``axis`` or ``dh``)."""
    joints = []
    for j in table:
        o = np.eye(4) if j.get("origin") is None else _matrix(j["origin"])
        moving = j["type"] != "fixed"
        ref = 0.5 * (float(j["lower"]) + float(j["upper"])) if moving else 0.0
        m = _motion(j, ref) if moving else np.eye(4)
        t = o @ m
        # the motion's line (joint frame: its axis, or z for DH, through the joint frame's
        # origin) in the child frame at ref
        line = np.asarray([0.0, 0.0, 1.0] if "dh" in j else j.get("axis", [0.0, 0.0, 1.0]))
        axis = m[:3, :3].T @ line if moving else np.zeros(3)
        anchor = -m[:3, :3].T @ m[:3, 3] if j["type"] == "revolute" else np.zeros(3)
        joints.append(_joint(j, t, axis, anchor, ref))
    closing = {str(d): float(np.sign(s)) for d, s in hand.core.close_speeds}
    links = tuple(hand.link_names)
    return Tree(links[0], links, tuple(joints), closing)


def probed_tree(hand: Any) -> Tree:
    """The tree recovered from ``hand.link_poses`` (results files without joint frames)."""
    table = hand.joints
    moving = [j for j in table if j["type"] != "fixed"]
    ref = {j["name"]: 0.5 * (float(j["lower"]) + float(j["upper"])) for j in moving}
    origin = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0])
    base = hand.link_poses(*origin, ref)
    joints = []
    for j in table:
        t = _relative(base, j["parent"], j["child"])
        axis, anchor = np.zeros(3), np.zeros(3)
        if j["type"] != "fixed":
            e = min(_PROBE, 0.5 * (float(j["upper"]) - float(j["lower"]))) or _PROBE
            probe = hand.link_poses(*origin, {**ref, j["name"]: ref[j["name"]] + e})
            step = np.linalg.inv(t) @ _relative(probe, j["parent"], j["child"])
            if j["type"] == "revolute":
                axis = _rotation_axis(step[:3, :3])
                anchor = np.linalg.lstsq(np.eye(3) - step[:3, :3], step[:3, 3], rcond=None)[0]
            else:
                axis = step[:3, 3] / np.linalg.norm(step[:3, 3])
        joints.append(_joint(j, t, axis, anchor, ref.get(j["name"], 0.0)))
    closing = {str(d): float(np.sign(s)) for d, s in hand.core.close_speeds}
    links = tuple(hand.link_names)
    return Tree(links[0], links, tuple(joints), closing)
