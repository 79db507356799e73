"""Checks of mesh files that trimesh would read in silence, wrongly: run before trimesh loads them.

trimesh drops an OBJ face that uses a vertex of ``nan``, ``inf`` or ``1e999``, reads a face
index 0 (OBJ counts from 1) as some other vertex, fails on a truncated file with a numpy error
that says nothing about the file, and allocates whatever a PLY header claims (2e9 faces). These
checks find such files first and say what is wrong, with the line (OBJ) or the element (PLY).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from primgrasp.errors import SceneError

__all__ = ["MeshFileError", "check_mesh_file", "check_obj", "check_ply"]


class MeshFileError(SceneError):
    """A mesh file whose content is broken; the message says where (no file name)."""


def check_mesh_file(path: Path) -> None:
    """Raise MeshFileError when an OBJ or PLY file is broken (other formats are left to
    trimesh)."""
    suffix = path.suffix.lower()
    if suffix == ".obj":
        check_obj(path.read_bytes())
    elif suffix == ".ply":
        check_ply(path.read_bytes())


def _index(ref: str, lineno: int, seen: int, total: int) -> None:
    head = ref.split("/", 1)[0]
    try:
        k = int(head)
    except ValueError:
        raise MeshFileError(f"line {lineno}: face vertex {ref!r} is not an index") from None
    if k == 0:
        raise MeshFileError(f"line {lineno}: face vertex index 0 (OBJ indices start at 1)")
    if k > total:
        raise MeshFileError(
            f"line {lineno}: face vertex index {k}, but the file has {total} vertices"
        )
    if k < 0 and -k > seen:
        raise MeshFileError(
            f"line {lineno}: relative face vertex index {k}, but only {seen} vertices precede it"
        )


def check_obj(data: bytes) -> None:
    """Check the ``v`` and ``f`` lines of an OBJ file: every vertex has three finite
    coordinates, every face at least three vertex indices, each within the file's vertices."""
    text = data.decode("utf-8", errors="replace")
    # (a backslash at the end of a line continues it; indented lines count as any other)
    lines = [ln.lstrip() for ln in re.sub(r"\\\r?\n", " ", text).splitlines()]
    total = sum(1 for ln in lines if ln.startswith(("v ", "v\t")))
    seen = 0
    for lineno, line in enumerate(lines, 1):
        if line.startswith(("v ", "v\t")):
            parts = line.split()
            if len(parts) < 4:
                raise MeshFileError(
                    f"line {lineno}: a vertex needs 3 coordinates, got {len(parts) - 1}"
                    " (is the file truncated?)"
                )
            for c in parts[1:4]:
                try:
                    x = float(c)
                except ValueError:
                    raise MeshFileError(
                        f"line {lineno}: vertex coordinate {c[:30]!r} is not a number"
                    ) from None
                if not math.isfinite(x):
                    raise MeshFileError(
                        f"line {lineno}: vertex coordinate {c[:30]!r} is not a finite number"
                    )
            seen += 1
        elif line.startswith(("f ", "f\t")):
            refs = line.split()[1:]
            if len(refs) < 3:
                raise MeshFileError(
                    f"line {lineno}: a face needs at least 3 vertices, got {len(refs)}"
                    " (is the file truncated?)"
                )
            for ref in refs:
                _index(ref, lineno, seen, total)


_PLY_SIZES = {
    "char": 1,
    "uchar": 1,
    "int8": 1,
    "uint8": 1,
    "short": 2,
    "ushort": 2,
    "int16": 2,
    "uint16": 2,
    "int": 4,
    "uint": 4,
    "int32": 4,
    "uint32": 4,
    "float": 4,
    "float32": 4,
    "double": 8,
    "float64": 8,
}


def check_ply(data: bytes) -> None:
    """Check that the element counts of a PLY header fit the file: each element takes at least
    its fixed-size properties' bytes (binary) or two characters per property (ASCII), so a
    header claiming more elements than the file can hold is refused before anything is
    allocated."""
    end = re.search(rb"end_header\r?\n", data[: 1 << 20])
    if not data.startswith(b"ply") or end is None:
        return  # not a PLY header trimesh reads: its own error says so
    header = data[: end.start()].decode("ascii", errors="replace").splitlines()
    body = len(data) - end.end()
    formats = {" ".join(ln.split()[:2]) for ln in header if ln.startswith("format")}
    binary = bool(formats & {"format binary_little_endian", "format binary_big_endian"})
    elements: list[tuple[str, int, int]] = []  # name, count, least bytes per element
    for ln in header:
        parts = ln.split()
        if not parts:
            continue
        if parts[0] == "element":
            if len(parts) != 3 or not re.fullmatch(r"\d{1,19}", parts[2]):
                raise MeshFileError(f"PLY header: bad element line {ln[:60]!r}")
            elements.append((parts[1], int(parts[2]), 0))
        elif parts[0] == "property" and elements:
            name, count, least = elements[-1]
            # a list takes at least its count; a scalar its size
            kind = parts[2] if parts[1:2] == ["list"] and len(parts) > 2 else "".join(parts[1:2])
            size = _PLY_SIZES.get(kind, 1) if binary else 2
            elements[-1] = (name, count, least + size)
    need = 0
    for name, count, least in elements:
        need += count * max(least, 1)
        if need > body:
            raise MeshFileError(
                f"PLY header: {count} {name} elements need at least {need} bytes, but the"
                f" file has {body} after the header (a wrong count, or a truncated file)"
            )
