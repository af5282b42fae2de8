"""Stage 7: many runs -> a comparison table.

A study is the matrix architectures x profiles x parameter sets, or every feasible
combination of a design space (variants per system slot, with constraints: the seed's "all
sensible combinations of feasible system architectures"). Each run is executed in its own
child process (FMUs are native code: a crashing FMU must not take the study down), on a
local pool of supervising threads (one child per worker at a time), or on a Dask distributed
cluster given its scheduler address (Dask is imported only then).

Results are content-addressed: a run's id hashes the manifest after includes and parameter
overrides, the SHA-256 of every FMU, the profile's hash, the grid and the vib version. A run
folder whose ``summary.json`` carries that id is complete and skipped on a rerun, so an
interrupted study resumes where it stopped. Every summary carries the provenance.

Output folder::

    DIR/comparison.csv    one row per run (architecture, profile, parameters, variant slots,
                          status, energy/average/peak per domain and total, peak per probe,
                          fuel delta kg and %)
    DIR/comparison.md     the same as a Markdown table, ranked by fuel delta then peak power
    DIR/study.json        the plan and each run's status (for ``vib report``)
    DIR/runs/<run>/       timeseries.parquet, summary.json (or error.json for a failed run)
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import logging
import math
import multiprocessing
import os
import sys
import threading
import time as _time
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from vib import __version__
from vib.cluster import run_remote
from vib.contract import RunSummary
from vib.errors import ManifestError, Problem, StudyError, VibError
from vib.fileio import atomic_write_bytes
from vib.fuel import comparison_columns
from vib.isolation import new_tracker, propose_grid_timeout, run_isolated, tracking
from vib.manifest import load_architecture, pydantic_problems, read_yaml
from vib.profile import load_profile
from vib.record import (
    check_writable_folder,
    read_run_error,
    read_study_state,
    read_summary,
    write_run,
    write_run_error,
    write_study_state,
)
from vib.simulation import load_components, run_summary, simulate

__all__ = [
    "DesignSpace",
    "PlannedRun",
    "RunSpec",
    "StudyResult",
    "comparison_units",
    "load_space",
    "load_study",
    "plan_study",
    "read_study",
    "run_study",
    "study_bases",
]

if TYPE_CHECKING:
    import pandas as pd

_log = logging.getLogger(__name__)

Scalar = float | int | bool | str


# ---------------------------------------------------------------------------------------
# What to run


@dataclass(frozen=True, slots=True)
class RunSpec:
    """Everything a worker needs to run one simulation: paths and plain values only."""

    manifest: str
    profile: str | None = None
    parameters: tuple[tuple[str, Scalar], ...] = ()
    substitutions: tuple[tuple[str, str], ...] = ()
    label: str = ""
    variant: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True, slots=True)
class PlannedRun:
    """A run with its content address and folder."""

    spec: RunSpec
    run_id: str
    folder: str
    architecture: str
    profile: str


@dataclass
class RunOutcome:
    """What came back from one run."""

    run: PlannedRun
    status: str  # "ok" | "skipped" (already done) | "failed"
    summary: dict[str, Any] | None = None  # summary.json's content (vib.contract.RunSummary)
    error: str | None = None
    seconds: float = 0.0

    @property
    def contents(self) -> RunSummary | None:
        """``summary`` as the typed :class:`vib.contract.RunSummary` (``None`` without one).

        Raises
        ------
        ValueError
            A summary that does not match the contract, naming the field.
        """
        if not self.summary:
            return None
        return RunSummary.model_validate_json(json.dumps(self.summary))


@dataclass
class StudyResult:
    """All outcomes of a study, in plan order."""

    out_dir: Path
    outcomes: list[RunOutcome] = field(default_factory=list)

    @property
    def failed(self) -> list[RunOutcome]:
        return [o for o in self.outcomes if o.status == "failed"]


# ---------------------------------------------------------------------------------------
# Design spaces


class _Constraint(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)
    when: dict[str, str | list[str]] | None = Field(None, alias="if")
    then: dict[str, str | list[str]] | None = None
    forbid: dict[str, str | list[str]] | None = None
    reason: str = ""


class _SpaceFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str
    description: str = ""
    template: str = Field(description="manifest whose systems use '{slot}' as file")
    slots: dict[str, dict[str, str]] = Field(description="slot -> {variant: system file}")
    constraints: list[_Constraint] = Field(default_factory=list)


@dataclass(frozen=True, slots=True)
class DesignSpace:
    """Variants per system slot, the template that composes them, and constraints."""

    path: Path
    name: str
    template: Path
    slots: Mapping[str, Mapping[str, Path]]
    constraints: tuple[_Constraint, ...]

    def combinations(self) -> Iterator[tuple[dict[str, str], str | None]]:
        """Every combination, with the reason it is infeasible (None when feasible)."""
        names = list(self.slots)
        for values in itertools.product(*(list(self.slots[s]) for s in names)):
            choice = dict(zip(names, values, strict=True))
            yield choice, self.infeasible(choice)

    def feasible(self) -> list[dict[str, str]]:
        """The feasible combinations."""
        return [c for c, why in self.combinations() if why is None]

    def infeasible(self, choice: Mapping[str, str]) -> str | None:
        """Why a combination violates a constraint, or None."""

        def match(cond: Mapping[str, str | list[str]]) -> bool:
            return all(choice.get(k) in ([v] if isinstance(v, str) else v) for k, v in cond.items())

        for c in self.constraints:
            if c.forbid is not None and match(c.forbid):
                return c.reason or f"forbidden: {_fmt_choice(c.forbid)}"
            if c.when is not None and c.then is not None and match(c.when) and not match(c.then):
                return c.reason or f"{_fmt_choice(c.when)} requires {_fmt_choice(c.then)}"
        return None


def _fmt_choice(cond: Mapping[str, Any]) -> str:
    return ", ".join(f"{k}={'|'.join(v) if isinstance(v, list) else v}" for k, v in cond.items())


def load_space(path: str | Path) -> DesignSpace:
    """Read a design-space file.

    Raises
    ------
    ManifestError
        With file:line for schema problems, unknown slots/variants in constraints, missing
        variant files or template.
    """
    path = Path(path)
    data, lines = read_yaml(path)
    try:
        model = _SpaceFile.model_validate(data)
    except ValidationError as e:
        raise ManifestError(pydantic_problems(e, path, lines)) from None
    problems = []
    base = path.parent
    template = (base / model.template).resolve()
    if not template.is_file():
        problems.append(Problem(f"template not found: {template}", str(path), lines.get(("template",)), "template"))
    slots: dict[str, dict[str, Path]] = {}
    for slot, variants in model.slots.items():
        if not variants:
            problems.append(Problem("slot has no variants", str(path), lines.get(("slots", slot)), f"slots.{slot}"))
        slots[slot] = {}
        for variant, file in variants.items():
            p = (base / file).resolve()
            if not p.is_file():
                problems.append(Problem(f"system file not found: {p}", str(path), lines.get(("slots", slot, variant)), f"slots.{slot}.{variant}"))
            slots[slot][variant] = p
    for i, c in enumerate(model.constraints):
        for part in ("when", "then", "forbid"):
            cond = getattr(c, part)
            for k, v in (cond or {}).items():
                key = "if" if part == "when" else part
                loc = f"constraints[{i}].{key}.{k}"
                line = lines.get(("constraints", i, key, k), lines.get(("constraints", i)))
                if k not in slots:
                    problems.append(Problem(f"unknown slot '{k}' (slots: {', '.join(slots)})", str(path), line, loc))
                    continue
                for value in [v] if isinstance(v, str) else v:
                    if value not in slots[k]:
                        problems.append(Problem(f"unknown variant '{value}' of slot '{k}' (variants: {', '.join(slots[k])})", str(path), line, loc))
        if (c.when is None) != (c.then is None) or (c.forbid is None) == (c.when is None):
            problems.append(Problem("a constraint has either 'forbid:' or both 'if:' and 'then:'", str(path), lines.get(("constraints", i)), f"constraints[{i}]"))
    if problems:
        raise ManifestError(problems)
    return DesignSpace(path, model.name, template, slots, tuple(model.constraints))


# ---------------------------------------------------------------------------------------
# Planning


def parse_sets(items: Sequence[str]) -> list[tuple[tuple[str, Scalar], ...]]:
    """``--set comp.param=v1,v2`` (repeatable) -> the cartesian product of parameter sets."""
    axes: list[list[tuple[str, Scalar]]] = []
    for item in items:
        key, sep, values = item.partition("=")
        if not sep or "." not in key or not values:
            msg = f"--set {item!r}: expected component.parameter=value[,value...]"
            raise StudyError(msg)
        axes.append([(key.strip(), _scalar(v.strip())) for v in values.split(",")])
    return [tuple(combo) for combo in itertools.product(*axes)] if axes else [()]


#: The most runs :func:`plan_study` plans unless told otherwise (``max_runs``, ``--max-runs``):
#: a typo in a sweep (``--set a=1,...`` x ``--set b=...``) should fail in a second, not plan
#: for hours.
MAX_RUNS = 10_000


def sweep_size(items: Sequence[str]) -> int:
    """How many parameter sets ``--set`` items give (the product of their value counts)."""
    n = 1
    for item in items:
        _key, _sep, values = item.partition("=")
        n *= max(1, len(values.split(",")))
    return n


def _scalar(text: str) -> Scalar:
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def check_sets(arch: Any, infos: Mapping[str, Any], parameters: Sequence[tuple[str, Scalar]]) -> None:
    """Check ``--set component.parameter=value`` overrides against the FMUs.

    Raises
    ------
    StudyError
        One line per bad override: an unknown component or parameter (with "did you
        mean"), a variable that is not a settable parameter, a value of the wrong type or
        outside the variable's declared range.
    """
    import difflib

    def close(name: str, choices: Sequence[str]) -> str:
        near = difflib.get_close_matches(name, list(choices), n=3, cutoff=0.6)
        return f" (did you mean {', '.join(repr(c) for c in near)}?)" if near else ""

    problems = []
    for key, value in parameters:
        comp, _, name = key.partition(".")
        where = f"--set {key}={value}"
        if comp not in arch.components:
            problems.append(f"{where}: {arch.name} has no component '{comp}'" + close(comp, list(arch.components)))
            continue
        decl, info = arch.components[comp], infos[comp]
        fmu_name = decl.map.get(name, name)
        var = info.variables.get(fmu_name)
        params = sorted(n for n, v in info.variables.items() if v.causality == "parameter")
        if var is None:
            problems.append(f"{where}: {comp} ({info.path.name}) has no parameter '{fmu_name}'" + close(fmu_name, params))
        elif var.causality != "parameter" or var.variability == "constant":
            kind = "a constant" if var.variability == "constant" else f"not a parameter (causality '{var.causality}')"
            problems.append(f"{where}: '{fmu_name}' of {comp} ({info.path.name}) is {kind} and cannot be set")
        else:
            expected = {"real": (float, int), "integer": (int,), "boolean": (bool,), "string": (str,)}.get(var.type)
            if expected is None or (isinstance(value, bool) and var.type != "boolean") or not isinstance(value, expected):
                problems.append(f"{where}: expected a {var.type} value for '{fmu_name}' ({var.fmi_type})")
            elif var.type in ("real", "integer") and not math.isfinite(float(value)):
                problems.append(f"{where}: the value must be finite")
            elif var.type in ("real", "integer") and (
                (var.min is not None and float(value) < var.min) or (var.max is not None and float(value) > var.max)
            ):
                problems.append(f"{where}: outside the range [{var.min}, {var.max}] of '{fmu_name}'")
    if problems:
        raise StudyError("\n".join(problems))


def _run_id(spec: RunSpec, cache: dict[Any, Any] | None = None) -> tuple[str, str, str]:
    """Content address of a run, plus the architecture and profile names.

    ``cache`` (one per plan) keeps each manifest's architecture and FMU information and each
    profile's hash, so that a sweep of N parameter sets reads them once, not N times.
    """
    # lazy: looked up at each call, so tests/test_startup.py can count the profile loads
    from vib.profile import load_profile

    cache = {} if cache is None else cache

    def cached(key: Any, make: Callable[[], Any]) -> Any:
        if key not in cache:
            try:
                cache[key] = (True, make())
            except VibError as e:
                cache[key] = (False, e)
        ok, value = cache[key]
        if not ok:
            raise value
        return value

    def base() -> tuple[Any, Any]:
        arch = load_architecture(spec.manifest, substitutions=dict(spec.substitutions))
        # builds missing reference FMUs once, here, not in N workers; each FMU checked once a plan
        return arch, load_components(arch, checked=cache.setdefault("fmus", {}))

    arch, infos = cached(("arch", spec.manifest, spec.substitutions), base)
    if spec.parameters:
        check_sets(arch, infos, spec.parameters)  # before any run starts, blamed on --set
        arch = arch.with_parameters(dict(spec.parameters))
    profile_path = spec.profile or (str(arch.profile) if arch.profile else None)

    def profile_id() -> tuple[str, str]:
        # checked in full, fitted never: a plan needs the hash and the name, the runs fit
        return _profile_identity(str(profile_path), lambda p: load_profile(p, lazy=True))

    prof_sha, prof_name = cached(("profile", profile_path), profile_id) if profile_path else (None, "-")
    key = {
        "manifest": arch.digest(),
        "fmus": {n: i.sha256 for n, i in sorted(infos.items())},
        "profile": prof_sha,
        "vib": __version__,
    }
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()
    return digest, spec.label or arch.name, prof_name


def _plan_cache() -> Path | None:
    """Where planning keeps profile identities: ``$VIB_PLAN_CACHE`` (``off``: nowhere), else
    ``$XDG_CACHE_HOME/vib/plans``, else ``~/.cache/vib/plans``."""
    explicit = os.environ.get("VIB_PLAN_CACHE")
    if explicit is not None:
        return None if explicit.strip().lower() in ("", "off", "0", "no", "false") else Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME")
    return (Path(base) if base else Path.home() / ".cache") / "vib" / "plans"


def _profile_identity(path: str, load: Callable[[str], Any]) -> tuple[str, str]:
    """A profile's SHA-256 and name for the run ids: from ``load`` (which validates it), or
    from the user cache when the files that load read are byte for byte the same.

    ``Profile.sha256`` is the SHA-256 of the data file's bytes followed by the sidecar's, so
    the cached entry is checked by recomputing exactly that from the files (content, not
    modification times), and the folders they were found in must list the same files (a new
    file next to a stem could change which ones are read). Planning a study of a 5 MB
    profile then costs reading and hashing it instead of importing scipy and fitting splines;
    the runs load the profile themselves.
    """
    folder = _plan_cache()
    if folder is None:
        prof = load(path)
        return prof.sha256, prof.name
    argument = str(Path(path).resolve())
    key = hashlib.sha256(f"{__version__}\0{argument}".encode()).hexdigest()[:32]
    entry_path = folder / f"profile-{key}.json"

    def digest(files: Sequence[str]) -> str:
        h = hashlib.sha256()
        for f in files:
            with Path(f).open("rb") as stream:
                for block in iter(lambda: stream.read(1 << 20), b""):
                    h.update(block)
        return h.hexdigest()

    def listing(folders: Sequence[str]) -> list[int]:
        return [os.stat(d).st_mtime_ns for d in folders]  # noqa: PTH116 - many small stats

    try:
        entry = json.loads(entry_path.read_text(encoding="utf-8"))
        if (entry["vib"] == __version__ and entry["argument"] == argument
                and listing(entry["folders"]) == entry["listing"] and digest(entry["files"]) == entry["sha256"]):
            return str(entry["sha256"]), str(entry["name"])
    except (OSError, ValueError, KeyError, TypeError):
        pass  # no entry, or a stale or unreadable one: load
    prof = load(path)
    files = [str(prof.path.resolve())] + ([str(prof.sidecar.resolve())] if prof.sidecar is not None else [])
    folders = sorted({str(Path(f).parent) for f in files} | {str(Path(argument).parent)})
    entry = {"vib": __version__, "argument": argument, "files": files, "folders": folders,
             "listing": listing(folders), "sha256": prof.sha256, "name": prof.name}
    if digest(files) == prof.sha256:  # only what a later check can confirm is kept
        with contextlib.suppress(OSError):
            entry_path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_bytes(entry_path, json.dumps(entry, indent=1).encode())
    return prof.sha256, prof.name


#: One architecture of a study: (manifest, template substitutions, label, slot variant).
Base = tuple[str, tuple[tuple[str, str], ...], str, tuple[tuple[str, str], ...]]


def study_bases(manifests: Sequence[str | Path], space: str | Path | None) -> list[Base]:
    """The architectures of a study: each manifest, then each feasible combination of ``space``.

    Raises
    ------
    StudyError
        A space with no feasible combination, or neither manifests nor a space.
    """
    bases: list[Base] = [(str(Path(m)), (), "", ()) for m in manifests]
    if space is not None:
        ds = load_space(space)
        feasible = ds.feasible()
        if not feasible:
            msg = f"{ds.path}: no feasible combination of {', '.join(ds.slots)}"
            raise StudyError(msg)
        for choice in feasible:
            subs = tuple((slot, str(ds.slots[slot][v])) for slot, v in choice.items())
            label = " ".join(f"{s}={v}" for s, v in choice.items())
            bases.append((str(ds.template), subs, label, tuple(choice.items())))
    if not bases:
        msg = "nothing to compare: give manifests or --space"
        raise StudyError(msg)
    return bases


def plan_study(
    manifests: Sequence[str | Path],
    out_dir: str | Path,
    *,
    profiles: Sequence[str | Path] = (),
    sets: Sequence[str] = (),
    space: str | Path | None = None,
    max_runs: int = MAX_RUNS,
) -> list[PlannedRun]:
    """The runs of a study: (manifests or design-space combinations) x profiles x sets.

    Raises
    ------
    StudyError
        Nothing to compare; more than ``max_runs`` runs (counted before anything is
        loaded); any run that cannot be planned (one line each: a bad manifest, a
        ``--set`` the FMUs refuse, ...).
    """
    out = Path(out_dir)
    bases = study_bases(manifests, space)
    profile_list: list[str | None] = [str(p) for p in profiles] or [None]
    total = len(bases) * len(profile_list) * sweep_size(sets)
    if total > max_runs:
        msg = (
            f"the study would have {total} runs ({len(bases)} architecture(s) x {len(profile_list)} "
            f"profile(s) x {sweep_size(sets)} parameter set(s)), more than the limit of {max_runs}; "
            "narrow the sweep, or raise the limit with --max-runs"
        )
        raise StudyError(msg)
    plan: list[PlannedRun] = []
    seen: set[str] = set()
    problems: list[str] = []
    cache: dict[Any, Any] = {}
    for (manifest, subs, label, variant), prof, params in itertools.product(bases, profile_list, parse_sets(sets)):
        spec = RunSpec(manifest, prof, params, subs, label, variant)
        try:
            run_id, arch_name, prof_name = _run_id(spec, cache)
        except VibError as e:
            problem = f"{label or manifest}: " + str(e).replace("\n", "\n    ")
            if problem not in problems:  # the same bad --set in every combination: once
                problems.append(problem)
            continue
        if run_id in seen:
            continue
        seen.add(run_id)
        slug = _slug(f"{arch_name}-{prof_name}")[:60]
        folder = out / "runs" / f"{slug}-{run_id[:12]}"
        plan.append(PlannedRun(spec, run_id, str(folder), arch_name, prof_name))
    if problems:
        raise StudyError("cannot plan the study:\n  " + "\n  ".join(problems))
    return plan


def plan_runs(specs: Sequence[RunSpec], out_dir: str | Path, cache: dict[Any, Any] | None = None) -> list[PlannedRun]:
    """Plan given run specifications (one :class:`PlannedRun` each, in order, duplicates kept).

    :func:`plan_study` plans a cartesian product; an optimiser (:mod:`vib.optimize`) proposes
    arbitrary points and plans them here, with the same content addresses and run folders.
    ``cache`` (kept by the caller across calls) holds each manifest's architecture and FMU
    information, so that later batches load nothing.

    Raises
    ------
    VibError
        The first spec that cannot be planned (a bad manifest, a parameter the FMUs refuse).
    """
    out = Path(out_dir)
    cache = {} if cache is None else cache
    plan = []
    for spec in specs:
        run_id, arch_name, prof_name = _run_id(spec, cache)
        folder = out / "runs" / f"{_slug(f'{arch_name}-{prof_name}')[:60]}-{run_id[:12]}"
        plan.append(PlannedRun(spec, run_id, str(folder), arch_name, prof_name))
    return plan


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text).strip("_")


# ---------------------------------------------------------------------------------------
# Executing one run (in a worker / child process)


def execute_run(spec: RunSpec, folder: str, run_id: str) -> dict[str, Any]:
    """Simulate one run and write its folder; return its summary (runs in a child)."""
    arch = load_architecture(spec.manifest, substitutions=dict(spec.substitutions))
    if spec.parameters:
        arch = arch.with_parameters(dict(spec.parameters))
    source = spec.profile or arch.profile
    profile = load_profile(source) if source is not None else None
    propose_grid_timeout(arch, profile)  # the limit of timeout="auto", from the grid
    # in an isolated child the tracker names the FMU and time of a crash
    result = simulate(arch, profile, **tracking())
    summary = run_summary(result)
    summary["run_id"] = run_id
    summary["label"] = spec.label or arch.name
    summary["parameters"] = dict(spec.parameters)
    summary["variant"] = dict(spec.variant)
    write_run(result, Path(folder), summary, force=True)
    return summary


def _guarded(spec: RunSpec, folder: str, run_id: str, timeout: float | str | None, memory_mb: int | None,
             tracker: Any = None, cancel: threading.Event | None = None) -> dict[str, Any]:
    """Run in a child process when possible (Dask workers may be daemonic: run in place)."""
    if multiprocessing.current_process().daemon:
        return execute_run(spec, folder, run_id)
    return run_isolated(
        execute_run, spec, folder, run_id, timeout=timeout, memory_limit_mb=memory_mb,
        progress_tracker=tracker, cancel=cancel,
    )


def _attempt(spec: RunSpec, folder: str, run_id: str, timeout: float | str | None, memory_mb: int | None,
             tracker: Any = None, cancel: threading.Event | None = None) -> tuple[str, dict[str, Any] | None, str | None]:
    """Never raises a run's failure: ('ok', summary, None) or ('failed', None, message).

    ``KeyboardInterrupt`` (``cancel`` set: the study is being interrupted) passes through.
    """
    try:
        return "ok", _guarded(spec, folder, run_id, timeout, memory_mb, tracker, cancel), None
    except VibError as e:
        return "failed", None, str(e)
    except Exception as e:  # noqa: BLE001 - a bug: keep the traceback in the log and the error file
        _log.error("run %s failed with an internal error:\n%s", run_id[:12], traceback.format_exc())
        return "failed", None, f"internal error: {type(e).__name__}: {e}"


def _complete(run: PlannedRun) -> dict[str, Any] | None:
    """The summary of a run folder that holds this run's result, else ``None`` (run it)."""
    folder = Path(run.folder)
    if not (folder / "summary.json").is_file() or not (folder / "timeseries.parquet").is_file():
        return None
    try:
        summary = read_summary(folder / "summary.json")
    except VibError as e:  # truncated, of another schema, ...: run it again
        _log.info("%s: run again: %s", run.folder, e)
        return None
    return summary.as_json() if summary.run_id == run.run_id else None


# ---------------------------------------------------------------------------------------
# The study


class _Progress:
    """A progress bar on a terminal, log lines otherwise, nothing when quiet.

    The line counts runs done, running and failed, and shows the simulated time of up to
    three running runs: a local run's from its child's shared tracker, a Dask run's as its
    worker last reported it (:meth:`reported`; a Dask run counts as running from the
    moment a worker starts it, not from its submission).
    """

    def __init__(self, total: int, quiet: bool) -> None:
        self.total = total
        self.done = 0
        self.failed = 0
        self.quiet = quiet
        self.tty = sys.stderr.isatty()
        self.t0 = _time.perf_counter()
        self.running: dict[str, tuple[str, Any]] = {}  # run id -> (label, anything with .time)
        self.finished: set[str] = set()

    def start(self, run: PlannedRun, tracker: Any) -> None:
        self.running[run.run_id] = (f"{run.architecture} x {run.profile}", tracker)

    def reported(self, run: PlannedRun, event: Any) -> None:
        """A Dask worker's report (:class:`vib.cluster.ProgressEvent`) on a run.

        ``time`` NaN: an attempt started (also a retry on another worker, which replaces the
        lost one); else the attempt's simulated time. Late reports of a finished run or of
        a replaced attempt are ignored.
        """
        if run.run_id in self.finished:
            return
        current = self.running.get(run.run_id)
        if current is not None and not math.isnan(event.time) and getattr(current[1], "attempt", None) != event.attempt:
            return  # an older attempt's report, arriving after its retry started
        if current is None and not self.quiet and not self.tty and math.isnan(event.time):
            _log.debug("run %s started on Dask worker %s", run.run_id[:12], event.worker)
        self.start(run, event)  # the event reads like a tracker: .time

    def snapshot(self) -> dict[str, Any]:
        """Runs done, running, failed, and each running run's simulated time [s] (NaN: starting)."""
        return {"done": self.done, "running": len(self.running), "failed": self.failed,
                "times": {run_id: float(getattr(t, "time", math.nan)) for run_id, (_l, t) in self.running.items()}}

    def refresh(self) -> None:
        """Redraw the bar with each running run's simulated time (terminal only)."""
        if self.quiet or not self.tty:
            return
        width = 30
        filled = int(width * self.done / max(self.total, 1))
        bar = "#" * filled + "." * (width - filled)
        now = []
        for label, tracker in list(self.running.values())[:3]:
            t = getattr(tracker, "time", math.nan)
            now.append(f"{label[:28]} starting" if math.isnan(t) else f"{label[:28]} t={t:.0f} s")
        sys.stderr.write(f"\r[{bar}] {self.done}/{self.total} runs ({self.failed} failed), {len(self.running)} "
                         f"running, {_time.perf_counter() - self.t0:.0f} s | {'; '.join(now)[:80]:<80}")
        sys.stderr.flush()

    def interrupted(self) -> None:
        """End the bar's line when the study stops early."""
        if not self.quiet and self.tty:
            sys.stderr.write("\n")
            sys.stderr.flush()

    def update(self, outcome: RunOutcome) -> None:
        self.done += 1
        self.failed += outcome.status == "failed"
        self.running.pop(outcome.run.run_id, None)
        self.finished.add(outcome.run.run_id)
        if self.quiet:
            return
        what = f"{outcome.run.architecture} x {outcome.run.profile}"
        if self.tty:
            self.refresh()
            if self.done == self.total:
                sys.stderr.write("\n")
                sys.stderr.flush()
        else:
            _log.info("run %d/%d %s: %s%s", self.done, self.total, outcome.status, what,
                      f" ({outcome.seconds:.1f} s)" if outcome.status == "ok" else
                      (f": {outcome.error}" if outcome.error else ""))


def run_study(
    plan: Sequence[PlannedRun],
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    timeout: float | str | None = "auto",
    memory_limit_mb: int | None = None,
    quiet: bool = False,
    on_outcome: Callable[[RunOutcome], None] | None = None,
) -> StudyResult:
    """Execute a planned study and write the comparison.

    One study at a time writes into a folder: the study holds an exclusive lock on
    ``DIR/.vib-study.lock`` (``fcntl.flock``, released when it ends, also when it is
    killed); a second study on the same folder fails at once with a
    :class:`~vib.errors.StudyError` naming the holder's pid and host, instead of running the
    same runs again and overwriting ``comparison.csv`` and ``study.json``.

    On ``KeyboardInterrupt`` (or any exception in the caller's thread) the running children
    are killed, queued runs are dropped and the exception propagates; finished runs keep
    their folders and are skipped when the study is started again.

    Parameters
    ----------
    workers
        Local runs at a time (default: one per core).
    scheduler
        Address of a Dask distributed scheduler (``tcp://host:port``) or its scheduler file
        (``scheduler.json``); needs the ``dask`` extra. Workers need no shared file system:
        inputs travel as blobs, run folders are written here (:mod:`vib.cluster`).
    force
        Rerun runs that are already complete.
    timeout, memory_limit_mb
        Per-run wall-clock and memory limits (local runs in a child process); the timeout
        counts from a run's first communication point, ``"auto"`` derives it from the
        run's grid (:func:`vib.isolation.auto_timeout`), ``None`` sets no limit.

    Raises
    ------
    StudyError
        The folder is locked by another study.
    VibError
        The folder cannot be created or written (checked before any run).
    """
    out = Path(out_dir)
    check_writable_folder(out, "study folder")
    out.mkdir(parents=True, exist_ok=True)
    with study_lock(out):
        return _run_locked(plan, out, workers, scheduler, force, timeout, memory_limit_mb, quiet, on_outcome)


#: The lock file of a study folder (see :func:`run_study`).
LOCK_NAME = ".vib-study.lock"


@contextmanager
def study_lock(out: Path) -> Iterator[None]:
    """Hold the exclusive lock of a study folder, or raise :class:`StudyError` naming its holder."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not a POSIX system: no locking
        yield
        return
    import socket

    path = Path(out) / LOCK_NAME
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as e:
        msg = f"{path}: cannot open the study lock: {e.strerror or e}"
        raise StudyError(msg) from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 256, 0).decode(errors="replace").strip() or "unknown pid"
            msg = (
                f"{out}: another study is writing to this folder ({holder}; lock file {path}); "
                "wait for it to finish, or choose another --out"
            )
            raise StudyError(msg) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid {os.getpid()} on host {socket.gethostname()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock


def _run_locked(
    plan: Sequence[PlannedRun], out: Path, workers: int | None, scheduler: str | None, force: bool,
    timeout: float | str | None, memory_limit_mb: int | None, quiet: bool,
    on_outcome: Callable[[RunOutcome], None] | None,
) -> StudyResult:
    result = StudyResult(out)
    outcomes: dict[str, RunOutcome] = {}
    todo: list[PlannedRun] = []
    progress = _Progress(len(plan), quiet)
    for run in plan:
        done = None if force else _complete(run)
        if done is not None:
            outcomes[run.run_id] = RunOutcome(run, "skipped", done)
            progress.update(outcomes[run.run_id])
        else:
            todo.append(run)

    def finish(run: PlannedRun, status: str, summary: dict[str, Any] | None, error: str | None, seconds: float) -> None:
        outcome = RunOutcome(run, status, summary, error, seconds)
        outcomes[run.run_id] = outcome
        folder = Path(run.folder)
        if status == "failed":
            write_run_error(folder, run.run_id, error)
        else:
            (folder / "error.json").unlink(missing_ok=True)
        progress.update(outcome)
        if on_outcome is not None:
            on_outcome(outcome)
        _write_state(out, plan, outcomes)

    if todo and scheduler:
        _run_dask(todo, scheduler, timeout, memory_limit_mb, finish, progress)
    elif todo:
        n = workers or os.cpu_count() or 1
        cancel = threading.Event()
        pool = ThreadPoolExecutor(max_workers=n, thread_name_prefix="vib-run")
        pending: dict[Future[tuple[str, dict[str, Any] | None, str | None]], tuple[PlannedRun, float]] = {}

        def attempt(run: PlannedRun, tracker: Any) -> tuple[str, dict[str, Any] | None, str | None]:
            progress.start(run, tracker)
            return _attempt(run.spec, run.folder, run.run_id, timeout, memory_limit_mb, tracker, cancel)

        try:
            for run in todo:
                fut = pool.submit(attempt, run, new_tracker())
                pending[fut] = (run, _time.perf_counter())
            while pending:
                ready, _ = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                progress.refresh()
                for fut in ready:
                    run, t0 = pending.pop(fut)
                    status, summary, error = fut.result()
                    finish(run, status, summary, error, _time.perf_counter() - t0)
        except BaseException:  # Ctrl-C, SIGTERM: kill the running children, drop the queue
            cancel.set()
            pool.shutdown(wait=True, cancel_futures=True)
            progress.interrupted()
            raise
        pool.shutdown(wait=True)
    result.outcomes = [outcomes[r.run_id] for r in plan]
    write_comparison(result)
    return result


def _run_dask(todo: Sequence[PlannedRun], scheduler: str, timeout: float | str | None, memory_mb: int | None,
              finish: Callable[..., None], progress: _Progress | None = None) -> None:
    runs = {run.run_id: run for run in todo}
    specs = [{"run_id": r.run_id, "folder": r.folder, "manifest": r.spec.manifest, "profile": r.spec.profile,
              "parameters": r.spec.parameters, "substitutions": r.spec.substitutions, "label": r.spec.label,
              "variant": r.spec.variant} for r in todo]

    def reported(event: Any) -> None:
        if progress is not None and event.run_id in runs:
            progress.reported(runs[event.run_id], event)

    outcomes = run_remote(scheduler, specs, timeout=timeout, memory_limit_mb=memory_mb, on_progress=reported,
                          on_tick=progress.refresh if progress is not None else None)
    try:
        with contextlib.closing(outcomes):  # an interrupt closes the client (and a cluster vib built) at once
            for o in outcomes:
                finish(runs[o.run_id], o.status, o.summary, o.error, o.seconds)
    except BaseException:
        if progress is not None:
            progress.interrupted()
        raise


def _write_state(out: Path, plan: Sequence[PlannedRun], outcomes: Mapping[str, RunOutcome]) -> None:
    write_study_state(out, {
        "vib_version": __version__,
        "runs": [
            {
                "run_id": r.run_id,
                "folder": os.path.relpath(r.folder, out),
                "architecture": r.architecture,
                "profile": r.profile,
                "spec": asdict(r.spec),
                "status": outcomes[r.run_id].status if r.run_id in outcomes else "pending",
                "error": outcomes[r.run_id].error if r.run_id in outcomes else None,
            }
            for r in plan
        ],
    })


def load_study(study_dir: str | Path) -> StudyResult:
    """A study folder read back: its plan and each run's outcome, from ``study.json``.

    The summary of a run that ended ``ok``/``skipped`` is read from its folder; a failed
    run's message is the one ``study.json`` recorded (its ``error.json`` when that has none).

    Raises
    ------
    VibError
        ``study.json`` missing, unreadable or not matching the contract, or a run folder
        whose ``summary.json`` is unreadable (naming the file and the field).
    """
    out = Path(study_dir)
    state = read_study_state(out)
    outcomes = []
    for entry in state.runs:
        sp = entry.spec
        spec = RunSpec(sp.manifest, sp.profile, sp.parameters, sp.substitutions, sp.label, sp.variant)
        folder = out / entry.folder
        run = PlannedRun(spec, entry.run_id, str(folder), entry.architecture, entry.profile)
        summary = read_summary(folder / "summary.json").as_json() if entry.status in ("ok", "skipped") else None
        error = entry.error
        if entry.status == "failed" and not error:
            recorded = read_run_error(folder)
            error = recorded.error if recorded is not None else None
        outcomes.append(RunOutcome(run, entry.status, summary, error))
    return StudyResult(out, outcomes)


def read_study(study_dir: str | Path) -> pd.DataFrame:
    """The comparison of a study folder as a DataFrame, one row per run in plan order.

    The columns and values are those of ``comparison.csv`` (:func:`comparison_rows`: SI
    values, each column's unit in its name's suffix: ``total_peak_W``, ``fuel_delta_kg``,
    ``peak:<probe>_W``, ...), read from ``study.json`` and the run folders' ``summary.json``.
    ``df.attrs["units"]`` maps every numeric column to its unit (``"J"``, ``"W"``, ``"kg"``,
    ``"kW"``, ``"kg/h"``, ``"kg/kg"``, ``"%"``, ``"s"``).

    Raises
    ------
    VibError
        As :func:`load_study`.
    """
    import pandas as pd  # pandas only when a table is asked for

    rows = comparison_rows(load_study(study_dir))
    df = pd.DataFrame(rows)
    df.attrs["units"] = comparison_units(df.columns)
    return df


#: Unit of a comparison column by the suffix of its name, longest suffix first.
_UNIT_SUFFIXES = (
    ("_kg_per_kg", "kg/kg"), ("_kg_per_h", "kg/h"), ("_percent", "%"), ("_kW", "kW"),
    ("_kg", "kg"), ("_J", "J"), ("_W", "W"), ("_s", "s"),
)


def comparison_units(columns: Sequence[str] | Any) -> dict[str, str]:
    """Unit of each numeric comparison column (by its name's suffix), as in :func:`read_study`."""
    units = {}
    for col in columns:
        for suffix, unit in _UNIT_SUFFIXES:
            if str(col).endswith(suffix):
                units[str(col)] = unit
                break
    return units


# ---------------------------------------------------------------------------------------
# The comparison table


DOMAIN_ORDER = ("electric", "mechanical", "hydraulic", "pneumatic")


def comparison_rows(result: StudyResult) -> list[dict[str, Any]]:
    """One flat row per run (values in SI: J, W, kg; units in the column names' suffixes)."""
    rows = []
    for o in result.outcomes:
        run = o.run
        row: dict[str, Any] = {
            "architecture": run.architecture,
            "profile": run.profile,
            "parameters": " ".join(f"{k}={v}" for k, v in run.spec.parameters),
            **{f"slot:{k}": v for k, v in run.spec.variant},
            "status": "ok" if o.status in ("ok", "skipped") else "failed",
            "error": o.error or "",
        }
        s = o.contents
        if s is not None and s.terminated is not None:
            # an FMU ended the run early: the criteria cover [start, this time] only
            t = s.terminated
            row["status"] = "terminated"
            row["terminated_at_s"] = t.time
            row["error"] = f"{t.instance} asked to terminate at t={t.time:g} s" + (f": {t.reason}" if t.reason else "")
        if s is not None:
            for domain in DOMAIN_ORDER:
                d = s.domains.get(domain)
                if d is not None:
                    row[f"{domain}_energy_J"] = d.energy_J
                    row[f"{domain}_average_W"] = d.average_W
                    row[f"{domain}_peak_W"] = d.peak_W
            if s.total is not None:
                row["total_energy_J"] = s.total.energy_J
                row["total_average_W"] = s.total.average_W
                row["total_peak_W"] = s.total.peak_W
            for name, c in s.criteria.items():
                row[f"peak:{name}_W"] = c.peak_W
            if s.fuel is not None:
                row["fuel_delta_kg"] = s.fuel.delta_kg
                row["fuel_delta_percent"] = s.fuel.delta_percent
            row.update(comparison_columns(s.as_json()))
        row["run_id"] = run.run_id[:12]
        row["folder"] = os.path.relpath(run.folder, result.out_dir)
        rows.append(row)
    return rows


def _rank_key(row: Mapping[str, Any]) -> tuple[float, float, float]:
    failed = row.get("status") != "ok"
    fuel = row.get("fuel_delta_kg")
    peak = row.get("total_peak_W")
    return (
        1.0 if failed else 0.0,
        math.inf if fuel is None else float(fuel),
        math.inf if peak is None else float(peak),
    )


def write_comparison(result: StudyResult) -> tuple[Path, Path]:
    """Write comparison.csv (plan order) and comparison.md (ranked)."""
    rows = comparison_rows(result)
    csv = result.out_dir / "comparison.csv"
    atomic_write_bytes(csv, comparison_csv(rows).encode())
    md = result.out_dir / "comparison.md"
    atomic_write_bytes(md, markdown_table(rows).encode())
    return csv, md


#: Float format of comparison.csv (``%``-style, as pandas' ``to_csv(float_format=...)``).
CSV_FLOAT_FORMAT = "%.10g"


def comparison_csv(rows: Sequence[Mapping[str, Any]]) -> str:
    """comparison.csv's text: what ``pandas.DataFrame(rows).to_csv(index=False,
    float_format=CSV_FLOAT_FORMAT)`` writes, without importing pandas (0.5 s or more: most of
    the re-run of a finished study).

    Columns in the order of first appearance; a column of numbers (int, float, None) is
    written as pandas' float column (``%.10g``, empty for None and NaN) or, all ints, as
    integers; a column of strings and None as text (empty for None). Any other column
    (booleans, mixed text and numbers, ...) is left to pandas, for the whole table, so the
    bytes are the same either way (``tests/test_startup.py`` compares them).
    """
    import csv
    import io

    columns = list(dict.fromkeys(k for r in rows for k in r))
    kinds = [_csv_kind([r.get(c) for r in rows]) for c in columns]
    if not rows or None in kinds:
        import pandas as pd  # a table pandas' own rules must write

        return str(pd.DataFrame(list(rows)).to_csv(index=False, float_format=CSV_FLOAT_FORMAT))

    def cell(v: Any, kind: str | None) -> str:
        if v is None or (kind == "float" and math.isnan(v)):
            return ""
        return CSV_FLOAT_FORMAT % v if kind == "float" else str(v)

    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(columns)
    for r in rows:
        writer.writerow([cell(r.get(c), k) for c, k in zip(columns, kinds, strict=True)])
    return text.getvalue()


def _csv_kind(values: Sequence[Any]) -> str | None:
    """How pandas writes a column of these values: "float", "int", "text", or None (other)."""
    present = [v for v in values if v is not None]
    if all(isinstance(v, str) for v in present):
        return "text"
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return None
    if len(present) == len(values) and all(isinstance(v, int) for v in present):
        return "int" if all(-(2**63) <= v < 2**63 for v in present) else None
    return "float"


def markdown_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Ranked table in engineering units (kWh, kW, kg); failed runs' messages in full below it.

    A failed run's status cell reads ``failed [n]``; note ``n`` under the table gives its
    whole error message (never cut: the message names the FMU, the time and the cause).
    """
    ranked = sorted(rows, key=_rank_key)
    slot_cols = sorted({k for r in rows for k in r if k.startswith("slot:")})
    domains = [d for d in DOMAIN_ORDER if any(f"{d}_energy_J" in r for r in rows)]
    probe_cols = sorted({k for r in rows for k in r if k.startswith("peak:")})
    head = ["rank", "architecture", "profile"]
    if any(r.get("parameters") for r in rows):
        head.append("parameters")
    head += [c.removeprefix("slot:") for c in slot_cols]
    for d in domains:
        head += [f"{d} E [kWh]", f"{d} avg [kW]", f"{d} peak [kW]"]
    # the probe total adds shaft power and bleed enthalpy above ambient (the reference
    # architectures' total probes): a bookkeeping sum, not a fuel-equivalent power
    head += ["shaft + bleed enthalpy avg [kW]", "shaft + bleed enthalpy peak [kW]", "fuel Δ [kg]", "fuel Δ [%]"]
    head += [f"peak {c[5:-2]} [kW]" for c in probe_cols]
    head.append("status")

    def num(v: Any, scale: float, fmt: str) -> str:
        return "" if v is None or (isinstance(v, float) and math.isnan(v)) else format(float(v) * scale, fmt)

    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    notes: list[str] = []
    for i, r in enumerate(ranked, 1):
        cells = [str(i) if r.get("status") == "ok" else "-", str(r["architecture"]), str(r["profile"])]
        if "parameters" in head:
            cells.append(str(r.get("parameters", "")))
        cells += [str(r.get(c, "")) for c in slot_cols]
        for d in domains:
            cells += [num(r.get(f"{d}_energy_J"), 1 / 3.6e6, ".2f"), num(r.get(f"{d}_average_W"), 1e-3, ".2f"),
                      num(r.get(f"{d}_peak_W"), 1e-3, ".2f")]
        cells += [num(r.get("total_average_W"), 1e-3, ".2f"), num(r.get("total_peak_W"), 1e-3, ".2f"),
                  num(r.get("fuel_delta_kg"), 1.0, ".2f"), num(r.get("fuel_delta_percent"), 1.0, ".3f")]
        cells += [num(r.get(c), 1e-3, ".2f") for c in probe_cols]
        cells.append(_status_cell(r, notes))
        lines.append(_table_row(cells))
    lines += _notes_lines(notes)
    lines += _breakdown_table(ranked, num)
    return "\n".join(lines) + "\n"


def summary_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The ranked table ``vib compare`` prints: the ranking key first, one peak per domain.

    Rank, architecture, profile (parameters and slots when they vary), the fuel delta of the
    off-takes (kg, % of the baseline mission fuel), the fuel with the equipment's weight when
    the runs declare it, each domain's peak power (kW), the probe total's energy (shaft power plus
    bleed enthalpy above ambient, kWh: a bookkeeping sum) and the status.
    Every other column (energies and averages per domain, every probe's peak, the itemised
    fuel) is in ``comparison.md`` and ``comparison.csv``; failed runs' messages are in full
    below the table, as there.
    """
    ranked = sorted(rows, key=_rank_key)
    slot_cols = sorted({k for r in rows for k in r if k.startswith("slot:")})
    domains = [d for d in DOMAIN_ORDER if any(f"{d}_peak_W" in r for r in rows)]
    weight = any("fuel_total_kg" in r for r in rows)
    head = ["rank", "architecture", "profile"]
    if any(r.get("parameters") for r in rows):
        head.append("parameters")
    head += [c.removeprefix("slot:") for c in slot_cols]
    head += ["fuel Δ off-takes [kg]", "[%]"]
    if weight:
        head += ["with weight [kg]", "[%]"]
    head += [f"{d} peak [kW]" for d in domains]
    head += ["shaft + bleed E [kWh]", "status"]

    def num(v: Any, scale: float, fmt: str) -> str:
        return "" if v is None or (isinstance(v, float) and math.isnan(v)) else format(float(v) * scale, fmt)

    lines = ["| " + " | ".join(head) + " |",
             "|" + "|".join("---" if i < 3 or h == "status" else "---:" for i, h in enumerate(head)) + "|"]
    notes: list[str] = []
    for i, r in enumerate(ranked, 1):
        cells = [str(i) if r.get("status") == "ok" else "-", str(r["architecture"]), str(r["profile"])]
        if "parameters" in head:
            cells.append(str(r.get("parameters", "")))
        cells += [str(r.get(c, "")) for c in slot_cols]
        cells += [num(r.get("fuel_delta_kg"), 1.0, ".1f"), num(r.get("fuel_delta_percent"), 1.0, ".2f")]
        if weight:
            cells += [num(r.get("fuel_total_kg"), 1.0, ".1f"), num(r.get("fuel_total_percent"), 1.0, ".2f")]
        cells += [num(r.get(f"{d}_peak_W"), 1e-3, ".1f") for d in domains]
        cells.append(num(r.get("total_energy_J"), 1 / 3.6e6, ".1f"))
        cells.append(_status_cell(r, notes))
        lines.append(_table_row(cells))
    lines += _notes_lines(notes)
    return "\n".join(lines) + "\n"


def _status_cell(row: Mapping[str, Any], notes: list[str]) -> str:
    """``ok``, or ``failed [n]``/``terminated at t s [n]`` with the run's whole message as note n."""
    if row.get("status") == "ok":
        return "ok"
    notes.append(f"{row['architecture']} x {row['profile']}" + (f" ({row['parameters']})" if row.get("parameters") else "")
                 + f": {row.get('error') or 'no message'}")  # fmt: skip
    if row.get("status") == "terminated":
        # unranked: its criteria cover a shorter interval than the others'
        return f"terminated at {row['terminated_at_s']:g} s [{len(notes)}]"
    return f"failed [{len(notes)}]"


def _table_row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(c.replace("|", "/").replace("\n", " ") for c in cells) + " |"


def _notes_lines(notes: Sequence[str]) -> list[str]:
    """The failed or terminated runs' messages in full, numbered as their status cells."""
    if not notes:
        return []
    return ["", "Failed or terminated runs:", "", *(f"{n}. " + note.replace("\n", "\n   ") for n, note in enumerate(notes, 1))]


#: (column header, comparison-row key, scale) of the fuel-breakdown table (docs/data.md §9)
_BREAKDOWN_COLUMNS = (
    ("shaft [kg]", "fuel_shaft_kg", 1.0),
    ("bleed [kg]", "fuel_bleed_kg", 1.0),
    ("ram drag [kg]", "fuel_ram_drag_kg", 1.0),
    ("weight [kg]", "fuel_weight_kg", 1.0),
    ("total [kg]", "fuel_total_kg", 1.0),
    ("baseline [kg]", "fuel_baseline_kg", 1.0),
    ("total [%]", "fuel_total_percent", 1.0),
    ("equipment [kg]", "equipment_kg", 1.0),
    ("non-propulsive fuel power [kW]", "fuel_power_kW", 1.0),
    ("non-propulsive fuel flow [kg/h]", "fuel_flow_kg_per_h", 1.0),
)


def _breakdown_table(ranked: Sequence[Mapping[str, Any]], num: Callable[[Any, float, str], str]) -> list[str]:
    """The itemised fuel of each run, in the ranking order (empty without breakdowns)."""
    if not any("fuel_total_kg" in r for r in ranked):
        return []
    cols = [c for c in _BREAKDOWN_COLUMNS if any(c[1] in r for r in ranked)]
    head = ["rank", "architecture", "profile", *(c[0] for c in cols)]
    note = ("Fuel breakdown (docs/data.md §9): off-take terms, weight of the declared equipment; the "
            "non-propulsive power (shaft + bleed + ram drag) as fuel power Δṁ_fuel · LHV and fuel flow, "
            "mission averages.")
    lines = ["", note,
             "", "| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for i, r in enumerate(ranked, 1):  # every run, in the ranking (empty cells: no breakdown)
        cells = [str(i) if r.get("status") == "ok" else "-", str(r["architecture"]), str(r["profile"])]
        cells += [num(r.get(key), scale, ".3f" if key == "fuel_total_percent" else ".2f") for _, key, scale in cols]
        lines.append("| " + " | ".join(cells) + " |")
    return lines
