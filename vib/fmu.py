"""Stage 2: FMU files -> model information and running component instances.

The only module (besides :mod:`vib.fmu_build`) that imports fmpy. It offers

* :func:`read_model_info`: an FMU's model description as plain frozen data
  (:class:`ModelInfo`, :class:`VariableInfo`), with units as :class:`vib.units.Unit` and the
  output dependencies of ``ModelStructure`` (``None`` = depends on every input);
* :func:`resolve_fmu`: a manifest's ``fmu:`` entry -> an FMU file (building a reference FMU
  when needed);
* :class:`FMUComponent`: one co-simulation instance (FMI 2.0 or 3.0) behind the
  :class:`Component` protocol that the master drives, with preallocated ctypes buffers and
  the raw FMI functions on the hot path, and the FMU's log kept for error messages.
"""

from __future__ import annotations

import ctypes
import hashlib
import logging
import math
import shutil
import tempfile
import threading
import zipfile
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np
import numpy.typing as npt

from vib.archive import inspect_archive, platform_name, safe_extract
from vib.errors import (
    FMUCallError,
    FMULoadError,
    StepDiscardedError,
    TerminationRequested,
    UnitError,
)
from vib.units import BASE_UNITS, Unit, parse_unit

__all__ = [
    "Component",
    "FMUComponent",
    "ModelInfo",
    "VariableInfo",
    "describe_fmu",
    "free_fmu",
    "model_info_dict",
    "read_model_info",
    "resolve_element",
    "resolve_fmu",
]

_log = logging.getLogger(__name__)

Causality = Literal[
    "parameter", "calculatedParameter", "input", "output", "local", "independent",
    "structuralParameter",
]
ValueType = Literal["real", "integer", "boolean", "string", "other"]

_REAL_TYPES = {"Real", "Float64", "Float32"}
_INT_TYPES = {"Integer", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64",
              "Enumeration"}


@dataclass(frozen=True, slots=True)
class VariableInfo:
    """One model variable as vib needs it.

    Attributes
    ----------
    unit
        The declared unit resolved to SI exponents/factor/offset, or ``None`` when the
        variable declares no unit (dimensionless is then assumed by the unit checks only
        if the other side is dimensionless too).
    dependencies
        For outputs: names of the inputs it depends on directly at the same instant;
        ``None`` when ModelStructure gives no list (= depends on everything).
    """

    name: str
    value_reference: int
    causality: str
    variability: str
    type: ValueType
    fmi_type: str
    unit_name: str
    unit: Unit | None
    start: float | int | bool | str | None
    min: float | None
    max: float | None
    description: str
    line: int | None
    dependencies: tuple[str, ...] | None = None
    shape: tuple[int, ...] = ()
    alias_of: str | None = None
    #: start values of an array's elements (row-major), when given
    start_values: tuple[float, ...] = ()

    @property
    def size(self) -> int:
        """Number of scalar values (1 for a scalar, the product of the shape for an array)."""
        n = 1
        for d in self.shape:
            n *= d
        return n

    @property
    def element_names(self) -> tuple[str, ...]:
        """``name`` for a scalar; ``name[i]`` / ``name[i,j]`` (1-based, row-major) for an array."""
        if not self.shape:
            return (self.name,)
        import itertools

        return tuple(
            f"{self.name}[{','.join(str(i + 1) for i in idx)}]"
            for idx in itertools.product(*(range(d) for d in self.shape))
        )


@dataclass(frozen=True, slots=True)
class ModelInfo:
    """What vib knows about an FMU without instantiating it."""

    path: Path
    sha256: str
    fmi_version: str
    model_name: str
    model_identifier: str
    token: str
    generation_tool: str
    variables: Mapping[str, VariableInfo]
    can_get_set_state: bool
    can_handle_variable_step: bool
    default_step: float | None
    platforms: tuple[str, ...]
    description: str = ""
    #: interfaces the FMU offers: "cs" (co-simulation), "me" (model exchange), "se"
    #: (scheduled execution, FMI 3)
    interfaces: tuple[str, ...] = ("cs",)
    #: modelIdentifier per interface
    model_identifiers: Mapping[str, str] = field(default_factory=dict)
    needs_execution_tool: bool = False
    default_start: float | None = None
    default_stop: float | None = None
    default_tolerance: float | None = None
    #: model exchange: number of continuous states and event indicators
    n_states: int = 0
    n_event_indicators: int = 0
    #: interfaces whose element says ``canBeInstantiatedOnlyOncePerProcess``: every
    #: instance then gets its own extraction (its own library file)
    instantiate_once: tuple[str, ...] = ()

    @property
    def major(self) -> int:
        """FMI major version (2 or 3)."""
        return int(self.fmi_version.split(".")[0])

    def by_causality(self, causality: str) -> list[VariableInfo]:
        """Variables with the given causality, in model-description order (aliases excluded)."""
        return [v for v in self.variables.values() if v.causality == causality and v.alias_of is None]

    def base(self, name: str) -> VariableInfo:
        """The variable that ``name`` aliases (itself when it is no alias)."""
        v = self.variables[name]
        return self.variables[v.alias_of] if v.alias_of is not None else v

    @property
    def interface_text(self) -> str:
        """Human-readable list of the interfaces offered."""
        words = {"cs": "co-simulation", "me": "model exchange", "se": "scheduled execution"}
        return ", ".join(words[i] for i in self.interfaces)


