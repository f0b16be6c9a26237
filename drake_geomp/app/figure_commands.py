"""Files made from a gait: ``animate`` (a Meshcat animation as HTML) and ``plot`` (connection and CCF, or the principal subspace)."""

from __future__ import annotations

from pathlib import Path

from ..errors import UserError
from ..files import input_files
from ..files.output_paths import check_new_outputs, check_output_dir, check_output_file, path_in, refuse_inputs
from .arguments import int_in, run_inputs

# Largest grid of the plot command per axis, and most animation cycles.
MAX_GRID = 200
MAX_CYCLES = 100


# What each number of the subspace summary (analysis.subspace_analysis.summary) measures.
SUBSPACE_MEANINGS = {
    "pca_variance_fraction": "share of the gait's variance in its principal plane",
    "pca_amplitude_fraction": "RMS amplitude kept by the projection (square root of the above)",
    "pca_reconstruction": "1 - RMS distance of the gait from its projection, over its RMS size",
    "pca_reconstruction_metric": "the same, measured in the cost metric",
    "grid_outside_limits": "share of the plotted plane outside the joint limits",
    "enclosed_outside_limits": "share of the area the projected gait encloses outside the limits",
    "projection_outside_limits": "share of the projected gait outside the limits",
    "projection_limit_excess_rad": "largest excess of the projected gait over a limit [rad]",
    "grid_limit_excess_rad": "largest excess over a limit anywhere on the plotted plane [rad]",
    "capture_rate_min": "least capture rate on the plane (|flux through it| / the largest flux through any plane there)",
    "capture_rate_max": "largest capture rate on the plane",
    "capture_rate_enclosed": "mean capture rate inside the projected gait",
    "capture_rate_along_projection": "mean capture rate along the projected gait",
    "capture_rate_at_gait": "mean capture rate at the gait's own shapes",
    "ccf_enclosed_over_grid": "mean |projected CCF| inside the gait over its mean on the plane",
}


def summary_table(numbers: dict) -> list:
    """The subspace summary as an aligned table: name, value, what it measures."""
    width = max(len(name) for name in numbers)
    lines = [f"  {'quantity'.ljust(width)}  {'value':>10}  meaning"]
    for name, value in numbers.items():
        lines.append(f"  {name.ljust(width)}  {value:>10.4g}  {SUBSPACE_MEANINGS.get(name, '')}")
    return lines


def cmd_animate(args):
    from ..geometry.displacement import check_usable_gait
    from ..geometry.gait import Gait
    from ..mechanics.systems import load_system
    from ..visualization.animation import record_gait_html

    out = check_output_file(args.out, suffix=".html", inputs=run_inputs(args), overwrite=args.overwrite)
    system = load_system(args.system)
    gait = Gait.load(args.gait)
    refuse_inputs([out], input_files.inputs_read())  # the URDF too, now that it is known
    check_usable_gait(system, gait, args.gait)
    path = record_gait_html(system, gait, out, cycles=args.cycles, title=f"{system.name}: {Path(args.gait).name}")
    print(f"{system.name}: wrote {path} (open it in a browser; it plays offline)")


def cmd_plot(args):
    from ..geometry.displacement import check_usable_gait
    from ..geometry.gait import Gait
    from ..mechanics.systems import load_system
    from ..visualization.plotting import plot_connection_ccf, plot_subspace

    out = check_output_dir(args.out, inputs=run_inputs(args))
    system = load_system(args.system)
    gait = Gait.load(args.gait)
    stem = path_in(out, f"{'connection_ccf' if args.kind == 'connection' else 'subspace'}_{system.name}")
    figures = [stem.with_name(stem.name + ext) for ext in (".png", ".pdf")]
    check_new_outputs(figures, args.overwrite, run_inputs(args) + sorted(input_files.inputs_read()))
    check_usable_gait(system, gait, args.gait)
    if args.kind == "connection":
        if system.n != 2:
            raise UserError(f"{system.name} has {system.n} shape variables; the connection/CCF plot needs 2 (use 'plot subspace')")
        plot_connection_ccf(system, gait, out, args.grid)
        print(f"{system.name}: wrote {figures[0]} and .pdf")
    else:
        from ..analysis.subspace_analysis import principal_subspace, subspace_maps, summary
        from ..geometry.coordinate_optimization import optimize_coordinates

        sub = principal_subspace(gait)
        maps = subspace_maps(system, gait, sub, system.direction_index, args.grid, coords=optimize_coordinates(system, gait))
        plot_subspace(system, gait, maps, out)
        print(f"{system.name}: wrote {figures[0]} and .pdf")
        print("\n".join(summary_table(summary(maps, sub))))


def add_figure_commands(sub) -> None:
    """animate, plot: files made from a gait."""
    p = sub.add_parser("animate", help="Meshcat animation of a gait as self-contained HTML",
                       description="Record the robot running the gait for a few cycles (body moving as the "
                                   "reconstruction says) and save a Meshcat HTML file that plays offline.")
    p.add_argument("system", help="a shipped system name, swimmer_N (N links, 3 to 201), or the path of a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file")
    p.add_argument("--out", required=True, help="output .html file")
    p.add_argument("--cycles", type=int_in(1, MAX_CYCLES), default=3, help=f"periods to record, 1 to {MAX_CYCLES}")
    p.add_argument("--overwrite", action="store_true", help="replace the output file if it exists")
    p.set_defaults(func=cmd_animate)

    p = sub.add_parser("plot", help="figures of a gait: connection and CCF, or its principal subspace",
                       description="'connection': the forward connection field and CCF over shape space in the "
                                   "gait's optimal coordinates (2 shape variables). 'subspace': the gait in its "
                                   "principal 2-D subspace on an isometric surface, coloured by projected CCF and "
                                   "capture rate (any n).")
    p.add_argument("kind", choices=["connection", "subspace"])
    p.add_argument("system", help="a shipped system name, swimmer_N (N links, 3 to 201), or the path of a system .yaml")
    p.add_argument("--gait", required=True, help="gait JSON file")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--grid", type=int_in(2, MAX_GRID), default=25, help=f"grid points per axis, 2 to {MAX_GRID}")
    p.add_argument("--overwrite", action="store_true", help="replace figures of the same name in the output folder")
    p.set_defaults(func=cmd_plot)
