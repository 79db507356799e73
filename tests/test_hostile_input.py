"""Hostile input: malformed scene files, meshes and CLI calls. Each is an exit status 2 with one
line naming the file (and the field), or a one-line warning; never a traceback, unbounded memory
or time, or a silently wrong reading."""

from __future__ import annotations

import copy
import json
import math
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

import primgrasp as pg
from primgrasp import gws
from primgrasp.cli import app
from primgrasp.results import load_results
from primgrasp.scene import MAX_YAML_ALIAS_NODES, SceneError, load_scene

runner = CliRunner()

BOX_OBJ = """\
v -0.03 -0.03 -0.03
v 0.03 -0.03 -0.03
v 0.03 0.03 -0.03
v -0.03 0.03 -0.03
v -0.03 -0.03 0.03
v 0.03 -0.03 0.03
v 0.03 0.03 0.03
v -0.03 0.03 0.03
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
"""

SCENE = """\
schema_version: 1
object:
  mesh: box.obj
  material: wood
  mass: 0.2
  primitives:
    - {type: box, size: [0.06, 0.06, 0.06]}
planner: {density: coarse}
"""


def write_scene(folder: Path, text: str = SCENE, mesh: str = BOX_OBJ) -> Path:
    """A scene file (and its box mesh, box.obj) in ``folder``."""
    (folder / "box.obj").write_text(mesh)
    p = folder / "scene.yaml"
    p.write_text(text)
    return p


def one_line_error(args: list[str], *needles: str) -> str:
    """Run the CLI in-process; assert exit 2 and one line that contains every needle."""
    t = time.perf_counter()
    r = runner.invoke(app, args)
    assert time.perf_counter() - t < 10
    assert r.exit_code == 2, (r.exit_code, r.output[-2000:], r.exception)
    lines = r.output.strip().splitlines()
    assert len(lines) == 1, r.output[:2000]
    for n in needles:
        assert n in lines[0], lines[0]
    assert "Traceback" not in r.output
    return lines[0]


def scene_error(folder: Path, text: str, *needles: str, mesh: str = BOX_OBJ) -> str:
    p = write_scene(folder, text, mesh)
    return one_line_error(["plan", str(p), "--quiet"], str(p), *needles)


# 1. Deep nesting


def test_deeply_nested_scene_is_a_one_line_error(tmp_path: Path) -> None:
    scene_error(tmp_path, "object: " + "[" * 3000 + "]" * 3000, "nest")
    scene_error(tmp_path, "object: " + "[" * 100 + "]" * 100, "nested deeper than 64 levels")


def test_deeply_nested_results_file_is_a_one_line_error(tmp_path: Path) -> None:
    p = tmp_path / "deep.json"
    p.write_text("[" * 100_000 + "]" * 100_000)
    one_line_error(["show", str(p)], str(p), "nested too deeply")


# 2. Alias bombs and huge values


def _bomb(levels: int) -> str:
    if levels == 0:
        return "&a0 [lol]"
    return f"&a{levels} [{_bomb(levels - 1)}, " + ", ".join([f"*a{levels - 1}"] * 9) + "]"


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("object:\n", "object:\n  name: BOMB\n"),
        ("schema_version: 1", "schema_version: BOMB"),
        ("material: wood", "material: BOMB"),
        ("mesh: box.obj", "mesh: BOMB"),
        ("mass: 0.2", "mass: 0.2\n  cog: BOMB"),
        ("size: [0.06, 0.06, 0.06]", "size: BOMB"),
        ("density: coarse", "density: BOMB"),
        ("planner:", "friction: [BOMB]\nplanner:"),
    ],
)
def test_alias_bombs_are_refused_before_they_expand(tmp_path: Path, old: str, new: str) -> None:
    doc = SCENE.replace(old, new.replace("BOMB", _bomb(9)))
    assert len(doc) < 800
    line = scene_error(tmp_path, doc, f"beyond the limit of {MAX_YAML_ALIAS_NODES}")
    assert len(line) < 300


