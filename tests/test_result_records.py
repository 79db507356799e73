"""The physics check's and the reach planner's records of a results file
(primgrasp.validation_record, primgrasp.reach_record): typed and frozen, written exactly as the
untyped dicts were, read back with errors that name the field, and lossless for what they do
not know."""

from __future__ import annotations

import copy
import dataclasses
import json
from pathlib import Path
from typing import Any

import pytest

import primgrasp as pg
from primgrasp.cli_validate import rank_by_held
from primgrasp.reach import checker_for
from primgrasp.reach_record import ReachRecord, ReachSummaryRecord
from primgrasp.results import PlanResult, ResultsError, from_dict, load_results
from primgrasp.validation_record import (
    PushRecord,
    SqueezeRecord,
    ValidationRecord,
    VerdictRecord,
)

pytest.importorskip("mujoco")
pytest.importorskip("ompl")

# The sections as the code before the records were typed wrote them, of the plan below (a
# coarse mug-workcell, reach-planned and validated on its best two grasps, ranked held first),
# of the same plan from the arm model's home (no path), and of a mug grasp that turned.
DATA = json.loads(
    (Path(__file__).parent / "data" / "result_records" / "mug-workcell.json").read_text()
)

# What the fixture's sections are read with.
RECORDS: dict[str, Any] = {
    "validation": ValidationRecord,
    "reach": ReachSummaryRecord,
    "reach_no_path": ReachSummaryRecord,
    "grasp_validation": VerdictRecord,
    "grasp_validation_dropped": VerdictRecord,
    "grasp_reach": ReachRecord,
    "grasp_reach_no_path": ReachRecord,
}

# Wall times: the only values that differ from one run to the next.
CLOCKS = ("setup_seconds", "seconds", "planning_time", "median_planning_time")


def _text(d: Any) -> str:
    return json.dumps(d, indent=1)


def _clocks_from(d: dict[str, Any], before: dict[str, Any]) -> dict[str, Any]:
    """``d`` with the wall times of ``before``."""
    return {**d, **{k: before[k] for k in CLOCKS if k in d and k in before}}


@pytest.fixture(scope="module")
def planned() -> PlanResult:
    r = pg.plan(pg.example_scene("mug-workcell"), threads=1, density="coarse")
    return rank_by_held(pg.validate(pg.reach(r, top=2), top=2, workers=1))


@pytest.mark.parametrize("section", sorted(RECORDS))
def test_each_record_is_written_as_the_untyped_dict_was(section: str) -> None:
    record = RECORDS[section].from_dict(DATA[section])
    assert _text(record.to_dict()) == _text(DATA[section])  # keys in the same order too


def _same_record(ran: Any, want: Any, where: str = "") -> None:
    """``ran`` has ``want``'s structure (the same keys in the same order, the same lengths and
    types) and its values, floats within 2e-6 (absolute, or relative above 1): what a physics
    record keeps from one MuJoCo release to the next, whose arithmetic moves the last digits
    of a margin or of a frame rounded to 1e-6."""
    if isinstance(want, dict):
        assert isinstance(ran, dict) and list(ran) == list(want), f"{where}: keys {list(ran)}"
        for k in want:
            _same_record(ran[k], want[k], f"{where}.{k}")
    elif isinstance(want, list):
        assert isinstance(ran, list) and len(ran) == len(want), f"{where}: length"
        for i, (a, b) in enumerate(zip(ran, want, strict=True)):
            _same_record(a, b, f"{where}[{i}]")
    elif isinstance(want, float) and not isinstance(ran, bool):
        assert isinstance(ran, (int, float)), f"{where}: {ran!r}"
        assert abs(ran - want) <= 2e-6 * max(1.0, abs(want)), f"{where}: {ran} against {want}"
    else:
        assert type(ran) is type(want) and ran == want, f"{where}: {ran!r} against {want!r}"


def test_a_plan_is_recorded_as_before(planned: PlanResult) -> None:
    import mujoco

    d = planned.to_dict()
    v, r = planned.validation, planned.reach
    assert v is not None and r is not None
    # The physics sections: the record names the MuJoCo that ran it (the fixture's was
    # 4.1.0), and a newer one must give the same verdicts and, to 2e-6, the same figures.
    assert d["validation"]["mujoco_version"] == mujoco.__version__
    ran = {**d["validation"], "mujoco_version": DATA["validation"]["mujoco_version"]}
    _same_record(_clocks_from(ran, DATA["validation"]), DATA["validation"], "validation")
    g = d["grasps"][0]
    _same_record(g["validation"], DATA["grasp_validation"], "grasps[0].validation")
    # The reach planner's (OMPL, seeded): exactly as before.
    assert _text(_clocks_from(d["reach"], DATA["reach"])) == _text(DATA["reach"])
    assert _text(_clocks_from(g["reach"], DATA["grasp_reach"])) == _text(DATA["grasp_reach"])
    assert d["summary"]["held"] == v.held and d["summary"]["pass_rate"] == v.pass_rate


def test_no_path_is_recorded_as_before(planned: PlanResult) -> None:
    home = tuple(checker_for(planned).home)
    out = pg.reach(planned, top=1, home=home)
    g = out.grasps[0].to_dict()["reach"]
    want = DATA["grasp_reach_no_path"]
    assert _text(_clocks_from(g, want)) == _text(want)
    s = out.to_dict()["reach"]
    assert _text(_clocks_from(s, DATA["reach_no_path"])) == _text(DATA["reach_no_path"])


