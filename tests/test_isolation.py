"""Runs in child processes: results, errors re-raised, crashes, hangs, memory, clean-up.

The functions run in the child are module-level here (they must be picklable by name).
"""

from __future__ import annotations

import logging
import math
import os
import signal
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from broken_fmus import FaultyFMUs, shared_faulty
from vib.errors import (
    FMUCallError,
    FMUCrashError,
    FMULoadError,
    ManifestError,
    MemoryLimitError,
    NonFiniteValueError,
    Problem,
    RunTimeoutError,
    VibError,
)
from vib.isolation import isolation_context, run_isolated, simulate_isolated, tracking

# ---------------------------------------------------------------------------------------
# functions that run in the child


def _add(a: float, b: float, *, scale: float = 1.0) -> float:
    return (a + b) * scale


def _raise_load_error() -> None:
    raise FMULoadError("/x/y.fmu", "broken on purpose")


def _raise_manifest_error() -> None:
    raise ManifestError([Problem("unknown field", path="a.yaml", line=3, loc="grid.stpe")])


def _raise_call_error() -> None:
    raise FMUCallError("gen", "fmi2DoStep", 3, time=1.5, fmu="Generator.fmu", log="omega < omega_min")


def _raise_value_error() -> None:
    raise ValueError("plain bug")


def _system_exit() -> None:
    raise SystemExit(4)


def _segfault_as_ema() -> None:
    context = isolation_context()
    assert context is not None
    context.announce(0, "ema", "/suppliers/ACME_EMA.fmu")
    context.tracker.instance = 0
    context.tracker.time = 1.25
    os.kill(os.getpid(), signal.SIGSEGV)


def _killed_as_ema() -> None:
    context = isolation_context()
    assert context is not None
    context.announce(0, "ema", "/suppliers/ACME_EMA.fmu")
    context.tracker.instance = 0
    context.tracker.time = 2.5
    os.kill(os.getpid(), signal.SIGKILL)  # as the out-of-memory killer or an operator would


def _abort() -> None:
    os.abort()


def _exit3() -> None:
    os._exit(3)


def _sleep_at_half_a_second() -> None:
    context = isolation_context()
    assert context is not None
    context.tracker.time = 0.5
    time.sleep(60)


def _slow_start_then_sleep_at_half_a_second() -> None:
    time.sleep(1.5)  # longer than the timeout: start-up and loading do not count against it
    _sleep_at_half_a_second()


def _ready_then_sleep() -> None:
    context = isolation_context()
    assert context is not None
    context.ready()
    time.sleep(60)


def _never_ready() -> None:
    time.sleep(60)


def _propose_then_sleep(proposal: float, seconds: float) -> str:
    context = isolation_context()
    assert context is not None
    context.propose_timeout(proposal)
    context.tracker.time = 0.0
    time.sleep(seconds)
    return "finished"


def _allocate_a_gigabyte() -> float:
    return float(np.ones(1 << 27).sum())  # 2**27 float64 = 1 GiB


def _unpicklable() -> object:
    return lambda: 1


def _environment() -> str | None:
    return os.environ.get("VIB_TEST_MARKER")


def _log_a_warning() -> int:
    logging.getLogger("vib.test_child").warning("hello from %s", "the child")
    return 1


def _study_like_run(manifest: str) -> float:
    """What a study's worker does: its own simulate() call, with tracking()."""
    from vib.simulation import simulate

    result = simulate(manifest, **tracking())
    return float(result.signal("generator.P_shaft")[-1])


def _temp_dir() -> str:
    path = tempfile.mkdtemp()
    Path(path, "left-behind.txt").write_text("x")
    return path


# ---------------------------------------------------------------------------------------


def test_returns_the_result_of_fn() -> None:
    assert run_isolated(_add, 1.0, 2.0, scale=3.0) == 9.0


def test_vib_errors_come_back_with_type_message_and_fields() -> None:
    with pytest.raises(FMULoadError) as e:
        run_isolated(_raise_load_error)
    assert str(e.value) == "/x/y.fmu: broken on purpose"
    assert e.value.path == "/x/y.fmu"
    assert any("raised in an isolated child process" in n for n in e.value.__notes__)
    with pytest.raises(ManifestError) as m:
        run_isolated(_raise_manifest_error)
    assert str(m.value) == "a.yaml:3: grid.stpe: unknown field"
    assert m.value.problems == (Problem("unknown field", path="a.yaml", line=3, loc="grid.stpe"),)
    with pytest.raises(FMUCallError) as c:
        run_isolated(_raise_call_error)
    assert str(c.value) == (
        'gen (Generator.fmu) at t=1.500000 s: fmi2DoStep returned Error; FMU log: "omega < omega_min"'
    )
    assert (c.value.instance, c.value.time, c.value.status) == ("gen", 1.5, 3)


