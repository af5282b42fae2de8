"""Studies on a Dask cluster that shares nothing with the client but the scheduler.

A ``dask scheduler`` and two ``dask worker`` processes run as separate subprocesses, in
their own working directories with their own ``TMPDIR``, and are never given the input or
output paths. Their results must equal the local pool's bit for bit, a crashing FMU must
end only its run, and a worker killed mid-study must lose nothing.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import pytest

from test_study import ARCH, build_dir, write_study
from vib.cli import main
from vib.errors import StudyError

__all__ = ["build_dir"]  # the fixture, shared with test_study

distributed = pytest.importorskip("distributed", reason="the dask extra is not installed")

BIN = Path(sys.executable).parent
ROOT = Path(__file__).resolve().parents[1]
#: generous bounds for a loaded machine (never a timing assertion: only a give-up time)
START_TIMEOUT = 180.0


@dataclass
class Cluster:
    scheduler_file: Path
    address: str
    home: Path  # the workers' and scheduler's own folders (never the client's)
    workers: list[subprocess.Popen[bytes]] = field(default_factory=list)
    scheduler: subprocess.Popen[bytes] | None = None

    def kill_worker(self, i: int) -> None:
        """SIGKILL worker i's whole process group (nanny, worker, forkserver, run child)."""
        proc = self.workers[i]
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=60)


def _env(tmp: Path, extra: dict[str, str] | None = None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("VIB_", "DASK_", "FAULTY_"))}
    env["TMPDIR"] = str(tmp)
    env["PYTHONPATH"] = str(ROOT)  # this copy of vib, as the client uses
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env.update(extra or {})
    return env


def _spawn(args: list[str], cwd: Path, extra: dict[str, str] | None = None) -> subprocess.Popen[bytes]:
    tmp = cwd / "tmp"
    tmp.mkdir(parents=True, exist_ok=True)
    with (cwd / "log.txt").open("wb") as log:  # the child keeps its own descriptor
        return subprocess.Popen(args, cwd=cwd, env=_env(tmp, extra), stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)


@contextmanager
def _start_cluster(extra: dict[str, str] | None = None) -> Iterator[Cluster]:
    """A scheduler and two single-process workers on 127.0.0.1, killed in any case.

    ``extra``: environment variables of the workers (none of the client's VIB_/DASK_ ones).
    """
    home = Path(tempfile.mkdtemp(prefix="vib-cluster-home-"))
    sched_dir = home / "scheduler"
    sched_dir.mkdir()
    c = Cluster(sched_dir / "scheduler.json", "", home)
    try:
        c.scheduler = _spawn([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
                              "--no-dashboard", "--dashboard-address", ":0",  # its HTTP server: not on 8787
                              "--scheduler-file", str(c.scheduler_file)], sched_dir)
        deadline = time.monotonic() + START_TIMEOUT
        while not c.scheduler_file.is_file():
            assert c.scheduler.poll() is None, (sched_dir / "log.txt").read_text()
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.2)
        while True:  # the file may be seen before it is fully written
            try:
                c.address = json.loads(c.scheduler_file.read_text())["address"]
                break
            except (ValueError, KeyError):
                assert time.monotonic() < deadline, "the scheduler file stays unreadable"
                time.sleep(0.2)
        for i in range(2):
            wdir = home / f"worker{i}"
            wdir.mkdir()
            c.workers.append(_spawn([
                str(BIN / "dask"), "worker", "--scheduler-file", str(c.scheduler_file), "--nworkers", "1",
                "--nthreads", "1", "--name", f"worker{i}", "--host", "127.0.0.1", "--no-dashboard", "--local-directory", str(wdir / "local"),
            ], wdir, extra))
        with distributed.Client(scheduler_file=str(c.scheduler_file), timeout=60) as client:
            client.wait_for_workers(2, timeout=START_TIMEOUT)
        yield c
    finally:
        for proc in [*c.workers, c.scheduler]:
            if proc is not None and proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=60)
        import shutil

        shutil.rmtree(home, ignore_errors=True)


@pytest.fixture
def cluster() -> Iterator[Cluster]:
    """A scheduler and two single-process workers on 127.0.0.1, killed in any case."""
    with _start_cluster() as c:
        yield c


