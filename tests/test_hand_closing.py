"""Closing (crates/primgrasp-core/src/closing.rs) against analytic cases, checked with MuJoCo.

Two small hands are written here as URDF (tmp_path): a two-finger prismatic jaw whose second
finger is a mimic of the first, and a three-finger revolute hand. Each is planned (the only way
to close a hand from Python is a full plan) on a box, a sphere and a cylinder, each modelled by
its own primitive, so that every candidate approaches straight at the object. For every
candidate's final closing:

- every finger stopped at a contact (it lies within the gap, 0.1 mm, of the object or of
  another finger) or at its joint limit;
- where a finger's flat pad face meets the object's support set along the face normal (the
  analytic case: the object's closest points to the face plane lie on the face), the face lies
  within (0, 0.1 mm] of the object surface (1e-6 m tolerance on top), and the finger's contacts
  are points of the surface within the contact threshold of it, the nearest on its support
  set, with normals along the face normal (the closing axis; within 1e-2 rad);
- MuJoCo's own collision (an MJCF with the hand's pieces at the final link poses and the
  object) finds no penetration deeper than 1e-5 m between a link and the object or between
  two links the core checks against each other.

Each case runs with friction (a candidate reports its accepted grasp) and without (no
candidate reaches force closure, so each reports its first closing, at the approach stop).
A link face closing on a mesh edge parallel to it (the cylinder's 48-gon edges under a jaw pad,
a box edge under a finger) once ended inside the object: parry's margin-limited GJK called
those triangles disjoint; the core now asks GJK without a margin and certifies each answer.

A jaw closed on nothing (the palm frame is put 0.3 m beside the hand, so the approach misses
the object) stops with its pads within 0.1 mm of each other and not overlapping; the same for
the three fingers, and for the Allegro's thumb and index flexed towards each other (when the
third-party file is present at ../shared/data/hands).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
import trimesh
from scipy.optimize import linprog

import primgrasp as pg
from conftest import HANDS_DATA, PROFILES
from primgrasp.scene import GraspObject, Primitive, Sampling, Scene, mass_properties

HANDS = HANDS_DATA
ALLEGRO = HANDS / "allegro" / "right_hand_collision.xml"
GAP = 1e-4  # the core's contact gap (SimSettings::gap)
TOL = 1e-6  # on top of the gap
CONTACT_THRESHOLD = 2e-4  # the core's contact search distance (ContactSettings::threshold)
PENETRATION = 1e-5
# Contact normals come from the closest points 50 um apart; where a pad edge lies parallel to a
# mesh edge those points are chosen along a segment and the normal tilts (seen: 5.1e-3 rad).
NORMAL_TOL = 1e-2  # rad  # MuJoCo depth that counts as interpenetration
SUPPORT_TOL = 1e-9  # object vertices this close to the support plane are its support set

# --- the hands ---------------------------------------------------------------------------

JAW_STROKE = 0.05  # each finger's travel from the centre line (m)
# Pads: 20 x 10 x 60 mm boxes whose inner face is the finger link's y = 0 plane, spanning
# x in [-10, 10] mm and z in [10, 70] mm above the palm face (z = 0).
JAW_PAD = {"normal": (0.0, -1.0, 0.0), "axes": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0))}
JAW_PAD["rect"] = ((-0.01, 0.01), (0.01, 0.07))


def jaw_urdf() -> str:
    pad = '<collision><origin xyz="0 0.005 0.04"/><geometry><box size="0.02 0.01 0.06"/></geometry></collision>'  # noqa: E501
    limit = f'<limit lower="-0.01" upper="{JAW_STROKE}" effort="1" velocity="1"/>'
    return f"""<?xml version="1.0"?>
<robot name="jaw">
  <link name="palm"><collision><origin xyz="0 0 -0.01"/>
    <geometry><box size="0.04 0.14 0.02"/></geometry></collision></link>
  <link name="left">{pad}</link>
  <link name="right">{pad}</link>
  <joint name="left_joint" type="prismatic"><parent link="palm"/><child link="left"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>{limit}</joint>
  <joint name="right_joint" type="prismatic"><parent link="palm"/><child link="right"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/><axis xyz="0 1 0"/>{limit}
    <mimic joint="left_joint"/></joint>
