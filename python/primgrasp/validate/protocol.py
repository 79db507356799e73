"""The validation protocol: every parameter of the physics check, with its default, in one place.

``STANDARD`` follows DexGraspBench's force-closure test (docs/validation.md, "The standard
protocol"); ``HARD`` is Dexonomy's harder variant (friction halved, no noslip pass, impratio 1).
A results file records the protocol it was validated under (:meth:`Protocol.to_dict`), so a
verdict can always be traced back to the numbers that decided it. Units: seconds, metres,
radians, newtons; forces are given as a multiple of the object's mass (m/s^2).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

__all__ = ["HARD", "PROTOCOLS", "STANDARD", "Protocol", "protocol_named"]


@dataclass(frozen=True)
class Protocol:
    """A physics check of one grasp (docs/validation.md):

    1. the hand stands at the planned palm pose on a mocap body, its joints at the planned
       contact values, the object at rest in its own frame; if any hand geom penetrates the
       object by more than ``max_start_penetration``, the grasp fails outright;
    2. for ``contact_seconds`` the joint servos hold the contact values, then for
       ``squeeze_seconds`` their targets move linearly (``interp_steps`` steps) to the squeeze
       targets, further along each joint's closing direction (times its coupling scale) by
       the offset at which the servo, blocked at the contact, presses its chain's farthest
       contact with ``squeeze_grip`` x the push force (``grip * lever / kp`` rad, ``grip / kp``
       m); a joint whose chain touches nothing closes ``squeeze_revolute`` rad or
       ``squeeze_prismatic`` m further;
    3. from that state (the same for every direction: the simulation is deterministic, so it
       is computed once), a force of ``push_accel`` x mass newtons is applied at the object's
       centre of gravity along each of +x, -x, +y, -y, +z, -z of the object frame in turn,
       for ``push_seconds`` (the object's pose recorded ``push_frames`` times, for the
       viewer's animation);
    4. the grasp holds when, in all six pushes, the object ends less than ``max_displacement``
       from where it started (before the squeeze) and turned less than ``max_rotation``.
    """

    name: str = "standard"
    # MuJoCo options (mjOption)
    timestep: float = 0.004
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    noslip_iterations: int = 2
    impratio: float = 10.0
    gravity: bool = False
    # contacts: hand geoms' solver parameters, contact dimensionality, friction
    solimp: tuple[float, float, float] = (0.5, 0.99, 0.0001)
    solref: tuple[float, float] = (0.005, 1.0)
    condim: int = 4
    friction_scale: float = 1.0
    torsional_friction: float = 0.005
    # the hand's servos: position actuators on every moving joint (gains per joint kind)
    kp_revolute: float = 10.0
    kp_prismatic: float = 1000.0
    damping_time: float = 0.02
    armature_revolute: float = 0.001
    armature_prismatic: float = 0.1
    hand_density: float = 1000.0
    # the schedule
    contact_seconds: float = 0.4
    squeeze_seconds: float = 0.4
    interp_steps: int = 10
    squeeze_grip: float = 2.5
    squeeze_revolute: float = 0.1
    squeeze_prismatic: float = 0.005
    push_accel: float = 10.0
    push_seconds: float = 2.0
    check_every: int = 50
    push_frames: int = 25
    # the verdict
    max_displacement: float = 0.05
    max_rotation_deg: float = 15.0
    max_start_penetration: float = 0.01

    @property
    def max_rotation(self) -> float:
        """``max_rotation_deg`` in radians."""
        import math

        return math.radians(self.max_rotation_deg)

    def to_dict(self) -> dict[str, Any]:
        """Every parameter by name (tuples as lists), as a results file records it."""
        return {
            k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(self).items()
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Protocol:
        """The protocol a results file recorded (unknown keys are an error naming them)."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"validation.protocol: unknown parameters {', '.join(unknown)}")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


#: DexGraspBench's protocol (docs/validation.md).
STANDARD = Protocol()

#: Dexonomy's harder variant: friction halved, no noslip iterations, impratio 1.
HARD = dataclasses.replace(
    STANDARD, name="hard", friction_scale=0.5, noslip_iterations=0, impratio=1.0
)

#: The protocols by name.
PROTOCOLS: dict[str, Protocol] = {"standard": STANDARD, "hard": HARD}


def protocol_named(protocol: str | Protocol) -> Protocol:
    """``protocol`` itself, or the protocol of that name (``standard``, ``hard``)."""
    if isinstance(protocol, Protocol):
        return protocol
    if protocol not in PROTOCOLS:
        raise ValueError(f"protocol: expected one of {', '.join(PROTOCOLS)}, got {protocol!r}")
    return PROTOCOLS[protocol]
