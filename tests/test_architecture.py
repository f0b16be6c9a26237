"""The layers of ARCHITECTURE.md hold, by the import contracts in pyproject.toml (import-linter); modules stay
small; studies and benchmarks use the public API."""

import ast
import importlib
import importlib.util
import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# The public packages (their names: ``__all__``) and the package's top-level modules (every name not private).
PUBLIC = ["drake_geomp"] + sorted(f"drake_geomp.{p.name}" for p in (ROOT / "drake_geomp").iterdir()
                                  if (p / "__init__.py").is_file())
TOP_MODULES = sorted(f"drake_geomp.{p.stem}" for p in (ROOT / "drake_geomp").glob("*.py")
                     if not p.stem.startswith("_") and p.stem not in ("cli",))


def test_the_import_contracts_hold_with_no_exceptions():
    text = (ROOT / "pyproject.toml").read_text()
    assert "ignore_imports" not in text  # no import is excused from the contracts
    out = subprocess.run([sys.executable, "-c", "import sys; from importlinter.cli import lint_imports; "
                          "sys.exit(lint_imports(config_filename='pyproject.toml', no_cache=True, no_logo=True))"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-2000:]
    assert re.search(r"Contracts: (\d+) kept, 0 broken", out.stdout)


def test_every_subpackage_is_in_the_layers():
    text = (ROOT / "pyproject.toml").read_text()
    layered = set(re.findall(r"drake_geomp\.(\w+)", text.split("[tool.importlinter]", 1)[1]))
    present = {p.name for p in (ROOT / "drake_geomp").iterdir() if (p / "__init__.py").is_file()}
    present |= {p.stem for p in (ROOT / "drake_geomp").glob("*.py") if p.stem != "__init__"}
    assert present <= layered, f"modules outside the layers contract: {sorted(present - layered)}"


def test_the_check_command_and_the_error_boundary_do_not_import_each_other():
    import ast

    def imported(path):
        names = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                names.add("." * node.level + (node.module or ""))
                names.update("." * node.level + (node.module + "." if node.module else "") + a.name for a in node.names)
            elif isinstance(node, ast.Import):
                names.update(a.name for a in node.names)
        return names

    app = ROOT / "drake_geomp" / "app"
    assert not {".check", "drake_geomp.app.check", "..app.check"} & imported(app / "cli.py")
    assert not {".cli", "drake_geomp.app.cli", "..app.cli"} & imported(app / "check.py")


MAX_LINES = 400


def test_no_module_is_longer_than_400_lines():
    long = {str(p.relative_to(ROOT)): n for p in sorted((ROOT / "drake_geomp").rglob("*.py"))
            if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines (split them by concept): {long}"


def test_the_command_line_starts_without_drake():
    """The public faces import their modules on first use: the command line answers before Drake loads."""
    code = "import sys, drake_geomp.app.cli, drake_geomp.geometry, drake_geomp.mechanics; print('pydrake' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "False", out.stdout + out.stderr


def _drake_geomp_imports(folder):
    """(file:line, module, names) of every import from drake_geomp in the scripts of ``folder``."""
    for path in sorted((ROOT / folder).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            where = f"{path.relative_to(ROOT)}:{getattr(node, 'lineno', 0)}"
            if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("drake_geomp"):
                yield where, node.module, [a.name for a in node.names]
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.startswith("drake_geomp"):
                        yield where, a.name, []


def test_every_public_name_resolves():
    """Every name in a public package's ``__all__`` resolves to what its module defines, also after all the
    package's modules are imported (a submodule of the same name would then shadow it)."""
    for path in sorted((ROOT / "drake_geomp").rglob("*.py")):
        if path.stem not in ("__init__", "__main__"):
            importlib.import_module(".".join(path.relative_to(ROOT).with_suffix("").parts))
    for package in PUBLIC:
        module = importlib.import_module(package)
        for name in module.__all__:
            value = getattr(module, name)
            assert not isinstance(value, types.ModuleType), f"{package}.{name} is a module, not the name exported"


def _exported(module):
    if module in PUBLIC:
        return set(importlib.import_module(module).__all__)
    return {name for name in vars(importlib.import_module(module)) if not name.startswith("_")}


@pytest.mark.parametrize("folder", ["studies", "benchmarks"])
def test_studies_and_benchmarks_use_the_public_api(folder):
    """Studies and benchmarks import from ``drake_geomp`` or a subpackage, and only names in its ``__all__``.

    A benchmark that measures a lever by swapping a module's function (the code before, beside the code now)
    may import that module from its subpackage."""
    bad = []
    for where, module, names in _drake_geomp_imports(folder):
        if module not in PUBLIC + TOP_MODULES:
            bad.append(f"{where}: {module} is not a public package (import from {'.'.join(module.split('.')[:2])})")
            continue
        exported = _exported(module)
        for name in names:
            submodule = importlib.util.find_spec(f"{module}.{name}") is not None if module in PUBLIC else False
            if name not in exported and not (folder == "benchmarks" and submodule):
                bad.append(f"{where}: {module}.{name} is not in its __all__")
    assert not bad, "\n".join(bad)
