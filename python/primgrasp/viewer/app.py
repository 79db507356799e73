"""The interactive 3D viewer: a viser server on localhost that a browser connects to.

    from primgrasp.viewer import GraspViewer
    with GraspViewer(pg.load_results("results.json"), port=8080) as v:
        print(v.url)          # open it in a browser
        v.select(2)           # show the third-best grasp (also from the page's controls)
        v.serve_forever()     # until Ctrl-C

The page shows the object mesh, its primitives (translucent, toggle), obstacles, table and arm
when the results have them, the candidate starting positions as in the paper's Figure 4 (ball
= palm centre, long arrow = approach, short arrow = thumb, coloured by outcome, filtered by
outcome), and the ranked grasps: a slider and buttons step through them best first, showing
the closed hand, the contacts with their friction cones, the quality and the outcome counts,
and the wrench space slices of the selected grasp (:mod:`primgrasp.gws`).

Everything comes from the results (link poses, contacts): the planner is never re-run. The
browser client is served from the installed viser package, so no network is needed. Scene
state lives on the server: a page loaded later shows the current selection.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
import trimesh

from primgrasp import drawing
from primgrasp.extras import require
from primgrasp.results import PlanResult
from primgrasp.typed import OUTCOMES
from primgrasp.validation_record import VerdictRecord

GWS_CHOICES: tuple[str, ...] = ("force (torque = 0)", "torque (force = 0)", "custom axes")


def _f32(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float32)


def _i32(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.int32)


class GraspViewer:
    """A running viewer of one plan result.

    Args:
        result: the plan result (``primgrasp.plan`` or ``load_results``).
        host: interface to listen on; the default serves this machine only.
        port: TCP port; 0 picks a free one. See :attr:`port` for the one in use.
        results_path: the results file, to resolve a relative mesh path.
        mesh: the object mesh, when it is not where the results say.
        wrench_space: compute and show the selected grasp's wrench space slices.
        verbose: let viser print its banner and connection log.
    """

    def __init__(
        self,
        result: PlanResult,
        *,
        host: str = "127.0.0.1",
        port: int = 8080,
        results_path: str | Path | None = None,
        mesh: trimesh.Trimesh | None = None,
        wrench_space: bool = True,
        verbose: bool = False,
    ) -> None:
        viser = require("viser", "the viewer")

        self.result = result
        self.scene = drawing.scene_model(result, results_path, mesh)
        self._lock = threading.RLock()
        self._rank = -1
        self._gws_on = wrench_space
        self._gws_pool = ThreadPoolExecutor(max_workers=1) if wrench_space else None
        self._gws_generation = 0
        self._gws_spaces: dict[int, Any] = {}
        if port == 0:
            port = _free_port(host)
        self.host = host
        self.server = viser.ViserServer(host=host, port=port, verbose=verbose)
        self._build_scene()
        self._build_gui()
        if result.grasps:
            self.select(0)
        else:
            self._grasp_md.content = "**No force-closure grasp** in these results."

    # ------------------------------------------------------------------ public API
    @property
    def port(self) -> int:
        """The TCP port the server listens on."""
        return int(self.server.get_port())

    @property
    def url(self) -> str:
        """The page's address (``http://host:port/``)."""
        host = "127.0.0.1" if self.host in ("0.0.0.0", "") else self.host
        return f"http://{host}:{self.port}/"

    @property
    def rank(self) -> int:
        """The selected grasp (0 = best), -1 when the results have none."""
        return self._rank

    def select(self, rank: int) -> None:
        """Show the ranked grasp ``rank`` (0 = best): hand, contacts, cones, details, wrench
        space. Raises IndexError outside ``0 .. len(result.grasps) - 1``."""
        n = len(self.result.grasps)
        if not 0 <= rank < n:
            raise IndexError(f"grasp rank {rank} out of range 0..{n - 1}")
        with self._lock:
            if rank == self._rank:
                return
            self._rank = rank
            g = self.result.grasps[rank]
            for link, (pos, q) in drawing.grasp_link_poses(g, self.scene.hand).items():
                h = self._hand.get(link)
                if h is not None:
                    h.position = tuple(float(x) for x in pos)
                    h.wxyz = tuple(float(x) for x in q)
            self._draw_contacts(g)
            self._draw_start(g)
            self._draw_arm(g)
            self._apply_visibility()
            self._grasp_md.content = self._grasp_text(rank)
            self._reset_animation(g)
            if int(self._rank_slider.value) != rank + 1:
                self._rank_slider.value = rank + 1
            self._schedule_gws()

    @property
    def push_frames(self) -> tuple[tuple[str, tuple[float, ...]], ...]:
        """The selected grasp's recorded push trajectory: (direction, object pose
        ``(x, y, z, w, qx, qy, qz)``) per frame, the six pushes in turn; empty when it was not
        validated (or validated before frames were recorded)."""
        return self._frames

    def show_push_frame(self, k: int | None) -> None:
        """Move the object (and its primitives) to frame ``k`` of :attr:`push_frames`;
        ``None`` puts it back at its planned pose."""
        with self._lock:
            if k is None or not self._frames:
                pose: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
                label = ""
            else:
                k = min(max(int(k), 0), len(self._frames) - 1)
                direction, pose = self._frames[k]
                label = f"push **{direction}**, {self._frame_labels[k]}"
            for h in (self._object, *self._prims):
                h.position = tuple(float(x) for x in pose[:3])
                h.wxyz = tuple(float(x) for x in pose[3:])
            if label:
                self._anim_md.content = label

    def play_pushes(self, seconds_per_push: float = 2.0) -> threading.Thread:
        """Play the six pushes back (in a thread, about real time), then put the object back."""
        frames = len(self._frames)
        per = max(1, frames // 6)

        def run() -> None:
            for k in range(frames):
                self._anim_slider.value = k
                self.show_push_frame(k)
                time.sleep(seconds_per_push / per)
            self.show_push_frame(None)

        t = threading.Thread(target=run, daemon=True)
        t.start()
        return t

    @property
    def reach_frames(self) -> list[Any]:
        """The selected grasp's reach path as frames (``primgrasp.viewer.reach.ReachFrame``);
        empty when it has none."""
        return self._reach_frames

    def show_reach_frame(self, k: int | None) -> None:
        """Put the arm, the hand and the object at frame ``k`` of :attr:`reach_frames`;
        ``None`` puts them back at the planned grasp."""
        with self._lock:
            g = self.result.grasps[self._rank] if self._rank >= 0 else None
            if k is None or not self._reach_frames or g is None:
                if g is not None:  # back at the planned grasp
                    for link, (pos, q) in drawing.grasp_link_poses(g, self.scene.hand).items():
                        h = self._hand.get(link)
                        if h is not None:
                            h.position = tuple(float(x) for x in pos)
                            h.wxyz = tuple(float(x) for x in q)
                    self._draw_arm(g)
                    for h in (self._object, *self._prims):
                        h.position, h.wxyz = (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)
                return
            f = self._reach_frames[min(max(int(k), 0), len(self._reach_frames) - 1)]
            for table, handles in ((f.arm, self._arm), (f.hand, self._hand)):
                for name, (pos, q) in table.items():
                    h = handles.get(name)
                    if h is not None:
                        h.position, h.wxyz = tuple(pos), tuple(q)
            for h in (self._object, *self._prims):
                h.position, h.wxyz = tuple(f.object[0]), tuple(f.object[1])
            self._reach_md.content = f"{f.phase}, t = {f.time:.2f} s"

    def play_reach(self, speed: float = 1.0) -> threading.Thread:
        """Play the reach path (in a thread, at ``speed`` times real time), then put the arm,
        hand and object back at the planned grasp."""
        frames = list(self._reach_frames)

        def run() -> None:
            last = 0.0
            for k, f in enumerate(frames):
                time.sleep(max(0.0, (f.time - last) / speed))
                last = f.time
                self._reach_slider.value = k
                self.show_reach_frame(k)
            self.show_reach_frame(None)

        t = threading.Thread(target=run, daemon=True)
        t.start()
        return t

    def _reset_reach(self, g: Any) -> None:
        from primgrasp.viewer.reach import reach_frames

        try:
            self._reach_frames = reach_frames(self.result, g)
        except Exception as ex:  # a viewer draws what it can, and says why not
            self._reach_frames = []
            self._reach_md.content = f"Reach path not drawn: {ex}"
            return
        n = len(self._reach_frames)
        self._reach_slider.max = max(n - 1, 1)
        self._reach_slider.disabled = n == 0
        self._reach_play.disabled = n == 0
        r = g.reach
        self._reach_md.content = (
            "No reach path (`primgrasp reach`)."
            if r is None
            else f"{r.duration or 0.0:.1f} s, {len(r.path or ())} waypoints, planned in"
            f" {r.planning_time:.2f} s"
            if n
            else f"no_path: {r.reason or ''}"
        )

    def _reset_animation(self, g: Any) -> None:
        self._reset_reach(g)
        self._frames = drawing.push_frames(g)
        n = len(self._frames)
        dirs = [d for d, _ in self._frames]
        seen: dict[str, int] = {}
        self._frame_labels = []
        for d in dirs:
            seen[d] = seen.get(d, 0) + 1
            self._frame_labels.append(f"frame {seen[d]} of {dirs.count(d)}")
        self._anim_slider.max = max(n - 1, 1)
        self._anim_slider.disabled = n == 0
        self._anim_play.disabled = n == 0
        self._anim_md.content = (
            f"{n // 6} frames per push, from the squeezed grasp; the hand stays at its planned"
            " pose."
            if n
            else "Not validated with frames (`primgrasp validate`)."
        )
        self.show_push_frame(None)

    def set_outcomes(self, outcomes: Iterable[str]) -> None:
        """Show only the candidate starts whose outcome is in ``outcomes``."""
        keep = set(outcomes)
        with self._lock:
            for o, cb in self._outcome_boxes.items():
                if cb.value != (o in keep):
                    cb.value = o in keep
            self._apply_visibility()

    def set_visible(self, group: str, visible: bool) -> None:
        """Show or hide a group: object, primitives, obstacles, hand, arm, contacts, start (the
        selected grasp's starting position), candidates."""
        if group not in self._show:
            raise KeyError(f"group: expected one of {', '.join(self._show)}, got {group!r}")
        with self._lock:
            self._show[group].value = visible
            self._apply_visibility()

    def serve_forever(self, poll_s: float = 0.5) -> None:
        """Block until interrupted (Ctrl-C, or SIGTERM when called from the main thread), then
        stop the server."""
        import signal

        def interrupt(signum: int, frame: Any) -> None:
            raise KeyboardInterrupt

        previous = None
        if threading.current_thread() is threading.main_thread():
            previous = signal.signal(signal.SIGTERM, interrupt)
        try:
            while True:
                time.sleep(poll_s)
        except KeyboardInterrupt:
            pass
        finally:
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)
            self.stop()

    def stop(self) -> None:
        """Stop the server and the wrench space worker (idempotent)."""
        if self._gws_pool is not None:
            self._gws_pool.shutdown(wait=False, cancel_futures=True)
            self._gws_pool = None
        srv = getattr(self, "server", None)
        if srv is not None:
            srv.stop()
            self.server = None  # type: ignore[assignment]

    def __enter__(self) -> GraspViewer:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()

    # ------------------------------------------------------------------ scene
    def _mesh(self, name: str, part: drawing.Part, **kw: Any) -> Any:
        opts: dict[str, Any] = {"color": part.color, "cast_shadow": False, "receive_shadow": False}
        if part.opacity < 1.0:
            opts.update(opacity=part.opacity, side="double")
        opts.update(kw)
        return self.server.scene.add_mesh_simple(
            name, _f32(part.vertices), _i32(part.faces), **opts
        )

    def _build_scene(self) -> None:
        s = self.server.scene
        sc = self.scene
        s.set_up_direction("+z")
        s.configure_default_lights(True, cast_shadow=False)
        s.world_axes.visible = False
        self._object = self._mesh("/object", sc.object)
        self._prims = [self._mesh(f"/primitives/{i}", p) for i, p in enumerate(sc.primitives)]
        self._obstacles = [
            self._mesh(f"/obstacles/{i}", p, flat_shading=True) for i, p in enumerate(sc.obstacles)
        ]
        self._candidates: dict[str, Any] = {}
        for p in drawing.candidate_parts(self.result, sc.scale):
            outcome = p.name.split("/", 1)[1]
            self._candidates[outcome] = self._mesh(f"/candidates/{outcome}", p)
        self._hand: dict[str, Any] = {}
        for link, (v, f) in drawing.hand_link_meshes(sc.hand).items():
            part = drawing.Part(link, "hand", v, f, drawing.HAND_COLOR)
            self._hand[link] = self._mesh(f"/hand/{link}", part, flat_shading=True)
        self._contact_nodes: list[Any] = []
        self._start_node: Any = None
        self._arm: dict[str, Any] = {}
        # camera: the object and the reach of the hand, seen from the front, slightly above
        c = (sc.object.vertices.min(axis=0) + sc.object.vertices.max(axis=0)) / 2.0
        d = np.array([1.0, -1.3, 0.9])
        d /= np.linalg.norm(d)
        cam = self.server.initial_camera
        cam.position = tuple(c + d * sc.scale * 3.6)
        cam.look_at = tuple(c)
        cam.up = (0.0, 0.0, 1.0)

    def _draw_contacts(self, g: Any) -> None:
        for h in self._contact_nodes:
            h.remove()
        self._contact_nodes = []
        for p in drawing.contact_parts(g, self.scene.scale):
            node = self._mesh(f"/contacts/{p.name.split('/', 1)[1]}", p)
            node.visible = bool(self._show["contacts"].value)
            self._contact_nodes.append(node)

    def _draw_arm(self, g: Any) -> None:
        links = drawing.arm_links(self.result, g)
        for name, v, f, p, q in links:
            h = self._arm.get(name)
            if h is None:
                part = drawing.Part(name, "arm", v, f, drawing.OBSTACLE_COLORS["arm"])
                h = self._mesh(f"/arm/{name}", part, flat_shading=True)
                self._arm[name] = h
            h.position = tuple(float(x) for x in p)
            h.wxyz = tuple(float(x) for x in q)
        shown = {name for name, *_ in links}
        for name, h in self._arm.items():
            if name not in shown:
                h.visible = False

    def _draw_start(self, g: Any) -> None:
        if self._start_node is not None:
            self._start_node.remove()
            self._start_node = None
        if g.candidate >= len(self.result.candidates):
            return
        c = self.result.candidates[g.candidate]
        v, f = drawing.candidate_marker(c, self.scene.scale * 1.15)
        part = drawing.Part("start", "candidates", v, f, (250, 200, 0))
        self._start_node = self._mesh("/selected_start", part)
        self._start_node.visible = bool(self._show["start"].value)

    def _apply_visibility(self) -> None:
        show = {k: bool(cb.value) for k, cb in self._show.items()}
        self._object.visible = show["object"]
        for h in self._prims:
            h.visible = show["primitives"]
        for h in self._obstacles:
            h.visible = show["obstacles"]
        for h in self._hand.values():
            h.visible = show["hand"] and self._rank >= 0
        for h in self._contact_nodes:
            h.visible = show["contacts"]
        for h in self._arm.values():
            h.visible = show["arm"] and self._rank >= 0
        if self._start_node is not None:
            self._start_node.visible = show["start"]
        for o, h in self._candidates.items():
            box = self._outcome_boxes.get(o)
            h.visible = show["candidates"] and (box is None or bool(box.value))

    # ------------------------------------------------------------------ GUI
    def _first_grasp(self) -> Any:
        return self.result.grasps[0] if self.result.grasps else None

    def _summary_text(self) -> str:
        s = self.result.summary
        name = self.result.scene.object.name or "object"
        per = s.seconds_per_force_closure
        per_s = f"{per * 1e3:.2f} ms" if per is not None else "-"
        lines = [
            f"### {name}",
            "| tested | F-C found | time | time / F-C |",
            "|---:|---:|---:|---:|",
            f"| {s.tested} | {s.force_closure} | {s.seconds * 1e3:.1f} ms | {per_s} |",
        ]
        return "\n".join(lines)

    def _grasp_text(self, rank: int) -> str:
        g = self.result.grasps[rank]
        c = (
            self.result.candidates[g.candidate]
            if g.candidate < len(self.result.candidates)
            else None
        )
        joints = drawing.joints_text(g.joints, self.scene.hand, digits=0)
        links = sorted({x.link for x in g.contacts})
        return "\n".join(
            [
                f"**#{rank + 1} of {len(self.result.grasps)}**, quality ε = **{g.quality:.4f}**",
                "",
                f"candidate {g.candidate}"
                + (f" ({c.preshape}, primitive {c.primitive})" if c else "")
                + f", back-off {g.backoff_steps}",
                "",
                f"{len(g.contacts)} contacts on: {', '.join(links) or '-'}",
                "",
                f"joints: {joints}",
                *_verdict_lines(g.validation),
            ]
        )

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="medium", show_share_button=False, dark_mode=False)
        gui.set_panel_label("primgrasp")
        gui.add_markdown(self._summary_text())
        n = len(self.result.grasps)
        with gui.add_folder("Ranked grasps"):
            self._rank_slider = gui.add_slider(
                "rank", min=1, max=max(n, 2), step=1, initial_value=1, disabled=n == 0
            )
            nav = gui.add_button_group("step", ("◀ better", "worse ▶"), disabled=n == 0)
            self._grasp_md = gui.add_markdown("")
        self._frames: tuple[tuple[str, tuple[float, ...]], ...] = ()
        self._frame_labels: list[str] = []
        with gui.add_folder("Push animation"):
            self._anim_md = gui.add_markdown("")
            self._anim_slider = gui.add_slider(
                "frame", min=0, max=1, step=1, initial_value=0, disabled=True
            )
            self._anim_play = gui.add_button("▶ play the six pushes", disabled=True)

        self._reach_frames: list[Any] = []
        with gui.add_folder("Reach path"):
            self._reach_md = gui.add_markdown("")
            self._reach_slider = gui.add_slider(
                "frame ", min=0, max=1, step=1, initial_value=0, disabled=True
            )
            self._reach_play = gui.add_button("▶ play the reach path", disabled=True)

        @self._reach_slider.on_update
        def _(_: Any) -> None:
            self.show_reach_frame(int(self._reach_slider.value))

        @self._reach_play.on_click
        def _(_: Any) -> None:
            self.play_reach()

        @self._anim_slider.on_update
        def _(_: Any) -> None:
            self.show_push_frame(int(self._anim_slider.value))

        @self._anim_play.on_click
        def _(_: Any) -> None:
            self.play_pushes()

        @self._rank_slider.on_update
        def _(_: Any) -> None:
            k = int(self._rank_slider.value) - 1
            if 0 <= k < len(self.result.grasps):
                self.select(k)

        @nav.on_click
        def _(_: Any) -> None:
            step = -1 if nav.value.startswith("◀") else 1
            k = min(max(self._rank + step, 0), len(self.result.grasps) - 1)
            if k >= 0:
                self.select(k)

        with gui.add_folder("Show"):
            self._show = {
                "object": gui.add_checkbox("object", True),
                "primitives": gui.add_checkbox("primitives (translucent)", False),
                "obstacles": gui.add_checkbox(
                    "obstacles and table", True, visible=bool(self.scene.obstacles)
                ),
                "hand": gui.add_checkbox("hand", True),
                "arm": gui.add_checkbox(
                    "arm", True, visible=bool(drawing.arm_links(self.result, self._first_grasp()))
                ),
                "contacts": gui.add_checkbox("contacts and friction cones", True),
                "start": gui.add_checkbox("selected grasp's start", True),
                "candidates": gui.add_checkbox("candidate starts (Figure 4)", False),
            }
        counts = {o: n for o, n in self.result.summary.outcomes.items() if n}
        with gui.add_folder("Candidates by outcome"):
            colours = ", ".join(
                f"{drawing.OUTCOME_COLOR_NAMES.get(o, 'grey')} = {o}" for o in counts
            )
            gui.add_markdown(
                f"Ball: palm centre; long arrow: approach; short arrow: thumb. {colours}."
            )
            self._outcome_boxes = {
                o: gui.add_checkbox(f"{o} ({counts.get(o, 0)})", True)
                for o in [*OUTCOMES, *[x for x in counts if x not in OUTCOMES]]
                if o in counts or o in self._candidates
            }
        for cb in [*self._show.values(), *self._outcome_boxes.values()]:
            cb.on_update(lambda _: self._apply_visibility())
        if self._gws_on:
            with gui.add_folder("Wrench space"):
                self._gws_choice = gui.add_dropdown(
                    "slice", GWS_CHOICES, initial_value=GWS_CHOICES[0]
                )
                self._gws_axes = gui.add_text("free axes", "fx,fy,tz", visible=False)
                self._gws_md = gui.add_markdown("")
                self._gws_img = gui.add_image(np.full((8, 8, 3), 255, np.uint8), label="slice")

            @self._gws_choice.on_update
            def _(_: Any) -> None:
                self._gws_axes.visible = self._gws_choice.value == GWS_CHOICES[2]
                self._schedule_gws()

            @self._gws_axes.on_update
            def _(_: Any) -> None:
                self._schedule_gws()

        self._apply_visibility()

    # ------------------------------------------------------------------ wrench space
    def _schedule_gws(self) -> None:
        if self._gws_pool is None or self._rank < 0:
            return
        self._gws_generation += 1
        gen, rank = self._gws_generation, self._rank
        choice = self._gws_choice.value
        axes_text = self._gws_axes.value
        self._gws_md.content = "computing the wrench space ..."
        self._gws_pool.submit(self._compute_gws, gen, rank, choice, axes_text)

    def _compute_gws(self, gen: int, rank: int, choice: str, axes_text: str) -> None:
        from PIL import Image

        from primgrasp import gws, gws_plot

        try:
            space = self._gws_spaces.get(rank)
            if space is None:
                space = gws.grasp_wrench_space(
                    self.result, self.result.grasps[rank], mesh=self.scene.mesh
                )
                self._gws_spaces[rank] = space
            if gen != self._gws_generation:
                return
            if choice == GWS_CHOICES[0]:
                axes = gws.FORCE_AXES
            elif choice == GWS_CHOICES[1]:
                axes = gws.TORQUE_AXES
            else:
                axes = gws.parse_axes(axes_text)
            sl = gws.hull_slice(space, axes)
            png = gws_plot.slices_png(space, [sl], size_px=(420, 420))
            import io

            img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
            w = space.weakest
            text = (
                f"ε = **{space.epsilon:.4f}** "
                f"({'force closure' if space.force_closure else 'no force closure'}); "
                f"{len(space.wrenches)} wrenches, {len(space.equations)} facets. "
                "Weakest wrench (red, length ε): "
                + ("-" if w is None else "(" + ", ".join(f"{x:+.3f}" for x in w) + ")")
            )
        except Exception as e:  # show the reason in the panel rather than lose it in a thread
            text, img = f"wrench space unavailable: {e}", None
        with self._lock:
            if gen != self._gws_generation or self.server is None:
                return
            self._gws_md.content = text
            if img is not None:
                self._gws_img.image = img


