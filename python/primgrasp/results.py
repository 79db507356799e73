"""Plan results and their versioned JSON schema (README.md, "Results files").

Every name here is part of the schema that other tools and the viewer read; keep them stable
and bump ``SCHEMA_VERSION`` on any incompatible change. Units: metres, radians; quaternions are
(w, x, y, z); contact normals point into the object; poses are in the object frame.
"""

from __future__ import annotations

import gc
import glob
import json
import os
import re
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from primgrasp.errors import ResultsError
from primgrasp.excerpt import clip, excerpt
from primgrasp.reach_record import ReachRecord, ReachSummaryRecord
from primgrasp.record_check import UNIT_TOL, RecordCheck
from primgrasp.scene_record import SceneRecord
from primgrasp.typed import OUTCOMES
from primgrasp.validation_record import ValidationRecord, VerdictRecord

__all__ = [
    "SCHEMA_VERSION",
    "TMP_SUFFIX",
    "TOP_LEVEL_KEYS",
    "UNIT_TOL",
    "CandidateResult",
    "Contact",
    "Grasp",
    "PlanResult",
    "PlanSummary",
    "ResultsError",
    "from_core",
    "from_dict",
    "load_results",
    "remove_stale_temporaries",
    "write_json_atomic",
]

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class Contact:
    """A contact: ``point`` (3,) m on the body surface, unit ``normal`` (3,) into the body, the
    hand ``link`` touching, the ``body`` touched and the static ``friction`` coefficient."""

    link: str
    body: str
    point: tuple[float, float, float]
    normal: tuple[float, float, float]
    friction: float


@dataclass(frozen=True)
class Grasp:
    """A tested grasp: palm pose (``position`` m, ``wxyz``), joint values (name -> rad),
    contacts, Ferrari-Canny ``quality`` (0 without force closure), and the pose of every hand
    link (name -> (position, wxyz)) so a viewer never re-runs the planner."""

    candidate: int
    quality: float
    position: tuple[float, float, float]
    wxyz: tuple[float, float, float, float]
    joints: dict[str, float]
    contacts: tuple[Contact, ...]
    outcome: str
    backoff_steps: int
    link_poses: dict[str, tuple[tuple[float, ...], tuple[float, ...]]]
    arm_joints: tuple[float, ...] | None = None
    validation: VerdictRecord | None = None
    """The physics check's verdict (``primgrasp.validate``;
    :class:`primgrasp.validation_record.VerdictRecord`): ``held``, ``reason``, ``margin``,
    ``squeeze`` and each push's ``displacement`` (m) and ``rotation`` (rad); None when not
    validated."""
    reach: ReachRecord | None = None
    """The reach planner's record (``primgrasp.reach``;
    :class:`primgrasp.reach_record.ReachRecord`): ``found``, ``verdict`` (``found`` or
    ``no_path``), ``planner``, ``seed``, ``path`` (k, dof) rad, ``times`` (k,) s,
    ``velocities`` (k, dof) rad/s, ``phases``, ``length`` rad, ``duration`` s and
    ``planning_time`` s; None when not planned."""
    preshape_aperture: float | None = None
    """The aperture (m) of the size-aware preshape the grasp started from
    (docs/sized-preshapes.md); None for the preshape's open state."""

    def to_dict(self) -> dict[str, Any]:
        """The schema form of this grasp."""
        extra = {} if self.validation is None else {"validation": self.validation.to_dict()}
        if self.reach is not None:
            extra["reach"] = self.reach.to_dict()
        if self.preshape_aperture is not None:
            extra["preshape_aperture"] = self.preshape_aperture
        return {
            "candidate": self.candidate,
            "quality": self.quality,
            "outcome": self.outcome,
            "backoff_steps": self.backoff_steps,
            "pose": {"position": list(self.position), "wxyz": list(self.wxyz)},
            "joints": dict(self.joints),
            "contacts": [
                {
                    "link": c.link,
                    "body": c.body,
                    "point": list(c.point),
                    "normal": list(c.normal),
                    "friction": c.friction,
                }
                for c in self.contacts
            ],
            "link_poses": {
                k: {"position": list(p), "wxyz": list(q)} for k, (p, q) in self.link_poses.items()
            },
            "arm_joints": None if self.arm_joints is None else list(self.arm_joints),
            **extra,
        }


