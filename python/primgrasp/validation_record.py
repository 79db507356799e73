"""The physics check (``primgrasp.validate``, docs/validation.md) as a results file records it:
typed, frozen records whose JSON form is the results schema's ``validation`` section and each
grasp's ``validation`` verdict (README.md, "Results files").

::

    ValidationRecord          the top-level ``validation``
      protocol                every parameter of the protocol (validate.Protocol.to_dict)
      validated, held         counts of grasps
      pass_rate               held / validated (None: none validated)
      setup_seconds, seconds  wall time (s) of building the scene and of simulating
      object_pieces           the object's convex pieces in MuJoCo
      mujoco_version
      rank_by                 ``held``: the grasps are listed held first (None: by quality)

    VerdictRecord             a grasp's ``validation``
      held, reason            the verdict (``held``, ``start_penetration``, ``moved``, ``turned``)
      margin                  the worst push's margin (> 0 iff held)
      start_penetration       m, the deepest hand-object penetration at the start
      squeeze                 SqueezeRecord: displacement (m), rotation (rad) after the squeeze
      pushes                  PushRecord each: direction, displacement (m), rotation (rad),
                              seconds (simulated), frames (the object's poses, for the viewer)

``to_dict`` gives the JSON form exactly as results files are written (the keys in the schema's
order, the values as recorded); ``from_dict`` reads it back with errors that name the file and
the field (``results.json: grasps[0].validation.held: expected true or false, got 1``). A field
a file does not record is None and is not written back; unknown keys are kept, in ``extra``,
and written back after the known ones.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from primgrasp.excerpt import excerpt
from primgrasp.record_check import Record, RecordCheck, checker

__all__ = ["RANK_BY", "PushRecord", "SqueezeRecord", "ValidationRecord", "VerdictRecord"]

#: How the grasps of a results file may be ranked: by quality, or held first (then quality).
RANK_BY = ("quality", "held")

#: The numbers in a push's frame: the object body's position (3) and quaternion (w, x, y, z).
FRAME_SIZE = 7


@dataclass(frozen=True)
class SqueezeRecord(Record):
    """The object's ``displacement`` (m) and ``rotation`` (rad) after the squeeze, from where
    it started."""

    displacement: float | None = None
    rotation: float | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "squeeze"
    ) -> SqueezeRecord:
        ck = checker(check)
        m = ck.mapping(d, where)
        for key in ("displacement", "rotation"):
            if m.get(key) is not None:
                ck.number(m[key], f"{where}.{key}", low=0.0)
        return cls(m.get("displacement"), m.get("rotation"), cls.unknown_keys(m))


@dataclass(frozen=True)
class PushRecord(Record):
    """One push: its ``direction`` (``+x`` ... ``-z``, object frame), the object's
    ``displacement`` (m) and ``rotation`` (rad) at its end, the ``seconds`` simulated, and
    ``frames``: the object body's pose ``(x, y, z, w, qx, qy, qz)`` (m; object frame) at the
    push's start and then evenly in time (validate.Push). None: not recorded."""

    direction: str
    displacement: float
    rotation: float
    seconds: float | None = None
    frames: tuple[tuple[float, ...], ...] | None = field(default=None, repr=False)
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "push"
    ) -> PushRecord:
        ck = checker(check)
        m = ck.mapping(d, where)
        direction = ck.text(ck.field(m, "direction", where), f"{where}.direction")
        for key in ("displacement", "rotation"):
            ck.number(ck.field(m, key, where), f"{where}.{key}", low=0.0)
        if m.get("seconds") is not None:
            ck.number(m["seconds"], f"{where}.seconds", low=0.0)
        frames = m.get("frames")
        if frames is not None:
            w = f"{where}.frames"
            for i, f in enumerate(ck.seq(frames, w)):
                ck.vector(f, FRAME_SIZE, f"{w}[{i}]")
            frames = tuple(tuple(f) for f in frames)
        return cls(
            direction,
            m["displacement"],
            m["rotation"],
            m.get("seconds"),
            frames,
            cls.unknown_keys(m),
        )


