"""The dataset's Parquet schemas: one row per grasp (``grasps.parquet``) and one per object
and settings (``objects.parquet``); docs/dataset.md describes every column.

Units: metres, radians, seconds; quaternions (w, x, y, z); poses and contacts in the object
frame, contact normals into the object. Columns named in ``TIMING_COLUMNS`` vary from run to
run; every other column is the same for the same inputs and settings, whatever the engine.
"""

from __future__ import annotations

from primgrasp.extras import require
from primgrasp.typed import OUTCOMES

pa = require("pyarrow", "primgrasp.batch and dataset")

__all__ = [
    "DATASET_FORMAT_VERSION",
    "GRASP_SCHEMA",
    "OBJECT_SCHEMA",
    "OUTCOME_COLUMNS",
    "TIMING_COLUMNS",
]

#: The dataset layout's version (manifest.json's ``format_version``).
DATASET_FORMAT_VERSION = 1

_VEC3 = pa.list_(pa.float64(), 3)
_QUAT = pa.list_(pa.float64(), 4)

CONTACT = pa.struct(
    [
        ("link", pa.string()),
        ("body", pa.string()),
        ("point", _VEC3),
        ("normal", _VEC3),
        ("friction", pa.float64()),
    ]
)

PRIMITIVE = pa.struct(
    [
        ("type", pa.string()),
        ("dims", pa.list_(pa.float64())),  # box (x, y, z) extents; sphere (r,); cyl/cone (r, h)
        ("position", _VEC3),
        ("wxyz", _QUAT),
    ]
)

GRASP_SCHEMA = pa.schema(
    [
        ("object_id", pa.string()),
        ("mesh", pa.string()),
        ("settings_key", pa.string()),
        ("hand", pa.string()),
        ("rank", pa.int32()),
        ("candidate", pa.int32()),
        ("preshape", pa.string()),
        ("primitive", pa.int32()),
        ("primitive_type", pa.string()),
        ("position", _VEC3),
        ("wxyz", _QUAT),
        ("joints", pa.map_(pa.string(), pa.float64())),
        ("quality_measure", pa.string()),
        ("quality", pa.float64()),
        ("contacts", pa.list_(CONTACT)),
        ("backoff_steps", pa.int32()),
        ("outcome", pa.string()),
        ("validation_verdict", pa.string()),
        ("validation_margins", pa.map_(pa.string(), pa.float64())),
        ("validation", pa.string()),  # the whole verdict as JSON
    ]
)

#: Per-outcome candidate counts, one column per outcome (``n_ok``, ``n_start_collision``...).
OUTCOME_COLUMNS: tuple[str, ...] = tuple(f"n_{o}" for o in OUTCOMES)

OBJECT_SCHEMA = pa.schema(
    [
        ("object_id", pa.string()),
        ("input_index", pa.int32()),
        ("input", pa.string()),
        ("kind", pa.string()),
        ("mesh", pa.string()),
        ("mesh_hash", pa.string()),
        ("settings_key", pa.string()),
        ("name", pa.string()),
        ("hand", pa.string()),
        ("density", pa.string()),
        ("material", pa.string()),
        ("mass", pa.float64()),
        ("scale", pa.float64()),
        ("primitives", pa.list_(PRIMITIVE)),
        ("fitted", pa.bool_()),
        ("fit_iou", pa.float64()),
        ("fit_surface_fraction", pa.float64()),
        ("tested", pa.int32()),
        ("force_closure", pa.int32()),
        *((c, pa.int32()) for c in OUTCOME_COLUMNS),
        ("grasps", pa.int32()),
        ("validated", pa.bool_()),
        ("error", pa.string()),
        ("warnings", pa.list_(pa.string())),
        ("seconds_load", pa.float64()),
        ("seconds_fit", pa.float64()),
        ("seconds_plan", pa.float64()),
        ("seconds_validate", pa.float64()),
        ("seconds_total", pa.float64()),
        ("worker", pa.string()),
    ]
)

#: Columns that vary between runs of the same inputs and settings (times, where it ran).
TIMING_COLUMNS: tuple[str, ...] = (
    "seconds_load",
    "seconds_fit",
    "seconds_plan",
    "seconds_validate",
    "seconds_total",
    "worker",
)
