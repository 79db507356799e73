"""Grasp profiles (docs/grasp-profile.md): strict loading, name checks, inference and printing.

:func:`load_profile` checks a profile's YAML on its own (keys, types, vectors) and leaves the
names of links, joints and DOFs unresolved: the core resolves them against the hand spec.
:func:`check_profile_names` resolves them here too, for errors that name the profile file.
:func:`infer_profile` guesses a profile for a simple hand from its spec alone, and
:func:`profile_yaml` prints a profile for a user to check and save beside the hand file.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from primgrasp.hands.errors import hand_error
from primgrasp.hands.spec import dof_limits, matrix_from_pose, pose_dict, spec_link_poses

__all__ = [
    "check_profile_names",
    "infer_profile",
    "load_profile",
    "parse_profile",
    "profile_yaml",
]

PRESHAPES = ("cylindrical", "spherical", "precision", "hook")
KEYS = (
    "schema_version",
    "palm_link",
    "palm_offset",
    "approach",
    "thumb",
    "preshapes",
    "close",
    "standoff",
    "materials",
    "mount",
)
DEFAULT_APPROACH = (0.0, 0.0, 1.0)
DEFAULT_THUMB = (0.0, -1.0, 0.0)
_PARALLEL_SIN = 1e-6  # |sin(angle)| below this: approach and thumb count as parallel


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _number(src: str, key: str, v: Any) -> float:
    if not _is_number(v):
        raise hand_error(src, key, f"expected a finite number, got {v!r}")
    return float(v)


def _vector(src: str, key: str, v: Any, n: int) -> list[float]:
    if not isinstance(v, list) or len(v) != n or not all(_is_number(x) for x in v):
        raise hand_error(src, key, f"expected a list of {n} finite numbers, got {v!r}")
    return [float(x) for x in v]


def _direction(src: str, key: str, v: Any) -> list[float]:
    vec = np.asarray(_vector(src, key, v, 3))
    n = float(np.linalg.norm(vec))
    if n < 1e-12:
        raise hand_error(src, key, f"{v!r} has zero length; expected a non-zero direction")
    return [float(x) for x in vec / n]


def _mapping(src: str, key: str, v: Any) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise hand_error(src, key, f"expected a mapping, got {type(v).__name__}")
    for k in v:
        if not isinstance(k, str) or not k:
            raise hand_error(src, key, f"key {k!r}: expected a non-empty string")
    return v


def _pose(src: str, key: str, v: Any) -> dict[str, list[float]]:
    v = _mapping(src, key, v)
    extra = sorted(set(v) - {"position", "wxyz"})
    if extra:
        raise hand_error(src, f"{key}.{extra[0]}", "unknown key; expected position and wxyz")
    for k in ("position", "wxyz"):
        if k not in v:
            raise hand_error(src, f"{key}.{k}", "missing; a pose needs position and wxyz")
    pos = _vector(src, f"{key}.position", v["position"], 3)
    q = _vector(src, f"{key}.wxyz", v["wxyz"], 4)
    if float(np.linalg.norm(q)) < 1e-12:
        raise hand_error(src, f"{key}.wxyz", "zero quaternion; expected a rotation (w, x, y, z)")
    return pose_dict(pos, q)


def _check_not_parallel(src: str, key: str, approach: list[float], thumb: list[float]) -> None:
    s = float(np.linalg.norm(np.cross(approach, thumb)))
    if s < _PARALLEL_SIN:
        raise hand_error(
            src, key, f"approach {approach} and thumb {thumb} are parallel; expected them apart"
        )


def parse_profile(doc: Any, src: str = "<profile>") -> dict[str, Any]:
    """Check a profile given as parsed YAML; return it normalised (floats, unit directions).

    Only the keys present are returned (the core applies the defaults). Raises a one-line
    :class:`HandError` ``"SRC: KEY: ..."`` on the first fault.
    """
    if not isinstance(doc, dict):
        raise hand_error(src, "", f"expected a mapping of profile keys, got {type(doc).__name__}")
    for k in doc:
        if k not in KEYS:
            raise hand_error(src, str(k), f"unknown key; expected one of {', '.join(KEYS)}")
    if "schema_version" not in doc:
        raise hand_error(src, "schema_version", "missing; expected schema_version: 1")
    sv = doc["schema_version"]
    if not isinstance(sv, int) or isinstance(sv, bool) or sv != 1:
        raise hand_error(src, "schema_version", f"expected the integer 1, got {sv!r}")
    out: dict[str, Any] = {"schema_version": 1}
    if "palm_link" in doc:
        if not isinstance(doc["palm_link"], str) or not doc["palm_link"]:
            raise hand_error(src, "palm_link", f"expected a link name, got {doc['palm_link']!r}")
        out["palm_link"] = doc["palm_link"]
    for k in ("palm_offset", "mount"):
        if k in doc:
            out[k] = _pose(src, k, doc[k])
    for k in ("approach", "thumb"):
        if k in doc:
            out[k] = _direction(src, k, doc[k])
    if "approach" in out or "thumb" in out:
        key = "thumb" if "thumb" in out else "approach"
        _check_not_parallel(
            src,
            key,
            out.get("approach", list(DEFAULT_APPROACH)),
            out.get("thumb", list(DEFAULT_THUMB)),
        )
    if "preshapes" in doc:
        pre = _mapping(src, "preshapes", doc["preshapes"])
        out["preshapes"] = {}
        for name, values in pre.items():
            if name not in PRESHAPES:
                raise hand_error(
                    src, f"preshapes.{name}", f"unknown preshape; expected {', '.join(PRESHAPES)}"
                )
            vals = _mapping(src, f"preshapes.{name}", values)
            out["preshapes"][name] = {
                j: _number(src, f"preshapes.{name}.{j}", x) for j, x in vals.items()
            }
    if "close" in doc:
        close = _mapping(src, "close", doc["close"])
        out["close"] = {}
        for j, x in close.items():
            v = _number(src, f"close.{j}", x)
            if v == 0.0:
                raise hand_error(
                    src, f"close.{j}", "zero speed; expected a signed speed (omit a still DOF)"
                )
            out["close"][j] = v
    if "standoff" in doc:
        v = _number(src, "standoff", doc["standoff"])
        if v <= 0.0:
            raise hand_error(src, "standoff", f"expected a positive distance (m), got {v}")
        out["standoff"] = v
    if "materials" in doc:
        mats = _mapping(src, "materials", doc["materials"])
        for link, mat in mats.items():
            if not isinstance(mat, str) or not mat:
                raise hand_error(src, f"materials.{link}", f"expected a material name, got {mat!r}")
        out["materials"] = dict(mats)
    return out


def load_profile(path: str | PathLike[str]) -> dict[str, Any]:
    """Load and check a grasp profile YAML file (docs/grasp-profile.md).

    Returns the profile dict with only the keys the file has, normalised: numbers as floats,
    ``approach``/``thumb`` as unit vectors, poses as spec pose dicts (unit quaternions).
    Names of links, joints and DOFs are not resolved (see :func:`check_profile_names`).

    Raises
    ------
    HandError : one line naming the file and the key: unreadable YAML, unknown keys, wrong
        types, ``schema_version`` other than the integer 1, zero-length or parallel
        ``approach``/``thumb``, unknown preshape names, zero ``close`` speeds.
    """
    src = str(path)
    p = Path(path).expanduser()
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError as e:
        raise hand_error(src, "", "profile file not found") from e
    except OSError as e:
        raise hand_error(src, "", f"profile file unreadable: {e.strerror or e}") from e
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(e, "problem", None) or str(e)
        raise hand_error(src, "", f"not valid YAML{at}: {problem}") from e
    return parse_profile(doc, src)


def _movable_names(spec: Mapping[str, Any]) -> list[str]:
    names: list[str] = []
    for n in [*spec["dofs"], *(j["name"] for j in spec["joints"] if j["type"] != "fixed")]:
        if n not in names:
            names.append(n)
    return names


def check_profile_names(
    profile: Mapping[str, Any], spec: Mapping[str, Any], path: str | PathLike[str] = "<profile>"
) -> None:
    """Resolve a profile's names against a hand spec; a one-line :class:`HandError` if one fails.

    ``palm_link`` and ``materials`` keys (but ``"*"``) must be links; ``preshapes.*`` and
    ``close`` keys must be DOFs or movable joints. The message names ``path`` and the field,
    e.g. ``hand.yaml: preshapes.cylindrical.j3: no joint or DOF of that name; expected one of
    j1, j2``.
    """
    src = str(path)
    links = [lk["name"] for lk in spec["links"]]
    movable = _movable_names(spec)
    if "palm_link" in profile and profile["palm_link"] not in links:
        raise hand_error(
            src, "palm_link", f"no link of that name; expected one of {', '.join(links)}"
        )
    named = [
        (f"preshapes.{name}.{j}", j)
        for name, values in profile.get("preshapes", {}).items()
        for j in values
    ] + [(f"close.{j}", j) for j in profile.get("close", {})]
    for field, j in named:
        if j not in movable:
            raise hand_error(
                src, field, f"no joint or DOF of that name; expected one of {', '.join(movable)}"
            )
    for link in profile.get("materials", {}):
        if link != "*" and link not in links:
            raise hand_error(
                src,
                f"materials.{link}",
                f"no link of that name; expected '*' or one of {', '.join(links)}",
            )


def _piece_centre(piece: Mapping[str, Any]) -> np.ndarray:
    t = matrix_from_pose(piece["pose"])
    local = np.zeros(3)
    if piece["type"] == "convex":
        local = np.asarray(piece["vertices"], dtype=float).mean(axis=0)
    return t[:3, :3] @ local + t[:3, 3]


def _tip_centres(
    spec: Mapping[str, Any], tips: list[Mapping[str, Any]], q: Mapping[str, float]
) -> np.ndarray:
    poses = spec_link_poses(spec, q)
    out = []
    for lk in tips:
        local = np.mean([_piece_centre(p) for p in lk["pieces"]], axis=0)
        t = poses[lk["name"]]
        out.append(t[:3, :3] @ local + t[:3, 3])
    return np.asarray(out)


def _mean_pair_distance(points: np.ndarray) -> float:
    n = len(points)
    d = [np.linalg.norm(points[i] - points[k]) for i in range(n) for k in range(i + 1, n)]
    return float(np.mean(d))


def _clean(v: np.ndarray) -> list[float]:
    return [0.0 if abs(float(x)) < 1e-12 else float(x) for x in v]


def infer_profile(spec: Mapping[str, Any]) -> dict[str, Any]:
    """Guess a grasp profile for a simple hand from its spec (when no profile file is given).

    - ``palm_link``: the root link (palm frame = root frame, no offset).
    - fingertips: the leaf links (children of no joint) that have collision pieces; their
      centre is the mean of their pieces' centres.
    - ``close``: per DOF, +1.0 or -1.0, the sign of motion that decreases the mean pairwise
      distance between the fingertip centres, by a central difference at the middle of every
      DOF's range; a DOF that does not change that distance gets no entry (it stays still).
    - open state: each closing DOF at the limit opposite its closing direction, the others at
      0 clamped into their range; ``preshapes`` ``cylindrical`` and ``spherical`` are both that.
    - ``approach``: the unit vector from the palm origin to the fingertips' centroid (open).
    - ``thumb``: perpendicular to the approach, along the principal axis of the fingertips'
      spread in the plane across the approach (open state). Its sign points to the side of
      the fingertips' centroid with fewer fingertips (a lone thumb opposing fingers); on a tie
      (a symmetric gripper) the sign that makes its largest component negative (the Franka
      hand then gets -y, as in docs/grasp-profile.md). With no spread, -y (or -x) made
      perpendicular to the approach.

    Raises
    ------
    HandError : fewer than two fingertips, or fingertips centred on the palm origin.
    """
    src = str(spec.get("source", spec.get("name", "<spec>")))
    children = {j["parent"] for j in spec["joints"]}
    tips = [lk for lk in spec["links"][1:] if lk["name"] not in children and lk["pieces"]]
    if len(tips) < 2:
        raise hand_error(
            src,
            "grasp profile",
            f"cannot infer one: {len(tips)} fingertip link(s) with geometry, expected 2 or more; "
            "write a profile (docs/grasp-profile.md)",
        )
    limits = {d: dof_limits(spec, d) for d in spec["dofs"]}
    mid = {d: 0.5 * (lo + hi) for d, (lo, hi) in limits.items()}
    close: dict[str, float] = {}
    for d, (lo, hi) in limits.items():
        eps = max(1e-6, 1e-4 * (hi - lo))
        plus = _mean_pair_distance(_tip_centres(spec, tips, {**mid, d: mid[d] + eps}))
        minus = _mean_pair_distance(_tip_centres(spec, tips, {**mid, d: mid[d] - eps}))
        if abs(plus - minus) > 1e-12:
            close[d] = 1.0 if plus < minus else -1.0
    open_q: dict[str, float] = {}
    for d, (lo, hi) in limits.items():
        if d in close:
            open_q[d] = lo if close[d] > 0 else hi
        else:
            open_q[d] = float(np.clip(0.0, lo, hi))
    centres = _tip_centres(spec, tips, open_q)
    centroid = centres.mean(axis=0)
    n = float(np.linalg.norm(centroid))
    if n < 1e-9:
        raise hand_error(
            src, "grasp profile", "cannot infer an approach: the fingertips centre on the palm"
        )
    approach = centroid / n
    spread = centres - centroid
    spread -= np.outer(spread @ approach, approach)
    w, v = np.linalg.eigh(spread.T @ spread)
    if w[-1] > 1e-18:
        thumb = v[:, -1]
        proj = spread @ thumb
        tol = 1e-9 * float(np.max(np.abs(proj)))
        pos, neg = int(np.sum(proj > tol)), int(np.sum(proj < -tol))
        if pos != neg:
            thumb = thumb if pos < neg else -thumb
        elif thumb[int(np.argmax(np.abs(thumb)))] > 0:
            thumb = -thumb
    else:
        thumb = np.asarray(DEFAULT_THUMB)
        if abs(float(thumb @ approach)) > 0.9:
            thumb = np.array([-1.0, 0.0, 0.0])
    thumb = thumb - (thumb @ approach) * approach
    thumb /= np.linalg.norm(thumb)
    preshape = {d: float(q) for d, q in open_q.items()}
    return {
        "schema_version": 1,
        "palm_link": spec["links"][0]["name"],
        "approach": _clean(approach),
        "thumb": _clean(thumb),
        "preshapes": {"cylindrical": dict(preshape), "spherical": dict(preshape)},
        "close": close,
    }


def _plain(obj: Any) -> Any:
    """Plain YAML types: floats (``-0.0`` as ``0.0``), dicts, lists."""
    if isinstance(obj, (float, np.floating)):
        return float(obj) + 0.0
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [_plain(v) for v in obj]
    return obj


def profile_yaml(profile: Mapping[str, Any]) -> str:
    """The profile as YAML text that :func:`load_profile` reads back to the same dict.

    Floats are written in full (``repr``), so the round trip is exact.
    """
    body = yaml.safe_dump(
        _plain(dict(profile)), sort_keys=False, default_flow_style=None, allow_unicode=True
    )
    return "# primgrasp grasp profile (docs/grasp-profile.md)\n" + body