def resolve_element(info: ModelInfo, name: str) -> tuple[VariableInfo, int]:
    """The variable (its alias base) and the flat element index a name refers to.

    ``name`` is a scalar variable (index 0), or an array element ``x[i]`` / ``x[i,j]``
    (1-based, row-major as FMI 3 serializes arrays).

    Raises
    ------
    KeyError
        No such variable or element.
    """
    v = info.variables.get(name)
    if v is not None:
        return info.base(name), 0
    base_name, sep, rest = name.partition("[")
    if not sep or not rest.endswith("]") or base_name not in info.variables:
        raise KeyError(name)
    var = info.base(base_name)
    try:
        idx = [int(x) - 1 for x in rest[:-1].split(",")]
    except ValueError:
        raise KeyError(name) from None
    if len(idx) != len(var.shape) or any(not 0 <= i < d for i, d in zip(idx, var.shape, strict=True)):
        raise KeyError(name)
    flat = 0
    for i, d in zip(idx, var.shape, strict=True):
        flat = flat * d + i
    return var, flat


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _float_or_none(text: Any) -> float | None:
    if text is None:
        return None
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def _start_value(var: Any, vtype: ValueType) -> float | int | bool | str | None:
    start = var.start
    if start is None:
        return None
    try:
        if vtype == "real":
            return float(start)
        if vtype == "integer":
            return int(start)
        if vtype == "boolean":
            return str(start).lower() in ("true", "1")
    except (TypeError, ValueError):
        return None
    return str(start)


def _array_start(start: Any) -> tuple[float, ...]:
    if start is None:
        return ()
    try:
        items = start.split() if isinstance(start, str) else list(start)
        return tuple(float(1.0 if str(x).lower() == "true" else 0.0 if str(x).lower() == "false" else x)
                     for x in items)
    except (TypeError, ValueError):
        return ()


def _unit_of(var: Any, units: Mapping[str, Any], path: Path) -> tuple[str, Unit | None]:
    name = var.unit
    if name is None and var.declaredType is not None:
        name = getattr(var.declaredType, "unit", None)
    if not name:
        return "", None
    definition = units.get(name)
    if definition is not None and definition.baseUnit is not None:
        bu = definition.baseUnit
        exps = tuple(int(getattr(bu, b)) for b in BASE_UNITS)
        return name, Unit(exps, float(bu.factor), float(bu.offset), name)
    try:
        return name, parse_unit(name)
    except UnitError:
        _log.debug("%s: unit %r has no BaseUnit definition and is not understood", path, name)
        return name, None


@lru_cache(maxsize=256)
def _read_cached(path: Path, mtime_ns: int, size: int) -> ModelInfo:
    del mtime_ns, size  # part of the cache key only
    from fmpy.model_description import read_model_description

    if not zipfile.is_zipfile(path):
        raise FMULoadError(path, "not an FMU: the file is not a zip archive")
    try:
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
    except (zipfile.BadZipFile, OSError) as e:
        raise FMULoadError(path, f"not an FMU: cannot read the zip archive ({e})") from e
    if "modelDescription.xml" not in names:
        raise FMULoadError(path, "not an FMU: the archive has no modelDescription.xml")
    # the archive checks of running it (unsafe or duplicate entries, zip bombs), before any
    # entry is read: inspect, validate and run give the same message

    inspect_archive(path, require_binary=False)
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as e:  # fmpy raises bare Exception and lxml errors
        raise FMULoadError(path, f"invalid modelDescription.xml: {e}") from e
    if md.fmiVersion not in ("2.0", "3.0") and not str(md.fmiVersion).startswith("3."):
        raise FMULoadError(
            path, f"FMI version {md.fmiVersion} is not supported (expected 2.0 or 3.0)"
        )
    cs, me, se = md.coSimulation, md.modelExchange, getattr(md, "scheduledExecution", None)
    interfaces = tuple(k for k, x in (("cs", cs), ("me", me), ("se", se)) if x is not None)
    if cs is None and me is None:
        offered = "scheduled execution only" if se is not None else "no interface at all"
        raise FMULoadError(
            path,
            f"the FMU offers {offered} (no <CoSimulation> or <ModelExchange> element); "
            "vib runs co-simulation and model-exchange FMUs",
        )
    units = {u.name: u for u in md.unitDefinitions}
    deps: dict[str, tuple[str, ...] | None] = {}
    for unknown in md.outputs:
        if unknown.dependencies is None:
            deps[unknown.variable.name] = None
        else:
            deps[unknown.variable.name] = tuple(v.name for v in unknown.dependencies)
    # aliases: FMI 3 <Alias> elements (fmpy appends them with .alias set) and FMI 2 variables
    # sharing a value reference and type; the base is the variable the FMU exposes with a
    # causality other than local, else the first one declared
    base_of: dict[str, str] = {}
    if md.fmiMajorVersion == 3:
        for var in md.modelVariables:
            if var.alias is not None:
                base_of[var.name] = var.alias.name
    else:
        groups: dict[tuple[str, int], list[Any]] = {}
        for var in md.modelVariables:
            groups.setdefault((var.type, int(var.valueReference)), []).append(var)
        for group in groups.values():
            if len(group) < 2:
                continue
            exposed = [v for v in group if (v.causality or "local") not in ("local",)]
            base = exposed[0] if exposed else group[0]
            for v in group:
                if v is not base:
                    base_of[v.name] = base.name
    variables: dict[str, VariableInfo] = {}
    for var in md.modelVariables:
        if var.type in _REAL_TYPES:
            vtype: ValueType = "real"
        elif var.type in _INT_TYPES:
            vtype = "integer"
        elif var.type == "Boolean":
            vtype = "boolean"
        elif var.type == "String":
            vtype = "string"
        else:
            vtype = "other"
        unit_name, unit = _unit_of(var, units, path)
        shape = tuple(int(d) for d in (getattr(var, "shape", None) or ()))
        variables[var.name] = VariableInfo(
            name=var.name,
            value_reference=int(var.valueReference),
            causality=var.causality or "local",
            variability=var.variability or ("continuous" if vtype == "real" else "discrete"),
            type=vtype,
            fmi_type=var.type,
            unit_name=unit_name,
            unit=unit,
            start=_start_value(var, vtype) if not shape else None,
            min=_float_or_none(var.min),
            max=_float_or_none(var.max),
            description=var.description or "",
            line=var.sourceline,
            dependencies=deps.get(base_of.get(var.name, var.name)) if var.causality == "output" else None,
            shape=shape,
            alias_of=base_of.get(var.name),
            start_values=_array_start(var.start) if shape else (),
        )
    main = cs if cs is not None else me
    plats = sorted({n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2})
    de = md.defaultExperiment
    return ModelInfo(
        path=path,
        sha256=_sha256(path),
        fmi_version=str(md.fmiVersion),
        model_name=md.modelName or "",
        model_identifier=main.modelIdentifier,
        token=md.guid or md.instantiationToken or "",
        generation_tool=md.generationTool or "",
        variables=variables,
        can_get_set_state=bool(main.canGetAndSetFMUstate),
        can_handle_variable_step=bool(getattr(cs, "canHandleVariableCommunicationStepSize", True))
        if cs is not None else True,
        default_step=_float_or_none(de.stepSize) if de is not None else None,
        platforms=tuple(plats),
        description=md.description or "",
        interfaces=interfaces,
        model_identifiers={k: x.modelIdentifier for k, x in (("cs", cs), ("me", me), ("se", se)) if x is not None},
        needs_execution_tool=any(bool(getattr(x, "needsExecutionTool", False)) for x in (cs, me, se) if x is not None),
        default_start=_float_or_none(de.startTime) if de is not None else None,
        default_stop=_float_or_none(de.stopTime) if de is not None else None,
        default_tolerance=_float_or_none(de.tolerance) if de is not None else None,
        n_states=len(md.derivatives),
        n_event_indicators=int(md.numberOfEventIndicators or len(getattr(md, "eventIndicators", []) or [])),
        instantiate_once=tuple(k for k, x in (("cs", cs), ("me", me), ("se", se))
                               if x is not None and bool(getattr(x, "canBeInstantiatedOnlyOncePerProcess", False))),
    )


