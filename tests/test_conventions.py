"""The candidate generator's conventions: ``paper`` (default, unchanged) and ``graspit``
(GraspIt!'s exact candidates, restated as rules here), in the scene file, the API and the CLI;
and ``tangents`` for ``pg.quality.grasp_wrenches``."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

import primgrasp as pg
from primgrasp import quality
from primgrasp.cli import app
from primgrasp.gws import grasp_wrench_space
from primgrasp.results import from_dict
from primgrasp.scene import SceneError, scene_from_dict

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

EXAMPLES = ("mug", "phone", "flask", "airplane")
START = 0.080
SPAN = 0.200
EPS = 1e-9


def _rot(wxyz: tuple[float, ...]) -> np.ndarray:
    return trimesh.transformations.quaternion_matrix(wxyz)[:3, :3]


def _local(scene: pg.Scene, c: dict) -> tuple[pg.Primitive, np.ndarray, np.ndarray, np.ndarray]:
    """The candidate's primitive and its start, approach and thumb in the primitive's frame."""
    p = scene.object.primitives[c["primitive"]]
    r = _rot(p.wxyz)
    s = c["start"]
    pos = r.T @ (np.asarray(s["position"]) - np.asarray(p.position))
    return p, pos, r.T @ np.asarray(s["approach"]), r.T @ np.asarray(s["thumb"])


def _graspit_box_thumbs(k: int, s: float) -> list[tuple[int, np.ndarray]]:
    """GraspIt's thumbs for an approach along axis k with sign s (+1: along +k)."""
    e = np.eye(3)
    return {
        0: [(2, s * e[2]), (1, -e[1])],
        1: [(2, -s * e[2]), (0, -e[0])],
        2: [(1, s * e[1]), (0, -e[0])],
    }[k]


def _check_graspit_candidate(scene: pg.Scene, c: dict, flips: int = 1) -> str:
    """Assert the GraspIt rule of the candidate's primitive; return which rule it was."""
    p, pos, a, t = _local(scene, c)
    assert abs(np.linalg.norm(a) - 1) < EPS and abs(np.linalg.norm(t) - 1) < EPS
    assert abs(a @ t) < EPS
    if p.type == "box":
        size = np.asarray(p.dims)
        k = int(np.argmax(np.abs(a)))
        assert abs(abs(a[k]) - 1) < EPS
        s = float(np.sign(a[k]))
        # The -s k face is at -s w/2; the start is 80 mm plus half the extent beyond it.
        assert pos[k] == pytest.approx(-s * (size[k] / 2 + START + size[k] / 2), abs=EPS)
        allowed = [d for i, d in _graspit_box_thumbs(k, s) if size[i] <= SPAN]
        if flips == 2:
            allowed += [-d for d in allowed]
        assert any(np.linalg.norm(t - d) < EPS for d in allowed), (c, allowed)
        return f"box{k}{'+' if s > 0 else '-'}"
    if p.type == "cylinder" and c["preshape"] == "cylindrical":
        r, _h = p.dims
        z = np.array([0.0, 0.0, 1.0])
        # Radial inward approach, 80 mm out from the side.
        assert abs(a[2]) < EPS
        assert np.hypot(pos[0], pos[1]) == pytest.approx(r + START, abs=EPS)
        assert pos[0] * a[1] - pos[1] * a[0] == pytest.approx(0, abs=EPS)
        if abs(t[2]) > 1 - EPS:
            # The thumb along the axis: -axis (never +axis with one 180-degree rotation).
            assert flips == 2 or t[2] < 0, c
            return "cylinder_axial"
        assert np.linalg.norm(t - np.cross(a, z)) < EPS or flips == 2, c
        return "cylinder_wrap"
    if p.type == "cylinder":
        # Ends: approach along -+axis, thumbs perpendicular to it.
        assert abs(abs(a[2]) - 1) < EPS and abs(t[2]) < EPS
        return "cylinder_end"
    return p.type


