"""Reading input files (system YAML, gait JSON, URDF) within documented bounds.

Inputs are bounded so that no file can ask for unbounded work or memory: a
file has at most MAX_FILE_BYTES bytes of UTF-8 text, a system or gait at most
MAX_SHAPE_VARIABLES shape variables (a gait's order is bounded in gait.py).
Every file read here is remembered for the run (``inputs_read``), so that no
writer ever replaces an input of the same run (atomic_files.py refuses to).
JSON is read by ``load_json``, which refuses a key given twice in an object.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Set

from ..errors import UserError

MAX_FILE_BYTES = 1_000_000
MAX_SHAPE_VARIABLES = 200

# Real paths of the files read since the run began (begin_run).
_INPUTS: Set[str] = set()


def begin_run() -> None:
    """Forget the inputs of an earlier run in this process (the command line calls it first)."""
    _INPUTS.clear()


def record_input(path) -> None:
    """Remember ``path`` (symbolic links resolved) as an input of this run."""
    try:
        _INPUTS.add(os.path.realpath(path))
    except (OSError, ValueError):
        pass


def inputs_read() -> Set[str]:
    """Real paths of the files this run has read."""
    return set(_INPUTS)


def read_text_file(path, what: str, error=UserError, max_bytes: int = MAX_FILE_BYTES) -> str:
    """A UTF-8 file of at most ``max_bytes`` as text; otherwise ``error`` (a UserError class) naming the file."""
    path = Path(path)
    try:
        if path.is_dir():
            raise error(f"{path}: is a folder, not a {what} file; give the file's path")
        if not path.is_file():
            raise error(f"{path}: no such {what} file")
        size = path.stat().st_size
        if size > max_bytes:
            raise error(f"{path}: the file is {size} bytes; a {what} file may have at most {max_bytes}")
        with open(path, "rb") as f:
            raw = f.read(max_bytes + 1)
    except OSError as e:
        raise error(f"{path}: cannot read the {what} file ({e.strerror}); check the path and its permissions") from None
    except ValueError as e:  # a NUL byte in the path
        raise error(f"{path!r}: not a usable path ({e}); give another") from None
    if len(raw) > max_bytes:
        raise error(f"{path}: the file is over {max_bytes} bytes; a {what} file may have at most {max_bytes}")
    record_input(path)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        raise error(f"{path}: not UTF-8 text (byte {e.start} on line {line}); save the {what} file as UTF-8") from None


class DuplicateKey(ValueError):
    """A JSON object that gives one key twice."""


def _unique_pairs(pairs):
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise DuplicateKey(f"key {key!r} appears twice in one object; keep one")
        seen[key] = value
    return seen


def load_json(text: str):
    """``json.loads`` refusing duplicate keys (DuplicateKey, a ValueError) as well as invalid JSON."""
    return json.loads(text, object_pairs_hook=_unique_pairs)
