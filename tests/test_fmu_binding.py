"""fmpy's FMI function bindings, made once per fmpy class and reused (``vib.fmu.fmpy_class``).

fmpy binds every ``fmi2*`` / ``fmi3*`` function of an FMU object from the annotations of its
class (``_FMU._loadFunctions``: symbol, ``argtypes``, ``restype``, ``argnames``). vib's
subclasses apply the table fmpy made for the first object of a class to the library of every
later one. These tests compare the result with fmpy's own binding, function by function, for
the four classes vib instantiates (co-simulation and model exchange, FMI 2 and 3), and the
failure on a library that lacks a function with fmpy's.
"""

from __future__ import annotations

import re
import subprocess
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import fmpy
import numpy as np
import pytest
from broken_fmus import rewrite_fmu
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave
from me_fmus import MEFMUs

import vib.fmu
from vib.errors import FMULoadError
from vib.fmu import (
    FMUComponent,
    extracted_description,
    fmpy_class,
    read_model_info,
    release_extraction,
    run_extract,
    safe_extract,
    shared_extraction,
)
from vib.fmu_build import find_compiler
from vib.model_exchange import ModelExchangeComponent

CLASSES = {("cs", 2): FMU2Slave, ("cs", 3): FMU3Slave, ("me", 2): FMU2Model, ("me", 3): FMU3Model}


@pytest.fixture(scope="module")
def me_fmus(tmp_path_factory: pytest.TempPathFactory) -> MEFMUs:
    return MEFMUs(tmp_path_factory.mktemp("me_fmus_binding"))


def _fmu(interface: str, fmi: int, built_fmus: Any, me_fmus: MEFMUs) -> Path:
    return built_fmus["Gearbox", fmi] if interface == "cs" else me_fmus("Lag", fmi)


def _binding(obj: Any) -> list[tuple[Any, ...]]:
    """What fmpy's _loadFunctions leaves on an object: per function, in its order."""
    return [(name, f.__name__, f.argnames, f.argtypes, f.restype) for name, f in obj._functions.items()]


@pytest.fixture
def extracted(request: pytest.FixtureRequest) -> Iterator[Any]:
    folders: list[Path] = []

    def extract(path: Path) -> tuple[Path, Any]:
        folder = shared_extraction(read_model_info(path), safe_extract)
        folders.append(folder)
        return folder, extracted_description(folder)

    yield extract
    for folder in folders:
        release_extraction(folder)


def _kwargs(folder: Path, md: Any, interface: str, fmi: int, name: str) -> dict[str, Any]:
    element = md.coSimulation if interface == "cs" else md.modelExchange
    return {"guid": md.guid if fmi == 2 else md.instantiationToken, "unzipDirectory": str(folder),
            "modelIdentifier": element.modelIdentifier, "instanceName": name}


@pytest.mark.parametrize(("interface", "fmi"), list(CLASSES), ids=[f"{i}-fmi{v}" for i, v in CLASSES])
def test_bindings_are_fmpys_own(interface: str, fmi: int, built_fmus: Any, me_fmus: MEFMUs,
                                extracted: Any, tmp_path: Path) -> None:
    """fmpy's binding, vib's on the same library (shared) and vib's on another library (from
    the table) are the same, function by function; the last object to free a library takes
    its entry along, and a later object binds it afresh (and can call it)."""
    base = CLASSES[interface, fmi]
    fmu = _fmu(interface, fmi, built_fmus, me_fmus)
    folder, md = extracted(fmu)
    other_folder = safe_extract(fmu, tmp_path / "copy")  # the same FMU, another library file
    theirs = base(**_kwargs(folder, md, interface, fmi, "fmpy"))
    first = fmpy_class(base)(**_kwargs(folder, md, interface, fmi, "first"))
    second = fmpy_class(base)(**_kwargs(folder, md, interface, fmi, "second"))
    other = fmpy_class(base)(**_kwargs(other_folder, md, interface, fmi, "other"))
    objects = [theirs, first, second, other]
    try:
        assert fmpy_class(base) is type(first)
        assert isinstance(first, base)
        assert type(first).__name__ == base.__name__  # fmpy picks the fmi2/fmi3 prefix by name
        assert base in vib.fmu._BINDINGS  # so `other` was bound from the table
        want = _binding(theirs)
        assert len(want) > 20
        for obj in (first, second, other):
            assert _binding(obj) == want
        # one library, one binding: the second object uses the first one's
        assert second.dll is first.dll
        assert all(second._functions[n] is f for n, f in first._functions.items())
        # another library: its own functions, what vib takes as fmu.dll.<name>
        assert other.dll is not first.dll
        for name, f in other._functions.items():
            assert getattr(other.dll, f.__name__) is f
            assert f is not first._functions[name]
        key = (base, first.dll._name)
        assert vib.fmu._LIBRARIES[key].users == 2
        second.freeLibrary()
        objects.remove(second)
        assert vib.fmu._LIBRARIES[key].users == 1
        first.freeLibrary()
        objects.remove(first)
        assert key not in vib.fmu._LIBRARIES
        again = fmpy_class(base)(**_kwargs(folder, md, interface, fmi, "again"))
        objects.append(again)
        assert vib.fmu._LIBRARIES[key].users == 1
        assert _binding(again) == want
        version = again.fmi2GetVersion() if fmi == 2 else again.fmi3GetVersion()
        assert version.decode().startswith(f"{fmi}.")
    finally:
        for obj in objects:
            obj.freeLibrary()


