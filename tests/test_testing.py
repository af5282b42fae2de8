"""vib.testing: the supplier harness, and the example test of docs/vendor_fmus.md run for real."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from broken_fmus import rewrite_fmu
from vib.errors import FMULoadError, VibError, WiringError
from vib.manifest import load_architecture
from vib.testing import (
    architectures_dir,
    reference_architecture,
    run_in_reference_architecture,
    swap_component,
    vib_check,
)

pytest_plugins = ["pytester"]

DOC = Path(__file__).resolve().parent.parent / "docs" / "vendor_fmus.md"
NAMES = {"V_bus": "Vdc", "I_bus": "Idc"}
STOP = 1.0  # s of the seed example's 50 s profile: enough for a swap test, fast


@pytest.fixture
def build_dir(built_fmus, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The seed example's reference FMUs (by name) resolve to the session's build folder."""
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    for name in ("Engine", "Generator", "EMA"):
        built_fmus[name, 2]  # build them now, not inside a child process
    return built_fmus.out_dir


@pytest.fixture
def acme(built_fmus, tmp_path: Path) -> Path:
    """A "supplier" EMA: the reference EMA (FMI 3) with V_bus/I_bus renamed to Vdc/Idc."""

    def edit(xml: str) -> str:
        return xml.replace('name="V_bus"', 'name="Vdc"').replace('name="I_bus"', 'name="Idc"')

    return rewrite_fmu(built_fmus["EMA", 3], tmp_path / "ACME_EMA.fmu", edit_xml=edit)


def test_reference_architectures_are_found() -> None:
    assert reference_architecture("seed_example") == architectures_dir() / "seed_example.yaml"
    with pytest.raises(VibError, match=r"unknown reference architecture 'seed_exampel' \(did you mean 'seed_example'\?\) in .*; known: .*seed_example"):
        reference_architecture("seed_exampel")
    with pytest.raises(VibError, match=r"nowhere\.yaml: architecture manifest not found$"):
        reference_architecture("nowhere.yaml")


def test_swap_component_keeps_the_rest(acme: Path) -> None:
    arch = load_architecture(reference_architecture("seed_example"))
    swapped = swap_component(arch, "ema", acme, "actuator", NAMES)
    assert swapped.fmu_paths["ema"] == acme.resolve()
    assert swapped.components["ema"].map == NAMES
    assert swapped.components["ema"].parameters == {}
    assert swapped.components["generator"] == arch.components["generator"]
    assert swapped.connections == arch.connections
    assert arch.fmu_paths["ema"] is None  # the original is unchanged (a reference FMU name)
    with pytest.raises(VibError, match=r"seed_example\.yaml: component 'generator' plays role 'generator', not 'actuator'$"):
        swap_component(arch, "generator", acme, "actuator")
    with pytest.raises(VibError, match=r"seed_example\.yaml: no component 'emma' \(did you mean 'ema'\?\); components: engine, generator, ema$"):
        swap_component(arch, "emma", acme, "actuator")
    with pytest.raises(FMULoadError, match=r"missing\.fmu: file not found$"):
        swap_component(arch, "ema", acme.parent / "missing.fmu", "actuator")


def test_a_swapped_fmu_gives_the_same_run_as_the_reference(build_dir: Path, acme: Path, built_fmus) -> None:
    # the renamed EMA is the reference EMA's binary: mapped correctly, every signal matches
    reference = run_in_reference_architecture(built_fmus["EMA", 3], "actuator", stop=STOP, isolated=False)
    supplier = run_in_reference_architecture(acme, "actuator", mapping=NAMES, stop=STOP)
    assert supplier.columns == reference.columns  # recorded under the role names
    np.testing.assert_array_equal(supplier.values, reference.values)
    assert supplier.time[-1] == pytest.approx(STOP)
    assert supplier.provenance["fmus"]["ema"]["file"] == str(acme.resolve())


def test_an_unmapped_supplier_fmu_gives_wiring_errors(build_dir: Path, acme: Path) -> None:
    with pytest.raises(WiringError) as e:
        run_in_reference_architecture(acme, "actuator", stop=STOP)
    assert "ema (ACME_EMA.fmu) has no variable 'V_bus'" in str(e.value)
    assert "ema (ACME_EMA.fmu) has no variable 'I_bus'" in str(e.value)


def test_vib_check_function(acme: Path) -> None:
    report = vib_check(acme, "actuator", NAMES)
    assert report.passed, report.failure_text()
    failing = vib_check(acme, "actuator")
    assert not failing.passed
    assert failing.failure_text().splitlines()[1] == (
        "  [role actuator] FAIL  input V_bus: expected input, Real, unit V; found no variable "
        "'V_bus'; map it with --map V_bus=<name> (manifest: map: {V_bus: <name>})"
    )


def _doc_blocks() -> tuple[str, str]:
    """The conftest line and the example supplier test from docs/vendor_fmus.md."""
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
    conftest = next(b for b in blocks if b.startswith("pytest_plugins"))
    example = next(b for b in blocks if "def test_" in b)
    return conftest, example


def test_the_documented_supplier_example_passes(pytester: pytest.Pytester, build_dir: Path, acme: Path) -> None:
    conftest, example = _doc_blocks()
    assert conftest.strip() == 'pytest_plugins = ["vib.testing"]'
    pytester.makeconftest(conftest)
    test_file = pytester.makepyfile(test_acme_ema=example)
    (test_file.parent / "ACME_EMA.fmu").write_bytes(acme.read_bytes())
    result = pytester.runpytest_inprocess("-p", "no:cacheprovider")
    result.assert_outcomes(passed=2)


def test_the_documented_example_fails_for_a_broken_fmu(pytester: pytest.Pytester, build_dir: Path, acme: Path) -> None:
    # the same example against an FMU that still has the reference names: the mapping is wrong
    conftest, example = _doc_blocks()
    pytester.makeconftest(conftest)
    test_file = pytester.makepyfile(test_acme_ema=example)
    broken = rewrite_fmu(acme, test_file.parent / "ACME_EMA.fmu",
                         edit_xml=lambda x: x.replace('name="Vdc"', 'name="V_dc"'))  # fmt: skip
    assert broken.is_file()
    result = pytester.runpytest_inprocess("-p", "no:cacheprovider")
    result.assert_outcomes(failed=2)
    result.stdout.fnmatch_lines(["*FAIL  input V_bus (mapped to 'Vdc'): expected input, Real, unit V; found no variable 'Vdc'*"])
