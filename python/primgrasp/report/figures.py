"""The report's images: grasps like the paper's Figure 5, the candidate starts like Figure 4
(both rendered by :mod:`primgrasp.report.raster`), and matplotlib plots of the outcomes and
of the quality by rank. Every function returns PNG bytes of a fixed, documented size.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike

from primgrasp import drawing
from primgrasp.extras import require
from primgrasp.poses import quat_to_matrix, transform
from primgrasp.report import raster
from primgrasp.results import PlanResult
from primgrasp.typed import OUTCOMES

#: Size (width, height) in pixels of the matplotlib plots.
PLOT_SIZE: tuple[int, int] = (800, 400)
_PRESHAPE_COLORS = {
    "cylindrical": "#3b7dd8",
    "spherical": "#8e44ad",
    "precision_tip": "#16a085",
    "hook": "#c0392b",
}


def _see_through(parts: Sequence[drawing.Part], opacity: float = 0.3) -> list[drawing.Part]:
    return [replace(p, opacity=min(p.opacity, opacity)) for p in parts]


def approach_view(approach: ArrayLike, thumb: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The view direction (3,) (target to eye) and camera up (3,) for a hand approaching along
    ``approach`` with its thumb direction ``thumb``: the approach points down the image (palm
    on top), seen three-quarter from the side, mostly along ``approach x thumb``, the palm
    frame's x axis. The grasp profile puts every hand's palm frame so (approach +z, thumb -y,
    docs/grasp-profile.md), so this is the same view for every hand: the Barrett's fingers'
    closing plane, a parallel jaw's jaws side by side."""
    a, t = np.asarray(approach, float), np.asarray(thumb, float)
    s = np.cross(a, t)
    return 0.7 * s + 0.5 * t - 0.5 * a, -a


def palm_view(wxyz: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """:func:`approach_view` of a palm frame with rotation ``wxyz``: approach along its local
    +z, thumb along its local -y."""
    rot = quat_to_matrix(wxyz)
    return approach_view(rot[:, 2], -rot[:, 1])


def grasp_view(result: PlanResult, rank: int) -> tuple[np.ndarray, np.ndarray]:
    """The view direction (3,) (target to eye) and camera up (3,) for a ranked grasp, as in
    the paper's Figure 5: :func:`approach_view` of its candidate's approach and thumb (of the
    grasp's palm frame when the candidate is missing)."""
    g = result.grasps[rank]
    c = result.candidates[g.candidate] if g.candidate < len(result.candidates) else None
    if c is None:
        return palm_view(g.wxyz)
    return approach_view(c.approach, c.thumb)


def grasp_image(
    result: PlanResult, scene: drawing.SceneModel, rank: int, size: tuple[int, int] = (640, 480)
) -> bytes:
    """PNG (``size`` = width, height pixels) of the ranked grasp ``rank`` (0 = best): object,
    closed hand, contact points and friction cones, framed on the object and hand; in a
    workcell, the obstacles, table and arm around them see-through, so that they give the
    context without hiding the grasp."""
    g = result.grasps[rank]
    grasp = [scene.object, *drawing.grasp_parts(g, scene.scale, scene.hand)]
    focus = np.vstack([p.vertices for p in grasp])
    parts = [*grasp, *_see_through([*scene.obstacles, *drawing.arm_parts(result, g)], 0.25)]
    view, up = grasp_view(result, rank)
    cam = raster.fit_camera(focus, view, up=up, width=size[0], height=size[1])
    return raster.png_bytes(raster.render(parts, cam))


def candidates_image(
    result: PlanResult,
    scene: drawing.SceneModel,
    size: tuple[int, int] = (640, 480),
    outcomes: Sequence[str] | None = None,
) -> bytes:
    """PNG of the candidate starting positions (paper Figure 4): the object, its translucent
    primitives and per candidate a ball (palm centre), a long arrow (approach) and a short one
    (thumb), coloured by outcome."""
    marks = drawing.candidate_parts(result, scene.scale, outcomes)
    parts = [scene.object, *scene.primitives, *_see_through(scene.obstacles), *marks]
    pts = np.vstack([scene.object.vertices, *[p.vertices for p in marks]])
    cam = raster.fit_camera(pts, (1.0, -1.3, 0.9), width=size[0], height=size[1])
    return raster.png_bytes(raster.render(parts, cam))


def _png(fig: object) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)  # type: ignore[attr-defined]
    return buf.getvalue()


