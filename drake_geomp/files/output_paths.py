"""Checking output paths before any work starts, and turning names into paths.

Every command that writes (optimize, plot, animate, explore --save, the
studies) checks its ``--out`` first, so a mistake costs no computation:
``check_output_dir`` for a folder, ``check_output_file`` for a file,
``check_new_outputs`` for the files a command is about to write inside its
folder. The rules, enforced here and nowhere else:

- the path is not empty, no name in it is longer than the file system allows
  (255 bytes), and it is not a symbolic link (a dangling one would lose the
  result at the end; one to a folder elsewhere would write outside --out);
- the nearest existing folder on the way is writable and its disk has room
  (``MIN_FREE_BYTES``, where ``shutil.disk_usage`` can tell);
- an output never resolves (symbolic links followed) to one of the run's
  input files, even with --overwrite; an existing file is replaced only
  with --overwrite.

A name that comes from a file (a system's ``name``, a gait's ``system``)
becomes part of a path only through ``safe_name``, so no file can make a
command write outside its --out. Nothing is created here; the writers create
the folders (atomic_files.py, result_folders.py).
"""

from __future__ import annotations

import errno
import hashlib
import os
import re
import shutil
from pathlib import Path
from typing import Iterable, Sequence

from ..errors import UserError

# The longest name of one path component most file systems allow (bytes).
MAX_NAME_BYTES = 255
MAX_PATH_BYTES = 4096
# Refuse to start when the disk of the output holds less than this.
MIN_FREE_BYTES = 16 * 1024 * 1024
# safe_name keeps names at most this long (a hash keeps long ones distinct).
SAFE_NAME_CHARS = 120
_UNSAFE = re.compile(r"[^A-Za-z0-9_.+-]")


def safe_name(text, fallback: str = "unnamed") -> str:
    """``text`` as one harmless path component: letters, digits and ``_.+-`` only, no leading dot, bounded.

    ``../../evil`` becomes ``__.._evil``: never a separator, never ``.`` or
    ``..``, never hidden.
    Names longer than SAFE_NAME_CHARS keep their start and a hash of the whole.
    """
    text = str(text)
    name = _UNSAFE.sub("_", text)
    if name.startswith("."):
        name = "_" + name.lstrip(".")
    name = name or fallback
    if len(name) > SAFE_NAME_CHARS:
        digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:16]
        name = name[: SAFE_NAME_CHARS - 17] + "-" + digest
    return name


def path_in(folder, name, suffix: str = "") -> Path:
    """``folder/NAME+suffix`` for a name that may come from a file (through safe_name)."""
    return Path(folder) / (safe_name(name) + suffix)


def shorten(text, limit: int = 200) -> str:
    """A user's value as messages echo it: at most about ``limit`` characters."""
    text = str(text)
    if len(text) <= limit:
        return text
    keep = max(limit - 40, 20)
    return f"{text[: keep]}...({len(text)} characters)...{text[-20:]}"


def _quoted(path) -> str:
    return repr(shorten(str(path)))


