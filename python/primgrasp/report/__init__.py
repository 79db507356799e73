"""A self-contained report of a plan: one HTML page to open from disk with no server and no
network, and the PNG images and plots beside it.

    from primgrasp.report import build_report
    files = build_report(pg.load_results("results.json"), "report/")
    files.index          # report/index.html

The folder holds:

- ``index.html``: the 3D scene of the best grasps (three.js inlined from the installed trimesh
  package, the scene inlined as base64 arrays), the paper's Table 1 summary, the outcome
  counts, the ranked grasps, and every image below inlined as a data URI (so the page alone is
  complete; the PNG files are for papers and slides);
- ``grasp_1.png`` ... ``grasp_5.png``: the top grasps like the paper's Figure 5 (640 x 480 by
  default): object, closed hand, contacts and friction cones, palm on top;
- ``candidates.png``: the candidate starting positions like Figure 4 (640 x 480 by default);
- ``outcomes.png``, ``quality.png``: plots (800 x 400);
- ``gws.png``: the best grasp's wrench space, force space at zero torque and torque space at
  zero force, with the origin and the weakest wrench (1000 x 500).
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from primgrasp import drawing, gws_plot
from primgrasp import gws as _gws
from primgrasp.report import figures, page, threejs
from primgrasp.results import PlanResult

__all__ = ["GWS_SIZE", "ReportFiles", "build_report"]

#: Size (width, height) in pixels of ``gws.png``.
GWS_SIZE: tuple[int, int] = (1000, 500)


@dataclass(frozen=True)
class ReportFiles:
    """Paths of a written report: ``index`` (the HTML page), ``grasp_images`` (best first) and
    ``plots`` (name -> path: candidates, outcomes, quality and, with a grasp, gws; with a
    reach path, reach)."""

    index: Path
    grasp_images: list[Path] = field(default_factory=list)
    plots: dict[str, Path] = field(default_factory=dict)


def _fmt_ms(s: float | None) -> str:
    return "-" if s is None else f"{s * 1e3:.1f} ms"


def _summary_html(result: PlanResult, name: str) -> str:
    s = result.summary
    t1 = page.table(
        ["object", "tested grasps", "found F-C grasps", "time", "time / F-C grasp"],
        [
            [
                name,
                s.tested,
                s.force_closure,
                _fmt_ms(s.seconds),
                _fmt_ms(s.seconds_per_force_closure),
            ]
        ],
        {1, 2, 3, 4},
    )
    rows = []
    for k, v in s.outcomes.items():
        col = drawing.OUTCOME_COLORS.get(k, (128, 128, 128))
        rows.append((k, drawing.OUTCOME_LABELS.get(k, k), v, col))
    body = "".join(
        f'<tr><td><span class="sw" style="background:rgb{c}"></span>{page.esc(k)}</td>'
        f'<td>{page.esc(label)}</td><td class="n">{v}</td></tr>'
        for k, label, v, c in rows
    )
    t2 = (
        "<table><thead><tr><th>outcome</th><th>meaning</th><th>candidates</th></tr></thead>"
        f"<tbody>{body}</tbody></table>"
    )
    return f"{t1}<p>Candidates per outcome (why they were rejected):</p>{t2}"


def _grasps_html(result: PlanResult, top: int, hand: drawing.HandModel) -> str:
    rows = []
    for i, g in enumerate(result.grasps[:top]):
        c = result.candidates[g.candidate] if g.candidate < len(result.candidates) else None
        rows.append(
            [
                i + 1,
                f"{g.quality:.4f}",
                g.candidate,
                c.preshape if c else "?",
                ", ".join(f"{x:+.3f}" for x in g.position),
                len(g.contacts),
                g.backoff_steps,
                drawing.joints_text(g.joints, hand),
            ]
        )
    return page.table(
        [
            "rank",
            "quality",
            "candidate",
            "preshape",
            "palm position [m]",
            "contacts",
            "back-off",
            "joints",
        ],
        rows,
        {0, 1, 2, 5, 6},
    )


def _trimesh_fallback(scene: drawing.SceneModel, result: PlanResult) -> str:
    s = trimesh.Scene()
    parts = [scene.object, *scene.obstacles]
    if result.grasps:
        parts += drawing.grasp_parts(result.grasps[0], scene.scale, scene.hand)
    for p in parts:
        m = trimesh.Trimesh(p.vertices, p.faces, process=False)
        m.visual.face_colors = [*p.color, int(255 * p.opacity)]
        s.add_geometry(m, node_name=p.name)
    return threejs.trimesh_scene_html(s)


def build_report(
    result: PlanResult,
    out_dir: str | Path,
    *,
    top: int = 5,
    results_path: str | Path | None = None,
    mesh: trimesh.Trimesh | None = None,
    image_size: tuple[int, int] = (640, 480),
    viewer_grasps: int = 10,
) -> ReportFiles:
    """Write the report of ``result`` into ``out_dir`` (created) and return its files.

    Args:
        result: a plan result (``primgrasp.plan`` or ``load_results``).
        out_dir: the report folder.
        top: how many best grasps get an image (the paper's Figure 5 shows one per object;
            the issue asks for five).
        results_path: the results file, to resolve a relative mesh path.
        mesh: the object mesh, when it is not where the results say.
        image_size: (width, height) in pixels of the grasp and candidate images.
        viewer_grasps: how many best grasps the page's 3D view can step through.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scene = drawing.scene_model(result, results_path, mesh)
    name = result.scene.object.name or "object"
    files = ReportFiles(out / "index.html")
    images: list[tuple[str, str, bytes]] = []

    n_img = min(top, len(result.grasps))
    for i in range(n_img):
        png = figures.grasp_image(result, scene, i, image_size)
        p = out / f"grasp_{i + 1}.png"
        p.write_bytes(png)
        files.grasp_images.append(p)
        images.append(("grasps", drawing.grasp_label(result, i), png))

    plots: list[tuple[str, str, bytes]] = [
        (
            "candidates",
            "Candidate starting positions (paper Figure 4): ball = palm centre, long "
            "arrow = approach, short arrow = thumb; colour = outcome.",
            figures.candidates_image(result, scene, image_size),
        ),
        ("outcomes", "Candidates per outcome.", figures.outcomes_plot(result)),
        ("quality", "Quality by rank.", figures.quality_plot(result, top)),
    ]
    gws_html = "<p>No force-closure grasp: no wrench space to show.</p>"
    if result.grasps:
        space = _gws.grasp_wrench_space(result, result.grasps[0], mesh=scene.mesh)
        slices = [_gws.hull_slice(space, _gws.FORCE_AXES), _gws.hull_slice(space, _gws.TORQUE_AXES)]
        png = gws_plot.slices_png(
            space, slices, title="Best grasp: wrench space slices", size_px=GWS_SIZE
        )
        plots.append(("gws", "", png))
        w = space.weakest
        gws_html = (
            f"<p>Best grasp: epsilon = {space.epsilon:.4f}; force closure: "
            f"{'yes' if space.force_closure else 'no'}; {len(space.wrenches)} wrenches, "
            f"{len(space.equations)} hull facets. Weakest wrench (the point of the nearest "
            "facet, length epsilon): "
            + ("-" if w is None else "(" + ", ".join(f"{x:+.4f}" for x in w) + ")")
            + ". Left: force space at zero torque; right: torque space (torque / r) at zero "
            "force; the red arrow is the weakest wrench projected on the panel's axes.</p>"
        )
    for key, _caption, png in plots:
        p = out / f"{key}.png"
        p.write_bytes(png)
        files.plots[key] = p

    def fig(png: bytes, caption: str, fname: str) -> str:
        return (
            f'<figure><img src="{page.data_uri_png(png)}" alt="{page.esc(fname)}">'
            f"<figcaption>{page.esc(caption)} ({page.esc(fname)})</figcaption></figure>"
        )

    grasp_figs = "".join(
        fig(png, cap, f"grasp_{i + 1}.png") for i, (_, cap, png) in enumerate(images)
    )
    plot_figs = {k: fig(png, cap, f"{k}.png") for k, cap, png in plots}
    sections = [
        ("Summary (paper Table 1)", _summary_html(result, name)),
        (
            f"Top {n_img} grasps (paper Figure 5)",
            f'<div class="figs">{grasp_figs}</div>' if grasp_figs else "<p>None found.</p>",
        ),
        ("Ranked grasps", _grasps_html(result, max(top, 10), scene.hand)),
        ("Candidate starting positions (paper Figure 4)", plot_figs["candidates"]),
        ("Plots", f'<div class="figs">{plot_figs["outcomes"]}{plot_figs["quality"]}</div>'),
        ("Grasp wrench space", gws_html + plot_figs.get("gws", "")),
    ]
    # The reach path of the best grasp that has one (primgrasp.reach), as a strip of frames.
    reached = next((i for i, g in enumerate(result.grasps) if g.reach and g.reach.found), None)
    if reached is not None:
        strip = figures.reach_strip(result, scene, reached)
        if strip is not None:
            p = out / "reach.png"
            p.write_bytes(strip)
            files.plots["reach"] = p
            r = result.grasps[reached].reach
            assert r is not None  # (reached has a path)
            caption = (
                f"{drawing.grasp_label(result, reached)}: from home to the start, the approach,"
                f" the lift and back home, {r.duration or 0.0:.1f} s"
                f" ({r.planner}, seed {r.seed})."
            )
            sections.append(("Reach path", fig(strip, caption, "reach.png")))

    # The 3D view's data: static groups plus the best grasps, all in the object frame.
    n_view = min(viewer_grasps, len(result.grasps))
    grasp_data = [
        {
            "label": drawing.grasp_label(result, i),
            "parts": [
                page.part_json(p)
                for p in drawing.grasp_parts(result.grasps[i], scene.scale, scene.hand)
            ],
            "arm": [page.part_json(p) for p in drawing.arm_parts(result, result.grasps[i])],
        }
        for i in range(n_view)
    ]
    groups = {
        "object": [page.part_json(scene.object)],
        "primitives": [page.part_json(p) for p in scene.primitives],
        "obstacles": [page.part_json(p) for p in scene.obstacles],
        "candidates": [page.part_json(p) for p in drawing.candidate_parts(result, scene.scale)],
    }
    allv = np.vstack(
        [scene.object.vertices]
        + [
            p.vertices
            for i in range(n_view)
            for p in drawing.hand_parts(result.grasps[i], scene.hand)
        ]
    )
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    center = (lo + hi) / 2
    data = {
        "groups": groups,
        "grasps": grasp_data,
        "center": [float(x) for x in center],
        "radius": float(np.linalg.norm(allv - center, axis=1).max()),
        "view": [1.0, -1.3, 0.9],
    }
    try:
        js: str | None = threejs.three_js()
        fallback = None
    except threejs.ThreeJsUnavailableError:
        js, fallback = None, _trimesh_fallback(scene, result)
    toggles = [
        ("object", "object", True),
        ("primitives", "primitives", False),
        ("candidates", "candidate starts", False),
    ]
    if scene.obstacles:
        toggles.append(("obstacles", "obstacles", True))
    if any(g["arm"] for g in grasp_data):
        toggles.append(("arm", "arm", True))
    from primgrasp import __version__

    stamp = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    subtitle = (
        f"{result.scene.source or ''}  |  primgrasp {__version__}  |  {stamp}  |  "
        "Miller et al., Automatic Grasp Planning Using Shape Primitives (ICRA 2003)"
    )
    doc = page.page(
        title=f"Grasp plan: {name}",
        subtitle=subtitle,
        three_js=js,
        fallback_iframe=fallback,
        scene_data=data,
        toggles=toggles,
        grasp_buttons=[f"#{i + 1}" for i in range(n_view)],
        sections=sections,
    )
    files.index.write_text(doc, encoding="utf-8")
    return files
