"""Every file in results/ was written by a study, whose record says how; publishing keeps that true."""

import json
import os
import re
from pathlib import Path

import pytest

from drake_geomp.app import publish
from drake_geomp.app.study_runs import results_layout
from drake_geomp.files import PROVENANCE, sha256, write_provenance

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "results"
STUDIES = {p.stem for p in (REPO / "studies").glob("*.py")}


def records():
    return {p.stem: json.loads(p.read_text()) for p in sorted((RESULTS / PROVENANCE).glob("*.json"))}


# Timings of the machine they ran on, written by benchmarks/ (not studies), each table with its own provenance note.
BENCHMARKS = "benchmarks"


def results_files():
    return sorted(p.relative_to(RESULTS).as_posix() for p in RESULTS.rglob("*")
                  if p.is_file() and not {PROVENANCE, BENCHMARKS} & set(p.relative_to(RESULTS).parts))


def test_every_results_file_is_recorded_once_with_its_content():
    owners = {}
    for study, record in records().items():
        for name, entry in record["files"].items():
            assert name not in owners, f"results/{name} is claimed by both {owners.get(name)} and {study}"
            owners[name] = study
            path = RESULTS / name
            assert path.is_file(), f"results/{PROVENANCE}/{study}.json lists results/{name}, which is missing"
            assert sha256(path) == entry["sha256"], (
                f"results/{name} differs from what {study} wrote; regenerate it: drake-geomp study {study} "
                f"--publish results (or study regenerate_results --out results)")
    orphans = [name for name in results_files() if name not in owners]
    assert not orphans, f"no study wrote these results files (copied by hand or left by an old run): {orphans}"


def test_records_name_a_study_a_commit_and_a_resolved_config():
    found = records()
    assert found, "results/provenance/ holds no study records"
    for study, record in found.items():
        assert record["study"] == study and study in STUDIES, study
        assert re.fullmatch(r"[0-9a-f]{40}(\+dirty)?", record["git_commit"]), (study, record["git_commit"])
        assert re.fullmatch(r"\d+\.\d+(\.\d+)?", record["drake"]), (study, record["drake"])
        assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", record["time_utc"]), study
        assert (RESULTS / record["config"]).is_file(), record["config"]


def test_records_hold_no_absolute_paths():
    for path in (RESULTS / PROVENANCE).iterdir():
        text = path.read_text()
        assert not re.search(r"(^|[\s\"':=])/[A-Za-z]", text), f"results/{PROVENANCE}/{path.name} names an absolute path"


def test_tables_and_figures_come_from_the_committed_gaits():
    """A study's recorded inputs (the gaits it read) are the files now in results/."""
    for study, record in records().items():
        for name, digest in record["inputs"].items():
            path = RESULTS / name if (RESULTS / name).is_file() else REPO / name
            assert path.is_file() and sha256(path) == digest, (
                f"{study} read {name} as it was before; the gaits changed since, so regenerate {study}")


@pytest.fixture
def finished_run(tmp_path):
    """A study's output folder: a stale table from an earlier run, then a run's outputs."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "stale.md").write_text("| old |\n")
    os.utime(out / "stale.md", (1e9, 1e9))  # long before the run started
    write_provenance(out, "systems: [swimmer_3]\n")
    (out / "table.md").write_text("| a |\n")
    (out / "table.csv").write_text("a\n")
    (out / "figure.png").write_bytes(b"\x89PNG not really")
    (out / "figure.pdf").write_bytes(b"%PDF")
    (out / "swimmer_3").mkdir()
    (out / "swimmer_3" / "gait.json").write_text("{}\n")
    (out / "run.html").write_text("<html></html>")
    return out


def test_layout_keeps_the_names_and_leaves_out_stale_files(finished_run):
    assert results_layout(finished_run) == {
        "figure.png": "figures/figure.png", "swimmer_3/gait.json": "gaits/swimmer_3.json",
        "table.csv": "table.csv", "table.md": "table.md"}


def test_publish_copies_and_records(finished_run, tmp_path):
    results = tmp_path / "results"
    gait = tmp_path / "input_gait.json"
    gait.write_text('{"system": "swimmer_3"}\n')
    publish("swimmer_gaits", finished_run, results, inputs=[gait])
    record = json.loads((results / PROVENANCE / "swimmer_gaits.json").read_text())
    assert set(record["files"]) == {"figures/figure.png", "gaits/swimmer_3.json", "table.csv", "table.md"}
    for name, entry in record["files"].items():
        assert (results / name).read_bytes() == (finished_run / entry["source"]).read_bytes()
        assert entry["sha256"] == sha256(finished_run / entry["source"])
    assert record["inputs"] == {"input_gait.json": sha256(gait)}
    assert (results / record["config"]).read_text() == "systems: [swimmer_3]\n"
    assert record["study"] == "swimmer_gaits" and "git_commit" in record and "drake" in record


def test_publish_without_a_run_names_the_folder(tmp_path):
    from drake_geomp.errors import UserError

    with pytest.raises(UserError, match=r"no provenance.json.*--out"):
        publish("swimmer_gaits", tmp_path, tmp_path / "results")
