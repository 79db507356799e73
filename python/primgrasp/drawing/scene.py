"""The static scene of a result: the object (its mesh from the results' scene, colour and
length scale), its primitives, and the workcell (paper section 6): obstacles and table, and the
arm at a grasp's joints, mapped from the world into the object frame."""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import trimesh
from numpy.typing import ArrayLike

from primgrasp import _core
from primgrasp.drawing.colors import (
    DEFAULT_OBJECT_COLOR,
    MATERIAL_COLORS,
    OBSTACLE_COLORS,
    PRIMITIVE_COLORS,
    RGB,
)
from primgrasp.drawing.hand import HandModel, hand_model
from primgrasp.drawing.parts import Part, primitive_mesh
from primgrasp.poses import quat_to_matrix, transform
from primgrasp.quality import object_max_radius
from primgrasp.scene_record import WorkcellRecord

if TYPE_CHECKING:
    from primgrasp.results import Grasp, PlanResult


def _resolve_mesh(spec: str, scale: float, base_dir: Path | None) -> trimesh.Trimesh:
    from primgrasp.examples import example_object
    from primgrasp.scene import load_mesh

    if spec.startswith("example:"):
        mesh = example_object(spec.split(":", 1)[1]).mesh
        if scale != 1.0:
            mesh.apply_scale(scale)
        return mesh
    p = Path(spec)
    if not p.is_absolute() and base_dir is not None and (base_dir / p).is_file():
        p = base_dir / p
    return load_mesh(p, scale=scale)


@functools.lru_cache(maxsize=8)
def _cached_mesh(spec: str, scale: float, base_dir: str | None) -> trimesh.Trimesh:
    return _resolve_mesh(spec, scale, Path(base_dir) if base_dir else None)


def object_mesh(result: PlanResult, results_path: str | Path | None = None) -> trimesh.Trimesh:
    """The object mesh of a result (metres, object frame): ``scene.object.mesh`` is
    ``example:NAME`` (a built-in object) or a mesh file path (absolute, or relative to the
    results file's folder or the working directory), scaled by ``scene.object.scale`` when
    recorded. Raises ``primgrasp.scene.SceneError`` when the file cannot be read."""
    from primgrasp.scene import SceneError

    obj = result.scene.object
    if not obj.mesh:
        raise SceneError("results: scene.object.mesh: missing; cannot draw the object")
    base = str(Path(results_path).resolve().parent) if results_path else None
    scale = 1.0 if obj.scale is None else float(obj.scale)
    return _cached_mesh(obj.mesh, scale, base).copy()


def object_color(result: PlanResult) -> RGB:
    """The object's display colour, from its material."""
    return MATERIAL_COLORS.get(result.scene.object.material or "", DEFAULT_OBJECT_COLOR)


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def workcell_record(result: PlanResult) -> WorkcellRecord:
    """The results' ``scene.workcell`` record (the isolated setting's when the plan had none:
    the identity pose, no obstacle, no arm)."""
    w = result.scene.workcell
    return w if w is not None else WorkcellRecord()


def world_to_object(
    result: PlanResult, position: ArrayLike, wxyz: ArrayLike = (1.0, 0.0, 0.0, 0.0)
) -> tuple[np.ndarray, np.ndarray]:
    """A world pose (position (3,) m, wxyz) in the object frame, through the inverse of the
    workcell's object pose (identity without a workcell)."""
    pose = workcell_record(result).object_pose
    p_o, q_o = np.asarray(pose.position, np.float64), np.asarray(pose.wxyz, np.float64)
    q_inv = np.array([q_o[0], -q_o[1], -q_o[2], -q_o[3]]) / np.dot(q_o, q_o)
    p = quat_to_matrix(q_o).T @ (np.asarray(position, dtype=np.float64) - p_o)
    return p, _qmul(q_inv, np.asarray(wxyz, dtype=np.float64))


def obstacle_parts(result: PlanResult) -> list[Part]:
    """The workcell's obstacles and table in the object frame (none without a workcell)."""
    parts: list[Part] = []
    for e in workcell_record(result).obstacles:
        v = np.asarray(e.vertices, dtype=np.float64).reshape(-1, 3)
        f = np.asarray(e.faces, dtype=np.int64).reshape(-1, 3)
        pos, q = world_to_object(result, e.pose.position, e.pose.wxyz)
        color = OBSTACLE_COLORS["table" if e.kind == "table" else "obstacle"]
        parts.append(Part(f"obstacles/{e.name}", "obstacle", transform(v, pos, q), f, color))
    return parts


