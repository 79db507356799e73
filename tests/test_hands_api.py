"""Hands through the scene file, the API and the results: built-in and file hands plan through
one pipeline, errors name the file and the field, and the Barrett's plans are pinned."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import numpy as np
import pytest

import primgrasp as pg
from primgrasp.hands import HandError
from primgrasp.scene import SceneError, scene_from_dict

# The Barrett's plans (one thread): tested, force-closure, and the best grasp's candidate,
# quality and palm position (m). Pinned before the hand became data (commit ff06eb1); the
# qualities of the mug's and the airplane's best grasps re-pinned when closing got a larger
# clearance bound in hollows of the body, which moves where fingers stop within the 0.1 mm gap
# (bench/README.md, "Closing, step 2": the same counts, candidates and positions), and all four
# again when closing took certified steps where its step cap binds (bench/README.md, "Closing:
# certified steps": the same counts, outcomes, back-off steps, candidates and positions).
BARRETT_PINS = {
    "mug": (68, 46, 20, 0.1865918350278669, (0.0, 0.05869509120052624, 0.0)),
    "phone": (52, 32, 25, 0.1151663644926398, (0.0, 0.00021812545236535308, -0.05551648461056055)),
    "flask": (128, 36, 8, 0.0455131375842987, (-0.06966089672886756, 0.0, -0.06777899694102199)),
    "airplane": (
        88,
        29,
        1,
        0.016653606220289326,
        (0.17710000004385912, 0.0, -0.014082153503683793),
    ),
}

TWO_FINGER_URDF = """<?xml version="1.0"?>
<robot name="pinch">
  <link name="base">
    <collision><origin xyz="0 0 -0.02"/>
      <geometry><box size="0.06 0.12 0.04"/></geometry></collision>
  </link>
  <link name="left">
    <collision><origin xyz="0 0.005 0.03"/>
      <geometry><box size="0.02 0.01 0.06"/></geometry></collision>
  </link>
  <link name="right">
    <collision><origin xyz="0 -0.005 0.03"/>
      <geometry><box size="0.02 0.01 0.06"/></geometry></collision>
  </link>
  <joint name="slide_l" type="prismatic">
    <parent link="base"/><child link="left"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.05" effort="1" velocity="1"/>
  </joint>
  <joint name="slide_r" type="prismatic">
    <parent link="base"/><child link="right"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.05" effort="1" velocity="1"/>
    <mimic joint="slide_l"/>
  </joint>