@pytest.fixture
def gate(tmp_path) -> Path:
    """The file whose number lets the Faulty FMU's gate (fault 7) pass up to that time."""
    path = tmp_path / "gate.txt"
    path.write_text("-1\n")
    return path


@pytest.fixture
def gated_cluster(gate) -> Iterator[Cluster]:
    """As ``cluster``, with ``FAULTY_GATE`` set on the workers (the client never sets it)."""
    with _start_cluster({"FAULTY_GATE": str(gate)}) as c:
        yield c


class Recorder:
    """Replaces ``vib.study._Progress``: a snapshot after every report a worker sends."""

    def __init__(self) -> None:
        self.records: list[tuple[str, Any, dict[str, Any]]] = []  # (run id, event, snapshot)
        self.changed = threading.Condition()

    def install(self, monkeypatch: pytest.MonkeyPatch) -> None:
        import vib.study

        recorder = self

        class Recording(vib.study._Progress):
            def reported(self, run: Any, event: Any) -> None:
                super().reported(run, event)
                with recorder.changed:
                    recorder.records.append((run.run_id, event, self.snapshot()))
                    recorder.changed.notify_all()

        monkeypatch.setattr(vib.study, "_Progress", Recording)

    def wait_for(self, what: str, condition: Callable[[], bool]) -> None:
        """Block until ``condition()`` holds (checked at each record); fail after START_TIMEOUT."""
        with self.changed:
            assert self.changed.wait_for(condition, timeout=START_TIMEOUT), f"no progress report: {what}"

    def times(self, run_id: str) -> list[float]:
        return [e.time for r, e, _s in self.records if r == run_id]


def _runs(out: Path) -> dict[str, Path]:
    return {p.name: p for p in sorted((out / "runs").iterdir())}


def _assert_identical(local: Path, remote: Path) -> None:
    """Same run folders, same files, same numbers bit for bit; summaries equal but wall time."""
    a, b = _runs(local), _runs(remote)
    assert list(a) == list(b)
    for name in a:
        assert sorted(p.name for p in a[name].iterdir()) == sorted(p.name for p in b[name].iterdir())
        for parquet in ("timeseries.parquet", "loops.parquet"):
            ta, tb = pq.read_table(a[name] / parquet), pq.read_table(b[name] / parquet)
            assert ta.equals(tb, check_metadata=True)
            assert (a[name] / parquet).read_bytes() == (b[name] / parquet).read_bytes()
        sa = json.loads((a[name] / "summary.json").read_text())
        sb = json.loads((b[name] / "summary.json").read_text())
        assert sa["criteria"] == sb["criteria"]
        assert sa["fuel"] == sb["fuel"]
        for s in (sa, sb):
            s["run"].pop("wall_time_s")
        assert sa == sb  # provenance too: the client's paths, the client's manifest digest
    assert (local / "comparison.csv").read_bytes() == (remote / "comparison.csv").read_bytes()


def _assert_workers_never_saw(c: Cluster, *paths: Path) -> None:
    """No worker file (name or content) mentions the client's folders; no run file is left."""
    needles = [str(p).encode() for p in paths]
    for p in c.home.rglob("*"):
        if p.is_symlink() or not p.is_file():
            continue
        assert p.name not in ("summary.json", "timeseries.parquet"), f"a run folder was left on a worker: {p}"
        assert not any(n in str(p).encode() for n in needles), p
        data = p.read_bytes()
        for n in needles:
            assert n not in data, f"{p} mentions {n.decode()}"


