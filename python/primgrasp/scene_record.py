"""The scene as a results file records it: typed, frozen records whose JSON form is the results
schema's ``scene`` section (README.md, "Results files").

::

    SceneRecord
      source          the scene file (or example:NAME) the plan read
      object          ObjectRecord: name, mesh, scale, material, mass (kg), cog (3,) m,
                      cog_source, primitives (Primitive), max_radius (m), source
      hand            HandRecord: Hand.describe() (name, source, params, links (LinkRecord),
                      joints, joint_types, joint_frames, dofs, preshapes, profile) and the
                      scene's link materials
      friction        the scene's extra friction pairs (material, material, coefficient)
      workcell        WorkcellRecord: object_pose (Pose, world), obstacles (ObstacleRecord),
                      arm (ArmRecord or None)
      quality         the measure the grasps are ranked by (as planner.quality)
      planner         PlannerRecord: every setting that decides a number in the results

``to_dict`` gives a record's JSON form exactly as results files are written: the keys in the
schema's order, every value as recorded (a file's integers stay integers). ``from_dict`` reads
it back and checks every field a reader uses, with errors that name the file and the field
(``results.json: scene.object.cog: expected a list of 3 finite numbers, got [1, 2]``). A field
that a file does not record (older files have no planner or workcell, and may name the hand
only) is None and is not written back; keys this version does not know are kept, in ``extra``,
and written back after the known ones. Units: metres, kilograms; quaternions (w, x, y, z).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from primgrasp.excerpt import clip, excerpt
from primgrasp.primitive import Primitive, Sampling
from primgrasp.quality import MEASURES
from primgrasp.record_check import Record, RecordCheck, checker
from primgrasp.typed import CONVENTIONS, MAX_FRICTION_EDGES, MIN_FRICTION_EDGES, PRIMITIVE_TYPES

__all__ = [
    "ArmRecord",
    "HandRecord",
    "LinkRecord",
    "ObjectRecord",
    "ObstacleRecord",
    "PlannerRecord",
    "Pose",
    "SceneRecord",
    "WorkcellRecord",
]

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

#: The measure of files written before the plan recorded one.
DEFAULT_MEASURE = "epsilon_l1"


@dataclass(frozen=True)
class Pose:
    """A pose: ``position`` (3,) m and unit quaternion ``wxyz``; JSON ``{position, wxyz}``."""

    position: Vec3 = (0.0, 0.0, 0.0)
    wxyz: Quat = (1.0, 0.0, 0.0, 0.0)

    def to_dict(self) -> dict[str, Any]:
        return {"position": list(self.position), "wxyz": list(self.wxyz)}

    @classmethod
    def from_dict(cls, d: Any, *, check: RecordCheck | None = None, where: str = "pose") -> Pose:
        """Both keys required, the quaternion of unit norm (``record_check.UNIT_TOL``)."""
        ck = checker(check)
        ck.pose(d, where)
        return cls(tuple(d["position"]), tuple(d["wxyz"]))  # type: ignore[arg-type]


def _primitive(ck: RecordCheck, d: Any, where: str) -> Primitive:
    """A primitive in its scene-file form (:meth:`Primitive.to_dict`): ``type``, its dimensions
    (box ``size`` (3,); sphere ``radius``; cylinder and cone ``radius``, ``height``; m > 0),
    ``pose`` (identity when absent) and ``sampling`` (the four counts, and a box's
    ``box_planes``)."""
    m = ck.mapping(d, where)
    kind = ck.one_of(ck.field(m, "type", where), PRIMITIVE_TYPES, f"{where}.type")
    dims_keys = {"box": ("size",), "sphere": ("radius",)}.get(kind, ("radius", "height"))
    for k in m:
        if k not in ("type", *dims_keys, "pose", "sampling"):
            raise ck.fail(
                f"{where}.{clip(str(k))}",
                f"unknown key: a {kind} records type, {', '.join(dims_keys)}, pose and sampling",
            )
    if kind == "box":
        size = ck.field(m, "size", where)
        ck.vector(size, 3, f"{where}.size")
        for i, x in enumerate(size):
            ck.number(x, f"{where}.size[{i}]", low=0.0, above=True)
        dims = tuple(size)
    else:
        for k in dims_keys:
            ck.number(ck.field(m, k, where), f"{where}.{k}", low=0.0, above=True)
        dims = tuple(m[k] for k in dims_keys)
    pose = (
        Pose()
        if m.get("pose") is None
        else Pose.from_dict(m["pose"], check=ck, where=f"{where}.pose")
    )
    sampling = None
    if m.get("sampling") is not None:
        w = f"{where}.sampling"
        s = ck.mapping(m["sampling"], w)
        counts = [
            ck.count(ck.field(s, k, w), f"{w}.{k}")
            for k in ("planes", "divisions", "rotations", "flips")
        ]
        box = s.get("box_planes")
        if box is not None:
            if not isinstance(box, list) or len(box) != 3:
                raise ck.fail(f"{w}.box_planes", f"expected a list of 3 counts, got {excerpt(box)}")
            box = tuple(ck.count(b, f"{w}.box_planes[{i}]") for i, b in enumerate(box))
        sampling = Sampling(*counts, box_planes=box)
    return Primitive(kind, dims, pose.position, pose.wxyz, sampling)


@dataclass(frozen=True)
class ObjectRecord(Record):
    """The object as planned: ``name``; ``mesh``, ``example:NAME`` or the mesh file's path
    (absolute, or relative to the results file's folder or the working directory), scaled by
    ``scale``; ``material`` (the friction table's name); ``mass`` (kg); ``cog`` (3,) m, the
    centre of gravity in the object frame, and ``cog_source`` (``given``, ``volume`` or
    ``surface``); ``primitives``, the primitive model; ``max_radius`` (m) and ``source``, which
    this version does not write but reads where a file records them. None: not recorded."""

    name: str | None = None
    mesh: str | None = None
    scale: float | None = None
    material: str | None = None
    mass: float | None = None
    cog: Vec3 | None = None
    cog_source: str | None = None
    primitives: tuple[Primitive, ...] | None = None
    max_radius: float | None = None
    source: str | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "scene.object"
    ) -> ObjectRecord:
        ck = checker(check)
        o = ck.mapping(d, where)
        for key in ("name", "mesh", "material", "source", "cog_source"):
            if o.get(key) is not None:
                ck.text(o[key], f"{where}.{key}")
        for key in ("scale", "max_radius"):
            if o.get(key) is not None:
                ck.number(o[key], f"{where}.{key}", low=0.0, above=True)
        if o.get("mass") is not None:
            ck.number(o["mass"], f"{where}.mass", low=0.0)
        if o.get("cog") is not None:
            ck.vector(o["cog"], 3, f"{where}.cog")
        prims = None
        if o.get("primitives") is not None:
            w = f"{where}.primitives"
            prims = tuple(
                _primitive(ck, p, f"{w}[{i}]") for i, p in enumerate(ck.seq(o["primitives"], w))
            )
        cog = o.get("cog")
        return cls(
            name=o.get("name"),
            mesh=o.get("mesh"),
            scale=o.get("scale"),
            material=o.get("material"),
            mass=o.get("mass"),
            cog=None if cog is None else tuple(cog),  # type: ignore[arg-type]
            cog_source=o.get("cog_source"),
            primitives=prims,
            max_radius=o.get("max_radius"),
            source=o.get("source"),
            extra=cls.unknown_keys(o),
        )


@dataclass(frozen=True)
class LinkRecord(Record):
    """A hand link: its ``name``, ``material`` and collision ``pieces`` in the link frame, each
    in the hand-spec form (docs/hand-spec.md: box, sphere, capsule, cylinder or convex, with
    its ``pose``)."""

    name: str
    material: str | None = None
    pieces: tuple[Mapping[str, Any], ...] = field(default=(), repr=False)
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "link"
    ) -> LinkRecord:
        ck = checker(check)
        m = ck.mapping(d, where)
        name = ck.text(ck.field(m, "name", where), f"{where}.name")
        if m.get("material") is not None:
            ck.text(m["material"], f"{where}.material")
        pieces = ck.seq(m.get("pieces", []), f"{where}.pieces")
        for i, p in enumerate(pieces):
            ck.mapping(p, f"{where}.pieces[{i}]")
        return cls(name, m.get("material"), tuple(pieces), cls.unknown_keys(m))


@dataclass(frozen=True)
class HandRecord(Record):
    """The hand the plan used, as :meth:`primgrasp.hands.Hand.describe` records it: ``name``;
    ``source`` (``builtin:NAME`` or the hand file); the built-in's ``params``; ``links``; the
    ``joints``' names and ``joint_types`` (name -> ``revolute`` or ``prismatic``, moving joints
    only); ``joint_frames`` (each joint's origin, motion, limits and coupling, in the core's
    joint-table form: what the validation scene is built from); ``dofs``; ``preshapes``; a hand
    file's grasp ``profile``; and ``materials`` (link or ``*`` -> material) as the scene set
    them. Older files record the name only (None elsewhere)."""

    name: str | None = None
    source: str | None = None
    params: Mapping[str, Any] | None = None
    links: tuple[LinkRecord, ...] | None = field(default=None, repr=False)
    joints: tuple[str, ...] | None = None
    joint_types: Mapping[str, str] | None = None
    joint_frames: tuple[Mapping[str, Any], ...] | None = field(default=None, repr=False)
    dofs: tuple[str, ...] | None = None
    preshapes: tuple[str, ...] | None = None
    profile: Mapping[str, Any] | None = field(default=None, repr=False)
    materials: Mapping[str, str] | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "scene.hand"
    ) -> HandRecord:
        """A hand record; a string (the oldest files: a built-in hand's name) is read as
        ``{name: ...}``."""
        ck = checker(check)
        if isinstance(d, str):
            return cls(name=d)
        m = ck.mapping(d, where)
        for key in ("name", "source"):
            if m.get(key) is not None:
                ck.text(m[key], f"{where}.{key}")
        for key in ("params", "profile"):
            if m.get(key) is not None:
                ck.mapping(m[key], f"{where}.{key}")
        names = {
            k: None if m.get(k) is None else ck.texts(m[k], f"{where}.{k}")
            for k in ("joints", "dofs", "preshapes")
        }
        table: dict[str, Mapping[str, str] | None] = {}
        for key in ("joint_types", "materials"):
            t = m.get(key)
            if t is not None:
                for k, v in ck.mapping(t, f"{where}.{key}").items():
                    ck.text(v, f"{where}.{key}.{clip(str(k))}")
            table[key] = t
        links = None
        if m.get("links") is not None:
            w = f"{where}.links"
            links = tuple(
                LinkRecord.from_dict(k, check=ck, where=f"{w}[{i}]")
                for i, k in enumerate(ck.seq(m["links"], w))
            )
        frames = None
        if m.get("joint_frames") is not None:
            w = f"{where}.joint_frames"
            frames = tuple(
                ck.mapping(f, f"{w}[{i}]") for i, f in enumerate(ck.seq(m["joint_frames"], w))
            )
        return cls(
            name=m.get("name"),
            source=m.get("source"),
            params=m.get("params"),
            links=links,
            joints=names["joints"],
            joint_types=table["joint_types"],
            joint_frames=frames,
            dofs=names["dofs"],
            preshapes=names["preshapes"],
            profile=m.get("profile"),
            materials=table["materials"],
            extra=cls.unknown_keys(m),
        )


@dataclass(frozen=True)
class ObstacleRecord(Record):
    """A workcell obstacle (or the table, ``kind`` ``table``), enough to redraw and re-check
    it without its file: ``name``, ``kind``, ``material``, world ``pose``, and its mesh in its
    own frame: ``vertices`` (n, 3) m and triangle ``faces`` (m, 3) (vertex indices)."""

    name: str
    kind: str
    material: str
    pose: Pose
    vertices: tuple[Vec3, ...] = field(repr=False)
    faces: tuple[tuple[int, int, int], ...] = field(repr=False)
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "obstacle"
    ) -> ObstacleRecord:
        ck = checker(check)
        m = ck.mapping(d, where)
        name, kind, material = (
            ck.text(ck.field(m, k, where), f"{where}.{k}") for k in ("name", "kind", "material")
        )
        pose = Pose.from_dict(ck.field(m, "pose", where), check=ck, where=f"{where}.pose")
        vertices = ck.seq(ck.field(m, "vertices", where), f"{where}.vertices")
        for i, v in enumerate(vertices):
            ck.vector(v, 3, f"{where}.vertices[{i}]")
        faces = ck.seq(ck.field(m, "faces", where), f"{where}.faces")
        for i, f in enumerate(faces):
            w = f"{where}.faces[{i}]"
            if not isinstance(f, list) or len(f) != 3:
                raise ck.fail(w, f"expected a list of 3 vertex indices, got {excerpt(f)}")
            for j in f:
                if ck.count(j, w) >= len(vertices):
                    raise ck.fail(w, f"expected vertex indices 0..{len(vertices) - 1}, got {j}")
        return cls(
            name,
            kind,
            material,
            pose,
            tuple(tuple(v) for v in vertices),  # type: ignore[misc]
            tuple(tuple(f) for f in faces),  # type: ignore[misc]
            cls.unknown_keys(m),
        )


@dataclass(frozen=True)
class ArmRecord(Record):
    """The arm carrying the hand: its model ``name`` (a built-in arm, or a URDF arm's robot
    name), its ``base`` pose in the world, ``home`` (rad, one value per joint; None: the
    model's home), and for an arm from a URDF file its ``urdf`` path, ``flange`` link and
    ``spec`` (the chain as the core's arm spec, enough to rebuild the arm without the file;
    :func:`primgrasp.arms.arm_model`)."""

    NULLABLE: ClassVar[tuple[str, ...]] = ("home",)  # (null: the model's home)

    name: str
    base: Pose = Pose()
    home: tuple[float, ...] | None = None
    urdf: str | None = None
    flange: str | None = None
    spec: Mapping[str, Any] | None = field(default=None, repr=False)
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "scene.workcell.arm"
    ) -> ArmRecord:
        ck = checker(check)
        m = ck.mapping(d, where)
        name = ck.text(ck.field(m, "name", where), f"{where}.name")
        base = (
            Pose()
            if m.get("base") is None
            else Pose.from_dict(m["base"], check=ck, where=f"{where}.base")
        )
        home = m.get("home")
        if home is not None:
            for i, x in enumerate(ck.seq(home, f"{where}.home")):
                ck.number(x, f"{where}.home[{i}]")
            home = tuple(home)
        for key in ("urdf", "flange"):
            if m.get(key) is not None:
                ck.text(m[key], f"{where}.{key}")
        if m.get("spec") is not None:
            ck.mapping(m["spec"], f"{where}.spec")
        return cls(
            name, base, home, m.get("urdf"), m.get("flange"), m.get("spec"), cls.unknown_keys(m)
        )


@dataclass(frozen=True)
class WorkcellRecord(Record):
    """The world around the object (paper section 6): the object's world pose
    (``object_pose``), the ``obstacles`` (the table among them) and the ``arm`` (None: a
    free-floating hand). Grasp poses are in the object frame; these are in the world."""

    NULLABLE: ClassVar[tuple[str, ...]] = ("arm",)  # (null: a free-floating hand)

    object_pose: Pose = Pose()
    obstacles: tuple[ObstacleRecord, ...] = ()
    arm: ArmRecord | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "scene.workcell"
    ) -> WorkcellRecord:
        """Absent keys are the isolated setting's: the identity pose, no obstacle, no arm."""
        ck = checker(check)
        m = ck.mapping(d, where)
        pose = m.get("object_pose")
        w = f"{where}.obstacles"
        obstacles = tuple(
            ObstacleRecord.from_dict(o, check=ck, where=f"{w}[{i}]")
            for i, o in enumerate(ck.seq(m.get("obstacles", []), w))
        )
        arm = m.get("arm")
        return cls(
            Pose()
            if pose is None
            else Pose.from_dict(pose, check=ck, where=f"{where}.object_pose"),
            obstacles,
            None if arm is None else ArmRecord.from_dict(arm, check=ck, where=f"{where}.arm"),
            cls.unknown_keys(m),
        )


@dataclass(frozen=True)
class PlannerRecord(Record):
    """Every planner setting that decides a number in the results, so that readers (gws, the
    viewer, the report) recompute the wrench space the planner scored: ``density``,
    ``conventions`` (``paper`` or ``graspit``), ``friction_edges`` (edges of each contact's
    friction pyramid), ``quality`` (the measure, ``primgrasp.quality.MEASURES``),
    ``torque_scale`` (m: the largest distance from the centre of gravity to a mesh vertex),
    ``sized_preshape`` and ``sized_margin`` (m; docs/sized-preshapes.md) and the
    ``primgrasp_version``. None: not recorded (files written before it was)."""

    density: str | None = None
    conventions: str | None = None
    friction_edges: int | None = None
    quality: str | None = None
    torque_scale: float | None = None
    sized_preshape: str | None = None
    sized_margin: float | None = None
    primgrasp_version: str | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "scene.planner"
    ) -> PlannerRecord:
        ck = checker(check)
        m = ck.mapping(d, where)
        e = m.get("friction_edges")
        if e is not None:
            ok = isinstance(e, int) and not isinstance(e, bool)
            if not (ok and MIN_FRICTION_EDGES <= e <= MAX_FRICTION_EDGES):
                raise ck.fail(
                    f"{where}.friction_edges",
                    f"expected an integer {MIN_FRICTION_EDGES} to {MAX_FRICTION_EDGES},"
                    f" got {excerpt(e)}",
                )
        if m.get("conventions") is not None:
            ck.one_of(m["conventions"], CONVENTIONS, f"{where}.conventions")
        if m.get("quality") is not None:
            ck.one_of(m["quality"], MEASURES, f"{where}.quality")
        for key in ("density", "sized_preshape", "primgrasp_version"):
            if m.get(key) is not None:
                ck.text(m[key], f"{where}.{key}")
        if m.get("torque_scale") is not None:
            ck.number(m["torque_scale"], f"{where}.torque_scale", low=0.0, above=True)
        if m.get("sized_margin") is not None:
            ck.number(m["sized_margin"], f"{where}.sized_margin", low=0.0)
        return cls(**{k: m.get(k) for k in cls.schema_keys()}, extra=cls.unknown_keys(m))


@dataclass(frozen=True)
class SceneRecord(Record):
    """What a results file records of the scene a plan read (the module docs give the tree):
    ``source``, ``object``, ``hand``, ``friction`` (extra pairs (material, material,
    coefficient)), ``workcell``, ``quality`` (the measure) and ``planner``. None: not recorded
    (``object`` is always there, empty when a file has none)."""

    source: str | None = None
    object: ObjectRecord = ObjectRecord()
    hand: HandRecord | None = None
    friction: tuple[tuple[str, str, float], ...] | None = None
    workcell: WorkcellRecord | None = None
    quality: str | None = None
    planner: PlannerRecord | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def arm(self) -> ArmRecord | None:
        """The workcell's arm; None without a workcell or an arm."""
        return None if self.workcell is None else self.workcell.arm

    @property
    def measure(self) -> str:
        """The quality measure the grasps are ranked by: the planner's, else the scene's
        ``quality``, else (files written before either was recorded) ``epsilon_l1``."""
        p = self.planner
        if p is not None and p.quality is not None:
            return p.quality
        return self.quality if self.quality is not None else DEFAULT_MEASURE

    @classmethod
    def from_dict(
        cls, d: Any, *, check: RecordCheck | None = None, where: str = "scene"
    ) -> SceneRecord:
        """Read and check a ``scene`` section; raises ResultsError naming the field."""
        ck = checker(check)
        m = ck.mapping(d, where)
        if m.get("source") is not None:
            ck.text(m["source"], f"{where}.source")
        obj = ObjectRecord.from_dict(m.get("object", {}), check=ck, where=f"{where}.object")
        planner = m.get("planner")
        if "planner" in m:
            planner = PlannerRecord.from_dict(planner, check=ck, where=f"{where}.planner")
        if m.get("quality") is not None:
            ck.one_of(m["quality"], MEASURES, f"{where}.quality")
        hand = m.get("hand")
        if hand is not None:
            hand = HandRecord.from_dict(hand, check=ck, where=f"{where}.hand")
        friction = m.get("friction")
        if friction is not None:
            w = f"{where}.friction"
            for i, f in enumerate(ck.seq(friction, w)):
                if not isinstance(f, list) or len(f) != 3:
                    raise ck.fail(
                        f"{w}[{i}]",
                        f"expected [material, material, friction coefficient], got {excerpt(f)}",
                    )
                ck.text(f[0], f"{w}[{i}][0]")
                ck.text(f[1], f"{w}[{i}][1]")
                ck.number(f[2], f"{w}[{i}][2]", low=0.0)
            friction = tuple(tuple(f) for f in friction)
        cell = m.get("workcell")
        if cell is not None:
            cell = WorkcellRecord.from_dict(cell, check=ck, where=f"{where}.workcell")
        return cls(
            source=m.get("source"),
            object=obj,
            hand=hand,
            friction=friction,
            workcell=cell,
            quality=m.get("quality"),
            planner=planner,
            extra=cls.unknown_keys(m),
        )
