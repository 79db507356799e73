"""One object's job, as a worker runs it: load, fit when it has no primitives, plan with one
thread, validate when asked, and return its rows. Any failure is the object's error (with the
stage it happened in); the job itself never raises, so one object never stops a batch.

The job is a plain function of picklable values (an ``ObjectTask`` and ``BatchSettings``) and
returns an ``ObjectOutcome``: the local process pool and Ray run the same code.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import socket
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from primgrasp.batch.inputs import ObjectTask
from primgrasp.batch.schema import GRASP_SCHEMA, OBJECT_SCHEMA, OUTCOME_COLUMNS
from primgrasp.batch.settings import BatchSettings
from primgrasp.batch.validation import validate_result, validation_columns
from primgrasp.extras import require
from primgrasp.typed import OUTCOMES

pa = require("pyarrow", "primgrasp.batch and dataset")

__all__ = ["ObjectOutcome", "plan_object"]


@dataclass(frozen=True)
class ObjectOutcome:
    """What a worker returns: the object's row (a dict of ``OBJECT_SCHEMA``'s columns), its
    grasp rows (a table of ``GRASP_SCHEMA``) and, with ``--results``, the results JSON."""

    task: ObjectTask
    row: dict[str, Any]
    grasps: pa.Table
    results_json: str | None = None

    @property
    def failed(self) -> bool:
        return self.row["error"] is not None


@functools.cache
def _hand(name: str, profile: str | None) -> Any:
    from primgrasp.hands import load_hand

    return load_hand(name, profile)


class _Deadline:
    """The plan's progress callback: raises TimeoutError once ``seconds`` have passed since
    ``start`` (the core then stops between candidates)."""

    def __init__(self, start: float, seconds: float | None) -> None:
        self.end = None if seconds is None else start + seconds
        self.seconds = seconds

    def check(self, what: str) -> None:
        if self.end is not None and time.perf_counter() > self.end:
            raise TimeoutError(f"{what} ran past the {self.seconds:g} s timeout")

    def __call__(self, done: int, total: int) -> None:
        self.check(f"the plan ({done} of {total} candidates tested)")


def _materialise(task: ObjectTask, folder: Path) -> Path:
    """Write a task's payload into ``folder``; returns the input's path there. A scene's mesh
    keeps its file name, and the copied scene names it so."""
    assert task.payload is not None
    src = Path(task.path)
    if task.kind == "scene" and "mesh" in task.payload and task.mesh_path is not None:
        import yaml

        mesh = folder / Path(task.mesh_path).name
        mesh.write_bytes(task.payload["mesh"])
        doc = yaml.safe_load(task.payload["input"].decode("utf-8"))
        doc["object"]["mesh"] = mesh.name
        p = folder / src.name
        p.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
        return p
    p = folder / src.name
    p.write_bytes(task.payload["input"])
    return p


def _primitive_rows(prims: Any) -> list[dict[str, Any]]:
    return [
        {"type": p.type, "dims": list(p.dims), "position": list(p.position), "wxyz": list(p.wxyz)}
        for p in prims
    ]


def grasp_table(
    result: Any,
    task: ObjectTask,
    settings_key: str,
    hand: str,
    quality: str,
    verdicts: list[dict[str, Any]] | None,
) -> pa.Table:
    """The grasp rows of a plan: its ranked force-closure grasps, best first."""
    prims = result.scene.object.primitives or ()
    cols: dict[str, list[Any]] = {f.name: [] for f in GRASP_SCHEMA}
    for rank, g in enumerate(result.grasps):
        c = result.candidates[g.candidate]
        cols["rank"].append(rank)
        cols["candidate"].append(g.candidate)
        cols["preshape"].append(c.preshape)
        cols["primitive"].append(c.primitive)
        cols["primitive_type"].append(prims[c.primitive].type)
        cols["position"].append(list(g.position))
        cols["wxyz"].append(list(g.wxyz))
        cols["joints"].append(list(g.joints.items()))
        cols["quality"].append(g.quality)
        cols["contacts"].append(
            [
                {
                    "link": k.link,
                    "body": k.body,
                    "point": list(k.point),
                    "normal": list(k.normal),
                    "friction": k.friction,
                }
                for k in g.contacts
            ]
        )
        cols["backoff_steps"].append(g.backoff_steps)
        cols["outcome"].append(g.outcome)
    n = len(result.grasps)
    for name, value in (
        ("object_id", task.object_id),
        ("mesh", task.mesh_path),
        ("settings_key", settings_key),
        ("hand", hand),
        ("quality_measure", quality),
    ):
        cols[name] = [value] * n
    cols.update(validation_columns(verdicts if verdicts is not None else [None] * n))
    return pa.Table.from_pydict(cols, schema=GRASP_SCHEMA)


def base_row(task: ObjectTask, settings: BatchSettings, key: str) -> dict[str, Any]:
    row: dict[str, Any] = {f.name: None for f in OBJECT_SCHEMA}
    row.update(
        object_id=task.object_id,
        input_index=task.index,
        input=task.path,
        kind=task.kind,
        mesh=task.mesh_path,
        mesh_hash=task.mesh_hash,
        settings_key=key,
        density=settings.density,
        fitted=False,
        validated=False,
        warnings=[],
        worker=f"{socket.gethostname()}:{os.getpid()}",
    )
    return row


def plan_object(task: ObjectTask, settings: BatchSettings, key: str) -> ObjectOutcome:
    """Plan one object (see the module's doc); never raises."""
    t0 = time.perf_counter()
    deadline = _Deadline(t0, settings.timeout)
    row = base_row(task, settings, key)
    stage = "load"
    grasps = GRASP_SCHEMA.empty_table()
    results_json = None
    tmp = tempfile.TemporaryDirectory(prefix="primgrasp-batch-") if task.payload else None
    caught: list[warnings.WarningMessage] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            stage = "hand"
            hand = _hand(settings.hand, settings.hand_profile)
            row["hand"] = hand.name
            stage = "load"
            path = _materialise(task, Path(tmp.name)) if tmp else Path(task.path)
            t = time.perf_counter()
            if task.kind == "scene":
                from primgrasp.scene import load_scene

                scene = load_scene(path)
                row["seconds_load"] = time.perf_counter() - t
            else:
                from primgrasp.fitting import scene_from_mesh
                from primgrasp.scene import load_mesh

                load_mesh(path)  # (a bad mesh is a load error, before the fit reads it again)
                stage = "fit"
                scene, model = scene_from_mesh(
                    path,
                    material=settings.material,
                    tolerance=settings.fit_tolerance,
                    min_size=settings.fit_min_size,
                    seed=settings.fit_seed,
                )
                row.update(
                    fitted=True,
                    fit_iou=model.score.iou,
                    fit_surface_fraction=model.score.surface_fraction,
                    seconds_fit=time.perf_counter() - t,
                )
                deadline.check("the fit")
            o = scene.object
            row.update(
                name=o.name,
                material=o.material,
                mass=o.mass,
                scale=o.mesh_scale,
                primitives=_primitive_rows(o.primitives),
            )
            stage = "plan"
            from primgrasp.api import plan

            t = time.perf_counter()
            result = plan(
                scene,
                hand=hand,
                density=settings.density,
                quality=settings.quality,
                threads=1,
                progress=deadline,
                max_candidates=settings.max_candidates,
            )
            row["seconds_plan"] = time.perf_counter() - t
            s = result.summary
            row.update(tested=s.tested, force_closure=s.force_closure, grasps=len(result.grasps))
            for col, outcome in zip(OUTCOME_COLUMNS, OUTCOMES, strict=True):
                row[col] = int(s.outcomes.get(outcome, 0))
            verdicts = None
            if settings.validate:
                stage = "validate"
                t = time.perf_counter()
                result, verdicts = validate_result(result, settings.validate_protocol)
                row.update(validated=True, seconds_validate=time.perf_counter() - t)
            stage = "rows"
            # The driver's paths, not a payload's temporary copies (a scene of a built-in
            # object names no mesh file: its record keeps example:NAME).
            rec = result.scene
            if task.mesh_path is not None:
                rec = dataclasses.replace(
                    rec, object=dataclasses.replace(rec.object, mesh=task.mesh_path)
                )
            result = dataclasses.replace(result, scene=dataclasses.replace(rec, source=task.path))
            grasps = grasp_table(result, task, key, hand.name, settings.quality, verdicts)
            if settings.results:
                batch = {"batch": {"object_id": task.object_id, "settings_key": key}}
                doc = dataclasses.replace(result, extra=batch).to_dict()
                results_json = json.dumps(doc, indent=1)
    except Exception as e:  # recorded as the object's error, with its stage: the batch goes on
        text = " ".join(str(e).split()) or type(e).__name__
        if tmp is not None:
            text = text.replace(tmp.name, str(Path(task.path).parent))
        known = (ValueError, OSError, TimeoutError)
        row["error"] = (
            f"{stage}: {text}" if isinstance(e, known) else (f"{stage}: {type(e).__name__}: {text}")
        )
        grasps = GRASP_SCHEMA.empty_table()
        results_json = None
    finally:
        if tmp is not None:
            row["warnings"] = [
                str(w.message).replace(tmp.name, str(Path(task.path).parent)) for w in caught
            ]
            tmp.cleanup()
        else:
            row["warnings"] = [str(w.message) for w in caught]
    if row["hand"] is None:
        row["hand"] = settings.hand
    row["seconds_total"] = time.perf_counter() - t0
    # (the payload stays here: the driver has the files)
    return ObjectOutcome(dataclasses.replace(task, payload=None), row, grasps, results_json)
