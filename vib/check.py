"""``vib check FMU [--role ROLE]``: tell a supplier precisely whether their FMU will work in vib.

The check runs in stages; each stage adds requirements (PASS / FAIL / WARN / SKIP, with what
was expected and what was found) to a :class:`CheckReport`:

1. **archive**: opened with the checks of :mod:`vib.archive` (no unsafe paths or links,
   size and file-count limits, model description present and well-formed, FMI 2.0 / 3.0);
   an archive that fails here is *unusable input* (exit code 2);
2. **model description**: ``fmpy.validate_fmu`` plus vib's own rules (the interfaces offered,
   instantiation token present, a start value on every input, every output listed in
   ``ModelStructure``, the types of the inputs and outputs). What FMI allows is a WARN, not a
   FAIL: a Real without a unit, ``needsExecutionTool="true"`` (a FAIL only when the smoke run
   then fails), a model-exchange-only FMU, fmpy's ``InitialUnknowns`` complaints, String /
   Binary / Clock inputs and outputs. Aliases (FMI 3 ``<Alias>``, FMI 2 shared value
   references) are the variable they alias: no ModelStructure entry of their own, and a role
   accepts an alias name;
3. **binary**: a binary for this platform exists (else the refusal ``vib run`` gives is
   quoted), loads (in a child process) and exports the FMI functions vib calls (co-simulation
   or model-exchange ones);
4. **role** (with ``--role``): :func:`vib.roles.check_role` after ``--map`` renaming;
5. **smoke run**: every reference operating point of the role in its own isolated child
   process (:func:`vib.isolation.run_isolated`, so a crash or a hang is a FAIL line and not
   the end of ``vib check``): instantiate, initialize, set the inputs, run 10 steps of
   0.01 s, check the outputs at the start and the end; then a **feedthrough probe**: each
   input is nudged without a step, and an output that reacts at the same instant must list
   that input in its ``ModelStructure`` dependencies (else vib's master would evaluate the
   FMU in the wrong order). Without a role, the smoke run sets every numeric input to its start
   value and reads every numeric output (array elements as ``x[i]``), each with the FMI
   function of its type; String / Binary / Clock variables keep their start values;
6. **against fmpy** (``against_fmpy=True``, ``--against-fmpy``): the FMU alone, simulated by
   vib (a one-component architecture, inputs unconnected) and by ``fmpy.simulate_fmu`` on the
   same grid; per output the largest absolute and relative difference, PASS when
   ``|vib - fmpy| <= tolerance * max(1, |fmpy|)`` everywhere, compared in the unit vib
   records (fmpy's values converted from the FMU's declared unit).

Exit codes: 0 conformant, 1 not conformant, 2 unusable input (no such file, unsafe or
malformed archive -- the same checks and messages as ``vib run`` --, unknown role, bad
``--map``, a comparison grid that is no whole number of steps).
"""

from __future__ import annotations

import argparse
import ctypes
import json
import logging
import math
import re
import sys
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vib import check_cli
from vib.archive import (
    DEFAULT_MAX_FILES,
    DEFAULT_MAX_TOTAL_BYTES,
    MiB,
    extracted,
    inspect_archive,
    platform_name,
)
from vib.check_cli import DEFAULT_COMPARISON_STEPS, DEFAULT_TIMEOUT, DEFAULT_TOLERANCE
from vib.errors import FMUCallError, FMULoadError, VibError
from vib.fmu import FMUComponent, ModelInfo, VariableInfo, read_model_info, resolve_element
from vib.isolation import isolation_context, run_isolated
from vib.roles import (
    OperatingPoint,
    Requirement,
    Role,
    RoleReport,
    Status,
    check_role,
    get_role,
)
from vib.units import conversion, parse_unit

__all__ = [
    "DEFAULT_COMPARISON_STEPS",
    "DEFAULT_TIMEOUT",
    "DEFAULT_TOLERANCE",
    "CheckReport",
    "add_check_parser",
    "check_command",
    "check_fmu",
    "comparison_grid",
    "parse_assignments",
]

_log = logging.getLogger(__name__)

#: Smoke run: communication step [s] and steps per operating point.
SMOKE_STEP = 0.01
SMOKE_STEPS = 10
_INSTANCE = "vib_check"

_FEEDTHROUGH = "feedthrough (ModelStructure dependencies)"

_FMI2_FUNCTIONS = (
    "fmi2GetVersion", "fmi2Instantiate", "fmi2FreeInstance", "fmi2SetupExperiment",
    "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
    "fmi2GetReal", "fmi2SetReal", "fmi2DoStep", "fmi2SetDebugLogging",
)  # fmt: skip
_FMI3_FUNCTIONS = (
    "fmi3GetVersion", "fmi3InstantiateCoSimulation", "fmi3FreeInstance",
    "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate",
    "fmi3GetFloat64", "fmi3SetFloat64", "fmi3DoStep", "fmi3SetDebugLogging",
)  # fmt: skip
_FMI2_ME_FUNCTIONS = (
    "fmi2GetVersion", "fmi2Instantiate", "fmi2FreeInstance", "fmi2SetupExperiment",
    "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
    "fmi2GetReal", "fmi2SetReal", "fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives",
    "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2EnterEventMode",
    "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode", "fmi2CompletedIntegratorStep",
)  # fmt: skip
_FMI3_ME_FUNCTIONS = (
    "fmi3GetVersion", "fmi3InstantiateModelExchange", "fmi3FreeInstance",
    "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate",
    "fmi3GetFloat64", "fmi3SetFloat64", "fmi3SetTime", "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates",
    "fmi3EnterEventMode", "fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
)  # fmt: skip
#: FMI types that vib neither connects nor records
_OPAQUE_TYPES = frozenset({"String", "Binary", "Clock"})
_STATE_FUNCTIONS = {
    2: ("fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate"),
    3: ("fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState"),
}


