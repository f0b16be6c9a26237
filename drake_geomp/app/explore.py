"""``drake-geomp explore``: the live explorer on localhost, until Quit, Ctrl-C or ``--duration``."""

from __future__ import annotations

from pathlib import Path

from ..errors import UserError
from ..files.output_paths import check_output_file, path_in, safe_name

# Shipped results: the optimised gaits a session starts from when no --gait is given.
_RESULTS_GAITS = Path(__file__).resolve().parents[2] / "results" / "gaits"


def starting_gait(system, gait_file):
    """The gait file, else the shipped optimised gait of this system, else its reference gait."""
    from ..geometry.displacement import check_usable_gait
    from ..geometry.gait import Gait
    from ..optimization.gait_library import reference_gait

    if gait_file:
        gait = Gait.load(gait_file)
        check_usable_gait(system, gait, gait_file)
        return gait, gait_file
    shipped = path_in(_RESULTS_GAITS, system.name, ".json")
    if shipped.is_file():
        return Gait.load(shipped), f"results/gaits/{shipped.name}"
    return reference_gait(system), "the reference gait"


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
    from .arguments import run_inputs

    save = args.save or f"{safe_name(Path(args.system).stem)}_explored.json"
    save = check_output_file(save, "--save", suffix=".json", inputs=run_inputs(args), overwrite=args.overwrite)
    system = load_system(args.system)
    gait, source = starting_gait(system, args.gait)
    refuse_inputs([save], inputs_read(), "--save")
    meshcat = open_meshcat(args.port)
    explorer = Explorer(system, gait, meshcat, save, system_source=args.system)
    print(f"{system.name}: exploring {source} at {meshcat.web_url()} (open it in a browser; Quit or Ctrl-C ends; "
          f"Save gait writes {save})", flush=True)
    explorer.run(duration=args.duration)
    print(f"explorer closed; last status: {explorer.status}")
    return 0


def add_explore_command(sub, nonnegative_float, int_in) -> None:
    p = sub.add_parser("explore", help="live explorer in the browser (Meshcat on localhost)",
                       description="Serve a live Meshcat page on localhost: shape sliders posing the robot with "
                                   "the local connection and metric there, the gait played and scrubbed with the "
                                   "exact reconstruction and the cBVI beside it, harmonic amplitude and phase "
                                   "sliders, and buttons to optimise from the current gait and save it. "
                                   "Runs until the Quit button, Ctrl-C or --duration.")
    p.add_argument("system", help="shipped system name or path to a system .yaml")
    p.add_argument("--gait", help="gait JSON file (default: the shipped optimised gait, else the reference gait)")
    p.add_argument("--port", type=int_in(1024, 65535), default=None,
                   help="port on localhost, 1024 to 65535 (default: the first free one from 7000)")
    p.add_argument("--save", help="where Save gait writes the gait JSON (default: SYSTEM_explored.json here)")
    p.add_argument("--overwrite", action="store_true", help="let Save gait replace an existing --save file")
    p.add_argument("--duration", type=nonnegative_float, default=0.0,
                   help="end after this many seconds (0, the default: run until Quit or Ctrl-C)")
    p.set_defaults(func=cmd_explore)
