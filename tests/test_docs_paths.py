"""Every path the docs and the error messages name exists; no private name crosses a module."""

import ast
import glob
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ["README.md", "ARCHITECTURE.md"]
# A path in backticks: something with a slash and no spaces.
DOC_PATH = re.compile(r"`([^`\s]*/[^`\s]*)`")
# A path a message or comment of the package points to.
CODE_PATH = re.compile(r"\b((?:drake_geomp|studies|systems|models|results|benchmarks|tests)/[\w./*-]+)")
# Placeholders (DIR/gait.json, results/provenance/STUDY.json), URLs, and examples of hostile input.
PLACEHOLDER = re.compile(r"(^|/)[A-Z][A-Z_]+(\.|/|$)|://|^\.\./")


def _exists(text: str) -> bool:
    text = text.rstrip(".,:;)")
    for base in (ROOT, ROOT / "drake_geomp"):
        if "*" in text and glob.glob(str(base / text)):
            return True
        if (base / text).exists():
            return True
    return False


def _package_strings():
    """(file, string) for every string constant of the package but module docstrings."""
    for path in sorted((ROOT / "drake_geomp").rglob("*.py")):
        tree = ast.parse(path.read_text())
        docstring = ast.get_docstring(tree, clean=False)
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value != docstring:
                yield path.relative_to(ROOT), node.value


def test_every_path_the_docs_name_exists():
    missing = [f"{doc}: {m.group(1)}" for doc in DOCS for m in DOC_PATH.finditer((ROOT / doc).read_text())
               if not PLACEHOLDER.search(m.group(1)) and not _exists(m.group(1))]
    assert not missing, "paths named in the docs that do not exist:\n" + "\n".join(missing)


def test_every_path_the_messages_name_exists():
    missing = [f"{where}: {m.group(1)}" for where, text in _package_strings() for m in CODE_PATH.finditer(text)
               if not PLACEHOLDER.search(m.group(1)) and not _exists(m.group(1))]
    assert not missing, "paths named in the package's messages that do not exist:\n" + "\n".join(missing)


def test_no_private_name_is_imported_across_modules():
    """``from M import _x`` (a name private to M) appears nowhere in the package, studies, benchmarks or tests."""
    found = []
    for folder in ("drake_geomp", "studies", "benchmarks", "tests"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.ImportFrom) and node.module != "__future__":
                    found += [f"{path.relative_to(ROOT)}:{node.lineno}: {alias.name}" for alias in node.names
                              if alias.name.startswith("_") and not alias.name.startswith("__")]
    assert not found, "private names imported from another module:\n" + "\n".join(found)


def _project_module_names(tree, folder: Path):
    """Names a file binds to modules or objects of the project: imports from drake_geomp and from its own folder."""
    local = {p.stem for p in folder.glob("*.py")}
    bound = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] in local | {"drake_geomp"}:
                    bound.add((alias.asname or alias.name).split(".")[0])
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] in local | {"drake_geomp"}:
                bound |= {alias.asname or alias.name for alias in node.names}
    return bound


def test_no_private_name_is_reached_across_modules():
    """``module._x`` on a module (or an object) imported from the project appears nowhere: what another module
    needs is public."""
    found = []
    for folder in ("drake_geomp", "studies", "benchmarks", "tests"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            tree = ast.parse(path.read_text())
            bound = _project_module_names(tree, path.parent)
            found += [f"{path.relative_to(ROOT)}:{node.lineno}: {node.value.id}.{node.attr}" for node in ast.walk(tree)
                      if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                      and node.value.id in bound and node.attr.startswith("_") and not node.attr.startswith("__")]
    assert not found, "private names reached from another module:\n" + "\n".join(found)
