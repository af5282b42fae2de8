"""Stage 2, model exchange: an FMI 2.0 / 3.0 Model Exchange FMU as a co-simulation component.

:class:`ModelExchangeComponent` meets the same :class:`vib.fmu.Component` protocol as
:class:`vib.fmu.FMUComponent`: the master sets inputs and reads outputs at every
communication point (repeatedly inside an algebraic loop) and calls ``do_step(t, h)``. Over
each step [t, t+h] the component integrates the FMU's continuous states with a proper solver
and handles the FMU's events as the FMI 2.0 / 3.0 Model Exchange state machine prescribes:

* **solvers**: CVode (BDF, Newton with a dense difference-quotient Jacobian) through fmpy's
  bundled SUNDIALS (``fmpy.sundials``), the default; scipy's ``BDF``, ``Radau``, ``LSODA`` and
  ``RK45`` stepped one step at a time (``method:`` option);
* **time events**: the step is split at ``nextEventTime``, which is reached exactly;
* **state events**: after every accepted solver step the event indicators are evaluated at the
  new point; when the domain of one changes (FMI: ``z > 0`` versus ``z <= 0``, relative to the
  last event) the earliest change is located by bisection on the solver's own interpolant to
  :data:`EVENT_TIME_TOLERANCE` and the event is handled at the first point after it;
* **step events**: ``CompletedIntegratorStep`` after every accepted step (when the FMU needs
  it), ``enterEventMode = true`` starts an event there;
* **event iteration**: ``EnterEventMode``, then ``NewDiscreteStates`` (FMI 2) /
  ``UpdateDiscreteStates`` (FMI 3) until no new discrete states are needed,
  ``EnterContinuousTimeMode``; new continuous states are read back and the solver restarted;
  ``terminateSimulation = true`` raises :class:`vib.errors.TerminationRequested`, which the
  engines turn into a clean end of the run (see
  :meth:`ModelExchangeComponent._termination_requested`);
* **inputs**: held over the step (``inputs: hold``, default) or extrapolated linearly from the
  last two communication points (``inputs: extrapolate``; discrete inputs are always held). A
  change of a discrete input starts an event at once; a continuous input that jumps at a
  communication point and moves an event indicator to its other domain is a state event at
  that point.

Direct-feedthrough outputs: between steps the FMU sits in continuous-time mode at the
communication point with its states there; setting inputs then reading outputs evaluates the
output equations for those inputs, so repeated set/get at one instant (the loop solver) are
consistent and repeatable.
"""

from __future__ import annotations

import ctypes
import logging
import math
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal, Protocol

import numpy as np
import numpy.typing as npt

from vib.errors import (
    FMUCallError,
    FMULoadError,
    StepDiscardedError,
    TerminationRequested,
    VibError,
)
from vib.fmu import (
    FMI2_LOGS,
    LogBook,
    ModelInfo,
    extracted_description,
    fmi2_logger,
    fmi3_access_name,
    fmpy_class,
    free_fmu,
    release_extraction,
    run_extract,
    shared_extraction,
)

__all__ = ["EVENT_TIME_TOLERANCE", "IntegratorOptions", "ModelExchangeComponent"]

_log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]
Method = Literal["cvode", "bdf", "radau", "lsoda", "rk45"]

#: State events are located to this time interval (relative to max(1, |t|)) [1].
EVENT_TIME_TOLERANCE = 1e-12
#: Two instants closer than this (relative to max(1, |t|)) are the same instant [1].
SAME_INSTANT = 1e-12
#: Limits against runaway models (Zeno behaviour, a model that never settles its events).
MAX_EVENT_ITERATIONS = 1000
MAX_EVENTS_PER_STEP = 10_000
MAX_SOLVER_STEPS_PER_STEP = 500_000
#: Events kept in :attr:`ModelExchangeComponent.events`.
EVENT_LOG = 10_000

_SCIPY = {"bdf": "BDF", "radau": "Radau", "lsoda": "LSODA", "rk45": "RK45"}


@dataclass(frozen=True, slots=True)
class IntegratorOptions:
    """How a model-exchange component integrates (the manifest's ``integrator:``).

    Attributes
    ----------
    method
        ``cvode`` (default), ``bdf``, ``radau``, ``lsoda`` or ``rk45``.
    rtol
        Relative tolerance [1]; ``None``: the FMU's ``DefaultExperiment/@tolerance``, else 1e-6.
    atol
        Absolute tolerance [state unit]; ``None``: ``rtol`` times each state's nominal value.
    max_step
        Largest solver step [s]; ``None``: only the communication step bounds it.
    inputs
        ``hold`` (default) or ``extrapolate``.
    """

    method: Method = "cvode"
    rtol: float | None = None
    atol: float | None = None
    max_step: float | None = None
    inputs: Literal["hold", "extrapolate"] = "hold"


class _OptionsLike(Protocol):
    @property
    def method(self) -> str: ...
    @property
    def rtol(self) -> float | None: ...
    @property
    def atol(self) -> float | None: ...
    @property
    def max_step(self) -> float | None: ...
    @property
    def inputs(self) -> str: ...


