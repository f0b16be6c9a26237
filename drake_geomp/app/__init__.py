"""The command line: argument parsing, command runs with their output folders, sweeps."""

from ..lazy_exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    ".arguments": ["UsageError", "int_in"],
    ".cli": ["main"],
    ".explore": ["open_meshcat", "starting_gait"],
    ".family_runs": ["run_family"],
    ".optimization_runs": ["initial_gait", "initial_seeds", "optimize_in_sequence", "run_optimization"],
    ".plan_runs": ["plan_primitives", "rotation_primitives_for"],
    ".study_runs": ["module_from_file", "gait_files", "publish", "publish_study", "study_main"],
    ".sweeps": ["ScriptTask", "run_sweep"],
})
