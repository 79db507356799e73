"""The hand as drawn: each link's shape from the recorded collision pieces (any hand, without
its file; a built-in hand's from :func:`primgrasp.hands.load_hand` in older results), the link
poses of a grasp (recorded, or the hand's forward kinematics for older files), the hand's parts
at those poses, and joint values with their units."""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import trimesh

from primgrasp.drawing.colors import HAND_COLOR, RGB
from primgrasp.drawing.parts import Part, merge_meshes, record_pose
from primgrasp.poses import transform
from primgrasp.scene_record import HandRecord, LinkRecord

if TYPE_CHECKING:
    from primgrasp.results import Grasp, PlanResult


LinkMeshes = dict[str, tuple[np.ndarray, np.ndarray]]


def piece_mesh(piece: Mapping[str, Any], sections: int = 20) -> trimesh.Trimesh:
    """One hand-spec collision piece (docs/hand-spec.md) as a mesh in its link's frame: a box
    of ``half_extents``, a sphere of ``radius``, a capsule or cylinder of ``radius`` and
    ``half_length`` along the piece's z, or the convex hull of ``vertices``; then placed by the
    piece's ``pose``. Raises ValueError for another ``type``."""
    t = piece.get("type")
    if t == "box":
        m = trimesh.creation.box(extents=[2.0 * float(x) for x in piece["half_extents"]])
    elif t == "sphere":
        m = trimesh.creation.icosphere(subdivisions=2, radius=float(piece["radius"]))
    elif t == "capsule":
        m = trimesh.creation.capsule(
            height=2.0 * float(piece["half_length"]),
            radius=float(piece["radius"]),
            count=[sections, sections],
        )
        m.apply_translation(-0.5 * (m.bounds[0] + m.bounds[1]))  # centred, whatever the version
    elif t == "cylinder":
        m = trimesh.creation.cylinder(
            radius=float(piece["radius"]),
            height=2.0 * float(piece["half_length"]),
            sections=sections,
        )
    elif t == "convex":
        m = trimesh.convex.convex_hull(np.asarray(piece["vertices"], dtype=np.float64))
    else:
        raise ValueError(
            f"hand piece type: expected box, sphere, capsule, cylinder or convex, got {t!r}"
        )
    pos, q = record_pose(piece.get("pose"))
    return trimesh.Trimesh(transform(m.vertices, pos, q), m.faces, process=False)


def link_meshes(links: Sequence[LinkRecord]) -> LinkMeshes:
    """Link name -> (vertices (n, 3) m, faces (m, 3)) in the link frame, from a recorded hand's
    ``links`` (:attr:`primgrasp.scene_record.HandRecord.links`): each link's pieces' meshes
    joined. Links without pieces get none; unreadable pieces are skipped with a warning."""
    out: LinkMeshes = {}
    for link in links:
        name = link.name
        meshes = []
        for j, piece in enumerate(link.pieces):
            try:
                meshes.append(piece_mesh(piece))
            except (KeyError, TypeError, ValueError) as e:
                warnings.warn(f"hand link {name} piece {j}: not drawn: {e}", stacklevel=2)
        if meshes:
            v, f = merge_meshes(
                (np.asarray(m.vertices), np.asarray(m.faces, np.int64)) for m in meshes
            )
            out[name] = (v, f)
    return out


@dataclass(frozen=True, eq=False)
class HandModel:
    """The hand of a result as drawn: its name, each link's mesh in the link frame, and the
    compiled hand for forward kinematics when a grasp lacks ``link_poses``.

    Attributes:
        name: the hand's name (``barrett_bh8``, the file's robot name, ...).
        links: link name -> (vertices (n, 3) m, faces (m, 3)) in the link frame.
        materials: link name -> material, as recorded.
        record: the results' ``scene.hand`` (None: not recorded, the Barrett).
    """

    name: str
    links: LinkMeshes
    materials: dict[str, str]
    record: HandRecord | None = None

    @functools.cached_property
    def hand(self) -> Any:
        """The compiled hand (:class:`primgrasp.hands.Hand`) for forward kinematics: the
        built-in hand recorded (with its ``params``), else the recorded hand file with the
        recorded ``profile`` (without one, an inferred profile, with a warning: its palm frame
        may not be the plan's). Raises HandError when neither can be loaded."""
        from primgrasp.hands import BUILTIN_HANDS, HandError, load_hand

        rec = self.record or HandRecord()
        name = rec.name or self.name
        source = rec.source or ""
        builtin = source.split(":", 1)[1] if source.startswith("builtin:") else name
        if builtin in BUILTIN_HANDS:
            return load_hand(builtin, **dict(rec.params or {}))
        if source and Path(source).is_file():
            if rec.profile is not None:
                return load_hand(source, rec.profile)
            warnings.warn(
                f"results: scene.hand: no grasp profile recorded for {source}; the forward "
                "kinematics of grasps without link_poses use an inferred one (palm frame may "
                "differ from the plan's)",
                stacklevel=2,
            )
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # load_hand's own inferred-profile warning
                return load_hand(source)
        raise HandError(f"results: scene.hand: cannot load hand {name!r} (source {source!r})")

    @property
    def link_names(self) -> tuple[str, ...]:
        """The names of the links that have a shape."""
        return tuple(self.links)

    @functools.cached_property
    def joint_kinds(self) -> dict[str, str]:
        """Joint name -> ``revolute`` or ``prismatic`` (:func:`probe_joints` of
        :attr:`hand`); empty when the hand cannot be loaded (then values are shown bare)."""
        if self.record is not None and self.record.joint_types is not None:
            return dict(self.record.joint_types)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the kinds do not depend on the profile
                h = self.hand
            return {k: str(v["type"]) for k, v in probe_joints(h).items()}
        except Exception:  # a hand file moved or unreadable: no units, still drawn
            return {}


