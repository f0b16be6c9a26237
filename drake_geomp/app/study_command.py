"""``drake-geomp study NAME``: run one of the studies (shipped in the package, or beside it in a source checkout)."""

from __future__ import annotations

import argparse

from ..errors import UserError
from ..files.output_paths import path_in

STUDIES = ("predicted_vs_simulated", "optimal_coordinates", "swimmer_gaits", "cassie_gaits", "validate_with_multibody",
           "paper_figures", "subspace_figures", "animations", "chain_sweep", "paper_scheme", "regenerate_results",
           "explorer_screenshots", "executable_gaits", "executable_validation", "direction_matrix", "joint_range_cost", "space_snake",
           "rotor_inertia", "gait_families", "momentum_drift", "motion_planning", "rotation_planning",
           "wheel_sensitivity")


def cmd_study(args):
    import importlib

    if args.name not in STUDIES:
        raise UserError(f"unknown study {args.name!r}; studies: {', '.join(STUDIES)}")
    try:  # installed: the studies ship inside the package
        module = importlib.import_module(f"drake_geomp.studies.{args.name}")
    except ModuleNotFoundError:  # a source checkout run in place: studies/ beside the package
        from ..mechanics.models import models_dir
        from .study_runs import module_from_file

        module = module_from_file(path_in(models_dir().parent / "studies", args.name, ".py"), args.name)
    # One stop for the whole study: a signal ends the optimisation running (its best gait kept), and
    # the study stops at its next run or at once if none is running, keeping what it has written.
    from ..optimization.interruption import StopRequest, stop_on_signals

    with stop_on_signals(StopRequest(), raise_when_idle=True):
        module.main(args.study_args)


def add_study_command(sub) -> None:
    p = sub.add_parser("study", help="run a study script", description="Run one of the studies: "
                       + ", ".join(STUDIES) + ". Arguments after the name go to the study (--help lists them).")
    p.add_argument("name", help="study name")
    p.add_argument("study_args", nargs=argparse.REMAINDER, help="arguments of the study")
    p.set_defaults(func=cmd_study)
