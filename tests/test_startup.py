"""Start-up and planning: what the command line imports, its exit codes, and the caches
that let a study plan read each input once.

Module presence, not timing (timings are in ``bench/startup.py``): the help of every
command and a usage error import none of numpy, scipy, pandas, fmpy (checked in a fresh
interpreter); a design space of 39 architectures parses each YAML file, hashes each
reference FMU's sources and parses each model description once; the caches see a changed
file (content, not modification time, for YAML).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import types
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from vib import cli, fmu_build, manifest, yamlio
from vib.errors import FMULoadError

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("numpy", "scipy", "pandas", "fmpy", "pyarrow", "matplotlib", "pydantic")

#: Commands whose help must stay light (every command: check's and report's parsers live in
#: vib.check_cli and vib.report_cli, optimize's in vib.cli, away from the packages they run).
LIGHT_COMMANDS = ("build-fmus", "inspect", "validate", "run", "compare", "plot-profile", "check",
                  "export-ssp", "criteria", "report", "optimize")  # fmt: skip


def fresh_python(code: str, timeout: float = 300) -> tuple[Any, str]:
    """Run ``code`` in a fresh interpreter with this checkout first on the path; the JSON of
    its last line of output, and its stderr."""
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False,
                          timeout=timeout)  # fmt: skip
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1]), done.stderr


def _imported_by(argv: list[str]) -> tuple[int, list[str], str]:
    """Run ``vib argv`` in a fresh interpreter; its exit code, the heavy modules it imported, stderr."""
    code = (
        "import json, sys\n"
        "from vib.cli import main\n"
        f"rc = main({argv!r})\n"
        f"print(json.dumps([rc, sorted(m for m in {HEAVY!r} if m in sys.modules)]))\n"
    )
    (rc, heavy), err = fresh_python(code, timeout=120)
    return rc, heavy, err


def test_vib_help_imports_nothing_heavy() -> None:
    rc, heavy, _ = _imported_by(["--help"])
    assert rc == 0
    assert heavy == []


@pytest.mark.parametrize("command", LIGHT_COMMANDS)
def test_command_help_imports_nothing_heavy(command: str) -> None:
    rc, heavy, _ = _imported_by([command, "--help"])
    assert rc == 0
    assert heavy == [], f"vib {command} --help imported {heavy}"


def test_a_usage_error_imports_nothing_heavy() -> None:
    rc, heavy, err = _imported_by(["check", "--no-such-flag"])
    assert rc == cli.EX_USAGE == 64
    assert heavy == []
    assert "unrecognized arguments: --no-such-flag" in err or "required: fmu" in err


# ---------------------------------------------------------------------------------------
# vib run: one interpreter start, two processes: the parent validates (pydantic, never
# numpy or fmpy), its forked child imports the simulation meanwhile and runs it


def _error_text(err: str, command: str) -> str:
    assert "Traceback" not in err
    prefix = f"vib {command}: error: "
    assert prefix in err, err
    return err.split(prefix, 1)[1].strip()


def test_vib_run_loads_and_reports_in_its_child(build_env, tmp_path) -> None:
    from test_cli_run import write_case

    manifest = write_case(tmp_path, 2)
    out = tmp_path / "run"
    rc, heavy, err = _imported_by(["run", str(manifest), "--out", str(out)])
    assert rc == 0, err
    # the manifest and the summary are checked here (pydantic); numpy, fmpy and pyarrow only
    # in the child, which simulates and writes the Parquet files
    assert heavy == ["pydantic"]
    assert (out / "summary.json").is_file()
    rc, heavy, err = _imported_by(["run", str(manifest), "--out", str(out), "--json"])
    assert rc == 2
    assert heavy == []  # the folder is refused before the manifest is read
    assert _error_text(err, "run") == f"{out}: already holds a run (timeseries.parquet); use --force to overwrite it"


@pytest.mark.parametrize(
    ("old", "new"),
    [("- engine.omega_out -> gen.omega", "- engine.omega_out -> gen.no_such_input"),
     ("gen: {fmu: Generator,", "gen: {fmu: NoSuchFMU,"),
     ("grid: {step: 0.5}", "grid: {step: -0.5}")],
    ids=["unknown-variable", "unknown-fmu", "bad-grid"],
)
def test_vib_run_refuses_bad_input_as_validate_does(build_env, tmp_path, old: str, new: str) -> None:
    from test_cli_run import write_case

    manifest = write_case(tmp_path, 2)
    text = manifest.read_text()
    assert old in text
    manifest.write_text(text.replace(old, new))
    rc_v, _, err_v = _imported_by(["validate", str(manifest)])
    out = tmp_path / "run"
    rc, heavy, err = _imported_by(["run", str(manifest), "--out", str(out)])
    assert (rc_v, rc) == (2, 2)
    assert set(heavy) <= {"pydantic"}  # numpy, fmpy: only in the child
    assert _error_text(err, "run") == _error_text(err_v, "validate")
    assert not (out / "summary.json").exists()


#: A feed-forward chain without a profile: no node sums, no algebraic loops, no splines.
PLAIN_CHAIN = """\
name: plain_chain
grid: {start: 0, stop: 2, step: 0.01}
components:
  l1: {fmu: ElectricLoad, fmi_version: 2, unconnected: [V_bus, P_demand]}
  l2: {fmu: ElectricLoad, fmi_version: 2, unconnected: [V_bus]}
  l3: {fmu: ElectricLoad, fmi_version: 2, unconnected: [V_bus]}
