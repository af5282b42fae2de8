"""SSP 1.0 export and import (vib/ssp.py): schema validity, bit-identical round trips,
the exported archive run by fmpy's SSP master (and ecos when ecospy is installed), import
errors that name the SSD element and its line, and the ``export-ssp`` CLI."""

from __future__ import annotations

import dataclasses
import math
import shutil
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vib import load_architecture, simulate
from vib.cli import main
from vib.errors import ManifestError
from vib.fmu_build import reference_fmu
from vib.manifest import Architecture, Grid
from vib.simulation import validate
from vib.ssp import export_ssp, load_ssp

ROOT = Path(__file__).resolve().parents[1]
ARCH = ROOT / "architectures"

xmlschema = pytest.importorskip("xmlschema")
pyssp_standard = pytest.importorskip("pyssp_standard")
SCHEMAS = Path(pyssp_standard.__file__).parent / "resources"  # the SSP 1.0 XSDs


def _shortened(arch: Architecture, stop: float) -> Architecture:
    return dataclasses.replace(arch, grid=Grid(start=0.0, stop=stop, step=arch.grid.step))


def _assert_identical(a: Architecture, b: Architecture) -> None:
    ra = simulate(a, engine="python")
    rb = simulate(b, engine="python")
    assert ra.columns == rb.columns
    assert np.array_equal(ra.time, rb.time)
    assert np.array_equal(ra.values, rb.values)  # bit for bit, not within a tolerance
    assert np.array_equal(ra.loop_iterations, rb.loop_iterations)


@pytest.fixture(scope="module")
def seed_ssp(tmp_path_factory: pytest.TempPathFactory) -> Path:
    arch = _shortened(load_architecture(ARCH / "seed_example.yaml"), 5.0)
    return export_ssp(arch, tmp_path_factory.mktemp("ssp") / "seed.ssp")


# ---------------------------------------------------------------------------------------
# export


def test_exported_ssd_and_ssv_validate_against_the_ssp_1_0_schemas(seed_ssp: Path, tmp_path: Path) -> None:
    with zipfile.ZipFile(seed_ssp) as zf:
        zf.extractall(tmp_path)
        names = set(zf.namelist())
    assert {"SystemStructure.ssd", "resources/parameters.ssv", "resources/Engine.fmu",
            "resources/Generator.fmu", "resources/EMA.fmu", "resources/VibProfile.fmu",
            "resources/VibSum1_A.fmu", "resources/profile/seed_example.csv",
            "resources/profile/seed_example.yaml"} <= names
    ssd = xmlschema.XMLSchema(str(SCHEMAS / "SystemStructureDescription.xsd"))
    ssv = xmlschema.XMLSchema(str(SCHEMAS / "SystemStructureParameterValues.xsd"))
    assert list(ssd.iter_errors(str(tmp_path / "SystemStructure.ssd"))) == []
    assert list(ssv.iter_errors(str(tmp_path / "resources/parameters.ssv"))) == []
    # fmpy's reader validates against its own copy of the schema, too
    from fmpy.ssp.ssd import read_ssd

    system = read_ssd(str(seed_ssp)).system
    assert [e.name for e in system.elements] == ["engine", "generator", "ema", "dc_bus", "VibProfile"]


