"""Automatic primitive models against the hand-made ones: fit scores and planning results.

    python bench/fitting.py [--threads 1] [--tolerance 0.02] [--backend coacd] [--only mug,p51]

For the built-in mug, phone, flask and airplane, and GraspIt!'s mug, phone and P51 when
../shared/data/graspit-objects is present (read in place, never copied; GraspIt's materials),
fits a primitive model to the mesh alone (``primgrasp.fitting.fit_primitives``), then plans
with the hand-made model and with the automatic one (default density) and prints, for each:
primitives, volume IoU and surface fraction (same distance and samples for both), tested
candidates, force-closure grasps, best epsilon, and the ratios automatic / hand-made. The
issue's targets: force-closure ratio >= 0.8 and a best quality at most 20 % worse (ratio >=
0.8; a better one passes too).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import graspit_objects
import primgrasp as pg
from primgrasp.examples import EXAMPLES
from primgrasp.fitting import FittedModel, fit_primitives, score_primitives
from primgrasp.scene import GraspObject, Scene

LETTER = {"box": "B", "cylinder": "C", "cone": "K", "sphere": "S"}


def _row(label: str, scene: Scene, threads: int, model: FittedModel | None) -> dict:
    o = scene.object
    if model is None:
        score, _ = score_primitives(o.mesh, o.primitives)
    else:
        score = model.score
    t = time.perf_counter()
    r = pg.plan(scene, threads=threads)
    return {
        "label": label,
        "n": len(o.primitives),
        "types": "".join(LETTER[p.type] for p in o.primitives),
        "iou": score.iou,
        "surf": score.surface_fraction,
        "tested": r.summary.tested,
        "fc": r.summary.force_closure,
        "best": r.grasps[0].quality if r.grasps else 0.0,
        "plan_s": time.perf_counter() - t,
        "fit_s": model.seconds if model else 0.0,
    }


def _automatic(scene: Scene, model: FittedModel) -> Scene:
    obj: GraspObject = dataclasses.replace(scene.object, primitives=model.primitives)
    return dataclasses.replace(scene, object=obj)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--tolerance", type=float, default=0.02)
    ap.add_argument("--min-size", type=float, default=0.01)
    ap.add_argument("--backend", default="coacd")
    ap.add_argument("--only", default="", help="comma-separated object names")
    ap.add_argument("--yaml", action="store_true", help="print each automatic model's YAML")
    a = ap.parse_args()
    objects: list[tuple[str, Scene]] = [(f"built-in {n}", pg.example_scene(n)) for n in EXAMPLES]
    if graspit_objects.available():
        objects += [
            (f"GraspIt {n}", graspit_objects.graspit_scene(n)) for n in ("mug", "phone", "p51")
        ]
    if a.only:
        want = set(a.only.split(","))
        objects = [(lab, s) for lab, s in objects if lab.split()[-1] in want]
    print(
        f"tolerance={a.tolerance} min_size={a.min_size} backend={a.backend} "
        f"threads={a.threads}, default density; H = hand-made, A = automatic; "
        "B box, C cylinder, K cone, S sphere"
    )
    head = (
        f"{'object':<18}{'':2}{'prims':>6} {'types':<7}{'IoU':>6}{'surf':>6}{'tested':>7}"
        f"{'F-C':>5}{'best eps':>9}{'fit s':>7}   {'F-C A/H':>7}{'eps A/H':>8}"
    )
    print(head)
    for label, scene in objects:
        model = fit_primitives(
            scene.object.mesh, tolerance=a.tolerance, min_size=a.min_size, backend=a.backend
        )
        hand = _row(label, scene, a.threads, None)
        auto = _row(label, _automatic(scene, model), a.threads, model)
        for tag, r in (("H", hand), ("A", auto)):
            fit_s = f"{r['fit_s']:.1f}" if tag == "A" else ""
            line = (
                f"{label if tag == 'H' else '':<18}{tag:2}{r['n']:>6} {r['types']:<7}"
                f"{r['iou']:>6.2f}{r['surf']:>6.2f}{r['tested']:>7}{r['fc']:>5}"
                f"{r['best']:>9.4f}{fit_s:>7}"
            )
            if tag == "A":
                fc = auto["fc"] / hand["fc"] if hand["fc"] else float("nan")
                eps = auto["best"] / hand["best"] if hand["best"] else float("nan")
                ok = "ok" if fc >= 0.8 and eps >= 0.8 else "MISS"
                line += f"   {fc:>7.2f}{eps:>8.2f}  {ok}"
            print(line, flush=True)
        if a.yaml:
            print(model.to_yaml())


if __name__ == "__main__":
    main()
