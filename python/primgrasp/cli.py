"""The ``primgrasp`` command line: a thin map of flags onto the API.

    primgrasp plan --example mug --threads 1 --out results.json
    primgrasp plan scene.yaml --density fine --top 10
    primgrasp candidates --example phone
    primgrasp batch meshes/ -o dataset/ --hand parallel_jaw [--ray [ADDRESS]]

Bad input ends with exit status 2 and one line naming the file, field and expected value.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Annotated, Any, TextIO

import typer
from rich import box
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from primgrasp.api import generate_candidates
from primgrasp.api import plan as run_plan
from primgrasp.cli_batch import OptionalRayCommand
from primgrasp.cli_batch import batch as batch_command
from primgrasp.cli_batch import dataset as dataset_command
from primgrasp.cli_hand import hand as hand_command
from primgrasp.cli_options import ResultsFile, counting_bar, fail, out_option, save_results
from primgrasp.cli_primitives import primitives as primitives_command
from primgrasp.cli_reach import export_trajectory, reach_command, reach_table
from primgrasp.cli_validate import export_mjcf, rank_by_held, run_validation
from primgrasp.cli_validate import validate_command as validate_command
from primgrasp.cli_view import gws, report, view, view_plan_result
from primgrasp.examples import OBJECT_EXAMPLES
from primgrasp.examples.workcells import WORKCELL_EXAMPLES
from primgrasp.excerpt import excerpt
from primgrasp.extras import MissingExtraError
from primgrasp.hands import BUILTIN_HANDS, Hand, HandError, load_hand
from primgrasp.quality import MEASURES
from primgrasp.results import PlanResult, ResultsError
from primgrasp.scene import CONVENTIONS, Scene, SceneError, example_scene, load_scene
from primgrasp.typed import (
    DEFAULT_MAX_CANDIDATES,
    DEFAULT_SIZED_MARGIN,
    DENSITIES,
    SIZED_PRESHAPE_MODES,
)
from primgrasp.validation_record import RANK_BY, VerdictRecord


class _App(typer.Typer):
    """The CLI, with a missing optional dependency said in one line (the pip command), not as
    a traceback."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        try:
            return super().__call__(*args, **kwargs)
        except MissingExtraError as e:
            Console(stderr=True).print(
                f"[bold red]error:[/] {escape(str(e))}", highlight=False, soft_wrap=True
            )
            raise SystemExit(2) from None


app = _App(
    add_completion=False,
    no_args_is_help=True,
    help="Grasp planning with shape primitives (Miller et al., ICRA 2003) for any robot hand.",
)
console = Console()
err = Console(stderr=True)


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """A warning as one line on stderr (``warning: scene.yaml: ...``), without Python's source
    location and code line."""
    err.print(f"[yellow]warning:[/] {escape(str(message))}", highlight=False, soft_wrap=True)


@app.callback()
def main() -> None:
    """Grasp planning with shape primitives (Miller et al., ICRA 2003) for any robot hand."""
    warnings.showwarning = _show_warning


# Mesh formats a robotics user may have (CAD, ROS descriptions) that trimesh does not read
# without extra packages: named in the error instead of being parsed as YAML.
UNSUPPORTED_MESH_SUFFIXES = (".dae", ".fbx", ".3ds", ".blend", ".step", ".stp", ".iges", ".igs")


def _scene(scene_file: Path | None, example: str | None) -> Scene:
    if (scene_file is None) == (example is None):
        raise fail("give a SCENE file, a MESH file or --example NAME (one of them)")
    try:
        if example:
            try:
                return example_scene(example)
            except SceneError as e:  # the flag's name on the command line
                raise fail(f"--{e}") from e
        assert scene_file is not None
        from primgrasp.fitting import MESH_SUFFIXES, is_mesh_file, scene_from_mesh

        suffix = scene_file.suffix.lower()
        if suffix in UNSUPPORTED_MESH_SUFFIXES:
            raise fail(
                f"{scene_file}: {suffix} meshes are not read here; convert the mesh to one of"
                f" {', '.join(MESH_SUFFIXES)} (or give a scene file, .yaml)"
            )
        if not is_mesh_file(scene_file):
            return load_scene(scene_file)
        with err.status("no primitive model: fitting one"):
            scene, model = scene_from_mesh(scene_file)
        err.print(
            f"[yellow]no primitive model for {scene_file}: fitted one on the fly:[/] "
            f"{model.summary()}. To see or edit it: primgrasp primitives {scene_file} "
            "--out scene.yaml",
            highlight=False,
            soft_wrap=True,
        )
        return scene
    except SceneError as e:
        raise fail(str(e)) from e


