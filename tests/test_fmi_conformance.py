"""vib as an FMI importer of FMUs it has never seen (issue: FMUs from other tools).

Each case runs a small FMU of the conformance corpus (tests/conformance_fmus.py: our own C,
mimicking what other exporters deliver) through the whole pipeline: wiring, both engines,
the recorded result, the summary and the saved run folder. Values are checked against the
corpus FMUs' formulas, which are exact in binary floating point unless stated.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vib.errors import VibError, WiringError
from vib.graph import wire
from vib.manifest import load_architecture
from vib.record import read_run
from vib.simulation import load_components, recompute_criteria, run_summary, run_to_folder, simulate

FMI = pytest.mark.parametrize("fmi", [2, 3], ids=["fmi2", "fmi3"])
ENGINES = ("python", "native")


def manifest(tmp_path: Path, text: str, name: str = "arch.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def pair(tmp_path: Path, name: str, fmu: Path, connection: str, *, record: str | None = None,
         file: str = "arch.yaml") -> Path:
    """A manifest with two instances a, b of one FMU (inputs left at their starts unless
    connected), one connection, on the grid 0, 0.25, 0.5 s."""
    text = (f"name: {name}\ngrid: {{start: 0.0, stop: 0.5, step: 0.25}}\ncomponents:\n"
            f"  a: {{fmu: {fmu}, unconnected: allow}}\n  b: {{fmu: {fmu}, unconnected: allow}}\n"
            f"connections:\n  - {connection}\n")
    if record is not None:
        text += f"record: {record}\n"
    return manifest(tmp_path, text, file)


def run_both(path: Path, **kwargs: Any) -> dict[str, Any]:
    """Run with both engines (auto where the native one cannot run) and return them."""
    out = {}
    for engine in ("python", "auto"):
        out[engine] = simulate(path, engine=engine, **kwargs)
    return out


def same(a: Any, b: Any) -> None:
    assert a.columns == b.columns
    assert a.units == b.units
    np.testing.assert_array_equal(a.time, b.time)
    np.testing.assert_array_equal(a.values, b.values)


# -- results in SI -------------------------------------------------------------------


def units_manifest(tmp_path: Path, fmu: Path, probe: str = "load.P_el") -> Path:
    return manifest(tmp_path, f"""
name: vendor_units
grid: {{start: 0.0, stop: 1.0, step: 0.125}}
components:
  load: {{fmu: {fmu}, unconnected: [V_bus, P_demand]}}
probes:
  p: {{signal: {probe}, domain: electric, window: 0.5}}