def _same(a: float, b: float) -> bool:
    """Whether two (finite) instants are the same up to rounding."""
    return math.isfinite(a) and math.isfinite(b) and abs(a - b) <= SAME_INSTANT * max(1.0, abs(a), abs(b))


# ---------------------------------------------------------------------------------------
# Solvers: restart at (t0, x0) with a stop time, take one step, interpolate inside it


class _Stepper(Protocol):
    t: float

    def restart(self, t0: float, x0: FloatArray, t_stop: float) -> None: ...
    def extend(self, t_stop: float) -> None: ...
    def step(self) -> float: ...
    def state(self) -> FloatArray: ...
    def interpolate(self, t: float) -> FloatArray: ...
    def close(self) -> None: ...


class _NoStates:
    """An FMU without continuous states: 'integration' jumps to the stop time."""

    def __init__(self) -> None:
        self.t = 0.0
        self._stop = 0.0
        self._x = np.empty(0)

    def restart(self, t0: float, x0: FloatArray, t_stop: float) -> None:
        self.t = t0
        self._stop = t_stop

    def extend(self, t_stop: float) -> None:
        self._stop = t_stop

    def step(self) -> float:
        self.t = self._stop
        return self.t

    def state(self) -> FloatArray:
        return self._x

    def interpolate(self, t: float) -> FloatArray:
        return self._x

    def close(self) -> None:
        return None


class _ScipyStepper:
    """scipy.integrate's OdeSolver classes, stepped one step at a time."""

    def __init__(self, method: str, fun: Callable[[float, FloatArray], FloatArray],
                 rtol: float, atol: FloatArray, max_step: float) -> None:
        from scipy import integrate

        self._cls = getattr(integrate, _SCIPY[method])
        self._fun = fun
        self._rtol = rtol
        self._atol = atol
        self._max_step = max_step
        self._solver: Any = None
        self.t = 0.0
        self.method = method

    def restart(self, t0: float, x0: FloatArray, t_stop: float) -> None:
        self._solver = self._cls(self._fun, t0, np.array(x0, dtype=np.float64), t_stop,
                                 rtol=self._rtol, atol=self._atol, max_step=self._max_step)
        self.t = t0

    def extend(self, t_stop: float) -> None:
        # an OdeSolver's end point is fixed: continue with a new one from where it stands
        self.restart(self.t, self.state(), t_stop)

    def step(self) -> float:
        solver = self._solver
        try:
            message = solver.step()
        except (ValueError, ArithmeticError) as e:
            msg = f"scipy {self._cls.__name__} failed at t={solver.t:.9g} s: {e}"
            raise _SolverFailure(msg) from e
        if solver.status == "failed":
            msg = f"scipy {self._cls.__name__} failed at t={solver.t:.9g} s: {message}"
            raise _SolverFailure(msg)
        self.t = float(solver.t)
        return self.t

    def state(self) -> FloatArray:
        y: FloatArray = np.asarray(self._solver.y, dtype=np.float64)
        return y

    def interpolate(self, t: float) -> FloatArray:
        y: FloatArray = np.asarray(self._solver.dense_output()(t), dtype=np.float64)
        return y

    def close(self) -> None:
        self._solver = None


class _SolverFailure(Exception):
    """Raised by a stepper; turned into an FMUCallError naming the instance."""


