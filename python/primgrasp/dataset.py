"""Read a grasp dataset written by ``primgrasp batch`` (docs/dataset.md): its tables and a
summary (objects, grasps, failures, rates by hand and by object).

    >>> import primgrasp as pg
    >>> d = pg.dataset.load("dataset/")               # pyarrow tables
    >>> d.grasps.num_rows, d.objects.column("error")
    >>> d = pg.dataset.load("dataset/", pandas=True)  # pandas DataFrames
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from primgrasp.batch.schema import GRASP_SCHEMA, OBJECT_SCHEMA
from primgrasp.batch.writer import GRASPS, MANIFEST, OBJECTS, DatasetError, committed_parts
from primgrasp.extras import require

pa = require("pyarrow", "primgrasp.batch and dataset")
pc = require("pyarrow.compute", "primgrasp.batch and dataset")
pq = require("pyarrow.parquet", "primgrasp.batch and dataset")

__all__ = ["Dataset", "load", "read_manifest", "summary"]


@dataclass(frozen=True)
class Dataset:
    """A dataset's tables (pyarrow Tables, or pandas DataFrames when loaded so) and manifest.

    ``objects`` has one row per object and settings, ``grasps`` one row per grasp; they join
    on ``(object_id, settings_key)``."""

    objects: Any
    grasps: Any
    manifest: dict[str, Any]


def read_manifest(root: str | Path) -> dict[str, Any] | None:
    """The manifest of the dataset at ``root``, None when it has none yet."""
    p = Path(root) / MANIFEST
    if not p.is_file():
        return None
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DatasetError(f"{p}: not a dataset manifest: {e}") from e
    if not isinstance(doc, dict) or doc.get("format") != "primgrasp-dataset":
        raise DatasetError(f"{p}: format: expected 'primgrasp-dataset'")
    return doc


def _read(folder: Path, parts: list[str], schema: pa.Schema) -> pa.Table:
    files = [folder / p for p in parts if (folder / p).is_file()]
    if not files:
        return schema.empty_table()
    return pq.ParquetDataset(files, schema=schema).read()


def load(root: str | Path, *, pandas: bool = False) -> Dataset:
    """The committed tables of the dataset at ``root``, objects in input order, grasps by
    object then rank. Parts of a chunk killed before its commit are left out."""
    r = Path(root)
    manifest = read_manifest(r)
    if manifest is None:
        raise DatasetError(f"{r}: not a dataset (no {MANIFEST})")
    parts = committed_parts(r)
    objects = _read(r / OBJECTS, parts, OBJECT_SCHEMA)
    grasps = _read(r / GRASPS, parts, GRASP_SCHEMA)
    objects = objects.sort_by([("input_index", "ascending"), ("settings_key", "ascending")])
    grasps = grasps.sort_by(
        [("object_id", "ascending"), ("settings_key", "ascending"), ("rank", "ascending")]
    )
    if pandas:
        return Dataset(objects.to_pandas(), grasps.to_pandas(), manifest)
    return Dataset(objects, grasps, manifest)


def summary(root: str | Path) -> dict[str, Any]:
    """Counts of the dataset at ``root``: objects, grasps, failures (with their errors), and
    per hand the objects, the grasps, the share of objects with at least one grasp and the
    force-closure rate (force-closure grasps per tested candidate); per object the same."""
    d = load(root)
    o = d.objects
    ok = pc.is_null(o["error"])
    by_hand: dict[str, dict[str, Any]] = {}
    rows = o.select(
        ["hand", "object_id", "name", "input", "tested", "force_closure", "grasps", "error"]
    ).to_pylist()
    for row in rows:
        h = by_hand.setdefault(
            row["hand"],
            {
                "objects": 0,
                "failed": 0,
                "grasps": 0,
                "tested": 0,
                "force_closure": 0,
                "with_grasps": 0,
            },
        )
        h["objects"] += 1
        if row["error"] is not None:
            h["failed"] += 1
            continue
        h["grasps"] += row["grasps"]
        h["tested"] += row["tested"]
        h["force_closure"] += row["force_closure"]
        h["with_grasps"] += int(row["grasps"] > 0)
    for h in by_hand.values():
        planned = h["objects"] - h["failed"]
        h["objects_with_grasps"] = h["with_grasps"] / planned if planned else None
        h["force_closure_rate"] = h["force_closure"] / h["tested"] if h["tested"] else None
        h["grasps_per_object"] = h["grasps"] / planned if planned else None
    return {
        "objects": len(set(o["object_id"].to_pylist())),
        "rows": o.num_rows,
        "grasps": d.grasps.num_rows,
        "failed": int(pc.sum(pc.invert(ok)).as_py() or 0),
        "failures": [r for r in rows if r["error"] is not None],
        "by_hand": by_hand,
        "by_object": [r for r in rows if r["error"] is None],
        "manifest": d.manifest,
    }
