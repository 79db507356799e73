"""The dataset on disk, written by the driver alone: part files appended atomically, so that a
batch killed at any moment (SIGKILL, power loss) loses at most the objects in flight and never
corrupts what was written before.

Layout (docs/dataset.md)::

    DATASET/manifest.json                   version, settings, inputs, runs with start/end
    DATASET/objects.parquet/part-NNNNNN.parquet   one row per object and settings
    DATASET/grasps.parquet/part-NNNNNN.parquet    one row per grasp
    DATASET/results/OBJECT_ID-SETTINGS_KEY.json   the full results (``--results``)

``grasps.parquet`` and ``objects.parquet`` are folders of parts, which pyarrow, pandas,
polars, DuckDB and Spark read as one table. A chunk is committed by renames: its grasp part
first, then its object part; a part is written under a hidden temporary name (pyarrow and the
others skip names starting with '.') and renamed into place. A grasp part without its object
part is a chunk killed between the two renames: readers ignore it and the next writer removes
it, and its objects are planned again.
"""

from __future__ import annotations

import datetime as dt
import fcntl
import os
import re
from pathlib import Path
from typing import Any

from primgrasp.batch.job import ObjectOutcome
from primgrasp.batch.schema import DATASET_FORMAT_VERSION, OBJECT_SCHEMA
from primgrasp.errors import ResultsError
from primgrasp.extras import require
from primgrasp.results import write_json_atomic

pa = require("pyarrow", "primgrasp.batch and dataset")
pq = require("pyarrow.parquet", "primgrasp.batch and dataset")

__all__ = ["DatasetError", "DatasetWriter", "committed_parts", "now"]

MANIFEST = "manifest.json"
GRASPS = "grasps.parquet"
OBJECTS = "objects.parquet"
RESULTS = "results"
_PART = re.compile(r"part-(\d{6,})\.parquet")


class DatasetError(ResultsError):
    """A dataset folder that cannot be written or read; the message names it."""


def now() -> str:
    """The time now, ISO 8601 in UTC."""
    return dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")


def committed_parts(root: Path) -> list[str]:
    """The names of the committed parts (those with an object part), in order."""
    folder = root / OBJECTS
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if _PART.fullmatch(p.name))


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _write_part(table: pa.Table, folder: Path, name: str) -> None:
    tmp = folder / f".{name}.{os.getpid()}.tmp"
    with open(tmp, "wb") as f:
        pq.write_table(table, f, compression="zstd")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, folder / name)


class DatasetWriter:
    """Appends chunks of objects to a dataset folder; holds a lock on it while open, so that two
    batches never write one dataset."""

    def __init__(self, root: str | Path, *, resume: bool) -> None:
        self.root = Path(root)
        if self.root.exists() and not self.root.is_dir():
            raise DatasetError(f"{self.root}: exists and is not a folder")
        had = committed_parts(self.root) if self.root.is_dir() else []
        if had and not resume:
            raise DatasetError(
                f"{self.root}: already holds a dataset ({len(had)} parts); give --resume to"
                " continue it, or another folder"
            )
        for sub in (GRASPS, OBJECTS, RESULTS):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
        self._lock = open(self.root / ".lock", "w")  # (held until close)
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError as e:
            self._lock.close()
            raise DatasetError(f"{self.root}: another batch is writing this dataset") from e
        self._clean()
        parts = committed_parts(self.root)
        self.next = 1 + max((int(_PART.fullmatch(p).group(1)) for p in parts), default=0)  # type: ignore[union-attr]

    def _clean(self) -> None:
        """Remove temporaries and grasp parts whose chunk was never committed."""
        done = set(committed_parts(self.root))
        for sub in (GRASPS, OBJECTS, RESULTS):
            for p in (self.root / sub).iterdir():
                orphan = sub == GRASPS and _PART.fullmatch(p.name) and p.name not in done
                if p.name.endswith(".tmp") or orphan:
                    p.unlink()

    def done_keys(self) -> set[tuple[str, str]]:
        """(mesh_hash, settings_key) of every object already recorded, failed ones included."""
        parts = [self.root / OBJECTS / p for p in committed_parts(self.root)]
        if not parts:
            return set()
        t = pq.ParquetDataset(parts, schema=OBJECT_SCHEMA).read(
            columns=["mesh_hash", "settings_key"]
        )
        return set(zip(t["mesh_hash"].to_pylist(), t["settings_key"].to_pylist(), strict=True))

    def write(self, chunk: list[ObjectOutcome]) -> None:
        """Commit a chunk of objects: results files, then the grasp part, then the object part."""
        if not chunk:
            return
        for o in chunk:
            if o.results_json is not None:
                name = f"{o.task.object_id}-{o.row['settings_key']}.json"
                path = self.root / RESULTS / name
                tmp = path.with_name(f".{name}.{os.getpid()}.tmp")
                tmp.write_text(o.results_json, encoding="utf-8")
                os.replace(tmp, path)
        name = f"part-{self.next:06d}.parquet"
        grasps = pa.concat_tables([o.grasps for o in chunk])
        if grasps.num_rows:
            _write_part(grasps, self.root / GRASPS, name)
            _fsync_dir(self.root / GRASPS)
        objects = pa.Table.from_pylist([o.row for o in chunk], schema=OBJECT_SCHEMA)
        _write_part(objects, self.root / OBJECTS, name)
        _fsync_dir(self.root / OBJECTS)
        self.next += 1

    def write_manifest(self, doc: dict[str, Any]) -> None:
        write_json_atomic(self.root / MANIFEST, doc)

    def read_manifest(self) -> dict[str, Any] | None:
        from primgrasp.dataset import read_manifest

        return read_manifest(self.root)

    def close(self) -> None:
        self._lock.close()


def manifest_base() -> dict[str, Any]:
    from primgrasp._core import __version__

    return {
        "format": "primgrasp-dataset",
        "format_version": DATASET_FORMAT_VERSION,
        "primgrasp_version": __version__,
    }
