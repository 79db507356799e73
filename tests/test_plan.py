"""The planner end to end on analytic objects: outcomes, ranking, determinism, invariance."""

from __future__ import annotations

import numpy as np
import pytest

import primgrasp as pg
from conftest import box_scene, cylinder_scene
from primgrasp import quality
from primgrasp.quality import object_max_radius


def test_cylinder_plan_finds_force_closure_grasps_and_ranks_them() -> None:
    r = pg.plan(cylinder_scene(), threads=1)
    s = r.summary
    assert s.tested == 56  # 3 planes x 8 divisions x 2 thumbs + 2 ends x 4 rotations
    assert sum(s.outcomes.values()) == s.tested
    assert s.force_closure == s.outcomes["ok"] == len(r.grasps) > 40
    q = [g.quality for g in r.grasps]
    assert q == sorted(q, reverse=True)
    assert all(g.quality > 0 for g in r.grasps)
    for g in r.grasps:
        assert g.contacts, "a force-closure grasp has contacts"
        assert np.linalg.norm(g.wxyz) == pytest.approx(1.0, abs=1e-9)
        for c in g.contacts:
            assert np.linalg.norm(c.normal) == pytest.approx(1.0, abs=1e-9)
            assert c.friction == pytest.approx(0.2)  # plastic on glass


def test_contacts_lie_on_the_surface_with_inward_normals() -> None:
    rad, h = 0.04, 0.10
    r = pg.plan(cylinder_scene(rad, h), threads=1)
    for g in r.grasps[:10]:
        for c in g.contacts:
            p = np.array(c.point)
            radial = np.hypot(p[0], p[1])
            # On a facet of the 64-sided prism: between r cos(pi/64) (0.05 mm in) and r.
            on_side = -1e-9 < rad - radial <= rad * (1 - np.cos(np.pi / 64)) + 1e-9
            on_side = on_side and abs(p[2]) <= h / 2 + 1e-6
            on_cap = abs(abs(p[2]) - h / 2) < 1e-6 and radial <= rad + 1e-6
            assert on_side or on_cap, p
            # The inward normal points toward the axis (side), the mid-plane (caps), or between
            # the two on the rim.
            radial_in = -np.array([p[0], p[1], 0.0]) / max(radial, 1e-12)
            axial_in = np.array([0.0, 0.0, -np.sign(p[2])])
            inward = radial_in * on_side + axial_in * on_cap
            assert np.dot(c.normal, inward) > 0.5


def test_plan_is_identical_for_one_and_two_threads() -> None:
    a = pg.plan(box_scene(), threads=1).to_dict()
    b = pg.plan(box_scene(), threads=2).to_dict()
    for d in (a, b):
        d["summary"].pop("seconds")
        d["summary"].pop("seconds_per_force_closure")
    assert a == b


def test_rubber_fingers_find_at_least_as_many_force_closure_grasps() -> None:
    # The paper: with rubber links (mu 1.0) "the system will find several more force-closure
    # grasps" than with plastic (mu 0.2 on glass).
    plastic = cylinder_scene(0.03, 0.16)
    rubber = pg.Scene(plastic.object, hand_materials={"*": "rubber"})
    a, b = pg.plan(plastic, threads=1), pg.plan(rubber, threads=1)
    assert b.summary.force_closure >= a.summary.force_closure
    assert b.grasps[0].quality > a.grasps[0].quality


