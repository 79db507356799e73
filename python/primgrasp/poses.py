"""Rotations and poses: the one home of the quaternion conversions.

A pose is a position (3,) in metres and a unit quaternion (w, x, y, z); its rotation matrix is
(3, 3), its homogeneous transform (4, 4). The core checks and normalises quaternions
(``primgrasp._core.unit_quaternion``, ``QUATERNION_NORM_TOL``); these functions only convert.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["matrix_to_wxyz", "pose_matrix", "quat_to_matrix", "transform"]


def quat_to_matrix(wxyz: ArrayLike) -> np.ndarray:
    """(3, 3) rotation matrix of a quaternion (w, x, y, z) (normalised first)."""
    w, x, y, z = np.asarray(wxyz, dtype=float) / np.linalg.norm(np.asarray(wxyz, dtype=float))
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_wxyz(rot: np.ndarray) -> list[float]:
    """Quaternion (w, x, y, z), w >= 0, of a (3, 3) rotation matrix (Shepperd's method)."""
    m = np.asarray(rot, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    qa = np.asarray(q)
    qa = qa / np.linalg.norm(qa)
    if qa[0] < 0:
        qa = -qa
    return [float(v) for v in qa]


def pose_matrix(position: ArrayLike, wxyz: ArrayLike) -> np.ndarray:
    """(4, 4) homogeneous transform of a pose: ``position`` (3,) m, rotation ``wxyz``."""
    t = np.eye(4)
    t[:3, :3] = quat_to_matrix(wxyz)
    t[:3, 3] = np.asarray(position, dtype=np.float64).reshape(3)
    return t


def transform(vertices: ArrayLike, position: ArrayLike, wxyz: ArrayLike) -> np.ndarray:
    """Vertices (n, 3) of a frame placed at ``position`` (3,) m with rotation ``wxyz``."""
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    return v @ quat_to_matrix(wxyz).T + np.asarray(position, dtype=np.float64).reshape(3)