</robot>
"""


TRI_RADIUS = 0.045  # finger joints on a circle of this radius in the palm face
TRI_ANGLES = (90.0, 210.0, 330.0)  # degrees
TRI_OPEN = -0.3  # rad: tilted outwards
# Fingers: 10 x 20 x 50 mm boxes whose inner face is the link's x = 0 plane (x points at the
# palm axis; the joint axis is y), spanning y in [-10, 10] mm and z in [5, 55] mm.
TRI_PAD = {"normal": (1.0, 0.0, 0.0), "axes": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0))}
TRI_PAD["rect"] = ((-0.01, 0.01), (0.005, 0.055))


def tri_urdf() -> str:
    links, joints = [], []
    for i, a in enumerate(TRI_ANGLES):
        phi = float(np.radians(a))
        x, y = TRI_RADIUS * float(np.cos(phi)), TRI_RADIUS * float(np.sin(phi))
        links.append(
            f'<link name="f{i}"><collision><origin xyz="-0.005 0 0.03"/>'
            '<geometry><box size="0.01 0.02 0.05"/></geometry></collision></link>'
        )
        joints.append(
            f'<joint name="j{i}" type="revolute"><parent link="palm"/><child link="f{i}"/>'
            f'<origin xyz="{x!r} {y!r} 0" rpy="0 0 {phi + np.pi!r}"/><axis xyz="0 1 0"/>'
            '<limit lower="-0.4" upper="1.2" effort="1" velocity="1"/></joint>'
        )
    return f"""<?xml version="1.0"?>
<robot name="tri">
  <link name="palm"><collision><origin xyz="0 0 -0.01"/>
    <geometry><box size="0.12 0.12 0.02"/></geometry></collision></link>
  {"".join(links)}
  {"".join(joints)}
