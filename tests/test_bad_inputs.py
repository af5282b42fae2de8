"""The bad-input corpus: each case gets one clear error, and `validate` refuses what `run` does.

Every case is a small edit of one good case (four reference FMUs on a two-minute profile, as
in test_cli_run.py), or a file put where a manifest or profile is expected. For each case
the test checks the error class and message (file, line, field, what was expected), and that
``validate`` raises the same class with the same message as ``simulate`` (``vib run`` up to
its first step). A window longer than the run is refused by ``validate`` at the probe's
line and by ``vib run`` when it computes the criteria.
"""

from __future__ import annotations

import os
import re
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from vib.errors import ManifestError, ProfileError, VibError, WiringError
from vib.manifest import load_architecture
from vib.profile import load_profile
from vib.simulation import run_to_folder, simulate, validate

SIDECAR = """\
name: tiny
data: tiny.csv
channels:
  load: {unit: kW, treatment: linear, description: electrical demand}
  N2: {unit: rpm, treatment: hold, description: HP spool speed}
  fuel: {unit: kg/s, treatment: hold, description: baseline fuel flow per engine}
"""

# line numbers are referred to by the cases below
MANIFEST = """\
name: bus_test
profile: tiny
grid: {step: 0.5}
components:
  engine: {fmu: Engine, fmi_version: 2, unconnected: [mdot_bleed, thrust, throttle, D_ram, m_aircraft]}
  gen: {fmu: Generator, fmi_version: 2}
  galley: {fmu: ElectricLoad, fmi_version: 2}
  avionics: {fmu: ElectricLoad, fmi_version: 2, parameters: {k_Z: 0.5}}
nodes:
  bus: {domain: electric, inputs: [galley.I_bus, avionics.I_bus]}
connections:
  - engine.omega_out -> gen.omega
  - gen.P_shaft -> engine.P_shaft
  - bus -> gen.I_load
  - gen.V_bus -> galley.V_bus
  - gen.V_bus -> avionics.V_bus
  - {from: gen.V_bus, to: galley.P_demand, gain: 0, offset: 8000, suppress_unit_conversion: true}
inputs:
  - {channel: load, to: avionics.P_demand}
  - {channel: N2, to: engine.omega_spool}
  - {channel: fuel, to: engine.mdot_fuel_base}
probes:
  shaft: {signal: gen.P_shaft, domain: mechanical, window: 10}
  bus: {signal: gen.P_el, domain: electric, window: 10, total: false}
fuel: [engine.mdot_fuel_delta]
baseline_fuel: [engine.mdot_fuel_base]
"""


def profile_frame() -> pd.DataFrame:
    t = np.arange(0, 120.5, 0.5)
    load = np.where(t < 30, 20.0, np.where(t < 70, 45.0, 30.0))  # kW
    return pd.DataFrame({"time": t, "load": load, "N2": 14460.0, "fuel": 0.3425})