@dataclass(frozen=True)
class CandidateResult:
    """One generated candidate (paper section 4) and what testing it gave."""

    index: int
    primitive: int
    preshape: str
    start_position: tuple[float, float, float]
    approach: tuple[float, float, float]
    thumb: tuple[float, float, float]
    outcome: str
    backoff_steps: int
    grasp: Grasp | None
    preshape_aperture: float | None = None
    """The aperture (m) of the size-aware preshape it started from (docs/sized-preshapes.md),
    None for the preshape's open state."""

    def to_dict(self) -> dict[str, Any]:
        """The schema form of this candidate."""
        return {
            "index": self.index,
            "primitive": self.primitive,
            "preshape": self.preshape,
            "start": {
                "position": list(self.start_position),
                "approach": list(self.approach),
                "thumb": list(self.thumb),
            },
            "outcome": self.outcome,
            "backoff_steps": self.backoff_steps,
            "preshape_aperture": self.preshape_aperture,
            "grasp": None if self.grasp is None else self.grasp.to_dict(),
        }


@dataclass(frozen=True)
class PlanSummary:
    """Counts like the paper's Table 1: ``tested``, ``force_closure``, wall ``seconds`` of
    generation and testing, the count per outcome, whether size-aware preshapes were tried
    (``sized_tried``, docs/sized-preshapes.md) and ``sized_rescued``: the force-closure grasps
    found from one after the open hand failed."""

    tested: int
    force_closure: int
    seconds: float
    outcomes: dict[str, int]
    sized_rescued: int = 0
    sized_tried: bool = False

    @property
    def seconds_per_force_closure(self) -> float | None:
        """Wall time per force-closure grasp found (s), None when none was found."""
        return self.seconds / self.force_closure if self.force_closure else None


@dataclass(frozen=True)
class PlanResult:
    """The result of a plan: ranked force-closure ``grasps`` (best first), every candidate with
    its outcome, the summary, and the ``scene`` as planned (object, primitives, hand, workcell,
    planner settings: :class:`primgrasp.scene_record.SceneRecord`)."""

    grasps: tuple[Grasp, ...]
    candidates: tuple[CandidateResult, ...]
    summary: PlanSummary
    scene: SceneRecord
    validation: ValidationRecord | None = None
    """The physics check of the grasps (``primgrasp.validate``;
    :class:`primgrasp.validation_record.ValidationRecord`): ``protocol`` (every parameter),
    ``validated``, ``held``, ``pass_rate``, ``seconds``, ``rank_by``; None when not
    validated."""
    reach: ReachSummaryRecord | None = None
    """The reach planner's summary (``primgrasp.reach``;
    :class:`primgrasp.reach_record.ReachSummaryRecord`): ``settings``, ``tried``, ``found``,
    ``no_path``, ``median_planning_time`` s, ``median_length`` rad, ``seconds``; None when not
    planned."""
    extra: Mapping[str, Any] = field(default_factory=dict)
    """Top-level keys of a results file that are not the schema's (a batch's ``batch``:
    ``object_id``, ``settings_key``), kept as read and written back after the others."""

    def to_dict(self) -> dict[str, Any]:
        """The whole result in the versioned JSON schema."""
        s = self.summary
        v = self.validation
        passed = (
            {}
            if v is None
            else {"validated": v.validated, "held": v.held, "pass_rate": v.pass_rate}
        )
        return {
            "schema_version": SCHEMA_VERSION,
            "summary": {
                "tested": s.tested,
                "force_closure": s.force_closure,
                "seconds": s.seconds,
                "seconds_per_force_closure": s.seconds_per_force_closure,
                "outcomes": dict(s.outcomes),
                "sized_tried": s.sized_tried,
                "sized_rescued": s.sized_rescued,
                **passed,
            },
            "scene": self.scene.to_dict(),
            **({} if v is None else {"validation": v.to_dict()}),
            **({} if self.reach is None else {"reach": self.reach.to_dict()}),
            "grasps": [g.to_dict() for g in self.grasps],
            "candidates": [c.to_dict() for c in self.candidates],
            **self.extra,
        }

    def save(self, path: str | Path) -> None:
        """Write the JSON file atomically (a temporary file renamed over the target)."""
        write_json_atomic(path, self.to_dict())


def _t(v: Any) -> tuple[float, ...]:
    return tuple(float(x) for x in v)