def read_model_info(path: str | Path) -> ModelInfo:
    """Read an FMU's model description (cached by path, size and modification time).

    Raises
    ------
    FMULoadError
        File missing, not a zip, no or invalid modelDescription.xml, unsupported FMI version,
        no co-simulation.
    """
    p = Path(path).resolve()
    try:
        st = p.stat()
    except FileNotFoundError:
        raise FMULoadError(path, "file not found") from None
    if p.is_dir():
        raise FMULoadError(path, "is a folder, expected an .fmu file")
    return _read_cached(p, st.st_mtime_ns, st.st_size)


def resolve_fmu(fmu: str, path: Path | None, fmi_version: int | None) -> Path:
    """Return the FMU file for a manifest ``fmu:`` entry.

    A path (``path`` already resolved by the manifest) must exist; a bare name is a
    reference FMU, built on first use by :func:`vib.fmu_build.reference_fmu`.
    """
    if path is not None:
        if not path.is_file():
            raise FMULoadError(path, "FMU file not found")
        return path
    # lazy: fmu_build imports fmpy; reading an FMU (vib check, vib inspect) does not need it
    from vib import fmu_build

    return fmu_build.reference_fmu(fmu, fmi_version or 2)


def model_info_dict(info: ModelInfo) -> dict[str, Any]:
    """``vib inspect --json``: the model information as plain JSON-able data."""
    return {
        "path": str(info.path), "sha256": info.sha256, "fmi_version": info.fmi_version,
        "model_name": info.model_name, "model_identifier": info.model_identifier,
        "generation_tool": info.generation_tool, "interfaces": list(info.interfaces),
        "model_identifiers": dict(info.model_identifiers), "platforms": list(info.platforms),
        "can_get_set_state": info.can_get_set_state, "needs_execution_tool": info.needs_execution_tool,
        "default_experiment": {"start": info.default_start, "stop": info.default_stop,
                               "step": info.default_step, "tolerance": info.default_tolerance},
        "variables": [
            {"name": v.name, "value_reference": v.value_reference, "causality": v.causality,
             "variability": v.variability, "type": v.fmi_type, "shape": list(v.shape),
             "unit": v.unit_name or None, "start": v.start if v.start is not None else (list(v.start_values) or None),
             "alias_of": v.alias_of, "dependencies": None if v.dependencies is None else list(v.dependencies)}
            for v in info.variables.values()
        ],
    }


def describe_fmu(path: str | Path) -> str:
    """Text for ``vib inspect``: capabilities and the variables table."""
    info = read_model_info(path)
    lines = [
        f"FMU:               {info.path}",
        f"model:             {info.model_name} ({info.model_identifier})",
        f"FMI version:       {info.fmi_version}",
        f"interfaces:        {info.interface_text}",
        f"generated by:      {info.generation_tool or '-'}",
        f"platforms:         {', '.join(info.platforms) or 'none (source-only?)'}",
        f"get/set FMU state: {'yes' if info.can_get_set_state else 'no'}",
        f"variable step:     {'yes' if info.can_handle_variable_step else 'no'}",
        f"sha256:            {info.sha256}",
    ]
    if info.needs_execution_tool:
        lines.append("needs tool:        yes (needsExecutionTool: the exporting tool must be installed)")
    if info.description:
        lines.insert(2, f"description:       {info.description}")
    order = {"parameter": 0, "calculatedParameter": 1, "input": 2, "output": 3}
    rows = sorted(
        info.variables.values(), key=lambda v: (order.get(v.causality, 4), v.value_reference)
    )
    table = [("name", "causality", "type", "unit", "start", "depends on")]
    for v in rows:
        if v.causality == "local" and v.alias_of is None:
            continue
        if v.alias_of is not None and info.variables[v.alias_of].causality == "local" and v.causality == "local":
            continue
        if v.causality == "output":
            dep = "all inputs" if v.dependencies is None else (", ".join(v.dependencies) or "-")
        else:
            dep = ""
        start = "" if v.start is None else f"{v.start}"
        vtype = v.fmi_type + (f"[{','.join(map(str, v.shape))}]" if v.shape else "")
        if v.alias_of is not None:
            dep = f"alias of {v.alias_of}"
        table.append((v.name, v.causality, vtype, v.unit_name or "-", start, dep))
    widths = [max(len(r[i]) for r in table) for i in range(len(table[0]))]
    lines.append("")
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in table]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------
# Running instances