def test_cluster_results_equal_the_local_pool(tmp_path, build_dir, cluster, monkeypatch, capsys) -> None:
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    write_study(inputs)
    monkeypatch.chdir(inputs)  # relative paths, as a user types them
    sweep = ["--set", "gen.P_0=1000,2000,3000,4000"]
    for name, args in (("compare", ["lossy.yaml", "lean.yaml"]), ("sweep", ["lossy.yaml", *sweep])):
        local, remote = tmp_path / f"{name}-local", tmp_path / f"{name}-dask"
        assert main(["compare", *args, "--out", str(local), "--workers", "2", "--quiet"]) == 0
        # the scheduler file for the comparison, the address for the sweep
        sched = str(cluster.scheduler_file) if name == "compare" else cluster.address
        assert main(["compare", *args, "--out", str(remote), "--scheduler", sched, "--json"]) == 0
        report = json.loads(capsys.readouterr().out)
        assert report["runs"] == (2 if name == "compare" else 4)
        assert [r["status"] for r in report["results"]] == ["ok"] * report["runs"]
        _assert_identical(local, remote)
        # a rerun on the cluster resumes: nothing is submitted again
        assert main(["compare", *args, "--out", str(remote), "--scheduler", sched, "--json"]) == 0
        assert json.loads(capsys.readouterr().out)["skipped"] == report["runs"]
    _assert_workers_never_saw(cluster, tmp_path, Path(build_dir))


SYSTEM = """\
system: loads
components:
  load: {fmu: ElectricLoad}
inputs:
  - {channel: P, to: load.P_demand}
ports:
  I_bus: load.I_bus
  V_bus: load.V_bus
"""


def _absolute_inputs(tmp_path: Path, generator_fmu: Path) -> Path:
    """``inputs/point.yaml``, whose every other input is named by an absolute path outside
    its folder: its ``template`` and ``variants``, the variant's ``systems:`` include, the
    template's ``profile`` and ``fmu``, the profile sidecar's ``data``; in two folders beside
    ``inputs/``."""
    inputs, shared, more = tmp_path / "inputs", tmp_path / "shared", tmp_path / "more"
    for d in (inputs, shared, more):
        d.mkdir()
    write_study(more)  # calm.csv / calm.yaml, the profile
    sidecar = more / "calm.yaml"
    sidecar.write_text(sidecar.read_text().replace("data: calm.csv", f"data: {more / 'calm.csv'}"))
    (more / "loads.yaml").write_text(SYSTEM)
    base = ARCH.format(name="base", profile=more / "calm.yaml", p0=2000.0)
    base = base.replace("gen: {fmu: Generator,", f"gen: {{fmu: '{generator_fmu}',")
    base = base.replace("  load: {fmu: ElectricLoad}\n", "").replace("  - {channel: P, to: load.P_demand}\n", "")
    base = base.replace("load.I_bus -> gen.I_load", "el.I_bus -> gen.I_load").replace("gen.V_bus -> load.V_bus",
                                                                                       "gen.V_bus -> el.V_bus")
    base += 'systems:\n  el: {file: "{loads}"}\n'
    (shared / "base.yaml").write_text(base)
    (shared / "wrap.yaml").write_text(f"system: wrap\nsystems:\n  inner: {{file: \"{more / 'loads.yaml'}\"}}\n"
                                      "ports:\n  I_bus: inner/load.I_bus\n  V_bus: inner/load.V_bus\n")
    (inputs / "point.yaml").write_text(f"name: point\ntemplate: {shared / 'base.yaml'}\n"
                                       f"variants: {{loads: {shared / 'wrap.yaml'}}}\n"
                                       "parameters: {gen.P_0: 3000}\n")
    return inputs / "point.yaml"


def test_absolute_paths_outside_the_inputs_folder_are_shipped_relative(tmp_path, build_dir, built_fmus, cluster,
                                                                       monkeypatch, capsys) -> None:
    """Template, include, profile, its data and an FMU, all named by absolute paths outside
    the manifest's folder: the workers get them laid out below their own folder with the
    paths made relative (no client path reaches them), and the results equal a local run's."""
    from vib import load_architecture

    point = _absolute_inputs(tmp_path, built_fmus[("Generator", 2)])
    arch = load_architecture(point)  # the manifest is valid as written
    assert sorted(arch.components) == ["el/inner/load", "eng", "gen"]
    assert arch.fmu_paths["gen"] == Path(built_fmus[("Generator", 2)]).resolve()
    inputs = point.parent
    write_study(inputs)
    monkeypatch.chdir(inputs)
    sweep = ["--set", "gen.P_0=1000,4000"]
    for name, args in (("compare", ["point.yaml", "lossy.yaml"]), ("sweep", ["point.yaml", *sweep])):
        local, remote = tmp_path / f"{name}-local", tmp_path / f"{name}-dask"
        assert main(["compare", *args, "--out", str(local), "--workers", "2", "--quiet"]) == 0
        assert main(["compare", *args, "--out", str(remote), "--scheduler", cluster.address, "--json"]) == 0
        report = json.loads(capsys.readouterr().out)
        assert [r["status"] for r in report["results"]] == ["ok"] * report["runs"]
        _assert_identical(local, remote)
    _assert_workers_never_saw(cluster, tmp_path, Path(build_dir), Path(built_fmus[("Generator", 2)]).parent)