def test_a_cyclic_alias_is_an_error(tmp_path: Path) -> None:
    scene_error(tmp_path, "object: &a [*a]\n", "an alias refers to an anchor that contains it")


def test_a_few_aliases_still_work(tmp_path: Path) -> None:
    text = SCENE.replace("mass: 0.2", "mass: &m 0.2\n  density: *m")
    assert load_scene(write_scene(tmp_path, text.replace("  density: *m\n", ""))).object.mass
    pose = "pose: &p {position: [0, 0, 0], wxyz: [1, 0, 0, 0]}"
    text = SCENE.replace(
        "{type: box, size: [0.06, 0.06, 0.06]}",
        "{type: box, size: [0.06, 0.06, 0.06], " + pose + "}",
    )
    text += "obstacles:\n  - {box: [0.1, 0.1, 0.1], pose: {position: [1, 0, 0]}}\n"
    text = text.replace("[1, 0, 0]}}", "[1, 0, 0]}}\n  - {box: [0.1, 0.1, 0.1], pose: *p}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = load_scene(write_scene(tmp_path, text))
    assert len(s.workcell.obstacles) == 2


def test_a_huge_value_is_quoted_as_a_short_excerpt(tmp_path: Path) -> None:
    big = "x" * 10_000_000
    line = scene_error(
        tmp_path, SCENE.replace("material: wood", f"material: {big}"), "object.material"
    )
    assert len(line) < 400 and "10000000 characters" in line
    line = scene_error(
        tmp_path, SCENE.replace("mass: 0.2", f"mass: [{', '.join(['1'] * 100_000)}]"), "object.mass"
    )
    assert len(line) < 300


# 3. The duplicate friction pair check is linear


def test_many_friction_pairs_are_checked_in_linear_time(tmp_path: Path) -> None:
    def seconds(n: int) -> float:
        pairs = "".join(f"  - [m{i}, wood, 0.5]\n" for i in range(n))
        p = write_scene(tmp_path, SCENE + "friction:\n" + pairs + "  - [wood, m0, 0.5]\n")
        t = time.perf_counter()
        with pytest.raises(
            SceneError, match=rf"friction\[{n}\]: the pair \(wood, m0\) is already in friction\[0\]"
        ):
            load_scene(p)
        return time.perf_counter() - t

    # 40 000 pairs: under 2 s here (the pairwise check took 1 s for 3000 pairs, 180 s for these)
    assert seconds(40_000) < 10


# 5. Broken meshes


def _obj_with(line: str, at: int = 0) -> str:
    lines = BOX_OBJ.splitlines()
    lines[at] = line
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    ("mesh", "needle"),
    [
        (_obj_with("v nan 0.03 0.03"), "line 1: vertex coordinate 'nan' is not a finite number"),
        (_obj_with("v inf 0.03 0.03"), "line 1: vertex coordinate 'inf' is not a finite number"),
        (_obj_with("v 1e999 0.03 0.03"), "'1e999' is not a finite number"),
        (_obj_with("f 0 1 2", 8), "line 9: face vertex index 0 (OBJ indices start at 1)"),
        (_obj_with("f 1 2 9", 8), "line 9: face vertex index 9, but the file has 8 vertices"),
        (BOX_OBJ[:30], "line 2: a vertex needs 3 coordinates, got 2 (is the file truncated?)"),
        (BOX_OBJ[:200], "a face needs at least 3 vertices"),
    ],
)
def test_broken_obj_files_are_errors(tmp_path: Path, mesh: str, needle: str) -> None:
    scene_error(tmp_path, SCENE, "object.mesh", "box.obj", needle, mesh=mesh)


@pytest.mark.parametrize("suffix", ["stl", "off", "ply"])
def test_a_vertex_of_nan_in_other_formats_is_an_error(tmp_path: Path, suffix: str) -> None:
    box = trimesh.creation.box(extents=(0.06, 0.06, 0.06))
    v = np.array(box.vertices)
    v[0] = np.nan
    trimesh.Trimesh(v, box.faces, process=False).export(tmp_path / f"nan.{suffix}")
    scene_error(tmp_path, SCENE.replace("box.obj", f"nan.{suffix}"), "broken mesh:", "not finite")


