"""The Erlenmeyer flask example: a 1-litre-class laboratory flask of thin glass.

Frame (metres): the flask's axis is +z, it stands on its flat bottom at z = -H/2 and its open
mouth is at z = +H/2. Overall 0.136 x 0.136 x 0.207 m, like GraspIt's flask
(0.136 x 0.136 x 0.207 m).

Geometry, watertight by construction: a solid of revolution of a closed wall profile. The outer
surface is a flat bottom with a 10 mm rounded edge, a conical body, a 12 mm fillet into a
cylindrical neck (outer radius 20 mm) and a beaded rim; the inner surface is the outer one offset
inwards by the 1.8 mm glass wall, so the mesh is a thin closed shell around an open cavity.

Primitive model: a cone for the body (its base is the flask's base disk, its side the body's
slanted side, continued up to the apex, which falls inside the neck) and a cylinder for the neck
from the shoulder to the rim. (GraspIt ships no primitive file for its flask; the paper's
figure 5 shows a cone and a cylinder.)
"""

from __future__ import annotations

import numpy as np
import trimesh

from . import _meshing as mm

#: Overall height (m).
HEIGHT = 0.207
#: Radius of the base (m).
BASE_RADIUS = 0.068
#: Outer radius of the neck (m).
NECK_RADIUS = 0.020
#: Height of the cone-to-neck corner above the base (m), before filleting.
SHOULDER_Z = 0.140
#: Glass wall thickness (m).
WALL = 0.0018

MATERIAL = "glass"
MASS = 0.3

_BASE_FILLET = 0.010
_SHOULDER_FILLET = 0.012
_BEAD_RADIUS = 0.0022  # rim bead (m)
_BEAD_OUT = 0.0007  # how far the bead's centre sits outside the wall's mid-surface (m)
_N_THETA = 48
_MAX_SEG = 0.025
_FILLET_STEP = np.radians(15.0)


def _corner_radius() -> float:
    """Radius (m) of the sharp base corner whose fillet reaches out to ``BASE_RADIUS``: the
    body's slanted side, continued down, meets the base plane there (the cone primitive's base)."""
    rc = BASE_RADIUS
    for _ in range(50):  # fixed point: the fillet's set-back depends on the side's slope
        slope = np.arctan2(SHOULDER_Z, rc - NECK_RADIUS)  # side's angle to the base plane
        setback = _BASE_FILLET / np.tan(0.5 * slope)
        rc = BASE_RADIUS + setback - _BASE_FILLET
    return float(rc)


def _profile() -> np.ndarray:
    """Closed (r, z) wall profile, counter-clockwise around the glass, z measured from the base."""
    rn, t, rb = NECK_RADIUS, WALL, _BEAD_RADIUS
    c_r, c_z = rn - 0.5 * t + _BEAD_OUT, HEIGHT - rb
    a_out = -np.arccos((rn - c_r) / rb)  # where the bead meets the outer neck wall
    a_in = -np.arccos((rn - t - c_r) / rb) + 2.0 * np.pi  # ... and the inner one
    z_out = c_z + rb * np.sin(a_out)
    z_in = c_z + rb * np.sin(a_in)
    corners = np.array(
        [[0.0, 0.0], [_corner_radius(), 0.0], [rn, SHOULDER_Z], [rn, z_out]], dtype=float
    )
    radii = np.array([0.0, _BASE_FILLET, _SHOULDER_FILLET, 0.0])
    outer = mm.rounded_polyline(corners, radii, closed=False, max_step=_FILLET_STEP)
    outer = mm.subdivide_polyline(outer, _MAX_SEG, closed=False)
    inner = mm.offset_polyline(outer, t, closed=False)
    inner[0, 0] = 0.0
    inner[-1, 1] = z_in
    arc = np.linspace(a_out, a_in, 15)[1:-1]
    bead = np.stack([c_r + rb * np.cos(arc), c_z + rb * np.sin(arc)], axis=1)
    return np.concatenate([outer, bead, inner[::-1]], axis=0)


def build() -> tuple[trimesh.Trimesh, list[dict]]:
    """Build the flask: (mesh in metres, primitive list in the scene-file schema)."""
    b = mm.MeshBuilder()
    prof = _profile()
    prof[:, 1] -= 0.5 * HEIGHT
    thetas = 2.0 * np.pi * np.arange(_N_THETA) / _N_THETA
    grid = mm.revolve(b, prof, thetas)
    b.add_faces(mm.grid_faces(grid, periodic=True))
    mesh = mm.finish(b, single_body=True)

    z0 = -0.5 * HEIGHT
    cone_r = _corner_radius()
    cone_h = SHOULDER_Z * cone_r / (cone_r - NECK_RADIUS)
    neck_h = HEIGHT - SHOULDER_Z
    primitives = [
        {
            "type": "cone",
            "radius": cone_r,
            "height": cone_h,
            "pose": {"position": [0.0, 0.0, z0 + 0.5 * cone_h], "wxyz": [1.0, 0.0, 0.0, 0.0]},
        },
        {
            "type": "cylinder",
            "radius": NECK_RADIUS,
            "height": neck_h,
            "pose": {
                "position": [0.0, 0.0, z0 + SHOULDER_Z + 0.5 * neck_h],
                "wxyz": [1.0, 0.0, 0.0, 0.0],
            },
        },
    ]
    return mesh, primitives


DESCRIPTION = (
    "Erlenmeyer flask, 0.136 m diameter x 0.207 m tall: a 1.8 mm glass shell of revolution "
    "(flat base at -z, conical body, cylindrical neck of 20 mm outer radius, beaded open rim "
    "at +z). Primitives: a cone for the body and a cylinder for the neck."
)
