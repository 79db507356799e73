"""The report: PNGs of the expected size that are not blank, a page that embeds everything, and
that page rendering in headless Chromium from a file URL with the network off; for each hand
(the two built-ins, the Franka URDF and the Allegro MJCF when their files are present) the
report draws that hand's links."""

from __future__ import annotations

import io
import re
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import typer
from PIL import Image
from typer.testing import CliRunner

import primgrasp as pg
from conftest import ALLEGRO, ALLEGRO_PROFILE, FRANKA, FRANKA_PROFILE
from primgrasp import drawing
from primgrasp.cli_view import report
from primgrasp.hands import Hand, load_hand
from primgrasp.report import GWS_SIZE, ReportFiles, build_report
from primgrasp.report.figures import PLOT_SIZE, grasp_image, grasp_view
from primgrasp.results import PlanResult
from primgrasp.viewer.browser import HeadlessChromium, install_chromium

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module", params=["barrett_bh8", "parallel_jaw", "franka", "allegro"])
def hand_report(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Hand, PlanResult, ReportFiles]:
    """A hand, a coarse plan of the built-in mug with it (1 thread, saved and loaded back) and
    the report of that results file (2 grasp images, 2 grasps in the 3D view)."""
    tmp = tmp_path_factory.mktemp(request.param)
    if request.param in ("barrett_bh8", "parallel_jaw"):
        hand = load_hand(request.param)
    else:
        path, text = (
            (FRANKA, FRANKA_PROFILE)
            if request.param == "franka"
            else (
                ALLEGRO,
                ALLEGRO_PROFILE,
            )
        )
        if not path.is_file():
            pytest.skip(f"third-party hand data not present at {path}")
        (tmp / "profile.yaml").write_text(text)
        hand = load_hand(path, tmp / "profile.yaml")
    pg.plan(pg.example_scene("mug"), density="coarse", threads=1, hand=hand).save(tmp / "r.json")
    res = pg.load_results(tmp / "r.json")
    assert res.grasps, f"no force-closure grasp of the mug with {request.param}"
    files = build_report(res, tmp / "report", top=2, results_path=tmp / "r.json", viewer_grasps=2)
    return hand, res, files


@pytest.fixture(scope="module")
def results_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("plan") / "mug.json"
    pg.plan(pg.example_scene("mug"), threads=0).save(p)
    return p


