"""Hostile input to the quality API: arguments of the wrong kind, wrench sets at extreme
magnitudes and sets too large to compute in bounded time and memory."""

from __future__ import annotations

import time

import numpy as np
import pytest

from primgrasp import quality

P = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
N = -P
C = [0.0, 0.0, 0.0]


@pytest.mark.parametrize("radius", ["0.1", None, True, [0.1]])
def test_max_radius_must_be_a_number(radius: object) -> None:
    with pytest.raises(TypeError, match="max_radius: expected a number"):
        quality.grasp_wrenches(P, N, 0.5, C, radius)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="max_radius: expected a number"):
        quality.epsilon_linf(P, N, 0.5, C, radius)  # type: ignore[arg-type]


@pytest.mark.parametrize("radius", [0.0, -1.0, float("nan"), float("inf")])
def test_max_radius_must_be_finite_and_positive(radius: float) -> None:
    with pytest.raises(ValueError, match="max_radius: must be finite and > 0"):
        quality.grasp_wrenches(P, N, 0.5, C, radius)


def test_soft_finger_must_be_a_number() -> None:
    with pytest.raises(TypeError, match="soft_finger: expected a number"):
        quality.grasp_wrenches(P, N, 0.5, C, 1.0, soft_finger="0.01")  # type: ignore[arg-type]


def _set() -> np.ndarray:
    return np.random.default_rng(4).normal(size=(60, 6))


@pytest.mark.parametrize("k", [1e-45, 1e-20, 3.0, 1e40, 1e50])
def test_volume_scales_as_the_sixth_power(k: float) -> None:
    w = _set()
    v = quality.volume(w)
    assert v > 0
    assert quality.volume(w * k) == pytest.approx(v * k**6, rel=1e-9)


@pytest.mark.parametrize("k", [1e300, 1e-300])
def test_a_volume_beyond_float64_is_an_error_not_inf_or_zero(k: float) -> None:
    w = _set()
    with pytest.raises(ValueError, match="beyond float64's range"):
        quality.volume(w * k)
    mixed = w.copy()
    mixed[:30] *= 1e300
    mixed[30:] *= 1e-300
    with pytest.raises(ValueError, match=r"about 2\^\d+ \(10\^\d+\)"):
        quality.volume(mixed)
    assert quality.epsilon(w * k) == pytest.approx(quality.epsilon(w) * k, rel=1e-9)


def test_an_ordinary_volume_is_unchanged() -> None:
    # the scaling is by a power of two: exact
    cube = np.vstack([np.eye(6), -np.eye(6)])
    assert quality.volume(cube) == pytest.approx(2**6 / 720, rel=1e-12)


def test_too_many_wrenches_are_refused_up_front() -> None:
    big = np.ones((quality.MAX_WRENCHES + 1, 6))
    for f in (quality.epsilon, quality.is_force_closure, quality.weakest_wrench):
        t = time.perf_counter()
        with pytest.raises(ValueError, match="65537 wrenches, more than the 65536"):
            f(big)
        assert time.perf_counter() - t < 1
    with pytest.raises(ValueError, match="more than the 8192 this measure accepts"):
        quality.volume(np.ones((quality.MAX_VOLUME_WRENCHES + 1, 6)))
    with pytest.raises(ValueError, match="more than the 65536"):
        quality.minkowski_epsilon([big[:40000], big[:40000]])
    p = np.tile(P, (200, 1))  # 1200 contacts x 8 edges = 9600 wrenches
    with pytest.raises(ValueError, match="contacts: 9600 wrenches, more than the 8192"):
        quality.grasp_quality(p, -p, 0.5, C, 1.0, measure="volume")
    assert quality.grasp_quality(p, -p, 0.5, C, 1.0) > 0  # (within the epsilon limit)


def test_a_measure_that_is_not_a_name_is_refused() -> None:
    with pytest.raises(ValueError, match="measure: expected one of"):
        quality.grasp_quality(P, N, 0.5, C, 1.0, measure=["volume"])  # type: ignore[arg-type]
