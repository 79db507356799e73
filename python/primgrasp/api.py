"""The functions users call: plan grasps of a scene.

    >>> import primgrasp as pg
    >>> result = pg.plan(pg.example_scene("mug"), threads=1)
    >>> best = result.grasps[0]          # highest Ferrari-Canny epsilon first
    >>> best.quality, best.position, best.wxyz, best.joints

The plan runs in the compiled core with the GIL released; ``progress(done, total)`` is called
from the calling thread while it runs.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from primgrasp import _core
from primgrasp.compiled import CompiledScene, compile_scene, core_error, primitive_arg
from primgrasp.errors import PlanError, PrimgraspError
from primgrasp.excerpt import excerpt
from primgrasp.hands import Hand
from primgrasp.quality import MEASURES, Measure, object_max_radius
from primgrasp.record_check import RecordCheck
from primgrasp.results import PlanResult, from_core
from primgrasp.scene import CONVENTIONS, Primitive, Scene, SceneError
from primgrasp.scene_record import (
    ArmRecord,
    HandRecord,
    ObjectRecord,
    ObstacleRecord,
    PlannerRecord,
    Pose,
    SceneRecord,
    WorkcellRecord,
)
from primgrasp.typed import (
    DEFAULT_MAX_CANDIDATES,
    DEFAULT_SIZED_MARGIN,
    DENSITIES,
    MAX_FRICTION_EDGES,
    MAX_SIZED_MARGIN,
    MAX_THREADS,
    MIN_FRICTION_EDGES,
    SIZED_PRESHAPE_MODES,
    Density,
    SizedPreshapeMode,
)

ProgressCallback = Callable[[int, int], None]


def _count(value: object, where: str, error: type[PrimgraspError] = SceneError) -> int:
    """A non-negative integer argument (not a bool or a float), or an ``error`` naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise error(f"{where}: expected an integer, got {excerpt(value)}")
    if value < 0:
        raise error(f"{where}: must be >= 0, got {value}")
    return int(value)


def _sampling_arg(p: Primitive, i: int = 0) -> tuple[int, int, int, int, list[int] | None] | None:
    s = p.sampling
    if s is None:
        return None
    where = f"primitives[{i}].sampling"
    # (u32 in the core; the counts' rules and the candidate limit are checked there.)
    fields = {k: _count(getattr(s, k), f"{where}.{k}") for k in SAMPLING_FIELDS}
    if any(v >= 2**32 for v in fields.values()):
        raise SceneError(f"{where}: counts must be below 2^32, got {fields}")
    box = None
    if s.box_planes:
        box = [_count(b, f"{where}.box_planes[{j}]") for j, b in enumerate(s.box_planes)]
        if len(box) != 3 or any(b >= 2**32 for b in box):
            raise SceneError(f"{where}.box_planes: expected 3 counts below 2^32, got {box}")
    return (fields["planes"], fields["divisions"], fields["rotations"], fields["flips"], box)


SAMPLING_FIELDS = ("planes", "divisions", "rotations", "flips")


def record_scene(
    scene: Scene, hand: Hand | None = None, *, planner: PlannerRecord | None = None
) -> SceneRecord:
    """What a results file records of ``scene`` planned with ``hand`` (default: the scene's)
    and the ``planner`` settings: the object and its primitives, the hand
    (:meth:`Hand.describe`: name, source, every link's collision pieces and material, joint
    and DOF names) with the scene's link materials, the friction pairs, the workcell, and the
    planner's measure as ``quality``."""
    o = scene.object
    h = hand or scene.hand_model
    cell = scene.workcell
    # (the hand, obstacle and arm records are read from their describe() form, checked)
    ck = RecordCheck(scene.source)
    described = {**h.describe(scene.hand_materials), "materials": dict(scene.hand_materials)}
    return SceneRecord(
        source=scene.source,
        object=ObjectRecord(
            name=o.name,
            mesh=o.mesh_source,
            scale=o.mesh_scale,
            material=o.material,
            mass=o.mass,
            cog=o.cog,
            cog_source=o.cog_source,
            primitives=tuple(o.primitives),
        ),
        hand=HandRecord.from_dict(described, check=ck, where="hand"),
        friction=tuple(scene.friction),
        workcell=WorkcellRecord(
            Pose(cell.object_position, cell.object_wxyz),  # type: ignore[arg-type]
            tuple(
                ObstacleRecord.from_dict(ob.describe(), check=ck, where=f"obstacles[{i}]")
                for i, ob in enumerate(cell.obstacles)
            ),
            None if cell.arm is None else ArmRecord.from_dict(cell.arm.describe(), check=ck),
        ),
        quality=None if planner is None else planner.quality,
        planner=planner,
    )