def test_portable_yaml_keeps_lines_and_other_text(tmp_path) -> None:
    from vib.cluster import _portable

    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    target = tmp_path / "b" / "sys.yaml"
    target.write_text("system: s\n")
    other = tmp_path / "b" / "unshipped.yaml"
    text = (f"name: m  # see {target}\ndescription: from {target}\nsystems:\n  x: {{file: \"{target}\"}}\n"
            f"  y: {{file: {other}}}\ntemplate: '{target}'\n")
    manifest = tmp_path / "a" / "m.yaml"
    shipped = {str(manifest): "m", str(target): "t"}
    out = _portable(str(manifest), text.encode(), shipped).decode()
    assert out.splitlines() == [
        f"name: m  # see {target}",  # a comment and a description are not paths: kept
        f"description: from {target}",
        "systems:",
        '  x: {file: "../b/sys.yaml"}',
        f"  y: {{file: {other}}}",  # not an input of the run: left as written
        "template: '../b/sys.yaml'",
    ]
    assert _portable(str(tmp_path / "a" / "x.csv"), text.encode(), shipped) == text.encode()


def test_a_crashing_fmu_ends_its_run_not_the_worker(tmp_path, build_dir, cluster, monkeypatch, capsys) -> None:
    from broken_fmus import build_faulty

    inputs = tmp_path / "inputs"
    (inputs / "fmus").mkdir(parents=True)
    write_study(inputs)
    faulty = build_faulty(tmp_path / "faulty", 2)
    (inputs / "fmus" / "Faulty.fmu").write_bytes(faulty.read_bytes())
    (inputs / "crash.yaml").write_text(ARCH.format(name="crash", profile="calm", p0=2000.0).replace(
        "load: {fmu: ElectricLoad}", "load: {fmu: fmus/Faulty.fmu, parameters: {fault: 1, fault_time: 10.0}}"))
    monkeypatch.chdir(inputs)
    out = tmp_path / "out"
    code = main(["compare", "lean.yaml", "crash.yaml", "--out", str(out), "--scheduler", cluster.address, "--json"])
    assert code == 1
    report = json.loads(capsys.readouterr().out)
    assert [r["status"] for r in report["results"]] == ["ok", "failed"]
    error = report["results"][1]["error"]
    # the same crash report as a local run: instance, FMU file, signal, simulated time
    assert error.startswith("FMU load (Faulty.fmu) crashed with signal 11 (SIGSEGV) near t=10")
    assert main(["compare", "crash.yaml", "--out", str(tmp_path / "local"), "--workers", "1", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["results"][0]["error"] == error
    assert "Dask worker failed" not in error
    assert all(w.poll() is None for w in cluster.workers)  # the Dask workers live on
    with distributed.Client(cluster.address, timeout=60) as client:
        assert len(client.scheduler_info()["workers"]) == 2
    assert json.loads((Path(out) / "study.json").read_text())["runs"][1]["status"] == "failed"


def _faulty_manifest(inputs: Path, tmp_path: Path, name: str, fault: int, fault_time: float) -> Path:
    """``inputs/<name>.yaml``: the study's architecture with a Faulty load (``fault``, ``fault_time``)."""
    from broken_fmus import build_faulty

    fmu = inputs / "fmus" / "Faulty.fmu"
    if not fmu.is_file():
        fmu.parent.mkdir(parents=True, exist_ok=True)
        fmu.write_bytes(build_faulty(tmp_path / "faulty", 2).read_bytes())
    path = inputs / f"{name}.yaml"
    path.write_text(ARCH.format(name=name, profile="calm", p0=2000.0).replace(
        "load: {fmu: ElectricLoad}", f"load: {{fmu: fmus/Faulty.fmu, parameters: {{fault: {fault}, fault_time: {fault_time}}}}}"))
    return path


def _set_gate(gate: Path, level: float) -> None:
    tmp = gate.with_suffix(".new")
    tmp.write_text(f"{level}\n")
    tmp.replace(gate)  # the FMU reads either the old or the new number, never half of one


def test_progress_of_dask_runs(tmp_path, build_dir, gate, gated_cluster, monkeypatch) -> None:
    """The client's progress follows each Dask run: started, running, its simulated time, done.

    Both runs (one per worker) are held by the Faulty FMU's gate at the first step past the
    number in the gate file, and the test moves the gate only once the client has seen both
    held. What the client must record is thus fixed, not a matter of timing: both running
    near t=10, then near t=30, then done, each run's reported times increasing.
    """
    from vib.study import plan_study, run_study

    inputs = tmp_path / "inputs"
    inputs.mkdir()
    write_study(inputs)
    _faulty_manifest(inputs, tmp_path, "gated", 7, 0.0)
    monkeypatch.chdir(inputs)
    out = tmp_path / "out"
    plan = plan_study(["gated.yaml"], out, sets=["gen.P_0=1000,2000"])
    ids = [r.run_id for r in plan]
    assert len(ids) == 2
    recorder = Recorder()
    recorder.install(monkeypatch)
    problems: list[AssertionError] = []

    def held_at(level: float) -> Callable[[], bool]:
        return lambda: all(any(t >= level for t in recorder.times(i)) for i in ids)

    def step_the_gate() -> None:
        try:
            for level in (10.0, 30.0):
                _set_gate(gate, level)
                recorder.wait_for(f"both runs past t={level:g}", held_at(level))
        except AssertionError as e:
            problems.append(e)
        finally:
            _set_gate(gate, 1e9)  # let the runs finish in any case

    stepper = threading.Thread(target=step_the_gate)
    stepper.start()
    try:
        result = run_study(plan, out, scheduler=gated_cluster.address, quiet=True)
    finally:
        _set_gate(gate, 1e9)
        stepper.join(timeout=START_TIMEOUT)
    assert not problems, problems
    assert [o.status for o in result.outcomes] == ["ok", "ok"]
    workers = set()
    for run_id in ids:
        events = [e for r, e, _s in recorder.records if r == run_id]
        assert math.isnan(events[0].time)  # the first report: started, the child is loading
        times = [e.time for e in events[1:]]
        assert not any(math.isnan(t) for t in times)  # one attempt: no second start
        assert times == sorted(times)  # the simulated time only moves on
        # held by the gate at its first step past 10 and past 30 (t of that step: 10 or 11 s)
        assert any(10.0 <= t <= 11.0 for t in times), times
        assert any(30.0 <= t <= 31.0 for t in times), times
        workers |= {e.worker for e in events}
    assert workers == {"worker0", "worker1"}  # one run per worker, at the same time
    snapshots = [s for _r, _e, s in recorder.records]
    both = next(s for s in snapshots if all(s["times"].get(i, -1.0) >= 10.0 for i in ids))
    assert (both["done"], both["running"], both["failed"]) == (0, 2, 0)


def test_a_worker_killed_mid_study_loses_nothing(tmp_path, build_dir, cluster, monkeypatch) -> None:
    """The worker running a (hanging) run is killed: that run is retried on the other worker.

    The kill is deterministic: it happens once the worker has reported that it started the
    hanging run (its progress event), and the run cannot finish before. Retried on the
    survivor it hangs again, and its timeout records it as failed; every other run
    completes, some of them perhaps retried. A rerun skips what is done.
    """
    from vib.study import plan_study, run_study

    inputs = tmp_path / "inputs"
    inputs.mkdir()
    manifests, _ = write_study(inputs)
    hang = _faulty_manifest(inputs, tmp_path, "hang", 2, 10.0)
    monkeypatch.chdir(inputs)
    out = tmp_path / "out"
    sets = ["gen.R_source=0.01,0.02"]
    plan = plan_study([hang], out) + plan_study(manifests, out, sets=sets)
    assert len(plan) == 5
    hang_id = plan[0].run_id
    recorder = Recorder()
    recorder.install(monkeypatch)
    killed: list[str] = []

    def started() -> bool:
        return any(r == hang_id for r, _e, _s in recorder.records)

    def kill_the_hanging_runs_worker() -> None:
        with contextlib.suppress(AssertionError):  # no report: the assertions below say so
            recorder.wait_for("the hanging run started", started)
            name = next(e.worker for r, e, _s in recorder.records if r == hang_id)
            cluster.kill_worker(int(name.removeprefix("worker")))
            killed.append(name)

    killer = threading.Thread(target=kill_the_hanging_runs_worker)
    killer.start()
    try:
        first = run_study(plan, out, scheduler=cluster.address, quiet=True, timeout=30.0)
    finally:
        killer.join(timeout=START_TIMEOUT)
    assert len(killed) == 1
    assert sum(w.poll() is None for w in cluster.workers) == 1
    statuses = [o.status for o in first.outcomes]
    assert statuses == ["failed"] + ["ok"] * 4
    # retried on the surviving worker, where it hung again until the run's timeout
    assert "did not return within the wall-clock timeout of 30 s" in (first.outcomes[0].error or "")
    starts = [e.worker for r, e, _s in recorder.records if r == hang_id and math.isnan(e.time)]
    assert starts[0] == killed[0]
    assert starts[-1] != killed[0]  # the retry ran on the other worker
    assert (Path(plan[0].folder) / "error.json").is_file()
    state = json.loads((out / "study.json").read_text())
    assert [r["status"] for r in state["runs"]] == statuses
    # the rerun resumes: the finished runs are skipped, only the failed one runs again
    again = run_study(plan_study([hang], out) + plan_study(manifests, out, sets=sets), out,
                      scheduler=cluster.address, quiet=True, timeout=30.0)
    assert [o.status for o in again.outcomes] == ["failed"] + ["skipped"] * 4


def test_a_worker_with_another_environment_is_refused() -> None:
    from vib.cluster import check_workers, environment

    class FakeClient:
        def run(self, fn: object) -> dict[str, dict[str, str]]:
            env = environment()
            return {"tcp://127.0.0.1:1": env, "tcp://127.0.0.1:2": {**env, "numpy": "0.0.1", "vib": "9.9"}}

    with pytest.raises(StudyError) as info:
        check_workers(FakeClient())
    text = str(info.value)
    assert f"tcp://127.0.0.1:2: vib 9.9 (client: {environment()['vib']}), numpy 0.0.1 (client: " in text
    assert "tcp://127.0.0.1:1" not in text


def test_scheduler_file_errors(tmp_path, build_dir, capsys) -> None:
    write_study(tmp_path)
    missing = tmp_path / "nope" / "scheduler.json"
    assert main(["compare", str(tmp_path / "lean.yaml"), "--out", str(tmp_path / "o"), "--scheduler", str(missing)]) == 2
    assert f"--scheduler {missing}: scheduler file not found" in capsys.readouterr().err
    bad = tmp_path / "scheduler.json"
    bad.write_text("{}")
    assert main(["compare", str(tmp_path / "lean.yaml"), "--out", str(tmp_path / "o"), "--scheduler", str(bad)]) == 2
    assert f"{bad}: not a Dask scheduler file (expected JSON with an 'address')" in capsys.readouterr().err


# --- cluster files (--cluster) ---------------------------------------------------------

SLURM = """\
kind: slurm
jobs: 3
wait: 600
options:
  cores: 2
  processes: 1
  memory: 4GB
  walltime: "01:30:00"
  queue: short
  job_script_prologue: ["source /opt/venvs/vib/bin/activate"]
  scheduler_options: {host: 127.0.0.1, dashboard_address: ":0"}  # not 8787: may be taken
"""


def test_a_slurm_cluster_file_builds_the_jobqueue_cluster(tmp_path) -> None:
    pytest.importorskip("dask_jobqueue", reason="dask-jobqueue is not installed")
    from vib.cluster import build_cluster, load_cluster_config

    path = tmp_path / "slurm.yaml"
    path.write_text(SLURM)
    config = load_cluster_config(path)
    assert (config.kind, config.jobs, config.wait) == ("slurm", 3, 600.0)
    cluster = build_cluster(config)
    try:
        assert type(cluster).__name__ == "SLURMCluster"
        script = cluster.job_script()  # what sbatch would get: no SLURM needed to build it
        assert "#SBATCH -p short" in script
        assert "#SBATCH --cpus-per-task=2" in script
        assert "#SBATCH -t 01:30:00" in script
        assert "source /opt/venvs/vib/bin/activate" in script
        assert cluster.scheduler_address in script  # the workers dial back the client's scheduler
    finally:
        cluster.close()


@pytest.mark.parametrize(("text", "message"), [
    ("kind: slurmm\n", "cluster.yaml:1: kind: kind must be one of local, slurm, pbs, sge, lsf, htcondor (got 'slurmm')"),
    ("kind: pbs\njobs: 0\n", "cluster.yaml:2: jobs: expected a positive integer (got 0)"),
    ("kind: pbs\nworkers: 2\n", "cluster.yaml:2: workers: unknown key (expected kind, jobs, wait, options)"),
    ("kind: pbs\noptions: [1]\n", "cluster.yaml:2: options: expected a mapping of keyword arguments"),
])
def test_cluster_file_errors(tmp_path, text, message) -> None:
    from vib.cluster import build_cluster, load_cluster_config

    path = tmp_path / "cluster.yaml"
    path.write_text(text)
    with pytest.raises(StudyError) as info:
        build_cluster(load_cluster_config(path))
    assert message in str(info.value)


def test_compare_on_a_local_cluster_file(tmp_path, build_dir, capsys) -> None:
    manifests, _ = write_study(tmp_path)
    (tmp_path / "local.yaml").write_text("kind: local\njobs: 2\noptions: {host: 127.0.0.1}\n")
    out = tmp_path / "out"
    assert main(["compare", *map(str, manifests), "--out", str(out), "--cluster", str(tmp_path / "local.yaml"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert [r["status"] for r in report["results"]] == ["ok", "ok"]
    local = tmp_path / "local-pool"
    assert main(["compare", *map(str, manifests), "--out", str(local), "--workers", "2", "--quiet"]) == 0
    _assert_identical(local, out)
    assert main(["compare", *map(str, manifests), "--out", str(out), "--cluster", "c.txt", "--quiet"]) == 2
    assert "--cluster c.txt: expected a YAML cluster file (.yaml or .yml)" in capsys.readouterr().err


def test_the_progress_line_follows_worker_reports(capsys) -> None:
    """``_Progress.reported``: a start, time updates, a retry's new attempt, late reports ignored."""
    from vib.cluster import ProgressEvent
    from vib.study import PlannedRun, RunOutcome, RunSpec, _Progress

    runs = [PlannedRun(RunSpec(f"{name}.yaml"), name * 8, f"/out/{name}", name, "calm") for name in ("a", "b")]
    progress = _Progress(2, quiet=True)
    a, b = (r.run_id for r in runs)
    nan = math.nan
    progress.reported(runs[0], ProgressEvent(a, "1", "worker0", nan))
    assert progress.snapshot()["running"] == 1
    assert math.isnan(progress.snapshot()["times"][a])
    progress.reported(runs[0], ProgressEvent(a, "1", "worker0", 12.0))
    progress.reported(runs[1], ProgressEvent(b, "2", "worker1", nan))
    assert progress.snapshot()["running"] == 2
    assert progress.snapshot()["times"][a] == 12.0
    # worker0 died; Dask starts run a again on worker1: a new attempt, from "starting"
    progress.reported(runs[0], ProgressEvent(a, "3", "worker1", nan))
    progress.reported(runs[0], ProgressEvent(a, "1", "worker0", 13.0))  # the dead attempt's last report
    assert math.isnan(progress.snapshot()["times"][a])
    progress.reported(runs[0], ProgressEvent(a, "3", "worker1", 5.0))
    assert progress.snapshot()["times"][a] == 5.0
    progress.update(RunOutcome(runs[0], "ok"))
    progress.reported(runs[0], ProgressEvent(a, "3", "worker1", 59.0))  # arrives after the outcome
    snapshot = progress.snapshot()
    assert (snapshot["done"], snapshot["running"], snapshot["failed"], list(snapshot["times"])) == (1, 1, 0, [b])
    progress.update(RunOutcome(runs[1], "failed", error="boom"))
    assert progress.snapshot() == {"done": 2, "running": 0, "failed": 1, "times": {}}
    # on a terminal: the counts and the running run's simulated time as its worker reported it
    bar = _Progress(2, quiet=False)
    bar.tty = True
    bar.reported(runs[1], ProgressEvent(b, "4", "worker1", 42.4))
    bar.refresh()
    err = capsys.readouterr().err
    assert "0/2 runs (0 failed), 1 running" in err
    assert "b x calm t=42 s" in err


class _Workers:
    """A Dask client of three workers whose scatter to ``failing`` raises ``failure``."""

    def __init__(self, failure: BaseException | None, failing: tuple[str, ...] = ()) -> None:
        self.calls: list[dict[str, Any]] = []
        self.failure = failure
        self.failing = failing
        self.workers = ["tcp://127.0.0.1:3", "tcp://127.0.0.1:1", "tcp://127.0.0.1:2"]

    def scheduler_info(self) -> dict[str, Any]:
        return {"workers": {w: {} for w in self.workers}}

    def scatter(self, data, **kw):  # the client's method, as passed to sync
        return {k: f"future-{k}" for k in data}

    def sync(self, func, data, **kw):
        self.calls.append({"func": func, "keys": sorted(data), **kw})
        if self.failure is not None and kw["workers"][0] in self.failing:
            raise self.failure
        kw.pop("callback_timeout")
        return func(data, **kw)


def test_the_inputs_go_to_each_worker_on_its_own(monkeypatch) -> None:
    """No broadcast (the scheduler's replicate, which a dying worker can leave holding its
    lock for good: dask/distributed#3149): one scatter per worker, each under a time limit
    of 30 s + 1 s per 10 MB, the blob's own key on each."""
    from vib import cluster as vc

    client = _Workers(None)
    blobs = {"vib-blob-a": b"x" * 20_000_000, "vib-blob-b": b"y"}
    assert vc._scatter(client, blobs) == {"vib-blob-a": "future-vib-blob-a", "vib-blob-b": "future-vib-blob-b"}
    assert [c["workers"] for c in client.calls] == [[w] for w in sorted(client.workers)]
    for call in client.calls:
        assert call["func"] == client.scatter
        assert call["keys"] == ["vib-blob-a", "vib-blob-b"]
        assert "broadcast" not in call
        assert call["hash"] is False
        assert call["callback_timeout"] == pytest.approx(32.0000001)


@pytest.mark.parametrize("failure", [TimeoutError(), KeyError("tcp://127.0.0.1:1"), OSError("comm closed")],
                         ids=["stuck", "worker-left", "comm-closed"])
def test_a_worker_that_fails_to_take_the_inputs_is_left_out(failure, monkeypatch, caplog) -> None:
    from vib import cluster as vc

    monkeypatch.setattr(vc._time, "sleep", lambda s: pytest.fail("no second round: two workers have them"))
    client = _Workers(failure, failing=("tcp://127.0.0.1:2",))
    assert vc._scatter(client, {"vib-blob-a": b"x"}) == {"vib-blob-a": "future-vib-blob-a"}
    assert len(client.calls) == 3  # the others were still asked
    assert "sending the run's inputs to tcp://127.0.0.1:2 failed" in caplog.text


def test_inputs_that_no_worker_takes_are_one_clear_error(monkeypatch) -> None:
    from vib import cluster as vc

    pauses: list[float] = []
    monkeypatch.setattr(vc._time, "sleep", pauses.append)
    client = _Workers(TimeoutError(), failing=tuple(_Workers(None).workers))
    with pytest.raises(StudyError, match=r"^cannot send the run's inputs to the Dask workers: TimeoutError: $"):
        vc._scatter(client, {"vib-blob-a": b"x"})
    assert len(client.calls) == 5 * 3  # five rounds over the three workers
    assert pauses == [1.0, 2.0, 3.0, 4.0, 5.0]
    client.workers = []
    with pytest.raises(StudyError, match=r"^cannot send the run's inputs to the Dask workers: no worker is connected$"):
        vc._scatter(client, {"vib-blob-a": b"x"}, attempts=2)
