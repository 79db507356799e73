"""The hook between a batch and physics validation (``primgrasp.validate``, MuJoCo): run it on
a plan's grasps and turn its per-grasp verdicts into the grasp table's validation columns.

Each ranked grasp is validated (one thread: a batch worker plans on one thread too), and its
verdict (``grasps[i].validation`` of a results file: ``held``, ``reason``, ``margin``, the
squeeze and every push's displacement and rotation) becomes the row's columns. The pushes'
animation frames stay in the per-object results JSON (``--results``), not in the table.
"""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = [
    "require_validate",
    "validate_result",
    "validation_columns",
]


def require_validate() -> Any:
    """``primgrasp.validate``: imported here, when a batch validates (MuJoCo loads with it)."""
    from primgrasp.validate import validate

    return validate


def _as_dict(v: Any) -> dict[str, Any]:
    if isinstance(v, dict):
        return v
    if hasattr(v, "to_dict"):
        return v.to_dict()
    raise TypeError(f"primgrasp.validate: expected a dict per grasp, got {type(v).__name__}")


def validate_result(result: Any, protocol: str | None) -> tuple[Any, list[dict[str, Any]]]:
    """Validate every ranked grasp of ``result``: the validated result (the verdicts written in,
    as ``pg.validate`` gives it) and one verdict dict per grasp, in rank order, without the
    pushes' animation frames."""
    fn = require_validate()
    out = fn(result, top=None, protocol=protocol or "standard", workers=1)
    verdicts = []
    for g in out.grasps:
        d = _as_dict(g.validation) if g.validation is not None else None
        if d is None:
            raise ValueError(f"primgrasp.validate: grasp {g.candidate} came back without a verdict")
        pushes = [{k: v for k, v in q.items() if k != "frames"} for q in d.get("pushes", [])]
        d = {**d, "pushes": pushes}
        verdicts.append(d)
    if len(verdicts) != len(result.grasps):
        raise ValueError(
            f"primgrasp.validate: expected {len(result.grasps)} verdicts (one per grasp), got"
            f" {len(verdicts)}"
        )
    return out, verdicts


def _verdict(d: dict[str, Any]) -> str | None:
    if "verdict" in d:
        return str(d["verdict"])
    for key in ("held", "ok", "success"):
        if isinstance(d.get(key), bool):
            return "held" if d[key] else "dropped"
    return None


def validation_columns(verdicts: list[dict[str, Any] | None]) -> dict[str, list[Any]]:
    """The grasp table's ``validation_verdict`` (str), ``validation_margins`` (name -> number:
    every finite number of the verdict, nested names joined by '.', a push named by its
    direction: ``pushes.+x.displacement``) and ``validation`` (the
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
            elif isinstance(v, list):  # pushes: named by their direction where they have one
                for i, x in enumerate(v):
                    key = x.get("direction", i) if isinstance(x, dict) else i
                    walk(x, f"{name}.{key}" if name else str(key))
            elif isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
                margins.append((name, float(v)))

        walk(d, "")
        cols["validation_verdict"].append(_verdict(d))
        cols["validation_margins"].append(margins)
        cols["validation"].append(json.dumps(d, sort_keys=True, default=str))
    return cols
