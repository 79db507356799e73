"""The hook between a batch and physics validation (``primgrasp.validate``, MuJoCo): run it on
a plan's grasps and turn its per-grasp verdicts into the grasp table's validation columns.

``primgrasp.validate(result, top=None, protocol=...)`` is expected to give one verdict per
ranked grasp, in rank order: a dict (or an object with ``to_dict()``) holding a ``verdict``
(or a boolean ``held``/``ok``) and numeric margins. Until it is part of primgrasp,
``--validate`` stops the batch before it starts with an error that says so.
"""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = [
    "ValidationUnavailableError",
    "require_validate",
    "validate_result",
    "validation_columns",
]


class ValidationUnavailableError(RuntimeError):
    """``--validate`` was asked for and this primgrasp has no ``primgrasp.validate``."""


def require_validate() -> Any:
    """The ``primgrasp.validate`` function, or ValidationUnavailableError saying what is missing."""
    import primgrasp

    fn = getattr(primgrasp, "validate", None)
    if fn is not None and not callable(fn):  # a module of that name: its function
        fn = getattr(fn, "validate", None)
    if fn is None:
        raise ValidationUnavailableError(
            "--validate: this primgrasp has no primgrasp.validate (MuJoCo validation); plan"
            " without --validate, or install a primgrasp that has it"
        )
    return fn


def _as_dict(v: Any) -> dict[str, Any]:
    if isinstance(v, dict):
        return v
    if hasattr(v, "to_dict"):
        return v.to_dict()
    raise TypeError(f"primgrasp.validate: expected a dict per grasp, got {type(v).__name__}")


def validate_result(result: Any, protocol: str | None) -> list[dict[str, Any]]:
    """Validate every ranked grasp of ``result``: one verdict dict per grasp, in rank order."""
    fn = require_validate()
    out = fn(result, top=None) if protocol is None else fn(result, top=None, protocol=protocol)
    per = getattr(out, "grasps", out)
    verdicts = [_as_dict(v) for v in per]
    if len(verdicts) != len(result.grasps):
        raise ValueError(
            f"primgrasp.validate: expected {len(result.grasps)} verdicts (one per grasp), got"
            f" {len(verdicts)}"
        )
    return verdicts


def _verdict(d: dict[str, Any]) -> str | None:
    if "verdict" in d:
        return str(d["verdict"])
    for key in ("held", "ok", "success"):
        if isinstance(d.get(key), bool):
            return "held" if d[key] else "dropped"
    return None


def validation_columns(verdicts: list[dict[str, Any] | None]) -> dict[str, list[Any]]:
    """The grasp table's ``validation_verdict`` (str), ``validation_margins`` (name -> number:
    every finite number of the verdict, nested names joined by '.') and ``validation`` (the
    whole verdict as JSON) columns; None throughout for a grasp not validated."""
    cols: dict[str, list[Any]] = {
        "validation_verdict": [],
        "validation_margins": [],
        "validation": [],
    }
    for d in verdicts:
        if d is None:
            for c in cols.values():
                c.append(None)
            continue
        margins: list[tuple[str, float]] = []

        def walk(v: Any, name: str, margins: list[tuple[str, float]] = margins) -> None:
            if isinstance(v, dict):
                for k, x in v.items():
                    walk(x, f"{name}.{k}" if name else str(k))
            elif isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
                margins.append((name, float(v)))

        walk(d, "")
        cols["validation_verdict"].append(_verdict(d))
        cols["validation_margins"].append(margins)
        cols["validation"].append(json.dumps(d, sort_keys=True, default=str))
    return cols
