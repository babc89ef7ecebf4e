"""A headless Chromium driven over the DevTools protocol through a pipe (--remote-debugging-pipe):
open a page, wait for it, evaluate JavaScript, take screenshots, with one browser process.

Only the Python standard library: commands are JSON messages ended by a NUL byte, written to the
browser's fd 3 and read from its fd 4. The flags keep the browser offline and quiet (no network
services, no first-run, a fresh profile); WebGL runs on SwiftShader (software).
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--hide-scrollbars", "--mute-audio",
         # No network at all: every host resolves nowhere, and any proxy use fails.
         "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9"]


def find_chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Chromium:
    """``with Chromium(width, height) as b: b.open(url); png = b.screenshot()``."""

    def __init__(self, width: int = 800, height: int = 600, timeout: float = 60.0):
        self.width, self.height, self.timeout = width, height, timeout
        self._id = 0

    def __enter__(self) -> "Chromium":
        exe = find_chromium()
        if exe is None:
            raise RuntimeError("chromium not found: the browser tests need Debian's chromium (sh .ci/setup installs it)")
        self._profile = tempfile.mkdtemp(prefix="hrmplan-chromium-")
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()

        def fds():  # the browser reads commands on fd 3 and writes replies on fd 4
            a, b = os.dup(to_child_r), os.dup(from_child_w)  # neither may be overwritten by the other
            os.dup2(a, 3)
            os.dup2(b, 4)

        self._proc = subprocess.Popen(
            [exe, *FLAGS, f"--user-data-dir={self._profile}", f"--window-size={self.width},{self.height}",
             "--remote-debugging-pipe", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            preexec_fn=fds, pass_fds=(3, 4))
        os.close(to_child_r)
        os.close(from_child_w)
        self._buffer = b""
        targets = self.call("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        self._session = self.call("Target.attachToTarget", targetId=page["targetId"], flatten=True)["sessionId"]
        self.call("Emulation.setDeviceMetricsOverride", session=True, width=self.width, height=self.height,
                  deviceScaleFactor=1, mobile=False)
        return self

    def __exit__(self, *exc) -> None:
        try:
            self.call("Browser.close")
        except Exception:
            pass
        try:
            self._proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        os.close(self._to_child)
        os.close(self._from_child)
        shutil.rmtree(self._profile, ignore_errors=True)

    def call(self, method: str, session: bool = False, **params):
        """Sends one command and returns its result (events in between are dropped)."""
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params}
        if session:
            msg["sessionId"] = self._session
        os.write(self._to_child, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        while True:
            while b"\0" in self._buffer:
                raw, self._buffer = self._buffer.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self._id:
                    if "error" in reply:
                        raise RuntimeError(f"{method}: {reply['error']}")
                    return reply.get("result", {})
            if time.monotonic() > deadline:
                raise TimeoutError(f"chromium did not answer {method} within {self.timeout} s")
            chunk = os.read(self._from_child, 1 << 20)
            if not chunk:
                raise RuntimeError(f"chromium exited while waiting for {method}")
            self._buffer += chunk

    def evaluate(self, expression: str):
        r = self.call("Runtime.evaluate", session=True, expression=expression, returnByValue=True,
                      awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def open(self, url: str, ready: str = "document.body.dataset.ready === '1'") -> None:
        """Navigates and waits until a new document is there and the JavaScript condition
        ``ready`` holds, then for two more animation frames (so the first frame has been drawn
        and composited). A script error in the page (``data-error``) raises."""
        self.evaluate("window.__hrmplan_previous_document = true")
        self.call("Page.navigate", session=True, url=url)
        deadline = time.monotonic() + self.timeout
        probe = (f"!window.__hrmplan_previous_document && !!document.body && "
                 f"(!!({ready}) || !!document.body.dataset.error)")
        while True:
            try:
                if self.evaluate(probe):
                    break
            except RuntimeError:  # the old document's context went away mid-navigation
                pass
            if time.monotonic() > deadline:
                raise TimeoutError(f"{url}: not ready within {self.timeout} s")
            time.sleep(0.05)
        error = self.evaluate("document.body.dataset.error || ''")
        if error:
            raise RuntimeError(f"{url}: script error: {error}")
        self.frames()

    def frames(self, count: int = 2) -> None:
        self.evaluate("new Promise((done) => { let n = %d; const f = () => (--n > 0 ? requestAnimationFrame(f) : done(1));"
                      " requestAnimationFrame(f); })" % count)

    def screenshot(self) -> bytes:
        """A PNG of the viewport."""
        return base64.b64decode(self.call("Page.captureScreenshot", session=True, format="png")["data"])
