"""The paper's Table 1: planner performance on isolated objects.

    python bench/table1.py [--threads 1] [--density default] [--repeat 3]

Plans the built-in mug, phone, flask and airplane, and GraspIt!'s own mug, phone and P51 when
../shared/data/graspit-objects is present (with GraspIt's materials: links wood, palm plastic),
and prints tested, force-closure found, wall time (best of --repeat), time per candidate and
time per force-closure grasp, next to the paper's 2003 figures and GraspIt!'s measured ones
(bench/README.md, "GraspIt!'s own runs"), with the speed-up ratio.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import graspit_objects
import primgrasp as pg
from primgrasp.examples import EXAMPLES

PAPER = {
    "mug": (68, 44, 248.0),
    "phone": (52, 35, 120.0),
    "flask": (128, 41, 478.0),
    "airplane": (88, 19, 200.0),
}
GRASPIT = {  # bench/README.md, GraspIt!'s own runs: (candidates, force closure, seconds)
    ("mug", "default"): (72, 53, 12.5),
    ("mug", "coarse"): (20, 14, 2.8),
    ("mug", "fine"): (752, 615, 166.0),
    ("p51", "default"): (172, 40, 41.2),
}


def run(scene: pg.Scene, density: str, threads: int, repeat: int) -> tuple[pg.PlanResult, float]:
    best, result = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        result = pg.plan(scene, density=density, threads=threads)
        best = min(best, time.perf_counter() - t)
    assert result is not None
    return result, best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--density", default="default")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    rows = [(f"built-in {n}", pg.example_scene(n), PAPER.get(n), None) for n in EXAMPLES]
    if graspit_objects.available():
        for n in ("mug", "phone", "p51"):
            rows.append(
                (
                    f"GraspIt {n}",
                    graspit_objects.graspit_scene(n),
                    None,
                    GRASPIT.get((n, a.density)),
                )
            )
    print(f"density={a.density} threads={a.threads} repeat={a.repeat} (best wall time)")
    cols = ("tested", "F-C", "time", "per cand", "per F-C", "best eps")
    head = f"{'object':<18}{'tested':>7}{'F-C':>6}" + "".join(f"{c:>10}" for c in cols[2:])
    head += "  reference"
    print(head)
    for name, scene, paper, graspit in rows:
        r, sec = run(scene, a.density, a.threads, a.repeat)
        s = r.summary
        per_fc = f"{sec / s.force_closure * 1e3:.1f}ms" if s.force_closure else "-"
        eps = f"{r.grasps[0].quality:.4f}" if r.grasps else "-"
        ref = ""
        if paper:
            ref = f"paper 2003: {paper[0]} tested, {paper[1]} F-C, {paper[2]:.0f} s"
        if graspit:
            ref = f"GraspIt!: {graspit[0]} tested, {graspit[1]} F-C, {graspit[2]} s"
            ref += f" -> {graspit[2] / sec:.0f}x faster"
        print(
            f"{name:<18}{s.tested:>7}{s.force_closure:>6}{sec * 1e3:>8.0f}ms"
            f"{sec / s.tested * 1e3:>8.1f}ms{per_fc:>10}{eps:>10}  {ref}"
        )


if __name__ == "__main__":
    main()