def probe_joints(hand: Any) -> dict[str, dict[str, Any]]:
    """A hand's moving joints from the core's joint table: joint name -> ``type`` (revolute or
    prismatic), ``lower``, ``upper`` (rad or m), ``dof``, ``scale``, ``offset``."""
    return {j["name"]: dict(j) for j in hand.joints if j["type"] != "fixed"}


def joint_value_text(value: float, kind: str, digits: int = 1) -> str:
    """A joint value with its unit: degrees for a revolute joint, millimetres for a prismatic
    one, the plain number (rad or m) when the kind is unknown."""
    if kind == "revolute":
        return f"{math.degrees(value):.{digits}f}°"
    if kind == "prismatic":
        return f"{value * 1e3:.{digits}f} mm"
    return f"{value:.4g}"


def joints_text(joints: Mapping[str, float], hand: HandModel, digits: int = 1) -> str:
    """A grasp's joint values, ``name value`` with units (:func:`joint_value_text`)."""
    kinds = hand.joint_kinds
    return ", ".join(
        f"{k} {joint_value_text(v, kinds.get(k, ''), digits)}" for k, v in joints.items()
    )


def hand_model_of(record: HandRecord | None, hand: Any = None) -> HandModel:
    """The :class:`HandModel` of a results' ``scene.hand``: the recorded ``links`` pieces, or
    for files that record only a built-in hand's name the shapes of
    :func:`primgrasp.hands.load_hand` of it; the Barrett when nothing is recorded.
    ``hand`` (a :class:`primgrasp.hands.Hand`), when the caller has the plan's hand (a hand
    file with its profile), serves the forward kinematics instead of loading one."""
    if record is None or record == HandRecord():
        record = HandRecord(name="barrett_bh8")
    if record.links:
        mats = {k.name: k.material or "" for k in record.links}
        model = HandModel(record.name or "hand", link_meshes(record.links), mats, record)
    else:
        from primgrasp.hands import load_hand

        if hand is None:
            hand = load_hand(record.name or "", **dict(record.params or {}))
        desc = HandRecord.from_dict(hand.describe())
        links = desc.links or ()
        mats = {k.name: k.material or "" for k in links}
        model = HandModel(hand.name, link_meshes(links), mats, record)
    if hand is not None:
        model.__dict__["hand"] = hand  # the cached_property's value: given, or just loaded
    return model


def hand_model(result: PlanResult, hand: Any = None) -> HandModel:
    """The hand of a plan result (its ``scene.hand``), see :func:`hand_model_of`."""
    return hand_model_of(result.scene.hand, hand)


def hand_link_meshes(hand: HandModel | PlanResult) -> LinkMeshes:
    """Each link's shape in its own frame: (vertices (n, 3) m, faces (m, 3)) (copies)."""
    h = hand if isinstance(hand, HandModel) else hand_model(hand)
    return {k: (v.copy(), f.copy()) for k, (v, f) in h.links.items()}


def grasp_link_poses(
    grasp: Grasp, hand: HandModel | None = None
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Link name -> (position (3,) m, wxyz (4,)) in the object frame: the stored poses, or,
    when a file lacks them, the forward kinematics of ``hand`` (the Barrett if None) at the
    stored palm pose and joints."""
    poses = grasp.link_poses
    if not poses:
        h = hand.hand if hand is not None else hand_model_of(None).hand
        raw = h.link_poses(grasp.position, grasp.wxyz, dict(grasp.joints))
        return {
            k: (np.asarray(v["position"], float), np.asarray(v["wxyz"], float))
            for k, v in raw.items()
        }
    return {k: (np.asarray(p, float), np.asarray(q, float)) for k, (p, q) in poses.items()}


def link_parts(
    hand: HandModel, poses: Mapping[str, Any], color: RGB = HAND_COLOR, prefix: str = "hand"
) -> list[Part]:
    """The hand's links placed at ``poses`` (link name -> (position, wxyz) or
    ``{position, wxyz}``), one part per link that has a shape."""
    parts = []
    for link, pose in poses.items():
        if link not in hand.links:
            continue
        pos, q = record_pose(pose) if isinstance(pose, Mapping) else pose
        v, f = hand.links[link]
        parts.append(Part(f"{prefix}/{link}", "hand", transform(v, pos, q), f, color))
    return parts


def hand_parts(
    grasp: Grasp, hand: HandModel, color: RGB = HAND_COLOR, prefix: str = "hand"
) -> list[Part]:
    """The closed hand of a grasp, one part per link that has a shape, in the object frame."""
    return link_parts(hand, grasp_link_poses(grasp, hand), color, prefix)
