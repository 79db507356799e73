"""The model airplane example: a P-51-like single-engine fighter model at about 1:27 scale.

Frame (metres): the fuselage runs along x with the nose at +x, the wings span y, z is up. The
origin is the centre of the bounding box. Overall about 0.35 x 0.43 x 0.11 m; GraspIt's P51 is
0.36 x 0.11 x 0.43 m in its own frame, whose y is up and z spans the wings.

Geometry, watertight by construction, one closed surface:

* the fuselage is a loft of superellipse cross-sections (rounder at the spinner, slab-sided in
  the middle) with a bubble canopy, a belly radiator scoop, a pointed spinner and a tapered tail;
* two tapered low wings with 5 deg dihedral (root chord 100 mm, tip 50 mm, NACA 00xx sections
  14 % thick at the root, 10 % at the tip), two horizontal stabilisers, a swept vertical fin and
  a four-blade propeller with twisted blades are lofts of airfoil sections;
* every appendage's root section is stitched to a hole left in the fuselage's grid (the stitched
  band is a small root fillet), and its tip is closed with a low cap.

Primitive model (paper section 6: "the model airplane was modeled with only three boxes, which are
the dominant features. By not adding boxes for the tail fins, we prevent the system generating
and testing grasps of minor elements"): one box along the whole fuselage (0.305 m from the tail
to the spinner, as GraspIt's P51 model has), and one box per wing from the fuselage box to the
tip (mean chord 75 mm, 10 mm thick, tilted by the dihedral, under 0.2 m long). The tail fin,
stabilisers and propeller have no primitive. With the default sampling these three boxes give
the paper's 88 tested grasps (table 1): 7 planes along the fuselage (>= 0.3 m) and a thumb span
across each wing (<= 0.2 m).

Material: "plastic". The paper (section 5.1) says its objects are "either glass or plastic", and
a model airplane is plastic; GraspIt's p51.xml says "glass", its primitive file "plastic".
"""

from __future__ import annotations

import numpy as np
import trimesh

from . import _meshing as mm

MATERIAL = "plastic"
MASS = 0.75

#: Half-span of the wings (m).
HALF_SPAN = 0.215
#: Wing dihedral (rad).
DIHEDRAL = np.radians(5.0)

_N_COLS = 32  # fuselage columns: 11.25 deg apart; column j sits at phi = 2 pi j / 32
_NOSE_X, _TAIL_X, _TAIL_Z = 0.172, -0.178, 0.0095
_SPINNER_X, _SPINNER_R = 0.140, 0.0165
# Fuselage stations: (x from, x to, cells). Hole rows fall on the segment ends.
_SEGMENTS = [
    (-0.172, -0.168, 1),
    (-0.168, -0.120, 8),  # stabilisers and fin
    (-0.120, -0.047, 6),
    (-0.047, 0.057, 12),  # wings
    (0.057, 0.140, 6),
    (0.140, 0.150, 2),
    (0.150, 0.158, 2),  # propeller blades
    (0.158, 0.170, 3),
]
# Key cross-sections behind the spinner: x, half-width, top z, bottom z, superellipse exponent.
_KEYS = np.array(
    [
        [-0.172, 0.0040, 0.0155, 0.0030, 2.3],
        [-0.165, 0.0060, 0.0165, -0.0010, 2.3],
        [-0.140, 0.0095, 0.0185, -0.0080, 2.4],
        [-0.100, 0.0140, 0.0210, -0.0190, 2.6],
        [-0.060, 0.0185, 0.0235, -0.0270, 2.7],
        [-0.020, 0.0215, 0.0255, -0.0290, 2.7],
        [0.030, 0.0225, 0.0255, -0.0285, 2.7],
        [0.080, 0.0215, 0.0235, -0.0270, 2.5],
        [0.120, 0.0195, 0.0200, -0.0235, 2.2],
        [_SPINNER_X, _SPINNER_R, _SPINNER_R, -_SPINNER_R, 2.0],
    ]
)
_FUSELAGE_BOX_X = (-0.145, 0.160)  # x range of the fuselage box (m): tail to spinner
_FUSELAGE_BOX_YZ = (0.034, 0.044)  # its width and height (m)
_FUSELAGE_BOX_ZC = -0.002  # its centre's height (m)
_WING_BOX_CHORD = 0.075  # the wings' mean chord (m)
_WING_BOX_THICK = 0.010  # about their mean thickness (m)
_CANOPY = (0.035, -0.045, 0.017)  # front x, rear x, height (m)
_SCOOP = (-0.010, -0.095, 0.012)  # front x, rear x, depth (m)


