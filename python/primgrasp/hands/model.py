"""The hand a plan uses: a model compiled by the Rust core, from a built-in name or a file.

:func:`load_hand` takes a built-in name (``primgrasp.hands.BUILTIN_HANDS``: ``barrett_bh8``,
``parallel_jaw``), a URDF file or an MJCF file (with an optional grasp profile,
docs/grasp-profile.md), and returns a :class:`Hand`: the core's immutable model plus what a
results file records of it (:meth:`Hand.describe`: name, source, every link's collision
pieces, joint and DOF names), so that the viewer, the report and ``gws`` can draw any hand
without reloading its file.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

from primgrasp import _core
from primgrasp.hands.errors import HandError

BUILTIN_HANDS: tuple[str, ...] = tuple(_core.BUILTIN_HANDS)
"""The names of the built-in hands (the core's list)."""

HAND_FILE_SUFFIXES: tuple[str, ...] = (".urdf", ".xml", ".mjcf")
"""File suffixes :func:`load_hand` reads: URDF, and MJCF as ``.xml`` or ``.mjcf``."""


@dataclass(frozen=True, eq=False)
class Hand:
    """A hand model compiled by the core (immutable), with where it came from.

    Attributes:
        core: the core's model (``primgrasp._core.Hand``).
        source: ``builtin:NAME`` or the hand file's path.
        params: the built-in hand's size parameters (m), if any were given.
        profile: a hand file's grasp profile as loaded or inferred (docs/grasp-profile.md).
    """

    core: Any
    source: str
    params: Mapping[str, Any] = field(default_factory=dict)
    profile: Mapping[str, Any] | None = None

    @property
    def name(self) -> str:
        """The model's name (``barrett_bh8``, or the file's robot/model name)."""
        return str(self.core.name)

    @property
    def link_names(self) -> tuple[str, ...]:
        """Link names, the root first (the file's own names; MJCF: body names)."""
        return tuple(self.core.link_names)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Moving joint names: the keys of a grasp's ``joints``."""
        return tuple(self.core.joint_names)

    @functools.cached_property
    def joints(self) -> tuple[dict[str, Any], ...]:
        """The joint table (fixed joints included), each a dict: ``name``, ``type`` (revolute,
        prismatic, fixed), ``parent``, ``child``, ``lower``, ``upper`` (rad or m), ``dof``,
        ``scale``, ``offset`` (``q = scale * q_dof + offset``), ``breakaway``, ``origin``
        (the joint frame in the parent link, ``position`` and ``wxyz``; None: identity) and
        the motion in that frame: ``axis`` (revolute, prismatic) or ``dh`` (``theta0``, ``d``,
        ``a``, ``alpha``: ``Rz(q + theta0) Tz(d) Tx(a) Rx(alpha)``)."""
        return tuple(dict(j) for j in self.core.joints)

    @property
    def dof_names(self) -> tuple[str, ...]:
        """DOF names."""
        return tuple(self.core.dof_names)

    @property
    def preshape_names(self) -> tuple[str, ...]:
        """The preshapes the hand has (of spherical, cylindrical, precision_tip, hook)."""
        return tuple(self.core.preshape_names)

    def preshape_joints(self, preshape: str) -> dict[str, float]:
        """Joint values (rad or m) of the open state of ``preshape`` (or of its fallback)."""
        return dict(self.core.preshape_joints(preshape))

    def preshape_used(self, preshape: str) -> str:
        """The preshape a rule asking for ``preshape`` gets on this hand."""
        return str(self.core.preshape_used(preshape))

    @functools.cached_property
    def geometry(self) -> dict[str, list[dict[str, Any]]]:
        """Link name -> collision pieces as hand-spec piece dicts (m, link frame)."""
        return {name: list(pieces) for name, pieces in self.core.geometry()}

    def link_poses(
        self, position: Any, wxyz: Any, joints: Mapping[str, float]
    ) -> dict[str, dict[str, list[float]]]:
        """Link name -> ``{position (3,) m, wxyz (4,)}`` with the palm frame at
        (``position``, ``wxyz``) and the named joint values (others: the open preshape's)."""
        return dict(
            self.core.link_poses(
                [float(x) for x in position],
                [float(x) for x in wxyz],
                {str(k): float(v) for k, v in joints.items()},
            )
        )

    def describe(self, materials: Mapping[str, str] | None = None) -> dict[str, Any]:
        """What a results file records of the hand: ``name``, ``source``, ``params``,
        ``links`` (each ``name``, ``material`` and ``pieces``), ``joints``, ``joint_frames``
        (each joint's ``origin`` in its parent and its ``axis`` or ``dh`` motion, with its
        limits and coupling: what the validation scene is built from), ``dofs`` and
        ``preshapes``; ``materials`` (link or ``*`` -> material) as the scene set them."""
        mats = dict(self.core.link_materials)
        if materials:
            star = materials.get("*")
            for link in mats:
                mats[link] = materials.get(link, star or mats[link])
        return {
            "name": self.name,
            "source": self.source,
            "params": dict(self.params),
            "links": [
                {"name": n, "material": mats[n], "pieces": pieces}
                for n, pieces in self.geometry.items()
            ],
            "joints": list(self.joint_names),
            "joint_types": {j["name"]: j["type"] for j in self.joints if j["type"] != "fixed"},
            "joint_frames": [
                {k: j[k] for k in _FRAME_KEYS if k in j} for j in self.joints if "origin" in j
            ],
            "dofs": list(self.dof_names),
            "preshapes": list(self.preshape_names),
            **({"profile": dict(self.profile)} if self.profile is not None else {}),
        }

    def __repr__(self) -> str:
        return (
            f"Hand({self.name!r}, {len(self.link_names)} links, {len(self.dof_names)} DOFs,"
            f" source={self.source!r})"
        )


#: What ``describe()['joint_frames']`` records of each joint (the core's joint table).
_FRAME_KEYS = (
    "name",
    "type",
    "parent",
    "child",
    "origin",
    "axis",
    "dh",
    "lower",
    "upper",
    "dof",
    "scale",
    "offset",
)


@functools.lru_cache(maxsize=8)
def _builtin(name: str, params_key: str) -> Hand:
    params = json.loads(params_key)
    raw = {
        k: [float(x) for x in (v if isinstance(v, list | tuple) else [v])]
        for k, v in params.items()
    }
    try:
        core = _core.builtin_hand(name, params=raw or None)
    except ValueError as e:
        raise HandError(f"hand {name}: {e}") from None
    return Hand(core, f"builtin:{name}", params)


def builtin_hand(name: str, **params: Any) -> Hand:
    """The built-in hand ``name`` (``BUILTIN_HANDS``); ``parallel_jaw`` takes sizes in metres:
    ``stroke``, ``finger_length``, ``pad_width``, ``pad_length``, ``finger_thickness``,
    ``palm_size`` (3,)."""
    if name not in BUILTIN_HANDS:
        raise HandError(
            f"hand: no built-in hand {name!r}; expected one of {', '.join(BUILTIN_HANDS)}"
        )
    for k, v in params.items():
        vals = v if isinstance(v, list | tuple) else [v]
        if not all(isinstance(x, int | float) and not isinstance(x, bool) for x in vals):
            raise HandError(f"hand {name}: {k}: expected a number (m), got {v!r}")
    return _builtin(name, json.dumps(params, sort_keys=True))


def compile_spec(spec: Mapping[str, Any], where: str) -> Any:
    """Compile a hand spec dict into the core's model; errors name ``where`` (the file) and the
    spec field."""
    slim = dict(spec)
    slim["links"] = [{k: v for k, v in link.items() if k != "visual"} for link in spec["links"]]
    try:
        return _core.compile_hand(json.dumps(slim))
    except ValueError as e:
        raise HandError(f"{where}: {e}") from None


def load_hand(
    hand: str | PathLike[str],
    profile: str | PathLike[str] | Mapping[str, Any] | None = None,
    **params: Any,
) -> Hand:
    """A hand by built-in name or from a file.

    Args:
        hand: a built-in name (``barrett_bh8``, ``parallel_jaw``) or a ``.urdf``, ``.xml`` or
            ``.mjcf`` file.
        profile: the grasp profile (a YAML file or a mapping) for a hand file; without one, a
            profile is inferred for simple hands and a warning says so.
        params: a built-in hand's sizes (m), e.g. ``load_hand("parallel_jaw", stroke=0.14)``.

    Raises:
        HandError: one line naming the file and the element or field.
    """
    text = str(hand)
    if text in BUILTIN_HANDS:
        if profile is not None:
            raise HandError(f"hand {text}: a built-in hand carries its own profile; got profile=")
        return builtin_hand(text, **params)
    path = Path(text)
    if path.suffix.lower() not in HAND_FILE_SUFFIXES:
        raise HandError(
            f"hand: {text!r} is neither a built-in hand ({', '.join(BUILTIN_HANDS)}) nor a hand"
            f" file ({', '.join(HAND_FILE_SUFFIXES)})"
        )
    if params:
        raise HandError(f"{text}: parameters are for built-in hands, got {', '.join(params)}")
    from primgrasp.hands import load_hand_spec

    spec = load_hand_spec(path, profile)
    where = (
        str(path)
        if profile is None or isinstance(profile, Mapping)
        else f"{path} (profile {profile})"
    )
    return Hand(compile_spec(spec, where), str(path), profile=spec.get("profile"))


def default_hand() -> Hand:
    """The paper's hand, the Barrett BH8."""
    return builtin_hand("barrett_bh8")
