"""Friction coefficients by material pair, for the simulated contacts.

The table the planner scores with (docs/friction.md), as the core exports it
(``_core.FRICTION_TABLE``, from ``FrictionTable::default`` in
``crates/primgrasp-core/src/material.rs``), plus the scene's own pairs as a results file records
them (``scene.friction``: ``[a, b, mu]``, overriding). ``tests/test_validate.py`` checks the
result against the friction every planned contact records.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from primgrasp import _core

__all__ = ["DEFAULT_PAIRS", "friction_table", "pair_friction"]

#: The core's table: (material, material, static friction coefficient).
DEFAULT_PAIRS: tuple[tuple[str, str, float], ...] = tuple(
    (str(a), str(b), float(mu)) for a, b, mu in _core.FRICTION_TABLE
)

Table = dict[frozenset[str], float]


def friction_table(extra: Iterable[Sequence[object]] = ()) -> Table:
    """The default pairs with ``extra`` ``(a, b, mu)`` pairs added or overriding."""
    table: Table = {frozenset((a, b)): mu for a, b, mu in DEFAULT_PAIRS}
    for a, b, mu in extra:
        table[frozenset((str(a), str(b)))] = float(mu)  # type: ignore[arg-type]
    return table


def pair_friction(table: Table, a: str, b: str) -> float:
    """The coefficient of materials ``a`` and ``b``; ``frictionless`` gives 0 with anything."""
    if "frictionless" in (a, b) and frozenset((a, b)) not in table:
        return 0.0
    try:
        return table[frozenset((a, b))]
    except KeyError:
        known = sorted({m for k in table for m in k})
        raise ValueError(
            f"friction: no coefficient for the pair ({a}, {b}); the table knows {', '.join(known)}"
        ) from None
