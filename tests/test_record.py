"""The run-folder contract (vib.record): versioned, read back, old and bad folders."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pytest

from vib.errors import VibError
from vib.record import SCHEMA_VERSION, read_run
from vib.simulation import run_to_folder


@pytest.fixture(scope="module")
def run_folder(conformance, tmp_path_factory: pytest.TempPathFactory) -> Path:
    work = tmp_path_factory.mktemp("record")
    manifest = work / "arch.yaml"
    manifest.write_text(f"""
name: record
grid: {{start: 0.0, stop: 1.0, step: 0.25}}
components:
  load: {{fmu: {conformance("units_load", 2)}, unconnected: [V_bus, P_demand]}}
probes:
  p: {{signal: load.P_el, domain: electric, window: 0.5}}
""")
    run_to_folder(manifest, work / "run", engine="python")
    return work / "run"


def test_a_run_folder_carries_its_schema_version(run_folder: Path) -> None:
    summary = json.loads((run_folder / "summary.json").read_text())
    assert summary["schema_version"] == SCHEMA_VERSION == 2
    saved = read_run(run_folder)
    assert saved.summary["schema_version"] == 2
    assert saved.units["load.P_el"] == "W"
    np.testing.assert_array_equal(saved.frame["load.P_el"].to_numpy(), 10_000.0)


def copy_with(run_folder: Path, dest: Path, edit) -> Path:  # type: ignore[no-untyped-def]
    dest.mkdir()
    for f in run_folder.iterdir():
        (dest / f.name).write_bytes(f.read_bytes())
    summary = json.loads((dest / "summary.json").read_text())
    edit(summary)
    (dest / "summary.json").write_text(json.dumps(summary))
    return dest


def test_an_old_folder_loads_with_a_warning(run_folder: Path, tmp_path: Path, caplog) -> None:
    old = copy_with(run_folder, tmp_path / "old", lambda s: s.pop("schema_version"))
    with caplog.at_level(logging.WARNING, logger="vib.record"):
        saved = read_run(old)
    assert "schema 1: values are in the units its FMUs declared" in caplog.text
    assert saved.summary["criteria"]["p"]["energy_J"] == pytest.approx(10_000.0)


def test_a_newer_folder_is_refused_naming_the_writer(run_folder: Path, tmp_path: Path) -> None:
    newer = copy_with(run_folder, tmp_path / "newer", lambda s: s.update(schema_version=99))
    with pytest.raises(VibError, match=r"written by vib \S+, schema 99; this vib reads schema 2 and older"):
        read_run(newer)


@pytest.mark.parametrize("bad", ["two", True, 0, None])
def test_a_bad_schema_version_is_refused(run_folder: Path, tmp_path: Path, bad: object) -> None:
    folder = copy_with(run_folder, tmp_path / "bad", lambda s: s.update(schema_version=bad))
    with pytest.raises(VibError, match=r"schema_version .* is not a vib results schema version"):
        read_run(folder)


def test_a_summary_that_is_not_an_object_is_refused(run_folder: Path, tmp_path: Path) -> None:
    folder = tmp_path / "list"
    folder.mkdir()
    for f in run_folder.iterdir():
        (folder / f.name).write_bytes(f.read_bytes())
    (folder / "summary.json").write_text("[1, 2]")
    with pytest.raises(VibError, match=r"not a vib run summary"):
        read_run(folder)
