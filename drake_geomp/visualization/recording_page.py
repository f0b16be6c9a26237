"""What a Meshcat recording shows beside the robot: the body frame's trail and axes, and a title with the time.

``add_body_frame`` draws the body frame as three axes (x red, y green,
z blue) that the recording moves with the body, and ``add_trail`` its
path over the whole recording as a line in the world. ``with_caption``
puts a title and the running time (seconds, cycle, phase of the gait) over
the page ``Meshcat.StaticHtml()`` gives, read each frame from the
animation's own clock, so they follow play, pause and the time slider.
"""

from __future__ import annotations

import html
import json

import numpy as np
from pydrake.geometry import Meshcat, Rgba

BODY_FRAME_PATH = "/body_frame"
TRAIL_PATH = "/body_frame_trail"
AXIS_RGBA = (Rgba(0.85, 0.1, 0.1, 1.0), Rgba(0.1, 0.65, 0.1, 1.0), Rgba(0.1, 0.2, 0.85, 1.0))
TRAIL_RGBA = Rgba(0.55, 0.1, 0.6, 1.0)
# Plays of the recording: in effect, forever (three.js needs a finite count).
REPETITIONS = 1_000_000


def add_body_frame(meshcat: Meshcat, length: float) -> None:
    """Three axes of ``length`` at BODY_FRAME_PATH (their transform is the animation's)."""
    for k, (name, rgba) in enumerate(zip("xyz", AXIS_RGBA)):
        tip = np.zeros((3, 2))
        tip[k, 1] = length
        meshcat.SetLine(f"{BODY_FRAME_PATH}/{name}", np.asfortranarray(tip), 3.0, rgba)


def add_trail(meshcat: Meshcat, points) -> None:
    """The body frame's path, ``points`` (N, 3) in the world, as one line."""
    meshcat.SetLine(TRAIL_PATH, np.asfortranarray(np.asarray(points, float).T), 2.0, TRAIL_RGBA)


def loop_forever(animation) -> None:
    """The recording plays again and again (Meshcat's default plays it once)."""
    animation.set_loop_mode(type(animation).LoopMode.kLoopRepeat)
    animation.set_repetitions(REPETITIONS)


def with_caption(page: str, title: str, subtitle: str, period: float, cycles: int) -> str:
    """The page with ``title`` (and the window's title), ``subtitle`` and the running time over the scene."""
    caption = (
        '<div id="geomp-caption" style="position:fixed;top:8px;left:10px;z-index:10;padding:6px 10px;'
        'font:15px sans-serif;color:#111;background:rgba(255,255,255,0.8);border-radius:4px;max-width:70%">'
        f'<b>{html.escape(title)}</b><br><span style="font-size:13px">{html.escape(subtitle)}</span><br>'
        '<span id="geomp-time" style="font:14px monospace"></span></div>')
    script = """<script>
(function () {
  var period = %s, cycles = %d;
  function tick() {
    var actions = viewer.animator.actions;
    var t = actions.length ? actions[0].time : 0;
    var cycle = Math.min(Math.floor(t / period), cycles - 1);
    var phase = 2 * Math.PI * (t / period - cycle);
    document.getElementById("geomp-time").textContent =
      "t = " + t.toFixed(2) + " s (period " + period + " s): cycle " + (cycle + 1) + " of " + cycles +
      ", phase " + phase.toFixed(2) + " rad";
    requestAnimationFrame(tick);
  }
  requestAnimationFrame(tick);
})();
</script>""" % (json.dumps(float(period)), int(cycles))
    page = page.replace("<title>Drake MeshCat</title>", f"<title>{html.escape(title)}</title>", 1)
    return page.replace("</body>", caption + script + "\n</body>", 1)