def outcomes_plot(result: PlanResult) -> bytes:
    """PNG (:data:`PLOT_SIZE`) bar chart of the candidates per outcome."""
    require("matplotlib", "the report's plots")
    from matplotlib.figure import Figure

    counts = dict(result.summary.outcomes)
    names = [o for o in OUTCOMES if o in counts] + [o for o in counts if o not in OUTCOMES]
    fig = Figure(figsize=(PLOT_SIZE[0] / 100, PLOT_SIZE[1] / 100), dpi=100, layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    vals = [counts[n] for n in names]
    cols = [np.asarray(drawing.OUTCOME_COLORS.get(n, (128, 128, 128))) / 255 for n in names]
    bars = ax.barh([drawing.OUTCOME_LABELS.get(n, n) for n in names], vals, color=cols)
    ax.bar_label(bars, padding=3)
    ax.invert_yaxis()
    ax.set_xlabel("candidates")
    ax.set_title(f"Outcomes of the {result.summary.tested} tested candidates")
    ax.set_xlim(0, max([*vals, 1]) * 1.15)
    return _png(fig)


def quality_plot(result: PlanResult, top: int = 5) -> bytes:
    """PNG (:data:`PLOT_SIZE`) of the quality (by the plan's measure) of every force-closure
    grasp by rank,
    coloured by preshape, the ``top`` best outlined."""
    require("matplotlib", "the report's plots")
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    fig = Figure(figsize=(PLOT_SIZE[0] / 100, PLOT_SIZE[1] / 100), dpi=100, layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    q = [g.quality for g in result.grasps]
    pre = [
        result.candidates[g.candidate].preshape if g.candidate < len(result.candidates) else "?"
        for g in result.grasps
    ]
    cols = [_PRESHAPE_COLORS.get(p, "#7f7f7f") for p in pre]
    ranks = np.arange(1, len(q) + 1)
    if q:
        edge = ["black" if i < top else "none" for i in range(len(q))]
        ax.bar(ranks, q, color=cols, edgecolor=edge, linewidth=1.2)
        ax.legend(
            handles=[
                Patch(color=_PRESHAPE_COLORS.get(p, "#7f7f7f"), label=p) for p in sorted(set(pre))
            ],
            loc="upper right",
        )
    else:
        ax.text(
            0.5, 0.5, "no force-closure grasp", ha="center", va="center", transform=ax.transAxes
        )
    from primgrasp.gws import recorded_settings

    ax.set_xlabel("rank")
    ax.set_ylabel(f"quality ({recorded_settings(result)[2]})")  # the measure the plan ranked by
    ax.set_title(f"Quality of the {len(q)} force-closure grasps (best {top} outlined)")
    return _png(fig)


def reach_strip(
    result: PlanResult,
    scene: drawing.SceneModel,
    rank: int,
    frames: int = 6,
    size: tuple[int, int] = (320, 240),
) -> bytes | None:
    """PNG of the ranked grasp's reach path (primgrasp.reach) as a strip of ``frames`` images
    side by side (each ``size`` pixels), evenly spaced in time from home to home: the arm, the
    hand and the object (carried from the lift on) among the obstacles, seen from one fixed
    camera. None when the grasp has no path."""
    from primgrasp.viewer.reach import reach_frames

    g = result.grasps[rank]
    if g.reach is None or not g.reach.found:
        return None
    every = reach_frames(result, g, fps=20.0)
    picks = [every[round(i * (len(every) - 1) / max(frames - 1, 1))] for i in range(frames)]
    arm_meshes = {name: (v, f) for name, v, f, _p, _q in drawing.arm_links(result, g)}
    hand_meshes = drawing.hand_link_meshes(scene.hand)

    def parts_of(fr: object) -> list[drawing.Part]:
        out = [*scene.obstacles]
        op, oq = fr.object  # type: ignore[attr-defined]
        ob = scene.object
        out.append(replace(ob, vertices=transform(ob.vertices, op, oq)))
        for table, meshes, group, color in (
            (fr.arm, arm_meshes, "arm", drawing.OBSTACLE_COLORS["arm"]),  # type: ignore[attr-defined]
            (fr.hand, hand_meshes, "hand", drawing.HAND_COLOR),  # type: ignore[attr-defined]
        ):
            for name, (p, q) in table.items():
                if name in meshes:
                    v, f = meshes[name]
                    out.append(drawing.Part(f"{group}/{name}", group, transform(v, p, q), f, color))
        return out

    all_parts = [parts_of(fr) for fr in picks]
    pts = np.vstack([p.vertices for ps in all_parts for p in ps if p.group != "obstacle"])
    cam = raster.fit_camera(pts, (1.0, -1.6, 0.7), width=size[0], height=size[1])
    images = [raster.render(ps, cam) for ps in all_parts]
    return raster.png_bytes(np.concatenate(images, axis=1))
