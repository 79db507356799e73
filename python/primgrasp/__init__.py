"""primgrasp: fast, explainable grasp planning with shape primitives.

A modern implementation of Miller, Knoop, Christensen and Allen, "Automatic Grasp Planning
Using Shape Primitives" (ICRA 2003): primitives generate candidate grasps, each is simulated
with a robot hand (the Barrett BH8, a parallel jaw, or any URDF or MJCF hand:
``load_hand``) on the real mesh and scored by the Ferrari-Canny epsilon quality.
Units are SI (metres, radians, kilograms); quaternions are (w, x, y, z).
"""

from primgrasp import examples, quality
from primgrasp._core import __version__
from primgrasp.api import generate_candidates, plan
from primgrasp.compiled import CompiledScene, compile_scene
from primgrasp.errors import (
    HandError,
    PlanError,
    PrimgraspError,
    QualityError,
    ResultsError,
    SceneError,
)
from primgrasp.hands import BUILTIN_HANDS, Hand, builtin_hand, load_hand
from primgrasp.reach import ReachSettings, joint_trajectory, reach
from primgrasp.results import (
    SCHEMA_VERSION,
    CandidateResult,
    Contact,
    Grasp,
    PlanResult,
    PlanSummary,
    load_results,
)
from primgrasp.scene import (
    CONVENTIONS,
    GraspObject,
    Primitive,
    Sampling,
    Scene,
    example_scene,
    load_mesh,
    load_scene,
    scene_from_dict,
)
from primgrasp.scene_record import SceneRecord
from primgrasp.validate import validate

__all__ = [
    "BUILTIN_HANDS",
    "CONVENTIONS",
    "SCHEMA_VERSION",
    "CandidateResult",
    "CompiledScene",
    "Contact",
    "Grasp",
    "GraspObject",
    "Hand",
    "HandError",
    "PlanError",
    "PlanResult",
    "PlanSummary",
    "PrimgraspError",
    "Primitive",
    "QualityError",
    "ReachSettings",
    "ResultsError",
    "Sampling",
    "Scene",
    "SceneError",
    "SceneRecord",
    "__version__",
    "batch",
    "builtin_hand",
    "compile_scene",
    "dataset",
    "example_scene",
    "examples",
    "generate_candidates",
    "joint_trajectory",
    "load_hand",
    "load_mesh",
    "load_results",
    "load_scene",
    "plan",
    "quality",
    "reach",
    "scene_from_dict",
    "validate",
]


def __getattr__(name: str) -> object:
    """``primgrasp.batch`` and ``primgrasp.dataset``, imported when first used (pyarrow)."""
    if name in ("batch", "dataset"):
        import importlib

        return importlib.import_module(f"primgrasp.{name}")
    raise AttributeError(f"module 'primgrasp' has no attribute {name!r}")