@dataclass(frozen=True, slots=True)
class CheckReport:
    """The conformance report of one FMU.

    Attributes
    ----------
    error
        Set when the input is unusable (exit code 2); the requirements then stop there.
    """

    fmu: Path
    role: str | None
    mapping: Mapping[str, str]
    requirements: tuple[Requirement, ...]
    error: str | None = None
    fmi_version: str | None = None
    model_identifier: str | None = None
    nominal: Mapping[str, float] = field(default_factory=dict)
    parameters: Mapping[str, float | int | bool | str] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """Usable and no requirement failed."""
        return self.error is None and all(r.status != "FAIL" for r in self.requirements)

    @property
    def exit_code(self) -> int:
        """0 conformant, 1 not conformant, 2 unusable input."""
        if self.error is not None:
            return 2
        return 0 if self.passed else 1

    def failures(self) -> tuple[Requirement, ...]:
        """The failed requirements."""
        return tuple(r for r in self.requirements if r.status == "FAIL")

    def counts(self) -> dict[str, int]:
        """Number of requirements per status."""
        c = Counter(r.status for r in self.requirements)
        return {s: c.get(s, 0) for s in ("PASS", "FAIL", "WARN", "SKIP")}

    def verdict(self) -> str:
        """One line: CONFORMANT / NOT CONFORMANT / UNUSABLE."""
        c = self.counts()
        if self.error is not None:
            return f"UNUSABLE: {self.error}"
        tail = f"{c['PASS']} passed, {c['WARN']} warnings, {c['SKIP']} skipped"
        if self.passed:
            return f"CONFORMANT ({tail})"
        return f"NOT CONFORMANT: {c['FAIL']} of {len(self.requirements)} requirements failed ({tail})"

    def failure_text(self) -> str:
        """The failed requirements, one per line, for an assertion message."""
        if self.error is not None:
            return f"{self.fmu}: {self.verdict()}"
        lines = [f"{self.fmu}: {self.verdict()}"]
        lines += [f"  [{r.group}] {r.line()}" for r in self.failures()]
        return "\n".join(lines)

    def to_text(self) -> str:
        """The full human-readable report."""
        head = f"vib check: {self.fmu}"
        lines = [head]
        if self.fmi_version:
            lines.append(f"  FMI {self.fmi_version}, model identifier {self.model_identifier}")
        if self.role:
            mapped = ", ".join(f"{k}={v}" for k, v in self.mapping.items())
            lines.append(f"  role: {self.role}" + (f"; map: {mapped}" if mapped else ""))
        if self.nominal:
            lines.append("  nominal: " + ", ".join(f"{k}={v:g}" for k, v in self.nominal.items()))
        if self.parameters:
            lines.append("  parameters: " + ", ".join(f"{k}={v}" for k, v in self.parameters.items()))
        group = None
        for r in self.requirements:
            if r.group != group:
                group = r.group
                lines += ["", group]
            lines.append("  " + r.line())
        lines += ["", self.verdict()]
        return "\n".join(lines) + "\n"

    def __str__(self) -> str:
        return self.to_text()

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able form (``vib check --json``)."""
        return {
            "fmu": str(self.fmu),
            "fmi_version": self.fmi_version,
            "model_identifier": self.model_identifier,
            "role": self.role,
            "mapping": dict(self.mapping),
            "nominal": dict(self.nominal),
            "parameters": dict(self.parameters),
            "conformant": self.passed,
            "exit_code": self.exit_code,
            "error": self.error,
            "summary": self.counts(),
            "requirements": [
                {"group": r.group, "name": r.name, "status": r.status, "expected": r.expected, "found": r.found}
                for r in self.requirements
            ],
        }


def _fmt_bytes(n: int) -> str:
    return f"{n / MiB:.4g} MiB" if n >= MiB else f"{n / 1024:.1f} kB"


# ---------------------------------------------------------------------------------------
# Stage 2: the model description


def _interface_checks(info: ModelInfo, group: str) -> list[Requirement]:
    """Which interfaces the FMU offers, and how vib runs it."""
    if "cs" in info.interfaces:
        return [Requirement(group, "interface", "PASS", "co-simulation (or model exchange)", info.interface_text)]
    if _model_exchange_available():
        found = f"{info.interface_text} only: vib integrates it over each communication step with its own solver"
    else:
        found = (
            f"{info.interface_text} only: this vib has no model-exchange integrator (vib.model_exchange) "
            "yet, so the FMU cannot run; the smoke run is skipped"
        )
    return [Requirement(group, "interface", "WARN", "co-simulation (or model exchange)", found)]


def _model_exchange_available() -> bool:
    import importlib.util

    return importlib.util.find_spec("vib.model_exchange") is not None


def _sets_in(problem: str) -> tuple[set[str], set[str]] | None:
    """The two name sets of fmpy's 'Expected {a, b} but was {c}' message."""
    m = re.search(r"Expected \{(.*)\} but was \{(.*)\}\.", problem)
    if m is None:
        return None
    return tuple({n.strip() for n in s.split(",") if n.strip()} for s in m.groups())  # type: ignore[return-value]


def _classify_fmpy(problem: str, md: Any, info: ModelInfo | None) -> Status | None:
    """FAIL, WARN, or None (a false alarm about aliases) for one problem of validate_fmu."""
    aliases = {n for n, v in info.variables.items() if v.alias_of is not None} if info is not None else set()
    if problem.startswith("ModelStructure/Outputs must have exactly one entry"):
        if md is None:
            return "FAIL"
        expected = {v.name for v in md.modelVariables if v.causality == "output"}
        listed = [u.variable.name for u in md.outputs]
        if len(listed) == len(set(listed)) and (expected ^ set(listed)) <= aliases:
            return None  # only aliases unlisted: vib treats them as the variable they alias
        return "FAIL"
    if problem.startswith("ModelStructure/InitialUnknowns"):
        sets = _sets_in(problem)
        if sets is not None and (sets[0] ^ sets[1]) <= aliases:
            return None
        return "WARN"  # vib does not use InitialUnknowns
    return "FAIL"


def _model_description_checks(folder: Path, info: ModelInfo | None) -> list[Requirement]:
    from fmpy.model_description import read_model_description
    from fmpy.validation import validate_fmu

    group = "model description"
    reqs: list[Requirement] = []
    problems = validate_fmu(str(folder))
    try:
        md = read_model_description(str(folder), validate=False)
    except Exception as e:  # fmpy raises bare Exception and lxml errors  # noqa: BLE001
        md = None
        unreadable = str(e)
    kept = 0
    for p in problems:
        status = _classify_fmpy(p, md, info)
        if status == "WARN":
            reqs.append(Requirement(group, "fmpy validate_fmu", "WARN", "no problems",
                                    f"{p} (vib does not use InitialUnknowns)"))  # fmt: skip
        elif status == "FAIL":
            reqs.append(Requirement(group, "fmpy validate_fmu", "FAIL", "no problems", p))
        kept += status is not None
    if not kept:
        ignored = len(problems)
        found = "no problems" + (f" (ignored {ignored} about aliases, which vib treats as the variable they alias)"
                                 if ignored else "")  # fmt: skip
        reqs.append(Requirement(group, "fmpy validate_fmu", "PASS", "no problems", found))
    if md is None:
        reqs.append(Requirement(group, "readable by fmpy", "FAIL", "a readable model description", unreadable))
        return reqs
    if info is None:
        return reqs
    reqs += _interface_checks(info, group)
    if info.needs_execution_tool:
        reqs.append(
            Requirement(group, "needsExecutionTool", "WARN", "false (or the exporting tool installed here)",
                        "true: the tool that exported the FMU must be installed where it runs; vib honours "
                        "it when the smoke run below works (a failing smoke run says so)")
        )  # fmt: skip
    else:
        reqs.append(Requirement(group, "needsExecutionTool", "PASS", "false", "false"))
    reqs.append(
        Requirement(group, "instantiation token", "PASS" if info.token else "FAIL",
                    "guid (FMI 2) / instantiationToken (FMI 3)", info.token or "missing")
    )  # fmt: skip
    own = [v for v in info.variables.values() if v.alias_of is None]
    exchanged = [v for v in own if v.causality in ("input", "output")]
    no_unit = [f"{v.name} (line {v.line})" for v in exchanged if v.type == "real" and not v.unit_name]
    reqs.append(
        Requirement(group, "units on real inputs and outputs", "WARN" if no_unit else "PASS",
                    "a unit= on every Real/Float input and output (optional in FMI)",
                    "none on " + ", ".join(no_unit) + ": vib treats them as dimensionless (a role "
                    "demands a unit only where its variable has one)" if no_unit else "all declared")
    )  # fmt: skip
    no_start = [f"{v.name} (line {v.line})" for v in own if v.causality == "input" and v.start is None and not v.shape]
    reqs.append(
        Requirement(group, "start values on inputs", "FAIL" if no_start else "PASS",
                    "a start value on every input",
                    "missing on " + ", ".join(no_start) if no_start else "all present")
    )  # fmt: skip
    listed = {u.variable.name for u in md.outputs}
    outputs = [v.name for v in own if v.causality == "output"]
    unlisted = [n for n in outputs if n not in listed]
    n_alias = sum(1 for v in info.variables.values() if v.alias_of is not None and v.causality == "output")
    reqs.append(
        Requirement(group, "ModelStructure lists every output", "FAIL" if unlisted else "PASS",
                    f"{len(outputs)} outputs listed with their dependencies"
                    + (f" (and {n_alias} aliases, which share their variable's entry)" if n_alias else ""),
                    "not listed: " + ", ".join(unlisted) if unlisted else f"{len(outputs)} listed")
    )  # fmt: skip
    reqs += _type_checks(exchanged, group)
    return reqs


