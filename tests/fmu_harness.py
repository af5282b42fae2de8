"""Tiny test-side driver for one reference FMU instance over fmpy (FMI 2 and 3 alike).

Used by every component test::

    with Harness(built_fmus["Engine", 2], parameters={"k_P": 0.003}) as h:
        h.set(P_shaft=1e5, mdot_bleed=0.5)
        (delta,) = h.get("mdot_fuel_delta")
        h.step(0.1)

Every FMI call that returns a status worse than Warning raises
:class:`vib.errors.FMUCallError` carrying the FMI function name and the FMU's last log
message; all log messages are kept in :attr:`Harness.log`.
"""

from __future__ import annotations

import csv
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Any

from ctypes import byref

import fmpy
from fmpy import fmi2, fmi3
from fmpy.fmi1 import FMICallException
from fmpy.logging import addLoggerProxy as add_logger_proxy

from vib.errors import FMUCallError
from vib.fmu_build import build_fmu, source_root


FMUs = dict[tuple[str, int], Path]
"""Type of the ``built_fmus`` fixture: ``{(component name, FMI version): .fmu path}``."""


def instantiate(path: Path, parameters: dict[str, float] | None = None) -> None:
    """Instantiate, set the parameters, initialize, terminate and free (for error tests)."""
    with Harness(path, parameters=parameters):
        pass


def reference_rows(name: str) -> list[dict[str, str]]:
    """Rows of ``fmus/<name>/<name>_ref.csv`` (hand-derived reference points), as strings."""
    with (source_root() / name / f"{name}_ref.csv").open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


class LazyFMUs(dict[tuple[str, int], Path]):
    """``{(name, fmi_version): path}`` that builds a reference FMU the first time it is asked.

    Each FMU is built at most once per session, into ``out_dir``; a component whose sources
    do not build makes only its own tests fail, with the FMUBuildError message.
    """

    def __init__(self, out_dir: Path) -> None:
        super().__init__()
        self.out_dir = out_dir

    def __missing__(self, key: tuple[str, int]) -> Path:
        name, version = key
        path = build_fmu(source_root() / name, version, self.out_dir)
        self[key] = path
        return path