def _grasp_from(
    d: dict[str, Any], index: int, outcome: str, backoff: int, aperture: float | None = None
) -> Grasp:
    return Grasp(
        candidate=index,
        quality=float(d["quality"]),
        position=_t(d["pose"]["position"]),  # type: ignore[arg-type]
        wxyz=_t(d["pose"]["wxyz"]),  # type: ignore[arg-type]
        joints={k: float(v) for k, v in d["joints"].items()},
        contacts=tuple(
            Contact(c["link"], c["body"], _t(c["point"]), _t(c["normal"]), float(c["friction"]))  # type: ignore[arg-type]
            for c in d["contacts"]
        ),
        outcome=outcome,
        backoff_steps=backoff,
        link_poses={
            k: (_t(v["position"]), _t(v["wxyz"])) for k, v in d.get("link_poses", {}).items()
        },
        arm_joints=None if d.get("arm_joints") is None else _t(d["arm_joints"]),
        preshape_aperture=aperture,
    )


def _candidate_from(c: dict[str, Any], i: int) -> CandidateResult:
    g = c.get("grasp")
    backoff = int(c["backoff_steps"])
    aperture = c.get("preshape_aperture")
    aperture = None if aperture is None else float(aperture)
    return CandidateResult(
        index=i,
        primitive=int(c["primitive"]),
        preshape=c["preshape"],
        start_position=_t(c["start"]["position"]),  # type: ignore[arg-type]
        approach=_t(c["start"]["approach"]),  # type: ignore[arg-type]
        thumb=_t(c["start"]["thumb"]),  # type: ignore[arg-type]
        outcome=c["outcome"],
        backoff_steps=backoff,
        grasp=None if g is None else _grasp_from(g, i, c["outcome"], backoff, aperture),
        preshape_aperture=aperture,
    )


def from_core(raw: dict[str, Any], scene: SceneRecord) -> PlanResult:
    """Build a PlanResult from the dict the compiled core returns and the scene's record."""
    cands = [_candidate_from(c, i) for i, c in enumerate(raw["candidates"])]
    grasps = tuple(cands[i].grasp for i in raw["ranking"] if cands[i].grasp is not None)
    s = raw["summary"]
    summary = PlanSummary(
        int(s["tested"]),
        int(s["force_closure"]),
        float(s["seconds"]),
        dict(s["outcomes"]),
        int(s.get("sized_rescued", 0)),
        bool(s.get("sized_tried", False)),
    )
    return PlanResult(grasps, tuple(cands), summary, scene)


class _Check(RecordCheck):
    """Field-precise validation of a results document: every error is one line naming the file
    and the field (``results.json: grasps[0].contacts[1].point: expected 3 finite numbers``)."""

    def outcome(self, v: Any, where: str) -> str:
        return self.one_of(v, OUTCOMES, where)

    def grasp(
        self, d: Any, where: str, index: int, outcome: str, backoff: int, *, ranked: bool = True
    ) -> Grasp:
        """A grasp; a ``ranked`` one (of the top-level list) must be force closure."""
        g = self.mapping(d, where)
        quality = self.number(self.field(g, "quality", where), f"{where}.quality", low=0.0)
        if ranked and quality <= 0:
            raise self.fail(
                f"{where}.quality",
                f"expected > 0 (a grasp is listed only with force closure), got {quality:g}",
            )
        pos, q = self.pose(self.field(g, "pose", where), f"{where}.pose")
        joints = self.mapping(self.field(g, "joints", where), f"{where}.joints")
        contacts = self.seq(self.field(g, "contacts", where), f"{where}.contacts")
        if ranked and not contacts:
            raise self.fail(f"{where}.contacts", "expected at least one contact, got none")
        cs = []
        for i, c in enumerate(contacts):
            w = f"{where}.contacts[{i}]"
            c = self.mapping(c, w)
            cs.append(
                Contact(
                    self.text(self.field(c, "link", w), f"{w}.link"),
                    self.text(c.get("body", "object"), f"{w}.body"),
                    self.vector(self.field(c, "point", w), 3, f"{w}.point"),  # type: ignore[arg-type]
                    self.unit(self.field(c, "normal", w), 3, f"{w}.normal"),  # type: ignore[arg-type]
                    self.number(self.field(c, "friction", w), f"{w}.friction", low=0.0),
                )
            )
        poses = self.mapping(g.get("link_poses", {}), f"{where}.link_poses")
        arm = g.get("arm_joints")
        verdict = g.get("validation")
        if verdict is not None:
            verdict = VerdictRecord.from_dict(verdict, check=self, where=f"{where}.validation")
        reach = g.get("reach")
        if reach is not None:
            reach = ReachRecord.from_dict(reach, check=self, where=f"{where}.reach")
        return Grasp(
            candidate=index,
            quality=quality,
            position=pos,  # type: ignore[arg-type]
            wxyz=q,  # type: ignore[arg-type]
            joints={k: self.number(v, f"{where}.joints.{clip(k)}") for k, v in joints.items()},
            contacts=tuple(cs),
            outcome=outcome,
            backoff_steps=backoff,
            link_poses={k: self.pose(v, f"{where}.link_poses.{clip(k)}") for k, v in poses.items()},
            arm_joints=None
            if arm is None
            else tuple(
                self.number(x, f"{where}.arm_joints[{i}]")
                for i, x in enumerate(self.seq(arm, f"{where}.arm_joints"))
            ),
            validation=verdict,
            reach=reach,
            preshape_aperture=self.aperture(g, where),
        )

    def aperture(self, m: dict[str, Any], where: str) -> float | None:
        """An optional ``preshape_aperture``: None, or metres > 0."""
        v = m.get("preshape_aperture")
        if v is None:
            return None
        return self.number(v, f"{where}.preshape_aperture", low=0.0, above=True)

    def candidate(self, d: Any, where: str) -> CandidateResult:
        c = self.mapping(d, where)
        index = self.count(self.field(c, "index", where), f"{where}.index")
        start = self.mapping(self.field(c, "start", where), f"{where}.start")
        outcome = self.outcome(self.field(c, "outcome", where), f"{where}.outcome")
        backoff = self.count(self.field(c, "backoff_steps", where), f"{where}.backoff_steps")
        g = c.get("grasp")
        return CandidateResult(
            index=index,
            primitive=self.count(self.field(c, "primitive", where), f"{where}.primitive"),
            preshape=self.text(self.field(c, "preshape", where), f"{where}.preshape"),
            start_position=self.vector(  # type: ignore[arg-type]
                self.field(start, "position", f"{where}.start"), 3, f"{where}.start.position"
            ),
            approach=self.unit(  # type: ignore[arg-type]
                self.field(start, "approach", f"{where}.start"), 3, f"{where}.start.approach"
            ),
            thumb=self.unit(  # type: ignore[arg-type]
                self.field(start, "thumb", f"{where}.start"), 3, f"{where}.start.thumb"
            ),
            outcome=outcome,
            backoff_steps=backoff,
            grasp=None
            if g is None
            else self.grasp(g, f"{where}.grasp", index, outcome, backoff, ranked=False),
            preshape_aperture=self.aperture(c, where),
        )