def _type_checks(exchanged: Sequence[VariableInfo], group: str) -> list[Requirement]:
    """What the inputs and outputs are; String/Binary/Clock ones cannot be connected."""
    kinds = Counter(v.fmi_type for v in exchanged)
    arrays = [f"{v.name}[{','.join(map(str, v.shape))}]" for v in exchanged if v.shape]
    found = ", ".join(f"{k}: {n}" for k, n in sorted(kinds.items())) or "no inputs or outputs"
    if arrays:
        found += "; arrays: " + ", ".join(arrays)
    reqs = [Requirement(group, "types of inputs and outputs", "PASS", "FMI variable types", found)]
    opaque = [f"{v.name} ({v.fmi_type})" for v in exchanged if v.fmi_type in _OPAQUE_TYPES]
    if opaque:
        reqs.append(
            Requirement(group, "non-numeric inputs and outputs", "WARN", "numeric variables",
                        ", ".join(opaque) + ": vib cannot connect or record them; they keep their start "
                        "values (connecting one is refused)")
        )  # fmt: skip
    return reqs


# ---------------------------------------------------------------------------------------
# Stage 3: the binary (in a child process: loading runs the library's constructors)


def _functions(major: int, co_simulation: bool) -> tuple[str, ...]:
    """The FMI functions vib calls for a co-simulation or a model-exchange FMU."""
    if co_simulation:
        return _FMI2_FUNCTIONS if major == 2 else _FMI3_FUNCTIONS
    return _FMI2_ME_FUNCTIONS if major == 2 else _FMI3_ME_FUNCTIONS


def _probe_binary(
    fmu: str, binary: str, major: int, with_state: bool, co_simulation: bool = True
) -> tuple[list[str], str]:
    """Load a shared library; return (missing FMI functions, fmiXGetVersion())."""
    context = isolation_context()
    if context is not None:
        context.announce(0, _INSTANCE, fmu)
        context.tracker.instance = 0
    lib = ctypes.CDLL(binary)
    names = list(_functions(major, co_simulation))
    if with_state:
        names += _STATE_FUNCTIONS[major]
    missing = [n for n in names if not hasattr(lib, n)]
    version = ""
    getter = f"fmi{major}GetVersion"
    if getter not in missing:
        fn = getattr(lib, getter)
        fn.restype = ctypes.c_char_p
        fn.argtypes = []
        raw = fn()
        version = raw.decode("utf-8", "replace") if raw else ""
    return missing, version


def _binary_checks(
    fmu: Path, folder: Path, binary: str | None, platforms: Sequence[str], major: int,
    fmi_version: str, with_state: bool, run: Callable[..., Any], co_simulation: bool = True,
    limits: Mapping[str, int] | None = None,
) -> tuple[list[Requirement], bool]:
    group = "binary"
    here = platform_name(major)
    limits = dict(limits or {})
    if binary is None:
        has = ", ".join(platforms) if platforms else "none"
        try:  # the message vib run gives
            inspect_archive(fmu, max_total_bytes=limits.get("max_total_bytes", DEFAULT_MAX_TOTAL_BYTES),
                            max_files=limits.get("max_files", DEFAULT_MAX_FILES))
            refusal = ""
        except FMULoadError as e:
            refusal = f" (vib run: {e})"
        return [Requirement(group, f"binary for this platform ({here})", "FAIL",
                            f"binaries/{here}/<modelIdentifier> shared library",
                            f"missing; platforms in the FMU: {has}{refusal}")], False  # fmt: skip
    reqs = [Requirement(group, f"binary for this platform ({here})", "PASS", binary, "present")]
    try:
        missing, version = run(_probe_binary, str(fmu), str(folder / binary), major, with_state, co_simulation)
    except VibError as e:
        reqs.append(Requirement(group, "loads", "FAIL", "the library loads", str(e)))
        return reqs, False
    except OSError as e:
        reqs.append(Requirement(group, "loads", "FAIL", "the library loads", str(e)))
        return reqs, False
    reqs.append(Requirement(group, "loads", "PASS", "the library loads", "loaded"))
    reqs.append(
        Requirement(group, "exports the FMI functions vib calls", "FAIL" if missing else "PASS",
                    f"{len(_functions(major, co_simulation))} functions"
                    + ("" if co_simulation else " (model exchange)") + (" + FMU state" if with_state else ""),
                    "missing: " + ", ".join(missing) if missing else "all exported")
    )  # fmt: skip
    if version:
        expect = "2.0" if major == 2 else "3."
        ok = version == expect if major == 2 else version.startswith(expect)
        reqs.append(
            Requirement(group, f"fmi{major}GetVersion()", "PASS" if ok else "FAIL",
                        fmi_version if major == 2 else "3.x", version)
        )  # fmt: skip
    return reqs, not missing


# ---------------------------------------------------------------------------------------
# Stage 5: the smoke run (each operating point in its own child process)


@dataclass(frozen=True, slots=True)
class _Plan:
    """A picklable description of one smoke run."""

    fmu: str
    role: Role | None
    resolved: tuple[tuple[str, str], ...]  # role name -> FMU name (present variables only)
    point: int  # index into role.operating_points; -1: start values
    steps: int
    step: float
    parameters: tuple[tuple[str, float | int | bool | str], ...] = ()
    needs_tool: bool = False


def _smoke_reads(info: ModelInfo, var: VariableInfo) -> bool:
    """Whether the smoke run without a role sets / reads a variable.

    A co-simulation FMU: every numeric variable (Real/Float32/Float64, the integers,
    Enumeration, Boolean), scalars and each element of an array, each through the getter of
    its own type, as in a run. A model-exchange-only FMU: scalar Real/Float64 variables (what
    vib's integrator exchanges). The rest (String, Binary, Clock) is passed over: it keeps its
    start values, as in a run where it is not connected.
    """
    if "cs" not in info.interfaces:
        return not var.shape and var.fmi_type in ("Real", "Float64")
    return var.fmi_type not in _OPAQUE_TYPES


