"""``primgrasp hand FILE_OR_NAME``: what primgrasp makes of a hand, and pictures of it.

    primgrasp hand barrett_bh8                          # links, joints, DOFs, preshapes
    primgrasp hand franka_hand.urdf --profile fr3.yaml  # a hand file with its grasp profile
    primgrasp hand franka_hand.urdf                     # ... prints the inferred profile
    primgrasp hand parallel_jaw -o pictures/            # + hand_cylindrical.png, ...

It prints the links (piece counts by shape, materials), the moving joints (type, limits, DOF,
scale and offset), the DOFs with their closing speeds, the preshapes (joint values) and the
grasp profile. A hand file given without ``--profile`` gets an inferred profile, printed as
YAML to save beside the file (``--profile`` then reads it back). With ``-o DIR`` it writes one
PNG per preshape, ``hand_PRESHAPE.png``, drawn by the report's offline renderer
(:mod:`primgrasp.report.raster`) from the view the report uses for grasps (palm on top).

Registered on the main app by ``primgrasp.cli``. Bad input exits with status 2 and one line
naming the file and element.
"""

from __future__ import annotations

import warnings
from collections import Counter
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from primgrasp.cli_options import fail, out_option

#: Size (width, height) in pixels of a preshape picture.
PICTURE_SIZE: tuple[int, int] = (640, 480)


def load(name_or_file: str, profile: Path | None) -> tuple[Any, dict[str, Any] | None, bool]:
    """The hand (:class:`primgrasp.hands.Hand`), its spec for a hand file (None for a built-in
    hand) and whether its profile was inferred. Raises HandError (one line)."""
    from primgrasp.hands import (
        BUILTIN_HANDS,
        Hand,
        HandError,
        compile_spec,
        load_hand,
        load_hand_spec,
    )

    if name_or_file in BUILTIN_HANDS:
        return load_hand(name_or_file, profile), None, False
    path = Path(name_or_file)
    if not path.is_file() and path.suffix.lower() in (".urdf", ".xml", ".mjcf"):
        raise HandError(f"{path}: hand file not found")
    if profile is not None and not profile.is_file():
        raise HandError(f"{profile}: profile file not found")
    if path.suffix.lower() not in (".urdf", ".xml", ".mjcf"):
        return load_hand(name_or_file, profile), None, False  # its one-line HandError
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the inferred profile: printed below
        spec = load_hand_spec(path, profile)
    where = str(path) if profile is None else f"{path} (profile {profile})"
    return (
        Hand(compile_spec(spec, where), str(path), profile=spec.get("profile")),
        spec,
        profile is None,
    )


def _joint_rows(hand: Any, spec: Mapping[str, Any] | None) -> list[dict[str, Any]]:
    if spec is not None:
        return [
            {
                "name": j["name"],
                "type": j.get("type", "?"),
                "lower": j.get("lower"),
                "upper": j.get("upper"),
                "dof": j.get("dof", "-"),
                "scale": j.get("scale", 1.0),
                "offset": j.get("offset", 0.0),
                "parent": j.get("parent", ""),
                "child": j.get("child", ""),
            }
            for j in spec.get("joints", [])
            if j.get("type") != "fixed"
        ]
    from primgrasp.drawing import probe_joints

    probed = probe_joints(hand)
    return [{**probed[j], "name": j} for j in hand.joint_names]


def _value(v: float | None, kind: str) -> str:
    """A joint value with its unit: degrees for revolute joints, millimetres for prismatic."""
    from primgrasp.drawing import joint_value_text

    return "-" if v is None else joint_value_text(v, kind)


def _pieces(pieces: list[Mapping[str, Any]]) -> str:
    c = Counter(str(p.get("type", "?")) for p in pieces)
    return ", ".join(f"{n} {t}" for t, n in sorted(c.items())) or "-"