def test_frictionless_grasps_of_a_prism_hold_only_through_its_facets() -> None:
    # Without friction a true cylinder cannot resist torque about its axis. The mesh is a
    # 64-sided prism: a side contact pushes along its facet's normal, whose line passes at most
    # half a facet width, r sin(pi/64), from the axis (cap contacts push along the axis), so
    # every wrench, and therefore every point of the hull, has |torque_z| <= r sin(pi/64) / rho
    # (torques divided by the object's radius rho): an upper bound on each grasp's epsilon, and
    # the weakest direction is the axial torque.
    rad, sections = 0.04, 64
    plastic = cylinder_scene(rad)
    frictionless = pg.Scene(plastic.object, hand_materials={"*": "frictionless"})
    a, b = pg.plan(frictionless, threads=1), pg.plan(plastic, threads=1)
    obj = plastic.object
    rho = object_max_radius(obj.mesh.vertices, obj.cog)
    bound = (rad * np.sin(np.pi / sections) + np.hypot(*obj.cog[:2])) / rho
    assert a.grasps, "the facets let some grasps hold"
    assert all(0 < g.quality <= bound for g in a.grasps)
    best = a.grasps[0]
    w = quality.grasp_wrenches(
        [c.point for c in best.contacts],
        [c.normal for c in best.contacts],
        [c.friction for c in best.contacts],
        obj.cog,
        rho,
        8,
    )
    assert quality.epsilon(w) == pytest.approx(best.quality, rel=1e-12)
    assert abs(quality.weakest_wrench(w)[5]) > 0.9
    # Closing the hand does not depend on friction, and a friction pyramid's wrenches contain
    # the pure normal one: every frictionless force-closure candidate holds with plastic too, no
    # later in the back-off, and at least as well when at the same step.
    with_friction = {g.candidate: g for g in b.grasps}
    for g in a.grasps:
        h = with_friction[g.candidate]
        assert h.backoff_steps <= g.backoff_steps
        if h.backoff_steps == g.backoff_steps:
            assert h.quality >= g.quality * (1 - 1e-12)
    assert b.grasps[0].quality > 10 * best.quality


def test_start_inside_the_object_is_a_start_collision() -> None:
    # A big box primitive on a small box mesh puts every hand start 80 mm from the primitive,
    # which for a huge mesh box means inside it.
    big = box_scene((0.5, 0.5, 0.5))
    small_prim = pg.Primitive("box", (0.05, 0.05, 0.05))
    obj = big.object.__class__(
        "box", big.object.mesh, (small_prim,), "plastic", 0.3, big.object.cog, "given"
    )
    r = pg.plan(pg.Scene(obj), threads=1)
    assert r.summary.outcomes["start_collision"] == r.summary.tested
    assert r.grasps == ()


def test_results_round_trip_through_json(tmp_path) -> None:
    r = pg.plan(box_scene(), threads=1)
    path = tmp_path / "r.json"
    r.save(path)
    back = pg.load_results(path)
    assert back.to_dict() == r.to_dict()
    doc = r.to_dict()
    assert doc["schema_version"] == pg.SCHEMA_VERSION
    assert set(doc["summary"]) >= {"tested", "force_closure", "seconds", "outcomes"}
    g = doc["grasps"][0]
    assert set(g) >= {
        "quality",
        "pose",
        "joints",
        "contacts",
        "outcome",
        "backoff_steps",
        "candidate",
    }
    assert set(g["contacts"][0]) >= {"link", "point", "normal", "friction"}
    c = doc["candidates"][0]
    assert set(c) >= {"primitive", "preshape", "start", "outcome"}
    assert set(c["start"]) == {"position", "approach", "thumb"}


def test_full_hull_reference_measure_gives_the_same_plan() -> None:
    # The planner's exact search against the whole-hull epsilon (GraspIt's way): the same
    # outcomes, ranking and qualities to rounding, and the measure is recorded.
    a = pg.plan(box_scene(), threads=1)
    b = pg.plan(box_scene(), threads=1, quality="epsilon_l1_full_hull")
    assert a.summary.force_closure == b.summary.force_closure > 0
    assert [c.outcome for c in a.candidates] == [c.outcome for c in b.candidates]
    assert [g.candidate for g in a.grasps] == [g.candidate for g in b.grasps]
    for ga, gb in zip(a.grasps, b.grasps, strict=True):
        assert gb.quality == pytest.approx(ga.quality, rel=1e-9)
    assert (a.scene.quality, b.scene.quality) == ("epsilon_l1", "epsilon_l1_full_hull")


def test_unknown_quality_measure_is_rejected_with_the_choices() -> None:
    with pytest.raises(pg.PlanError, match="quality: expected one of epsilon_l1, epsilon_linf"):
        pg.plan(box_scene(), quality="epsilon_l2")  # type: ignore[arg-type]
