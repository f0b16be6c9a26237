"""Checking an output path before any work starts.

Every command that writes (optimize, plot, animate, the studies) checks its
``--out`` first, so a mistake costs no computation: ``check_output_dir`` for
a folder, ``check_output_file`` for a file. Nothing is created here; the
writers create the folders (atomically, drake_geomp/atomic_files.py).
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import UserError


def _first_existing(path: Path, option: str) -> Path:
    """The nearest existing ancestor of ``path`` (itself if it exists); it must be a writable folder."""
    for p in (path, *path.parents):
        try:
            exists = p.exists()
        except (OSError, ValueError) as e:  # a NUL byte, a name too long
            raise UserError(f"{option} {str(path)!r} is not a usable path ({e}); give another") from None
        if not exists:
            continue
        if p != path and not p.is_dir():
            raise UserError(f"{option} {str(path)!r}: {str(p)!r} is a file, not a folder; give a path under a folder")
        if p.is_dir() and not os.access(p, os.W_OK | os.X_OK):
            raise UserError(f"{option} {str(path)!r}: cannot write in folder {str(p)!r} (permission denied); "
                            "give a path you can write to")
        return p
    return Path(".")


def _checked(text, option: str, example: str) -> Path:
    if text is None or not str(text).strip():
        raise UserError(f"{option} is empty; give a path, e.g. {option} {example}")
    path = Path(text)
    if len(str(path)) > 4096 or any(len(part) > 255 for part in path.parts):
        raise UserError(f"{option}: the path is too long (at most 255 characters a name); give a shorter one")
    _first_existing(path, option)
    return path


def check_output_dir(text, option: str = "--out") -> Path:
    """A folder to write results into: not empty, not an existing file, creatable. Raises UserError."""
    path = _checked(text, option, "out/run1")
    if path.exists() and not path.is_dir():
        raise UserError(f"{option} {str(path)!r} is an existing file, not a folder; give a folder (new or existing)")
    return path


def check_output_file(text, option: str = "--out", suffix: str = "") -> Path:
    """A file to write: not empty, not an existing folder, its folder creatable. Raises UserError.

    ``suffix`` (e.g. ".html") is only used in the examples of the messages.
    """
    path = _checked(text, option, f"out/result{suffix}")
    if path.is_dir():
        raise UserError(f"{option} {str(path)!r} is an existing folder; give a file name, e.g. {path / ('result' + suffix)}")
    return path
