"""Write tests/data/barrett_plans.json: every candidate's outcome and back-off step in the
Barrett's one-thread plans of the four built-in objects, which ``test_hands_api.py`` compares
against (the closing issue's "identical plans"). Re-pin only with a note in bench/README.md that
lists every changed candidate and why.

    python tests/pin_barrett_plans.py
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import primgrasp as pg

OBJECTS = ("mug", "phone", "flask", "airplane")
OUT = Path(__file__).parent / "data" / "barrett_plans.json"


def plan_record(name: str) -> dict[str, list]:
    """The per-candidate outcomes and back-off steps of ``pg.plan(example_scene(name))``."""
    r = pg.plan(pg.example_scene(name), threads=1)
    return {
        "outcomes": [c.outcome for c in r.candidates],
        "backoff_steps": [c.backoff_steps for c in r.candidates],
    }


def main() -> None:
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=False
    ).stdout.strip()
    doc = {
        "made_by": "python tests/pin_barrett_plans.py",
        "commit": commit,
        "plans": {name: plan_record(name) for name in OBJECTS},
    }
    # One line per list, so that a re-pin's diff shows the objects whose plans changed.
    plans = ",\n".join(
        f'  "{name}": {{\n'
        + ",\n".join(f'   "{k}": {json.dumps(v)}' for k, v in rec.items())
        + "\n  }"
        for name, rec in doc["plans"].items()
    )
    head = json.dumps({k: v for k, v in doc.items() if k != "plans"})[1:-1]
    OUT.write_text(f'{{{head},\n "plans": {{\n{plans}\n }}\n}}\n')


if __name__ == "__main__":
    main()
