"""Plan times and plans of this build against another build of primgrasp, in one run.

    python bench/against_build.py --other ../old-checkout/python [--rounds 3] [--objects mug]
        [--hand parallel_jaw]

``--other`` is the ``python/`` folder of another checkout with its extension built in place
(``cargo build -p primgrasp-py --release --features pyo3/extension-module`` there, then copy
``target/release/lib_core.so`` to ``python/primgrasp/_core.abi3.so``). Each round plans every
object once with each build, alternating, in fresh subprocesses (one thread, default density,
the Barrett or ``--hand``: a built-in name, or ``franka_hand`` / ``allegro_right`` for the hand
files of bench/hands.py), so that both see the same machine load; the table gives the best
time of each, their ratio, and whether the plans agree: the same counts and outcomes, and which
candidates' qualities differ by more than 1e-9.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
OBJECTS = ("mug", "phone", "flask", "airplane")

CHILD = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
import primgrasp as pg
hand = None
if sys.argv[3] in ("franka_hand", "allegro_right"):
    import hands
    path, profile = hands.FILES[sys.argv[3]]
    hand = pg.load_hand(path, profile=profile)
elif sys.argv[3] != "barrett_bh8":
    hand = pg.load_hand(sys.argv[3])
out = {}
for name in sys.argv[2].split(","):
    if name.startswith("graspit_"):
        import graspit_objects
        if not graspit_objects.available():
            continue
        scene = graspit_objects.graspit_scene(name[len("graspit_"):])
    else:
        scene = pg.example_scene(name)
    t = time.perf_counter()
    r = pg.plan(scene, threads=1, hand=hand)
    dt = time.perf_counter() - t
    out[name] = {
        "seconds": dt,
        "tested": r.summary.tested,
        "force_closure": r.summary.force_closure,
        "outcomes": [c.outcome for c in r.candidates],
        "qualities": [None if c.grasp is None else c.grasp.quality for c in r.candidates],
    }
print(json.dumps(out))
"""


def run(python_dir: Path, objects: list[str], hand: str) -> dict:
    env = {**os.environ, "PYTHONPATH": f"{python_dir}{os.pathsep}{HERE}"}
    p = subprocess.run(
        [sys.executable, "-c", CHILD, str(python_dir), ",".join(objects), hand],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--other", type=Path, required=True, help="python/ folder of the other build")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument(
        "--objects",
        default=",".join((*OBJECTS, "graspit_mug", "graspit_phone", "graspit_p51")),
        help="comma-separated built-in names, or graspit_NAME for GraspIt's objects",
    )
    ap.add_argument(
        "--hand", default="barrett_bh8", help="a built-in hand, or franka_hand / allegro_right"
    )
    a = ap.parse_args()
    objects = a.objects.split(",")
    this_dir = HERE.parent / "python"
    best: dict[str, dict[str, float]] = {"this": {}, "other": {}}
    last: dict[str, dict] = {}
    for _ in range(a.rounds):
        for which, folder in (("other", a.other), ("this", this_dir)):
            res = run(folder, objects, a.hand)
            last[which] = res
            for k, v in res.items():
                best[which][k] = min(best[which].get(k, float("inf")), v["seconds"])
    print("| object | other build | this build | ratio | tested | F-C | changed candidates |")
    print("|---|---:|---:|---:|---|---|---|")
    for k in last["this"]:
        o, t = last["other"][k], last["this"][k]
        changed = [
            i
            for i, (qa, qb, oa, ob) in enumerate(
                zip(o["qualities"], t["qualities"], o["outcomes"], t["outcomes"], strict=True)
            )
            if oa != ob or (qa is None) != (qb is None) or (qa is not None and abs(qa - qb) > 1e-9)
        ]
        print(
            f"| {k} | {best['other'][k] * 1e3:.0f} ms | {best['this'][k] * 1e3:.0f} ms"
            f" | {best['this'][k] / best['other'][k]:.2f}"
            f" | {o['tested']} / {t['tested']} | {o['force_closure']} / {t['force_closure']}"
            f" | {', '.join(map(str, changed)) or '-'} |"
        )


if __name__ == "__main__":
    main()
