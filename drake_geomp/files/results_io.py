"""Writing results: atomic files, tables, figures, and provenance.

Every study's output folder gets ``provenance.json`` (package version, git
commit, Drake version, command, time) and the resolved config
``config.yaml`` next to the results, so a run can be reproduced. ``publish``
copies a study's results into the repository's results folder under the
names the study wrote (tables at the top, figures in ``figures/``, gaits in
``gaits/``) and records there, in ``provenance/STUDY.json``, which study
wrote each file, its SHA-256, the commit, the date, the Drake version and
the inputs read, beside the resolved config ``provenance/STUDY.yaml``
(rerun with ``--config`` on that file). Files are written to a temporary
name and renamed into place, so an interrupted run never leaves a
half-written file.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, Iterable, List, Sequence

from ..errors import UserError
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


def results_layout(output_dir) -> Dict[str, str]:
    """The files of a study's latest run and their names in a results folder.

    Returns {path in ``output_dir``: path in the results folder}: tables
    (``*.md``, ``*.csv``) under their own names, PNG figures in
    ``figures/``, each optimised gait ``SYSTEM/gait.json`` as
    ``gaits/SYSTEM.json``. Files older than the run's ``provenance.json``
    (left by an earlier run) are not the run's and are left out, as are
    PDFs, recordings and per-run details, which stay in the output folder.
    """
    output_dir = Path(output_dir)
    start = (output_dir / "provenance.json").stat().st_mtime
    layout = {}
    for path in sorted(output_dir.iterdir()):
        if path.is_dir() and (path / "family.json").is_file():  # a gait family (app/family_runs.py)
            for src, dst in family_layout(path).items():
                if src.is_file() and src.stat().st_mtime >= start:
                    layout[src.relative_to(output_dir).as_posix()] = dst
            continue
        if path.is_dir():
            path, dst = path / "gait.json", f"{GAITS}/{path.name}.json"
        elif path.suffix in (".md", ".csv"):
            dst = path.name
        elif path.suffix == ".png":
            dst = f"{FIGURES}/{path.name}"
        else:
            continue
        if path.is_file() and path.stat().st_mtime >= start:
            layout[path.relative_to(output_dir).as_posix()] = dst
    return layout


def family_layout(folder: Path) -> Dict[Path, str]:
    """A family folder's figure and gaits, and their names in a results folder: ``figures/family_NAME.png``,
    ``gaits/families/NAME/`` (the starting optimum and each member)."""
    name = folder.name
    out = {folder / "family.png": f"{FIGURES}/family_{name}.png",
           folder / "optimum.json": f"{GAITS}/families/{name}/optimum.json"}
    for member in sorted((folder / "members").glob("*.json")):
        out[member] = f"{GAITS}/families/{name}/{member.name}"
    return out


def _portable(path, results_dir) -> str:
    """A path as it should be recorded: relative to the results folder or the repository, never absolute."""
    path = Path(path).resolve()
    for base in (Path(results_dir).resolve(), Path(__file__).resolve().parents[2]):
        if path.is_relative_to(base):
            return path.relative_to(base).as_posix()
    return path.name


def publish(study: str, output_dir, results_dir, inputs: Iterable = ()) -> Dict[str, str]:
    """Copy a study's results from its output folder into ``results_dir``, with their provenance.

    ``output_dir`` holds the study's run (``provenance.json`` and
    ``config.yaml`` written when it started); ``inputs`` are the files the
    study read (e.g. gaits), recorded with their SHA-256. Writes
    ``results_dir/provenance/STUDY.json`` and ``STUDY.yaml`` (the resolved
    config). Files it published before and no longer writes are left as
    they are (``tests/test_results.py`` reports them: no study's record
    lists them). Returns the layout {source: destination}.
    """
    output_dir, results_dir = Path(output_dir), Path(results_dir)
    if not (output_dir / "provenance.json").is_file():
        raise UserError(f"{output_dir}: no provenance.json, so no finished run of study {study!r} to publish; "
                        f"run the study with --out {output_dir} first")
    layout = results_layout(output_dir)
    files = {}
    for src, dst in layout.items():
        write_atomic(results_dir / dst, lambda tmp, src=src: shutil.copyfile(output_dir / src, tmp))
        files[dst] = {"source": src, "sha256": sha256(results_dir / dst)}
    record = {"study": study, **json.loads((output_dir / "provenance.json").read_text()),
              "config": f"{PROVENANCE}/{study}.yaml",
              "inputs": {_portable(p, results_dir): sha256(p) for p in sorted(map(Path, inputs))},
              "files": files}
    # The config a rerun was given (--config results/provenance/STUDY.yaml) is rewritten in place: allowed.
    write_text_atomic(results_dir / PROVENANCE / f"{study}.yaml", (output_dir / "config.yaml").read_text(),
                      allow_input=True)
    write_json_atomic(results_dir / PROVENANCE / f"{study}.json", record)
    return layout


def gait_files(folder) -> List[Path]:
    """The gaits ``SYSTEM.json`` in ``folder`` (relative to the repository), or none if it is empty or missing."""
    if not folder:
        return []
    return sorted((Path(__file__).resolve().parents[2] / folder).glob("*.json"))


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
