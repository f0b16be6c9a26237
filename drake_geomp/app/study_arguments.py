"""The arguments every study shares, and its Config read and checked before the study writes anything.

``study_parser`` gives a study's command line (``--out``, ``--config``,
``--publish``); ``study_config`` builds its Config from the defaults, the
``--config`` file and the command-line overrides, then checks that the
systems it names load and that ``--config`` is not a file the run writes.
"""

from __future__ import annotations

import dataclasses as dc
from pathlib import Path

from ..errors import UserError


def study_parser(doc: str, default_out: str, publishes: bool = False, name: str = ""):
    """The argument parser every study shares: --out, --config (YAML overriding its Config), and --publish if it ``publishes``.

    ``name``: the study's name on the command line (default: the last part of ``default_out``, out/NAME).
    """
    import argparse

    from .arguments import OutputFolderParser

    # Every study writes to out/NAME by default: its name, as the command line calls it.
    parser = OutputFolderParser(prog=f"drake-geomp study {name or Path(default_out).name}", description=doc,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default=default_out, help=f"output folder (default: {default_out})")
    parser.add_argument("--config", help="YAML file overriding the Config fields")
    if publishes:
        parser.add_argument("--publish", metavar="RESULTS", help="also copy the results into this results folder "
                            "(e.g. results), with their provenance in RESULTS/provenance/")
    return parser


# Config fields of the studies that name systems (a name or a list of names), checked before a study writes.
SYSTEM_FIELDS = ("system", "systems", "swimmer", "swimmers", "cassie", "cassie_systems", "reduced", "full",
                 "figure_systems")


def check_study_config(config, args) -> None:
    """Everything a study's run needs, checked before it writes anything: the systems its Config names exist
    and load (their files and URDFs), and ``--config`` is not a file the run writes. Raises UserError."""
    import os

    from ..mechanics.systems import check_system

    out = getattr(args, "out", None)
    if getattr(args, "config", None) and out:
        written = [Path(out) / name for name in ("config.yaml", "provenance.json")]
        if any(os.path.realpath(args.config) == os.path.realpath(p) for p in written):
            raise UserError(f"--config {args.config} is a file the study writes into --out {out}; copy it elsewhere "
                            "or give another --out")
    for field in dc.fields(config) if dc.is_dataclass(config) else ():
        if field.name not in SYSTEM_FIELDS:
            continue
        value = getattr(config, field.name)
        for name in [value] if isinstance(value, str) else list(value or []):
            if isinstance(name, str) and name:
                check_system(name)


def study_config(schema, args, **overrides):
    """The study's Config: defaults, then the --config file, then any non-empty command-line overrides.

    The result is checked (check_study_config) before the study writes anything."""
    import yaml
    from pydrake.common.yaml import yaml_load_typed

    from ..files.input_files import read_text_file

    config = schema()
    if args.config:
        text = read_text_file(args.config, "study config")
        try:
            config = yaml_load_typed(schema=schema, data=text, defaults=schema())
        except (RuntimeError, TypeError, ValueError, yaml.YAMLError) as e:  # unknown keys, wrong types, YAML syntax
            message = " ".join(str(e).split())
            raise UserError(f"{args.config}: not a valid {schema.__module__.rsplit('.', 1)[-1]} config ({message[:300]}); "
                            "its keys are the study's Config fields (see the study's --help)") from None
    for key, value in overrides.items():
        if value:
            setattr(config, key, value)
    check_study_config(config, args)
    return config

