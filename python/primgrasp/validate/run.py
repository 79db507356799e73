"""``validate``: simulate a result's grasps and write the verdicts into it.

Each grasp is simulated in the model compiled from exactly the MJCF text ``export-mjcf``
writes for it (about 10 ms a compile), so an exported scene gives the very same numbers.
Grasps run on worker threads (MuJoCo releases the GIL inside ``mj_step``); a grasp's
simulation reads nothing another grasp writes, so the verdicts are the same for any worker
count.
"""

from __future__ import annotations

import dataclasses
import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from primgrasp.extras import require
from primgrasp.results import Grasp, PlanResult
from primgrasp.validate.protocol import Protocol, protocol_named
from primgrasp.validate.setup import Setup, setup_for
from primgrasp.validate.simulate import Verdict, run_protocol
from primgrasp.validation_record import ValidationRecord

__all__ = ["validate", "validate_grasps"]

ProgressCallback = Callable[[int, int], None]


def _simulate(setup: Setup, model: Any, data: Any, grasp: Grasp) -> Verdict:
    s = setup.state(grasp)
    qpos = np.zeros(model.nq)
    for j in setup.moving:
        qpos[model.joint("hand/" + j.name).qposadr[0]] = s.joints[j.name]
    qpos[model.joint("object").qposadr[0] + 3] = 1.0
    return run_protocol(
        model,
        data,
        qpos=qpos,
        mocap_pos=np.asarray(s.mount_position),
        mocap_quat=np.asarray(s.mount_wxyz),
        contact_ctrl=np.asarray(s.contact_ctrl),
        squeeze_ctrl=np.asarray(s.squeeze_ctrl),
        push_force=s.push_force,
        protocol=setup.protocol,
    )


def validate_grasps(
    setup: Setup,
    grasps: list[Grasp],
    *,
    workers: int = 1,
    progress: ProgressCallback | None = None,
) -> list[Verdict]:
    """The verdict of each of ``grasps`` (in order) in ``setup``'s scene."""
    mujoco = require("mujoco", "validation in MuJoCo")

    lock = threading.Lock()
    done = [0]

    def one(g: Grasp) -> Verdict:
        model = mujoco.MjModel.from_xml_string(setup.grasp_xml(g))
        v = _simulate(setup, model, mujoco.MjData(model), g)
        if progress is not None:
            with lock:
                done[0] += 1
                progress(done[0], len(grasps))
        return v

    if workers <= 1 or len(grasps) <= 1:
        return [one(g) for g in grasps]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(one, grasps))


def validate(
    result: PlanResult,
    top: int | None = None,
    protocol: str | Protocol = "standard",
    *,
    workers: int = 0,
    progress: ProgressCallback | None = None,
    results_path: str | Path | None = None,
) -> PlanResult:
    """Simulate ``result``'s grasps in MuJoCo (docs/validation.md) and return the result with
    the verdicts written in: each validated grasp's ``validation`` (a
    :class:`primgrasp.validation_record.VerdictRecord`: ``held``, ``reason``, ``margin``, every
    push's displacement and rotation), ``validation`` at the top (a
    :class:`primgrasp.validation_record.ValidationRecord`: ``protocol`` with every parameter,
    counts, ``pass_rate``, ``seconds``). Nothing is re-planned.

    Args:
        result: a plan result (``pg.plan``, ``pg.load_results``).
        top: validate the best ``top`` grasps only (default: all).
        protocol: ``standard`` (DexGraspBench), ``hard`` (Dexonomy) or a :class:`Protocol`.
        workers: threads; 0 uses one per core. The verdicts do not depend on it.
        progress: called as ``progress(done, total)`` as grasps finish.
        results_path: the results file, for mesh paths relative to it.
    """
    p = protocol_named(protocol)
    if top is not None and (isinstance(top, bool) or not isinstance(top, int) or top < 0):
        raise ValueError(f"top: expected a count >= 0, got {top!r}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ValueError(f"workers: expected 0 (one per core) or more, got {workers!r}")
    n = len(result.grasps) if top is None else min(top, len(result.grasps))
    grasps = list(result.grasps[:n])
    t0 = time.perf_counter()
    setup = setup_for(result, p, results_path) if grasps else None
    t1 = time.perf_counter()
    verdicts = (
        validate_grasps(setup, grasps, workers=workers or (os.cpu_count() or 1), progress=progress)
        if setup is not None
        else []
    )
    t2 = time.perf_counter()
    new = [
        dataclasses.replace(g, validation=v.to_record())
        for g, v in zip(grasps, verdicts, strict=True)
    ] + list(result.grasps[n:])
    held = sum(v.held for v in verdicts)
    record = ValidationRecord(
        protocol=p.to_dict(),
        validated=n,
        held=held,
        pass_rate=held / n if n else None,
        setup_seconds=t1 - t0,
        seconds=t2 - t1,
        object_pieces=0 if setup is None else len(setup.object.pieces),
        mujoco_version=_mujoco_version(),
    )
    return dataclasses.replace(result, grasps=tuple(new), validation=record)


def _mujoco_version() -> str:
    import mujoco

    return str(mujoco.__version__)