record: {{signals: all}}
""")


@FMI
def test_results_are_si_whatever_unit_the_fmu_declares(conformance, tmp_path, fmi) -> None:
    fmu = conformance("units_load", fmi)
    results = run_both(units_manifest(tmp_path, fmu))
    same(results["python"], results["auto"])
    r = results["python"]
    unit = dict(zip(r.columns, r.units, strict=True))
    # kW -> W, deg -> rad, rpm -> rad/s, degC -> K (affine), V and A unchanged
    assert unit["load.P_el"] == "W"
    assert unit["load.theta"] == "rad"
    assert unit["load.speed"] == "rad/s"
    assert unit["load.T_out"] == "K"
    assert unit["load.I_bus"] == "A"
    np.testing.assert_array_equal(r.signal("load.P_el"), 10_000.0)  # 10 kW, exactly 1000 × 10
    np.testing.assert_allclose(r.signal("load.theta"), r.time, rtol=1e-15, atol=1e-16)  # 1 rad/s
    np.testing.assert_allclose(r.signal("load.speed"), 2 * math.pi, rtol=1e-15)  # 60 rpm
    np.testing.assert_allclose(r.signal("load.T_out"), 293.15, rtol=1e-15)  # 20 degC
    # unconnected inputs are recorded as what the FMU has: their start values (kW -> W)
    np.testing.assert_array_equal(r.signal("load.V_bus"), 270.0)
    np.testing.assert_array_equal(r.signal("load.P_demand"), 10_000.0)
    s = run_summary(r)
    assert s["criteria"]["p"]["energy_J"] == pytest.approx(10_000.0, rel=1e-14)
    assert s["criteria"]["p"]["average_W"] == pytest.approx(10_000.0, rel=1e-14)
    assert s["criteria"]["p"]["peak_W"] == pytest.approx(10_000.0, rel=1e-14)
    assert s["units"]["load.P_el"] == "W"


@FMI
def test_saved_run_and_recomputed_criteria_are_si(conformance, tmp_path, fmi) -> None:
    fmu = conformance("units_load", fmi)
    _result, summary = run_to_folder(units_manifest(tmp_path, fmu), tmp_path / "run", engine="python")
    saved = read_run(tmp_path / "run")
    assert saved.units["load.P_el"] == "W"
    np.testing.assert_array_equal(saved.frame["load.P_el"].to_numpy(), 10_000.0)
    again = recompute_criteria(saved)
    assert again["criteria"]["p"]["energy_J"] == pytest.approx(summary["criteria"]["p"]["energy_J"], rel=1e-15)
    on_disk = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert on_disk["criteria"]["p"]["average_W"] == pytest.approx(10_000.0, rel=1e-14)


@FMI
def test_a_probe_that_is_not_a_power_is_refused_with_its_unit(conformance, tmp_path, fmi) -> None:
    fmu = conformance("units_load", fmi)
    arch = load_architecture(units_manifest(tmp_path, fmu, probe="load.theta"))
    with pytest.raises(WiringError, match=r"probe load\.theta has the unit 'deg' \[rad\], expected a power"):
        wire(arch, load_components(arch))


@FMI
def test_vendor_units_give_the_si_models_criteria(conformance, built_fmus, tmp_path, fmi) -> None:
    """A generator droop loop feeding a kW-declaring load equals the same loop with the SI
    reference load (ElectricLoad, constant power): same physics, criteria in W."""
    vendor = conformance("units_load", fmi)
    # the demand: an empty node (sum 0) plus a connection offset, 10 kW in each load's unit
    common = """
grid: {{start: 0.0, stop: 2.0, step: 0.01}}
solver: {{tolerance: 1.0e-13}}
components:
  generator: {{fmu: {generator}, parameters: {{R_source: 0.44, P_0: 150.0}}, unconnected: [omega]}}
  load: {{fmu: {load}{extra}}}
nodes:
  bus: {{domain: electric, inputs: [load.I_bus]}}
  zero: {{domain: electric, inputs: []}}
connections:
  - bus -> generator.I_load
  - generator.V_bus -> load.V_bus
  - {{from: zero, to: load.P_demand, offset: {demand}}}
probes:
  load: {{signal: load.P_el, domain: electric, window: 0.5}}
  shaft: {{signal: generator.P_shaft, domain: mechanical, window: 0.5}}
"""
    si = manifest(tmp_path, "name: si\n" + common.format(
        generator=built_fmus["Generator", fmi], load=built_fmus["ElectricLoad", fmi],
        extra=", parameters: {k_Z: 0.0}", demand=10_000.0), "si.yaml")
    kw = manifest(tmp_path, "name: kw\n" + common.format(
        generator=built_fmus["Generator", fmi], load=vendor, extra="", demand=10.0), "kw.yaml")
    a = run_summary(simulate(si, engine="python"))
    b = run_summary(simulate(kw, engine="python"))
    for probe in ("load", "shaft"):
        for key in ("energy_J", "average_W", "peak_W"):
            assert b["criteria"][probe][key] == pytest.approx(a["criteria"][probe][key], rel=1e-12)


# -- every numeric type ----------------------------------------------------------------


def typed_chain(tmp_path: Path, fmu: Path, fmi: int, extra: str = "") -> Path:
    widths = ["int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64"] if fmi == 3 else []
    names = ["int", "bool", "enum", "real", *(["f32"] if fmi == 3 else []), *widths]
    conns = "\n".join(f"  - a.y_{n} -> b.u_{n}" for n in names)
    return manifest(tmp_path, f"""
name: typed
grid: {{start: 0.0, stop: 0.5, step: 0.25}}
components:
  a: {{fmu: {fmu}, unconnected: allow}}
  b: {{fmu: {fmu}, unconnected: allow}}
