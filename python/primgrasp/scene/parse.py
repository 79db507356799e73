"""The scene document (the YAML schema, README.md "Scene files") validated into a Scene: the
object, its primitives and their sampling, the hand, the friction pairs, the planner's settings
and the workcell, each error naming the source and the field (:class:`Reader`)."""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from primgrasp import _core
from primgrasp.errors import SceneError
from primgrasp.excerpt import clip, excerpt
from primgrasp.hands import BUILTIN_HANDS, Hand, HandError, load_hand
from primgrasp.primitive import Primitive, Sampling
from primgrasp.scene.mesh import load_mesh, mass_properties
from primgrasp.scene.reader import Reader
from primgrasp.scene.types import GraspObject, Scene
from primgrasp.typed import (
    CONVENTIONS,
    DEFAULT_FRICTION_EDGES,
    DENSITIES,
    MATERIALS,
    MAX_COORDINATE,
    MAX_FRICTION_EDGES,
    MIN_FRICTION_EDGES,
    MIN_SIZE,
    PRIMITIVE_TYPES,
)
from primgrasp.workcell import Workcell, parse_workcell, warn_overlaps

SCENE_SCHEMA_VERSION = 1
HAND_KEYS: tuple[str, ...] = (
    "name",
    "builtin",
    "params",
    "urdf",
    "mjcf",
    "profile",
    "material",
    "materials",
)
"""The keys of a scene file's ``hand:`` section."""


# A mesh smaller than this (m) across is warned about: the Barrett hand's fingers are wider.
SMALL_OBJECT: float = 0.005


def _read_sampling(r: Reader, value: Any, where: str, ptype: str) -> Sampling:
    """A primitive's ``sampling:`` (the paper's four parameters), checked by the core's rules."""
    m = r.mapping(value, where)
    r.unknown_keys(m, ("planes", "divisions", "rotations", "flips", "box_planes"), where)
    base = Sampling()
    planes = r.integer(m.get("planes", base.planes), f"{where}.planes")
    divisions = r.integer(m.get("divisions", base.divisions), f"{where}.divisions")
    rotations = r.integer(m.get("rotations", base.rotations), f"{where}.rotations")
    flips = r.integer(m.get("flips", base.flips), f"{where}.flips")
    box_planes = None
    if "box_planes" in m:
        raw = m["box_planes"]
        if not isinstance(raw, Sequence) or isinstance(raw, str) or len(raw) != 3:
            raise r.fail(f"{where}.box_planes", f"expected 3 odd integers, got {excerpt(raw)}")
        bp = tuple(r.integer(v, f"{where}.box_planes[{i}]") for i, v in enumerate(raw))
        box_planes = (bp[0], bp[1], bp[2])
    # The paper's rules are the core's (SamplingParams::validate): the first one broken.
    broken = _core.sampling_rule_error(ptype, planes, divisions, rotations, flips, box_planes)
    if broken is not None:
        raise r.fail(f"{where}.{broken[0]}", broken[1])
    return Sampling(planes, divisions, rotations, flips, box_planes)


def _read_primitive(r: Reader, value: Any, where: str) -> Primitive:
    """One entry of ``object.primitives``: its type, dimensions, pose and sampling."""
    m = r.mapping(value, where)
    ptype = m.get("type")
    if ptype not in PRIMITIVE_TYPES:
        raise r.fail(
            f"{where}.type",
            f"expected one of {', '.join(PRIMITIVE_TYPES)}, got {excerpt(ptype)}",
        )
    dims_fields = {"box": ("size",), "sphere": ("radius",)}.get(ptype, ("radius", "height"))
    r.unknown_keys(m, ("type", *dims_fields, "pose", "sampling"), where)
    for f in dims_fields:
        if f not in m:
            raise r.fail(f"{where}.{f}", f"required for a {ptype}")
    if ptype == "box":
        dims = r.vector(m["size"], 3, f"{where}.size", positive=True)
    else:
        dims = tuple(r.number(m[f], f"{where}.{f}", positive=True) for f in dims_fields)
    for f, d in zip(("size",) * 3 if ptype == "box" else dims_fields, dims, strict=True):
        if not MIN_SIZE <= d <= MAX_COORDINATE:
            raise r.fail(
                f"{where}.{f}",
                f"expected {MIN_SIZE:g} m (the planner's 0.1 mm resolution) to"
                f" {MAX_COORDINATE:g} m, got {d:g} (are the units metres?)",
            )
    pos, q = r.pose(m.get("pose"), f"{where}.pose")
    sampling = (
        _read_sampling(r, m["sampling"], f"{where}.sampling", ptype) if "sampling" in m else None
    )
    return Primitive(ptype, dims, pos, q, sampling)  # type: ignore[arg-type]


