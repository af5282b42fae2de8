"""``vib check FMU [--role ROLE]``: tell a supplier precisely whether their FMU will work in vib.

The check runs in stages; each stage adds requirements (PASS / FAIL / WARN / SKIP, with what
was expected and what was found) to a :class:`CheckReport`:

1. **archive**: opened with the checks of :mod:`vib.archive` (no unsafe paths or links,
   size and file-count limits, model description present and well-formed, FMI 2.0 / 3.0);
   an archive that fails here is *unusable input* (exit code 2);
2. **model description**: ``fmpy.validate_fmu`` plus vib's own rules (co-simulation
   interface, no execution tool, a unit on every real input and output, a start value on
   every input, every output listed in ``ModelStructure``, instantiation token present,
   inputs and outputs of type Real/Float64);
3. **binary**: a binary for this platform exists, loads (in a child process) and exports
   the FMI functions vib calls;
4. **role** (with ``--role``): :func:`vib.roles.check_role` after ``--map`` renaming;
5. **smoke run**: every reference operating point of the role in its own isolated child
   process (:func:`vib.isolation.run_isolated`, so a crash or a hang is a FAIL line and not
   the end of ``vib check``): instantiate, initialize, set the inputs, run 10 steps of
   0.01 s, check the outputs at the start and the end; then a **feedthrough probe**: each
   input is nudged without a step, and an output that reacts at the same instant must list
   that input in its ``ModelStructure`` dependencies (else vib's master would evaluate the
   FMU in the wrong order). Without a role, the smoke run uses the start values.

Exit codes: 0 conformant, 1 not conformant, 2 unusable input (no such file, unsafe or
malformed archive, unknown role, bad ``--map``).
"""

from __future__ import annotations

import argparse
import ctypes
import json
import logging
import math
import sys
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vib.archive import (
    DEFAULT_MAX_FILES,
    DEFAULT_MAX_TOTAL_BYTES,
    MiB,
    extracted,
    inspect_archive,
    platform_name,
)
from vib.errors import FMUCallError, FMULoadError, VibError
from vib.roles import (
    OperatingPoint,
    Requirement,
    Role,
    check_role,
    get_role,
    role_names,
)

__all__ = [
    "CheckReport",
    "add_check_parser",
    "check_command",
    "check_fmu",
    "parse_assignments",
]

_log = logging.getLogger(__name__)

#: Smoke run: communication step [s] and steps per operating point.
SMOKE_STEP = 0.01
SMOKE_STEPS = 10
#: Default wall-clock limit per isolated smoke child [s].
DEFAULT_TIMEOUT = 60.0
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


