"""Size-aware preshapes (the paper's section 7; docs/sized-preshapes.md): a candidate whose
open hand fails is tried again with the fingers pre-closed onto its primitive's outline."""

from __future__ import annotations

import math

import pytest
from typer.testing import CliRunner

import primgrasp as pg
from conftest import box_scene
from primgrasp.cli import app
from primgrasp.errors import PlanError
from primgrasp.examples.block import SIZE
from primgrasp.results import load_results
from primgrasp.typed import DEFAULT_SIZED_MARGIN, OUTCOMES, SIZED_PRESHAPE_MODES


def _by_candidate(r: pg.PlanResult) -> dict[int, tuple[str, float | None]]:
    return {
        c.index: (c.outcome, None if c.grasp is None else c.grasp.quality) for c in r.candidates
    }


@pytest.fixture(scope="module")
def block() -> tuple[pg.PlanResult, pg.PlanResult]:
    scene = pg.example_scene("block-workcell")
    return pg.plan(scene, threads=1, sized_preshape="off"), pg.plan(scene, threads=1)


def test_the_block_between_close_obstacles_is_rescued(
    block: tuple[pg.PlanResult, pg.PlanResult],
) -> None:
    off, auto = block
    # The open hand finds nothing: its fingers meet the obstacles.
    assert off.summary.force_closure == 0 and off.summary.outcomes["blocked_by_obstacle"] > 0
    assert not off.summary.sized_tried and off.summary.sized_rescued == 0
    # The default (auto: the scene has obstacles) rescues at least one grasp.
    assert auto.summary.sized_tried
    assert auto.summary.sized_rescued >= 1 and auto.summary.force_closure >= 1
    rescued = [c for c in auto.candidates if c.preshape_aperture is not None]
    assert len(rescued) == auto.summary.sized_rescued
    for c in rescued:
        assert c.outcome == "ok" and off.candidates[c.index].outcome != "ok"
        # The fingers open at least the block's width plus the margin around the approach axis.
        assert c.preshape_aperture >= SIZE[0] + DEFAULT_SIZED_MARGIN - 1e-9
        assert c.grasp is not None and c.grasp.preshape_aperture == c.preshape_aperture
        assert any(k.body == "object" for k in c.grasp.contacts)


def test_a_parallel_jaw_pre_closes_by_the_same_rule() -> None:
    # Prismatic jaws: the same outline rule, no hand-specific code; the block's workcell gains a
    # grasp the open jaw misses.
    scene = pg.example_scene("block-workcell")
    off = pg.plan(scene, threads=1, hand="parallel_jaw", sized_preshape="off")
    on = pg.plan(scene, threads=1, hand="parallel_jaw")
    assert on.summary.sized_rescued >= 1
    assert on.summary.force_closure == off.summary.force_closure + on.summary.sized_rescued
    for c in on.candidates:
        if c.preshape_aperture is not None:
            assert off.candidates[c.index].outcome != "ok"
            assert c.preshape_aperture >= SIZE[0] + DEFAULT_SIZED_MARGIN - 1e-9


def test_the_open_hand_goes_first_so_its_grasps_are_unchanged() -> None:
    # On a small box on its own, every open-hand result is kept as it is; only failures may
    # become grasps.
    scene = box_scene((0.03, 0.03, 0.05))
    off, on = pg.plan(scene, sized_preshape="off"), pg.plan(scene, sized_preshape="on")
    a, b = _by_candidate(off), _by_candidate(on)
    for i, (outcome, quality) in a.items():
        if outcome == "ok":
            assert b[i] == (outcome, quality)
        elif on.candidates[i].preshape_aperture is None:
            assert b[i][0] == outcome
    assert on.summary.force_closure == off.summary.force_closure + on.summary.sized_rescued


def test_auto_leaves_an_isolated_object_to_the_paper() -> None:
    scene = box_scene((0.03, 0.03, 0.05))
    auto, off = pg.plan(scene), pg.plan(scene, sized_preshape="off")
    assert not auto.summary.sized_tried
    assert _by_candidate(auto) == _by_candidate(off)
    assert all(c.preshape_aperture is None for c in auto.candidates)


def test_a_wider_margin_opens_the_fingers_wider() -> None:
    scene = pg.example_scene("block-workcell")
    apertures = []
    for margin in (0.005, 0.015):
        r = pg.plan(scene, threads=1, sized_margin=margin)
        got = [c.preshape_aperture for c in r.candidates if c.preshape_aperture is not None]
        assert got, f"margin {margin}: a grasp is rescued"
        assert all(a >= SIZE[0] + margin - 1e-9 for a in got)
        apertures.append(min(got))
    assert apertures[1] > apertures[0]


def test_any_thread_count_gives_the_same_plan(
    block: tuple[pg.PlanResult, pg.PlanResult],
) -> None:
    two = pg.plan(pg.example_scene("block-workcell"), threads=2)
    assert _by_candidate(two) == _by_candidate(block[1])
    assert [c.preshape_aperture for c in two.candidates] == [
        c.preshape_aperture for c in block[1].candidates
    ]


def test_results_keep_the_aperture_and_the_count(
    block: tuple[pg.PlanResult, pg.PlanResult], tmp_path
) -> None:
    r = block[1]
    r.save(tmp_path / "r.json")
    back = load_results(tmp_path / "r.json")
    assert back.summary.sized_rescued == r.summary.sized_rescued
    assert back.summary.sized_tried is True
    assert [c.preshape_aperture for c in back.candidates] == [
        c.preshape_aperture for c in r.candidates
    ]
    assert [g.preshape_aperture for g in back.grasps] == [g.preshape_aperture for g in r.grasps]
    assert r.scene.planner.sized_preshape == "auto"
    assert r.scene.planner.sized_margin == DEFAULT_SIZED_MARGIN


def test_the_viewer_label_says_the_grasp_was_pre_closed(
    block: tuple[pg.PlanResult, pg.PlanResult],
) -> None:
    from primgrasp.drawing import grasp_label

    r = block[1]
    rank = next(i for i, g in enumerate(r.grasps) if g.preshape_aperture is not None)
    mm = round(r.grasps[rank].preshape_aperture * 1e3)
    assert f"pre-closed to {mm} mm" in grasp_label(r, rank)


def test_bad_options_name_the_option() -> None:
    scene = box_scene()
    with pytest.raises(PlanError, match=r"sized_preshape: expected one of off, auto, on"):
        pg.plan(scene, sized_preshape="sometimes")  # type: ignore[arg-type]
    for bad in (-0.01, math.nan, 2.0, True):
        with pytest.raises(PlanError, match="sized_margin: expected metres"):
            pg.plan(scene, sized_margin=bad)  # type: ignore[arg-type]
    assert SIZED_PRESHAPE_MODES == ("off", "auto", "on")
    assert "no_path" in OUTCOMES


def test_cli_plans_with_and_without_them() -> None:
    run = CliRunner().invoke(app, ["plan", "--example", "block-workcell", "--quiet"])
    assert run.exit_code == 0, run.output
    assert "size-aware preshapes rescued" in run.output and "cylindrical*" in run.output
    run = CliRunner().invoke(
        app, ["plan", "--example", "block-workcell", "--quiet", "--sized-preshape", "off"]
    )
    assert run.exit_code == 0, run.output
    assert "rescued" not in run.output
    run = CliRunner().invoke(
        app, ["plan", "--example", "block", "--quiet", "--sized-preshape", "always"]
    )
    assert run.exit_code != 0 and "sized_preshape: expected one of" in run.output
