"""Hands: every hand on every object, one plan each (plus timing repeats).

    python bench/hands.py [--threads 1] [--density default] [--repeat 3]

Plans the built-in mug, phone, flask and airplane, and GraspIt!'s mug when
../shared/data/graspit-objects is present (GraspIt's materials: links wood, palm plastic),
with the built-in Barrett BH8 and parallel jaw, the Franka hand (URDF) and the Allegro right
hand (MJCF) when ../shared/data/hands holds them, each file with its profile from
bench/profiles. Prints a markdown table: candidates tested, force-closure grasps, the best
epsilon, the wall time (median of --repeat plans) and the count of every non-zero outcome;
"F-C by primitive" gives force-closure/tested per primitive, in the object's primitive order;
then the sizes the outcomes depend on (each hand's opening, each object's primitives).
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np

import graspit_objects
import primgrasp as pg
from primgrasp.examples import EXAMPLES

HERE = Path(__file__).resolve().parent
HANDS = HERE.parents[1] / "shared" / "data" / "hands"
FILES = {
    "franka_hand": (
        HANDS / "franka_hand" / "franka_hand.urdf",
        HERE / "profiles" / "franka_hand.yaml",
    ),
    "allegro_right": (
        HANDS / "allegro" / "right_hand_collision.xml",
        HERE / "profiles" / "allegro_right.yaml",
    ),
}
SHORT = {
    "ok": "ok",
    "start_collision": "start",
    "no_contact": "none",
    "not_force_closure": "not-FC",
    "unreachable": "unreach",
    "blocked_by_obstacle": "blocked",
}


def hands() -> list[tuple[str, pg.Hand]]:
    out = [(n, pg.load_hand(n)) for n in ("barrett_bh8", "parallel_jaw")]
    for name, (path, profile) in FILES.items():
        if path.is_file():
            out.append((f"{name} ({path.suffix[1:]})", pg.load_hand(path, profile=profile)))
        else:
            print(f"# {name}: {path} not present, skipped", file=sys.stderr)
    return out


def objects() -> list[tuple[str, pg.Scene]]:
    out = [(f"built-in {n}", pg.example_scene(n)) for n in EXAMPLES]
    if graspit_objects.available():
        out.append(("GraspIt mug", graspit_objects.graspit_scene("mug")))
    else:
        print(f"# GraspIt objects not present at {graspit_objects.DATA}", file=sys.stderr)
    return out


def plan(scene: pg.Scene, hand: pg.Hand, density: str, threads: int, repeat: int):
    times, result = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # preshape fallbacks: said once in the notes
            result = pg.plan(scene, hand=hand, density=density, threads=threads)
        times.append(time.perf_counter() - t)
    assert result is not None
    return result, statistics.median(times)


def opening(hand: pg.Hand) -> str:
    """The distance between the two fingers' inner pad faces, open (two-finger hands)."""
    geo = hand.geometry
    if hand.name == "parallel_jaw":
        q = hand.preshape_joints(hand.preshape_names[0])
        return f"{2 * max(q.values()) * 1000:.1f} mm between the pads (stroke)"
    if hand.name == "franka_hand":
        q = hand.preshape_joints(hand.preshape_names[0])
        poses = hand.link_poses([0, 0, 0], [1, 0, 0, 0], q)
        ys = []
        for link in ("fr3_leftfinger", "fr3_rightfinger"):
            tip = geo[link][-1]  # the rubber tip
            p = np.asarray(poses[link]["position"])
            w, x, y, z = poses[link]["wxyz"]
            r = np.array(
                [
                    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
                ]
            )
            c = r @ np.asarray(tip["pose"]["position"]) + p
            inner = abs(c[1]) - tip["half_extents"][1]
            ys.append(inner)
        return f"{sum(ys) * 1000:.1f} mm between the rubber tips"
    return ""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--density", default="default")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    hs, objs = hands(), objects()
    print(
        f"# {time.strftime('%Y-%m-%d')}, {platform.machine()}, {a.density} density, "
        f"{a.threads} thread(s), median of {a.repeat}"
    )
    print()
    print("| hand | object | tested | F-C | F-C by primitive | best eps | time | outcomes |")
    print("|---|---|---:|---:|---|---:|---:|---|")
    for hname, hand in hs:
        for oname, scene in objs:
            r, t = plan(scene, hand, a.density, a.threads, a.repeat)
            s = r.summary
            best = f"{r.grasps[0].quality:.4f}" if r.grasps else "-"
            outs = ", ".join(f"{SHORT.get(k, k)} {v}" for k, v in s.outcomes.items() if v)
            by_prim = " + ".join(
                f"{sum(c.outcome == 'ok' for c in r.candidates if c.primitive == i)}/"
                f"{sum(c.primitive == i for c in r.candidates)}"
                for i in range(len(scene.object.primitives))
            )
            print(
                f"| {hname} | {oname} | {s.tested} | {s.force_closure} | {by_prim} | {best} | "
                f"{t * 1000:.0f} ms | {outs} |",
                flush=True,
            )
    print()
    for hname, hand in hs:
        o = opening(hand)
        if o:
            print(f"- {hname}: opens {o}")
    for oname, scene in objs:
        prims = "; ".join(
            f"{p.type} "
            + " x ".join(f"{d * 1000:.1f}" for d in p.dims)
            + (" (r, h)" if p.type in ("cylinder", "cone") else "")
            + (" (r)" if p.type == "sphere" else "")
            for p in scene.object.primitives
        )
        ext = " x ".join(f"{e * 1000:.0f}" for e in scene.object.mesh.extents)
        print(f"- {oname}: mesh {ext} mm; primitives (mm) {prims}")


if __name__ == "__main__":
    main()