def _model_description_checks(folder: Path) -> list[Requirement]:
    from fmpy.model_description import read_model_description
    from fmpy.validation import validate_fmu

    group = "model description"
    reqs: list[Requirement] = []
    problems = validate_fmu(str(folder))
    if problems:
        reqs += [Requirement(group, "fmpy validate_fmu", "FAIL", "no problems", p) for p in problems]
    else:
        reqs.append(Requirement(group, "fmpy validate_fmu", "PASS", "no problems", "no problems"))
    try:
        md = read_model_description(str(folder), validate=False)
    except Exception as e:  # fmpy raises bare Exception and lxml errors  # noqa: BLE001
        reqs.append(Requirement(group, "readable by fmpy", "FAIL", "a readable model description", str(e)))
        return reqs
    cs = md.coSimulation
    reqs.append(
        Requirement(group, "co-simulation interface", "PASS" if cs is not None else "FAIL",
                    "a <CoSimulation> element", "present" if cs is not None else
                    "none (model-exchange-only FMUs are not supported)")
    )  # fmt: skip
    if cs is not None:
        tool = bool(cs.needsExecutionTool)
        reqs.append(
            Requirement(group, "needsExecutionTool", "FAIL" if tool else "PASS", "false",
                        "true (vib cannot provide the authoring tool)" if tool else "false")
        )  # fmt: skip
    token = md.guid or md.instantiationToken
    reqs.append(
        Requirement(group, "instantiation token", "PASS" if token else "FAIL",
                    "guid (FMI 2) / instantiationToken (FMI 3)", token or "missing")
    )  # fmt: skip
    exchanged = [v for v in md.modelVariables if v.causality in ("input", "output")]
    real = {"Real", "Float64", "Float32"}
    no_unit = [
        f"{v.name} (line {v.sourceline})"
        for v in exchanged
        if v.type in real and not (v.unit or (v.declaredType is not None and getattr(v.declaredType, "unit", None)))
    ]
    reqs.append(
        Requirement(group, "units declared on real inputs and outputs", "FAIL" if no_unit else "PASS",
                    "a unit= on every Real/Float64 input and output",
                    "missing on " + ", ".join(no_unit) if no_unit else "all declared")
    )  # fmt: skip
    no_start = [f"{v.name} (line {v.sourceline})" for v in md.modelVariables if v.causality == "input" and v.start is None]
    reqs.append(
        Requirement(group, "start values on inputs", "FAIL" if no_start else "PASS",
                    "a start value on every input",
                    "missing on " + ", ".join(no_start) if no_start else "all present")
    )  # fmt: skip
    listed = {u.variable.name for u in md.outputs}
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    unlisted = [n for n in outputs if n not in listed]
    reqs.append(
        Requirement(group, "ModelStructure lists every output", "FAIL" if unlisted else "PASS",
                    f"{len(outputs)} outputs listed with their dependencies",
                    "not listed: " + ", ".join(unlisted) if unlisted else f"{len(listed)} listed")
    )  # fmt: skip
    other = [f"{v.name} ({v.type})" for v in exchanged if v.type not in real]
    if other:
        reqs.append(
            Requirement(group, "exchanged types", "WARN", "Real/Float64 inputs and outputs",
                        "vib leaves these at their start values: " + ", ".join(other))
        )  # fmt: skip
    return reqs


# ---------------------------------------------------------------------------------------
# Stage 3: the binary (in a child process: loading runs the library's constructors)


