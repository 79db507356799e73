"""The CLI: the main job on a built-in example, the results file, and one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import trimesh
from typer.testing import CliRunner

from primgrasp.cli import app
from primgrasp.results import load_results
from primgrasp.scene import load_scene

runner = CliRunner()


def test_plan_example_writes_results_and_prints_table_1(tmp_path: Path) -> None:
    out = tmp_path / "results.json"
    r = runner.invoke(
        app, ["plan", "--example", "phone", "--threads", "1", "--out", str(out), "--quiet"]
    )
    assert r.exit_code == 0, r.output
    assert "found F-C grasps" in r.output
    doc = json.loads(out.read_text())
    assert doc["schema_version"] == 1
    assert doc["summary"]["tested"] == 52  # the paper's Table 1 for the phone
    assert doc["summary"]["force_closure"] == len(doc["grasps"]) > 0
    shown = runner.invoke(app, ["show", str(out)])
    assert shown.exit_code == 0 and "Top" in shown.output


def test_unknown_example_is_a_one_line_error() -> None:
    r = runner.invoke(app, ["plan", "--example", "teapot"])
    assert r.exit_code == 2
    assert "expected one of mug, phone, flask, airplane" in r.output


def test_bad_density_is_an_error() -> None:
    r = runner.invoke(app, ["plan", "--example", "mug", "--density", "ultra"])
    assert r.exit_code == 2
    assert "--density: expected one of coarse, default, fine" in r.output


def test_bad_quality_measure_is_an_error_listing_the_choices() -> None:
    r = runner.invoke(app, ["plan", "--example", "mug", "--quality", "epsilon"])
    assert r.exit_code == 2
    assert "--quality: expected one of epsilon_l1, epsilon_linf, volume" in r.output


def test_plan_ranks_by_the_chosen_quality_measure(tmp_path: Path) -> None:
    out = tmp_path / "r.json"
    args = ["plan", "--example", "mug", "--density", "coarse", "--quality", "epsilon_linf"]
    r = runner.invoke(app, [*args, "--quiet", "--top", "2", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "grasps by epsilon_linf" in r.output
    result = load_results(out)
    assert result.scene.quality == result.scene.measure == "epsilon_linf"
    q = [g.quality for g in result.grasps]
    assert q == sorted(q, reverse=True) and q[0] > 0


def test_bad_scene_file_names_the_field(tmp_path: Path) -> None:
    p = tmp_path / "s.yaml"
    p.write_text("object:\n  example: mug\n  mass: -1\n")
    r = runner.invoke(app, ["plan", str(p)])
    assert r.exit_code == 2
    assert "object.mass: must be > 0" in r.output


def test_an_error_is_printed_verbatim_brackets_and_all(tmp_path: Path) -> None:
    # Bracketed text is no markup in an error: printed whole, and "[/x]" is no closing tag.
    p = tmp_path / "s.yaml"
    p.write_text("object:\n  example: mug\nfriction:\n  - [glass]\n")
    r = runner.invoke(app, ["plan", str(p)])
    assert r.exit_code == 2
    assert "friction[0]: expected [material, material, mu], got" in r.output
    p.write_text("object:\n  example: mug\nhand:\n  urdf: nowhere/[/x]/h.urdf\n")
    r = runner.invoke(app, ["plan", str(p)])
    assert r.exit_code == 2 and "[/x]/h.urdf" in r.output, r.output


def test_candidates_lists_the_generated_starts() -> None:
    r = runner.invoke(app, ["candidates", "--example", "mug"])
    assert r.exit_code == 0
    assert "68 candidates" in r.output


def test_the_grasp_table_fits_80_columns_uncut(tmp_path: Path) -> None:
    out = tmp_path / "results.json"
    args = ["plan", "--example", "phone", "--threads", "1", "--out", str(out)]
    r = runner.invoke(app, args, env={"COLUMNS": "80"})
    assert r.exit_code == 0, r.output
    assert "position [m]" in r.output and "\u2026" not in r.output  # no "..." cut
    best = load_results(out).grasps[0]
    row = f"{best.quality:.4f}"
    assert row in r.output
    assert " ".join(f"{x:+.3f}" for x in best.position) in r.output
    assert max(len(line) for line in r.output.splitlines()) <= 80


def test_results_files_get_the_usual_mode(tmp_path: Path) -> None:
    import os

    out = tmp_path / "results.json"
    old = os.umask(0o022)
    try:
        r = runner.invoke(app, ["plan", "--example", "phone", "--threads", "1", "--out", str(out)])
    finally:
        os.umask(old)
    assert r.exit_code == 0, r.output
    assert out.stat().st_mode & 0o777 == 0o644


def test_show_refuses_what_is_not_a_results_file_in_one_line(tmp_path: Path) -> None:
    out = tmp_path / "results.json"
    assert runner.invoke(app, ["plan", "--example", "phone", "--out", str(out)]).exit_code == 0
    doc = json.loads(out.read_text())
    doc["grasps"][0]["candidate"] = 9999
    bad_index = tmp_path / "bad_index.json"
    bad_index.write_text(json.dumps(doc))
    doc = json.loads(out.read_text())
    doc["scene"] = "mug"
    bad_scene = tmp_path / "bad_scene.json"
    bad_scene.write_text(json.dumps(doc))
    binary = tmp_path / "binary.json"
    binary.write_bytes(bytes(range(256)))
    cases = {
        tmp_path: "is a directory",
        bad_index: "grasps[0].candidate: expected 0..",
        bad_scene: "scene: expected an object",
        binary: "not a results file (JSON text)",
    }
    for path, message in cases.items():
        r = runner.invoke(app, ["show", str(path)])
        assert r.exit_code == 2, (path, r.output)
        assert message in r.output, (path, r.output)
        assert "Traceback" not in r.output
    r = runner.invoke(app, ["show", str(out), "--top", "-1"])
    assert r.exit_code == 2 and "--top: must be >= 0, got -1" in r.output


def test_a_bad_viewer_port_is_refused_before_planning() -> None:
    r = runner.invoke(app, ["plan", "--example", "flask", "--view", "--port", "99999"])
    assert r.exit_code == 2
    assert "--port: expected 0 (any free port) to 65535, got 99999" in r.output
    assert "testing grasps" not in r.output and "F-C" not in r.output


def test_primitives_of_a_mesh_in_millimetres_write_a_scene_that_plans(tmp_path: Path) -> None:
    trimesh.creation.box(extents=(60, 50, 150)).export(tmp_path / "box_mm.stl")
    out = tmp_path / "scene.yaml"
    r = runner.invoke(
        app, ["primitives", str(tmp_path / "box_mm.stl"), "--scale", "0.001", "--out", str(out)]
    )
    assert r.exit_code == 0, r.output
    s = load_scene(out)  # the scale went into the file with the mesh
    assert s.object.mesh.extents.max() == pytest.approx(0.15)
    assert s.object.primitives[0].dims == pytest.approx((0.06, 0.05, 0.15), abs=2e-3)


def test_unusable_inputs_of_primitives_and_plan_are_one_line_errors(tmp_path: Path) -> None:
    flat = tmp_path / "flat.stl"
    trimesh.Trimesh([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]], [[0, 1, 2]]).export(flat)
    (tmp_path / "robot.dae").write_text("<COLLADA/>")
    cases = [
        (["primitives", str(flat)], f"{flat}: mesh: it is flat"),
        (["primitives", str(flat), "--scale", "nan"], "--scale: must be finite and > 0, got nan"),
        (["plan", str(tmp_path / "robot.dae")], ".dae meshes are not read here; convert"),
    ]
    for args, message in cases:
        r = runner.invoke(app, args)
        assert r.exit_code == 2 and message in r.output, (args, r.output)


def test_the_reach_commands_errors_are_one_whole_line(tmp_path: Path) -> None:
    # (a long path is not wrapped at 80 columns, and its brackets are kept)
    missing = tmp_path / ("a-long-folder-name/" * 4) / "[results]" / "missing.json"
    for cmd in (["reach", str(missing)], ["export-trajectory", str(missing)]):
        r = runner.invoke(app, [*cmd, "-o", str(tmp_path / "o.json")])
        assert r.exit_code == 2
        assert r.output == f"error: {missing}: results file not found\n", r.output


def test_plan_that_cannot_write_its_results_says_so_in_one_line(tmp_path: Path) -> None:
    (tmp_path / "a-file").write_text("")
    out = tmp_path / "a-file" / "r.json"
    r = runner.invoke(app, ["plan", "--example", "mug", "--density", "coarse", "-o", str(out)])
    assert r.exit_code == 2
    assert r.output.splitlines()[-1].startswith(f"error: {out}: cannot write results: "), r.output
