"""Arms from URDF files (primgrasp.arms.urdf, docs/arms.md): forward kinematics against MuJoCo's
and yourdfpy's, inverse-kinematics round trips, a workcell plan and reach paths with a URDF arm
carrying the Barrett, the results record, and the loader's field-precise errors.

A small 6-joint arm is written here (non-trivial origins and rpy, a tilted axis, continuous
wrist joints, primitive collision shapes, a fixed side branch and links below the flange). A
real arm is used when ``PRIMGRASP_UR5E_URDF`` names a UR5e URDF file with its meshes (skipped
otherwise; no third-party file is in the repository).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yourdfpy
from typer.testing import CliRunner

import primgrasp as pg
from primgrasp import _core
from primgrasp.arms import ArmFileError, UrdfArm, arm_model, load_urdf_arm
from primgrasp.examples import example_object
from primgrasp.examples.workcells import workcell_doc
from primgrasp.poses import pose_matrix, quat_to_matrix
from primgrasp.reach import ReachSettings, checker_for
from primgrasp.results import load_results

FK_TOL = 1e-9
IK_TOL = 1e-9  # the core's IK_TOLERANCE (m and rad)


def _inertial(mass: float = 1.0) -> str:
    return (
        f'<inertial><mass value="{mass}"/>'
        '<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>'
    )


def _link(name: str, collision: str = "") -> str:
    return f'<link name="{name}">{collision}{_inertial()}</link>'


def _col(geometry: str, xyz: str = "0 0 0", rpy: str = "0 0 0") -> str:
    return (
        f'<collision><origin xyz="{xyz}" rpy="{rpy}"/><geometry>{geometry}</geometry></collision>'
    )


def _joint(
    name: str, kind: str, parent: str, child: str, xyz: str, rpy: str, extra: str = ""
) -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="{rpy}"/>{extra}</joint>'
    )


def _rev(lo: float, hi: float, v: float, axis: str = "0 1 0") -> str:
    return f'<axis xyz="{axis}"/><limit lower="{lo}" upper="{hi}" effort="100" velocity="{v}"/>'


HALF_PI = "1.5707963267948966"
# A UR5-sized arm: shoulder 0.1625 m up, upper arm 0.425 m, forearm 0.392 m, a wrist of three
# joints (the middle one's axis tilted), the flange 9 cm beyond the last joint. The pedestal
# hangs below the base on a fixed joint (its box joins the base link); a camera and a finger
# below the flange are left out (the scene's hand replaces them).
ARM_LINKS = [
    _link("base_link", _col('<cylinder radius="0.075" length="0.1"/>', "0 0 0.05")),
    _link("pedestal", _col('<box size="0.2 0.2 0.45"/>', "0 0 -0.225")),
    _link(
        "shoulder_link",
        _col('<cylinder radius="0.06" length="0.15"/>', "0 0.03 0", f"{HALF_PI} 0 0"),
    ),
    _link("upper_arm_link", _col('<cylinder radius="0.05" length="0.3"/>', "0 0 0.2125")),
    _link("forearm_link", _col('<cylinder radius="0.04" length="0.26"/>', "0 0 0.196")),
    _link("wrist_1_link", _col('<box size="0.08 0.05 0.08"/>', "0 0.06 0")),
    _link("wrist_2_link", _col('<sphere radius="0.04"/>', "0 0 0.05")),
    _link(
        "wrist_3_link",
        _col('<cylinder radius="0.035" length="0.04"/>', "0 0.06 0", f"{HALF_PI} 0 0"),
    ),
    _link("flange"),
    _link("camera", _col('<box size="0.03 0.03 0.03"/>')),
    _link("finger"),
]
ARM_JOINTS = [
    _joint("pedestal_mount", "fixed", "base_link", "pedestal", "0 0 0", "0 0 0.7853981633974483"),
    _joint(
        "shoulder_pan",
        "revolute",
        "base_link",
        "shoulder_link",
        "0 0 0.1625",
        "0 0 0.3",
        _rev(-3.14159, 3.14159, 3.15, "0 0 1"),
    ),
    _joint(
        "shoulder_lift",
        "revolute",
        "shoulder_link",
        "upper_arm_link",
        "0 0.138 0",
        f"0 {HALF_PI} 0",
        _rev(-3.14159, 3.14159, 3.15),
    ),
    _joint(
        "elbow",
        "revolute",
        "upper_arm_link",
        "forearm_link",
        "0 -0.131 0.425",
        "0.05 0 0",
        _rev(-3.0, 3.0, 3.15),
    ),
    _joint(
        "wrist_1",
        "continuous",
        "forearm_link",
        "wrist_1_link",
        "0 0 0.392",
        f"0 {HALF_PI} 0",
        '<axis xyz="0 1 0"/><limit effort="28" velocity="6.2"/>',
    ),
    _joint(
        "wrist_2",
        "revolute",
        "wrist_1_link",
        "wrist_2_link",
        "0 0.127 0",
        "0 0 0",
        _rev(-3.14159, 3.14159, 6.2, "0 0.1 1"),
    ),
    _joint(
        "wrist_3",
        "continuous",
        "wrist_2_link",
        "wrist_3_link",
        "0 0 0.1",
        "0 0 0",
        '<axis xyz="0 1 0"/><limit effort="28" velocity="6.2"/>',
    ),
    _joint("flange_mount", "fixed", "wrist_3_link", "flange", "0 0.09 0", f"-{HALF_PI} 0 0"),
    _joint("camera_mount", "fixed", "flange", "camera", "0.05 0 0.02", "0 0 0"),
    _joint(
        "gripper_slide",
        "prismatic",
        "flange",
        "finger",
        "0 0 0.05",
        "0 0 0",
        _rev(0.0, 0.04, 0.1, "1 0 0"),
    ),
]


def arm_urdf(links: list[str] = ARM_LINKS, joints: list[str] = ARM_JOINTS, extra: str = "") -> str:
    return (
        f'<?xml version="1.0"?>\n<robot name="test_arm6">{extra}\n'
        + "\n".join(links + joints)
        + "\n</robot>\n"
    )


MOVING = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
CHAIN_LINKS = (
    "base_link",
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
)
#: The palm above the bench, pointing down, clear of everything (found by forward kinematics).
HOME = [-0.3, -1.57, 1.57, -1.57, -1.57, 0.0]
#: The Barrett's palm box reaches 83 mm behind its palm frame: an 85 mm adapter on the flange.
TOOL = {"position": [0.0, 0.0, 0.085]}
BASE = [0.0, 0.0, 0.45]


@pytest.fixture(scope="module")
def urdf(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("arm") / "arm6.urdf"
    p.write_text(arm_urdf())
    return p


def _rot_error(wxyz_a: np.ndarray, wxyz_b: np.ndarray) -> float:
    """The angle (rad) between two rotations, accurate at small angles (2 atan2(|v|, |w|))."""
    d = quat_to_matrix(wxyz_a).T @ quat_to_matrix(wxyz_b)
    # the rotation vector of a matrix near the identity: its skew part
    skew = np.array([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]]) / 2
    return float(math.atan2(np.linalg.norm(skew), (np.trace(d) - 1) / 2))


def _random_configs(arm: UrdfArm, n: int, seed: int) -> np.ndarray:
    lim = arm.limits
    return np.random.default_rng(seed).uniform(lim[:, 0], lim[:, 1], size=(n, arm.dof))


def test_the_chain_runs_from_the_root_to_the_flange(urdf: Path) -> None:
    arm = load_urdf_arm(urdf, "flange")
    assert arm.joint_names == MOVING and arm.dof == 6
    assert tuple(arm.core.link_names) == CHAIN_LINKS
    # the pedestal's box joins the base link; nothing below the flange is kept
    assert [len(link["pieces"]) for link in arm.spec["links"]] == [2, 1, 1, 1, 1, 1, 1, 0]
    assert "camera" not in json.dumps(arm.spec) and "finger" not in json.dumps(arm.spec)
    # continuous joints take -2 pi..2 pi; the others their file's limits
    assert arm.limits[3].tolist() == [-2 * math.pi, 2 * math.pi]
    assert arm.limits[2].tolist() == [-3.0, 3.0]
    assert [j["velocity"] for j in arm.moving_joints] == [3.15, 3.15, 3.15, 6.2, 6.2, 6.2]
    assert arm.home == (0.0,) * 6


def test_forward_kinematics_match_mujoco_within_1e_9(urdf: Path) -> None:
    arm = load_urdf_arm(urdf, "flange")
    # MuJoCo compiles the URDF itself; fusestatic off keeps every link a body
    compiler = '<mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>'
    text = urdf.read_text().replace(
        '<robot name="test_arm6">', f'<robot name="test_arm6">{compiler}'
    )
    m = mujoco.MjModel.from_xml_string(text)
    d = mujoco.MjData(m)
    base = (np.array([0.3, -0.2, 0.45]), np.array([math.cos(0.4), 0.0, 0.0, math.sin(0.4)]))
    t_base = pose_matrix(*base)
    worst = 0.0
    qs = np.vstack(
        [np.zeros((1, 6)), arm.limits[:, 0], arm.limits[:, 1], _random_configs(arm, 300, 3)]
    )
    for q in qs:
        for name, v in zip(MOVING, q, strict=True):
            d.qpos[m.joint(name).qposadr[0]] = v
        mujoco.mj_kinematics(m, d)
        got = {
            name: pose_matrix(p, w)
            for name, _, p, w in _core.arm_links(arm.core, list(base[0]), list(base[1]), list(q))
        }
        got["flange"] = pose_matrix(
            *_core.arm_palm_pose(arm.core, list(base[0]), list(base[1]), list(q))
        )
        assert set(got) == {*CHAIN_LINKS, "flange"}
        for name, t in got.items():
            b = m.body(name).id
            ref = np.eye(4)
            ref[:3, :3], ref[:3, 3] = d.xmat[b].reshape(3, 3), d.xpos[b]
            worst = max(worst, float(np.abs(t - t_base @ ref).max()))
    print(
        f"forward kinematics against MuJoCo, {len(qs)} configurations x 8 frames:"
        f" max error {worst:.2e}"
    )
    assert worst < FK_TOL


def test_forward_kinematics_match_yourdfpy_within_1e_9(urdf: Path) -> None:
    arm = load_urdf_arm(urdf, "flange")
    u = yourdfpy.URDF.load(str(urdf), build_scene_graph=True, load_meshes=False)
    worst = 0.0
    for q in _random_configs(arm, 200, 4):
        u.update_cfg(dict(zip(MOVING, q, strict=True)))
        links = {
            name: pose_matrix(p, w)
            for name, _, p, w in _core.arm_links(arm.core, [0, 0, 0], [1, 0, 0, 0], list(q))
        }
        links["flange"] = pose_matrix(
            *_core.arm_palm_pose(arm.core, [0, 0, 0], [1, 0, 0, 0], list(q))
        )
        for name, t in links.items():
            worst = max(worst, float(np.abs(t - u.get_transform(name, "base_link")).max()))
    print(f"forward kinematics against yourdfpy: max error {worst:.2e}")
    assert worst < FK_TOL


def test_ik_round_trips_on_1000_random_reachable_poses(urdf: Path) -> None:
    arm = load_urdf_arm(urdf, "flange", tool=TOOL)
    base = ([0.1, 0.2, 0.45], [math.cos(0.3), 0.0, 0.0, math.sin(0.3)])
    lim = arm.limits
    worst_p = worst_r = 0.0
    counts = []
    for q in _random_configs(arm, 1000, 5):
        pos, wxyz = _core.arm_palm_pose(arm.core, *base, list(q))
        sols = _core.arm_inverse(arm.core, *base, pos, wxyz)
        assert sols, f"no IK solution for the pose of {q.tolist()}"
        counts.append(len(sols))
        for s in sols:
            s = np.array(s)
            assert np.all(s >= lim[:, 0]) and np.all(s <= lim[:, 1])
            p2, w2 = _core.arm_palm_pose(arm.core, *base, list(s))
            worst_p = max(worst_p, float(np.linalg.norm(np.subtract(p2, pos))))
            worst_r = max(worst_r, _rot_error(np.array(wxyz), np.array(w2)))
    print(
        f"IK round trips, 1000 poses: all solved, {int(np.median(counts))} solutions (median,"
        f" with the continuous joints' 2 pi copies), max error {worst_p:.2e} m, {worst_r:.2e} rad"
    )
    assert worst_p <= IK_TOL and worst_r <= IK_TOL


def _scene_file(tmp_path: Path, urdf: Path, **arm: object) -> Path:
    doc = workcell_doc("mug-workcell", example_object("mug").mesh.bounds)
    doc["arm"] = {
        "urdf": os.path.relpath(urdf, tmp_path),
        "flange": "flange",
        "base": {"position": BASE},
        "tool": TOOL,
        "home": HOME,
        **arm,
    }
    f = tmp_path / "scene.json"
    f.write_text(json.dumps(doc))
    return f


@pytest.fixture(scope="module")
def planned(urdf: Path, tmp_path_factory: pytest.TempPathFactory) -> pg.PlanResult:
    f = _scene_file(tmp_path_factory.mktemp("scene"), urdf)
    return pg.plan(pg.load_scene(f), threads=1)


def test_a_workcell_plan_with_the_urdf_arm_finds_reachable_grasps(planned: pg.PlanResult) -> None:
    r = planned
    assert r.summary.force_closure > 0 and r.summary.outcomes["unreachable"] > 0
    rec = r.scene.arm
    assert rec.name == "test_arm6" and rec.flange == "flange" and rec.home == tuple(HOME)
    model = arm_model(rec)
    wc = r.scene.workcell.object_pose
    t_obj = pose_matrix(wc.position, wc.wxyz)
    for g in r.grasps:
        # the recorded configuration puts the palm (flange * tool, the Barrett's mount is the
        # identity) on the grasp pose
        assert g.arm_joints is not None and len(g.arm_joints) == 6
        got = pose_matrix(*_core.arm_palm_pose(model, BASE, [1, 0, 0, 0], list(g.arm_joints)))
        assert np.allclose(got, t_obj @ pose_matrix(g.position, g.wxyz), atol=1e-7)
    # the viewer draws the arm from the record
    from primgrasp.drawing import arm_links

    assert [name for name, *_ in arm_links(r, r.grasps[0])] == list(CHAIN_LINKS)


def test_reach_paths_with_the_urdf_arm(planned: pg.PlanResult, tmp_path: Path) -> None:
    result = pg.reach(planned, top=3)
    assert result.reach is not None and result.reach.found >= 1
    checker = checker_for(result)
    s = ReachSettings()
    vmax = np.array([3.15, 3.15, 3.15, 6.2, 6.2, 6.2])
    for g in result.grasps[:3]:
        rec = g.reach
        assert rec is not None
        if not rec.found:
            continue
        path = np.array(rec.path)
        assert np.array_equal(path[0], HOME) and np.array_equal(path[-1], HOME)
        # collision-free at ten times the planner's resolution (phase by phase, as test_reach)
        c = result.candidates[g.candidate]
        pos, wxyz = list(g.position), list(g.wxyz)
        q_grasp = path[rec.phases["approach"][1]]
        loads = {
            "to_start": checker.free_load(c.preshape),
            "approach": checker.free_load(c.preshape),
            "lift": checker.carry_load(c.preshape, g.joints, pos, wxyz, lifting=q_grasp.tolist()),
            "home": checker.carry_load(c.preshape, g.joints, pos, wxyz),
        }
        for name, load in loads.items():
            a, b = rec.phases[name]
            dense = checker.interpolate(path[a : b + 1], s.joint_step, s.palm_step)
            assert (
                checker.first_invalid(load, dense, s.joint_step / 10, s.palm_step / 10) is None
            ), name
        # timed under the URDF's velocity limits
        assert (np.abs(np.array(rec.velocities)) <= vmax * (1 + 1e-6)).all()
    # the trajectory names the URDF's joints; the record alone rebuilds the arm
    f = tmp_path / "r.json"
    result.save(f)
    back = load_results(f)
    rank = next(i + 1 for i, g in enumerate(back.grasps) if g.reach and g.reach.found)
    assert pg.joint_trajectory(back, rank)["joint_names"] == list(MOVING)
    again = pg.reach(back, top=1).grasps[0].reach
    first = result.grasps[0].reach
    assert again is not None and first is not None
    for key in ("found", "path", "times", "velocities", "length", "duration"):
        assert getattr(again, key) == getattr(first, key), key


def test_plan_reach_on_the_command_line(urdf: Path, tmp_path: Path) -> None:
    from primgrasp.cli import app

    out = tmp_path / "r.json"
    run = CliRunner().invoke(
        app,
        [
            "plan",
            str(_scene_file(tmp_path, urdf)),
            "--threads",
            "1",
            "--reach",
            "--top",
            "2",
            "--out",
            str(out),
            "--quiet",
        ],
    )
    assert run.exit_code == 0, run.output
    r = load_results(out)
    assert r.reach is not None and r.reach.tried == 2 and r.reach.found >= 1


def test_timing_needs_velocity_limits(urdf: Path, tmp_path: Path) -> None:
    slow = tmp_path / "novel.urdf"
    slow.write_text(urdf.read_text().replace('velocity="3.15"', 'velocity="0"'))
    r = pg.plan(pg.load_scene(_scene_file(tmp_path, slow)), threads=1)
    assert r.scene.arm.spec["joints"][0]["velocity"] is None
    with pytest.raises(pg.PlanError, match=r"joint 'shoulder_pan': no velocity limit"):
        pg.reach(r, top=1)


def _bad(tmp_path: Path, urdf_text: str, **arm: object) -> str:
    f = tmp_path / "bad.urdf"
    f.write_text(urdf_text)
    with pytest.raises(pg.SceneError) as e:
        pg.load_scene(_scene_file(tmp_path, f, **arm))
    return str(e.value)


def test_errors_name_the_file_the_field_and_what_was_expected(urdf: Path, tmp_path: Path) -> None:
    scene = str(tmp_path / "scene.json")
    # a missing file
    with pytest.raises(
        pg.SceneError, match=r"scene\.json: arm\.urdf: .*nothere\.urdf: URDF file not found"
    ):
        pg.load_scene(_scene_file(tmp_path, tmp_path / "nothere.urdf"))
    # an unknown flange link lists the links
    msg = _bad(tmp_path, arm_urdf(), flange="tool0")
    assert (
        msg.startswith(f"{scene}: arm.flange: ")
        and "bad.urdf: no link 'tool0'; links: base_link, pedestal" in msg
    )
    # a moving joint branching off between the root and the flange
    aux = _joint("aux", "revolute", "upper_arm_link", "camera2", "0 0 0.1", "0 0 0", _rev(-1, 1, 1))
    msg = _bad(tmp_path, arm_urdf([*ARM_LINKS, _link("camera2")], [*ARM_JOINTS, aux]))
    assert (
        f"{scene}: arm.urdf: " in msg
        and "bad.urdf: link 'upper_arm_link': not a serial chain" in msg
    )
    assert "'elbow' (towards the flange) and 'aux'" in msg and "fixed side branches only" in msg
    # a moving joint deeper in a side branch, below a fixed one
    deep = [
        *ARM_JOINTS,
        _joint("bracket_mount", "fixed", "forearm_link", "bracket", "0 0 0.1", "0 0 0"),
        _joint(
            "spin", "continuous", "bracket", "spinner", "0 0 0.1", "0 0 0", '<axis xyz="0 0 1"/>'
        ),
    ]
    msg = _bad(tmp_path, arm_urdf([*ARM_LINKS, _link("bracket"), _link("spinner")], deep))
    assert (
        "link 'forearm_link': not a serial chain" in msg
        and "joint 'spin' on it is continuous" in msg
    )
    # a joint type that is not supported, on the chain
    planar = [
        j.replace('name="elbow" type="revolute"', 'name="elbow" type="planar"') for j in ARM_JOINTS
    ]
    msg = _bad(tmp_path, arm_urdf(ARM_LINKS, planar))
    assert (
        "bad.urdf: joint 'elbow': unsupported type 'planar'; expected revolute, continuous,"
        " prismatic or fixed" in msg
    )
    # a revolute joint without limits, a mimic joint on the chain
    nolimit = [
        j.replace('<limit lower="-3.0" upper="3.0" effort="100" velocity="3.15"/>', "")
        for j in ARM_JOINTS
    ]
    assert "joint 'elbow' limit: a revolute joint needs <limit lower upper>" in _bad(
        tmp_path, arm_urdf(ARM_LINKS, nolimit)
    )
    mimic = [
        j.replace(
            'name="elbow" type="revolute">',
            'name="elbow" type="revolute"><mimic joint="shoulder_lift"/>',
        )
        for j in ARM_JOINTS
    ]
    assert "joint 'elbow': a <mimic> joint in the arm's chain is not supported" in _bad(
        tmp_path, arm_urdf(ARM_LINKS, mimic)
    )
    # a home of the wrong length or out of the limits
    assert f"{scene}: arm.home: " in _bad(tmp_path, arm_urdf(), home=[0.0, 1.0])
    assert "home[2]: expected a value within the joint's limits" in _bad(
        tmp_path, arm_urdf(), home=[0, 0, 3.5, 0, 0, 0]
    )
    # not a URDF; a built-in name and a file at once
    assert "not a readable URDF" in _bad(tmp_path, "<robot")
    assert f"{scene}: arm.name: unknown field" in _bad(tmp_path, arm_urdf(), name="puma560")
    with pytest.raises(ArmFileError, match=r"bad\.urdf: no link 'nope'"):
        load_urdf_arm(tmp_path / "bad.urdf", "nope")


UR5E = os.environ.get("PRIMGRASP_UR5E_URDF")


@pytest.mark.skipif(not UR5E, reason="set PRIMGRASP_UR5E_URDF to a UR5e URDF file with its meshes")
def test_a_real_ur5e(tmp_path: Path) -> None:
    assert UR5E is not None
    path = Path(UR5E)
    # the hand's palm +z along ee_link's x (ROS-Industrial's approach axis), 85 mm out
    s = math.sqrt(0.5)
    tool = {"position": [0.085, 0.0, 0.0], "wxyz": [s, 0.0, s, 0.0]}
    arm = load_urdf_arm(path, "ee_link", tool=tool)
    assert arm.dof == 6
    u = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False)
    root = arm.spec["links"][0]["name"]
    worst = 0.0
    for q in _random_configs(arm, 100, 6):
        u.update_cfg(dict(zip(arm.joint_names, q, strict=True)))
        for name, _, p, w in _core.arm_links(arm.core, [0, 0, 0], [1, 0, 0, 0], list(q)):
            worst = max(worst, float(np.abs(pose_matrix(p, w) - u.get_transform(name, root)).max()))
    print(f"UR5e forward kinematics against yourdfpy: max error {worst:.2e}")
    assert worst < FK_TOL
    for q in _random_configs(arm, 200, 7):
        pos, wxyz = _core.arm_palm_pose(arm.core, [0, 0, 0], [1, 0, 0, 0], list(q))
        sols = _core.arm_inverse(arm.core, [0, 0, 0], [1, 0, 0, 0], pos, wxyz)
        assert sols
    doc = workcell_doc("mug-workcell", example_object("mug").mesh.bounds)
    doc["arm"] = {"urdf": str(path), "flange": "ee_link", "base": {"position": BASE}, "tool": tool}
    r = pg.plan(pg.scene_from_dict(doc, source="ur5e-scene"), threads=1)
    print(
        f"UR5e mug workcell: {r.summary.force_closure} force-closure grasps, {r.summary.outcomes}"
    )
    assert r.summary.force_closure > 0
