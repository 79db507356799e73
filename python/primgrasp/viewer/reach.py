"""Frames of a grasp's reach path (primgrasp.reach) for the viewer: the arm's links, the hand's
links and the object at evenly spaced times along the path, all in the object frame (where the
viewer draws; the object's own pose is the identity until it is lifted)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from primgrasp.results import Grasp, PlanResult

Pose = tuple[tuple[float, ...], tuple[float, ...]]


@dataclass(frozen=True)
class ReachFrame:
    """One frame: ``time`` (s from the start of the path), the ``phase`` it is in, the arm's
    joint values ``q`` (rad), every arm link's and hand link's pose (name -> (position m, wxyz))
    and the object's pose, all in the object frame."""

    time: float
    phase: str
    q: tuple[float, ...]
    arm: dict[str, Pose]
    hand: dict[str, Pose]
    object: Pose


def _mul(a: Pose, b: Pose) -> Pose:
    import trimesh

    ta = trimesh.transformations.quaternion_matrix(a[1])
    ta[:3, 3] = a[0]
    tb = trimesh.transformations.quaternion_matrix(b[1])
    tb[:3, 3] = b[0]
    t = ta @ tb
    q = trimesh.transformations.quaternion_from_matrix(t)
    return tuple(float(x) for x in t[:3, 3]), tuple(float(x) for x in q)


def _inv(a: Pose) -> Pose:
    import trimesh

    t = trimesh.transformations.quaternion_matrix(a[1])
    t[:3, 3] = a[0]
    t = np.linalg.inv(t)
    q = trimesh.transformations.quaternion_from_matrix(t)
    return tuple(float(x) for x in t[:3, 3]), tuple(float(x) for x in q)


def reach_frames(
    result: PlanResult,
    grasp: Grasp,
    *,
    fps: float = 20.0,
    results_path: str | Path | None = None,
) -> list[ReachFrame]:
    """The frames of ``grasp``'s reach path at ``fps`` frames per second of path time (and the
    last waypoint); empty when the grasp has no path. Between waypoints the joints move in a
    straight line; the hand is open until the approach ends and closed at the grasp's joints
    after it; the object rides on the palm from the lift on."""
    from primgrasp import _core
    from primgrasp.arms import arm_model
    from primgrasp.drawing import hand_model, world_to_object
    from primgrasp.reach import checker_for

    rec = grasp.reach
    if rec is None or not rec.found or rec.path is None or rec.times is None:
        return []
    path = np.array(rec.path, dtype=np.float64)
    times = np.array(rec.times, dtype=np.float64)
    phases = dict(rec.phases or {})
    grasp_index = int(phases["approach"][1])
    checker = checker_for(result, results_path)
    hand = hand_model(result).hand
    cand = result.candidates[grasp.candidate]
    open_joints = dict(hand.core.preshape_joints(hand.core.preshape_used(cand.preshape)))
    arm = result.scene.arm
    assert arm is not None  # (checker_for refuses a scene without an arm)
    bp, bq = np.asarray(arm.base.position, np.float64), np.asarray(arm.base.wxyz, np.float64)
    model = arm_model(arm)
    grasp_palm: Pose = (tuple(grasp.position), tuple(grasp.wxyz))
    obj_in_palm = _inv(grasp_palm)
    duration = float(times[-1])
    samples = [*np.arange(0.0, duration, 1.0 / fps), duration]
    frames = []
    for t in samples:
        # the waypoint segment holding t, and where in it
        k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(path) - 2))
        span = times[k + 1] - times[k]
        u = 0.0 if span <= 0 else float(np.clip((t - times[k]) / span, 0.0, 1.0))
        q = path[k] + (path[k + 1] - path[k]) * u
        at = k + u
        phase = next((n for n, (a, b) in phases.items() if a <= at <= b), "home")
        palm_row = checker.palm_poses(q[None, :], world=False)[0]
        palm: Pose = (tuple(palm_row[:3]), tuple(palm_row[3:]))
        held = at >= grasp_index
        joints = grasp.joints if held else open_joints
        hand_poses = {
            name: (tuple(p["position"]), tuple(p["wxyz"]))
            for name, p in hand.core.link_poses(list(palm[0]), list(palm[1]), joints).items()
        }
        obj = _mul(palm, obj_in_palm) if held else ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))
        links = _core.arm_links(model, list(bp), list(bq), list(q))
        arm_poses: dict[str, Pose] = {}
        for name, _pieces, pos, wxyz in links:
            p, qq = world_to_object(result, pos, wxyz)
            arm_poses[str(name)] = (tuple(float(x) for x in p), tuple(float(x) for x in qq))
        frames.append(
            ReachFrame(float(t), phase, tuple(float(x) for x in q), arm_poses, hand_poses, obj)
        )
    return frames


def frame_summary(frames: list[ReachFrame]) -> dict[str, Any]:
    """How long the path is and how many frames each phase has (for the viewer's label)."""
    counts: dict[str, int] = {}
    for f in frames:
        counts[f.phase] = counts.get(f.phase, 0) + 1
    return {"frames": len(frames), "duration": frames[-1].time if frames else 0.0, **counts}
