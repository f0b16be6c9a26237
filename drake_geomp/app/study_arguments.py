"""The arguments every study shares, and its Config read and checked before the study writes anything.

``study_parser`` gives a study's command line (``--out``, ``--config``,
``--publish``); ``study_config`` builds its Config from the defaults, the
``--config`` file (``load_config``, which also reads the gait optimisation
options of files written before they were grouped) and the command-line
overrides, then checks that the systems it names load and that
``--config`` is not a file the run writes.
"""

from __future__ import annotations

import dataclasses as dc
from pathlib import Path

from ..errors import UserError


def study_parser(doc: str, default_out: str, publishes: bool = False, name: str = ""):
    """The argument parser every study shares: --out, --config (YAML overriding its Config), and --publish if it ``publishes``.

    ``name``: the study's name on the command line (default: the last part of ``default_out``, out/NAME).
    """
    from .arguments import OutputFolderParser, RawDescriptionDefaultsHelpFormatter

    # Every study writes to out/NAME by default: its name, as the command line calls it.
    parser = OutputFolderParser(prog=f"drake-geomp study {name or Path(default_out).name}", description=doc,
                                formatter_class=RawDescriptionDefaultsHelpFormatter)
    parser.add_argument("--out", default=default_out, help=f"output folder (default: {default_out})")
    parser.add_argument("--config", help="YAML file overriding the Config fields (default: none, the Config's "
                        "defaults listed below)")
    if publishes:
        parser.add_argument("--publish", metavar="RESULTS", help="also copy the results into this results folder "
                            "(e.g. results), with their provenance in RESULTS/provenance/ (default: none, the run "
                            "stays in --out)")
    return parser


def config_value_text(value, limit: int = 160) -> str:
    """A Config field's value as YAML on one line (flow style), cut after ``limit`` characters."""
    import json

    import yaml

    from ..files.output_paths import shorten

    data = json.loads(json.dumps(dc.asdict(value) if dc.is_dataclass(value) else value, default=str))
    text = yaml.safe_dump(data, default_flow_style=True, width=1 << 20).strip().removesuffix("...").strip()
    return shorten(text, limit)


def with_config_default(keywords: dict, flag: str, defaults) -> dict:
    """A study flag's argparse keywords, its help giving the Config field's default when the flag has none."""
    keywords = dict(keywords)
    dest = keywords.get("dest") or flag.lstrip("-").replace("-", "_")
    help_text = keywords.get("help") or ""
    if keywords.get("default") is None and "default" not in help_text.lower() and hasattr(defaults, dest):
        value = config_value_text(getattr(defaults, dest)).replace("%", "%%")
        keywords["help"] = f"{help_text} (default: {value}, the Config's)".strip()
    return keywords


def config_help(schema, limit: int = 160) -> str:
    """A study's own options as its --help lists them: every field of its Config, with its default.

    Each is set in a ``--config`` YAML file (or by the study's own flag, where it has one); long values
    (the grouped optimisation options) are cut after ``limit`` characters, as the resolved config.yaml
    beside a run gives them whole."""
    defaults = schema()
    lines = ["Config fields (the study's own options: set any of them in a --config YAML file; default shown):"]
    for field in dc.fields(defaults) if dc.is_dataclass(defaults) else ():
        lines.append(f"  {field.name}: {config_value_text(getattr(defaults, field.name), limit)}")
    return "\n".join(lines)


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


def load_config(schema, text: str):
    """A config of ``schema`` (a dataclass, e.g. a study's Config) from YAML ``text``, over its defaults.

    Every field that holds gait optimisation options is read in the grouped
    form; options written before the groups (every field at the top of
    ``options:``) are first moved into them (``grouped_options_data``), so
    the provenance and config files written then still load. Unknown keys,
    wrong types and bad YAML raise what ``yaml_load_typed`` raises
    (RuntimeError, TypeError, ValueError, yaml.YAMLError)."""
    import yaml
    from pydrake.common.yaml import yaml_load_data, yaml_load_typed

    defaults = schema()
    data = yaml_load_data(text)
    if isinstance(data, dict):
        grouped = _grouped_options(data, defaults)
        if grouped != data:  # old options: the moved data instead of the text
            text = yaml.safe_dump(grouped, sort_keys=False, width=1 << 20)
    return yaml_load_typed(schema=schema, data=text, defaults=defaults)


def _grouped_options(data: dict, defaults) -> dict:
    """``data`` with the options of every field of ``defaults`` (a dataclass) that holds them grouped."""
    from ..optimization.gait_options import GaitOptimizationOptions, grouped_options_data

    out = dict(data)
    for field in dc.fields(defaults) if dc.is_dataclass(defaults) else ():
        value, given = getattr(defaults, field.name), data.get(field.name)
        if not isinstance(given, dict):
            continue
        if isinstance(value, GaitOptimizationOptions):
            out[field.name] = grouped_options_data(given)
        elif dc.is_dataclass(value):
            out[field.name] = _grouped_options(given, value)
    return out


def study_config(schema, args, **overrides):
    """The study's Config: defaults, then the --config file, then any non-empty command-line overrides.

    The result is checked (check_study_config) before the study writes anything."""
    import yaml

    from ..files.input_files import read_text_file

    config = schema()
    if args.config:
        text = read_text_file(args.config, "study config")
        try:
            config = load_config(schema, text)
        except (RuntimeError, TypeError, ValueError, yaml.YAMLError) as e:  # unknown keys, wrong types, YAML syntax
            message = " ".join(str(e).split())
            raise UserError(f"{args.config}: not a valid {schema.__module__.rsplit('.', 1)[-1]} config ({message[:300]}); "
                            "its keys are the study's Config fields (see the study's --help)") from None
    for key, value in overrides.items():
        if value:
            setattr(config, key, value)
    check_study_config(config, args)
    return config