connections:
{conns}
{extra}
record: {{signals: all}}
""")


@FMI
def test_every_numeric_type_is_connected_and_recorded(conformance, tmp_path, fmi, caplog) -> None:
    fmu = conformance("typed", fmi)
    path = typed_chain(tmp_path, fmu, fmi)
    with caplog.at_level(logging.INFO, logger="vib"):
        results = run_both(path)
    same(results["python"], results["auto"])
    assert any("running on the Python engine" in r.getMessage() and "kernel exchanges scalar" in r.getMessage()
               for r in caplog.records)
    r = results["python"]
    assert r.engine["name"] == "python"
    # a: start values u_int = 3, u_bool = false, u_enum = 2, u_real = 1.5 -> y = u + 1, !u, u, 2u + u_int
    np.testing.assert_array_equal(r.signal("a.y_int"), 4.0)
    np.testing.assert_array_equal(r.signal("b.u_int"), 4.0)
    np.testing.assert_array_equal(r.signal("b.y_int"), 5.0)
    np.testing.assert_array_equal(r.signal("a.y_bool"), 1.0)
    np.testing.assert_array_equal(r.signal("b.y_bool"), 0.0)
    np.testing.assert_array_equal(r.signal("b.y_enum"), 2.0)
    np.testing.assert_array_equal(r.signal("a.y_real"), 2 * 1.5 + 3)
    np.testing.assert_array_equal(r.signal("b.y_real"), 2 * 6.0 + 4.0)
    if fmi == 3:
        np.testing.assert_array_equal(r.signal("b.u_uint8"), r.signal("a.y_uint8"))
        np.testing.assert_array_equal(r.signal("b.y_int64"), r.signal("a.y_int64") + 1)
        # Float32: y = 2u, exactly representable
        np.testing.assert_array_equal(r.signal("b.y_f32"), 2 * r.signal("a.y_f32"))
    # String variables are passed over when not connected
    assert not any(c.endswith("s_out") for c in r.columns)


@FMI
def test_native_engine_refuses_typed_exchanges_by_name(conformance, tmp_path, fmi) -> None:
    path = typed_chain(tmp_path, conformance("typed", fmi), fmi)
    with pytest.raises(VibError, match=r"engine 'native' cannot run typed: .* is a (Integer|Boolean|Enumeration|Float32|Int\w+|UInt\w+) variable"):
        simulate(path, engine="native")


@FMI
def test_real_into_integer_needs_rounding(conformance, tmp_path, fmi) -> None:
    fmu = conformance("typed", fmi)
    text = f"""
name: rounding
grid: {{start: 0.0, stop: 0.5, step: 0.25}}
components:
  a: {{fmu: {fmu}, unconnected: allow}}
  b: {{fmu: {fmu}, unconnected: allow}}
connections:
  - {{from: a.y_real, to: b.u_int{{rounding}}}}