def from_dict(doc: Any, *, source: str = "<dict>") -> PlanResult:
    """Parse and validate a results document written by ``PlanResult.to_dict``.

    Every value a reader uses is checked: counts are integers >= 0, numbers finite, points 3
    numbers, normals, directions and quaternions of unit norm (within ``UNIT_TOL``), outcomes
    known, each listed grasp force closure (quality > 0, at least one contact) and the grasps
    best first. Raises ResultsError naming ``source`` and the field."""
    ck = _Check(source)
    top = ck.mapping(doc, "the top level")
    version = ck.field(top, "schema_version", "")
    if type(version) is not int or version != SCHEMA_VERSION:
        raise ck.fail("schema_version", f"expected {SCHEMA_VERSION}, got {excerpt(version)}")
    cands = [
        ck.candidate(c, f"candidates[{i}]")
        for i, c in enumerate(ck.seq(ck.field(top, "candidates", ""), "candidates"))
    ]
    grasps: list[Grasp] = []
    validation = top.get("validation")
    if validation is not None:
        validation = ValidationRecord.from_dict(validation, check=ck)
    by_held = validation is not None and validation.by_held
    for i, g in enumerate(ck.seq(ck.field(top, "grasps", ""), "grasps")):
        where = f"grasps[{i}]"
        gm = ck.mapping(g, where)
        index = ck.count(ck.field(gm, "candidate", where), f"{where}.candidate")
        if index >= len(cands):
            raise ck.fail(f"{where}.candidate", f"expected 0..{len(cands) - 1}, got {index}")
        outcome = ck.outcome(ck.field(gm, "outcome", where), f"{where}.outcome")
        backoff = ck.count(ck.field(gm, "backoff_steps", where), f"{where}.backoff_steps")
        grasp = ck.grasp(gm, where, index, outcome, backoff)
        if by_held and grasps and _held(grasp) != _held(grasps[-1]):
            if _held(grasp):
                raise ck.fail(
                    f"{where}.validation.held",
                    "a held grasp after one that did not hold: validation.rank_by is held",
                )
        elif grasps and grasp.quality > grasps[-1].quality:
            raise ck.fail(
                f"{where}.quality",
                f"{grasp.quality:g} is above grasps[{i - 1}]'s {grasps[-1].quality:g}: the"
                " grasps must be listed best first",
            )
        grasps.append(grasp)
    s = ck.mapping(ck.field(top, "summary", ""), "summary")
    outcomes = ck.mapping(ck.field(s, "outcomes", "summary"), "summary.outcomes")
    summary = PlanSummary(
        ck.count(ck.field(s, "tested", "summary"), "summary.tested"),
        ck.count(ck.field(s, "force_closure", "summary"), "summary.force_closure"),
        ck.number(ck.field(s, "seconds", "summary"), "summary.seconds", low=0.0),
        {
            ck.outcome(k, "summary.outcomes"): ck.count(v, f"summary.outcomes.{k}")
            for k, v in outcomes.items()
        },
        ck.count(s.get("sized_rescued", 0), "summary.sized_rescued"),
        ck.flag(s.get("sized_tried", False), "summary.sized_tried"),
    )
    scene = SceneRecord.from_dict(top.get("scene", {}), check=ck)
    reach = top.get("reach")
    if reach is not None:
        reach = ReachSummaryRecord.from_dict(reach, check=ck)
    extra = {k: v for k, v in top.items() if k not in TOP_LEVEL_KEYS}
    return PlanResult(tuple(grasps), tuple(cands), summary, scene, validation, reach, extra)


