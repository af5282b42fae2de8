"""vib, the Virtual Iron Bird: FMI co-simulation of aircraft equipment power architectures.

Inverse component FMUs are driven by prescribed load profiles and compute the power they
draw; vib wires them into one co-simulation, solves the algebraic loops their direct
feedthrough creates, and assesses the result with the power criteria of the seed paper.

Public API (imported on first use, so ``import vib`` does no work)::

    arch = vib.load_architecture("architectures/seed_example.yaml")
    result = vib.simulate(arch)                  # RunResult: time series, loop statistics
    summary = vib.run_summary(result)            # criteria per probe/domain, fuel delta
    crit = vib.power_criteria(result.time, result.signal("generator.P_shaft"), window=2.0)
    saved = vib.read_run("out/seed")             # SavedRun: .frame, .units, .summary, .contents
    table = vib.read_study("out/study")          # DataFrame of comparison.csv, units in .attrs["units"]

``result.frame`` and ``saved.frame`` are the same kind of member: a DataFrame indexed by
``time`` [s]. The files of run and study folders follow :mod:`vib.contract`.
"""

from __future__ import annotations

from importlib import import_module

TYPE_CHECKING = False
if TYPE_CHECKING:  # typing costs a third of ``vib --help``'s imports
    from typing import Any

__version__ = "0.1.0"

_EXPORTS = {
    "load_architecture": "vib.manifest",
    "Architecture": "vib.manifest",
    "load_profile": "vib.profile",
    "Profile": "vib.profile",
    "simulate": "vib.simulation",
    "validate": "vib.simulation",
    "run_summary": "vib.simulation",
    "RunResult": "vib.record",
    "SavedRun": "vib.record",
    "read_run": "vib.record",
    "RunSummary": "vib.contract",
    "read_study": "vib.study",
    "power_criteria": "vib.criteria",
    "PowerCriteria": "vib.criteria",
    "fuel_delta": "vib.criteria",
    "VibError": "vib.errors",
}

__all__ = ["__version__", *sorted(_EXPORTS)]  # noqa: PLE0604 - the lazy exports, all str


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        msg = f"module 'vib' has no attribute {name!r}"
        raise AttributeError(msg)
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