connections:
  - l1.P_el -> l2.P_demand
  - {from: l2.P_el, to: l3.P_demand, gain: 0.5}
"""

#: What a plain chain's run does not need in the child: scipy (the kernel's BLAS capsules serve
#: node sums and loops only, its spline check profiles only), pandas, the profile readers, and
#: the manifest's validation (pydantic, PyYAML: the parent's, vib.architecture).
NOT_FOR_A_PLAIN_CHAIN = ("scipy", "scipy.linalg", "scipy.interpolate", "pandas", "vib.profile", "vib.study",
                         "pyarrow.parquet", "pyarrow.fs", "pydantic", "yaml", "vib.manifest", "vib.contract",
                         "vib.yamlio")  # fmt: skip


def _child_modules(manifest: Path, out: Path) -> list[str]:
    """``vib run``'s two processes in a fresh interpreter (:func:`vib.cli.run_manifest_child`
    in the forked child, fed by the parent as ``vib run`` feeds it; the parent then writes the
    summary): the modules of :data:`NOT_FOR_A_PLAIN_CHAIN` the child imported."""
    code = (
        "import json, sys\n"
        "from pathlib import Path\n"
        "from vib.cli import _run_feed, run_manifest_child\n"
        "from vib.isolation import run_isolated\n"
        "def child(*args):\n"
        "    done = run_manifest_child(*args)\n"
        f"    return done, sorted(m for m in {NOT_FOR_A_PLAIN_CHAIN!r} if m in sys.modules)\n"
        f"out = Path({str(out)!r})\n"
        "done, modules = run_isolated(child, out, None, False, (None, None, None), 'auto', fork=True,\n"
        f"                            feed=_run_feed(Path({str(manifest)!r}), None, out, False))\n"
        "from vib.record import complete_run\n"
        "complete_run(out, done[3])\n"
        "print(json.dumps(modules))\n"
    )
    modules, _ = fresh_python(code)
    return list(modules)


def test_a_plain_chain_run_imports_no_scipy_pandas_or_profile(build_env, tmp_path) -> None:
    """The run of a chain without node sums, loops or profile loads none of them, and its
    provenance says that the kernel used no BLAS (the same results: a system with loops,
    below, does load scipy's BLAS and names it)."""
    from vib.kernel import kernel_status

    if not kernel_status().available:  # e.g. no C compiler for the kernel
        pytest.skip("the native kernel is not available here")
    manifest = tmp_path / "plain.yaml"
    manifest.write_text(PLAIN_CHAIN)
    out = tmp_path / "run"
    assert _child_modules(manifest, out) == []
    engine = json.loads((out / "summary.json").read_text())["run"]["engine"]
    assert engine["name"] == "native"
    assert engine["blas"] == "none (no node sums or algebraic loops)"


def test_a_run_with_a_loop_loads_and_names_the_blas(build_env, tmp_path) -> None:
    from test_cli_run import write_case

    from vib.kernel import kernel_status

    status = kernel_status()
    if not status.available:
        pytest.skip("the native kernel is not available here")
    manifest = write_case(tmp_path, 2)  # a bus node and an algebraic loop (and a profile)
    out = tmp_path / "run"
    assert "scipy.linalg" in _child_modules(manifest, out)
    engine = json.loads((out / "summary.json").read_text())["run"]["engine"]
    assert engine["name"] == "native"
    assert engine["blas"] == status.blas != "none (no node sums or algebraic loops)"


@pytest.mark.parametrize("preset", [None, "some_plugin"])
def test_the_run_parent_skips_the_pydantic_plugin_search_unless_told(build_env, tmp_path, monkeypatch,
                                                                     preset: str | None) -> None:  # fmt: skip
    """vib run's parent tells pydantic it uses no plugins while it validates (no scan of every
    distribution's entry points), unless PYDANTIC_DISABLE_PLUGINS is set already: the user's
    value is kept, and the environment is as it was afterwards."""
    from vib import manifest as vm

    if preset is None:
        monkeypatch.delenv("PYDANTIC_DISABLE_PLUGINS", raising=False)
    else:
        monkeypatch.setenv("PYDANTIC_DISABLE_PLUGINS", preset)
    seen: list[str | None] = []
    load = vm.load_architecture

    def recording(path, **kw):
        seen.append(os.environ.get("PYDANTIC_DISABLE_PLUGINS"))
        return load(path, **kw)

    monkeypatch.setattr(vm, "load_architecture", recording)
    plain = tmp_path / "plain.yaml"
    plain.write_text(PLAIN_CHAIN)
    sent: list[Any] = []
    cli._run_feed(plain, None, tmp_path / "run", False)(sent.append)
    assert seen == [preset or "__all__"]
    assert os.environ.get("PYDANTIC_DISABLE_PLUGINS") == preset
    assert sent[0].digest() == load(plain).digest()


def test_vib_run_and_a_study_write_the_same_bits_whatever_the_blas_threads(build_env, tmp_path) -> None:
    """vib run's child runs OpenBLAS on one thread unless the user set OPENBLAS_NUM_THREADS;
    a study's runs (the forkserver) keep the default. A run's BLAS calls are below OpenBLAS's
    threading thresholds: the seed example (a node sum and an algebraic loop) writes the same
    Parquet bytes either way."""
    seed = ROOT / "architectures" / "seed_example.yaml"
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    env.pop("OPENBLAS_NUM_THREADS", None)
    folders = {}
    for name, extra in (("one thread", {}), ("two threads", {"OPENBLAS_NUM_THREADS": "2"})):
        folders[name] = tmp_path / name.replace(" ", "_")
        done = subprocess.run([sys.executable, "-m", "vib", "run", str(seed), "--out", str(folders[name])],
                              capture_output=True, text=True, env={**env, **extra}, check=False, timeout=300)  # fmt: skip
        assert done.returncode == 0, done.stderr
    study = tmp_path / "study"
    done = subprocess.run([sys.executable, "-m", "vib", "compare", str(seed), "--out", str(study), "--quiet"],
                          capture_output=True, text=True, env=env, check=False, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr
    (run,) = [p.parent for p in (study / "runs").glob("*/timeseries.parquet")]
    for parquet in ("timeseries.parquet", "loops.parquet"):
        expected = (run / parquet).read_bytes()
        for folder in folders.values():
            assert (folder / parquet).read_bytes() == expected, (folder, parquet)


def test_parquet_bytes_are_write_tables(monkeypatch) -> None:
    """vib.record writes Parquet through pyarrow's writer class directly (no pyarrow.parquet,
    no pyarrow.fs): the bytes are those of ``pyarrow.parquet.write_table(..., compression="zstd",
    use_dictionary=False, column_encoding=<BYTE_STREAM_SPLIT for each float column>)``,
    for number columns of every kind the run folders hold, schema metadata, many row pages
    and an empty table; and the fallback (the writer class not there) writes the same."""
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq

    from vib import record

    rng = np.random.default_rng(7)
    n = 70_000  # several data pages
    smooth = np.cumsum(rng.normal(size=n))
    tables = [
        pa.Table.from_arrays([record._arrow(np.arange(n) * 1e-3), record._arrow(smooth),
                              record._arrow(rng.integers(0, 50, n)), record._arrow(np.full(n, 270.0))],
                             names=["time", "a.x", "loop.iterations", "bus.residual"]
                             ).replace_schema_metadata({b"vib.units": b'{"a.x": "W"}', b"vib.schema": b"2"}),
        pa.Table.from_arrays([record._arrow(rng.normal(size=300_000))], names=["time"]),
        pa.Table.from_arrays([record._arrow(rng.integers(0, 9, 1000))], names=["x.iterations"]),  # no float column
        pa.Table.from_arrays([record._arrow(np.empty(0))], names=["time"]),
    ]  # fmt: skip
    floats = [["time", "a.x", "bus.residual"], ["time"], [], ["time"]]

    def public(table: pa.Table, float_columns: list[str]) -> bytes:
        sink = pa.BufferOutputStream()
        encoding = dict.fromkeys(float_columns, "BYTE_STREAM_SPLIT") or None
        pq.write_table(table, sink, compression="zstd", use_dictionary=False, column_encoding=encoding)
        return bytes(sink.getvalue().to_pybytes())

    for table, float_columns in zip(tables, floats, strict=True):
        assert record._parquet_bytes(table) == public(table, float_columns)
        assert pq.read_table(pa.BufferReader(record._parquet_bytes(table))).equals(table)
    # the float columns are written BYTE_STREAM_SPLIT, the integer column as before
    written = pq.ParquetFile(pa.BufferReader(record._parquet_bytes(tables[0]))).metadata.row_group(0)
    encodings = {written.column(i).path_in_schema: written.column(i).encodings for i in range(written.num_columns)}
    assert {c for c, e in encodings.items() if "BYTE_STREAM_SPLIT" in e} == {"time", "a.x", "bus.residual"}
    assert "BYTE_STREAM_SPLIT" not in encodings["loop.iterations"]
    # a pyarrow without that class (pyarrow.parquet keeps its own reference to the real one)
    monkeypatch.setitem(sys.modules, "pyarrow._parquet", types.ModuleType("pyarrow._parquet"))
    assert record._parquet_bytes(tables[0]) == public(tables[0], floats[0])


# ---------------------------------------------------------------------------------------
# Exit codes: 64 for a command line that does not parse, 2 for a refused value


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["nope"], "argument COMMAND: invalid choice: 'nope'"),
        ([], "the following arguments are required: COMMAND"),
        (["run"], "the following arguments are required: manifest"),
        (["run", "m.yaml", "--no-such-flag"], "unrecognized arguments: --no-such-flag"),
        (["run", "m.yaml", "--engine", "fast"], "argument --engine: invalid choice: 'fast'"),
        (["run", "m.yaml", "--step"], "argument --step: expected one argument"),
        (["compare", "--dry-run", "--out"], "argument --out: expected one argument"),
        (["check"], "the following arguments are required: fmu"),
        (["export-ssp", "m.yaml"], "the following arguments are required: --out"),
        (["inspect", "X.fmu", "--fmi-version", "4"], "argument --fmi-version: invalid choice: 4"),
    ],
    ids=["command", "no-command", "missing-argument", "unknown-flag", "choice", "no-value", "no-value-compare",
         "check-missing", "required-option", "int-choice"],  # fmt: skip
)
def test_usage_errors_exit_64(capsys, argv: list[str], message: str) -> None:
    assert cli.main(argv) == 64
    err = capsys.readouterr().err
    assert err.startswith("usage: vib")
    assert message in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "m.yaml", "--step", "-1"], "argument --step: must be a positive number of seconds (got -1)"),
        (["run", "m.yaml", "--stop", "soon"], "argument --stop: expected a number (got 'soon')"),
        (["compare", "m.yaml", "--workers", "two"], "argument --workers: expected a whole number of runs"),
        (["check", "x.fmu", "--timeout", "0"], "argument --timeout: must be a finite number of seconds > 0"),
        (["check", "x.fmu", "--tolerance", "tight"], "argument --tolerance: invalid float value: 'tight'"),
        (["inspect", "X.fmu", "--fmi-version", "two"], "argument --fmi-version: invalid int value: 'two'"),
    ],
    ids=["out-of-range", "not-a-number", "not-a-count", "check-timeout", "float", "int"],
)
def test_refused_values_are_bad_input_exit_2(capsys, argv: list[str], message: str) -> None:
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err


