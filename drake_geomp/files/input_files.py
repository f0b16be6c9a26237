"""Reading input files (system YAML, gait JSON) within documented bounds.

Inputs are bounded so that no file can ask for unbounded work or memory: a
file has at most MAX_FILE_BYTES bytes of UTF-8 text, a system or gait at most
MAX_SHAPE_VARIABLES shape variables (a gait's order is bounded in gait.py).
"""

from __future__ import annotations

from pathlib import Path

from ..errors import UserError

MAX_FILE_BYTES = 1_000_000
MAX_SHAPE_VARIABLES = 200


def read_text_file(path, what: str, error=UserError) -> str:
    """A UTF-8 file of at most MAX_FILE_BYTES as text; otherwise ``error`` (a UserError class) naming the file."""
    path = Path(path)
    if path.is_dir():
        raise error(f"{path}: is a folder, not a {what} file; give the file's path")
    if not path.is_file():
        raise error(f"{path}: no such {what} file")
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise error(f"{path}: the file is {size} bytes; a {what} file may have at most {MAX_FILE_BYTES}")
        raw = path.read_bytes()
    except OSError as e:
        raise error(f"{path}: cannot read the {what} file ({e.strerror}); check the path and its permissions") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        raise error(f"{path}: not UTF-8 text (byte {e.start} on line {line}); save the {what} file as UTF-8") from None