def test_other_exceptions_are_reraised() -> None:
    # (pytest matches the message and the notes, which hold the child's traceback)
    with pytest.raises(ValueError, match="^plain bug\nraised in an isolated child process") as v:
        run_isolated(_raise_value_error)
    assert str(v.value) == "plain bug"
    with pytest.raises(RuntimeError) as r:  # never exits the parent
        run_isolated(_system_exit)
    assert str(r.value) == "SystemExit: 4"
    with pytest.raises(TypeError, match=r"the result of test_isolation\._unpicklable cannot be pickled"):
        run_isolated(_unpicklable)


def test_a_segfault_names_the_announced_instance_and_time() -> None:
    with pytest.raises(FMUCrashError) as e:
        run_isolated(_segfault_as_ema)
    assert str(e.value) == "FMU ema (ACME_EMA.fmu) crashed with signal 11 (SIGSEGV) near t=1.250000 s"
    assert (e.value.instance, e.value.fmu, e.value.signal, e.value.time) == ("ema", "ACME_EMA.fmu", 11, 1.25)


def test_a_killed_child_is_reported_with_fmu_and_time() -> None:
    with pytest.raises(FMUCrashError) as e:
        run_isolated(_killed_as_ema)
    assert str(e.value) == (
        "FMU ema (ACME_EMA.fmu) crashed with signal 9 (SIGKILL) near t=2.500000 s; "
        "SIGKILL usually means the out-of-memory killer or an operator's kill"
    )


def test_a_crash_without_a_tracker_names_the_function() -> None:
    with pytest.raises(FMUCrashError, match=r"^isolated run of test_isolation\._abort crashed with signal 6 \(SIGABRT\)$"):
        run_isolated(_abort)
    with pytest.raises(FMUCrashError) as e:
        run_isolated(_exit3)
    assert str(e.value) == "isolated run of test_isolation._exit3 ended its process with exit code 3 without a result"
    assert e.value.exit_code == 3


def test_a_timeout_kills_the_child_and_gives_the_last_time() -> None:
    with pytest.raises(RunTimeoutError) as e:
        run_isolated(_sleep_at_half_a_second, timeout=1.0)
    assert str(e.value) == (
        "isolated run of test_isolation._sleep_at_half_a_second did not return within the "
        "wall-clock timeout of 1 s (last simulated time t=0.500000 s); the process was killed"
    )
    assert (e.value.timeout, e.value.time) == (1.0, 0.5)


def test_the_timeout_clock_starts_when_the_child_is_ready() -> None:
    # 1.5 s pass before the child's tracker holds a time; a clock started with the process
    # would kill it at 1 s with no time; the ready clock kills it 1 s after t=0.5 was set
    with pytest.raises(RunTimeoutError) as e:
        run_isolated(_slow_start_then_sleep_at_half_a_second, timeout=1.0)
    assert (e.value.timeout, e.value.time) == (1.0, 0.5)
    # a function that is not a simulation says when it is ready
    with pytest.raises(RunTimeoutError) as r:
        run_isolated(_ready_then_sleep, timeout=1.0)
    assert str(r.value) == (
        "isolated run of test_isolation._ready_then_sleep did not return within the "
        "wall-clock timeout of 1 s; the process was killed"
    )


def test_start_up_has_a_limit_of_its_own() -> None:
    # never ready: killed after max(timeout, startup_timeout)
    with pytest.raises(RunTimeoutError) as e:
        run_isolated(_never_ready, timeout=0.5, startup_timeout=1.0)
    assert e.value.timeout == 1.0
    assert e.value.time is None


def test_auto_timeout_takes_the_limit_the_child_proposes() -> None:
    with pytest.raises(RunTimeoutError) as e:
        run_isolated(_propose_then_sleep, 0.5, 60.0, timeout="auto")
    assert (e.value.timeout, e.value.time) == (0.5, 0.0)
    # an explicit limit wins over the proposal (0.5 s proposed, 1.5 s slept)
    assert run_isolated(_propose_then_sleep, 0.5, 1.5, timeout=60.0) == "finished"


def test_auto_timeout_formula() -> None:
    from vib.isolation import AUTO_TIMEOUT_FLOOR, auto_timeout

    assert AUTO_TIMEOUT_FLOOR == 600.0
    # 600 s + 10 ms per component and step: 3 components x 5000 steps -> 600 + 150
    assert auto_timeout(5000, 3) == pytest.approx(750.0, rel=1e-15)
    assert auto_timeout(10, 0) == pytest.approx(600.1, rel=1e-15)  # at least one component


