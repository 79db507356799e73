"""The batch's progress bar (rich): objects done of all, grasps per second, failures, ETA."""

from __future__ import annotations

import time
from typing import Any

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    Task,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.text import Text

__all__ = ["BatchProgress"]


class _Rate(ProgressColumn):
    """Grasps per second since the start, and the failures so far."""

    def render(self, task: Task) -> Text:
        f = task.fields
        elapsed = max(time.perf_counter() - f["t0"], 1e-9)
        failed = f"  {f['failed']} failed" if f["failed"] else ""
        return Text(f"{f['grasps'] / elapsed:,.0f} grasps/s{failed}", style="cyan")


class BatchProgress:
    """A context manager: ``advance(grasps, failed)`` once per object; disabled when
    ``enabled`` is false (quiet, or not a terminal: rich then prints nothing)."""

    def __init__(self, total: int, *, enabled: bool = True, console: Console | None = None) -> None:
        self._bar = Progress(
            TextColumn("[bold]planning objects"),
            BarColumn(),
            MofNCompleteColumn(),
            _Rate(),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console or Console(stderr=True),
            disable=not enabled,
            transient=False,
        )
        self._task = self._bar.add_task(
            "batch", total=total, grasps=0, failed=0, t0=time.perf_counter()
        )

    def __enter__(self) -> BatchProgress:
        self._bar.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._bar.__exit__(*exc)

    def advance(self, grasps: int, failed: bool) -> None:
        f = self._bar.tasks[0].fields
        self._bar.update(
            self._task, advance=1, grasps=f["grasps"] + grasps, failed=f["failed"] + int(failed)
        )
