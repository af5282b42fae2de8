"""Manifest loading: structure, systems with prefixes and ports, every error with file:line."""

from __future__ import annotations

from pathlib import Path

import pytest

from vib.errors import ManifestError
from vib.manifest import load_architecture, split_ref


@pytest.fixture
def tmp_files(tmp_path: Path):
    def write(files: dict[str, str]) -> Path:
        for name, text in files.items():
            p = tmp_path / name
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(text)
        return tmp_path

    return write


EPGS = """\
system: epgs
components:
  gen: {fmu: Generator, parameters: {V_ref: 270.0}}
nodes:
  bus: {domain: electric}
ports:
  V: gen.V_bus
  loads: bus
connections:
  - bus -> gen.I_load
probes:
  el: {signal: gen.P_el, domain: electric, window: 2}
"""

ARCH = """\
name: demo
description: two loads on one generator
profile: p/prof.csv
grid: {step: 0.01}
systems:
  left: {file: systems/epgs.yaml, parameters: {gen.R_source: 0.05}}
components:
  ema: {fmu: EMA}
  vendor: {fmu: vendor/Thing.fmu, map: {V_bus: Vdc}}
connections:
  - left.V -> ema.V_bus
  - ema.I_bus -> left.loads
  - {from: vendor.I_bus, to: left.loads, gain: 0.5}
  - {from: left.V, to: vendor.V_bus, gain: 1.0, offset: 0.0}
inputs:
  - {channel: aileron_angle, to: ema.phi, derivatives: [ema.phi_dot, ema.phi_ddot]}
fuel: [left/gen.P_el]
"""


def test_split_ref_first_dot() -> None:
    # FMU variable names may contain dots (Modelica): the instance ends at the first dot
    assert split_ref("gen.shaft.tau") == ("gen", "shaft.tau")
    assert split_ref("bus") == ("bus", "")


def test_systems_are_flattened_with_prefix_ports_and_overrides(tmp_files) -> None:
    root = tmp_files({"systems/epgs.yaml": EPGS, "a.yaml": ARCH})
    arch = load_architecture(root / "a.yaml")
    assert set(arch.components) == {"left/gen", "ema", "vendor"}
    # system-instance parameters override the fragment's own values, and add new ones
    assert arch.components["left/gen"].parameters == {"V_ref": 270.0, "R_source": 0.05}
    # connecting into a port that names a node adds summands to that node
    bus = arch.nodes["left/bus"]
    assert [(i.source, i.gain) for i in bus.inputs] == [("ema.I_bus", 1.0), ("vendor.I_bus", 0.5)]
    targets = {c.target: c.source for c in arch.connections}
    assert targets == {
        "left/gen.I_load": "left/bus",
        "ema.V_bus": "left/gen.V_bus",
        "vendor.V_bus": "left/gen.V_bus",
    }
    assert arch.probes["left/el"].signal == "left/gen.P_el"
    assert arch.inputs[0].derivatives == ("ema.phi_dot", "ema.phi_ddot")
    # paths are relative to the file that names them
    assert arch.fmu_paths["vendor"] == (root / "vendor/Thing.fmu").resolve()
    assert arch.fmu_paths["ema"] is None
    assert arch.profile == (root / "p/prof.csv").resolve()
    # field locations for later stages point into the right file and line
    assert arch.where("components.left/gen.parameters.V_ref") == (str((root / "systems/epgs.yaml").resolve()), 3)
    assert arch.where("components.vendor.map.V_bus")[1] == 9


def test_digest_changes_with_content(tmp_files) -> None:
    root = tmp_files({"systems/epgs.yaml": EPGS, "a.yaml": ARCH})
    a = load_architecture(root / "a.yaml")
    b = a.with_parameters({"ema.N": 1000.0})
    assert a.digest() == load_architecture(root / "a.yaml").digest()
    assert a.digest() != b.digest()
    assert b.components["ema"].parameters == {"N": 1000.0}


