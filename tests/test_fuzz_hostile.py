"""A seeded fuzz of the input edges: scene files and results files mutated at random (values
replaced by hostile ones, keys dropped or added, text cut or spliced) and random wrench sets at
every magnitude.

The invariant of a scene or results file: exit status 0 with a valid results file, or exit
status 2 with one line naming the file; never a traceback, and never more than 10 s for a
refused input. The invariant of a wrench set: a finite quality >= 0 (or None for a
direction), or a ValueError / TypeError; never another exception (a Rust panic included).
The CLI runs in-process (typer's CliRunner), not as a subprocess per case. Seeded
(``derandomize``): every run tries the same cases.
"""

from __future__ import annotations

import copy
import json
import math
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import typer.testing
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from primgrasp import gws, quality
from primgrasp.cli import app
from primgrasp.results import ResultsError, load_results
from test_hostile_input import BOX_OBJ, SCENE

runner = CliRunner()


@pytest.fixture(scope="module", autouse=True)
def _command_built_once() -> Any:
    """typer's CliRunner rebuilds the command from the app on every call (two thirds of a
    case's time); the fuzz builds it once."""
    built = typer.testing._get_command(app)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(typer.testing, "_get_command", lambda a: built if a is app else None)
        yield


FUZZ = settings(
    derandomize=True,
    database=None,
    deadline=None,
    suppress_health_check=list(HealthCheck),
    max_examples=1000,
)

HOSTILE: list[Any] = [
    None,
    True,
    False,
    0,
    -1,
    1,
    3,
    7,
    2**31,
    2**63,
    10**400,
    1e-300,
    1e-12,
    1e300,
    math.nan,
    math.inf,
    -math.inf,
    -0.5,
    0.03,
    "",
    "x",
    "wood",
    "rubber",
    "1:30",
    "010",
    "example:mug",
    "box.obj",
    "missing.obj",
    "x" * 5000,
    [],
    {},
    [0, 0, 0],
    [1, 0, 0, 0],
    [0, 0, 0, 0],
    [math.nan, 0, 0],
    [0.1, 0.1],
    [[[[[[[[[[[]]]]]]]]]]],
    {"unknown": 1},
    {"position": [0, 0, 0], "wxyz": [1, 0, 0, 0]},
]
# Values a scene may well hold, so that a good share of the mutated scenes still plan.
BENIGN: list[Any] = [
    0.05,
    0.2,
    1,
    5,
    "plastic",
    "rubber",
    "coarse",
    "default",
    [0.05, 0.05, 0.05],
    [0.01, 0.0, 0.0],
    {"position": [0.0, 0.0, 0.01], "wxyz": [1, 0, 0, 0]},
]
values = st.one_of(st.sampled_from(HOSTILE), st.sampled_from(BENIGN)).map(
    copy.deepcopy  # (a mutation may change it)
)


def _paths(node: Any, prefix: tuple = (), limit: int = 4000) -> list[tuple]:
    """Every place in a parsed document (key or index paths), the root excluded."""
    out: list[tuple] = []
    stack = [(node, prefix)]
    while stack and len(out) < limit:
        n, pre = stack.pop()
        items = n.items() if isinstance(n, dict) else enumerate(n) if isinstance(n, list) else ()
        for k, v in items:
            out.append((*pre, k))
            stack.append((v, (*pre, k)))
    return sorted(out, key=repr)


def _mutate(doc: Any, data: st.DataObject, paths: list[tuple]) -> tuple[Any, list[tuple]]:
    """A copy of ``doc`` with one to three places changed, and those places."""
    d = copy.deepcopy(doc)
    changed = []
    for _ in range(data.draw(st.sampled_from([1, 1, 1, 2, 3]))):
        path = data.draw(st.sampled_from(paths))
        changed.append(path)
        parent = d
        try:
            for k in path[:-1]:
                parent = parent[k]
            action = data.draw(st.sampled_from(["set", "set", "set", "drop", "add"]))
            if action == "drop" and isinstance(parent, dict):
                parent.pop(path[-1], None)
            elif action == "add" and isinstance(parent, dict):
                parent[data.draw(st.sampled_from(["extra", "mesh", "example", "pose"]))] = (
                    data.draw(values)
                )
            else:
                parent[path[-1]] = data.draw(values)
        except (KeyError, IndexError, TypeError):
            continue  # (an earlier mutation removed the place)
    return d, changed


def _text_mutation(text: str, data: st.DataObject) -> str:
    kind = data.draw(st.sampled_from(["cut", "splice", "none", "none", "none", "none"]))
    if kind == "cut":
        return text[: data.draw(st.integers(0, len(text)))]
    if kind == "splice":
        at = data.draw(st.integers(0, len(text)))
        junk = data.draw(st.sampled_from(["[", "]", "{", "&a ", "*a", ":", "- ", "\t", "'", "\0"]))
        return text[:at] + junk + text[at:]
    return text


def _check_outcome(r: Any, named: Path, seconds: float) -> None:
    assert "Traceback" not in r.output, r.output[-3000:]
    assert r.exit_code in (0, 2), (r.exit_code, r.output[-3000:], r.exception)
    if r.exit_code == 2:
        lines = r.output.strip().splitlines()
        assert len(lines) == 1 and str(named) in lines[0], r.output[-3000:]
        assert seconds < 10, (seconds, lines[0][:200])


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    f = tmp_path_factory.mktemp("fuzz")
    (f / "box.obj").write_text(BOX_OBJ)
    return f


