"""The interactive viewer: the scene geometry it draws (for every hand: the two built-ins, the
Franka URDF and the Allegro MJCF when their files are present), and the page itself in headless
Chromium (served on a free loopback port, no other network), drawn, then redrawn when the
selected grasp changes; the test stops the server itself."""

from __future__ import annotations

import time
import urllib.request
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import typer
from PIL import Image
from typer.testing import CliRunner

import primgrasp as pg
from conftest import ALLEGRO, ALLEGRO_PROFILE, FRANKA, FRANKA_PROFILE
from primgrasp import _core, drawing
from primgrasp.cli_view import view
from primgrasp.hands import Hand, load_hand
from primgrasp.poses import quat_to_matrix
from primgrasp.results import PlanResult, from_dict
from primgrasp.scene_record import HandRecord
from primgrasp.viewer import GraspViewer
from primgrasp.viewer.browser import HeadlessChromium, install_chromium

REPO = Path(__file__).resolve().parents[1]
HAND_IDS = ("barrett_bh8", "parallel_jaw", "franka", "allegro")


def make_hand(which: str, tmp: Path) -> Hand:
    """The hand ``which`` (HAND_IDS); the file hands with their profile written into ``tmp``,
    skipped when the third-party file is absent."""
    if which in ("barrett_bh8", "parallel_jaw"):
        return load_hand(which)
    path, text = (FRANKA, FRANKA_PROFILE) if which == "franka" else (ALLEGRO, ALLEGRO_PROFILE)
    if not path.is_file():
        pytest.skip(f"third-party hand data not present at {path}")
    profile = tmp / f"{which}.profile.yaml"
    profile.write_text(text)
    return load_hand(path, profile)


@pytest.fixture(scope="module", params=HAND_IDS)
def hand_plan(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Hand, PlanResult, Path]:
    """A hand, a coarse plan of the built-in mug with it (1 thread) and its results file."""
    tmp = tmp_path_factory.mktemp(request.param)
    hand = make_hand(request.param, tmp)
    res = pg.plan(pg.example_scene("mug"), density="coarse", threads=1, hand=hand)
    assert res.grasps, f"no force-closure grasp of the mug with {request.param}"
    res.save(tmp / "results.json")
    return hand, res, tmp / "results.json"


@pytest.fixture(scope="module")
def mug() -> PlanResult:
    return pg.plan(pg.example_scene("mug"), threads=0)


@pytest.fixture(scope="module")
def chromium() -> str:
    exe, how = install_chromium(REPO / "scripts" / "install_chromium.sh")
    if exe is None:
        pytest.skip(f"headless Chromium is not installed and could not be installed: {how}")
    return exe


def test_results_carry_what_the_viewer_draws(mug: PlanResult) -> None:
    g = mug.grasps[0]
    barrett = load_hand("barrett_bh8")
    assert set(g.link_poses) == set(barrett.link_names) and g.joints and g.contacts
    # stored link poses are the forward kinematics of the stored palm pose and joints
    fk = barrett.link_poses(g.position, g.wxyz, g.joints)
    for link, (p, q) in g.link_poses.items():
        np.testing.assert_allclose(p, fk[link]["position"], atol=1e-9)
        np.testing.assert_allclose(np.abs(np.dot(q, fk[link]["wxyz"])), 1.0, atol=1e-9)
    scene = drawing.scene_model(mug)
    assert scene.hand.name == "barrett_bh8"
    parts = drawing.hand_parts(g, scene.hand)
    assert sorted(p.name for p in parts) == sorted(f"hand/{k}" for k in barrett.link_names)
    assert len(scene.object.faces) > 1000 and len(scene.primitives) == 2
    assert scene.obstacles == []  # results have no scene.obstacles yet: absence is fine
    c = drawing.contact_parts(g, scene.scale)
    assert [p.group for p in c] == ["contacts", "cones"]
    cands = drawing.candidate_parts(mug, scene.scale)
    assert {p.name.split("/")[1] for p in cands} == {
        o for o, n in mug.summary.outcomes.items() if n
    }


