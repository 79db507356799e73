"""Scenes: the object (mesh, primitives, material, mass, CoG), the hand and the friction table.

A scene is read from a YAML file (schema in README.md, "Scene files") or built in code, and
validated at construction: every error names the file, the field and what was expected, e.g.
``scene.yaml: object.primitives[2].radius: must be > 0, got -0.01``.

One concept per module, all re-exported here:

* :mod:`primgrasp.primitive` (outside the package: the fitting builds primitives too): the one
  primitive type, ``Primitive``, with its ``Sampling`` parameters and its geometry;
* :mod:`~primgrasp.scene.types`: ``GraspObject`` and ``Scene``, with the units and the pose
  convention;
* :mod:`~primgrasp.scene.reader`: the field-precise :class:`Reader` (the workcell reads
  through it too);
* :mod:`~primgrasp.scene.mesh`: mesh loading and the centre of gravity;
* :mod:`~primgrasp.scene.parse`: a parsed document validated into a Scene, and the examples;
* :mod:`~primgrasp.scene.yaml_loading`: scene files (YAML 1.2, bounded in size).
"""

from primgrasp.errors import SceneError
from primgrasp.primitive import Primitive, Sampling
from primgrasp.scene.mesh import load_mesh, mass_properties
from primgrasp.scene.parse import (
    HAND_KEYS,
    SCENE_SCHEMA_VERSION,
    SMALL_OBJECT,
    example_scene,
    scene_from_dict,
)
from primgrasp.scene.reader import Reader
from primgrasp.scene.types import GraspObject, Scene, object_arrays
from primgrasp.scene.yaml_loading import MAX_YAML_ALIAS_NODES, MAX_YAML_DEPTH, load_scene
from primgrasp.typed import CONVENTIONS

__all__ = [
    "CONVENTIONS",
    "HAND_KEYS",
    "MAX_YAML_ALIAS_NODES",
    "MAX_YAML_DEPTH",
    "SCENE_SCHEMA_VERSION",
    "SMALL_OBJECT",
    "GraspObject",
    "Primitive",
    "Reader",
    "Sampling",
    "Scene",
    "SceneError",
    "example_scene",
    "load_mesh",
    "load_scene",
    "mass_properties",
    "object_arrays",
    "scene_from_dict",
]
