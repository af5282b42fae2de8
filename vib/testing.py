"""A CI smoke harness for FMU suppliers: a pytest plugin with two fixtures.

Load it in the supplier's test suite with ``pytest_plugins = ["vib.testing"]`` in the top
``conftest.py`` (or through the ``pytest11`` entry point once vib registers one), then::

    def test_conforms(vib_check):
        report = vib_check("ACME_EMA.fmu", role="actuator", mapping={"V_bus": "Vdc"})
        assert report.passed, report.failure_text()

    def test_in_the_seed_example(vib_reference_run):
        result = vib_reference_run("ACME_EMA.fmu", role="actuator", replace="ema",
                                   mapping={"V_bus": "Vdc"}, stop=5.0)
        assert result.signal("generator.P_shaft").max() < 10e3

The functions behind the fixtures, :func:`vib_check` and :func:`run_in_reference_architecture`,
can be used without pytest too. Both run the supplier's FMU in child processes
(:mod:`vib.isolation`), so a crashing FMU fails its test instead of killing pytest.
"""

from __future__ import annotations

import dataclasses
import difflib
import os
from collections.abc import Callable, Mapping
from pathlib import Path

import pytest

import vib
from vib.check import DEFAULT_TIMEOUT, CheckReport, check_fmu
from vib.errors import FMULoadError, VibError
from vib.isolation import simulate_isolated
from vib.manifest import Architecture, load_architecture
from vib.record import RunResult
from vib.roles import Role, get_role

__all__ = [
    "architectures_dir",
    "reference_architecture",
    "run_in_reference_architecture",
    "swap_component",
    "vib_check",
]

#: Default wall-clock limit of a reference run [s].
RUN_TIMEOUT = 600.0


def vib_check(
    fmu: str | Path,
    role: str | Role | None = None,
    mapping: Mapping[str, str] | None = None,
    *,
    nominal: Mapping[str, float] | None = None,
    parameters: Mapping[str, float | int | bool | str] | None = None,
    timeout: float | None = DEFAULT_TIMEOUT,
) -> CheckReport:
    """Check an FMU against a role, as ``vib check`` does (see :func:`vib.check.check_fmu`).

    Returns
    -------
    CheckReport
        ``.passed``; ``.failure_text()`` lists the failed requirements for an assertion
        message; ``.to_text()`` is the full report.
    """
    return check_fmu(fmu, role, mapping, nominal=nominal, parameters=parameters, timeout=timeout)


def architectures_dir() -> Path:
    """The folder of vib's reference architectures.

    ``$VIB_ARCHITECTURES`` if set; else ``architectures/`` of the repository vib is
    installed from (editable install); else the copy packaged inside vib
    (``vib/_architectures``).
    """
    override = os.environ.get("VIB_ARCHITECTURES")
    if override:
        return Path(override).expanduser().resolve()
    package = Path(vib.__file__).resolve().parent
    repo = package.parent / "architectures"
    if repo.is_dir():
        return repo
    return package / "_architectures"


def reference_architecture(name: str | Path) -> Path:
    """The manifest of a reference architecture: a name such as ``"seed_example"`` or a path.

    Raises
    ------
    VibError
        An unknown name, listing the known ones.
    """
    path = Path(name)
    if path.suffix in (".yaml", ".yml") or path.is_file():
        if not path.is_file():
            msg = f"{path}: architecture manifest not found"
            raise VibError(msg)
        return path
    folder = architectures_dir()
    candidate = folder / f"{name}.yaml"
    if candidate.is_file():
        return candidate
    known = sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []
    close = difflib.get_close_matches(str(name), known, n=1, cutoff=0.5)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    msg = f"unknown reference architecture {str(name)!r}{hint} in {folder}; known: {', '.join(known) or 'none'}"
    raise VibError(msg)


