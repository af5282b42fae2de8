"""Every exception vib raises.

Each error stores structured fields and builds a compiler-style message in ``__init__``:
where, then what, then expected/got. The CLI prints ``str(error)`` for any :class:`VibError`
and exits 2; any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "AlgebraicLoopError",
    "CriteriaError",
    "FMUBuildError",
    "FMUCallError",
    "FMULoadError",
    "ManifestError",
    "NonFiniteValueError",
    "Problem",
    "ProfileError",
    "StepDiscardedError",
    "StudyError",
    "UnitError",
    "VibError",
    "WiringError",
]


class VibError(Exception):
    """Base class of every error vib raises on purpose."""


@dataclass(frozen=True, slots=True)
class Problem:
    """One problem found in an input file: where it is and what is wrong.

    ``str()`` gives ``file:line: field: message``; parts that are unknown are left out.
    """

    message: str
    path: str | None = None
    line: int | None = None
    loc: str | None = None

    def __str__(self) -> str:
        where = ""
        if self.path is not None:
            where = self.path
            if self.line is not None:
                where += f":{self.line}"
            where += ": "
        field = f"{self.loc}: " if self.loc else ""
        return f"{where}{field}{self.message}"


def _join(problems: Sequence[Problem]) -> str:
    if len(problems) == 1:
        return str(problems[0])
    lines = [f"{len(problems)} problems:"]
    lines += [f"  {p}" for p in problems]
    return "\n".join(lines)


class ManifestError(VibError, ValueError):
    """An architecture manifest is invalid; lists every problem found at once."""

    def __init__(self, problems: Sequence[Problem]) -> None:
        self.problems = tuple(problems)
        super().__init__(_join(self.problems))


class WiringError(VibError, ValueError):
    """Components, nodes and connections do not form a valid system."""

    def __init__(self, problems: Sequence[Problem | str]) -> None:
        self.problems = tuple(p if isinstance(p, Problem) else Problem(p) for p in problems)
        body = _join(self.problems)
        super().__init__(body if body.startswith("wiring") else f"wiring: {body}")


class ProfileError(VibError, ValueError):
    """A flight profile file or its sidecar is invalid; ``problems`` lists every problem.

    One problem: ``ProfileError(message, path=, row=, column=)``, whose ``problems`` is that one
    :class:`Problem` (``str()`` of either gives ``path: row N: column 'x': message``). Several,
    collected in one stage: :meth:`from_problems`.
    """

    def __init__(
        self,
        message: str,
        *,
        path: str | Path | None = None,
        row: int | None = None,
        column: str | None = None,
        problems: Sequence[Problem] = (),
    ) -> None:
        self.path = None if path is None else str(path)
        self.row = row
        self.column = column
        where = []
        if row is not None:
            where.append(f"row {row}")
        if column is not None:
            where.append(f"column '{column}'")
        self.problems = tuple(problems) or (
            Problem(message, path=self.path, loc=": ".join(where) or None),
        )
        prefix = ": ".join([self.path, *where] if self.path is not None else where)
        super().__init__(f"{prefix}: {message}" if prefix else message)

    @classmethod
    def from_problems(cls, errors: Sequence[ProfileError]) -> ProfileError:
        """One error listing the problems of ``errors`` (itself if there is one)."""
        if len(errors) == 1:
            return errors[0]
        problems = [p for e in errors for p in e.problems]
        return cls(_join(problems), problems=problems)


class UnitError(VibError, ValueError):
    """A unit string cannot be parsed, or two units cannot be converted."""


class FMULoadError(VibError):
    """An FMU file cannot be opened, extracted, read or instantiated."""

    def __init__(self, path: str | Path, message: str) -> None:
        self.path = str(path)
        super().__init__(f"{self.path}: {message}")


class FMUBuildError(VibError):
    """A reference FMU could not be compiled or packaged."""

    def __init__(self, component: str, message: str) -> None:
        self.component = component
        super().__init__(f"building FMU '{component}': {message}")


class FMUCallError(VibError):
    """An FMI function returned a status worse than Warning."""

    def __init__(
        self,
        instance: str,
        fmi_function: str,
        status: int | str,
        *,
        time: float | None = None,
        fmu: str | None = None,
        log: str | None = None,
        detail: str | None = None,
    ) -> None:
        self.instance = instance
        self.fmi_function = fmi_function
        self.status = status
        self.time = time
        self.fmu = fmu
        self.log = log
        status_name = _STATUS_NAMES.get(status, str(status)) if isinstance(status, int) else status
        who = f"{instance} ({fmu})" if fmu else instance
        at = f" at t={time:.6f} s" if time is not None else ""
        msg = f"{who}{at}: {fmi_function} returned {status_name}"
        if detail:
            msg += f"; {detail}"
        if log:
            msg += f'; FMU log: "{log}"'
        super().__init__(msg)


_STATUS_NAMES = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}


class StepDiscardedError(FMUCallError):
    """An FMU discarded a step (status Discard); vib does not retry with a smaller step."""


class TerminationRequested(VibError):
    """An FMU asked to end the simulation (FMI 2: ``fmi2Discard`` from ``fmi2DoStep`` with
    ``fmi2Terminated`` true; FMI 3: ``terminateSimulation`` from ``fmi3DoStep``).

    Not a failure: the engines catch it, end the run at the last consistent communication
    point and record ``terminated`` in the result.
    """

    def __init__(self, instance: str, time: float, fmu_time: float, reason: str | None) -> None:
        self.instance = instance
        self.time = time
        self.fmu_time = fmu_time
        self.reason = reason
        super().__init__(
            f"{instance} requested to terminate the simulation in the step from t={time:.6f} s"
            + (f': "{reason}"' if reason else "")
        )


class AlgebraicLoopError(VibError):
    """An algebraic loop did not converge at a communication point."""

    def __init__(
        self,
        loop: str,
        time: float,
        residual: float,
        iterations: int,
        *,
        detail: str | None = None,
    ) -> None:
        self.loop = loop
        self.time = time
        self.residual = residual
        self.iterations = iterations
        msg = (
            f"algebraic loop [{loop}] at t={time:.6f} s did not converge: "
            f"residual {residual:.3e} after {iterations} iterations"
        )
        if detail:
            msg += f" ({detail})"
        super().__init__(msg)


class CriteriaError(VibError, ValueError):
    """Power criteria cannot be computed from the given signal or window."""


class StudyError(VibError):
    """A comparison study is misconfigured, or a run of it failed."""


class NonFiniteValueError(VibError):
    """A signal became NaN or infinite at a communication point."""

    def __init__(self, instance: str, variables: Sequence[str], time: float) -> None:
        self.instance = instance
        self.variables = tuple(variables)
        self.time = time
        super().__init__(
            f"{instance} at t={time:.6f} s: non-finite value(s): {', '.join(self.variables)}"
        )


class ReportError(VibError):
    """A report, table or figure cannot be written (e.g. the file exists without --force)."""


def _who(instance: str | None, fmu: str | None, fallback: str) -> str:
    if instance is None:
        return fallback
    return f"FMU {instance} ({fmu})" if fmu else f"FMU {instance}"


def _near(time: float | None) -> str:
    if time is None:  # no time information (not a simulation)
        return ""
    if math.isnan(time):  # the FMUs were being loaded or initialized
        return " before the first communication point"
    return f" near t={time:.6f} s"


class RunTimeoutError(VibError):
    """An isolated run did not finish within its wall-clock limit; the child was killed."""

    def __init__(
        self,
        timeout: float,
        time: float | None,
        *,
        instance: str | None = None,
        fmu: str | None = None,
        what: str = "isolated run",
    ) -> None:
        self.timeout = timeout
        self.time = time
        self.instance = instance
        self.fmu = fmu
        who = _who(instance, fmu, what)
        if time is None:
            last = ""
        elif math.isnan(time):
            last = " (before the first communication point)"
        else:
            last = f" (last simulated time t={time:.6f} s)"
        super().__init__(
            f"{who} did not return within the wall-clock timeout of {timeout:g} s{last}; "
            "the process was killed"
        )


class FMUCrashError(VibError):
    """The child process of an isolated run died (signal or exit) without a result."""

    def __init__(
        self,
        instance: str | None,
        fmu: str | None,
        *,
        signal: int | None = None,
        exit_code: int | None = None,
        time: float | None = None,
        what: str = "isolated run",
        detail: str | None = None,
    ) -> None:
        import signal as _signal

        self.instance = instance
        self.fmu = fmu
        self.signal = signal
        self.exit_code = exit_code
        self.time = time
        who = _who(instance, fmu, what)
        if signal is not None:
            try:
                name = _signal.Signals(signal).name
            except ValueError:
                name = "unknown signal"
            how = f"crashed with signal {signal} ({name})"
        else:
            how = f"ended its process with exit code {exit_code} without a result"
        msg = f"{who} {how}{_near(time)}"
        if detail:
            msg += f"; {detail}"
        super().__init__(msg)


class MemoryLimitError(VibError):
    """An isolated run exceeded its memory limit (MemoryError in the child)."""

    def __init__(
        self,
        limit_mb: int,
        time: float | None,
        *,
        instance: str | None = None,
        fmu: str | None = None,
        what: str = "isolated run",
        detail: str | None = None,
    ) -> None:
        self.limit_mb = limit_mb
        self.time = time
        self.instance = instance
        self.fmu = fmu
        msg = f"{_who(instance, fmu, what)} exceeded the memory limit of {limit_mb} MB{_near(time)}"
        if detail:
            msg += f" ({detail})"
        super().__init__(msg)


__all__ += ["FMUCrashError", "MemoryLimitError", "RunTimeoutError"]