def plan(
    scene: Scene | CompiledScene,
    *,
    density: Density | None = None,
    conventions: str | None = None,
    threads: int = 0,
    friction_edges: int | None = None,
    quality: Measure = "epsilon_l1",
    progress: ProgressCallback | None = None,
    hand: Hand | str | None = None,
    max_candidates: int = DEFAULT_MAX_CANDIDATES,
    sized_preshape: SizedPreshapeMode = "auto",
    sized_margin: float = DEFAULT_SIZED_MARGIN,
    reach: bool = False,
    reach_top: int | None = 10,
    reach_time: float = 1.0,
    reach_seed: int = 1,
) -> PlanResult:
    """Plan grasps of ``scene`` (the paper's whole pipeline) with its hand or with ``hand``.

    Args:
        scene: the object, hand, hand materials and friction table (``load_scene``,
            ``example_scene``), or a scene compiled once with ``compile_scene`` (then
            ``hand`` must be None: the compiled scene has its hand).
        density: ``coarse``, ``default`` or ``fine`` sampling; defaults to the scene's.
        conventions: the candidate generator's, ``paper`` or ``graspit`` (GraspIt!'s exact
            candidates, and its friction pyramid orientation); defaults to the scene's.
        threads: worker threads; 0 uses one per core. Results do not depend on it.
        friction_edges: edges of each contact's friction pyramid; defaults to the scene's (8).
        quality: the measure grasps are ranked by (``primgrasp.quality.MEASURES``): the paper's
            ``epsilon_l1`` (default), ``epsilon_linf``, ``volume``, or ``epsilon_l1_full_hull``
            (the same value as ``epsilon_l1`` from the whole hull, as GraspIt computes it).
        progress: called as ``progress(done, total)`` while candidates are tested.
        hand: a hand (``primgrasp.load_hand``) or built-in name to plan with instead of the
            scene's; the scene's link materials then apply only to links of that name.
        max_candidates: the most candidates the plan may test (default
            ``DEFAULT_MAX_CANDIDATES``, 10 000); a plan with more is refused before it starts
            with a ``PlanError`` that gives the estimated time and results size.
        sized_preshape: when a candidate whose open hand fails is tried again from a preshape
            closed to its primitive's width plus ``sized_margin`` (m) across the closing axis
            (docs/sized-preshapes.md): ``auto`` (default) in scenes with obstacles, ``on``
            always, ``off`` never (the paper's procedure). Each candidate records the
            ``preshape_aperture`` (m) it started from (None: the open preshape), and the
            summary counts the grasps rescued (``sized_rescued``).
        reach: then plan arm paths to the ``reach_top`` best grasps (None: all) with
            ``primgrasp.reach.reach`` (OMPL; the ``reach`` extra), each OMPL query within
            ``reach_time`` s, seeded with ``reach_seed``; the scene needs an arm.

    Raises:
        SceneError: the scene does not pass the core's checks (the message names the field
            as the scene file writes it).
        PlanError: an option is not valid, or the plan has more than ``max_candidates``.

    Returns:
        The ranked force-closure grasps, every candidate with its outcome, and a summary.
        Force-closure candidates keep their full grasp (contacts, link poses), and so do the
        first ``KEPT_REJECTED_GRASPS`` (1000) rejected candidates that got past the start; the
        others have ``grasp`` None (outcome, start and back-off only), so that memory stays
        flat in the number of candidates.
    """
    if isinstance(scene, CompiledScene) and hand is not None:
        raise PlanError("hand: a compiled scene has its hand; give it to compile_scene")
    base = scene.scene if isinstance(scene, CompiledScene) else scene
    dens = density or base.density
    if dens not in DENSITIES:
        raise PlanError(f"density: expected one of {', '.join(DENSITIES)}, got {excerpt(dens)}")
    conv = _conventions(base, conventions)
    threads = _count(threads, "threads", PlanError)
    if threads > MAX_THREADS:
        raise PlanError(f"threads: expected 0 (one per core) to {MAX_THREADS}, got {threads}")
    edges = base.friction_edges if friction_edges is None else friction_edges
    edges = _count(edges, "friction_edges", PlanError)
    if not MIN_FRICTION_EDGES <= edges <= MAX_FRICTION_EDGES:
        raise PlanError(
            f"friction_edges: expected {MIN_FRICTION_EDGES} to {MAX_FRICTION_EDGES}, got {edges}"
        )
    if quality not in MEASURES:
        raise PlanError(f"quality: expected one of {', '.join(MEASURES)}, got {excerpt(quality)}")
    max_candidates = _count(max_candidates, "max_candidates", PlanError)
    if sized_preshape not in SIZED_PRESHAPE_MODES:
        raise PlanError(
            f"sized_preshape: expected one of {', '.join(SIZED_PRESHAPE_MODES)},"
            f" got {excerpt(sized_preshape)}"
        )
    if not (
        isinstance(sized_margin, (int, float))
        and not isinstance(sized_margin, bool)
        and math.isfinite(sized_margin)
        and 0.0 <= sized_margin <= MAX_SIZED_MARGIN
    ):
        raise PlanError(
            f"sized_margin: expected metres from 0 to {MAX_SIZED_MARGIN},"
            f" got {excerpt(sized_margin)}"
        )
    compiled = scene if isinstance(scene, CompiledScene) else compile_scene(scene, hand)
    h = compiled.hand
    o = base.object
    try:
        overrides = [_sampling_arg(p, i) for i, p in enumerate(o.primitives)]
        raw = _core.plan_scene(
            compiled.core,
            density=dens,
            conventions=conv,
            overrides=overrides if any(x is not None for x in overrides) else [],
            threads=threads,
            friction_edges=edges,
            quality=quality,
            progress=progress,
            max_candidates=max_candidates,
            sized_preshape=sized_preshape,
            sized_margin=float(sized_margin),
        )
    except PrimgraspError as e:  # the core's own checks (the second layer): name the file too
        raise core_error(base, e) from e
    _warn_preshape_fallbacks(h, raw["candidates"])
    if not raw["candidates"]:
        warnings.warn(
            f"{base.source}: the primitives give no grasp candidates: each rule skips primitives"
            " too large for the hand (is the model in millimetres?) or, for boxes, too wide to"
            " span",
            stacklevel=2,
        )
    # Every setting that decides a number in the results, so that readers (gws, the viewer,
    # the report) recompute the wrench space the planner scored: the core's torque scale is
    # the largest distance from the centre of gravity to a mesh vertex.
    torque_scale = object_max_radius(o.mesh.vertices, o.cog)
    planner = PlannerRecord(
        density=dens,
        conventions=conv,
        friction_edges=edges,
        quality=quality,
        torque_scale=torque_scale,
        sized_preshape=sized_preshape,
        sized_margin=float(sized_margin),
        primgrasp_version=_core.__version__,
    )
    result = from_core(raw, record_scene(base, h, planner=planner))
    if reach:
        from primgrasp.reach import ReachError
        from primgrasp.reach import reach as plan_reach

        try:
            result = plan_reach(result, top=reach_top, time=reach_time, seed=reach_seed)
        except ReachError as e:
            raise SceneError(f"{base.source}: {e}") from e
    return result


