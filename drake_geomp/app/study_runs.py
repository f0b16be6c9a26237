"""What every study shares: its command line run (``study_main``) and publishing its results.

A study is a module with a ``Config`` dataclass and ``run(config,
output_dir)``; it may also have ``inputs(config)`` (the files it reads,
recorded with their SHA-256 when it publishes) and ``publish_results(config,
output_dir, results_dir)`` (when it publishes more than the standard names).
``study_main`` parses its arguments, reads and checks its Config, runs it,
and publishes the run with ``--publish RESULTS``.

``publish`` copies a study's results from its output folder into a results
folder under the names the study wrote (tables at the top, figures in
``figures/``, gaits in ``gaits/``, families in ``gaits/families/``) and
records there, in ``provenance/STUDY.json``, which study wrote each file,
its SHA-256, the commit, the date, the Drake version and the inputs read,
beside the resolved config ``provenance/STUDY.yaml`` (rerun with
``--config`` on that file). Files are written to a temporary name and
renamed into place, so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Callable, Dict, Iterable, List, Mapping, Optional

from ..errors import UserError
from ..files.atomic_files import write_atomic, write_json_atomic, write_text_atomic
from ..files.output_paths import path_in
from ..files.results_io import FIGURES, GAITS, PROVENANCE, sha256
from .study_arguments import config_help, study_config, study_parser, with_config_default


def study_main(argv, doc: str, schema, run: Callable, *, out: str, options: Optional[Mapping[str, dict]] = None,
               inputs: Optional[Callable] = None, publish_results: Optional[Callable] = None,
               check: Optional[Callable] = None, publishes: bool = True, name: str = ""):
    """Run a study from its command line: parse ``argv``, build and check its Config, run it, publish it.

    ``out``: the default output folder, ``out/NAME`` (NAME is the study's
    name unless ``name`` is given). ``options``: the study's own flags,
    {flag: argparse keywords}; each one given overrides the Config field of
    its ``dest``. ``check(config)`` raises UserError on a Config the run
    cannot use, before anything is written. With ``--publish RESULTS`` the
    run is published (``publish_study``). Returns what ``run`` returns.
    """
    parser = study_parser(doc, out, publishes=publishes, name=name)
    parser.epilog = config_help(schema)
    dests, defaults = [], schema()
    for flag, keywords in (options or {}).items():
        dests.append(parser.add_argument(flag, **with_config_default(keywords, flag, defaults)).dest)
    args = parser.parse_args(argv)
    config = study_config(schema, args, **{dest: getattr(args, dest) for dest in dests})
    if check is not None:
        check(config)
    result = run(config, Path(args.out))
    if getattr(args, "publish", None):
        publish_study(name or Path(out).name, config, args.out, args.publish, inputs, publish_results)
    return result


def module_from_file(path, name: str = ""):
    """The Python file ``path`` as a module (named ``name``, default its stem), loaded by its path: a study
    and the modules beside it, whether run as scripts, loaded by path or installed."""
    import importlib.util

    path = Path(path)
    spec = importlib.util.spec_from_file_location(name or path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def publish_study(study: str, config, output_dir, results_dir, inputs: Optional[Callable] = None,
                  publish_results: Optional[Callable] = None) -> Dict[str, dict]:
    """Publish a finished run of ``study``: its own ``publish_results`` if it has one, else ``publish`` with
    ``inputs(config)``. Returns the files recorded in ``results_dir/provenance/STUDY.json``."""
    if publish_results is not None:
        publish_results(config, output_dir, results_dir)
    else:
        publish(study, output_dir, results_dir, inputs(config) if inputs is not None else ())
    return json.loads(path_in(Path(results_dir) / PROVENANCE, study, ".json").read_text())["files"]


def gait_files(folder) -> List[Path]:
    """The gaits ``SYSTEM.json`` in ``folder``, or none if it is empty or missing."""
    return sorted(Path(folder).glob("*.json")) if folder else []


def results_layout(output_dir) -> Dict[str, str]:
    """The files of a study's latest run and their names in a results folder.

    Returns {path in ``output_dir``: path in the results folder}: tables
    (``*.md``, ``*.csv``) under their own names, PNG figures in
    ``figures/``, each optimised gait ``SYSTEM/gait.json`` as
    ``gaits/SYSTEM.json``, a gait family ``NAME/`` (its ``family.json``) as
    ``family_layout`` names it. Files older than the run's ``provenance.json``
    (left by an earlier run) are not the run's and are left out, as are
    PDFs, recordings and per-run details, which stay in the output folder.
    """
    output_dir = Path(output_dir)
    start = (output_dir / "provenance.json").stat().st_mtime
    layout = {}
    for path in sorted(output_dir.iterdir()):
        if path.is_dir() and (path / "family.json").is_file():  # a gait family (app/family_runs.py)
            for src, dst in family_layout(path).items():
                if src.is_file() and src.stat().st_mtime >= start:
                    layout[src.relative_to(output_dir).as_posix()] = dst
            continue
        if path.is_dir():
            path, dst = path / "gait.json", f"{GAITS}/{path.name}.json"
        elif path.suffix in (".md", ".csv"):
            dst = path.name
        elif path.suffix == ".png":
            dst = f"{FIGURES}/{path.name}"
        else:
            continue
        if path.is_file() and path.stat().st_mtime >= start:
            layout[path.relative_to(output_dir).as_posix()] = dst
    return layout


def family_layout(folder: Path) -> Dict[Path, str]:
    """A family folder's figure and gaits, and their names in a results folder: ``figures/family_NAME.png``,
    ``gaits/families/NAME/`` (the starting optimum and each member)."""
    name = folder.name
    out = {folder / "family.png": f"{FIGURES}/family_{name}.png",
           folder / "optimum.json": f"{GAITS}/families/{name}/optimum.json"}
    for member in sorted((folder / "members").glob("*.json")):
        out[member] = f"{GAITS}/families/{name}/{member.name}"
    return out


def portable_path(path, results_dir) -> str:
    """A path as it should be recorded, never absolute: relative to the results folder, else to the folder
    that holds it (the repository, for its own results), else to the working folder (as the command is)."""
    path = Path(path).resolve()
    results_dir = Path(results_dir).resolve()
    for base in (results_dir, results_dir.parent, Path.cwd().resolve()):
        if path.is_relative_to(base):
            return path.relative_to(base).as_posix()
    return path.name


def publish(study: str, output_dir, results_dir, inputs: Iterable = ()) -> Dict[str, str]:
    """Copy a study's results from its output folder into ``results_dir``, with their provenance.

    ``output_dir`` holds the study's run (``provenance.json`` and
    ``config.yaml`` written when it started); ``inputs`` are the files the
    study read (e.g. gaits), recorded with their SHA-256. Writes
    ``results_dir/provenance/STUDY.json`` and ``STUDY.yaml`` (the resolved
    config). Files it published before and no longer writes are left as
    they are (``tests/test_results.py`` reports them: no study's record
    lists them). Returns the layout {source: destination}.
    """
    output_dir, results_dir = Path(output_dir), Path(results_dir)
    if not (output_dir / "provenance.json").is_file():
        raise UserError(f"{output_dir}: no provenance.json, so no finished run of study {study!r} to publish; "
                        f"run the study with --out {output_dir} first")
    layout = results_layout(output_dir)
    files = {}
    for src, dst in layout.items():
        write_atomic(results_dir / dst, lambda tmp, src=src: shutil.copyfile(output_dir / src, tmp))
        files[dst] = {"source": src, "sha256": sha256(results_dir / dst)}
    record = {"study": study, **json.loads((output_dir / "provenance.json").read_text()),
              "config": f"{PROVENANCE}/{study}.yaml",
              "inputs": {portable_path(p, results_dir): sha256(p) for p in sorted(map(Path, inputs))},
              "files": files}
    # The config a rerun was given (--config results/provenance/STUDY.yaml) is rewritten in place: allowed.
    write_text_atomic(results_dir / PROVENANCE / f"{study}.yaml", (output_dir / "config.yaml").read_text(),
                      allow_input=True)
    write_json_atomic(results_dir / PROVENANCE / f"{study}.json", record)
    return layout
