"""Regenerate the results folder: every study that publishes there, in dependency order.

First the optimisations (the swimmer, Cassie and space snake gaits, then
the executable gaits seeded by the swimmer_12 and cassie_full optima, what
the joints' physical range costs the Cassie optima, the executable gait's
Drake validation, the paper's scheme beside the default), then the
checks, tables and figures that read the gaits just written, and the
explorer's screenshots. Each study runs into
``WORK/STUDY`` and publishes into the results folder (``--out``) under the
names it writes: tables at the top, figures in ``figures/``, gaits in
``gaits/``, and ``provenance/STUDY.json`` (commit, date, Drake version,
inputs with their SHA-256, every file written) beside the resolved config
``provenance/STUDY.yaml``. ``provenance/regenerate_results.md`` lists the
wall time of each study.

    python studies/regenerate_results.py --out results
    python studies/regenerate_results.py --out results --studies optimal_coordinates paper_figures
"""

import csv
import dataclasses as dc
import time
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp import UserError
from drake_geomp.app import module_from_file, publish_study, study_main
from drake_geomp.files import PROVENANCE, path_in, write_table

REPO = Path(__file__).resolve().parents[1]

# Dependency order: a study reads only what the studies before it wrote.
ORDER = ("swimmer_gaits", "cassie_gaits", "space_snake", "executable_gaits", "joint_range_cost", "executable_validation",
         "rotor_inertia",
         "paper_scheme", "validate_with_multibody", "momentum_drift", "predicted_vs_simulated", "optimal_coordinates", "subspace_figures",
         "paper_figures", "explorer_screenshots")
# Studies that write the gaits the others read.
GAIT_STUDIES = ("swimmer_gaits", "cassie_gaits", "space_snake", "executable_gaits")
# Config fields that name the folder of gaits a study reads.
GAIT_FOLDER_FIELDS = ("gaits_folder", "optimal_gaits")


@dc.dataclass
class Config:
    # Studies to run (default: all, in ORDER); run in ORDER whatever the order given.
    studies: List[str] = dc.field(default_factory=lambda: list(ORDER))
    # Folder of each study's own run (relative to the working directory).
    work: str = "out/regenerate_results"
    random_seed: int = 0


def load_study(name: str):
    """A study module from this folder (the studies of this very source tree or installed package).

    Not ``import drake_geomp.studies``: an editable install maps that name
    to the tree it was installed from, which need not be this one.
    """
    return module_from_file(path_in(Path(__file__).resolve().parent, name, ".py"), f"_study_{name}")


def gaits_folder(results_dir: Path) -> str:
    """Where the studies read gaits: the results folder's own, as a path relative to the repository if inside it."""
    folder = (results_dir / "gaits").resolve()
    if not folder.is_dir() or not any(folder.glob("*.json")):
        return "results/gaits"  # the committed gaits (the gait studies were not run into this folder)
    return folder.relative_to(REPO).as_posix() if folder.is_relative_to(REPO) else str(folder)


def studies_and_configs(names) -> dict:
    """{name: (module, Config)} for the results: gaits read from the results folder, no recordings."""
    configs = {}
    for name in names:
        module = load_study(name)
        config = module.Config()
        for field in GAIT_FOLDER_FIELDS:
            if hasattr(config, field) and name not in GAIT_STUDIES:
                setattr(config, field, None)  # set when the study runs, after the gaits exist
        if hasattr(config, "record"):
            config.record = False  # Meshcat recordings are not published
        configs[name] = module, config
    return configs


def run(config: Config, results_dir: Path, overrides: dict | None = None) -> List[dict]:
    """Run and publish the studies; ``overrides`` {study: {field: value}} changes their configs (e.g. a quick run)."""
    results_dir = Path(results_dir)
    print(yaml_dump_typed(config), flush=True)
    unknown = sorted(set(config.studies) - set(ORDER))
    if unknown:
        raise UserError(f"unknown studies {unknown} in --studies; choose from: {', '.join(ORDER)}")
    names = [name for name in ORDER if name in config.studies]
    rows = []
    for name, (study, study_config_) in studies_and_configs(names).items():
        for field, value in (overrides or {}).get(name, {}).items():
            setattr(study_config_, field, value)
        folder = gaits_folder(results_dir)
        for field in GAIT_FOLDER_FIELDS:
            if getattr(study_config_, field, "") is None:
                setattr(study_config_, field, folder)
        out = Path(config.work) / name
        print(f"==== {name} -> {out}", flush=True)
        start = time.perf_counter()
        study.run(study_config_, out)
        wall = time.perf_counter() - start
        published = publish_study(name, study_config_, out, results_dir, getattr(study, "inputs", None),
                                  getattr(study, "publish_results", None))
        rows.append({"study": name, "wall_time_s": wall, "files": len(published)})
        print(f"==== {name}: {wall:.0f} s, {len(published)} files published", flush=True)
    write_table(results_dir / PROVENANCE, "regenerate_results", merged_times(results_dir, rows))
    return rows


def merged_times(results_dir: Path, rows: List[dict]) -> List[dict]:
    """The timing table with these rows replacing the same studies' earlier ones, in ORDER."""
    path = results_dir / PROVENANCE / "regenerate_results.csv"
    earlier = {row["study"]: row for row in csv.DictReader(path.open())} if path.is_file() else {}
    earlier.update({row["study"]: row for row in rows})
    return [{"study": s, "wall_time_s": float(earlier[s]["wall_time_s"]), "files": int(earlier[s]["files"])}
            for s in ORDER if s in earlier]


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="results", name="regenerate_results", publishes=False, options={
        "--studies": dict(nargs="*", help=f"studies to run (default: all): {' '.join(ORDER)}"),
        "--work": dict(help="folder of each study's own run (default: out/regenerate_results)")})


if __name__ == "__main__":
    main()
