"""Study runs on a Dask cluster whose workers share nothing with the client but the scheduler.

A local study reads its inputs and writes its run folders on one file system. On a cluster
(a lab's workstations, an HPC allocation, a cloud Dask) the workers see neither the
client's working directory nor ``--out``, so nothing travels by path:

1. **Inputs as content-addressed blobs.** For each planned run the *client* loads the
   architecture (includes and templates expanded: :attr:`~vib.manifest.Architecture.files`),
   resolves every FMU (reference FMUs are built here, once; workers never build) and the
   profile's data file and sidecar, and reads each file into a blob keyed by its SHA-256.
   The run's :class:`Job` carries only the blob keys and each file's path relative to the
   common folder of the run's inputs, so relative paths inside manifests and sidecars resolve
   the same on the worker.
2. **Transport: scattered data, a disk cache per worker.** Each distinct blob is scattered
   once per study under the Dask key ``vib-blob-<sha256>`` with ``broadcast=True``. Why
   scatter rather than a worker plugin: the bytes travel on Dask's own connections (no path,
   port or service besides the scheduler), Dask keeps one replica per worker for as long as
   the study holds the future (an FMU shared by fifty runs crosses the network once per
   worker), and because every worker holds a replica, a worker that dies takes no input with
   it: its runs are retried elsewhere with the same data. A plugin would have to pull the
   bytes from the client, which a worker cannot reach. On the worker, blobs are written once
   to ``<worker local directory>/vib-blobs/<sha256>`` (checked against their key) and
   hard-linked (else copied) into a private temp folder per run with the job's layout.
3. **Isolation on the worker.** The run executes in its own child process
   (:func:`vib.isolation.run_isolated`: timeout, memory limit, crash report naming the FMU
   instance and simulated time), so a crashing FMU ends that run, not the Dask worker. Dask
   starts worker processes as daemons, which :mod:`multiprocessing` forbids to have
   children; the worker lifts that flag for itself (:func:`_allow_children`): the isolated
   child is itself a daemon that :func:`~vib.isolation.run_isolated` always reaps.
4. **Results back to the client.** The worker returns the run folder's files
   (``timeseries.parquet``, ``loops.parquet``, ``summary.json``) as bytes and the run's log
   records; the client rewrites the worker's temp paths in the summary's provenance to the
   client's own (so the summary reads as a local one), logs the records again and writes the
   run folder under ``--out`` itself (``summary.json`` last: it marks the run complete). Run
   ids, folders, resume and numbers are those of a local study: the Parquet bytes are the
   worker's, unchanged.

**Progress.** While a run executes, the worker forwards the simulated time of its isolated
child (the shared :class:`~vib.isolation.Tracker` that also names a crash's time) to the
client: a thread next to the run reads the tracker every :data:`PROGRESS_INTERVAL` s and,
when the time has moved, logs a Dask event (``Worker.log_event``) on a topic private to the
study; the client subscribes to it (``Client.subscribe_topic``) and hands each
:class:`ProgressEvent` to the study's progress line, in the client's own thread. A run is
*running* from the worker's first event (``time`` NaN: the child is starting), not from
its submission; a run retried after its worker died starts a new ``attempt``.

Before any run is submitted, :func:`check_workers` compares every worker's vib, Python,
fmpy and numpy versions and platform with the client's and refuses a study on a worker that
differs (its numbers would not be reproducible); each run checks again on the worker that
executes it, for workers that join later.

``--scheduler`` takes an address (``tcp://host:8786``) or a scheduler file
(``scheduler.json``, as written by ``dask scheduler --scheduler-file``); ``--cluster`` takes a
cluster file (YAML) from which vib builds the cluster itself, for the length of the study::

    kind: slurm          # slurm | pbs | sge | lsf | htcondor | local
    jobs: 4              # batch jobs to submit (local: worker processes)
    wait: 3600           # seconds to wait for the first worker (a queue may be slow)
    options:             # keyword arguments of dask_jobqueue.SLURMCluster (or LocalCluster)
      cores: 1
      memory: 4GB
      walltime: "01:00:00"
      job_script_prologue: ["source /path/to/venv/bin/activate"]

The batch kinds need ``dask-jobqueue``. See ``docs/cluster.md``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import multiprocessing
import os
import platform
import queue
import shutil
import sys
import tempfile
import threading
import time as _time
import traceback
from collections.abc import Callable, Generator, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import Any, NoReturn, Self

from vib import __version__
from vib.errors import StudyError, VibError
from vib.fileio import atomic_write_bytes
from vib.isolation import new_tracker, propose_grid_timeout, run_isolated, tracking

__all__ = [
    "PROGRESS_INTERVAL",
    "ClusterConfig",
    "Job",
    "ProgressEvent",
    "RemoteOutcome",
    "build_cluster",
    "check_workers",
    "cluster_argument",
    "connect",
    "environment",
    "load_cluster_config",
    "prepare_job",
    "run_remote",
    "write_run_files",
]

_log = logging.getLogger(__name__)

Scalar = float | int | bool | str

#: The files of a run folder, in the order the client writes them (summary.json last).
RUN_FILES = ("timeseries.parquet", "loops.parquet", "summary.json")
#: How long the client waits for the first worker [s].
WORKER_WAIT = 120.0
#: How often a worker looks at a running run's simulated time [s]: at most one progress
#: message per run and interval reaches the scheduler and the client.
PROGRESS_INTERVAL = 0.5
#: How often the client's progress line is redrawn while no event arrives [s].
_TICK = 0.5


# ---------------------------------------------------------------------------------------
# The environment a run's numbers depend on


def environment() -> dict[str, str]:
    """The versions and platform that make a run reproducible (as in the run provenance)."""
    from importlib.metadata import PackageNotFoundError, version

    import numpy as np

    try:
        fmpy_version = version("fmpy")
    except PackageNotFoundError:
        fmpy_version = "not installed"
    return {
        "vib": __version__,
        "python": sys.version.split()[0],
        "fmpy": fmpy_version,
        "numpy": np.__version__,
        "platform": platform.platform(),
    }


def _differences(mine: Mapping[str, str], theirs: Mapping[str, str]) -> list[str]:
    return [
        f"{key} {theirs.get(key, '?')} (client: {value})"
        for key, value in mine.items() if theirs.get(key) != value
    ]  # fmt: skip


def check_workers(client: Any) -> None:
    """Refuse a cluster with a worker whose environment differs from the client's.

    Raises
    ------
    StudyError
        Naming each differing worker and what differs (``vib 0.2.0 (client: 0.1.0)``).
    """
    mine = environment()
    try:
        theirs = client.run(environment)
    except Exception as e:  # a worker without vib cannot even unpickle the call
        msg = f"cannot ask the Dask workers for their environment (is vib installed there?): {type(e).__name__}: {e}"
        raise StudyError(msg) from e
    wrong = [
        f"  {worker}: {', '.join(diff)}"
        for worker, env in sorted(theirs.items()) if (diff := _differences(mine, env))
    ]  # fmt: skip
    if wrong:
        msg = ("Dask workers whose environment differs from the client's (their results would not "
               "be reproducible; install the same versions there):\n" + "\n".join(wrong))
        raise StudyError(msg)


# ---------------------------------------------------------------------------------------
# Cluster files (--cluster): a LocalCluster or a dask-jobqueue cluster built by vib

#: cluster kind -> (module, class)
CLUSTER_KINDS = {
    "local": ("distributed", "LocalCluster"),
    "slurm": ("dask_jobqueue", "SLURMCluster"),
    "pbs": ("dask_jobqueue", "PBSCluster"),
    "sge": ("dask_jobqueue", "SGECluster"),
    "lsf": ("dask_jobqueue", "LSFCluster"),
    "htcondor": ("dask_jobqueue", "HTCondorCluster"),
}


@dataclass(frozen=True, slots=True)
class ClusterConfig:
    """A cluster file: which cluster class, how many jobs, its keyword arguments."""

    path: Path
    kind: str
    jobs: int
    wait: float
    options: Mapping[str, Any]


def load_cluster_config(path: str | Path) -> ClusterConfig:
    """Read a ``--cluster`` file.

    Raises
    ------
    StudyError
        ``file:line: field: what was expected`` for a missing file, invalid YAML, an unknown
        kind or key, or a value of the wrong type.
    """
    import yaml

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        msg = f"{path}: cannot read the cluster file: {e.strerror or e}"
        raise StudyError(msg) from e
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f":{mark.line + 1}" if mark is not None else ""
        msg = f"{path}{where}: invalid YAML: {getattr(e, 'problem', None) or e}"
        raise StudyError(msg) from e
    lines: dict[str, int] = {}
    if isinstance(node, yaml.MappingNode):
        lines = {k.value: k.start_mark.line + 1 for k, _v in node.value if isinstance(k, yaml.ScalarNode)}

    def fail(key: str | None, what: str) -> NoReturn:
        where = f"{path}:{lines[key]}" if key in lines else str(path)
        msg = f"{where}: {key + ': ' if key else ''}{what}"
        raise StudyError(msg)

    if not isinstance(data, dict):
        fail(None, "expected a mapping with 'kind', 'jobs' and 'options'")
    unknown = sorted(set(data) - {"kind", "jobs", "wait", "options"})
    if unknown:
        fail(unknown[0], "unknown key (expected kind, jobs, wait, options)")
    kind = data.get("kind")
    if kind not in CLUSTER_KINDS:
        fail("kind" if "kind" in data else None, f"kind must be one of {', '.join(CLUSTER_KINDS)} (got {kind!r})")
    jobs = data.get("jobs", 1)
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        fail("jobs", f"expected a positive integer (got {jobs!r})")
    wait = data.get("wait", WORKER_WAIT)
    if isinstance(wait, bool) or not isinstance(wait, int | float) or not wait > 0:
        fail("wait", f"expected a positive number of seconds (got {wait!r})")
    options = data.get("options") or {}
    if not isinstance(options, dict) or not all(isinstance(k, str) for k in options):
        fail("options", "expected a mapping of keyword arguments of the cluster class")
    return ClusterConfig(path, str(kind), jobs, float(wait), dict(options))


def build_cluster(config: ClusterConfig) -> Any:
    """The cluster object of a cluster file, not yet scaled (``cluster.scale(jobs=...)``).

    Raises
    ------
    StudyError
        The cluster package is missing, or the class refuses the options (naming them).
    """
    import importlib

    module_name, cls_name = CLUSTER_KINDS[config.kind]
    try:
        module = importlib.import_module(module_name)
    except ImportError as e:
        package = "dask-jobqueue" if module_name == "dask_jobqueue" else "distributed"
        msg = f"{config.path}: kind {config.kind} needs {package}: pip install {package}"
        raise StudyError(msg) from e
    options = dict(config.options)
    if config.kind == "local":
        # the scheduler's HTTP server on a free port: the default (8787) warns when another
        # Dask dashboard on the machine holds it (None does not turn the server off)
        options = {"n_workers": 0, "threads_per_worker": 1, "processes": True, "dashboard_address": ":0", **options}
    try:
        return getattr(module, cls_name)(**options)
    except (TypeError, ValueError, KeyError) as e:
        msg = f"{config.path}: options: {cls_name} refused them: {type(e).__name__}: {e}"
        raise StudyError(msg) from e


def cluster_argument(cluster: str | Path, scheduler: str | None) -> str:
    """The ``scheduler`` string :func:`run_remote` takes for ``--cluster FILE``.

    Raises
    ------
    StudyError
        Both ``--cluster`` and ``--scheduler``, or a cluster file that is not YAML.
    """
    if scheduler:
        msg = "give --scheduler (a running cluster) or --cluster (a cluster file), not both"
        raise StudyError(msg)
    if not _is_cluster_file(str(cluster)):
        msg = f"--cluster {cluster}: expected a YAML cluster file (.yaml or .yml)"
        raise StudyError(msg)
    return str(cluster)


def _is_cluster_file(text: str) -> bool:
    return "://" not in text and Path(text).suffix.lower() in (".yaml", ".yml")


# ---------------------------------------------------------------------------------------
# The client side: connect, prepare, collect


def connect(scheduler: str, *, timeout: float = 30.0) -> Any:
    """A Dask client for a scheduler address or a scheduler file (``scheduler.json``).

    Raises
    ------
    StudyError
        Dask is missing, the file cannot be read, or the scheduler does not answer.
    """
    try:
        from distributed import Client
    except ImportError as e:
        msg = "--scheduler needs Dask: pip install 'vib[dask]'"
        raise StudyError(msg) from e
    path = Path(scheduler)
    as_file = "://" not in scheduler and (path.suffix == ".json" or path.is_file())
    if as_file:
        if not path.is_file():
            msg = f"--scheduler {scheduler}: scheduler file not found"
            raise StudyError(msg)
        try:
            address = json.loads(path.read_text(encoding="utf-8"))["address"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            msg = f"{path}: not a Dask scheduler file (expected JSON with an 'address'): {e}"
            raise StudyError(msg) from e
        what = f"the Dask scheduler at {address} (from {path})"
    else:
        address = scheduler
        what = f"the Dask scheduler at {scheduler}"
    # distributed's API is untyped: its calls here carry type: ignore[no-untyped-call]
    try:
        if as_file:
            return Client(scheduler_file=str(path), timeout=timeout)  # type: ignore[no-untyped-call]
        return Client(address, timeout=timeout)  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError, ValueError) as e:
        msg = f"cannot connect to {what}: {e}"
        raise StudyError(msg) from e


@dataclass(frozen=True, slots=True)
class Job:
    """What a worker needs for one run: blob keys and relative paths, plain values.

    ``layout`` maps each input's path relative to the run's input root to its SHA-256;
    ``manifest``/``profile``/``substitutions`` are such relative paths; ``fmus`` gives each
    component's FMU as a relative path (reference FMUs resolved on the client).
    """

    run_id: str
    layout: tuple[tuple[str, str], ...]
    manifest: str
    profile: str | None
    parameters: tuple[tuple[str, Scalar], ...]
    substitutions: tuple[tuple[str, str], ...]
    label: str
    variant: tuple[tuple[str, str], ...]
    fmus: tuple[tuple[str, str], ...]
    environment: tuple[tuple[str, str], ...]


@dataclass(frozen=True, slots=True)
class _Prepared:
    """A job and what only the client keeps: blobs, names to restore, the manifest digest."""

    job: Job
    folder: str
    blobs: Mapping[str, bytes]
    names: Mapping[str, str]  # relative path -> the path as a local run writes it
    root: str  # the client folder the relative paths start from
    digest: str
    seconds: float = 0.0  # how long preparing it took [s]
    #: provenance hashes of the files as the client has them, where the worker got a copy
    #: with its absolute paths made relative (:func:`_portable`): manifest file -> SHA-256
    originals: Mapping[str, str] = field(default_factory=dict)
    profile_sha256: str | None = None  # the run's profile's, likewise


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _portable(path: str, data: bytes, shipped: Mapping[str, str]) -> bytes:
    """A YAML input's bytes with its absolute paths to other shipped inputs made relative.

    A manifest, system, template, design-space point or profile sidecar may name another
    input by an absolute path (``systems.x.file``, ``template``, ``variants``, ``profile``,
    ``components.x.fmu``, a sidecar's ``data``). A worker lays the inputs out below its own
    folder as they lie below the client's common root, so the path from this file's folder
    to the input, relative, finds it there; the absolute one would not. Each such scalar is
    replaced on its own line only, so every line number (in problems and provenance) is kept.
    Other files, and YAML that does not parse, are shipped as they are.
    """
    import re

    from vib import yamlio

    if Path(path).suffix.lower() not in (".yaml", ".yml"):
        return data
    try:
        text = data.decode("utf-8-sig")
        doc = yamlio.parse(text, path)
    except (UnicodeDecodeError, VibError):
        return data
    lines = text.splitlines(keepends=True)
    changed = False

    def walk(v: Any, key: tuple[Any, ...]) -> None:
        nonlocal changed
        if isinstance(v, dict):
            for k, x in v.items():
                walk(x, (*key, k))
        elif isinstance(v, list):
            for i, x in enumerate(v):
                walk(x, (*key, i))
        elif isinstance(v, str) and Path(v).is_absolute() and key in doc.lines:
            target = str(Path(v).resolve())
            if target == path or target not in shipped:
                return
            new = Path(os.path.relpath(target, Path(path).parent)).as_posix()
            n = doc.lines[key] - 1
            pattern = rf"(?<![^\s'\"{{\[,:]){re.escape(v)}(?![^\s'\"}}\],#])"
            fixed, count = re.subn(pattern, lambda _m: new, lines[n], count=1)
            if count:
                lines[n] = fixed
                changed = True

    walk(doc.data, ())
    return "".join(lines).encode() if changed else data


def prepare_job(
    run_id: str,
    folder: str,
    manifest: str,
    profile: str | None = None,
    parameters: Sequence[tuple[str, Scalar]] = (),
    substitutions: Sequence[tuple[str, str]] = (),
    label: str = "",
    variant: Sequence[tuple[str, str]] = (),
    cache: dict[Any, Any] | None = None,
) -> _Prepared:
    """Resolve a planned run's inputs on the client into blobs and a :class:`Job`.

    ``cache`` (one per study) keeps each manifest's architecture and FMU information, each
    profile and each file's bytes and SHA-256, so that the N runs of a sweep read and hash
    their inputs once, not N times.

    Raises
    ------
    VibError
        As planning the run would (a manifest, FMU or profile problem), or a file that cannot
        be read.
    """
    from vib.manifest import load_architecture
    from vib.profile import load_profile
    from vib.simulation import load_components

    memo: dict[Any, Any] = {} if cache is None else cache

    def cached(key: Any, make: Callable[[], Any]) -> Any:
        if key not in memo:
            memo[key] = make()
        return memo[key]

    def base() -> tuple[Any, Any]:
        arch = load_architecture(manifest, substitutions=dict(substitutions))
        return arch, load_components(arch)  # builds missing reference FMUs here, never on a worker

    arch, infos = cached(("arch", manifest, tuple(substitutions)), base)
    if parameters:
        arch = arch.with_parameters(dict(parameters))
    profile_path = profile or (str(arch.profile) if arch.profile else None)
    prof = cached(("profile", profile_path), lambda: load_profile(profile_path)) if profile_path else None
    # every input, with the string a local run writes for it in the provenance
    inputs: list[tuple[Path, str]] = [(Path(manifest), str(manifest))]
    inputs += [(p, str(p)) for p in arch.files]
    inputs += [(Path(p), str(p)) for _slot, p in substitutions]
    inputs += [(info.path, str(info.path)) for info in infos.values()]
    own = cached(("profile", str(arch.profile)), lambda: load_profile(arch.profile)) if profile and arch.profile else None  # the manifest's own
    for p in (prof, own):  # the manifest's profile too: loading the manifest checks it exists
        if p is not None:
            inputs.append((p.path, str(p.path)))
            if p.sidecar is not None:
                inputs.append((p.sidecar, str(p.sidecar)))
    absolute = {str(p.resolve()): name for p, name in inputs}
    root = Path(os.path.commonpath([str(Path(a).parent) for a in absolute]))

    def rel(p: str | Path) -> str:
        return Path(os.path.relpath(Path(p).resolve(), root)).as_posix()

    blobs: dict[str, bytes] = {}
    layout: dict[str, str] = {}
    names: dict[str, str] = {}
    originals: dict[str, str] = {}

    def read(path: str) -> tuple[bytes, str, str]:
        raw = Path(path).read_bytes()
        data = _portable(path, raw, absolute)
        return data, _sha(data), _sha(raw)

    for path, name in absolute.items():
        try:
            data, key, sha = cached(("file", path, tuple(absolute)), partial(read, path))
        except OSError as e:
            msg = f"{name}: cannot read an input of run {run_id[:12]}: {e}"
            raise VibError(msg) from e
        blobs[key] = data
        layout[rel(path)] = key
        names[rel(path)] = name
        if sha != key:
            originals[name] = sha
    job = Job(
        run_id=run_id,
        layout=tuple(sorted(layout.items())),
        manifest=rel(manifest),
        profile=rel(profile) if profile else None,
        parameters=tuple(parameters),
        substitutions=tuple((slot, rel(p)) for slot, p in substitutions),
        label=label,
        variant=tuple(variant),
        fmus=tuple((name, rel(info.path)) for name, info in sorted(infos.items())),
        environment=tuple(environment().items()),
    )
    return _Prepared(job, folder, blobs, names, str(root), arch.digest(), originals=originals,
                     profile_sha256=prof.sha256 if prof is not None and originals else None)


def _restore_paths(value: Any, worker_root: str, prepared: _Prepared) -> Any:
    """Replace the worker's temp paths in a summary by the strings a local run writes."""
    exact = {f"{worker_root}/{r}": name for r, name in prepared.names.items()}

    def fix(text: str) -> str:
        if text in exact:
            return exact[text]
        return text.replace(worker_root, prepared.root) if worker_root in text else text

    def walk(v: Any) -> Any:
        if isinstance(v, str):
            return fix(v)
        if isinstance(v, dict):
            return {fix(k) if isinstance(k, str) else k: walk(x) for k, x in v.items()}
        if isinstance(v, list):
            return [walk(x) for x in v]
        return v

    return walk(value)


def write_run_files(folder: str | Path, files: Mapping[str, bytes]) -> None:
    """Write a run folder from its files' bytes, ``summary.json`` last (the completion mark)."""
    out = Path(folder)
    order = [n for n in RUN_FILES if n in files] + sorted(set(files) - set(RUN_FILES))
    for name in sorted(order, key=lambda n: n == "summary.json"):
        if Path(name).name != name:
            msg = f"a worker returned a file outside the run folder: {name!r}"
            raise StudyError(msg)
        atomic_write_bytes(out / name, files[name])


@dataclass(frozen=True, slots=True)
class RemoteOutcome:
    """One run's result as the study records it."""

    run_id: str
    status: str  # "ok" | "failed"
    summary: dict[str, Any] | None
    error: str | None
    seconds: float
    #: where the run's time went [s]: ``prepare`` and ``collect`` on the client (inputs
    #: resolved and read; results checked and written), ``inputs``, ``run`` and ``results``
    #: on the worker (blobs laid out, the isolated run, the run folder read back)
    timing: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class ProgressEvent:
    """A run executing on a worker, as the worker reports it.

    ``time`` is the run's simulated time [s], NaN in the first event of an attempt (the
    isolated child is starting and loading its FMUs). ``attempt`` names one execution: a
    run that Dask retries on another worker reports a new one.
    """

    run_id: str
    attempt: str
    worker: str
    time: float


def _event(message: Any) -> ProgressEvent | None:
    """A progress event from a Dask event's message (None for anything else)."""
    if not isinstance(message, Mapping):
        return None
    try:
        t = message.get("t")
        return ProgressEvent(str(message["run"]), str(message["attempt"]), str(message["name"]),
                             math.nan if t is None else float(t))
    except (KeyError, TypeError, ValueError):
        return None


def _restore_hashes(provenance: dict[str, Any], prepared: _Prepared) -> None:
    """Put back the SHA-256 of each input the worker got rewritten by :func:`_portable`."""
    files = provenance.get("manifest_files")
    if isinstance(files, dict):
        for name in files:
            if name in prepared.originals:
                files[name] = prepared.originals[name]
    profile = provenance.get("profile")
    if prepared.profile_sha256 is not None and isinstance(profile, dict) and "sha256" in profile:
        profile["sha256"] = prepared.profile_sha256


def _collect(prepared: _Prepared, reply: Mapping[str, Any]) -> tuple[str, dict[str, Any] | None, str | None]:
    """Log the worker's records and write the run folder; (status, summary, error)."""
    # lazy: keeps `import vib.cluster` (Dask workers unpickling its tasks) free of numpy/pydantic
    from vib.record import summary_model, write_summary

    worker_root = str(reply.get("root", ""))
    for data in reply.get("logs", ()):
        record = logging.makeLogRecord(_restore_paths(data, worker_root, prepared) if worker_root else data)
        logger = logging.getLogger(record.name)
        if logger.isEnabledFor(record.levelno):
            logger.handle(record)
    if reply["status"] != "ok":
        error = str(reply["error"])
        return "failed", None, _restore_paths(error, worker_root, prepared) if worker_root else error
    files = dict(reply["files"])
    summary = _restore_paths(json.loads(files.pop("summary.json")), worker_root, prepared)
    provenance = summary.get("provenance")
    if isinstance(provenance, dict):
        provenance["manifest_digest"] = prepared.digest  # the worker hashed its temp paths
        _restore_hashes(provenance, prepared)
    try:
        model = summary_model(summary)
    except ValueError as e:
        msg = f"{prepared.folder}: the worker returned a summary.json that does not match this vib's: {e}"
        raise StudyError(msg) from None
    write_run_files(prepared.folder, files)
    write_summary(Path(prepared.folder), model)  # last: it marks the run complete (as write_run)
    return "ok", model.as_json(), None


def run_remote(
    scheduler: str,
    runs: Sequence[Mapping[str, Any]],
    *,
    timeout: float | str | None = None,
    memory_limit_mb: int | None = None,
    on_start: Callable[[str], None] | None = None,
    on_progress: Callable[[ProgressEvent], None] | None = None,
    on_tick: Callable[[], None] | None = None,
    worker_wait: float = WORKER_WAIT,
) -> Generator[RemoteOutcome, None, None]:
    """Run planned runs on a Dask cluster; yield each outcome once its folder is written.

    Parameters
    ----------
    scheduler
        Address, scheduler file (``.json``) or cluster file (``.yaml``, built and closed here).
    runs
        One mapping per run with the keywords of :func:`prepare_job`.
    timeout, memory_limit_mb
        Per-run limits, applied on the worker to the run's isolated child.
    on_start
        Called with a run id when its inputs are on their way (submitted, maybe queued).
    on_progress
        Called with each :class:`ProgressEvent` a worker sends: the run started executing
        (``time`` NaN), its simulated time moved. Called in the caller's thread, between
        outcomes, in the order each worker sent them.
    on_tick
        Called about every 0.5 s while the study waits (to redraw a progress line).

    Raises
    ------
    StudyError
        No connection, no worker within ``worker_wait`` s, or a worker environment differs.
    """
    cluster: Any = None
    client: Any
    if _is_cluster_file(scheduler):
        config = load_cluster_config(scheduler)
        cluster = build_cluster(config)
        worker_wait = max(worker_wait, config.wait)
    try:
        if cluster is not None:
            if config.kind == "local":
                cluster.scale(config.jobs)
            else:
                cluster.scale(jobs=config.jobs)  # batch jobs, each with its worker processes
            from distributed import Client

            client = Client(cluster)  # type: ignore[no-untyped-call]
        else:
            client = connect(scheduler)
        try:
            try:
                client.wait_for_workers(1, timeout=worker_wait)
            except TimeoutError as e:
                msg = f"no Dask worker joined the scheduler {scheduler} within {worker_wait:g} s"
                raise StudyError(msg) from e
            check_workers(client)
            yield from _submit(client, runs, timeout, memory_limit_mb, on_start, on_progress, on_tick)
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()


def scatter_limit(blobs: Mapping[str, bytes]) -> float:
    """Seconds a broadcast of ``blobs`` may take before it counts as stuck: 30 s plus 1 s per
    10 MB (a slow network's rate; a local cluster takes milliseconds)."""
    return 30.0 + sum(len(b) for b in blobs.values()) / 10e6


def _scatter(client: Any, blobs: Mapping[str, bytes], attempts: int = 5) -> dict[str, Any]:
    """Send the blobs to every worker, one worker at a time: a worker that dies meanwhile
    costs its own copy only.

    Not ``Client.scatter(..., broadcast=True)``: its broadcast is the scheduler's
    ``replicate``, which holds the scheduler's replica lock while it waits for its copies;
    a worker that dies during it leaves that ``replicate`` waiting forever and every later
    broadcast waiting for the lock (dask/distributed#3149; seen in ``tests/test_cluster.py``'s
    killed-worker study, where retrying the broadcast under a time limit timed out five
    times in a row). Scattered to one worker each (``workers=[address]``, the blob's own
    key), the scheduler records each worker's copy as a replica of the same key, without
    ``replicate``; each call has a time limit (:func:`scatter_limit`). A worker left out
    (it died, or its copy timed out) gets the data from another worker's copy when a run
    placed on it needs it, as a worker that joins later does. The workers alive are asked
    again (after a pause) until one has them, ``attempts`` times.
    """
    limit = scatter_limit(blobs)
    last: BaseException | None = None
    for attempt in range(attempts):
        futures: dict[str, Any] = {}
        for address in sorted(client.scheduler_info().get("workers", {})):
            try:
                got = client.sync(client.scatter, dict(blobs), workers=[address], hash=False, callback_timeout=limit)
            # CommClosedError is an OSError: the worker left; a KeyError (its address) when it
            # left during the call; TimeoutError: stuck past the limit, or no such worker now
            except (OSError, TimeoutError, KeyError) as e:
                _log.warning("sending the run's inputs to %s failed (%s: %s); the other workers have them",
                             address, type(e).__name__, e)  # fmt: skip
                last = e
                continue
            futures.update(got)
        if len(futures) == len(blobs):
            return futures
        _time.sleep(1.0 + attempt)
    reason = f"{type(last).__name__}: {last}" if last is not None else "no worker is connected"
    msg = f"cannot send the run's inputs to the Dask workers: {reason}"
    raise StudyError(msg)


def _warm_up(client: Any) -> None:
    """Start each worker's forkserver (preloading vib) now, while the client prepares the runs.

    Every Dask worker process has a forkserver of its own for the runs' isolated children;
    it imports vib, numpy and fmpy once (about a second of CPU), which would otherwise
    delay each worker's first run. It runs out of band (``Client.run``, in a thread of the
    worker, not as a task: the scheduler's placement of runs is left alone); a worker that
    cannot start it reports that with its first run.
    """
    with contextlib.suppress(Exception):  # an optimisation only
        client.run(_warm_up_worker, wait=False)


async def _warm_up_worker() -> None:
    import asyncio

    with contextlib.suppress(Exception):
        await asyncio.to_thread(warm_up)


def warm_up() -> int:
    """On a worker: start its forkserver with one trivial isolated child; the child's pid."""
    _allow_children()
    return run_isolated(os.getpid)


def _submit(client: Any, runs: Sequence[Mapping[str, Any]], timeout: float | str | None, memory_mb: int | None,
            on_start: Callable[[str], None] | None, on_progress: Callable[[ProgressEvent], None] | None,
            on_tick: Callable[[], None] | None) -> Iterator[RemoteOutcome]:
    _warm_up(client)
    # worker events and finished futures, both delivered on the client's event-loop thread
    inbox: queue.SimpleQueue[tuple[str, Any]] = queue.SimpleQueue()
    topic = f"vib-progress-{os.urandom(8).hex()}" if on_progress is not None else None
    if topic is not None:
        client.subscribe_topic(topic, lambda event: inbox.put(("event", event[1])))  # (timestamp, message)
    prepared: dict[str, _Prepared] = {}
    scattered: dict[str, Any] = {}  # sha256 -> the future of its blob (held until the study ends)
    in_flight: dict[str, tuple[Any, str]] = {}  # task key -> (future, run id); dropped once collected
    t0: dict[str, float] = {}
    cache: dict[Any, Any] = {}

    def ship(blobs: Mapping[str, bytes]) -> None:
        """Scatter the blobs no worker has yet, to every worker, before a run needs them."""
        new = {f"vib-blob-{k}": v for k, v in blobs.items() if k not in scattered}
        if new:
            scattered.update({k.removeprefix("vib-blob-"): f for k, f in _scatter(client, new).items()})

    def submit(run_id: str) -> None:
        p = prepared[run_id]
        needed = {sha: scattered[sha] for _rel, sha in p.job.layout}
        fut = client.submit(execute_job, p.job, needed, timeout, memory_mb, topic, pure=False,
                            key=f"vib-run-{run_id[:16]}-{os.urandom(4).hex()}")
        in_flight[fut.key] = (fut, run_id)
        fut.add_done_callback(lambda f: inbox.put(("done", f.key)))

    def outcome(run_id: str, reply: Any) -> RemoteOutcome:
        started = _time.perf_counter()
        status, summary, error = _collect(prepared[run_id], reply)
        timing = dict(reply.get("timing", {}))
        timing["prepare"] = prepared[run_id].seconds
        timing["collect"] = _time.perf_counter() - started
        return RemoteOutcome(run_id, status, summary, error, _time.perf_counter() - t0[run_id], timing)

    retried: set[str] = set()

    def finished(key: str) -> RemoteOutcome | None:
        """The outcome of a finished task; None when its run was submitted again."""
        if key not in in_flight:  # a second notice of the same task
            return None
        fut, run_id = in_flight.pop(key)
        try:
            return outcome(run_id, fut.result())
        except VibError as e:
            return RemoteOutcome(run_id, "failed", None, str(e), _time.perf_counter() - t0[run_id])
        except Exception as e:  # noqa: BLE001 - worker died (KilledWorker), task lost, or a bug
            if run_id not in retried:  # Dask gave the task up (its worker or inputs were lost): once more
                _log.warning("run %s lost on the Dask cluster (%s: %s); submitting it again",
                             run_id[:12], type(e).__name__, e)
                retried.add(run_id)
                try:
                    again = _scatter(client, {f"vib-blob-{k}": v for k, v in prepared[run_id].blobs.items()})
                except StudyError as e2:
                    e = e2
                else:
                    scattered.update({k.removeprefix("vib-blob-"): f for k, f in again.items()})
                    submit(run_id)
                    return None
            return RemoteOutcome(run_id, "failed", None, f"Dask worker failed: {type(e).__name__}: {e}",
                                 _time.perf_counter() - t0[run_id])

    def drain(block: bool) -> Iterator[RemoteOutcome]:
        """Hand on every event that arrived, in order; yield the outcomes of finished tasks."""
        with contextlib.suppress(queue.Empty):  # the end: the inbox has nothing more (yet)
            kind, item = inbox.get(timeout=_TICK) if block else inbox.get_nowait()
            while True:
                if kind == "event":
                    event = _event(item)
                    if event is not None and on_progress is not None:
                        on_progress(event)
                elif (done := finished(item)) is not None:
                    yield done
                kind, item = inbox.get_nowait()
        if on_tick is not None:
            on_tick()

    try:
        # each run is submitted as soon as it is prepared: the workers start while the
        # client prepares the rest; each distinct blob travels once, before the first run
        # that needs it (to every worker: a worker lost later takes no input with it)
        for spec in runs:
            run_id = spec["run_id"]
            try:
                started = _time.perf_counter()
                prepared[run_id] = replace(prepare_job(**spec, cache=cache), seconds=_time.perf_counter() - started)
            except VibError as e:
                yield RemoteOutcome(run_id, "failed", None, str(e), 0.0)
                continue
            ship(prepared[run_id].blobs)
            t0[run_id] = _time.perf_counter()
            submit(run_id)
            if on_start is not None:
                on_start(run_id)
            yield from drain(block=False)
        while in_flight:
            yield from drain(block=True)
    finally:
        if topic is not None:
            with contextlib.suppress(Exception):  # the client may be closing already
                client.unsubscribe_topic(topic)


# ---------------------------------------------------------------------------------------
# The worker side


_CACHE_LOCK = threading.Lock()


def _cache_dir() -> Path:
    """The worker's blob cache: below its local directory (a temp folder outside a worker)."""
    try:
        from distributed import get_worker

        base = Path(get_worker().local_directory)
    except (ImportError, ValueError):
        base = Path(tempfile.gettempdir())
    folder = base / "vib-blobs"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _materialise(job: Job, blobs: Mapping[str, bytes], root: Path) -> None:
    """Write each input below ``root`` with the job's layout, through the SHA-256 cache."""
    cache = _cache_dir()
    for rel, sha in job.layout:
        cached = cache / sha
        with _CACHE_LOCK:
            if not cached.is_file():
                data = blobs[sha]
                if _sha(data) != sha:
                    msg = f"input {rel} of run {job.run_id[:12]} arrived corrupted (SHA-256 mismatch)"
                    raise StudyError(msg)
                fd, tmp = tempfile.mkstemp(prefix=f".{sha[:16]}.", dir=cache)
                with os.fdopen(fd, "wb") as f:
                    f.write(data)
                Path(tmp).chmod(0o444)
                Path(tmp).replace(cached)
        target = root / rel
        if root.resolve() not in target.resolve().parents:
            msg = f"input {rel!r} of run {job.run_id[:12]} lies outside its folder"
            raise StudyError(msg)
        target.parent.mkdir(parents=True, exist_ok=True)
        try:
            os.link(cached, target)
        except OSError:
            shutil.copyfile(cached, target)


_DAEMON_LOCK = threading.Lock()


def _allow_children() -> None:
    """Let a daemonic Dask worker process start the isolated child of a run.

    :mod:`multiprocessing` forbids daemons children because a daemon's children could
    outlive it; :func:`~vib.isolation.run_isolated` starts its child as a daemon and always
    kills and joins it, so the rule's reason does not apply. The flag is private to
    :mod:`multiprocessing` (``_config["daemon"]``), checked only by ``Process.start``.
    """
    with _DAEMON_LOCK:
        current = multiprocessing.current_process()
        config = getattr(current, "_config", None)
        if isinstance(config, dict) and config.get("daemon"):
            config["daemon"] = False


def _run_in_child(job: Job, root: str, out: str) -> None:
    """The isolated child: simulate the materialised run and write its folder under ``out``."""
    # lazy: runs in the isolated child (which has them preloaded); vib.cluster stays free of numpy/pydantic
    from vib.manifest import load_architecture
    from vib.record import write_run
    from vib.simulation import run_summary, simulate

    base = Path(root)
    arch = load_architecture(base / job.manifest, substitutions={s: str(base / p) for s, p in job.substitutions})
    if job.parameters:
        arch = arch.with_parameters(dict(job.parameters))
    # every FMU as the client resolved it: reference FMUs were built there, none is built here
    fmus = dict(job.fmus)
    arch = replace(arch, fmu_paths={name: base / fmus[name] if name in fmus else p
                                    for name, p in arch.fmu_paths.items()})
    # lazy: runs in the isolated child (which has them preloaded); vib.cluster stays free of numpy/pydantic
    from vib.profile import load_profile

    source = str(base / job.profile) if job.profile else arch.profile
    profile = load_profile(source) if source is not None else None
    propose_grid_timeout(arch, profile)  # the limit of timeout="auto", from the grid, as locally
    result = simulate(arch, profile, **tracking())
    summary = run_summary(result)
    summary["run_id"] = job.run_id
    summary["label"] = job.label or arch.name
    summary["parameters"] = dict(job.parameters)
    summary["variant"] = dict(job.variant)
    write_run(result, Path(out), summary, force=True)


class _Reporter:
    """Forwards a running run's simulated time from its worker to the client (Dask events).

    The first event (``t`` None) says the run has started on this worker; then, every
    :data:`PROGRESS_INTERVAL` s, the tracker's time if it moved. Outside a Dask worker, or
    without a topic, it sends nothing. Sending never fails the run.
    """

    def __init__(self, topic: str | None, run_id: str, tracker: Any) -> None:
        self.topic = topic
        self.run_id = run_id
        self.tracker = tracker
        self.attempt = os.urandom(6).hex()
        self.stop = threading.Event()
        self.worker: Any = None
        self.thread: threading.Thread | None = None
        if topic is not None:
            with contextlib.suppress(ImportError, ValueError):  # ValueError: not on a worker
                from distributed import get_worker

                self.worker = get_worker()

    def send(self, t: float | None) -> None:
        if self.worker is None or self.topic is None:
            return
        message = {"run": self.run_id, "attempt": self.attempt, "name": str(self.worker.name), "t": t}
        try:
            self.worker.log_event(self.topic, message)
        except Exception as e:  # noqa: BLE001 - progress is a display: the run goes on without it
            _log.debug("cannot send progress of run %s: %s", self.run_id[:12], e)

    def __enter__(self) -> Self:
        if self.worker is not None:
            self.send(None)
            self.thread = threading.Thread(target=self._watch, name=f"vib-progress-{self.run_id[:8]}", daemon=True)
            self.thread.start()
        return self

    def _watch(self) -> None:
        last = math.nan
        while not self.stop.wait(PROGRESS_INTERVAL):
            t = float(self.tracker.time)
            if not math.isnan(t) and t != last:
                self.send(t)
                last = t

    def __exit__(self, *exc: object) -> None:
        self.stop.set()
        if self.thread is not None:
            self.thread.join()


class _Capture(logging.Handler):
    """Collects the log records of one thread (the run's, re-logged by the isolation)."""

    def __init__(self) -> None:
        super().__init__()
        self.thread = threading.get_ident()
        self.records: list[dict[str, Any]] = []

    def emit(self, record: logging.LogRecord) -> None:
        if threading.get_ident() != self.thread:  # another task's record
            return
        data = {k: v if v is None or isinstance(v, str | int | float | bool) else repr(v)
                for k, v in record.__dict__.items()}
        data["msg"] = record.getMessage()
        data["args"] = None
        data["exc_info"] = None
        self.records.append(data)


def execute_job(job: Job, blobs: Mapping[str, bytes], timeout: float | str | None,
                memory_limit_mb: int | None, topic: str | None = None) -> dict[str, Any]:
    """Run one job on a worker; never raises.

    Returns ``{"status": "ok", "files": {name: bytes}, "root": ..., "logs": [...], "timing": {...}}``
    or ``{"status": "failed", "error": message, ...}``. The private temp folder is removed.
    With a ``topic``, the run's start and simulated time are sent to the client as Dask
    events on it (:class:`ProgressEvent`).
    """
    capture = _Capture()
    logging.getLogger().addHandler(capture)
    temp = Path(tempfile.mkdtemp(prefix=f"vib-job-{job.run_id[:12]}-"))
    root = temp / "in"
    timing: dict[str, float] = {}
    reply: dict[str, Any] = {"root": str(root), "timing": timing}
    try:
        diff = _differences(dict(job.environment), environment())
        if diff:
            reply.update(status="failed", error=f"Dask worker environment differs from the client's: {', '.join(diff)}")
            return reply
        clock = _time.perf_counter()
        _materialise(job, blobs, root)
        timing["inputs"] = _time.perf_counter() - clock
        out = temp / "run"
        _allow_children()
        tracker = new_tracker()  # the child's simulated time, read by the reporter
        clock = _time.perf_counter()
        with _Reporter(topic, job.run_id, tracker):
            run_isolated(_run_in_child, job, str(root), str(out), timeout=timeout, memory_limit_mb=memory_limit_mb,
                         progress_tracker=tracker)
        timing["run"] = _time.perf_counter() - clock
        clock = _time.perf_counter()
        files = {p.name: p.read_bytes() for p in sorted(out.iterdir()) if p.is_file() and not p.name.startswith(".")}
        timing["results"] = _time.perf_counter() - clock
        reply.update(status="ok", files=files)
    except VibError as e:
        reply.update(status="failed", error=str(e))
    except Exception as e:  # noqa: BLE001 - a bug: keep the traceback in the error
        reply.update(status="failed", error=f"internal error on the Dask worker: {type(e).__name__}: {e}\n"
                     f"{traceback.format_exc()}")
    finally:
        logging.getLogger().removeHandler(capture)
        reply["logs"] = capture.records
        with contextlib.suppress(OSError):
            shutil.rmtree(temp)
    return reply