def tables(hand: Any, spec: Mapping[str, Any] | None) -> list[Table]:
    """The links, joints, DOFs and preshapes of ``hand`` as rich tables."""
    desc = hand.describe()
    links = Table(title=f"Links of {hand.name} ({len(desc['links'])})")
    for col in ("link", "material", "pieces", "shapes"):
        links.add_column(col, justify="right" if col == "pieces" else "left", overflow="fold")
    for link in desc["links"]:
        links.add_row(
            escape(link["name"]),
            escape(str(link["material"])),
            str(len(link["pieces"])),
            _pieces(link["pieces"]),
        )

    rows = _joint_rows(hand, spec)
    kinds = {r["name"]: str(r["type"]) for r in rows}
    joints = Table(
        title=f"Moving joints ({len(rows)})",
        caption=None,
    )
    cols = ["joint", "type", "lower", "upper"]
    if spec is not None:
        cols += ["DOF", "scale", "offset", "parent -> child"]
    for col in cols:
        joints.add_column(
            col, justify="right" if col in ("lower", "upper") else "left", overflow="fold"
        )
    for r in rows:
        kind = str(r["type"])
        cells = [escape(r["name"]), kind, _value(r["lower"], kind), _value(r["upper"], kind)]
        if spec is not None:
            cells += [
                escape(str(r["dof"])),
                f"{r['scale']:g}",
                _value(r["offset"], kind),
                escape(f"{r['parent']} -> {r['child']}"),
            ]
        joints.add_row(*cells)

    dofs = Table(title=f"DOFs ({len(hand.dof_names)})")
    for col in ("DOF", "closing speed", "joints")[: 3 if spec is not None else 2]:
        dofs.add_column(col, justify="right" if col == "closing speed" else "left", overflow="fold")
    driven: dict[str, list[str]] = {}
    for r in rows:
        driven.setdefault(str(r["dof"]), []).append(r["name"])
    for name, speed in hand.core.close_speeds:
        cells = [escape(name), f"{speed:+g}" if speed else "0 (does not close)"]
        if spec is not None:
            cells.append(escape(", ".join(driven.get(name, [])) or "-"))
        dofs.add_row(*cells)

    pre = Table(title=f"Preshapes ({len(hand.preshape_names)})")
    pre.add_column("preshape", overflow="fold")
    pre.add_column("joint values (open)", overflow="fold")
    for p in hand.preshape_names:
        vals = hand.preshape_joints(p)
        pre.add_row(
            p,
            escape(", ".join(f"{k} {_value(v, kinds.get(k, ''))}" for k, v in vals.items())),
        )
    return [links, joints, dofs, pre]


def preshape_pictures(hand: Any, out_dir: Path, size: tuple[int, int] = PICTURE_SIZE) -> list[Path]:
    """One PNG per preshape, ``out_dir/hand_PRESHAPE.png`` (``size`` = width, height px): the
    open hand with its palm frame at the origin, palm on top, seen from the report's grasp
    view. Returns the paths written."""
    from primgrasp import drawing
    from primgrasp.report import raster
    from primgrasp.report.figures import palm_view
    from primgrasp.scene_record import HandRecord

    drawn = drawing.hand_model_of(HandRecord.from_dict(hand.describe()), hand)
    out_dir.mkdir(parents=True, exist_ok=True)
    view, up = palm_view((1.0, 0.0, 0.0, 0.0))
    paths = []
    for p in hand.preshape_names:
        poses = hand.link_poses((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), hand.preshape_joints(p))
        parts = drawing.link_parts(drawn, poses)
        if not parts:
            continue
        pts = np.vstack([x.vertices for x in parts])
        cam = raster.fit_camera(pts, view, up=up, width=size[0], height=size[1])
        path = out_dir / f"hand_{p}.png"
        path.write_bytes(raster.png_bytes(raster.render(parts, cam)))
        paths.append(path)
    return paths


def hand(
    name_or_file: Annotated[
        str,
        typer.Argument(
            metavar="FILE_OR_NAME",
            help="A built-in hand (barrett_bh8, parallel_jaw) or a .urdf, .xml or .mjcf file.",
        ),
    ],
    profile: Annotated[
        Path | None,
        typer.Option("--profile", help="The hand file's grasp profile (YAML)."),
    ] = None,
    out: Annotated[
        Path | None,
        out_option("Write a PNG of the hand at each preshape here."),
    ] = None,
) -> None:
    """Show a hand as primgrasp sees it: links, joints, DOFs, preshapes and grasp profile."""
    from primgrasp.hands import HandError, profile_yaml

    console = Console()  # at call time: it takes the terminal's (or $COLUMNS') width now
    try:
        h, spec, inferred = load(name_or_file, profile)
    except HandError as e:
        raise fail(str(e)) from e
    console.print(
        f"[bold]{escape(h.name)}[/]  ({escape(h.source)}): {len(h.link_names)} links, "
        f"{len(h.joint_names)} moving joints, {len(h.dof_names)} DOFs, "
        f"preshapes {', '.join(h.preshape_names) or '-'}",
        highlight=False,
        soft_wrap=True,
    )
    for t in tables(h, spec):
        console.print(t)
    if spec is None:
        standoff = h.core.standoff
        console.print(
            f"Profile: built into {escape(h.name)}"
            + (f" (standoff {standoff:g} m)" if standoff is not None else ""),
            highlight=False,
        )
    else:
        text = profile_yaml(spec["profile"])
        if inferred:
            console.print(
                f"[yellow]No --profile given: inferred this grasp profile.[/] Save it (e.g. as "
                f"{escape(str(Path(name_or_file).with_suffix('.profile.yaml')))}), check it and "
                "pass it with --profile:",
                highlight=False,
                soft_wrap=True,
            )
        else:
            console.print(f"Profile ({escape(str(profile))}):", highlight=False)
        console.print(Text(text), soft_wrap=True)
    if out is not None:
        try:
            paths = preshape_pictures(h, out)
        except OSError as e:
            raise fail(f"{out}: cannot write the pictures: {e}") from e
        for p in paths:
            console.print(f"wrote {escape(str(p))}", highlight=False, soft_wrap=True)
