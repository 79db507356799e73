"""Friction coefficients by material pair, for the simulated contacts.

The same table the planner scores with (docs/friction.md; the core's
``FrictionTable::default`` in ``crates/primgrasp-core/src/material.rs``), plus the scene's own
pairs as a results file records them (``scene.friction``: ``[a, b, mu]``, overriding). The core
does not export its table, so it is repeated here; ``tests/test_validate.py`` checks it against
the friction every planned contact records.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

__all__ = ["DEFAULT_PAIRS", "friction_table", "pair_friction"]

#: docs/friction.md's table: (material, material, static friction coefficient).
DEFAULT_PAIRS: tuple[tuple[str, str, float], ...] = (
    ("glass", "glass", 0.2),
    ("glass", "metal", 0.2),
    ("glass", "plastic", 0.2),
    ("glass", "wood", 0.3),
    ("glass", "rubber", 1.0),
    ("glass", "stone", 0.3),
    ("metal", "metal", 0.2),
    ("metal", "plastic", 0.2),
    ("metal", "wood", 0.3),
    ("metal", "rubber", 1.0),
    ("metal", "stone", 0.4),
    ("plastic", "plastic", 0.3),
    ("plastic", "wood", 0.4),
    ("plastic", "rubber", 1.0),
    ("plastic", "stone", 0.4),
    ("wood", "wood", 0.4),
    ("wood", "rubber", 1.0),
    ("wood", "stone", 0.6),
    ("rubber", "rubber", 2.0),
    ("rubber", "stone", 1.5),
    ("stone", "stone", 0.7),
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