def scene_from_dict(doc: Any, *, source: str = "<dict>", base_dir: Path | None = None) -> Scene:
    """Validate a parsed scene document (the YAML schema) and build the Scene."""
    r = Reader(source)
    top = r.mapping(doc, "scene")
    r.unknown_keys(
        top,
        ("schema_version", "object", "hand", "friction", "planner", "obstacles", "table", "arm"),
        "",
    )
    version = top.get("schema_version", SCENE_SCHEMA_VERSION)
    if type(version) is not int or version != SCENE_SCHEMA_VERSION:  # (true == 1 in Python)
        raise r.fail("schema_version", f"expected {SCENE_SCHEMA_VERSION}, got {excerpt(version)}")
    if "object" not in top:
        raise r.fail("object", "required")
    o = r.mapping(top["object"], "object")
    r.unknown_keys(
        o,
        (
            "name",
            "mesh",
            "example",
            "scale",
            "material",
            "mass",
            "density",
            "cog",
            "primitives",
            "pose",
        ),
        "object",
    )
    base = base_dir or Path.cwd()
    example = None
    scale = 1.0
    if ("mesh" in o) == ("example" in o):
        raise r.fail(
            "object", "give exactly one of 'mesh' (a file) or 'example' (a built-in object)"
        )
    if "example" in o:
        from primgrasp.examples import OBJECT_EXAMPLES, example_object

        if not isinstance(o["example"], str) or o["example"] not in OBJECT_EXAMPLES:
            raise r.fail(
                "object.example",
                f"expected one of {', '.join(OBJECT_EXAMPLES)}, got {excerpt(o['example'])}",
            )
        for key in ("scale", "density"):
            if key in o:
                raise r.fail(f"object.{key}", "applies to object.mesh only, not to an example")
        example = example_object(o["example"])
        mesh = example.mesh.copy()
        mesh_source = f"example:{o['example']}"
    else:
        scale = r.number(o.get("scale", 1.0), "object.scale", positive=True)
        if not isinstance(o["mesh"], str):
            raise r.fail("object.mesh", f"expected a file path, got {excerpt(o['mesh'])}")
        mesh_path = (base / o["mesh"]).resolve()
        mesh = load_mesh(
            mesh_path, scale=scale, source=f"{source}: object.mesh", scale_field="object.scale"
        )
        mesh_source = str(mesh_path)
    name = o.get("name", example.name if example else Path(str(o.get("mesh", "object"))).stem)
    if not isinstance(name, str):
        raise r.fail("object.name", f"expected a string, got {excerpt(name)}")
    material = o.get("material", example.material if example else None)
    if not isinstance(material, str) or not material:
        raise r.fail(
            "object.material",
            f"expected a material name such as glass or plastic, got {excerpt(material)}",
        )
    if "primitives" in o:
        raw = o["primitives"]
        if not isinstance(raw, Sequence) or isinstance(raw, str):
            raise r.fail("object.primitives", "expected a list of primitives")
        prims = tuple(_read_primitive(r, p, f"object.primitives[{i}]") for i, p in enumerate(raw))
    elif example is not None:
        prims = tuple(
            _read_primitive(r, p, f"example.primitives[{i}]")
            for i, p in enumerate(example.primitives)
        )
    else:
        raise r.fail(
            "object.primitives",
            "required: the primitive model (a list of box, sphere, cylinder, cone)",
        )
    if not prims:
        raise r.fail("object.primitives", "needs at least one primitive")
    cog = r.vector(o["cog"], 3, "object.cog") if "cog" in o else None
    cog_v, cog_source = mass_properties(mesh, cog)
    if "mass" in o:
        mass = r.number(o["mass"], "object.mass", positive=True)
    elif example is not None:
        mass = example.mass
    else:
        dens = r.number(o.get("density", 1000.0), "object.density", positive=True)
        if not (mesh.is_watertight and mesh.volume > 0):
            raise r.fail(
                "object.mass",
                "required: the mesh is not watertight, so its volume (and mass) is unknown",
            )
        mass = float(mesh.volume * dens)
    _warn_if_implausible(source, mesh, prims, cog_v)
    obj = GraspObject(name, mesh, prims, material, mass, cog_v, cog_source, mesh_source, scale)

    h = r.mapping(_or_default(top, "hand", {}), "hand")
    hand, mats = _read_hand(r, h, base)
    pairs: list[tuple[str, str, float]] = []
    raw_f = _or_default(top, "friction", [])
    if not isinstance(raw_f, Sequence) or isinstance(raw_f, str):
        raise r.fail("friction", "expected a list of [material, material, mu]")
    first_at: dict[frozenset[str], int] = {}  # each pair, unordered: where it was first given
    for i, item in enumerate(raw_f):
        if not isinstance(item, Sequence) or isinstance(item, str) or len(item) != 3:
            raise r.fail(
                f"friction[{i}]", f"expected [material, material, mu], got {excerpt(item)}"
            )
        a, b, mu = item
        if not isinstance(a, str) or not isinstance(b, str):
            raise r.fail(
                f"friction[{i}]",
                f"material names must be strings, got {excerpt(a, 40)}, {excerpt(b, 40)}",
            )
        mu_v = r.number(mu, f"friction[{i}][2]")
        if mu_v < 0:
            raise r.fail(f"friction[{i}][2]", f"must be >= 0, got {mu_v:g}")
        key = frozenset((a, b))
        if key in first_at:
            raise r.fail(
                f"friction[{i}]",
                f"the pair ({clip(a)}, {clip(b)}) is already in friction[{first_at[key]}]",
            )
        first_at[key] = i
        pairs.append((a, b, mu_v))

    p = r.mapping(_or_default(top, "planner", {}), "planner")
    r.unknown_keys(p, ("density", "conventions", "friction_edges"), "planner")
    density = p.get("density", "default")
    if density not in DENSITIES:
        raise r.fail(
            "planner.density", f"expected one of {', '.join(DENSITIES)}, got {excerpt(density)}"
        )
    conventions = p.get("conventions", CONVENTIONS[0])
    if not isinstance(conventions, str) or conventions not in CONVENTIONS:
        raise r.fail(
            "planner.conventions",
            f"expected one of {', '.join(CONVENTIONS)}, got {excerpt(conventions)}",
        )
    edges = r.integer(p.get("friction_edges", DEFAULT_FRICTION_EDGES), "planner.friction_edges")
    if not MIN_FRICTION_EDGES <= edges <= MAX_FRICTION_EDGES:
        raise r.fail(
            "planner.friction_edges",
            f"expected {MIN_FRICTION_EDGES} to {MAX_FRICTION_EDGES}, got {edges}",
        )
    workcell = parse_workcell(r, dict(top), dict(o), base)
    _check_materials(r, material, mats, pairs, workcell)
    warn_overlaps(source, mesh, workcell)
    return Scene(obj, hand, mats, tuple(pairs), density, edges, source, workcell, conventions)


