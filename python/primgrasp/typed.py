"""Literal types for the modes and names used across primgrasp."""

from typing import Literal

Density = Literal["coarse", "default", "fine"]
PrimitiveType = Literal["box", "sphere", "cylinder", "cone"]
Outcome = Literal[
    "ok",
    "start_collision",
    "no_contact",
    "not_force_closure",
    "unreachable",
    "blocked_by_obstacle",
]
PreshapeName = Literal["spherical", "cylindrical", "precision_tip", "hook"]

DENSITIES: tuple[str, ...] = ("coarse", "default", "fine")
PRIMITIVE_TYPES: tuple[str, ...] = ("box", "sphere", "cylinder", "cone")
OUTCOMES: tuple[str, ...] = (
    "ok",
    "start_collision",
    "no_contact",
    "not_force_closure",
    "unreachable",
    "blocked_by_obstacle",
)
MATERIALS: tuple[str, ...] = (
    "frictionless",
    "glass",
    "metal",
    "plastic",
    "wood",
    "rubber",
    "stone",
)

# Limits of the core, mirrored here so that scene files can be checked without it (a test
# compares them with primgrasp._core's): friction-pyramid edges and worker threads.
MAX_FRICTION_EDGES: int = 1024
MAX_THREADS: int = 1024
# The most candidates a plan tests unless ``max_candidates`` / ``--max-candidates`` raises it
# (DEFAULT_MAX_CANDIDATES in crates/primgrasp-core/src/plan.rs, where the estimate's measured
# constants are), and the rejected candidates that keep their full grasp in the results.
DEFAULT_MAX_CANDIDATES: int = 10_000
KEPT_REJECTED_GRASPS: int = 1000
# How far from 1 a quaternion's norm may be before it is refused (it is then normalised):
# enough for values written with four decimals, such as (0.7071, 0.7071, 0, 0).
QUATERNION_NORM_TOL: float = 1e-3
# The largest coordinate (m) the core accepts for vertices and positions (MAX_COORDINATE in the
# bindings): 10 km, far beyond any workcell.
MAX_COORDINATE: float = 1e4
# The smallest size (m) of a mesh or a primitive: the planner's approach gap, 0.1 mm; anything
# smaller is a unit slip (a mesh in km, a scale of 1e-30), not an object a hand can grasp.
MIN_SIZE: float = 1e-4
