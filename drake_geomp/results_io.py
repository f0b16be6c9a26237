"""Writing results: atomic files, tables, figures, and provenance.

Every results folder gets ``provenance.json`` (package version, git commit,
command, time) and the resolved config next to the results, so a run can be
reproduced. Files are written to a temporary name and renamed into place,
so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import csv
import io
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List, Sequence

from .atomic_files import write_atomic, write_json_atomic, write_text_atomic


def git_commit() -> str:
    """The commit of the source tree this package runs from, or "unknown"."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=10)
        if out.returncode == 0:
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                                   capture_output=True, text=True, timeout=10).stdout.strip()
            return out.stdout.strip() + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


def provenance(extra: Dict | None = None) -> Dict:
    from . import __version__

    info = {"package": "drake_geomp", "version": __version__, "git_commit": git_commit(),
            "command": " ".join(Path(sys.argv[0]).name.split() + sys.argv[1:]),
            "time_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    try:
        import pydrake

        info["drake"] = getattr(pydrake, "__version__", "unknown")
    except ImportError:
        pass
    info.update(extra or {})
    return info


def write_provenance(output_dir, config_yaml: str, extra: Dict | None = None) -> None:
    """provenance.json and config.yaml (the resolved config) in ``output_dir``."""
    write_json_atomic(Path(output_dir) / "provenance.json", provenance(extra))
    write_text_atomic(Path(output_dir) / "config.yaml", config_yaml)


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
    write_text_atomic(Path(output_dir) / f"{stem}.csv", buf.getvalue())
    md = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in rows:
        md.append("| " + " | ".join(_fmt(row.get(c, "")) for c in columns) + " |")
    write_text_atomic(Path(output_dir) / f"{stem}.md", "\n".join(md) + "\n")


def save_figure(fig, output_dir, stem: str) -> List[Path]:
    """PNG and PDF of a matplotlib figure, atomically."""
    out = []
    for ext in ("png", "pdf"):
        path = Path(output_dir) / f"{stem}.{ext}"
        write_atomic(path, lambda tmp, ext=ext: fig.savefig(tmp, dpi=150, bbox_inches="tight", format=ext))
        out.append(path)
    return out


def study_parser(doc: str, default_out: str):
    """The argument parser every study shares: --out (checked before any work) and --config (YAML overriding its Config)."""
    import argparse

    from .arguments import OutputFolderParser

    parser = OutputFolderParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default=default_out, help="output folder")
    parser.add_argument("--config", help="YAML file overriding the Config fields")
    return parser


def study_config(schema, args, **overrides):
    """The study's Config: defaults, then the --config file, then any non-empty command-line overrides."""
    from pydrake.common.yaml import yaml_load_typed

    config = yaml_load_typed(schema=schema, filename=args.config, defaults=schema()) if args.config else schema()
    for key, value in overrides.items():
        if value:
            setattr(config, key, value)
    return config

