"""The core's forward kinematics (``Hand.core.link_poses``) against MuJoCo's and yourdfpy's.

These check the compiled Rust model, not the loaders' numpy kinematics (test_hands_loaders.py):
a hand file goes through ``load_hand`` (loader -> spec -> core) and the core's link poses at
random joint values within the limits must equal the reference's body/link poses within 1e-9 m
and 1e-9 rad, relative to the root link (so the profile's palm frame drops out).

The third-party Franka and Allegro files are read from ../shared/data/hands when present
(skipped otherwise, never copied). A small MJCF written here covers what the Allegro lacks:
several joints on one body (the loader's ``BODY/JOINT`` dummy links), a joint ``pos`` offset, a
slide joint, a joint equality and a ``ref``.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
import yourdfpy

import primgrasp as pg
from conftest import HANDS_DATA

HANDS = HANDS_DATA
FRANKA = HANDS / "franka_hand" / "franka_hand.urdf"
ALLEGRO = HANDS / "allegro" / "right_hand_collision.xml"
POS_TOL = 1e-9  # m
ROT_TOL = 1e-9  # rad
N_SAMPLES = 100


def identity_profile(close: str) -> dict:
    """A profile whose palm frame is the root link frame (approach +z, thumb -y, no offset);
    the core asks for one closing DOF, ``close``."""
    return {
        "schema_version": 1,
        "approach": [0.0, 0.0, 1.0],
        "thumb": [0.0, -1.0, 0.0],
        "close": {close: 1.0},
    }


# Several joints on one body, joint pos offsets, a slide joint, a ref and a joint equality.
ODD_MJCF = """<mujoco model="odd">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    <body name="base" pos="0.1 0.2 0.3" quat="0.9 0.1 0.3 -0.2">
      <geom type="box" size="0.02 0.02 0.01"/>
      <body name="a" pos="0 0.03 0.01" quat="0.7 0 0.7 0.1">
        <joint name="a_yaw" type="hinge" axis="0 0 1" pos="0.004 0 0" range="-1 1"/>
        <joint name="a_pitch" type="hinge" axis="0 1 1" pos="0 0.002 0.005" range="-0.5 1.2"
               ref="0.2"/>
        <geom type="capsule" size="0.005 0.01" pos="0 0 0.01"/>
        <body name="b" pos="0 0 0.03">
          <joint name="b_slide" type="slide" axis="1 0 0.5" range="-0.01 0.02"/>
          <geom type="box" size="0.005 0.005 0.01" pos="0 0 0.01"/>
        </body>
      </body>
      <body name="c" pos="0 -0.03 0.01" euler="0.3 0.2 0.1">
        <joint name="c_hinge" type="hinge" axis="1 0 0" pos="0 0.001 0.002" range="-1 1"/>
        <geom type="sphere" size="0.006" pos="0 0 0.01"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint joint1="c_hinge" joint2="a_yaw" polycoef="0.1 -0.7 0 0 0"/>
  </equality>
</mujoco>
"""


def mat_from_wxyz(q: list[float] | np.ndarray) -> np.ndarray:
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def transform(position: list[float] | np.ndarray, wxyz: list[float] | np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = mat_from_wxyz(wxyz)
    t[:3, 3] = position
    return t


def rotation_angle(r: np.ndarray) -> float:
    """The angle (rad) of rotation matrix ``r``, accurate near 0."""
    # |R - I|_F = 2 sqrt(2) sin(theta / 2): accurate for small angles, unlike acos(trace).
    s = np.linalg.norm(r - np.eye(3)) / (2.0 * np.sqrt(2.0))
    return float(2.0 * np.arcsin(min(1.0, s)))


def assert_pose_close(got: np.ndarray, want: np.ndarray, what: str) -> None:
    dp = float(np.linalg.norm(got[:3, 3] - want[:3, 3]))
    da = rotation_angle(got[:3, :3].T @ want[:3, :3])
    assert dp <= POS_TOL and da <= ROT_TOL, f"{what}: position off by {dp:.3e} m, angle {da:.3e}"


def core_poses(hand: pg.Hand, joints: dict[str, float]) -> dict[str, np.ndarray]:
    """The core's link poses at ``joints``, relative to the root link."""
    raw = hand.core.link_poses([0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], joints)
    poses = {k: transform(v["position"], v["wxyz"]) for k, v in raw.items()}
    inv_root = np.linalg.inv(poses[hand.link_names[0]])
    return {k: inv_root @ t for k, t in poses.items()}