def _as_set(cands: list[dict]) -> set[tuple]:
    return {
        (
            c["primitive"],
            c["preshape"],
            *np.round(c["start"]["position"], 7),
            *np.round(c["start"]["approach"], 7),
            *np.round(c["start"]["thumb"], 7),
        )
        for c in cands
    }


@pytest.mark.parametrize("name", EXAMPLES)
def test_graspit_conventions_follow_graspits_rules_on_the_examples(name: str) -> None:
    scene = pg.example_scene(name)
    paper = pg.generate_candidates(scene)
    graspit = pg.generate_candidates(scene, conventions="graspit")
    assert len(graspit) == len(paper) > 0
    rules = [_check_graspit_candidate(scene, c) for c in graspit]
    if any(p.type == "box" for p in scene.object.primitives):
        assert any(r.startswith("box") for r in rules)
    if name == "mug":
        # The body's side grasps have an axial thumb, pointing -axis everywhere.
        assert "cylinder_axial" in rules and "cylinder_wrap" in rules
    # Paper unchanged: the default is "paper", the same as asking for it.
    assert pg.generate_candidates(scene, conventions="paper") == paper
    assert _as_set(graspit) != _as_set(paper) or name == "flask"


def test_every_box_thumb_sign_of_the_table_is_reached() -> None:
    """A hand-sized box (all edges <= 200 mm), both flips: every (axis, sign) gets its two
    thumbs, and the start distance is 80 mm plus half the extent."""
    size = (0.05, 0.08, 0.12)
    mesh = trimesh.creation.box(extents=size)
    samp = pg.Sampling(planes=1, divisions=8, rotations=4, flips=1)
    obj = pg.GraspObject(
        "box", mesh, (pg.Primitive("box", size, sampling=samp),), "plastic", 0.3, (0, 0, 0)
    )
    scene = pg.Scene(obj)
    cands = pg.generate_candidates(scene, conventions="graspit")
    assert len(cands) == len(pg.generate_candidates(scene)) == 12
    seen: dict[str, list[np.ndarray]] = {}
    for c in cands:
        rule = _check_graspit_candidate(scene, c)
        seen.setdefault(rule, []).append(np.asarray(c["start"]["thumb"]))
    for k in range(3):
        for sign, s in (("+", 1.0), ("-", -1.0)):
            thumbs = seen[f"box{k}{sign}"]
            want = [d for _, d in _graspit_box_thumbs(k, s)]
            assert len(thumbs) == 2
            for d in want:
                assert any(np.linalg.norm(t - d) < EPS for t in thumbs), (k, s, d)
    # The same box rotated and moved: the rules hold in the primitive's frame.
    wxyz = tuple(trimesh.transformations.quaternion_from_euler(0.3, -0.7, 1.9))
    moved = pg.Primitive("box", size, (0.1, -0.2, 0.05), wxyz, samp)
    scene2 = pg.Scene(pg.GraspObject("box", mesh, (moved,), "plastic", 0.3, (0, 0, 0)))
    for c in pg.generate_candidates(scene2, conventions="graspit"):
        _check_graspit_candidate(scene2, c)


def test_graspit_flips_give_both_signs() -> None:
    scene = pg.example_scene("mug")
    fine_paper = pg.generate_candidates(scene, density="fine")
    fine = pg.generate_candidates(scene, density="fine", conventions="graspit")
    assert len(fine) == len(fine_paper)
    for c in fine:
        _check_graspit_candidate(scene, c, flips=2)


def test_conventions_in_the_scene_file_and_results() -> None:
    doc = {"object": {"example": "mug"}, "planner": {"conventions": "graspit"}}
    scene = scene_from_dict(doc)
    assert scene.conventions == "graspit"
    assert pg.example_scene("mug").conventions == "paper"
    assert pg.generate_candidates(scene) == pg.generate_candidates(
        pg.example_scene("mug"), conventions="graspit"
    )
    for bad in ("GraspIt", 3, None, ["paper"]):
        with pytest.raises(SceneError, match=r"planner\.conventions: expected one of paper, grasp"):
            scene_from_dict({"object": {"example": "mug"}, "planner": {"conventions": bad}})
    with pytest.raises(pg.PlanError, match="conventions: expected one of paper, graspit"):
        pg.generate_candidates(scene, conventions="nope")
    with pytest.raises(pg.PlanError, match="conventions: expected one of paper, graspit"):
        pg.plan(scene, conventions="nope")
    assert pg.CONVENTIONS == ("paper", "graspit")


