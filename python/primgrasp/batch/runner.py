"""``run``: plan every object of a batch on one engine and write the dataset (driver side).

The driver expands the inputs, skips what a resumed dataset already holds (same content hash
and settings key), hands the rest to the local pool or to Ray, and commits outcomes in small
chunks as they arrive: every ``chunk_objects`` objects or ``chunk_seconds``, whichever comes
first, and whatever has arrived when the batch ends or is interrupted.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from primgrasp.batch.inputs import ObjectTask, expand_inputs
from primgrasp.batch.job import ObjectOutcome
from primgrasp.batch.local import default_workers, run_local
from primgrasp.batch.progress import BatchProgress
from primgrasp.batch.ray_pool import run_ray
from primgrasp.batch.settings import BatchSettings
from primgrasp.batch.validation import require_validate
from primgrasp.batch.writer import DatasetWriter, manifest_base, now

__all__ = ["BatchReport", "run"]


@dataclass(frozen=True)
class BatchReport:
    """What a run did: objects ``planned`` (failures included), ``skipped`` (already in the
    dataset), ``failed``, ``grasps`` written, wall ``seconds``, and the dataset folder."""

    out: Path
    objects: int
    planned: int
    skipped: int
    failed: int
    grasps: int
    seconds: float
    engine: str


def _engine(
    todo: list[ObjectTask],
    settings: BatchSettings,
    key: str,
    workers: int,
    ray: bool | str | None,
    ship: str | None,
) -> tuple[Any, str]:
    if ray is None or ray is False:
        return run_local(todo, settings, key, workers=workers), f"local, {workers} workers"
    address = None if ray is True or ray == "local" else str(ray)
    ship_bytes = (address is not None) if ship is None else ship == "bytes"
    it = run_ray(todo, settings, key, address=address, num_cpus=workers, ship_bytes=ship_bytes)
    where = "a local instance" if address is None else address
    return it, f"ray ({where}{', files as bytes' if ship_bytes else ''})"


def run(
    inputs: Sequence[str | Path] | str | Path,
    out: str | Path,
    *,
    hand: str = "barrett_bh8",
    hand_profile: str | None = None,
    density: str = "default",
    quality: str = "epsilon_l1",
    material: str = "plastic",
    validate: bool = False,
    validate_protocol: str | None = None,
    workers: int | None = None,
    ray: bool | str | None = None,
    ship: str | None = None,
    resume: bool = False,
    results: bool = False,
    timeout: float | None = 600.0,
    progress: bool = False,
    chunk_objects: int = 32,
    chunk_seconds: float = 1.0,
) -> BatchReport:
    """Plan grasps of every object ``inputs`` name and write the dataset ``out``.

    Args:
        inputs: mesh files, folders (searched for OBJ, STL, PLY, OFF, GLB), glob patterns,
            text files of paths, scene files (``primgrasp.batch.inputs``). A mesh is fitted
            with primitives first; a scene file brings its own.
        out: the dataset folder (``primgrasp.dataset.load`` reads it).
        hand, hand_profile, density, quality, material, validate, validate_protocol,
            timeout, results: every object's settings (``BatchSettings``).
        workers: processes of the local pool (default one per core), or the CPUs of a local
            Ray instance.
        ray: None for the local pool; True or ``"local"`` for a local Ray instance; else a
            Ray cluster's address.
        ship: ``"paths"`` or ``"bytes"``: how workers get the files (default: bytes for a
            cluster address, paths otherwise).
        resume: continue a dataset: objects already in it with the same settings are skipped;
            without it, a folder that holds a dataset is an error.
        progress: show a progress bar on stderr.
        chunk_objects, chunk_seconds: commit at least this often.

    Raises:
        InputError: an input names nothing.
        DatasetError: ``out`` holds a dataset and ``resume`` is false, or is locked.
        ValueError: a setting out of range.
    """
    t0 = time.perf_counter()
    settings = BatchSettings(
        hand=str(hand),
        hand_profile=None if hand_profile is None else str(hand_profile),
        density=density,
        quality=quality,
        material=material,
        validate=validate,
        validate_protocol=validate_protocol,
        timeout=timeout,
        results=results,
    )
    if settings.validate:
        require_validate()
    if workers is not None and workers < 1:
        raise ValueError(f"workers: must be >= 1, got {workers}")
    if ship not in (None, "paths", "bytes"):
        raise ValueError(f"ship: expected 'paths' or 'bytes', got {ship!r}")
    key = settings.key()
    tasks = expand_inputs(list(inputs) if not isinstance(inputs, str | Path) else [inputs])
    writer = DatasetWriter(out, resume=resume)
    try:
        done = writer.done_keys() if resume else set()
        todo = [t for t in tasks if (t.mesh_hash, key) not in done]
        n_workers = workers or default_workers()
        engine, engine_text = _engine(todo, settings, key, n_workers, ray, ship)
        manifest = writer.read_manifest() or {
            **manifest_base(),
            "started": now(),
            "runs": [],
            "failures": [],
        }
        run_doc: dict[str, Any] = {
            "started": now(),
            "finished": None,
            "settings": settings.to_dict(),
            "settings_key": key,
            "engine": engine_text,
            "inputs": [str(i) for i in ([inputs] if isinstance(inputs, str | Path) else inputs)],
            "files": [t.path for t in tasks],
            "resumed": bool(resume and done),
        }
        manifest.update(
            settings=run_doc["settings"],
            settings_key=key,
            inputs=run_doc["inputs"],
            files=run_doc["files"],
            finished=None,
        )
        manifest["runs"].append(run_doc)
        writer.write_manifest(manifest)
        counts = {"planned": 0, "failed": 0, "grasps": 0}
        chunk: list[ObjectOutcome] = []
        last = time.monotonic()
        try:
            with BatchProgress(len(todo), enabled=progress) as bar:
                for o in engine:
                    chunk.append(o)
                    counts["planned"] += 1
                    counts["failed"] += int(o.failed)
                    counts["grasps"] += o.grasps.num_rows
                    if o.failed:
                        manifest["failures"].append(
                            {
                                "object_id": o.task.object_id,
                                "input": o.task.path,
                                "settings_key": key,
                                "error": o.row["error"],
                            }
                        )
                    bar.advance(o.grasps.num_rows, o.failed)
                    if len(chunk) >= chunk_objects or time.monotonic() - last >= chunk_seconds:
                        writer.write(chunk)
                        chunk, last = [], time.monotonic()
        finally:
            writer.write(chunk)  # (what has arrived, on Ctrl-C too)
            run_doc.update(
                finished=now(),
                skipped=len(tasks) - len(todo),
                **counts,
                interrupted=counts["planned"] < len(todo),
            )
            manifest["finished"] = run_doc["finished"]
            writer.write_manifest(manifest)
    finally:
        writer.close()
    return BatchReport(
        Path(out),
        len(tasks),
        counts["planned"],
        len(tasks) - len(todo),
        counts["failed"],
        counts["grasps"],
        time.perf_counter() - t0,
        engine_text,
    )
