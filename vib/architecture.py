"""The validated architecture as the simulation sees it, without pydantic.

:func:`vib.manifest.load_architecture` reads and validates a manifest with pydantic models
(:class:`~vib.manifest.ComponentDecl`, ...) and returns an :class:`Architecture`: a frozen
dataclass holding those models. Everything downstream of loading (wiring, stepping,
recording, the criteria) only reads their fields, so it needs neither pydantic nor the
models' classes: this module is that downstream view, importable without pydantic and
PyYAML.

:func:`vib.manifest.frozen` turns every model of an architecture into a :class:`Frozen`
value: the same fields under the same names (nested models frozen too), the same
``model_dump()``, equal and hashable alike. ``vib run`` uses it to split its work over two
processes (``vib.cli``): the parent validates the manifest (pydantic, PyYAML) while its
isolated child imports numpy, fmpy, pyarrow and the simulation (a second core), then the
child receives the frozen architecture and runs it. Its :meth:`Architecture.digest` is
the digest of the architecture it was made from (``tests/test_architecture.py``).

Variables are written ``instance.variable``: the instance name is everything before the
first dot (instance names never contain dots), the variable is the rest (FMU variable
names may contain dots, e.g. Modelica's ``shaft.tau``).
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from vib.errors import ManifestError, Problem
from vib.literals import Domain

if TYPE_CHECKING:
    from vib.manifest import (
        ComponentDecl,
        ConnectionDecl,
        Grid,
        InputBinding,
        NodeDecl,
        ProbeDecl,
        Record,
        Solver,
    )

__all__ = [
    "MAX_STEPS",
    "Architecture",
    "Domain",
    "Frozen",
    "Scalar",
    "interface_for",
    "interval_problems",
    "max_steps",
    "split_ref",
]


Scalar = float | int | bool | str

#: Most communication steps a run may have (``VIB_MAX_STEPS`` overrides; README "Limits"):
#: a step far too small for its interval is an error, not an allocation failure.
MAX_STEPS = 1_000_000_000


def finite_scalar(value: Scalar) -> Scalar:
    """``value`` if it is a parameter value an FMU can take, else ``ValueError`` saying why."""
    if isinstance(value, float) and not math.isfinite(value):
        msg = f"a parameter value must be a finite number (got {value!r})"
        raise ValueError(msg)
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 64:
        # the widest FMI integer is 64 bits, and a float is at most ~1.8e308
        msg = f"integer parameter value out of range: {value.bit_length()} bits, at most 64"
        raise ValueError(msg)
    return value


def split_ref(ref: str) -> tuple[str, str]:
    """Split ``instance.variable`` at the first dot; a bare name is a node (variable '')."""
    instance, _, variable = ref.partition(".")
    return instance, variable


class Frozen:
    """A validated manifest model's values without its pydantic class (see the module text).

    ``kind`` is the model's class name; its fields are attributes (nested models are
    ``Frozen`` too, in the same tuples and dicts); :meth:`model_dump` returns what the
    model's ``model_dump()`` returned. Immutable, picklable, equal to another ``Frozen`` of
    the same kind and values.
    """

    __slots__ = ("_dump", "_fields", "_kind")
    _kind: str
    _fields: dict[str, Any]
    _dump: dict[str, Any]

    def __init__(self, kind: str, fields: Mapping[str, Any], dump: Mapping[str, Any]) -> None:
        object.__setattr__(self, "_kind", kind)
        object.__setattr__(self, "_fields", dict(fields))
        object.__setattr__(self, "_dump", dict(dump))

    def __getattr__(self, name: str) -> Any:
        try:
            return self._fields[name]
        except KeyError:
            msg = f"{self._kind} has no field {name!r}"
            raise AttributeError(msg) from None

    def __setattr__(self, name: str, value: Any) -> None:
        msg = f"{self._kind} is frozen: cannot set {name!r}"
        raise AttributeError(msg)

    def __reduce__(self) -> tuple[Any, ...]:
        return (Frozen, (self._kind, self._fields, self._dump))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Frozen):
            return NotImplemented
        return self._kind == other._kind and self._fields == other._fields

    def __hash__(self) -> int:
        return hash((self._kind, _hashable(self._dump)))

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self._fields.items())
        return f"{self._kind}({inner})"

    @property
    def kind(self) -> str:
        """The class name of the model these values come from."""
        return self._kind

    def model_dump(self) -> dict[str, Any]:
        """The model's ``model_dump()`` (a copy: dicts and lists are new)."""
        return _copy(self._dump)  # type: ignore[no-any-return]


