"""``primgrasp reach`` (arm paths for the grasps of a results file) and
``primgrasp export-trajectory`` (one path in ROS's JointTrajectory layout)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from primgrasp.cli_options import fail, save_results
from primgrasp.reach import PLANNERS, ReachError, joint_trajectory
from primgrasp.results import ResultsError, load_results, write_json_atomic

console = Console()


def reach_table(result: object, top: int) -> Table:
    """A row per reach-planned grasp: rank, verdict, planning time, length, duration, reason."""
    t = Table(title="reach")
    for col in ("rank", "path", "planning s", "length rad", "duration s", "why not"):
        t.add_column(col)
    for i, g in enumerate(result.grasps[:top]):  # type: ignore[attr-defined]
        r = g.reach
        if r is None:
            continue
        t.add_row(
            str(i + 1),
            r.verdict,
            f"{r.planning_time:.3f}",
            f"{r.length:.2f}" if r.found and r.length is not None else "-",
            f"{r.duration:.2f}" if r.found and r.duration is not None else "-",
            r.reason or "",
        )
    return t


def reach_command(
    results: Annotated[Path, typer.Argument(help="Results JSON (primgrasp plan -o).")],
    top: Annotated[int, typer.Option(help="Plan paths for this many of the best grasps.")] = 10,
    out: Annotated[
        Path | None, typer.Option("-o", "--out", help="Write here (default: in place).")
    ] = None,
    reach_time: Annotated[float, typer.Option(help="Seconds per OMPL query.")] = 1.0,
    planner: Annotated[
        str, typer.Option(help=f"OMPL planner: {', '.join(PLANNERS)}.")
    ] = "RRTConnect",
    seed: Annotated[int, typer.Option(help="OMPL's random seed.")] = 1,
    lift: Annotated[float, typer.Option(help="Lift height (m) along world +z.")] = 0.10,
) -> None:
    """Plan arm paths (OMPL) from the arm's home to each grasp, the approach, a lift and back."""
    from primgrasp.reach import reach

    if top < 0:
        raise fail(f"--top: must be >= 0, got {top}")
    try:
        res = load_results(results)
        res = reach(
            res,
            top=top,
            results_path=results,
            time=reach_time,
            planner=planner,
            seed=seed,
            lift=lift,
        )
    except (ResultsError, ReachError) as e:
        raise fail(str(e)) from e
    console.print(reach_table(res, top))
    s = res.reach
    if s is not None:
        console.print(f"paths: {s.found}/{s.tried} (no_path {s.no_path})")
    target = out or results
    save_results(res, target)
    console.print(f"results written to {target}")


def export_trajectory(
    results: Annotated[Path, typer.Argument(help="Results JSON with reach paths.")],
    out: Annotated[Path, typer.Option("-o", "--out", help="Trajectory JSON to write.")],
    rank: Annotated[int, typer.Option(help="Which grasp (1: the best).")] = 1,
) -> None:
    """Write one grasp's reach path as a ROS trajectory_msgs/JointTrajectory (JSON)."""
    try:
        traj = joint_trajectory(load_results(results), rank)
    except (ResultsError, ReachError) as e:
        raise fail(str(e)) from e
    try:
        write_json_atomic(out, traj)
    except OSError as e:
        raise fail(f"{out}: cannot write: {e.strerror}") from e
    console.print(f"{len(traj['points'])} points written to {out}")
