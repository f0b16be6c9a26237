"""``drake-geomp explore``: the live explorer's page on localhost, until Quit, Ctrl-C or ``--duration``."""

from __future__ import annotations

from pathlib import Path

from ..errors import UserError
from ..files.output_paths import check_output_file, safe_name
from ..files.shipped_results import shipped_gait, shipped_results_folder


def starting_gait(system, gait_file):
    """The gait file, else the shipped optimised gait of this system, else its reference gait."""
    from ..geometry.displacement import check_usable_gait
    from ..geometry.gait import Gait
    from ..optimization.gait_library import reference_gait

    if gait_file:
        gait = Gait.load(gait_file)
        check_usable_gait(system, gait, gait_file)
        return gait, gait_file
    shipped = shipped_gait(system.name)  # package data: found after any install
    if shipped is not None:
        return Gait.load(shipped), f"the shipped gait {shipped.name}"
    return reference_gait(system), "the reference gait"


def shipped_families(system_name: str) -> dict:
    """Label -> file of every member of the system's shipped families (none if no results ship)."""
    from ..visualization.explorer_library import family_members

    folder = shipped_results_folder()
    return family_members(folder / "gaits" / "families", system_name) if folder is not None else {}


PAGE_PORT = 7500  # the page's first port tried when none is given


def first_free_port(start: int, tries: int = 100) -> int:
    """The first port from ``start`` that is free on localhost now."""
    import socket

    for port in range(start, start + tries):
        with socket.socket() as s:
            try:
                s.bind(("localhost", port))
            except OSError:
                continue
            return port
    raise UserError(f"no free port on localhost from {start} to {start + tries - 1}; give one with --port")


def open_meshcat(port):
    """Drake's Meshcat on localhost at ``port`` (None: the first free port from 7000)."""
    from pydrake.geometry import Meshcat, MeshcatParams

    params = MeshcatParams(host="localhost")
    if port:
        params.port = port
    try:
        return Meshcat(params)
    except RuntimeError as e:
        first = " ".join(str(e).split())
        raise UserError(f"--port {port}: Meshcat could not listen there ({first}); choose another port") from None


def cmd_explore(args) -> int:
    from ..files.input_files import inputs_read
    from ..files.output_paths import refuse_inputs
    from ..mechanics.systems import load_system
    from ..visualization.explorer import Explorer
    from ..visualization.explorer_library import load_plan
    from ..visualization.explorer_server import ExplorerServer, bokeh_missing
    from .arguments import run_inputs

    missing = bokeh_missing()
    if missing:
        raise UserError(missing)
    save = args.save or f"{safe_name(Path(args.system).stem)}_explored.json"
    save = check_output_file(save, "--save", suffix=".json", inputs=run_inputs(args), overwrite=args.overwrite)
    system = load_system(args.system)
    gait, source = starting_gait(system, args.gait)
    plans = {Path(p).parent.name + "/" + Path(p).name: load_plan(p, system) for p in args.plan or []}
    refuse_inputs([save], inputs_read(), "--save")
    port = args.port or first_free_port(PAGE_PORT)
    meshcat = open_meshcat(None)
    explorer = Explorer(system, gait, meshcat, save, system_source=args.system)
    server = ExplorerServer(explorer, port, source=f"gait: {source}",
                            families=shipped_families(system.name), plans=plans)
    print(f"{system.name}: exploring {source} at http://localhost:{port}/ (open it in a browser; the robot's "
          f"view is Meshcat's, at {meshcat.web_url()}; Quit or Ctrl-C ends; Save gait writes {save})", flush=True)
    server.run(duration=args.duration)
    print(f"explorer closed; last status: {explorer.status.lstrip('! ')}")
    return 0


def add_explore_command(sub, nonnegative_float, int_in) -> None:
    p = sub.add_parser("explore", help="live explorer in the browser (a page on localhost)",
                       description="Serve a live page on localhost (needs Bokeh: pip install "
                                   "'drake_geomp[explore]'): the robot in Drake's Meshcat beside shape-space "
                                   "views (the connection's vector fields, the curvature D(-A) and the metric, "
                                   "in the original body frame or the gait's optimal coordinates; for more than "
                                   "two shape variables in the gait's principal plane or two chosen variables), "
                                   "the gait drawn on them with its loop points to drag, the displacement over "
                                   "the cycle (exact, BVI, cBVI, Magnus order 3), the efficiency and heading in "
                                   "each frame, the constraint status, shape and harmonic sliders, Optimise "
                                   "with its convergence and Stop, Save gait, the published gait families and "
                                   "--plan files. Runs until the Quit button, Ctrl-C or --duration.")
    p.add_argument("system", help="shipped system name, swimmer_N, or path to a system .yaml")
    p.add_argument("--gait", help="gait JSON file (default: the shipped optimised gait, else the reference gait)")
    p.add_argument("--plan", action="append", metavar="PLAN.json",
                   help="a plan.json written by drake-geomp plan, to show and play (repeat for more; default: none)")
    p.add_argument("--port", type=int_in(1024, 65535), default=None,
                   help=f"the page's port on localhost, 1024 to 65535 (default: the first free one from {PAGE_PORT}; "
                        "Meshcat takes the first free one from 7000)")
    p.add_argument("--save", help="where Save gait writes the gait JSON (default: SYSTEM_explored.json here)")
    p.add_argument("--overwrite", action="store_true", help="let Save gait replace an existing --save file")
    p.add_argument("--duration", type=nonnegative_float, default=0.0,
                   help="end after this many seconds (0, the default: run until Quit or Ctrl-C)")
    p.set_defaults(func=cmd_explore)
