"""Files written whole or not at all: a temporary name in the same folder, then a rename.

A writer never replaces an input of the same run (input_files.inputs_read):
that is refused here, the last place before the rename, whatever called it.
A failure while writing (a full disk, a file size limit, permissions) leaves
the earlier file as it was and is reported as a UserError naming the file.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from ..errors import UserError
from .input_files import inputs_read
from .output_paths import describe_os_error, shorten

# Temporary names keep this much of the final name (a name of 255 bytes must stay writable).
_TMP_STEM_CHARS = 40


def temporary_prefix(name: str) -> str:
    """The hidden prefix of a temporary file or folder beside ``name``."""
    return f".{name[:_TMP_STEM_CHARS]}."


def refuse_replacing_input(path) -> None:
    """Raise UserError if ``path`` is (resolves to) a file this run has read."""
    real = os.path.realpath(path)
    if real in inputs_read():
        raise UserError(f"{shorten(path)} is an input of this run; an output never replaces an input: "
                        "give another output path")


def fsync_folder(folder) -> None:
    """Make a rename in ``folder`` durable (best effort: not every file system can)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_atomic(path, write, allow_input: bool = False) -> None:
    """Call ``write(temporary_path)``, then rename it to ``path`` (readable by all).

    ``allow_input``: ``path`` may be a file this run read (a record rewritten
    in place, e.g. a published study's config).
    """
    path = Path(path)
    if not allow_input:
        refuse_replacing_input(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=temporary_prefix(path.name), suffix=".tmp", dir=path.parent)
        os.close(fd)
        write(tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
        tmp = None
        fsync_folder(path.parent)
    except OSError as e:
        if e.filename is None or (tmp is not None and str(e.filename) == str(tmp)):
            e.filename = str(path)
        raise UserError(f"cannot write {describe_os_error(e)}") from None
    finally:
        if tmp is not None and os.path.lexists(tmp):
            try:
                os.unlink(tmp)
            except OSError:
                pass


def write_text_atomic(path, text: str, allow_input: bool = False) -> None:
    write_atomic(path, lambda tmp: Path(tmp).write_text(text), allow_input=allow_input)


def write_json_atomic(path, obj) -> None:
    write_text_atomic(path, json.dumps(obj, indent=2, allow_nan=False) + "\n")