def test_plan_records_conventions_and_graspit_plans() -> None:
    scene = pg.example_scene("phone")
    r = pg.plan(scene, conventions="graspit", threads=2)
    d = r.to_dict()
    assert d["scene"]["planner"]["conventions"] == "graspit"
    assert len(r.candidates) == len(pg.generate_candidates(scene))
    assert from_dict(d).to_dict()["scene"]["planner"]["conventions"] == "graspit"
    d["scene"]["planner"]["conventions"] = "GraspIt"
    with pytest.raises(pg.ResultsError, match=r"scene\.planner\.conventions: expected one of"):
        from_dict(d)
    paper = pg.plan(scene, threads=2).to_dict()
    assert paper["scene"]["planner"]["conventions"] == "paper"


def test_cli_conventions() -> None:
    runner = CliRunner()
    a = runner.invoke(app, ["candidates", "--example", "phone", "--conventions", "graspit"])
    assert a.exit_code == 0, a.output
    b = runner.invoke(app, ["candidates", "--example", "phone"])
    assert b.exit_code == 0 and a.output != b.output
    bad = runner.invoke(app, ["candidates", "--example", "phone", "--conventions", "x"])
    assert bad.exit_code != 0 and "--conventions: expected one of paper, graspit" in bad.output
    bad = runner.invoke(app, ["plan", "--example", "phone", "--conventions", "x"])
    assert bad.exit_code != 0 and "--conventions: expected one of paper, graspit" in bad.output


def test_graspit_objects_give_graspits_counts(graspit_data: Path) -> None:
    from graspit_objects import graspit_scene

    assert len(pg.generate_candidates(graspit_scene("mug"), conventions="graspit")) == 72
    p51 = graspit_scene("p51")
    cands = pg.generate_candidates(p51, conventions="graspit")
    assert len(cands) == 172
    per = [sum(c["primitive"] == i for c in cands) for i in range(3)]
    assert per == [68, 52, 52]
    for c in cands:
        _check_graspit_candidate(p51, c)


# --- tangents -------------------------------------------------------------------------------


def _weak_grasp() -> tuple[np.ndarray, np.ndarray]:
    """Three contacts on a sphere, barely force closure with mu 0.3 and 4 edges."""
    ang = np.deg2rad([0.0, 120.0, 240.0])
    pts = np.stack([np.cos(ang), np.sin(ang), 0.2 * np.array([1, -1, 0.5])], axis=1) * 0.05
    nrm = -pts / np.linalg.norm(pts, axis=1, keepdims=True)
    return pts, nrm


def _default_t1(n: np.ndarray) -> np.ndarray:
    """The core's tangent_basis: the axis least aligned with n, projected and normalised."""
    a = np.abs(n)
    axis = np.eye(3)[0 if a[0] <= a[1] and a[0] <= a[2] else (1 if a[1] <= a[2] else 2)]
    t = axis - n * (n @ axis)
    return t / np.linalg.norm(t)


