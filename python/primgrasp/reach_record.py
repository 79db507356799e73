"""The reach planner (``primgrasp.reach``, docs/reach.md) as a results file records it: typed,
frozen records whose JSON form is the results schema's ``reach`` section and each grasp's
``reach`` record (README.md, "Results files").

::

    ReachSummaryRecord        the top-level ``reach``
      settings                every ReachSettings field (planner, time, seed, lift, ...)
      tried, found, no_path   counts of grasps
      median_planning_time    s, over the grasps tried (None: none tried)
      median_length           rad, over the paths found (None: none found)
      seconds                 wall time (s)

    ReachRecord               a grasp's ``reach``
      found, verdict          whether a path was found (``found`` or ``no_path``)
      planner, seed, lift, home   the OMPL planner, its seed, the lift (m), home (dof,) rad
      reason                  why not, when not found
      path (k, dof) rad, times (k,) s, velocities (k, dof) rad/s, phases (name -> [first,
      last] waypoint), length (rad), duration (s)         when found
      planning_time           s

``to_dict`` gives the JSON form exactly as results files are written (the keys in the schema's
order, the values as recorded); ``from_dict`` reads it back with errors that name the file and
the field (``results.json: grasps[0].reach.times[3]: expected >= 0.5 (non-decreasing), got
0.4``). A field a file does not record is None and is not written back; unknown keys are kept,
in ``extra``, and written back after the known ones.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from primgrasp.excerpt import clip, excerpt
from primgrasp.record_check import Record, RecordCheck, checker

__all__ = ["ReachRecord", "ReachSummaryRecord"]


@dataclass(frozen=True)
class ReachRecord(Record):
    """One grasp's reach record (the module docs give the fields): ``found`` and ``verdict``
    (``found`` or ``no_path``), the ``planner`` and ``seed``, the ``lift`` (m) and ``home``
    (dof,) rad it planned with, the ``reason`` when no path was found; for a path, its
    waypoints ``path`` (k, dof) rad, ``times`` (k,) s from the start, ``velocities`` (k, dof)
    rad/s, ``phases`` (``to_start``, ``approach``, ``lift``, ``home`` -> (first, last)
    waypoint index), ``length`` (rad, the summed joint-space distance) and ``duration`` (s);
    and the ``planning_time`` (s). None: not recorded (or not found)."""

    found: bool
    verdict: str
    planner: str
    seed: int
    lift: float | None = None
    home: tuple[float, ...] | None = None
    reason: str | None = None
    path: tuple[tuple[float, ...], ...] | None = field(default=None, repr=False)
    times: tuple[float, ...] | None = field(default=None, repr=False)
    velocities: tuple[tuple[float, ...], ...] | None = field(default=None, repr=False)
    phases: Mapping[str, tuple[int, int]] | None = None
    length: float | None = None
    duration: float | None = None
    planning_time: float = 0.0
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "reach"
    ) -> ReachRecord:
        """Read and check a grasp's ``reach``: ``found`` a bool matching ``verdict``; a found
        path has waypoints of one length, as many times (non-decreasing from 0) and velocities,
        phases within the path, and finite ``length``, ``duration`` and ``planning_time``.
        Raises ResultsError naming the field."""
        ck = checker(check)
        m = ck.mapping(d, where)
        found = ck.flag(ck.field(m, "found", where), f"{where}.found")
        verdict = ck.text(ck.field(m, "verdict", where), f"{where}.verdict")
        want = "found" if found else "no_path"
        if verdict != want:
            raise ck.fail(
                f"{where}.verdict", f"expected {want} (found is {found}), got {excerpt(verdict)}"
            )
        planner = ck.text(ck.field(m, "planner", where), f"{where}.planner")
        seed = ck.count(ck.field(m, "seed", where), f"{where}.seed")
        ck.number(ck.field(m, "planning_time", where), f"{where}.planning_time", low=0.0)
        if m.get("lift") is not None:
            ck.number(m["lift"], f"{where}.lift", low=0.0)
        home = m.get("home")
        if home is not None:
            for i, x in enumerate(ck.seq(home, f"{where}.home")):
                ck.number(x, f"{where}.home[{i}]")
            home = tuple(home)
        if m.get("reason") is not None:
            ck.text(m["reason"], f"{where}.reason")
        common = {
            "found": found,
            "verdict": verdict,
            "planner": planner,
            "seed": seed,
            "lift": m.get("lift"),
            "home": home,
            "reason": m.get("reason"),
            "planning_time": m["planning_time"],
        }
        if not found:
            return cls(
                **common,  # type: ignore[arg-type]
                **{k: _tuples(m.get(k)) for k in ("path", "times", "velocities")},
                phases=m.get("phases"),
                length=m.get("length"),
                duration=m.get("duration"),
                extra=cls.unknown_keys(m),
            )
        path = ck.seq(ck.field(m, "path", where), f"{where}.path")
        if len(path) < 2:
            raise ck.fail(f"{where}.path", f"expected at least 2 waypoints, got {len(path)}")
        dof = len(ck.seq(path[0], f"{where}.path[0]"))
        for i, q in enumerate(path):
            ck.vector(q, dof, f"{where}.path[{i}]")
        times = ck.seq(ck.field(m, "times", where), f"{where}.times")
        vels = ck.seq(ck.field(m, "velocities", where), f"{where}.velocities")
        if len(times) != len(path) or len(vels) != len(path):
            raise ck.fail(
                where,
                f"expected as many times and velocities as waypoints ({len(path)}), got"
                f" {len(times)} and {len(vels)}",
            )
        last = 0.0
        for i, t in enumerate(times):
            t = ck.number(t, f"{where}.times[{i}]", low=0.0)
            if t < last:
                raise ck.fail(
                    f"{where}.times[{i}]", f"expected >= {last:g} (non-decreasing), got {t:g}"
                )
            last = t
        for i, q in enumerate(vels):
            ck.vector(q, dof, f"{where}.velocities[{i}]")
        phases = ck.mapping(ck.field(m, "phases", where), f"{where}.phases")
        for name, ends in phases.items():
            ends = ck.seq(ends, f"{where}.phases.{clip(name)}")
            if len(ends) != 2 or not all(
                isinstance(k, int) and not isinstance(k, bool) and 0 <= k < len(path) for k in ends
            ):
                raise ck.fail(
                    f"{where}.phases.{clip(name)}",
                    f"expected [first, last] waypoint indices in 0..{len(path) - 1},"
                    f" got {excerpt(ends)}",
                )
        ck.number(ck.field(m, "length", where), f"{where}.length", low=0.0)
        ck.number(ck.field(m, "duration", where), f"{where}.duration", low=0.0)
        return cls(
            **common,  # type: ignore[arg-type]
            path=tuple(tuple(q) for q in path),
            times=tuple(times),
            velocities=tuple(tuple(v) for v in vels),
            phases={k: tuple(v) for k, v in phases.items()},  # type: ignore[misc]
            length=m["length"],
            duration=m["duration"],
            extra=cls.unknown_keys(m),
        )


def _tuples(v: Any) -> Any:
    """A JSON list (of lists) as tuples; anything else as it is."""
    return tuple(_tuples(x) for x in v) if isinstance(v, list) else v


@dataclass(frozen=True)
class ReachSummaryRecord(Record):
    """The reach planner's summary of a plan (the module docs give the fields): the
    ``settings`` (every ReachSettings field), the counts ``tried``, ``found`` and ``no_path``,
    ``median_planning_time`` (s; null when none was tried), ``median_length`` (rad; null when
    no path was found) and wall ``seconds`` (s). None: not recorded."""

    NULLABLE: ClassVar[tuple[str, ...]] = ("median_planning_time", "median_length")

    settings: Mapping[str, Any] | None = field(default=None, repr=False)
    tried: int = 0
    found: int = 0
    no_path: int = 0
    median_planning_time: float | None = None
    median_length: float | None = None
    seconds: float | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "reach"
    ) -> ReachSummaryRecord:
        """Read and check the top-level ``reach``; raises ResultsError naming the field."""
        ck = checker(check)
        m = ck.mapping(d, where)
        if m.get("settings") is not None:
            ck.mapping(m["settings"], f"{where}.settings")
        tried, found, no_path = (
            ck.count(ck.field(m, k, where), f"{where}.{k}") for k in ("tried", "found", "no_path")
        )
        if found + no_path != tried:
            raise ck.fail(
                where,
                f"expected found + no_path = tried, got {found} + {no_path} and {tried}",
            )
        for key in ("median_planning_time", "median_length", "seconds"):
            if m.get(key) is not None:
                ck.number(m[key], f"{where}.{key}", low=0.0)
        return cls(**{k: m.get(k) for k in cls.schema_keys()}, extra=cls.unknown_keys(m))