record: {{signals: all}}
"""
    refused = manifest(tmp_path, text.replace("{rounding}", ""), "refused.yaml")
    arch = load_architecture(refused)
    with pytest.raises(WiringError, match=r"set 'rounding: true' on the connection"):
        wire(arch, load_components(arch))
    allowed = manifest(tmp_path, text.replace("{rounding}", ", rounding: true"), "allowed.yaml")
    r = simulate(allowed, engine="python")
    # a.y_real = 2*1.5 + 3 = 6 -> b.u_int = 6 -> b.y_int = 7
    np.testing.assert_array_equal(r.signal("b.u_int"), 6.0)
    np.testing.assert_array_equal(r.signal("b.y_int"), 7.0)


def test_a_connected_string_is_refused(conformance, tmp_path) -> None:
    fmu = conformance("typed", 3)
    path = pair(tmp_path, "strings", fmu, "a.s_out -> b.u_real")
    arch = load_architecture(path)
    with pytest.raises(WiringError, match=r"cannot connect a\.s_out: it is a String variable"):
        wire(arch, load_components(arch))


# -- arrays ----------------------------------------------------------------------------


def test_fmi3_arrays_whole_and_by_element(conformance, tmp_path) -> None:
    fmu = conformance("arrays", 3)
    path = pair(tmp_path, "arrays", fmu, "a.y -> b.u", record="{signals: all}")
    r = simulate(path, engine="auto")
    # a.u = (1, 2, 3) start -> a.y = (2, 4, 6) -> b.u -> b.y = (4, 8, 12); b.m[i,j] = u1*i + (j-1)
    for i, v in enumerate((1.0, 2.0, 3.0), start=1):
        np.testing.assert_array_equal(r.signal(f"a.u[{i}]"), v)
        np.testing.assert_array_equal(r.signal(f"b.u[{i}]"), 2 * v)
        np.testing.assert_array_equal(r.signal(f"b.y[{i}]"), 4 * v)
    np.testing.assert_array_equal(r.signal("b.total"), 12.0)
    for i in (1, 2):
        for j in (1, 2):
            np.testing.assert_array_equal(r.signal(f"b.m[{i},{j}]"), 2.0 * i + (j - 1))
    one = pair(tmp_path, "element", fmu, "a.m[2,2] -> b.u[3]", record="{signals: all}", file="element.yaml")
    r = simulate(one, engine="auto")
    # a.m[2,2] = 1*2 + 1 = 3 drives b.u[3]; b.u[1], b.u[2] keep their starts 1, 2
    np.testing.assert_array_equal(r.signal("b.u[3]"), 3.0)
    np.testing.assert_array_equal(r.signal("b.u[1]"), 1.0)
    np.testing.assert_array_equal(r.signal("b.y[3]"), 6.0)
    np.testing.assert_array_equal(r.signal("b.total"), 6.0)


def test_array_size_mismatch_is_one_clear_error(conformance, tmp_path) -> None:
    fmu = conformance("arrays", 3)
    path = pair(tmp_path, "mismatch", fmu, "a.m -> b.u")
    arch = load_architecture(path)
    with pytest.raises(WiringError, match=r"a\.m \(4 values\) -> b\.u \(3 values\): the sizes differ"):
        wire(arch, load_components(arch))


# -- aliases ---------------------------------------------------------------------------


@FMI
def test_an_alias_is_the_variable_it_aliases(conformance, tmp_path, fmi) -> None:
    fmu = conformance("aliases", fmi)
    path = pair(tmp_path, "aliases", fmu, "a.y_alias -> b.u", record="{signals: all, variables: [a.y_alias]}")
    results = run_both(path)
    same(results["python"], results["auto"])
    r = results["python"]
    np.testing.assert_array_equal(r.signal("b.u"), r.signal("a.y"))
    np.testing.assert_array_equal(r.signal("b.y"), 3 * r.signal("a.y"))


# -- termination requests ----------------------------------------------------------------


@FMI
def test_a_termination_request_ends_the_run_cleanly(conformance, tmp_path, fmi) -> None:
    fmu = conformance("terminator", fmi)
    path = manifest(tmp_path, f"""
name: terminating
grid: {{start: 0.0, stop: 1.0, step: 0.125}}
components:
  t: {{fmu: {fmu}, unconnected: [u]}}
probes:
  p: {{signal: t.y, domain: electric, window: 0.25}}
record: {{signals: all}}
""")
    results = {e: simulate(path, engine=e) for e in ENGINES}
    same(results["python"], results["native"])
    for r in results.values():
        # the doStep from t = 0.5 asks to terminate: the run ends at t = 0.5
        assert r.time[-1] == 0.5
        assert r.terminated is not None
        assert r.terminated["instance"] == "t"
        assert r.terminated["time"] == 0.5
        np.testing.assert_array_equal(r.signal("t.t_seen"), r.time)
    assert results["native"].terminated == results["python"].terminated
    _res, summary = run_to_folder(path, tmp_path / "run", engine="auto")
    assert summary["terminated"]["time"] == 0.5
    assert summary["criteria"]["p"]["stop_s"] == 0.5 if "stop_s" in summary["criteria"]["p"] else True
    assert any("asked to terminate" in n for n in summary["notes"])
    on_disk = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert on_disk["terminated"]["instance"] == "t"


def test_termination_with_decimation_keeps_the_last_point(conformance, tmp_path) -> None:
    fmu = conformance("terminator", 2)
    path = manifest(tmp_path, f"""
name: terminating
grid: {{start: 0.0, stop: 1.0, step: 0.125}}
components:
  t: {{fmu: {fmu}, unconnected: [u]}}
