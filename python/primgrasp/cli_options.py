"""The arguments every command shares, written once: a results file to read, a file to write.

The convention (every command follows it): a command that writes a file takes ``-o/--out``; a
command that reads a results file takes it as its first argument, ``RESULTS_FILE``, with the
help text below.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

__all__ = ["RESULTS_FILE_HELP", "ResultsFile", "out_option"]

#: The help text of every command's results-file argument.
RESULTS_FILE_HELP = "Results JSON file (written by primgrasp plan -o)."

#: The results-file argument of ``show``, ``view``, ``report`` and ``gws``.
ResultsFile = Annotated[Path, typer.Argument(help=RESULTS_FILE_HELP, show_default=False)]


def out_option(help: str, **kwargs: object) -> typer.models.OptionInfo:
    """The ``-o/--out`` option with its command's ``help``."""
    return typer.Option("-o", "--out", help=help, **kwargs)  # type: ignore[arg-type]