def _passed_over(info: ModelInfo, role: Role | None) -> list[str]:
    """Inputs and outputs the smoke run without a role leaves alone."""
    if role is not None:
        return []
    return [
        f"{v.name} ({v.fmi_type}{'[' + ','.join(map(str, v.shape)) + ']' if v.shape else ''})"
        for c in ("input", "output") for v in info.by_causality(c) if not _smoke_reads(info, v)
    ]  # fmt: skip


def _io(plan: _Plan, info: Any) -> tuple[list[str], list[str], dict[str, str]]:
    """Role-named inputs and outputs present in the FMU, and role name -> FMU name.

    Without a role the names are the FMU's, array elements as ``x[i]``.
    """
    names = dict(plan.resolved)
    if plan.role is None:
        ins = [e for v in info.by_causality("input") if _smoke_reads(info, v) for e in v.element_names]
        outs = [e for v in info.by_causality("output") if _smoke_reads(info, v) for e in v.element_names]
        return ins, outs, {n: n for n in (*ins, *outs)}
    ins = [v.name for v in plan.role.inputs if v.name in names]
    outs = [v.name for v in plan.role.outputs if v.name in names]
    return ins, outs, names


def _variable(info: ModelInfo, fmu_name: str) -> tuple[VariableInfo, int]:
    """The variable (alias base) and flat element index of a name (``x`` or ``x[i]``)."""
    return resolve_element(info, fmu_name)


def _to_fmu(info: Any, fmu_name: str, value: float) -> float:
    unit = _variable(info, fmu_name)[0].unit
    return float(unit.from_si(value)) if unit is not None else value


def _to_si(info: Any, fmu_name: str, value: float) -> float:
    unit = _variable(info, fmu_name)[0].unit
    return float(unit.to_si(value)) if unit is not None else value


def _start_of(info: ModelInfo, fmu_name: str) -> float:
    """The start value of a numeric variable or array element as a number (its own unit)."""
    var, k = _variable(info, fmu_name)
    start: object = var.start_values[k] if var.shape and k < len(var.start_values) else var.start
    if isinstance(start, bool):
        return 1.0 if start else 0.0
    return float(start) if isinstance(start, int | float) else 0.0


def _point_inputs(plan: _Plan, info: Any, ins: Sequence[str]) -> dict[str, float]:
    """SI input values: the operating point's, or (no role) the FMU's start values."""
    if plan.role is None or plan.point < 0:
        return {n: _to_si(info, n, _start_of(info, n)) for n in ins}
    values = plan.role.point_inputs(plan.role.operating_points[plan.point])
    return {n: values[n] for n in ins if n in values}


class _Smoke:
    """One instance driven at one operating point (runs inside the child)."""

    def __init__(self, plan: _Plan) -> None:
        self.plan = plan
        self.info = read_model_info(plan.fmu)
        self.ins, self.outs, self.names = _io(plan, self.info)
        self.context = isolation_context()
        if self.context is not None:
            self.context.announce(0, _INSTANCE, plan.fmu)
            self.context.tracker.instance = 0
        self.comp: Any
        if "cs" in self.info.interfaces:
            self.comp = FMUComponent(_INSTANCE, self.info, dict(plan.parameters))
        else:  # model exchange only: vib's integrator (default options), as in a run
            import importlib

            me = importlib.import_module("vib.model_exchange")
            self.comp = me.ModelExchangeComponent(_INSTANCE, self.info, dict(plan.parameters))
        self.port: Any = None

    def tell(self, t: float) -> None:
        """Record the simulated time for a crash report."""
        if self.context is not None:
            self.context.tracker.time = t

    def start(self, inputs: Mapping[str, float]) -> None:
        import numpy as np

        stop = self.plan.steps * self.plan.step
        self.comp.enter_initialization(0.0, stop)
        self.port = self.comp.port([self.names[n] for n in self.ins], [self.names[n] for n in self.outs])
        self.set(inputs)
        self.comp.exit_initialization()
        self._buf = np.zeros(len(self.outs))
        self.tell(0.0)

    def set(self, inputs: Mapping[str, float]) -> None:
        import numpy as np

        values = np.array([_to_fmu(self.info, self.names[n], inputs[n]) for n in self.ins])
        self.port.set(values)

    def get(self) -> dict[str, float]:
        self.port.get(self._buf)
        return {n: _to_si(self.info, self.names[n], float(v)) for n, v in zip(self.outs, self._buf, strict=True)}

    def run_steps(self) -> None:
        for k in range(self.plan.steps):
            t = k * self.plan.step
            self.tell(t)
            self.comp.do_step(t, self.plan.step)
        self.tell(self.plan.steps * self.plan.step)

    def close(self) -> None:
        self.comp.close()


def _smoke_point(plan: _Plan) -> list[Requirement]:
    """Run one operating point; return its requirements (runs in an isolated child)."""
    role = plan.role
    point: OperatingPoint | None = role.operating_points[plan.point] if role is not None and plan.point >= 0 else None
    group = f"smoke: {point.name}" if point is not None else "smoke: start values"
    reqs: list[Requirement] = []
    try:
        smoke = _Smoke(plan)
    except (FMULoadError, FMUCallError) as e:
        return [Requirement(group, "instantiates", "FAIL", "the FMU instantiates", str(e))]
    try:
        inputs = _point_inputs(plan, smoke.info, smoke.ins)
        described = ", ".join(f"{k}={v:g}" for k, v in inputs.items())
        try:
            smoke.start(inputs)
            first = smoke.get()
            smoke.run_steps()
            smoke.set(inputs)
            last = smoke.get()
        except FMUCallError as e:
            reqs.append(Requirement(group, f"runs {plan.steps} steps of {plan.step:g} s",
                                    "FAIL", f"inputs {described} accepted, no FMI error", str(e)))  # fmt: skip
            return reqs
        skipped = _passed_over(smoke.info, role)
        reqs.append(Requirement(group, f"runs {plan.steps} steps of {plan.step:g} s", "PASS",
                                "no FMI error", f"inputs {described or 'none'}"
                                + (f"; passed over: {', '.join(skipped)}" if skipped else "")))  # fmt: skip
        end = plan.steps * plan.step
        bad = [f"{n} = {v} at t={t:g} s" for t, vals in ((0.0, first), (end, last)) for n, v in vals.items()
               if not math.isfinite(v)]  # fmt: skip
        reqs.append(Requirement(group, "outputs are finite", "FAIL" if bad else "PASS",
                                f"finite values of {', '.join(smoke.outs) or 'no outputs'}",
                                "; ".join(bad) if bad else "all finite"))  # fmt: skip
        if point is not None and role is not None:
            nominal = role.nominal_values()
            for chk in point.checks:
                missing = sorted(n for n in chk.names() if n not in smoke.names and n not in nominal)
                if missing:
                    reqs.append(Requirement(group, chk.description, "SKIP", chk.expected(),
                                            f"needs {', '.join(missing)}, which the FMU does not have"))  # fmt: skip
                    continue
                verdicts = []
                ok_all = True
                for t, vals in ((0.0, first), (end, last)):
                    ok, found = chk.judge({**nominal, **inputs, **vals})
                    ok_all = ok_all and ok
                    verdicts.append(f"{found} at t={t:g} s")
                reqs.append(Requirement(group, chk.description, "PASS" if ok_all else "FAIL",
                                        chk.expected(), "; ".join(verdicts)))  # fmt: skip
    finally:
        smoke.close()
    return reqs


