"""Short, bounded descriptions of bad values for error messages.

An error message quotes the value it refuses; a hostile file can make that value a 10 MB string
or a list of a billion items (through YAML aliases), and a plain ``repr`` would then build and
print all of it. :func:`excerpt` never returns more than ``limit`` characters, whatever the value.
"""

from __future__ import annotations

import reprlib
from typing import Any

#: The most characters an excerpt of a value may take in an error message.
EXCERPT_LIMIT: int = 80

_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxtuple = _REPR.maxlist = _REPR.maxset = _REPR.maxfrozenset = 6
_REPR.maxdeque = _REPR.maxarray = 6
_REPR.maxdict = 4
_REPR.maxstring = 40
_REPR.maxlong = 30
_REPR.maxother = 40


def excerpt(value: Any, limit: int = EXCERPT_LIMIT) -> str:
    """A repr of ``value`` cut to at most ``limit`` characters (``...`` marks a cut; a long
    string also gives its length), computed without building the full repr."""
    try:
        text = _REPR.repr(value)
    except Exception:  # a repr that fails (an int beyond Python's digit limit, ...)
        text = f"<{type(value).__name__}>"
    if isinstance(value, str) and len(value) > _REPR.maxstring:
        text = f"{text} ({len(value)} characters)"
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return text


def clip(text: str, limit: int = 40) -> str:
    """``text`` itself (no quotes) when short, else its first ``limit - 3`` characters and
    ``...``."""
    return text if len(text) <= limit else text[: limit - 3] + "..."
