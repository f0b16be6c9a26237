"""Optimal gaits in their principal 2-D subspace on an isometric surface (paper fig. 5).

For each system: PCA of its optimal gait (variance kept and how well the two
components reconstruct the gait, in shape units and in the cost metric), the
CCF of the forward direction projected onto the subspace (flux per metric
area, in the gait's optimal coordinates) and its capture rate (that flux over
the largest attainable through any plane at the point), drawn on the Isomap
embedding of the subspace in the cost metric, with the gait on it, thicker
where slower. Plane points outside the joint limits are marked and left out
of every statistic. The readings of the paper's capture rate are compared
in a second table (``capture_readings``), in optimal and original coordinates.

Gaits are read from ``gaits_folder/SYSTEM.json`` (relative to the repository
unless absolute); a missing gait is an error. Writes ``subspace_SYSTEM.png/.pdf``,
``subspace_analysis.csv``, ``capture_readings.csv`` and the report
``subspace_analysis.md``; ``--publish results`` copies the report and tables
into the results folder and the figures into its ``figures/``.

    python studies/subspace_figures.py --out out/subspace_figures [--publish results]
"""

import dataclasses as dc
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp import UserError
from drake_geomp.analysis import capture_readings, max_plane_comparison, principal_subspace, subspace_maps, summary
from drake_geomp.app import study_main
from drake_geomp.files import path_in, write_provenance, write_table, write_text_atomic
from drake_geomp.geometry import Gait, optimize_coordinates
from drake_geomp.mechanics import cached_system
from drake_geomp.visualization import plot_subspace

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    # Systems to analyse, each with an optimal gait SYSTEM.json in gaits_folder.
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_12", "cassie_full"])
    # Folder of the gaits (relative to the repository unless absolute).
    gaits_folder: str = "results/gaits"
    # Grid points per axis of the plane.
    grid: int = 25
    random_seed: int = 0


def gait_path(config: Config, name: str) -> Path:
    folder = Path(config.gaits_folder)
    path = path_in(folder if folder.is_absolute() else REPO / folder, name, ".json")
    if not path.is_file():
        raise UserError(f"subspace_figures: no gait for {name!r} at {path}; optimise it first or set gaits_folder")
    return path


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    paths = {name: gait_path(config, name) for name in config.systems}
    sources = {name: p.name if p.parent == REPO / "results" / "gaits" else str(p) for name, p in paths.items()}
    write_provenance(output_dir, yaml_dump_typed(config), {"gaits": sources})
    rows, readings = [], []
    for name in config.systems:
        system = cached_system(name)
        gait = Gait.load(paths[name])
        sub = principal_subspace(gait)
        coords = optimize_coordinates(system, gait)
        k = system.direction_index
        maps = subspace_maps(system, gait, sub, k, config.grid, coords=coords)
        rows.append({"system": name, **summary(maps, sub)})
        print(rows[-1], flush=True)
        for frame, c in (("optimal", coords), ("original", None)):
            readings.append({"system": name, "frame": frame, **capture_readings(system, gait, sub, k, c),
                             **max_plane_comparison(system, sub, k, c)})
        plot_subspace(system, gait, maps, output_dir)
    write_table(output_dir, "subspace_analysis", rows)
    write_table(output_dir, "capture_readings", readings)
    write_text_atomic(output_dir / "subspace_analysis.md", report(rows, readings, sources))
    return rows


def _table(rows, columns):
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in rows:
        lines.append("| " + " | ".join(f"{row[c]:.3g}" if isinstance(row[c], float) else str(row[c])
                                       for c in columns) + " |")
    return lines


READINGS = {
    "pca_metric": "PCA plane, metric areas, per point along the gait (the map's definition)",
    "pca_euclidean": "PCA plane, Euclidean areas (largest singular value of D)",
    "pca_over_global_max": "PCA plane over the largest flux anywhere along the gait",
    "pca_over_frobenius": "PCA plane over the CCF magnitude |D|_F / sqrt(2) (metric)",
    "tangent_best": "best plane that contains the gait's tangent (upper bound for any surface it bounds)",
    "surface_local": "the gait's own surface (cone from the centroid), area-weighted local rate",
    "surface_integrated": "|flux through the gait's surface| / integral of the largest flux per metric area",
}

PLANES = {
    "max_plane_overlap": "|det(U^T W)| of the PCA plane U and the plane W of largest flux at the centroid (1 = same)",
    "max_plane_area_ratio": "metric area per rad^2 of the PCA plane over that of W (a loop in W of equal cost is "
                            "sqrt(ratio) times wider in joint angles)",
}


def report(rows, readings, sources) -> str:
    """The markdown report: both tables and the findings, in numbers."""
    out = ["# The optimal gaits in their principal subspace (paper fig. 5)", "",
           "Regenerated by `studies/subspace_figures.py --publish results` from " + ", ".join(
               f"`results/gaits/{s}`" if "/" not in s else f"`{s}`" for s in sources.values())
           + " (forward direction, the gait's optimal coordinates unless stated). Plane points outside the "
           "shape or URDF joint limits are not robot shapes: they are drawn grey/hatched and left out of every "
           "statistic; the `*_outside_limits` columns give the fractions left out.", "",
           "## PCA plane, projected CCF and capture rate", ""]
    cols = list(rows[0])
    out += _table(rows, cols[:10]) + [""] + _table(rows, [cols[0]] + cols[10:]) + [""]
    out += ["- `pca_variance_fraction`: share of the gait's variance (sum of squared singular values) in the plane; "
            "`pca_amplitude_fraction` its square root (RMS |r_proj - c| / RMS |r - c|); `pca_reconstruction`: "
            "1 - RMS |r - r_proj| / RMS |r - c| over the cycle, `_metric` the same in the cost metric.",
            "- `capture_rate_enclosed`: mean over the plane points inside the projected gait; `_along_projection`: "
            "along the projected gait (valid points only); `_at_gait`: at the gait's own shapes, through planes "
            "parallel to the PCA plane (always valid shapes).", "",
            "## Readings of the capture rate", ""]
    out += _table(readings, ["system", "frame"] + list(READINGS) + list(PLANES)) + [""]
    out += [f"- `{key}`: {text}" for key, text in {**READINGS, **PLANES}.items()] + [""]
    out += ["## Findings", ""] + findings(rows, readings)
    return "\n".join(out) + "\n"


