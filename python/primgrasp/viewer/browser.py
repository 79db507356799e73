"""Headless Chromium for checks and thumbnails: open a page, wait for it, take screenshots.

Drives Debian's ``chromium`` (or any Chrome) over the DevTools protocol on a loopback port,
with software WebGL (SwiftShader), a fresh profile, and no sync, updates or background
networking. ``offline=True`` also blocks every network request (DevTools network emulation
and a host resolver that resolves nothing), ``remote=False`` allows only this machine's
loopback addresses; every request the page attempts is recorded, so a test can prove a page
needs no network.

    with HeadlessChromium(width=1280, height=800) as b:
        b.open("http://127.0.0.1:8080/")
        img = b.wait_for(lambda im: im.std() > 5, timeout_s=30)   # (h, w, 3) uint8

The tests use it; it needs the ``websockets`` package (a viser dependency).
"""

from __future__ import annotations

import base64
import io
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

CHROMIUM_NAMES: tuple[str, ...] = (
    "chromium",
    "chromium-browser",
    "google-chrome",
    "google-chrome-stable",
    "chrome",
)
CHROMIUM_FLAGS: tuple[str, ...] = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-dev-shm-usage",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--hide-scrollbars",
    "--mute-audio",
)


class BrowserError(RuntimeError):
    """Chromium could not be started, or a page did not reach the awaited state in time."""


def find_chromium() -> str | None:
    """The path of a Chromium or Chrome executable (``$CHROMIUM`` first), or None."""
    env = os.environ.get("CHROMIUM")
    if env and Path(env).is_file():
        return env
    for name in CHROMIUM_NAMES:
        p = shutil.which(name)
        if p:
            return p
    return None


def _no_proxy_get(url: str, timeout: float) -> Any:
    opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))
    with opener.open(url, timeout=timeout) as r:
        return json.loads(r.read().decode())


