"""Scenes of GraspIt!'s benchmark objects, read from ../shared/data/graspit-objects when present.

The data is GPL and is only read from where it lies, never copied. GraspIt's primitives follow
Inventor conventions (cylinder and cone axis along local +y); ours put the axis along +z, so a
GraspIt pose P becomes P @ Rx(-90 deg). Materials are GraspIt's own: links wood, palm plastic,
objects as objects.json says.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import trimesh

from primgrasp.scene import GraspObject, Primitive, Scene

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "graspit-objects"
RX_MINUS_90 = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]], dtype=float)
GRASPIT_HAND_MATERIALS = {
    "*": "wood",
    "palm": "plastic",
}


def available() -> bool:
    """True when the GraspIt data folder is present."""
    return (DATA / "objects.json").is_file()


def _primitive(p: dict) -> Primitive:
    pose = np.array(p["pose"], dtype=float)
    if p["type"] in ("cylinder", "cone"):
        pose = pose @ RX_MINUS_90
        dims = (float(p["radius"]), float(p["height"]))
    elif p["type"] == "box":
        dims = tuple(float(x) for x in p["size"])
    else:
        dims = (float(p["radius"]),)
    q = trimesh.transformations.quaternion_from_matrix(pose)  # (w, x, y, z)
    if q[0] < 0:
        q = -q
    return Primitive(p["type"], dims, tuple(pose[:3, 3]), tuple(float(x) for x in q))


def graspit_scene(name: str) -> Scene:
    """The GraspIt object `name` (mug, phone, p51) with its primitives, mass, CoG, material."""
    meta = json.loads((DATA / "objects.json").read_text())["objects"][name]
    mesh_file = DATA / meta["mesh"]["file"] if "file" in meta["mesh"] else DATA / f"{name}.obj"
    mesh = trimesh.load(mesh_file, force="mesh", process=False)
    prims = tuple(_primitive(p) for p in meta["primitives"])
    cog = tuple(float(x) for x in meta["cog_m"])
    obj = GraspObject(
        name, mesh, prims, meta["material"], float(meta["mass_kg"]), cog, "given", str(mesh_file)
    )
    return Scene(obj, hand_materials=dict(GRASPIT_HAND_MATERIALS), source=f"graspit:{name}")