class Port(Protocol):
    """A prepared exchange with one component: fixed input and output lists."""

    def set(self, values: npt.NDArray[np.float64]) -> None: ...
    def get(self, out: npt.NDArray[np.float64]) -> None: ...


class Component(Protocol):
    """What the master needs of one instance (met by FMUComponent and the tests' fake).

    ``port(inputs, outputs)`` prepares one exchange (buffers allocated once); the master
    then calls ``port.set(values)`` / ``port.get(out)`` every communication point.
    """

    name: str

    def port(self, inputs: Sequence[str], outputs: Sequence[str]) -> Port: ...
    def enter_initialization(self, start: float, stop: float) -> None: ...
    def exit_initialization(self) -> None: ...
    def do_step(self, time: float, step: float) -> None: ...
    def close(self) -> None: ...


@dataclass
class LogBook:
    last: deque[str] = field(default_factory=lambda: deque(maxlen=20))


FMI2_LOGS: dict[str, LogBook] = {}


def _log_fmu_message(instance: str, status: int, category: str, message: str) -> None:
    book = FMI2_LOGS.get(instance)
    if book is not None:
        book.last.append(message)
    level = logging.WARNING if status >= 1 else logging.DEBUG
    logging.getLogger(f"vib.fmu.{instance}").log(level, "[%s] %s", category, message)


def fmi2_logger(env: Any, instance_name: bytes, status: int, category: bytes, message: bytes) -> None:
    # fmpy's native proxy keeps one static logger per process: dispatch on the instance name
    _log_fmu_message(
        (instance_name or b"?").decode("utf-8", "replace"),
        int(status),
        (category or b"").decode("utf-8", "replace"),
        (message or b"").decode("utf-8", "replace"),
    )