def _read_hand(r: Reader, h: Mapping[str, Any], base: Path) -> tuple[Hand, dict[str, str]]:
    """The ``hand:`` section: ``{builtin: NAME, params: {...}}`` (or ``name: NAME``), ``{urdf:
    PATH, profile: PATH}`` or ``{mjcf: PATH, profile: PATH}`` (paths relative to the scene
    file), and ``material`` / ``materials`` (link name -> material)."""
    r.unknown_keys(h, HAND_KEYS, "hand")
    given = [k for k in ("name", "builtin", "urdf", "mjcf") if k in h]
    if len(given) > 1:
        raise r.fail("hand", f"give one of name, builtin, urdf or mjcf, got {', '.join(given)}")
    key = given[0] if given else "builtin"
    value = h.get(key, "barrett_bh8")
    if not isinstance(value, str) or not value:
        raise r.fail(f"hand.{key}", f"expected a name or a path, got {excerpt(value)}")
    params = r.mapping(h.get("params", {}) or {}, "hand.params")
    if key in ("name", "builtin"):
        if "profile" in h:
            raise r.fail("hand.profile", "a built-in hand carries its own profile")
        if value not in BUILTIN_HANDS:
            raise r.fail(
                f"hand.{key}",
                f"no built-in hand {excerpt(value)}; expected one of {', '.join(BUILTIN_HANDS)}"
                " (a hand file goes in hand.urdf or hand.mjcf)",
            )
        try:
            hand = load_hand(value, **dict(params))
        except HandError as e:
            raise r.fail(f"hand.{key}", str(e)) from None
    else:
        if params:
            raise r.fail("hand.params", "parameters are for built-in hands")
        path = Path(value) if Path(value).is_absolute() else base / value
        profile = h.get("profile")
        if profile is not None and not isinstance(profile, str):
            raise r.fail("hand.profile", f"expected a path, got {excerpt(profile)}")
        prof = (
            None
            if profile is None
            else (Path(profile) if Path(profile).is_absolute() else base / profile)
        )
        if key == "urdf" and path.suffix.lower() != ".urdf":
            raise r.fail("hand.urdf", f"expected a .urdf file, got {value!r}")
        if key == "mjcf" and path.suffix.lower() not in (".xml", ".mjcf"):
            raise r.fail("hand.mjcf", f"expected an .xml or .mjcf file, got {value!r}")
        try:
            hand = load_hand(path, prof)
        except HandError as e:
            raise SceneError(f"{r.source}: hand.{key}: {e}") from None
    mats: dict[str, str] = {}
    if "material" in h:
        if not isinstance(h["material"], str):
            raise r.fail("hand.material", f"expected a material name, got {excerpt(h['material'])}")
        mats["*"] = h["material"]
    for link, m in r.mapping(_or_default(h, "materials", {}), "hand.materials").items():
        if link not in hand.link_names:
            raise r.fail(
                f"hand.materials.{link}",
                f"unknown link; expected one of {', '.join(hand.link_names)}",
            )
        if not isinstance(m, str):
            raise r.fail(f"hand.materials.{link}", f"expected a material name, got {excerpt(m)}")
        mats[link] = m
    return hand, mats


