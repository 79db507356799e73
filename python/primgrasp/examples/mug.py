"""The coffee mug example: a straight-walled mug with a D-shaped handle (the paper's figure 3).

Frame (metres): the body's axis is +z, the body spans z in [-H/2, H/2] with the open top at +z,
and the handle lies in the x-z plane on the -x side. Overall about 0.130 x 0.100 x 0.104 m,
like GraspIt's mug (0.133 x 0.100 x 0.105 m).

Geometry, watertight by construction (no boolean operations):

* the body is a solid of revolution of a closed wall profile: flat bottom with a rounded outer
  edge, 4.5 mm side wall, a rounded rim, an inner cavity with a filleted floor (7 mm bottom);
* the handle is a tube of elliptical cross-section (16 mm wide, 10 mm thick) swept along a
  half-superellipse in the x-z plane; each end is stitched to a hole left in the outer wall, the
  stitched band forming a small fillet. The result is one closed surface of genus 1.

Material "glass" (as GraspIt's mug), mass 0.2 kg.

Primitive model (paper section 4 and figure 3: "a cylinder and a box which roughly approximate the
shape and size of the cup and handle"): a cylinder with the body's outer radius and height, and a
box enclosing the handle from the body wall outwards.
"""

from __future__ import annotations

import numpy as np
import trimesh

from . import _meshing as mm

#: Outer radius of the body (m).
BODY_RADIUS = 0.050
#: Height of the body (m).
BODY_HEIGHT = 0.104
#: Side wall thickness (m).
WALL = 0.0045
#: Bottom thickness (m).
BOTTOM = 0.007
#: Handle tube semi-axes (m): in the handle plane and across it (along y).
HANDLE_SEMI_THICK = 0.005
HANDLE_SEMI_WIDTH = 0.008
#: Heights of the handle's attachment centres on the wall (m).
HANDLE_Z_TOP = 0.028
HANDLE_Z_BOTTOM = -0.028
#: How far the handle centreline reaches out beyond its start (m).
HANDLE_REACH = 0.022

MATERIAL = "glass"
MASS = 0.2

_N_THETA = 64  # columns of the body; the handle holes span 4 of them around theta = pi
_HOLE_COLS = (30, 34)
_HOLE_HALF_Z = 0.006  # half-height of each wall hole (m), split into 4 rows
_GAP = 0.003  # distance from the wall to the first/last handle ring (m): the fillet band
_N_RINGS = 26
_SUPER = 4.0  # superellipse exponent of the handle centreline (2: a C, larger: a squarer D)


def _arc(c: tuple[float, float], r: float, a0: float, a1: float, steps: int) -> np.ndarray:
    """``steps + 1`` points (m) of the circle (centre ``c``, radius ``r``) from angle a0 to a1."""
    a = np.linspace(a0, a1, steps + 1)
    return np.stack([c[0] + r * np.cos(a), c[1] + r * np.sin(a)], axis=1)


def _segment(p: tuple[float, float], q: tuple[float, float], steps: int) -> np.ndarray:
    """``steps + 1`` equally spaced points (m) from ``p`` to ``q``."""
    t = np.linspace(0.0, 1.0, steps + 1)[:, None]
    return np.asarray(p) + (np.asarray(q) - np.asarray(p)) * t


def _body_profile() -> tuple[np.ndarray, dict[str, tuple[int, int]]]:
    """The closed (r, z) wall profile, counter-clockwise around the wall, and the profile rows
    bounding the two handle holes."""
    r_o, h, t = BODY_RADIUS, BODY_HEIGHT, WALL
    z0, z1 = -0.5 * h, 0.5 * h
    rf, ri = 0.004, 0.006  # outer bottom edge and inner floor fillet radii
    r_i = r_o - t
    zf = z0 + BOTTOM
    hz = _HOLE_HALF_Z
    breaks = [
        z0 + rf,
        HANDLE_Z_BOTTOM - hz,
        HANDLE_Z_BOTTOM + hz,
        HANDLE_Z_TOP - hz,
        HANDLE_Z_TOP + hz,
        z1 - 0.5 * t,
    ]
    wall_steps = [2, 4, 5, 4, 2]
    parts: list[np.ndarray] = [
        _segment((0.0, z0), (r_o - rf, z0), 2),
        _arc((r_o - rf, z0 + rf), rf, -0.5 * np.pi, 0.0, 3)[1:],
    ]
    rows: dict[str, tuple[int, int]] = {}
    count = sum(len(p) for p in parts)  # index of the next point
    row_of_break = [count - 1]
    for k, steps in enumerate(wall_steps):
        parts.append(_segment((r_o, breaks[k]), (r_o, breaks[k + 1]), steps)[1:])
        count += steps
        row_of_break.append(count - 1)
    rows["bottom"] = (row_of_break[1], row_of_break[2])
    rows["top"] = (row_of_break[3], row_of_break[4])
    parts += [
        _arc((r_o - 0.5 * t, z1 - 0.5 * t), 0.5 * t, 0.0, np.pi, 6)[1:],  # rounded rim
        _segment((r_i, z1 - 0.5 * t), (r_i, zf + ri), 3)[1:],
        _arc((r_i - ri, zf + ri), ri, 0.0, -0.5 * np.pi, 4)[1:],
        _segment((r_i - ri, zf), (0.0, zf), 2)[1:],
    ]
    return np.concatenate(parts, axis=0), rows