def test_help_and_version_exit_0(capsys) -> None:
    assert cli.main(["--version"]) == 0
    assert cli.main(["run", "--help"]) == 0
    assert "usage: vib run" in capsys.readouterr().out


def test_light_parsers_agree_with_the_modules_they_stand_for() -> None:
    from vib import check, check_cli, roles, study

    assert check_cli.ROLE_NAMES == roles.role_names()
    assert cli.MAX_RUNS == study.MAX_RUNS
    assert (check.DEFAULT_TIMEOUT, check.DEFAULT_TOLERANCE) == (check_cli.DEFAULT_TIMEOUT, check_cli.DEFAULT_TOLERANCE)


# ---------------------------------------------------------------------------------------
# Planning a study reads each input once


@pytest.fixture
def build_env(built_fmus, monkeypatch) -> Path:
    """Reference FMUs come from the session's build folder, never from the repository's."""
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    return Path(built_fmus.out_dir)


@pytest.fixture
def counted(monkeypatch) -> Iterator[dict[str, Counter[Any]]]:
    """Counts of YAML parses (by file), source hashes (by FMU) and model-description parses."""
    import fmpy.model_description

    from vib import fmu

    counts: dict[str, Counter[Any]] = {"yaml": Counter(), "source_hash": Counter(), "model_description": Counter()}
    parse, source_hash = yamlio.parse, fmu_build._source_hash
    read_md = fmpy.model_description.read_model_description

    def counting_parse(text: str, path: str | Path, **kw: Any) -> yamlio.Document:
        counts["yaml"][str(Path(path).resolve())] += 1
        return parse(text, path, **kw)

    def counting_hash(src: Path, fmi_version: int, compiler: Any) -> str:
        counts["source_hash"][(src.name, fmi_version)] += 1
        return source_hash(src, fmi_version, compiler)

    def counting_md(filename: Any, *args: Any, **kw: Any) -> Any:
        counts["model_description"][str(filename)] += 1
        return read_md(filename, *args, **kw)

    manifest._PARSED.clear()
    manifest._SYSTEMS.clear()
    fmu_build._UP_TO_DATE.clear()
    fmu._read_cached.cache_clear()
    monkeypatch.setattr(yamlio, "parse", counting_parse)
    monkeypatch.setattr(fmu_build, "_source_hash", counting_hash)
    monkeypatch.setattr(fmpy.model_description, "read_model_description", counting_md)
    yield counts


