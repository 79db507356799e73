"""Thread scaling of one plan: `pg.plan(scene, threads=t)` against one thread, in the same run.

    python bench/threads.py --threads 2 --repeat 3

Each object is compiled once, then planned with one thread and with `--threads` threads in
alternation, best of `--repeat` each. The plans must be the same for every thread count; the
script checks it (outcomes, back-off steps and qualities, candidate by candidate) and stops if
they differ.
"""

from __future__ import annotations

import argparse
import time

import primgrasp as pg

OBJECTS = ("mug", "phone", "flask", "airplane")


def signature(r: pg.PlanResult) -> list[tuple[str, int, float | None]]:
    """Every candidate's outcome, back-off step and quality."""
    return [
        (c.outcome, c.backoff_steps, None if c.grasp is None else c.grasp.quality)
        for c in r.candidates
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--objects", default=",".join(OBJECTS))
    a = ap.parse_args()
    print(f"{'object':10s} {'1 thread':>10s} {f'{a.threads} threads':>11s} {'speed-up':>9s}")
    for name in a.objects.split(","):
        scene = pg.compile_scene(pg.example_scene(name))
        reference = signature(pg.plan(scene, threads=1))
        best = {1: float("inf"), a.threads: float("inf")}
        for _ in range(a.repeat):
            for t in best:
                t0 = time.perf_counter()
                r = pg.plan(scene, threads=t)
                best[t] = min(best[t], time.perf_counter() - t0)
                if signature(r) != reference:
                    raise SystemExit(f"{name}: the plan with {t} threads differs from one thread's")
        one, many = best[1], best[a.threads]
        print(f"{name:10s} {one * 1e3:8.0f}ms {many * 1e3:9.0f}ms {one / many:8.2f}x")


if __name__ == "__main__":
    main()
