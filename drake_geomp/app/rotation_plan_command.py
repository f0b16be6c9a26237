"""``drake-geomp plan SYSTEM --goal-rotation rx,ry,rz``: re-orient a free-floating robot, and run the plan in Drake.

The SO(3) branch of the ``plan`` command (``plan_command``): the gaits
about each body axis (``plan_runs.rotation_primitives_for``), the plan
solved with the momentum's drift (``planning.rotation_planner``), its
runs in the free-floating world (``simulation.free_floating_world``,
``planning.rotation_feedback``), and the unit of files written whole.

Exit codes: 0 the plan was made (and its runs done); 1 the goal cannot be
reached (a reason is printed) or bad input; 130 Ctrl-C during a run.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..files import input_files
from ..files.output_paths import check_output_dir, shorten
from ..files.result_folders import publish_folder, recover, result_folder_lock
from .arguments import print_result, run_inputs

# Motor torque noise of a run under model error, a share of each torque (only where the model has motors).
TORQUE_NOISE = 0.05


def _run_error(system, seed):
    """(ModelError, torque noise, record) of a run: nominal without a seed."""
    from ..mechanics.actuator_limits import actuator_limits
    from ..simulation.plan_execution import ModelError

    if seed is None:
        return ModelError(), 0.0, {"masses": None, "torque_noise": 0.0}
    error = ModelError.random(np.random.default_rng(seed), len(system.W), drag=0.0, mass=0.1, rolling=0.0)
    noise = TORQUE_NOISE if np.isfinite(actuator_limits(system)[0]).any() else 0.0
    return error, noise, {"masses": list(error.masses), "torque_noise": noise, "seed": seed}


def cmd_plan_rotation(args, goal, omega, given):
    """The command with its goal rotation vector (3,), initial angular velocity (3,) or None, and the gaits
    given (axis -> files) parsed by ``plan_command``."""
    from ..geometry.lie_groups import SO3
    from ..mechanics.momentum_drift import check_conserved_momentum
    from ..mechanics.systems import load_system
    from ..planning import RotationRequest, execute_rotation, plan_rotation
    from ..simulation.free_floating_world import FreeFloatingWorld
    from ..visualization.animation import MeshcatRecording
    from ..visualization.rotation_figures import plot_rotation_plan
    from .plan_runs import rotation_primitives_for, rotation_summary, write_rotation_unit

    inputs = run_inputs(args) + [str(p) for paths in given.values() for p in paths]
    out = check_output_dir(args.out, inputs=inputs)
    with result_folder_lock(out):
        recover(out)
        if out.exists() and any(out.iterdir()) and not args.overwrite:
            raise UserError(f"{shorten(out)} already holds files; give --overwrite to replace a plan there, or "
                            "another --out")
        system = load_system(args.system)
        if system.config.group != "SO3":
            raise UserError(f"{system.name}: --goal-rotation is a free-floating robot's goal, and {system.name}'s "
                            f"group is {system.config.group}: give --goal x,y,theta")
        check_conserved_momentum(system, "a rotation plan" if omega is None else "--initial-angular-velocity")
        say = (lambda _m: None) if args.json else (lambda m: print(m, flush=True))
        execute_mode = args.execute or "open"
        from ..files.shipped_results import shipped_results_folder

        results = args.results if args.results is not None else shipped_results_folder()
        computed: dict = {}
        prims = rotation_primitives_for(system, given, results, say, computed)
        check_output_dir(args.out, inputs=inputs + sorted(input_files.inputs_read()))
        request = RotationRequest(SO3.exp(np.array(goal)), time=args.time,
                                  angular_velocity=None if omega is None else np.array(omega))
        plan = plan_rotation(system, prims, request, progress=say)
        say(f"{system.name}: {plan.cycles} cycles of {plan.period:.4g} s, the goal at {plan.until:.4g} s, cost "
            f"{plan.cost:.6g}; predicted end {np.round(SO3.log(plan.final_rotation), 6).tolist()} "
            f"({plan.predicted_error:.2g} rad from the goal); limits "
            f"{'hold' if plan.limits['holds'] else 'broken: ' + '; '.join(plan.limits['violations'])}")
        modes = {"none": (), "open": (False,), "closed": (True,), "both": (False, True)}[execute_mode]
        error, noise, record = _run_error(system, args.model_error)
        runs, records, interrupted = [], [], False
        with tempfile.TemporaryDirectory() as scratch:
            recording_html = Path(scratch) / "recording.html"
            for closed in modes:
                say(f"  running it {'closed' if closed else 'open'} loop in Drake ({plan.cycles} cycles planned)")
                world = FreeFloatingWorld(system, error, omega, torque_noise=noise, noise_seed=args.model_error or 0,
                                          recording=MeshcatRecording(recording_html, frame_camera=True))
                try:
                    run = execute_rotation(system, plan, world, closed_loop=closed, prims=prims, progress=say)
                except KeyboardInterrupt:
                    interrupted = True
                    say("  stopped: the plan and the runs finished so far are written")
                    break
                runs.append(run)
                records.append({"model_error": record})
                say(f"  {run.mode} in Drake: {run.error_deg:.4g} deg from the goal, {run.cycles} cycles, "
                    f"{run.replans} replans")

            def write(tmp: Path):
                write_rotation_unit(tmp, system, plan, runs, records, computed,
                                    lambda path: plot_rotation_plan(system, plan, path, runs))
                if recording_html.is_file():
                    (tmp / "recording.html").write_bytes(recording_html.read_bytes())

            publish_folder(out, write, replace=args.overwrite)
    summary = rotation_summary(plan, runs)

    def text():
        return [f"wrote {shorten(out)}: plan.json, predicted_path.csv, plan.png"
                + (", runs.json, recording.html" if runs else "")]

    print_result(summary, args.json, text)
    return 130 if interrupted else 0