def test_tangents_turn_the_pyramids() -> None:
    pts, nrm = _weak_grasp()
    args = (pts, nrm, 0.3, (0, 0, 0), 0.05, 4)
    w0 = quality.grasp_wrenches(*args)
    assert quality.epsilon(w0) > 0
    t_default = quality.pyramid_tangents(nrm)
    # The core's rule: the axis least aligned with n, projected and normalised.
    assert np.allclose(t_default, np.stack([_default_t1(n) for n in nrm]), atol=1e-15)
    w1 = quality.grasp_wrenches(*args, tangents=t_default)
    assert np.array_equal(w0, w1)
    assert quality.epsilon(w1) == quality.epsilon(w0)
    # Turned by 45 degrees about each normal: another pyramid, another epsilon.
    t2 = np.cross(nrm, t_default)
    turned = (t_default + t2) / np.sqrt(2)
    w2 = quality.grasp_wrenches(*args, tangents=turned * 3.0)  # any length
    assert not np.allclose(w2, w0)
    assert quality.epsilon(w2) != pytest.approx(quality.epsilon(w0), rel=1e-6, abs=1e-9)


def test_tangents_are_validated() -> None:
    pts, nrm = _weak_grasp()
    args = (pts, nrm, 0.3, (0, 0, 0), 0.05)
    t = np.stack([_default_t1(n) for n in nrm])
    with pytest.raises(ValueError, match=r"tangents: expected shape \(3, 3\)"):
        quality.grasp_wrenches(*args, tangents=t[:2])
    bad = t.copy()
    bad[1] = np.nan
    with pytest.raises(ValueError, match=r"tangents\[1\]: every entry must be finite"):
        quality.grasp_wrenches(*args, tangents=bad)
    bad = t.copy()
    bad[2] = nrm[2]
    with pytest.raises(ValueError, match=r"tangents\[2\]: must be perpendicular to normals\[2\]"):
        quality.grasp_wrenches(*args, tangents=bad)
    bad = t.copy()
    bad[0] = 0.0
    with pytest.raises(ValueError, match=r"tangents\[0\]: must be non-zero"):
        quality.grasp_wrenches(*args, tangents=bad)
    with pytest.raises(TypeError, match="tangents: expected real numbers"):
        quality.grasp_wrenches(*args, tangents=[["a", "b", "c"]] * 3)
    # Perpendicular within 1e-6 after normalising: a tiny tilt passes, a larger one fails.
    ok = t + 1e-8 * nrm
    quality.grasp_wrenches(*args, tangents=ok)
    with pytest.raises(ValueError, match=r"tangents\[0\]"):
        quality.grasp_wrenches(*args, tangents=t + 1e-4 * nrm)


def test_graspit_pyramid_rule_and_the_plan_scores_with_it() -> None:
    rng = np.random.default_rng(3)
    n = rng.normal(size=(6, 3))
    n = np.vstack([n / np.linalg.norm(n, axis=1, keepdims=True), [[1, 0, 0], [-1, 0, 0]]])
    t = quality.pyramid_tangents(n, "graspit")
    for ni, ti in zip(n, t, strict=True):
        c = np.cross(ni, [1.0, 0, 0])
        if np.linalg.norm(c) < 1e-9:
            c = np.cross(ni, [0, 0, 1.0])
        assert np.allclose(ti, c / np.linalg.norm(c), atol=1e-15)
    with pytest.raises(ValueError, match="conventions: expected paper or graspit"):
        quality.pyramid_tangents(n, "x")
    # The plan scores each grasp with GraspIt's pyramids; gws recomputes it without a warning.
    scene = pg.example_scene("mug")
    r = pg.plan(scene, conventions="graspit", threads=2)
    assert r.grasps
    g = r.grasps[0]
    on = [c for c in g.contacts if c.body in ("object", "")]
    p = np.array([c.point for c in on])
    nn = np.array([c.normal for c in on])
    mu = np.array([c.friction for c in on])
    cog = r.scene.object.cog
    scale = r.scene.planner.torque_scale
    graspit_q = quality.grasp_quality(p, nn, mu, cog, scale, 8, conventions="graspit")
    assert graspit_q == pytest.approx(g.quality, rel=1e-9)
    w = quality.grasp_wrenches(
        p, nn, mu, cog, scale, tangents=quality.pyramid_tangents(nn, "graspit")
    )
    assert quality.epsilon(w) == pytest.approx(g.quality, rel=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        grasp_wrench_space(r, g)
