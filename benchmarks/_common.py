"""What the benchmark scripts share: growth exponents, timing, provenance, tables, figures, peak memory.

Each benchmark writes ``STEM.md`` (a provenance note, its tables, the
fitted exponents and its target checks as measured numbers) and
``STEM.png`` (a log-log figure) into its output folder, each atomically.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

# One BLAS thread unless the caller says otherwise: on a machine whose cores
# are shared, a multi-threaded BLAS waits for busy cores and small products
# take 10 to 100 times longer, which would measure the load, not the code.
# Set before numpy loads its BLAS (import this module first); child
# processes inherit it.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import numpy as np  # noqa: E402

from drake_geomp.files import (  # noqa: E402
    git_commit,  # noqa: E402
    write_atomic,
    write_text_atomic,
)

REPO = Path(__file__).resolve().parents[1]
# Where the full runs publish, and where ``--quick`` writes unless told otherwise.
RESULTS = REPO / "results" / "benchmarks"
QUICK_OUT = REPO / "out" / "benchmarks_quick"


def fit_exponent(n, t) -> float:
    """p of the least-squares fit t ~ C n^p (a line in log-log)."""
    n, t = np.asarray(n, float), np.asarray(t, float)
    if len(n) < 2:
        return float("nan")
    return float(np.polyfit(np.log(n), np.log(t), 1)[0])


def best_time(fn, repeats: int) -> float:
    """The least processor time [s] of ``repeats`` calls.

    Processor time, not wall time: with one BLAS thread it is the work done,
    which other processes on a shared machine do not inflate.
    """
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return min(times)


def peak_rss_mib() -> float:
    """This process's peak resident memory [MiB] (VmHWM), or NaN where /proc is missing."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def machine_state() -> dict:
    """Cores, load average and the code's commit, read when a benchmark starts."""
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    return {"cores": os.cpu_count(), "load": load, "time_utc": time.strftime("%Y-%m-%d %H:%M:%SZ", time.gmtime()),
            "commit": git_commit()}


def provenance_note(state: dict, argv=None) -> str:
    """A markdown paragraph: commit, date, machine, load at start, command, and what the timings mean."""
    from importlib.metadata import version

    argv = sys.argv[1:] if argv is None else argv
    command = " ".join([f"python benchmarks/{Path(sys.argv[0]).name}", *map(_repo_relative, argv)])
    load = ", ".join(f"{x:.2f}" for x in state["load"])
    return (f"Commit {state['commit']}, run {state['time_utc']} on {platform.machine()} with {state['cores']} cores "
            f"(load average {load} at start; the machine is shared with other work, so wall times are noisy and "
            f"the ratios and exponents measured within one run are the figures to compare), Python "
            f"{platform.python_version()}, Drake {version('drake')}, numpy {np.__version__}, "
            f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}. Command: `{command}`.\n")


def _repo_relative(arg: str) -> str:
    """An absolute path argument as the path from the checkout's root (any checkout's tables read the same)."""
    path = Path(arg)
    if path.is_absolute():
        parts = path.parts
        # The folder that holds benchmarks/ and results/: this checkout or another one of the project.
        for i in range(len(parts) - 1, 0, -1):
            if parts[i] == "results":
                return Path(*parts[i:]).as_posix()
        return path.name
    return arg


def cell(v) -> str:
    """One value as a table cell: a float to 4 significant digits (NaN empty), anything else as text."""
    if isinstance(v, (float, np.floating)):
        return "" if np.isnan(v) else f"{v:.4g}"
    return str(v)


def markdown_table(columns, rows) -> str:
    """A markdown table of row dicts, the columns in the order given."""
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(row.get(c, "")) for c in columns) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def parse_markdown_table(text: str, first_header: str):
    """The rows (dicts of strings) of the first table in ``text`` whose first column is ``first_header``."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[0] == first_header:
            rows = []
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                rows.append(dict(zip(cells, (c.strip() for c in row.strip().strip("|").split("|")))))
            return rows
    raise ValueError(f"no table whose first column is {first_header!r}")


def check_line(name: str, measured: str, passed: bool) -> str:
    """One target check as a markdown list item: what was measured, pass or fail."""
    return f"- {name}: {measured}: **{'pass' if passed else 'fail'}**\n"


def write_markdown(out_dir, stem: str, text: str) -> Path:
    path = Path(out_dir) / f"{stem}.md"
    write_text_atomic(path, text)
    return path


def save_png(fig, out_dir, stem: str) -> Path:
    path = Path(out_dir) / f"{stem}.png"
    write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=130, bbox_inches="tight", format="png"))
    pyplot().close(fig)
    return path


def pyplot():
    """matplotlib.pyplot with a file backend (benchmarks draw no windows)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def loglog_axes(title: str, ylabel: str):
    """A figure and axes for time against n, both logarithmic."""
    fig, ax = pyplot().subplots(figsize=(7.0, 4.6))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("shape variables n")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=11)
    ax.grid(True, which="both", alpha=0.25)
    return fig, ax


def reference_slope(ax, n, anchor_n, anchor_t, exponent: float, style: str = "k--") -> None:
    """A thin line t = anchor_t (n / anchor_n)^exponent over the range of n."""
    n = np.array([min(n), max(n)], float)
    ax.plot(n, anchor_t * (n / anchor_n) ** exponent, style, lw=1, alpha=0.6, label=f"reference slope n^{exponent:g}")


def set_n_ticks(ax, n) -> None:
    ax.set_xticks(list(n))
    ax.set_xticklabels([str(v) for v in n])
    ax.minorticks_off()