def test_a_ply_header_claiming_too_many_faces_is_an_error(tmp_path: Path) -> None:
    ply = (
        b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        b"property float y\nproperty float z\nelement face 2000000000\n"
        b"property list uchar int vertex_indices\nend_header\n"
    ) + b"\0" * 36
    (tmp_path / "big.ply").write_bytes(ply)
    t = time.perf_counter()
    scene_error(
        tmp_path, SCENE.replace("box.obj", "big.ply"), "big.ply", "2000000000 face elements need"
    )
    assert time.perf_counter() - t < 5


def test_a_mesh_scaled_to_nothing_is_an_error(tmp_path: Path) -> None:
    scene_error(
        tmp_path,
        SCENE.replace("mass: 0.2", "mass: 0.2\n  scale: 1e-30"),
        "object.mesh",
        "across after object.scale 1e-30, below the planner's 0.0001 m resolution",
    )


def test_a_mesh_scaled_beyond_the_core_limit_names_the_file_and_scale(tmp_path: Path) -> None:
    scene_error(
        tmp_path,
        SCENE.replace("mass: 0.2", "mass: 0.2\n  scale: 1e6"),
        "object.mesh",
        "from the origin after object.scale 1e+06",
        "is object.scale right?",
    )


def test_a_small_mesh_is_a_warning(tmp_path: Path) -> None:
    text = SCENE.replace("mass: 0.2", "mass: 0.2\n  scale: 0.05").replace(
        "0.06, 0.06, 0.06", "0.003, 0.003, 0.003"
    )
    with pytest.warns(UserWarning, match="smaller than the hand can grasp"):
        load_scene(write_scene(tmp_path, text))


def test_a_tiny_primitive_is_an_error(tmp_path: Path) -> None:
    scene_error(
        tmp_path,
        SCENE.replace("0.06, 0.06, 0.06", "1e-12, 1e-12, 1e-12"),
        "object.primitives[0].size: expected 0.0001 m",
        "got 1e-12",
    )


def test_flipped_faces_are_one_warning_and_turned(tmp_path: Path) -> None:
    lines = BOX_OBJ.splitlines()
    for i in range(9, 20, 2):
        _, a, b, c = lines[i].split()
        lines[i] = f"f {a} {c} {b}"
    p = write_scene(tmp_path, SCENE, "\n".join(lines) + "\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = load_scene(p)
    assert [str(w.message) for w in caught] == [
        f"{p}: object.mesh: {tmp_path / 'box.obj'}: 6 of 12 faces were wound against their"
        " neighbours; turned them to match"
    ]
    assert s.object.cog_source == "volume" and s.object.mesh.volume > 0


def test_the_cli_prints_a_warning_as_one_line(tmp_path: Path) -> None:
    lines = BOX_OBJ.splitlines()
    _, a, b, c = lines[9].split()
    lines[9] = f"f {a} {c} {b}"
    p = write_scene(tmp_path, SCENE, "\n".join(lines) + "\n")
    r = runner.invoke(app, ["plan", str(p), "--quiet", "--threads", "1", "--top", "0"])
    assert r.exit_code == 0, r.output
    warned = [ln for ln in r.output.splitlines() if "wound against" in ln]
    assert len(warned) == 1 and warned[0].startswith("warning: "), r.output
    assert "UserWarning" not in r.output and "warnings.warn" not in r.output


# 6. YAML 1.2, not 1.1


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("mass: 1:30", "object.mass: expected a number, got '1:30'"),
        ("mass: 1_2e-2", "object.mass: expected a number, got '1_2e-2'"),
        ("mass: yes", "object.mass: expected a number, got 'yes'"),
    ],
)
def test_yaml_11_numbers_are_strings(tmp_path: Path, text: str, needle: str) -> None:
    scene_error(tmp_path, SCENE.replace("mass: 0.2", text), needle)


