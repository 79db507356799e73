"""One grasp through the protocol in MuJoCo: start, hold, squeeze, six pushes, the verdict.

:func:`run_protocol` takes a compiled scene (:mod:`primgrasp.validate.mjcf`) and one grasp's
start; :func:`run_exported` the same from an exported MJCF file alone. The squeeze is simulated
once and its end state (``mj_getState`` with ``mjSTATE_INTEGRATION``: everything the next step
reads, the solver's warm start included) restored before each push, which gives bit for bit
what re-running the squeeze from a fresh reset gives, in a third of the steps.

Displacement is that of the object's centre of gravity from where it started (before the
squeeze, as DexGraspBench measures it); rotation is the angle of the object's orientation
relative to its start, ``2 acos |w|`` of the relative quaternion. A push stops early once the
object is past either limit (the grasp has failed in that direction; the numbers recorded are
those at the stop). The *margin* of a push is ``min(1 - d / max_displacement,
1 - angle / max_rotation)``: positive iff that push held; the grasp's margin is its worst push.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from primgrasp.validate.protocol import Protocol
from primgrasp.validation_record import PushRecord, SqueezeRecord, VerdictRecord

__all__ = ["DIRECTIONS", "Push", "Verdict", "run_exported", "run_protocol"]

#: The push directions in the object frame, in the order they are applied.
DIRECTIONS: tuple[tuple[str, tuple[float, float, float]], ...] = (
    ("+x", (1.0, 0.0, 0.0)),
    ("-x", (-1.0, 0.0, 0.0)),
    ("+y", (0.0, 1.0, 0.0)),
    ("-y", (0.0, -1.0, 0.0)),
    ("+z", (0.0, 0.0, 1.0)),
    ("-z", (0.0, 0.0, -1.0)),
)


@dataclass(frozen=True)
class Push:
    """One push's outcome: ``displacement`` m, ``rotation`` rad, ``seconds`` simulated, and
    the object's subsampled trajectory (for the viewer's animation)."""

    direction: str
    displacement: float
    rotation: float
    seconds: float
    frames: tuple[tuple[float, ...], ...] = ()
    """The object body's pose during the push: at its start (the squeezed state), then
    ``push_frames`` evenly spaced in time up to ``push_seconds``, each ``(x, y, z, w, qx, qy,
    qz)`` in the object frame (m; the body's origin, the object frame's, not the centre of
    gravity); a push stopped early ends with the pose at the stop."""

    def margin(self, p: Protocol) -> float:
        return min(
            1.0 - self.displacement / p.max_displacement, 1.0 - self.rotation / p.max_rotation
        )


@dataclass(frozen=True)
class Verdict:
    """A grasp's verdict: ``held``; ``reason`` (``held``, ``start_penetration``, ``moved`` or
    ``turned``: the first failing push's worse limit); the start's deepest penetration (m);
    the object's displacement and rotation after the squeeze; every push; the worst margin."""

    held: bool
    reason: str
    start_penetration: float
    squeeze_displacement: float
    squeeze_rotation: float
    pushes: tuple[Push, ...] = field(default_factory=tuple)
    margin: float = -1.0

    def to_record(self) -> VerdictRecord:
        """The results record: ``grasps[i].validation`` of a results file."""
        return VerdictRecord(
            self.held,
            self.reason,
            self.margin,
            self.start_penetration,
            SqueezeRecord(self.squeeze_displacement, self.squeeze_rotation),
            tuple(
                PushRecord(q.direction, q.displacement, q.rotation, q.seconds, tuple(q.frames))
                for q in self.pushes
            ),
        )

    def to_dict(self) -> dict[str, Any]:
        """The schema form: ``grasps[i].validation`` of a results file."""
        return self.to_record().to_dict()


def _rotation(xquat: np.ndarray, start: np.ndarray) -> float:
    w = abs(float(np.dot(xquat, start)))  # the w of start^-1 * xquat
    return 2.0 * math.acos(min(1.0, w))


def _frame(data: Any, adr: int) -> tuple[float, ...]:
    """The object body's pose now (its free joint's ``qpos`` at ``adr``: the body sits at the
    object frame's origin), rounded to 1e-6 (m; quaternion): small in the results."""
    return tuple(round(float(x), 6) for x in data.qpos[adr : adr + 7])


def _penetration(mujoco: Any, m: Any, d: Any, obj: int) -> float:
    """The deepest hand-object penetration (m, >= 0) at the current state."""
    deepest = 0.0
    for i in range(d.ncon):
        c = d.contact[i]
        b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
        if (b1 == obj) != (b2 == obj):
            deepest = max(deepest, -float(c.dist))
    return deepest


