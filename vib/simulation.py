"""The pipeline of one run: manifest -> FMUs -> wiring -> master -> criteria -> run folder.

``load_architecture`` / ``validate`` / ``simulate`` are the public API; ``run_summary`` and
``run_to_folder`` add the criteria and provenance that ``vib run`` and studies write.
"""

from __future__ import annotations

import hashlib
import logging
import math
import platform
import sys
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vib import __version__
from vib.architecture import Architecture, interface_for, interval_problems
from vib.archive import inspect_archive
from vib.criteria import criteria_summary, power_criteria
from vib.engine import simulate_wired
from vib.errors import FMUBuildError, FMULoadError, ManifestError, Problem, VibError
from vib.fmu import ModelInfo, read_model_info, resolve_fmu
from vib.fuel import run_breakdown, weight_criterion
from vib.graph import WiredSystem, wire
from vib.record import RunResult, SavedRun, check_run_folder, write_run, write_series
from vib.stepping import ComponentFactory, Grid, make_grid

if TYPE_CHECKING:  # vib.profile (and its readers) only for a run with a profile
    from vib.profile import Profile

__all__ = [
    "load_architecture",
    "load_components",
    "run_summary",
    "run_to_folder",
    "simulate",
    "validate",
]

_log = logging.getLogger(__name__)


def load_architecture(path: str | Path, *, substitutions: Mapping[str, str] | None = None) -> Architecture:
    """:func:`vib.manifest.load_architecture` (pydantic and PyYAML are imported on first use:
    a run of an architecture that was loaded elsewhere needs neither, see :mod:`vib.architecture`)."""
    from vib.manifest import load_architecture as load

    return load(path, substitutions=substitutions)


def load_components(arch: Architecture, *, checked: dict[Any, Any] | None = None) -> dict[str, ModelInfo]:
    """Locate (building reference FMUs when needed) and read every component's FMU.

    ``checked`` (kept by a caller that loads many architectures at one moment, as a study's
    plan does) holds each FMU entry's outcome, so that the 39 architectures of a design space
    locate and check each FMU once, not once per component of each.

    Raises
    ------
    ManifestError
        One problem per component whose FMU cannot be found, built or read, located at its
        ``fmu:`` field.
    """
    infos: dict[str, ModelInfo] = {}
    problems: list[Problem] = []
    checked = {} if checked is None else checked
    for name, decl in arch.components.items():
        entry = (decl.fmu, arch.fmu_paths[name], decl.fmi_version)
        if entry not in checked:
            try:
                path = resolve_fmu(decl.fmu, arch.fmu_paths[name], decl.fmi_version)
                # the archive checks that running it applies (unsafe entries, duplicates, zip
                # bombs, a binary for this platform): validate refuses what run refuses
                found = read_model_info(path)
                inspect_archive(path, require_binary=True)
                checked[entry] = found
            except (FMULoadError, FMUBuildError) as e:
                checked[entry] = str(e)
        info = checked[entry]
        if isinstance(info, str):
            problems.append(arch.problem(f"components.{name}.fmu", info))
            continue
        if decl.fmi_version is not None and info.major != decl.fmi_version:
            problems.append(
                arch.problem(
                    f"components.{name}.fmi_version",
                    f"{info.path.name} is FMI {info.fmi_version}, but fmi_version {decl.fmi_version} was asked for",
                )
            )
            continue
        if decl.interface is not None and decl.interface not in info.interfaces:
            asked = {"cs": "co-simulation", "me": "model exchange"}[decl.interface]
            problems.append(arch.problem(
                f"components.{name}.interface",
                f"{info.path.name} offers no {asked} (it offers {info.interface_text})",
            ))
            continue
        if decl.integrator is not None and interface_for(decl, info.interfaces) != "me":
            problems.append(arch.problem(
                f"components.{name}.integrator",
                f"{info.path.name} runs as co-simulation; 'integrator' applies to model exchange "
                "(give interface: me)",
            ))
            continue
        infos[name] = info
    if problems:
        raise ManifestError(problems)
    return infos


