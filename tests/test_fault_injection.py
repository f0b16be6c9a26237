"""A result folder is one unit, whatever happens while it is written.

``optimize --out D --overwrite`` over an earlier complete result is killed
(SIGKILL) at every file-system call of the publication (in a forked child,
so the kill point is exact) and at random moments of whole runs
(subprocesses), and run with a file size limit so its writes fail with
EFBIG. Afterwards D holds the old complete result or the new one: gait.json,
result.json, config.yaml and provenance.json, with result.json's
gait_sha256 the gait.json beside it; never a mix, never a half-written file.
Two runs into one folder: one wins, the other is refused in one line. Ctrl-C
during start-up exits 130 without a traceback.
"""

from __future__ import annotations

import hashlib
import json
import os
import random
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from drake_geomp.app import main
from drake_geomp.app.optimization_runs import write_unit
from drake_geomp.files import publish_folder, result_folder_lock, result_folders
from drake_geomp.files.result_folders import lock_path
from drake_geomp.geometry import Gait

OLD_GAIT = {"system": "swimmer_3", "order": 1, "a0": [0.0, 0.0], "a": [[0.4], [0.0]], "b": [[0.0], [0.4]]}
NEW_GAIT = {"system": "swimmer_3", "order": 1, "a0": [0.1, 0.0], "a": [[0.6], [0.0]], "b": [[0.0], [0.6]]}
CLI = [sys.executable, "-m", "drake_geomp.cli"]


def write_old_unit(folder: Path) -> str:
    """An earlier complete result in ``folder``; returns its gait's SHA-256."""
    folder.mkdir(parents=True, exist_ok=True)
    summary = {"system": "swimmer_3", "direction": "x", "outcome": "solved", "efficiency_exact": 0.1}
    write_unit(folder, Gait.from_dict(OLD_GAIT), summary, "system: swimmer_3\ndirection: x\n")
    return summary["gait_sha256"]


def unit_gait_hash(folder: Path) -> str:
    """The SHA-256 of the complete, consistent result in ``folder`` (assertion failures otherwise)."""
    names = sorted(p.name for p in folder.iterdir() if not p.name.startswith("."))
    assert set(names) >= {"config.yaml", "gait.json", "provenance.json", "result.json"}, names
    result = json.loads((folder / "result.json").read_text())
    gait = (folder / "gait.json").read_bytes()
    digest = hashlib.sha256(gait).hexdigest()
    assert result["gait_sha256"] == digest
    assert Gait.from_dict(json.loads(gait)).system == result["system"]
    assert f"system: {result['system']}" in (folder / "config.yaml").read_text()
    json.loads((folder / "provenance.json").read_text())
    return digest


# Calls that change the file system, at which the forked child may be killed: the os module's own, a
# file's writes and closes, and renameat2 through ctypes (reads change nothing: a kill there is the same
# as one at the next change).
OS_CALLS = {"rename", "replace", "open", "write", "fsync", "mkdir", "chmod", "unlink", "rmdir", "close", "link",
            "ftruncate"}
FILE_CALLS = {"write", "close", "flush", "truncate"}


def changes_files(fn) -> bool:
    import io

    name, module = getattr(fn, "__name__", ""), getattr(fn, "__module__", None)
    if module == "posix":
        return name in OS_CALLS
    if name == "open" and module in ("io", "_io", "builtins"):
        return True
    if name in FILE_CALLS and isinstance(getattr(fn, "__self__", None),
                                          (io.FileIO, io.BufferedWriter, io.BufferedRandom, io.TextIOWrapper)):
        return True
    return name in ("flock", "renameat2")


def publish_killed_at(k: int, folder: Path, new_hash_out: list, exchange: bool) -> int:
    """Fork a child that publishes a new result over ``folder`` and dies (os._exit) at its k-th file-system call.

    Returns the child's exit status: 0 if it finished before the k-th call, 9 if killed.
    """
    pid = os.fork()
    if pid == 0:  # the child: count the C-level calls, die at the k-th
        count = [0]

        def profile(_frame, event, arg):
            if event == "c_call" and changes_files(arg):
                count[0] += 1
                if count[0] > k:
                    os._exit(9)

        try:
            if not exchange:
                result_folders.exchange_paths = lambda a, b: False
            summary = {"system": "swimmer_3", "direction": "x", "outcome": "solved", "efficiency_exact": 0.2}
            sys.setprofile(profile)
            with result_folder_lock(folder):
                publish_folder(folder, lambda tmp: write_unit(tmp, Gait.from_dict(NEW_GAIT), summary, "system: swimmer_3\n"),
                               replace=True)
            sys.setprofile(None)
            os._exit(0)
        except BaseException:
            os._exit(3)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status)


@pytest.mark.parametrize("exchange", [True, pytest.param(False, marks=pytest.mark.slow)], ids=["exchange", "rename-aside"])
def test_a_kill_at_every_step_of_the_publication_leaves_one_whole_result(tmp_path, exchange):
    import shutil

    folder = tmp_path / "D"
    reference = tmp_path / "reference"
    reference.mkdir()
    write_unit(reference, Gait.from_dict(NEW_GAIT), {"system": "swimmer_3"}, "")
    new_hash = hashlib.sha256((reference / "gait.json").read_bytes()).hexdigest()
    shutil.rmtree(reference)
    template = tmp_path / "template"
    old_hash = write_old_unit(template)
    seen = set()
    for k in range(400):
        if folder.exists():
            shutil.rmtree(folder)
        shutil.copytree(template, folder)
        code = publish_killed_at(k, folder, [], exchange)
        assert code in (0, 9), code
        if folder.exists():  # what a reader sees at the instant of the kill
            digest = unit_gait_hash(folder)
        else:  # only between the two renames of the fallback: the old result waits beside it
            assert not exchange
            digest = None
        with result_folder_lock(folder):  # the next run puts things right first
            pass
        digest_after = unit_gait_hash(folder)
        assert digest in (old_hash, new_hash, None) and digest_after in (old_hash, new_hash)
        assert digest is None or digest == digest_after
        assert sorted(p.name for p in tmp_path.iterdir()) == ["D", "template"]
        seen.add(digest_after)
        if code == 0:
            break
    else:
        pytest.fail("the publication never finished")
    assert seen == {old_hash, new_hash} and k > 10  # both outcomes, and many kill points, were exercised