BAD = """\
name: bad
grid: {step: -1, stpo: 3}
components:
  gen: {fmu: Generator, paramters: {}}
  "a.b": {fmu: X}
connections:
  - gen.V_bus => ema.V
  - {from: gen.V_bus}
probes:
  p: {signal: gen.P_el, domain: electrc, window: 2}
"""


def test_every_schema_problem_is_reported_at_once_with_its_line(tmp_files) -> None:
    root = tmp_files({"bad.yaml": BAD})
    with pytest.raises(ManifestError) as info:
        load_architecture(root / "bad.yaml")
    text = str(info.value)
    assert text.startswith("7 problems:")
    expected = [
        r"bad.yaml:2: grid.step: Input should be greater than 0 (got -1)",
        r"bad.yaml:2: grid.stpo: unknown field",
        r"bad.yaml:4: components.gen.paramters: unknown field",
        r"bad.yaml:5: components.a.b: invalid name 'a.b'",
        r"bad.yaml:7: connections[0]: expected 'source -> target' (got 'gen.V_bus => ema.V')",
        r"bad.yaml:8: connections[1].to: field required",
        r"bad.yaml:10: probes.p.domain: Input should be 'electric', 'mechanical', 'hydraulic' or 'pneumatic' (got 'electrc')",
    ]
    for line in expected:
        assert line in text
    assert len(info.value.problems) == 7


def test_unknown_references_suggest_close_names(tmp_files) -> None:
    root = tmp_files({
        "a.yaml": """\
name: refs
grid: {start: 0, stop: 1, step: 0.1}
components:
  generator: {fmu: Generator}
nodes:
  bus: {domain: electric, inputs: [generatr.I]}
connections:
  - bsu -> generator.I_load
  - generator.V_bus -> generator
probes:
  p: {signal: genrator.P_el, domain: electric, window: 0.5}
""",
    })
    with pytest.raises(ManifestError) as info:
        load_architecture(root / "a.yaml")
    text = str(info.value)
    assert "a.yaml:6: nodes.bus.inputs[0]: unknown component 'generatr' (did you mean 'generator'?)" in text
    assert "a.yaml:8: connections[0]: unknown node 'bsu' (did you mean 'bus'?" in text
    assert "a.yaml:9: connections[1]: target 'generator' must be 'instance.variable'" in text
    assert "a.yaml:11: probes.p: unknown component 'genrator' (did you mean 'generator'?)" in text


def test_system_port_errors_and_include_problems(tmp_files) -> None:
    root = tmp_files({
        "systems/epgs.yaml": EPGS,
        "systems/broken.yaml": "system: x\ncomponents: {g: {fmu: G, bogus: 1}}\n",
        "a.yaml": """\
name: ports
grid: {start: 0, stop: 1, step: 0.1}
systems:
  s: {file: systems/epgs.yaml, parameters: {gn.V_ref: 1}}
  b: {file: systems/broken.yaml}
  m: {file: systems/missing.yaml}
components:
  ema: {fmu: EMA}
connections:
  - s.Volt -> ema.V_bus
""",
    })
    with pytest.raises(ManifestError) as info:
        load_architecture(root / "a.yaml")
    text = str(info.value)
    assert "a.yaml:4: systems.s.parameters.gn.V_ref: unknown component 'gn' in system 'epgs' (did you mean 'gen'?)" in text
    assert "broken.yaml:2: components.g.bogus: unknown field" in text
    assert "a.yaml:6: systems.m.file: cannot include systems/missing.yaml:" in text
    assert "file not found" in text
    assert "a.yaml:10: connections[0]: system instance 's' has no port 'Volt'" in text
    assert "ports: V, loads" in text