@functools.lru_cache(maxsize=64)
def _hull_of(pieces: tuple[tuple[tuple[float, ...], ...], ...]) -> tuple[np.ndarray, np.ndarray]:
    hulls = [trimesh.convex.convex_hull(np.asarray(p, dtype=np.float64)) for p in pieces]
    m = trimesh.util.concatenate(hulls)
    return np.asarray(m.vertices), np.asarray(m.faces, dtype=np.int64)


def arm_links(
    result: PlanResult, grasp: Grasp | None
) -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """The arm's links at a grasp, in the object frame: (name, vertices (n, 3) m and faces in
    the link frame, position (3,), wxyz (4,)). Empty without an arm or arm joints."""
    arm = result.scene.arm
    q = None if grasp is None else grasp.arm_joints
    if arm is None or q is None:
        return []

    from primgrasp.arms import arm_model

    try:
        base = arm.base
        links = _core.arm_links(arm_model(arm), list(base.position), list(base.wxyz), list(q))
    except Exception as ex:  # an arm this version does not know
        warnings.warn(f"scene.workcell.arm: not drawn: {ex}", stacklevel=2)
        return []
    out = []
    for name, pieces, pos, wxyz in links:
        key = tuple(tuple(tuple(float(c) for c in v) for v in piece) for piece in pieces)
        v, f = _hull_of(key)
        p, qq = world_to_object(result, pos, wxyz)
        out.append((str(name), v, f, p, qq))
    return out


def arm_parts(result: PlanResult, grasp: Grasp | None, prefix: str = "arm") -> list[Part]:
    """The arm carrying the hand at a grasp (its ``arm_joints``), placed in the object frame."""
    return [
        Part(f"{prefix}/{name}", "arm", transform(v, p, q), f, OBSTACLE_COLORS["arm"])
        for name, v, f, p, q in arm_links(result, grasp)
    ]


@dataclass(frozen=True)
class SceneModel:
    """The static scene of a result: object, primitives, obstacles, length scale.

    Attributes:
        object: the object part.
        primitives: one translucent part per primitive.
        obstacles: the workcell's obstacle and table parts (often none).
        cog: the object's centre of gravity (3,) m.
        scale: the object's radius (m): largest distance from ``cog`` to a mesh vertex.
        mesh: the object mesh.
        hand: the hand the plan used (:func:`hand_model`).
    """

    object: Part
    primitives: list[Part]
    obstacles: list[Part]
    cog: np.ndarray
    scale: float
    mesh: trimesh.Trimesh
    hand: HandModel


def scene_model(
    result: PlanResult,
    results_path: str | Path | None = None,
    mesh: trimesh.Trimesh | None = None,
    hand: Any = None,
) -> SceneModel:
    """Build the static scene of a result (loads the object mesh unless ``mesh`` is given;
    ``hand``: the plan's :class:`primgrasp.hands.Hand`, if at hand, see :func:`hand_model`)."""
    m = mesh if mesh is not None else object_mesh(result, results_path)
    obj = result.scene.object
    cog = np.asarray(m.centroid if obj.cog is None else obj.cog, dtype=np.float64)
    prims = []
    for i, p in enumerate(obj.primitives or ()):
        pm = primitive_mesh(p.to_dict())
        color = PRIMITIVE_COLORS.get(p.type, (200, 100, 200))
        prims.append(
            Part(
                f"primitives/{i}",
                "primitive",
                np.asarray(pm.vertices),
                np.asarray(pm.faces, dtype=np.int64),
                color,
                0.35,
            )
        )
    part = Part(
        "object",
        "object",
        np.asarray(m.vertices, dtype=np.float64),
        np.asarray(m.faces, dtype=np.int64),
        object_color(result),
    )
    return SceneModel(
        part,
        prims,
        obstacle_parts(result),
        cog,
        object_max_radius(m.vertices, cog),
        m,
        hand_model(result, hand),
    )