def run_protocol(
    model: Any,
    data: Any,
    *,
    qpos: np.ndarray,
    mocap_pos: np.ndarray,
    mocap_quat: np.ndarray,
    contact_ctrl: np.ndarray,
    squeeze_ctrl: np.ndarray,
    push_force: float,
    protocol: Protocol,
) -> Verdict:
    """Simulate one grasp in ``model`` (with ``data``, overwritten) and judge it."""
    import mujoco

    p = protocol
    obj = model.body("object").id
    mujoco.mj_resetData(model, data)
    data.qpos[:] = qpos
    data.mocap_pos[0] = mocap_pos
    data.mocap_quat[0] = mocap_quat
    data.ctrl[:] = contact_ctrl
    mujoco.mj_forward(model, data)
    pen = _penetration(mujoco, model, data, obj)
    start_pos = data.xipos[obj].copy()
    start_quat = data.xquat[obj].copy()
    if pen > p.max_start_penetration:
        return Verdict(False, "start_penetration", pen, 0.0, 0.0, (), -1.0)

    # hold the contact values, then move the targets to the squeeze in interp_steps steps
    mujoco.mj_step(model, data, nstep=max(1, round(p.contact_seconds / p.timestep)))
    inner = max(1, round(p.squeeze_seconds / p.timestep / p.interp_steps))
    for k in range(1, p.interp_steps + 1):
        data.ctrl[:] = contact_ctrl + (k / p.interp_steps) * (squeeze_ctrl - contact_ctrl)
        mujoco.mj_step(model, data, nstep=inner)
    sq_disp = float(np.linalg.norm(data.xipos[obj] - start_pos))
    sq_rot = _rotation(data.xquat[obj], start_quat)

    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    squeezed = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, squeezed, spec)
    total = max(1, round(p.push_seconds / p.timestep))
    free = int(model.joint("object").qposadr[0])
    pushes = []
    for name, direction in DIRECTIONS:
        mujoco.mj_setState(model, data, squeezed, spec)
        data.xfrc_applied[:] = 0.0
        data.xfrc_applied[obj, :3] = push_force * np.asarray(direction)
        # stop at every check and every frame: stepping in pieces changes no bit
        frame_at = [round(total * (k + 1) / p.push_frames) for k in range(p.push_frames)]
        frames = [_frame(data, free)] if p.push_frames > 0 else []
        done = 0
        while done < total:
            check = min(done - done % p.check_every + p.check_every, total)
            n = min([check, *(f for f in frame_at if f > done)]) - done
            mujoco.mj_step(model, data, nstep=n)
            done += n
            if done in frame_at:
                frames.append(_frame(data, free))
            if done == check:
                disp = float(np.linalg.norm(data.xipos[obj] - start_pos))
                rot = _rotation(data.xquat[obj], start_quat)
                if not (disp < p.max_displacement and rot < p.max_rotation):
                    if done not in frame_at and frames:
                        frames.append(_frame(data, free))
                    break
        pushes.append(Push(name, disp, rot, done * p.timestep, tuple(frames)))
    data.xfrc_applied[:] = 0.0
    margins = [q.margin(p) for q in pushes]
    worst = min(margins)
    held = all(q.displacement < p.max_displacement and q.rotation < p.max_rotation for q in pushes)
    reason = "held"
    if not held:
        first = next(
            q
            for q in pushes
            if not (q.displacement < p.max_displacement and q.rotation < p.max_rotation)
        )
        moved = first.displacement / p.max_displacement
        reason = "moved" if moved >= first.rotation / p.max_rotation else "turned"
    return Verdict(held, reason, pen, sq_disp, sq_rot, tuple(pushes), worst)


def run_exported(path_or_xml: str, *, is_xml: bool = False) -> Verdict:
    """The verdict of an exported scene (``primgrasp export-mjcf``): its keyframe ``grasp``,
    its custom numerics and its recorded protocol, nothing else."""
    import mujoco

    model = (
        mujoco.MjModel.from_xml_string(path_or_xml)
        if is_xml
        else mujoco.MjModel.from_xml_path(path_or_xml)
    )
    data = mujoco.MjData(model)
    key = model.key("grasp")
    text_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, "primgrasp_protocol")
    adr, size = model.text_adr[text_id], model.text_size[text_id]
    raw = bytes(model.text_data[adr : adr + size - 1]).decode()
    protocol = Protocol.from_dict(json.loads(raw))
    return run_protocol(
        model,
        data,
        qpos=key.qpos.copy(),
        mocap_pos=key.mpos.copy(),
        mocap_quat=key.mquat.copy(),
        contact_ctrl=key.ctrl.copy(),
        squeeze_ctrl=model.numeric("primgrasp_squeeze_ctrl").data.copy(),
        push_force=float(model.numeric("primgrasp_push_force").data[0]),
        protocol=protocol,
    )