SCENE_DOC = yaml.safe_load(SCENE)
SCENE_DOC["hand"] = {"material": "rubber", "materials": {"palm": "plastic"}}
SCENE_DOC["friction"] = [["rubber", "wood", 1.0]]
SCENE_DOC["obstacles"] = [{"box": [0.1, 0.1, 0.1], "pose": {"position": [0.4, 0, 0]}}]
SCENE_PATHS = _paths(SCENE_DOC)


@FUZZ
@given(data=st.data())
def test_fuzzed_scene_files(folder: Path, data: st.DataObject) -> None:
    doc, _ = _mutate(SCENE_DOC, data, SCENE_PATHS)
    text = _text_mutation(yaml.safe_dump(doc, width=1000), data)
    scene = folder / "scene.yaml"
    out = folder / "results.json"
    scene.write_text(text)
    out.unlink(missing_ok=True)
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = runner.invoke(
            app, ["plan", str(scene), "--quiet", "--threads", "1", "--top", "0", "--out", str(out)]
        )
    _check_outcome(r, scene, time.perf_counter() - t)
    if r.exit_code == 0:
        load_results(out)  # valid results


@pytest.fixture(scope="module")
def results_doc(folder: Path) -> tuple[dict, list[tuple]]:
    """A small valid results document (3 grasps, 4 candidates) and its places."""
    (folder / "base.yaml").write_text(SCENE)
    out = folder / "base.json"
    r = runner.invoke(app, ["plan", str(folder / "base.yaml"), "--quiet", "--out", str(out)])
    assert r.exit_code == 0, r.output
    doc = json.loads(out.read_text())
    doc["grasps"] = doc["grasps"][:3]
    keep = {g["candidate"] for g in doc["grasps"]}
    doc["candidates"] = [c for c in doc["candidates"] if c["index"] in keep or c["index"] < 4]
    for g in doc["grasps"]:
        g["candidate"] = next(
            i for i, c in enumerate(doc["candidates"]) if c["index"] == g["candidate"]
        )
    for i, c in enumerate(doc["candidates"]):
        c["index"] = i
    doc["scene"]["workcell"]["obstacles"] = []
    return doc, _paths(doc)


@FUZZ
@given(data=st.data())
def test_fuzzed_results_files(
    folder: Path, results_doc: tuple[dict, list[tuple]], data: st.DataObject
) -> None:
    doc, changed = _mutate(results_doc[0], data, results_doc[1])
    text = _text_mutation(json.dumps(doc), data)
    p = folder / "mutated.json"
    p.write_text(text)
    t = time.perf_counter()
    r = runner.invoke(app, ["show", str(p)])
    _check_outcome(r, p, time.perf_counter() - t)
    touched = any(c[:2] == ("grasps", 0) or c[:1] == ("scene",) for c in changed)
    if r.exit_code == 0 and touched:  # what gws and the viewer compute from it (the API)
        result = load_results(p)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for g in result.grasps[:1]:
                try:
                    space = gws.grasp_wrench_space(result, g)
                except (ValueError, TypeError) as e:  # refused with a message, not a crash
                    assert str(e)
                    continue
                assert math.isfinite(space.epsilon) and space.epsilon >= 0
    elif r.exit_code == 2:
        with pytest.raises(ResultsError):
            load_results(p)


@settings(FUZZ, max_examples=10_000)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(0, 40),
    scale=st.integers(-320, 320),
    kind=st.sampled_from(["normal", "mixed", "flat", "special", "contacts"]),
)
def test_fuzzed_wrench_sets(seed: int, n: int, scale: int, kind: str) -> None:
    rng = np.random.default_rng(seed)
    w = rng.normal(size=(n, 6))
    if kind == "mixed" and n:
        w[: n // 2] *= 1e300
        w[n // 2 :] *= 1e-300
    elif kind == "flat":
        w[:, rng.integers(0, 6)] = 0.0
    elif kind == "special" and n:
        w.flat[rng.integers(0, w.size)] = rng.choice([np.nan, np.inf, -np.inf, 0.0])
    with np.errstate(all="ignore"):
        w = w * 10.0 ** (scale / 10)
    if kind == "contacts":
        p = rng.normal(size=(max(n // 4, 1), 3)) * 10.0 ** (scale / 40)
        mu = float(rng.choice([0.0, 0.5, 1e3]))
        for measure in quality.MEASURES:
            try:
                q = quality.grasp_quality(p, -p, mu, [0, 0, 0], 1.0, 4, measure=measure)
            except (ValueError, TypeError):
                continue
            assert math.isfinite(q) and q >= 0
        return
    for f in (quality.epsilon, quality.volume):
        try:
            v = f(w)
        except (ValueError, TypeError) as e:
            assert str(e)
            continue
        assert math.isfinite(v) and v >= 0, (f.__name__, v)
    try:
        d = quality.weakest_wrench(w)
        assert d is None or np.all(np.isfinite(d))
        quality.is_force_closure(w)
    except (ValueError, TypeError):
        pass