def summary_table(result: PlanResult, name: str) -> Table:
    """The paper's Table 1 for one object: tested, force-closure found, time, time per F-C."""
    s = result.summary
    recorded = result.scene.hand
    hand = recorded.name if recorded is not None and recorded.name else "barrett_bh8"
    t = Table(title=f"Planner performance (paper Table 1), hand {hand}")
    v = result.validation
    cols = ["object", "tested grasps", "found F-C grasps", "time", "time / F-C grasp"]
    if v is not None:
        cols.append(f"held ({v.protocol_name})")
    for col in cols:
        t.add_column(col, justify="right" if col != "object" else "left")
    per = s.seconds_per_force_closure
    row = [
        name,
        str(s.tested),
        str(s.force_closure),
        f"{s.seconds * 1e3:.1f} ms",
        f"{per * 1e3:.2f} ms" if per is not None else "-",
    ]
    if v is not None:
        rate = "" if v.pass_rate is None else f" ({100 * v.pass_rate:.0f} %)"
        row.append(f"{v.held}/{v.validated}{rate}")
    t.add_row(*row)
    return t


def outcomes_table(result: PlanResult) -> Table:
    """Count per outcome: why candidates were rejected; with size-aware preshapes tried, how
    many of the ``ok`` grasps they rescued."""
    s = result.summary
    caption = f"size-aware preshapes rescued {s.sized_rescued}" if s.sized_tried else None
    t = Table(title="Outcomes", caption=caption)
    t.add_column("outcome")
    t.add_column("count", justify="right")
    for k, v in s.outcomes.items():
        t.add_row(k, str(v))
    return t


def grasps_table(result: PlanResult, top: int) -> Table:
    """The best grasps, in order of quality (the measure the plan ranked by)."""
    measure = result.scene.measure
    if result.validation is not None and result.validation.by_held:
        measure = f"held, then {measure}"
    validated = any(g.validation is not None for g in result.grasps[:top])
    # Borderless columns, so that every value fits 80 columns (a pipe, a log file) uncut.
    t = Table(
        title=f"Top {min(top, len(result.grasps))} grasps by {measure}",
        box=box.SIMPLE_HEAD,
        pad_edge=False,
        collapse_padding=True,
    )
    cols = ["#", "quality", "cand.", "preshape", "position [m]", "contacts", "back-off"]
    if validated:
        cols.append("held")
    for col in cols:
        # (escaped: "[m]" would otherwise be read as rich markup and vanish)
        t.add_column(escape(col), justify="left" if col == "preshape" else "right", no_wrap=True)
    if any(result.candidates[g.candidate].preshape_aperture for g in result.grasps[:top]):
        t.caption = "*: from a size-aware preshape (its aperture is in the results)"
    for i, g in enumerate(result.grasps[:top]):
        c = result.candidates[g.candidate]
        pos = " ".join(f"{x:+.3f}" for x in g.position)
        row = [
            str(i + 1),
            f"{g.quality:.4f}",
            str(g.candidate),
            c.preshape if c.preshape_aperture is None else f"{c.preshape}*",
            pos,
            str(len(g.contacts)),
            str(g.backoff_steps),
        ]
        if validated:
            row.append(verdict_text(g.validation))
        t.add_row(*row)
    return t


def verdict_text(v: VerdictRecord | None) -> str:
    """A grasp's verdict in a few characters: ``yes``, ``no (moved)``, ``-`` (not validated)."""
    if v is None:
        return "-"
    return "yes" if v.held else f"no ({v.reason})"


def _check_conventions(conventions: str | None) -> None:
    if conventions is not None and conventions not in CONVENTIONS:
        raise fail(
            f"--conventions: expected one of {', '.join(CONVENTIONS)}, got {excerpt(conventions)}"
        )