def test_the_memory_limit_bounds_the_child() -> None:
    with pytest.raises(MemoryLimitError) as e:
        run_isolated(_allocate_a_gigabyte, memory_limit_mb=200)
    assert str(e.value) == "isolated run of test_isolation._allocate_a_gigabyte exceeded the memory limit of 200 MB"
    assert e.value.limit_mb == 200


def test_invalid_limits() -> None:
    with pytest.raises(ValueError, match=r"^timeout must be a positive number of seconds, 'auto' or None \(got 0\)$"):
        run_isolated(_add, 1, 2, timeout=0)
    with pytest.raises(ValueError, match=r"\(got inf\)$"):
        run_isolated(_add, 1, 2, timeout=math.inf)
    with pytest.raises(ValueError, match=r"^memory_limit_mb must be a positive number of megabytes \(got -5\)$"):
        run_isolated(_add, 1, 2, memory_limit_mb=-5)


def test_the_child_sees_the_current_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("VIB_TEST_MARKER", "set after the forkserver started")
    run_isolated(_add, 0, 0)
    monkeypatch.setenv("VIB_TEST_MARKER", "changed")
    assert run_isolated(_environment) == "changed"


def test_child_log_records_reach_the_parent(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING, logger="vib.test_child"):
        assert run_isolated(_log_a_warning) == 1
    assert [(r.name, r.levelname, r.getMessage()) for r in caplog.records] == [
        ("vib.test_child", "WARNING", "hello from the child")
    ]


def test_child_temporary_files_are_removed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    path = Path(run_isolated(_temp_dir))
    assert path.parent.parent == tmp_path  # below the run's private folder
    assert not path.exists()
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------------------
# a feed: the parent works while the child starts, and sends it a value


def _fed_twice_over(extra: int) -> tuple[object, int]:
    context = isolation_context()
    assert context is not None
    value = context.fed()
    return value, extra


def _fed_without_feed() -> object:
    context = isolation_context()
    assert context is not None
    return context.fed()


def _wait_to_be_fed() -> None:
    context = isolation_context()
    assert context is not None
    context.fed()


def test_a_feed_passes_its_value_to_the_child() -> None:
    after: list[str] = []

    def feed(send) -> None:
        send({"arch": (1, 2.5, "x")})
        after.append("went on after sending")

    assert run_isolated(_fed_twice_over, 7, feed=feed) == ({"arch": (1, 2.5, "x")}, 7)
    assert after == ["went on after sending"]


def test_a_feed_larger_than_the_pipe_arrives_whole() -> None:
    big = np.random.default_rng(3).normal(size=300_000)  # 2.4 MB: the pipe holds 64 KB

    value, _ = run_isolated(_fed_twice_over, 0, feed=lambda send: send(big))
    assert np.array_equal(value, big)


def test_a_feed_that_raises_kills_the_child_and_raises_here(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """(A forked child, as vib run's: tests/test_startup.py, bad input refused in the feed.)"""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))

    def feed(send) -> None:
        raise ManifestError([Problem("unknown field", path="a.yaml", line=3, loc="grid.stpe")])

    with pytest.raises(ManifestError, match=r"a.yaml:3: grid.stpe: unknown field"):
        run_isolated(_wait_to_be_fed, feed=feed)
    assert list(tmp_path.iterdir()) == []  # the child's folder is gone with it


def test_a_feed_that_raises_after_sending_still_raises_here() -> None:
    def feed(send) -> None:
        send(1)
        raise ValueError("after sending")

    with pytest.raises(ValueError, match="after sending"):
        run_isolated(_fed_twice_over, 0, feed=feed)


def test_a_feed_must_send_once() -> None:
    with pytest.raises(RuntimeError, match="returned without sending"):
        run_isolated(_wait_to_be_fed, feed=lambda send: None)

    def twice(send) -> None:
        send(1)
        send(2)

    with pytest.raises(RuntimeError, match="sent twice"):
        run_isolated(_wait_to_be_fed, feed=twice)


def test_fed_without_a_feed_is_an_error_in_the_child() -> None:
    with pytest.raises(RuntimeError, match="has no feed"):
        run_isolated(_fed_without_feed)


# ---------------------------------------------------------------------------------------
# simulations with broken FMUs

