"""Text shown inside a Meshcat scene: lines drawn into a PNG, set as a flat, unlit glTF rectangle.

Meshcat's control panel holds only sliders and buttons, so numbers that
change with them (the local connection, the displacement) are drawn as a
texture on a rectangle placed in the world beside the robot.
"""

from __future__ import annotations

import base64
import functools
import io
import json
import tempfile
import time
from pathlib import Path

import numpy as np
from matplotlib import font_manager
from PIL import Image, ImageDraw, ImageFont
from pydrake.geometry import Mesh

FONT_PX = 24
LINE_PX = 30
MARGIN_PX = 16


@functools.lru_cache(maxsize=1)
def _font():
    path = font_manager.findfont(font_manager.FontProperties(family="DejaVu Sans Mono"))
    return ImageFont.truetype(path, FONT_PX)


def render_lines(lines, width_chars: int, height_lines: int) -> bytes:
    """PNG of monospace ``lines`` on a white card of a fixed size (so the rectangle never changes shape)."""
    font = _font()
    char_px = font.getbbox("M")[2]
    size = (2 * MARGIN_PX + width_chars * char_px, 2 * MARGIN_PX + height_lines * LINE_PX)
    image = Image.new("RGB", size, (255, 255, 255))
    draw = ImageDraw.Draw(image)
    for i, line in enumerate(lines[:height_lines]):
        colour = (170, 0, 0) if line.startswith("!") else (0, 0, 0)
        draw.text((MARGIN_PX, MARGIN_PX + i * LINE_PX), line[:width_chars], font=font, fill=colour)
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", optimize=False, compress_level=1)
    return buffer.getvalue()


def image_aspect(width_chars: int, height_lines: int) -> float:
    """Width over height of the card ``render_lines`` draws."""
    char_px = _font().getbbox("M")[2]
    return (2 * MARGIN_PX + width_chars * char_px) / (2 * MARGIN_PX + height_lines * LINE_PX)


def _data_uri(kind: str, payload: bytes) -> str:
    return f"data:{kind};base64," + base64.b64encode(payload).decode()


def textured_rectangle_gltf(png: bytes, width: float, height: float, vertical: bool) -> str:
    """glTF text of a width x height rectangle with ``png`` on it, lower-left corner at the origin.

    In Drake's (z-up) frame the rectangle lies in the x-y plane facing +z, or with ``vertical`` in the
    x-z plane facing -y. glTF is y-up: Drake reads (x, y, z)_gltf as (x, -z, y).
    """
    if vertical:  # Drake x-z plane: glTF x-y plane
        corners = [[0, 0, 0], [width, 0, 0], [width, height, 0], [0, height, 0]]
    else:  # Drake x-y plane: glTF x-(-z) plane
        corners = [[0, 0, 0], [width, 0, 0], [width, 0, -height], [0, 0, -height]]
    pos = np.array(corners, np.float32)
    uv = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)
    idx = np.array([0, 1, 2, 0, 2, 3], np.uint16)
    blob = pos.tobytes() + uv.tobytes() + idx.tobytes()
    gltf = {
        "asset": {"version": "2.0"}, "extensionsUsed": ["KHR_materials_unlit"],
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0,
                                                "roughnessFactor": 1.0},
                       "doubleSided": True, "extensions": {"KHR_materials_unlit": {}}}],
        "textures": [{"source": 0}], "images": [{"uri": _data_uri("image/png", png)}],
        "buffers": [{"byteLength": len(blob), "uri": _data_uri("application/octet-stream", blob)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                        {"buffer": 0, "byteOffset": 80, "byteLength": 12}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                       "min": pos.min(axis=0).tolist(), "max": pos.max(axis=0).tolist()},
                      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
                      {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    }
    return json.dumps(gltf)


class TextPanel:
    """A card of ``height_lines`` lines of ``width_chars`` characters at ``path`` in a Meshcat scene."""

    def __init__(self, meshcat, path: str, width: float, width_chars: int, height_lines: int, vertical: bool):
        self._meshcat, self._path = meshcat, path
        self.width_chars, self.height_lines, self.vertical = width_chars, height_lines, vertical
        self.width = width
        self.height = width / image_aspect(width_chars, height_lines)
        self._folder = tempfile.TemporaryDirectory(prefix="geomp-panel-")
        self._count = 0
        self._last = None
        self.sent_at = 0.0
        self.settled = True

    def show(self, lines, force: bool = False) -> None:
        """Draw ``lines`` (unchanged text is not sent again unless ``force``)."""
        lines = list(lines)
        if lines == self._last and not force:
            return
        self._last = lines
        self.sent_at = time.monotonic()
        png = render_lines(lines, self.width_chars, self.height_lines)
        self._count += 1
        path = Path(self._folder.name) / f"panel_{self._count % 2}.gltf"
        path.write_text(textured_rectangle_gltf(png, self.width, self.height, self.vertical))
        self._meshcat.SetObject(self._path, Mesh(str(path)))

    @property
    def text(self) -> list:
        """The lines last shown."""
        return list(self._last or [])