def _profile_for(arch: Architecture, profile: Profile | str | Path | None) -> Profile | None:
    if profile is None and arch.profile is None:
        return None
    from vib.profile import Profile, load_profile

    if isinstance(profile, Profile):
        return profile
    if profile is not None:
        return load_profile(profile)
    if arch.profile is not None:
        return load_profile(arch.profile)
    return None


def checked_grid(
    wired: WiredSystem,
    profile: Profile | None,
    start: float | None = None,
    stop: float | None = None,
    step: float | None = None,
) -> Grid:
    """The run's grid (:func:`vib.stepping.make_grid`), refusing an absurd one first.

    Before ``make_grid``: the interval and step are finite and give at most
    :func:`vib.manifest.max_steps` steps (an absurd count would overflow in ``make_grid``
    or fail to allocate later). Both ``validate`` and ``simulate`` use it.

    Raises
    ------
    ManifestError, ProfileError
        Located at the grid or probe field of the manifest.
    """
    arch = wired.architecture
    g = arch.grid
    t0 = start if start is not None else g.start if g.start is not None else (profile.start if profile else None)
    te = stop if stop is not None else g.stop if g.stop is not None else (profile.stop if profile else None)
    h = step if step is not None else g.step
    problems = [
        arch.problem(f"grid.{name}", f"{name} must be a finite number (got {value!r})")
        for name, value in (("start", t0), ("stop", te), ("step", h))
        if value is not None and not math.isfinite(value)
    ]
    if problems:
        raise ManifestError(problems)
    if t0 is not None and te is not None and te > t0 and h > 0:
        problems = interval_problems(arch, t0, te, h, windows=False)
        if problems:
            raise ManifestError(problems)
    return make_grid(wired, profile, start, stop, step)


def validate(
    architecture: Architecture | str | Path,
    profile: Profile | str | Path | None = None,
    start: float | None = None,
    stop: float | None = None,
    step: float | None = None,
    *,
    criteria: bool = True,
) -> WiredSystem:
    """Check a manifest against its FMUs and profile without simulating.

    Makes every check :func:`simulate` makes before the first step: the manifest, the
    profile, the FMUs and their wiring, and the grid over the profile (interval inside the
    profile, a whole number of steps, the step count limit). With ``criteria`` (what
    ``vib run`` computes after simulating) also: no probe window longer than the run.

    Raises
    ------
    ManifestError, ProfileError, WiringError, FMULoadError
        The same error, with the same message, as :func:`simulate` for the same inputs;
        a window longer than the run as a ManifestError at the probe's ``window`` line.
    """
    arch = architecture if isinstance(architecture, Architecture) else load_architecture(architecture)
    prof = _profile_for(arch, profile)
    wired = wire(arch, load_components(arch), prof)
    grid = checked_grid(wired, prof, start, stop, step)
    if criteria:
        problems = interval_problems(arch, grid.start, grid.stop, grid.step, steps=False)
        if problems:
            raise ManifestError(problems)
    return wired


def simulate(
    architecture: Architecture | str | Path,
    profile: Profile | str | Path | None = None,
    start: float | None = None,
    stop: float | None = None,
    step: float | None = None,
    *,
    factory: ComponentFactory | None = None,
    infos: Mapping[str, ModelInfo] | None = None,
    progress: Callable[[float], None] | None = None,
    tracker: Any = None,
    engine: str = "auto",
) -> RunResult:
    """Run one architecture over a profile.

    Parameters
    ----------
    architecture
        An :class:`Architecture` or the path of its manifest.
    profile
        A :class:`Profile`, a profile path, or ``None`` for the manifest's profile.
    start, stop, step
        Override the manifest grid [s].
    factory, infos
        For tests: create components and give model information without FMUs.
    progress, tracker
        See :func:`vib.engine.simulate_wired`.
    engine
        ``"auto"`` (native kernel when it can run the system, else Python), ``"native"`` or
        ``"python"`` (the reference implementation).

    Returns
    -------
    RunResult
        With provenance (FMU SHA-256s, manifest digest, profile hash, versions).
    """
    arch = architecture if isinstance(architecture, Architecture) else load_architecture(architecture)
    prof = _profile_for(arch, profile)
    comps = dict(infos) if infos is not None else load_components(arch)
    wired = wire(arch, comps, prof)
    grid = checked_grid(wired, prof, start, stop, step)
    result = simulate_wired(
        wired, prof, grid, factory=factory, progress=progress, tracker=tracker, engine=engine  # type: ignore[arg-type]
    )
    return replace(result, provenance={**provenance(arch, comps, prof, grid), "engine": dict(result.engine)})