LOOP = """\
name: faulty_bus
grid: {{start: 0, stop: 0.2, step: 0.01}}
components:
  generator: {{fmu: {generator}, unconnected: [omega]}}
  load: {{fmu: {load}, parameters: {{fault: {fault}, fault_time: {fault_time}}}, unconnected: [P_demand]}}
nodes:
  dc_bus: {{domain: electric, inputs: [load.I_bus]}}
connections:
  - dc_bus -> generator.I_load
  - generator.V_bus -> load.V_bus
probes:
  shaft: {{signal: generator.P_shaft, domain: mechanical, window: 0.1}}
"""

ALONE = """\
name: faulty_alone
grid: {{start: 0, stop: 0.2, step: 0.01}}
components:
  load: {{fmu: {load}, parameters: {{fault: {fault}, fault_time: {fault_time}}}, unconnected: allow}}
probes:
  load: {{signal: load.P_el, domain: electric, window: 0.1}}
"""


@pytest.fixture(scope="session")
def faulty(tmp_path_factory: pytest.TempPathFactory) -> FaultyFMUs:
    return shared_faulty(tmp_path_factory)


def _manifest(tmp_path: Path, built_fmus, faulty: FaultyFMUs, fmi: int, fault: int,
              fault_time: float = 0.05, template: str = LOOP) -> Path:  # fmt: skip
    path = tmp_path / f"m{fault}_{fmi}_{len(list(tmp_path.glob('*.yaml')))}.yaml"
    path.write_text(
        template.format(
            generator=built_fmus["Generator", fmi], load=faulty(fmi), fault=fault, fault_time=fault_time
        )
    )
    return path


def _expected_good_run() -> tuple[float, float]:
    """Hand-derived bus voltage and shaft power of the generator feeding a 10 kW load.

    Reference Generator defaults: V = V_ref - R I with V_ref = 270 V, R = 0.0243 Ohm; a
    constant-power load I = P/V with P = 10 kW gives V^2 - V_ref V + R P = 0, the upper root
    V = (V_ref + sqrt(V_ref^2 - 4 R P)) / 2. Shaft power P + P_0 + k P^2 with P_0 = 6 kW and
    k = 1/672000 1/W.
    """
    v_ref, r, p = 270.0, 0.0243, 10e3
    v = (v_ref + math.sqrt(v_ref**2 - 4 * r * p)) / 2
    return v, p + 6000.0 + p**2 / 672000.0


FMI = pytest.mark.parametrize("fmi", [2, 3], ids=["fmi2", "fmi3"])


@FMI
def test_a_good_run_in_a_child_gives_the_hand_derived_values(tmp_path, built_fmus, faulty, fmi: int) -> None:
    result = simulate_isolated(_manifest(tmp_path, built_fmus, faulty, fmi, 0), timeout=60)
    v, shaft = _expected_good_run()
    # the loop is solved to a relative residual of 1e-10 (manifest default tolerance)
    np.testing.assert_allclose(result.signal("generator.V_bus"), v, rtol=1e-9)
    np.testing.assert_allclose(result.signal("generator.P_shaft"), shaft, rtol=1e-9)
    assert result.time[-1] == pytest.approx(0.2)
    assert result.provenance["fmus"]["load"]["file"].endswith("Faulty.fmu")


@FMI
def test_a_segfaulting_fmu_is_named_with_its_time(tmp_path, built_fmus, faulty, fmi: int) -> None:
    with pytest.raises(FMUCrashError) as e:
        simulate_isolated(_manifest(tmp_path, built_fmus, faulty, fmi, 1), timeout=60)
    # the tracker holds the index of the component being stepped; index 1 is 'load'
    assert str(e.value) == "FMU load (Faulty.fmu) crashed with signal 11 (SIGSEGV) near t=0.050000 s"


def test_an_abort_is_a_crash_too(tmp_path, built_fmus, faulty) -> None:
    with pytest.raises(FMUCrashError, match=r"^FMU load \(Faulty\.fmu\) crashed with signal 6 \(SIGABRT\) near t=0\.100000 s$"):
        simulate_isolated(_manifest(tmp_path, built_fmus, faulty, 2, 5, fault_time=0.1), timeout=60)


def test_an_error_status_comes_back_as_fmu_call_error(tmp_path, built_fmus, faulty) -> None:
    with pytest.raises(FMUCallError) as e:
        simulate_isolated(_manifest(tmp_path, built_fmus, faulty, 3, 3), timeout=60)
    assert str(e.value) == (
        'load (Faulty.fmu) at t=0.050000 s: fmi3DoStep returned Error; '
        'FMU log: "fmi3DoStep: fault injected: doStep refuses t=0.05 s"'
    )