def _copy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_copy(v) for v in value]
    if isinstance(value, tuple):
        return tuple(_copy(v) for v in value)
    return value


def _hashable(value: Any) -> Any:
    if isinstance(value, dict):
        return tuple(sorted((k, _hashable(v)) for k, v in value.items()))
    if isinstance(value, list | tuple):
        return tuple(_hashable(v) for v in value)
    return value


def interface_for(decl: ComponentDecl | Frozen, offered: tuple[str, ...]) -> Literal["cs", "me"]:
    """The interface to run a component with: the one asked for, else cs when offered, else me."""
    asked: Literal["cs", "me"] | None = decl.interface
    if asked is not None:
        return asked
    return "cs" if "cs" in offered or "me" not in offered else "me"


@dataclass(frozen=True, slots=True)
class Architecture:
    """A flattened, validated architecture (systems expanded, paths absolute).

    Attributes
    ----------
    sources
        ``dotted field -> (file, line)`` for error messages of later stages, e.g.
        ``"components.gen.parameters.R" -> ("arch.yaml", 12)``.
    """

    name: str
    description: str
    path: Path
    profile: Path | None
    grid: Grid
    solver: Solver
    record: Record
    components: Mapping[str, ComponentDecl]
    fmu_paths: Mapping[str, Path | None]
    nodes: Mapping[str, NodeDecl]
    connections: tuple[ConnectionDecl, ...]
    inputs: tuple[InputBinding, ...]
    probes: Mapping[str, ProbeDecl]
    fuel: tuple[str, ...]
    baseline_fuel: tuple[str, ...]
    files: tuple[Path, ...]
    sources: Mapping[str, tuple[str, int]] = field(default_factory=dict, compare=False)
    labels: Mapping[str, str] = field(default_factory=dict, compare=False)

    def where(self, loc: str) -> tuple[str | None, int | None]:
        """Return (file, line) of a dotted field, falling back to its closest parent."""
        key = loc
        while key:
            if key in self.sources:
                return self.sources[key]
            key = key.rpartition(".")[0]
        return str(self.path), None

    def problem(self, loc: str, message: str) -> Problem:
        """Build a :class:`Problem` located at a dotted manifest field."""
        path, line = self.where(loc)
        key = loc
        while key and key not in self.labels:
            key = key.rpartition(".")[0]
        label = self.labels[key] + loc[len(key):] if key else loc
        return Problem(message, path=path, line=line, loc=label)

    def canonical(self) -> dict[str, Any]:
        """A JSON-able description that identifies the architecture (for hashing)."""
        return {
            "name": self.name,
            "grid": self.grid.model_dump(),
            "solver": self.solver.model_dump(),
            "record": self.record.model_dump(),
            "components": {
                k: {**v.model_dump(), "fmu_path": str(self.fmu_paths[k] or "")}
                for k, v in sorted(self.components.items())
            },
            "nodes": {k: v.model_dump() for k, v in sorted(self.nodes.items())},
            "connections": [c.model_dump() for c in self.connections],
            "inputs": [b.model_dump() for b in self.inputs],
            "probes": {k: v.model_dump() for k, v in sorted(self.probes.items())},
            "fuel": list(self.fuel),
            "baseline_fuel": list(self.baseline_fuel),
            "profile": str(self.profile) if self.profile else None,
        }

    def digest(self) -> str:
        """SHA-256 of the canonical description after includes."""
        text = json.dumps(self.canonical(), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()

    def recording_all(self) -> Architecture:
        """Return a copy that records every exchanged signal (``record.signals: all``)."""
        return replaced(self, record=self.record.model_copy(update={"signals": "all"}))

    def with_fmi_version(self, version: int) -> Architecture:
        """Return a copy whose reference-FMU components use FMI ``version`` (2 or 3)."""
        components = {
            name: decl.model_copy(update={"fmi_version": version}) if self.fmu_paths[name] is None else decl
            for name, decl in self.components.items()
        }
        return replaced(self, components=components)

    def with_parameters(self, overrides: Mapping[str, Scalar]) -> Architecture:
        """Return a copy with ``component.parameter`` start values overridden."""
        components = dict(self.components)
        problems = []
        for key, value in overrides.items():
            comp, var = split_ref(key)
            if comp not in components or not var:
                problems.append(
                    Problem(
                        f"unknown component in parameter override {key!r}"
                        + suggestion(comp, components),
                        path=str(self.path),
                    )
                )
                continue
            try:
                finite_scalar(value)
            except ValueError as e:
                problems.append(
                    Problem(f"parameter override {key!r}: {e}", path=str(self.path))
                )
                continue
            decl = components[comp]
            components[comp] = decl.model_copy(update={"parameters": {**decl.parameters, var: value}})
        if problems:
            raise ManifestError(problems)
        return replaced(self, components=components)


def replaced(arch: Architecture, **changes: Any) -> Architecture:
    """A copy of ``arch`` with the given fields changed."""
    values = {name: getattr(arch, name) for name in Architecture.__dataclass_fields__}
    values.update(changes)
    return Architecture(**values)


def suggestion(name: str, choices: Any) -> str:
    """`` (did you mean 'a', 'b'?)`` for the choices close to a misspelt ``name``, else ``""``."""
    close = difflib.get_close_matches(name, list(choices), n=3, cutoff=0.5)
    return f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""


def env_limit(name: str, default: int) -> int:
    """The positive integer of environment variable ``name``, ``default`` when it is unset.

    Raises
    ------
    ManifestError
        If the variable is set but not a positive integer.
    """
    text = os.environ.get(name, "").strip()
    if not text:
        return default
    try:
        value = int(float(text.replace("_", "")))
    except (ValueError, OverflowError):
        value = 0
    if value <= 0:
        msg = f"environment variable {name} must be a positive integer (got {text!r})"
        raise ManifestError([Problem(msg)])
    return value


def max_steps() -> int:
    """The most communication steps a run may have: :data:`MAX_STEPS` or ``VIB_MAX_STEPS``.

    Raises
    ------
    ManifestError
        If ``VIB_MAX_STEPS`` is set but not a positive integer.
    """
    return env_limit("VIB_MAX_STEPS", MAX_STEPS)


# A window longer than the run by this relative amount is the whole run (as in criteria).
_WINDOW_SLACK = 8.0 * 2.0**-52


def interval_problems(
    arch: Architecture, start: float, stop: float, step: float, *, steps: bool = True,
    windows: bool = True,
) -> list[Problem]:
    """Problems of running ``arch`` on the interval ``[start, stop]`` with ``step`` [s].

    With ``steps``, the number of steps (at most :func:`max_steps`); with ``windows``, every probe's
    window (not longer than the run), each located at its manifest field. Call it once the
    interval is known (``stop > start``, ``step > 0``, all finite): at load time when the
    grid gives start and stop (steps only), and before simulating with the interval the
    profile and overrides give.
    """
    problems = []
    span = stop - start
    n = span / step
    limit = max_steps() if steps else 0
    if steps and (not math.isfinite(n) or n > limit):
        problems.append(
            arch.problem(
                "grid.step",
                f"step {step!r} s gives {n:.3g} steps over [{start!r}, {stop!r}] s, more than "
                f"the limit of {limit} steps (set VIB_MAX_STEPS to raise it)",
            )
        )
    for name, probe in arch.probes.items() if windows else ():
        if probe.window > span * (1.0 + _WINDOW_SLACK):
            problems.append(
                arch.problem(
                    f"probes.{name}.window",
                    f"window {probe.window!r} s is longer than the run, {span!r} s "
                    f"(from {start!r} s to {stop!r} s)",
                )
            )
    return problems
