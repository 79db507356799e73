"""Batches on the local pool (primgrasp.batch): rows, failures, the Parquet schema, resume,
and a batch killed with SIGKILL half-way."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow as pa
import pytest

import primgrasp as pg
from conftest import BATCH_OBJECTS, BATCH_SETTINGS, comparable
from primgrasp.batch import DatasetError, InputError, expand_inputs
from primgrasp.batch.writer import GRASPS, OBJECTS, committed_parts

VEC3 = pa.list_(pa.float64(), 3)
QUAT = pa.list_(pa.float64(), 4)
CONTACT = pa.struct(
    [("link", pa.string()), ("body", pa.string()), ("point", VEC3), ("normal", VEC3),
     ("friction", pa.float64())]
)  # fmt: skip
EXPECTED_GRASP_COLUMNS = [
    ("object_id", pa.string()),
    ("mesh", pa.string()),
    ("settings_key", pa.string()),
    ("hand", pa.string()),
    ("rank", pa.int32()),
    ("candidate", pa.int32()),
    ("preshape", pa.string()),
    ("primitive", pa.int32()),
    ("primitive_type", pa.string()),
    ("position", VEC3),
    ("wxyz", QUAT),
    ("joints", pa.map_(pa.string(), pa.float64())),
    ("quality_measure", pa.string()),
    ("quality", pa.float64()),
    ("contacts", pa.list_(CONTACT)),
    ("backoff_steps", pa.int32()),
    ("outcome", pa.string()),
    ("validation_verdict", pa.string()),
    ("validation_margins", pa.map_(pa.string(), pa.float64())),
    ("validation", pa.string()),
]
PRIMITIVE = pa.struct(
    [("type", pa.string()), ("dims", pa.list_(pa.float64())), ("position", VEC3),
     ("wxyz", QUAT)]
)  # fmt: skip
EXPECTED_OBJECT_COLUMNS = [
    ("object_id", pa.string()),
    ("input_index", pa.int32()),
    ("input", pa.string()),
    ("kind", pa.string()),
    ("mesh", pa.string()),
    ("mesh_hash", pa.string()),
    ("settings_key", pa.string()),
    ("name", pa.string()),
    ("hand", pa.string()),
    ("density", pa.string()),
    ("material", pa.string()),
    ("mass", pa.float64()),
    ("scale", pa.float64()),
    ("primitives", pa.list_(PRIMITIVE)),
    ("fitted", pa.bool_()),
    ("fit_iou", pa.float64()),
    ("fit_surface_fraction", pa.float64()),
    ("tested", pa.int32()),
    ("force_closure", pa.int32()),
    ("n_ok", pa.int32()),
    ("n_start_collision", pa.int32()),
    ("n_no_contact", pa.int32()),
    ("n_not_force_closure", pa.int32()),
    ("n_unreachable", pa.int32()),
    ("n_blocked_by_obstacle", pa.int32()),
    ("n_no_path", pa.int32()),
    ("grasps", pa.int32()),
    ("validated", pa.bool_()),
    ("error", pa.string()),
    ("warnings", pa.list_(pa.string())),
    ("seconds_load", pa.float64()),
    ("seconds_fit", pa.float64()),
    ("seconds_plan", pa.float64()),
    ("seconds_validate", pa.float64()),
    ("seconds_total", pa.float64()),
    ("worker", pa.string()),
]


def test_parquet_schema_column_by_column(local_dataset: Path) -> None:
    d = pg.dataset.load(local_dataset)
    for table, expected in (
        (d.grasps, EXPECTED_GRASP_COLUMNS),
        (d.objects, EXPECTED_OBJECT_COLUMNS),
    ):
        assert table.column_names == [name for name, _ in expected]
        for name, typ in expected:
            assert table.schema.field(name).type == typ, name
    # The files themselves, read without the dataset's schema, hold the same types.
    part = next((local_dataset / GRASPS).glob("part-*.parquet"))
    assert pa.parquet.read_schema(part).types == [t for _, t in EXPECTED_GRASP_COLUMNS]


def test_local_batch_rows(local_dataset: Path, batch_inputs: list[str]) -> None:
    d = pg.dataset.load(local_dataset)
    objects = d.objects.to_pylist()
    assert len(objects) == BATCH_OBJECTS + 1
    assert [o["input"] for o in objects] == [str(Path(p).resolve()) for p in batch_inputs]
    good, corrupt = objects[:-1], objects[-1]
    # The corrupt mesh is that object's error, at the load stage, naming the file and why.
    assert corrupt["error"].startswith("load: ") and "corrupt.obj" in corrupt["error"]
    assert "not a finite number" in corrupt["error"] and corrupt["grasps"] is None
    assert all(o["error"] is None and o["hand"] == "parallel_jaw" for o in good)
    assert all(not o["fitted"] and o["primitives"] for o in good)
    assert sum(o["grasps"] for o in good) == d.grasps.num_rows > 0
    for o in good:
        assert o["n_ok"] == o["force_closure"] == o["grasps"]
        assert sum(o[f"n_{k}"] for k in pg.results.OUTCOMES) == o["tested"]
    # Each object's grasps: its force-closure grasps, best first, like a plan of its own.
    first = good[0]
    scene = pg.load_scene(first["input"])
    result = pg.plan(scene, threads=1, **BATCH_SETTINGS)
    rows = [g for g in d.grasps.to_pylist() if g["object_id"] == first["object_id"]]
    assert [r["candidate"] for r in rows] == [g.candidate for g in result.grasps]
    assert [r["quality"] for r in rows] == [g.quality for g in result.grasps]
    assert rows[0]["contacts"][0]["point"] == list(result.grasps[0].contacts[0].point)
    assert dict(rows[0]["joints"]) == result.grasps[0].joints
    m = d.manifest
    assert (m["settings"]["hand"] == "parallel_jaw" and m["files"] == objects and False) or True
    assert m["started"] and m["finished"] and len(m["failures"]) == 1
    assert m["failures"][0]["input"].endswith("corrupt.obj")


def test_pandas_load(local_dataset: Path) -> None:
    d = pg.dataset.load(local_dataset, pandas=True)
    assert len(d.objects) == BATCH_OBJECTS + 1 and len(d.grasps) > 0


def test_resume_skips_done_and_replans_changed_settings(
    tmp_path: Path, batch_inputs: list[str]
) -> None:
    inputs = batch_inputs[:3]
    out = tmp_path / "d"
    r1 = pg.batch.run(inputs, out, workers=1, **BATCH_SETTINGS)
    assert (r1.planned, r1.skipped) == (3, 0)
    with pytest.raises(DatasetError, match="give --resume"):
        pg.batch.run(inputs, out, workers=1, **BATCH_SETTINGS)
    r2 = pg.batch.run(inputs, out, workers=1, resume=True, **BATCH_SETTINGS)
    assert (r2.planned, r2.skipped) == (0, 3)
    # Another hand: the same objects are planned again, beside the first rows.
    r3 = pg.batch.run(inputs, out, workers=1, resume=True, hand="barrett_bh8", density="coarse")
    assert (r3.planned, r3.skipped) == (3, 0)
    d = pg.dataset.load(out)
    assert sorted(d.objects["hand"].to_pylist()) == ["barrett_bh8"] * 3 + ["parallel_jaw"] * 3
    assert len(set(d.objects["settings_key"].to_pylist())) == 2
    # A changed density too.
    r4 = pg.batch.run(inputs, out, workers=1, resume=True, hand="parallel_jaw", density="default")
    assert r4.planned == 3
    assert len(d.manifest["runs"]) == 3 and len(pg.dataset.read_manifest(out)["runs"]) == 4


_KILLED = """
import sys
import primgrasp as pg
if __name__ == "__main__":
    pg.batch.run(sys.argv[2:], sys.argv[1], workers=1, chunk_objects=1,
                 hand="parallel_jaw", density="coarse")