def findings(rows, readings):
    lines = []
    for row in rows:
        name = row["system"]
        opt = next(r for r in readings if r["system"] == name and r["frame"] == "optimal")
        best_key = max((key for key in READINGS if key != "tangent_best"), key=lambda key: opt[key])
        over_95 = [key for key in ("pca_variance_fraction", "pca_amplitude_fraction", "pca_reconstruction",
                                   "pca_reconstruction_metric") if row[key] > 0.95]
        lines.append(
            f"- **{name}**: the plane keeps {row['pca_variance_fraction']:.3f} of the variance, "
            f"{row['pca_amplitude_fraction']:.3f} of the RMS amplitude, and reconstructs the gait to "
            f"{row['pca_reconstruction']:.3f} (RMS residual {1 - row['pca_reconstruction']:.3f} of the amplitude; "
            f"{row['pca_reconstruction_metric']:.3f} in the cost metric). Measures above the footnote's 95 %: "
            f"{', '.join(over_95) or 'none'}. {100 * row['grid_outside_limits']:.0f} % of the grid, "
            f"{100 * row['enclosed_outside_limits']:.0f} % of the points inside the projected gait and "
            f"{100 * row['projection_outside_limits']:.0f} % of the projected gait lie outside the limits "
            f"(the grid by up to {row['grid_limit_excess_rad']:.2f} rad, the projection by up to "
            f"{row['projection_limit_excess_rad']:.2f} rad). Capture rate on the valid "
            f"plane {row['capture_rate_min']:.3f} to {row['capture_rate_max']:.3f}, mean "
            f"{row['capture_rate_enclosed']:.3f} inside the gait, {row['capture_rate_at_gait']:.3f} at the "
            f"gait's shapes. Of the readings of the PCA plane and the gait's surface, the largest is `{best_key}` = {opt[best_key]:.3f}; the map's own "
            f"definition gives {opt['pca_metric']:.3f} along the gait.")
    lines += ["", "The paper defines the right panel as \"the ratio between the captured CCF flux per metric in "
              "the 2D subspace and the maximum attainable CCF flux per metric in the original space\", drawn as a "
              "map over the subspace: that is `pca_metric` (the map of `subspace_maps`) read per point, with the "
              "maximum over all 2-planes at the same point; its summary over the region the gait covers is "
              "`capture_rate_enclosed`. Every reading is at most 1 by construction and none is clipped; none "
              "uses a point outside the limits."]
    measures = ("pca_variance_fraction", "pca_amplitude_fraction", "pca_reconstruction", "pca_reconstruction_metric")
    everywhere = [m for m in measures if all(row[m] > 0.95 for row in rows)]
    lines += ["", "The footnote's \"can reconstruct over 95 % of the original gait\" holds for every system as: "
              + (", ".join(f"`{m}`" for m in everywhere) or "no measure") + " (see the table for the others)."]
    for row in rows:
        opt = next(r for r in readings if r["system"] == row["system"] and r["frame"] == "optimal")
        verdict = "supports" if row["capture_rate_enclosed"] >= 0.5 else "does not support"
        lines += ["", f"**{row['system']}**: a mean capture rate of {row['capture_rate_enclosed']:.2f} inside the gait "
                  f"({opt['pca_metric']:.2f} along it, at most {row['capture_rate_max']:.2f} on the valid plane) "
                  f"{verdict} the paper's \"captures a large portion of the maximum attainable CCF flux\" under "
                  f"the paper's own definition; the flux through the gait's own surface (`surface_integrated`, "
                  f"{opt['surface_integrated']:.2f} of the largest attainable) "
                  f"{'agrees' if (opt['surface_integrated'] >= 0.5) == (verdict == 'supports') else 'disagrees'}. "
                  f"The plane of largest flux at the centroid overlaps the PCA plane by "
                  f"{opt['max_plane_overlap']:.3f} and has {opt['max_plane_area_ratio']:.3g} times less metric area "
                  f"per rad^2: a loop there with the gait's metric cost would be about "
                  f"{np.sqrt(opt['max_plane_area_ratio']):.2g} times wider in joint angles."]
    lines += ["", "The capture rate is a local ratio per unit metric area: it favours planes of directions that are "
              "cheap in the cost metric whether or not a loop of useful metric area in them fits inside the joint "
              "limits, so a low value does not by itself show that a gait is suboptimal."]
    return lines


def inputs(config: Config) -> list:
    """The gaits the study reads."""
    return [gait_path(config, name) for name in config.systems]


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/subspace_figures", options={"--gaits": dict(dest="gaits_folder", help="folder of the gaits SYSTEM.json (default: results/gaits)")}, inputs=inputs)


if __name__ == "__main__":
    main()