</robot>
"""

PINCH_PROFILE = """\
schema_version: 1
palm_link: base
approach: [0, 0, 1]
thumb: [0, -1, 0]
preshapes: {cylindrical: {slide_l: 0.05}, spherical: {slide_l: 0.05}}
close: {slide_l: -1.0}
materials: {"*": rubber}
"""


# Every candidate's outcome and back-off step in the same plans (tests/pin_barrett_plans.py
# wrote it; bench/README.md lists every candidate a re-pin changed, and why).
BARRETT_PLANS = json.loads((Path(__file__).parent / "data" / "barrett_plans.json").read_text())


@pytest.mark.parametrize("name", sorted(BARRETT_PINS))
def test_barrett_plans_are_unchanged(name: str) -> None:
    tested, fc, cand, quality, position = BARRETT_PINS[name]
    r = pg.plan(pg.example_scene(name), threads=1)
    assert (r.summary.tested, r.summary.force_closure) == (tested, fc)
    pinned = BARRETT_PLANS["plans"][name]
    for field in ("outcomes", "backoff_steps"):
        now = [c.outcome if field == "outcomes" else c.backoff_steps for c in r.candidates]
        assert len(now) == len(pinned[field])
        changed = [i for i, (a, b) in enumerate(zip(now, pinned[field], strict=True)) if a != b]
        assert not changed, f"{field} changed in candidates {changed}"
    best = r.grasps[0]
    assert best.candidate == cand
    assert abs(best.quality - quality) < 1e-9
    assert np.allclose(best.position, position, atol=1e-9)


def _pinch_files(tmp: Path) -> tuple[Path, Path]:
    urdf = tmp / "pinch.urdf"
    urdf.write_text(TWO_FINGER_URDF)
    prof = tmp / "pinch.yaml"
    prof.write_text(PINCH_PROFILE)
    return urdf, prof


def _box_scene(hand: dict, width: float = 0.04) -> dict:
    return {
        "schema_version": 1,
        "object": {
            "name": "block",
            "example": None,
            "primitives": [{"type": "box", "size": [width, width, 0.08]}],
        },
        "hand": hand,
    }


def test_a_urdf_hand_in_a_scene_file_plans_with_its_own_names(tmp_path: Path) -> None:
    _pinch_files(tmp_path)
    (tmp_path / "block.obj").write_text(_box_obj(0.04, 0.04, 0.08))
    scene_file = tmp_path / "scene.yaml"
    scene_file.write_text(
        textwrap.dedent(
            """\
            schema_version: 1
            object:
              name: block
              mesh: block.obj
              material: wood
              mass: 0.2
              primitives: [{type: box, size: [0.04, 0.04, 0.08]}]
            hand: {urdf: pinch.urdf, profile: pinch.yaml}
            """
        )
    )
    scene = pg.load_scene(scene_file)
    assert scene.hand_model.name == "pinch"
    assert scene.hand_model.joint_names == ("slide_l", "slide_r")
    r = pg.plan(scene, threads=1)
    assert r.summary.force_closure > 0
    g = r.grasps[0]
    assert set(g.joints) == {"slide_l", "slide_r"}
    assert set(g.link_poses) == {"base", "left", "right"}
    # Each jaw stops within the gap (0.1 mm) of a face of the 40 x 40 x 80 mm block: every
    # grasp's opening is one of the block's sizes plus 0 to 0.2 mm.
    for grasp in r.grasps:
        opening = grasp.joints["slide_l"] + grasp.joints["slide_r"]
        assert any(0 < opening - size <= 2e-4 + 1e-9 for size in (0.04, 0.08)), opening
    recorded = r.scene.hand
    assert recorded.name == "pinch" and recorded.source.endswith("pinch.urdf")
    assert [link.name for link in recorded.links] == ["base", "left", "right"]
    assert recorded.links[1].material == "rubber"


def _box_obj(x: float, y: float, z: float) -> str:
    import trimesh

    m = trimesh.creation.box(extents=(x, y, z))
    lines = [f"v {a} {b} {c}" for a, b, c in m.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in m.faces]
    return "\n".join(lines) + "\n"


def test_plan_takes_a_hand_by_name_and_records_it() -> None:
    r = pg.plan(pg.example_scene("mug"), threads=1, hand="parallel_jaw")
    assert r.summary.force_closure > 0
    assert r.scene.hand.name == "parallel_jaw"
    assert set(r.grasps[0].joints) == {"left_jaw", "right_jaw"}
    # The jaws share one DOF but stop chain by chain: both rest on the mug.
    assert all(c.link in ("left_finger", "right_finger", "palm") for c in r.grasps[0].contacts)


def test_builtin_parameters_resize_the_gripper() -> None:
    h = pg.load_hand("parallel_jaw", stroke=0.12)
    assert h.preshape_joints("cylindrical") == {"left_jaw": 0.06, "right_jaw": 0.06}
    with pytest.raises(HandError, match="pad_length"):
        pg.load_hand("parallel_jaw", pad_length=1.0)
    with pytest.raises(HandError, match="unknown parallel_jaw parameter"):
        pg.load_hand("parallel_jaw", strokes=0.1)


def test_a_missing_preshape_falls_back_and_says_so_once(tmp_path: Path) -> None:
    urdf, _ = _pinch_files(tmp_path)
    prof = tmp_path / "cyl_only.yaml"
    prof.write_text(PINCH_PROFILE.replace(", spherical: {slide_l: 0.05}", ""))
    hand = pg.load_hand(urdf, prof)
    assert hand.preshape_names == ("cylindrical",)
    assert hand.preshape_used("spherical") == "cylindrical"
    scene = pg.example_scene("mug")  # its cylinder ends ask for the spherical preshape
    with pytest.warns(UserWarning) as caught:
        r = pg.plan(scene, threads=1, hand=hand, density="coarse")
    said = [str(w.message) for w in caught if "preshape" in str(w.message)]
    assert said == [
        "hand pinch has no spherical preshape; its cylindrical preshape is used for"
        " those candidates"
    ]
    assert any(c.preshape == "spherical" for c in r.candidates)


def test_scene_hand_errors_name_the_field(tmp_path: Path) -> None:
    urdf, _ = _pinch_files(tmp_path)
    base = _box_scene({"builtin": "nope"})
    base["object"] = {"example": "mug"}
    with pytest.raises(SceneError, match=r"hand\.builtin: .*no built-in hand 'nope'"):
        scene_from_dict(base)
    base["hand"] = {"builtin": "barrett_bh8", "materials": {"finger9.distal": "rubber"}}
    with pytest.raises(SceneError, match=r"hand\.materials\.finger9\.distal: unknown link"):
        scene_from_dict(base)
    base["hand"] = {"urdf": str(tmp_path / "missing.urdf")}
    with pytest.raises(SceneError, match=r"missing\.urdf"):
        scene_from_dict(base)
    bad = tmp_path / "bad.yaml"
    bad.write_text(PINCH_PROFILE.replace("close: {slide_l: -1.0}", "close: {slide_x: -1.0}"))
    base["hand"] = {"urdf": str(urdf), "profile": str(bad)}
    with pytest.raises(SceneError, match=r"bad\.yaml.*close\.slide_x.*slide_l"):
        scene_from_dict(base)
    base["hand"] = {"builtin": "barrett_bh8", "urdf": str(urdf)}
    with pytest.raises(SceneError, match="give one of"):
        scene_from_dict(base)


def test_a_zero_approach_in_a_profile_is_an_error(tmp_path: Path) -> None:
    urdf, _ = _pinch_files(tmp_path)
    prof = tmp_path / "zero.yaml"
    prof.write_text(PINCH_PROFILE.replace("approach: [0, 0, 1]", "approach: [0, 0, 0]"))
    with pytest.raises(HandError, match=r"zero\.yaml.*approach"):
        pg.load_hand(urdf, prof)


PINCH_MJCF = """<mujoco model="mjpinch">
  <worldbody>
    <body name="base">
      <geom type="box" size="0.03 0.06 0.02" pos="0 0 -0.02"/>
      <body name="left">
        <joint name="left_slide" type="slide" axis="0 1 0" range="0 0.05"/>
        <geom type="box" size="0.01 0.005 0.03" pos="0 0.005 0.03"/>
      </body>
      <body name="right">
        <joint name="right_slide" type="slide" axis="0 -1 0" range="0 0.05"/>
        <geom type="box" size="0.01 0.005 0.03" pos="0 -0.005 0.03"/>
      </body>
    </body>
  </worldbody>
  <equality><joint joint1="right_slide" joint2="left_slide" polycoef="0 1 0 0 0"/></equality>
</mujoco>
"""


def test_an_mjcf_hand_in_a_scene_plans_with_its_body_and_joint_names(tmp_path: Path) -> None:
    (tmp_path / "pinch.xml").write_text(PINCH_MJCF)
    (tmp_path / "pinch.yaml").write_text(PINCH_PROFILE.replace("slide_l", "left_slide"))
    doc = {
        "schema_version": 1,
        "object": {"example": "phone"},
        "hand": {"mjcf": str(tmp_path / "pinch.xml"), "profile": str(tmp_path / "pinch.yaml")},
    }
    scene = scene_from_dict(doc)
    h = scene.hand_model
    assert h.name == "mjpinch" and set(h.joint_names) == {"left_slide", "right_slide"}
    # The equality makes right_slide follow left_slide's DOF.
    right = next(j for j in h.joints if j["name"] == "right_slide")
    assert right["dof"] == "left_slide" and right["scale"] == 1.0
    r = pg.plan(scene, threads=1, density="coarse")
    assert r.summary.force_closure > 0
    assert set(r.grasps[0].link_poses) >= {"base", "left", "right"}
