"""The core install (`pip install .`, no extras) runs the README's first command.

The test environment has every extra, so the optional packages are hidden from a fresh
interpreter: importing one raises ModuleNotFoundError, as on a machine without it. click is
hidden too: Typer 0.29 vendors its own and no longer installs it, so nothing of ours may import
it directly (a direct import broke the core install's CLI once).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

HIDDEN = (
    "viser",
    "PIL",
    "matplotlib",
    "coacd",
    "mujoco",
    "yourdfpy",
    "pyarrow",
    "pandas",
    "ray",
    "ompl",
    "ruckig",
    "click",
)

CHILD = r"""
import sys
from importlib.abc import MetaPathFinder

HIDDEN = set(sys.argv[1].split(","))

class Hide(MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in HIDDEN:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None

sys.meta_path.insert(0, Hide())
from primgrasp.cli import app

sys.argv = ["primgrasp", "plan", "--example", "mug", "--threads", "1", "-o", sys.argv[2]]
app()
"""


def test_plan_example_runs_without_any_extra(tmp_path: Path) -> None:
    out = tmp_path / "mug.json"
    p = subprocess.run(
        [sys.executable, "-c", CHILD, ",".join(HIDDEN), str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    summary = json.loads(out.read_text())["summary"]
    assert (summary["tested"], summary["force_closure"]) == (68, 46)