def _handle_centreline() -> np.ndarray:
    """The handle's centreline in the x-z plane (y = 0), from the top attachment to the bottom,
    as (n, 3) points equally spaced in arc length."""
    s = np.linspace(0.0, np.pi, 4001)
    e = 2.0 / _SUPER
    zc = 0.5 * (HANDLE_Z_TOP + HANDLE_Z_BOTTOM)
    zr = 0.5 * (HANDLE_Z_TOP - HANDLE_Z_BOTTOM)
    x = -(BODY_RADIUS + _GAP) - HANDLE_REACH * np.sin(s) ** e
    z = zc + zr * np.sign(np.cos(s)) * np.abs(np.cos(s)) ** e
    pts = np.stack([x, np.zeros_like(x), z], axis=1)
    return mm.arc_length_resample(pts, _N_RINGS)


def _build() -> tuple[trimesh.Trimesh, list[dict]]:
    b = mm.MeshBuilder()
    profile, rows = _body_profile()
    thetas = 2.0 * np.pi * np.arange(_N_THETA) / _N_THETA
    grid = mm.revolve(b, profile, thetas)
    j0, j1 = _HOLE_COLS
    skip = np.zeros((len(profile) - 1, _N_THETA), dtype=bool)
    for i0, i1 in rows.values():
        skip[i0:i1, j0:j1] = True
    body_faces = mm.grid_faces(grid, periodic=True, skip=skip)
    b.add_faces(body_faces)
    holes = {k: mm.grid_rect_loop(grid, i0, i1, j0, j1) for k, (i0, i1) in rows.items()}

    # Handle tube. Frames: T along the centreline, B = +y (the handle is planar), N = B x T.
    centre = _handle_centreline()
    tangent = np.gradient(centre, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    binormal = np.tile([0.0, 1.0, 0.0], (len(centre), 1))
    normal = np.cross(binormal, tangent)
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    # Angles of the ring vertices: those of the top hole's rim, seen in the first ring's frame
    # and normalised by the hole's half extents, so ring vertex m sits opposite rim vertex m.
    rim = b.vertices[holes["top"]]
    half_y = BODY_RADIUS * np.sin(np.pi * (j1 - j0) / _N_THETA)
    c0 = np.array([-BODY_RADIUS, 0.0, HANDLE_Z_TOP])
    u = (rim - c0) @ normal[0] / _HOLE_HALF_Z
    v = (rim - c0) @ binormal[0] / half_y
    phi = np.arctan2(v, u)
    rings = (
        centre[:, None, :]
        + HANDLE_SEMI_THICK * np.cos(phi)[None, :, None] * normal[:, None, :]
        + HANDLE_SEMI_WIDTH * np.sin(phi)[None, :, None] * binormal[:, None, :]
    )
    tube_grid, tube_faces = mm.loft(b, rings, centre)
    verts = b.vertices
    b.add_faces(mm.bridge_loops(verts, holes["top"], body_faces, tube_grid[0], tube_faces))
    b.add_faces(mm.bridge_loops(verts, holes["bottom"], body_faces, tube_grid[-1], tube_faces))
    mesh = mm.finish(b, single_body=True)

    tube = rings.reshape(-1, 3)
    x_out = float(tube[:, 0].min())
    z_lo, z_hi = float(tube[:, 2].min()), float(tube[:, 2].max())
    primitives = [
        {
            "type": "cylinder",
            "radius": BODY_RADIUS,
            "height": BODY_HEIGHT,
            "pose": {"position": [0.0, 0.0, 0.0], "wxyz": [1.0, 0.0, 0.0, 0.0]},
        },
        {
            "type": "box",
            "size": [-BODY_RADIUS - x_out, 2.0 * HANDLE_SEMI_WIDTH, z_hi - z_lo],
            "pose": {
                "position": [0.5 * (x_out - BODY_RADIUS), 0.0, 0.5 * (z_lo + z_hi)],
                "wxyz": [1.0, 0.0, 0.0, 0.0],
            },
        },
    ]
    return mesh, primitives


def build() -> tuple[trimesh.Trimesh, list[dict]]:
    """Build the mug: (mesh in metres, primitive list in the scene-file schema)."""
    return _build()


DESCRIPTION = (
    "Coffee mug, 0.13 x 0.10 x 0.104 m: a glazed body of revolution (outer radius 50 mm, "
    "height 104 mm, 4.5 mm wall, open top at +z) with a D-shaped elliptical-tube handle on the "
    "-x side, fused into one watertight genus-1 surface. Primitives: a cylinder for the body "
    "and a box for the handle (paper figure 3)."
)
