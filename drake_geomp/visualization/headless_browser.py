"""Headless Chromium driven over the Chrome DevTools Protocol, for pages served on localhost.

Used to take screenshots of pages (the explorer, Meshcat recordings) and to
drive their controls in tests and benchmarks: JavaScript in the page, and
mouse drags as a user's. Needs a ``chromium`` executable (Debian's
package) and the ``websocket-client`` package; nothing is downloaded.
"""

from __future__ import annotations

import base64
import json
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

from ..errors import UserError


def find_chromium():
    """Path of the Chromium executable, or None."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


def free_port() -> int:
    """A TCP port on localhost that is free now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class HeadlessBrowser:
    """One headless Chromium with one page; ``evaluate`` runs JavaScript there, ``screenshot`` saves a PNG."""

    def __init__(self, width: int = 1200, height: int = 800, timeout: float = 30.0, extra_args=()):
        try:
            import websocket
        except ImportError:
            raise UserError("the headless browser needs the websocket-client package; "
                            "install it with pip install websocket-client") from None
        chromium = find_chromium()
        if chromium is None:
            raise UserError("no chromium executable on PATH; install Debian's chromium package")
        self._profile = tempfile.TemporaryDirectory(prefix="geomp-chromium-", ignore_cleanup_errors=True)
        port = free_port()
        self._process = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
             "--use-angle=swiftshader", f"--remote-debugging-port={port}", f"--user-data-dir={self._profile.name}",
             # Chromium 111 and later refuse the DevTools websocket from any origin not allowed here.
             "--remote-allow-origins=*",
             f"--window-size={width},{height}", "--hide-scrollbars", *extra_args, "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self._next_id = 0
        deadline = time.monotonic() + timeout
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=2) as f:
                    pages = [p for p in json.load(f) if p.get("type") == "page"]
                if pages:
                    break
            except OSError:
                pass
            if time.monotonic() > deadline:
                self.close()
                raise RuntimeError("headless chromium did not open its debugging port")
            time.sleep(0.2)
        self._ws = websocket.create_connection(pages[0]["webSocketDebuggerUrl"], timeout=timeout)
        self._send("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1, mobile=False)

    def _send(self, method: str, **params):
        self._next_id += 1
        self._ws.send(json.dumps({"id": self._next_id, "method": method, "params": params}))
        while True:
            message = json.loads(self._ws.recv())
            if message.get("id") == self._next_id:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error'].get('message')}")
                return message.get("result", {})

    def open(self, url: str, settle: float = 2.0) -> None:
        """Load ``url`` and wait ``settle`` seconds for the page's scripts and websocket to catch up."""
        self._send("Page.enable")
        self._send("Page.navigate", url=url)
        self.wait_for("document.readyState === 'complete'")
        time.sleep(settle)

    def evaluate(self, expression: str):
        """Value of a JavaScript expression in the page (promises awaited)."""
        result = self._send("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"javascript error: {result['exceptionDetails'].get('text')} in {expression[:80]!r}")
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 20.0, poll: float = 0.1):
        """Poll a JavaScript expression until it is truthy; returns its value."""
        deadline = time.monotonic() + timeout
        while True:
            value = self.evaluate(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                raise TimeoutError(f"waited {timeout} s for {expression!r}")
            time.sleep(poll)

    def mouse_drag(self, start, end, steps: int = 8) -> None:
        """Press the left button at ``start`` (x, y) [CSS px of the page], move to ``end`` in ``steps``, release."""
        (x0, y0), (x1, y1) = start, end
        self._send("Input.dispatchMouseEvent", type="mouseMoved", x=x0, y=y0)
        self._send("Input.dispatchMouseEvent", type="mousePressed", x=x0, y=y0, button="left", buttons=1, clickCount=1)
        for i in range(1, steps + 1):
            u = i / steps
            self._send("Input.dispatchMouseEvent", type="mouseMoved", x=x0 + u * (x1 - x0), y=y0 + u * (y1 - y0),
                       button="left", buttons=1)
        self._send("Input.dispatchMouseEvent", type="mouseReleased", x=x1, y=y1, button="left", buttons=0, clickCount=1)

    def screenshot(self, path) -> Path:
        """Save the visible page as a PNG."""
        data = self._send("Page.captureScreenshot", format="png")["data"]
        path = Path(path)
        path.write_bytes(base64.b64decode(data))
        return path

    def close(self) -> None:
        ws = getattr(self, "_ws", None)
        if ws is not None:
            ws.close()
        if self._process.poll() is None:
            self._process.terminate()
            try:
                self._process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._process.kill()
        self._profile.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *_exc):
        self.close()


# JavaScript helpers for Meshcat's control panel (dat.GUI, built from AddSlider/AddButton).
def js_set_slider(name: str, value: float) -> str:
    """Move a Meshcat slider as a drag would: through its controller, which sends the value to the server."""
    return (f"(() => {{ const c = viewer.gui_controllers[{json.dumps(name)}]; if (!c) return false; "
            f"c.setValue({float(value)!r}); return c.getValue(); }})()")


def js_click_button(name: str) -> str:
    """Click a Meshcat button's element in the control panel."""
    return (f"(() => {{ const c = viewer.gui_controllers[{json.dumps(name)}]; if (!c) return false; "
            "c.domElement.querySelector('.button').click(); return true; })()")


def js_has_controls(names) -> str:
    return f"{json.dumps(list(names))}.every(n => viewer.gui_controllers && n in viewer.gui_controllers)"