def _nudge(plan: _Plan, name: str, value: float) -> float:
    """A perturbation of an input for the feedthrough probe (SI)."""
    scale = abs(value)
    if plan.role is not None:
        for p in plan.role.operating_points:
            scale = max(scale, abs(plan.role.point_inputs(p).get(name, 0.0)))
    return 0.05 * scale if scale > 0 else 1e-3


def _probe_feedthrough(plan: _Plan) -> list[Requirement]:
    """Nudge each input without a step; outputs that react must declare the dependency."""
    group = _FEEDTHROUGH
    try:
        smoke = _Smoke(plan)
    except (FMULoadError, FMUCallError) as e:
        return [Requirement(group, "instantiates", "FAIL", "the FMU instantiates", str(e))]
    reacts: dict[str, list[str]] = {o: [] for o in smoke.outs}
    still: list[str] = []  # inputs not nudged (integers, Booleans, enumerations)
    try:
        inputs = _point_inputs(plan, smoke.info, smoke.ins)
        try:
            smoke.start(inputs)
            base = smoke.get()
            for name in smoke.ins:
                if _variable(smoke.info, smoke.names[name])[0].type != "real":
                    still.append(name)  # integers, Booleans, enumerations: no 5 % nudge
                    continue
                moved = dict(inputs)
                moved[name] = inputs[name] + _nudge(plan, name, inputs[name])
                smoke.set(moved)
                after = smoke.get()
                smoke.set(inputs)
                for o in smoke.outs:
                    if abs(after[o] - base[o]) > 1e-9 * max(1.0, abs(base[o])):
                        reacts[o].append(name)
        except FMUCallError as e:
            return [Requirement(group, "probe", "WARN", "inputs can be nudged by 5 %", f"FMU refused: {e}")]
    finally:
        smoke.close()
    reqs = []
    owner = {k: _variable(smoke.info, v)[0].name for k, v in smoke.names.items()}  # -> FMU variable
    # declared dependencies shown by role name (scalars) or FMU variable name (arrays)
    reverse = {owner[k]: k for k in smoke.ins if smoke.names[k] in smoke.info.variables}
    for o in smoke.outs:
        deps = _variable(smoke.info, smoke.names[o])[0].dependencies
        if deps is None:
            reqs.append(Requirement(group, o, "PASS", "reacts only to declared inputs",
                                    "no dependency list (treated as depending on every input)"))  # fmt: skip
            continue
        declared = {reverse.get(d, d) for d in deps}
        undeclared = [i for i in reacts[o] if owner[i] not in deps]
        found = f"declared: {', '.join(sorted(declared)) or 'none'}; reacts to: {', '.join(reacts[o]) or 'none'}"
        unprobed = [i for i in still if owner[i] in deps]
        if unprobed:
            found += f" (not nudged, not real: {', '.join(unprobed)})"
        reqs.append(Requirement(group, o, "FAIL" if undeclared else "PASS",
                                "reacts at the same instant only to inputs listed in its dependencies",
                                found + (f"; undeclared: {', '.join(undeclared)}" if undeclared else "")))  # fmt: skip
    return reqs


def _isolated_runner(timeout: float | None) -> Callable[..., Any]:
    def run(fn: Callable[..., Any], *args: Any) -> Any:
        return run_isolated(fn, *args, timeout=timeout)

    return run


def _in_process(fn: Callable[..., Any], *args: Any) -> Any:
    return fn(*args)


def _did_not_run(r: Requirement) -> bool:
    """A smoke-run failure that means the FMU did not run (not a wrong value)."""
    return r.name in ("instantiates", "completes") or r.name.startswith("runs ")


def _smoke_checks(plan: _Plan, run: Callable[..., Any], group: str, probe: bool) -> list[Requirement]:
    try:
        reqs: list[Requirement] = run(_smoke_point, plan)
    except VibError as e:  # crash, timeout, memory
        reqs = [Requirement(group, "completes", "FAIL", "the operating point runs to the end", str(e))]
    else:
        if probe:
            try:
                reqs += run(_probe_feedthrough, plan)
            except VibError as e:
                reqs.append(Requirement(_FEEDTHROUGH, "completes", "FAIL",
                                        "the probe runs to the end", str(e)))  # fmt: skip
    if plan.needs_tool and any(r.status == "FAIL" and _did_not_run(r) for r in reqs):
        reqs.append(Requirement(group, "needsExecutionTool", "FAIL", "the exporting tool installed where vib runs",
                                'the FMU declares needsExecutionTool="true" and failed to run: is the tool '
                                "that exported it installed here?"))  # fmt: skip
    return reqs


# ---------------------------------------------------------------------------------------
# Stage 6 (``--against-fmpy``): the FMU alone, stepped by vib and by fmpy.simulate_fmu

_AGAINST = "against fmpy"
_INSTANCE_ALONE = "fmu"


@dataclass(frozen=True, slots=True)
class _Comparison:
    """A picklable description of one ``--against-fmpy`` run."""

    fmu: str
    start: float
    stop: float
    step: float
    tolerance: float
    parameters: tuple[tuple[str, float | int | bool | str], ...] = ()
    model_exchange: bool = False


def comparison_grid(
    info: ModelInfo, start: float | None = None, stop: float | None = None, step: float | None = None
) -> tuple[float, float, float]:
    """The grid of ``--against-fmpy``: the given values, else the FMU's default experiment.

    Without a default experiment: start 0 s, stop start + 1 s (as fmpy), and
    :data:`DEFAULT_COMPARISON_STEPS` steps.

    Raises
    ------
    VibError
        stop not after start, a step that is not positive, or an interval that is not a whole
        number of steps (vib steps on a fixed grid).
    """
    t0 = start if start is not None else info.default_start if info.default_start is not None else 0.0
    te = stop if stop is not None else info.default_stop if info.default_stop is not None else t0 + 1.0
    if te <= t0:
        msg = f"--against-fmpy: stop time {te:g} s is not after start time {t0:g} s (give --start/--stop)"
        raise VibError(msg)
    h = step if step is not None else info.default_step if info.default_step is not None else (
        (te - t0) / DEFAULT_COMPARISON_STEPS
    )  # fmt: skip
    if not (h > 0 and math.isfinite(h)):
        msg = f"--against-fmpy: the step must be positive (got {h:g} s)"
        raise VibError(msg)
    n = round((te - t0) / h)
    if n < 1 or abs(t0 + n * h - te) > 1e-9 * max(1.0, abs(te), abs(t0)):
        source = "--step" if step is not None else "the default experiment's stepSize"
        msg = (
            f"--against-fmpy: [{t0:g}, {te:g}] s is not a whole number of steps of {h:g} s (from {source}); "
            "give a --step that divides it"
        )
        raise VibError(msg)
    return float(t0), float(te), float(h)


def _compared_outputs(info: ModelInfo) -> list[VariableInfo]:
    """The outputs both tools can record: numeric, not aliases."""
    return [v for v in info.by_causality("output") if v.fmi_type not in _OPAQUE_TYPES]