def test_include_cycle(tmp_files) -> None:
    root = tmp_files({
        "s1.yaml": "system: s1\nsystems:\n  x: {file: s2.yaml}\n",
        "s2.yaml": "system: s2\nsystems:\n  y: {file: s1.yaml}\n",
        "a.yaml": "name: c\ngrid: {start: 0, stop: 1, step: 0.5}\nsystems:\n  a: {file: s1.yaml}\n",
    })
    with pytest.raises(ManifestError, match=r"s2.yaml:3: systems.y.file: include cycle: a.yaml -> s1.yaml -> s2.yaml -> s1.yaml"):
        load_architecture(root / "a.yaml")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("name: x\ngrid: {step: 1\n", r"x.yaml:3: invalid YAML: expected ',' or '}'"),
        ("- a\n- b\n", r"x.yaml:1: expected a mapping at the top level"),
        ("name: x\ngrid: {step: 1}\n", r"x.yaml:2: grid: no profile given, so grid.start and grid.stop are required"),
        ("name: x\ngrid: {start: 2, stop: 1, step: 1}\n", r"x.yaml:2: grid.stop: stop must be after start \(got start=2.0, stop=1.0\)"),
    ],
    ids=["yaml-syntax", "not-a-mapping", "no-profile-no-span", "stop-before-start"],
)
def test_file_level_errors(tmp_files, text: str, message: str) -> None:
    root = tmp_files({"x.yaml": text})
    with pytest.raises(ManifestError, match=message):
        load_architecture(root / "x.yaml")


def test_missing_file() -> None:
    with pytest.raises(ManifestError, match=r"nope.yaml: file not found"):
        load_architecture("nope.yaml")


TEMPLATE = """\
name: aircraft
grid: {start: 0, stop: 1, step: 0.5}
systems:
  gen: {file: "{generation}"}
components:
  ema: {fmu: EMA}
connections:
  - gen.V -> ema.V_bus
  - ema.I_bus -> gen.loads
"""


def test_point_manifest_fills_template_slots(tmp_files) -> None:
    root = tmp_files({
        "systems/epgs.yaml": EPGS,
        "systems/epgs_hv.yaml": EPGS.replace("V_ref: 270.0", "V_ref: 540.0"),
        "aircraft.yaml": TEMPLATE,
        "points/hv.yaml": "name: hv\ntemplate: ../aircraft.yaml\nvariants: {generation: ../systems/epgs_hv.yaml}\nparameters: {ema.N: 900.0}\n",
    })
    arch = load_architecture(root / "points/hv.yaml")
    assert arch.name == "hv"
    assert arch.components["gen/gen"].parameters["V_ref"] == 540.0
    assert arch.components["ema"].parameters == {"N": 900.0}
    assert arch.files[0] == root / "points/hv.yaml"
    # the same template, filled with the other variant, is another architecture
    other = load_architecture(root / "aircraft.yaml", substitutions={"generation": str(root / "systems/epgs.yaml")})
    assert other.components["gen/gen"].parameters["V_ref"] == 270.0
    assert other.digest() != arch.digest()


def test_slot_errors(tmp_files) -> None:
    root = tmp_files({"systems/epgs.yaml": EPGS, "aircraft.yaml": TEMPLATE})
    with pytest.raises(ManifestError, match=r"aircraft.yaml:4: systems.gen.file: no variant given for slot 'generation'"):
        load_architecture(root / "aircraft.yaml", substitutions={"ecs": "x.yaml"})
    with pytest.raises(ManifestError, match=r"variant given for slot 'ecs', but the template has no such slot \(slots: generation\)"):
        load_architecture(root / "aircraft.yaml", substitutions={"generation": str(root / "systems/epgs.yaml"), "ecs": "x"})


def test_a_node_without_inputs_sums_to_zero(tmp_files) -> None:
    # a system variant may expose a port it does not use (e.g. no current drawn from a bus)
    root = tmp_files({"a.yaml": "name: z\ngrid: {start: 0, stop: 1, step: 0.5}\nnodes:\n  none: {domain: electric}\n"})
    assert load_architecture(root / "a.yaml").nodes["none"].inputs == ()