#: The schema's top-level keys (any other is kept in ``PlanResult.extra``).
TOP_LEVEL_KEYS = (
    "schema_version",
    "summary",
    "scene",
    "validation",
    "reach",
    "grasps",
    "candidates",
)


def _held(g: Grasp) -> bool:
    return g.validation is not None and g.validation.held


def load_results(path: str | Path) -> PlanResult:
    """Read and validate a results JSON file (see :func:`from_dict`); raises ResultsError with
    one line naming the file (and the field) for anything that is not a valid results file."""
    p = Path(path)
    collecting = gc.isenabled()
    gc.disable()  # (millions of new objects and no cycles: much faster)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError as e:
        raise ResultsError(f"{p}: results file not found") from e
    except IsADirectoryError as e:
        raise ResultsError(f"{p}: is a directory, not a results file") from e
    except UnicodeDecodeError as e:
        raise ResultsError(f"{p}: not a results file (JSON text): {e.reason}") from e
    except OSError as e:
        raise ResultsError(f"{p}: cannot read: {e.strerror}") from e
    except json.JSONDecodeError as e:
        raise ResultsError(
            f"{p}: line {e.lineno}, column {e.colno}: not valid JSON: {e.msg}"
        ) from e
    except RecursionError as e:
        raise ResultsError(f"{p}: not a results file: nested too deeply") from e
    except ValueError as e:  # an integer of more digits than Python converts
        raise ResultsError(f"{p}: not valid JSON: {clip(str(e), 120)}") from e
    finally:
        if collecting:
            gc.enable()
    return from_dict(doc, source=str(p))


def _umask() -> int:
    """The process's umask, read without changing it where the system tells (Linux)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: The suffix of a results file's temporary file while it is written; its name is
#: ``.NAME.PID.RANDOM.primgrasp-tmp`` beside ``NAME``, so that a write killed half-way (SIGKILL,
#: power loss) leaves a file the next write to ``NAME`` recognises and removes.
TMP_SUFFIX = ".primgrasp-tmp"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return pid > 0  # (another user's process, or not a pid at all)
    return True


def remove_stale_temporaries(path: str | Path) -> list[Path]:
    """Remove the temporary files that writes to ``path`` by processes no longer running left
    behind; returns the removed paths."""
    p = Path(path)
    removed = []
    ours = re.compile(rf"\.{re.escape(p.name)}\.(\d+)\.[a-z0-9_]+{re.escape(TMP_SUFFIX)}")
    for q in p.parent.glob(f".{glob.escape(p.name)}.*{TMP_SUFFIX}"):
        m = ours.fullmatch(q.name)
        if m is None or int(m.group(1)) == os.getpid() or _alive(int(m.group(1))):
            continue
        try:
            q.unlink()
        except OSError:
            continue
        removed.append(q)
    return removed


def write_json_atomic(path: str | Path, doc: Any) -> None:
    """Write ``doc`` as JSON to ``path`` via a temporary file in the same folder and a rename, so
    a reader never sees a half-written file; first removes what earlier writes killed half-way
    left behind (see ``TMP_SUFFIX``)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(p)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.{os.getpid()}.", suffix=TMP_SUFFIX, dir=p.parent)
    try:
        # mkstemp makes the file private (0600); give it the mode a plain open() would.
        os.chmod(tmp, 0o666 & ~_umask())
        with os.fdopen(fd, "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