def _run_vib(plan: _Comparison) -> Any:
    """Simulate the FMU alone with vib: one component, every input at its start value."""
    import tempfile

    # lazy: only --against-fmpy simulates; `vib check` alone imports neither pydantic nor fmpy
    from vib.manifest import load_architecture
    from vib.simulation import simulate

    manifest = {
        "name": "vib-check-against-fmpy",
        "description": "vib check --against-fmpy: the FMU alone",
        "grid": {"start": plan.start, "stop": plan.stop, "step": plan.step},
        "components": {
            _INSTANCE_ALONE: {"fmu": str(Path(plan.fmu).resolve()), "unconnected": "allow",
                              "parameters": dict(plan.parameters)},
        },
    }  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="vib-check-") as tmp:
        path = Path(tmp) / "alone.yaml"
        path.write_text(json.dumps(manifest, indent=2))  # JSON is YAML
        return simulate(load_architecture(path))


def _run_fmpy(plan: _Comparison, names: Sequence[str]) -> Any:
    from fmpy import simulate_fmu

    return simulate_fmu(
        plan.fmu, validate=False, start_time=plan.start, stop_time=plan.stop, output_interval=plan.step,
        fmi_type="ModelExchange" if plan.model_exchange else "CoSimulation",
        start_values=dict(plan.parameters), output=list(names),
    )  # fmt: skip


def _in_vib_unit(values: Any, var: VariableInfo, vib_unit: str) -> tuple[Any, str]:
    """fmpy's values (the FMU's unit) in the unit vib recorded the column in, and how."""
    import numpy as np

    values = np.asarray(values, dtype=np.float64)
    if vib_unit == var.unit_name or (not vib_unit and not var.unit_name):
        return values, ""
    if var.unit is None:
        msg = f"vib records it in '{vib_unit}' but the FMU's unit '{var.unit_name}' is not understood"
        raise VibError(msg)
    a, b = conversion(var.unit, parse_unit(vib_unit or "1"))
    return a * values + b, f"; fmpy's values converted from {var.unit_name} to {vib_unit}"


@dataclass(frozen=True, slots=True)
class _VibSide:
    """What the comparison needs of vib's run (picklable, from an isolated child)."""

    time: Any
    columns: tuple[str, ...]
    units: tuple[str, ...]
    values: Any
    terminated: Mapping[str, Any] | None

    def signal(self, name: str) -> Any:
        return self.values[:, self.columns.index(name)]


def _vib_side(plan: _Comparison) -> _VibSide | str:
    """vib's run of the FMU alone, or vib's error message (runs in an isolated child)."""
    try:
        r = _run_vib(plan)
    except VibError as e:
        return str(e)
    return _VibSide(r.time, tuple(r.columns), tuple(r.units), r.values, getattr(r, "terminated", None))


#: A logger that lives as long as the process, for fmpy's FMI 2 logger proxy (see below).
_FMPY_LOGGER: list[Any] = []


def _fmpy_log(env: Any, instance: bytes, status: int, category: bytes, message: bytes) -> None:
    text = (message or b"").decode("utf-8", "replace")
    _log.debug("fmpy: %s [%s] %s", (instance or b"?").decode("utf-8", "replace"), status, text)


def _steady_fmi2_logger() -> None:
    """Point fmpy's process-wide FMI 2 logger proxy at a logger that is never freed.

    fmpy formats FMI 2 log messages in a native proxy with ONE process-wide target: the
    logger of the last ``addLoggerProxy`` call. vib's instances make their own logger the
    target and free it when they close; ``fmpy.simulate_fmu`` without a logger then logs
    through that freed target (a crash when the FMU logs). Re-targeting first avoids it.
    """
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
    from fmpy.logging import addLoggerProxy

    if not _FMPY_LOGGER:
        _FMPY_LOGGER.append(fmi2CallbackLoggerTYPE(_fmpy_log))
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _FMPY_LOGGER[0]
    addLoggerProxy(ctypes.byref(callbacks))  # stores the logger's address, not the struct


def _fmpy_side(plan: _Comparison, names: Sequence[str]) -> Any:
    """fmpy's result (a structured array), or its error as text (runs in an isolated child)."""
    try:
        _steady_fmi2_logger()
        return _run_fmpy(plan, names)
    except Exception as e:  # fmpy raises bare Exception and FMICallException  # noqa: BLE001
        return f"{type(e).__name__}: {e}"


def _against_fmpy(plan: _Comparison, run: Callable[..., Any] = _in_process) -> list[Requirement]:
    """Simulate with fmpy, then with vib, each in its own isolated child; compare per output.

    Two children keep the two tools apart (fmpy's FMI 2 logger proxy is process-wide, see
    :func:`_steady_fmi2_logger`, which makes one process safe too).
    """
    import numpy as np

    group = _AGAINST
    info = read_model_info(plan.fmu)
    outputs = _compared_outputs(info)
    n = round((plan.stop - plan.start) / plan.step)
    kind = "ModelExchange" if plan.model_exchange else "CoSimulation"
    setup = f"[{plan.start:g}, {plan.stop:g}] s in {n} steps of {plan.step:g} s, inputs at their start values"
    reqs: list[Requirement] = []
    try:
        ref = run(_fmpy_side, plan, [v.name for v in outputs])
    except VibError as e:  # crash, timeout
        ref = str(e)
    try:
        mine = run(_vib_side, plan)
    except VibError as e:
        mine = str(e)
    if isinstance(mine, str):
        return [Requirement(group, "vib simulates the FMU alone", "FAIL", setup, mine)]
    if isinstance(ref, str):
        return [Requirement(group, f"fmpy.simulate_fmu ({kind})", "FAIL", setup, ref)]
    t_ref = np.asarray(ref["time"], dtype=np.float64)
    if mine.terminated is not None:
        # the FMU asked to terminate: vib ends at the last consistent point before the request,
        # fmpy where it stopped (FMI 3 may complete the step; fmpy may record the end twice);
        # compare on vib's realised grid
        end = float(mine.time[-1])
        fmpy_end = float(t_ref[-1]) if len(t_ref) else plan.start
        keep = np.flatnonzero(t_ref <= end + 1e-9 * max(1.0, abs(plan.stop)))
        _times, first = np.unique(np.round(t_ref[keep] / plan.step), return_index=True)
        rows = keep[first]
        ref = ref[rows]
        t_ref = t_ref[rows]
        reqs.append(Requirement(
            group, "termination request", "WARN", "the FMU runs to the stop time",
            f"{mine.terminated['instance']} asked to terminate in the step from t={end:g} s "
            f"(it reached t={mine.terminated['fmu_time']:g} s); vib ends at t={end:g} s, fmpy at "
            f"t={fmpy_end:g} s; compared up to t={end:g} s",
        ))
    same_grid = len(t_ref) == len(mine.time) and bool(
        np.all(np.abs(t_ref - mine.time) <= 1e-9 * max(1.0, abs(plan.stop)))
    )
    reqs.append(
        Requirement(group, f"vib and fmpy.simulate_fmu ({kind}) on one grid", "PASS" if same_grid else "FAIL",
                    setup, f"{len(mine.time)} points each" if same_grid else
                    f"vib: {len(mine.time)} points up to t={mine.time[-1]:g} s; fmpy: {len(t_ref)} points up "
                    f"to t={t_ref[-1]:g} s")
    )  # fmt: skip
    if not same_grid:
        return reqs
    units = dict(zip(mine.columns, mine.units, strict=True))
    expected = f"|vib - fmpy| <= {plan.tolerance:g} * max(1, |fmpy|) at every point"
    for var in outputs:
        column = np.asarray(ref[var.name], dtype=np.float64).reshape(len(t_ref), -1)
        for k, element in enumerate(var.element_names):
            key = f"{_INSTANCE_ALONE}.{element}"
            if key not in units:
                reqs.append(Requirement(group, element, "SKIP", expected,
                                        f"not recorded by vib ({var.fmi_type} {var.causality})"))  # fmt: skip
                continue
            try:
                theirs, how = _in_vib_unit(column[:, k], var, units[key])
            except (VibError, ValueError) as e:
                reqs.append(Requirement(group, element, "FAIL", expected, str(e)))
                continue
            ours = mine.signal(key)
            same = (ours == theirs) | (np.isnan(ours) & np.isnan(theirs))  # NaN or inf in both: equal
            with np.errstate(invalid="ignore"):
                diff = np.where(same, 0.0, np.abs(ours - theirs))
            scale = np.maximum(1.0, np.abs(theirs))
            worst = int(np.argmax(np.where(np.isnan(diff), np.inf, diff / scale)))
            nonzero = np.abs(theirs) > 0
            rel = float(np.max(diff[nonzero] / np.abs(theirs[nonzero]))) if nonzero.any() else 0.0
            finite = bool(np.all(np.isfinite(diff)))
            ok = finite and bool(np.all(diff <= plan.tolerance * scale))
            unit = f" {units[key]}" if units[key] else ""
            found = (
                f"max |difference| {float(np.max(diff)):.3g}{unit}, max relative {rel:.3g}"
                f" (worst at t={mine.time[worst]:g} s: vib {ours[worst]:.17g}, fmpy {theirs[worst]:.17g}){how}"
            )
            reqs.append(Requirement(group, element, "PASS" if ok else "FAIL", expected, found))
    if not outputs:
        reqs.append(Requirement(group, "outputs", "SKIP", expected, "the FMU has no numeric outputs"))
    return reqs