class FMUComponent:
    """One FMI 2.0 / 3.0 co-simulation instance.

    Parameters
    ----------
    name
        Instance name (also the FMU's ``instanceName``).
    info
        The FMU's model information.
    parameters
        Start values by variable name, set before initialization.
    """

    def __init__(
        self,
        name: str,
        info: ModelInfo,
        parameters: Mapping[str, float | int | bool | str],
    ) -> None:
        self.name = name
        self.info = info
        self._parameters = dict(parameters)
        self._time = math.nan
        self._book = LogBook()
        self._tmp: Path | None = None
        self._fmu: Any = None
        self._instantiated = False
        self._initialized = False
        try:
            self._open()
        except BaseException:
            self.close()
            raise

    # -- set-up ---------------------------------------------------------------------

    def _open(self) -> None:
        info = self.info
        identifier = info.model_identifiers.get("cs")
        if identifier is None:
            raise FMULoadError(info.path, f"cannot instantiate the FMU as '{self.name}': it offers no co-simulation "
                               f"interface ({info.interface_text})")
        self._tmp = shared_extraction(info, run_extract(info))
        try:
            # the model description is the one read_model_info read from the same archive
            if info.major == 2:
                self._open_fmi2(identifier)
            else:
                self._open_fmi3(identifier)
        except FMUCallError:
            raise
        except Exception as e:
            raise FMULoadError(
                info.path, f"cannot load or instantiate the FMU as '{self.name}': {e}"
            ) from e
        self._set_parameters()

    def _open_fmi2(self, identifier: str) -> None:
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            FMU2Slave,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        fmu = fmpy_class(FMU2Slave)(
            guid=self.info.token,
            unzipDirectory=str(self._tmp),
            modelIdentifier=identifier,
            instanceName=self.name,
        )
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
        self._set_real = dll.fmi2SetReal
        self._get_real = dll.fmi2GetReal
        self._do_step_fn = dll.fmi2DoStep
        self._component = fmu.component

    def _open_fmi3(self, identifier: str) -> None:
        from fmpy.fmi3 import FMU3Slave

        fmu = fmpy_class(FMU3Slave)(
            guid=self.info.token,
            unzipDirectory=str(self._tmp),
            modelIdentifier=identifier,
            instanceName=self.name,
        )
        name = self.name
        book = self._book

        def log_message(env: Any, status: int, category: bytes, message: bytes) -> None:
            book.last.append((message or b"").decode("utf-8", "replace"))
            level = logging.WARNING if status >= 1 else logging.DEBUG
            logging.getLogger(f"vib.fmu.{name}").log(
                level, "[%s] %s", (category or b"").decode(), book.last[-1]
            )

        self._fmu = fmu
        self._call(lambda: fmu.instantiate(loggingOn=True, logMessage=log_message), "fmi3InstantiateCoSimulation")
        self._instantiated = True
        dll = fmu.dll
        self._set_real = dll.fmi3SetFloat64
        self._get_real = dll.fmi3GetFloat64
        self._do_step_fn = dll.fmi3DoStep
        self._component = fmu.component
        self._ev = ctypes.c_bool()
        self._term = ctypes.c_bool()
        self._early = ctypes.c_bool()
        self._last_t = ctypes.c_double()

    def _set_parameters(self) -> None:
        info = self.info
        fmu = self._fmu
        for pname, value in self._parameters.items():
            var = info.base(pname)
            vr = [var.value_reference]
            if info.major == 2:
                fname = {"real": "Real", "integer": "Integer", "boolean": "Boolean", "string": "String"}[var.type]
            else:
                # FMI 3: the setter of the exact type (Float32, Int8, ...; Enumeration: Int64)
                fname = fmi3_access_name(var.fmi_type)
            setter = getattr(fmu, f"set{fname}")
            self._call(lambda s=setter, v=value, r=vr: s(r, [v]), f"fmi{info.major}Set{fname}", detail=f"setting parameter {pname} = {value!r}")

    # -- error handling -------------------------------------------------------------

    def last_log(self) -> str | None:
        """The FMU's last log message, if any."""
        return self._book.last[-1] if self._book.last else None

    def _fail(self, function: str, status: int, detail: str | None = None) -> FMUCallError:
        cls = StepDiscardedError if status == 2 else FMUCallError
        return cls(
            self.name,
            function,
            status,
            time=None if math.isnan(self._time) else self._time,
            fmu=self.info.path.name,
            log=self.last_log(),
            detail=detail,
        )

    def _call(self, fn: Any, function: str, detail: str | None = None) -> Any:
        from fmpy.fmi1 import FMICallException

        try:
            return fn()
        except FMICallException as e:
            raise self._fail(e.function or function, int(e.status), detail) from None

    # -- the Component protocol -----------------------------------------------------

    def enter_initialization(self, start: float, stop: float) -> None:
        """Set up the experiment on [start, stop] and enter initialization mode."""
        self._time = start
        fmu = self._fmu
        if self.info.major == 2:
            self._call(lambda: fmu.setupExperiment(startTime=start, stopTime=stop), "fmi2SetupExperiment")
            self._call(fmu.enterInitializationMode, "fmi2EnterInitializationMode")
        else:
            self._call(
                lambda: fmu.enterInitializationMode(startTime=start, stopTime=stop),
                "fmi3EnterInitializationMode",
            )

    def exit_initialization(self) -> None:
        """Leave initialization mode (FMI 3: into step mode)."""
        self._call(self._fmu.exitInitializationMode, f"fmi{self.info.major}ExitInitializationMode")
        self._initialized = True

    def port(self, inputs: Sequence[str], outputs: Sequence[str]) -> _FMUPort | _TypedPort:
        """Prepare an exchange of inputs and outputs (ctypes buffers made once).

        Names are variables (or their aliases) or array elements ``x[i]``. Scalar
        Real/Float64 exchanges take one raw FMI call each way; any other numeric type
        (Float32, integers, Boolean, Enumeration, arrays) one call per FMI type.
        """
        if _all_plain_real(self.info, [*inputs, *outputs]):
            return _FMUPort(self, inputs, outputs)
        return _TypedPort(self, inputs, outputs)

    def do_step(self, time: float, step: float) -> None:
        """Advance from ``time`` by ``step``.

        Raises
        ------
        TerminationRequested
            The FMU asked to end the simulation (FMI 2 Discard + ``fmi2Terminated``, FMI 3
            ``terminateSimulation``).
        FMUCallError, StepDiscardedError
            A status worse than Warning (a Discard without a termination request).
        """
        self._time = time
        if self.info.major == 2:
            status = self._do_step_fn(self._component, time, step, 1)
            if status == 2:
                self.check_terminated(time, step)
            if status > 1:
                raise self._fail("fmi2DoStep", status)  # noqa: EM101 - names the FMI call
        else:
            status = self._do_step_fn(
                self._component, time, step, True,
                ctypes.byref(self._ev), ctypes.byref(self._term),
                ctypes.byref(self._early), ctypes.byref(self._last_t),
            )
            if status > 1 and not self._term.value:
                raise self._fail("fmi3DoStep", status)  # noqa: EM101 - names the FMI call
            if self._term.value:
                reached = self._last_t.value if self._early.value else time + step
                raise TerminationRequested(self.name, time, reached, self.last_log())
        self._time = time + step

    def check_terminated(self, time: float, step: float) -> None:
        """After an FMI 2 Discard from doStep: raise TerminationRequested if the FMU asks to
        terminate (``fmi2GetBooleanStatus(fmi2Terminated)``), else return."""
        if self.info.major != 2:
            return
        flag = ctypes.c_int(0)
        dll = self._fmu.dll
        status = dll.fmi2GetBooleanStatus(self._component, 3, ctypes.byref(flag))  # fmi2Terminated
        if status > 1 or not flag.value:
            return
        reached = ctypes.c_double(time + step)
        if dll.fmi2GetRealStatus(self._component, 2, ctypes.byref(reached)) > 1:  # fmi2LastSuccessfulTime
            reached = ctypes.c_double(time)
        raise TerminationRequested(self.name, time, float(reached.value), self.last_log())

    def close(self) -> None:
        """Terminate (if initialized) and free the instance, remove the extracted files."""
        try:
            free_fmu(self.name, self._fmu, instantiated=self._instantiated, initialized=self._initialized)
        finally:
            self._fmu = None
            self._instantiated = False
            FMI2_LOGS.pop(self.name, None)
            if self._tmp is not None:
                release_extraction(self._tmp)
                self._tmp = None


def free_fmu(name: str, fmu: Any, *, instantiated: bool, initialized: bool) -> None:
    """Best-effort end of an fmpy FMU object: terminate (if initialized) and free the
    instance, or only unload the library when it was never instantiated; failures are
    logged, never raised (an FMU in Error state may refuse terminate)."""
    if fmu is None:
        return
    if not instantiated:
        try:
            fmu.freeLibrary()
        except Exception as e:  # noqa: BLE001 - best-effort cleanup, logged
            _log.debug("%s: freeLibrary failed: %s", name, e)
        return
    if initialized:
        try:
            fmu.terminate()
        except Exception as e:  # noqa: BLE001 - an FMU in Error state may refuse terminate
            _log.debug("%s: terminate failed: %s", name, e)
    try:
        fmu.freeInstance()
    except Exception as e:  # noqa: BLE001 - best-effort cleanup, logged
        _log.debug("%s: freeInstance failed: %s", name, e)