def test_leading_zeros_are_decimal(tmp_path: Path) -> None:
    s = load_scene(
        write_scene(
            tmp_path, SCENE.replace("{density: coarse}", "{density: coarse, friction_edges: 010}")
        )
    )
    assert s.friction_edges == 10
    s = load_scene(write_scene(tmp_path, SCENE.replace("mass: 0.2", "mass: 2e-1")))
    assert s.object.mass == 0.2


# 7. Wrong types


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("schema_version: true\n", "schema_version: expected 1, got True"),
        ("hand: {materials: ''}\n", "hand.materials: expected a mapping, got str"),
        ("hand: {materials: []}\n", "hand.materials: expected a mapping, got list"),
        ("obstacles: ''\n", "obstacles: expected a list of obstacles"),
        ("obstacles: {}\n", "obstacles: expected a list of obstacles"),
        ("object2: 1\n", "object2: unknown field"),
    ],
)
def test_wrong_types_are_refused(tmp_path: Path, text: str, needle: str) -> None:
    scene_error(tmp_path, SCENE.replace("schema_version: 1\n", "") + text, needle)


def test_an_unhashable_example_is_an_error(tmp_path: Path) -> None:
    scene_error(tmp_path, "object: {example: [mug]}\n", "object.example: expected one of")


def test_empty_hand_materials_and_obstacles_are_still_empty(tmp_path: Path) -> None:
    s = load_scene(write_scene(tmp_path, SCENE + "hand: {materials: }\nobstacles:\n"))
    assert dict(s.hand_materials) == {} and not s.workcell.obstacles  # the hand's own materials
    assert pg.example_scene("mug").object.name == "mug"


# 10. Errors of the second validation layer (the core's) name the file and the field


@pytest.mark.parametrize(
    ("old", "new", "needle"),
    [
        ("mass: 0.2", "mass: 0.2\n  cog: [2e4, 0, 0]", "object.cog: expected finite metres"),
        (
            "planner:",
            "table: {height: 0.1, centre: [2e4, 0]}\nplanner:",
            "table.pose.position: expected finite metres",
        ),
    ],
)
def test_core_errors_name_the_file_and_the_field(
    tmp_path: Path, old: str, new: str, needle: str
) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (the cog far outside the mesh is warned about too)
        scene_error(tmp_path, SCENE.replace(old, new), needle)


# 8. Results files are validated on load


@pytest.fixture(scope="module")
def results_doc(tmp_path_factory: pytest.TempPathFactory) -> dict:
    folder = tmp_path_factory.mktemp("results")
    p = write_scene(folder)
    out = folder / "results.json"
    r = runner.invoke(app, ["plan", str(p), "--quiet", "--threads", "1", "--out", str(out)])
    assert r.exit_code == 0, r.output
    return json.loads(out.read_text())


def _set(doc: dict, path: str, value: object) -> dict:
    d = copy.deepcopy(doc)
    *head, last = path.split(".")
    node = d
    for k in head:
        node = node[int(k)] if isinstance(node, list) else node[k]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return d


@pytest.mark.parametrize(
    ("path", "value", "needle"),
    [
        ("grasps.0.quality", math.nan, "grasps[0].quality: expected a finite number, got nan"),
        ("grasps.0.quality", -0.5, "grasps[0].quality: expected a number >= 0, got -0.5"),
        ("grasps.1.quality", 9.0, "grasps[1].quality: 9 is above grasps[0]'s"),
        ("grasps.0.contacts", [], "grasps[0].contacts: expected at least one contact"),
        ("grasps.0.contacts.0.point", [math.nan, 0, 0], "contacts[0].point[0]: expected a finite"),
        ("grasps.0.contacts.0.point", [0, 0], "contacts[0].point: expected a list of 3 finite"),
        ("grasps.0.contacts.0.normal", [0, 0, 0], "contacts[0].normal: expected a unit vector"),
        ("grasps.0.pose.wxyz", [0, 0, 0, 0], "grasps[0].pose.wxyz: expected a unit quaternion"),
        ("grasps.0.candidate", 10**6, "grasps[0].candidate: expected 0.."),
        ("grasps.0.joints", [], "grasps[0].joints: expected an object, got a list"),
        ("schema_version", True, "schema_version: expected 1, got True"),
        ("summary.tested", -1, "summary.tested: expected a count"),
        ("summary.seconds", math.inf, "summary.seconds: expected a finite number, got inf"),
        ("candidates.0.outcome", "great", "candidates[0].outcome: expected one of ok,"),
        ("candidates.0.start.approach", [0, 0, 2], "candidates[0].start.approach: expected a unit"),
        ("scene.object", [], "scene.object: expected an object, got a list"),
        ("scene.object.cog", [1, 2], "scene.object.cog: expected a list of 3"),
        ("scene.planner.friction_edges", 2, "scene.planner.friction_edges: expected an integer"),
        ("scene.quality", "best", "scene.quality: expected one of epsilon_l1"),
    ],
)
@pytest.mark.parametrize("command", ["show", "gws", "report"])
def test_bad_results_files_are_one_line_errors(
    tmp_path: Path, results_doc: dict, path: str, value: object, needle: str, command: str
) -> None:
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(_set(results_doc, path, value)))
    args = [command, str(p)] + (["-o", str(tmp_path / "out")] if command != "show" else [])
    one_line_error(args, f"{p}: ", needle)