def test_planning_the_design_space_reads_each_file_once(build_env, counted, tmp_path, monkeypatch) -> None:
    from vib.study import plan_study

    monkeypatch.setenv("VIB_PLAN_CACHE", str(tmp_path / "cache"))

    space = ROOT / "architectures" / "space.yaml"
    plan = plan_study([], tmp_path / "study", space=space)
    assert len(plan) == 39
    yaml_files = counted["yaml"]
    # the space, the template, its fragments, each slot variant and the profile's sidecar
    assert len(yaml_files) > 10
    assert max(yaml_files.values()) == 1, yaml_files.most_common(3)
    assert counted["source_hash"], "reference FMUs were not checked"
    assert max(counted["source_hash"].values()) == 1, counted["source_hash"].most_common(3)
    assert counted["model_description"]
    assert max(counted["model_description"].values()) == 1, counted["model_description"].most_common(3)

    # planning again in the same process gives the same runs and parses nothing again (the
    # profile's identity comes from the plan cache: its bytes are hashed, not parsed)
    before = {k: sum(c.values()) for k, c in counted.items()}
    again = plan_study([], tmp_path / "study", space=space)
    assert [r.run_id for r in again] == [r.run_id for r in plan]
    assert {k: sum(c.values()) for k, c in counted.items()} == before


