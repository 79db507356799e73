"""Literal types for the modes and names used across primgrasp, and the core's name lists and
limits.

The compiled core (``crates/primgrasp-core``) is the one home of every name list and limit;
the tuples and numbers here are read from it (``primgrasp._core``), never written again. The
``Literal`` types are for type checkers, which cannot read the core: ``tests/test_one_source.py``
fails when one of them differs from the core's list.
"""

from typing import Literal

from primgrasp import _core

Density = Literal["coarse", "default", "fine"]
PrimitiveType = Literal["box", "sphere", "cylinder", "cone"]
Outcome = Literal[
    "ok",
    "start_collision",
    "no_contact",
    "not_force_closure",
    "unreachable",
    "blocked_by_obstacle",
    "no_path",
]
SizedPreshapeMode = Literal["off", "auto", "on"]
PreshapeName = Literal["spherical", "cylindrical", "precision_tip", "hook"]

# Names: sampling densities, primitive types, candidate outcomes (results files), the hand
# preshapes (paper section 3), the built-in materials, their friction table (a, b, mu), each
# pair once, and the built-in arms.
DENSITIES: tuple[str, ...] = tuple(_core.DENSITIES)
PRIMITIVE_TYPES: tuple[str, ...] = tuple(_core.PRIMITIVE_TYPES)
OUTCOMES: tuple[str, ...] = tuple(_core.OUTCOMES)
PRESHAPES: tuple[str, ...] = tuple(_core.PRESHAPES)
MATERIALS: tuple[str, ...] = tuple(_core.MATERIALS)
FRICTION_TABLE: tuple[tuple[str, str, float], ...] = tuple(_core.FRICTION_TABLE)
BUILTIN_ARMS: tuple[str, ...] = tuple(_core.BUILTIN_ARMS)
# The candidate generator's conventions (the first is the default): the paper's, GraspIt!'s.
CONVENTIONS: tuple[str, ...] = tuple(_core.CONVENTIONS)
# When a candidate whose open hand fails is tried again from a preshape closed to its
# primitive's size (docs/sized-preshapes.md): never, in scenes with obstacles, always; the
# default margin over the primitive's width and the largest accepted (m).
SIZED_PRESHAPE_MODES: tuple[str, ...] = tuple(_core.SIZED_PRESHAPE_MODES)
DEFAULT_SIZED_MARGIN: float = _core.DEFAULT_SIZED_MARGIN
MAX_SIZED_MARGIN: float = _core.MAX_SIZED_MARGIN

# Friction-pyramid edges (the fewest, the default, the most) and worker threads.
MIN_FRICTION_EDGES: int = _core.MIN_FRICTION_EDGES
DEFAULT_FRICTION_EDGES: int = _core.DEFAULT_FRICTION_EDGES
MAX_FRICTION_EDGES: int = _core.MAX_FRICTION_EDGES
MAX_THREADS: int = _core.MAX_THREADS
# The most candidates a plan tests unless ``max_candidates`` / ``--max-candidates`` raises it
# (DEFAULT_MAX_CANDIDATES in crates/primgrasp-core/src/plan.rs, where the estimate's measured
# constants are), and the rejected candidates that keep their full grasp in the results.
DEFAULT_MAX_CANDIDATES: int = _core.DEFAULT_MAX_CANDIDATES
KEPT_REJECTED_GRASPS: int = _core.KEPT_REJECTED_GRASPS
# How far from 1 a quaternion's norm may be before it is refused (it is then normalised):
# enough for values written with four decimals, such as (0.7071, 0.7071, 0, 0).
QUATERNION_NORM_TOL: float = _core.QUATERNION_NORM_TOL
# The largest coordinate (m) the core accepts for vertices and positions: 10 km, far beyond any
# workcell.
MAX_COORDINATE: float = _core.MAX_COORDINATE
# The smallest size (m) of a mesh or a primitive: the planner's approach gap, 0.1 mm; anything
# smaller is a unit slip (a mesh in km, a scale of 1e-30), not an object a hand can grasp.
MIN_SIZE: float = 1e-4