class HeadlessChromium:
    """A headless Chromium with one page, driven over DevTools.

    Args:
        executable: the browser; default :func:`find_chromium`.
        width, height: the page's viewport in CSS pixels (device scale 1).
        offline: block all network access (file: and data: URLs still load).
        remote: allow hosts other than this machine; False resolves no host name and sends
            other traffic to a dead proxy, so only loopback addresses (``127.0.0.1``) work.
            Every request the page attempts is listed in :attr:`requests` either way.
        start_timeout_s: how long to wait for the browser to start.
    """

    def __init__(
        self,
        executable: str | None = None,
        *,
        width: int = 1280,
        height: int = 800,
        offline: bool = False,
        remote: bool = True,
        start_timeout_s: float = 30.0,
    ) -> None:
        exe = executable or find_chromium()
        if exe is None:
            raise BrowserError("no Chromium found (install Debian's chromium package)")
        self.width, self.height, self.offline = width, height, offline
        self.requests: list[str] = []
        self.console: list[str] = []
        self.last_image: np.ndarray | None = None
        self._profile = tempfile.mkdtemp(prefix="primgrasp-chromium-")
        args = [
            exe,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={self._profile}",
            f"--window-size={width},{height}",
            "--remote-debugging-address=127.0.0.1",
            "--remote-debugging-port=0",
        ]
        if offline:
            args += ["--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9"]
        elif not remote:
            args += [
                "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1, EXCLUDE localhost",
                "--proxy-server=127.0.0.1:9",
                "--proxy-bypass-list=127.0.0.1;localhost",
            ]
        args.append("about:blank")
        self._proc = subprocess.Popen(
            args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
        )
        self._ws: Any = None
        self._next_id = 0
        try:
            self._connect(start_timeout_s)
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ plumbing
    def _connect(self, timeout_s: float) -> None:
        from websockets.sync.client import connect

        port_file = Path(self._profile) / "DevToolsActivePort"
        deadline = time.monotonic() + timeout_s
        port = None
        while time.monotonic() < deadline:
            if self._proc.poll() is not None:
                raise BrowserError(f"chromium exited at start (status {self._proc.returncode})")
            if port_file.is_file():
                lines = port_file.read_text().split()
                if lines:
                    port = int(lines[0])
                    break
            time.sleep(0.05)
        if port is None:
            raise BrowserError(f"chromium did not open its DevTools port in {timeout_s:.0f} s")
        ws_url = None
        while time.monotonic() < deadline:
            try:
                pages = [t for t in _no_proxy_get(f"http://127.0.0.1:{port}/json/list", 2.0)
                         if t.get("type") == "page"]  # fmt: skip
            except OSError:
                pages = []
            if pages:
                ws_url = pages[0]["webSocketDebuggerUrl"]
                break
            time.sleep(0.05)
        if ws_url is None:
            raise BrowserError("chromium has no page target")
        try:
            self._ws = connect(ws_url, max_size=None, open_timeout=10, proxy=None)
        except TypeError:  # websockets < 15 has no proxy support (and uses none)
            self._ws = connect(ws_url, max_size=None, open_timeout=10)
        self.call("Page.enable")
        self.call("Runtime.enable")
        self.call("Network.enable")
        self.call(
            "Emulation.setDeviceMetricsOverride",
            {"width": self.width, "height": self.height, "deviceScaleFactor": 1, "mobile": False},
        )
        if self.offline:
            self.call(
                "Network.emulateNetworkConditions",
                {"offline": True, "latency": 0, "downloadThroughput": -1, "uploadThroughput": -1},
            )

    def _event(self, msg: dict[str, Any]) -> None:
        m = msg.get("method")
        if m == "Network.requestWillBeSent":
            self.requests.append(msg["params"]["request"]["url"])
        elif m == "Runtime.consoleAPICalled":
            args = msg["params"].get("args", [])
            self.console.append(
                " ".join(str(a.get("value", a.get("description", ""))) for a in args)
            )
        elif m == "Runtime.exceptionThrown":
            d = msg["params"].get("exceptionDetails", {})
            self.console.append(
                "exception: " + str(d.get("exception", {}).get("description", d.get("text")))
            )

    def call(
        self, method: str, params: dict[str, Any] | None = None, timeout_s: float = 30.0
    ) -> Any:
        """Send a DevTools command and return its result (events seen meanwhile are recorded)."""
        if self._ws is None:
            raise BrowserError("browser closed")
        self._next_id += 1
        mid = self._next_id
        self._ws.send(json.dumps({"id": mid, "method": method, "params": params or {}}))
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError(f"DevTools {method}: no answer in {timeout_s:.0f} s")
            msg = json.loads(self._ws.recv(timeout=left))
            if msg.get("id") == mid:
                if "error" in msg:
                    raise BrowserError(f"DevTools {method}: {msg['error']}")
                return msg.get("result", {})
            self._event(msg)

    # ------------------------------------------------------------------ page
    def open(self, url: str, timeout_s: float = 30.0) -> None:
        """Navigate to ``url`` and wait for its load event (or ``timeout_s``)."""
        self.call("Page.navigate", {"url": url})
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            state = self.evaluate("document.readyState")
            if state == "complete":
                return
            time.sleep(0.1)
        raise BrowserError(f"{url}: not loaded in {timeout_s:.0f} s")

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (JSON-serialisable results)."""
        r = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True})
        return r.get("result", {}).get("value")

    def screenshot(self) -> np.ndarray:
        """The viewport as an RGB image (height, width, 3) uint8."""
        from PIL import Image

        r = self.call("Page.captureScreenshot", {"format": "png"})
        img = Image.open(io.BytesIO(base64.b64decode(r["data"]))).convert("RGB")
        return np.asarray(img)

    def wait_for(
        self,
        condition: Callable[[np.ndarray], bool],
        timeout_s: float = 30.0,
        poll_s: float = 0.25,
        settle: bool = True,
    ) -> np.ndarray:
        """Screenshots until ``condition(image)`` holds and, with ``settle``, two consecutive
        screenshots are identical (the page stopped changing); returns the last one. Raises
        BrowserError after ``timeout_s`` (the last screenshot stays in :attr:`last_image`)."""
        deadline = time.monotonic() + timeout_s
        last: np.ndarray | None = None
        while True:
            img = self.screenshot()
            self.last_image = img
            if condition(img) and (not settle or (last is not None and np.array_equal(img, last))):
                return img
            last = img
            if time.monotonic() > deadline:
                raise BrowserError(f"page did not reach the awaited state in {timeout_s:.0f} s")
            time.sleep(poll_s)

    def close(self) -> None:
        """Close the browser and remove its profile (idempotent)."""
        if self._ws is not None:
            try:
                self._ws.send(json.dumps({"id": 0, "method": "Browser.close", "params": {}}))
                self._ws.close()
            except Exception:  # already gone: nothing to close
                pass
            self._ws = None
        if self._proc.poll() is None:
            try:
                self._proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait(timeout=5)
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> HeadlessChromium:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def install_chromium(script: str | Path, timeout_s: float = 600.0) -> tuple[str | None, str]:
    """Run the install ``script`` (``scripts/install_chromium.sh``) when no Chromium is found;
    returns (the executable or None, what happened)."""
    found = find_chromium()
    if found:
        return found, f"found {found}"
    s = Path(script)
    if not s.is_file():
        return None, f"no chromium, and no install script at {s}"
    try:
        r = subprocess.run(["bash", str(s)], capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return None, f"{s} did not finish in {timeout_s:.0f} s"
    found = find_chromium()
    if found:
        return found, f"installed {found}"
    tail = (r.stdout + r.stderr).strip().splitlines()[-3:]
    return None, f"{s} exited {r.returncode} without installing chromium: {' | '.join(tail)}"