def test_a_changed_yaml_file_is_parsed_again_even_with_the_same_size_and_time(tmp_path, counted) -> None:
    path = tmp_path / "s.yaml"
    path.write_text("a: 1\nb: [x, y]\n")
    stat = path.stat()
    data, lines = manifest.read_yaml(path)
    assert data == {"a": 1, "b": ["x", "y"]}
    assert lines[("b", 1)] == 2
    data["b"].append("z")  # the caller's copy: the cache is not touched
    assert manifest.read_yaml(path)[0] == {"a": 1, "b": ["x", "y"]}
    assert counted["yaml"][str(path.resolve())] == 1

    path.write_text("a: 2\nb: [x, y]\n")  # same size
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # same modification time
    assert manifest.read_yaml(path)[0] == {"a": 2, "b": ["x", "y"]}
    assert counted["yaml"][str(path.resolve())] == 2


def test_yaml_limits_apply_to_a_cached_file(tmp_path, monkeypatch) -> None:
    path = tmp_path / "s.yaml"
    path.write_text("a: [1, 2, 3, 4, 5]\n")
    manifest.read_yaml(path)
    monkeypatch.setenv("VIB_YAML_MAX_NODES", "3")
    with pytest.raises(manifest.ManifestError, match="more than 3 nodes"):
        manifest.read_yaml(path)
    monkeypatch.setenv("VIB_YAML_MAX_BYTES", "5")
    with pytest.raises(manifest.ManifestError, match="more than the limit of 5 bytes"):
        manifest.read_yaml(path)


