"""``primgrasp validate`` and ``primgrasp export-mjcf``: the physics check from the shell.

    primgrasp validate results.json --top 10 --protocol hard -o validated.json
    primgrasp export-mjcf validated.json --rank 1 -o grasp.xml   # python -m mujoco.viewer

Bad input ends with exit status 2 and one line naming the file and field.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from primgrasp.cli_options import counting_bar, fail, save_results
from primgrasp.results import Grasp, PlanResult, ResultsError, load_results, write_json_atomic
from primgrasp.validate.protocol import PROTOCOLS
from primgrasp.validation_record import RANK_BY

err = Console(stderr=True)
console = Console()


def rank_by_held(result: PlanResult) -> PlanResult:
    """Held grasps first, then the others, each group by quality (stable: best first)."""
    import dataclasses

    def held(g: Grasp) -> bool:
        return g.validation is not None and g.validation.held

    grasps = tuple(sorted(result.grasps, key=lambda g: not held(g)))
    v = result.validation
    record = None if v is None else dataclasses.replace(v, rank_by="held")
    return dataclasses.replace(result, grasps=grasps, validation=record)


def run_validation(
    result: PlanResult,
    *,
    top: int | None,
    protocol: str,
    workers: int,
    quiet: bool,
    results_path: Path | None = None,
) -> PlanResult:
    """``primgrasp.validate`` with a progress bar; errors as one line (exit status 2)."""
    from primgrasp.validate import validate

    if protocol not in PROTOCOLS:
        raise fail(f"--protocol: expected one of {', '.join(PROTOCOLS)}, got {protocol!r}")
    if top is not None and top < 0:
        raise fail(f"--top: must be >= 0, got {top}")
    if workers < 0:
        raise fail(f"--workers: must be >= 0, got {workers}")
    with counting_bar("validating grasps", err, quiet) as progress:
        try:
            return validate(
                result,
                top=top,
                protocol=protocol,
                workers=workers,
                progress=progress,
                results_path=results_path,
            )
        except (ValueError, OSError) as e:
            raise fail(str(e)) from e


def validate_command(
    results_file: Annotated[Path, typer.Argument(help="Results JSON file.")],
    top: Annotated[
        int | None, typer.Option(help="Validate the best N grasps (default: all).")
    ] = None,
    protocol: Annotated[str, typer.Option(help=f"Protocol: {', '.join(PROTOCOLS)}.")] = "standard",
    out: Annotated[
        Path | None,
        typer.Option("-o", "--out", help="Write the validated results here (default: in place)."),
    ] = None,
    workers: Annotated[int, typer.Option(help="Worker threads (0: one per core).")] = 0,
    rank_by: Annotated[str, typer.Option(help=f"Ranking: {', '.join(RANK_BY)}.")] = "quality",
    list_top: Annotated[int, typer.Option("--list", help="How many grasps to list.")] = 10,
    quiet: Annotated[bool, typer.Option(help="No progress bar.")] = False,
) -> None:
    """Simulate grasps of a results file in MuJoCo and write the verdicts into it."""
    from primgrasp.cli import grasps_table, summary_table

    if rank_by not in RANK_BY:
        raise fail(f"--rank-by: expected one of {', '.join(RANK_BY)}, got {rank_by!r}")
    try:
        result = load_results(results_file)
    except ResultsError as e:
        raise fail(str(e)) from e
    result = run_validation(
        result,
        top=top,
        protocol=protocol,
        workers=workers,
        quiet=quiet,
        results_path=results_file,
    )
    if rank_by == "held":
        result = rank_by_held(result)
    console.print(summary_table(result, result.scene.object.name or "?"))
    if list_top:
        console.print(grasps_table(result, list_top))
    target = out or results_file
    save_results(result, target)
    console.print(f"validated results written to {target}")


def export_mjcf(
    results_file: Annotated[Path, typer.Argument(help="Results JSON file.")],
    rank: Annotated[int, typer.Option(help="The grasp's rank (1: the best).")] = 1,
    out: Annotated[Path, typer.Option("-o", "--out", help="The MJCF file to write.")] = Path(
        "grasp.xml"
    ),
    protocol: Annotated[
        str | None,
        typer.Option(help="Protocol (default: the one recorded, else standard)."),
    ] = None,
) -> None:
    """Write a grasp's validation scene as MJCF (open it with: python -m mujoco.viewer)."""
    from primgrasp.validate import Protocol, protocol_named, setup_for

    try:
        result = load_results(results_file)
    except ResultsError as e:
        raise fail(str(e)) from e
    if not 1 <= rank <= len(result.grasps):
        raise fail(f"--rank: expected 1 to {len(result.grasps)}, got {rank}")
    try:
        if protocol is not None:
            p = protocol_named(protocol)
        elif result.validation is not None:
            p = Protocol.from_dict(dict(result.validation.protocol))
        else:
            p = protocol_named("standard")
        setup = setup_for(result, p, results_file)
        xml = setup.grasp_xml(result.grasps[rank - 1])
    except (ValueError, OSError) as e:
        raise fail(str(e)) from e
    tmp = out.with_name(f".{out.name}.tmp")
    try:
        tmp.write_text(xml, encoding="utf-8")
        tmp.replace(out)
    except OSError as e:
        raise fail(f"{out}: cannot write: {e.strerror}") from e
    console.print(f"validation scene of grasp {rank} written to {out}")


__all__ = ["export_mjcf", "rank_by_held", "run_validation", "validate_command", "write_json_atomic"]
