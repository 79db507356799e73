"""From a results record to what the simulation needs: the scene's MJCF and each grasp's start.

Nothing is re-planned. The hand comes from ``scene.hand`` (its links' collision pieces and
materials as recorded; the joints from the recorded joint frames, or for older files from
the hand's own forward kinematics, :mod:`primgrasp.validate.kinematics`), the object from
``scene.object`` (mesh, mass, centre of gravity, material; convex pieces from
:mod:`primgrasp.validate.pieces`), friction from the material table and ``scene.friction``,
and each grasp's start from its palm pose, joint values, contacts and link poses.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from primgrasp.hands.spec import quat_to_matrix
from primgrasp.results import Grasp, PlanResult
from primgrasp.scene_record import HandRecord, LinkRecord
from primgrasp.validate.friction import friction_table, pair_friction
from primgrasp.validate.kinematics import Tree, hand_tree
from primgrasp.validate.mjcf import GraspState, ObjectBody, scene_xml
from primgrasp.validate.pieces import convex_pieces
from primgrasp.validate.protocol import Protocol

__all__ = ["Setup", "object_inertia", "setup_for"]


def object_inertia(mesh: trimesh.Trimesh, mass: float) -> np.ndarray:
    """(3, 3) inertia (kg m^2) of the object about its centre of gravity: the uniform solid's
    for a watertight mesh, scaled to ``mass``; otherwise its bounding box's."""
    if mesh.is_watertight and mesh.volume > 0:
        inertia = np.asarray(mesh.moment_inertia) * (mass / mesh.mass)
    else:
        e = mesh.extents
        inertia = np.diag(
            mass
            / 12.0
            * np.array([e[1] ** 2 + e[2] ** 2, e[0] ** 2 + e[2] ** 2, e[0] ** 2 + e[1] ** 2])
        )
    ev = np.linalg.eigvalsh(inertia)
    if ev.min() <= 1e-12 * max(ev.max(), 1e-30):  # a flat mesh: keep MuJoCo's checks happy
        inertia = inertia + np.eye(3) * 1e-6 * max(ev.max(), mass * 1e-6)
    return inertia


@dataclass(frozen=True)
class Setup:
    """A result's validation scene: the hand ``tree``, the recorded ``links``, the friction
    per link, the ``object``, the ``xml`` (no grasp), the protocol and the compiled hand."""

    tree: Tree
    links: tuple[LinkRecord, ...]
    link_friction: dict[str, float]
    object: ObjectBody
    protocol: Protocol
    hand: Any
    xml: str

    @property
    def moving(self) -> tuple[Any, ...]:
        return tuple(j for j in self.tree.joints if j.kind != "fixed")

    def state(self, grasp: Grasp) -> GraspState:
        """The start of ``grasp``: mount pose, joints, servo targets and push force."""
        root = self.tree.root
        if root in grasp.link_poses:
            pos, q = grasp.link_poses[root]
        else:
            pose = self.hand.link_poses(grasp.position, grasp.wxyz, dict(grasp.joints))[root]
            pos, q = tuple(pose["position"]), tuple(pose["wxyz"])
        p = self.protocol
        force = p.push_accel * self.object.mass
        grip = p.squeeze_grip * force
        levers = self.levers(grasp)
        contact, squeeze = [], []
        for j in self.moving:
            qj = float(grasp.joints.get(j.name, j.ref))
            kp = p.kp_revolute if j.kind == "revolute" else p.kp_prismatic
            lever = levers.get(j.name)
            sign = self.tree.closing.get(j.dof, 0.0)
            if lever is None:  # nothing to press: the DOF's squeeze through the coupling
                step = p.squeeze_revolute if j.kind == "revolute" else p.squeeze_prismatic
                sign *= j.scale
            else:  # the joint's own offset: blocked at the contact, kp * step = grip * lever
                step = grip * lever / kp if j.kind == "revolute" else grip / kp
                sign *= float(np.sign(j.scale))
            contact.append(qj)
            squeeze.append(qj + sign * step)
        return GraspState(
            tuple(pos),
            tuple(q),
            {j.name: float(grasp.joints.get(j.name, j.ref)) for j in self.moving},
            tuple(contact),
            tuple(squeeze),
            force,
        )

    def levers(self, grasp: Grasp) -> dict[str, float]:
        """Per moving joint with a planned contact on its chain (its child link or any link
        below): the largest distance (m) from the joint's axis to such a contact, at the
        planned configuration; prismatic joints get 0 (no lever). Joints whose chain has no
        contact are absent."""
        below: dict[str, set[str]] = {}
        for j in reversed(self.tree.joints):  # parents before children: children first here
            below[j.name] = {j.child}.union(
                *(below[c.name] for c in self.tree.joints if c.parent == j.child)
            )
        poses = grasp.link_poses
        out: dict[str, float] = {}
        for j in self.moving:
            points = [np.asarray(c.point) for c in grasp.contacts if c.link in below[j.name]]
            if not points:
                continue
            if j.kind != "revolute" or j.child not in poses:
                out[j.name] = 0.0
                continue
            pos, q = poses[j.child]
            rot = quat_to_matrix(q)
            axis = rot @ np.asarray(j.axis)
            anchor = rot @ np.asarray(j.anchor) + np.asarray(pos)
            out[j.name] = max(float(np.linalg.norm(np.cross(axis, x - anchor))) for x in points)
        return out

    def grasp_xml(self, grasp: Grasp) -> str:
        """The scene with ``grasp``'s keyframe: what ``primgrasp export-mjcf`` writes."""
        return scene_xml(
            self.tree,
            self.links,
            self.link_friction,
            self.object,
            self.protocol,
            state=self.state(grasp),
        )


def setup_for(
    result: PlanResult, protocol: Protocol, results_path: str | Path | None = None
) -> Setup:
    """The validation scene of ``result`` (mesh paths resolved as the viewer does, relative
    to ``results_path``'s folder)."""
    from primgrasp.drawing import hand_model, object_mesh

    scene = result.scene
    o = scene.object
    mesh = object_mesh(result, results_path)
    mass = float(o.mass or 0.0)
    if not mass > 0:
        raise ValueError("results: scene.object.mass: expected a mass > 0 kg to simulate")
    cog = tuple(float(x) for x in (mesh.center_mass if o.cog is None else o.cog))
    hand = hand_model(result).hand
    rec = scene.hand or HandRecord()
    tree = hand_tree(hand, rec.joint_frames)
    links = rec.links or HandRecord.from_dict(hand.describe()).links or ()
    table = friction_table(scene.friction or ())
    material = o.material or "plastic"
    friction = {
        link.name: pair_friction(table, link.material or "plastic", material) for link in links
    }
    obj = ObjectBody(convex_pieces(mesh), mass, cog, object_inertia(mesh, mass), material)  # type: ignore[arg-type]
    xml = scene_xml(tree, links, friction, obj, protocol)
    return Setup(tree, links, friction, obj, protocol, hand, xml)