class _CVodeStepper:
    """CVode (BDF, dense direct linear solver) from fmpy's SUNDIALS, in one-step mode."""

    def __init__(self, nx: int, fun: Callable[[float, Any, Any, Any], int],
                 rtol: float, atol: FloatArray, max_step: float) -> None:
        from fmpy.sundials import cvode as cv
        from fmpy.sundials import (
            cvode_ls,
            nvector_serial,
            sundials_context,
            sundials_types,
            sunlinsol_dense,
            sunmatrix_dense,
        )
        from fmpy.sundials.libraries import sundials_core, sundials_cvode

        self._cv = cv
        self._nv = nvector_serial
        self.t = 0.0
        self._nx = nx
        self._core = sundials_core
        ctx = sundials_types.SUNContext()
        self._check(sundials_context.SUNContext_Create(sundials_types.SUN_COMM_NULL, ctypes.byref(ctx)), "SUNContext_Create")
        self._ctx = ctx
        self._y = nvector_serial.N_VNew_Serial(nx, ctx)
        self._tmp = nvector_serial.N_VNew_Serial(nx, ctx)
        self._abstol = nvector_serial.N_VNew_Serial(nx, ctx)
        self._py = np.ctypeslib.as_array(nvector_serial.NV_DATA_S(self._y), (nx,))
        self._ptmp = np.ctypeslib.as_array(nvector_serial.NV_DATA_S(self._tmp), (nx,))
        np.ctypeslib.as_array(nvector_serial.NV_DATA_S(self._abstol), (nx,))[:] = atol
        self._mem = cv.CVodeCreate(cv.CV_BDF, ctx)
        self._rhs = cv.CVRhsFn(fun)  # kept alive as long as CVode may call it
        self._errors: list[str] = []

        def on_error(line: int, func: bytes, file: bytes, msg: bytes, code: int, data: Any, ctx_: Any) -> None:
            del line, file, data, ctx_
            self._errors.append(f"{(func or b'').decode()}: {(msg or b'').decode()} (code {code})")

        self._err = sundials_context.SUNErrHandlerFn(on_error)
        # replace SUNDIALS' default handler (it prints to stderr): the message goes into the error
        clear = sundials_core.SUNContext_ClearErrHandlers
        clear.argtypes = [ctypes.c_void_p]
        clear(ctx)
        self._check(sundials_context.SUNContext_PushErrHandler(ctx, self._err, None), "SUNContext_PushErrHandler")
        self._check(cv.CVodeInit(self._mem, self._rhs, 0.0, self._y), "CVodeInit")
        self._check(cv.CVodeSVtolerances(self._mem, rtol, self._abstol), "CVodeSVtolerances")
        self._matrix = sunmatrix_dense.SUNDenseMatrix(nx, nx, ctx)
        self._linsol = sunlinsol_dense.SUNLinSol_Dense(self._y, self._matrix, ctx)
        self._check(cvode_ls.CVodeSetLinearSolver(self._mem, self._linsol, self._matrix), "CVodeSetLinearSolver")
        if math.isfinite(max_step):
            self._check(cv.CVodeSetMaxStep(self._mem, max_step), "CVodeSetMaxStep")
        self._check(cv.CVodeSetMaxNumSteps(self._mem, 100_000), "CVodeSetMaxNumSteps")
        self._set_stop = sundials_cvode.CVodeSetStopTime
        self._set_stop.argtypes = [ctypes.c_void_p, ctypes.c_double]
        self._set_stop.restype = ctypes.c_int
        self._get_dky = sundials_cvode.CVodeGetDky
        self._get_dky.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_void_p]
        self._get_dky.restype = ctypes.c_int
        self._tret = ctypes.c_double()
        self._stop = 0.0

    def _check(self, flag: int, what: str) -> None:
        if flag < 0:
            detail = f": {self._errors[-1]}" if getattr(self, "_errors", None) else ""
            msg = f"CVode: {what} failed (flag {flag}){detail}"
            raise _SolverFailure(msg)

    def restart(self, t0: float, x0: FloatArray, t_stop: float) -> None:
        self._py[:] = x0
        self._check(self._cv.CVodeReInit(self._mem, t0, self._y), "CVodeReInit")
        self._check(self._set_stop(self._mem, t_stop), "CVodeSetStopTime")
        self._stop = t_stop
        self.t = t0

    def extend(self, t_stop: float) -> None:
        # no discontinuity since the last step: keep CVode's history, move the stop time only
        self._check(self._set_stop(self._mem, t_stop), "CVodeSetStopTime")
        self._stop = t_stop

    def step(self) -> float:
        flag = self._cv.CVode(self._mem, self._stop, self._y, ctypes.byref(self._tret), 2)  # CV_ONE_STEP
        self._check(flag, f"CVode step from t={self.t:.9g} s")
        self.t = min(float(self._tret.value), self._stop)
        return self.t

    def state(self) -> FloatArray:
        return self._py.copy()

    def interpolate(self, t: float) -> FloatArray:
        self._check(self._get_dky(self._mem, t, 0, self._tmp), "CVodeGetDky")
        return self._ptmp.copy()

    def close(self) -> None:
        mem = getattr(self, "_mem", None)
        if mem is None:
            return
        self._cv.CVodeFree(ctypes.byref(ctypes.c_void_p(mem)))
        self._mem = None
        for fname, obj in (("SUNLinSolFree", self._linsol), ("SUNMatDestroy", self._matrix)):
            fn = getattr(self._core, fname)
            fn.argtypes = [ctypes.c_void_p]
            fn(obj)
        for vec in (self._y, self._tmp, self._abstol):
            self._nv.N_VDestroy_Serial(vec)
        free_ctx = self._core.SUNContext_Free
        free_ctx.argtypes = [ctypes.c_void_p]
        free_ctx(ctypes.byref(self._ctx))


# ---------------------------------------------------------------------------------------
# The component


