"""Does the grasp hold? Dynamic validation of planned grasps in MuJoCo (docs/validation.md).

    >>> import primgrasp as pg
    >>> result = pg.validate(pg.plan(pg.example_scene("mug")), top=10)
    >>> result.validation.pass_rate, result.grasps[0].validation.held

Each grasp is rebuilt in MuJoCo from what its results record (the hand's links, joints and
materials, the object's mesh as convex pieces, its mass and centre of gravity), squeezed, and
pushed along the six axis directions (:class:`Protocol`: DexGraspBench's ``STANDARD`` or
Dexonomy's ``HARD``). MuJoCo is the ``mujoco`` pip package, imported when first used.
"""

from primgrasp.validate.friction import friction_table, pair_friction
from primgrasp.validate.mjcf import GraspState, ObjectBody, scene_xml
from primgrasp.validate.protocol import HARD, PROTOCOLS, STANDARD, Protocol, protocol_named
from primgrasp.validate.run import validate, validate_grasps
from primgrasp.validate.setup import Setup, setup_for
from primgrasp.validate.simulate import DIRECTIONS, Push, Verdict, run_exported, run_protocol

__all__ = [
    "DIRECTIONS",
    "HARD",
    "PROTOCOLS",
    "STANDARD",
    "GraspState",
    "ObjectBody",
    "Protocol",
    "Push",
    "Setup",
    "Verdict",
    "friction_table",
    "pair_friction",
    "protocol_named",
    "run_exported",
    "run_protocol",
    "scene_xml",
    "setup_for",
    "validate",
    "validate_grasps",
]