def test_workcell_obstacles_table_and_arm_are_drawn_in_the_object_frame() -> None:
    res = pg.plan(pg.example_scene("mug-workcell"), threads=0)
    scene = drawing.scene_model(res)
    names = [p.name for p in scene.obstacles]
    assert names == ["obstacles/block0", "obstacles/block1", "obstacles/table"]
    table = scene.obstacles[2]
    # the object stands on the bench: the table top is the mug's bottom, in the object frame
    assert table.vertices[:, 2].max() == pytest.approx(scene.object.vertices[:, 2].min(), abs=1e-6)
    g = res.grasps[0]
    arm = drawing.arm_parts(res, g)
    assert len(arm) >= 6 and all(p.group == "arm" for p in arm)
    # the arm's joints put the palm where the grasp is (object frame)
    w = res.scene.arm.base
    palm_w, q_w = _core.arm_palm_pose("puma560", w.position, w.wxyz, list(g.arm_joints))
    palm, _ = drawing.world_to_object(res, palm_w, q_w)
    np.testing.assert_allclose(palm, g.position, atol=1e-6)
    assert drawing.arm_parts(res, None) == []
    assert drawing.arm_parts(pg.plan(pg.example_scene("phone"), threads=0), None) == []


def test_results_file_of_each_hand_draws_its_own_links(
    hand_plan: tuple[Hand, PlanResult, Path],
) -> None:
    hand, _, path = hand_plan
    res = pg.load_results(path)
    assert res.scene.hand.name == hand.name
    scene = drawing.scene_model(res, path)
    assert scene.hand.name == hand.name
    shaped = {n for n, pieces in hand.geometry.items() if pieces}
    assert set(scene.hand.links) == shaped  # every link with collision pieces, nothing else
    for g in res.grasps[:3]:
        assert set(g.joints) == set(hand.joint_names)
        parts = drawing.hand_parts(g, scene.hand)
        assert sorted(p.name for p in parts) == sorted(f"hand/{k}" for k in shaped)
        # each link is drawn where the results put it: its mesh is the link's pieces, moved
        for p in parts:
            pos, q = g.link_poses[p.name.split("/", 1)[1]]
            local = (p.vertices - np.asarray(pos)) @ quat_to_matrix(q)
            v, _ = scene.hand.links[p.name.split("/", 1)[1]]
            np.testing.assert_allclose(local, v, atol=1e-9)
    # the hand is within reach of the object: drawn around the grasp, not somewhere else
    allv = np.vstack([p.vertices for p in drawing.hand_parts(res.grasps[0], scene.hand)])
    assert np.linalg.norm(allv.mean(axis=0) - scene.cog) < 4 * scene.scale
    # a grasp without link_poses is drawn from the hand's forward kinematics: a built-in's is
    # known by its name; a file hand's is the caller's (the results record no profile)
    g = res.grasps[0]
    h = drawing.hand_model(res, None if hand.source.startswith("builtin:") else hand)
    fk = drawing.grasp_link_poses(replace(g, link_poses={}), h)
    for link, (p, _q) in g.link_poses.items():
        np.testing.assert_allclose(fk[link][0], p, atol=1e-9)


