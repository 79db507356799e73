"""Per-candidate time and memory of a plan, for the constants of the candidate limit
(SECONDS_PER_CANDIDATE, BYTES_PER_CANDIDATE, BYTES_PER_GRASP in
crates/primgrasp-core/src/plan.rs; README.md, "Limits").

    python scripts/measure_plan_cost.py DIVISIONS [--threads N] [--out results.json]

plans a can-sized cylinder (radius 3 cm, height 12 cm, metal) whose only primitive samples
``planes: 1, divisions: DIVISIONS, rotations: 1, flips: 2`` (every candidate starts clear of
the object and closes the hand: the slow kind), and prints the candidates, the outcomes, the
wall time, the peak resident memory of this process and the results file's size. Run each size
in a fresh process (peak memory is per process); ``--offset 0.3`` moves the primitive beside
the mesh so that every candidate is rejected (no contact)."""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
import warnings
from pathlib import Path

import trimesh

import primgrasp as pg


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("divisions", type=int)
    ap.add_argument("--rotations", type=int, default=1)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--max-candidates", type=int, default=10**7)
    ap.add_argument(
        "--offset",
        type=float,
        default=0.0,
        help="move the primitive this far (m) beside the mesh: every candidate then closes on"
        " nothing (no_contact), the case where rejected grasps are dropped",
    )
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        mesh = Path(d) / "can.obj"
        trimesh.creation.cylinder(radius=0.03, height=0.12, sections=64).export(mesh)
        scene_file = Path(d) / "can.yaml"
        scene_file.write_text(
            "schema_version: 1\nobject:\n  name: can\n  mesh: can.obj\n  material: metal\n"
            "  mass: 0.35\n  primitives:\n    - type: cylinder\n      radius: 0.03\n"
            f"      height: 0.12\n      pose: {{position: [{a.offset}, 0, 0]}}\n"
            "      sampling: {planes: 1, divisions: "
            f"{a.divisions}, rotations: {a.rotations}, flips: 2}}\n"
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # (a primitive away from the mesh, with --offset)
            scene = pg.load_scene(scene_file)
        t0 = time.perf_counter()
        kwargs = (
            {}
            if "max_candidates" not in pg.plan.__kwdefaults__
            else {"max_candidates": a.max_candidates}
        )
        r = pg.plan(scene, threads=a.threads, **kwargs)  # type: ignore[arg-type]
        t_plan = time.perf_counter() - t0
        size = 0
        if a.out is not None:
            r.save(a.out)
            size = a.out.stat().st_size
    t_all = time.perf_counter() - t0
    use = resource.getrusage(resource.RUSAGE_SELF)
    peak = use.ru_maxrss / 1024  # KiB -> MiB
    cpu = use.ru_utime + use.ru_stime
    n = len(r.candidates)
    full = sum(c.grasp is not None for c in r.candidates)
    print(
        f"candidates {n}  full grasps {full}  outcomes {r.summary.outcomes}\n"
        f"plan {t_plan:.1f} s (core {r.summary.seconds:.1f} s)  total {t_all:.1f} s  "
        f"peak RSS {peak:.0f} MiB  results file {size / 1e6:.1f} MB  "
        f"CPU {cpu:.1f} s, {cpu / max(n, 1) * 1e3:.2f} ms per candidate",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