class Harness:
    """One initialized Co-Simulation instance of an FMU, as a context manager.

    Parameters
    ----------
    path : pathlib.Path
        The .fmu file.
    parameters : dict of str to float, optional
        Parameter values set before initialization (in Instantiated mode).
    start : float
        Start time [s].
    stop : float, optional
        Stop time [s] passed to the FMU (defined stop time) when given.
    initialize : bool
        If False, stop after instantiation (FMI 2: and setupExperiment); call
        :meth:`initialize` later. Lets tests exercise the call sequence.
    instance_name : str
        Instance name given to the FMU.
    debug_logging : bool
        Turn on the FMU's debug logging (informational messages).
    """

    def __init__(
        self,
        path: Path,
        parameters: dict[str, float] | None = None,
        start: float = 0.0,
        *,
        stop: float | None = None,
        initialize: bool = True,
        instance_name: str = "under_test",
        debug_logging: bool = False,
    ) -> None:
        self.path = Path(path)
        self.parameters = dict(parameters or {})
        self.start = start
        self.stop = stop
        self.instance_name = instance_name
        self.debug_logging = debug_logging
        self._auto_initialize = initialize
        self.log: list[str] = []
        """Every message the FMU logged, in order."""
        self.log_records: list[tuple[int, str, str]] = []
        """Every log call as (status, category, message)."""
        self.model_description = fmpy.read_model_description(str(self.path))
        self.fmi_version = int(self.model_description.fmiVersion[0])
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.fmu: Any = None
        self._unzipdir: str | None = None
        self._logger: Callable[..., None] | None = None
        self._callbacks: Any = None
        self._initialized = False
        self._segment_start = start
        self._segment_step = 0.0
        self._segment_steps = 0
        self.time = start
        """Current communication point [s]: segment start + n*h while h is constant."""

    # ---- life cycle ---------------------------------------------------------------------

    def __enter__(self) -> Harness:
        self._unzipdir = tempfile.mkdtemp(prefix="vib-harness-")
        fmpy.extract(str(self.path), self._unzipdir)
        self._logger = self._make_logger()
        try:
            self.fmu = self._instantiate()
            if self.fmi_version == 2:
                self.call("setupExperiment", startTime=self.start, stopTime=self.stop)
            if self.parameters:
                self.set(**self.parameters)
            if self._auto_initialize:
                self.initialize()
        except BaseException:
            self._free()
            raise
        return self

    def _instantiate(self) -> Any:
        """Instantiate with our instance name and logger (fmpy.instantiate_fmu cannot name it)."""
        cs = self.model_description.coSimulation
        args = {
            "guid": self.model_description.guid,
            "unzipDirectory": self._unzipdir,
            "modelIdentifier": cs.modelIdentifier,
            "instanceName": self.instance_name,
        }
        if self.fmi_version == 2:
            callbacks = fmi2.fmi2CallbackFunctions()
            callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(self._logger)
            callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
            callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmpy.free)
            # native proxy: formats the variadic FMI 2 message before it reaches Python
            add_logger_proxy(byref(callbacks))
            self._callbacks = callbacks
            fmu = fmi2.FMU2Slave(**args)
            fmu.instantiate(callbacks=callbacks, loggingOn=self.debug_logging)
        else:
            fmu = fmi3.FMU3Slave(**args)
            fmu.instantiate(loggingOn=self.debug_logging, logMessage=self._logger)
        return fmu

    def initialize(self) -> None:
        """Enter and exit initialization mode."""
        if self.fmi_version == 2:
            self.call("enterInitializationMode")
        else:
            self.call("enterInitializationMode", startTime=self.start, stopTime=self.stop)
        self.call("exitInitializationMode")
        self._initialized = True

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        try:
            if self._initialized and self.fmu is not None:
                self.call("terminate")
        finally:
            self._free()

    def _free(self) -> None:
        if self.fmu is not None:
            self.fmu.freeInstance()
            self.fmu = None
        if self._unzipdir is not None:
            shutil.rmtree(self._unzipdir, ignore_errors=True)
            self._unzipdir = None

    def _make_logger(self) -> Callable[..., None]:
        def text(value: bytes | str | None) -> str:
            if value is None:
                return ""
            return value.decode("utf-8", "replace") if isinstance(value, bytes) else value

        if self.fmi_version == 2:

            def logger2(
                env: object, name: bytes, status: int, category: bytes, message: bytes
            ) -> None:
                self._record(status, text(category), text(message))

            return logger2

        def logger3(env: object, status: int, category: bytes, message: bytes) -> None:
            self._record(status, text(category), text(message))

        return logger3

    def _record(self, status: int, category: str, message: str) -> None:
        self.log.append(message)
        self.log_records.append((int(status), category, message))

    # ---- calls ---------------------------------------------------------------------------

    def call(self, method: str, *args: Any, **kwargs: Any) -> Any:
        """Call an fmpy FMU method; a status worse than Warning raises FMUCallError."""
        try:
            return getattr(self.fmu, method)(*args, **kwargs)
        except FMICallException as e:
            raise FMUCallError(
                self.instance_name,
                e.function,
                int(e.status),
                time=self.time,
                fmu=self.path.name,
                log=self.log[-1] if self.log else None,
            ) from e

    def vr(self, name: str) -> int:
        """Value reference of a variable."""
        return int(self.variables[name].valueReference)

    def set(self, **values: float) -> None:
        """Set variables by name (inputs any time; parameters before initialization)."""
        vrs = [self.vr(n) for n in values]
        data = [float(v) for v in values.values()]
        if self.fmi_version == 2:
            self.call("setReal", vrs, data)
        else:
            self.call("setFloat64", vrs, data)

    def get(self, *names: str) -> tuple[float, ...]:
        """Get variables by name."""
        vrs = [self.vr(n) for n in names]
        values = self.call("getReal" if self.fmi_version == 2 else "getFloat64", vrs)
        return tuple(float(v) for v in values)

    def get1(self, name: str) -> float:
        """Get one variable by name."""
        return self.get(name)[0]

    def step(self, h: float) -> None:
        """Do one communication step of size h from the current time.

        Time is kept as segment start + n*h while h stays the same, as the FMU does.
        """
        self.do_step(self.time, h)
        if h != self._segment_step:
            self._segment_start = self.time
            self._segment_step = h
            self._segment_steps = 0
        self._segment_steps += 1
        self.time = self._segment_start + self._segment_steps * h

    def do_step(self, t: float, h: float) -> None:
        """Raw doStep(t, h) without touching the harness clock."""
        self.call("doStep", t, h)

    # ---- FMU state --------------------------------------------------------------------------

    def get_state(self) -> Any:
        """Save the FMU state (opaque handle)."""
        return self.call("getFMUstate" if self.fmi_version == 2 else "getFMUState")

    def set_state(self, state: Any) -> None:
        """Restore a saved FMU state."""
        self.call("setFMUstate" if self.fmi_version == 2 else "setFMUState", state)

    def free_state(self, state: Any) -> None:
        """Free a saved FMU state."""
        self.call("freeFMUstate" if self.fmi_version == 2 else "freeFMUState", state)

    def serialize(self, state: Any) -> bytes:
        """Serialize a saved FMU state to bytes."""
        return bytes(
            self.call("serializeFMUstate" if self.fmi_version == 2 else "serializeFMUState", state)
        )

    def deserialize(self, data: bytes) -> Any:
        """Deserialize bytes into a new FMU state handle."""
        return self.call(
            "deSerializeFMUstate" if self.fmi_version == 2 else "deserializeFMUState", data
        )