# One extraction per FMU file and process, shared by its instances: they then share one
# loaded copy of the binary (dlopen of the same path), as FMI intends for an FMU that can be
# instantiated more than once; 30 instances of one FMU no longer load 30 libraries.
_SHARED: dict[str, tuple[Path, int]] = {}
# extraction folder -> its modelDescription.xml as fmpy reads it, for the model-exchange
# components (read once per extraction, not once per instance; only read, by vib and fmpy)
_DESCRIPTIONS: dict[Path, Any] = {}


def run_extract(info: ModelInfo) -> Any:
    """:func:`vib.archive.safe_extract` of what running the FMU needs: every entry is
    checked, but ``documentation/``, ``sources/`` and other platforms' binaries are not
    written (an FMU reaches only its ``resources/`` at run time, fmpy loads only
    ``binaries/<this platform>/``)."""
    import functools

    platform = platform_name(info.major)

    def skip(name: str) -> bool:
        top, _, rest = name.partition("/")
        if top in ("documentation", "sources"):
            return True
        return top == "binaries" and rest.partition("/")[0] != platform

    return functools.partial(safe_extract, skip=skip)


def shared_extraction(info: ModelInfo, extract: Any) -> Path:
    """A checked extraction of the FMU (no path traversal, symlinks or zip bombs): one per
    FMU file and process, or one per instance when an interface of the FMU says
    ``canBeInstantiatedOnlyOncePerProcess`` (:attr:`ModelInfo.instantiate_once`).
    ``extract(fmu, folder)``: :func:`vib.archive.safe_extract`, or :func:`run_extract`'s."""
    key = info.sha256
    if key in _SHARED:
        path, count = _SHARED[key]
        _SHARED[key] = (path, count + 1)
        return path
    path = Path(tempfile.mkdtemp(prefix=f"vib-{info.model_identifier}-"))
    try:
        extract(info.path, path)
    except BaseException:
        shutil.rmtree(path, ignore_errors=True)
        raise
    if info.instantiate_once:
        return path  # private copy: a second instance gets its own library file
    _SHARED[key] = (path, 1)
    return path


def extracted_description(path: Path) -> Any:
    """fmpy's model description of an extraction made by :func:`shared_extraction`, read
    once per extraction (kept until :func:`release_extraction`; a folder it did not make
    is read every time)."""
    md = _DESCRIPTIONS.get(path)
    if md is None:
        from fmpy.model_description import read_model_description

        md = read_model_description(str(path / "modelDescription.xml"), validate=False)
        if any(shared == path for shared, _count in _SHARED.values()):
            _DESCRIPTIONS[path] = md
    return md


def release_extraction(path: Path) -> None:
    for key, (shared, count) in list(_SHARED.items()):
        if shared == path:
            if count > 1:
                _SHARED[key] = (shared, count - 1)
                return
            del _SHARED[key]
            break
    _DESCRIPTIONS.pop(path, None)
    shutil.rmtree(path, ignore_errors=True)


# fmpy binds its FMI functions per FMU object (``_FMU._loadFunctions``): for every ``fmi2*``
# / ``fmi3*`` method of the class it takes ``inspect.signature`` and sets the C function's
# ``argtypes`` / ``restype`` / ``argnames`` from the annotations - about 2 ms for each FMI 2
# instance, the same table every time. vib's instances use subclasses (:func:`fmpy_class`):
# fmpy binds the first object of each class, and its table binds the first object of every
# other library (one ``dlsym`` and three attributes per function); later objects of the same
# class on the same library (the instances of one FMU share one extraction, so one library)
# take that object's ``dll`` and bound functions, counted, until the last one unloads it.
_BINDINGS: dict[type, tuple[tuple[str, str, Any, Any, Any], ...]] = {}
_FAST_CLASSES: dict[type, type] = {}


@dataclass
class _Library:
    """The bound functions of one loaded library, shared by the objects of one class."""

    dll: Any  # ctypes.CDLL
    functions: dict[str, Any]
    users: int


#: (fmpy class, library path) -> its bound functions, while an object of the class uses them
_LIBRARIES: dict[tuple[type, str], _Library] = {}
_LIBRARIES_LOCK = threading.Lock()


def fmpy_class(base: type) -> type:
    """A subclass of the fmpy FMU class ``base`` (``FMU2Slave``, ``FMU3Slave``,
    ``FMU2Model``, ``FMU3Model``) whose FMI functions are bound once per loaded library.

    The first object of the class is bound by fmpy; the table it makes (symbol, ``argtypes``,
    ``restype``, ``argnames`` of every function, in fmpy's order) binds the first object of
    every other library; an object whose library is already bound for the class (its handle
    the same: ``dlopen`` of a loaded path returns it) takes that ``CDLL`` and its functions,
    and ``freeLibrary`` gives them back (the entry goes with the last object, before the
    library is closed, so a library loaded again later is bound afresh). The objects behave
    as ``base`` in every other respect, and as ``base`` entirely when fmpy binds its
    functions in another way (an older fmpy).

    Keeps the class name: fmpy chooses the ``fmi2`` / ``fmi3`` prefix from it.
    """
    cls = _FAST_CLASSES.get(base)
    if cls is not None:
        return cls
    own = getattr(base, "_loadFunctions", None)
    free = getattr(base, "freeLibrary", None)

    def bind(self: Any, functions: dict[str, Any]) -> None:
        table = _BINDINGS.get(base)
        if table is None:
            assert own is not None
            own(self)
            if functions:
                _BINDINGS[base] = tuple(
                    (name, f.__name__, getattr(f, "argnames", None), f.argtypes, f.restype)
                    for name, f in functions.items()
                )
            return
        dll = self.dll
        for name, symbol, argnames, argtypes, restype in table:
            f = getattr(dll, symbol)  # a missing symbol raises here, as in fmpy's loop
            f.argnames = argnames
            f.argtypes = argtypes
            f.restype = restype
            functions[name] = f

    def _loadFunctions(self: Any) -> None:
        functions = getattr(self, "_functions", None)
        dll = self.dll
        path, handle = getattr(dll, "_name", None), getattr(dll, "_handle", None)
        if not isinstance(functions, dict) or functions or not isinstance(path, str) or handle is None:
            assert own is not None
            own(self)
            return
        key = (base, path)
        with _LIBRARIES_LOCK:
            shared = _LIBRARIES.get(key)
            if shared is not None and shared.dll._handle == handle:
                self.dll = shared.dll
                functions.update(shared.functions)
                shared.users += 1
                self._vib_library = key
                return
            bind(self, functions)
            _LIBRARIES[key] = _Library(dll, dict(functions), 1)
            self._vib_library = key

    def freeLibrary(self: Any) -> None:
        key = self.__dict__.pop("_vib_library", None)
        if key is not None:
            with _LIBRARIES_LOCK:
                shared = _LIBRARIES.get(key)
                if shared is not None and shared.dll is self.dll:
                    shared.users -= 1
                    if shared.users <= 0:
                        del _LIBRARIES[key]
        assert free is not None
        free(self)

    namespace: dict[str, Any] = {"__module__": __name__, "__doc__": base.__doc__}
    if own is not None and free is not None:
        namespace["_loadFunctions"] = _loadFunctions
        namespace["freeLibrary"] = freeLibrary
    cls = type(base.__name__, (base,), namespace)
    _FAST_CLASSES[base] = cls
    return cls