@app.command()
def plan(
    scene_file: Annotated[
        Path | None, typer.Argument(help="Scene YAML file.", show_default=False)
    ] = None,
    example: Annotated[
        str | None,
        typer.Option(
            help=f"Built-in example: {', '.join((*OBJECT_EXAMPLES, *WORKCELL_EXAMPLES))}.",
            show_default=False,
        ),
    ] = None,
    density: Annotated[str | None, typer.Option(help="coarse, default or fine.")] = None,
    conventions: Annotated[
        str | None,
        typer.Option(
            help=f"Candidate conventions: {', '.join(CONVENTIONS)} (default: the scene's)."
        ),
    ] = None,
    threads: Annotated[int, typer.Option(help="Worker threads (0: one per core).")] = 0,
    quality: Annotated[
        str, typer.Option(help=f"Quality measure: {', '.join(MEASURES)}.")
    ] = "epsilon_l1",
    out: Annotated[Path | None, out_option("Write the results JSON here.")] = None,
    top: Annotated[int, typer.Option(help="How many grasps to list.")] = 5,
    quiet: Annotated[bool, typer.Option(help="No progress bar.")] = False,
    view_after: Annotated[
        bool, typer.Option("--view", help="Then serve the interactive viewer (Ctrl-C stops).")
    ] = False,
    port: Annotated[int, typer.Option(help="Viewer port with --view (0: any free port).")] = 8080,
    hand: Annotated[
        str | None,
        typer.Option(
            help=f"Hand: a built-in ({', '.join(BUILTIN_HANDS)}) or a URDF/MJCF file"
            " (default: the scene's).",
            show_default=False,
        ),
    ] = None,
    hand_profile: Annotated[
        Path | None,
        typer.Option(help="Grasp profile YAML for a --hand file.", show_default=False),
    ] = None,
    max_candidates: Annotated[
        int,
        typer.Option(help="Refuse plans with more candidates (the refusal gives an estimate)."),
    ] = DEFAULT_MAX_CANDIDATES,
    validate: Annotated[
        bool, typer.Option("--validate", help="Then simulate the --top grasps in MuJoCo.")
    ] = False,
    protocol: Annotated[str, typer.Option(help="With --validate: standard or hard.")] = "standard",
    rank_by: Annotated[
        str, typer.Option(help=f"Ranking: {', '.join(RANK_BY)} (held needs --validate).")
    ] = "quality",
    reach: Annotated[
        bool, typer.Option("--reach", help="Then plan arm paths (OMPL) to the --top grasps.")
    ] = False,
    reach_time: Annotated[float, typer.Option(help="With --reach: s per OMPL query.")] = 1.0,
    sized_preshape: Annotated[
        str,
        typer.Option(
            help="Retry a failed candidate with the fingers pre-closed to its primitive's size:"
            f" {', '.join(SIZED_PRESHAPE_MODES)} (auto: in scenes with obstacles)."
        ),
    ] = "auto",
    sized_margin: Annotated[
        float,
        typer.Option(help="Size-aware preshapes open this much (m) wider than the primitive."),
    ] = DEFAULT_SIZED_MARGIN,
) -> None:
    """Plan grasps of an object: generate candidates, test each, rank by epsilon quality."""
    if rank_by not in RANK_BY:
        raise fail(f"--rank-by: expected one of {', '.join(RANK_BY)}, got {excerpt(rank_by)}")
    if rank_by == "held" and not validate:
        raise fail("--rank-by held: needs --validate")
    if density is not None and density not in DENSITIES:
        raise fail(f"--density: expected one of {', '.join(DENSITIES)}, got {excerpt(density)}")
    _check_conventions(conventions)
    if threads < 0:
        raise fail(f"--threads: must be >= 0, got {threads}")
    if quality not in MEASURES:
        raise fail(f"--quality: expected one of {', '.join(MEASURES)}, got {excerpt(quality)}")
    if top < 0:
        raise fail(f"--top: must be >= 0, got {top}")
    if max_candidates < 0:
        raise fail(f"--max-candidates: must be >= 0, got {max_candidates}")
    if view_after and not 0 <= port <= 65535:
        # (checked before the plan, not after it)
        raise fail(f"--port: expected 0 (any free port) to 65535, got {port}")
    scene = _scene(scene_file, example)
    chosen: Hand | None = None
    if hand_profile is not None and hand is None:
        raise fail("--hand-profile: give the hand file with --hand")
    if hand is not None:
        try:
            chosen = load_hand(hand, hand_profile)
        except HandError as e:
            raise fail(str(e)) from e
    with counting_bar("testing grasps", err, quiet) as progress:
        try:
            result = run_plan(
                scene,
                density=density,
                conventions=conventions,
                threads=threads,
                quality=quality,
                progress=progress,
                hand=chosen,
                max_candidates=max_candidates,
                sized_preshape=sized_preshape,  # type: ignore[arg-type]
                sized_margin=sized_margin,
            )
        except (SceneError, ValueError) as e:
            raise fail(str(e)) from e
    if reach:
        from primgrasp.reach import ReachError
        from primgrasp.reach import reach as plan_reach

        try:
            result = plan_reach(result, top=top, time=reach_time)
        except ReachError as e:
            raise fail(str(e)) from e
    if validate:
        result = run_validation(result, top=top, protocol=protocol, workers=threads, quiet=quiet)
        if rank_by == "held":
            result = rank_by_held(result)
    console.print(summary_table(result, scene.object.name))
    console.print(outcomes_table(result))
    if top:
        console.print(grasps_table(result, top))
    if reach:
        console.print(reach_table(result, top))
    if out is not None:
        save_results(result, out)
        console.print(f"results written to {out}")
    if view_after:
        view_plan_result(result, port=port)


