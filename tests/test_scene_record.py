"""The scene record of a results file (primgrasp.scene_record): typed and frozen, written
exactly as the untyped dict was, read back with errors that name the field, and lossless for
what it does not know."""

from __future__ import annotations

import copy
import dataclasses
import json
from pathlib import Path
from typing import Any

import pytest

import primgrasp as pg
from primgrasp.api import record_scene
from primgrasp.primitive import Primitive
from primgrasp.results import PlanResult, ResultsError, load_results
from primgrasp.scene_record import (
    ArmRecord,
    HandRecord,
    LinkRecord,
    ObjectRecord,
    ObstacleRecord,
    PlannerRecord,
    Pose,
    SceneRecord,
    WorkcellRecord,
)

# The scene sections of results files written before the record was typed (coarse plans).
DATA = Path(__file__).parent / "data" / "scene_records"


@pytest.fixture(scope="module", params=["mug", "mug-workcell"])
def planned(request: pytest.FixtureRequest) -> tuple[str, PlanResult]:
    name = request.param
    return name, pg.plan(pg.example_scene(name), threads=1, density="coarse")


def _written_before(name: str) -> dict[str, Any]:
    doc = json.loads((DATA / f"{name}.json").read_text())
    doc["planner"]["primgrasp_version"] = pg.__version__  # (the one thing allowed to move)
    return doc


def test_the_record_is_written_as_the_untyped_scene_was(planned: tuple[str, PlanResult]) -> None:
    name, r = planned
    want = json.dumps(_written_before(name), indent=1)
    assert json.dumps(r.scene.to_dict(), indent=1) == want  # keys in the same order too
    assert json.dumps(r.to_dict()["scene"], indent=1) == want


def test_a_results_file_round_trips_byte_for_byte(
    planned: tuple[str, PlanResult], tmp_path: Path
) -> None:
    _, r = planned
    first, second = tmp_path / "first.json", tmp_path / "second.json"
    r.save(first)
    back = load_results(first)
    assert back.scene == r.scene
    back.save(second)
    assert second.read_bytes() == first.read_bytes()


def test_the_record_is_typed_and_frozen(planned: tuple[str, PlanResult]) -> None:
    name, r = planned
    s = r.scene
    assert s.source == f"example:{name}"
    o = s.object
    assert isinstance(o, ObjectRecord) and o.name == "mug" and o.mesh == "example:mug"
    assert o.scale == 1.0 and o.mass == pytest.approx(0.2) and len(o.cog or ()) == 3
    assert o.primitives and all(isinstance(p, Primitive) for p in o.primitives)
    assert [p.type for p in o.primitives] == ["cylinder", "box"]  # body, handle
    h = s.hand
    assert h is not None and h.name == "barrett_bh8" and h.source == "builtin:barrett_bh8"
    assert h.links and all(isinstance(k, LinkRecord) for k in h.links)
    assert h.dofs and "spread" in h.dofs and h.joint_types and h.joint_frames
    p = s.planner
    assert isinstance(p, PlannerRecord) and (p.density, p.friction_edges) == ("coarse", 8)
    assert p.torque_scale and p.torque_scale > 0 and s.quality == s.measure == "epsilon_l1"
    assert isinstance(s.workcell, WorkcellRecord)
    if name == "mug-workcell":
        assert isinstance(s.arm, ArmRecord) and s.arm.name == "puma560" and s.arm.home
        assert len(s.workcell.obstacles) == 3
        assert all(isinstance(ob, ObstacleRecord) and ob.faces for ob in s.workcell.obstacles)
    else:
        assert s.arm is None and s.workcell.obstacles == () and s.workcell.object_pose == Pose()
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.source = "elsewhere"  # type: ignore[misc]
    moved = dataclasses.replace(s, object=dataclasses.replace(o, mesh="/data/mug.obj"))
    assert moved.to_dict()["object"]["mesh"] == "/data/mug.obj" and s.object.mesh == "example:mug"


def test_unknown_keys_are_kept_and_written_after_the_known(
    planned: tuple[str, PlanResult],
) -> None:
    _, r = planned
    doc = r.scene.to_dict()
    doc["later"] = {"a": 1}
    doc["object"]["texture"] = "mug.png"
    doc["hand"]["links"][0]["colour"] = [1, 2, 3]
    doc["hand"]["grip"] = "firm"
    doc["workcell"]["lighting"] = "dim"
    doc["planner"]["seed"] = 7
    if doc["workcell"]["arm"] is not None:
        doc["workcell"]["obstacles"][0]["color"] = [200, 10, 10]
        doc["workcell"]["arm"]["payload"] = 0.5
    rec = SceneRecord.from_dict(doc)
    assert rec.extra == {"later": {"a": 1}} and rec.object.extra == {"texture": "mug.png"}
    assert rec.hand is not None and rec.hand.extra == {"grip": "firm"}
    assert rec.planner is not None and rec.planner.extra == {"seed": 7}
    assert json.dumps(rec.to_dict()) == json.dumps(doc)


