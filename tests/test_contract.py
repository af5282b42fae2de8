"""The results contract (vib.contract, read and written by vib.record): what the writers write
validates and round-trips; old folders load or are refused naming their schema; bad files
give one error naming the file and the field; ``vib.read_study``; ``.frame`` on both results."""

from __future__ import annotations

import inspect
import json
import logging
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import vib
from vib.cli import main
from vib.contract import (
    SCHEMA_VERSION,
    FuelBreakdown,
    ParquetMeta,
    RunError,
    RunSummary,
    StudyState,
)
from vib.errors import VibError
from vib.fuel import fuel_breakdown
from vib.record import (
    RunResult,
    SavedRun,
    read_run,
    read_study_state,
    read_summary,
    summary_model,
    write_run,
    write_study_state,
    write_summary,
)
from vib.simulation import run_summary, run_to_folder, simulate
from vib.study import RunSpec, load_study, plan_study, run_study

# --- a small run and a small study -------------------------------------------------------------

RUN = """
name: contract
grid: {{start: 0.0, stop: 1.0, step: 0.25}}
components:
  load: {{fmu: {fmu}, unconnected: [V_bus, P_demand]}}
probes:
  p: {{signal: load.P_el, domain: electric, window: 0.5}}
"""


@pytest.fixture(scope="module")
def run_folder(conformance, tmp_path_factory: pytest.TempPathFactory) -> Path:
    work = tmp_path_factory.mktemp("contract-run")
    manifest = work / "arch.yaml"
    manifest.write_text(RUN.format(fmu=conformance("units_load", 2)))
    run_to_folder(manifest, work / "run", engine="python")
    return work / "run"


SIDECAR = """\
name: {name}
data: {name}.csv
channels:
  P: {{unit: kW, treatment: linear}}
  N2: {{unit: rpm, treatment: hold}}
  fuel: {{unit: kg/s, treatment: hold}}
"""

# the engine's itemised fuel outputs are recorded (a fuel breakdown) and the generator has a
# mass (the weight criterion): every optional part of summary.json is written
ARCH = """\
name: {name}
grid: {{step: 1.0}}
profile: calm.yaml
record:
  variables: [eng.mdot_fuel_shaft, eng.mdot_fuel_bleed, eng.mdot_fuel_ram, eng.dmdot_dmass]
components:
  eng: {{fmu: Engine, unconnected: [mdot_bleed, thrust, throttle, D_ram, m_aircraft]}}
  gen: {{fmu: Generator, parameters: {{P_0: 6000.0{extra}}}, mass: {{value: 57.42, source: "docs/data.md §9.5 [V]"}}}}
  load: {{fmu: ElectricLoad}}
connections:
  - eng.omega_out -> gen.omega
  - gen.P_shaft -> eng.P_shaft
  - load.I_bus -> gen.I_load
  - gen.V_bus -> load.V_bus
inputs:
  - {{channel: P, to: load.P_demand}}
  - {{channel: N2, to: eng.omega_spool}}
  - {{channel: fuel, to: eng.mdot_fuel_base}}
probes:
  shaft: {{signal: gen.P_shaft, domain: mechanical, window: 5}}
  bus: {{signal: load.P_el, domain: electric, window: 5, total: false}}
fuel: [eng.mdot_fuel_delta]
baseline_fuel: [eng.mdot_fuel_base]
"""