def test_an_edited_reference_source_is_rebuilt_after_a_cached_check(tmp_path, monkeypatch, counted) -> None:
    sources = tmp_path / "fmus"
    for name in ("common", "ElectricLoad"):
        shutil.copytree(fmu_build.source_root() / name, sources / name)
    monkeypatch.setenv("VIB_FMU_SOURCES", str(sources))
    monkeypatch.setenv("VIB_BUILD_DIR", str(tmp_path / "build"))
    first = fmu_build.reference_fmu("ElectricLoad", 2)
    built = first.read_bytes()
    assert fmu_build.reference_fmu("ElectricLoad", 2) == first
    hashes = counted["source_hash"][("ElectricLoad", 2)]
    assert fmu_build.reference_fmu("ElectricLoad", 2) == first
    assert counted["source_hash"][("ElectricLoad", 2)] == hashes  # unchanged: not hashed again

    model = sources / "ElectricLoad" / "model.c"
    model.write_text(model.read_text() + "\n/* edited */\n")
    assert fmu_build.reference_fmu("ElectricLoad", 2) == first
    assert counted["source_hash"][("ElectricLoad", 2)] > hashes
    assert first.read_bytes() != built  # rebuilt from the edited source


def test_a_replaced_fmu_is_inspected_again(built_fmus, tmp_path) -> None:
    from vib.archive import inspect_archive

    path = tmp_path / "x.fmu"
    shutil.copyfile(built_fmus["ElectricLoad", 2], path)
    assert inspect_archive(path).model_identifier == "ElectricLoad"
    path.write_bytes(b"not a zip archive")
    with pytest.raises(FMULoadError, match="not a zip archive"):
        inspect_archive(path)


# ---------------------------------------------------------------------------------------
# The profile's identity in the plan cache


@pytest.fixture
def loads(monkeypatch) -> list[str]:
    """The profiles vib.profile.load_profile is asked for."""
    import vib.profile

    asked: list[str] = []
    load = vib.profile.load_profile

    def counting(path: Any, **kw: Any) -> Any:
        asked.append(Path(path).name)
        return load(path, **kw)

    monkeypatch.setattr(vib.profile, "load_profile", counting)
    return asked


def _seed_plan(tmp_path: Path, profile: Path) -> list[str]:
    from vib.study import plan_study

    seed = ROOT / "architectures" / "seed_example.yaml"
    return [r.run_id for r in plan_study([seed], tmp_path / "study", profiles=[profile])]