def mujoco_check(hand: pg.Hand, path: Path, seed: int) -> int:
    """The core's link poses vs mj_kinematics at random DOF values; returns the bodies compared.

    A link of a body whose last joint has ``pos = p`` sits at ``xpos + xmat @ p`` with the
    body's orientation (mjcf.py's module doc). Coupled joints get their value from MuJoCo's
    equality, and MuJoCo's equality residuals must be zero there.
    """
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(seed)
    root = hand.link_names[0]
    rid = model.body(root).id
    links = set(hand.link_names)
    bodies = [b for b in range(1, model.nbody) if model.body(b).name in links]
    for _ in range(N_SAMPLES):
        q_dof = {}
        for name in hand.dof_names:
            lo, hi = model.jnt_range[model.joint(name).id]
            q_dof[name] = float(rng.uniform(lo, hi))
        # The followers' values from MuJoCo's own equality, q1 = ref1 + c0 + c1 (q2 - ref2)
        # (link_poses takes joint values; it does not apply couplings).
        joints = dict(q_dof)
        for e in range(model.neq):
            if model.eq_type[e] != mujoco.mjtEq.mjEQ_JOINT or not model.eq_active0[e]:
                continue
            j1, j2 = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
            c = model.eq_data[e]
            r1 = model.qpos0[model.jnt_qposadr[j1]]
            r2 = model.qpos0[model.jnt_qposadr[j2]]
            joints[model.joint(j1).name] = float(
                r1 + c[0] + c[1] * (joints[model.joint(j2).name] - r2)
            )
        assert set(joints) == set(hand.joint_names)
        got = core_poses(hand, joints)
        data.qpos[:] = model.qpos0
        for name, v in joints.items():
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = v
        mujoco.mj_forward(model, data)
        eq_rows = data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        assert np.all(np.abs(data.efc_pos[eq_rows]) < 1e-12), data.efc_pos[eq_rows]
        inv_root = np.linalg.inv(transform(data.xpos[rid], data.xquat[rid]))
        for b in bodies:
            name = model.body(b).name
            want = transform(data.xpos[b], data.xquat[b])
            nj = int(model.body_jntnum[b])
            if nj:
                want[:3, 3] += want[:3, :3] @ model.jnt_pos[model.body_jntadr[b] + nj - 1]
            assert_pose_close(got[name], inv_root @ want, f"{name} at {joints}")
    return len(bodies)


@pytest.fixture
def allegro() -> Path:
    if not ALLEGRO.is_file():
        pytest.skip(f"Allegro hand not present at {ALLEGRO}")
    return ALLEGRO


@pytest.fixture
def franka() -> Path:
    if not FRANKA.is_file():
        pytest.skip(f"Franka hand not present at {FRANKA}")
    return FRANKA


def test_allegro_core_kinematics_match_mujoco(allegro: Path) -> None:
    hand = pg.load_hand(allegro, profile=identity_profile("ffj1"))
    assert len(hand.dof_names) == 16 and hand.link_names[0] == "palm"
    # Every body of the file is a link (one joint per body: no dummy links), the root included.
    assert mujoco_check(hand, allegro, seed=0) == 21


def test_allegro_kinematics_do_not_depend_on_the_palm_frame(allegro: Path) -> None:
    """A profile with a tilted, offset palm frame moves every link by one rigid transform."""
    tilted = {
        "schema_version": 1,
        "palm_link": "palm",
        "palm_offset": {"position": [0.01, -0.02, 0.03], "wxyz": [0.9, 0.1, -0.3, 0.2]},
        "approach": [0.2, 0.1, 1.0],
        "thumb": [0.0, -1.0, 0.3],
        "close": {"ffj1": 1.0},
    }
    a = pg.load_hand(allegro, profile=identity_profile("ffj1"))
    b = pg.load_hand(allegro, profile=tilted)
    q = {"ffj1": 0.7, "mfj0": 0.3, "thj0": 1.0, "thj2": 0.5}
    pa, pb = core_poses(a, q), core_poses(b, q)
    for name in a.link_names:
        assert_pose_close(pb[name], pa[name], name)


def test_odd_mjcf_core_kinematics_match_mujoco(tmp_path: Path) -> None:
    path = tmp_path / "odd.xml"
    path.write_text(ODD_MJCF)
    hand = pg.load_hand(path, profile=identity_profile("a_yaw"))
    assert "a/a_yaw" in hand.link_names  # the dummy link between a's two joints
    assert "c_hinge" not in hand.dof_names  # a follower of a_yaw
    assert mujoco_check(hand, path, seed=3) == 4


def test_franka_core_kinematics_match_yourdfpy(franka: Path) -> None:
    hand = pg.load_hand(franka, profile=identity_profile("fr3_finger_joint1"))
    assert hand.dof_names == ("fr3_finger_joint1",)
    assert set(hand.joint_names) == {"fr3_finger_joint1", "fr3_finger_joint2"}
    u = yourdfpy.URDF.load(str(franka), build_scene_graph=True, load_meshes=False)
    lo, hi = 0.0, 0.04
    rng = np.random.default_rng(2)
    root = hand.link_names[0]
    assert root == "fr3_hand"
    for _ in range(N_SAMPLES):
        q = float(rng.uniform(lo, hi))
        # link_poses takes joint values: the mimic (multiplier 1, offset 0) gets q as well.
        got = core_poses(hand, {"fr3_finger_joint1": q, "fr3_finger_joint2": q})
        u.update_cfg({"fr3_finger_joint1": q})  # yourdfpy applies the mimic itself
        for name in hand.link_names:
            assert_pose_close(got[name], u.get_transform(name, root), f"{name} at {q}")
        # The mimic finger: mirrored about the hand's z axis, q along -y.
        np.testing.assert_allclose(got["fr3_rightfinger"][:3, 3], [0, -q, 0.0584], atol=1e-12)
        np.testing.assert_allclose(got["fr3_leftfinger"][:3, 3], [0, q, 0.0584], atol=1e-12)
    assert set(hand.link_names) == {"fr3_hand", "fr3_hand_tcp", "fr3_leftfinger", "fr3_rightfinger"}