def swap_component(
    architecture: Architecture,
    replace: str,
    fmu: str | Path,
    role: str | Role,
    mapping: Mapping[str, str] | None = None,
    parameters: Mapping[str, float | int | bool | str] | None = None,
) -> Architecture:
    """A copy of an architecture with one component's FMU replaced by another.

    The new FMU gets the role, the ``map:`` and the parameters given here (the replaced
    component's parameters belong to the old FMU and are dropped); connections, profile
    bindings, probes and the ``unconnected`` list stay, addressed by role names.

    Raises
    ------
    VibError
        No such component, or it plays a different role.
    FMULoadError
        The FMU file does not exist.
    """
    the_role = get_role(role)
    comps = dict(architecture.components)
    if replace not in comps:
        close = difflib.get_close_matches(replace, list(comps), n=1, cutoff=0.5)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        msg = f"{architecture.path}: no component {replace!r}{hint}; components: {', '.join(comps)}"
        raise VibError(msg)
    decl = comps[replace]
    if decl.role is not None and decl.role != the_role.name:
        msg = (
            f"{architecture.path}: component '{replace}' plays role '{decl.role}', "
            f"not '{the_role.name}'"
        )
        raise VibError(msg)
    path = Path(fmu).resolve()
    if not path.is_file():
        raise FMULoadError(path, "file not found")
    comps[replace] = decl.model_copy(
        update={
            "fmu": str(path),
            "fmi_version": None,
            "role": the_role.name,
            "map": dict(mapping or {}),
            "parameters": dict(parameters or {}),
        }
    )
    paths = dict(architecture.fmu_paths)
    paths[replace] = path
    return dataclasses.replace(architecture, components=comps, fmu_paths=paths)


def run_in_reference_architecture(
    fmu: str | Path,
    role: str | Role,
    architecture: str | Path = "seed_example",
    replace: str = "ema",
    mapping: Mapping[str, str] | None = None,
    stop: float | None = None,
    *,
    parameters: Mapping[str, float | int | bool | str] | None = None,
    profile: str | Path | None = None,
    timeout: float | None = RUN_TIMEOUT,
    isolated: bool = True,
) -> RunResult:
    """Swap a supplier FMU into a reference architecture and simulate it.

    Parameters
    ----------
    fmu
        The supplier's ``.fmu``.
    role
        The role it plays (must match the replaced component's role).
    architecture
        A reference architecture name (``seed_example``, ...) or a manifest path.
    replace
        The component of that architecture to replace.
    mapping
        Role variable name -> the FMU's variable name.
    stop
        Stop time [s] (default: the manifest's / profile's).
    parameters
        Start values for the supplier FMU's parameters.
    profile
        A profile instead of the manifest's.
    timeout
        Wall-clock limit of the run [s] when ``isolated``.
    isolated
        Run in a child process (default), so a crash fails the test and not pytest.

    Returns
    -------
    RunResult
        ``result.signal("generator.P_shaft")``, ``result.time``, ...

    Raises
    ------
    VibError
        Anything that stops the run: wiring errors naming the unmapped variable, FMU errors,
        crashes (:class:`~vib.errors.FMUCrashError`), timeouts.
    """
    arch = load_architecture(reference_architecture(architecture))
    swapped = swap_component(arch, replace, fmu, role, mapping, parameters)
    if isolated:
        return simulate_isolated(swapped, profile, timeout=timeout, stop=stop)
    # lazy: vib.testing is a pytest plugin, loaded by every pytest run: fmpy only for a run
    from vib.simulation import simulate

    return simulate(swapped, profile, stop=stop)


# ---------------------------------------------------------------------------------------
# pytest fixtures


@pytest.fixture(name="vib_check")
def _vib_check_fixture() -> Callable[..., CheckReport]:
    """``vib_check(fmu, role=None, mapping=None, *, nominal=None, parameters=None, timeout=60)``."""
    return vib_check


@pytest.fixture
def vib_reference_run() -> Callable[..., RunResult]:
    """``vib_reference_run(fmu, role, architecture="seed_example", replace="ema", mapping=None,
    stop=None, ...) -> RunResult`` (see :func:`run_in_reference_architecture`)."""
    return run_in_reference_architecture

