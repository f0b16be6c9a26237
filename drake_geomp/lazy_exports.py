"""A package's public names, imported from their modules on first use (PEP 562).

Each subpackage lists its public face in ``__all__`` and imports a module
only when one of its names is first asked for, so that ``import
drake_geomp.app.cli`` (the command line) starts, and answers Ctrl-C, before
Drake is loaded::

    __all__, __getattr__, __dir__ = lazy_exports(__name__, {".gait": ["Gait", "uniform_phases"]})
"""

from __future__ import annotations

import importlib
import sys
from typing import Callable, Dict, Iterable, List, Tuple


def lazy_exports(package: str, modules: Dict[str, Iterable[str]]) -> Tuple[List[str], Callable, Callable]:
    """(``__all__``, ``__getattr__``, ``__dir__``) of ``package`` exporting ``modules`` {".module": [names]}."""
    where = {}
    submodules = {module.lstrip(".").split(".")[0] for module in modules}
    for module, names in modules.items():
        for name in names:
            if name in submodules:  # the submodule, once imported, is the package's attribute of that name
                raise ValueError(f"{package}: {name} is also the name of a submodule; import it from {module}")
            if name in where:
                raise ValueError(f"{package}: {name} exported by both {where[name]} and {module}")
            where[name] = module

    def __getattr__(name):
        if name in where:
            value = getattr(importlib.import_module(where[name], package), name)
            setattr(sys.modules[package], name, value)  # later lookups find it without coming back here
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(where))

    return sorted(where), __getattr__, __dir__
