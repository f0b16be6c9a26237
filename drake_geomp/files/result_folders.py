"""A result folder as one unit: locked while a run works on it, published whole by a rename.

``result_folder_lock(DIR)`` takes an exclusive ``fcntl.flock`` on
``.DIR.lock`` beside DIR (in its parent) for the whole run, before any work:
a second run into the same folder is refused at once (a UserError), so two
runs cannot both win. The lock file is removed when the run ends.

``publish_folder(DIR, write)`` has ``write(tmp)`` fill a temporary folder
``.DIR.tmp-XXXX`` beside DIR, then puts it in place with one rename: DIR
missing or empty, a plain rename; DIR holding an earlier result (replace),
an atomic exchange of the two folders (Linux ``renameat2(RENAME_EXCHANGE)``;
elsewhere the old folder is renamed aside first), and the old one is deleted
after. A reader, or a run killed at any instant, sees the old unit or the new
one, never a mix; a full disk or a file size limit fails while the temporary
folder is written, and the old result stays whole. Leftovers of a killed
run (``.DIR.tmp-*``, ``.DIR.old-*``) are cleared by the next run under the
lock; a folder renamed aside and never replaced is put back.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import os
import shutil
import tempfile
from pathlib import Path
from typing import Callable, Dict, Iterator

from ..errors import UserError
from .atomic_files import fsync_folder, refuse_replacing_input, temporary_prefix
from .output_paths import describe_os_error, shorten

TMP_MARK, OLD_MARK = "tmp-", "old-"
# Locks this process holds: {lock path: [fd, depth]} (the command line and run_optimization both take it).
_HELD: Dict[str, list] = {}


class FolderBusy(UserError):
    """Another run holds the folder's lock."""


def lock_path(folder) -> Path:
    folder = Path(os.path.abspath(folder))
    return folder.with_name(temporary_prefix(folder.name) + "lock")


def _created_parents(folder: Path) -> list:
    """The ancestors of ``folder`` that do not exist yet, nearest first."""
    missing = []
    for p in folder.parents:
        if os.path.lexists(p):
            break
        missing.append(p)
    return missing


@contextlib.contextmanager
def result_folder_lock(folder) -> Iterator[Path]:
    """Hold the exclusive lock of result folder ``folder`` for the duration; FolderBusy if another run has it."""
    import fcntl

    folder = Path(os.path.abspath(folder))
    path = lock_path(folder)
    key = str(path)
    if key in _HELD:  # taken already by this process, further up the call
        _HELD[key][1] += 1
        try:
            yield path
        finally:
            _HELD[key][1] -= 1
        return
    created = _created_parents(folder)
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise FolderBusy(f"--out {shorten(folder)}: another run is writing this folder (it holds "
                                 f"{shorten(path)}); wait for it to finish or give another --out") from None
            # The file may have been removed by the run that held it: lock the one on disk.
            try:
                same = os.stat(path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
    except OSError as e:
        _remove_empty(created)
        raise UserError(f"--out: cannot lock the result folder: {describe_os_error(e)}") from None
    _HELD[key] = [fd, 1]
    try:
        recover(folder)
        yield path
    finally:
        del _HELD[key]
        with contextlib.suppress(OSError):
            os.unlink(path)
        os.close(fd)
        _remove_empty(created)


def _remove_empty(folders) -> None:
    for p in folders:  # nearest first: a folder this run created and left empty goes again
        try:
            p.rmdir()
        except OSError:
            break


def _leftovers(folder: Path, mark: str):
    prefix = f"{temporary_prefix(folder.name)}{mark}"
    try:
        return [p for p in folder.parent.iterdir() if p.name.startswith(prefix)]
    except OSError:
        return []


def recover(folder) -> None:
    """Under the lock: put back a folder a killed run renamed aside, and clear temporary folders."""
    folder = Path(os.path.abspath(folder))
    old = _leftovers(folder, OLD_MARK)
    if not os.path.lexists(folder) and old:
        newest = max(old, key=lambda p: p.stat().st_mtime)
        os.rename(newest, folder)
        old.remove(newest)
    for p in old + _leftovers(folder, TMP_MARK):
        shutil.rmtree(p, ignore_errors=True)


def exchange_paths(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2 RENAME_EXCHANGE); False where the system cannot."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if renameat2(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _fsync_tree(folder: Path) -> None:
    for root, _dirs, files in os.walk(folder):
        for name in files:
            with open(os.path.join(root, name), "rb") as f:
                os.fsync(f.fileno())
        fsync_folder(root)


def publish_folder(folder, write: Callable[[Path], None], replace: bool) -> Path:
    """Fill a temporary folder beside ``folder`` with ``write(tmp)`` and rename it into place; returns ``folder``.

    ``replace``: an existing non-empty ``folder`` is exchanged for the new
    one (else that is an error). Raises UserError naming the folder for every
    OSError (a full disk, permissions); the earlier folder is then unchanged.
    """
    folder = Path(os.path.abspath(folder))
    tmp = None
    try:
        refuse_replacing_input(folder)
        folder.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f"{temporary_prefix(folder.name)}{TMP_MARK}", dir=folder.parent))
        write(tmp)
        for p in tmp.rglob("*"):
            refuse_replacing_input(folder / p.relative_to(tmp))
        _fsync_tree(tmp)
        os.chmod(tmp, 0o755)
        old = None
        if os.path.lexists(folder) and (folder.is_symlink() or not folder.is_dir() or any(folder.iterdir())):
            if not replace or folder.is_symlink() or not folder.is_dir():
                raise UserError(f"{shorten(folder)} appeared while the run worked; nothing was replaced: move it "
                                "or give another --out")
            if exchange_paths(tmp, folder):
                old, tmp = tmp, None
            else:
                old = folder.with_name(temporary_prefix(folder.name) + OLD_MARK + os.urandom(6).hex())
                os.rename(folder, old)
                os.rename(tmp, folder)
                tmp = None
        else:
            os.rename(tmp, folder)  # a missing or empty folder is replaced in one step
            tmp = None
        fsync_folder(folder.parent)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except OSError as e:
        if e.filename is None:
            e.filename = str(folder)
        raise UserError(f"cannot write the result folder: {describe_os_error(e)}; the earlier result, if any, "
                        "is unchanged") from None
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    return folder
