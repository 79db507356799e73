"""A grasp and the candidates as drawn: contacts with their friction cones, the candidate
starting positions (the paper's Figure 4) coloured by outcome, the closed hand with its
contacts, and a grasp's one-line label and recorded validation trajectory."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from primgrasp.drawing.colors import CONE_COLOR, CONTACT_COLOR, OUTCOME_COLORS
from primgrasp.drawing.hand import HandModel, hand_parts
from primgrasp.drawing.parts import Part, arrow, cone, merge_meshes, sphere

if TYPE_CHECKING:
    from primgrasp.results import CandidateResult, Grasp, PlanResult


def contact_parts(grasp: Grasp, scale: float, prefix: str = "contacts") -> list[Part]:
    """The contacts of a grasp as small red balls and their friction cones.

    Each cone has its apex at the contact and half-angle ``atan(mu)``; it is the cone of
    contact forces, drawn opening outward along the surface normal (opposite the stored
    inward normal) so it stays visible outside the object. ``scale`` (m) is the scene's
    length (the object radius): balls are 2.5 % of it, cones 15 % long."""
    if not grasp.contacts:
        return []
    balls = merge_meshes(sphere(c.point, 0.025 * scale, 1) for c in grasp.contacts)
    cones = merge_meshes(
        cone(c.point, -np.asarray(c.normal), 0.15 * scale, 0.15 * scale * max(c.friction, 0.02))
        for c in grasp.contacts
    )
    return [
        Part(f"{prefix}/points", "contacts", balls[0], balls[1], CONTACT_COLOR),
        Part(f"{prefix}/cones", "cones", cones[0], cones[1], CONE_COLOR, 0.55),
    ]


def candidate_marker(c: CandidateResult, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """One starting position as in the paper's Figure 4: a ball at the palm centre, a long
    arrow along the approach direction and a short one along the thumb direction."""
    p = np.asarray(c.start_position, dtype=np.float64)
    return merge_meshes(
        [
            sphere(p, 0.05 * scale, 1),
            arrow(
                p, 0.55 * scale * np.asarray(c.approach), 0.012 * scale, 0.035 * scale, 0.12 * scale
            ),
            arrow(
                p, 0.28 * scale * np.asarray(c.thumb), 0.012 * scale, 0.035 * scale, 0.09 * scale
            ),
        ]
    )


def candidate_parts(
    result: PlanResult,
    scale: float,
    outcomes: Iterable[str] | None = None,
    prefix: str = "candidates",
) -> list[Part]:
    """The candidate starting positions (paper Figure 4), one part per outcome, coloured by
    outcome; ``outcomes`` keeps only those (None: all)."""
    keep = None if outcomes is None else set(outcomes)
    groups: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for c in result.candidates:
        if keep is not None and c.outcome not in keep:
            continue
        groups.setdefault(c.outcome, []).append(candidate_marker(c, scale))
    parts = []
    for outcome, meshes in groups.items():
        v, f = merge_meshes(meshes)
        color = OUTCOME_COLORS.get(outcome, (128, 128, 128))
        parts.append(Part(f"{prefix}/{outcome}", "candidates", v, f, color))
    return parts


def grasp_parts(grasp: Grasp, scale: float, hand: HandModel) -> list[Part]:
    """The closed hand (``hand``, e.g. ``scene_model(result).hand``) and the contacts (balls and
    friction cones) of a grasp."""
    return hand_parts(grasp, hand) + contact_parts(grasp, scale)


def grasp_label(result: PlanResult, rank: int) -> str:
    """A one-line description of the ranked grasp ``rank`` (0 = best)."""
    g = result.grasps[rank]
    c = result.candidates[g.candidate] if g.candidate < len(result.candidates) else None
    pre = c.preshape if c is not None else "?"
    if g.preshape_aperture is not None:  # a size-aware preshape (docs/sized-preshapes.md)
        pre += f", pre-closed to {g.preshape_aperture * 1e3:.0f} mm"
    v = g.validation
    held = ""
    if v is not None:  # the physics check's verdict (primgrasp.validate)
        held = "  held: yes" if v.held else f"  held: no ({v.reason})"
    return (
        f"#{rank + 1}  quality {g.quality:.4f}  candidate {g.candidate} ({pre})  "
        f"{len(g.contacts)} contacts  back-off {g.backoff_steps}{held}"
    )


def push_frames(g: Any) -> tuple[tuple[str, tuple[float, ...]], ...]:
    """A validated grasp's recorded object trajectory, the six pushes in turn: (direction,
    pose ``(x, y, z, w, qx, qy, qz)``) per frame; empty without frames."""
    v = getattr(g, "validation", None)
    if v is None:
        return ()
    return tuple(
        (q.direction, tuple(float(x) for x in f)) for q in v.pushes for f in q.frames or ()
    )
