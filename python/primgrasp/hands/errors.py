"""The one error the hand loaders raise: a bad hand file or profile, said in one line.

Every message names the file, then the element or field, then what was expected, e.g.
``hand.urdf: joint 'j2': unknown type 'planar'; expected revolute, continuous, prismatic or
fixed``.
"""

from __future__ import annotations

from os import PathLike

from primgrasp.errors import HandError

__all__ = ["HandError", "hand_error"]


def hand_error(path: str | PathLike[str], where: str, what: str) -> HandError:
    """Build a one-line :class:`HandError` ``"PATH: WHERE: WHAT"`` (newlines folded into ``; ``).

    Parameters
    ----------
    path : the file the problem is in (as the user named it).
    where : the element or field, e.g. ``"joint 'j2'"`` or ``"preshapes.cylindrical"``.
    what : what is wrong and what was expected.
    """
    parts = [str(path), where, what] if where else [str(path), what]
    msg = ": ".join(parts)
    msg = "; ".join(s.strip() for s in msg.splitlines() if s.strip())
    return HandError(msg)