def test_instances_of_one_fmu_share_its_library_until_the_last_closes(built_fmus: Any) -> None:
    """Two instances of one FMU: one library binding; closing one leaves the other stepping,
    closing both releases the binding."""
    info = read_model_info(built_fmus["Gearbox", 2])
    a = FMUComponent("a", info, {})
    b = FMUComponent("b", info, {})
    try:
        assert a._fmu.dll is b._fmu.dll
        key = (FMU2Slave, a._fmu.dll._name)
        assert vib.fmu._LIBRARIES[key].users == 2
        inputs = [v.name for v in info.by_causality("input")]
        outputs = [v.name for v in info.by_causality("output")]
        port = b.port(inputs, outputs)
        for comp in (a, b):
            comp.enter_initialization(0.0, 1.0)
            comp.exit_initialization()
        a.close()
        assert vib.fmu._LIBRARIES[key].users == 1
        port.set(np.ones(len(inputs)))
        b.do_step(0.0, 0.1)
        out = np.full(len(outputs), np.nan)
        port.get(out)
        assert np.all(np.isfinite(out))
    finally:
        a.close()
        b.close()
    assert key not in vib.fmu._LIBRARIES


def _library_without(folder: Path, fmi: int, symbols: list[str], missing: set[str]) -> Path:
    """An extracted FMU's binary (where fmpy looks for it) that exports every name of
    ``symbols`` but the ``missing`` ones (no bodies worth calling: the test only binds them)."""
    source = folder / "partial.c"
    source.write_text("".join(f"void {s}(void) {{}}\n" for s in symbols if s not in missing))
    library = folder / "binaries" / (fmpy.platform if fmi == 2 else fmpy.platform_tuple) / "partial.so"
    library.parent.mkdir(parents=True)
    subprocess.run([*find_compiler("partial"), "-shared", "-fPIC", "-o", str(library), str(source)],
                   check=True, capture_output=True)
    return library


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_missing_function_fails_as_in_fmpy(fmi: int, built_fmus: Any, me_fmus: MEFMUs, extracted: Any,
                                             tmp_path: Path) -> None:
    base = CLASSES["cs", fmi]
    folder, md = extracted(_fmu("cs", fmi, built_fmus, me_fmus))
    fmpy_class(base)(**_kwargs(folder, md, "cs", fmi, "table")).freeLibrary()  # the table exists
    symbols = [entry[1] for entry in vib.fmu._BINDINGS[base]]
    # two functions in the middle of fmpy's order: the first ones bind, then the first missing
    # one fails (the same one in both: the table keeps fmpy's order)
    first, later = symbols[len(symbols) // 3], symbols[2 * len(symbols) // 3]
    _library_without(tmp_path, fmi, symbols, {first, later})
    kwargs = {"guid": "x", "modelIdentifier": "partial", "unzipDirectory": str(tmp_path)}
    with pytest.raises(AttributeError) as theirs:
        base(**kwargs)
    with pytest.raises(AttributeError) as ours:
        fmpy_class(base)(**kwargs)
    assert first in str(theirs.value)
    assert str(ours.value) == str(theirs.value)


def test_the_model_description_is_read_once_per_extraction(me_fmus: MEFMUs, tmp_path: Path) -> None:
    """Instances of one FMU share one extraction and (model exchange: fmpy's) model
    description read with it; both go with the last instance."""
    info = read_model_info(me_fmus("Lag", 2))
    a = ModelExchangeComponent("a", info, {})
    b = ModelExchangeComponent("b", info, {})
    try:
        assert a._tmp == b._tmp
        folder = a._tmp
        assert folder is not None
        assert a._md is b._md is vib.fmu._DESCRIPTIONS[folder]
        assert a._md.guid == info.token
        a.close()
        assert folder in vib.fmu._DESCRIPTIONS
        assert folder.is_dir()
    finally:
        a.close()
        b.close()
    assert folder not in vib.fmu._DESCRIPTIONS
    assert not folder.exists()
    # a folder shared_extraction did not make: read from its file, not kept
    copy = safe_extract(info.path, tmp_path / "copy")
    md = extracted_description(copy)
    assert md.guid == info.token
    assert copy not in vib.fmu._DESCRIPTIONS


def test_an_fmu_instantiated_once_per_process_gets_an_extraction_per_instance(built_fmus: Any,
                                                                               tmp_path: Path) -> None:
    """canBeInstantiatedOnlyOncePerProcess="true": each instance loads its own copy of the
    library (its own extraction), both run, and both copies are removed."""
    def once_only(xml: str) -> str:
        flag = 'canBeInstantiatedOnlyOncePerProcess="'
        assert xml.count(f'{flag}false"') == 1
        return xml.replace(f'{flag}false"', f'{flag}true"')

    once = rewrite_fmu(built_fmus["Gearbox", 2], tmp_path / "Gearbox.fmu", edit_xml=once_only)
    info = read_model_info(once)
    assert info.instantiate_once == ("cs",)
    assert read_model_info(built_fmus["Gearbox", 2]).instantiate_once == ()
    a = FMUComponent("a", info, {})
    b = FMUComponent("b", info, {})
    try:
        assert a._tmp != b._tmp
        assert a._fmu.dll._handle != b._fmu.dll._handle
        for comp in (a, b):
            comp.enter_initialization(0.0, 1.0)
            comp.exit_initialization()
            comp.do_step(0.0, 0.1)
    finally:
        a.close()
        b.close()
    assert a._tmp is None
    assert b._tmp is None


def test_a_model_exchange_only_fmu_is_no_co_simulation_component(me_fmus: MEFMUs, tmp_path: Path) -> None:
    def drop_co_simulation(xml: str) -> str:
        out, n = re.subn(r"<CoSimulation\b.*?</CoSimulation>", "", xml, count=1, flags=re.DOTALL)
        assert n == 1
        return out

    only_me = rewrite_fmu(me_fmus("Lag", 2), tmp_path / "Lag.fmu", edit_xml=drop_co_simulation)
    info = read_model_info(only_me)
    assert info.interfaces == ("me",)
    with pytest.raises(FMULoadError, match=r"'lag': it offers no co-simulation interface \(model exchange\)"):
        FMUComponent("lag", info, {})


def test_a_run_extracts_what_running_needs(built_fmus: Any, tmp_path: Path) -> None:
    """The extraction of a running instance: the model description, this platform's binary
    and the resources; not the documentation, the sources or other platforms' binaries.
    The instance runs from it."""
    platform = fmpy.platform
    fmu = rewrite_fmu(built_fmus["Gearbox", 2], tmp_path / "Gearbox.fmu", add={
        "resources/table.csv": b"1,2\n", "binaries/win64/Gearbox.dll": b"MZ", "extra/org.example/x.txt": b"x",
    })
    info = read_model_info(fmu)
    comp = FMUComponent("g", info, {})
    try:
        folder = comp._tmp
        assert folder is not None
        files = sorted(str(f.relative_to(folder)) for f in folder.rglob("*") if f.is_file())
        assert files == sorted(["modelDescription.xml", f"binaries/{platform}/Gearbox.so", "resources/table.csv",
                                "extra/org.example/x.txt"])
        comp.enter_initialization(0.0, 1.0)
        comp.exit_initialization()
        comp.do_step(0.0, 0.1)
    finally:
        comp.close()


def test_entries_not_extracted_are_checked_all_the_same(built_fmus: Any, tmp_path: Path) -> None:
    hostile = rewrite_fmu(built_fmus["Gearbox", 2], tmp_path / "Gearbox.fmu",
                          add={"sources/../../escaped.txt": b"x"})
    with pytest.raises(FMULoadError, match=r"escaped\.txt"):
        run_extract(read_model_info(built_fmus["Gearbox", 2]))(hostile, tmp_path / "out")
    assert not (tmp_path / "escaped.txt").exists()
