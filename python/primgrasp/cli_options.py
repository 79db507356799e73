"""The arguments every command shares, written once: a results file to read, a file to write.

The convention (every command follows it): a command that writes a file takes ``-o/--out``; a
command that reads a results file takes it as its first argument, ``RESULTS_FILE``, with the
help text below.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

__all__ = ["RESULTS_FILE_HELP", "ResultsFile", "counting_bar", "fail", "out_option", "save_results"]

#: The help text of every command's results-file argument.
RESULTS_FILE_HELP = "Results JSON file (written by primgrasp plan -o)."

#: The results-file argument of ``show``, ``view``, ``report`` and ``gws``.
ResultsFile = Annotated[Path, typer.Argument(help=RESULTS_FILE_HELP, show_default=False)]


def out_option(help: str, **kwargs: object) -> typer.models.OptionInfo:
    """The ``-o/--out`` option with its command's ``help``."""
    return typer.Option("-o", "--out", help=help, **kwargs)  # type: ignore[arg-type]


@contextmanager
def counting_bar(label: str, console: Console, quiet: bool) -> Iterator[Callable[[int, int], None]]:
    """A transient progress bar on ``console`` (off when ``quiet``) labelled ``label``; yields the
    ``progress(done, total)`` callback that the planner and the validator call."""
    with Progress(
        TextColumn(f"[bold]{label}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        disable=quiet,
        transient=True,
    ) as bar:
        task = bar.add_task(label, total=None)

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        yield progress


def fail(msg: str) -> typer.Exit:
    """Print ``msg`` as a one-line error on stderr; the ``typer.Exit`` (code 2) to raise."""
    from rich.markup import escape

    Console(stderr=True).print(
        f"[bold red]error:[/] {escape(msg)}", highlight=False, soft_wrap=True
    )
    return typer.Exit(code=2)


def save_results(result: Any, target: Path) -> None:
    """Write ``result`` (a PlanResult) to ``target`` atomically, or exit with a one-line error
    naming the file when it cannot be written."""
    try:
        result.save(target)
    except OSError as e:
        raise fail(f"{target}: cannot write results: {e.strerror}") from e
