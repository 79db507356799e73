"""URDF and MJCF hand loaders: the specs they build, their kinematics against yourdfpy's and
MuJoCo's, and their one-line errors.

Small hands are written here into tmp_path; the third-party Franka and Allegro files are used
when ../shared/data/hands is present (skipped otherwise, never copied).
"""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
import trimesh
import yourdfpy
from scipy.spatial import ConvexHull

from conftest import HANDS_DATA
from primgrasp.hands import HandError, load_hand_spec, load_mjcf, load_urdf, spec_link_poses
from primgrasp.hands.spec import dof_limits, matrix_from_pose, quat_to_matrix, validate_spec

HANDS = HANDS_DATA
FRANKA = HANDS / "franka_hand" / "franka_hand.urdf"
ALLEGRO = HANDS / "allegro" / "right_hand_collision.xml"
TOL = 1e-9

INERTIAL = '<inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>'  # noqa: E501

# A two-finger prismatic hand: mesh palm (scaled by 0.5), box fingers, the right finger a mimic
# of the left with an offset.
JAW_URDF = f"""<?xml version="1.0"?>
<robot name="jaw">
  <link name="palm">{INERTIAL}
    <collision><origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/palm.stl" scale="0.5 0.5 0.5"/></geometry></collision>
  </link>
  <link name="left">{INERTIAL}
    <collision><origin xyz="0 0.005 0.02" rpy="0.3 0 0"/>
      <geometry><box size="0.01 0.012 0.04"/></geometry></collision>
  </link>
  <link name="right">{INERTIAL}
    <collision><origin xyz="0 0.005 0.02" rpy="0 0 0"/>
      <geometry><box size="0.01 0.012 0.04"/></geometry></collision>
  </link>
  <joint name="left_joint" type="prismatic">
    <parent link="palm"/><child link="left"/>
    <origin xyz="0 0.01 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="0.1"/>
  </joint>
  <joint name="right_joint" type="prismatic">
    <parent link="palm"/><child link="right"/>
    <origin xyz="0 -0.01 0.05" rpy="0 0 3.141592653589793"/><axis xyz="0 2 0"/>
    <limit lower="0" upper="0.05" effort="10" velocity="0.1"/>
    <mimic joint="left_joint" multiplier="1.0" offset="0.002"/>
  </joint>
</robot>
"""


def _tri_finger(i: int, yaw: float) -> str:
    c, s = 0.03 * np.cos(yaw), 0.03 * np.sin(yaw)
    return f"""
  <link name="f{i}_prox">{INERTIAL}
    <collision><origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.04"/></geometry></collision>
  </link>
  <link name="f{i}_dist">{INERTIAL}
    <collision><origin xyz="0 0 0.015" rpy="0.1 -0.2 0.3"/>
      <geometry><box size="0.012 0.014 0.03"/></geometry></collision>
  </link>
  <link name="f{i}_tip">{INERTIAL}
    <collision><origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry><sphere radius="0.007"/></geometry></collision>
  </link>
  <joint name="f{i}_j1" type="{"continuous" if i == 3 else "revolute"}">
    <parent link="palm"/><child link="f{i}_prox"/>
    <origin xyz="{c:.6f} {s:.6f} 0.02" rpy="0.05 0.1 {yaw:.6f}"/><axis xyz="0 1 0.2"/>
    <limit lower="-0.5" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="f{i}_j2" type="revolute">
    <parent link="f{i}_prox"/><child link="f{i}_dist"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.2" effort="1" velocity="1"/>
    {'<mimic joint="f1_j1" multiplier="0.8" offset="0.1"/>' if i == 1 else ""}
  </joint>
  <joint name="f{i}_tipj" type="{"revolute" if i == 1 else "fixed"}">
    <parent link="f{i}_dist"/><child link="f{i}_tip"/>
    <origin xyz="0.001 0 0.03" rpy="0 0.2 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1.3" effort="1" velocity="1"/>
    {'<mimic joint="f1_j2" multiplier="-0.5" offset="0.05"/>' if i == 1 else ""}
  </joint>"""


# A three-finger revolute hand: finger 1's distal joint mimics its proximal joint and its tip
# mimics the distal (a chain of mimics); finger 3's base is continuous.
TRI_URDF = (
    '<?xml version="1.0"?>\n<robot name="tri">\n'
    f'  <link name="palm">{INERTIAL}\n'
    '    <collision><geometry><box size="0.08 0.08 0.02"/></geometry></collision>\n  </link>'
    + "".join(_tri_finger(i, yaw) for i, yaw in ((1, 0.0), (2, 2.0943951), (3, -2.0943951)))
    + "\n</robot>\n"
)

