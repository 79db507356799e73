"""Procedural test objects from a seed: superquadrics, composites of primitives, bent and
tapered shapes, sized for a hand (2 to 16 cm), each with its own primitive model.

No dataset can be downloaded in CI, so batches and benchmarks plan these. Object ``i`` of seed
``s`` depends on ``(s, i)`` alone: ``random_objects(5, s)`` is the first five of
``random_objects(100, s)``, identical on every run and machine (numpy's PCG64 generator).

Each object's primitive model is derived from its parameters, as a person would model it, so
that a batch needs no (slow) automatic fitting:

- *superquadric* ``|x/a|^(2/e2) + |y/b|^(2/e2))^(e2/e1) + |z/c|^(2/e1) = 1``: boxy ones
  (both exponents under 0.45) are a box, round-edged cylinders (e1 small, e2 near 1) a
  cylinder, ellipsoids a sphere or a cylinder along the longest axis;
- *composite*: a union of two or three primitives (a mug-like body with a handle, a
  hammer, a dumbbell, a stack of boxes), modelled by the same primitives;
- *tapered*: a cylinder or a box whose section shrinks linearly along z; a cone when nearly
  pointed, else the cylinder or box of the mean section;
- *bent*: a round bar along a circular arc, modelled by a cylinder per arc segment.

Meshes are closed and wound outwards; units are metres and kilograms. Primitives are dicts in
the scene-file schema (see :mod:`primgrasp.examples`).

    >>> from primgrasp.examples import random_objects, write_scenes
    >>> objs = random_objects(20, seed=0)
    >>> objs[0].kind, objs[0].mesh.extents, objs[0].primitives[0]["type"]
    >>> paths = write_scenes(objs, "objects/")      # one OBJ and one scene YAML each
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
import yaml

__all__ = ["KINDS", "RandomObject", "random_objects", "write_scenes"]

#: The kinds of procedural object, drawn with equal probability.
KINDS: tuple[str, ...] = ("superquadric", "composite", "tapered", "bent")

_MATERIALS = ("plastic", "wood", "metal", "glass", "rubber")
_DENSITY = 700.0  # kg/m^3: every object is a uniform solid of this density


@dataclass(frozen=True)
class RandomObject:
    """A procedural object.

    Attributes:
        name: ``rand_SEED_INDEX_KIND``, unique per seed and index.
        kind: one of :data:`KINDS`.
        mesh: closed triangle mesh (metres), wound outwards, centred near the origin.
        primitives: the primitive model, dicts in the scene-file schema.
        material: friction-table material name.
        mass: mass (kg): the mesh's volume at 700 kg/m^3.
    """

    name: str
    kind: str
    mesh: trimesh.Trimesh
    primitives: list[dict]
    material: str
    mass: float

    def __repr__(self) -> str:
        ext = " x ".join(f"{e * 100:.1f}" for e in self.mesh.extents)
        kinds = ", ".join(p["type"] for p in self.primitives)
        return f"RandomObject({self.name}, {ext} cm, primitives: {kinds})"


def _pose(position: np.ndarray | list[float], wxyz: np.ndarray | list[float]) -> dict:
    return {
        "position": [round(float(x), 6) for x in position],
        "wxyz": [round(float(x), 6) for x in wxyz],
    }


def _z_to(axis: np.ndarray) -> np.ndarray:
    """The unit quaternion (w, x, y, z), w >= 0, of the least rotation taking +z onto ``axis``."""
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    z = np.array([0.0, 0.0, 1.0])
    c = float(z @ a)
    if c < -1 + 1e-12:  # opposite: half a turn about x
        return np.array([0.0, 1.0, 0.0, 0.0])
    v = np.cross(z, a)
    q = np.array([1.0 + c, *v])
    return q / np.linalg.norm(q)


def _quat_matrix(q: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = trimesh.transformations.quaternion_matrix(q)[:3, :3]
    return m


def _superquadric(rng: np.random.Generator) -> tuple[trimesh.Trimesh, list[dict]]:
    family = rng.choice(["box", "cylinder", "ellipsoid"])
    if family == "box":
        e1, e2 = rng.uniform(0.15, 0.4, size=2)
        a, b, c = rng.uniform(0.018, 0.035, size=3)
    elif family == "cylinder":
        e1, e2 = rng.uniform(0.15, 0.4), rng.uniform(0.85, 1.15)
        a = b = rng.uniform(0.018, 0.032)
        c = rng.uniform(0.03, 0.07)
    else:
        e1, e2 = rng.uniform(0.75, 1.25, size=2)
        a, b, c = rng.uniform(0.022, 0.04, size=3)
    sphere = trimesh.creation.icosphere(subdivisions=3)
    d = np.asarray(sphere.vertices)
    # Star-shaped about the origin: scale each unit direction d onto the surface F(r d) = 1,
    # F homogeneous of degree 2/e1, so r = F(d)^(-e1/2); the sphere's topology and winding stay.
    ax, ay, az = np.abs(d[:, 0]) / a, np.abs(d[:, 1]) / b, np.abs(d[:, 2]) / c
    f = (ax ** (2 / e2) + ay ** (2 / e2)) ** (e2 / e1) + az ** (2 / e1)
    mesh = trimesh.Trimesh(d * (f ** (-e1 / 2))[:, None], sphere.faces, process=False)
    half = np.array([a, b, c])
    if family == "box":
        prims = [{"type": "box", "size": [round(2 * x, 5) for x in half]}]
    elif family == "cylinder":
        prims = [{"type": "cylinder", "radius": round(max(a, b), 5), "height": round(2 * c, 5)}]
    elif half.max() / half.min() < 1.25:
        prims = [{"type": "sphere", "radius": round(float(half.mean()), 5)}]
    else:
        long = int(np.argmax(half))
        axis = np.eye(3)[long]
        r = float(np.delete(half, long).max())
        prims = [
            {
                "type": "cylinder",
                "radius": round(r, 5),
                "height": round(2 * float(half[long]), 5),
                "pose": _pose([0, 0, 0], _z_to(axis)),
            }
        ]
    for p in prims:
        p.setdefault("pose", _pose([0, 0, 0], [1, 0, 0, 0]))
    return mesh, prims


def _cyl(r: float, h: float, at: list[float], axis: list[float]) -> tuple[trimesh.Trimesh, dict]:
    q = _z_to(np.asarray(axis, dtype=float))
    m = trimesh.creation.cylinder(radius=r, height=h, sections=32)
    m.apply_transform(_quat_matrix(q))
    m.apply_translation(at)
    return m, {
        "type": "cylinder",
        "radius": round(r, 5),
        "height": round(h, 5),
        "pose": _pose(at, q),
    }


def _box(size: np.ndarray, at: list[float]) -> tuple[trimesh.Trimesh, dict]:
    m = trimesh.creation.box(extents=size)
    m.apply_translation(at)
    return m, {
        "type": "box",
        "size": [round(float(s), 5) for s in size],
        "pose": _pose(at, [1, 0, 0, 0]),
    }


def _sphere(r: float, at: list[float]) -> tuple[trimesh.Trimesh, dict]:
    m = trimesh.creation.icosphere(subdivisions=2, radius=r)
    m.apply_translation(at)
    return m, {"type": "sphere", "radius": round(r, 5), "pose": _pose(at, [1, 0, 0, 0])}


def _composite(rng: np.random.Generator) -> tuple[trimesh.Trimesh, list[dict]]:
    template = rng.choice(["handle", "hammer", "dumbbell", "stack"])
    if template == "handle":  # a mug-like body with a bar handle beside it
        r, h = rng.uniform(0.025, 0.038), rng.uniform(0.07, 0.11)
        hw, hh = rng.uniform(0.012, 0.02), rng.uniform(0.04, 0.6 * h)
        parts = [
            _cyl(r, h, [0, 0, 0], [0, 0, 1]),
            _box(np.array([r * 0.9 + 0.02, hw, hh]), [r * 0.55 + 0.01, 0, 0]),
        ]
    elif template == "hammer":  # a cylindrical handle with a box head across its top
        r, h = rng.uniform(0.012, 0.018), rng.uniform(0.10, 0.14)
        head = np.array([rng.uniform(0.07, 0.10), rng.uniform(0.025, 0.035), 0.03])
        parts = [
            _cyl(r, h, [0, 0, -0.015], [0, 0, 1]),
            _box(head, [0, 0, h / 2 - 0.015]),
        ]
    elif template == "dumbbell":  # a bar with a ball at each end
        r, h = rng.uniform(0.01, 0.016), rng.uniform(0.08, 0.12)
        rb = rng.uniform(0.022, 0.032)
        parts = [
            _cyl(r, h, [0, 0, 0], [1, 0, 0]),
            _sphere(rb, [-h / 2, 0, 0]),
            _sphere(rb, [h / 2, 0, 0]),
        ]
    else:  # a small box standing on a larger one
        low = rng.uniform([0.05, 0.04, 0.03], [0.08, 0.06, 0.05])
        high = low * rng.uniform(0.45, 0.75, size=3)
        parts = [
            _box(low, [0, 0, -low[2] / 2]),
            _box(high, [0, 0, high[2] / 2 - 0.002]),
        ]
    meshes, prims = zip(*parts, strict=True)
    union = trimesh.boolean.union(list(meshes), engine="manifold")
    return union, list(prims)


def _tube(r0: float, r1: float, length: float, rings: int, sections: int = 32) -> trimesh.Trimesh:
    """A closed tube along z over [-length/2, length/2], radius r0 at the bottom to r1 at the
    top, with ``rings`` rings (so that it can be bent)."""
    z = np.linspace(-length / 2, length / 2, rings)
    r = np.linspace(r0, r1, rings)
    t = np.linspace(0, 2 * np.pi, sections, endpoint=False)
    ring = np.stack([np.cos(t), np.sin(t)], axis=1)
    side = np.concatenate(
        [np.column_stack([ring * ri, np.full(sections, zi)]) for ri, zi in zip(r, z, strict=True)]
    )
    bottom, top = len(side), len(side) + 1
    verts = np.vstack([side, [0, 0, z[0]], [0, 0, z[-1]]])
    faces = []
    for i in range(rings - 1):
        for j in range(sections):
            a, b = i * sections + j, i * sections + (j + 1) % sections
            c, d = a + sections, b + sections
            faces += [[a, b, d], [a, d, c]]
    for j in range(sections):
        faces.append([bottom, (j + 1) % sections, j])
        k = (rings - 1) * sections
        faces.append([top, k + j, k + (j + 1) % sections])
    return trimesh.Trimesh(verts, np.array(faces), process=False)


def _tapered(rng: np.random.Generator) -> tuple[trimesh.Trimesh, list[dict]]:
    taper = rng.uniform(0.3, 0.9)  # share of the section lost from bottom to top
    h = rng.uniform(0.07, 0.13)
    if rng.random() < 0.5:
        r0 = rng.uniform(0.025, 0.038)
        mesh = _tube(r0, r0 * (1 - taper), h, rings=2)
        if taper > 0.8:  # nearly pointed: the cone of the whole frustum's height
            prims = [{"type": "cone", "radius": round(r0, 5), "height": round(h, 5)}]
        else:
            rm = r0 * (1 - taper / 2)
            prims = [{"type": "cylinder", "radius": round(rm, 5), "height": round(h, 5)}]
    else:
        base = rng.uniform([0.04, 0.03], [0.07, 0.05])
        box = trimesh.creation.box(extents=[1.0, 1.0, h])
        v = np.array(box.vertices)
        scale = 1 - taper * (v[:, 2] / h + 0.5)  # 1 at the bottom, 1 - taper at the top
        v[:, :2] *= base * scale[:, None]
        mesh = trimesh.Trimesh(v, box.faces, process=False)
        mean = base * (1 - taper / 2)
        prims = [
            {
                "type": "box",
                "size": [round(float(mean[0]), 5), round(float(mean[1]), 5), round(h, 5)],
            }
        ]
    for p in prims:
        p["pose"] = _pose([0, 0, 0], [1, 0, 0, 0])
    return mesh, prims


def _bent(rng: np.random.Generator) -> tuple[trimesh.Trimesh, list[dict]]:
    r = rng.uniform(0.012, 0.02)
    length = rng.uniform(0.10, 0.16)
    theta = math.radians(rng.uniform(30, 120))
    rad = length / theta  # bend radius of the bar's axis
    tube = _tube(r, r, length, rings=25)
    v = np.array(tube.vertices)
    # Bend about the line x = rad, y free: z (arc length) becomes the angle phi = z / rad.
    phi = v[:, 2] / rad
    dist = rad - v[:, 0]
    v = np.column_stack([rad - dist * np.cos(phi), v[:, 1], dist * np.sin(phi)])
    mesh = trimesh.Trimesh(v, tube.faces, process=False)
    segments = 2 if theta < math.radians(70) else 3
    prims = []
    edges = np.linspace(-theta / 2, theta / 2, segments + 1)
    for lo, hi in itertools.pairwise(edges):
        pa = np.array([rad - rad * math.cos(lo), 0, rad * math.sin(lo)])
        pb = np.array([rad - rad * math.cos(hi), 0, rad * math.sin(hi)])
        axis = pb - pa
        # The chord plus the arc's sagitta's reach at its ends.
        prims.append(
            {
                "type": "cylinder",
                "radius": round(r * 1.05, 5),
                "height": round(float(np.linalg.norm(axis)) + r * (hi - lo), 5),
                "pose": _pose((pa + pb) / 2, _z_to(axis)),
            }
        )
    # Centre the bounding box at the origin, primitives with it.
    shift = -mesh.bounds.mean(axis=0)
    mesh.apply_translation(shift)
    for p in prims:
        p["pose"]["position"] = [
            round(x + s, 6) for x, s in zip(p["pose"]["position"], shift, strict=True)
        ]
    return mesh, prims


_BUILDERS = {
    "superquadric": _superquadric,
    "composite": _composite,
    "tapered": _tapered,
    "bent": _bent,
}


def random_object(index: int, seed: int = 0) -> RandomObject:
    """Object ``index`` of seed ``seed`` (see :func:`random_objects`)."""
    rng = np.random.default_rng([int(seed), int(index)])
    kind = str(rng.choice(KINDS))
    material = str(rng.choice(_MATERIALS))
    mesh, prims = _BUILDERS[kind](rng)
    # Faces wound outwards and the vertices rounded to 0.1 um, so that an OBJ round trip
    # (which writes finite decimals) gives the same mesh.
    mesh = trimesh.Trimesh(np.round(np.asarray(mesh.vertices), 7), mesh.faces, process=True)
    if mesh.volume < 0:
        mesh.invert()
    mass = round(float(mesh.volume) * _DENSITY, 5)
    return RandomObject(
        f"rand_{seed}_{index:05d}_{kind}", kind, mesh, _plain(prims), material, mass
    )


def _plain(v: object) -> object:
    """``v`` with numpy scalars as Python numbers (for YAML and JSON)."""
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


def random_objects(n: int, seed: int = 0) -> list[RandomObject]:
    """``n`` procedural objects of ``seed``: superquadrics, composites of primitives, tapered
    and bent shapes (one of :data:`KINDS` each, at random), hand-sized, each with its
    primitive model. Deterministic: object ``i`` depends on ``(seed, i)`` only."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ValueError(f"n: expected a count (an integer >= 0), got {n!r}")
    return [random_object(i, seed) for i in range(n)]


def write_scenes(objects: list[RandomObject], folder: str | Path) -> list[Path]:
    """Write each object as ``NAME.obj`` and a scene file ``NAME.yaml`` (mesh, material, mass,
    primitives) into ``folder``; returns the scene files' paths, in order."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for o in objects:
        o.mesh.export(out / f"{o.name}.obj", digits=7)
        doc = {
            "schema_version": 1,
            "object": {
                "name": o.name,
                "mesh": f"{o.name}.obj",
                "material": o.material,
                "mass": o.mass,
                "primitives": o.primitives,
            },
        }
        p = out / f"{o.name}.yaml"
        p.write_text(yaml.safe_dump(doc, sort_keys=False))
        paths.append(p)
    return paths
