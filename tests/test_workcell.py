"""Planning in a workcell (paper section 6, Table 2): obstacles, a table, a Puma 560."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh

import primgrasp as pg
from conftest import cylinder_scene
from primgrasp.workcell import Arm, Obstacle, Workcell, table_obstacle


def with_workcell(scene: pg.Scene, workcell: Workcell) -> pg.Scene:
    return pg.Scene(scene.object, hand_materials=scene.hand_materials, workcell=workcell)


def test_an_obstacle_on_one_side_removes_the_grasps_from_that_side() -> None:
    free = cylinder_scene(0.03, 0.16)
    # The wall's face at x = +0.035 m, 5 mm from the cylinder's side.
    wall = Obstacle("wall", trimesh.creation.box(extents=(0.1, 0.6, 0.6)), (0.085, 0.0, 0.0))
    blocked = with_workcell(free, Workcell(obstacles=(wall,)))
    a, b = pg.plan(free, threads=1), pg.plan(blocked, threads=1)
    from_plus_x = [g for g in a.grasps if g.position[0] > 0.035]
    assert from_plus_x, "free space has grasps from the +x side"
    assert b.summary.force_closure < a.summary.force_closure
    for g in b.grasps:
        assert g.position[0] < 0.035, "no accepted grasp has its palm beyond the wall"
        for c in g.contacts:
            assert c.body == "object" or c.point[0] >= 0.035 - 1e-3
    assert b.summary.outcomes["start_collision"] > a.summary.outcomes["start_collision"]


def test_an_object_out_of_reach_makes_every_candidate_unreachable() -> None:
    s = cylinder_scene()
    far = Workcell(object_position=(3.0, 0.0, 0.5), arm=Arm("puma560", (0.0, 0.0, 0.67)))
    r = pg.plan(with_workcell(s, far), threads=1)
    assert r.summary.outcomes["unreachable"] == r.summary.tested > 0
    assert r.grasps == ()


def test_reachable_grasps_carry_arm_joints_that_put_the_palm_there() -> None:
    r = pg.plan(pg.example_scene("mug-workcell"), threads=0)
    assert r.grasps, "the mug workcell has force-closure grasps"
    for g in r.grasps:
        assert g.arm_joints is not None and len(g.arm_joints) == 6
        world = pg._core.arm_palm_pose(
            "puma560", [0.0, 0.0, 0.67], [1, 0, 0, 0], list(g.arm_joints)
        )
        wc = r.scene.workcell.object_pose
        t_obj = trimesh.transformations.quaternion_matrix(wc.wxyz)
        t_obj[:3, 3] = wc.position
        t_palm = trimesh.transformations.quaternion_matrix(g.wxyz)
        t_palm[:3, 3] = g.position
        expect = t_obj @ t_palm
        got = trimesh.transformations.quaternion_matrix(world[1])
        got[:3, 3] = world[0]
        assert np.allclose(got, expect, atol=1e-7)


def test_the_workcell_finds_fewer_grasps_than_free_space_as_in_the_paper() -> None:
    free = pg.plan(pg.example_scene("phone"), threads=0)
    cell = pg.plan(pg.example_scene("phone-workcell"), threads=0)
    assert cell.summary.tested == free.summary.tested
    assert 0 < cell.summary.force_closure < free.summary.force_closure
    assert cell.summary.outcomes["unreachable"] > 0


def test_table_obstacle_has_its_top_at_the_height() -> None:
    t = table_obstacle(0.45, (0.7, 1.4), (0.65, 0.0))
    top = t.mesh.bounds[1][2] + t.position[2]
    assert top == pytest.approx(0.45)


def test_bad_arm_name_is_a_field_error() -> None:
    doc = {"object": {"example": "mug"}, "arm": {"name": "ur5"}}
    with pytest.raises(pg.SceneError, match=r"arm\.name: expected one of puma560"):
        pg.scene_from_dict(doc)


def test_a_misspelt_obstacle_field_is_a_field_error() -> None:
    doc = {
        "object": {"example": "mug"},
        "obstacles": [{"name": "ball", "sphere": {"radius": 0.1, "heigth": 2}}],
    }
    with pytest.raises(pg.SceneError, match=r"obstacles\[0\]\.sphere\.heigth: unknown field"):
        pg.scene_from_dict(doc)


def test_winding_numbers_tell_inside_from_outside_for_a_non_convex_mesh() -> None:
    from primgrasp.winding import winding_numbers

    ring = trimesh.creation.annulus(r_min=0.02, r_max=0.05, height=0.04)
    pts = np.array([[0.035, 0, 0], [0.0, 0, 0], [0.06, 0, 0], [0, -0.035, 0.01], [0, 0, 0.03]])
    np.testing.assert_allclose(winding_numbers(ring, pts), [1, 0, 0, 1, 0], atol=1e-9)
    # Against trimesh's own (ray-based) answer on random points in a cube.
    box = trimesh.creation.box(extents=(0.1, 0.2, 0.3))
    p = np.random.default_rng(1).uniform(-0.2, 0.2, size=(300, 3))
    inside = np.all(np.abs(p) < [0.05, 0.1, 0.15], axis=1)
    assert np.array_equal(winding_numbers(box, p) > 0.5, inside)


def test_an_object_cut_by_the_table_is_flagged_and_one_standing_on_it_is_not() -> None:
    base = {"object": {"example": "mug"}}
    # The mug's bottom is at z = -0.04 or so in its own frame; a table at its mid-height cuts it.
    with pytest.warns(UserWarning, match=r"table overlaps the object"):
        pg.scene_from_dict({**base, "table": {"height": 0.0}})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pg.example_scene("mug-workcell")  # stands on its table
