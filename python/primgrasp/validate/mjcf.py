"""The validation scene as MJCF: the hand on a mocap body, the object on a free joint.

Everything is in the object frame of the plan (the object starts at the world origin),
metres and radians; MuJoCo's quaternions are (w, x, y, z) like ours. Names in the scene:

- ``palm_mount``: the mocap body, at the root link's planned pose; it carries the root link's
  geoms and, below it, one body per link (``hand/LINK``) on its joint (``hand/JOINT``, with
  ``ref`` so that ``qpos`` is the planner's joint value, :mod:`primgrasp.validate.kinematics`);
- ``servo/JOINT``: a position actuator on every moving joint (docs/validation.md says why per
  joint rather than per DOF);
- ``object``: a body on the free joint ``object``, with the scene's mass at the scene's centre
  of gravity, and one mesh geom per convex piece (``object/piece{i}``);
- with a grasp, the keyframe ``grasp`` (qpos, mocap pose, the contact-phase ``ctrl``) and the
  custom numerics ``primgrasp_squeeze_ctrl`` (the squeeze targets, per actuator) and
  ``primgrasp_push_force`` (N), plus the protocol as JSON in the custom text
  ``primgrasp_protocol``: all :func:`primgrasp.validate.simulate.run_protocol` needs.

Contact parameters: hand geoms have ``priority`` 1, so each hand-object contact takes the hand
geom's friction (the pair's coefficient from the material table, times the protocol's
``friction_scale``), ``condim``, ``solref`` and ``solimp`` (MuJoCo docs, "Contact parameters").
Hand geoms collide only with the object (``contype`` 1, ``conaffinity`` 0; the object's
``conaffinity`` 1): the hand's own links never collide with each other here.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from primgrasp.scene_record import LinkRecord
from primgrasp.validate.kinematics import Tree
from primgrasp.validate.protocol import Protocol

__all__ = ["GraspState", "ObjectBody", "scene_xml"]


@dataclass(frozen=True)
class ObjectBody:
    """The object: convex ``pieces`` (each (n, 3) m), ``mass`` kg, ``cog`` (3,) m,
    ``inertia`` (3, 3) kg m^2 about the cog, its ``material``."""

    pieces: tuple[np.ndarray, ...]
    mass: float
    cog: tuple[float, float, float]
    inertia: np.ndarray
    material: str


@dataclass(frozen=True)
class GraspState:
    """One grasp's start: the mount's pose (``mount_position``, ``mount_wxyz``: the root link
    in the object frame), each moving joint's value (name -> rad or m), the servo targets of
    the contact phase and of the squeeze (per actuator, in actuator order), and the push (N)."""

    mount_position: tuple[float, ...]
    mount_wxyz: tuple[float, ...]
    joints: dict[str, float]
    contact_ctrl: tuple[float, ...]
    squeeze_ctrl: tuple[float, ...]
    push_force: float


def _f(x: float) -> str:
    return repr(float(x))


def _v(xs: Sequence[float] | np.ndarray) -> str:
    return " ".join(_f(x) for x in np.asarray(xs, dtype=float).reshape(-1))


def _geom(piece: Mapping[str, Any], name: str, attrs: str) -> tuple[str, str]:
    """A piece as a ``<geom>`` (and a mesh asset for a convex piece)."""
    pose = piece.get("pose") or {}
    place = (
        f'pos="{_v(pose.get("position", (0, 0, 0)))}" quat="{_v(pose.get("wxyz", (1, 0, 0, 0)))}"'
    )
    t = piece["type"]
    asset = ""
    if t == "box":
        shape = f'type="box" size="{_v(piece["half_extents"])}"'
    elif t == "sphere":
        shape = f'type="sphere" size="{_f(piece["radius"])}"'
    elif t in ("capsule", "cylinder"):
        shape = f'type="{t}" size="{_f(piece["radius"])} {_f(piece["half_length"])}"'
    elif t == "convex":
        asset = f'    <mesh name={quoteattr(name)} vertex="{_v(piece["vertices"])}"/>\n'
        shape = f'type="mesh" mesh={quoteattr(name)}'
    else:
        raise ValueError(f"scene.hand: piece {name}: unknown type {t!r}")
    return f"<geom name={quoteattr(name)} {shape} {place} {attrs}/>", asset


def scene_xml(
    tree: Tree,
    links: Sequence[LinkRecord],
    link_friction: Mapping[str, float],
    obj: ObjectBody,
    protocol: Protocol,
    *,
    state: GraspState | None = None,
    model_name: str = "primgrasp_validation",
) -> str:
    """The MJCF text of the validation scene (``state``: with that grasp's keyframe)."""
    p = protocol
    pieces = {link.name: list(link.pieces) for link in links}
    assets: list[str] = []

    def link_geoms(link: str, indent: str) -> list[str]:
        out = []
        mu = link_friction.get(link, 0.0) * p.friction_scale
        attrs = (
            f'contype="1" conaffinity="0" priority="1" condim="{p.condim}"'
            f' friction="{_f(mu)} {_f(p.torsional_friction)} 0.0001"'
            f' solimp="{_v(p.solimp)}" solref="{_v(p.solref)}" density="{_f(p.hand_density)}"'
            ' rgba="0.55 0.6 0.7 1"'
        )
        for i, piece in enumerate(pieces.get(link, [])):
            g, a = _geom(piece, f"hand/{link}/{i}", attrs)
            out.append(indent + g)
            if a:
                assets.append(a)
        if not out:  # a link without geometry still needs a mass to move
            out.append(indent + '<inertial pos="0 0 0" mass="0.001" diaginertia="1e-8 1e-8 1e-8"/>')
        return out

    children: dict[str, list[Any]] = {}
    for j in tree.joints:
        children.setdefault(j.parent, []).append(j)

    tree_order: list[Any] = []  # the moving joints in MuJoCo's qpos order (depth first)

    def body(j: Any, depth: int) -> list[str]:
        ind = "  " * depth
        if j.kind != "fixed":
            tree_order.append(j)
        out = [
            f'{ind}<body name={quoteattr("hand/" + j.child)} pos="{_v(j.position)}"'
            f' quat="{_v(j.wxyz)}">'
        ]
        if j.kind != "fixed":
            kind = "hinge" if j.kind == "revolute" else "slide"
            kp = p.kp_revolute if j.kind == "revolute" else p.kp_prismatic
            arm = p.armature_revolute if j.kind == "revolute" else p.armature_prismatic
            out.append(
                f'{ind}  <joint name={quoteattr("hand/" + j.name)} type="{kind}"'
                f' pos="{_v(j.anchor)}" axis="{_v(j.axis)}" ref="{_f(j.ref)}" limited="true"'
                f' range="{_f(j.lower)} {_f(j.upper)}" damping="{_f(kp * p.damping_time)}"'
                f' armature="{_f(arm)}"/>'
            )
        out += link_geoms(j.child, ind + "  ")
        for c in children.get(j.child, []):
            out += body(c, depth + 1)
        out.append(f"{ind}</body>")
        return out

    moving = [j for j in tree.joints if j.kind != "fixed"]
    mount_pos = state.mount_position if state else (0.0, 0.0, 0.0)
    mount_q = state.mount_wxyz if state else (1.0, 0.0, 0.0, 0.0)
    hand_lines = [
        f'    <body name="palm_mount" mocap="true" pos="{_v(mount_pos)}" quat="{_v(mount_q)}">'
    ]
    hand_lines += link_geoms(tree.root, "      ")
    for c in children.get(tree.root, []):
        hand_lines += body(c, 3)
    hand_lines.append("    </body>")

    obj_lines = [
        '    <body name="object" pos="0 0 0">',
        '      <freejoint name="object"/>',
        f'      <inertial pos="{_v(obj.cog)}" mass="{_f(obj.mass)}" fullinertia="'
        + _v(
            [
                obj.inertia[0, 0],
                obj.inertia[1, 1],
                obj.inertia[2, 2],
                obj.inertia[0, 1],
                obj.inertia[0, 2],
                obj.inertia[1, 2],
            ]
        )
        + '"/>',
    ]
    for i, piece in enumerate(obj.pieces):
        name = f"object/piece{i}"
        assets.append(f'    <mesh name="{name}" vertex="{_v(piece)}"/>\n')
        obj_lines.append(
            f'      <geom name="{name}" type="mesh" mesh="{name}" contype="0" conaffinity="1"'
            ' friction="0 0 0" rgba="0.9 0.6 0.3 1"/>'
        )
    obj_lines.append("    </body>")

    actuators = [
        f"    <position name={quoteattr('servo/' + j.name)} joint={quoteattr('hand/' + j.name)}"
        f' kp="{_f(p.kp_revolute if j.kind == "revolute" else p.kp_prismatic)}"/>'
        for j in moving
    ]
    gravity = "" if p.gravity else ' gravity="disable"'
    out = [
        f'<mujoco model="{model_name}">',
        "  <!-- primgrasp's grasp validation scene (docs/validation.md), object frame, SI -->",
        '  <compiler angle="radian" inertiafromgeom="true" boundmass="1e-6" boundinertia="1e-10"/>',
        f'  <option timestep="{_f(p.timestep)}" integrator="{p.integrator}" cone="{p.cone}"'
        f' noslip_iterations="{p.noslip_iterations}" impratio="{_f(p.impratio)}">',
        f"    <flag{gravity}/>",
        "  </option>",
        "  <asset>",
        "".join(assets).rstrip("\n"),
        "  </asset>",
        "  <worldbody>",
        '    <light pos="0 0 1" dir="0 0 -1"/>',
        *hand_lines,
        *obj_lines,
        "  </worldbody>",
        "  <actuator>",
        *actuators,
        "  </actuator>",
    ]
    if state is not None:
        qpos = [state.joints.get(j.name, j.ref) for j in tree_order] + [0, 0, 0, 1, 0, 0, 0]
        out += [
            "  <keyframe>",
            f'    <key name="grasp" qpos="{_v(qpos)}" mpos="{_v(state.mount_position)}"'
            f' mquat="{_v(state.mount_wxyz)}" ctrl="{_v(state.contact_ctrl)}"/>',
            "  </keyframe>",
            "  <custom>",
            f'    <numeric name="primgrasp_squeeze_ctrl" data="{_v(state.squeeze_ctrl)}"/>',
            f'    <numeric name="primgrasp_push_force" data="{_f(state.push_force)}"/>',
            f'    <text name="primgrasp_protocol" data={quoteattr(json.dumps(p.to_dict()))}/>',
            "  </custom>",
        ]
    out.append("</mujoco>")
    return "\n".join(out) + "\n"
