"""The telephone handset example: an old corded handset (a handle bar with an earpiece and a
mouthpiece at its ends).

Frame (metres): the handset lies on its flat back, which faces -z; the bar runs along y with the
earpiece at +y and the mouthpiece at -y, both cups pointing up (+z); x is across the handset.
The origin is the centre of the bounding box. Overall about 0.056 x 0.200 x 0.051 m, like
GraspIt's phone (0.057 x 0.203 x 0.052 m).

Geometry, watertight by construction: the handset's side outline (in the y-z plane) is a
hand-designed polygon whose corners are rounded (5-8 mm fillets); it is extruded across the
56 mm width and every edge of the two flat sides is rounded with a 3.5 mm quarter-circle bevel.
The two cups' faces are tilted towards the middle (8 deg for the earpiece, 12 deg for the
mouthpiece), their ends perpendicular to their faces, their inner sides ramping down into the bar
through 10 mm fillets.

Primitive model (paper figure 5 uses three boxes): a box for the handle bar over the whole
length up to the bar's top (0.198 m, kept under 0.2 m so that the default sampling plans 3
planes along it and lets the thumb span it: with the cups' boxes this gives the paper's 52
tested grasps), and one box per cup, aligned with the cup's tilted face and reaching down into
the bar. Their union matches the handset up to the fillets and bevels (a few mm).
"""

from __future__ import annotations

import numpy as np
import trimesh

from . import _meshing as mm

#: Width across the handset (m).
WIDTH = 0.056
#: Thickness of the handle bar (m), from the back.
BAR_TOP = 0.026
#: Tilt of the earpiece and mouthpiece faces (rad).
EAR_TILT = np.radians(8.0)
MOUTH_TILT = np.radians(12.0)

MATERIAL = "plastic"
MASS = 0.5

_BEVEL = 0.0035
_MAX_SEG = 0.015
_RAMP = 0.006  # how far each cup's inner side leans towards the middle over its height (m)


def _corners() -> tuple[np.ndarray, np.ndarray]:
    """Outline corners (y, z) in metres, counter-clockwise, back at z = 0, and fillet radii."""
    te, tm = np.tan(EAR_TILT), np.tan(MOUTH_TILT)
    ear_in = np.array([0.045, 0.0455])  # inner top corner of the earpiece
    ear_out = ear_in + np.array([0.048, 0.048 * te])  # outer top corner
    ear_back = np.array([ear_out[0] + ear_out[1] * te, 0.0])  # its end, perpendicular to its face
    ear_low = np.array([ear_in[0] - _RAMP, BAR_TOP])  # the cup's inner side ramps down
    mouth_in = np.array([-0.048, 0.040])
    mouth_out = mouth_in + np.array([-0.044, 0.044 * tm])
    mouth_back = np.array([mouth_out[0] - mouth_out[1] * tm, 0.0])
    mouth_low = np.array([mouth_in[0] + _RAMP, BAR_TOP])
    corners = np.array(
        [mouth_back, ear_back, ear_out, ear_in, ear_low, mouth_low, mouth_in, mouth_out]
    )
    radii = np.array([0.006, 0.006, 0.010, 0.007, 0.010, 0.010, 0.007, 0.010])
    return corners, radii


def _cup_box(
    top_in: np.ndarray, top_out: np.ndarray, back: np.ndarray, tilt: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """Centre (y, z), extents (along the face, normal to it) and tilt of a cup's box: the
    rectangle under the cup's face from its inner side to its end, reaching down to where the
    end meets the top of the bar."""
    u_ax = np.array([np.cos(tilt), np.sin(tilt)])
    v_ax = np.array([-np.sin(tilt), np.cos(tilt)])
    end_at_bar = back + (top_out - back) * (BAR_TOP / top_out[1])
    us = [float(top_in @ u_ax), float(top_out @ u_ax)]
    v_hi, v_lo = float(top_in @ v_ax), float(end_at_bar @ v_ax)
    centre = 0.5 * (us[0] + us[1]) * u_ax + 0.5 * (v_hi + v_lo) * v_ax
    return centre, np.array([abs(us[1] - us[0]), v_hi - v_lo]), tilt


def _box(size: list[float], centre: list[float], tilt: float) -> dict:
    return {
        "type": "box",
        "size": [float(s) for s in size],
        "pose": {
            "position": [float(c) for c in centre],
            "wxyz": [float(np.cos(0.5 * tilt)), float(np.sin(0.5 * tilt)), 0.0, 0.0],
        },
    }


def build() -> tuple[trimesh.Trimesh, list[dict]]:
    """Build the handset: (mesh in metres, primitive list in the scene-file schema)."""
    corners, radii = _corners()
    outline = mm.rounded_polyline(corners, radii, closed=True)
    outline = mm.subdivide_polyline(outline, _MAX_SEG, closed=True)
    shift = -0.5 * (outline.min(axis=0) + outline.max(axis=0))
    b = mm.MeshBuilder()
    mm.bevelled_extrusion(b, outline + shift, WIDTH, _BEVEL)
    mesh = mm.finish(b, single_body=True)

    mouth_back, ear_back, ear_out, ear_in, _, _, mouth_in, mouth_out = corners
    # Bar: full length at mid-height of the bar (the ends are tilted), from the back to its top.
    ear_mid = ear_back + (ear_out - ear_back) * (0.5 * BAR_TOP / ear_out[1])
    mouth_mid = mouth_back + (mouth_out - mouth_back) * (0.5 * BAR_TOP / mouth_out[1])
    bar_centre = np.array([0.5 * (ear_mid[0] + mouth_mid[0]), 0.5 * BAR_TOP])
    bar = _box([WIDTH, ear_mid[0] - mouth_mid[0], BAR_TOP], [0.0, *(bar_centre + shift)], 0.0)
    ec, es, et = _cup_box(ear_in, ear_out, ear_back, EAR_TILT)
    mc, ms, mt = _cup_box(mouth_in, mouth_out, mouth_back, -MOUTH_TILT)
    ear = _box([WIDTH, *es], [0.0, *(ec + shift)], et)
    mouth = _box([WIDTH, *ms], [0.0, *(mc + shift)], mt)
    return mesh, [bar, ear, mouth]


DESCRIPTION = (
    "Corded telephone handset, 0.056 x 0.200 x 0.051 m: a rounded, bevelled slab whose side "
    "outline is a 26 mm handle bar with an earpiece (+y) and a mouthpiece (-y) rising 25 mm above "
    "it, their faces tilted 8 and 12 deg towards the middle; flat back at -z. Primitives: three "
    "boxes (handle bar, earpiece, mouthpiece)."
)
