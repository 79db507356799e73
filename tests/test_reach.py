"""The reach planner (primgrasp.reach) on the built-in workcells: paths collision-free by a
second, finer check, the right ends, the approach on its line, the lift, determinism, the
results schema and the ROS trajectory export."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

# OMPL and ruckig are test dependencies (the reach extra, in test): missing, these tests fail.
import ompl  # noqa: F401
import pytest
import ruckig  # noqa: F401
from typer.testing import CliRunner

import primgrasp as pg
from primgrasp.reach import ReachError, ReachSettings, checker_for
from primgrasp.reach import reach as plan_reach
from primgrasp.results import ResultsError, from_dict, load_results

TOP = 3
FINE = 10.0  # the second check's resolution: 10 times finer than the planner's
WORKCELLS = ("mug-workcell", "phone-workcell")


def _quat(wxyz: np.ndarray) -> np.ndarray:
    w, x, y, z = wxyz
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


@pytest.fixture(scope="module", params=WORKCELLS)
def planned(request: pytest.FixtureRequest) -> tuple[pg.PlanResult, object]:
    result = pg.plan(pg.example_scene(request.param), threads=1)
    assert result.grasps, request.param
    return plan_reach(result, top=TOP), checker_for(result)


def _found(result: pg.PlanResult) -> list[pg.Grasp]:
    return [g for g in result.grasps[:TOP] if g.reach is not None and g.reach.found]


def _loads(checker: object, result: pg.PlanResult, g: pg.Grasp) -> dict[str, object]:
    c = result.candidates[g.candidate]
    path = np.array(g.reach.path)  # type: ignore[union-attr]
    q_grasp = path[g.reach.phases["approach"][1]]  # type: ignore[union-attr]
    pos, wxyz = list(g.position), list(g.wxyz)
    free = checker.free_load(c.preshape)  # type: ignore[attr-defined]
    lifting = checker.carry_load(c.preshape, g.joints, pos, wxyz, lifting=q_grasp.tolist())  # type: ignore[attr-defined]
    carry = checker.carry_load(c.preshape, g.joints, pos, wxyz)  # type: ignore[attr-defined]
    return {"to_start": free, "approach": free, "lift": lifting, "home": carry}


def _phase(g: pg.Grasp, name: str) -> np.ndarray:
    a, b = g.reach.phases[name]  # type: ignore[union-attr]
    return np.array(g.reach.path[a : b + 1])  # type: ignore[union-attr]


def test_paths_are_found_for_most_grasps(planned: tuple[pg.PlanResult, object]) -> None:
    result, _ = planned
    s = result.reach
    assert s is not None and s.tried == min(TOP, len(result.grasps))
    assert s.found + s.no_path == s.tried
    assert s.found >= 1
    for g in result.grasps[:TOP]:
        assert g.reach is not None
        assert g.reach.verdict == ("found" if g.reach.found else "no_path")
        assert g.reach.planner == "RRTConnect"


def test_every_path_is_collision_free_at_ten_times_the_resolution(
    planned: tuple[pg.PlanResult, object],
) -> None:
    result, checker = planned
    s = ReachSettings()
    for g in _found(result):
        loads = _loads(checker, result, g)
        for name in ("to_start", "approach", "lift", "home"):
            qs = _phase(g, name)
            # the path at the resolution (1 mm of palm travel, 0.5 deg of joint motion)
            dense = checker.interpolate(qs, s.joint_step, s.palm_step)  # type: ignore[attr-defined]
            assert len(dense) >= len(qs)
            bad = checker.first_invalid(  # type: ignore[attr-defined]
                loads[name], dense, s.joint_step / FINE, s.palm_step / FINE
            )
            assert bad is None, (g.candidate, name, bad)


def test_path_starts_at_home_and_reaches_the_start_configuration(
    planned: tuple[pg.PlanResult, object],
) -> None:
    result, checker = planned
    home = np.array(result.scene.arm.home)
    for g in _found(result):
        path = np.array(g.reach.path)  # type: ignore[union-attr]
        assert np.array_equal(path[0], home)
        assert np.array_equal(path[-1], home)  # and back home, carrying the object
        q_start = path[g.reach.phases["to_start"][1]]  # type: ignore[union-attr]
        palm = checker.palm_poses(q_start[None, :], world=False)[0]  # type: ignore[attr-defined]
        c = result.candidates[g.candidate]
        assert np.linalg.norm(palm[:3] - np.array(c.start_position)) < 1e-6
        assert abs(abs(float(np.dot(palm[3:], g.wxyz))) - 1.0) < 1e-9


def test_approach_keeps_the_palm_on_its_line(planned: tuple[pg.PlanResult, object]) -> None:
    result, checker = planned
    s = ReachSettings()
    for g in _found(result):
        c = result.candidates[g.candidate]
        qs = checker.interpolate(_phase(g, "approach"), s.joint_step, s.palm_step)  # type: ignore[attr-defined]
        palms = checker.palm_poses(qs, world=False)  # type: ignore[attr-defined]
        p0, d = np.array(c.start_position), np.array(c.approach)
        rel = palms[:, :3] - p0
        off = np.linalg.norm(rel - np.outer(rel @ d, d), axis=1)
        assert off.max() < 1e-4, off.max()
        assert np.linalg.norm(palms[-1, :3] - np.array(g.position)) < 1e-6


def test_lift_raises_the_centre_of_gravity_by_the_lift_height(
    planned: tuple[pg.PlanResult, object],
) -> None:
    result, checker = planned
    cog = np.array(result.scene.object.cog)
    for g in _found(result):
        # the object rides on the palm: cog_world = palm_world * palm_in_object^-1 * cog
        qs = _phase(g, "lift")
        ends = []
        for q in (qs[0], qs[-1]):
            w = checker.palm_poses(q[None, :], world=True)[0]  # type: ignore[attr-defined]
            rw, rg = _quat(w[3:]), _quat(np.array(g.wxyz))
            ends.append(w[:3] + rw @ (rg.T @ (cog - np.array(g.position))))
        rise = ends[1] - ends[0]
        assert np.allclose(rise, [0.0, 0.0, g.reach.lift], atol=1e-6), rise  # type: ignore[union-attr]


def test_same_seed_same_path_bit_for_bit(planned: tuple[pg.PlanResult, object]) -> None:
    result, _ = planned
    bare = replace(result, grasps=tuple(replace(g, reach=None) for g in result.grasps), reach=None)
    again = plan_reach(bare, top=1)
    a, b = result.grasps[0].reach, again.grasps[0].reach
    assert a is not None and b is not None
    for key in ("found", "path", "times", "velocities", "length", "duration"):
        assert getattr(a, key) == getattr(b, key), key


def test_timing_respects_the_joint_velocity_limits(planned: tuple[pg.PlanResult, object]) -> None:
    from primgrasp.reach import PUMA560_VELOCITY

    result, _ = planned
    vmax = np.array(PUMA560_VELOCITY)
    for g in _found(result):
        v = np.abs(np.array(g.reach.velocities))  # type: ignore[union-attr]
        assert (v <= vmax * (1 + 1e-6)).all()
        t = np.array(g.reach.times)  # type: ignore[union-attr]
        assert t[0] == 0.0 and (np.diff(t) >= 0).all()
        assert g.reach.duration == pytest.approx(t[-1])  # type: ignore[union-attr]


def test_results_round_trip_and_the_loader_checks_reach(
    planned: tuple[pg.PlanResult, object], tmp_path: Path
) -> None:
    result, _ = planned
    f = tmp_path / "r.json"
    result.save(f)
    back = load_results(f)
    assert back.reach is not None and back.reach.found == result.reach.found  # type: ignore[union-attr]
    assert back.grasps[0].reach == result.grasps[0].reach
    doc = json.loads(f.read_text())
    doc["grasps"][0]["reach"]["verdict"] = "maybe"
    with pytest.raises(ResultsError, match=r"grasps\[0\]\.reach\.verdict"):
        from_dict(doc)
    doc = json.loads(f.read_text())
    if doc["grasps"][0]["reach"]["found"]:
        doc["grasps"][0]["reach"]["times"] = doc["grasps"][0]["reach"]["times"][:-1]
        with pytest.raises(ResultsError, match="as many times"):
            from_dict(doc)


def test_export_trajectory_has_the_ros_layout(
    planned: tuple[pg.PlanResult, object], tmp_path: Path
) -> None:
    from primgrasp.cli import app

    result, _ = planned
    rank = next(i + 1 for i, g in enumerate(result.grasps) if g.reach and g.reach.found)
    f, out = tmp_path / "r.json", tmp_path / "traj.json"
    result.save(f)
    run = CliRunner().invoke(
        app, ["export-trajectory", str(f), "--rank", str(rank), "-o", str(out)]
    )
    assert run.exit_code == 0, run.output
    traj = json.loads(out.read_text())
    assert traj["joint_names"] == [f"joint{i}" for i in range(1, 7)]
    g = result.grasps[rank - 1]
    assert len(traj["points"]) == len(g.reach.path)  # type: ignore[union-attr]
    last = -1.0
    for p in traj["points"]:
        assert len(p["positions"]) == 6 and len(p["velocities"]) == 6
        t = p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9
        assert 0 <= p["time_from_start"]["nanosec"] < 1_000_000_000 and t >= last
        last = t
    assert math.isclose(last, g.reach.duration, abs_tol=1e-8)  # type: ignore[union-attr]


def test_reach_command_adds_paths_to_a_results_file(tmp_path: Path) -> None:
    from primgrasp.cli import app

    f = tmp_path / "r.json"
    pg.plan(pg.example_scene("mug-workcell"), threads=1).save(f)
    run = CliRunner().invoke(app, ["reach", str(f), "--top", "1", "-o", str(tmp_path / "o.json")])
    assert run.exit_code == 0, run.output
    out = load_results(tmp_path / "o.json")
    assert out.reach is not None and out.reach.tried == 1
    assert out.grasps[0].reach is not None


def test_home_in_collision_gives_no_path_with_its_reason() -> None:
    result = pg.plan(pg.example_scene("mug-workcell"), threads=1)
    checker = checker_for(result)
    # the Puma model's own home reaches into the bench of the workcell examples
    out = plan_reach(result, top=1, home=tuple(checker.home))
    r = out.grasps[0].reach
    assert r is not None and not r.found and r.verdict == "no_path"
    assert r.reason is not None and r.reason.startswith("home")
    assert out.reach is not None and out.reach.no_path == 1
    # The outcome no_path, in the grasp, its candidate and the counts; the grasp stays ranked.
    g = out.grasps[0]
    assert g.outcome == "no_path" and out.candidates[g.candidate].outcome == "no_path"
    assert out.summary.outcomes["no_path"] == 1
    assert out.summary.outcomes["ok"] == result.summary.outcomes["ok"] - 1
    assert out.summary.force_closure == result.summary.force_closure == len(out.grasps)
    assert sum(out.summary.outcomes.values()) == out.summary.tested
    # Planned again from a clear home, it has a path and its outcome is ok again.
    again = plan_reach(out, top=1)
    assert again.grasps[0].reach.found and again.grasps[0].outcome == "ok"
    assert again.summary.outcomes == result.summary.outcomes


def test_bad_settings_and_scenes_without_an_arm_are_refused() -> None:
    result = pg.plan(pg.example_scene("mug"), threads=1)
    with pytest.raises(ReachError, match="no arm"):
        plan_reach(result, top=1)
    cell = pg.plan(pg.example_scene("mug-workcell"), threads=1)
    with pytest.raises(ReachError, match="planner"):
        plan_reach(cell, top=1, planner="Dijkstra")
    with pytest.raises(ReachError, match="time"):
        plan_reach(cell, top=1, time=0.0)
    with pytest.raises(ReachError, match="home"):
        plan_reach(cell, top=1, home=(0.0, 1.0))


def test_viewer_frames_follow_the_path_and_carry_the_object_up(
    planned: tuple[pg.PlanResult, object],
) -> None:
    from primgrasp.viewer.reach import reach_frames

    result, _ = planned
    g = _found(result)[0]
    frames = reach_frames(result, g, fps=10.0)
    assert frames and frames[0].time == 0.0
    assert frames[-1].time == pytest.approx(g.reach.duration)  # type: ignore[union-attr]
    assert np.allclose(frames[0].q, g.reach.path[0])  # type: ignore[union-attr]
    assert frames[0].object == ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))  # on the bench
    lifted = [f for f in frames if f.phase == "lift"]
    assert lifted and lifted[-1].object[0][2] > 0.5 * g.reach.lift  # type: ignore[union-attr]
    assert set(frames[0].hand) and set(frames[0].arm)


def test_viewer_plays_the_reach_path(planned: tuple[pg.PlanResult, object]) -> None:
    from primgrasp.viewer import GraspViewer

    result, _ = planned
    rank = next(i for i, g in enumerate(result.grasps) if g.reach and g.reach.found)
    with GraspViewer(result, port=0, wrench_space=False) as v:
        v.select(rank)
        assert v.reach_frames
        last = len(v.reach_frames) - 1
        v.show_reach_frame(last)
        assert np.linalg.norm(v._object.position) > 0.05  # carried away from the bench
        v.show_reach_frame(None)
        assert np.allclose(v._object.position, 0.0)


def test_scene_key_arm_home_is_read_checked_and_recorded() -> None:
    doc = {
        "object": {"example": "mug"},
        "arm": {"name": "puma560", "home": [0.0, 2.0, -3.0, 0.0, -0.5, 0.0]},
    }
    scene = pg.scene_from_dict(doc)
    assert scene.workcell.arm is not None
    assert scene.workcell.arm.home == (0.0, 2.0, -3.0, 0.0, -0.5, 0.0)
    assert pg.api.record_scene(scene).to_dict()["workcell"]["arm"]["home"] == [
        0.0,
        2.0,
        -3.0,
        0.0,
        -0.5,
        0.0,
    ]
    doc["arm"]["home"] = [0.0, 1.0]
    with pytest.raises(pg.SceneError, match=r"arm\.home"):
        pg.scene_from_dict(doc)


def test_report_shows_a_strip_of_frames_of_the_reach_path(
    planned: tuple[pg.PlanResult, object], tmp_path: Path
) -> None:
    from PIL import Image

    from primgrasp.report import build_report

    result, _ = planned
    files = build_report(result, tmp_path / "report", top=1, viewer_grasps=1)
    assert "reach" in files.plots
    img = Image.open(files.plots["reach"])
    assert img.size == (6 * 320, 240)
    assert "Reach path" in files.index.read_text()


def test_any_ompl_planner_by_name() -> None:
    result = pg.plan(pg.example_scene("phone-workcell"), threads=1)
    a = plan_reach(result, top=1, planner="RRT").grasps[0].reach
    b = plan_reach(result, top=1, planner="RRT").grasps[0].reach
    assert a is not None and b is not None
    assert a.planner == "RRT" and a.found
    assert a.path == b.path