def test_a_profile_is_loaded_once_then_known_by_its_bytes(build_env, tmp_path, monkeypatch, loads) -> None:
    monkeypatch.setenv("VIB_PLAN_CACHE", str(tmp_path / "cache"))
    folder = tmp_path / "profiles"
    folder.mkdir()
    for suffix in (".csv", ".yaml"):
        shutil.copyfile(ROOT / "profiles" / f"seed_example{suffix}", folder / f"seed_example{suffix}")
    stem = folder / "seed_example"
    first = _seed_plan(tmp_path, stem)
    assert loads == ["seed_example"]
    assert _seed_plan(tmp_path, stem) == first
    assert loads == ["seed_example"]  # known: not loaded again

    sidecar = folder / "seed_example.yaml"
    stat = sidecar.stat()
    text = sidecar.read_text()
    changed = text.replace("name:", "name:  ", 1)
    assert changed != text
    sidecar.write_text(changed)
    os.utime(sidecar, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # the same time, other bytes
    changed_ids = _seed_plan(tmp_path, stem)
    assert loads == ["seed_example", "seed_example"]  # the bytes changed: loaded (validated) again
    assert changed_ids != first  # the profile's hash is part of the run id

    (folder / "unrelated.txt").write_text("a new file in the profile's folder")
    assert _seed_plan(tmp_path, stem) == changed_ids
    assert len(loads) == 3  # the folder lists other files: resolved and loaded again


def test_without_the_plan_cache_every_plan_loads_the_profile(build_env, tmp_path, monkeypatch, loads) -> None:
    monkeypatch.setenv("VIB_PLAN_CACHE", "off")
    profile = ROOT / "profiles" / "seed_example"
    assert _seed_plan(tmp_path, profile) == _seed_plan(tmp_path, profile)
    assert loads == ["seed_example", "seed_example"]
    assert not (tmp_path / "cache").exists()


# ---------------------------------------------------------------------------------------
# comparison.csv without pandas: the same bytes as pandas writes


@pytest.mark.parametrize(
    "rows",
    [
        [{"architecture": "a", "parameters": "", "e_J": 8782.083248123, "n": 3, "fuel_kg": 0.0},
         {"architecture": "b,c", "parameters": 'x="1"', "e_J": 1e-12, "n": 4, "fuel_kg": 2.5e20}],
        # a key missing in a row, None and NaN among numbers, ints turned float by a gap
        [{"a": "x", "f": None, "i": 1, "g": float("nan")}, {"a": None, "i": None, "f": 1.0, "g": float("inf")},
         {"a": "multi\nline", "f": 12345678901.5, "g": -0.1}],
        # an all-None column, ints beside floats, text with a quote
        [{"p": None, "m": 1, "t": 'say "hi"'}, {"p": None, "m": 2.25, "t": ""}],
        # columns left to pandas: booleans, text beside numbers
        [{"b": True, "s": "x"}, {"b": False, "s": 1.5}],
        [],
    ],
    ids=["study-like", "gaps", "none-column", "pandas-kinds", "empty"],
)
def test_comparison_csv_is_what_pandas_writes(rows: list[dict[str, Any]]) -> None:
    import pandas as pd

    from vib.study import CSV_FLOAT_FORMAT, comparison_csv

    assert comparison_csv(rows) == pd.DataFrame(rows).to_csv(index=False, float_format=CSV_FLOAT_FORMAT)


# ---------------------------------------------------------------------------------------
# A first plan of the design space (no plan cache): the profile checked, never fitted


def test_a_first_plan_of_the_design_space_fits_nothing_and_imports_no_scipy_interpolate(build_env, tmp_path) -> None:
    """Planning needs the profile's SHA-256 and name and its checks, not its splines: a fresh
    process plans the 39 runs with zero fits and without scipy.interpolate (or pandas, which
    Arrow's ``to_numpy`` would import); the run ids are those of the fully loaded profile."""
    code = (
        "import json, sys\n"
        "import vib.profile\n"
        "fits = []\n"
        "fit = vib.profile._fit\n"
        "vib.profile._fit = lambda pending, times: (fits.append(pending.name), fit(pending, times))[1]\n"
        "from vib.study import plan_study\n"
        "plan = plan_study([], sys.argv[1], space=sys.argv[2])\n"
        "planned = list(fits)\n"
        "heavy = sorted(m for m in ('scipy.interpolate', 'scipy.signal', 'scipy.optimize', 'pandas') if m in sys.modules)\n"
        "import hashlib\n"
        "from vib import __version__\n"
        "from vib.manifest import load_architecture\n"
        "from vib.simulation import load_components\n"
        "run = plan[0].spec\n"
        "arch = load_architecture(run.manifest, substitutions=dict(run.substitutions))\n"
        "full = vib.profile.load_profile(arch.profile)\n"  # eager: every channel fitted
        "key = {'manifest': arch.digest(), 'fmus': {n: i.sha256 for n, i in sorted(load_components(arch).items())},\n"
        "       'profile': full.sha256, 'vib': __version__}\n"
        "expected = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()\n"
        "print(json.dumps([len(plan), len(set(r.profile for r in plan)), planned, heavy,\n"
        "                  plan[0].run_id == expected, plan[0].profile == full.name, len(fits)]))\n"
    )
    env = {**os.environ, "VIB_PLAN_CACHE": "off",
           "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}  # fmt: skip
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path / "study"), str(ROOT / "architectures" / "space.yaml")],
                          capture_output=True, text=True, env=env, check=False, timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stderr
    runs, profiles, planned_fits, heavy, same_id, same_name, fits_after = json.loads(done.stdout.strip().splitlines()[-1])
    assert (runs, profiles) == (39, 1)
    assert planned_fits == []  # not one channel fitted while planning
    assert heavy == []
    assert same_id  # the content address of a run is the one the fully loaded profile gives
    assert same_name
    assert fits_after > 10  # the eager load afterwards fitted every channel: the count counts