class ModelExchangeComponent:
    """One FMI 2.0 / 3.0 Model Exchange instance integrated over each communication step.

    Parameters
    ----------
    name
        Instance name (also the FMU's ``instanceName``).
    info
        The FMU's model information (must offer model exchange).
    parameters
        Start values by variable name, set before initialization.
    options
        Solver settings (:class:`IntegratorOptions` or an object with the same attributes,
        e.g. the manifest's ``integrator:``); ``None``: the defaults.

    Attributes
    ----------
    events
        ``(time, kind)`` of the last :data:`EVENT_LOG` events handled (kind: ``initial``,
        ``time``, ``state``, ``step``, ``input``), for diagnostics.
    n_events
        Number of events handled.

    Raises
    ------
    FMULoadError
        The FMU offers no model exchange, or cannot be loaded or instantiated.
    FMUCallError
        An FMI call failed (with instance, function, time and the FMU's last log message).
    """

    interface = "me"

    def __init__(
        self,
        name: str,
        info: ModelInfo,
        parameters: Mapping[str, float | int | bool | str],
        options: _OptionsLike | None = None,
    ) -> None:
        self.name = name
        self.info = info
        opts = options if options is not None else IntegratorOptions()
        if "me" not in info.interfaces:
            raise FMULoadError(info.path, f"'{name}': the FMU offers no model exchange (it offers {info.interface_text})")
        if opts.method not in ("cvode", *_SCIPY):
            msg = f"{name}: unknown integrator method {opts.method!r} (expected cvode, bdf, radau, lsoda or rk45)"
            raise VibError(msg)
        self.method = opts.method
        self.rtol = float(opts.rtol) if opts.rtol is not None else (info.default_tolerance or 1e-6)
        self._atol_option = opts.atol
        self.max_step = float(opts.max_step) if opts.max_step is not None else math.inf
        self.extrapolate = opts.inputs == "extrapolate"
        self._parameters = dict(parameters)
        self._book = LogBook()
        self._tmp: Any = None
        self._fmu: Any = None
        self._instantiated = False
        self._initialized = False
        self._stepper: _Stepper | None = None
        self._time = math.nan  # for error messages
        self._step_start = math.nan  # start of the communication step being integrated
        self._t = math.nan  # the FMU's current time
        self.events: deque[tuple[float, str]] = deque(maxlen=EVENT_LOG)
        self.n_events = 0
        self._nominals_changed = False
        self._mode = "instantiated"
        # inputs set through ports, in order of registration
        self._in_vrs: list[int] = []
        self._in_discrete: list[bool] = []
        self._u = np.zeros(0)
        self._u_prev: FloatArray | None = None
        self._t_prev = math.nan
        self._slope = np.zeros(0)
        self._t_ref = 0.0
        self._rhs_error: BaseException | None = None
        try:
            self._open()
        except BaseException:
            self.close()
            raise

    # -- set-up ---------------------------------------------------------------------

    def _open(self) -> None:
        info = self.info
        self._tmp = shared_extraction(info, run_extract(info))
        md = extracted_description(self._tmp)
        self._md = md
        self._nx = int(md.numberOfContinuousStates or len(md.derivatives))
        self._nz = int(md.numberOfEventIndicators or len(getattr(md, "eventIndicators", []) or []))
        self._needs_cis = bool(md.modelExchange.needsCompletedIntegratorStep)
        try:
            if info.major == 2:
                self._open_fmi2(md)
            else:
                self._open_fmi3(md)
        except FMUCallError:
            raise
        except Exception as e:
            raise FMULoadError(info.path, f"cannot load or instantiate the FMU as '{self.name}' (model exchange): {e}") from e
        self._x = (ctypes.c_double * max(self._nx, 1))()
        self._dx = (ctypes.c_double * max(self._nx, 1))()
        self._z = (ctypes.c_double * max(self._nz, 1))()
        self._nominal = (ctypes.c_double * max(self._nx, 1))()
        # ctypes arrays support the buffer protocol; numpy's stubs do not list them
        self._xv: FloatArray = np.frombuffer(self._x, dtype=np.float64)[: self._nx]  # type: ignore[call-overload]
        self._dxv: FloatArray = np.frombuffer(self._dx, dtype=np.float64)[: self._nx]  # type: ignore[call-overload]
        self._zv: FloatArray = np.frombuffer(self._z, dtype=np.float64)[: self._nz]  # type: ignore[call-overload]
        self._domain = np.zeros(self._nz, dtype=bool)
        self._set_parameters()

    def _open_fmi2(self, md: Any) -> None:
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            FMU2Model,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        fmu = fmpy_class(FMU2Model)(guid=md.guid, unzipDirectory=str(self._tmp),
                        modelIdentifier=md.modelExchange.modelIdentifier, instanceName=self.name)
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(fmi2_logger)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(callbacks))
        except Exception as e:  # noqa: BLE001 - the proxy formats variadic messages; else raw
            _log.debug("fmpy logger proxy unavailable: %s", e)
        self._callbacks = callbacks
        FMI2_LOGS[self.name] = self._book
        self._fmu = fmu
        self._call(lambda: fmu.instantiate(callbacks=callbacks, loggingOn=True), "fmi2Instantiate")
        self._instantiated = True
        dll = fmu.dll
        c = fmu.component
        self._c = c
        self._set_real_fn = dll.fmi2SetReal
        self._get_real_fn = dll.fmi2GetReal
        self._set_time_fn = dll.fmi2SetTime
        self._set_x_fn = dll.fmi2SetContinuousStates
        self._get_x_fn = dll.fmi2GetContinuousStates
        self._get_dx_fn = dll.fmi2GetDerivatives
        self._get_z_fn = dll.fmi2GetEventIndicators
        self._vr_type: Any = ctypes.c_uint

    def _open_fmi3(self, md: Any) -> None:
        from fmpy.fmi3 import FMU3Model

        fmu = fmpy_class(FMU3Model)(guid=md.instantiationToken, unzipDirectory=str(self._tmp),
                        modelIdentifier=md.modelExchange.modelIdentifier, instanceName=self.name)
        name = self.name
        book = self._book

        def log_message(env: Any, status: int, category: bytes, message: bytes) -> None:
            book.last.append((message or b"").decode("utf-8", "replace"))
            level = logging.WARNING if status >= 1 else logging.DEBUG
            logging.getLogger(f"vib.fmu.{name}").log(level, "[%s] %s", (category or b"").decode(), book.last[-1])

        self._fmu = fmu
        self._call(lambda: fmu.instantiate(loggingOn=True, logMessage=log_message), "fmi3InstantiateModelExchange")
        self._instantiated = True
        dll = fmu.dll
        self._c = fmu.component
        self._set_real_fn = dll.fmi3SetFloat64
        self._get_real_fn = dll.fmi3GetFloat64
        self._set_time_fn = dll.fmi3SetTime
        self._set_x_fn = dll.fmi3SetContinuousStates
        self._get_x_fn = dll.fmi3GetContinuousStates
        self._get_dx_fn = dll.fmi3GetContinuousStateDerivatives
        self._get_z_fn = dll.fmi3GetEventIndicators
        self._vr_type = ctypes.c_uint32

    def _set_parameters(self) -> None:
        info = self.info
        fmu = self._fmu
        for pname, value in self._parameters.items():
            var = info.variables[pname]
            fname = {"real": "Real", "integer": "Integer", "boolean": "Boolean", "string": "String"}[var.type]
            if info.major == 3:
                fname = {"Real": "Float64", "Integer": fmi3_access_name(var.fmi_type)}.get(fname, fname)
            setter = getattr(fmu, f"set{fname}")
            vr = [var.value_reference]

            def apply(s: Any = setter, v: Any = value, r: list[int] = vr) -> Any:
                return s(r, [v])

            self._call(apply, f"fmi{info.major}Set{fname}", detail=f"setting parameter {pname} = {value!r}")

    # -- error handling -------------------------------------------------------------

    def last_log(self) -> str | None:
        """The FMU's last log message, if any."""
        return self._book.last[-1] if self._book.last else None

    def _fail(self, function: str, status: int | str, detail: str | None = None) -> FMUCallError:
        cls = StepDiscardedError if status == 2 else FMUCallError
        return cls(self.name, function, status, time=None if math.isnan(self._time) else self._time,
                   fmu=self.info.path.name, log=self.last_log(), detail=detail)

    def _call(self, fn: Callable[[], Any], function: str, detail: str | None = None) -> Any:
        from fmpy.fmi1 import FMICallException

        try:
            return fn()
        except FMICallException as e:
            raise self._fail(e.function or function, int(e.status), detail) from None

    def _check(self, status: int, function: str) -> None:
        if status > 1:
            name = f"fmi{self.info.major}{function}"
            raise self._fail(name, status)

    def _termination_requested(self, function: str) -> TerminationRequested:
        """``terminateSimulation = true`` from ``function``: the engines end the run at the
        start of this communication step, the last consistent point (FMI: stop there)."""
        del function
        reached = self._time if not math.isnan(self._time) else self._step_start
        return TerminationRequested(self.name, self._step_start, reached, self.last_log())

    # -- raw model evaluation -------------------------------------------------------

    def _set_time(self, t: float) -> None:
        self._check(self._set_time_fn(self._c, t), "SetTime")

    def _set_states(self, x: FloatArray) -> None:
        if self._nx:
            self._xv[:] = x
            self._check(self._set_x_fn(self._c, self._x, self._nx), "SetContinuousStates")

    def _get_states(self) -> FloatArray:
        if self._nx:
            self._check(self._get_x_fn(self._c, self._x, self._nx), "GetContinuousStates")
        return self._xv.copy()

    def _indicators(self) -> FloatArray:
        if self._nz:
            self._check(self._get_z_fn(self._c, self._z, self._nz), "GetEventIndicators")
        return self._zv

    def _apply_inputs(self, t: float) -> None:
        """Set the extrapolated continuous inputs at ``t`` (held inputs stay as set)."""
        if not self.extrapolate or not len(self._u) or not np.any(self._slope):
            return
        cont = self._cont_in
        values = self._u[cont] + self._slope[cont] * (t - self._t_ref)
        self._set_reals(self._cont_in_vrs, self._cont_in_buf, values, len(cont))

    def _set_reals(self, vrs: Any, buf: Any, values: FloatArray, n: int) -> None:
        np.frombuffer(buf, dtype=np.float64)[:n] = values
        if self.info.major == 2:
            status = self._set_real_fn(self._c, vrs, n, buf)
        else:
            status = self._set_real_fn(self._c, vrs, n, buf, n)
        self._check(status, "SetReal" if self.info.major == 2 else "SetFloat64")

    def _evaluate_at(self, t: float, x: FloatArray) -> None:
        self._time = t
        self._set_time(t)
        self._set_states(x)
        self._apply_inputs(t)

    def _rhs_numpy(self, t: float, y: FloatArray) -> FloatArray:
        self._evaluate_at(t, y)
        self._check(self._get_dx_fn(self._c, self._dx, self._nx), "GetDerivatives" if self.info.major == 2 else "GetContinuousStateDerivatives")
        self._check_finite(t, y, self._dxv)
        return self._dxv.copy()

    def _check_finite(self, t: float, x: FloatArray, dx: FloatArray) -> None:
        if np.isfinite(dx).all() and np.isfinite(x).all():
            return
        i = int(np.flatnonzero(~(np.isfinite(dx) & np.isfinite(x)))[0])
        msg = (f"non-finite state or derivative at t={t:.9g} s: state {i + 1} of {self._nx} = {float(x[i])!r}, "
               f"its derivative = {float(dx[i])!r}")
        raise _SolverFailure(msg)

    def _rhs_cvode(self, t: float, y: Any, ydot: Any, user_data: Any) -> int:
        del user_data
        from fmpy.sundials.nvector_serial import NV_DATA_S

        try:
            self._set_time(t)
            if self._nx:
                status = self._set_x_fn(self._c, NV_DATA_S(y), self._nx)
                if status == 2:
                    return 1  # Discard: CVode retries with a smaller step
                self._check(status, "SetContinuousStates")
            self._apply_inputs(t)
            status = self._get_dx_fn(self._c, NV_DATA_S(ydot), self._nx)
            if status == 2:
                return 1
            self._check(status, "GetDerivatives" if self.info.major == 2 else "GetContinuousStateDerivatives")
            n = self._nx
            self._check_finite(t, np.ctypeslib.as_array(NV_DATA_S(y), (n,)), np.ctypeslib.as_array(NV_DATA_S(ydot), (n,)))
        except BaseException as e:  # noqa: BLE001 - cannot cross the C callback; re-raised after CVode
            self._rhs_error = e
            return -1
        return 0

    def _renew_stepper(self) -> _Stepper:
        if self._stepper is not None:
            self._stepper.close()
        self._stepper = self._make_stepper()
        self._nominals_changed = False
        self._restart_needed = True
        return self._stepper

    def _make_stepper(self) -> _Stepper:
        if self._nx == 0:
            return _NoStates()
        nominal = np.ones(self._nx)
        if self.info.major == 2:
            status = self._fmu.dll.fmi2GetNominalsOfContinuousStates(self._c, self._nominal, self._nx)
        else:
            status = self._fmu.dll.fmi3GetNominalsOfContinuousStates(self._c, self._nominal, self._nx)
        if status <= 1:
            nominal = np.abs(np.frombuffer(self._nominal, dtype=np.float64)[: self._nx])  # type: ignore[call-overload]
            nominal[~(nominal > 0)] = 1.0
        atol = np.full(self._nx, self._atol_option) if self._atol_option is not None else self.rtol * nominal
        if self.method == "cvode":
            return _CVodeStepper(self._nx, self._rhs_cvode, self.rtol, atol, self.max_step)
        return _ScipyStepper(self.method, self._rhs_numpy, self.rtol, atol, self.max_step)

    # -- events ---------------------------------------------------------------------

    def _event_iteration(self, t: float, kind: str) -> None:
        """Event mode at ``t``: discrete-state iteration, back to continuous time, new states."""
        major = self.info.major
        fmu = self._fmu
        if self._mode == "ct":
            self._call(fmu.enterEventMode, f"fmi{major}EnterEventMode")
        self._mode = "event"
        self.events.append((t, kind))
        self.n_events += 1
        update = fmu.newDiscreteStates if major == 2 else fmu.updateDiscreteStates
        fname = "fmi2NewDiscreteStates" if major == 2 else "fmi3UpdateDiscreteStates"
        for _ in range(MAX_EVENT_ITERATIONS):
            need, terminate, nominals, _values, defined, next_time = self._call(update, fname)
            self._nominals_changed |= bool(nominals) and self._atol_option is None
            if terminate:
                raise self._termination_requested(fname[4:])
            if not need:
                break
        else:
            raise self._fail(fname, "OK", f"the event iteration did not settle after {MAX_EVENT_ITERATIONS} calls")
        self._next_event = float(next_time) if defined else math.inf
        self._call(fmu.enterContinuousTimeMode, f"fmi{major}EnterContinuousTimeMode")
        self._mode = "ct"
        self._t = t
        self._restart_needed = True
        self._domain = self._indicators() > 0

    def _completed_step(self) -> bool:
        """``CompletedIntegratorStep`` at the current point; True when a step event is due."""
        if not self._needs_cis:
            return False
        enter, terminate = self._call(lambda: self._fmu.completedIntegratorStep(True), f"fmi{self.info.major}CompletedIntegratorStep")
        if terminate:
            function = "CompletedIntegratorStep"
            raise self._termination_requested(function)
        return bool(enter)

    def _locate(self, stepper: _Stepper, t_lo: float, t_hi: float) -> tuple[float, FloatArray]:
        """Earliest time in (t_lo, t_hi] at which an indicator leaves its domain (bisection)."""
        tol = EVENT_TIME_TOLERANCE * max(1.0, abs(t_hi))
        x_hi = stepper.interpolate(t_hi) if t_hi != stepper.t else stepper.state()
        while t_hi - t_lo > tol:
            mid = 0.5 * (t_lo + t_hi)
            x_mid = stepper.interpolate(mid)
            self._evaluate_at(mid, x_mid)
            if np.any((self._indicators() > 0) != self._domain):
                t_hi, x_hi = mid, x_mid
            else:
                t_lo = mid
        return t_hi, x_hi

    # -- the Component protocol -----------------------------------------------------

    def enter_initialization(self, start: float, stop: float) -> None:
        """Set up the experiment on [start, stop] and enter initialization mode."""
        self._time = start
        self._t = start
        fmu = self._fmu
        if self.info.major == 2:
            self._call(lambda: fmu.setupExperiment(tolerance=self.rtol, startTime=start, stopTime=stop), "fmi2SetupExperiment")
            self._call(fmu.enterInitializationMode, "fmi2EnterInitializationMode")
        else:
            self._call(lambda: fmu.enterInitializationMode(tolerance=self.rtol, startTime=start, stopTime=stop),
                       "fmi3EnterInitializationMode")
        self._mode = "init"

    def exit_initialization(self) -> None:
        """Leave initialization mode, settle the initial event, enter continuous-time mode."""
        self._call(self._fmu.exitInitializationMode, f"fmi{self.info.major}ExitInitializationMode")
        self._initialized = True
        self._mode = "event"
        self._event_iteration(self._t, "initial")
        self._stepper = self._make_stepper()

    def port(self, inputs: Sequence[str], outputs: Sequence[str]) -> _MEPort:
        """Prepare an exchange of real inputs and outputs."""
        return _MEPort(self, inputs, outputs)

    def _register_inputs(self, names: Sequence[str]) -> list[int]:
        index = []
        for n in names:
            var = self.info.variables[n]
            vr = var.value_reference
            if vr not in self._in_vrs:
                self._in_vrs.append(vr)
                self._in_discrete.append(var.variability != "continuous")
                self._u = np.append(self._u, float(var.start) if isinstance(var.start, int | float) else 0.0)
            index.append(self._in_vrs.index(vr))
        k = len(self._in_vrs)
        self._slope = np.zeros(k)
        self._discrete_mask = np.array(self._in_discrete, dtype=bool)
        # extrapolation sets the continuous inputs only (discrete ones are held, and FMI
        # refuses them in continuous-time mode)
        self._cont_in = np.flatnonzero(~self._discrete_mask)
        self._cont_in_vrs = (self._vr_type * max(len(self._cont_in), 1))(*[self._in_vrs[i] for i in self._cont_in])
        self._cont_in_buf = (ctypes.c_double * max(len(self._cont_in), 1))()
        return index

    def _integrate(self, stepper: _Stepper, t: float, x: FloatArray, t_stop: float) -> tuple[float, FloatArray, bool]:
        """Solver steps from (t, x) towards ``t_stop`` until it or a state/step event.

        Returns the time and states reached and whether an event was handled there.
        """
        if self._restart_needed:
            stepper.restart(t, x, t_stop)
            self._restart_needed = False
        else:
            stepper.extend(t_stop)
        for _ in range(MAX_SOLVER_STEPS_PER_STEP):
            t_old = t
            try:
                t_new = stepper.step()
            finally:
                # an error inside CVode's callback is the cause of CVode's failure
                if self._rhs_error is not None:
                    err, self._rhs_error = self._rhs_error, None
                    raise err
            x = stepper.state()
            self._evaluate_at(t_new, x)
            if self._nz and np.any((self._indicators() > 0) != self._domain):
                # state event: locate the first domain change, accept the step up to there
                t_e, x_e = self._locate(stepper, t_old, t_new)
                self._evaluate_at(t_e, x_e)
                self._completed_step()
                self._event_iteration(t_e, "state")
                return t_e, self._get_states(), True
            t = t_new
            if self._completed_step():
                self._event_iteration(t, "step")
                return t, self._get_states(), True
            if t >= t_stop or _same(t, t_stop):
                return t_stop, x, False
        what = f"more than {MAX_SOLVER_STEPS_PER_STEP} solver steps in one communication step"
        raise self._fail(self.method, "Error", what)

    def do_step(self, time: float, step: float) -> None:
        """Integrate from ``time`` to ``time + step``, handling every event on the way.

        Raises
        ------
        TerminationRequested
            The FMU set ``terminateSimulation`` in an event iteration or at a completed
            integrator step.
        """
        self._time = time
        self._step_start = time
        stepper = self._stepper
        assert stepper is not None, "exit_initialization() was not called"
        t = max(time, self._t)
        t_end = time + step
        # inputs over the step: held, or extrapolated from the last two communication points
        if self.extrapolate and self._u_prev is not None and time > self._t_prev:
            self._slope = np.where(self._discrete_mask, 0.0, (self._u - self._u_prev) / (time - self._t_prev))
        else:
            self._slope = np.zeros(len(self._u))
        self._u_prev = self._u.copy()
        self._t_prev = time
        self._t_ref = time
        x = self._get_states()
        changed_inputs = self._last_u is None or not np.array_equal(self._last_u, self._u)
        self._last_u = self._u.copy()
        if changed_inputs:
            self._restart_needed = True
            # a continuous input that jumped may have moved an indicator to its other domain
            self._evaluate_at(t, x)
            if self._nz and np.any((self._indicators() > 0) != self._domain):
                self._event_iteration(t, "input")
                x = self._get_states()
        events = 0
        try:
            while not (t >= t_end or _same(t, t_end)):
                if self._nominals_changed:
                    # the absolute tolerances follow the nominals: a new solver
                    stepper = self._renew_stepper()
                t_stop, time_event = t_end, False
                if self._next_event <= t_end or _same(self._next_event, t_end):
                    t_stop, time_event = max(self._next_event, t), True
                if t_stop - t > SAME_INSTANT * max(1.0, abs(t_stop)):
                    t, x, interrupted = self._integrate(stepper, t, x, t_stop)
                else:  # nothing to integrate: a time event now, or an end within rounding
                    self._evaluate_at(t_stop, x)
                    t, interrupted = t_stop, False
                if not interrupted and time_event and (t >= self._next_event or _same(t, self._next_event)):
                    self._event_iteration(t, "time")
                    x = self._get_states()
                    interrupted = True
                if interrupted:
                    events += 1
                    if events > MAX_EVENTS_PER_STEP:
                        what = f"more than {MAX_EVENTS_PER_STEP} events in one communication step (chattering?)"
                        raise self._fail(self.method, "Error", what)
        except _SolverFailure as e:
            raise self._fail(self.method, "Error", str(e)) from None
        # leave the FMU at the communication point: time, states and inputs there
        t = max(t, t_end) if _same(t, t_end) else t
        self._evaluate_at(t, x)
        self._t = t
        self._time = t_end

    _last_u: FloatArray | None = None
    _next_event = math.inf
    _restart_needed = True

    def close(self) -> None:
        """Terminate (if initialized) and free the instance, remove the extracted files."""
        if self._stepper is not None:
            self._stepper.close()
            self._stepper = None
        try:
            free_fmu(self.name, self._fmu, instantiated=self._instantiated, initialized=self._initialized)
        finally:
            self._fmu = None
            self._instantiated = False
            FMI2_LOGS.pop(self.name, None)
            if self._tmp is not None:
                release_extraction(self._tmp)
                self._tmp = None