def _free_port(host: str) -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host if host not in ("", "0.0.0.0") else "127.0.0.1", 0))
        return int(s.getsockname()[1])


def view_result(
    result: PlanResult,
    *,
    host: str = "127.0.0.1",
    port: int = 8080,
    results_path: str | Path | None = None,
    open_browser: bool = False,
    on_ready: Any = None,
) -> None:
    """Serve the viewer for ``result`` until Ctrl-C. ``on_ready(viewer)`` is called once the
    server listens (the CLI prints the address there); ``open_browser`` opens the page."""
    viewer = GraspViewer(result, host=host, port=port, results_path=results_path)
    if on_ready is not None:
        on_ready(viewer)
    if open_browser:
        import webbrowser

        webbrowser.open(viewer.url)
    viewer.serve_forever()


def _verdict_lines(v: VerdictRecord | None) -> list[str]:
    """The physics check's verdict (primgrasp.validate) as panel lines; none when absent."""
    if v is None:
        return []
    worst = max(v.pushes, key=lambda q: q.displacement) if v.pushes else None
    head = "**held**" if v.held else f"**not held** ({v.reason})"
    detail = (
        ""
        if worst is None
        else f", worst push {worst.direction}: {worst.displacement * 1e3:.1f} mm"
    )
    return ["", f"simulated: {head}, margin {v.margin:+.2f}{detail}"]
