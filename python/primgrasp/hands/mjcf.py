"""MJCF (MuJoCo XML) hand files -> hand spec dicts (docs/hand-spec.md).

The file is parsed and compiled by MuJoCo itself (``mujoco.MjModel.from_xml_path``) and the
spec is read from the compiled model, so ``<default>`` classes, ``childclass``, ``<include>``,
``autolimits``, angle units, ``fromto`` and mesh recentring are resolved exactly as MuJoCo
resolves them; nothing here reads the XML.

Mapping:

- bodies -> links named as the bodies (an unnamed body ``i`` is ``body{i}``); the world body is
  skipped (its geoms too); the one body hanging on the world is the root, at the identity. Several
  such bodies, or a joint on the root (a free joint included), are errors.
- ``hinge`` -> ``revolute``, ``slide`` -> ``prismatic``; ``ball`` and ``free`` are errors. A
  body without joints hangs on a ``fixed`` joint named ``BODY/fixed``.
- Joint frames. MuJoCo places a body at ``X = P @ T(body_pos) @ R(body_quat)`` and then moves it
  by each of its joints in turn about (hinge) or along (slide) an axis through the joint's
  ``jnt_pos`` in the body frame: ``X <- X @ T(p) @ M(q - ref) @ T(-p)`` (``ref`` is the joint's
  ``qpos0``). The spec's ``child = parent @ origin @ M(q)`` has no room for the trailing
  ``T(-p)``, so the link of a body whose last joint has ``jnt_pos = p`` is the MuJoCo body
  frame moved by ``p`` (the joint anchor ``data.xanchor``, same orientation as ``data.xquat``),
  and that body's geoms and child bodies are shifted by ``-p`` in it. The joint origin is
  ``T(-p_parent) @ T(body_pos) @ R(body_quat) @ T(p) @ M(-ref)``, which reproduces MuJoCo's
  kinematics exactly (``p = 0`` in most files, where the link is the body frame).
- Several joints on one body are chained through dummy links without geometry named
  ``BODY/JOINT`` (the link after each joint but the last): the k-th joint's origin is
  ``T(-p_{k-1}) @ T(p_k) @ M(-ref_k)``.
- Limits: ``jnt_range`` when limited; an unlimited hinge gets -pi..pi, an unlimited slide is an
  error.
- Active joint equalities (``mjEQ_JOINT``, ``q1 - ref1 = c0 + c1 (q2 - ref2)``) make joint1 follow
  joint2's DOF: ``scale = c1 * scale2``, ``offset = ref1 + c0 + c1 (offset2 - ref2)``; a
  nonzero c2..c4 (nonlinear) is an error; without joint2 (or with c1 = 0) joint1 is held at a
  constant and becomes a ``fixed`` joint at that value. Each joint not slaved so is its own DOF,
  named as the joint (actuators do not change this: an unactuated joint is a DOF as well).
  Other active equalities (connect, weld, tendon, ...) and any tendon are errors, since they
  couple joints in ways a spec cannot say.
- Collision geoms are those with ``contype`` or ``conaffinity`` nonzero: box, sphere, capsule,
  cylinder; an ellipsoid becomes the ``convex`` hull of 162 points on its surface (an inscribed
  polytope: its faces lie within 1.8 % of the radii inside the surface); a mesh becomes the
  ``convex`` hull of its compiled vertices (``mesh_vert``, float32, which MuJoCo has recentred;
  ``geom_pos``/``geom_quat`` place them).
  Plane, hfield and sdf geoms on the hand are errors. Non-colliding mesh and box geoms go to
  ``visual``.
- ``<exclude>`` pairs (``exclude_signature``) -> ``exclude`` as link-name pairs.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from primgrasp.extras import require
from primgrasp.hands.errors import hand_error
from primgrasp.hands.spec import (
    box_piece,
    capsule_piece,
    convex_piece,
    cylinder_piece,
    fixed_joint,
    pose_from_matrix,
    quat_to_matrix,
    sphere_piece,
    visual_mesh,
)

__all__ = ["load_mjcf"]


def _t(p: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = p
    return m


def _tr(p: np.ndarray, wxyz: np.ndarray) -> np.ndarray:
    m = _t(p)
    m[:3, :3] = quat_to_matrix(wxyz)
    return m


def _motion(kind: str, axis: np.ndarray, q: float) -> np.ndarray:
    """(4, 4) M(q): rotation by q about the unit ``axis`` (revolute) or translation q * axis."""
    if kind == "prismatic":
        return _t(q * axis)
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    m = np.eye(4)
    m[:3, :3] = np.eye(3) + np.sin(q) * k + (1.0 - np.cos(q)) * (k @ k)
    return m


def _compile(path: Path, shown: str) -> Any:
    mujoco = require("mujoco", "an MJCF hand")

    if not path.is_file():
        raise hand_error(shown, "", "MJCF file not found")
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except Exception as e:  # MuJoCo raises ValueError with a multi-line message
        raise hand_error(shown, "", f"MuJoCo refused it: {e}") from e


def _names(model: Any, obj: Any, count: int, stem: str) -> list[str]:
    mujoco = require("mujoco", "an MJCF hand")

    return [mujoco.mj_id2name(model, obj, i) or f"{stem}{i}" for i in range(count)]


def _ellipsoid_points(radii: np.ndarray) -> np.ndarray:
    return np.asarray(trimesh.creation.icosphere(subdivisions=2).vertices) * radii


def load_mjcf(path: str | PathLike[str]) -> dict[str, Any]:
    """Load an MJCF hand into a hand spec dict (docs/hand-spec.md), without a ``profile``.

    Parameters
    ----------
    path : the MJCF ``.xml`` file (its assets resolve as MuJoCo resolves them).

    Raises
    ------
    HandError : one line naming the file and the element: a file MuJoCo refuses (with its
        message), tendons, free/ball joints, several root bodies, joints on the root, unlimited
        slides, nonlinear or unsupported equalities, plane/hfield/sdf geoms.
    """
    mujoco = require("mujoco", "an MJCF hand")

    shown = str(path)
    file = Path(path).expanduser().resolve()
    m = _compile(file, shown)
    if m.ntendon > 0:
        tname = _names(m, mujoco.mjtObj.mjOBJ_TENDON, m.ntendon, "tendon")[0]
        raise hand_error(
            shown,
            f"tendon '{tname}'",
            "tendons are not supported; expected joints coupled only by joint equalities",
        )
    bodies = _names(m, mujoco.mjtObj.mjOBJ_BODY, m.nbody, "body")
    jnames = _names(m, mujoco.mjtObj.mjOBJ_JOINT, m.njnt, "joint")
    for j in range(m.njnt):
        jt = int(m.jnt_type[j])
        if jt in (int(mujoco.mjtJoint.mjJNT_FREE), int(mujoco.mjtJoint.mjJNT_BALL)):
            kind = "free" if jt == int(mujoco.mjtJoint.mjJNT_FREE) else "ball"
            raise hand_error(
                shown,
                f"joint '{jnames[j]}' (body '{bodies[m.jnt_bodyid[j]]}')",
                f"{kind} joints are not supported; expected hinge or slide",
            )
    roots = [b for b in range(1, m.nbody) if int(m.body_parentid[b]) == 0]
    if len(roots) != 1:
        found = ", ".join(bodies[b] for b in roots) or "none"
        raise hand_error(shown, "worldbody", f"expected one hand body in the world, found {found}")
    root = roots[0]
    hand_bodies = list(range(1, m.nbody))  # one root: all bodies, parents before children
    if m.body_jntnum[root] > 0:
        j = int(m.body_jntadr[root])
        raise hand_error(
            shown,
            f"joint '{jnames[j]}' (body '{bodies[root]}')",
            "the root body must not have a joint; expected it fixed to the world",
        )

    coupling = _equalities(m, shown, jnames)

    # shift[b]: the position of body b's link frame in the MuJoCo body frame (last joint's pos)
    shift = {b: np.zeros(3) for b in hand_bodies}
    links: list[dict[str, Any]] = []
    joints: list[dict[str, Any]] = []
    dofs: list[str] = []
    used_joint_names = set(jnames)
    for b in hand_bodies:
        if b != root:
            parent = int(m.body_parentid[b])
            frame = _t(-shift[parent]) @ _tr(m.body_pos[b], m.body_quat[b])
            parent_link = bodies[parent]
            nj, adr = int(m.body_jntnum[b]), int(m.body_jntadr[b])
            if nj == 0:
                name = f"{bodies[b]}/fixed"
                while name in used_joint_names:
                    name += "_"
                used_joint_names.add(name)
                joints.append(_fixed(name, parent_link, bodies[b], frame))
            prev_p = None
            for k in range(nj):
                j = adr + k
                p = np.asarray(m.jnt_pos[j], dtype=float)
                child = bodies[b] if k == nj - 1 else f"{bodies[b]}/{jnames[j]}"
                origin = frame if prev_p is None else _t(-prev_p)
                joint = _joint(m, j, jnames, parent_link, child, origin @ _t(p), coupling, shown)
                joints.append(joint)
                if joint["type"] != "fixed" and joint["dof"] == jnames[j]:
                    dofs.append(jnames[j])
                if k < nj - 1:
                    links.append({"name": child, "material": None, "pieces": []})
                parent_link, prev_p = child, p
            if nj > 0:
                shift[b] = np.asarray(m.jnt_pos[adr + nj - 1], dtype=float)
        pieces, visual = _geoms(m, b, shift[b], bodies[b], shown)
        entry: dict[str, Any] = {"name": bodies[b], "material": None, "pieces": pieces}
        if visual:
            entry["visual"] = visual
        links.append(entry)

    # MuJoCo numbers bodies depth-first and each body's dummy links precede it, so the root comes
    # first and every parent before its children, as the spec asks
    exclude = []
    for sig in np.asarray(m.exclude_signature, dtype=np.int64).reshape(-1):
        b1, b2 = int(sig) >> 16, int(sig) & 0xFFFF
        if b1 in shift and b2 in shift:
            exclude.append([bodies[b1], bodies[b2]])
    model_name = m.names.split(b"\0", 1)[0].decode() or file.stem
    return {
        "name": model_name,
        "source": str(file),
        "links": links,
        "joints": joints,
        "dofs": dofs,
        "exclude": exclude,
    }


def _fixed(name: str, parent: str, child: str, origin: np.ndarray) -> dict[str, Any]:
    return fixed_joint(name, parent, child, pose_from_matrix(origin))


def _joint(
    m: Any,
    j: int,
    names: list[str],
    parent: str,
    child: str,
    origin: np.ndarray,
    coupling: dict[int, tuple[int | None, float, float]],
    shown: str,
) -> dict[str, Any]:
    mujoco = require("mujoco", "an MJCF hand")

    name = names[j]
    kind = "revolute" if int(m.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_HINGE) else "prismatic"
    axis = np.asarray(m.jnt_axis[j], dtype=float)
    axis = axis / np.linalg.norm(axis)
    ref = float(m.qpos0[m.jnt_qposadr[j]])
    origin = origin @ _motion(kind, axis, -ref)
    master, scale, offset = coupling.get(j, (j, 1.0, 0.0))
    if master is None:  # held at a constant by an equality: a fixed joint at that value
        return _fixed(name, parent, child, origin @ _motion(kind, axis, offset))
    if m.jnt_limited[j]:
        lo, hi = (float(v) for v in m.jnt_range[j])
    elif kind == "revolute":
        lo, hi = -float(np.pi), float(np.pi)
    else:
        raise hand_error(shown, f"joint '{name}'", "slide joint without a range; expected range")
    return {
        "name": name,
        "type": kind,
        "parent": parent,
        "child": child,
        "origin": pose_from_matrix(origin),
        "axis": [float(v) for v in axis],
        "lower": lo,
        "upper": hi,
        "dof": names[master],
        "scale": float(scale),
        "offset": float(offset),
        "breakaway": False,
    }


def _equalities(
    m: Any, shown: str, jnames: list[str]
) -> dict[int, tuple[int | None, float, float]]:
    """Joint id -> (DOF joint id or None for a constant, scale, offset) from joint equalities."""
    mujoco = require("mujoco", "an MJCF hand")

    eqnames = _names(m, mujoco.mjtObj.mjOBJ_EQUALITY, m.neq, "equality")
    direct: dict[int, tuple[int | None, float, float]] = {}
    for e in range(m.neq):
        if not m.eq_active0[e]:
            continue
        where = f"equality '{eqnames[e]}'"
        if int(m.eq_type[e]) != int(mujoco.mjtEq.mjEQ_JOINT):
            kind = mujoco.mjtEq(int(m.eq_type[e])).name.removeprefix("mjEQ_").lower()
            raise hand_error(
                shown, where, f"{kind} equalities are not supported; expected joint equalities"
            )
        j1, j2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
        c = np.asarray(m.eq_data[e][:5], dtype=float)
        if np.any(c[2:] != 0.0):
            raise hand_error(
                shown, where, f"polycoef {list(c)} is nonlinear; expected only c0 and c1 nonzero"
            )
        if j1 in direct:
            raise hand_error(shown, where, f"joint '{jnames[j1]}' is already set by an equality")
        ref1 = float(m.qpos0[m.jnt_qposadr[j1]])
        if j2 < 0 or c[1] == 0.0:
            direct[j1] = (None, 0.0, float(ref1 + c[0]))
        else:
            ref2 = float(m.qpos0[m.jnt_qposadr[j2]])
            # q1 = ref1 + c0 + c1 (q2 - ref2) = c1 * q2 + (ref1 + c0 - c1 ref2)
            direct[j1] = (j2, float(c[1]), float(ref1 + c[0] - c[1] * ref2))
    resolved: dict[int, tuple[int | None, float, float]] = {}
    for j in direct:
        master, scale, offset = direct[j]
        seen = {j}
        while master is not None and master in direct:
            if master in seen:
                raise hand_error(shown, f"joint '{jnames[j]}'", "joint equalities form a cycle")
            seen.add(master)
            nxt, s2, o2 = direct[master]
            # q_j = scale * q_master + offset and q_master = s2 * q_next + o2
            master, scale, offset = nxt, scale * s2, scale * o2 + offset
        resolved[j] = (master, scale, offset)
    return resolved


def _geoms(
    m: Any, b: int, shift: np.ndarray, body: str, shown: str
) -> tuple[list[dict], list[dict]]:
    mujoco = require("mujoco", "an MJCF hand")

    gt = mujoco.mjtGeom
    gnames = _names(m, mujoco.mjtObj.mjOBJ_GEOM, m.ngeom, "geom")
    pieces: list[dict] = []
    visual: list[dict] = []
    for g in range(int(m.body_geomadr[b]), int(m.body_geomadr[b]) + int(m.body_geomnum[b])):
        kind = int(m.geom_type[g])
        size = np.asarray(m.geom_size[g], dtype=float)
        pose = pose_from_matrix(_t(-shift) @ _tr(m.geom_pos[g], m.geom_quat[g]))
        collides = bool(m.geom_contype[g] or m.geom_conaffinity[g])
        where = f"geom '{gnames[g]}' (body '{body}')"
        if not collides:
            if kind == int(gt.mjGEOM_MESH):
                v, f = _mesh(m, int(m.geom_dataid[g]))
                visual.append(visual_mesh(v, f, pose))
            elif kind == int(gt.mjGEOM_BOX):
                box = trimesh.creation.box(extents=2.0 * size)
                visual.append(visual_mesh(box.vertices, box.faces, pose))
            continue
        if kind == int(gt.mjGEOM_BOX):
            pieces.append(box_piece(size, pose))
        elif kind == int(gt.mjGEOM_SPHERE):
            pieces.append(sphere_piece(size[0], pose))
        elif kind == int(gt.mjGEOM_CAPSULE):
            pieces.append(capsule_piece(size[0], size[1], pose))
        elif kind == int(gt.mjGEOM_CYLINDER):
            pieces.append(cylinder_piece(size[0], size[1], pose))
        elif kind == int(gt.mjGEOM_ELLIPSOID):
            pieces.append(convex_piece(_ellipsoid_points(size), pose))
        elif kind == int(gt.mjGEOM_MESH):
            v, _ = _mesh(m, int(m.geom_dataid[g]))
            hull = trimesh.convex.convex_hull(v)
            pieces.append(convex_piece(np.asarray(hull.vertices), pose))
        else:
            name = gt(kind).name.removeprefix("mjGEOM_").lower()
            raise hand_error(
                shown,
                where,
                f"geom type '{name}' is not supported; "
                "expected box, sphere, capsule, cylinder, ellipsoid or mesh",
            )
    return pieces, visual


def _mesh(m: Any, mesh_id: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) compiled vertices (mesh frame, m) and (M, 3) faces of mesh ``mesh_id``."""
    va, vn = int(m.mesh_vertadr[mesh_id]), int(m.mesh_vertnum[mesh_id])
    fa, fn = int(m.mesh_faceadr[mesh_id]), int(m.mesh_facenum[mesh_id])
    verts = np.asarray(m.mesh_vert[va : va + vn], dtype=float)
    faces = np.asarray(m.mesh_face[fa : fa + fn], dtype=np.int64)
    return verts, faces