def _file_sha(path: Path) -> str:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return ""


def provenance(
    arch: Architecture, infos: Mapping[str, ModelInfo], profile: Profile | None, grid: Grid
) -> dict[str, Any]:
    """What identifies a run: inputs by content hash, and the versions that ran it."""
    import fmpy

    return {
        "vib_version": __version__,
        "fmpy_version": getattr(fmpy, "__version__", "?"),
        "numpy_version": np.__version__,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "manifest": str(arch.path),
        "manifest_digest": arch.digest(),
        "manifest_files": {str(p): _file_sha(p) for p in arch.files},
        "fmus": {
            name: {"file": str(i.path), "sha256": i.sha256, "fmi_version": i.fmi_version}
            for name, i in infos.items()
        },
        "profile": None if profile is None else {"file": str(profile.path), "sha256": profile.sha256},
        "grid": {"start": grid.start, "stop": grid.stop, "step": grid.step, "n_steps": grid.n_steps},
    }


def _total(time: Any, probes: Mapping[str, tuple[Any, str, float]]) -> dict[str, Any] | None:
    """Criteria of the summed power of the probes that count in the total."""
    if not probes:
        return None
    summed = np.sum([p for p, _d, _w in probes.values()], axis=0)
    c = power_criteria(time, summed, min(w for _p, _d, w in probes.values()))
    d = c.as_dict()
    return {
        "energy_J": d["energy_J"], "average_W": d["average_W"], "peak_W": d["peak_W"],
        "peak_time_s": d["peak_time_s"], "window_s": d["window_s"], "probes": list(probes),
    }