def test_numbers_are_written_back_as_they_were_read() -> None:
    pose = {"position": [0, 0, 1], "wxyz": [1, 0, 0, 0]}
    doc = {
        "source": "box.yaml",
        "object": {
            "name": "box",
            "mesh": "box.obj",
            "scale": 2,
            "mass": 1,
            "cog": [0, 0, 1],
            "primitives": [
                {
                    "type": "box",
                    "size": [1, 2, 3],
                    "pose": pose,
                    "sampling": {"planes": 3, "divisions": 4, "rotations": 2, "flips": 1},
                }
            ],
        },
        "friction": [["rubber", "wood", 1]],
        "workcell": {
            "object_pose": pose,
            "obstacles": [
                {
                    "name": "t",
                    "kind": "table",
                    "material": "wood",
                    "pose": pose,
                    "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                    "faces": [[0, 1, 2]],
                }
            ],
            "arm": {"name": "puma560", "base": pose, "home": [0, 0, 0, 0, 0, 0]},
        },
    }
    assert json.dumps(SceneRecord.from_dict(copy.deepcopy(doc)).to_dict()) == json.dumps(doc)


def test_older_records_read_with_what_they_have() -> None:
    old = {"source": "old.yaml", "object": {"name": "mug", "mesh": "example:mug"}}
    rec = SceneRecord.from_dict({**old, "hand": "barrett_bh8", "friction": []})
    assert rec.hand == HandRecord(name="barrett_bh8")  # the oldest files name the hand only
    assert rec.planner is None and rec.workcell is None and rec.measure == "epsilon_l1"
    assert rec.to_dict() == {**old, "hand": {"name": "barrett_bh8"}, "friction": []}
    assert SceneRecord.from_dict({}).to_dict() == {"object": {}}
    # a scene recorded without the planner's settings writes neither quality nor planner
    plain = record_scene(pg.example_scene("mug")).to_dict()
    assert "quality" not in plain and "planner" not in plain and plain["workcell"]["arm"] is None


@pytest.fixture(scope="module")
def workcell_doc() -> dict[str, Any]:
    return pg.plan(pg.example_scene("mug-workcell"), threads=1, density="coarse").to_dict()


def _set(doc: dict[str, Any], path: str, value: object) -> dict[str, Any]:
    d = copy.deepcopy(doc)
    *head, last = path.split(".")
    node: Any = d
    for k in head:
        node = node[int(k)] if isinstance(node, list) else node[k]
    node[int(last) if isinstance(node, list) else last] = value
    return d


@pytest.mark.parametrize(
    ("path", "value", "needle"),
    [
        ("object.mass", "heavy", "scene.object.mass: expected a number, got 'heavy'"),
        (
            "object.primitives.0.radius",
            -1,
            "scene.object.primitives[0].radius: expected a number > 0",
        ),
        (
            "object.primitives.0.type",
            "torus",
            "scene.object.primitives[0].type: expected one of box",
        ),
        ("object.primitives.0.size", [1, 2, 3], "scene.object.primitives[0].size: unknown key"),
        ("hand.links.0.name", 3, "scene.hand.links[0].name: expected a string, got 3"),
        ("hand.joint_types", [], "scene.hand.joint_types: expected an object, got a list"),
        ("friction", [["a", "b"]], "scene.friction[0]: expected [material, material, friction"),
        (
            "workcell.obstacles.0.faces.0",
            [0, 1, 99],
            "scene.workcell.obstacles[0].faces[0]: expected vertex indices 0..7, got 99",
        ),
        ("workcell.obstacles.0.pose", None, "scene.workcell.obstacles[0].pose: expected an object"),
        ("workcell.arm.home.2", "x", "scene.workcell.arm.home[2]: expected a number, got 'x'"),
        ("workcell.arm.base.wxyz", [0, 0, 0, 0], "scene.workcell.arm.base.wxyz: expected a unit"),
        ("planner.torque_scale", 0, "scene.planner.torque_scale: expected a number > 0, got 0"),
        ("planner.conventions", "mine", "scene.planner.conventions: expected one of paper"),
    ],
)
def test_a_bad_field_is_one_error_line_naming_it(
    workcell_doc: dict[str, Any], tmp_path: Path, path: str, value: object, needle: str
) -> None:
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(_set(workcell_doc, f"scene.{path}", value)))
    with pytest.raises(ResultsError) as e:
        load_results(p)
    line = str(e.value)
    assert line.startswith(f"{p}: ") and needle in line and "\n" not in line, line
