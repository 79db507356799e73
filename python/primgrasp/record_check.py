"""Field-precise checks of a results document (JSON values as ``json.load`` gives them).

Every error is one ``ResultsError`` line naming the file and the field, with what was expected
and an excerpt of what was found (``results.json: grasps[0].contacts[1].point: expected a list
of 3 finite numbers, got [0, 0]``). The results loader (:mod:`primgrasp.results`) and the scene
records (:mod:`primgrasp.scene_record`, :mod:`primgrasp.validation_record`,
:mod:`primgrasp.reach_record`) read through one :class:`RecordCheck`; :class:`Record` is
their common JSON form (fields in the schema's order, unknown keys kept in ``extra``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import fields
from typing import Any, ClassVar

from primgrasp.errors import ResultsError
from primgrasp.excerpt import excerpt

__all__ = ["UNIT_TOL", "Record", "RecordCheck", "checker", "json_form"]

#: How far from 1 the norm of a recorded unit vector or quaternion may be.
UNIT_TOL: float = 1e-3


def kind(v: Any) -> str:
    """What a JSON value is, for an error message: ``an object``, ``a list``, ``a string``, or
    an excerpt of it."""
    return {dict: "an object", list: "a list", str: "a string"}.get(type(v), excerpt(v))


class RecordCheck:
    """The checks of one document, ``source`` (a file name, or ``<dict>``) naming it in every
    error. Each check returns the value it accepted; ``where`` is the field's path
    (``scene.object.cog``)."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, msg: str) -> ResultsError:
        """The error for ``where`` (raise it)."""
        return ResultsError(f"{self.source}: {where}: {msg}")

    def mapping(self, d: Any, where: str) -> dict[str, Any]:
        if not isinstance(d, dict):
            raise self.fail(where, f"expected an object, got {kind(d)}")
        return d

    def field(self, d: dict[str, Any], key: str, where: str) -> Any:
        """``d[key]``, required."""
        if key not in d:
            raise self.fail(f"{where}.{key}" if where else key, "required")
        return d[key]

    def seq(self, v: Any, where: str) -> list[Any]:
        if not isinstance(v, list):
            raise self.fail(where, f"expected a list, got {kind(v)}")
        return v

    def number(self, v: Any, where: str, *, low: float | None = None, above: bool = False) -> float:
        """A finite number (not a bool) >= ``low`` (> ``low`` when ``above``), as a float."""
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self.fail(where, f"expected a number, got {excerpt(v)}")
        try:
            x = float(v)
        except OverflowError:
            x = math.inf
        if not math.isfinite(x):
            raise self.fail(where, f"expected a finite number, got {excerpt(v)}")
        if low is not None and (x <= low if above else x < low):
            raise self.fail(where, f"expected a number {'>' if above else '>='} {low:g}, got {x:g}")
        return x

    def count(self, v: Any, where: str) -> int:
        """An integer >= 0 (not a bool)."""
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise self.fail(where, f"expected a count (an integer >= 0), got {excerpt(v)}")
        return v

    def text(self, v: Any, where: str) -> str:
        if not isinstance(v, str):
            raise self.fail(where, f"expected a string, got {excerpt(v)}")
        return v

    def flag(self, v: Any, where: str) -> bool:
        if not isinstance(v, bool):
            raise self.fail(where, f"expected true or false, got {excerpt(v)}")
        return v

    def one_of(self, v: Any, names: Sequence[str], where: str) -> str:
        """A string among ``names``."""
        if not isinstance(v, str) or v not in names:
            raise self.fail(where, f"expected one of {', '.join(names)}, got {excerpt(v)}")
        return v

    def texts(self, v: Any, where: str) -> tuple[str, ...]:
        """A list of strings."""
        return tuple(self.text(x, f"{where}[{i}]") for i, x in enumerate(self.seq(v, where)))

    def vector(self, v: Any, n: int, where: str) -> tuple[float, ...]:
        """A list of ``n`` finite numbers, as floats."""
        if not isinstance(v, list) or len(v) != n:
            raise self.fail(where, f"expected a list of {n} finite numbers, got {excerpt(v)}")
        return tuple(self.number(x, f"{where}[{i}]") for i, x in enumerate(v))

    def unit(self, v: Any, n: int, where: str) -> tuple[float, ...]:
        """A unit vector (``n`` = 3) or quaternion (w, x, y, z) (``n`` = 4), its norm within
        ``UNIT_TOL`` of 1."""
        u = self.vector(v, n, where)
        norm = math.sqrt(sum(x * x for x in u))
        if abs(norm - 1.0) > UNIT_TOL:
            what = "a unit quaternion (w, x, y, z)" if n == 4 else "a unit vector"
            raise self.fail(
                where, f"expected {what}, norm within {UNIT_TOL:g} of 1, got {norm:.6g}"
            )
        return u

    def pose(self, v: Any, where: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """A ``{position, wxyz}`` record: (position (3,) m, unit wxyz (4,))."""
        m = self.mapping(v, where)
        pos = self.vector(self.field(m, "position", where), 3, f"{where}.position")
        return pos, self.unit(self.field(m, "wxyz", where), 4, f"{where}.wxyz")


def checker(check: RecordCheck | None) -> RecordCheck:
    """``check``, or one naming the document ``<dict>`` (a record read on its own)."""
    return check if check is not None else RecordCheck("<dict>")


def json_form(v: Any) -> Any:
    """A recorded value in its JSON form: a record (anything with ``to_dict``) by its
    ``to_dict``, a tuple as a list and a mapping as a dict (of JSON forms), anything else as
    it is."""
    if hasattr(v, "to_dict"):
        return v.to_dict()
    if isinstance(v, tuple | list):
        return [json_form(x) for x in v]
    if isinstance(v, Mapping):
        return {k: json_form(x) for k, x in v.items()}
    return v


class Record:
    """The JSON form of a frozen record (a dataclass): its fields in their order (the
    schema's), those not recorded (None) left out unless ``NULLABLE`` names them (then written
    as null), then the unknown keys it was read with (``extra``)."""

    NULLABLE: ClassVar[tuple[str, ...]] = ()
    extra: Mapping[str, Any]

    @classmethod
    def schema_keys(cls) -> tuple[str, ...]:
        """The keys this version knows, in the schema's order."""
        return tuple(f.name for f in fields(cls) if f.name != "extra")  # type: ignore[arg-type]

    @classmethod
    def unknown_keys(cls, m: Mapping[str, Any]) -> dict[str, Any]:
        """The keys of ``m`` this version does not know, as read."""
        known = cls.schema_keys()
        return {k: v for k, v in m.items() if k not in known}

    def to_dict(self) -> dict[str, Any]:
        """The JSON form, as results files write it."""
        out = {}
        for k in self.schema_keys():
            v = getattr(self, k)
            if v is not None or k in self.NULLABLE:
                out[k] = json_form(v)
        out.update(self.extra)
        return out