# ---------------------------------------------------------------------------------------


def _alias_view(info: ModelInfo) -> ModelInfo:
    """``info`` with every alias standing for the variable it aliases (under its own name)."""
    import dataclasses

    variables = {
        name: dataclasses.replace(info.base(name), name=name, alias_of=v.alias_of, line=v.line)
        if v.alias_of is not None else v
        for name, v in info.variables.items()
    }  # fmt: skip
    return dataclasses.replace(info, variables=variables)


def _check_role(info: ModelInfo, role: Role, mapping: Mapping[str, str]) -> RoleReport:
    """:func:`vib.roles.check_role`, with aliases, arrays and model-exchange FMUs handled."""
    import dataclasses

    report = check_role(_alias_view(info), role, mapping)
    names = dict(report.resolved)
    reqs = []
    for r in report.requirements:
        if r.name == "co-simulation" and "cs" not in info.interfaces:
            r = dataclasses.replace(r, status="WARN", expected="a <CoSimulation> interface (or model exchange)",
                                    found=f"{info.interface_text} only")  # fmt: skip
        rv_name = r.name.split(" ")[1] if r.name.startswith(("input ", "output ")) else None
        fmu_name = names.get(rv_name) if rv_name is not None else None
        if fmu_name is not None and r.status != "FAIL":
            var = info.variables[fmu_name]
            if var.alias_of is not None:
                r = dataclasses.replace(r, found=f"{r.found} (alias of {var.alias_of})")
            if info.base(fmu_name).shape:
                shape = ",".join(map(str, info.base(fmu_name).shape))
                r = dataclasses.replace(r, status="FAIL", found=f"an array [{shape}] (line {var.line}); "
                                        "a role variable is a scalar")  # fmt: skip
                del names[rv_name]  # type: ignore[arg-type]
        reqs.append(r)
    return dataclasses.replace(report, requirements=tuple(reqs), resolved=names)


