"""Scene files: the schema, and errors that name the file, the field and what was expected."""

from __future__ import annotations

from pathlib import Path

import pytest
import trimesh
import yaml

import primgrasp as pg


def write(tmp_path: Path, doc: object, mesh: bool = True) -> Path:
    if mesh:
        trimesh.creation.cylinder(radius=0.03, height=0.12, sections=48).export(
            tmp_path / "can.stl"
        )
    p = tmp_path / "scene.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def can_doc(**prim: object) -> dict:
    p = {"type": "cylinder", "radius": 0.03, "height": 0.12}
    p.update(prim)
    return {"object": {"mesh": "can.stl", "material": "metal", "mass": 0.35, "primitives": [p]}}


def test_a_valid_scene_loads_with_mesh_relative_to_the_file(tmp_path: Path) -> None:
    s = pg.load_scene(write(tmp_path, can_doc()))
    assert s.object.material == "metal"
    assert s.object.mass == 0.35
    assert s.object.cog_source == "volume"
    assert s.object.primitives[0].dims == (0.03, 0.12)
    assert abs(s.object.cog[2]) < 1e-9


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"radius": -0.01}, r"object\.primitives\[0\]\.radius: must be > 0, got -0\.01"),
        ({"type": "torus"}, r"object\.primitives\[0\]\.type: expected one of box, sphere"),
        ({"pose": {"wxyz": [1, 1, 0, 0]}}, r"object\.primitives\[0\]\.pose\.wxyz: must be a unit"),
        ({"sampling": {"planes": 2}}, r"object\.primitives\[0\]\.sampling\.planes: must be odd"),
        ({"sampling": {"rotations": 3}}, r"sampling\.rotations: must not be a multiple of 3"),
        ({"sampling": {"flips": 3}}, r"sampling\.flips: must be 1 or 2"),
        ({"colour": "red"}, r"object\.primitives\[0\]\.colour: unknown field"),
    ],
)
def test_bad_primitives_name_the_field(tmp_path: Path, change: dict, message: str) -> None:
    path = write(tmp_path, can_doc(**change))
    with pytest.raises(pg.SceneError, match=message) as e:
        pg.load_scene(path)
    assert str(e.value).startswith(str(path))


def test_missing_mesh_names_the_file(tmp_path: Path) -> None:
    doc = can_doc()
    doc["object"]["mesh"] = "nope.obj"
    with pytest.raises(pg.SceneError, match=r"nope\.obj: mesh file not found"):
        pg.load_scene(write(tmp_path, doc, mesh=False))


def test_unreadable_mesh_names_the_file_and_reason(tmp_path: Path) -> None:
    (tmp_path / "bad.obj").write_text("this is not an obj file\n")
    doc = can_doc()
    doc["object"]["mesh"] = "bad.obj"
    with pytest.raises(pg.SceneError, match=r"bad\.obj: cannot load mesh"):
        pg.load_scene(write(tmp_path, doc, mesh=False))


def test_invalid_yaml_gives_the_line(tmp_path: Path) -> None:
    p = tmp_path / "scene.yaml"
    p.write_text("object:\n  mesh: [unclosed\n")
    with pytest.raises(pg.SceneError, match=r"scene\.yaml: line \d+, column \d+: not valid YAML"):
        pg.load_scene(p)


def test_open_mesh_without_mass_is_an_error_and_its_cog_falls_back_to_the_surface(
    tmp_path: Path,
) -> None:
    m = trimesh.creation.cylinder(radius=0.03, height=0.12, sections=32)
    keep = m.face_normals[:, 2] > -0.5  # drop the bottom cap: an open cup
    m.update_faces(keep)
    m.export(tmp_path / "cup.stl")
    doc = can_doc()
    doc["object"]["mesh"] = "cup.stl"
    del doc["object"]["mass"]
    with pytest.raises(pg.SceneError, match=r"object\.mass: required: the mesh is not watertight"):
        pg.load_scene(write(tmp_path, doc, mesh=False))
    doc["object"]["mass"] = 0.1
    s = pg.load_scene(write(tmp_path, doc, mesh=False))
    assert s.object.cog_source == "surface"
    assert s.object.cog[2] > 0  # the open bottom shifts the surface centroid up


def test_scale_converts_millimetre_meshes(tmp_path: Path) -> None:
    trimesh.creation.box(extents=(60, 50, 200)).export(tmp_path / "mm.stl")
    doc = {
        "object": {
            "mesh": "mm.stl",
            "scale": 0.001,
            "material": "plastic",
            "primitives": [{"type": "box", "size": [0.06, 0.05, 0.2]}],
        }
    }
    s = pg.load_scene(write(tmp_path, doc, mesh=False))
    assert s.object.mesh.extents == pytest.approx([0.06, 0.05, 0.2])
    assert s.object.mass == pytest.approx(0.06 * 0.05 * 0.2 * 1000)


def test_unknown_hand_link_lists_the_links(tmp_path: Path) -> None:
    doc = can_doc()
    doc["hand"] = {"materials": {"finger4.distal": "rubber"}}
    with pytest.raises(
        pg.SceneError, match=r"hand\.materials\.finger4\.distal: unknown link; expected one of palm"
    ):
        pg.load_scene(write(tmp_path, doc))