@pytest.fixture(scope="module")
def written(results_file: Path, tmp_path_factory: pytest.TempPathFactory) -> ReportFiles:
    """The report written through the CLI command, as ``primgrasp report FILE -o DIR``."""
    out = tmp_path_factory.mktemp("report") / "report"
    app = typer.Typer()
    app.command()(report)
    r = CliRunner().invoke(app, [str(results_file), "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "report written to" in r.output
    grasps = sorted(out.glob("grasp_*.png"))
    plots = {p.stem: p for p in out.glob("*.png") if not p.stem.startswith("grasp_")}
    return ReportFiles(out / "index.html", grasps, plots)


@pytest.fixture(scope="module")
def chromium() -> str:
    exe, how = install_chromium(REPO / "scripts" / "install_chromium.sh")
    if exe is None:
        pytest.skip(f"headless Chromium is not installed and could not be installed: {how}")
    return exe


def _not_blank(img: np.ndarray) -> None:
    assert img.std() > 8, "image is (nearly) one colour"
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 30
    bg = img[0, 0].astype(int)
    assert (np.abs(img.astype(int) - bg).sum(axis=-1) > 30).mean() > 0.02


def test_pngs_exist_with_the_expected_size_and_are_not_blank(written: ReportFiles) -> None:
    assert [p.name for p in written.grasp_images] == [f"grasp_{i}.png" for i in range(1, 6)]
    expected = {
        "candidates": (640, 480),
        "outcomes": PLOT_SIZE,
        "quality": PLOT_SIZE,
        "gws": GWS_SIZE,
    }
    assert set(written.plots) == set(expected)
    for p in [*written.grasp_images, *written.plots.values()]:
        img = np.asarray(Image.open(p).convert("RGB"))
        size = (640, 480) if p.stem.startswith("grasp_") else expected[p.stem]
        assert (img.shape[1], img.shape[0]) == size, p.name
        _not_blank(img)
    # each top grasp is a different picture
    imgs = [np.asarray(Image.open(p).convert("RGB")) for p in written.grasp_images]
    assert all(not np.array_equal(imgs[0], im) for im in imgs[1:])


def test_page_is_self_contained(written: ReportFiles, results_file: Path) -> None:
    html = written.index.read_text()
    assert re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", html, re.I) is None
    assert re.search(r"<script[^>]+src=", html, re.I) is None
    assert "<link" not in html and "@import" not in html
    assert "THREE.WebGLRenderer" in html and "TrackballControls" in html
    assert html.count("data:image/png;base64,") == 5 + 4
    doc = pg.load_results(results_file)
    s = doc.summary
    assert f">{s.tested}<" in html and f">{s.force_closure}<" in html  # Table 1
    for outcome, n in s.outcomes.items():
        assert outcome in html and f">{n}<" in html


def test_page_renders_from_a_file_url_with_the_network_off(
    written: ReportFiles, chromium: str, tmp_path: Path
) -> None:
    with HeadlessChromium(chromium, width=1200, height=900, offline=True) as b:
        b.open(written.index.as_uri())
        deadline = time.monotonic() + 30
        state = None
        while time.monotonic() < deadline and not state:
            state = b.evaluate("document.body.getAttribute('data-rendered')")
            time.sleep(0.1)
        assert state == "1", f"3D view not drawn: {state!r}; console: {b.console}"

        box = b.evaluate(
            "(() => { const r = document.getElementById('view3d').getBoundingClientRect();"
            " return [r.left, r.top, r.right, r.bottom].map(Math.round); })()"
        )
        x0, y0, x1, y1 = box

        def drawn(img: np.ndarray) -> bool:
            v = img[y0 + 2 : y1 - 2, x0 + 2 : x1 - 2].astype(int)
            obj = (v[..., 2] > v[..., 0] + 40) & (v[..., 2] > 150)  # the bluish glass mug
            return obj.mean() > 0.01 and v.std() > 8

        first = b.wait_for(drawn, timeout_s=30)
        Image.fromarray(first).save(tmp_path / "report_grasp1.png")
        b.evaluate("document.querySelector('button[data-grasp=\"3\"]').click()")
        assert b.evaluate("document.body.getAttribute('data-grasp')") == "3"

        def changed(img: np.ndarray) -> bool:
            a = img[y0:y1, x0:x1].astype(int)
            return drawn(img) and (np.abs(a - first[y0:y1, x0:x1]).sum(-1) > 30).mean() > 0.005

        second = b.wait_for(changed, timeout_s=30)
        Image.fromarray(second).save(tmp_path / "report_grasp4.png")
        # nothing but the file itself and inline data was fetched
        schemes = {u.split(":", 1)[0] for u in b.requests}
        assert schemes <= {"file", "data", "blob"}, sorted(schemes)
        assert not [c for c in b.console if c.startswith("exception")], b.console


def test_report_of_each_hand_draws_its_links(
    hand_report: tuple[Hand, PlanResult, ReportFiles],
) -> None:
    hand, res, files = hand_report
    shaped = sorted(n for n, pieces in hand.geometry.items() if pieces)
    html = files.index.read_text()
    # the 3D view's grasps carry one part per link of this hand, and no other hand's links
    names = re.findall(r'"name":"hand/([^"]+)"', html)
    assert sorted(set(names)) == shaped and len(names) == 2 * len(shaped)
    assert html.count("data:image/png;base64,") == 2 + 4
    for p in [*files.grasp_images, *files.plots.values()]:
        _not_blank(np.asarray(Image.open(p).convert("RGB")))
    # the grasp image shows the hand: without its links the picture changes, in grey pixels
    scene = drawing.scene_model(res)
    img = np.asarray(Image.open(files.grasp_images[0]).convert("RGB")).astype(int)
    handless = replace(scene, hand=drawing.HandModel(scene.hand.name, {}, {}))
    bare = np.asarray(Image.open(io.BytesIO(grasp_image(res, handless, 0))).convert("RGB"))
    diff = np.abs(img - bare.astype(int)).sum(-1) > 30
    assert diff.mean() > 0.01
    slate = (img.max(-1) - img.min(-1) < 40) & (img.mean(-1) < 215)  # the grey links, shaded
    assert slate[diff].mean() > 0.4
    # the view: the approach points down the image (palm on top) for every hand
    view, up = grasp_view(res, 0)
    c = res.candidates[res.grasps[0].candidate]
    np.testing.assert_allclose(up, -np.asarray(c.approach), atol=1e-12)
    assert abs(np.dot(view, np.cross(c.approach, c.thumb))) > 0.5


def test_report_page_of_each_hand_renders_offline(
    hand_report: tuple[Hand, PlanResult, ReportFiles], chromium: str, tmp_path: Path
) -> None:
    hand, _, files = hand_report
    with HeadlessChromium(chromium, width=1000, height=800, offline=True) as b:
        b.open(files.index.as_uri())
        deadline = time.monotonic() + 30
        state = None
        while time.monotonic() < deadline and not state:
            state = b.evaluate("document.body.getAttribute('data-rendered')")
            time.sleep(0.1)
        assert state == "1", f"3D view not drawn: {state!r}; console: {b.console}"
        x0, y0, x1, y1 = b.evaluate(
            "(() => { const r = document.getElementById('view3d').getBoundingClientRect();"
            " return [r.left, r.top, r.right, r.bottom].map(Math.round); })()"
        )

        def drawn(img: np.ndarray) -> bool:
            v = img[y0 + 2 : y1 - 2, x0 + 2 : x1 - 2].astype(int)
            obj = (v[..., 2] > v[..., 0] + 40) & (v[..., 2] > 150)  # the bluish glass mug
            slate = (v.max(-1) - v.min(-1) < 40) & (v.mean(-1) < 215) & (v.mean(-1) > 40)
            return obj.mean() > 0.003 and slate.mean() > 0.005 and v.std() > 8

        try:
            b.wait_for(drawn, timeout_s=30)
        finally:
            if b.last_image is not None:
                Image.fromarray(b.last_image).save(tmp_path / f"report_{hand.name}.png")
        assert not [c for c in b.console if c.startswith("exception")], b.console


def test_report_of_results_without_grasps_still_renders(results_file: Path, tmp_path: Path) -> None:
    res = pg.load_results(results_file)
    empty = replace(res, grasps=())
    files = build_report(empty, tmp_path / "r", top=5)
    assert files.grasp_images == [] and "gws" not in files.plots
    assert "No force-closure grasp" in files.index.read_text()


def test_missing_results_file_is_a_one_line_error(tmp_path: Path) -> None:
    app = typer.Typer()
    app.command()(report)
    r = CliRunner().invoke(app, [str(tmp_path / "nope.json"), "-o", str(tmp_path / "r")])
    assert r.exit_code == 2 and "results file not found" in r.output


def test_workcell_grasp_images_show_the_obstacles_and_arm_see_through() -> None:
    res = pg.plan(pg.example_scene("mug-workcell"), threads=0)
    assert res.grasps, "the mug workcell has force-closure grasps"
    scene = drawing.scene_model(res)
    assert scene.obstacles and drawing.arm_parts(res, res.grasps[0])
    with_context = np.asarray(Image.open(io.BytesIO(grasp_image(res, scene, 0))).convert("RGB"))
    _not_blank(with_context)
    # Without the obstacles (and the arm, which needs the workcell), the picture is the plain
    # close-up: the context changes pixels, but only as a tint, never hiding the grasp.
    bare_res = replace(res, scene=replace(res.scene, workcell=None))
    bare_scene = replace(scene, obstacles=[])
    bare = np.asarray(Image.open(io.BytesIO(grasp_image(bare_res, bare_scene, 0))).convert("RGB"))
    diff = np.abs(with_context.astype(int) - bare.astype(int)).sum(axis=-1)
    assert (diff > 30).mean() > 0.02  # the context is drawn
    grasp_pixels = np.abs(bare.astype(int) - 255).sum(axis=-1) > 30  # object and hand
    assert grasp_pixels.mean() > 0.1
    assert diff[grasp_pixels].mean() < 0.1 * 3 * 255  # seen through, not hidden