@app.command()
def candidates(
    scene_file: Annotated[
        Path | None, typer.Argument(help="Scene YAML file.", show_default=False)
    ] = None,
    example: Annotated[
        str | None, typer.Option(help="Built-in example.", show_default=False)
    ] = None,
    density: Annotated[str | None, typer.Option(help="coarse, default or fine.")] = None,
    conventions: Annotated[
        str | None,
        typer.Option(
            help=f"Candidate conventions: {', '.join(CONVENTIONS)} (default: the scene's)."
        ),
    ] = None,
) -> None:
    """List the grasp starting positions the rules generate (paper section 4), untested."""
    if density is not None and density not in DENSITIES:
        raise fail(f"--density: expected one of {', '.join(DENSITIES)}, got {excerpt(density)}")
    _check_conventions(conventions)
    scene = _scene(scene_file, example)
    try:
        cands = generate_candidates(scene, density=density, conventions=conventions)
    except ValueError as e:
        raise fail(str(e)) from e
    t = Table(title=f"{len(cands)} candidates")
    for col in ("#", "primitive", "preshape", "position [m]", "approach", "thumb"):
        t.add_column(escape(col))
    for i, c in enumerate(cands):
        s = c["start"]

        def fmt(v: list[float]) -> str:
            return ", ".join(f"{x:+.3f}" for x in v)

        t.add_row(
            str(i),
            str(c["primitive"]),
            c["preshape"],
            fmt(s["position"]),
            fmt(s["approach"]),
            fmt(s["thumb"]),
        )
    console.print(t)


@app.command()
def show(
    results_file: ResultsFile,
    top: Annotated[int, typer.Option(help="How many grasps to list.")] = 5,
) -> None:
    """Print the summary and best grasps of a results file."""
    from primgrasp.results import load_results

    if top < 0:
        raise fail(f"--top: must be >= 0, got {top}")
    try:
        result = load_results(results_file)
    except ResultsError as e:
        raise fail(str(e)) from e
    console.print(summary_table(result, result.scene.object.name or "?"))
    console.print(outcomes_table(result))
    console.print(grasps_table(result, top))


app.command()(view)
app.command()(report)
app.command()(gws)
app.command(name="primitives")(primitives_command)
app.command(name="hand")(hand_command)
app.command(name="batch", cls=OptionalRayCommand)(batch_command)
app.command(name="dataset")(dataset_command)
app.command(name="validate")(validate_command)
app.command(name="export-mjcf")(export_mjcf)
app.command(name="reach")(reach_command)
app.command(name="export-trajectory")(export_trajectory)


if __name__ == "__main__":
    app()