class _FMUPort:
    """One prepared set/get pair on an FMU: one raw FMI call each way."""

    __slots__ = ("_comp", "_in_buf", "_in_view", "_in_vrs", "_n_in", "_n_out", "_out_buf",
                 "_out_view", "_out_vrs")

    def __init__(self, comp: FMUComponent, inputs: Sequence[str], outputs: Sequence[str]) -> None:
        info = comp.info
        vr = ctypes.c_uint32 if info.major == 3 else ctypes.c_uint
        self._comp = comp
        self._n_in = len(inputs)
        self._n_out = len(outputs)
        self._in_vrs = (vr * max(self._n_in, 1))(*[info.variables[n].value_reference for n in inputs])
        self._out_vrs = (vr * max(self._n_out, 1))(*[info.variables[n].value_reference for n in outputs])
        self._in_buf = (ctypes.c_double * max(self._n_in, 1))()
        self._out_buf = (ctypes.c_double * max(self._n_out, 1))()
        # ctypes arrays support the buffer protocol; numpy's stubs do not list them
        self._in_view = np.frombuffer(self._in_buf, dtype=np.float64)  # type: ignore[call-overload]
        self._out_view = np.frombuffer(self._out_buf, dtype=np.float64)  # type: ignore[call-overload]

    def set(self, values: npt.NDArray[np.float64]) -> None:
        """Set the inputs (FMI 2 fmi2SetReal / FMI 3 fmi3SetFloat64)."""
        if self._n_in == 0:
            return
        comp = self._comp
        self._in_view[: self._n_in] = values
        if comp.info.major == 2:
            status = comp._set_real(comp._component, self._in_vrs, self._n_in, self._in_buf)
        else:
            status = comp._set_real(comp._component, self._in_vrs, self._n_in, self._in_buf, self._n_in)
        if status > 1:
            raise comp._fail("fmi2SetReal" if comp.info.major == 2 else "fmi3SetFloat64", status)

    def get(self, out: npt.NDArray[np.float64]) -> None:
        """Read the outputs into ``out``."""
        if self._n_out == 0:
            return
        comp = self._comp
        if comp.info.major == 2:
            status = comp._get_real(comp._component, self._out_vrs, self._n_out, self._out_buf)
        else:
            status = comp._get_real(comp._component, self._out_vrs, self._n_out, self._out_buf, self._n_out)
        if status > 1:
            raise comp._fail("fmi2GetReal" if comp.info.major == 2 else "fmi3GetFloat64", status)
        out[:] = self._out_view[: self._n_out]


def fmi3_access_name(fmi_type: str) -> str:
    # FMI 3: Enumeration variables are accessed with fmi3Get/SetInt64 (spec 2.2.6.2)
    return "Int64" if fmi_type == "Enumeration" else "Int32" if fmi_type == "Integer" else fmi_type


def _all_plain_real(info: ModelInfo, names: Sequence[str]) -> bool:
    """Every name is a scalar Real (FMI 2) / Float64 (FMI 3) variable (aliases resolved)."""
    plain = "Real" if info.major == 2 else "Float64"
    for n in names:
        v = info.variables.get(n)
        if v is None or v.shape or info.base(n).fmi_type != plain:
            return False
    return True


# FMI type -> (function suffix, ctypes type, numpy dtype)
_FMI2_ACCESS: dict[str, tuple[str, Any, Any]] = {
    "Real": ("Real", ctypes.c_double, np.float64),
    "Integer": ("Integer", ctypes.c_int, np.intc),
    "Enumeration": ("Integer", ctypes.c_int, np.intc),
    "Boolean": ("Boolean", ctypes.c_int, np.intc),
}
_FMI3_ACCESS: dict[str, tuple[str, Any, Any]] = {
    "Float64": ("Float64", ctypes.c_double, np.float64),
    "Float32": ("Float32", ctypes.c_float, np.float32),
    "Int8": ("Int8", ctypes.c_int8, np.int8),
    "UInt8": ("UInt8", ctypes.c_uint8, np.uint8),
    "Int16": ("Int16", ctypes.c_int16, np.int16),
    "UInt16": ("UInt16", ctypes.c_uint16, np.uint16),
    "Int32": ("Int32", ctypes.c_int32, np.int32),
    "UInt32": ("UInt32", ctypes.c_uint32, np.uint32),
    "Int64": ("Int64", ctypes.c_int64, np.int64),
    "UInt64": ("UInt64", ctypes.c_uint64, np.uint64),
    "Enumeration": ("Int64", ctypes.c_int64, np.int64),
    "Boolean": ("Boolean", ctypes.c_bool, np.bool_),
}


