"""The scene's value types: the object to grasp and the scene that a plan reads (immutable: a
plan never changes it). The primitive and its sampling parameters live in
:mod:`primgrasp.primitive` and are re-exported here.

Units are SI: metres, kilograms, radians. Poses are a position (3,) in metres and a unit
quaternion (w, x, y, z). Primitive frames: a box is centred with full extents ``size``; a
cylinder and a cone have their axis along local +z, centred, spanning z in [-h/2, h/2], the
cone's base (radius) at z = -h/2; a sphere is centred.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import trimesh

from primgrasp.hands import Hand, load_hand
from primgrasp.primitive import Primitive
from primgrasp.typed import DEFAULT_FRICTION_EDGES
from primgrasp.workcell import Workcell


@dataclass(frozen=True)
class GraspObject:
    """The object to grasp, in its own frame (the plan frame).

    ``mesh`` is the real geometry (metres); ``material`` a friction-table name; ``mass`` in
    kilograms; ``cog`` (3,) the centre of gravity in metres and ``cog_source`` how it was
    found: ``given``, ``volume`` (uniform solid, watertight mesh) or ``surface``
    (area-weighted surface centroid: the fallback for open meshes such as a thin mug shell).
    """

    name: str
    mesh: trimesh.Trimesh
    primitives: tuple[Primitive, ...]
    material: str
    mass: float
    cog: tuple[float, float, float]
    cog_source: str = "given"
    mesh_source: str = "<memory>"
    mesh_scale: float = 1.0


@dataclass(frozen=True)
class Scene:
    """Everything a plan reads: object, hand link materials, extra friction pairs, and the
    workcell (obstacles, table, the object's world pose, the arm; empty for an isolated object).

    ``hand`` is the hand model (``primgrasp.hands.load_hand``; a built-in name is loaded);
    ``hand_materials`` maps one of its link names or ``"*"`` (every link) to a material (empty:
    the hand's own); ``friction`` adds or overrides (material, material, mu) pairs of the
    default table. ``conventions`` is the candidate generator's: ``paper`` (default) or
    ``graspit`` (GraspIt!'s exact candidates and friction pyramids, docs/generation.md).
    """

    object: GraspObject
    hand: Hand | str = "barrett_bh8"
    hand_materials: Mapping[str, str] = field(default_factory=dict)
    friction: tuple[tuple[str, str, float], ...] = ()
    density: str = "default"
    friction_edges: int = DEFAULT_FRICTION_EDGES
    source: str = "<memory>"
    workcell: Workcell = field(default_factory=Workcell)
    conventions: str = "paper"

    def __post_init__(self) -> None:
        if isinstance(self.hand, str):
            object.__setattr__(self, "hand", load_hand(self.hand))

    @property
    def hand_model(self) -> Hand:
        """The hand, typed (``hand`` after construction is always a :class:`Hand`)."""
        assert isinstance(self.hand, Hand)
        return self.hand


def object_arrays(obj: GraspObject) -> tuple[np.ndarray, np.ndarray]:
    """The mesh as float64 vertices (n, 3) in metres and int64 triangles (m, 3)."""
    v = np.ascontiguousarray(obj.mesh.vertices, dtype=np.float64)
    f = np.ascontiguousarray(obj.mesh.faces, dtype=np.int64)
    return v, f
