"""A batch's settings: everything that decides an object's rows, and the key that says whether
a dataset's rows were made with the same (``--resume`` skips an object only then).

Settings are a frozen value, sent as they are to every worker (a process or a Ray task).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from primgrasp._core import __version__
from primgrasp.hands import BUILTIN_HANDS
from primgrasp.quality import MEASURES
from primgrasp.typed import DEFAULT_MAX_CANDIDATES, DENSITIES

__all__ = ["BatchSettings"]

# Fields that do not change a row's content (only where and how it is written): left out of
# the key, so that e.g. a resume with --results added skips what is done.
_NOT_IN_KEY = ("results", "timeout")


@dataclass(frozen=True)
class BatchSettings:
    """How every object of a batch is planned.

    Attributes:
        hand: a built-in hand name or a URDF/MJCF file.
        hand_profile: the grasp profile YAML for a hand file.
        density: candidate sampling, ``coarse``, ``default`` or ``fine``.
        quality: the measure grasps are ranked by (``primgrasp.quality.MEASURES``).
        material: the material of objects given as bare meshes (scene files name their own).
        fit_tolerance, fit_min_size, fit_seed: the automatic fitting's arguments for meshes
            without a primitive model (``primgrasp.fitting.fit_primitives``).
        max_candidates: an object with more candidates is recorded as an error.
        validate: also validate the grasps in physics (``primgrasp.validate``).
        validate_protocol: passed to ``primgrasp.validate`` (None: its default).
        timeout: seconds one object may take (fit and plan; the plan stops between
            candidates, the fit is checked when it returns); None for no limit.
        results: also write each object's full results JSON.
    """

    hand: str = "barrett_bh8"
    hand_profile: str | None = None
    density: str = "default"
    quality: str = "epsilon_l1"
    material: str = "plastic"
    fit_tolerance: float = 0.02
    fit_min_size: float = 0.01
    fit_seed: int = 0
    max_candidates: int = DEFAULT_MAX_CANDIDATES
    validate: bool = False
    validate_protocol: str | None = None
    timeout: float | None = 600.0
    results: bool = False

    def __post_init__(self) -> None:
        if self.density not in DENSITIES:
            raise ValueError(
                f"density: expected one of {', '.join(DENSITIES)}, got {self.density!r}"
            )
        if self.quality not in MEASURES:
            raise ValueError(
                f"quality: expected one of {', '.join(MEASURES)}, got {self.quality!r}"
            )
        if self.timeout is not None and not self.timeout > 0:
            raise ValueError(f"timeout: must be > 0 seconds (or None), got {self.timeout!r}")
        if self.hand not in BUILTIN_HANDS and not Path(self.hand).is_file():
            raise ValueError(
                f"hand: expected one of {', '.join(BUILTIN_HANDS)} or a URDF/MJCF file, got"
                f" {self.hand!r}"
            )

    def to_dict(self) -> dict[str, Any]:
        """Every setting, as the manifest records it."""
        return dataclasses.asdict(self)

    def key(self) -> str:
        """A hash of what decides the rows: the settings (bar ``results`` and ``timeout``),
        the contents of a hand file and its profile, and the primgrasp version."""
        d = {k: v for k, v in self.to_dict().items() if k not in _NOT_IN_KEY}
        for k in ("hand", "hand_profile"):
            p = d[k]
            if p is not None and p not in BUILTIN_HANDS:
                d[k] = hashlib.sha256(Path(p).read_bytes()).hexdigest()
        d["primgrasp_version"] = __version__
        text = json.dumps(d, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]
