"""Finding and loading systems: ``load_system(name_or_path)``."""

from __future__ import annotations

import difflib
from functools import lru_cache
from pathlib import Path
from typing import List

from ..errors import ConfigError
from .locomotion_system import LocomotionSystem
from .models import systems_dir
from .system_config import SystemConfig, load_config_file


def shipped_system_names() -> List[str]:
    """Names of the systems shipped in ``systems/``."""
    return sorted(p.stem for p in systems_dir().glob("*.yaml"))


def resolve_system_path(name_or_path: str) -> Path:
    """The YAML file of a shipped system name, or the given path."""
    text = str(name_or_path)
    if text.endswith((".yaml", ".yml")) or "/" in text or "\\" in text:
        return Path(text)
    path = systems_dir() / f"{text}.yaml"
    if not path.is_file():
        names = shipped_system_names()
        close = difflib.get_close_matches(text, names, n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        raise ConfigError(
            f"unknown system {text!r}.{hint} Shipped systems: {', '.join(names)}; or give a path to your own .yaml file")
    return path


def load_system(name_or_path) -> LocomotionSystem:
    """A LocomotionSystem from a shipped name (``swimmer_3``), a YAML path, or a SystemConfig."""
    if isinstance(name_or_path, SystemConfig):
        return LocomotionSystem(name_or_path)
    path = resolve_system_path(name_or_path)
    config = load_config_file(path)
    return LocomotionSystem(config, base_dir=path.resolve().parent, source=str(path))


@lru_cache(maxsize=None)
def cached_system(name_or_path: str) -> LocomotionSystem:
    """load_system, memoised (plants are costly to build; reuse them)."""
    return load_system(name_or_path)