# Two prismatic fingers coupled by a joint equality; the left slide has an off-origin pos (its
# link frame is shifted), the right a ref; the left is actuated.
JAW_MJCF = """<mujoco model="jaw_mj">
  <worldbody>
    <body name="base" pos="0.1 0.2 0.3" quat="0.8 0.2 0.1 0.3">
      <geom type="box" size="0.03 0.01 0.02"/>
      <body name="left" pos="0 0.01 0.03">
        <joint name="left" type="slide" axis="0 1 0" range="0 0.04" pos="0.01 0.002 0.003"/>
        <geom type="box" size="0.005 0.006 0.02" pos="0 0.005 0.02"/>
      </body>
      <body name="right" pos="0 -0.01 0.03" quat="0 0 0 1">
        <joint name="right" type="slide" axis="0 1 0" range="0 0.05" ref="0.01"/>
        <geom type="box" size="0.005 0.006 0.02" pos="0 0.005 0.02"/>
      </body>
    </body>
  </worldbody>
  <equality><joint joint1="right" joint2="left" polycoef="0.002 1 0 0 0"/></equality>
  <actuator><position joint="left" kp="10"/></actuator>
</mujoco>
"""

# Three revolute fingers: defaults classes, a body with two joints at different pos, refs,
# a linear equality with refs, a constant equality, ellipsoid, cylinder, an off-centre mesh and
# a visual-only geom, an exclude pair.
TRI_MJCF = """<mujoco model="tri_mj">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="finger">
      <joint axis="0 1 0" range="-0.3 1.4"/>
      <geom type="capsule" size="0.008 0.015" pos="0 0 0.02"/>
    </default>
  </default>
  <asset>
    <mesh name="wedge" vertex="0.01 0 0  0.04 0 0  0.01 0.02 0  0.01 0 0.01  0.04 0.02 0.01
                               0.02 0.01 0.04"/>
  </asset>
  <worldbody>
    <body name="palm" pos="0.1 -0.2 0.3" quat="0.9 0.1 0.3 -0.2">
      <geom type="box" size="0.04 0.04 0.01"/>
      <geom name="wedge" type="mesh" mesh="wedge" pos="0.01 0 -0.02" euler="0.1 0.2 0.3"/>
      <geom name="shell" type="sphere" size="0.05" contype="0" conaffinity="0"/>
      <body name="f1_base" pos="0.03 0 0.01" euler="0 0 0.3">
        <joint name="f1_spread" axis="0 0 1" range="-0.4 0.4" pos="0.002 0.001 0"/>
        <joint name="f1_flex" class="finger" pos="0 0 0.004" ref="0.2"/>
        <geom class="finger"/>
        <body name="f1_tip" pos="0 0 0.04">
          <joint name="f1_tipj" class="finger" pos="0.001 -0.002 0.003"/>
          <geom type="ellipsoid" size="0.008 0.01 0.012" pos="0 0 0.01"/>
        </body>
      </body>
      <body name="f2_base" pos="-0.015 0.026 0.01" euler="0 0 2.0944">
        <joint name="f2_flex" class="finger" ref="0.1" axis="0 1 0.3"/>
        <geom class="finger"/>
        <body name="f2_tip" pos="0 0 0.04">
          <joint name="f2_tipj" class="finger" ref="-0.05" range="-1 1.6"/>
          <geom type="cylinder" size="0.007 0.01" pos="0 0 0.01" euler="0.2 0 0"/>
        </body>
      </body>
      <body name="f3_base" pos="-0.015 -0.026 0.01" euler="0 0 -2.0944">
        <joint name="f3_flex" class="finger"/>
        <geom class="finger"/>
        <geom name="cover" type="mesh" mesh="wedge" contype="0" conaffinity="0" pos="0 0 0.01"/>
        <geom name="plate" type="box" size="0.01 0.002 0.003" contype="0" conaffinity="0"/>
        <body name="f3_tip" pos="0 0 0.04">
          <joint name="f3_tipj" class="finger" pos="0 0.001 0.002" ref="0.05"/>
          <geom type="sphere" size="0.008" pos="0 0 0.01"/>
          <body name="f3_nail" pos="0 0.005 0.015">
            <geom type="box" size="0.004 0.002 0.004"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint joint1="f2_tipj" joint2="f2_flex" polycoef="0.1 0.7 0 0 0"/>
    <joint joint1="f3_tipj" polycoef="0.3 0 0 0 0"/>
  </equality>
  <contact><exclude body1="palm" body2="f1_base"/></contact>
</mujoco>
"""

WEDGE = np.array(
    [
        [0.01, 0, 0],
        [0.04, 0, 0],
        [0.01, 0.02, 0],
        [0.01, 0, 0.01],
        [0.04, 0.02, 0.01],
        [0.02, 0.01, 0.04],
    ]
)


def write_jaw_urdf(d: Path) -> Path:
    (d / "meshes").mkdir(exist_ok=True)
    trimesh.creation.box(extents=(0.04, 0.06, 0.02)).apply_translation((0.0, 0.0, 0.01)).export(
        d / "meshes" / "palm.stl"
    )
    p = d / "jaw.urdf"
    p.write_text(JAW_URDF)
    return p