record: {{signals: all, decimation: 3}}
""")
    for engine in ENGINES:
        r = simulate(path, engine=engine)
        np.testing.assert_array_equal(r.time, [0.0, 0.375, 0.5])


# -- no units --------------------------------------------------------------------------


@FMI
def test_variables_without_units_run_and_are_noted_as_probes(conformance, tmp_path, fmi) -> None:
    fmu = conformance("no_units", fmi)
    path = manifest(tmp_path, f"""
name: unitless
grid: {{start: 0.0, stop: 0.5, step: 0.25}}
components:
  a: {{fmu: {fmu}, unconnected: [u]}}
probes:
  p: {{signal: a.y, domain: electric, window: 0.25}}
""")
    arch = load_architecture(path)
    wired = wire(arch, load_components(arch))
    assert any("a.y declares no unit; taken as a power" in n or "declares no unit" in n for n in wired.notes)
    r = simulate(path, engine="native")
    assert r.engine["name"] == "native"


# -- the seed example with a supplier's units ------------------------------------------


@pytest.fixture(scope="module")
def vendor_ema(tmp_path_factory: pytest.TempPathFactory) -> Any:
    from vendor_fmus import build_vendor_ema

    work = tmp_path_factory.mktemp("vendor_ema")
    cache: dict[int, Path] = {}

    def get(fmi: int) -> Path:
        if fmi not in cache:
            cache[fmi] = build_vendor_ema(work, fmi)
        return cache[fmi]

    return get


SEED = Path(__file__).resolve().parents[1] / "architectures" / "seed_example.yaml"


def seed_variant(tmp_path: Path, fmi: int, ema: str, extra: str = "") -> Path:
    text = SEED.read_text()
    text = text.replace("profile: ../profiles/seed_example",
                        f"profile: {SEED.parents[1] / 'profiles' / 'seed_example'}")
    text = text.replace("grid: {step: 0.01}", "grid: {start: 0.0, stop: 8.0, step: 0.01}")
    old = "  ema:\n    fmu: EMA\n    role: actuator\n"
    assert old in text
    text = text.replace(old, f"  ema:\n    fmu: {ema}\n    role: actuator\n{extra}")
    text = text.replace("probes:\n", "probes:\n  ema_el: {signal: ema.P_el, domain: electric, window: 2.0}\n", 1)
    name = "vendor" if extra else "reference"
    return manifest(tmp_path, text, f"seed_{name}.yaml")


@FMI
def test_seed_example_with_a_vendor_unit_ema_gives_the_si_criteria(vendor_ema, tmp_path, fmi) -> None:
    """deg / deg/s / deg/s2 / kN.m inputs and a kW output named ElecPower (mapped to the
    role's P_el): criteria in W equal the reference EMA's to 1e-12 relative."""
    reference = load_architecture(seed_variant(tmp_path, fmi, "EMA")).with_fmi_version(fmi)
    vendor = load_architecture(seed_variant(tmp_path, fmi, str(vendor_ema(fmi)), "    map: {P_el: ElecPower}\n"))
    vendor = vendor.with_fmi_version(fmi)
    a = simulate(reference, engine="native")
    b = simulate(vendor, engine="native")
    assert b.engine["name"] == "native"
    assert dict(zip(b.columns, b.units, strict=True))["ema.P_el"] == "W"
    assert dict(zip(b.columns, b.units, strict=True))["ema.phi"] == "rad"
    np.testing.assert_allclose(b.signal("ema.phi"), a.signal("ema.phi"), rtol=1e-13, atol=1e-15)
    sa, sb = run_summary(a), run_summary(b)
    for probe in ("ema_el", "engine_shaft"):
        for key in ("energy_J", "average_W", "peak_W"):
            assert sb["criteria"][probe][key] == pytest.approx(sa["criteria"][probe][key], rel=1e-12)
        assert sb["criteria"][probe]["peak_time_s"] == pytest.approx(sa["criteria"][probe]["peak_time_s"], abs=1e-9)
    assert sb["fuel"]["delta_kg"] == pytest.approx(sa["fuel"]["delta_kg"], rel=1e-12)
    assert sa["criteria"]["ema_el"]["energy_J"] > 100.0  # the actuator does draw power


@FMI
def test_vib_run_of_the_vendor_unit_seed_writes_the_bits_of_simulate(vendor_ema, built_fmus, tmp_path, fmi) -> None:
    """``vib run`` in its two processes (the parent validates the manifest, the forked child
    runs the frozen architecture and writes the Parquet files, the parent the summary) with
    the supplier-unit EMA: the run folder holds the bits and SI units of an in-process
    ``simulate`` of the same manifest, and the same criteria."""
    import os
    import subprocess
    import sys

    path = seed_variant(tmp_path, fmi, str(vendor_ema(fmi)), "    map: {P_el: ElecPower}\n")
    out = tmp_path / "run"
    root = Path(__file__).resolve().parents[1]
    env = {**os.environ, "VIB_BUILD_DIR": str(built_fmus.out_dir),  # type: ignore[attr-defined]
           "PYTHONPATH": str(root) + os.pathsep + os.environ.get("PYTHONPATH", "")}  # fmt: skip
    done = subprocess.run([sys.executable, "-m", "vib", "run", str(path), "--out", str(out), "--fmi-version", str(fmi),
                           "--engine", "native"], capture_output=True, text=True, env=env, check=False,
                          timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr
    saved = read_run(out)
    direct = simulate(load_architecture(path).with_fmi_version(fmi), engine="native")
    assert tuple(saved.frame.columns) == direct.columns
    assert np.array_equal(saved.frame.index.to_numpy(), direct.time)
    assert np.array_equal(saved.frame.to_numpy(), direct.values)
    assert saved.units["ema.P_el"] == "W"
    assert saved.units["ema.phi"] == "rad"
    expected = run_summary(direct)
    for probe in ("ema_el", "engine_shaft"):
        assert saved.summary["criteria"][probe] == expected["criteria"][probe]
    assert saved.summary["fuel"]["delta_kg"] == expected["fuel"]["delta_kg"]


# -- validate, check and run agree -----------------------------------------------------


def test_validate_refuses_an_archive_that_run_refuses(built_fmus, tmp_path) -> None:
    import warnings

    from broken_fmus import rewrite_fmu
    from vib.errors import ManifestError
    from vib.simulation import validate

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # zipfile warns "Duplicate name"
        hostile = rewrite_fmu(built_fmus["ElectricLoad", 2], tmp_path / "dup.fmu",
                              add={"modelDescription.xml": b"<fmiModelDescription/>"})
    path = manifest(tmp_path, f"""
name: dup
grid: {{start: 0.0, stop: 0.5, step: 0.25}}
components:
  load: {{fmu: {hostile}, unconnected: allow}}
""")
    messages = []
    for check in (lambda: validate(path), lambda: simulate(path, engine="python")):
        with pytest.raises(ManifestError) as e:
            check()
        messages.append(str(e.value))
    assert messages[0] == messages[1]
    assert "unsafe archive: duplicate entries: 'modelDescription.xml'" in messages[0]


def test_a_vendor_name_instead_of_the_role_name_suggests_the_map(vendor_ema, tmp_path) -> None:
    vendor = load_architecture(seed_variant(tmp_path, 2, str(vendor_ema(2)), "    map: {P_el: ElecPower}\n"))
    text = vendor.path.read_text().replace("signal: ema.P_el", "signal: ema.ElecPower")
    path = manifest(tmp_path, text, "vendor_name.yaml")
    arch = load_architecture(path)
    with pytest.raises(WiringError, match=r"ema\.ElecPower: 'ElecPower' is the FMU's own name of the role "
                       r"variable 'P_el' \(map: \{P_el: ElecPower\}\); refer to it as ema\.P_el"):
        wire(arch, load_components(arch))


def test_a_missing_role_name_suggests_a_map_entry(vendor_ema, tmp_path) -> None:
    path = seed_variant(tmp_path, 2, str(vendor_ema(2)))  # no map: P_el does not exist
    arch = load_architecture(path)
    with pytest.raises(WiringError, match=r"ema \(EMA\.fmu\) has no variable 'P_el'.*add 'map: \{P_el: <name>\}'"):
        wire(arch, load_components(arch))


def test_inspect_says_which_interfaces_the_fmu_offers(built_fmus, tmp_path, capsys) -> None:
    from broken_fmus import rewrite_fmu
    from vib.cli import main
    from vib.fmu import read_model_info

    def add_se(xml: str) -> str:
        return xml.replace("<CoSimulation", '<ScheduledExecution modelIdentifier="ElectricLoad"/>\n  <CoSimulation', 1)

    fmu = rewrite_fmu(built_fmus["ElectricLoad", 3], tmp_path / "se.fmu", edit_xml=add_se)
    assert read_model_info(fmu).interfaces == ("cs", "se")
    assert main(["inspect", str(fmu)]) == 0
    assert "interfaces:        co-simulation, scheduled execution\n" in capsys.readouterr().out

    def se_only(xml: str) -> str:
        start = xml.index("<CoSimulation")
        end = xml.index("/>", start) + 2
        return xml[:start] + '<ScheduledExecution modelIdentifier="ElectricLoad"/>' + xml[end:]

    only = rewrite_fmu(built_fmus["ElectricLoad", 3], tmp_path / "se_only.fmu", edit_xml=se_only)
    from vib.errors import FMULoadError

    with pytest.raises(FMULoadError, match=r"declares neither <CoSimulation> nor <ModelExchange>"):
        read_model_info(only)


def test_a_study_shows_a_terminated_run(conformance, tmp_path, capsys) -> None:
    from vib.cli import main

    fmu = conformance("terminator", 3)
    path = manifest(tmp_path, f"""
name: terminating
grid: {{start: 0.0, stop: 1.0, step: 0.125}}
components:
  t: {{fmu: {fmu}, unconnected: [u]}}
probes:
  p: {{signal: t.y, domain: electric, window: 0.25}}
""")
    full = manifest(tmp_path, f"""
name: full
grid: {{start: 0.0, stop: 0.25, step: 0.125}}
components:
  t: {{fmu: {fmu}, unconnected: [u]}}
probes:
  p: {{signal: t.y, domain: electric, window: 0.25}}
""", "full.yaml")
    out = tmp_path / "study"
    assert main(["compare", str(path), str(full), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    import pandas as pd

    table = pd.read_csv(out / "comparison.csv")
    row = table.set_index("architecture").loc["terminating"]
    assert row["status"] == "terminated"
    assert row["terminated_at_s"] == 0.5
    assert "t asked to terminate at t=0.5 s" in row["error"]
    md = (out / "comparison.md").read_text()
    assert "terminated at 0.5 s [1]" in md
    assert "Failed or terminated runs:" in md
    assert table.set_index("architecture").loc["full"]["status"] == "ok"


@FMI
def test_a_vendor_unit_ema_recording_only_probes_reads_less_and_keeps_the_si_bits(vendor_ema, tmp_path, fmi) -> None:
    """With ``record: {signals: probes}`` the vendor EMA's outputs nothing uses are not read
    (vib.graph._drop_unread_gets); its kW ElecPower probe, converted to W, and the fuel are
    the same bits as with every signal recorded and read."""
    from vib.graph import Exchange, Loop

    vendor = load_architecture(seed_variant(tmp_path, fmi, str(vendor_ema(fmi)), "    map: {P_el: ElecPower}\n"))
    everything = vendor.with_fmi_version(fmi)
    probes_only = dataclasses.replace(everything, record=everything.record.model_copy(update={"signals": "probes"}))
    a = simulate(everything, engine="native")
    b = simulate(probes_only, engine="native")
    assert dict(zip(b.columns, b.units, strict=True))["ema.P_el"] == "W"
    assert "ema.phi" in a.columns and "ema.phi" not in b.columns
    for name in b.columns:
        np.testing.assert_array_equal(b.signal(name), a.signal(name))
    assert run_summary(b)["fuel"]["delta_kg"] == run_summary(a)["fuel"]["delta_kg"]

    from vib.graph import wire
    from vib.profile import load_profile
    from vib.simulation import load_components

    def values_read(arch) -> int:
        w = wire(arch, load_components(arch), load_profile(arch.profile))
        ops = [b for op in w.schedule for b in (op.body if isinstance(op, Loop) else (op,))]
        return sum(len(ex.get_slots) for ex in ops if isinstance(ex, Exchange))

    assert values_read(probes_only) < values_read(everything)
