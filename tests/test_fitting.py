"""Automatic primitive models (primgrasp.fitting): recovery of meshes made of known primitives,
scores, determinism, the scene-file section, the tolerance trade-off, containment."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml

pytest.importorskip("coacd", reason="the convex decomposition (coacd, a dependency) is missing")

from primgrasp.examples import example_object
from primgrasp.fitting import (
    contains,
    fit_primitives,
    scene_from_mesh,
    score_primitives,
    shape_from_primitive,
)
from primgrasp.fitting.fit import candidates, min_circle
from primgrasp.fitting.shapes import Shape
from primgrasp.scene import Primitive, scene_from_dict

# A rigid motion applied to every test mesh, so that poses are recovered, not just read off
# the object axes.
MOTION = trimesh.transformations.concatenate_matrices(
    trimesh.transformations.translation_matrix([0.031, -0.017, 0.052]),
    trimesh.transformations.rotation_matrix(0.7, [0.3, -0.5, 0.8]),
)


def same(a: tuple[Primitive, ...], b: tuple[Primitive, ...]) -> bool:
    """Equal primitives, quaternions up to the scene reader's normalisation."""
    return len(a) == len(b) and all(
        p.type == q.type
        and p.dims == q.dims
        and p.position == q.position
        and np.allclose(p.wxyz, q.wxyz, atol=1e-6)
        for p, q in zip(a, b, strict=True)
    )