@FMI
def test_nan_outputs_are_reported_with_instance_variable_and_time(tmp_path, built_fmus, faulty, fmi: int) -> None:
    manifest = _manifest(tmp_path, built_fmus, faulty, fmi, 4, template=ALONE)
    with pytest.raises(NonFiniteValueError) as e:
        simulate_isolated(manifest, timeout=60)
    assert str(e.value) == "load at t=0.050000 s: non-finite value(s): load.P_el = nan, load.I_bus = nan"
    assert (e.value.instance, e.value.time) == ("load", 0.05)


def test_a_memory_limit_stops_a_leaking_fmu(tmp_path, built_fmus, faulty) -> None:
    # 16 MiB per step from t = 0 for 20 steps would be 320 MiB; the limit is 100 MB
    manifest = _manifest(tmp_path, built_fmus, faulty, 2, 6, fault_time=0.0)
    with pytest.raises(FMUCallError, match=r'fmi2DoStep returned Error; FMU log: "fmi2DoStep: fault injected: out of memory after (\d+) MiB"') as e:
        simulate_isolated(manifest, timeout=60, memory_limit_mb=100)
    leaked = int(str(e.value).rsplit("after ", 1)[1].split()[0])
    assert 0 < leaked < 100


def test_other_runs_complete_after_one_crashes_or_hangs(tmp_path, built_fmus, faulty, monkeypatch) -> None:
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    runs = [(2, 0), (2, 1), (3, 2), (2, 3), (3, 0), (3, 1), (2, 0)]
    outcomes: list[object] = []
    for fmi, fault in runs:
        if fault == 2:
            # the hang: the load alone, hanging in its first doStep. The clock starts when
            # the tracker holds t=0 (FMU loaded and instantiated), and from then on the
            # tracker holds instance 'load' and t=0 whatever the machine's load: the message
            # cannot race. The other runs get a limit no crash or good run comes near.
            manifest = _manifest(tmp_path, built_fmus, faulty, fmi, fault, fault_time=0.0, template=ALONE)
            limit = 2.0
        else:
            manifest = _manifest(tmp_path, built_fmus, faulty, fmi, fault)
            limit = 300.0
        try:
            outcomes.append(simulate_isolated(manifest, timeout=limit))
        except VibError as e:
            outcomes.append(e)
    kinds = [type(o).__name__ for o in outcomes]
    assert kinds == ["RunResult", "FMUCrashError", "RunTimeoutError", "FMUCallError", "RunResult",
                     "FMUCrashError", "RunResult"]  # fmt: skip
    assert str(outcomes[2]) == (
        "FMU load (Faulty.fmu) did not return within the wall-clock timeout of 2 s "
        "(last simulated time t=0.000000 s); the process was killed"
    )
    _, shaft = _expected_good_run()
    for o in (outcomes[0], outcomes[4], outcomes[6]):
        np.testing.assert_allclose(o.signal("generator.P_shaft"), shaft, rtol=1e-9)  # type: ignore[attr-defined]
    # every child's extracted FMUs were removed, also after the crashes and the kill
    assert list((tmp_path / "tmp").iterdir()) == []


def test_tracking_names_the_fmu_in_a_function_of_its_own(tmp_path, built_fmus, faulty) -> None:
    good = _manifest(tmp_path, built_fmus, faulty, 2, 0)
    assert run_isolated(_study_like_run, str(good), timeout=60) == pytest.approx(_expected_good_run()[1], rel=1e-9)
    crash = _manifest(tmp_path, built_fmus, faulty, 2, 1, fault_time=0.12)
    with pytest.raises(FMUCrashError, match=r"^FMU load \(Faulty\.fmu\) crashed with signal 11 \(SIGSEGV\) near t=0\.120000 s$"):
        run_isolated(_study_like_run, str(crash), timeout=60)
    assert tracking() == {}  # outside an isolated run it changes nothing


def test_with_the_native_engine_a_crash_still_names_the_fmu_and_time(tmp_path, built_fmus, faulty) -> None:
    from vib.kernel import kernel_status

    manifest = _manifest(tmp_path, built_fmus, faulty, 2, 1)
    status = kernel_status()
    if not status.available:  # e.g. no C compiler for the kernel
        pytest.skip(f"native kernel unavailable: {status.reason}")
    # the kernel writes the component index and t_k into the shared tracker from C
    with pytest.raises(FMUCrashError, match=r"^FMU load \(Faulty\.fmu\) crashed with signal 11 \(SIGSEGV\) near t=0\.050000 s$"):
        simulate_isolated(manifest, timeout=60, engine="native")
