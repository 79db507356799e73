"""Long quality calls stop on Ctrl-C: a SIGINT sent to this process while epsilon or volume
works on a large wrench set raises KeyboardInterrupt within a second (the core checks a cancel
flag; the binding wakes every few ms with the GIL to look for signals, as ``_core.plan`` does)."""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Callable

import numpy as np
import pytest

from primgrasp import quality

pytestmark = pytest.mark.skipif(
    sys.platform == "win32" or threading.current_thread() is not threading.main_thread(),
    reason="needs SIGINT delivered to the main thread",
)


def _sphere(n: int, seed: int = 0) -> np.ndarray:
    """`n` points on the unit sphere of R^6: every one a hull vertex, the slowest input."""
    w = np.random.default_rng(seed).standard_normal((n, 6))
    return w / np.linalg.norm(w, axis=1, keepdims=True)


def _interrupted_after(call: Callable[[], object], delay: float = 0.3) -> float:
    """Seconds from the SIGINT (sent after `delay`) to the KeyboardInterrupt out of `call`."""
    sent: list[float] = []

    def fire() -> None:
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(delay, fire)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
        return time.monotonic() - sent[0]
    finally:
        timer.cancel()
        timer.join()


@pytest.mark.parametrize(
    ("name", "call", "n"),
    [
        ("epsilon", quality.epsilon, quality.MAX_WRENCHES),
        ("volume", quality.volume, quality.MAX_VOLUME_WRENCHES),
    ],
)
def test_ctrl_c_stops_a_long_quality_call(
    name: str, call: Callable[[np.ndarray], object], n: int
) -> None:
    # epsilon of 65 536 sphere points takes well over 10 s and volume of 8192 several seconds,
    # so the signal at 0.3 s always comes mid-call.
    w = _sphere(n)
    latency = _interrupted_after(lambda: call(w))
    assert latency < 1.0, f"{name}: KeyboardInterrupt came {latency:.2f} s after the SIGINT"


def test_small_sets_still_answer_and_match() -> None:
    # (Small sets run on the calling thread; large ones on a worker: the same numbers.)
    w = _sphere(2000, seed=3)
    e = quality.epsilon(w)
    assert e > 0
    assert quality.epsilon(w[:500]) > 0
    assert quality.epsilon(w) == e
    assert quality.volume(w[:500]) > 0