def _pchip(xk: np.ndarray, yk: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Monotone piecewise-cubic (Fritsch-Carlson) interpolation; ``xk`` increasing."""
    h = np.diff(xk)
    d = np.diff(yk) / h
    m = np.zeros_like(yk)
    m[0], m[-1] = d[0], d[-1]
    for k in range(1, len(xk) - 1):
        if d[k - 1] * d[k] > 0:
            w1, w2 = 2 * h[k] + h[k - 1], h[k] + 2 * h[k - 1]
            m[k] = (w1 + w2) / (w1 / d[k - 1] + w2 / d[k])
    x = np.clip(np.asarray(x, dtype=float), xk[0], xk[-1])
    i = np.clip(np.searchsorted(xk, x) - 1, 0, len(h) - 1)
    t = (x - xk[i]) / h[i]
    h00, h10 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t
    h01, h11 = -2 * t**3 + 3 * t**2, t**3 - t**2
    return h00 * yk[i] + h10 * h[i] * m[i] + h01 * yk[i + 1] + h11 * h[i] * m[i + 1]


def _bump(x: np.ndarray, front: float, rear: float) -> np.ndarray:
    """0 outside [rear, front]; a teardrop 6.75 t (1 - t)^2 (peak 1 at a third) inside."""
    t = (front - x) / (front - rear)
    return np.where((t > 0) & (t < 1), 6.75 * t * (1 - t) ** 2, 0.0)


def _fuselage_ring(x: float, phi: np.ndarray) -> np.ndarray:
    """Points (len(phi), 3) of the fuselage cross-section at station x (m) and angles phi
    (phi = 0 towards +y, pi/2 towards +z)."""
    if x >= _SPINNER_X:
        t = (x - _SPINNER_X) / (_NOSE_X - _SPINNER_X)
        r = _SPINNER_R * (1.0 - t * t) ** 0.55
        w, top, bot, n = r, r, -r, 2.0
    else:
        w, top, bot, n = (float(_pchip(_KEYS[:, 0], _KEYS[:, k], x)) for k in range(1, 5))
    e = 2.0 / n
    c, s = np.cos(phi), np.sin(phi)
    cy = np.sign(c) * np.abs(c) ** e
    sz = np.sign(s) * np.abs(s) ** e
    zc, hh = 0.5 * (top + bot), 0.5 * (top - bot)
    z = zc + hh * sz
    z = z + _CANOPY[2] * _bump(np.array(x), _CANOPY[0], _CANOPY[1]) * np.maximum(s, 0.0) ** 6
    z = z - _SCOOP[2] * _bump(np.array(x), _SCOOP[0], _SCOOP[1]) * np.maximum(-s, 0.0) ** 6
    return np.stack([np.full_like(phi, x), w * cy, z], axis=1)


def _stations() -> np.ndarray:
    xs = [np.linspace(a, b, n + 1)[:-1] for a, b, n in _SEGMENTS]
    return np.concatenate([*xs, np.array([_SEGMENTS[-1][1]])])


def _row(xs: np.ndarray, x: float) -> int:
    """Grid row of station x (row 0 is the tail pole)."""
    return int(np.argmin(np.abs(xs - x))) + 1


def _airfoil() -> np.ndarray:
    """Dense NACA 00xx section normalised to chord u in [-1, 1] (u = +1 at the leading edge) and
    thickness v in [-1, 1], counter-clockwise from the leading edge."""
    xc = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, 300)))
    v = 10.0 * (0.2969 * np.sqrt(xc) - 0.1260 * xc - 0.3516 * xc**2 + 0.2843 * xc**3)
    v = v - 10.0 * 0.1015 * xc**4
    u = 1.0 - 2.0 * xc
    upper = np.stack([u, v], axis=1)
    lower = np.stack([u[::-1], -v[::-1]], axis=1)[:-1]
    return np.concatenate([upper, lower], axis=0)


def _appendage(
    b: mm.MeshBuilder,
    body_faces: np.ndarray,
    rim: np.ndarray,
    span: np.ndarray,
    chord: np.ndarray,
    length: float,
    sections: list[tuple[float, float, float, float, float]],
    *,
    gap: float,
) -> np.ndarray:
    """Loft a lifting surface out of the fuselage hole ``rim`` and stitch it on.

    ``span`` and ``chord`` are unit vectors (root to tip; trailing to leading edge). Each section
    is (eta, dx, half_chord, half_thickness, twist): its fraction of ``length`` (m) along the span
    from the root section, its mid-chord shift along ``chord`` (m), its half-chord and
    half-thickness (m) and its twist about ``span`` (rad). The root section lies ``gap`` (m)
    beyond the rim; the tip is closed by a short rounded cap. Returns the root section's
    mid-chord point.
    """
    span = span / np.linalg.norm(span)
    thick = np.cross(span, chord)
    pts = b.vertices[rim]
    m = pts.mean(axis=0)
    pc, pt, ps = (pts - m) @ chord, (pts - m) @ thick, (pts - m) @ span
    cc, ct = 0.5 * (pc.max() + pc.min()), 0.5 * (pt.max() + pt.min())
    ec, et = 0.5 * (pc.max() - pc.min()), 0.5 * (pt.max() - pt.min())
    origin = m + cc * chord + ct * thick + (ps.max() + gap) * span
    # Section vertex k faces rim vertex k: same polar angle in box-normalised coordinates.
    phi = np.arctan2((pt - ct) / et, (pc - cc) / ec)
    uv = mm.sample_star_curve(_airfoil(), phi)
    tip = sections[-1]
    secs = [*sections, (tip[0] + 0.02, tip[1], 0.8 * tip[2], 0.45 * tip[3], tip[4])]
    rings, centres = [], []
    for eta, dx, hc, ht, tw in secs:
        c_ax = np.cos(tw) * chord + np.sin(tw) * thick
        t_ax = -np.sin(tw) * chord + np.cos(tw) * thick
        o = origin + eta * length * span + dx * chord
        rings.append(o + hc * uv[:, :1] * c_ax + ht * uv[:, 1:] * t_ax)
        centres.append(o)
    grid, faces = mm.loft(b, np.asarray(rings), np.asarray(centres))
    b.add_faces(mm.bridge_loops(b.vertices, rim, body_faces, grid[0], faces))
    mm.fan_cap(b, grid[-1], faces, centres[-1] + 0.008 * length * span)
    return origin


def _build_raw() -> tuple[mm.MeshBuilder, list[dict]]:
    b = mm.MeshBuilder()
    xs = _stations()
    phi = 2.0 * np.pi * np.arange(_N_COLS) / _N_COLS
    tail = b.add_vertices(np.array([[_TAIL_X, 0.0, _TAIL_Z]]))[0]
    rings = np.array([_fuselage_ring(float(x), phi) for x in xs])
    ring_idx = b.add_vertices(rings)
    nose = b.add_vertices(np.array([[_NOSE_X, 0.0, 0.0]]))[0]
    grid = np.vstack([np.full(_N_COLS, tail), ring_idx, np.full(_N_COLS, nose)])

    r_tail = (_row(xs, -0.168), _row(xs, -0.120))
    r_wing = (_row(xs, -0.047), _row(xs, 0.057))
    r_prop = (_row(xs, 0.150), _row(xs, 0.158))
    holes = {
        "stab_left": (r_tail, (30, 34)),
        "stab_right": (r_tail, (14, 18)),
        "fin": (r_tail, (6, 10)),
        "wing_left": (r_wing, (29, 32)),
        "wing_right": (r_wing, (16, 19)),
    }
    for k in range(4):
        holes[f"blade_{k}"] = (r_prop, (3 + 8 * k, 5 + 8 * k))
    skip = np.zeros((grid.shape[0] - 1, _N_COLS), dtype=bool)
    for (i0, i1), (j0, j1) in holes.values():
        for j in range(j0, j1):
            skip[i0:i1, j % _N_COLS] = True
    body = mm.grid_faces(grid, periodic=True, skip=skip)
    if mm.signed_volume(b.vertices, mm.grid_faces(grid, periodic=True)) < 0.0:
        body = body[:, ::-1].copy()  # orient the fuselage outwards
    b.add_faces(body)
    rims = {k: mm.grid_rect_loop(grid, i0, i1, j0, j1) for k, ((i0, i1), (j0, j1)) in holes.items()}

    x_axis = np.array([1.0, 0.0, 0.0])
    # Wings: leading edge 0.055 -> 0.030, trailing edge -0.045 -> -0.020 (root -> tip).
    wing_secs = []
    for eta in (0.0, 0.08, 0.2, 0.4, 0.6, 0.8, 1.0):
        le, te = 0.055 - 0.025 * eta, -0.045 + 0.025 * eta
        wing_secs.append((eta, 0.5 * (le + te) - 0.005, 0.5 * (le - te), 0.007 - 0.0045 * eta, 0.0))
    wing_boxes = []
    for side, sgn in (("wing_left", 1.0), ("wing_right", -1.0)):
        span = np.array([0.0, sgn * np.cos(DIHEDRAL), np.sin(DIHEDRAL)])
        root_y = float(np.abs(b.vertices[rims[side]][:, 1]).max()) + 0.003
        length = (HALF_SPAN - 0.004 - root_y) / np.cos(DIHEDRAL)
        root = _appendage(b, body, rims[side], span, x_axis, length, wing_secs, gap=0.003)
        wing_boxes.append((sgn, root, span, length))
    # Stabilisers: leading edge -0.122 -> -0.140, trailing edge -0.166 -> -0.163, to |y| ~ 0.075.
    stab_secs = []
    for eta in (0.0, 0.3, 0.65, 1.0):
        le, te = -0.122 - 0.018 * eta, -0.166 + 0.003 * eta
        stab_secs.append(
            (eta, 0.5 * (le + te) + 0.144, 0.5 * (le - te), 0.0024 - 0.0011 * eta, 0.0)
        )
    for side, sgn in (("stab_left", 1.0), ("stab_right", -1.0)):
        root_y = float(np.abs(b.vertices[rims[side]][:, 1]).max()) + 0.002
        _appendage(
            b,
            body,
            rims[side],
            np.array([0.0, sgn, 0.0]),
            x_axis,
            0.073 - root_y,
            stab_secs,
            gap=0.002,
        )
    # Fin: leading edge -0.122 -> -0.150, trailing edge -0.166 -> -0.182, up to z ~ 0.067.
    fin_secs = []
    for eta in (0.0, 0.25, 0.5, 0.75, 1.0):
        le, te = -0.122 - 0.028 * eta, -0.166 - 0.016 * eta
        fin_secs.append((eta, 0.5 * (le + te) + 0.144, 0.5 * (le - te), 0.0030 - 0.0015 * eta, 0.0))
    fin_z = float(b.vertices[rims["fin"]][:, 2].max()) + 0.002
    _appendage(
        b,
        body,
        rims["fin"],
        np.array([0.0, 0.0, 1.0]),
        x_axis,
        0.066 - fin_z,
        fin_secs,
        gap=0.002,
    )
    # Propeller: four blades at 45 deg + k 90 deg, tip radius 0.060, twisted by 55 deg.
    blade_secs = [
        (0.0, 0.0, 0.0035, 0.0020, 0.0),
        (0.15, 0.0, 0.0045, 0.0016, np.radians(20.0)),
        (0.35, 0.0, 0.0055, 0.0013, np.radians(35.0)),
        (0.6, 0.0, 0.0055, 0.0010, np.radians(45.0)),
        (0.85, 0.0, 0.0045, 0.0008, np.radians(52.0)),
        (1.0, 0.0, 0.0032, 0.0006, np.radians(55.0)),
    ]
    for k in range(4):
        a = np.pi / 4 + k * np.pi / 2
        span = np.array([0.0, np.cos(a), np.sin(a)])
        r0 = float(np.max(b.vertices[rims[f"blade_{k}"]] @ span)) + 0.0015
        _appendage(b, body, rims[f"blade_{k}"], span, x_axis, 0.058 - r0, blade_secs, gap=0.0015)

    # Primitives: the whole fuselage, and the wings from the fuselage box to their tips.
    fx0, fx1 = _FUSELAGE_BOX_X
    prims = [_box([fx1 - fx0, *_FUSELAGE_BOX_YZ], [0.5 * (fx0 + fx1), 0.0, _FUSELAGE_BOX_ZC], 0.0)]
    for sgn, root, span, length in wing_boxes:
        # From the fuselage box's side to the wing tip (the tip cap adds 2 % to the length).
        back = (abs(root[1]) - 0.5 * _FUSELAGE_BOX_YZ[0]) / np.cos(DIHEDRAL)
        full = back + 1.02 * length
        centre = root + (0.5 * full - back) * span
        prims.append(_box([_WING_BOX_CHORD, full, _WING_BOX_THICK], centre, sgn * DIHEDRAL))
    return b, prims


def _box(size: list[float], centre: np.ndarray | list[float], roll: float) -> dict:
    """A box primitive rolled by ``roll`` (rad) about x."""
    return {
        "type": "box",
        "size": [float(v) for v in size],
        "pose": {
            "position": [float(v) for v in centre],
            "wxyz": [float(np.cos(0.5 * roll)), float(np.sin(0.5 * roll)), 0.0, 0.0],
        },
    }


def build() -> tuple[trimesh.Trimesh, list[dict]]:
    """Build the airplane: (mesh in metres, primitive list in the scene-file schema)."""
    b, prims = _build_raw()
    mesh = mm.finish(b, single_body=True)
    # Move the origin to the centre of the bounding box (the model is symmetric in y).
    lo, hi = mesh.bounds
    shift = np.array([-0.5 * (lo[0] + hi[0]), 0.0, -0.5 * (lo[2] + hi[2])])
    mesh = trimesh.Trimesh(mesh.vertices + shift, mesh.faces, process=False, validate=False)
    for p in prims:
        p["pose"]["position"] = [float(v) for v in np.asarray(p["pose"]["position"]) + shift]
    return mesh, prims


DESCRIPTION = (
    "P-51-like model airplane, about 0.35 x 0.43 x 0.11 m (nose +x, wings along y, z up): "
    "lofted fuselage with canopy, belly scoop and spinner, tapered low wings with 5 deg "
    "dihedral, tail plane, fin and a four-blade propeller, fused into one watertight surface. "
    "Primitives: three boxes (fuselage and the two wings); the tail surfaces and propeller have "
    "none, as in the paper."
)
