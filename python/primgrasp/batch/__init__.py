"""Grasp datasets in batch: many objects planned on a local process pool or a Ray cluster,
written as Parquet (docs/dataset.md).

    >>> import primgrasp as pg
    >>> report = pg.batch.run(["meshes/", "scenes/*.yaml"], "dataset/", hand="parallel_jaw")
    >>> tables = pg.dataset.load("dataset/")          # .objects, .grasps (pyarrow)

One concept per module: ``inputs`` (what the inputs name, content hashes), ``settings`` (what
decides the rows, the resume key), ``job`` (one object on a worker), ``schema`` (the Parquet
columns), ``writer`` (atomic parts and the manifest), ``local`` and ``ray_pool`` (the engines),
``progress`` (the bar), ``validation`` (the hook to ``primgrasp.validate``), ``runner`` (``run``).
"""

from primgrasp.batch.inputs import InputError, ObjectTask, expand_inputs
from primgrasp.batch.job import ObjectOutcome, plan_object
from primgrasp.batch.runner import BatchReport, run
from primgrasp.batch.schema import GRASP_SCHEMA, OBJECT_SCHEMA, TIMING_COLUMNS
from primgrasp.batch.settings import BatchSettings
from primgrasp.batch.validation import validation_columns
from primgrasp.batch.writer import DatasetError

__all__ = [
    "GRASP_SCHEMA",
    "OBJECT_SCHEMA",
    "TIMING_COLUMNS",
    "BatchReport",
    "BatchSettings",
    "DatasetError",
    "InputError",
    "ObjectOutcome",
    "ObjectTask",
    "expand_inputs",
    "plan_object",
    "run",
    "validation_columns",
]