def test_piece_meshes_have_the_spec_sizes_and_pose() -> None:
    pose = {"position": [0.1, 0.0, 0.0], "wxyz": [np.cos(np.pi / 4), np.sin(np.pi / 4), 0, 0]}
    cases = [  # (piece, its extents along x, y, z before the pose)
        ({"type": "box", "half_extents": [0.01, 0.02, 0.03]}, [0.02, 0.04, 0.06]),
        ({"type": "sphere", "radius": 0.02}, [0.04] * 3),
        ({"type": "capsule", "radius": 0.01, "half_length": 0.03}, [0.02, 0.02, 0.08]),
        ({"type": "cylinder", "radius": 0.01, "half_length": 0.03}, [0.02, 0.02, 0.06]),
        (
            {"type": "convex", "vertices": [[0, 0, 0], [0.01, 0, 0], [0, 0.02, 0], [0, 0, 0.03]]},
            [0.01, 0.02, 0.03],
        ),
    ]
    for piece, ext in cases:
        m = drawing.piece_mesh(piece)
        np.testing.assert_allclose(m.extents, ext, rtol=0.02, err_msg=piece["type"])
        assert m.is_watertight, piece["type"]
        moved = drawing.piece_mesh({**piece, "pose": pose})  # +90 deg about x: y -> z
        np.testing.assert_allclose(moved.extents, [ext[0], ext[2], ext[1]], rtol=0.02)
        np.testing.assert_allclose(
            moved.centroid - m.centroid @ quat_to_matrix(pose["wxyz"]).T,
            pose["position"],
            atol=1e-9,
        )
    with pytest.raises(ValueError, match="hand piece type"):
        drawing.piece_mesh({"type": "torus"})


def test_old_results_that_name_only_the_barrett_are_drawn_with_it(mug: PlanResult) -> None:
    # an older file: scene.hand is the built-in's name and the grasps have no link_poses
    doc = mug.to_dict()
    doc["scene"]["hand"] = "barrett_bh8"
    for g in doc["grasps"]:
        del g["link_poses"]
    old = from_dict(doc)
    assert old.scene.hand == HandRecord(name="barrett_bh8") and not old.grasps[0].link_poses
    scene = drawing.scene_model(old)
    new = drawing.scene_model(mug)
    assert set(scene.hand.links) == set(new.hand.links) == set(load_hand("barrett_bh8").link_names)
    for a, b in zip(
        drawing.hand_parts(old.grasps[0], scene.hand),
        drawing.hand_parts(mug.grasps[0], new.hand),
        strict=True,
    ):
        assert a.name == b.name
        np.testing.assert_allclose(a.vertices, b.vertices, atol=1e-9)
    # {name: ...} without links: the same
    named = replace(mug, scene=replace(mug.scene, hand=HandRecord(name="barrett_bh8")))
    assert set(drawing.hand_model(named).links) == set(new.hand.links)


def _serving(port: int) -> bool:
    """True when an HTTP GET of the page on ``port`` answers 200."""
    opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))
    try:
        with opener.open(f"http://127.0.0.1:{port}/", timeout=2) as r:
            return r.status == 200
    except OSError:
        return False


def test_viewer_draws_the_object_and_redraws_on_a_new_grasp(
    mug: PlanResult, chromium: str, tmp_path: Path
) -> None:
    viewer = GraspViewer(mug, port=0)
    port = viewer.port
    try:
        assert _serving(port) and viewer.url == f"http://127.0.0.1:{port}/"
        with HeadlessChromium(chromium, width=1280, height=800, remote=False) as b:
            b.open(viewer.url)
            view_w = 1280 - 340  # the control panel floats over the right-hand side

            def drawn(img: np.ndarray) -> bool:
                v = img[150:, :view_w].astype(int)
                obj = (v[..., 2] > v[..., 0] + 40) & (v[..., 2] > 150)  # the bluish glass mug
                hand = (np.abs(v - v.mean(axis=-1, keepdims=True)).max(-1) < 12) & (
                    v.mean(-1) < 225
                )  # grey links
                return obj.mean() > 0.02 and hand.mean() > 0.01 and v.std() > 8

            try:
                first = b.wait_for(drawn, timeout_s=60)
            finally:
                if b.last_image is not None:
                    Image.fromarray(b.last_image).save(tmp_path / "viewer_grasp1.png")
            assert viewer.rank == 0
            viewer.select(3)

            def changed(img: np.ndarray) -> bool:
                a, f = img[150:, :view_w].astype(int), first[150:, :view_w]
                return drawn(img) and (np.abs(a - f).sum(-1) > 30).mean() > 0.005

            try:
                b.wait_for(changed, timeout_s=30)
            finally:
                if b.last_image is not None:
                    Image.fromarray(b.last_image).save(tmp_path / "viewer_grasp4.png")
            hosts = {u.split("/")[2] for u in b.requests if u.startswith(("http", "ws"))}
            assert hosts <= {f"127.0.0.1:{port}"}, hosts
    finally:
        viewer.stop()
    deadline = time.monotonic() + 5
    while _serving(port) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _serving(port), "the server still answers after stop()"


