"""Batch inputs: mesh files, folders, glob patterns, text files of paths and scene files,
expanded into one task per object, each with the hash of its content.

An object's content hash (``mesh_hash``) is the SHA-256 of its mesh file or, for a scene
file, of the scene file and the mesh it names; its ``object_id`` is the hash's first 16 hex
digits, so that a dataset's rows join on it and ``--resume`` recognises an object wherever it
has moved. Two inputs of the same content are one object.
"""

from __future__ import annotations

import glob
import hashlib
from dataclasses import dataclass
from pathlib import Path

import yaml

from primgrasp.errors import SceneError

__all__ = ["FOLDER_SUFFIXES", "SCENE_SUFFIXES", "InputError", "ObjectTask", "expand_inputs"]

#: Mesh files a folder is searched for (recursively; any case).
FOLDER_SUFFIXES: tuple[str, ...] = (".obj", ".stl", ".ply", ".off", ".glb")
#: Scene files (a mesh with its primitive model, material, hand...).
SCENE_SUFFIXES: tuple[str, ...] = (".yaml", ".yml")


class InputError(SceneError):
    """An input that names nothing: no such file or folder, or a glob matching nothing."""


@dataclass(frozen=True)
class ObjectTask:
    """One object to plan, as the driver sends it to a worker.

    ``path`` is the input file (absolute), ``mesh_path`` the mesh it is or names (None where a
    scene file cannot be read: the worker records why). ``payload``, when set, holds the files'
    bytes (``{"input": ..., "mesh": ...}``) for workers that cannot read the driver's files
    (a Ray cluster); the worker then plans from copies in a temporary folder.
    """

    index: int
    object_id: str
    kind: str  # "mesh" or "scene"
    path: str
    mesh_path: str | None
    mesh_hash: str
    payload: dict[str, bytes] | None = None

    def with_payload(self) -> ObjectTask:
        """This task carrying its files' bytes."""
        data = {"input": Path(self.path).read_bytes()}
        if self.kind == "scene" and self.mesh_path is not None:
            data["mesh"] = Path(self.mesh_path).read_bytes()
        return ObjectTask(
            self.index, self.object_id, self.kind, self.path, self.mesh_path, self.mesh_hash, data
        )


def _scene_mesh(path: Path) -> Path | None:
    """The mesh file a scene file names (None when it cannot be read or names none)."""
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
        mesh = doc["object"]["mesh"]
    except (OSError, UnicodeDecodeError, yaml.YAMLError, KeyError, TypeError):
        return None
    if not isinstance(mesh, str):
        return None
    return (path.parent / mesh).resolve()


def _hash(path: Path, mesh: Path | None) -> str:
    h = hashlib.sha256()
    for p in (path, mesh) if mesh is not None and mesh != path else (path,):
        try:
            h.update(p.read_bytes())
        except OSError:  # (the worker reports it; the hash still differs per path)
            h.update(f"unreadable:{p}".encode())
        h.update(b"\0")
    return h.hexdigest()


def _is_glob(s: str) -> bool:
    return any(c in s for c in "*?[")


def _files(entry: str, base: Path, where: str, *, listed: bool = False) -> list[Path]:
    """The files one input names, in a stable order."""
    p = (base / entry).expanduser()
    if p.is_dir():
        found = [q for q in p.rglob("*") if q.is_file() and q.suffix.lower() in FOLDER_SUFFIXES]
        return sorted(found)
    if p.is_file():
        if p.suffix.lower() in FOLDER_SUFFIXES + SCENE_SUFFIXES or listed:
            return [p]
        # Anything else is a text file of paths, one per line, relative to it ('#' comments).
        out: list[Path] = []
        try:
            lines = p.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError) as e:
            raise InputError(f"{where}: {p}: not a mesh, scene or text file of paths: {e}") from e
        for i, line in enumerate(lines):
            line = line.strip()
            if line and not line.startswith("#"):
                out += _files(line, p.parent, f"{p}: line {i + 1}", listed=True)
        return out
    if _is_glob(entry):
        matches = sorted(Path(m) for m in glob.glob(str(p), recursive=True))
        files = [q for m in matches for q in _files(str(m), Path.cwd(), where, listed=listed)]
        if not files and not listed:
            raise InputError(f"{where}: {entry}: the pattern matches no file")
        return files
    if listed:  # a line naming a missing file: that object's error, not the batch's
        return [p]
    raise InputError(f"{where}: {entry}: no such file or folder")


def expand_inputs(inputs: list[str | Path] | str | Path) -> list[ObjectTask]:
    """One task per object the inputs name, in the order given (a folder's files sorted).

    Raises InputError for an input given directly that names nothing; a missing file listed
    in a text file of paths becomes an object whose error the batch records.
    """
    if isinstance(inputs, str | Path):
        inputs = [inputs]
    tasks: list[ObjectTask] = []
    seen: set[str] = set()
    for n, entry in enumerate(inputs):
        for f in _files(str(entry), Path.cwd(), f"inputs[{n}]"):
            f = f.resolve()
            scene = f.suffix.lower() in SCENE_SUFFIXES
            mesh = _scene_mesh(f) if scene else f
            digest = _hash(f, mesh)
            if digest in seen:
                continue
            seen.add(digest)
            kind = "scene" if scene else "mesh"
            m = None if mesh is None else str(mesh)
            tasks.append(ObjectTask(len(tasks), digest[:16], kind, str(f), m, digest))
    return tasks