class _MEPort:
    """One prepared set/get pair on a model-exchange instance."""

    __slots__ = ("_comp", "_cont", "_cont_buf", "_cont_vrs", "_discrete", "_in_buf", "_in_index", "_in_vrs",
                 "_n_cont", "_n_in", "_n_out", "_out_buf", "_out_view", "_out_vrs")

    def __init__(self, comp: ModelExchangeComponent, inputs: Sequence[str], outputs: Sequence[str]) -> None:
        info = comp.info
        vr = comp._vr_type
        self._comp = comp
        self._n_in = len(inputs)
        self._n_out = len(outputs)
        self._in_index = comp._register_inputs(inputs)
        self._discrete = np.array([comp._in_discrete[i] for i in self._in_index], dtype=bool)
        in_vrs = [info.variables[n].value_reference for n in inputs]
        self._in_vrs = (vr * max(self._n_in, 1))(*in_vrs)
        self._in_buf = (ctypes.c_double * max(self._n_in, 1))()
        # continuous-time mode accepts continuous inputs only (FMI 2 and 3)
        self._cont = np.flatnonzero(~self._discrete)
        self._n_cont = len(self._cont)
        self._cont_vrs = (vr * max(self._n_cont, 1))(*[in_vrs[i] for i in self._cont])
        self._cont_buf = (ctypes.c_double * max(self._n_cont, 1))()
        self._out_vrs = (vr * max(self._n_out, 1))(*[info.variables[n].value_reference for n in outputs])
        self._out_buf = (ctypes.c_double * max(self._n_out, 1))()
        self._out_view = np.frombuffer(self._out_buf, dtype=np.float64)  # type: ignore[call-overload]

    def set(self, values: npt.NDArray[np.float64]) -> None:
        """Set the inputs now; a changed discrete input is set in event mode (an event)."""
        if self._n_in == 0:
            return
        comp = self._comp
        values = np.asarray(values, dtype=np.float64)
        changed = bool(np.any(self._discrete & (comp._u[self._in_index] != values)))
        if comp._mode != "ct":
            comp._set_reals(self._in_vrs, self._in_buf, values, self._n_in)
        elif changed:
            comp._call(comp._fmu.enterEventMode, f"fmi{comp.info.major}EnterEventMode")
            comp._mode = "event"
            comp._set_reals(self._in_vrs, self._in_buf, values, self._n_in)
        elif self._n_cont:
            comp._set_reals(self._cont_vrs, self._cont_buf, values[self._cont], self._n_cont)
        comp._u[self._in_index] = values
        if comp._mode == "event" and comp._initialized:
            comp._event_iteration(comp._t, "input")

    def get(self, out: npt.NDArray[np.float64]) -> None:
        """Read the outputs into ``out``."""
        if self._n_out == 0:
            return
        comp = self._comp
        if comp.info.major == 2:
            status = comp._get_real_fn(comp._c, self._out_vrs, self._n_out, self._out_buf)
        else:
            status = comp._get_real_fn(comp._c, self._out_vrs, self._n_out, self._out_buf, self._n_out)
        comp._check(status, "GetReal" if comp.info.major == 2 else "GetFloat64")
        out[:] = self._out_view[: self._n_out]