def check_fmu(
    fmu: str | Path,
    role: str | Role | None = None,
    mapping: Mapping[str, str] | None = None,
    *,
    nominal: Mapping[str, float] | None = None,
    parameters: Mapping[str, float | int | bool | str] | None = None,
    timeout: float | None = DEFAULT_TIMEOUT,
    isolate: bool = True,
    steps: int = SMOKE_STEPS,
    step: float = SMOKE_STEP,
    max_total_bytes: int = DEFAULT_MAX_TOTAL_BYTES,
    max_files: int = DEFAULT_MAX_FILES,
    against_fmpy: bool = False,
    start: float | None = None,
    stop: float | None = None,
    interval: float | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
) -> CheckReport:
    """Check an FMU: archive, model description, binary, role contract, smoke run.

    Parameters
    ----------
    fmu
        The ``.fmu`` file.
    role
        A role name (:func:`vib.roles.role_names`) or :class:`~vib.roles.Role`; ``None``
        checks the FMU on its own (smoke run at the start values).
    mapping
        Role variable name -> FMU variable name.
    nominal
        Overrides of the role's nominal values (e.g. ``{"V_nom": 540.0}``).
    parameters
        Start values for the FMU's parameters in the smoke run (its own units).
    timeout
        Wall-clock limit per isolated child [s] (``None``: none).
    isolate
        Run the binary probe and the smoke run in child processes (default); ``False`` runs
        them in this process (faster, but a crashing FMU takes the caller down).
    steps, step
        Smoke run: number of steps and step size [s] per operating point.
    against_fmpy
        Also simulate the FMU alone with vib and with ``fmpy.simulate_fmu`` (co-simulation)
        and compare every output (group "against fmpy"): PASS when
        ``|vib - fmpy| <= tolerance * max(1, |fmpy|)`` at every communication point, in the
        unit vib records the output in (fmpy's values converted to it).
    start, stop, interval
        Grid of the comparison [s]; default: the FMU's default experiment
        (:func:`comparison_grid`).
    tolerance
        Of the comparison (default :data:`DEFAULT_TOLERANCE`).

    Returns
    -------
    CheckReport
        ``.passed``, ``.exit_code``, ``.to_text()``, ``.to_dict()``.

    Raises
    ------
    VibError
        An unknown role or nominal name, or a comparison grid that does not fit (a usage
        error, not a property of the FMU).
    """
    path = Path(fmu)
    if not (tolerance >= 0 and math.isfinite(tolerance)):
        msg = f"--tolerance must be a non-negative number (got {tolerance!r})"
        raise VibError(msg)
    mapping = dict(mapping or {})
    the_role = get_role(role) if role is not None else None
    if the_role is not None and nominal:
        the_role = the_role.with_nominal(**nominal)
    elif nominal:
        msg = "nominal values need a role (--role)"
        raise VibError(msg)
    role_name = the_role.name if the_role is not None else None
    params = dict(parameters or {})
    reqs: list[Requirement] = []
    identity: dict[str, str] = {}

    def done(error: str | None = None) -> CheckReport:
        order = {"archive": 0, "model description": 1, "binary": 2, _FEEDTHROUGH: 5, _AGAINST: 6}
        ordered = sorted(reqs, key=lambda r: order.get(r.group, 3 if r.group.startswith("role") else 4))
        return CheckReport(
            fmu=path, role=role_name, mapping=mapping, requirements=tuple(ordered), error=error,
            fmi_version=identity.get("fmi_version"), model_identifier=identity.get("model_identifier"),
            nominal=dict(nominal or {}), parameters=params,
        )  # fmt: skip

    try:
        archive = inspect_archive(path, max_total_bytes=max_total_bytes, max_files=max_files, require_binary=False)
    except FMULoadError as e:
        return done(str(e))
    reqs.append(
        Requirement("archive", "safe to extract", "PASS",
                    f"no unsafe entries, <= {_fmt_bytes(max_total_bytes)}, <= {max_files} files",
                    f"{archive.files} files, {_fmt_bytes(archive.total_bytes)}")
    )  # fmt: skip
    identity.update(fmi_version=archive.fmi_version, model_identifier=archive.model_identifier)
    run = _isolated_runner(timeout) if isolate else _in_process

    try:
        with extracted(path, max_total_bytes=max_total_bytes, max_files=max_files, require_binary=False) as folder:
            info: ModelInfo | None
            try:
                info = read_model_info(path)
            except FMULoadError as e:
                info = None
                unreadable = str(e)
            reqs += _model_description_checks(folder, info)
            if info is None:
                reqs.append(Requirement("model description", "readable by vib", "FAIL",
                                        "a model description vib can read", unreadable))  # fmt: skip
                return done()
            binary_reqs, loads = _binary_checks(
                path, folder, archive.binary, archive.platforms, archive.major, archive.fmi_version,
                info.can_get_set_state, run, "cs" in info.interfaces,
                {"max_total_bytes": max_total_bytes, "max_files": max_files},
            )
            reqs += binary_reqs
    except FMULoadError as e:  # extraction failed after the checks passed (corrupt data)
        return done(str(e))
    for name in params:
        var = info.variables.get(name)
        ok = var is not None and var.causality == "parameter"
        reqs.append(
            Requirement("smoke", f"--parameter {name}", "PASS" if ok else "FAIL", "a parameter of the FMU",
                        f"causality '{var.causality}'" if var is not None and not ok
                        else "present" if ok else "no such variable")
        )  # fmt: skip
    if any(r.group == "smoke" and r.status == "FAIL" for r in reqs):
        return done()
    resolved: dict[str, str] = {}
    if the_role is not None:
        report = _check_role(info, the_role, mapping)
        reqs += report.requirements
        resolved = dict(report.resolved)
    elif mapping:
        reqs.append(Requirement("role", "--map", "WARN", "a --role to map onto", "ignored without --role"))
    if not loads:
        reqs.append(Requirement("smoke", "smoke run", "SKIP", "a binary that loads", "not run"))
        return done()
    if "cs" not in info.interfaces and not _model_exchange_available():
        reqs.append(Requirement("smoke", "smoke run", "SKIP", "an interface vib can run",
                                f"not run: {info.interface_text} only, and this vib has no model-exchange "
                                "integrator yet"))  # fmt: skip
        return done()
    runnable = [-1]
    if the_role is not None:
        runnable = []
        for i, point in enumerate(the_role.operating_points):
            absent = [n for n in point.requires if n not in resolved]
            if absent:
                reqs.append(Requirement(f"smoke: {point.name}", "operating point", "SKIP", point.description,
                                        f"needs {', '.join(absent)}, which the FMU does not have"))  # fmt: skip
            else:
                runnable.append(i)
    # the feedthrough probe runs at the first operating point away from rest, if any
    probe_at = runnable[1] if len(runnable) > 1 else (runnable[0] if runnable else None)
    for i in runnable:
        plan = _Plan(str(path), the_role, tuple(resolved.items()), i, steps, step, tuple(params.items()),
                     info.needs_execution_tool)  # fmt: skip
        group = f"smoke: {the_role.operating_points[i].name}" if the_role is not None else "smoke: start values"
        reqs += _smoke_checks(plan, run, group, probe=i == probe_at)
    if against_fmpy:
        reqs += _comparison(info, run, start, stop, interval, tolerance, params)
    return done()


def _comparison(
    info: ModelInfo, run: Callable[..., Any], start: float | None, stop: float | None,
    interval: float | None, tolerance: float, params: Mapping[str, float | int | bool | str],
) -> list[Requirement]:
    """The ``--against-fmpy`` requirements (in an isolated child)."""
    t0, te, h = comparison_grid(info, start, stop, interval)
    plan = _Comparison(str(info.path), t0, te, h, tolerance, tuple(params.items()), "cs" not in info.interfaces)
    return _against_fmpy(plan, run)


# ---------------------------------------------------------------------------------------
# Command line


def parse_assignments(items: Sequence[str], what: str) -> dict[str, str]:
    """Parse ``NAME=VALUE`` arguments (``--map``, ``--nominal``).

    Raises
    ------
    VibError
        ``--map 'x': expected ROLE_VARIABLE=FMU_VARIABLE``, or a name given twice.
    """
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not key or not value:
            msg = f"{what} {item!r}: expected NAME=VALUE"
            raise VibError(msg)
        if key in out:
            msg = f"{what} {item!r}: {key!r} is given twice"
            raise VibError(msg)
        out[key] = value
    return out


def _nominal_values(items: Sequence[str]) -> dict[str, float]:
    out = {}
    for key, value in parse_assignments(items, "--nominal").items():
        try:
            out[key] = float(value)
        except ValueError:
            msg = f"--nominal {key}={value}: expected a number in SI units"
            raise VibError(msg) from None
    return out


def _parameter_value(text: str) -> float | int | bool | str:
    """A ``--parameter`` value: an int, a float, true/false, or else the text itself."""
    lowered = text.lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _comparison_options(args: argparse.Namespace) -> None:
    """Refuse ``--start/--stop/--step/--tolerance`` without ``--against-fmpy``."""
    given = [f"--{k}" for k in ("start", "stop", "step") if getattr(args, k) is not None]
    if args.tolerance != DEFAULT_TOLERANCE:
        given.append("--tolerance")
    if given and not args.against_fmpy:
        msg = f"{', '.join(given)}: only with --against-fmpy"
        raise VibError(msg)


def check_command(args: argparse.Namespace) -> int:
    """The ``vib check`` subcommand: print the report; return the exit code (0, 1, 2)."""
    try:
        _comparison_options(args)
        mapping = parse_assignments(args.map or [], "--map")
        nominal = _nominal_values(args.nominal or [])
        parameters = {k: _parameter_value(v) for k, v in parse_assignments(args.parameter or [], "--parameter").items()}
        report = check_fmu(
            args.fmu, args.role, mapping, nominal=nominal, parameters=parameters, timeout=args.timeout,
            against_fmpy=args.against_fmpy, start=args.start, stop=args.stop, interval=args.step,
            tolerance=args.tolerance,
        )
    except VibError as e:
        if args.json:
            print(json.dumps({"fmu": str(args.fmu), "error": str(e), "exit_code": 2, "conformant": False}, indent=2))
        print(f"vib check: error: {e}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        print(report.to_text(), end="")
    if report.error is not None:
        print(f"vib check: error: {report.error}", file=sys.stderr)
    return report.exit_code


def add_check_parser(subparsers: Any) -> None:
    """Add the ``check`` subcommand (parser: :mod:`vib.check_cli`, handler: :func:`check_command`)."""
    check_cli.add_check_parser(subparsers, check_command)