def test_a_valid_results_file_still_loads(tmp_path: Path, results_doc: dict) -> None:
    p = tmp_path / "ok.json"
    p.write_text(json.dumps(results_doc))
    r = runner.invoke(app, ["show", str(p)])
    assert r.exit_code == 0, r.output
    assert len(load_results(p).grasps) == len(results_doc["grasps"])


# 12. Results files record every setting that decides a number


@pytest.mark.parametrize(
    ("planner", "flags"),
    [
        ("{density: coarse, friction_edges: 16}", []),
        ("{density: coarse}", ["--quality", "volume"]),
        ("{density: coarse, friction_edges: 5}", ["--quality", "epsilon_linf"]),
    ],
)
def test_gws_reproduces_the_recorded_quality(tmp_path: Path, planner: str, flags: list) -> None:
    p = write_scene(tmp_path, SCENE.replace("{density: coarse}", planner))
    out = tmp_path / "results.json"
    args = ["plan", str(p), "--quiet", "--threads", "1", "--out", str(out), *flags]
    assert runner.invoke(app, args).exit_code == 0
    doc = json.loads(out.read_text())
    rec = doc["scene"]["planner"]
    assert rec["friction_edges"] == load_scene(p).friction_edges
    assert rec["quality"] == (flags[1] if flags else "epsilon_l1")
    assert rec["primgrasp_version"] == pg.__version__ and rec["torque_scale"] > 0
    result = load_results(out)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "the results say ..." warning
        for g in result.grasps[:3]:
            gws.grasp_wrench_space(result, g)
    r = runner.invoke(app, ["gws", str(out), "-o", str(tmp_path / "gws.png")])
    assert r.exit_code == 0 and "results say" not in r.output, r.output


def test_old_results_without_settings_keep_the_defaults(tmp_path: Path, results_doc: dict) -> None:
    old = copy.deepcopy(results_doc)
    del old["scene"]["planner"]
    old["scene"]["object"]["mesh"] = str(tmp_path / "box.obj")
    write_scene(tmp_path)
    p = tmp_path / "old.json"
    p.write_text(json.dumps(old))
    result = load_results(p)
    assert gws.recorded_settings(result) == (8, None, "epsilon_l1")
    space = gws.grasp_wrench_space(result, result.grasps[0])
    assert space.epsilon == pytest.approx(result.grasps[0].quality, rel=1e-6)


def test_a_number_key_is_an_unknown_field(tmp_path: Path) -> None:
    scene_error(
        tmp_path, SCENE.replace("mass: 0.2", "mass: 0.2\n  1: x"), "object.1: unknown field"
    )


def test_the_obj_check_accepts_continued_lines(tmp_path: Path) -> None:
    mesh = BOX_OBJ.replace("f 4 5 8", "f 4 \\\n 5 8")  # (a face over two lines)
    p = write_scene(tmp_path, SCENE, mesh)
    assert len(load_scene(p).object.mesh.faces) == 12
