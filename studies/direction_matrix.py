"""Every system in every direction: how each `drake-geomp optimize` run ends.

For each system (the shipped ones and a generated ``swimmer_N``) and each
direction of its group (x, y, theta; roll, pitch, yaw), ``optimize`` is run
as a user runs it, in its own process, from the default seed (``--init
curvature``: the best loop read off the direction's curvature, or the
reference gait) and from one other seed (``--init circle``, the reference
gait), each with a time limit. Every cell must end in one of three ways:

- solved (exit 0);
- a saved gait that breaks a named constraint (exit 4), or the time limit
  (exit 3, the best gait saved);
- a refusal with a true reason (exit 1): the direction is closed by the
  system's structure, or no gait meets the constraints.

Exit 2 (an internal error) and a run that outlives its limit (killed after
``Config.kill_after`` more seconds) are failures of the tool and are
marked so. Writes ``direction_matrix.csv/.md`` (system, direction, seed,
exit, outcome, efficiency in the gait's own optimal coordinates, time,
starts, reason) and each run's folder under ``cells/``; the table is
rewritten after every cell, so an interrupted study keeps what it has.
``--publish results`` copies the table into the results folder. Cells
run ``Config.workers`` at a time, each in its own process.

    python studies/direction_matrix.py --out out/direction_matrix [--systems swimmer_3 ...] [--publish results]
"""

import dataclasses as dc
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app import study_main
from drake_geomp.files import path_in, write_provenance, write_table
from drake_geomp.mechanics import COMPONENT_LABELS, load_system

DIRECTIONS = {"SE2": ("x", "y", "theta"), "SO3": ("roll", "pitch", "yaw")}
SEEDS = {"default": ["--init", "curvature"], "reference": ["--init", "circle"]}
# What each exit status means in the table.
ENDINGS = {0: "solved", 1: "refused", 2: "INTERNAL ERROR", 3: "time limit", 4: "constraint violated",
           130: "interrupted", 143: "terminated"}


@dc.dataclass
class Config:
    # Smallest first (a study cut short has the most cells).
    systems: List[str] = dc.field(default_factory=lambda: [
        "swimmer_3", "inertial_swimmer_3", "kinematic_snake_3", "diff_drive_3wheel", "cassie_reduced",
        "kinematic_snake_5", "swimmer_5", "swimmer_6", "swimmer_9", "cassie_full", "swimmer_12", "space_snake_20"])
    seeds: List[str] = dc.field(default_factory=lambda: ["default", "reference"])
    # Wall-time limit of each run [s] (optimize --time-limit), and the grace
    # after it before the run counts as hung and is killed.
    time_limit: float = 180.0
    kill_after: float = 60.0
    # Cells run at once (each optimize is one process; on a 2-core machine, 2).
    workers: int = 2
    random_seed: int = 0


def _reason(code: int, summary: dict, stderr: str) -> str:
    """One line: why the run ended as it did."""
    lines = [line for line in stderr.splitlines() if line.strip()]
    if code in (1, 2) and lines:
        return lines[-1].removeprefix("error: ")[:400]
    parts = [v["message"] for v in summary.get("violations", [])] + list(summary.get("boundaries", []))
    if not summary.get("violations"):  # an ending that is not "solved" and breaks nothing says why
        if summary.get("outcome") == "not converged":
            parts.insert(0, f"the solver did not converge ({summary.get('status', '')}); the saved gait meets every "
                            "constraint")
        elif summary.get("outcome") == "time limit":
            parts.insert(0, f"the time limit ran out after {summary.get('evaluations', '?')} evaluations; the best "
                            "gait so far is saved and meets every constraint")
    return "; ".join(parts)[:400]


def run_cell(system: str, direction: str, seed: str, folder: Path, config: Config) -> dict:
    """One optimize run in its own process; its row of the table."""
    command = [sys.executable, "-m", "drake_geomp.cli", "optimize", system, "--direction", direction,
               *SEEDS[seed], "--time-limit", str(config.time_limit), "--out", str(folder), "--overwrite", "--json"]
    start = time.perf_counter()
    try:
        done = subprocess.run(command, capture_output=True, text=True,
                              timeout=config.time_limit + config.kill_after, env={**os.environ})
        code, stdout, stderr = done.returncode, done.stdout, done.stderr
    except subprocess.TimeoutExpired as e:
        code, stdout, stderr = -9, "", f"HUNG: no end {config.kill_after:g} s after its time limit ({e.timeout:g} s)"
    elapsed = time.perf_counter() - start
    try:
        summary = json.loads(stdout) if stdout.strip() else {}
    except ValueError:
        summary = {}
    if not summary and (folder / "result.json").is_file():
        summary = json.loads((folder / "result.json").read_text())
    starts = summary.get("starts") or {}
    return {"system": system, "direction": direction, "seed": seed, "exit": code,
            "ending": ENDINGS.get(code, "HUNG" if code == -9 else f"exit {code}"),
            "outcome": summary.get("outcome", ""), "efficiency": summary.get("efficiency_exact", ""),
            "time_s": round(elapsed, 1), "evaluations": summary.get("evaluations", ""),
            "starts_agreed": f"{starts['agreed']}/{starts['count']}" if starts else "",
            "reason": _reason(code, summary, stderr)}


def run(config: Config, output_dir: Path) -> list:
    """Every cell, ``config.workers`` at a time (each is its own process); the table in the cells' order."""
    from concurrent.futures import ThreadPoolExecutor

    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    cells = []
    for name in config.systems:
        system = load_system(name)
        for k, direction in enumerate(DIRECTIONS[system.config.group]):
            for seed in config.seeds:
                cells.append((name, direction, seed, COMPONENT_LABELS[system.config.group][k]))
    done = {}

    def one(cell):
        name, direction, seed, label = cell
        row = run_cell(name, direction, seed, path_in(output_dir / "cells", f"{name}_{direction}_{seed}"), config)
        print(f"{name:20s} {direction:6s} ({label}) {seed:9s} {row['ending']:20s} "
              f"{row['efficiency'] if row['efficiency'] != '' else '':<12} {row['time_s']:7.1f} s  "
              f"{row['reason'][:100]}", flush=True)
        return cell, row

    with ThreadPoolExecutor(max_workers=max(config.workers, 1)) as pool:
        for cell, row in pool.map(one, cells):
            done[cell] = row
            write_table(output_dir, "direction_matrix", [done[c] for c in cells if c in done])
    return [done[c] for c in cells]


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/direction_matrix", options={
        "--systems": dict(nargs="*", help="systems (default: every shipped one and swimmer_5)"),
        "--seeds": dict(nargs="*", choices=sorted(SEEDS), help="seeds (default: both)"),
        "--time-limit": dict(type=float, help="time limit of each run [s]")})


if __name__ == "__main__":
    main()