def moved(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    m = mesh.copy()
    m.apply_transform(MOTION)
    return m


def expected(ptype: str, dims: tuple[float, ...], local: np.ndarray) -> Shape:
    """A primitive whose local frame is ``local`` (4x4) before MOTION."""
    m = MOTION @ local
    return Shape(ptype, dims, m[:3, :3], m[:3, 3])


def box_on_cylinder() -> tuple[trimesh.Trimesh, list[Shape]]:
    cyl = trimesh.creation.cylinder(0.04, 0.10, sections=64)
    box = trimesh.creation.box((0.06, 0.05, 0.04))
    place = trimesh.transformations.concatenate_matrices(
        trimesh.transformations.translation_matrix([0.0, 0.0, 0.07]),
        trimesh.transformations.rotation_matrix(0.5, [0, 0, 1]),
    )
    box.apply_transform(place)
    mesh = moved(trimesh.util.concatenate([cyl, box]))
    return mesh, [
        expected("cylinder", (0.04, 0.10), np.eye(4)),
        expected("box", (0.06, 0.05, 0.04), place),
    ]


def capsule() -> tuple[trimesh.Trimesh, list[Shape]]:
    # A capsule is modelled as one cylinder over its whole length, as a person would.
    return moved(trimesh.creation.capsule(height=0.10, radius=0.03)), [
        expected("cylinder", (0.03, 0.16), np.eye(4))
    ]


def cone_with_handle() -> tuple[trimesh.Trimesh, list[Shape]]:
    cone = trimesh.creation.cone(0.05, 0.10, sections=64)  # base at z = 0, apex at 0.1
    cone.apply_translation([0.0, 0.0, -0.05])
    handle = trimesh.creation.cylinder(0.012, 0.08, sections=32)
    handle.apply_translation([0.0, 0.0, -0.09])  # a stick under the base, touching it
    mesh = moved(trimesh.util.concatenate([cone, handle]))
    return mesh, [
        expected("cone", (0.05, 0.10), np.eye(4)),
        expected(
            "cylinder", (0.012, 0.08), trimesh.transformations.translation_matrix([0, 0, -0.09])
        ),
    ]


KNOWN = {
    "box on a cylinder": box_on_cylinder,
    "capsule": capsule,
    "cone with a handle": cone_with_handle,
}


@pytest.fixture(scope="module")
def fitted() -> dict:
    out = {}
    for name, make in KNOWN.items():
        mesh, truth = make()
        out[name] = (mesh, truth, fit_primitives(mesh))
    return out


def _box_axes_match(a: Shape, b: Shape) -> tuple[bool, float]:
    """Box b's axes match a's (in some order, either sign) with the same extents: the largest
    axis angle (deg) and whether the extents agree within 5 %."""
    worst, ok = 0.0, True
    for i in range(3):
        dots = np.abs(a.rotation[:, i] @ b.rotation)
        j = int(np.argmax(dots))
        worst = max(worst, math.degrees(math.acos(min(1.0, float(dots[j])))))
        ok &= abs(b.dims[j] - a.dims[i]) <= 0.05 * a.dims[i]
    return ok, worst


@pytest.mark.parametrize("name", list(KNOWN))
def test_known_primitives_are_recovered(fitted: dict, name: str) -> None:
    _, truth, model = fitted[name]
    got = [shape_from_primitive(p) for p in model.primitives]
    assert sorted(s.type for s in got) == sorted(s.type for s in truth), model.to_yaml()
    for t in truth:
        g = min(
            (s for s in got if s.type == t.type),
            key=lambda s: np.linalg.norm(s.position - t.position),
        )
        assert np.linalg.norm(g.position - t.position) <= 0.005, (name, t.type, g.position)
        if t.type == "box":
            ok, angle = _box_axes_match(t, g)
            assert ok, (name, t.dims, g.dims)
            assert angle <= 5.0
        else:
            assert np.allclose(g.dims, t.dims, rtol=0.05), (name, t.dims, g.dims)
            cos = float(g.axis @ t.axis)
            if t.type == "cylinder":
                cos = abs(cos)  # a cylinder's axis has no direction
            assert math.degrees(math.acos(min(1.0, cos))) <= 5.0, (name, g.axis, t.axis)


@pytest.mark.parametrize("name", list(KNOWN))
def test_scores_are_in_range_and_high_for_exact_models(fitted: dict, name: str) -> None:
    mesh, truth, model = fitted[name]
    for f in model.fits:
        for v in (f.fit, f.iou, f.surface_fraction, f.area):
            assert 0.0 <= v <= 1.0
    s = model.score
    assert 0.0 <= s.iou <= 1.0 and 0.0 <= s.surface_fraction <= 1.0
    assert s.closed_mesh
    assert s.surface_fraction >= 0.97
    exact = name != "capsule"  # a cylinder over a capsule leaves its rounded ends' corners
    assert s.iou >= (0.95 if exact else 0.80)
    # The true primitives score as well as the fitted ones.
    true_score, _ = score_primitives(mesh, [t.to_primitive() for t in truth], distance=s.distance)
    assert true_score.iou >= (0.97 if exact else 0.80)
    assert abs(true_score.iou - s.iou) <= 0.05


def test_fit_is_deterministic() -> None:
    mesh, _ = cone_with_handle()
    a, b = fit_primitives(mesh, seed=3), fit_primitives(mesh, seed=3)
    assert a.primitives == b.primitives
    assert a.score == b.score
    assert a.to_yaml() == b.to_yaml()


def test_yaml_section_loads_back_as_a_scene(fitted: dict, tmp_path: Path) -> None:
    mesh, _, model = fitted["box on a cylinder"]
    doc = yaml.safe_load(model.to_yaml())
    assert list(doc) == ["object"] and list(doc["object"]) == ["primitives"]
    mesh.export(tmp_path / "part.stl")
    doc["object"].update({"mesh": "part.stl", "material": "plastic", "mass": 0.3})
    scene = scene_from_dict(doc, source="test", base_dir=tmp_path)
    assert same(scene.object.primitives, model.primitives)
    # The whole-scene form (with a mesh path) loads too and says the same.
    full = yaml.safe_load(model.to_yaml(mesh="part.stl", material="wood", name="part"))
    scene2 = scene_from_dict(full, source="test", base_dir=tmp_path)
    assert same(scene2.object.primitives, model.primitives)
    assert scene2.object.material == "wood" and scene2.object.name == "part"


def test_scene_from_mesh_builds_a_plannable_scene(tmp_path: Path) -> None:
    mesh, _ = box_on_cylinder()
    path = tmp_path / "thing.obj"
    mesh.export(path)
    scene, model = scene_from_mesh(path, material="wood")
    assert same(scene.object.primitives, model.primitives)
    assert scene.object.material == "wood"
    assert scene.object.mass == pytest.approx(mesh.volume * 1000.0, rel=1e-6)


def test_tolerance_trades_primitives_for_fit() -> None:
    mesh = example_object("phone").mesh  # a bar and two cups: three boxes, or one
    tight = fit_primitives(mesh, tolerance=0.0)
    loose = fit_primitives(mesh, tolerance=0.2)
    assert len(tight.fits) == 3 and len(loose.fits) == 1
    assert tight.score.iou > loose.score.iou
    w_tight = sum(f.area * f.fit for f in tight.fits)
    w_loose = sum(f.area * f.fit for f in loose.fits)
    assert w_tight > w_loose


def test_minor_thin_parts_are_dropped() -> None:
    # A plate with a thin fin: the fin is minor and too thin to grasp, so it is left out.
    plate = trimesh.creation.box((0.20, 0.12, 0.03))
    fin = trimesh.creation.box((0.04, 0.004, 0.03))
    fin.apply_translation([0.0, 0.0, 0.03])
    model = fit_primitives(trimesh.util.concatenate([plate, fin]))
    assert [p.type for p in model.primitives] == ["box"]
    assert len(model.dropped) == 1 and "thin" in model.dropped[0].dropped
    assert "left out" in model.to_yaml()
    assert np.allclose(sorted(model.primitives[0].dims), [0.03, 0.12, 0.20], rtol=0.02)


def test_bad_arguments_are_refused() -> None:
    mesh, _ = capsule()
    with pytest.raises(ValueError, match="tolerance"):
        fit_primitives(mesh, tolerance=-1.0)
    with pytest.raises(ValueError, match="backend"):
        fit_primitives(mesh, backend="nope")


def test_containment_closed_open_and_overlapping() -> None:
    rng = np.random.default_rng(0)
    pts = rng.uniform(-0.1, 0.1, (20000, 3))
    sphere = trimesh.creation.icosphere(4, 0.08)
    inside = contains(sphere, pts)
    assert np.mean(inside == (np.linalg.norm(pts, axis=1) < 0.08)) > 0.995
    # Two overlapping closed boxes, concatenated: the union (winding 2 in the overlap).
    a = trimesh.creation.box((0.1, 0.1, 0.1))
    b = trimesh.creation.box((0.1, 0.1, 0.1))
    b.apply_translation([0.05, 0.0, 0.0])
    union = contains(trimesh.util.concatenate([a, b]), pts)
    truth = (
        (np.abs(pts[:, 1]) < 0.05)
        & (np.abs(pts[:, 2]) < 0.05)
        & (pts[:, 0] > -0.05)
        & (pts[:, 0] < 0.1)
    )
    assert np.mean(union == truth) > 0.999
    # An open mesh (one triangle missing): the six-ray vote still gets nearly all right.
    holed = trimesh.Trimesh(sphere.vertices, sphere.faces[1:], process=False)
    assert np.mean(contains(holed, pts) == inside) > 0.99


def test_primitive_geometry_is_exact() -> None:
    rng = np.random.default_rng(1)
    for s in (
        Shape("box", (0.1, 0.2, 0.3), np.eye(3), np.zeros(3)),
        Shape("cylinder", (0.05, 0.2), np.eye(3), np.zeros(3)),
        Shape("cone", (0.05, 0.2), np.eye(3), np.zeros(3)),
        Shape("sphere", (0.07,), np.eye(3), np.zeros(3)),
    ):
        surface = s.sample_surface(500, rng)
        assert np.abs(s.sdf(surface)).max() < 1e-9
        e = s.extents()
        pts = rng.uniform(-0.6 * e, 0.6 * e, (100_000, 3))
        vol = (s.sdf(pts) < 0).mean() * np.prod(1.2 * e)
        assert vol == pytest.approx(s.volume(), rel=0.03)
    centre, r = min_circle(np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [1.0, -1.0]]))
    assert r == pytest.approx(1.0) and np.allclose(centre, [1.0, 0.0])
    cube = trimesh.creation.box((0.1, 0.06, 0.03))
    kinds = {
        k
        for k, _ in candidates(
            cube.vertices, cube.triangles_center, cube.face_normals, cube.area_faces
        )
    }
    assert {"box", "sphere"} <= kinds


def test_to_primitive_round_trips() -> None:
    p = Primitive("cylinder", (0.02, 0.1), (0.01, 0.02, 0.03), (0.7071068, 0.0, 0.7071068, 0.0))
    q = shape_from_primitive(p).to_primitive()
    assert q.type == p.type and np.allclose(q.wxyz, p.wxyz, atol=1e-7)
    assert np.allclose(q.position, p.position)
