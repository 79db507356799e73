"""The errors primgrasp raises: one base, one class per domain.

Every error primgrasp raises for bad input is a :class:`PrimgraspError`, so that
``except primgrasp.PrimgraspError`` catches them all; each domain has its own subclass, and the
compiled core raises the same classes (``crates/primgrasp-py`` imports them from here). Each is
still a ``ValueError``, as every one of them was before this hierarchy, so older
``except ValueError`` code keeps working. Messages are one line that names the file (where
there is one), the field and what was expected, e.g.
``scene.yaml: object.primitives[2].radius: must be > 0, got -0.01``.

This module imports nothing from primgrasp: every other module (and the core) may import it.
"""

from __future__ import annotations

__all__ = [
    "HandError",
    "PlanError",
    "PrimgraspError",
    "QualityError",
    "ResultsError",
    "SceneError",
]


class PrimgraspError(ValueError):
    """The base of every primgrasp error: bad input, said in one line naming the field."""


class SceneError(PrimgraspError):
    """A scene file or scene value that is not valid (object, mesh, primitives, sampling,
    materials, workcell, arm); the message names the field."""


class HandError(PrimgraspError):
    """A hand file, hand spec or grasp profile that cannot be used; the message is one line."""


class ResultsError(PrimgraspError):
    """A results file that cannot be read or does not follow the schema."""


class QualityError(PrimgraspError):
    """Contacts, wrenches or options a quality measure cannot be computed for."""


class PlanError(PrimgraspError):
    """A planner option that is not valid (density, conventions, threads, friction edges,
    quality, the candidate limit), or a plan too large for its limit."""