def run_killed(folder: Path, delay: float):
    proc = subprocess.Popen(CLI + ["optimize", "swimmer_3", "--out", str(folder), "--overwrite", "--time-limit", "20"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        proc.wait(timeout=delay)
    except subprocess.TimeoutExpired:
        proc.kill()
    proc.wait()
    return proc.returncode


def sigkill_at_random_points(tmp_path, count, seed):
    rng = random.Random(seed)
    folder = tmp_path / "D"
    old_hash = write_old_unit(folder)
    outcomes = set()
    for _ in range(count):
        run_killed(folder, rng.uniform(0.5, 6.0))
        digest = unit_gait_hash(folder)  # old or new, complete either way
        outcomes.add("old" if digest == old_hash else "new")
        old_hash = digest  # the next kill is over whatever is there now
    return outcomes


def test_sigkill_during_a_run_leaves_one_whole_result(tmp_path):
    sigkill_at_random_points(tmp_path, 2, seed=1)


@pytest.mark.slow
def test_sigkill_at_many_random_points_leaves_one_whole_result(tmp_path):
    sigkill_at_random_points(tmp_path, 15, seed=2)


def run_with_file_size_limit(folder: Path, limit: int):
    def limit_writes():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return subprocess.run(CLI + ["optimize", "swimmer_3", "--out", str(folder), "--overwrite", "--time-limit", "30"],
                          capture_output=True, text=True, preexec_fn=limit_writes, timeout=600,
                          env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})


@pytest.mark.parametrize("limit", [700, pytest.param(1, marks=pytest.mark.slow), pytest.param(300, marks=pytest.mark.slow),
                                   pytest.param(10**7, marks=pytest.mark.slow)])
def test_writes_that_fail_leave_the_old_result_whole(tmp_path, limit):
    """Files may grow to ``limit`` bytes: the new result.json (over 1 kB) cannot be written below 1000."""
    folder = tmp_path / "D"
    old_hash = write_old_unit(folder)
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    run = run_with_file_size_limit(folder, limit)
    lines = run.stderr.strip().splitlines()
    assert "Traceback" not in run.stderr and len(lines) <= 1, run.stderr
    if limit < 1000:
        assert run.returncode == 1, run.stderr
        assert lines[0].startswith("error: ") and "too large" in lines[0].lower(), run.stderr
        assert unit_gait_hash(folder) == old_hash
        assert {p.name: p.read_bytes() for p in folder.iterdir()} == before
    else:  # room enough: the new result, whole
        assert run.returncode in (0, 3, 4), run.stderr
        assert unit_gait_hash(folder) != old_hash
    assert sorted(p.name for p in tmp_path.iterdir()) == ["D"]


def test_two_runs_into_one_folder_cannot_both_win(tmp_path, capsys):
    folder = tmp_path / "D"
    folder.mkdir()
    first = subprocess.Popen(CLI + ["optimize", "swimmer_3", "--out", str(folder), "--time-limit", "60"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = first.stdout.readline()  # printed once the folder is locked and the system loaded
        assert line.startswith("optimising swimmer_3"), (line, first.stderr.read() if first.poll() is not None else "")
        assert lock_path(folder).exists()
        first.send_signal(signal.SIGSTOP)  # hold it there, the lock taken
        try:
            code = main(["optimize", "swimmer_3", "--direction", "theta", "--out", str(folder)])
        finally:
            first.send_signal(signal.SIGCONT)
        err = capsys.readouterr().err.strip()
        assert code == 1 and len(err.splitlines()) == 1 and "another run" in err, err
        out, err_first = first.communicate(timeout=600)
    finally:
        if first.poll() is None:
            first.kill()
    assert first.returncode in (0, 3, 4), err_first
    unit_gait_hash(folder)
    assert json.loads((folder / "result.json").read_text())["direction"] == "x"  # the first run's
    assert sorted(p.name for p in tmp_path.iterdir()) == ["D"]  # no lock file left beside it


# The command line started the way the console script starts it, once the interpreter is up (a
# SIGINT before that meets Python's own start-up, not the tool's), so the delay counts from the
# first line of the tool's import whatever the machine's speed.
STARTED = ("import os, sys; os.write(2, b'interpreter up\\n'); sys.argv = ['drake-geomp', 'systems']; "
           "from drake_geomp.app.cli import main; sys.exit(main())")


def start_and_interrupt(delay: float):
    proc = subprocess.Popen([sys.executable, "-c", STARTED], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)
    assert proc.stderr.readline() == "interpreter up\n"
    try:
        proc.wait(timeout=delay)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


@pytest.mark.parametrize("delay", [0.15, 0.4, 1.0])
def test_ctrl_c_during_start_up_exits_130_in_one_line(delay):
    code, err = start_and_interrupt(delay)
    assert "Traceback" not in err, err
    assert code in (0, 130, -signal.SIGINT), (code, err)
    if code == 130:
        assert err.strip().splitlines() == ["interrupted"], err