def run_summary(result: RunResult) -> dict[str, Any]:
    """The ``summary.json`` content of a run: criteria, fuel, loop statistics, provenance.

    The keys and their units are those of :class:`vib.contract.RunSummary`, which
    :func:`vib.record.write_run` checks before writing.
    """
    arch = result.architecture
    notes: list[str] = []
    span = float(result.time[-1] - result.time[0]) if len(result.time) > 1 else 0.0

    def window(name: str, w: float) -> float:
        # a run that an FMU ended early may be shorter than a probe's window
        if result.terminated is not None and w > span > 0.0:
            notes.append(f"probe {name}: window {w:g} s is longer than the realised run "
                         f"({span:g} s): assessed with T = {span:g} s")
            return span
        return w

    probes = {
        name: (result.signal(p.signal), p.domain, window(name, p.window)) for name, p in arch.probes.items()
    }
    fuel = None
    if arch.fuel:
        fuel = np.sum([result.signal(f) for f in arch.fuel], axis=0)
    baseline = None
    if arch.baseline_fuel:
        baseline = np.sum([result.signal(f) for f in arch.baseline_fuel], axis=0)
    summary: dict[str, Any] = {
        "architecture": arch.name,
        "description": arch.description,
        "probes": {
            name: {"signal": p.signal, "domain": p.domain, "window": p.window, "total": p.total}
            for name, p in arch.probes.items()
        },
        "fuel_signals": list(arch.fuel),
        "baseline_fuel_signals": list(arch.baseline_fuel),
    }
    summary.update(criteria_summary(result.time, probes, fuel, baseline_fuel_flow=baseline))
    summary["total"] = _total(result.time, {n: p for n, p in probes.items() if arch.probes[n].total})
    summary["fuel_breakdown"] = run_breakdown(result)  # itemised fuel terms (docs/data.md §9)
    summary["weight"] = weight_criterion(result.architecture, summary["fuel_breakdown"])
    summary["loops"] = {
        name: {
            "max_iterations": int(result.loop_iterations[:, j].max(initial=0)),
            "mean_iterations": float(result.loop_iterations[:, j].mean()) if len(result.time) else 0.0,
            "max_residual": float(result.loop_residuals[:, j].max(initial=0.0)),
        }
        for j, name in enumerate(result.loop_names)
    }
    summary["nodes"] = {
        name: {"max_residual": float(result.node_residuals[:, j].max(initial=0.0))}
        for j, name in enumerate(result.node_names)
    }
    summary["run"] = {
        "steps": result.n_steps,
        "recorded_points": len(result.time),
        "wall_time_s": result.wall_time,
        "engine": dict(result.engine),
    }
    summary["units"] = {c: u for c, u in zip(result.columns, result.units, strict=True)}
    summary["terminated"] = dict(result.terminated) if result.terminated is not None else None
    if result.terminated is not None:
        t = result.terminated
        notes.insert(0, f"{t['instance']} asked to terminate the simulation in the step from "
                     f"t = {t['time']:g} s; the criteria cover the realised interval "
                     f"[{result.time[0]:g}, {result.time[-1]:g}] s")
    summary["notes"] = notes
    summary["provenance"] = dict(result.provenance)
    return summary


def recompute_criteria(run: SavedRun, window: float | None = None) -> dict[str, Any]:
    """Criteria of a saved run from its time series and the probes in its summary.

    ``window`` replaces every probe's window T [s]. Returns the whole summary with the
    criteria replaced (write it with :func:`vib.record.write_summary`).

    Raises
    ------
    VibError
        A probe or fuel signal that ``timeseries.parquet`` does not hold.
    """
    saved = run.contents
    frame = run.frame
    time = frame.index.to_numpy(dtype=np.float64)

    def column(name: str) -> Any:
        if name not in frame.columns:
            msg = f"{run.path / 'timeseries.parquet'}: no column {name!r}"
            raise VibError(msg)
        return frame[name].to_numpy(dtype=np.float64)

    probes = {
        name: (column(p.signal), p.domain, window if window is not None else p.window)
        for name, p in saved.probes.items()
    }
    counted = {n: probes[n] for n, p in saved.probes.items() if p.total}
    fuel = np.sum([column(c) for c in saved.fuel_signals], axis=0) if saved.fuel_signals else None
    base = np.sum([column(c) for c in saved.baseline_fuel_signals], axis=0) if saved.baseline_fuel_signals else None
    new = criteria_summary(time, probes, fuel, baseline_fuel_flow=base)
    new["total"] = _total(time, counted)
    return {**run.summary, **new}


def run_to_folder(
    manifest: Architecture | str | Path,
    out_dir: str | Path,
    *,
    profile: Profile | str | Path | None = None,
    force: bool = False,
    complete: bool = True,
    **kwargs: Any,
) -> tuple[RunResult, dict[str, Any]]:
    """Simulate and write ``timeseries.parquet`` + ``summary.json`` (``vib run``).

    ``complete=False``: only the Parquet files (:func:`vib.record.write_series`); the caller
    checks the summary and writes it with :func:`vib.record.complete_run` (``vib run``'s
    parent, which has pydantic loaded: this process then needs none).
    """
    out = Path(out_dir)
    check_run_folder(out, force=force)  # refuse before spending the simulation time
    result = simulate(manifest, profile, **kwargs)
    summary = run_summary(result)
    if complete:
        write_run(result, out, summary, force=force)
    else:
        write_series(result, out, force=force)
    return result, summary