def test_a_results_file_round_trips_byte_for_byte(planned: PlanResult, tmp_path: Path) -> None:
    first, second = tmp_path / "first.json", tmp_path / "second.json"
    planned.save(first)
    back = load_results(first)
    assert back.validation == planned.validation and back.reach == planned.reach
    assert [g.validation for g in back.grasps] == [g.validation for g in planned.grasps]
    assert [g.reach for g in back.grasps] == [g.reach for g in planned.grasps]
    back.save(second)
    assert second.read_bytes() == first.read_bytes()


def test_the_records_are_typed_and_frozen(planned: PlanResult) -> None:
    v = planned.validation
    assert isinstance(v, ValidationRecord) and v.validated == 2 and v.by_held
    assert v.protocol_name == "standard" and v.held <= v.validated
    g = planned.grasps[0]
    assert isinstance(g.validation, VerdictRecord) and g.validation.held
    assert isinstance(g.validation.squeeze, SqueezeRecord)
    assert [q.direction for q in g.validation.pushes] == ["+x", "-x", "+y", "-y", "+z", "-z"]
    assert all(isinstance(q, PushRecord) and q.frames for q in g.validation.pushes)
    s = planned.reach
    assert isinstance(s, ReachSummaryRecord) and (s.tried, s.found + s.no_path) == (2, 2)
    r = g.reach
    assert isinstance(r, ReachRecord) and r.found and r.verdict == "found"
    assert r.path is not None and r.times is not None and len(r.path) == len(r.times)
    assert r.phases is not None and set(r.phases) == {"to_start", "approach", "lift", "home"}
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.held = 0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.found = False  # type: ignore[misc]


@pytest.mark.parametrize("section", sorted(RECORDS))
def test_unknown_keys_are_kept_and_written_after_the_known(section: str) -> None:
    d = {**DATA[section], "later_version": {"x": [1, 2]}}
    record = RECORDS[section].from_dict(d)
    assert record.extra == {"later_version": {"x": [1, 2]}}
    out = record.to_dict()
    assert list(out)[-1] == "later_version" and _text(out) == _text(d)


def test_unknown_keys_inside_a_push_and_the_squeeze_are_kept() -> None:
    d = copy.deepcopy(DATA["grasp_validation"])
    d["pushes"][2]["contacts"] = 3
    d["squeeze"]["steps"] = 100
    assert _text(VerdictRecord.from_dict(d).to_dict()) == _text(d)


def _doc(planned: PlanResult) -> dict[str, Any]:
    return json.loads(json.dumps(planned.to_dict()))


# (a change to a results document, the field its error names, a part of the message)
BAD: list[tuple[str, Any, str, str]] = [
    ("validation", lambda d: d["validation"].pop("protocol"), r"validation\.protocol", "required"),
    ("validation", lambda d: d["validation"].update(held=3), r"validation\.held", "at most"),
    (
        "validation",
        lambda d: d["validation"].update(pass_rate=2),
        r"validation\.pass_rate",
        "0 to 1",
    ),
    (
        "validation",
        lambda d: d["validation"].update(rank_by="size"),
        r"validation\.rank_by",
        "one of",
    ),
    ("validation", lambda d: d["validation"].update(seconds=-1), r"validation\.seconds", ">= 0"),
    ("reach", lambda d: d["reach"].update(found=5), r"reach: expected found \+ no_path", "tried"),
    ("reach", lambda d: d["reach"].update(tried="2"), r"reach\.tried", "count"),
    ("reach", lambda d: d["reach"].update(settings=[]), r"reach\.settings", "an object"),
    (
        "verdict",
        lambda d: d["grasps"][0]["validation"].update(held=1),
        r"grasps\[0\]\.validation\.held",
        "true or false",
    ),
    (
        "verdict",
        lambda d: d["grasps"][0]["validation"]["squeeze"].update(rotation=-0.1),
        r"grasps\[0\]\.validation\.squeeze\.rotation",
        ">= 0",
    ),
    (
        "verdict",
        lambda d: d["grasps"][0]["validation"]["pushes"][1].pop("direction"),
        r"grasps\[0\]\.validation\.pushes\[1\]\.direction",
        "required",
    ),
    (
        "verdict",
        lambda d: d["grasps"][0]["validation"]["pushes"][1]["frames"][2].pop(),
        r"grasps\[0\]\.validation\.pushes\[1\]\.frames\[2\]",
        "7 finite numbers",
    ),
    (
        "grasp reach",
        lambda d: d["grasps"][0]["reach"].update(verdict="maybe"),
        r"grasps\[0\]\.reach\.verdict",
        "expected found",
    ),
    (
        "grasp reach",
        lambda d: d["grasps"][0]["reach"].update(lift="high"),
        r"grasps\[0\]\.reach\.lift",
        "a number",
    ),
    (
        "grasp reach",
        lambda d: d["grasps"][0]["reach"]["home"].append(None),
        r"grasps\[0\]\.reach\.home\[6\]",
        "a number",
    ),
    (
        "grasp reach",
        lambda d: d["grasps"][0]["reach"]["phases"].update(lift=[0, 10**6]),
        r"grasps\[0\]\.reach\.phases\.lift",
        "waypoint indices",
    ),
]


@pytest.mark.parametrize(("what", "change", "field", "message"), BAD)
def test_a_bad_field_is_one_error_line_naming_it(
    planned: PlanResult, what: str, change: Any, field: str, message: str
) -> None:
    doc = _doc(planned)
    change(doc)
    with pytest.raises(ResultsError, match=field) as e:
        from_dict(doc, source="r.json")
    text = str(e.value)
    assert text.startswith("r.json: ") and message in text and "\n" not in text, (what, text)


def test_a_record_read_on_its_own_names_its_field() -> None:
    d = copy.deepcopy(DATA["grasp_reach"])
    d["times"][3] = -1.0
    with pytest.raises(ResultsError, match=r"^<dict>: reach\.times\[3\]: expected a number >= 0"):
        ReachRecord.from_dict(d)
