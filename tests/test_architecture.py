"""The layers of ARCHITECTURE.md hold, by the import contracts in pyproject.toml (import-linter)."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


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