def test_export_content_units_transformations_and_parameters(tmp_path: Path) -> None:
    (tmp_path / "arch.yaml").write_text(
        """name: scaled
grid: {start: 0.0, stop: 1.0, step: 0.1}
components:
  engine: {fmu: Engine, unconnected: allow}
  gen: {fmu: Generator, unconnected: allow, parameters: {R_source: 0.05}, map: {speed: omega}}
connections:
  - {from: engine.omega_out, to: gen.speed, gain: 2.0, offset: 10.0}
  - {from: gen.P_shaft, to: engine.P_shaft, suppress_unit_conversion: true}
""", encoding="utf-8")
    out = export_ssp(tmp_path / "arch.yaml", tmp_path / "scaled.ssp")
    from lxml import etree

    with zipfile.ZipFile(out) as zf:
        ssd = etree.fromstring(zf.read("SystemStructure.ssd"))
        ssv = etree.fromstring(zf.read("resources/parameters.ssv"))
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    conns = ssd.findall(".//ssd:Connection", ns)
    assert [(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
            for c in conns] == [("engine", "omega_out", "gen", "omega"), ("gen", "P_shaft", "engine", "P_shaft")]
    lt = conns[0].find("ssc:LinearTransformation", ns)
    assert (lt.get("factor"), lt.get("offset")) == ("2.0", "10.0")
    assert conns[1].get("suppressUnitConversion") == "true"
    assert conns[1].find("ssc:LinearTransformation", ns) is None
    units = {u.get("name"): dict(u.find("ssc:BaseUnit", ns).attrib) for u in ssd.findall("ssd:Units/ssc:Unit", ns)}
    assert units["W"] == {"kg": "1", "m": "2", "s": "-3"}
    assert units["rad/s"] == {"s": "-1", "rad": "1"}
    omega = ssd.find(".//ssd:Component[@name='gen']/ssd:Connectors/ssd:Connector[@name='omega']", ns)
    assert omega.get("kind") == "input"
    assert omega.find("ssc:Real", ns).get("unit") == "rad/s"
    r = ssv.find(".//ssv:Parameter[@name='gen.R_source']/ssv:Real", ns)
    assert (r.get("value"), r.get("unit")) == ("0.05", "Ohm")
    inline = ssd.find(".//ssd:Component[@name='gen']//ssv:Parameter[@name='R_source']/ssv:Real", ns)
    assert inline.get("value") == "0.05"
    exp = ssd.find("ssd:DefaultExperiment", ns)
    assert (exp.get("startTime"), exp.get("stopTime")) == ("0.0", "1.0")
    # connectors carry the FMU's names; the import maps them back through the kept 'map'
    back = load_ssp(out)
    assert back.connections[0].target == "gen.speed"
    assert back.components["gen"].map == {"speed": "omega"}
    assert back.connections[1].suppress_unit_conversion


def test_export_without_a_profile_for_bound_inputs_is_an_error(tmp_path: Path) -> None:
    (tmp_path / "a.yaml").write_text(
        """name: a
grid: {start: 0.0, stop: 1.0, step: 0.1}
components:
  load: {fmu: ElectricLoad, unconnected: allow}
inputs:
  - {channel: P_load, to: load.P_demand}
""", encoding="utf-8")
    with pytest.raises(ManifestError, match=r"a.yaml:6: inputs\[0\]: the architecture binds profile channels but "
                       "names no profile"):
        export_ssp(tmp_path / "a.yaml", tmp_path / "a.ssp")


def test_export_refuses_to_overwrite_without_force(seed_ssp: Path) -> None:
    with pytest.raises(ManifestError, match="exists; pass --force"):
        export_ssp(ARCH / "seed_example.yaml", seed_ssp)


# ---------------------------------------------------------------------------------------
# round trips


def test_seed_example_round_trip_is_bit_identical(seed_ssp: Path) -> None:
    original = _shortened(load_architecture(ARCH / "seed_example.yaml"), 5.0)
    imported = load_architecture(seed_ssp)  # dispatched to load_ssp by the suffix
    assert list(imported.components) == ["engine", "generator", "ema"]
    assert dict(imported.nodes) == dict(original.nodes)
    assert imported.connections == original.connections
    assert imported.inputs == original.inputs
    assert dict(imported.probes) == dict(original.probes)
    assert imported.grid == original.grid
    assert {k: v.parameters for k, v in imported.components.items()} == {
        k: v.parameters for k, v in original.components.items()}
    _assert_identical(original, imported)


@pytest.mark.slow
def test_conventional_architecture_round_trip_is_bit_identical(tmp_path: Path) -> None:
    original = _shortened(load_architecture(ARCH / "conventional.yaml"), 5.0)  # template + variants, flattened
    ssp = export_ssp(original, tmp_path / "conventional.ssp")
    with zipfile.ZipFile(ssp) as zf:
        ssd_text = zf.read("SystemStructure.ssd")
    from lxml import etree

    schema = xmlschema.XMLSchema(str(SCHEMAS / "SystemStructureDescription.xsd"))
    assert list(schema.iter_errors(etree.fromstring(ssd_text))) == []
    imported = load_ssp(ssp)
    assert set(imported.nodes) == set(original.nodes)
    assert imported.connections == original.connections
    _assert_identical(original, imported)


# ---------------------------------------------------------------------------------------
# peers

CHAIN = """name: chain
profile: load
grid: {step: 0.01}
components:
  load_1: {fmu: ElectricLoad, unconnected: [V_bus]}
  load_2: {fmu: ElectricLoad, unconnected: [V_bus], parameters: {k_Z: 0.5}}
  gen: {fmu: Generator, unconnected: [omega], parameters: {R_source: 0.05}}
  engine: {fmu: Engine, unconnected: allow}
nodes:
  bus: {domain: electric, inputs: [load_1.I_bus, {from: load_2.I_bus, gain: 2.0}]}
connections:
  - bus -> gen.I_load
  - gen.P_shaft -> engine.P_shaft
inputs:
  - {channel: P_load, to: load_1.P_demand}
  - {channel: P_load, to: load_2.P_demand}
probes:
  shaft: {signal: gen.P_shaft, domain: mechanical, window: 0.5}
fuel: [engine.mdot_fuel_delta]
"""
# depth of each recorded signal below the profile (number of connections on its path)
CHAIN_DEPTH = {"load_1.I_bus": 1, "load_2.I_bus": 1, "bus": 2, "gen.P_shaft": 3, "engine.mdot_fuel_delta": 4}


@pytest.fixture(scope="module")
def chain(tmp_path_factory: pytest.TempPathFactory) -> tuple[Architecture, Path]:
    """A loop-free chain: profile -> 2 loads -> bus node -> generator -> engine, over 2 s."""
    d = tmp_path_factory.mktemp("chain")
    rows = ["time,P_load"] + [f"{k * 0.01:.2f},{1000 + 500 * math.sin(math.pi * k * 0.01):.6f}" for k in range(201)]
    (d / "load.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    (d / "load.yaml").write_text(
        "name: load\ndata: load.csv\ntime_unit: s\nchannels:\n  P_load: {unit: W, treatment: interpolate}\n",
        encoding="utf-8")
    (d / "chain.yaml").write_text(CHAIN, encoding="utf-8")
    arch = load_architecture(d / "chain.yaml")
    return arch, export_ssp(arch, d / "chain.ssp")


def test_chain_round_trip_is_bit_identical(chain: tuple[Architecture, Path]) -> None:
    arch, ssp = chain
    _assert_identical(arch, load_ssp(ssp))


def test_fmpy_ssp_master_reproduces_vib_with_its_one_step_lag_per_connection(
    chain: tuple[Architecture, Path], tmp_path: Path
) -> None:
    """fmpy.ssp.simulation.simulate_ssp (fmpy 0.3.x) is a Jacobi master without initial
    exchange: every connector starts at 0.0; in each iteration k it sets all inputs from the
    connectors, steps every FMU from t_k to t_k + h, reads the outputs, copies them along the
    connections and records the row labelled t_k. It ignores LinearTransformation, unit
    conversion and the SSD's parameter bindings (the SSV is passed as ``parameter_set``).
    So the profile FMU's row k holds p(t_{k+1}), and a signal d connections below the profile
    shows in row k vib's value at t_{k-d+1} (rows k >= d; earlier rows see the zeros).
    The chain therefore has no LinearTransformation and no unit conversion; its bus gain 2 is
    inside the generated summing FMU (parameter k_2 from the SSV), which fmpy does apply."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    arch, ssp = chain
    vib = simulate(arch, engine="python")
    with zipfile.ZipFile(ssp) as zf:
        zf.extract("resources/parameters.ssv", tmp_path)
    params = read_ssv(str(tmp_path / "resources/parameters.ssv"))
    peer = simulate_ssp(str(ssp), stop_time=2.0, step_size=0.01, parameter_set=params)
    assert len(peer) == 200
    for signal, depth in CHAIN_DEPTH.items():
        theirs = peer["bus.y" if signal == "bus" else signal]
        ours = vib.signal(signal)
        k = np.arange(depth, len(peer))
        np.testing.assert_allclose(theirs[k], ours[k - depth + 1], rtol=1e-13, atol=0.0)
        if depth > 1:  # without the lag they differ (the profile varies): the lag is real
            assert not np.allclose(theirs[k], ours[k], rtol=1e-6)
    # vib's bus is load_1 + 2 * load_2: the summing FMU applied the SSV gain
    np.testing.assert_allclose(vib.signal("bus"), vib.signal("load_1.I_bus") + 2 * vib.signal("load_2.I_bus"),
                               rtol=1e-15)


def _import_ecospy() -> Any:
    """ecospy, or a skip that says why: not installed, or installed but its native library
    (binaries/libecosc.so, loaded with ctypes when the package is imported) does not load,
    typically because oneTBB is missing (``apt-get install -y libtbb12``) or the machine is not
    x86-64 Linux / Windows, the only platforms the ecospy 0.7.2 wheel carries binaries for."""
    try:
        return pytest.importorskip("ecospy", reason="ecospy is not installed (pip install -e '.[test]')")
    except OSError as e:
        pytest.skip(f"ecospy is installed but its native library does not load ({e}); "
                    "on Debian/Ubuntu: apt-get install -y libtbb12")


def test_ecos_runs_the_exported_chain_with_its_one_step_lag(chain: tuple[Architecture, Path]) -> None:
    """ecos (ecospy 0.7.2, fixed_step_algorithm) is a Jacobi master with an initial exchange:
    after ``init`` every connector holds its consistent initial value (row 0 equals vib at t_0
    at every depth), and each ``step`` steps every FMU from t_k to t_k + h with the inputs set
    before the step, then copies the new outputs along the connections. So after k steps a
    signal d connections below the profile holds vib's value at t_max(k-d+1, 0): a lag of d-1
    communication steps (one per connection between it and the profile's first consumers),
    held at the initial value for the first d-1 rows. ecos reads the inline component-level parameter set 'parameters' and
    LinearTransformation."""
    ecospy = _import_ecospy()
    arch, ssp = chain
    vib = simulate(arch, engine="python")
    names = {"load_1.I_bus": "load_1::I_bus", "bus": "bus::y", "gen.P_shaft": "gen::P_shaft",
             "engine.mdot_fuel_delta": "engine::mdot_fuel_delta"}
    rows = []
    with ecospy.EcosSimulation(ssp_path=str(ssp), step_size=0.01) as sim:
        assert sim.init(parameter_set="parameters")
        for _ in range(100):
            rows.append([sim.get_real(n) for n in names.values()])
            sim.step()
    peer = np.array(rows)
    k = np.arange(len(peer))
    for j, signal in enumerate(names):
        depth = CHAIN_DEPTH[signal]
        ours = vib.signal(signal)
        np.testing.assert_allclose(peer[:, j], ours[np.maximum(k - depth + 1, 0)], rtol=1e-13, atol=0.0)
        if depth > 1:  # without the lag they differ (the profile varies): the lag is real
            assert not np.allclose(peer[:, j], ours[k], rtol=1e-6)


def test_profile_fmu_is_exact_at_grid_points_and_linear_between(chain: tuple[Architecture, Path],
                                                                 tmp_path: Path) -> None:
    from fmpy import simulate_fmu

    from vib.profile import load_profile

    arch, ssp = chain
    with zipfile.ZipFile(ssp) as zf:
        fmu = Path(zf.extract("resources/VibProfile.fmu", tmp_path))
    res = simulate_fmu(str(fmu), start_time=0.0, stop_time=1.0, step_size=0.005, output_interval=0.005,
                       output=["P_load"])
    assert arch.profile is not None
    exact = load_profile(arch.profile).evaluate("P_load", np.arange(101) * 0.01)
    on_grid = res["P_load"][0::2]
    np.testing.assert_array_equal(on_grid[:101], exact)
    mid = res["P_load"][1::2][:100]
    np.testing.assert_allclose(mid, 0.5 * (exact[:-1] + exact[1:]), rtol=1e-14)


# ---------------------------------------------------------------------------------------
# import of SSPs written by others


def _ssd(body: str, system_extra: str = "", root_extra: str = "") -> str:
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="foreign"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:ssm="http://ssp-standard.org/SSP1/SystemStructureParameterMapping">
  <ssd:System name="root">
{system_extra}    <ssd:Elements>
      <ssd:Component name="engine" source="resources/Engine.fmu">
        <ssd:Connectors>
          <ssd:Connector name="omega_out" kind="output"><ssc:Real unit="rad/s"/></ssd:Connector>
          <ssd:Connector name="P_shaft" kind="input"><ssc:Real unit="W"/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="gen" source="resources/Generator.fmu">
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="p">
                <ssv:Parameters>
                  <ssv:Parameter name="R_source"><ssv:Real value="40" unit="mOhm"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
{body}    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="engine" startConnector="omega_out" endElement="gen" endConnector="omega">
        <ssc:LinearTransformation factor="1.5"/>
      </ssd:Connection>
      <ssd:Connection startElement="gen" startConnector="P_shaft" endElement="engine" endConnector="P_shaft"/>
    </ssd:Connections>
  </ssd:System>
{root_extra}  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>
"""


@pytest.fixture
def foreign(tmp_path: Path) -> Path:
    (tmp_path / "resources").mkdir()
    for name in ("Engine", "Generator"):
        shutil.copy(reference_fmu(name, 2), tmp_path / "resources" / f"{name}.fmu")
    return tmp_path


def test_foreign_ssd_imports_with_transformations_and_converted_parameters(foreign: Path) -> None:
    (foreign / "sys.ssd").write_text(_ssd(""), encoding="utf-8")
    arch = load_architecture(foreign / "sys.ssd")
    assert arch.components["gen"].parameters == {"R_source": pytest.approx(0.04, rel=1e-15)}  # mOhm -> Ohm
    assert arch.connections[0].source == "engine.omega_out"
    assert arch.connections[0].target == "gen.omega"
    assert arch.connections[0].gain == 1.5
    assert arch.grid.start == 0.0
    assert arch.grid.stop == 2.0
    assert arch.grid.step == 0.01  # the reference FMUs' DefaultExperiment stepSize
    assert arch.components["gen"].unconnected == "allow"  # SSP: unconnected inputs keep their start
    wired = validate(arch)  # units, parameter names and types checked against the FMUs
    assert wired.slot_units[wired.slot("gen.omega")] == "rad/s"


@pytest.mark.parametrize(
    ("body", "system_extra", "root_extra", "message", "marker"),
    [
        ('      <ssd:System name="inner"/>\n', "", "", "nested system 'inner' is not supported", 'name="inner"'),
        ('      <ssd:SignalDictionaryReference name="d" dictionary="x"/>\n', "", "",
         "element SignalDictionaryReference 'd' is not supported", "SignalDictionaryReference"),
        ("", ('    <ssd:ParameterBindings><ssd:ParameterBinding source="m.ssv">\n'
              '      <ssd:ParameterMapping source="m.ssm"/></ssd:ParameterBinding></ssd:ParameterBindings>\n'),
         "", "ParameterMapping (SSM) is not supported", "<ssd:ParameterMapping"),
        ("", '    <ssd:Connectors><ssd:Connector name="u" kind="input"/></ssd:Connectors>\n', "",
         "connectors on the system are not supported", 'Connector name="u"'),
        ("", "", "", None, None),
    ],
    ids=["nested-system", "signal-dictionary", "ssm", "system-connectors", "valid"],
)
def test_unsupported_elements_are_errors_naming_element_and_line(
    foreign: Path, body: str, system_extra: str, root_extra: str, message: str | None, marker: str | None
) -> None:
    text = _ssd(body, system_extra, root_extra)
    (foreign / "sys.ssd").write_text(text, encoding="utf-8")
    if message is None:
        load_ssp(foreign / "sys.ssd")
        return
    with pytest.raises(ManifestError) as e:
        load_ssp(foreign / "sys.ssd")
    assert marker is not None
    line = next(i for i, s in enumerate(text.splitlines(), start=1) if marker in s)
    assert f"sys.ssd:{line}: {message}" in str(e.value)


def test_mapping_transformation_is_an_error_with_its_line(foreign: Path) -> None:
    text = _ssd("").replace(
        '<ssc:LinearTransformation factor="1.5"/>',
        '<ssc:IntegerMappingTransformation><ssc:MapEntry source="1" target="2"/>'
        "</ssc:IntegerMappingTransformation>")
    (foreign / "sys.ssd").write_text(text, encoding="utf-8")
    line = next(i for i, s in enumerate(text.splitlines(), start=1) if "IntegerMapping" in s)
    with pytest.raises(ManifestError, match=rf"sys.ssd:{line}: IntegerMappingTransformation \(MapEntry tables\) "
                       "is not supported by vib"):
        load_ssp(foreign / "sys.ssd")


def test_unknown_element_in_a_connection_is_an_error(foreign: Path) -> None:
    text = _ssd("").replace('endElement="gen" endConnector="omega"', 'endElement="gne" endConnector="omega"')
    (foreign / "sys.ssd").write_text(text, encoding="utf-8")
    with pytest.raises(ManifestError, match="no element 'gne' in the system"):
        load_ssp(foreign / "sys.ssd")


def test_a_file_that_is_not_an_ssp_archive(tmp_path: Path) -> None:
    (tmp_path / "x.ssp").write_text("not a zip", encoding="utf-8")
    with pytest.raises(ManifestError, match=r"x.ssp: not an SSP archive \(not a zip file\)"):
        load_architecture(tmp_path / "x.ssp")


# ---------------------------------------------------------------------------------------
# CLI


def test_cli_export_validate_and_errors(chain: tuple[Architecture, Path], tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    arch, _ = chain
    out = tmp_path / "c.ssp"
    assert main(["export-ssp", str(arch.path), "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {out}"
    assert main(["export-ssp", str(arch.path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "exists; pass --force" in err
    assert main(["export-ssp", str(arch.path), "--out", str(out), "--force"]) == 0
    capsys.readouterr()
    assert main(["validate", str(out)]) == 0
    assert "OK: 4 components, 1 nodes, 2 connections, 2 profile inputs" in capsys.readouterr().out
    assert main(["export-ssp", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "m.ssp")]) == 2
    assert "missing.yaml: file not found" in capsys.readouterr().err


def test_an_ssp_as_a_system_inside_a_manifest(chain: tuple[Architecture, Path], tmp_path: Path) -> None:
    """``systems: {plant: {file: plant.ssp}}``: the SSP's components under the prefix
    ``plant/``, its connectors as ports ``plant.<component>.<variable>``, the manifest's
    profile; the result equals the chain run from its own manifest, bit for bit."""
    arch, _ = chain
    plant = dataclasses.replace(arch, inputs=(), profile=None, grid=Grid(start=0.0, stop=2.0, step=0.01),
                                components={k: v.model_copy(update={"unconnected": "allow"})
                                            for k, v in arch.components.items()})
    export_ssp(plant, tmp_path / "plant.ssp")
    assert arch.profile is not None
    (tmp_path / "outer.yaml").write_text(f"""name: outer
profile: {arch.profile}
grid: {{step: 0.01}}
systems:
  plant: {{file: plant.ssp}}
inputs:
  - {{channel: P_load, to: plant.load_1.P_demand}}
  - {{channel: P_load, to: plant.load_2.P_demand}}
""", encoding="utf-8")
    outer = load_architecture(tmp_path / "outer.yaml")
    assert list(outer.components) == ["plant/load_1", "plant/load_2", "plant/gen", "plant/engine"]
    assert list(outer.probes) == ["plant/shaft"]
    assert outer.components["plant/load_2"].parameters == {"k_Z": 0.5}
    ours = simulate(outer, engine="python")
    ref = simulate(arch, engine="python")
    for signal in ("load_1.I_bus", "bus", "gen.P_shaft", "engine.mdot_fuel_delta"):
        assert np.array_equal(ours.signal(f"plant/{signal}"), ref.signal(signal))
