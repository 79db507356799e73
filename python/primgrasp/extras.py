"""Optional dependencies: imported when a feature that needs one is used, never at import.

The core install (``pip install primgrasp``) plans grasps with the built-in hands and objects;
the rest sits behind extras, named in ``pyproject.toml``:

- ``viewer``: viser and pillow (``primgrasp view``, ``plan --view``);
- ``report``: matplotlib and pillow (``primgrasp report``, ``gws``, ``hand -o``);
- ``fitting``: coacd (primitives fitted to a mesh: ``primgrasp primitives``, a mesh given to
  ``plan``);
- ``hands``: mujoco and yourdfpy (URDF and MJCF hands; MuJoCo also runs ``validate``, whose
  object pieces come from ``fitting``);
- ``batch``: pyarrow (``primgrasp batch`` and ``dataset``, ``primgrasp.batch``);
- ``reach``: ompl and ruckig (arm paths: ``plan --reach``, ``primgrasp reach``);
- ``all``: every one of them.

A missing one is a :class:`MissingExtraError`, one line naming the ``pip install`` command.
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["EXTRAS", "MissingExtraError", "require"]

#: The extra that provides each optional module (the import name's first part).
EXTRAS: dict[str, str] = {
    "viser": "viewer",
    "PIL": "report",
    "matplotlib": "report",
    "coacd": "fitting",
    "mujoco": "hands",
    "yourdfpy": "hands",
    "pyarrow": "batch",
    "ompl": "reach",
    "ruckig": "reach",
}


class MissingExtraError(ImportError):
    """An optional dependency that is not installed; the message names the pip command."""


def require(module: str, feature: str) -> ModuleType:
    """Import ``module`` (e.g. ``"matplotlib.figure"``) for ``feature``, or raise a one-line
    :class:`MissingExtraError` naming the extra to install."""
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as e:
        top = module.split(".")[0]
        if e.name is None or e.name.split(".")[0] != top:
            raise  # the module is there but one of its own imports failed: not ours to rename
        extra = EXTRAS.get(top, "all")
        raise MissingExtraError(
            f"{feature} needs {top}, an optional dependency: pip install 'primgrasp[{extra}]'"
        ) from None