def _name_max(folder: Path) -> int:
    try:
        return min(MAX_NAME_BYTES, os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return MAX_NAME_BYTES


def _lexists(p: Path, option: str, path: Path) -> bool:
    try:
        return os.path.lexists(p)
    except (OSError, ValueError) as e:  # a NUL byte
        raise UserError(f"{option} {_quoted(path)} is not a usable path ({e}); give another") from None


def _refuse_link(p: Path, option: str, path: Path) -> None:
    target = os.readlink(p)
    if not p.exists():
        raise UserError(f"{option} {_quoted(path)}: {_quoted(p)} is a dangling symbolic link (to {_quoted(target)}); "
                        "remove it or give another path")
    raise UserError(f"{option} {_quoted(path)}: {_quoted(p)} is a symbolic link (to {_quoted(target)}); "
                    "give the real path or another one")


def _first_existing(path: Path, option: str) -> Path:
    """The nearest existing ancestor of ``path`` (itself if it exists): a searchable, writable folder."""
    for p in (path, *path.parents):
        if not _lexists(p, option, path):
            continue
        if p.is_symlink() and not p.exists():  # a dangling link on the way: the writer could not create it
            _refuse_link(p, option, path)
        if p != path and not p.is_dir():
            raise UserError(f"{option} {_quoted(path)}: {_quoted(p)} is a file, not a folder; give a path under a folder")
        if p.is_dir() and not os.access(p, os.W_OK | os.X_OK):
            raise UserError(f"{option} {_quoted(path)}: cannot write in folder {_quoted(p)} (permission denied); "
                            "give a path you can write to")
        return p
    return Path(".")


def _check_free_space(folder: Path, option: str, path: Path) -> None:
    try:
        free = shutil.disk_usage(folder).free
    except (OSError, AttributeError):  # the space cannot be known here: the writers report a full disk
        return
    if free < MIN_FREE_BYTES:
        raise UserError(f"{option} {_quoted(path)}: only {free} bytes are free on the disk of {_quoted(folder)} "
                        f"(at least {MIN_FREE_BYTES} needed); free some space or give --out on another disk")


def _checked(text, option: str, example: str) -> Path:
    if text is None or not str(text).strip():
        raise UserError(f"{option} is empty; give a path, e.g. {option} {example}")
    path = Path(text)
    try:
        encoded = os.fsencode(str(path))
    except (UnicodeError, ValueError) as e:
        raise UserError(f"{option} {_quoted(path)} is not a usable path ({e}); give another") from None
    if len(encoded) > MAX_PATH_BYTES or any(len(os.fsencode(part)) > MAX_NAME_BYTES for part in path.parts):
        raise UserError(f"{option} {_quoted(path)}: the path is too long (at most {MAX_NAME_BYTES} bytes a name); "
                        "give a shorter one")
    if _lexists(path, option, path) and path.is_symlink():
        _refuse_link(path, option, path)
    base = _first_existing(path, option)
    limit = _name_max(base)
    if any(len(os.fsencode(part)) > limit for part in path.parts):
        raise UserError(f"{option} {_quoted(path)}: a name is longer than the {limit} bytes the file system of "
                        f"{_quoted(base)} allows; give a shorter one")
    _check_free_space(base, option, path)
    return path


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.realpath(a) == os.path.realpath(b) or (a.exists() and b.exists() and os.path.samefile(a, b))
    except (OSError, ValueError):
        return False


def refuse_inputs(outputs: Iterable, inputs: Iterable, option: str = "--out") -> None:
    """Raise UserError if an output path is (resolves to) one of the run's inputs."""
    inputs = [Path(p) for p in inputs if p]
    for out in outputs:
        out = Path(out)
        for source in inputs:
            if _same_file(out, source):
                raise UserError(f"{option} {_quoted(out)} is the input file {_quoted(source)} of this run; "
                                "an output never replaces an input: give another path")


def refuse_inputs_inside(folder, inputs: Iterable, option: str = "--out") -> None:
    """Raise UserError if one of the run's inputs lies in ``folder`` (a folder replaced as a whole)."""
    real = Path(os.path.realpath(folder))
    for source in inputs:
        if source and Path(os.path.realpath(source)).is_relative_to(real):
            raise UserError(f"{option} {_quoted(folder)} holds {_quoted(source)}, an input of this run, and its "
                            "result replaces the folder as a whole; give another --out (or copy the input elsewhere)")


def check_new_outputs(paths: Sequence, overwrite: bool, inputs: Iterable = (), option: str = "--out") -> None:
    """The files a command will write: none is an input; existing ones only with ``overwrite``."""
    refuse_inputs(paths, inputs, option)
    for path in map(Path, paths):
        if os.path.lexists(path) and path.is_dir() and not path.is_symlink():
            raise UserError(f"{option}: {_quoted(path)} is an existing folder where a file would be written; "
                            "move it or give another --out")
        if os.path.lexists(path) and not overwrite:
            raise UserError(f"{option}: {_quoted(path)} already exists; pass --overwrite to replace it or give "
                            "another --out")


def check_output_dir(text, option: str = "--out", inputs: Iterable = ()) -> Path:
    """A folder to write results into: not empty, not an existing file, creatable. Raises UserError."""
    path = _checked(text, option, "out/run1")
    if path.exists() and not path.is_dir():
        raise UserError(f"{option} {_quoted(path)} is an existing file, not a folder; give a folder (new or existing)")
    if path.is_dir():
        if not os.access(path, os.R_OK | os.W_OK | os.X_OK):
            raise UserError(f"{option} {_quoted(path)}: cannot read and write in this folder (permission denied); "
                            "give a folder you can write to")
    refuse_inputs([path], inputs, option)
    return path


def check_output_file(text, option: str = "--out", suffix: str = "", inputs: Iterable = (),
                      overwrite: bool = False) -> Path:
    """A file to write: not empty, not an existing folder, its folder creatable, not an input. Raises UserError.

    An existing file is refused unless ``overwrite``; ``suffix`` (e.g.
    ".html") is only used in the examples of the messages.
    """
    path = _checked(text, option, f"out/result{suffix}")
    if path.is_dir():
        raise UserError(f"{option} {_quoted(path)} is an existing folder; give a file name, e.g. "
                        f"{shorten(str(path / ('result' + suffix)))}")
    refuse_inputs([path], inputs, option)
    if path.exists() and not overwrite:
        raise UserError(f"{option} {_quoted(path)} already exists; pass --overwrite to replace it or give "
                        "another path")
    return path


# errno values that say something about the user's path or disk, with what to do about it.
USER_ERRNO_FIXES = {
    errno.ENOSPC: "free some disk space or write elsewhere",
    errno.EDQUOT: "free some of your disk quota or write elsewhere",
    errno.EFBIG: "the file grew beyond what this file system or process may write; write elsewhere",
    errno.EROFS: "the file system is read-only; give a path on a writable disk",
    errno.EACCES: "check the path's permissions",
    errno.EPERM: "check the path's permissions",
    errno.ENAMETOOLONG: "give a shorter name",
    errno.ENOENT: "check the path",
    errno.ENOTDIR: "a part of the path is a file, not a folder; check the path",
    errno.EISDIR: "the path is a folder; give a file",
    errno.ELOOP: "the path has a loop of symbolic links; check it",
    errno.EEXIST: "remove it or give another path",
    errno.ENOTEMPTY: "the folder is not empty; give another path",
    errno.EXDEV: "the output crosses file systems; give a path on one disk",
    errno.EBUSY: "the path is in use (a mount point?); give another",
    errno.EIO: "the disk reported an input/output error; check it or write elsewhere",
    errno.EMFILE: "too many files are open; close some programs and retry",
}


def describe_os_error(e: OSError) -> str:
    """One line for an OSError on a user's path: the path, what went wrong, what to do."""
    where = e.filename if e.filename is not None else ""
    where2 = f" -> {shorten(e.filename2)}" if getattr(e, "filename2", None) else ""
    what = e.strerror or type(e).__name__
    fix = USER_ERRNO_FIXES.get(e.errno, "check the path and its permissions")
    head = f"{shorten(where)}{where2}: " if where != "" else ""
    return f"{head}{what}; {fix}"