</robot>
"""


def jaw_profile(offset: float = 0.0) -> dict[str, Any]:
    open_ = {"left_joint": JAW_STROKE}
    prof = {
        "schema_version": 1,
        "close": {"left_joint": -1.0},
        "preshapes": {"cylindrical": open_, "spherical": open_},
    }
    if offset:
        prof["palm_offset"] = {"position": [offset, 0.0, 0.0], "wxyz": [1.0, 0.0, 0.0, 0.0]}
    return prof


def tri_profile(offset: float = 0.0) -> dict[str, Any]:
    open_ = {f"j{i}": TRI_OPEN for i in range(3)}
    prof = {
        "schema_version": 1,
        "close": {f"j{i}": 1.0 for i in range(3)},
        "preshapes": {"cylindrical": open_, "spherical": open_},
    }
    if offset:
        prof["palm_offset"] = {"position": [offset, 0.0, 0.0], "wxyz": [1.0, 0.0, 0.0, 0.0]}
    return prof


@pytest.fixture(scope="module")
def hand_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("hands")
    out = {"jaw": d / "jaw.urdf", "tri": d / "tri.urdf"}
    out["jaw"].write_text(jaw_urdf())
    out["tri"].write_text(tri_urdf())
    return out


# --- the objects --------------------------------------------------------------------------


def scene_of(kind: str, hand: pg.Hand) -> Scene:
    if kind == "box":
        size = (0.03, 0.04, 0.05)
        mesh = trimesh.creation.box(extents=size)
        prim = Primitive("box", size)
    elif kind == "sphere":
        mesh = trimesh.creation.icosphere(subdivisions=3, radius=0.02)
        prim = Primitive("sphere", (0.02,))
    elif kind == "cylinder":
        mesh = trimesh.creation.cylinder(radius=0.02, height=0.06, sections=48)
        prim = Primitive("cylinder", (0.02, 0.06))
    elif kind == "small_sphere":
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.01)
        prim = Primitive("sphere", (0.01,))
    else:
        raise ValueError(kind)
    cog, src = mass_properties(mesh, None)
    return Scene(GraspObject(kind, mesh, (prim,), "plastic", 0.1, cog, src), hand=hand)


# --- geometry helpers ---------------------------------------------------------------------


def mat(wxyz: Any) -> np.ndarray:
    w, x, y, z = np.asarray(wxyz, dtype=float) / np.linalg.norm(wxyz)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def hull_meets_rect(points: np.ndarray, rect: tuple[tuple[float, float], ...]) -> bool:
    """True when the convex hull of 2-D ``points`` meets the axis-aligned ``rect`` (an LP)."""
    n = len(points)
    a_ub = np.vstack([points.T, -points.T])
    b_ub = np.array([rect[0][1], rect[1][1], -rect[0][0], -rect[1][0]]) + 1e-12
    res = linprog(
        np.zeros(n), A_ub=a_ub, b_ub=b_ub, A_eq=np.ones((1, n)), b_eq=[1.0], bounds=(0, None)
    )
    return bool(res.status == 0)


def face_clearance(
    pad: dict[str, Any], pose: tuple[Any, Any], vertices: np.ndarray
) -> tuple[float, np.ndarray, np.ndarray] | None:
    """The analytic distance from a link's pad face to a convex object (vertices, object frame).

    Returns (distance, inward face normal, the support set) when the object's support set
    along the face normal meets the face (then the face-plane distance is the link's distance
    to the object); None otherwise (the link meets the object elsewhere, or not at all).
    """
    r = mat(pose[1])
    o = np.asarray(pose[0], dtype=float)
    n = r @ np.asarray(pad["normal"])
    u, v = (r @ np.asarray(a) for a in pad["axes"])
    h = (vertices - o) @ n
    d = float(h.min())
    support = vertices[h <= d + SUPPORT_TOL]
    uv = np.column_stack([(support - o) @ u, (support - o) @ v])
    if not hull_meets_rect(uv, pad["rect"]):
        return None
    return d, n, support


# --- MuJoCo's collision at the final poses ------------------------------------------------


def _floats(v: Any) -> str:
    return " ".join(repr(float(x)) for x in np.ravel(v))


def mujoco_distances(
    hand: pg.Hand,
    link_poses: dict[str, tuple[Any, Any]],
    vertices: np.ndarray | None = None,
    faces: np.ndarray | None = None,
    margin: float = 2e-3,
) -> dict[tuple[str, str], float]:
    """MuJoCo's smallest signed distance per (link, link) and (link, "object") pair within
    ``margin``: an MJCF with every collision piece at its final pose, each link a free body
    (so that MuJoCo collides all of them), then mj_forward."""
    assets, bodies = [], []
    if vertices is not None:
        tri = " ".join(str(int(i)) for i in np.ravel(faces))
        assets.append(f'<mesh name="object" vertex="{_floats(vertices)}" face="{tri}"/>')
        bodies.append(
            f'<body name="object"><freejoint/><geom type="mesh" mesh="object" margin="{margin}"/>'
            "</body>"
        )
    for name, pieces in hand.geometry.items():
        if not pieces:
            continue
        pos, wxyz = link_poses[name]
        geoms = []
        for k, p in enumerate(pieces):
            at = f'pos="{_floats(p["pose"]["position"])}" quat="{_floats(p["pose"]["wxyz"])}"'
            t = p["type"]
            if t == "box":
                size = _floats(p["half_extents"])
            elif t == "sphere":
                size = repr(float(p["radius"]))
            elif t in ("capsule", "cylinder"):
                size = f"{p['radius']!r} {p['half_length']!r}"
            else:
                mesh = f"{name}__{k}"
                assets.append(f'<mesh name="{mesh}" vertex="{_floats(p["vertices"])}"/>')
                geoms.append(f'<geom type="mesh" mesh="{mesh}" {at} margin="{margin}"/>')
                continue
            geoms.append(f'<geom type="{t}" size="{size}" {at} margin="{margin}"/>')
        bodies.append(
            f'<body name="{name}" pos="{_floats(pos)}" quat="{_floats(wxyz)}"><freejoint/>'
            + "".join(geoms)
            + "</body>"
        )
    xml = (
        '<mujoco><option><flag gravity="disable"/></option>'
        f"<asset>{''.join(assets)}</asset><worldbody>{''.join(bodies)}</worldbody></mujoco>"
    )
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.ccd_tolerance = 1e-10
    model.opt.ccd_iterations = 500
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    out: dict[tuple[str, str], float] = {}
    for c in data.contact[: data.ncon]:
        a = model.body(model.geom_bodyid[c.geom1]).name
        b = model.body(model.geom_bodyid[c.geom2]).name
        key = tuple(sorted((a, b)))
        out[key] = min(out.get(key, np.inf), float(c.dist))
    return out


def link_distance(dists: dict[tuple[str, str], float], a: str, b: str) -> float:
    return dists.get(tuple(sorted((a, b))), np.inf)


def penetrations(
    hand: pg.Hand, preshape: str, dists: dict[tuple[str, str], float], what: str
) -> list[str]:
    """Links that penetrate the object, or a link the core checks them against, deeper than
    PENETRATION (MuJoCo's distances)."""
    checked = {tuple(sorted(p)) for p in hand.core.self_collision_pairs(preshape)}
    return [
        f"{what}: {a} and {b} interpenetrate by {-d:.2e} m (MuJoCo)"
        for (a, b), d in sorted(dists.items())
        if ("object" in (a, b) or (a, b) in checked) and d < -PENETRATION
    ]


# --- the checks of one plan ---------------------------------------------------------------


class ClosingError(AssertionError):
    """A finger ended inside the object, or short of every contact and of its limit: raised by
    check_plan after all its other checks, so that every other failure is reported first."""


def check_plan(
    hand: pg.Hand, scene: Scene, pad: dict[str, Any], fingers: dict[str, str]
) -> dict[str, int]:
    """Plan ``scene`` with ``hand`` and check every candidate's final closing (module doc).

    ``fingers``: finger link -> its joint. Returns counts: ``closings`` checked, ``analytic``
    finger faces checked against the analytic contact, ``touching`` fingers (object or another
    link), ``at_limit`` fingers.
    """
    result = pg.plan(scene, hand=hand, threads=1)
    mesh = scene.object.mesh
    vertices = np.asarray(mesh.vertices, dtype=float)
    limits = JOINT_LIMITS[hand.name]
    counts = {"closings": 0, "analytic": 0, "touching": 0, "at_limit": 0, "force_closure": 0}
    bad: list[str] = []
    for c in result.candidates:
        g = c.grasp
        if g is None:
            continue
        what = f"candidate {c.index} ({c.outcome}, backoff {g.backoff_steps})"
        counts["closings"] += 1
        counts["force_closure"] += c.outcome == "ok"
        dists = mujoco_distances(hand, g.link_poses, vertices, mesh.faces)
        found = penetrations(hand, hand.preshape_used(c.preshape), dists, what)
        bad.extend(found)
        open_q = hand.preshape_joints(c.preshape)
        pairs = hand.core.self_collision_pairs(hand.preshape_used(c.preshape))
        for link, joint in fingers.items():
            q = g.joints[joint]
            lo, hi = limits[joint]
            at_limit = min(q - lo, hi - q) <= 1e-12
            partners = [b if a == link else a for a, b in pairs if link in (a, b)]
            near_link = min([link_distance(dists, link, other) for other in partners] or [np.inf])
            near = min(near_link, link_distance(dists, link, "object"))
            touching = near <= GAP + TOL
            if not (touching or at_limit):
                bad.append(
                    f"{what}: {link} stopped at {joint} = {q} (open {open_q[joint]}), "
                    f"{near:.3e} m from anything and not at a limit {limits[joint]}"
                )
                continue
            counts["touching"] += touching
            counts["at_limit"] += at_limit
            ana = face_clearance(pad, g.link_poses[link], vertices)
            if ana is None or ana[0] > 10 * GAP:
                continue  # this finger does not meet the object with its face
            d, n, support = ana
            if d <= 0.0:
                bad.append(f"{what}: {link}'s face is {-d:.3e} m inside the object (analytic)")
                continue
            if near_link <= GAP + TOL or at_limit:
                continue  # stopped by another finger or its limit, short of the object
            counts["analytic"] += 1
            # Stopped by the object: the face is within the gap of its support set.
            assert d <= GAP + TOL, f"{what}: {link}'s face is {d:.3e} m from the object"
            mine = [k for k in g.contacts if k.link == link and k.body == "object"]
            assert mine, f"{what}: {link}'s face is {d:.2e} m from the object but no contact"
            points = np.array([k.point for k in mine])
            # Every contact is a point of the object surface within the contact threshold of
            # the face (a faceted sphere has more than one).
            _, on_surface, _ = trimesh.proximity.closest_point(mesh, points)
            assert np.all(on_surface <= 1e-9), f"{what}: {link} contacts off the surface"
            heights = (points - np.asarray(g.link_poses[link][0])) @ n
            assert np.all(heights >= d - 1e-9), f"{what}: {link} contacts inside the face"
            assert np.all(heights <= CONTACT_THRESHOLD + 1e-9), (
                f"{what}: {link} contacts {heights} m from the face"
            )
            # Those where the face meets the object (on its support plane) have their normal
            # along the face normal: the closing axis.
            for k, hk in zip(mine, heights, strict=True):
                if hk > d + 1e-9:
                    continue
                angle = float(np.arccos(min(1.0, float(np.dot(k.normal, n)))))
                assert angle <= NORMAL_TOL, (
                    f"{what}: {link} contact normal {k.normal} is {angle:.2e} rad off {n}"
                )
            # The nearest is where the face meets the object: its support set (a vertex, an
            # edge or a face of the mesh).
            best = points[int(np.argmin(heights))]
            assert abs(float(heights.min()) - d) <= 1e-9
            if len(support) == 1:
                off = float(np.linalg.norm(best - support[0]))
                assert off <= 1e-9, f"{what}: {link} contact {best} is {off:.2e} m off {support}"
    if bad:
        raise ClosingError("; ".join(bad))
    return counts


JOINT_LIMITS = {
    "jaw": {"left_joint": (-0.01, JAW_STROKE), "right_joint": (-0.01, JAW_STROKE)},
    "tri": {f"j{i}": (-0.4, 1.2) for i in range(3)},
}


# --- the tests ----------------------------------------------------------------------------

JAW_FINGERS = {"left": "left_joint", "right": "right_joint"}
TRI_FINGERS = {f"f{i}": f"j{i}" for i in range(3)}
# (hand, object, frictionless): frictionless, no candidate is force closure, so every
# candidate reports its first closing, at the approach stop; with friction, the accepted one.
CASES = [
    pytest.param("jaw", "box", False),
    pytest.param("jaw", "sphere", False),
    pytest.param("jaw", "cylinder", False),
    pytest.param("tri", "box", False),
    pytest.param("tri", "sphere", False),
    pytest.param("tri", "cylinder", False),
    pytest.param("jaw", "box", True),
    pytest.param("jaw", "sphere", True),
    pytest.param("jaw", "cylinder", True),
    pytest.param("tri", "box", True),
    pytest.param("tri", "sphere", True),
    pytest.param("tri", "cylinder", True),
]


@pytest.mark.parametrize(("which", "kind", "frictionless"), CASES)
def test_fingers_close_on_the_analytic_contacts(
    hand_files: dict[str, Path], which: str, kind: str, frictionless: bool
) -> None:
    if which == "jaw":
        hand = pg.load_hand(hand_files["jaw"], profile=jaw_profile())
        pad, fingers = JAW_PAD, JAW_FINGERS
    else:
        hand = pg.load_hand(hand_files["tri"], profile=tri_profile())
        pad, fingers = TRI_PAD, TRI_FINGERS
    scene = scene_of(kind, hand)
    if frictionless:
        scene = dataclasses.replace(
            scene, hand_materials={"*": "plastic"}, friction=(("plastic", "plastic", 0.0),)
        )
    counts = check_plan(hand, scene, pad, fingers)
    assert counts["closings"] > 0 and counts["analytic"] > 0
    if which == "jaw":
        # Every candidate goes straight at the object and both pads close on it, face first.
        assert counts["analytic"] == counts["touching"] == 2 * counts["closings"]
    if frictionless:
        assert counts["force_closure"] < counts["closings"]


def test_jaw_mimic_centres_chain_by_chain(hand_files: dict[str, Path]) -> None:
    """An object off the jaw's centre line: the first pad to touch stops, the mimic goes on."""
    hand = pg.load_hand(hand_files["jaw"], profile=jaw_profile())
    # The box mesh 4 and 6 mm off its primitive, at which every candidate aims.
    size = (0.03, 0.04, 0.05)
    centre = np.array([0.004, 0.006, 0.0])
    mesh = trimesh.creation.box(extents=size)
    mesh.apply_translation(centre)
    cog, src = mass_properties(mesh, None)
    obj = GraspObject("off", mesh, (Primitive("box", size),), "plastic", 0.1, cog, src)
    result = pg.plan(Scene(obj, hand=hand), hand=hand, threads=1)
    half = np.asarray(size) / 2
    seen = 0
    for c in result.candidates:
        g = c.grasp
        if g is None:
            continue
        r = mat(g.wxyz)
        axis = int(np.argmax(np.abs(r[:, 1])))  # the box axis along the closing (palm y) axis
        if abs(abs(r[axis, 1]) - 1.0) > 1e-9:
            continue
        centre_y = float((centre - np.asarray(g.position)) @ r[:, 1])  # on the palm's y axis
        if abs(centre_y) < 1e-3:
            continue
        ql, qr = g.joints["left_joint"], g.joints["right_joint"]
        # Each pad stops a half gap (the step target) off its own face of the box.
        assert ql - (centre_y + half[axis]) == pytest.approx(GAP / 2, abs=TOL)
        assert qr - (half[axis] - centre_y) == pytest.approx(GAP / 2, abs=TOL)
        assert abs(ql - qr) > 1e-3  # the mimic went on after the first pad stopped
        seen += 1
    assert seen >= 4


def tiny_scene(hand: pg.Hand) -> Scene:
    """A 10 mm sphere with two candidates (straight down and up)."""
    mesh = trimesh.creation.icosphere(subdivisions=1, radius=0.01)
    cog, src = mass_properties(mesh, None)
    prim = Primitive("sphere", (0.01,), sampling=Sampling(1, 2, 1, 1))
    return Scene(GraspObject("tiny", mesh, (prim,), "plastic", 0.1, cog, src), hand=hand)


def test_jaw_closed_on_nothing_stops_a_gap_apart(hand_files: dict[str, Path]) -> None:
    # The palm frame 0.3 m beside the hand: the approach misses the object.
    hand = pg.load_hand(hand_files["jaw"], profile=jaw_profile(offset=0.3))
    result = pg.plan(tiny_scene(hand), hand=hand, threads=1)
    assert len(result.candidates) == 2
    for c in result.candidates:
        assert c.outcome == "no_contact" and c.grasp is not None and not c.grasp.contacts
        ql, qr = c.grasp.joints["left_joint"], c.grasp.joints["right_joint"]
        assert ql == pytest.approx(qr, abs=1e-12)  # the mimic
        # The pads' inner faces are the planes y = ql and y = -qr of the palm.
        assert 0.0 < ql + qr <= GAP + TOL, (ql, qr)
        d = link_distance(mujoco_distances(hand, c.grasp.link_poses), "left", "right")
        assert 0.0 < d <= GAP + TOL
        assert d == pytest.approx(ql + qr, abs=1e-9)


def test_three_fingers_closed_on_nothing_meet_without_overlap(
    hand_files: dict[str, Path],
) -> None:
    hand = pg.load_hand(hand_files["tri"], profile=tri_profile(offset=0.3))
    result = pg.plan(tiny_scene(hand), hand=hand, threads=1)
    for c in result.candidates:
        g = c.grasp
        assert c.outcome == "no_contact" and g is not None
        dists = mujoco_distances(hand, g.link_poses)
        assert not penetrations(hand, c.preshape, dists, "")
        for i in range(3):
            others = [link_distance(dists, f"f{i}", f"f{k}") for k in range(3) if k != i]
            assert g.joints[f"j{i}"] < 1.2  # stopped by the others, not the limit
            assert 0.0 < min(others) <= GAP + TOL, (i, others)


# --- the Allegro (third-party file, when present) ------------------------------------------

ALLEGRO_PROFILE = PROFILES / "allegro_right.yaml"


@pytest.fixture(scope="module")
def allegro() -> Path:
    if not ALLEGRO.is_file():
        pytest.skip(f"Allegro hand not present at {ALLEGRO}")
    return ALLEGRO


def allegro_limits() -> dict[str, tuple[float, float]]:
    m = mujoco.MjModel.from_xml_path(str(ALLEGRO))
    return {m.joint(j).name: tuple(float(x) for x in m.jnt_range[j]) for j in range(m.njnt)}


def test_allegro_thumb_and_index_flexed_together_stop_at_contact(allegro: Path) -> None:
    import yaml

    prof = yaml.safe_load(ALLEGRO_PROFILE.read_text())
    moving = ("ffj1", "ffj2", "ffj3", "thj2", "thj3")
    prof["close"] = {j: 1.0 for j in moving}
    prof["palm_offset"]["position"][1] += 0.3  # the approach passes 0.3 m beside the hand
    hand = pg.load_hand(allegro, profile=prof)
    limits = allegro_limits()
    result = pg.plan(tiny_scene(hand), hand=hand, threads=1)
    downstream = {
        "ffj1": ("ff_proximal", "ff_medial", "ff_distal", "ff_tip"),
        "ffj2": ("ff_medial", "ff_distal", "ff_tip"),
        "ffj3": ("ff_distal", "ff_tip"),
        "thj2": ("th_medial", "th_distal", "th_tip"),
        "thj3": ("th_distal", "th_tip"),
    }
    for c in result.candidates:
        g = c.grasp
        assert c.outcome == "no_contact" and g is not None
        preshape = hand.preshape_used(c.preshape)
        pairs = [tuple(sorted(p)) for p in hand.core.self_collision_pairs(preshape)]
        dists = mujoco_distances(hand, g.link_poses)
        # No checked pair overlaps (boxes and capsules: MuJoCo's distances are exact).
        for p in pairs:
            assert link_distance(dists, *p) > 0.0, (p, link_distance(dists, *p))
        # The index and the thumb met: one of their link pairs is within the gap.
        met = [
            p
            for p in pairs
            if {p[0][:2], p[1][:2]} == {"ff", "th"} and link_distance(dists, *p) <= GAP + TOL
        ]
        assert met, {p: link_distance(dists, *p) for p in pairs if p[0][:2] != p[1][:2]}
        # Every flexing joint stopped at a contact past it, or at its limit.
        touching = {x for p in pairs if link_distance(dists, *p) <= GAP + TOL for x in p}
        for j in moving:
            q = g.joints[j]
            assert limits[j][1] - q <= 1e-12 or touching & set(downstream[j]), (j, q, touching)
        # The joints that do not close stayed at their open values.
        open_q = hand.preshape_joints(c.preshape)
        for j, q in g.joints.items():
            if j not in moving:
                assert q == open_q[j], j


def tip_centre(hand: pg.Hand, q: dict[str, float], tip: str) -> np.ndarray:
    pose = hand.core.link_poses([0, 0, 0], [1, 0, 0, 0], q)[tip]
    local = np.asarray(hand.geometry[tip][0]["pose"]["position"])
    return mat(pose["wxyz"]) @ local + np.asarray(pose["position"])


def test_allegro_profile_curls_into_the_palm_frame_and_grasps(allegro: Path) -> None:
    """bench/profiles/allegro_right.yaml: +z of the palm frame leaves the palm face towards
    where the fingers curl, the thumb is on the -y... side it names, every closing joint curls
    its digit towards the opposing one, and the hand gets force-closure grasps of the mug."""
    hand = pg.load_hand(allegro, profile=ALLEGRO_PROFILE)
    speeds = dict(hand.core.close_speeds)
    q0 = hand.preshape_joints("cylindrical")
    tips = ("ff_tip", "mf_tip", "rf_tip", "th_tip")
    centres = {t: tip_centre(hand, q0, t) for t in tips}
    # Palm frame: the palm box's face normal (+x of the palm body) is +z (the approach); the
    # opposed thumb tip lies on the thumb side of the frame (the candidate frame's -y) and in
    # front of the palm, the straight fingers on the other side.
    palm = hand.core.link_poses([0, 0, 0], [1, 0, 0, 0], q0)["palm"]
    np.testing.assert_allclose(mat(palm["wxyz"]) @ [1, 0, 0], [0, 0, 1], atol=1e-12)
    assert centres["th_tip"][1] < -0.05 and centres["th_tip"][2] > 0.05
    assert all(centres[t][1] > 0.05 for t in tips[:3])
    for j in hand.joint_names:
        v = speeds[j]
        if j.endswith("0") or j == "thj1":
            assert v == 0.0, j  # abduction and the thumb's roll stay still
            continue
        assert v != 0.0, j
        q = dict(q0)
        q[j] += 1e-3 * np.sign(v)
        digit = j[:2]
        tip = f"{digit}_tip"
        targets = ["th_tip"] if digit != "th" else ["ff_tip", "mf_tip", "rf_tip"]
        before = np.mean([np.linalg.norm(centres[tip] - centres[t]) for t in targets])
        moved = tip_centre(hand, q, tip)
        after = np.mean([np.linalg.norm(moved - centres[t]) for t in targets])
        assert after < before - 1e-8, (j, before, after)
    result = pg.plan(pg.example_scene("mug"), hand=hand, threads=1)
    assert result.summary.force_closure >= 10
    assert result.grasps[0].quality > 0.05