def _or_default(m: Mapping[str, Any], key: str, default: Any) -> Any:
    """``m[key]``, or ``default`` when it is absent or empty (``hand:`` with nothing after it);
    a value of the wrong kind (``hand: []``) is returned, for the caller's check to refuse."""
    value = m.get(key)
    return default if value is None else value


def _warn_if_implausible(
    source: str, mesh: trimesh.Trimesh, prims: Sequence[Primitive], cog: Sequence[float]
) -> None:
    """Warnings (not errors: such scenes can be meant) for the usual slips: a mesh in
    millimetres, primitives or a centre of gravity away from the mesh."""
    lo, hi = mesh.bounds
    size = float((hi - lo).max())
    if size < SMALL_OBJECT:
        warnings.warn(
            f"{source}: object.mesh: the mesh is {size:.3g} m across, smaller than the hand can"
            f" grasp ({SMALL_OBJECT:g} m); most candidates will start in collision or find no"
            " contact: is object.scale right?",
            stacklevel=3,
        )
    if size > 2.0:
        warnings.warn(
            f"{source}: object.mesh: the mesh is {size:.3g} m across; if it is in millimetres,"
            " set object.scale: 0.001",
            stacklevel=3,
        )
    margin = 0.5 * (hi - lo) + 1e-3
    for i, p in enumerate(prims):
        if np.any(np.asarray(p.position) < lo - margin) or np.any(
            np.asarray(p.position) > hi + margin
        ):
            centre = [round(x, 4) for x in p.position]
            box = f"{lo.round(4).tolist()} .. {hi.round(4).tolist()}"
            warnings.warn(
                f"{source}: object.primitives[{i}]: its centre {centre} m lies far outside the"
                f" mesh's bounds {box}",
                stacklevel=3,
            )
    if np.any(np.asarray(cog) < lo - 1e-6) or np.any(np.asarray(cog) > hi + 1e-6):
        warnings.warn(
            f"{source}: object.cog: {tuple(cog)} m lies outside the mesh's bounds", stacklevel=3
        )


def _check_materials(
    r: Reader,
    material: str,
    hand: Mapping[str, str],
    pairs: Sequence[tuple[str, str, float]],
    workcell: Workcell,
) -> None:
    """Every material a body names is built in or named by a friction pair, and every material a
    pair names is built in or used by a body: a misspelt name fails here, with its field, rather
    than as a missing friction coefficient when the plan starts (or not at all)."""
    used = [("object.material", material)]
    used += [("hand.material" if k == "*" else f"hand.materials.{k}", m) for k, m in hand.items()]
    used += [
        ("table.material" if ob.kind == "table" else f"obstacles[{i}].material", ob.material)
        for i, ob in enumerate(workcell.obstacles)
    ]
    in_pairs = {m for a, b, _ in pairs for m in (a, b)}
    for where, m in used:
        if m not in MATERIALS and m not in in_pairs:
            raise r.fail(
                where,
                f"unknown material {excerpt(m)}: expected one of {', '.join(MATERIALS)}, or a"
                " material given friction coefficients under 'friction'",
            )
    by_bodies = {m for _, m in used}
    for i, (a, b, _) in enumerate(pairs):
        for m in (a, b):
            if m not in MATERIALS and m not in by_bodies:
                raise r.fail(
                    f"friction[{i}]",
                    f"material {excerpt(m)} is neither built in ({', '.join(MATERIALS)}) nor used"
                    " by the object, the hand or an obstacle",
                )


def example_scene(name: str) -> Scene:
    """The scene of a built-in example: an isolated object (``mug``, ``phone``, ``flask``,
    ``airplane``, ``block``) or the same object in the paper's workcell (``mug-workcell``, ...,
    ``block-workcell``)."""
    from primgrasp.examples import OBJECT_EXAMPLES, example_object
    from primgrasp.examples.workcells import WORKCELL_EXAMPLES, workcell_doc

    if name in WORKCELL_EXAMPLES:
        bounds = example_object(name.removesuffix("-workcell")).mesh.bounds
        return scene_from_dict(workcell_doc(name, bounds), source=f"example:{name}")
    if name not in OBJECT_EXAMPLES:
        names = ", ".join((*OBJECT_EXAMPLES, *WORKCELL_EXAMPLES))
        raise SceneError(f"example: expected one of {names}, got {excerpt(name)}")
    return scene_from_dict({"object": {"example": name}}, source=f"example:{name}")