def _warn_preshape_fallbacks(hand: Hand, candidates: list[dict[str, Any]]) -> None:
    """Say once per missing preshape that the hand lacks it and which one replaced it."""
    for asked in sorted({c["preshape"] for c in candidates}):
        used = hand.preshape_used(asked)
        if used != asked:
            warnings.warn(
                f"hand {hand.name} has no {asked} preshape; its {used} preshape is used for"
                " those candidates",
                stacklevel=3,
            )


def _conventions(scene: Scene, conventions: str | None) -> str:
    """``conventions``, or the scene's when None, checked against the core's names."""
    conv = scene.conventions if conventions is None else conventions
    if not isinstance(conv, str) or conv not in CONVENTIONS:
        raise PlanError(
            f"conventions: expected one of {', '.join(CONVENTIONS)}, got {excerpt(conv)}"
        )
    return conv


def generate_candidates(
    scene: Scene, *, density: Density | None = None, conventions: str | None = None
) -> list[dict[str, Any]]:
    """The grasp starting positions the rules generate for the scene's primitives (paper
    section 4), without testing them: each a dict with ``primitive``, ``preshape`` and ``start``
    (``position`` m, unit ``approach``, unit ``thumb``). ``conventions`` (``paper`` or
    ``graspit``) defaults to the scene's."""
    prims = scene.object.primitives
    conv = _conventions(scene, conventions)
    try:
        overrides = [_sampling_arg(p, i) for i, p in enumerate(prims)]
        return _core.generate_candidates(
            [primitive_arg(p) for p in prims],
            density=density or scene.density,
            overrides=overrides if any(x is not None for x in overrides) else [],
            conventions=conv,
        )
    except PrimgraspError as e:
        raise core_error(scene, e) from e