def write(d: Path, name: str, text: str) -> Path:
    p = d / name
    p.write_text(text)
    return p


def by_name(items: list[dict]) -> dict[str, dict]:
    return {x["name"]: x for x in items}


def rotation_error(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) between two rotation matrices, accurate for small angles."""
    d = a.T @ b
    v = np.array([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]]) / 2.0
    return float(np.arctan2(np.linalg.norm(v), (np.trace(d) - 1.0) / 2.0))


def assert_pose_close(got: np.ndarray, want: np.ndarray, what: str) -> None:
    dp = float(np.linalg.norm(got[:3, 3] - want[:3, 3]))
    dr = rotation_error(got[:3, :3], want[:3, :3])
    assert dp < TOL and dr < TOL, f"{what}: position off by {dp:.3g} m, rotation by {dr:.3g} rad"


def random_dofs(spec: dict, rng: np.random.Generator) -> dict[str, float]:
    out = {}
    for d in spec["dofs"]:
        lo, hi = dof_limits(spec, d)
        out[d] = float(rng.uniform(lo, hi))
    return out


# --- MuJoCo as the reference -------------------------------------------------------------


def mujoco_compare(
    spec: dict,
    model: mujoco.MjModel,
    n: int = 100,
    held: dict[str, float] | None = None,
    seed: int = 0,
) -> int:
    """spec_link_poses vs mj_kinematics at n random DOF vectors, relative to the root body.

    A spec link of a body whose last joint has ``pos = p`` sits at ``xpos + xmat @ p`` (a
    hinge's ``data.xanchor``) with the body's orientation (mjcf.py's module doc); other links
    at the body frame. ``held``: MuJoCo joint values (qpos) of joints the spec holds fixed. Also
    checks that MuJoCo's own equality residuals are zero at the spec's coupled joint values.
    Returns the number of bodies compared.
    """
    rng = np.random.default_rng(seed)
    data = mujoco.MjData(model)
    links = {lk["name"] for lk in spec["links"]}
    root = spec["links"][0]["name"]
    rid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, root)
    bodies = [
        b
        for b in range(1, model.nbody)
        if mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) in links
    ]
    assert len(bodies) >= 2
    for _ in range(n):
        q = random_dofs(spec, rng)
        data.qpos[:] = model.qpos0
        for name, v in (held or {}).items():
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = v
        for j in spec["joints"]:
            if j["type"] != "fixed":
                jid = model.joint(j["name"]).id
                data.qpos[model.jnt_qposadr[jid]] = j["scale"] * q[j["dof"]] + j["offset"]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_forward(model, data)
        eq_rows = data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        assert np.all(np.abs(data.efc_pos[eq_rows]) < 1e-12), data.efc_pos[eq_rows]
        poses = spec_link_poses(spec, q)
        root_t = np.eye(4)
        root_t[:3, :3] = quat_to_matrix(data.xquat[rid])
        root_t[:3, 3] = data.xpos[rid]
        inv_root = np.linalg.inv(root_t)
        for b in bodies:
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b)
            want = np.eye(4)
            want[:3, :3] = quat_to_matrix(data.xquat[b])
            want[:3, 3] = data.xpos[b]
            nj = int(model.body_jntnum[b])
            if nj:
                want[:3, 3] += want[:3, :3] @ model.jnt_pos[model.body_jntadr[b] + nj - 1]
            assert_pose_close(poses[name], inv_root @ want, f"{name} at {q}")
    return len(bodies)


def yourdfpy_compare(spec: dict, path: Path, n: int = 100, seed: int = 1) -> None:
    """spec_link_poses vs yourdfpy's forward kinematics (get_transform) at n random DOF vectors."""
    rng = np.random.default_rng(seed)
    u = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False)
    assert sorted(u.actuated_joint_names) == sorted(spec["dofs"])
    root = spec["links"][0]["name"]
    for _ in range(n):
        q = random_dofs(spec, rng)
        u.update_cfg(q)
        poses = spec_link_poses(spec, q)
        for lk in spec["links"]:
            want = u.get_transform(lk["name"], root)
            assert_pose_close(poses[lk["name"]], want, f"{lk['name']} at {q}")


def mujoco_from_urdf(path: Path, mesh_root: Path, tmp: Path) -> mujoco.MjModel:
    """MuJoCo's URDF import of a copy of ``path`` told where the meshes are (or a skip)."""
    text = path.read_text()
    start = text.index("<robot")
    head_end = text.index(">", start) + 1
    extra = (
        f'<mujoco><compiler meshdir="{mesh_root}" strippath="false" discardvisual="true" '
        'fusestatic="false"/></mujoco>'
    )
    copy = tmp / f"mujoco_{path.name}"
    copy.write_text(text[:head_end] + extra + text[head_end:])
    try:
        return mujoco.MjModel.from_xml_path(str(copy))
    except ValueError as e:
        pytest.skip(f"MuJoCo does not import {path.name}: {e}")


# --- small URDF hands --------------------------------------------------------------------


def test_jaw_urdf_spec(tmp_path: Path) -> None:
    spec = load_urdf(write_jaw_urdf(tmp_path))
    validate_spec(spec)
    assert [lk["name"] for lk in spec["links"]] == ["palm", "left", "right"]
    assert spec["dofs"] == ["left_joint"]
    j = by_name(spec["joints"])
    assert j["left_joint"]["type"] == "prismatic" and j["right_joint"]["type"] == "prismatic"
    assert (j["right_joint"]["dof"], j["right_joint"]["scale"], j["right_joint"]["offset"]) == (
        "left_joint",
        1.0,
        0.002,
    )
    assert j["right_joint"]["axis"] == [0.0, 1.0, 0.0]  # <axis xyz="0 2 0"> normalised
    assert (j["right_joint"]["lower"], j["right_joint"]["upper"]) == (0.0, 0.05)
    # yaw pi about z: wxyz (0, 0, 0, 1)
    np.testing.assert_allclose(j["right_joint"]["origin"]["wxyz"], [0, 0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(j["right_joint"]["origin"]["position"], [0, -0.01, 0.05])
    links = by_name(spec["links"])
    (palm,) = links["palm"]["pieces"]
    assert palm["type"] == "convex" and palm["pose"]["position"] == [0.0, 0.0, 0.01]
    # the 0.04 x 0.06 x 0.02 box mesh spanning z 0..0.02, scaled by 0.5: 8 corners
    # (STL stores float32: 1e-8 m)
    got = np.asarray(palm["vertices"])
    want = np.array(
        [(sx * 0.01, sy * 0.015, z) for sx in (-1, 1) for sy in (-1, 1) for z in (0, 0.01)]
    )
    assert len(got) == 8
    assert max(np.min(np.linalg.norm(want - g, axis=1)) for g in got) < 1e-8
    assert max(np.min(np.linalg.norm(got - w, axis=1)) for w in want) < 1e-8
    (left,) = links["left"]["pieces"]
    assert left["type"] == "box"
    np.testing.assert_allclose(left["half_extents"], [0.005, 0.006, 0.02])
    np.testing.assert_allclose(left["pose"]["wxyz"], [np.cos(0.15), np.sin(0.15), 0, 0])
    np.testing.assert_allclose(left["pose"]["position"], [0, 0.005, 0.02])


def test_jaw_urdf_kinematics(tmp_path: Path) -> None:
    path = write_jaw_urdf(tmp_path)
    spec = load_urdf(path)
    # yourdfpy moves a prismatic joint by q * axis without normalising the axis (URDF asks for
    # unit axes; MuJoCo and the spec normalise): it checks a copy with a unit axis
    unit = write(tmp_path, "jaw_unit.urdf", path.read_text().replace('"0 2 0"', '"0 1 0"'))
    yourdfpy_compare(load_urdf(unit), unit)
    model = mujoco_from_urdf(path, tmp_path, tmp_path)
    assert mujoco_compare(spec, model) == 3


def test_urdf_package_mesh_path(tmp_path: Path) -> None:
    pkg = tmp_path / "jaw_description"
    (pkg / "urdf").mkdir(parents=True)
    write_jaw_urdf(pkg)  # writes pkg/meshes/palm.stl
    text = JAW_URDF.replace("meshes/palm.stl", "package://jaw_description/meshes/palm.stl")
    spec = load_urdf(write(pkg / "urdf", "jaw.urdf", text))
    assert spec["links"][0]["pieces"][0]["type"] == "convex"


def test_validate_spec_catches_faults(tmp_path: Path) -> None:
    spec = load_urdf(write_jaw_urdf(tmp_path))
    validate_spec(spec, "jaw.urdf")
    swapped = spec | {"links": [spec["links"][1], spec["links"][0], spec["links"][2]]}
    with pytest.raises(
        HandError, match=r"jaw\.urdf: joint 'left_joint': its child 'left' is the root"
    ):
        validate_spec(swapped, "jaw.urdf")  # the root 'left' is some joint's child
    with pytest.raises(HandError, match=r"jaw\.urdf: dof 'extra': drives no joint"):
        validate_spec(spec | {"dofs": [*spec["dofs"], "extra"]}, "jaw.urdf")
    bad_axis = [dict(j) for j in spec["joints"]]
    bad_axis[0]["axis"] = [0.0, 2.0, 0.0]
    with pytest.raises(HandError, match=r"joint 'left_joint': axis .* is not a unit vector"):
        validate_spec(spec | {"joints": bad_axis}, "jaw.urdf")


def test_tri_urdf_spec(tmp_path: Path) -> None:
    spec = load_urdf(write(tmp_path, "tri.urdf", TRI_URDF))
    validate_spec(spec)
    assert spec["links"][0]["name"] == "palm" and len(spec["links"]) == 10
    assert spec["dofs"] == ["f1_j1", "f2_j1", "f2_j2", "f3_j1", "f3_j2"]
    j = by_name(spec["joints"])
    # chain of mimics: f1_tipj = -0.5 * f1_j2 + 0.05, f1_j2 = 0.8 * f1_j1 + 0.1
    assert j["f1_j2"]["dof"] == "f1_j1" and (j["f1_j2"]["scale"], j["f1_j2"]["offset"]) == (
        0.8,
        0.1,
    )
    assert j["f1_tipj"]["dof"] == "f1_j1"
    assert j["f1_tipj"]["scale"] == pytest.approx(-0.4)
    assert j["f1_tipj"]["offset"] == pytest.approx(-0.5 * 0.1 + 0.05)
    assert (j["f3_j1"]["lower"], j["f3_j1"]["upper"]) == (-np.pi, np.pi)  # continuous
    assert j["f2_tipj"]["type"] == "fixed"
    np.testing.assert_allclose(j["f1_j1"]["axis"], np.array([0, 1, 0.2]) / np.hypot(1, 0.2))
    links = by_name(spec["links"])
    (cyl,) = links["f2_prox"]["pieces"]
    assert cyl["type"] == "cylinder" and cyl["radius"] == 0.008 and cyl["half_length"] == 0.02
    (sph,) = links["f3_tip"]["pieces"]
    assert sph["type"] == "sphere" and sph["radius"] == 0.007
    (box,) = links["f1_dist"]["pieces"]
    np.testing.assert_allclose(box["half_extents"], [0.006, 0.007, 0.015])
    rot = matrix_from_pose(box["pose"])[:3, :3]
    cr, sr, cp, sp, cy, sy = (
        np.cos(0.1),
        np.sin(0.1),
        np.cos(-0.2),
        np.sin(-0.2),
        np.cos(0.3),
        np.sin(0.3),
    )
    want = (
        np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        @ np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    )
    np.testing.assert_allclose(rot, want, atol=1e-12)


def test_tri_urdf_kinematics(tmp_path: Path) -> None:
    # yourdfpy evaluates a mimic of a mimic as a mimic of a joint at 0, so it checks a variant
    # whose tip mimics the DOF joint directly; MuJoCo checks the chain
    direct = TRI_URDF.replace('mimic joint="f1_j2"', 'mimic joint="f1_j1"')
    variant = write(tmp_path, "tri_direct.urdf", direct)
    yourdfpy_compare(load_urdf(variant), variant)
    path = write(tmp_path, "tri.urdf", TRI_URDF)
    spec = load_urdf(path)
    model = mujoco_from_urdf(path, tmp_path, tmp_path)
    assert mujoco_compare(spec, model) == 10


# --- small MJCF hands --------------------------------------------------------------------


def test_jaw_mjcf_spec(tmp_path: Path) -> None:
    spec = load_mjcf(write(tmp_path, "jaw.xml", JAW_MJCF))
    validate_spec(spec)
    assert spec["name"] == "jaw_mj"
    assert [lk["name"] for lk in spec["links"]] == ["base", "left", "right"]
    assert spec["dofs"] == ["left"]
    j = by_name(spec["joints"])
    # q_right - ref_right = 0.002 + q_left: scale 1, offset 0.01 + 0.002
    assert (j["right"]["dof"], j["right"]["scale"]) == ("left", 1.0)
    assert j["right"]["offset"] == pytest.approx(0.012)
    # the left slide's pos (0.01, 0.002, 0.003) moves its link frame and shifts its geom back
    np.testing.assert_allclose(j["left"]["origin"]["position"], [0.01, 0.012, 0.033])
    (left_box,) = by_name(spec["links"])["left"]["pieces"]
    np.testing.assert_allclose(left_box["pose"]["position"], [-0.01, 0.003, 0.017])
    np.testing.assert_allclose(left_box["half_extents"], [0.005, 0.006, 0.02])
    # the right slide's ref: origin = T(body) R(body) M(-ref), M(-ref) = translate -0.01 along
    # its y, which the yaw of pi turns into +0.01 along the base's y
    np.testing.assert_allclose(j["right"]["origin"]["position"], [0, 0.0, 0.03], atol=1e-15)
    assert (j["right"]["lower"], j["right"]["upper"]) == (0.0, 0.05)


def test_jaw_mjcf_kinematics(tmp_path: Path) -> None:
    path = write(tmp_path, "jaw.xml", JAW_MJCF)
    spec = load_mjcf(path)
    assert mujoco_compare(spec, mujoco.MjModel.from_xml_path(str(path))) == 3


def test_tri_mjcf_spec(tmp_path: Path) -> None:
    spec = load_mjcf(write(tmp_path, "tri.xml", TRI_MJCF))
    validate_spec(spec)
    names = [lk["name"] for lk in spec["links"]]
    assert names[:3] == ["palm", "f1_base/f1_spread", "f1_base"]  # dummy link between joints
    assert "f3_nail" in names
    j = by_name(spec["joints"])
    assert j["f1_spread"]["child"] == "f1_base/f1_spread" and j["f1_flex"]["parent"] == (
        "f1_base/f1_spread"
    )
    assert j["f3_nail/fixed"]["type"] == "fixed"
    assert spec["dofs"] == ["f1_spread", "f1_flex", "f1_tipj", "f2_flex", "f3_flex"]
    # f2_tipj - (-0.05) = 0.1 + 0.7 (f2_flex - 0.1)
    assert j["f2_tipj"]["dof"] == "f2_flex" and j["f2_tipj"]["scale"] == 0.7
    assert j["f2_tipj"]["offset"] == pytest.approx(-0.05 + 0.1 - 0.07)
    assert j["f3_tipj"]["type"] == "fixed"  # held at ref + 0.3 by an equality without joint2
    assert (j["f1_flex"]["lower"], j["f1_flex"]["upper"]) == (-0.3, 1.4)  # from the class
    assert j["f2_flex"]["axis"] == pytest.approx(list(np.array([0, 1, 0.3]) / np.hypot(1, 0.3)))
    links = by_name(spec["links"])
    palm = links["palm"]["pieces"]
    assert [p["type"] for p in palm] == ["box", "convex"]  # the visual-only sphere is left out
    # the mesh hull, placed by its pose, gives back the asset's vertices in the body frame
    body_t = np.eye(4)
    body_t[:3, :3] = trimesh.transformations.euler_matrix(0.1, 0.2, 0.3, "rxyz")[:3, :3]
    body_t[:3, 3] = [0.01, 0, -0.02]
    t = matrix_from_pose(palm[1]["pose"])
    got = np.asarray(palm[1]["vertices"]) @ t[:3, :3].T + t[:3, 3]
    want = WEDGE @ body_t[:3, :3].T + body_t[:3, 3]
    assert len(got) == len(want)
    assert max(np.min(np.linalg.norm(want - g, axis=1)) for g in got) < 1e-8  # float32 mesh_vert
    cap = links["f1_base"]["pieces"][0]
    assert (cap["type"], cap["radius"], cap["half_length"]) == ("capsule", 0.008, 0.015)
    # the flex joint's pos (0, 0, 0.004) is the f1_base link origin: its geom shifts down
    np.testing.assert_allclose(cap["pose"]["position"], [0, 0, 0.016], atol=1e-15)
    ell = links["f1_tip"]["pieces"][0]
    assert ell["type"] == "convex"
    v = np.asarray(ell["vertices"])
    np.testing.assert_allclose(v.max(axis=0), [0.008, 0.01, 0.012], rtol=0.02)
    np.testing.assert_allclose(np.sum((v / [0.008, 0.01, 0.012]) ** 2, axis=1), 1.0, atol=1e-9)
    cyl = links["f2_tip"]["pieces"][0]
    assert (cyl["type"], cyl["radius"], cyl["half_length"]) == ("cylinder", 0.007, 0.01)
    assert spec["exclude"] == [["palm", "f1_base"]]
    assert "visual" not in links["palm"]  # a non-colliding sphere: no visual (mesh, box only)
    cover, plate = links["f3_base"]["visual"]
    assert [p["type"] for p in links["f3_base"]["pieces"]] == ["capsule"]
    t = matrix_from_pose(cover["pose"])
    got = np.asarray(cover["vertices"]) @ t[:3, :3].T + t[:3, 3]
    assert (
        max(np.min(np.linalg.norm(WEDGE + np.array([0, 0, 0.01]) - g, axis=1)) for g in got) < 1e-8
    )
    assert np.asarray(cover["faces"]).max() < len(cover["vertices"])
    np.testing.assert_allclose(np.ptp(np.asarray(plate["vertices"]), axis=0), [0.02, 0.004, 0.006])


def test_tri_mjcf_kinematics(tmp_path: Path) -> None:
    path = write(tmp_path, "tri.xml", TRI_MJCF)
    spec = load_mjcf(path)
    model = mujoco.MjModel.from_xml_path(str(path))
    held = {"f3_tipj": 0.05 + 0.3}
    assert mujoco_compare(spec, model, held=held) == 8


# --- third-party hands -------------------------------------------------------------------


@pytest.fixture
def franka() -> Path:
    if not FRANKA.is_file():
        pytest.skip(f"third-party hand data not present at {FRANKA}")
    return FRANKA


@pytest.fixture
def allegro() -> Path:
    if not ALLEGRO.is_file():
        pytest.skip(f"third-party hand data not present at {ALLEGRO}")
    return ALLEGRO


def test_franka_spec(franka: Path) -> None:
    spec = load_urdf(franka)
    validate_spec(spec)
    assert spec["name"] == "franka_hand"
    assert [lk["name"] for lk in spec["links"]] == [
        "fr3_hand",
        "fr3_hand_tcp",
        "fr3_leftfinger",
        "fr3_rightfinger",
    ]
    assert spec["dofs"] == ["fr3_finger_joint1"]
    j = by_name(spec["joints"])
    assert j["fr3_hand_tcp_joint"]["type"] == "fixed"
    assert j["fr3_hand_tcp_joint"]["origin"]["position"] == [0.0, 0.0, 0.1034]
    f2 = j["fr3_finger_joint2"]
    assert (f2["type"], f2["dof"], f2["scale"], f2["offset"]) == (
        "prismatic",
        "fr3_finger_joint1",
        1.0,
        0.0,
    )
    assert (f2["lower"], f2["upper"], f2["axis"]) == (0.0, 0.04, [0.0, 1.0, 0.0])
    links = by_name(spec["links"])
    (palm,) = links["fr3_hand"]["pieces"]
    stl = trimesh.load(franka.parent / "meshes" / "collision_hand.stl", force="mesh")
    hull = np.asarray(palm["vertices"])
    # hull vertices are mesh vertices and the hull holds every mesh vertex
    assert max(np.min(np.linalg.norm(stl.vertices - h, axis=1)) for h in hull) < 1e-12
    planes = ConvexHull(hull).equations
    assert np.max(stl.vertices @ planes[:, :3].T + planes[:, 3]) < 1e-12
    fingers = links["fr3_leftfinger"]["pieces"]
    assert [p["type"] for p in fingers] == ["box"] * 4
    np.testing.assert_allclose(fingers[2]["half_extents"], [0.00875, 0.0035, 0.01175])
    np.testing.assert_allclose(
        fingers[2]["pose"]["wxyz"], [np.cos(np.pi / 12), np.sin(np.pi / 12), 0, 0], atol=1e-12
    )
    assert links["fr3_hand_tcp"]["pieces"] == []
    try:
        import collada  # noqa: F401 (trimesh reads DAE through pycollada)
    except ImportError:
        assert "visual" not in links["fr3_leftfinger"]  # skipped without an error
    else:
        (vis,) = links["fr3_leftfinger"]["visual"]
        assert len(vis["faces"]) > 100 and np.asarray(vis["faces"]).max() < len(vis["vertices"])
    assert json.loads(json.dumps(spec)) == spec  # plain JSON types only


def test_franka_kinematics(franka: Path, tmp_path: Path) -> None:
    spec = load_urdf(franka)
    yourdfpy_compare(spec, franka)
    model = mujoco_from_urdf(franka, franka.parent, tmp_path)
    assert mujoco_compare(spec, model) == 4


def test_allegro_spec(allegro: Path) -> None:
    spec = load_mjcf(allegro)
    validate_spec(spec)
    assert len(spec["dofs"]) == 16 and spec["dofs"][:4] == ["ffj0", "ffj1", "ffj2", "ffj3"]
    assert len(spec["links"]) == 21 and spec["links"][0]["name"] == "palm"
    j = by_name(spec["joints"])
    assert (j["thj0"]["lower"], j["thj0"]["upper"]) == (0.263, 1.396)
    assert j["thj0"]["axis"] == [-1.0, 0.0, 0.0]
    assert j["ff_tip/fixed"]["type"] == "fixed"
    tip = by_name(spec["links"])["th_tip"]["pieces"][0]
    assert (tip["type"], tip["radius"], tip["half_length"]) == ("capsule", 0.012, 0.008)
    assert tip["pose"]["position"] == [0.0, 0.0, 0.035]
    assert ["palm", "th_proximal"] in spec["exclude"] and len(spec["exclude"]) == 5
    assert json.loads(json.dumps(spec)) == spec


def test_allegro_kinematics(allegro: Path) -> None:
    spec = load_mjcf(allegro)
    assert mujoco_compare(spec, mujoco.MjModel.from_xml_path(str(allegro))) == 21


def test_load_hand_spec_dispatch(franka: Path, allegro: Path) -> None:
    with pytest.warns(UserWarning, match="inferred") as rec:
        a = load_hand_spec(franka)
        b = load_hand_spec(allegro)
    assert all("\n" not in str(w.message) for w in rec)
    assert a["profile"]["palm_link"] == "fr3_hand" and b["profile"]["palm_link"] == "palm"


# --- errors ------------------------------------------------------------------------------


def one_line_error(exc: pytest.ExceptionInfo[HandError], *parts: str) -> str:
    msg = str(exc.value)
    assert "\n" not in msg, msg
    for part in parts:
        assert part in msg, f"{part!r} not in {msg!r}"
    return msg


def test_urdf_missing_mesh(tmp_path: Path) -> None:
    p = write(tmp_path, "hand.urdf", JAW_URDF)  # meshes/palm.stl not written
    with pytest.raises(HandError) as e:
        load_urdf(p)
    one_line_error(e, f"{p}:", "link 'palm'", "meshes/palm.stl", "not found")


def test_urdf_unknown_joint_type(tmp_path: Path) -> None:
    text = TRI_URDF.replace('name="f2_j2" type="revolute"', 'name="f2_j2" type="weird"')
    p = write(tmp_path, "hand.urdf", text)
    with pytest.raises(HandError) as e:
        load_urdf(p)
    msg = one_line_error(e, f"{p}: joint 'f2_j2': unknown type 'weird'")
    assert msg.endswith("expected revolute, continuous, prismatic or fixed")


def test_urdf_planar_joint(tmp_path: Path) -> None:
    text = TRI_URDF.replace('name="f2_j2" type="revolute"', 'name="f2_j2" type="planar"')
    with pytest.raises(HandError) as e:
        load_urdf(write(tmp_path, "hand.urdf", text))
    one_line_error(e, "joint 'f2_j2': unsupported type 'planar'")


def test_urdf_closed_loop(tmp_path: Path) -> None:
    loop = """<joint name="loop" type="fixed"><parent link="f2_dist"/><child link="f1_tip"/>
    </joint>\n</robot>"""
    p = write(tmp_path, "hand.urdf", TRI_URDF.replace("</robot>", loop))
    with pytest.raises(HandError) as e:
        load_urdf(p)
    one_line_error(e, f"{p}: link 'f1_tip': closed loop", "'f1_tipj'", "'loop'")


def test_urdf_mimic_of_missing_joint(tmp_path: Path) -> None:
    text = TRI_URDF.replace('mimic joint="f1_j1"', 'mimic joint="nope"')
    with pytest.raises(HandError) as e:
        load_urdf(write(tmp_path, "hand.urdf", text))
    one_line_error(e, "joint 'f1_j2' mimic", "'nope' does not exist")


def test_urdf_unreadable(tmp_path: Path) -> None:
    with pytest.raises(HandError) as e:
        load_urdf(write(tmp_path, "hand.urdf", "<robot"))
    one_line_error(e, "hand.urdf: not a readable URDF")
    with pytest.raises(HandError) as e:
        load_urdf(tmp_path / "absent.urdf")
    one_line_error(e, "absent.urdf: URDF file not found")


def test_mjcf_tendon(tmp_path: Path) -> None:
    text = TRI_MJCF.replace(
        "<equality>",
        '<tendon><fixed name="couple"><joint joint="f1_flex" coef="1"/>'
        '<joint joint="f1_tipj" coef="-1"/></fixed></tendon>\n  <equality>',
    )
    p = write(tmp_path, "hand.xml", text)
    with pytest.raises(HandError) as e:
        load_mjcf(p)
    one_line_error(e, f"{p}: tendon 'couple': tendons are not supported")


def test_mjcf_free_joint_and_roots(tmp_path: Path) -> None:
    text = JAW_MJCF.replace(
        '<geom type="box" size="0.03 0.01 0.02"/>',
        '<freejoint name="fj"/><geom type="box" size="0.03 0.01 0.02"/>',
    )
    with pytest.raises(HandError) as e:
        load_mjcf(write(tmp_path, "hand.xml", text))
    one_line_error(e, "joint 'fj' (body 'base'): free joints are not supported")
    two = JAW_MJCF.replace(
        "</worldbody>", '<body name="other"><geom size="0.01"/></body></worldbody>'
    )
    with pytest.raises(HandError) as e:
        load_mjcf(write(tmp_path, "two.xml", two))
    one_line_error(e, "two.xml: worldbody: expected one hand body in the world, found base, other")


def test_mjcf_refused_and_bad_geoms(tmp_path: Path) -> None:
    p = write(tmp_path, "bad.xml", JAW_MJCF.replace('type="slide"', 'type="sliding"'))
    with pytest.raises(HandError) as e:
        load_mjcf(p)
    one_line_error(e, f"{p}: MuJoCo refused it:", "sliding")
    plane = JAW_MJCF.replace(
        '<geom type="box" size="0.03 0.01 0.02"/>', '<geom name="floor" type="plane" size="1 1 1"/>'
    )
    with pytest.raises(HandError) as e:
        load_mjcf(write(tmp_path, "plane.xml", plane))
    one_line_error(e, "geom 'floor' (body 'base'): geom type 'plane' is not supported")
    nonlin = JAW_MJCF.replace('polycoef="0.002 1 0 0 0"', 'polycoef="0 1 0.5 0 0"')
    with pytest.raises(HandError) as e:
        load_mjcf(tmp_path / "absent.xml")
    one_line_error(e, "absent.xml: MJCF file not found")
    with pytest.raises(HandError) as e:
        load_mjcf(write(tmp_path, "nonlin.xml", nonlin))
    one_line_error(e, "nonlin.xml: equality 'equality0': polycoef", "nonlinear")


def test_unknown_hand_suffix(tmp_path: Path) -> None:
    with pytest.raises(HandError) as e:
        load_hand_spec(write(tmp_path, "hand.sdf", "<sdf/>"))
    one_line_error(e, "hand.sdf: unknown hand file type '.sdf'")
