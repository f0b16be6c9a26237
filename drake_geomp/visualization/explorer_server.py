"""The explorer's page served on localhost by a Bokeh server (Tornado), beside Drake's Meshcat.

``ExplorerServer(explorer, port).run(duration)`` serves until Quit, ``duration`` seconds or Ctrl-C. It
runs on the thread that made the explorer's Meshcat (Drake's Meshcat takes its calls from that thread
only); a test or a script drives a browser from another thread, and ``call`` runs code on the server's.
Each browser session gets a page (``explorer_page.ExplorerPage``) on the one shared explorer.
"""

from __future__ import annotations

import asyncio
import threading
import time
from typing import Optional

from ..errors import UserError

CHECK_MS = 100


def bokeh_missing() -> Optional[str]:
    """None if Bokeh is installed, else how to install it."""
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return ("the explorer's page needs Bokeh: install it with pip install 'drake_geomp[explore]' "
                "(or pip install 'bokeh>=3.4,<4')")
    return None


class ExplorerServer:
    """A Bokeh server of the explorer's page at http://localhost:PORT/."""

    def __init__(self, explorer, port: int, source: str = "", families=None, plans=None):
        missing = bokeh_missing()
        if missing:
            raise UserError(missing)
        self.explorer, self.port = explorer, port
        self._page_args = {"source": source, "families": families, "plans": plans}
        self.pages = []  # the pages of the sessions opened so far
        self._loop = None
        self._server = None
        self._ready = threading.Event()
        self._end = float("inf")
        self.error: Optional[BaseException] = None

    @property
    def url(self) -> str:
        return f"http://localhost:{self.port}/"

    def _make_document(self, doc) -> None:
        from .explorer_page import ExplorerPage

        self.pages.append(ExplorerPage(self.explorer, doc, self.explorer.meshcat_url, **self._page_args))

    def _open(self):
        from bokeh.application import Application
        from bokeh.application.handlers.function import FunctionHandler
        from bokeh.server.server import Server
        from tornado.ioloop import IOLoop, PeriodicCallback

        asyncio.set_event_loop(asyncio.new_event_loop())  # a loop of its own, also when run again
        self._loop = IOLoop.current()
        origins = [f"localhost:{self.port}", f"127.0.0.1:{self.port}"]
        try:
            self._server = Server({"/": Application(FunctionHandler(self._make_document))}, io_loop=self._loop,
                                  port=self.port, address="localhost", allow_websocket_origin=origins,
                                  check_unused_sessions_milliseconds=2000, unused_session_lifetime_milliseconds=4000)
        except OSError as e:
            raise UserError(f"--port {self.port}: the page could not listen there ({e.strerror}); choose another "
                            "port") from None
        self._server.start()
        PeriodicCallback(self._check, CHECK_MS).start()
        self._ready.set()

    def _check(self) -> None:
        if self.explorer.quit or time.monotonic() > self._end:
            self._loop.stop()

    def run(self, duration: float = 0.0) -> None:
        """Serve on this thread until Quit, ``duration`` seconds (0: no limit) or Ctrl-C."""
        self._end = time.monotonic() + duration if duration > 0 else float("inf")
        self._open()
        try:
            self._loop.start()
        finally:
            self._close()
            self._ready.clear()

    def run_beside(self, work, duration: float = 900.0, join_s: float = 60.0):
        """Serve on this thread (Meshcat's) while ``work()`` runs on another; the page ends when it returns.

        Returns what ``work`` returned; an exception it raised is raised here, on the caller's thread.
        """
        outcome = {}

        def worker():
            try:
                outcome["value"] = work()
            except BaseException as e:  # reported on the caller's thread
                outcome["error"] = e
            finally:
                self.stop()

        thread = threading.Thread(target=worker, daemon=True)
        thread.start()
        self.run(duration=duration)
        thread.join(join_s)
        if "error" in outcome:
            raise outcome["error"]
        return outcome.get("value")

    def stop(self) -> None:
        """Ask a server running on another thread to end (it ends within CHECK_MS)."""
        self.explorer.quit = True

    def _close(self) -> None:
        job = self.explorer.optimisation
        if job is not None and not job.done:
            job.stop()
            job.join()
            self.explorer.finish_optimisation()
        for page in self.pages:
            page.worker.close()
        if self._server is not None:
            self._server.stop()
            self._server = None

    def call(self, fn, timeout: float = 30.0):
        """From another thread: run ``fn()`` on the server's thread (where the pages and Meshcat live) and
        return its value."""
        if not self._ready.wait(timeout):
            raise TimeoutError("the explorer's page has not started")
        done, out = threading.Event(), {}

        def work():
            try:
                out["value"] = fn()
            except BaseException as e:  # handed to the caller
                out["error"] = e
            done.set()

        self._loop.add_callback(work)
        if not done.wait(timeout):
            raise TimeoutError("the explorer's server did not answer")
        if "error" in out:
            raise out["error"]
        return out.get("value")
