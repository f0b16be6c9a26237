"""Renders of a robot from its own geometry: Meshcat scenes screenshotted by headless Chromium.

An orthographic camera with one scale for every view (``PIXELS_PER_METRE``)
looks from the robot's right (side view, +x to the right) or from ahead of
it (front view, +y, its left, to the right), so panels compare and nothing
is clipped. ``render_views`` takes one screenshot per pose and view, the
scene drawn by the caller (studies/cassie_renders.py draws Cassie's with its
legs coloured and its pelvis box); ``send_shapes`` sends posed shapes.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RotationMatrix

from ..files.output_paths import path_in
from .headless_browser import HeadlessBrowser, find_chromium

PIXELS_PER_METRE = 500.0
# Camera direction (from the target towards the camera) per view; up is +z.
VIEW_DIRECTIONS = {"side": np.array([0.0, -1.0, 0.0]), "front": np.array([1.0, 0.0, 0.0])}
VIEW_AXES = {"side": (0, 2), "front": (1, 2)}  # world axes along the screen's width and height


# The control panel and the frame-rate meter would cover part of the view.
HIDE_OVERLAYS = ("(() => { if (viewer.gui) viewer.gui.domElement.style.display = 'none'; "
                 "for (const e of document.body.querySelectorAll('div')) "
                 "{ if (e.style.position === 'fixed' && e.style.zIndex === '10000') e.style.display = 'none'; } "
                 "return true; })()")


def chromium_available() -> bool:
    """Whether renders can be taken here (a chromium executable and the websocket-client package)."""
    try:
        import websocket  # noqa: F401
    except ImportError:
        return False
    return find_chromium() is not None


def segment_transform(a, b) -> RigidTransform:
    """Pose of a cylinder (axis z, centred) from point a to point b."""
    d = np.asarray(b, float) - np.asarray(a, float)
    return RigidTransform(RotationMatrix.MakeFromOneVector(d, 2), 0.5 * (np.asarray(a, float) + b))


def send_shapes(meshcat: Meshcat, root: str, posed, first: bool) -> None:
    """Publish posed shapes [(X_WG, shape, rgba)] under ``root`` (the objects are created on the first call)."""
    for k, (X_WG, shape, rgba) in enumerate(posed):
        path = f"{root}/shape_{k}"
        if first:
            meshcat.SetObject(path, shape, rgba)
        meshcat.SetTransform(path, X_WG)


def view_box(points, margin: float = 0.05):
    """Per view, (centre (3,), width, height) in metres of the screen rectangle holding ``points`` (N, 3)."""
    lo, hi = points.min(axis=0) - margin, points.max(axis=0) + margin
    boxes = {}
    for view, (i, j) in VIEW_AXES.items():
        centre = np.zeros(3)
        centre[[i, j]] = 0.5 * (lo[[i, j]] + hi[[i, j]])
        boxes[view] = (centre, hi[i] - lo[i], hi[j] - lo[j])
    return boxes


def set_view(meshcat: Meshcat, view: str, centre, width: float, height: float, distance: float = 4.0) -> None:
    """Orthographic camera looking at ``centre`` from the view's direction, the screen ``width`` x ``height`` metres."""
    camera = Meshcat.OrthographicCamera()
    camera.left, camera.right = -0.5 * width, 0.5 * width
    camera.top, camera.bottom = 0.5 * height, -0.5 * height
    camera.near, camera.far, camera.zoom = 0.01, 2 * distance + 10.0, 1.0
    meshcat.SetCamera(camera)
    meshcat.SetCameraPose(np.asarray(centre) + distance * VIEW_DIRECTIONS[view], np.asarray(centre))


def prepare_page(meshcat: Meshcat) -> None:
    """A white background and no default grid or axes."""
    meshcat.SetProperty("/Background", "visible", False)
    meshcat.SetProperty("/Grid", "visible", False)
    meshcat.SetProperty("/Axes", "visible", False)


def render_views(poses, boxes, draw, out_dir, stem: str, meshcat: Meshcat | None = None, settle: float = 1.0):
    """Screenshots of each (name, ...) of ``poses`` in each view of ``boxes`` (as :func:`view_box` gives them):
    ``draw(meshcat, pose, first)`` sends the scene of one pose (``first``: the page's first pose), then the
    view is set and the page given ``settle`` seconds to draw it. Returns {(name, view): png path}, the files
    ``{stem}_{name}_{view}.png`` in ``out_dir``."""
    from .animation import shared_meshcat

    meshcat = meshcat or shared_meshcat()
    meshcat.Delete()
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    written = {}
    size = {view: (int(round(w * PIXELS_PER_METRE)), int(round(h * PIXELS_PER_METRE))) for view, (_, w, h) in
            boxes.items()}
    for view in boxes:
        centre, w, h = boxes[view]
        with HeadlessBrowser(*size[view]) as browser:
            browser.open(meshcat.web_url(), settle=2.0)
            browser.evaluate(HIDE_OVERLAYS)
            prepare_page(meshcat)
            for k, pose in enumerate(poses):
                draw(meshcat, pose, k == 0)
                set_view(meshcat, view, centre, w, h)
                meshcat.Flush()
                time.sleep(settle)
                written[(pose[0], view)] = browser.screenshot(path_in(out_dir, f"{stem}_{pose[0]}_{view}", ".png"))
    meshcat.Delete()
    return written