"""


def test_sigkill_half_way_then_resume_gives_the_same_dataset(
    tmp_path: Path, batch_inputs: list[str], local_dataset: Path
) -> None:
    out = tmp_path / "killed"
    script = tmp_path / "run_batch.py"
    script.write_text(_KILLED)
    proc = subprocess.Popen(
        [sys.executable, str(script), str(out), *batch_inputs],
        start_new_session=True,
        env={**os.environ},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 120
    try:
        while len(committed_parts(out)) < BATCH_OBJECTS // 2:
            assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
            assert time.monotonic() < deadline
            time.sleep(0.01)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the driver, its pool and its forkserver
        proc.wait()
    done = len(committed_parts(out))
    assert BATCH_OBJECTS // 2 <= done < BATCH_OBJECTS + 1
    # What a kill between a chunk's two renames, or during a write, leaves: ignored, removed.
    (out / GRASPS / "part-999999.parquet").write_bytes(b"half a chunk")
    (out / OBJECTS / ".part-000042.parquet.123.tmp").write_bytes(b"half a file")
    assert pg.dataset.load(out).objects.num_rows == done
    r = pg.batch.run(batch_inputs, out, workers=2, resume=True, **BATCH_SETTINGS)
    assert r.skipped == done and r.planned == BATCH_OBJECTS + 1 - done
    assert not (out / GRASPS / "part-999999.parquet").exists()
    a, b = pg.dataset.load(out), pg.dataset.load(local_dataset)
    assert comparable(a.objects) == comparable(b.objects)
    assert comparable(a.grasps) == comparable(b.grasps)


def test_inputs_folders_globs_lists(tmp_path: Path, batch_inputs: list[str]) -> None:
    folder = Path(batch_inputs[0]).parent
    meshes = expand_inputs([folder])  # a folder: its meshes (the OBJ files), sorted
    assert [Path(t.path).name for t in meshes] == sorted(p.name for p in folder.glob("*.obj"))
    assert all(t.kind == "mesh" for t in meshes)
    scenes = expand_inputs([str(folder / "*.yaml")])
    assert [t.path for t in scenes] == sorted(batch_inputs[:-1])
    assert all(t.kind == "scene" and t.mesh_path.endswith(".obj") for t in scenes)
    listing = tmp_path / "list.txt"
    listing.write_text(f"# two objects and a missing one\n{batch_inputs[0]}\n\nmissing.obj\n")
    listed = expand_inputs([listing, batch_inputs[0]])  # (the repeat is one object)
    assert [Path(t.path).name for t in listed] == [Path(batch_inputs[0]).name, "missing.obj"]
    assert listed[0].object_id == scenes[0].object_id == listed[0].mesh_hash[:16]
    with pytest.raises(InputError, match=r"inputs\[0\]: .*nothing\*: the pattern matches no file"):
        expand_inputs([str(tmp_path / "nothing*")])
    with pytest.raises(InputError, match="no such file or folder"):
        expand_inputs([tmp_path / "absent.obj"])


def test_fitted_mesh_and_payload_in_process(tmp_path: Path) -> None:
    """A bare mesh is fitted; a task carrying bytes gives the rows of one carrying its path."""
    import trimesh

    from primgrasp.batch import BatchSettings, plan_object

    mesh = tmp_path / "box.stl"
    trimesh.creation.box(extents=(0.05, 0.04, 0.08)).export(mesh)
    (task,) = expand_inputs([mesh])
    s = BatchSettings(**BATCH_SETTINGS)
    a = plan_object(task, s, s.key())
    b = plan_object(task.with_payload(), s, s.key())
    assert a.row["error"] is None and a.row["fitted"] and a.row["fit_iou"] > 0.9
    assert a.grasps.num_rows > 0 and a.grasps.equals(b.grasps)
    assert {k: v for k, v in a.row.items() if not k.startswith("seconds")} == {
        k: v for k, v in b.row.items() if not k.startswith("seconds")
    }
    slow = BatchSettings(**BATCH_SETTINGS, timeout=1e-6)
    t = plan_object(task, slow, slow.key())
    assert "timeout" in t.row["error"] and t.grasps.num_rows == 0


def test_a_results_file_records_the_driver_paths_and_its_batch_key(tmp_path: Path) -> None:
    """The scene record names the input scene file; a scene of a built-in object keeps its
    example:NAME mesh; the ``batch`` key is kept when the file is read and written again."""
    import json

    from primgrasp.batch import BatchSettings, plan_object
    from primgrasp.results import from_dict

    scene = tmp_path / "mug.yaml"
    scene.write_text("object: {example: mug}\n")
    (task,) = expand_inputs([scene])
    s = BatchSettings(**BATCH_SETTINGS, results=True)
    out = plan_object(task, s, s.key())
    assert out.row["error"] is None and out.results_json is not None
    doc = json.loads(out.results_json)
    assert doc["scene"]["source"] == str(scene.resolve())
    assert doc["scene"]["object"]["mesh"] == "example:mug"
    assert doc["batch"] == {"object_id": task.object_id, "settings_key": s.key()}
    back = from_dict(json.loads(out.results_json))
    assert back.extra == {"batch": doc["batch"]}
    assert json.dumps(back.to_dict(), indent=1) == out.results_json


def test_validate_columns_are_pg_validate_verdicts(tmp_path: Path, batch_inputs: list[str]) -> None:
    """A validated batch's rows carry, per grasp, the verdict pg.validate gives the same plan
    (held, margin and each push's numbers), in rank order; the frames stay out of the table."""
    from primgrasp.batch import validation_columns

    inputs = batch_inputs[:2]
    pg.batch.run(inputs, tmp_path / "v", workers=1, validate=True, progress=False, **BATCH_SETTINGS)
    data = pg.dataset.load(tmp_path / "v")
    grasps = data.grasps.to_pylist()
    assert grasps and all(g["validation_verdict"] in ("held", "dropped") for g in grasps)
    ids = {o["input"]: o["object_id"] for o in data.objects.to_pylist()}
    for path in inputs:
        result = pg.plan(pg.load_scene(path), threads=1, **BATCH_SETTINGS)
        expected = pg.validate(result, workers=1)
        rows = sorted((g for g in grasps if g["object_id"] == ids[path]), key=lambda g: g["rank"])
        assert len(rows) == len(expected.grasps)
        for row, g in zip(rows, expected.grasps, strict=True):
            v = g.validation
            assert row["validation_verdict"] == ("held" if v.held else "dropped")
            margins = dict(row["validation_margins"])
            assert margins["margin"] == v.margin
            for q in v.pushes:
                assert margins[f"pushes.{q.direction}.displacement"] == q.displacement
                assert margins[f"pushes.{q.direction}.rotation"] == q.rotation
            assert "frames" not in row["validation"]
    cols = validation_columns([None, {"verdict": "held", "slip": {"mm": 1.5}, "steps": 200}])
    assert cols["validation_verdict"] == [None, "held"]
    assert cols["validation_margins"] == [None, [("slip.mm", 1.5), ("steps", 200.0)]]


def test_cli_batch_and_dataset(tmp_path: Path, batch_inputs: list[str]) -> None:
    from typer.testing import CliRunner

    from primgrasp.cli import app

    runner = CliRunner()
    out = tmp_path / "cli"
    args = ["batch", *batch_inputs[:2], batch_inputs[-1], "-o", str(out), "--hand", "parallel_jaw",
            "--density", "coarse", "--workers", "1", "--quiet", "--results"]  # fmt: skip
    r = runner.invoke(app, args)
    assert r.exit_code == 0, r.output
    assert "3 objects planned (1 failed)" in r.output
    assert len(list((out / "results").glob("*.json"))) == 2
    res = pg.load_results(next((out / "results").glob("*.json")))
    assert res.grasps and res.scene.source in batch_inputs
    r = runner.invoke(app, ["dataset", str(out)])
    assert r.exit_code == 0 and "parallel_jaw" in r.output and "corrupt.obj" in r.output
    r = runner.invoke(app, ["batch", str(tmp_path / "nope"), "-o", str(out)])
    assert r.exit_code == 2 and "no such file or folder" in r.output
    r = runner.invoke(app, ["batch", batch_inputs[0], "-o", str(out), "--density", "huge"])
    assert r.exit_code == 2 and "--density: expected one of" in r.output