def _probe_binary(fmu: str, binary: str, major: int, with_state: bool) -> tuple[list[str], str]:
    """Load a shared library; return (missing FMI functions, fmiXGetVersion())."""
    from vib.isolation import isolation_context

    context = isolation_context()
    if context is not None:
        context.announce(0, _INSTANCE, fmu)
        context.tracker.instance = 0
    lib = ctypes.CDLL(binary)
    names = list(_FMI2_FUNCTIONS if major == 2 else _FMI3_FUNCTIONS)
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
    fmi_version: str, with_state: bool, run: Callable[..., Any],
) -> tuple[list[Requirement], bool]:
    group = "binary"
    here = platform_name(major)
    if binary is None:
        has = ", ".join(platforms) if platforms else "none"
        return [Requirement(group, f"binary for this platform ({here})", "FAIL",
                            f"binaries/{here}/<modelIdentifier> shared library",
                            f"missing; platforms in the FMU: {has}")], False  # fmt: skip
    reqs = [Requirement(group, f"binary for this platform ({here})", "PASS", binary, "present")]
    try:
        missing, version = run(_probe_binary, str(fmu), str(folder / binary), major, with_state)
    except VibError as e:
        reqs.append(Requirement(group, "loads", "FAIL", "the library loads", str(e)))
        return reqs, False
    except OSError as e:
        reqs.append(Requirement(group, "loads", "FAIL", "the library loads", str(e)))
        return reqs, False
    reqs.append(Requirement(group, "loads", "PASS", "the library loads", "loaded"))
    reqs.append(
        Requirement(group, "exports the FMI functions vib calls", "FAIL" if missing else "PASS",
                    f"{len(_FMI2_FUNCTIONS if major == 2 else _FMI3_FUNCTIONS)} functions"
                    + (" + FMU state" if with_state else ""),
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


def _io(plan: _Plan, info: Any) -> tuple[list[str], list[str], dict[str, str]]:
    """Role-named inputs and outputs present in the FMU, and role name -> FMU name."""
    names = dict(plan.resolved)
    if plan.role is None:
        ins = [v.name for v in info.by_causality("input") if v.type == "real"]
        outs = [v.name for v in info.by_causality("output") if v.type == "real"]
        return ins, outs, {n: n for n in (*ins, *outs)}
    ins = [v.name for v in plan.role.inputs if v.name in names]
    outs = [v.name for v in plan.role.outputs if v.name in names]
    return ins, outs, names


def _to_fmu(info: Any, fmu_name: str, value: float) -> float:
    unit = info.variables[fmu_name].unit
    return float(unit.from_si(value)) if unit is not None else value


def _to_si(info: Any, fmu_name: str, value: float) -> float:
    unit = info.variables[fmu_name].unit
    return float(unit.to_si(value)) if unit is not None else value


def _point_inputs(plan: _Plan, info: Any, ins: Sequence[str]) -> dict[str, float]:
    """SI input values: the operating point's, or (no role) the FMU's start values."""
    if plan.role is None or plan.point < 0:
        out = {}
        for n in ins:
            start = info.variables[n].start
            value = float(start) if isinstance(start, int | float) and not isinstance(start, bool) else 0.0
            out[n] = _to_si(info, n, value)
        return out
    values = plan.role.point_inputs(plan.role.operating_points[plan.point])
    return {n: values[n] for n in ins if n in values}


class _Smoke:
    """One instance driven at one operating point (runs inside the child)."""

    def __init__(self, plan: _Plan) -> None:
        from vib.fmu import FMUComponent, read_model_info
        from vib.isolation import isolation_context

        self.plan = plan
        self.info = read_model_info(plan.fmu)
        self.ins, self.outs, self.names = _io(plan, self.info)
        self.context = isolation_context()
        if self.context is not None:
            self.context.announce(0, _INSTANCE, plan.fmu)
            self.context.tracker.instance = 0
        self.comp = FMUComponent(_INSTANCE, self.info, dict(plan.parameters))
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
        reqs.append(Requirement(group, f"runs {plan.steps} steps of {plan.step:g} s", "PASS",
                                "no FMI error", f"inputs {described}"))  # fmt: skip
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
    try:
        inputs = _point_inputs(plan, smoke.info, smoke.ins)
        try:
            smoke.start(inputs)
            base = smoke.get()
            for name in smoke.ins:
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
    for o in smoke.outs:
        deps = smoke.info.variables[smoke.names[o]].dependencies
        reverse = {v: k for k, v in smoke.names.items()}
        if deps is None:
            reqs.append(Requirement(group, o, "PASS", "reacts only to declared inputs",
                                    "no dependency list (treated as depending on every input)"))  # fmt: skip
            continue
        declared = {reverse.get(d, d) for d in deps}
        undeclared = [i for i in reacts[o] if i not in declared]
        found = f"declared: {', '.join(sorted(declared)) or 'none'}; reacts to: {', '.join(reacts[o]) or 'none'}"
        reqs.append(Requirement(group, o, "FAIL" if undeclared else "PASS",
                                "reacts at the same instant only to inputs listed in its dependencies",
                                found + (f"; undeclared: {', '.join(undeclared)}" if undeclared else "")))  # fmt: skip
    return reqs


def _isolated_runner(timeout: float | None) -> Callable[..., Any]:
    from vib.isolation import run_isolated

    def run(fn: Callable[..., Any], *args: Any) -> Any:
        return run_isolated(fn, *args, timeout=timeout)

    return run


def _in_process(fn: Callable[..., Any], *args: Any) -> Any:
    return fn(*args)


def _smoke_checks(plan: _Plan, run: Callable[..., Any], group: str, probe: bool) -> list[Requirement]:
    try:
        reqs: list[Requirement] = run(_smoke_point, plan)
    except VibError as e:  # crash, timeout, memory
        return [Requirement(group, "completes", "FAIL", "the operating point runs to the end", str(e))]
    if probe:
        try:
            reqs += run(_probe_feedthrough, plan)
        except VibError as e:
            reqs.append(Requirement(_FEEDTHROUGH, "completes", "FAIL",
                                    "the probe runs to the end", str(e)))  # fmt: skip
    return reqs


# ---------------------------------------------------------------------------------------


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

    Returns
    -------
    CheckReport
        ``.passed``, ``.exit_code``, ``.to_text()``, ``.to_dict()``.

    Raises
    ------
    VibError
        An unknown role or nominal name (a usage error, not a property of the FMU).
    """
    path = Path(fmu)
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
        order = {"archive": 0, "model description": 1, "binary": 2, _FEEDTHROUGH: 5}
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
            reqs += _model_description_checks(folder)
            from vib.fmu import read_model_info

            try:
                info = read_model_info(path)
            except FMULoadError as e:
                reqs.append(Requirement("model description", "readable by vib", "FAIL",
                                        "a co-simulation model description vib can read", str(e)))  # fmt: skip
                return done()
            binary_reqs, loads = _binary_checks(
                path, folder, archive.binary, archive.platforms, archive.major, archive.fmi_version,
                info.can_get_set_state, run,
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
        report = check_role(info, the_role, mapping)
        reqs += report.requirements
        resolved = dict(report.resolved)
    elif mapping:
        reqs.append(Requirement("role", "--map", "WARN", "a --role to map onto", "ignored without --role"))
    if not loads:
        reqs.append(Requirement("smoke", "smoke run", "SKIP", "a binary that loads", "not run"))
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
        plan = _Plan(str(path), the_role, tuple(resolved.items()), i, steps, step, tuple(params.items()))
        group = f"smoke: {the_role.operating_points[i].name}" if the_role is not None else "smoke: start values"
        reqs += _smoke_checks(plan, run, group, probe=i == probe_at)
    return done()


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


def check_command(args: argparse.Namespace) -> int:
    """The ``vib check`` subcommand: print the report; return the exit code (0, 1, 2)."""
    try:
        mapping = parse_assignments(args.map or [], "--map")
        nominal = _nominal_values(args.nominal or [])
        parameters = {k: _parameter_value(v) for k, v in parse_assignments(args.parameter or [], "--parameter").items()}
        report = check_fmu(
            args.fmu, args.role, mapping, nominal=nominal, parameters=parameters, timeout=args.timeout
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
    """Add the ``check`` subcommand to the CLI's subparsers (handler: :func:`check_command`)."""
    p = subparsers.add_parser(
        "check",
        help="check a (supplier) FMU: archive, model description, binary, role contract, smoke run",
        description="Check an FMU and print a conformance report. Exit code 0: conformant, "
        "1: not conformant, 2: unusable input.",
        epilog="roles: " + ", ".join(role_names()),
    )
    p.add_argument("fmu", type=Path, help="path to an .fmu file")
    p.add_argument("--role", default=None, help="role contract to check against (see the list below)")
    p.add_argument(
        "--map", action="append", default=[], metavar="ROLE_VAR=FMU_VAR",
        help="the FMU's name for a role variable (repeatable), e.g. --map V_bus=Vdc",
    )
    p.add_argument(
        "--nominal", action="append", default=[], metavar="NAME=VALUE",
        help="override a nominal value of the role in SI (repeatable), e.g. --nominal V_nom=540",
    )
    p.add_argument(
        "--parameter", action="append", default=[], metavar="NAME=VALUE",
        help="start value of an FMU parameter for the smoke run (repeatable)",
    )
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument(
        "--timeout", type=float, default=DEFAULT_TIMEOUT,
        help=f"wall-clock limit per smoke-run process [s] (default {DEFAULT_TIMEOUT:g})",
    )
    p.set_defaults(handler=check_command)

