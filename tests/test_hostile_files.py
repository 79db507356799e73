"""Files written by primgrasp under hostile conditions: a write killed half-way leaves a
temporary file that the next write to the same path recognises and removes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

from primgrasp.results import TMP_SUFFIX, remove_stale_temporaries, write_json_atomic

KILLED_WRITER = """
import json, os, signal, sys
from primgrasp import results

def dump(doc, f, **kw):
    f.write('{"half": ')
    f.flush()
    os.kill(os.getpid(), signal.SIGKILL)  # killed in the middle of the write

results.json.dump = dump
results.write_json_atomic(sys.argv[1], {"whole": True})
"""


def test_a_write_killed_half_way_is_cleaned_up_by_the_next(tmp_path: Path) -> None:
    target = tmp_path / "results.json"
    target.write_text('{"before": 1}\n')
    r = subprocess.run([sys.executable, "-c", KILLED_WRITER, str(target)], check=False)
    assert r.returncode == -signal.SIGKILL
    left = sorted(tmp_path.glob(f".results.json.*{TMP_SUFFIX}"))
    assert len(left) == 1  # what SIGKILL leaves: recognisable by its name
    assert json.loads(target.read_text()) == {"before": 1}  # the target is untouched
    write_json_atomic(target, {"after": 2})
    assert json.loads(target.read_text()) == {"after": 2}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.json"]


def test_a_live_writers_temporary_file_is_left_alone(tmp_path: Path) -> None:
    target = tmp_path / "r.json"
    live = tmp_path / f".r.json.{os.getppid()}.abc{TMP_SUFFIX}"  # (the parent is running)
    other = tmp_path / f".other.json.999999999.abc{TMP_SUFFIX}"  # (another file's)
    longer = tmp_path / f".r.json.5.{os.getppid()}.abc{TMP_SUFFIX}"  # (r.json.5's, live)
    for q in (live, other, longer):
        q.write_text("{")
    assert remove_stale_temporaries(target) == []
    write_json_atomic(target, [1])
    assert live.exists() and other.exists() and longer.exists()
