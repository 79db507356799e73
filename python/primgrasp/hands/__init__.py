"""Hands from files: URDF and MJCF hands and their grasp profiles, as hand spec dicts.

A *hand spec* (docs/hand-spec.md) is the plain dict the Rust core compiles into a hand model;
a *grasp profile* (docs/grasp-profile.md) says which link is the palm, where the hand approaches
from and how it closes. :func:`load_hand_spec` reads either file format and attaches a profile,
loaded from a YAML file or, without one, inferred (with a warning).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from os import PathLike
from pathlib import Path
from typing import Any

from primgrasp.hands.errors import HandError, hand_error
from primgrasp.hands.mjcf import load_mjcf
from primgrasp.hands.model import (
    BUILTIN_HANDS,
    Hand,
    builtin_hand,
    compile_spec,
    default_hand,
    load_hand,
)
from primgrasp.hands.profile import (
    check_profile_names,
    infer_profile,
    load_profile,
    parse_profile,
    profile_yaml,
)
from primgrasp.hands.spec import pose_dict, spec_link_poses, validate_spec
from primgrasp.hands.urdf import load_urdf

__all__ = [
    "BUILTIN_HANDS",
    "Hand",
    "HandError",
    "builtin_hand",
    "check_profile_names",
    "compile_spec",
    "default_hand",
    "infer_profile",
    "load_hand",
    "load_hand_spec",
    "load_mjcf",
    "load_profile",
    "load_urdf",
    "parse_profile",
    "pose_dict",
    "profile_yaml",
    "spec_link_poses",
    "validate_spec",
]


def load_hand_spec(
    path: str | PathLike[str],
    profile: str | PathLike[str] | Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Load a hand file (``.urdf``, or MJCF ``.xml``/``.mjcf``) into a spec with a ``profile``.

    Parameters
    ----------
    path : the hand file.
    profile : a grasp profile YAML file, or an already parsed profile mapping (checked as if
        read from a file), or None: a profile is inferred (:func:`infer_profile`) and a one-line
        ``UserWarning`` says so.

    Raises
    ------
    HandError : one line naming the file and element (hand file, profile, or unknown suffix).
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".urdf":
        spec = load_urdf(path)
    elif suffix in (".xml", ".mjcf"):
        spec = load_mjcf(path)
    else:
        raise hand_error(
            path,
            "",
            f"unknown hand file type {suffix or '(none)'!r}; expected .urdf, .xml or .mjcf",
        )
    validate_spec(spec, path)
    if profile is None:
        prof = infer_profile(spec)
        warnings.warn(
            f"{path}: no grasp profile given; inferred one (palm {prof['palm_link']}, approach "
            f"{[round(v, 3) for v in prof['approach']]}, thumb "
            f"{[round(v, 3) for v in prof['thumb']]}); save profile_yaml(spec['profile']) "
            "beside the hand file to check and keep it",
            UserWarning,
            stacklevel=2,
        )
    elif isinstance(profile, Mapping):
        prof = parse_profile(dict(profile), "<profile>")
        check_profile_names(prof, spec, "<profile>")
    else:
        prof = load_profile(profile)
        check_profile_names(prof, spec, profile)
    spec["profile"] = prof
    return spec