@pytest.fixture(scope="module")
def study(built_fmus, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A study of two runs (a parameter sweep) and one that fails at its first step."""
    root = tmp_path_factory.mktemp("contract-study")
    t = np.arange(0, 31.0)
    pd.DataFrame({"time": t, "P": 20.0 + 10 * np.sin(t / 5), "N2": 14460.0, "fuel": 0.34}).to_csv(
        root / "calm.csv", index=False)
    (root / "calm.yaml").write_text(SIDECAR.format(name="calm"))
    good = root / "good.yaml"
    good.write_text(ARCH.format(name="good", extra=""))
    # omega_min above the spool speed: the generator returns Error at the first step
    broken = root / "broken.yaml"
    broken.write_text(ARCH.format(name="broken", extra=", omega_min: 5000.0"))
    out = root / "out"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
        plan = plan_study([good, broken], out, sets=["gen.P_0=6000,2000"])
        result = run_study(plan, out, workers=1, quiet=True)
        assert [o.status for o in result.outcomes] == ["ok", "ok", "failed", "failed"]
        yield out


def folders(study: Path) -> dict[str, list[Path]]:
    state = json.loads((study / "study.json").read_text())
    out: dict[str, list[Path]] = {}
    for r in state["runs"]:
        out.setdefault(r["status"], []).append(study / r["folder"])
    return out


# --- what the writers write validates and round-trips ------------------------------------------


def test_summary_json_of_a_study_run_validates_and_round_trips(study: Path) -> None:
    for folder in folders(study)["ok"]:
        text = (folder / "summary.json").read_text()
        model = RunSummary.model_validate_json(text)
        assert model.as_json() == json.loads(text)
        assert model.schema_version == SCHEMA_VERSION == 2
        # every optional part is there, typed
        assert model.fuel_breakdown is not None
        assert model.fuel_breakdown.offtake_kg == pytest.approx(model.fuel.delta_kg, rel=1e-9)  # type: ignore[union-attr]
        assert model.weight is not None
        assert model.weight.equipment_kg == 57.42
        assert model.probes["bus"].total is False
        assert model.total is not None
        assert model.total.probes == ["shaft"]  # 'bus' does not count in the total
        assert model.run_id is not None
        assert model.run_id.startswith(folder.name[-12:])
        assert model.parameters["gen.P_0"] in (6000, 2000)
        assert model.provenance.vib_version == vib.__version__
        assert model.run.engine["name"] in ("native", "python")
        assert model.units["gen.P_shaft"] == "W"


def test_study_json_and_error_json_validate_and_round_trip(study: Path) -> None:
    text = (study / "study.json").read_text()
    state = StudyState.model_validate_json(text)
    assert state.as_json() == json.loads(text)
    assert state.schema_version == SCHEMA_VERSION
    assert [r.status for r in state.runs] == ["ok", "ok", "failed", "failed"]
    assert [dict(r.spec.parameters)["gen.P_0"] for r in state.runs] == [6000, 2000, 6000, 2000]
    for entry in state.runs[2:]:
        text = (study / entry.folder / "error.json").read_text()
        error = RunError.model_validate_json(text)
        assert error.as_json() == json.loads(text)
        assert error.run_id == entry.run_id
        assert error.error == entry.error
        assert "gen (Generator.fmu)" in (error.error or "")


def test_the_parquet_metadata_validates(run_folder: Path) -> None:
    raw = pq.read_schema(run_folder / "timeseries.parquet").metadata
    meta = ParquetMeta(schema_version=int(raw[b"vib.schema"]), vib_version=raw[b"vib.version"].decode(),
                       units=json.loads(raw[b"vib.units"]), loops=json.loads(raw[b"vib.loops"]))
    assert meta.schema_version == SCHEMA_VERSION
    assert meta.units["load.P_el"] == "W"
    assert read_run(run_folder).units == meta.units


def test_a_fuel_breakdown_with_phases_validates() -> None:
    t = np.linspace(0.0, 100.0, 101)
    columns = {f"e.{v}": np.full_like(t, 1e-3) for v in ("mdot_fuel_shaft", "mdot_fuel_bleed", "mdot_fuel_ram",
                                                          "dmdot_dmass", "mdot_fuel_base")}
    b = fuel_breakdown(t, columns.__getitem__, ["e"], phases=[("climb", 0.0, 40.0), ("cruise", 40.0, 100.0)],
                       equipment_mass_kg=10.0)
    model = FuelBreakdown.model_validate(b)
    assert model.as_json() == json.loads(json.dumps(b))
    assert model.phases is not None
    assert model.phases["climb"].duration_s == 40.0
    assert model.engines["e"].weight == pytest.approx(10.0 * 1e-3 * 100.0)  # 10 kg x 1e-3 kg/s/kg x 100 s


def test_the_writer_refuses_a_summary_off_the_contract(run_folder: Path, tmp_path: Path) -> None:
    saved = read_run(run_folder)
    bad = json.loads(json.dumps(saved.summary))
    bad["criteria"]["p"]["peak_W"] = "high"
    result = simulate(run_folder.parent / "arch.yaml", engine="python")
    with pytest.raises(ValueError, match=r"cannot write .*summary\.json: criteria\.p\.peak_W: Input should be a valid number \(got \"high\"\)"):
        write_run(result, tmp_path / "never", bad)
    assert not (tmp_path / "never").exists()  # nothing written
    with pytest.raises(ValueError, match=r"a run summary: run\.steps: Input should be a valid integer \(got true\)"):
        summary_model({**saved.summary, "run": {**saved.summary["run"], "steps": True}})


def test_vib_criteria_write_keeps_the_file_on_the_contract(run_folder: Path, tmp_path: Path, capsys) -> None:
    folder = copy_run(run_folder, tmp_path / "again")
    assert main(["criteria", str(folder), "--window", "0.25", "--write"]) == 0
    assert "wrote" in capsys.readouterr().err
    model = read_summary(folder)
    assert model.criteria["p"].window_s == 0.25
    # the units_load FMU draws a constant 10 kW: any window gives the same peak
    assert model.criteria["p"].peak_W == pytest.approx(10_000.0)
    assert model.as_json() == json.loads((folder / "summary.json").read_text())


# --- old folders ---------------------------------------------------------------------------------

#: summary.json as the first vib wrote it (schema 1, no schema_version): no probe 'total', no
#: units/terminated/notes, no run.engine or provenance.engine, no fuel breakdown or weight
SCHEMA_1 = {
    "architecture": "old",
    "description": "",
    "probes": {"p": {"signal": "load.P_el", "domain": "electric", "window": 0.5}},
    "fuel_signals": [],
    "baseline_fuel_signals": [],
    "interpolation": "linear",
    "start_s": 0.0,
    "stop_s": 1.0,
    "criteria": {"p": {"energy_J": 10000.0, "average_W": 10000.0, "peak_W": 10000.0, "peak_time_s": 0.5,
                       "window_s": 0.5, "domain": "electric"}},
    "domains": {"electric": {"energy_J": 10000.0, "average_W": 10000.0, "peak_W": 10000.0, "peak_time_s": 0.5,
                             "window_s": 0.5, "probes": ["p"]}},
    "total": {"energy_J": 10000.0, "average_W": 10000.0, "peak_W": 10000.0, "peak_time_s": 0.5,
              "window_s": 0.5, "probes": ["p"]},
    "fuel": None,
    "loops": {},
    "nodes": {},
    "run": {"steps": 4, "recorded_points": 5, "wall_time_s": 0.01},
    "provenance": {
        "vib_version": "0.0.1", "fmpy_version": "0.3.20", "numpy_version": "1.26.4", "python": "3.11.4",
        "platform": "Linux", "manifest": "old.yaml", "manifest_digest": "0" * 64,
        "manifest_files": {"old.yaml": "0" * 64},
        "fmus": {"load": {"file": "load.fmu", "sha256": "1" * 64, "fmi_version": "2.0"}},
        "profile": None,
        "grid": {"start": 0.0, "stop": 1.0, "step": 0.25, "n_steps": 4},
    },
}


def write_schema_1_folder(folder: Path, summary: dict[str, Any]) -> Path:
    folder.mkdir()
    t = np.linspace(0.0, 1.0, 5)
    table = pa.Table.from_arrays([pa.array(t), pa.array(np.full_like(t, 10.0))], names=["time", "load.P_el"])
    # schema 1 metadata: units (as the FMU declared them) only
    pq.write_table(table.replace_schema_metadata({b"vib.units": json.dumps({"load.P_el": "kW"}).encode()}),
                   folder / "timeseries.parquet")
    (folder / "summary.json").write_text(json.dumps(summary, indent=2))
    return folder


def test_a_schema_1_folder_loads_with_the_defaults_of_what_it_lacks(tmp_path: Path, caplog) -> None:
    folder = write_schema_1_folder(tmp_path / "old", SCHEMA_1)
    with caplog.at_level(logging.WARNING, logger="vib.record"):
        saved = read_run(folder)
    assert "written by vib 0.0.1, schema 1: values are in the units its FMUs declared" in caplog.text
    assert saved.contents.schema_version == 1
    assert saved.contents.probes["p"].total is True
    assert saved.contents.units == {}
    assert saved.contents.notes == []
    assert saved.contents.terminated is None
    assert saved.contents.run.engine == {}
    assert saved.contents.fuel_breakdown is None
    assert saved.summary == SCHEMA_1  # read back as written, nothing added
    assert saved.units == {"load.P_el": "kW"}
    np.testing.assert_array_equal(saved.frame["load.P_el"].to_numpy(), 10.0)


def test_a_schema_1_folder_lacking_a_field_is_refused_naming_its_schema(tmp_path: Path) -> None:
    old = {k: v for k, v in SCHEMA_1.items() if k != "run"}
    folder = write_schema_1_folder(tmp_path / "old", old)
    with pytest.raises(VibError, match=r"summary\.json: written by vib 0\.0\.1, schema 1; this vib reads schema 2, "
                                       r"and older files only where they hold what it needs: run: Field required$"):
        read_run(folder)


def test_a_newer_parquet_file_is_refused_naming_the_writer(run_folder: Path, tmp_path: Path) -> None:
    folder = copy_run(run_folder, tmp_path / "newer")
    ts = folder / "timeseries.parquet"
    table = pq.read_table(ts)
    meta = {**table.schema.metadata, b"vib.schema": b"7", b"vib.version": b"9.0"}
    pq.write_table(table.replace_schema_metadata(meta), ts)
    with pytest.raises(VibError, match=r"timeseries\.parquet: written by vib 9\.0, schema 7; this vib reads schema 2 and older"):
        read_run(folder)


# --- bad files ---------------------------------------------------------------------------------


def copy_run(run_folder: Path, dest: Path) -> Path:
    dest.mkdir()
    for f in run_folder.iterdir():
        (dest / f.name).write_bytes(f.read_bytes())
    return dest


def edit(key: str, value: Any) -> Callable[[dict[str, Any]], None]:
    def apply(summary: dict[str, Any]) -> None:
        *path, last = key.split(".")
        node = summary
        for k in path:
            node = node[k]
        if value is KeyError:
            del node[last]
        else:
            node[last] = value
    return apply


@pytest.mark.parametrize(("change", "message"), [
    (edit("criteria.p.peak_W", "high"), r"criteria\.p\.peak_W: Input should be a valid number \(got \"high\"\)"),
    (edit("run.steps", 4.5), r"run\.steps: Input should be a valid integer \(got 4\.5\)"),
    (edit("probes.p.domain", "thermal"), r"probes\.p\.domain: Input should be 'electric', 'mechanical', 'hydraulic' or 'pneumatic'"),
    (edit("provenance", KeyError), r"provenance: Field required$"),
    (edit("criteria.p.energy_J", KeyError), r"criteria\.p\.energy_J: Field required$"),
    (edit("surprise", 1), r"surprise: Extra inputs are not permitted \(got 1\)"),
    (edit("fuel", [1, 2]), r"fuel: Input should be an object \(got list\)"),
], ids=["wrong-type", "float-for-int", "unknown-domain", "missing-section", "missing-key", "unknown-key", "list-for-object"])
def test_a_summary_off_the_contract_is_refused_naming_the_file_and_the_field(
    run_folder: Path, tmp_path: Path, change: Callable[[dict[str, Any]], None], message: str
) -> None:
    folder = copy_run(run_folder, tmp_path / "bad")
    summary = json.loads((folder / "summary.json").read_text())
    change(summary)
    (folder / "summary.json").write_text(json.dumps(summary))
    with pytest.raises(VibError, match=rf"^{folder}/summary\.json: {message}"):
        read_run(folder)


def test_a_truncated_summary_is_refused_with_its_line(run_folder: Path, tmp_path: Path) -> None:
    folder = copy_run(run_folder, tmp_path / "cut")
    text = (folder / "summary.json").read_text()
    (folder / "summary.json").write_text(text[: len(text) // 2])
    with pytest.raises(VibError, match=r"summary\.json:\d+:\d+: not valid JSON \(.*\); is the file truncated\?"):
        read_run(folder)


def test_a_summary_that_is_not_utf8_is_refused(run_folder: Path, tmp_path: Path) -> None:
    folder = copy_run(run_folder, tmp_path / "binary")
    (folder / "summary.json").write_bytes(b"\xff\xfe{")
    with pytest.raises(VibError, match=r"summary\.json: cannot read: 'utf-8' codec can't decode"):
        read_run(folder)


def test_bad_parquet_metadata_is_refused_naming_the_entry(run_folder: Path, tmp_path: Path) -> None:
    folder = copy_run(run_folder, tmp_path / "meta")
    ts = folder / "timeseries.parquet"
    table = pq.read_table(ts)
    pq.write_table(table.replace_schema_metadata({**table.schema.metadata, b"vib.units": b"{not json"}), ts)
    with pytest.raises(VibError, match=r"timeseries\.parquet: schema metadata vib\.units: not valid JSON"):
        read_run(folder)
    pq.write_table(table.replace_schema_metadata({**table.schema.metadata, b"vib.units": b'{"load.P_el": 1}'}), ts)
    with pytest.raises(VibError, match=r"timeseries\.parquet: units\.load\.P_el: Input should be a valid string \(got 1\)"):
        read_run(folder)


def test_the_cli_reports_a_bad_summary_in_one_line_and_exits_2(run_folder: Path, tmp_path: Path, capsys) -> None:
    folder = copy_run(run_folder, tmp_path / "cli")
    summary = json.loads((folder / "summary.json").read_text())
    summary["criteria"]["p"]["window_s"] = None
    (folder / "summary.json").write_text(json.dumps(summary))
    assert main(["criteria", str(folder)]) == 2
    err = capsys.readouterr().err
    assert f"{folder}/summary.json: criteria.p.window_s: Input should be a valid number (got null)" in err
    assert "Traceback" not in err


def test_a_bad_study_json_is_refused_naming_the_field(study: Path, tmp_path: Path) -> None:
    copy = tmp_path / "s"
    copy.mkdir()
    state = json.loads((study / "study.json").read_text())
    state["runs"][1]["status"] = "done"
    (copy / "study.json").write_text(json.dumps(state))
    with pytest.raises(VibError, match=r"study\.json: runs\[1\]\.status: Input should be 'pending', 'ok', 'skipped' or 'failed' \(got \"done\"\)"):
        vib.read_study(copy)
    (copy / "study.json").write_text(json.dumps({**state, "schema_version": 5}))
    with pytest.raises(VibError, match=rf"study\.json: written by vib {vib.__version__}, schema 5; this vib reads schema 2 and older"):
        vib.read_study(copy)
    with pytest.raises(VibError, match=r"not a study folder: study\.json is missing"):
        vib.read_study(tmp_path)


# --- read_study ----------------------------------------------------------------------------------


def test_read_study_gives_the_numbers_of_comparison_csv_with_units(study: Path) -> None:
    df = vib.read_study(study)
    csv = pd.read_csv(study / "comparison.csv")
    assert list(df.columns) == list(csv.columns)
    assert len(df) == len(csv) == 4
    numeric = [c for c in csv.columns if pd.api.types.is_numeric_dtype(csv[c])]
    assert {"total_peak_W", "fuel_delta_kg", "mechanical_energy_J", "peak:shaft_W", "fuel_total_kg"} <= set(numeric)
    for col in numeric:
        # comparison.csv holds 10 significant digits (float_format "%.10g")
        np.testing.assert_allclose(df[col].to_numpy(dtype=float), csv[col].to_numpy(dtype=float), rtol=1e-9,
                                   equal_nan=True, err_msg=col)
    text = [c for c in csv.columns if c not in numeric]
    pd.testing.assert_frame_equal(df[text].fillna("").astype(str), csv[text].fillna("").astype(str))
    units = df.attrs["units"]
    assert set(numeric) <= set(units)  # every number has its unit
    assert units["total_peak_W"] == "W"
    assert units["mechanical_energy_J"] == "J"
    assert units["peak:shaft_W"] == "W"
    assert units["fuel_delta_kg"] == "kg"
    assert units["fuel_delta_percent"] == "%"
    assert units["fuel_power_kW"] == "kW"
    assert units["fuel_flow_kg_per_h"] == "kg/h"
    assert units["fuel_weight_kg_per_kg"] == "kg/kg"
    assert "architecture" not in units
    assert list(df["status"]) == ["ok", "ok", "failed", "failed"]
    # the swept parameter changes the result: not one row copied four times
    assert df.loc[0, "total_peak_W"] != df.loc[1, "total_peak_W"]


# --- .frame ----------------------------------------------------------------------------------------


def test_frame_is_the_same_kind_of_member_on_both_results(run_folder: Path, tmp_path: Path) -> None:
    assert isinstance(inspect.getattr_static(RunResult, "frame"), property)
    result = simulate(run_folder.parent / "arch.yaml", engine="python")
    saved = read_run(write_run(result, tmp_path / "again", run_summary(result)))
    assert isinstance(saved, SavedRun)
    for frame in (result.frame, saved.frame):
        assert isinstance(frame, pd.DataFrame)
        assert frame.index.name == "time"
    assert result.frame is result.frame  # built once, like the attribute of SavedRun
    assert list(result.frame.columns) == list(result.columns)
    pd.testing.assert_frame_equal(result.frame, saved.frame)
    np.testing.assert_array_equal(result.frame["load.P_el"].to_numpy(), result.signal("load.P_el"))


def test_recomputing_a_schema_1_folder_keeps_its_schema(tmp_path: Path, capsys) -> None:
    folder = write_schema_1_folder(tmp_path / "old", SCHEMA_1)
    assert main(["criteria", str(folder), "--write"]) == 0
    capsys.readouterr()
    written = json.loads((folder / "summary.json").read_text())
    # the time series is unchanged (values as the FMU declared them, kW): still schema 1
    assert "schema_version" not in written
    # recomputed from the series: 10 (kW, as recorded) over 1 s, not the 10000 J of the file
    assert written["criteria"]["p"]["energy_J"] == pytest.approx(10.0)
    assert {k: v for k, v in written.items() if k not in ("criteria", "domains", "total")} == {
        k: v for k, v in SCHEMA_1.items() if k not in ("criteria", "domains", "total")}


# --- properties -----------------------------------------------------------------------------------

numbers = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=40, deadline=None)
@given(energy=numbers, peak=numbers, delta=st.one_of(st.none(), numbers))
def test_any_float_survives_the_round_trip_through_summary_json(run_folder: Path, energy: float, peak: float,
                                                                 delta: float | None) -> None:
    """NaN and ±inf too: json writes them as NaN/Infinity, and the reader accepts them back."""
    import tempfile

    summary = json.loads(json.dumps(read_run(run_folder).summary))
    summary["criteria"]["p"].update(energy_J=energy, peak_W=peak)
    summary["fuel"] = None if delta is None else {"delta_kg": delta, "baseline_kg": None, "delta_percent": None}
    with tempfile.TemporaryDirectory() as tmp:
        write_summary(Path(tmp), summary)
        back = read_summary(Path(tmp))
    for got, want in ((back.criteria["p"].energy_J, energy), (back.criteria["p"].peak_W, peak)):
        assert got == want or (np.isnan(got) and np.isnan(want))
    if delta is None:
        assert back.fuel is None
    else:
        assert back.fuel is not None
        assert back.fuel.delta_kg == delta or (np.isnan(back.fuel.delta_kg) and np.isnan(delta))


scalars = st.one_of(st.booleans(), st.integers(-(2**53), 2**53), st.floats(allow_nan=False), st.text(max_size=8))


@settings(max_examples=60, deadline=None)
@given(parameters=st.lists(st.tuples(st.text(min_size=1, max_size=8), scalars), max_size=3),
       variant=st.lists(st.tuples(st.text(max_size=5), st.text(max_size=5)), max_size=2))
def test_a_run_spec_comes_back_from_study_json_unchanged(parameters: list[tuple[str, Any]],
                                                         variant: list[tuple[str, str]]) -> None:
    """bool stays bool, 1 stays int, 1.0 stays float: the spec (and so the run id) is the same."""
    import dataclasses
    import tempfile

    spec = RunSpec("m.yaml", None, tuple(parameters), (("slot", "/x.yaml"),), "lbl", tuple(variant))
    with tempfile.TemporaryDirectory() as tmp:
        write_study_state(Path(tmp), {"runs": [{"run_id": "r" * 64, "folder": "runs/x", "architecture": "a",
                                                 "profile": "p", "spec": dataclasses.asdict(spec),
                                                 "status": "pending"}]})
        back = read_study_state(Path(tmp)).runs[0].spec
    again = RunSpec(back.manifest, back.profile, back.parameters, back.substitutions, back.label, back.variant)
    assert again == spec
    assert [type(v) for _, v in again.parameters] == [type(v) for _, v in spec.parameters]


def test_load_study_gives_back_the_plan_and_outcomes(study: Path) -> None:
    result = load_study(study)
    state = json.loads((study / "study.json").read_text())
    assert [o.run.run_id for o in result.outcomes] == [r["run_id"] for r in state["runs"]]
    assert [o.status for o in result.outcomes] == ["ok", "ok", "failed", "failed"]
    assert [dict(o.run.spec.parameters) for o in result.outcomes] == [{"gen.P_0": p} for p in (6000, 2000, 6000, 2000)]
    ok = result.outcomes[0]
    assert ok.contents is not None
    assert ok.contents.run_id == ok.run.run_id
    assert result.outcomes[2].contents is None
    assert "gen (Generator.fmu)" in (result.outcomes[2].error or "")


def test_reading_results_imports_no_numerics_or_fmi() -> None:
    # vib.record (and so vib.read_run) stays light: the contract does not import
    # vib.criteria (scipy), and pandas/pyarrow are imported only when a folder is read
    import subprocess
    import sys

    code = "import sys, vib.record; print(sorted(m for m in ('scipy', 'pandas', 'pyarrow', 'fmpy') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
