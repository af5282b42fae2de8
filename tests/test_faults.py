"""Faults and careless use of the CLI: one message, the right exit code, nothing simulated
in vain, nothing left behind (issue 13).

* arguments out of range are refused by argparse (exit 2) before anything is loaded;
* an output folder that cannot be written is refused before anything is simulated;
* ``--set`` is checked against the FMUs when the study is planned (exit 2, no run starts);
* ``vib run`` runs in an isolated child: a segfault is a message with instance and time
  and exit 1, as a failed run of a study is;
* SIGINT (exit 130) and SIGTERM (exit 143) print no traceback, from vib or its children,
  and leave ``$TMPDIR`` empty;
* two studies cannot write one folder; results respect the umask.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from broken_fmus import FaultyFMUs, shared_faulty
from vib.cli import MIN_MEMORY_MB, main

ROOT = Path(__file__).resolve().parent.parent

HANG_ALONE = """\
name: {label}
grid: {{start: 0, stop: 0.2, step: 0.01}}
components:
  load: {{fmu: {load}, parameters: {{fault: {fault}, fault_time: {fault_time}}}, unconnected: allow}}
probes:
  load: {{signal: load.P_el, domain: electric, window: 0.1}}
"""


@pytest.fixture(scope="session")
def faulty(tmp_path_factory: pytest.TempPathFactory) -> FaultyFMUs:
    return shared_faulty(tmp_path_factory)


def _alone(root: Path, faulty: FaultyFMUs, fault: int, fault_time: float = 0.0, name: str = "m",
           label: str = "hang_alone") -> Path:  # fmt: skip
    path = root / f"{name}.yaml"
    path.write_text(HANG_ALONE.format(load=faulty(2), fault=fault, fault_time=fault_time, label=label))
    return path


@pytest.fixture
def good(tmp_path: Path, faulty: FaultyFMUs) -> Path:
    return _alone(tmp_path, faulty, 0, name="good")


# ---------------------------------------------------------------------------------------
# arguments out of range: exit 2 from argparse, nothing loaded


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["compare", "M", "--workers", "-3"], "argument --workers: must be at least 1 (got -3)"),
        (["compare", "M", "--workers", "two"], "argument --workers: expected a whole number of runs (got 'two')"),
        (["compare", "M", "--timeout", "0"], "argument --timeout: must be a positive number of seconds (got 0)"),
        (["compare", "M", "--timeout", "-5"], "argument --timeout: must be a positive number of seconds (got -5)"),
        (["compare", "M", "--timeout", "inf"], "argument --timeout: must be a finite number (got inf)"),
        (["run", "M", "--timeout", "nan"], "argument --timeout: must be a finite number (got nan)"),
        (["compare", "M", "--memory-limit", "1"], f"argument --memory-limit: must be at least {MIN_MEMORY_MB} MB (got 1)"),
        (["run", "M", "--memory-limit", "1"], f"argument --memory-limit: must be at least {MIN_MEMORY_MB} MB (got 1)"),
        (["run", "M", "--step", "-1"], "argument --step: must be a positive number of seconds (got -1)"),
        (["run", "M", "--step", "0"], "argument --step: must be a positive number of seconds (got 0)"),
        (["run", "M", "--stop", "inf"], "argument --stop: must be a finite number (got inf)"),
    ],
    ids=["workers-negative", "workers-text", "timeout-0", "timeout-negative", "timeout-inf", "timeout-nan",
         "memory-compare", "memory-run", "step-negative", "step-0", "stop-inf"],  # fmt: skip
)
def test_arguments_out_of_range_exit_2_before_anything_is_loaded(good: Path, tmp_path, capsys, argv, message) -> None:
    argv = [str(good) if a == "M" else a for a in argv]
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err
    assert not out.exists()


def test_stop_before_start_is_blamed_on_the_arguments(good: Path, tmp_path, capsys) -> None:
    assert main(["run", str(good), "--start", "10", "--stop", "5", "--out", str(tmp_path / "r")]) == 2
    assert "vib run: error: --stop 5 must be after --start 10" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------
# output folders that cannot be written: refused before anything is simulated


def test_out_naming_an_existing_file(tmp_path, faulty, capsys) -> None:
    # a segfaulting FMU: had it been simulated, the answer would be a crash and exit 1
    crash = _alone(tmp_path, faulty, 1)
    afile = tmp_path / "afile"
    afile.write_text("not a folder")
    assert main(["run", str(crash), "--out", str(afile)]) == 2
    assert f"vib run: error: {afile}: exists and is not a folder" in capsys.readouterr().err
    assert main(["run", str(crash), "--out", str(afile / "sub")]) == 2
    assert f"{afile / 'sub'}: cannot write the run folder: {afile} is a file, not a folder" in capsys.readouterr().err
    assert main(["compare", str(crash), "--out", str(afile)]) == 2
    assert f"vib compare: error: {afile}: cannot write the study folder: it is a file, not a folder" in capsys.readouterr().err
    assert afile.read_text() == "not a folder"


def _read_only_mount() -> str | None:
    """Why a read-only mount cannot be made here (user+mount namespace), or None."""
    if shutil.which("unshare") is None or shutil.which("mount") is None:
        return "no unshare/mount"
    probe = tempfile.mkdtemp()
    try:
        done = subprocess.run(["unshare", "-rm", "sh", "-c", f"mount -t tmpfs -o ro none {probe}"],
                              capture_output=True, check=False, timeout=60)  # fmt: skip
    finally:
        os.rmdir(probe)
    return None if done.returncode == 0 else f"unshare -rm cannot mount: {done.stderr.decode().strip()}"


@pytest.mark.parametrize("command", ["run", "compare"])
def test_a_read_only_output_folder_is_refused_before_simulating(tmp_path, faulty, command: str) -> None:
    """A real EROFS: a read-only tmpfs mounted in a private user+mount namespace.

    (Root passes chmod 0555 folders, so a permission test would prove nothing here; a
    read-only file system refuses root too.) The manifest's FMU segfaults at t=0: had vib
    simulated before checking the folder, the answer would be a crash and exit 1.
    """
    why = _read_only_mount()
    if why is not None:
        pytest.skip(why)
    crash = _alone(tmp_path, faulty, 1)
    ro = tmp_path / "ro"
    ro.mkdir()
    vib = f"{sys.executable} -m vib {command} {crash} --out {ro}/results"
    done = subprocess.run(
        ["unshare", "-rm", "sh", "-c", f"mount -t tmpfs -o ro none {ro} && exec {vib}"],
        capture_output=True, text=True, check=False, timeout=300,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )  # fmt: skip
    assert done.returncode == 2, done.stderr
    what = "run folder" if command == "run" else "study folder"
    assert done.stderr.strip().splitlines() == [
        f"vib {command}: error: {ro}/results: cannot write the {what}: {ro}: Read-only file system"
    ]


# ---------------------------------------------------------------------------------------
# --set against the FMUs, at planning


def test_an_unknown_set_parameter_exits_2_before_any_run(good: Path, tmp_path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["compare", str(good), "--set", "load.P_demnd=1000,2000", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "vib compare: error: cannot plan the study:" in err
    assert "--set load.P_demnd=1000: load (Faulty.fmu) has no parameter 'P_demnd'" in err
    assert "--set load.P_demnd=2000:" in err
    assert "Traceback" not in err
    assert not (out / "runs").exists()
    assert main(["compare", str(good), "--set", "laod.fault=0", "--out", str(out)]) == 2
    assert "--set laod.fault=0: hang_alone has no component 'laod' (did you mean 'load'?)" in capsys.readouterr().err
    assert main(["compare", str(good), "--set", "load.fault_tme=1", "--out", str(out)]) == 2
    assert "has no parameter 'fault_tme' (did you mean 'fault_time', 'fault'?)" in capsys.readouterr().err
    assert main(["compare", str(good), "--set", "load.P_el=1", "--out", str(out)]) == 2
    assert "--set load.P_el=1: 'P_el' of load (Faulty.fmu) is not a parameter (causality 'output') and cannot be set" in capsys.readouterr().err
    assert not (out / "runs").exists()


# ---------------------------------------------------------------------------------------
# vib run in an isolated child


def test_vib_run_reports_a_segfault_with_instance_and_time(tmp_path, faulty, capsys, monkeypatch) -> None:
    from vib.isolation import run_isolated

    run_isolated(os.getpid)  # the forkserver (and its pymp-* folder) exist before the test
    private = tmp_path / "tmp"
    private.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(private))
    crash = _alone(tmp_path, faulty, 1, fault_time=0.05)
    assert main(["run", str(crash), "--out", str(tmp_path / "run")]) == 1
    err = capsys.readouterr().err
    assert "vib run: the run failed: FMU load (Faulty.fmu) crashed with signal 11 (SIGSEGV) near t=0.050000 s" in err
    assert not (tmp_path / "run" / "summary.json").exists()
    assert list(private.iterdir()) == []  # the child's extracted FMU is gone


def test_vib_run_times_out_a_hanging_fmu(tmp_path, faulty, capsys) -> None:
    hang = _alone(tmp_path, faulty, 2)  # hangs in its first doStep: the tracker holds t=0
    assert main(["run", str(hang), "--out", str(tmp_path / "run"), "--timeout", "1"]) == 1
    assert (
        "vib run: the run failed: FMU load (Faulty.fmu) did not return within the wall-clock "
        "timeout of 1 s (last simulated time t=0.000000 s); the process was killed"
    ) in capsys.readouterr().err


def test_vib_run_good_fmu_in_the_child(good: Path, tmp_path, capsys) -> None:
    assert main(["run", str(good), "--out", str(tmp_path / "run")]) == 0
    assert "hang_alone: 20 steps in" in capsys.readouterr().out
    assert (tmp_path / "run" / "summary.json").is_file()


# ---------------------------------------------------------------------------------------
# signals: clean exit codes, no tracebacks, empty $TMPDIR


def _start(argv: list[str], tmp: Path) -> subprocess.Popen[str]:
    env = {**os.environ, "TMPDIR": str(tmp), "PYTHONPATH": os.pathsep.join(sys.path)}
    return subprocess.Popen([sys.executable, "-m", "vib", *argv], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)  # fmt: skip


def _wait_until_running(tmp: Path, proc: subprocess.Popen[str], n: int = 1) -> None:
    """Until ``n`` children have extracted their FMU (their private folder holds a folder)."""
    deadline = time.monotonic() + 120  # a bound against a test that can never pass, not a race
    while sum(1 for p in tmp.glob("vib-isolated-*/*") if p.is_dir()) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the children never started"
        time.sleep(0.05)
    time.sleep(0.5)  # let them reach the hanging doStep (any earlier point must be clean too)


def _session_alive(sid: int) -> list[int]:
    pids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[3]) == sid and fields[0] != "Z":
            pids.append(int(stat.parent.name))
    return pids


@pytest.mark.parametrize(
    ("command", "sig", "group", "code"),
    [("run", signal.SIGINT, True, 130), ("compare", signal.SIGINT, True, 130),
     ("run", signal.SIGTERM, False, 143), ("compare", signal.SIGTERM, False, 143),
     ("run", signal.SIGTERM, True, 143)],
    ids=["run-ctrl-c", "compare-ctrl-c", "run-sigterm", "compare-sigterm", "run-sigterm-group"],
)  # fmt: skip
def test_signals_exit_cleanly_and_leave_tmpdir_empty(tmp_path, faulty, command, sig, group, code) -> None:
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    manifests = [_alone(tmp_path, faulty, 2, name=f"hang{i}", label=f"hang{i}") for i in range(2 if command == "compare" else 1)]
    argv = [command, *map(str, manifests), "--out", str(tmp_path / "out"), "--timeout", "none"]
    if command == "compare":
        argv += ["--workers", "2", "--quiet"]
    proc = _start(argv, tmp)
    try:
        _wait_until_running(tmp, proc, len(manifests))
        if group:  # Ctrl-C in a terminal signals the whole process group
            os.killpg(proc.pid, sig)
        else:
            proc.send_signal(sig)
        _out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == code, err
    assert "Traceback" not in err
    assert "Error" not in err
    assert err.strip().splitlines()[-1] == f"vib {command}: {'interrupted' if sig == signal.SIGINT else 'terminated'}"
    assert sorted(p.name for p in tmp.iterdir()) == []  # no vib-isolated-*, pymp-*, vib-<id>-*
    # and no child outlives vib (forkserver and children end with it)
    deadline = time.monotonic() + 60
    while _session_alive(proc.pid):
        assert time.monotonic() < deadline, _session_alive(proc.pid)
        time.sleep(0.05)


def test_children_do_not_outlive_a_killed_vib(tmp_path, faulty) -> None:
    """kill -9 of vib: no child keeps running, and the child removes its own folder.

    (Only multiprocessing's ``pymp-*`` folder of a forkserver could be left: nothing runs in
    a process killed with SIGKILL.)
    """
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    proc = _start(["run", str(_alone(tmp_path, faulty, 2)), "--out", str(tmp_path / "out"), "--timeout", "none"], tmp)
    try:
        _wait_until_running(tmp, proc)
        proc.kill()
        proc.wait(timeout=60)
        deadline = time.monotonic() + 60
        while _session_alive(proc.pid):  # the forkserver sees vib gone; the kernel kills the child
            assert time.monotonic() < deadline, _session_alive(proc.pid)
            time.sleep(0.05)
        # vib run forks its child itself (no forkserver); a study's forkserver leaves pymp-*
        assert [p.name for p in tmp.iterdir() if not p.name.startswith("pymp-")] == []
    finally:
        for pid in _session_alive(proc.pid):
            os.kill(pid, signal.SIGKILL)
        proc.communicate(timeout=60)  # closes the pipes


# ---------------------------------------------------------------------------------------
# one study per folder; file permissions


def test_a_second_study_on_the_same_folder_is_refused(tmp_path, good: Path) -> None:
    from vib.errors import StudyError
    from vib.study import LOCK_NAME, plan_study, run_study

    out = tmp_path / "out"
    out.mkdir()
    holder = subprocess.Popen(
        [sys.executable, "-c", (
            "import sys; from pathlib import Path; from vib.study import study_lock\n"
            f"with study_lock(Path({str(out)!r})):\n"
            "    print('locked', flush=True); sys.stdin.readline()\n"
        )],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )  # fmt: skip
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "locked\n"
        plan = plan_study([good], out)
        with pytest.raises(StudyError) as e:
            run_study(plan, out, quiet=True)
        assert str(e.value) == (
            f"{out}: another study is writing to this folder (pid {holder.pid} on host {os.uname().nodename}; "
            f"lock file {out / LOCK_NAME}); wait for it to finish, or choose another --out"
        )
        assert not (out / "comparison.csv").exists()
        assert not (out / "runs").exists()
    finally:
        assert holder.stdin is not None
        holder.stdin.close()
        holder.wait(timeout=60)
        if holder.stdout is not None:
            holder.stdout.close()
    # released with its holder: the study runs
    assert [o.status for o in run_study(plan, out, quiet=True).outcomes] == ["ok"]


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o077])
def test_results_respect_the_umask(tmp_path, good: Path, umask: int) -> None:
    from vib.study import plan_study, run_study

    out = tmp_path / "out"
    old = os.umask(umask)
    try:
        run_study(plan_study([good], out), out, quiet=True, workers=1)
    finally:
        os.umask(old)
    files = [out / "comparison.csv", out / "comparison.md", out / "study.json"]
    files += [p for p in out.glob("runs/*/*") if p.suffix in (".parquet", ".json")]
    assert len(files) == 3 + 3  # timeseries, loops, summary
    assert {p.name: oct(p.stat().st_mode & 0o777) for p in files} == {p.name: oct(0o666 & ~umask) for p in files}


# ---------------------------------------------------------------------------------------
# sweep size


def test_a_sweep_beyond_the_run_limit_is_refused_before_planning(good: Path, tmp_path, capsys) -> None:
    from vib import cli, study

    assert cli.MAX_RUNS == study.MAX_RUNS
    a = ",".join(str(i) for i in range(101))
    b = ",".join(str(i / 100) for i in range(100))
    argv = ["compare", str(good), "--set", f"load.fault={a}", "--set", f"load.fault_time={b}", "--dry-run"]
    assert main(argv) == 2
    assert (
        "the study would have 10100 runs (1 architecture(s) x 1 profile(s) x 10100 parameter set(s)), "
        "more than the limit of 10000; narrow the sweep, or raise the limit with --max-runs"
    ) in capsys.readouterr().err
    # a smaller limit, and a sweep under it: every parameter set is its own run
    assert main(["compare", str(good), "--set", "load.fault_time=0.1,0.2,0.3", "--set", "load.fault=0,0.5",
                 "--dry-run", "--max-runs", "5"]) == 2  # fmt: skip
    assert "the study would have 6 runs" in capsys.readouterr().err
    plan = study.plan_study([good], tmp_path, sets=["load.fault_time=0.1,0.2,0.3", "load.fault=0,0.5"], max_runs=6)
    assert len({r.run_id for r in plan}) == 6
    assert [dict(r.spec.parameters) for r in plan][:2] == [
        {"load.fault_time": 0.1, "load.fault": 0}, {"load.fault_time": 0.1, "load.fault": 0.5}
    ]