def test_viewer_draws_each_hand(
    hand_plan: tuple[Hand, PlanResult, Path], chromium: str, tmp_path: Path
) -> None:
    hand, res, _ = hand_plan
    with (
        GraspViewer(res, port=0, wrench_space=False) as viewer,
        HeadlessChromium(chromium, width=1000, height=700, remote=False) as b,
    ):
        b.open(viewer.url)
        view_w = 1000 - 340  # the control panel floats over the right-hand side

        def drawn(img: np.ndarray) -> bool:
            v = img[150:, :view_w].astype(int)
            obj = (v[..., 2] > v[..., 0] + 40) & (v[..., 2] > 150)  # the bluish glass mug
            return obj.mean() > 0.005 and v.std() > 8  # (a big hand hides much of it)

        def grey(img: np.ndarray) -> np.ndarray:  # the slate grey links, lit and shaded
            v = img[150:, :view_w].astype(int)
            return (v.max(-1) - v.min(-1) < 32) & (v.mean(-1) < 215)

        try:
            with_hand = b.wait_for(lambda im: drawn(im) and grey(im).mean() > 0.003, 60)
        finally:
            if b.last_image is not None:
                Image.fromarray(b.last_image).save(tmp_path / f"viewer_{hand.name}.png")
        viewer.set_visible("hand", False)

        def hidden(img: np.ndarray) -> bool:
            a, f = img[150:, :view_w].astype(int), with_hand[150:, :view_w].astype(int)
            return drawn(img) and (np.abs(a - f).sum(-1) > 30).mean() > 0.002

        without = b.wait_for(hidden, timeout_s=30)
        Image.fromarray(without).save(tmp_path / f"viewer_{hand.name}_nohand.png")
        # what went away with the hand was grey: the hand's links were drawn
        gone = (np.abs(without.astype(int) - with_hand.astype(int)).sum(-1) > 30)[150:, :view_w]
        assert grey(with_hand)[gone].mean() > 0.5


def test_select_rejects_a_rank_out_of_range(mug: PlanResult) -> None:
    with GraspViewer(mug, port=0, wrench_space=False) as v:
        with pytest.raises(IndexError):
            v.select(len(mug.grasps))
        v.set_outcomes(["start_collision"])
        v.set_visible("primitives", True)
        with pytest.raises(KeyError):
            v.set_visible("teapot", True)


def test_plan_view_serves_the_fresh_result(
    mug: PlanResult, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from dataclasses import replace

    from primgrasp.cli_view import view_plan_result

    served: list[int] = []

    def once(self: GraspViewer, poll_s: float = 0.5) -> None:  # instead of blocking
        served.append(self.port)
        assert _serving(self.port)
        self.stop()

    monkeypatch.setattr(GraspViewer, "serve_forever", once)
    view_plan_result(mug, port=0)
    assert served and f"viewer at http://127.0.0.1:{served[0]}/" in capsys.readouterr().out
    view_plan_result(replace(mug, grasps=()), port=0)  # nothing to step through: still serves
    assert len(served) == 2


def test_view_of_a_missing_file_is_a_one_line_error(tmp_path: Path) -> None:
    app = typer.Typer()
    app.command()(view)
    r = CliRunner().invoke(app, [str(tmp_path / "nope.json"), "--port", "0"])
    assert r.exit_code == 2 and "results file not found" in r.output