@dataclass(frozen=True)
class VerdictRecord(Record):
    """A grasp's verdict (validate.Verdict): ``held``; ``reason`` (``held``,
    ``start_penetration``, ``moved`` or ``turned``); ``margin``, the worst push's (> 0 iff
    held); ``start_penetration`` (m); the ``squeeze``; every push. None: not recorded."""

    held: bool
    reason: str
    margin: float
    start_penetration: float | None = None
    squeeze: SqueezeRecord | None = None
    pushes: tuple[PushRecord, ...] = field(default=(), repr=False)
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "validation"
    ) -> VerdictRecord:
        """Read and check a grasp's ``validation``; raises ResultsError naming the field."""
        ck = checker(check)
        m = ck.mapping(d, where)
        held = ck.flag(ck.field(m, "held", where), f"{where}.held")
        reason = ck.text(ck.field(m, "reason", where), f"{where}.reason")
        ck.number(ck.field(m, "margin", where), f"{where}.margin")
        if m.get("start_penetration") is not None:
            ck.number(m["start_penetration"], f"{where}.start_penetration", low=0.0)
        squeeze = m.get("squeeze")
        if squeeze is not None:
            squeeze = SqueezeRecord.from_dict(squeeze, check=ck, where=f"{where}.squeeze")
        w = f"{where}.pushes"
        pushes = tuple(
            PushRecord.from_dict(q, check=ck, where=f"{w}[{i}]")
            for i, q in enumerate(ck.seq(ck.field(m, "pushes", where), w))
        )
        return cls(
            held,
            reason,
            m["margin"],
            m.get("start_penetration"),
            squeeze,
            pushes,
            cls.unknown_keys(m),
        )


@dataclass(frozen=True)
class ValidationRecord(Record):
    """The physics check of a plan's grasps (the module docs give the fields): the
    ``protocol`` (every parameter, as validate.Protocol.to_dict), the counts ``validated`` and
    ``held``, ``pass_rate`` (None, written as null, when none was validated), wall
    ``setup_seconds`` and ``seconds`` (s), ``object_pieces``, ``mujoco_version`` and
    ``rank_by`` (``held``: held grasps listed first). None: not recorded."""

    NULLABLE: ClassVar[tuple[str, ...]] = ("pass_rate",)  # (null: nothing validated)

    protocol: Mapping[str, Any] = field(repr=False)
    validated: int
    held: int
    pass_rate: float | None = None
    setup_seconds: float | None = None
    seconds: float | None = None
    object_pieces: int | None = None
    mujoco_version: str | None = None
    rank_by: str | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def by_held(self) -> bool:
        """Whether the grasps are listed held first (``rank_by`` is ``held``)."""
        return self.rank_by == "held"

    @property
    def protocol_name(self) -> str:
        """The protocol's name (``standard``, ``hard``), ``?`` when not recorded."""
        return str(self.protocol.get("name", "?"))

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "validation"
    ) -> ValidationRecord:
        """Read and check the top-level ``validation``; raises ResultsError naming the field."""
        ck = checker(check)
        m = ck.mapping(d, where)
        ck.mapping(ck.field(m, "protocol", where), f"{where}.protocol")
        validated = ck.count(ck.field(m, "validated", where), f"{where}.validated")
        held = ck.count(ck.field(m, "held", where), f"{where}.held")
        if held > validated:
            raise ck.fail(f"{where}.held", f"expected at most validated ({validated}), got {held}")
        rate = m.get("pass_rate")
        if rate is not None and ck.number(rate, f"{where}.pass_rate", low=0.0) > 1.0:
            raise ck.fail(f"{where}.pass_rate", f"expected a number 0 to 1, got {excerpt(rate)}")
        for key in ("setup_seconds", "seconds"):
            if m.get(key) is not None:
                ck.number(m[key], f"{where}.{key}", low=0.0)
        if m.get("object_pieces") is not None:
            ck.count(m["object_pieces"], f"{where}.object_pieces")
        if m.get("mujoco_version") is not None:
            ck.text(m["mujoco_version"], f"{where}.mujoco_version")
        if m.get("rank_by") is not None:
            ck.one_of(m["rank_by"], RANK_BY, f"{where}.rank_by")
        return cls(**{k: m.get(k) for k in cls.schema_keys()}, extra=cls.unknown_keys(m))
