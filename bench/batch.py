"""Batch throughput: 100 procedural objects with the Barrett and with parallel_jaw, on the
local pool with 1 and 2 workers and on a local Ray instance with 2 CPUs.

    python bench/batch.py [--objects 100] [--density coarse] [--write]

For each hand and engine: wall time of ``pg.batch.run`` (Ray's start excluded: it is
started once before the Ray runs), objects per minute, grasps per second, and the
per-object overhead beyond the plan: (wall x workers / objects) - mean plan time, i.e. what
loading the scene file, building rows, moving them to the driver and writing the Parquet
parts cost per object (the objects bring their primitive models: nothing is fitted). With
``--write`` the markdown table replaces the "Batch" section of bench/README.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

import primgrasp as pg
from primgrasp.examples import random_objects, write_scenes

HERE = Path(__file__).resolve().parent
HANDS = ("barrett_bh8", "parallel_jaw")


def one(inputs: list[str], hand: str, density: str, engine: str, workers: int) -> dict:
    out = Path(tempfile.mkdtemp(prefix="bench-batch-")) / "d"
    ray = True if engine == "ray" else None
    t = time.perf_counter()
    r = pg.batch.run(inputs, out, hand=hand, density=density, workers=workers, ray=ray)
    wall = time.perf_counter() - t
    d = pg.dataset.load(out)
    plan = d.objects["seconds_plan"].to_pylist()
    total = d.objects["seconds_total"].to_pylist()
    assert r.failed == 0, d.objects.filter(d.objects["error"].is_valid())["error"].to_pylist()
    return {
        "hand": hand,
        "engine": f"{engine}, {workers} {'CPUs' if engine == 'ray' else 'workers'}",
        "workers": workers,
        "objects": r.planned,
        "grasps": r.grasps,
        "wall": wall,
        "per_min": 60 * r.planned / wall,
        "grasps_s": r.grasps / wall,
        "plan_mean": statistics.fmean(plan),
        "worker_overhead": statistics.fmean(a - b for a, b in zip(total, plan, strict=True)),
        "overhead": wall * workers / r.planned - statistics.fmean(plan),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", type=int, default=100)
    ap.add_argument("--density", default="coarse")
    ap.add_argument("--write", action="store_true", help="update bench/README.md")
    a = ap.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="bench-objects-"))
    inputs = [str(p) for p in write_scenes(random_objects(a.objects, seed=0), folder)]
    import ray

    rows = []
    for hand in HANDS:
        rows.append(one(inputs, hand, a.density, "local", 1))
        rows.append(one(inputs, hand, a.density, "local", 2))
        if not ray.is_initialized():
            ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        rows.append(one(inputs, hand, a.density, "ray", 2))
        print(rows[-3:], file=sys.stderr, flush=True)
    lines = [
        f"{a.objects} procedural objects (`random_objects({a.objects}, seed=0)`, scene files"
        f" with their primitive models), density `{a.density}`, one thread per plan;"
        f" {platform.processor() or platform.machine()}, {os.cpu_count()} cores,"
        f" Python {platform.python_version()}, load average"
        f" {os.getloadavg()[0]:.1f} at the end.",
        "",
        "| hand | engine | objects/min | grasps/s | wall s | speed-up | plan ms/object |"
        " overhead ms/object (in the worker) |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for hand in HANDS:
        base = next(r for r in rows if r["hand"] == hand and r["workers"] == 1)
        for r in (r for r in rows if r["hand"] == hand):
            lines.append(
                f"| {hand} | {r['engine']} | {r['per_min']:.0f} | {r['grasps_s']:.0f} |"
                f" {r['wall']:.1f} | {base['wall'] / r['wall']:.2f}x |"
                f" {1e3 * r['plan_mean']:.0f} | {1e3 * r['overhead']:.0f}"
                f" ({1e3 * r['worker_overhead']:.0f}) |"
            )
    table = "\n".join(lines)
    print(table)
    if a.write:
        readme = HERE / "README.md"
        text = readme.read_text()
        block = f"<!-- batch:begin -->\n{table}\n<!-- batch:end -->"
        if "<!-- batch:begin -->" in text:
            text = re.sub(r"<!-- batch:begin -->.*<!-- batch:end -->", block, text, flags=re.S)
        else:
            text += f"\n## Batch\n\n{block}\n"
        readme.write_text(text)


if __name__ == "__main__":
    main()