def laughs(levels: int) -> str:
    """YAML lines of a 'billion laughs' bomb: 10**levels strings once aliases are expanded."""
    lines = ["lol0: &l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"lol{k}: &l{k} [" + ", ".join([f"*l{k - 1}"] * 10) + "]" for k in range(1, levels)]
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Case:
    """One bad input: edits of the good case, the error expected, the message pattern.

    ``pattern`` is searched in the message with the case folder replaced by ``R``.
    """

    id: str
    error: type[VibError]
    pattern: str
    edits: tuple[tuple[str, str], ...] = ()
    append: str = ""
    csv: str | None = None  # replaces the profile data text
    sidecar: str | None = None  # replaces the sidecar text
    setup: Callable[[Path], Path] | None = None  # makes the manifest path itself
    kwargs: dict[str, Any] = field(default_factory=dict)


def grid(text: str) -> tuple[tuple[str, str], ...]:
    return (("grid: {step: 0.5}", f"grid: {text}"),)


def solver(text: str) -> str:
    return f"solver: {text}\n"


def manifest_fifo(root: Path) -> Path:
    os.mkfifo(root / "pipe.yaml")
    return root / "pipe.yaml"


def manifest_dir(root: Path) -> Path:
    (root / "dir.yaml").mkdir()
    return root / "dir.yaml"


def data_dir(root: Path) -> Path:
    (root / "tiny.csv").unlink()
    (root / "tiny.csv").mkdir()
    return root / "m.yaml"


FINITE = "Input should be a finite number"
NUMBER = "Input should be a valid number"
CASES = [
    # --- YAML: one reader for every file --------------------------------------------------
    Case("duplicate-grid", ManifestError, r"^R/m\.yaml:27: duplicate key 'grid' \(first at line 3\)$",
         append="grid: {step: 1.0}\n"),
    Case("duplicate-component", ManifestError,
         r"^R/m\.yaml:7: duplicate key 'gen' in components \(first at line 6\)$",
         edits=(("  galley: {fmu: ElectricLoad", "  gen: {fmu: ElectricLoad"),)),
    Case("list-key", ManifestError,
         r"^R/m\.yaml:7: invalid YAML: a key in components is a list; keys are names or numbers$",
         edits=(("  galley: {fmu: ElectricLoad", "  [galley, x]: {fmu: ElectricLoad"),)),
    Case("python-tag", ManifestError, r"^R/m\.yaml:1: invalid YAML: could not determine a constructor "
         r"for the tag 'tag:yaml\.org,2002:python/object/apply:os\.system'$",
         edits=(("name: bus_test", "name: !!python/object/apply:os.system [echo]"),)),
    Case("5000-digit-integer", ManifestError,
         r"^R/m\.yaml:8: invalid YAML: integer with 5000 decimal digits is too long",
         edits=(("k_Z: 0.5", "k_Z: " + "9" * 5000),)),
    Case("deep-nesting", ManifestError,
         r"^R/m\.yaml:27: invalid YAML: nesting deeper than 200 levels",
         append="description: " + "[" * 1000 + "]" * 1000 + "\n"),
    Case("billion-laughs", ManifestError, r"^R/m\.yaml:31: invalid YAML: more than 100000 nodes",
         append=laughs(9)),
    Case("recursive-alias", ManifestError, r"^R/m\.yaml:27: invalid YAML: recursive alias",
         append="description: &a [*a]\n"),
    Case("manifest-fifo", ManifestError, r"^R/pipe\.yaml: is a FIFO \(named pipe\), expected a regular file$",
         setup=manifest_fifo),
    Case("manifest-directory", ManifestError, r"^R/dir\.yaml: is a directory, expected a regular file$",
         setup=manifest_dir),
    Case("manifest-dev-zero", ManifestError, r"^/dev/zero: is a character device, expected a regular file$",
         setup=lambda root: Path("/dev/zero")),
    # --- numbers of the manifest, each at its line ------------------------------------------
    Case("step-true", ManifestError, rf"^R/m\.yaml:3: grid\.step: {NUMBER} \(got True\)$",
         edits=grid("{step: true}")),
    Case("step-quoted", ManifestError, rf"^R/m\.yaml:3: grid\.step: {NUMBER} \(got '0\.5'\)$",
         edits=grid("{step: '0.5'}")),
    Case("step-negative", ManifestError, r"^R/m\.yaml:3: grid\.step: Input should be greater than 0 \(got -0\.5\)$",
         edits=grid("{step: -0.5}")),
    Case("step-nan", ManifestError, rf"^R/m\.yaml:3: grid\.step: {FINITE} \(got nan\)$", edits=grid("{step: .nan}")),
    Case("start-nan", ManifestError, rf"^R/m\.yaml:3: grid\.start: {FINITE} \(got nan\)$",
         edits=grid("{step: 0.5, start: .nan}")),
    Case("stop-inf", ManifestError, rf"^R/m\.yaml:3: grid\.stop: {FINITE} \(got inf\)$",
         edits=grid("{step: 0.5, stop: .inf}")),
    Case("step-1e-300-in-grid", ManifestError,
         r"^R/m\.yaml:3: grid\.step: step 1e-300 s gives 1e\+301 steps over \[0\.0, 10\.0\] s, more than "
         r"the limit of 1000000000 steps \(set VIB_MAX_STEPS to raise it\)$",
         edits=grid("{start: 0, stop: 10, step: 1.0e-300}")),
    Case("tolerance-inf", ManifestError, rf"^R/m\.yaml:27: solver\.tolerance: {FINITE} \(got inf\)$",
         append=solver("{tolerance: .inf}")),
    Case("tolerance-one", ManifestError,
         r"^R/m\.yaml:27: solver\.tolerance: Input should be less than 1 \(got 1\)$", append=solver("{tolerance: 1}")),
    Case("tolerance-zero", ManifestError,
         r"^R/m\.yaml:27: solver\.tolerance: Input should be greater than 0 \(got 0\)$", append=solver("{tolerance: 0}")),
    Case("abs-tolerance-negative", ManifestError,
         r"^R/m\.yaml:27: solver\.abs_tolerance: Input should be greater than or equal to 0 \(got -1e-09\)$",
         append=solver("{abs_tolerance: -1.0e-9}")),
    Case("abs-tolerance-nan", ManifestError, rf"^R/m\.yaml:27: solver\.abs_tolerance: {FINITE} \(got nan\)$",
         append=solver("{abs_tolerance: .nan}")),
    Case("max-iterations-zero", ManifestError,
         r"^R/m\.yaml:27: solver\.max_iterations: Input should be greater than or equal to 1 \(got 0\)$",
         append=solver("{max_iterations: 0}")),
    Case("max-iterations-huge", ManifestError,
         r"^R/m\.yaml:27: solver\.max_iterations: Input should be less than or equal to 10000 \(got 1000000000\)$",
         append=solver("{max_iterations: 1000000000}")),
    Case("max-iterations-float", ManifestError,
         r"^R/m\.yaml:27: solver\.max_iterations: Input should be a valid integer \(got 2\.5\)$",
         append=solver("{max_iterations: 2.5}")),
    Case("max-iterations-true", ManifestError,
         r"^R/m\.yaml:27: solver\.max_iterations: Input should be a valid integer \(got True\)$",
         append=solver("{max_iterations: true}")),
    Case("decimation-zero", ManifestError,
         r"^R/m\.yaml:27: record\.decimation: Input should be greater than or equal to 1 \(got 0\)$",
         append="record: {decimation: 0}\n"),
    Case("decimation-true", ManifestError,
         r"^R/m\.yaml:27: record\.decimation: Input should be a valid integer \(got True\)$",
         append="record: {decimation: true}\n"),
    Case("window-nan", ManifestError, rf"^R/m\.yaml:23: probes\.shaft\.window: {FINITE} \(got nan\)$",
         edits=(("window: 10}", "window: .nan}"),)),
    Case("window-inf", ManifestError, rf"^R/m\.yaml:23: probes\.shaft\.window: {FINITE} \(got inf\)$",
         edits=(("window: 10}", "window: .inf}"),)),
    Case("window-zero", ManifestError,
         r"^R/m\.yaml:23: probes\.shaft\.window: Input should be greater than 0 \(got 0\)$",
         edits=(("window: 10}", "window: 0}"),)),
    Case("connection-gain-nan", ManifestError, rf"^R/m\.yaml:17: connections\[5\]\.gain: {FINITE} \(got nan\)$",
         edits=(("gain: 0, offset: 8000", "gain: .nan, offset: 8000"),)),
    Case("connection-offset-inf", ManifestError, rf"^R/m\.yaml:17: connections\[5\]\.offset: {FINITE} \(got -inf\)$",
         edits=(("gain: 0, offset: 8000", "gain: 0, offset: -.inf"),)),
    Case("node-gain-nan", ManifestError, rf"^R/m\.yaml:10: nodes\.bus\.inputs\[0\]\.gain: {FINITE} \(got nan\)$",
         edits=(("inputs: [galley.I_bus,", "inputs: [{from: galley.I_bus, gain: .nan},"),)),
    Case("binding-gain-inf", ManifestError, rf"^R/m\.yaml:19: inputs\[0\]\.gain: {FINITE} \(got inf\)$",
         edits=(("to: avionics.P_demand}", "to: avionics.P_demand, gain: .inf}"),)),
    Case("parameter-nan", ManifestError, r"^R/m\.yaml:8: components\.avionics\.parameters\.k_Z: a parameter "
         r"value must be a finite number \(got nan\)$", edits=(("k_Z: 0.5", "k_Z: .nan"),)),
    Case("parameter-inf", ManifestError, r"^R/m\.yaml:8: components\.avionics\.parameters\.k_Z: a parameter "
         r"value must be a finite number \(got -inf\)$", edits=(("k_Z: 0.5", "k_Z: -.Inf"),)),
    Case("parameter-huge-integer", ManifestError, r"^R/m\.yaml:8: components\.avionics\.parameters\.k_Z: integer "
         r"parameter value out of range: 1329 bits, at most 64 \(got 10{44}\.\.\. \(401 characters\)\)$", edits=(("k_Z: 0.5", "k_Z: 1" + "0" * 400),)),
    Case("fmi-version-true", ManifestError, r"^R/m\.yaml:6: components\.gen\.fmi_version: Input should be 2 or 3",
         edits=(("gen: {fmu: Generator, fmi_version: 2}", "gen: {fmu: Generator, fmi_version: true}"),)),
    # --- the grid over the profile: refused before the first step -------------------------
    Case("stop-beyond-profile", ProfileError, r"^R/tiny\.csv: the simulation interval \[0\.0, 1000\.0\] s extends "
         r"beyond the profile \[0\.0, 120\.0\] s$", edits=grid("{step: 0.5, stop: 1000}")),
    Case("step-not-dividing", ManifestError, r"^R/m\.yaml:3: grid\.step: the interval \[0\.0, 120\.0\] is not a "
         r"whole number of steps of 0\.7", edits=grid("{step: 0.7}")),
    Case("step-1e-300-over-profile", ManifestError,
         r"^R/m\.yaml:3: grid\.step: step 1e-300 s gives 1\.2e\+302 steps over \[0\.0, 120\.0\] s, more than the "
         r"limit of 1000000000 steps", edits=grid("{step: 1.0e-300}")),
    Case("step-subnormal-over-profile", ManifestError,
         r"^R/m\.yaml:3: grid\.step: step 1e-320 s gives inf steps over \[0\.0, 120\.0\] s",
         edits=grid("{step: 1.0e-320}")),
    Case("override-stop-inf", ManifestError, r"^R/m\.yaml:3: grid\.stop: stop must be a finite number \(got inf\)$",
         kwargs={"stop": float("inf")}),
    Case("override-step-nan", ManifestError, r"^R/m\.yaml:3: grid\.step: step must be a finite number \(got nan\)$",
         kwargs={"step": float("nan")}),
    Case("unknown-channel", WiringError,
         r"^wiring: R/m\.yaml:19: inputs\[0\]: the profile has no channel 'lod' \(did you mean 'load'\?\)$",
         edits=(("{channel: load, to", "{channel: lod, to"),)),
    # --- profiles --------------------------------------------------------------------------
    Case("csv-semicolons", ProfileError, r"^R/tiny\.csv: row 1: the column header is one field containing ';' "
         r"\(semicolon\): vib reads comma-separated values", csv="time;load;N2;fuel\n0;20;14460;0.3425\n"),
    Case("csv-nan-cell", ProfileError, r"^R/tiny\.csv: row 4: column 'load': NaN value 'nan'$",
         csv="time,load,N2,fuel\n0,20,14460,0.3425\n1,20,14460,0.3425\n2,nan,14460,0.3425\n"),
    Case("csv-text-cell", ProfileError, r"^R/tiny\.csv: row 3: column 'N2': non-numeric value 'fast'$",
         csv="time,load,N2,fuel\n0,20,14460,0.3425\n1,20,fast,0.3425\n"),
    Case("sidecar-duplicate-channel", ProfileError,
         r"^R/tiny\.yaml:7: duplicate key 'load' in channels \(first at line 4\)$",
         sidecar=SIDECAR + "  load: {unit: W, treatment: hold}\n"),
    Case("sidecar-billion-laughs", ProfileError, r"^R/tiny\.yaml:11: invalid YAML: more than 100000 nodes",
         sidecar=SIDECAR + laughs(9)),
    Case("sidecar-lam-inf", ProfileError, rf"^R/tiny\.yaml:4: channels\.load\.lam: {FINITE} \(got inf\)$",
         sidecar=SIDECAR.replace("treatment: linear,", "treatment: smooth, lam: .inf,")),
    Case("sidecar-order-true", ProfileError,
         r"^R/tiny\.yaml:4: channels\.load\.order: Input should be a valid integer \(got True\)$",
         sidecar=SIDECAR.replace("treatment: linear,", "treatment: smooth, method: lowpass, cutoff: 0.1, order: true,")),
    Case("profile-data-directory", ProfileError, r"^R/tiny\.csv: is a directory, expected a regular file$",
         setup=data_dir),
]


@pytest.fixture(scope="module")
def build_env(built_fmus: Any) -> Iterator[Path]:
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
        yield built_fmus.out_dir


def write_good(root: Path) -> Path:
    profile_frame().to_csv(root / "tiny.csv", index=False)
    (root / "tiny.yaml").write_text(SIDECAR)
    (root / "m.yaml").write_text(MANIFEST)
    return root / "m.yaml"


def write_case(root: Path, case: Case) -> Path:
    manifest = write_good(root)
    text = MANIFEST
    for old, new in case.edits:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    manifest.write_text(text + case.append)
    if case.csv is not None:
        (root / "tiny.csv").write_text(case.csv)
    if case.sidecar is not None:
        (root / "tiny.yaml").write_text(case.sidecar)
    return case.setup(root) if case.setup is not None else manifest


def message(error: BaseException, root: Path) -> str:
    return str(error).replace(str(root), "R")


def refusal(call: Callable[[], object], root: Path) -> tuple[type[BaseException], str]:
    """Run ``call`` in a thread that cannot hang the test on a FIFO (the bug this guards)."""
    outcome: list[BaseException | None] = []

    def target() -> None:
        try:
            call()
        except BaseException as e:  # noqa: BLE001 - handed to the test thread
            outcome.append(e)
        else:
            outcome.append(None)

    fifo = root / "pipe.yaml"
    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(60)
    if thread.is_alive() and fifo.exists():
        fifo.open("wb").close()  # a reader blocked on the FIFO: release it, then fail
        thread.join()
        pytest.fail("reading the FIFO blocked")
    thread.join()
    (error,) = outcome
    assert error is not None, "accepted a bad input"
    return type(error), message(error, root)


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_validate_refuses_what_simulate_refuses(case: Case, tmp_path: Path, build_env: Path) -> None:
    path = write_case(tmp_path, case)
    kind, text = refusal(lambda: validate(path, **case.kwargs), tmp_path)
    assert issubclass(kind, case.error), text
    assert re.search(case.pattern, text), text
    assert "Traceback" not in text
    if case.setup is manifest_fifo:  # the FIFO is used up by a reader; give the next one a new one
        (tmp_path / "pipe.yaml").unlink()
        manifest_fifo(tmp_path)
    run_kind, run_text = refusal(lambda: simulate(path, engine="python", **case.kwargs), tmp_path)
    assert (run_kind, run_text) == (kind, text)


def test_the_good_case_validates_and_runs(tmp_path: Path, build_env: Path) -> None:
    # the control for the corpus: every case above is this one plus one defect
    path = write_good(tmp_path)
    wired = validate(path)
    assert set(wired.architecture.components) == {"engine", "gen", "galley", "avionics"}
    result = simulate(path, stop=2.0, engine="python")
    assert result.time[-1] == 2.0
    assert result.n_steps == 4


def test_a_window_longer_than_the_run_is_refused_by_validate_and_by_run(tmp_path: Path, build_env: Path) -> None:
    path = write_case(tmp_path, Case("w", ManifestError, "", edits=(("window: 10}", "window: 500}"),)))
    with pytest.raises(ManifestError) as info:
        validate(path)
    assert message(info.value, tmp_path) == (
        "R/m.yaml:23: probes.shaft.window: window 500.0 s is longer than the run, 120.0 s "
        "(from 0.0 s to 120.0 s)"
    )
    # `vib run` refuses it when it computes the criteria, after the simulation
    with pytest.raises(VibError, match=r"window 500\.0 s is longer than the run, 120\.0 s"):
        run_to_folder(path, tmp_path / "out", engine="python")
    # a shorter slice is simulated (criteria are not asked for), and validate can say so
    assert simulate(path, stop=2.0, engine="python").n_steps == 4
    validate(path, stop=2.0, criteria=False)


def test_step_limit_is_overridable(tmp_path: Path, build_env: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = write_good(tmp_path)
    monkeypatch.setenv("VIB_MAX_STEPS", "100")
    with pytest.raises(ManifestError, match=r"m\.yaml:3: grid\.step: step 0\.5 s gives 240 steps over "
                       r"\[0\.0, 120\.0\] s, more than the limit of 100 steps"):
        validate(path)
    monkeypatch.setenv("VIB_MAX_STEPS", "240")
    validate(path)
    monkeypatch.setenv("VIB_MAX_STEPS", "-1")
    with pytest.raises(ManifestError, match=r"VIB_MAX_STEPS must be a positive integer \(got '-1'\)"):
        validate(path)


@pytest.mark.parametrize(
    "spelling", ["5e-1", "0.5e0", "5E-1", ".5", "0.5", "50e-2", "+.5"],
)
def test_every_float_spelling_is_a_real_parameter(spelling: str, tmp_path: Path, build_env: Path) -> None:
    path = write_case(tmp_path, Case("f", ManifestError, "", edits=(("k_Z: 0.5", f"k_Z: {spelling}"),)))
    wired = validate(path)
    value = wired.architecture.components["avionics"].parameters["k_Z"]
    assert type(value) is float
    assert value == 0.5


def test_names_that_yaml_1_1_reads_as_booleans_are_names(tmp_path: Path) -> None:
    text = MANIFEST.replace("  galley:", "  on:").replace("galley.", "on.")
    (tmp_path / "m.yaml").write_text(text)
    profile_frame().to_csv(tmp_path / "tiny.csv", index=False)
    (tmp_path / "tiny.yaml").write_text(SIDECAR)
    arch = load_architecture(tmp_path / "m.yaml")
    assert "on" in arch.components
    assert arch.nodes["bus"].inputs[0].source == "on.I_bus"


def test_quoted_float_stays_a_string(tmp_path: Path) -> None:
    path = write_case(tmp_path, Case("q", ManifestError, "", edits=(("k_Z: 0.5", "k_Z: '44e-2'"),)))
    assert load_architecture(path).components["avionics"].parameters["k_Z"] == "44e-2"


def test_parameter_override_must_be_finite(tmp_path: Path) -> None:
    arch = load_architecture(write_good(tmp_path))
    with pytest.raises(ManifestError, match=r"parameter override 'avionics\.k_Z': a parameter value must be "
                       r"a finite number \(got nan\)"):
        arch.with_parameters({"avionics.k_Z": float("nan")})


def test_design_spaces_use_the_same_reader(tmp_path: Path) -> None:
    from vib.study import load_space

    (tmp_path / "space.yaml").write_text(
        "template: t.yaml\nslots:\n  gen: {a: a.yaml}\n  gen: {b: b.yaml}\n"
    )
    with pytest.raises(ManifestError, match=r"space\.yaml:4: duplicate key 'gen' in slots \(first at line 3\)$"):
        load_space(tmp_path / "space.yaml")


def test_profile_limits_apply_to_sidecars(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write_good(tmp_path)
    monkeypatch.setenv("VIB_YAML_MAX_BYTES", "50")
    with pytest.raises(ProfileError, match=r"tiny\.yaml: file is \d+ bytes, more than the limit of 50 bytes"):
        load_profile(tmp_path / "tiny.yaml")


def write_include_tree(root: Path, width: int, levels: int) -> Path:
    """A manifest whose systems each include ``width`` copies of the next level's file."""
    leaf = "system: leaf\ncomponents:\n  load: {fmu: ElectricLoad}\n"
    (root / f"level{levels}.yaml").write_text(leaf)
    for k in range(levels - 1, 0, -1):
        body = "".join(f"  s{i}: {{file: level{k + 1}.yaml}}\n" for i in range(width))
        (root / f"level{k}.yaml").write_text(f"system: level{k}\nsystems:\n{body}")
    body = "".join(f"  s{i}: {{file: level1.yaml}}\n" for i in range(width))
    manifest = root / "m.yaml"
    manifest.write_text(f"name: tree\ngrid: {{start: 0, stop: 1, step: 0.5}}\nsystems:\n{body}")
    return manifest


def test_an_include_bomb_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # 9 instances per level over 6 levels would be 9**6 = 531 441 leaf systems
    path = write_include_tree(tmp_path, 9, 6)
    with pytest.raises(ManifestError) as info:
        load_architecture(path)
    (problem,) = info.value.problems
    assert problem.message == (
        "more than 10000 system instances once includes are expanded (systems that include "
        "systems multiply; set VIB_MAX_SYSTEMS to raise the limit)"
    )
    assert problem.path is not None
    assert problem.path.endswith(".yaml")
    assert problem.line is not None
    monkeypatch.setenv("VIB_MAX_SYSTEMS", "5")
    with pytest.raises(ManifestError, match=r"more than 5 system instances"):
        load_architecture(write_include_tree(tmp_path, 2, 3))  # 2 + 4 instances


def test_a_fragment_included_many_times_is_read_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import vib.yamlio

    reads: list[Path] = []
    real = vib.yamlio.read_file

    def counting(path: str | Path, **kw: Any) -> Any:
        reads.append(Path(path).name)  # type: ignore[arg-type]
        return real(path, **kw)

    monkeypatch.setattr(vib.yamlio, "read_file", counting)
    arch = load_architecture(write_include_tree(tmp_path, 3, 3))
    # 3 x 3 x 3 leaves, named by their path of instances
    assert len(arch.components) == 27
    assert "s2/s1/s0/load" in arch.components
    assert sorted(reads) == ["level1.yaml", "level2.yaml", "level3.yaml", "m.yaml"]