# ---------------------------------------------------------------------------------------
# YAML through libyaml: the same documents as the pure-Python parser, or the Python path


def _both_parsers(text: str) -> tuple[Any, Any]:
    """(libyaml's Document or None, the pure-Python path's Document or exception text)."""
    fast = yamlio._parse_libyaml(text, "f.yaml", 1, yamlio.limit("nodes"), yamlio.limit("depth"))
    saved = yamlio._CLoader
    yamlio._CLoader = None
    try:
        slow: Any = yamlio.parse(text, "f.yaml")
    except Exception as e:  # noqa: BLE001 - any outcome of the reference path is compared
        slow = f"{type(e).__name__}: {e}"
    finally:
        yamlio._CLoader = saved
    return fast, slow


def _same_document(fast: Any, slow: Any) -> bool:
    return (not isinstance(slow, str) and fast.data == slow.data and repr(fast.data) == repr(slow.data)
            and dict(fast.lines) == dict(slow.lines))  # fmt: skip


@pytest.mark.skipif(yamlio._CLoader is None, reason="PyYAML without libyaml")
def test_libyaml_reads_every_yaml_file_of_the_repository_as_the_python_parser_does() -> None:
    files = sorted({*ROOT.glob("architectures/**/*.yaml"), *ROOT.glob("profiles/**/*.yaml"), *ROOT.glob("bench/**/*.yaml")})
    assert len(files) > 15
    fast_paths = 0
    for path in files:
        fast, slow = _both_parsers(path.read_bytes().decode("utf-8-sig"))
        if fast is not None:
            fast_paths += 1
            assert _same_document(fast, slow), path
    assert fast_paths == len(files)  # these files take the fast path, and read the same


@pytest.mark.skipif(yamlio._CLoader is None, reason="PyYAML without libyaml")
def test_libyaml_gives_the_python_parsers_document_or_leaves_the_text_to_it() -> None:
    """Mutated repository files and tricky scalars: whenever libyaml's path answers, the pure-
    Python parser reads the same data and lines (a text it refuses is never accepted)."""
    import random

    texts = [p.read_text(encoding="utf-8") for p in sorted(ROOT.glob("architectures/systems/*.yaml"))[:6]]
    alphabet = [*" \t\r\n\x85\u2028:-[]{},#&*!|>'\"%@`?.09az\u00e9", "&a ", "*a", "<<: ", "!!str ", "- ", ": ", "\n  ", "\n- ", "---"]
    rng = random.Random(11)
    cases = []
    for _ in range(500):
        text = rng.choice(texts)
        if rng.random() < 0.5:
            a = rng.randrange(len(text))
            text = text[a : a + rng.randrange(300)]
        for _ in range(rng.randrange(1, 4)):
            pos = rng.randrange(len(text) + 1)
            text = text[:pos] + rng.choice(alphabet) + text[pos + rng.randrange(0, 3):]
        cases.append(text)
    atoms = ["on", "yes", "0o17", "44e-2", "1_000", ".inf", "-.Inf", ".NaN", "0x1F", "012", "2001-12-14", "~", "Null", "tRUE",
             "True", "-0.0", "1.", ".5", "1e", "99999999999999999999", "'a''b'", '"\\u00e9"', "!!str 1", "!!float 1", "[]", "{}"]  # fmt: skip
    cases += [f"a: {x}\nb: [{y}, {{k: {x}}}]\n- {y}\n" for x in atoms for y in atoms[::5]]
    cases += [f"a: {x}\nb: [{y}, {{k: {x}}}]\n" for x in atoms for y in atoms]
    answered = 0
    for text in cases:
        fast, slow = _both_parsers(text)
        if fast is not None:
            answered += 1
            assert _same_document(fast, slow), (text, slow)
    assert answered > len(cases) // 4  # the fast path is taken, not only refused
