"""The physics check (primgrasp.validate, docs/validation.md): analytic cases of the set-up,
determinism, the export round trip and the results schema. Small plans, few grasps: fast."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

import primgrasp as pg
from primgrasp.cli import app
from primgrasp.results import from_dict
from primgrasp.validate import HARD, STANDARD, Protocol, run_exported, setup_for, validate
from primgrasp.validate.friction import friction_table, pair_friction
from primgrasp.validation_record import VerdictRecord

BOX = (0.04, 0.04, 0.12)


def _with_friction(result: pg.PlanResult, mu: float) -> pg.PlanResult:
    pairs = (("rubber", "metal", mu), ("plastic", "metal", mu))
    return dataclasses.replace(result, scene=dataclasses.replace(result.scene, friction=pairs))


@pytest.fixture(scope="module")
def pinch(tmp_path_factory: pytest.TempPathFactory) -> pg.PlanResult:
    """A 4 x 4 x 12 cm metal box of 0.3 kg and the parallel jaw's pure pinch nearest its
    centre: contacts on the two pads only (a low friction makes the planner keep those)."""
    d = tmp_path_factory.mktemp("box")
    trimesh.creation.box(extents=BOX).export(d / "box.obj")
    scene = pg.scene_from_dict(
        {
            "object": {
                "mesh": "box.obj",
                "material": "metal",
                "mass": 0.3,
                "primitives": [{"type": "box", "size": list(BOX)}],
            },
            "hand": {"builtin": "parallel_jaw"},
            "friction": [["rubber", "metal", 0.05], ["plastic", "metal", 0.05]],
        },
        source=str(d / "box.yaml"),
        base_dir=d,
    )
    r = pg.plan(scene, threads=1)
    pads = [g for g in r.grasps if {c.link for c in g.contacts} == {"left_finger", "right_finger"}]
    g = min(pads, key=lambda g: float(np.linalg.norm(np.mean([c.point for c in g.contacts], 0))))
    return dataclasses.replace(r, grasps=(g,))


def _verdict(result: pg.PlanResult, **kw: object) -> VerdictRecord:
    return validate(result, workers=1, **kw).grasps[0].validation  # type: ignore[return-value]


def test_pinch_holds_with_friction_and_slides_out_without(pinch: pg.PlanResult) -> None:
    held = _verdict(_with_friction(pinch, 1.0))
    assert held.held, held
    slid = _verdict(_with_friction(pinch, 0.05))
    assert not slid.held and slid.reason == "moved"
    by = {q.direction: q for q in slid.pushes}
    normal = np.abs(np.asarray(pinch.grasps[0].contacts[0].normal)).argmax()
    free = [a for a in range(3) if a != normal]
    # pushed along the pads' normal it stays (the other pad holds it); along a free axis of
    # the pads it slides out past the 5 cm limit
    for sign in "+-":
        assert by[sign + "xyz"[normal]].displacement < 0.01
    assert any(by[s + "xyz"[a]].displacement >= 0.05 for a in free for s in "+-")


def test_squeeze_presses_each_contact_with_the_grip_force(pinch: pg.PlanResult) -> None:
    """The squeeze offset of a joint with a contact on its chain is the servo's deflection at
    ``squeeze_grip`` x the push force (a slide joint: grip / kp), so it scales with the mass."""
    s = setup_for(pinch, STANDARD)
    g = pinch.grasps[0]
    st = s.state(g)
    grip = STANDARD.squeeze_grip * STANDARD.push_accel * s.object.mass
    steps = {
        j.name: abs(b - a)
        for j, a, b in zip(s.moving, st.contact_ctrl, st.squeeze_ctrl, strict=True)
    }
    assert set(s.levers(g)) == {"left_jaw", "right_jaw"}
    for name in ("left_jaw", "right_jaw"):
        assert steps[name] == pytest.approx(grip / STANDARD.kp_prismatic)
    heavy = dataclasses.replace(s, object=dataclasses.replace(s.object, mass=2 * s.object.mass))
    st2 = heavy.state(g)
    assert abs(st2.squeeze_ctrl[0] - st2.contact_ctrl[0]) == pytest.approx(2 * steps["left_jaw"])


def test_single_contact_fails(pinch: pg.PlanResult) -> None:
    g = _with_friction(pinch, 1.0).grasps[0]
    joints = dict(g.joints)
    joints["right_jaw"] = 0.0425  # wide open: only the left pad touches
    one = dataclasses.replace(
        _with_friction(pinch, 1.0), grasps=(dataclasses.replace(g, joints=joints),)
    )
    v = _verdict(one)
    assert not v.held


def test_frictionless_fails(pinch: pg.PlanResult) -> None:
    obj = dataclasses.replace(pinch.scene.object, material="frictionless")
    scene = dataclasses.replace(pinch.scene, object=obj, friction=())
    v = _verdict(dataclasses.replace(pinch, scene=scene))
    assert not v.held


def test_mass_scaled_push_gives_the_same_verdict(pinch: pg.PlanResult) -> None:
    r = _with_friction(pinch, 1.0)
    heavy = dataclasses.replace(r.scene, object=dataclasses.replace(r.scene.object, mass=0.6))
    a, b = _verdict(r), _verdict(dataclasses.replace(r, scene=heavy))
    assert a.held == b.held


def test_identical_numbers_twice(pinch: pg.PlanResult) -> None:
    r = _with_friction(pinch, 1.0)
    assert _verdict(r) == _verdict(r)


def test_export_round_trip_gives_the_same_verdict(pinch: pg.PlanResult, tmp_path: Path) -> None:
    r = _with_friction(pinch, 0.2)
    v = _verdict(r)
    setup = setup_for(r, STANDARD)
    path = tmp_path / "grasp.xml"
    path.write_text(setup.grasp_xml(r.grasps[0]))
    assert run_exported(str(path)).to_record() == v


def test_hard_protocol_halves_friction_and_is_recorded(pinch: pg.PlanResult) -> None:
    r = validate(_with_friction(pinch, 1.0), protocol="hard", workers=1)
    assert r.validation.protocol == HARD.to_dict()
    assert Protocol.from_dict(r.validation.protocol) == HARD
    s = setup_for(r, HARD)
    assert 'friction="0.5 ' in s.xml and 'noslip_iterations="0"' in s.xml


@pytest.mark.parametrize("hand", ["barrett_bh8", "parallel_jaw"])
def test_scene_kinematics_match_the_planner(hand: str) -> None:
    """MuJoCo's link poses at a grasp's joints equal the recorded ones (the Barrett's DH
    chain included): built from the recorded joint frames, and the same from the numeric
    recovery that serves results files without them."""
    from primgrasp.validate.kinematics import exact_tree, probed_tree

    r = pg.plan(pg.example_scene("phone"), threads=1, hand=hand)
    s = setup_for(r, STANDARD)
    frames = r.scene.hand.joint_frames  # recorded: the scene is built from them
    assert s.tree == exact_tree(s.hand, frames)
    # results files without joint frames: the recovery from link poses agrees
    for a, b in zip(s.tree.joints, probed_tree(s.hand).joints, strict=True):
        for f in ("position", "wxyz", "axis"):
            assert np.allclose(getattr(a, f), getattr(b, f), atol=1e-9), (a.name, f)
        off = np.subtract(a.anchor, b.anchor)  # the same line: any point on it will do
        assert np.allclose(off - np.dot(off, a.axis) * np.asarray(a.axis), 0, atol=1e-9)
    for g in r.grasps[:3]:
        m = mujoco.MjModel.from_xml_string(s.grasp_xml(g))
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, m.key("grasp").id)
        mujoco.mj_forward(m, d)
        for link, (p, q) in g.link_poses.items():
            b = m.body("palm_mount" if link == s.tree.root else f"hand/{link}").id
            assert np.allclose(d.xpos[b], p, atol=1e-9)
            assert abs(abs(float(np.dot(d.xquat[b], q))) - 1) < 1e-9
    # every planned contact's friction is the table's (the table is the core's)
    table = friction_table(r.scene.friction)
    mats = {link.name: link.material for link in r.scene.hand.links}
    for g in r.grasps[:3]:
        for c in g.contacts:
            assert c.friction == pytest.approx(
                pair_friction(table, mats[c.link], r.scene.object.material)
            )


def test_workers_do_not_change_verdicts_and_results_round_trip(tmp_path: Path) -> None:
    r = pg.plan(pg.example_scene("mug"), threads=1)
    one = validate(r, top=3, workers=1)
    two = validate(r, top=3, workers=2)
    assert [g.validation for g in one.grasps] == [g.validation for g in two.grasps]
    assert one.validation.validated == 3 and one.grasps[3].validation is None
    one.save(tmp_path / "v.json")
    back = pg.load_results(tmp_path / "v.json")
    assert [g.validation for g in back.grasps] == [g.validation for g in one.grasps]
    doc = json.loads((tmp_path / "v.json").read_text())
    assert doc["summary"]["pass_rate"] == one.validation.pass_rate
    doc["grasps"][0]["validation"]["held"] = "yes"
    with pytest.raises(pg.ResultsError, match=r"grasps\[0\]\.validation\.held"):
        from_dict(doc, source="v.json")


def test_cli_validate_and_export(tmp_path: Path) -> None:
    runner = CliRunner()
    res = tmp_path / "r.json"
    out = runner.invoke(
        app,
        [
            "plan",
            "--example",
            "phone",
            "--hand",
            "parallel_jaw",
            "--threads",
            "1",
            "--quiet",
            "--out",
            str(res),
            "--validate",
            "--top",
            "2",
            "--rank-by",
            "held",
        ],
    )
    assert out.exit_code == 0, out.output
    assert "held" in out.output
    out = runner.invoke(
        app,
        [
            "validate",
            str(res),
            "--top",
            "1",
            "--protocol",
            "hard",
            "-o",
            str(tmp_path / "v.json"),
            "--quiet",
        ],
    )
    assert out.exit_code == 0, out.output
    v = pg.load_results(tmp_path / "v.json")
    assert v.validation.protocol["name"] == "hard"
    xml = tmp_path / "g.xml"
    out = runner.invoke(
        app, ["export-mjcf", str(tmp_path / "v.json"), "--rank", "1", "-o", str(xml)]
    )
    assert out.exit_code == 0, out.output
    assert run_exported(str(xml)).to_record() == v.grasps[0].validation
    out = runner.invoke(app, ["validate", str(res), "--protocol", "soft"])
    assert out.exit_code == 2 and "--protocol" in out.output
    out = runner.invoke(app, ["export-mjcf", str(res), "--rank", "99"])
    assert out.exit_code == 2 and "--rank" in out.output


def test_viewer_and_report_label_show_the_verdict(pinch: pg.PlanResult) -> None:
    from primgrasp.drawing import grasp_label

    assert "held" not in grasp_label(pinch, 0)
    v = validate(_with_friction(pinch, 1.0), workers=1)
    assert grasp_label(v, 0).endswith("held: yes")


def test_push_frames_are_recorded_and_the_viewer_plays_them(pinch: pg.PlanResult) -> None:
    """Each push records the object's pose (its start, then ``push_frames`` more; fewer when
    it stopped early), and the viewer's "Push animation" control moves the object along."""
    from primgrasp.viewer.app import GraspViewer

    slid = validate(_with_friction(pinch, 0.05), workers=1)
    pushes = slid.grasps[0].validation.pushes
    for q in pushes:
        assert q.seconds is not None and q.frames is not None
        n = round(q.seconds / STANDARD.push_seconds * STANDARD.push_frames)
        assert len(q.frames) == n + 1 + (n < STANDARD.push_frames)
        assert all(len(f) == 7 for f in q.frames)
        assert np.linalg.norm(q.frames[0][:3]) < 0.01  # from the squeezed grasp
    moved = max(pushes, key=lambda q: q.displacement)
    assert moved.frames is not None and np.linalg.norm(moved.frames[-1][:3]) > 0.04
    viewer = GraspViewer(slid, port=0, wrench_space=False)
    try:
        frames = viewer.push_frames
        assert len(frames) == sum(len(q.frames or ()) for q in pushes)
        assert viewer._anim_slider.max == len(frames) - 1 and not viewer._anim_play.disabled
        k = len(frames) - 1
        viewer.show_push_frame(k)
        assert np.allclose(viewer._object.position, frames[k][1][:3])
        viewer.show_push_frame(None)
        assert np.allclose(viewer._object.position, 0.0)
    finally:
        viewer.stop()
    plain = GraspViewer(pinch, port=0, wrench_space=False)
    try:
        assert plain.push_frames == () and plain._anim_play.disabled
    finally:
        plain.stop()