def exchangeable(info: ModelInfo, var: VariableInfo) -> bool:
    """Whether vib can exchange the variable as numbers (every numeric FMI type)."""
    table = _FMI2_ACCESS if info.major == 2 else _FMI3_ACCESS
    return var.fmi_type in table or (var.type in ("real", "integer", "boolean") and not var.shape
                                     and var.fmi_type in (*_FMI2_ACCESS, *_FMI3_ACCESS))


class _Group:
    """The variables of one FMI type in one direction of a port: one FMI call."""

    __slots__ = ("buf", "fn", "function", "hi", "kind", "lo", "n_values", "n_vr", "positions",
                 "prime_fn", "primed", "view", "vrs")

    def __init__(self, comp: FMUComponent, suffix: str, ctype: Any, dtype: Any, direction: str,
                 variables: list[VariableInfo], positions: list[int]) -> None:
        info = comp.info
        vr_t = ctypes.c_uint32 if info.major == 3 else ctypes.c_uint
        self.n_vr = len(variables)
        self.vrs = (vr_t * self.n_vr)(*[v.value_reference for v in variables])
        self.n_values = sum(v.size for v in variables)
        self.buf = (ctype * max(self.n_values, 1))()
        self.view = np.frombuffer(self.buf, dtype=dtype)
        self.positions = np.array(positions, dtype=np.intp)
        self.function = f"fmi{info.major}{direction}{suffix}"
        self.fn = getattr(comp._fmu.dll, self.function)
        self.kind = np.dtype(dtype).kind  # f, i, u, b
        # arrays are set whole: before the first set, read the FMU's current values of the
        # elements this port does not drive
        self.primed = all(not v.shape for v in variables) or direction == "Get"
        self.prime_fn = None if self.primed else getattr(comp._fmu.dll, self.function.replace("Set", "Get"))
        if self.kind in "iu":
            limits = np.iinfo(dtype)
            self.lo, self.hi = float(limits.min), float(limits.max)
        else:
            self.lo, self.hi = -math.inf, math.inf

    def call(self, comp: FMUComponent, fn: Any = None) -> int:
        fn = fn or self.fn
        if comp.info.major == 2:
            return int(fn(comp._component, self.vrs, self.n_vr, self.buf))
        return int(fn(comp._component, self.vrs, self.n_vr, self.buf, self.n_values))


class _TypedPort:
    """A port over any numeric FMI types and array elements (values exchanged as float64).

    Setting converts: integers are rounded to the nearest integer (wiring has already
    refused a Real source for an integer input unless the connection allows rounding) and
    refused when out of the type's range; Booleans are ``value != 0``. Getting converts to
    float64 (Int64/UInt64 beyond 2**53 lose precision, as any float64 would).
    """

    __slots__ = ("_comp", "_get_groups", "_get_index", "_n_in", "_n_out", "_set_groups", "_set_index")

    def __init__(self, comp: FMUComponent, inputs: Sequence[str], outputs: Sequence[str]) -> None:
        self._comp = comp
        self._n_in = len(inputs)
        self._n_out = len(outputs)
        self._set_groups, self._set_index = self._groups(inputs, "Set")
        self._get_groups, self._get_index = self._groups(outputs, "Get")

    def _groups(self, names: Sequence[str], direction: str) -> tuple[list[_Group], list[npt.NDArray[np.intp]]]:
        comp = self._comp
        info = comp.info
        table = _FMI2_ACCESS if info.major == 2 else _FMI3_ACCESS
        by_suffix: dict[str, tuple[Any, Any, list[VariableInfo], dict[str, int], list[int], list[int]]] = {}
        for j, name in enumerate(names):
            var, element = resolve_element(info, name)
            access = table.get(var.fmi_type)
            if access is None:
                msg = f"{comp.name}: cannot exchange {name}: FMI type {var.fmi_type} is not numeric"
                raise FMULoadError(info.path, msg)
            suffix, ctype, dtype = access
            entry = by_suffix.setdefault(suffix, (ctype, dtype, [], {}, [], []))
            _, _, variables, offsets, positions, port_index = entry
            if var.name not in offsets:
                offsets[var.name] = sum(v.size for v in variables)
                variables.append(var)
            positions.append(offsets[var.name] + element)
            port_index.append(j)
        groups = []
        index = []
        for suffix, (ctype, dtype, variables, _offsets, positions, port_index) in by_suffix.items():
            groups.append(_Group(comp, suffix, ctype, dtype, direction, variables, positions))
            index.append(np.array(port_index, dtype=np.intp))
        return groups, index

    def set(self, values: npt.NDArray[np.float64]) -> None:
        """Set the inputs, one FMI call per type."""
        comp = self._comp
        for g, idx in zip(self._set_groups, self._set_index, strict=True):
            v = values[idx]
            if not g.primed:
                status = g.call(comp, g.prime_fn)
                if status > 1:
                    raise comp._fail(g.function.replace("Set", "Get"), status)
                g.primed = True
            if g.kind == "b":
                g.view[g.positions] = v != 0.0
            elif g.kind in "iu":
                r = np.rint(v)
                if np.any(r < g.lo) or np.any(r > g.hi) or not np.all(np.isfinite(r)):
                    bad = float(r[(r < g.lo) | (r > g.hi) | ~np.isfinite(r)][0])
                    raise comp._fail(g.function, 3, f"value {bad} is outside the range of the input's FMI type")
                g.view[g.positions] = r
            else:
                g.view[g.positions] = v
            status = g.call(comp)
            if status > 1:
                raise comp._fail(g.function, status)

    def get(self, out: npt.NDArray[np.float64]) -> None:
        """Read the outputs into ``out`` as float64."""
        comp = self._comp
        for g, idx in zip(self._get_groups, self._get_index, strict=True):
            status = g.call(comp)
            if status > 1:
                raise comp._fail(g.function, status)
            out[idx] = g.view[g.positions]
