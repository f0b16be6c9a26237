"""Writing results: tables, figures, and provenance.

Every run's output folder gets ``provenance.json`` (package version, git
commit, Drake version, command, time) and the resolved config
``config.yaml`` next to the results, so a run can be reproduced. Files are
written to a temporary name and renamed into place, so an interrupted run
never leaves a half-written file. Publishing a study's results into a
results folder is ``app/study_runs.py``.
"""

from __future__ import annotations

import csv
import hashlib
import io
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List, Sequence

from .atomic_files import write_atomic, write_json_atomic, write_text_atomic
from .output_paths import path_in

# Tables at the top of a results folder, figures and gaits in these subfolders.
FIGURES, GAITS, PROVENANCE = "figures", "gaits", "provenance"


def git_commit() -> str:
    """The commit of the source tree this package runs from, "+dirty" if its code differs, or "unknown".

    Changes under ``results/`` do not count: a study that rewrites results
    leaves the code it ran unchanged.
    """
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=10)
        if out.returncode == 0:
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ":/",
                                    ":(top,exclude)results"], cwd=here,
                                   capture_output=True, text=True, timeout=10).stdout.strip()
            return out.stdout.strip() + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


def _versions() -> Dict[str, str]:
    """Installed versions of Drake (the ``drake`` distribution; pydrake has no __version__) and the numeric stack."""
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": sys.version.split()[0]}
    for dist in ("drake", "numpy", "scipy", "matplotlib"):
        try:
            out[dist] = version(dist)
        except PackageNotFoundError:
            out[dist] = "unknown"
    return out


def provenance(extra: Dict | None = None) -> Dict:
    """Package version, git commit, command, UTC time and the versions of Drake and the numeric stack."""
    from .. import __version__

    info = {"package": "drake_geomp", "version": __version__, "git_commit": git_commit(),
            "command": " ".join(Path(sys.argv[0]).name.split() + [_relative_argument(a) for a in sys.argv[1:]]),
            "time_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    info.update(_versions())
    info.update(extra or {})
    return info


def _relative_argument(text: str) -> str:
    """A command-line argument as recorded: a path inside the working folder relative to it (a record never
    holds a path of the machine it ran on); anything else as given."""
    if not os.path.isabs(text):
        return text
    try:
        return Path(text).resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return Path(text).name


def write_provenance(output_dir, config_yaml: str, extra: Dict | None = None) -> None:
    """provenance.json and config.yaml (the resolved config) in ``output_dir``."""
    write_json_atomic(Path(output_dir) / "provenance.json", provenance(extra))
    write_text_atomic(Path(output_dir) / "config.yaml", config_yaml)


def sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def write_table(output_dir, stem: str, rows: List[Dict], columns: Sequence[str] | None = None) -> None:
    """``stem.csv`` and ``stem.md`` from a list of row dicts."""
    if columns is None:  # every key that appears, in first-seen order
        columns = list(dict.fromkeys(key for row in rows for key in row))
    columns = list(columns)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})
    write_text_atomic(path_in(output_dir, stem, ".csv"), buf.getvalue())
    md = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in rows:
        md.append("| " + " | ".join(_fmt(row.get(c, "")) for c in columns) + " |")
    write_text_atomic(path_in(output_dir, stem, ".md"), "\n".join(md) + "\n")


def save_figure(fig, output_dir, stem: str) -> List[Path]:
    """PNG and PDF of a matplotlib figure, atomically (``stem`` may hold a name from a file: see safe_name)."""
    out = []
    for ext in ("png", "pdf"):
        path = path_in(output_dir, stem, f".{ext}")
        write_atomic(path, lambda tmp, ext=ext: fig.savefig(tmp, dpi=150, bbox_inches="tight", format=ext))
        out.append(path)
    return out
