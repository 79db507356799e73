"""Validation: does each hand's grasp hold in MuJoCo, and does epsilon predict it?

    python bench/validate.py [--top 10] [--not-fc 10] [--threads 1]

For every hand (Barrett BH8, parallel jaw, and the Franka hand and Allegro when
../shared/data/hands holds them) and object (the four built-ins; GraspIt's mug, phone and P51
when ../shared/data/graspit-objects is present), plans at default density with one thread, then
validates (docs/validation.md) the best ``--top`` force-closure grasps under the standard and
the hard protocol, and up to ``--not-fc`` of the grasps that touched the object without force
closure (the first kept, in candidate order). Prints a markdown table:

- F-C: force-closure grasps found; val.: how many were validated (the top ones);
- held std / hard: share of the validated F-C grasps held under each protocol;
- top-10 std: share held among the 10 best by epsilon (standard);
- not-FC std: share held among the touching, not force-closure grasps validated;
- Spearman: rank correlation of epsilon and the worst-direction margin over the validated F-C
  grasps (standard);
- s/grasp: wall time per validated grasp on one worker thread (standard).

Only the top grasps are validated so that the whole table finishes in minutes on a loaded
2-core machine; ``--top 0`` validates all.
"""

from __future__ import annotations

import argparse
import dataclasses
import platform
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from scipy.stats import spearmanr

import graspit_objects
import primgrasp as pg
from hands import hands
from primgrasp.examples import EXAMPLES


def objects() -> list[tuple[str, pg.Scene]]:
    out = [(f"built-in {n}", pg.example_scene(n)) for n in EXAMPLES]
    if graspit_objects.available():
        for n in ("mug", "phone", "p51"):
            try:
                out.append((f"GraspIt {n}", graspit_objects.graspit_scene(n)))
            except Exception as e:  # one object missing: the others still run
                print(f"# GraspIt {n}: {e}", file=sys.stderr)
    else:
        print(f"# GraspIt objects not present at {graspit_objects.DATA}", file=sys.stderr)
    return out


def share(flags: list[bool]) -> str:
    return f"{100 * sum(flags) / len(flags):.0f} % ({sum(flags)}/{len(flags)})" if flags else "-"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--not-fc", type=int, default=10)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    top = a.top or None
    print(
        f"# {time.strftime('%Y-%m-%d')}, {platform.machine()}, default density, top {a.top} F-C"
        f" and {a.not_fc} not-F-C grasps validated, {a.threads} worker thread(s)"
    )
    print()
    print(
        "| hand | object | F-C | val. | held std | held hard | top-10 std | not-FC std |"
        " Spearman eps/margin | s/grasp |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for hname, hand in hands():
        for oname, scene in objects():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = pg.plan(scene, hand=hand, density="default", threads=1)
            std = pg.validate(r, top=top, workers=a.threads)
            hard = pg.validate(r, top=top, protocol="hard", workers=a.threads)
            vs = [g.validation for g in std.grasps if g.validation is not None]
            vh = [g.validation for g in hard.grasps if g.validation is not None]
            touching = [
                c.grasp
                for c in r.candidates
                if c.outcome == "not_force_closure" and c.grasp is not None
            ][: a.not_fc]
            nfc = (
                pg.validate(dataclasses.replace(r, grasps=tuple(touching)), workers=a.threads)
                if touching
                else None
            )
            vn = [] if nfc is None else [g.validation for g in nfc.grasps]
            eps = [g.quality for g in std.grasps if g.validation is not None]
            rho = (
                f"{spearmanr(eps, [v['margin'] for v in vs]).statistic:+.2f}"
                if len(vs) >= 3
                else "-"
            )
            per = std.validation["seconds"] / len(vs) if vs else None
            print(
                f"| {hname} | {oname} | {len(r.grasps)} | {len(vs)} |"
                f" {share([v['held'] for v in vs])} | {share([v['held'] for v in vh])} |"
                f" {share([v['held'] for v in vs[:10]])} | {share([v['held'] for v in vn])} |"
                f" {rho} | {'-' if per is None else f'{per:.3f}'} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
