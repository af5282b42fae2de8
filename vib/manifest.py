"""Stage 1: architecture manifest (YAML) -> :class:`Architecture`.

A manifest names components (an FMU path relative to the manifest, or the name of a
reference FMU), summing nodes, connections, profile bindings, power probes, the fuel
signals, the time grid and the loop solver settings. It may include reusable system
fragments (``systems:``) under an instance prefix: the components of a fragment instance
``epgs1`` are named ``epgs1/gen``, its nodes ``epgs1/bus``, and its exposed ports are
referred to as ``epgs1.<port>``.

Every problem in a file is reported at once, each as ``file:line: field: message``; the
line comes from the YAML node marks (:mod:`vib.yamlio`, the one YAML reader: YAML 1.2
scalars, duplicate keys refused, size/alias/depth limits).

Variables are written ``instance.variable``: the instance name is everything before the
first dot (instance names never contain dots), the variable is the rest (FMU variable
names may contain dots, e.g. Modelica's ``shaft.tau``).
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)

from vib import yamlio
from vib.architecture import (
    MAX_STEPS,
    Architecture,
    Domain,
    Frozen,
    Scalar,
    env_limit,
    finite_scalar,
    interface_for,
    interval_problems,
    max_steps,
    replaced,
    split_ref,
    suggestion,
)
from vib.errors import ManifestError, Problem

__all__ = [
    "MAX_ITERATIONS",
    "MAX_STEPS",
    "MAX_SYSTEMS",
    "Architecture",
    "ComponentDecl",
    "ConnectionDecl",
    "Domain",
    "InputBinding",
    "Integrator",
    "NodeDecl",
    "NodeInput",
    "ProbeDecl",
    "check_references",
    "frozen",
    "interval_problems",
    "load_architecture",
    "max_steps",
    "pydantic_problems",
    "read_yaml",
    "split_ref",
]


#: Most Newton/Broyden iterations per loop solve a manifest may ask for.
MAX_ITERATIONS = 10_000


# A real number: finite, and not a bool or a string ("step: true" is not 1.0 s). YAML ints
# are accepted (strict pydantic floats take ints).
Real = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Count = Annotated[int, Field(strict=True)]
ParameterValue = Annotated[Scalar, AfterValidator(finite_scalar)]

_FROZEN = ConfigDict(extra="forbid", frozen=True)
#: The file models that only some manifests validate (_Body is never validated itself; a
#: point manifest, a system include) are built on first use, not at every import (2 ms of
#: vib run's start-up). The models inside them are built at import: the digest of every
#: architecture dumps them.
_ON_FIRST_USE = ConfigDict(extra="forbid", frozen=True, defer_build=True)


def _parse_arrow(value: Any) -> Any:
    """Accept the short form ``"a.x -> b.y"`` for a connection."""
    if isinstance(value, str):
        if "->" not in value:
            msg = f"expected 'source -> target' (got {value!r})"
            raise ValueError(msg)
        src, _, dst = value.partition("->")
        return {"from": src.strip(), "to": dst.strip()}
    return value


def _parse_node_input(value: Any) -> Any:
    if isinstance(value, str):
        return {"from": value}
    return value


class Grid(BaseModel):
    """Communication grid: t_k = start + k * step; start/stop default to the profile's."""

    model_config = _FROZEN
    start: Real | None = Field(None, description="start time [s]; default: profile start")
    stop: Real | None = Field(None, description="stop time [s]; default: profile end")
    step: Real = Field(gt=0, description="communication step size h [s]")


class Solver(BaseModel):
    """Algebraic-loop solver settings."""

    model_config = _FROZEN
    tolerance: Real = Field(1e-10, gt=0, lt=1, description="relative residual tolerance [1], 0 < tol < 1")
    abs_tolerance: Real = Field(
        1e-12, ge=0, description="absolute residual tolerance (0: relative only)"
    )
    max_iterations: Count = Field(
        50, ge=1, le=MAX_ITERATIONS, description="Newton iterations per loop solve"
    )
    method: Literal["newton", "broyden", "hybr"] = Field(
        "newton", description="newton: finite-difference Newton; broyden/hybr: scipy.optimize.root"
    )


class Record(BaseModel):
    """What the run records."""

    model_config = _FROZEN
    decimation: Count = Field(1, ge=1, description="record every n-th communication point")
    signals: Literal["all", "probes"] = Field(
        "all",
        description="'all': every exchanged input/output and node; 'probes': only the probes, "
        "fuel signals, nodes and 'variables' (keeps mission-length results small; an output "
        "that feeds nothing and is not recorded is then not read from its FMU)",
    )
    variables: tuple[str, ...] = Field((), description="extra instance.variable to record")


class Integrator(BaseModel):
    """Solver settings of a model-exchange component (see :mod:`vib.model_exchange`)."""

    model_config = _FROZEN
    method: Literal["cvode", "bdf", "radau", "lsoda", "rk45"] = Field(
        "cvode", description="cvode: SUNDIALS CVode (BDF) from fmpy; bdf/radau/lsoda/rk45: scipy"
    )
    rtol: float | None = Field(
        None, gt=0, description="relative tolerance [1]; default: the FMU's default tolerance, else 1e-6"
    )
    atol: float | None = Field(
        None, gt=0, description="absolute tolerance [state unit]; default: rtol * state nominal"
    )
    max_step: float | None = Field(
        None, gt=0, description="largest solver step [s]; default: bounded by the communication step only"
    )
    inputs: Literal["hold", "extrapolate"] = Field(
        "hold", description="inputs over a step: held, or extrapolated from the last two points"
    )


class MassDecl(BaseModel):
    """Installed equipment mass of one component, with its source (docs/data.md §9.5)."""

    model_config = _FROZEN
    value: float = Field(ge=0, description="equipment mass [kg]")
    source: str = Field(min_length=1, description="where the number comes from, e.g. 'docs/data.md §9.5'")


class ComponentDecl(BaseModel):
    """One FMU instance."""

    model_config = _FROZEN
    fmu: str = Field(description="reference FMU name (e.g. 'Generator') or path to a .fmu file")
    fmi_version: Literal[2, 3] | None = Field(None, description="preferred FMI version")
    role: str | None = Field(None, description="role contract the FMU fulfils")
    parameters: dict[str, ParameterValue] = Field(default_factory=dict)
    unconnected: Literal["allow", "error"] | tuple[str, ...] = Field(
        "error", description="inputs allowed to stay at their start value ('allow' = all)"
    )
    map: dict[str, str] = Field(
        default_factory=dict, description="role variable name -> this FMU's variable name"
    )
    description: str = ""
    interface: Literal["cs", "me"] | None = Field(
        None,
        description="FMI interface: cs (co-simulation) or me (model exchange, integrated by vib); "
        "default: cs when the FMU offers it, else me",
    )
    integrator: Integrator | None = Field(
        None, description="model-exchange solver settings (only with model exchange)"
    )

    @model_validator(mode="after")
    def _integrator_needs_me(self) -> ComponentDecl:
        if self.integrator is not None and self.interface == "cs":
            msg = "'integrator' applies to model exchange only (interface: me), not to interface: cs"
            raise ValueError(msg)
        return self

    def interface_for(self, offered: tuple[str, ...]) -> Literal["cs", "me"]:
        """The interface to run: the one asked for, else cs when offered, else me."""
        return interface_for(self, offered)
    mass: MassDecl | None = Field(None, description="equipment mass, for the weight criterion")


class NodeInput(BaseModel):
    """One summand of a node: ``gain * source``."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)
    source: str = Field(alias="from")
    gain: Real = 1.0


class NodeDecl(BaseModel):
    """A summing junction: bus, shaft/gearbox, hydraulic circuit or bleed manifold."""

    model_config = _FROZEN
    domain: Domain
    inputs: tuple[Annotated[NodeInput, BeforeValidator(_parse_node_input)], ...] = ()
    unit: str | None = Field(None, description="unit of the sum; default: the first input's")
    description: str = ""


class ConnectionDecl(BaseModel):
    """``target = gain * convert(source) + offset``: unit conversion first, then gain/offset."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)
    source: str = Field(alias="from")
    target: str = Field(alias="to")
    gain: Real = 1.0
    offset: Real = Field(0.0, description="offset in the target's unit")
    suppress_unit_conversion: bool = False
    rounding: bool = Field(
        False, description="allow a Real source to drive an Integer/Boolean target (rounded to "
        "the nearest integer; Boolean: non-zero is true)"
    )


class InputBinding(BaseModel):
    """A profile channel driving a component input (and its derivative inputs)."""

    model_config = _FROZEN
    channel: str
    to: str
    derivatives: tuple[str, ...] = Field(
        (), max_length=2, description="inputs fed with the 1st and 2nd time derivative"
    )
    gain: Real = 1.0
    offset: Real = 0.0


class ProbeDecl(BaseModel):
    """A power signal assessed with the seed's criteria."""

    model_config = _FROZEN
    signal: str
    domain: Domain
    window: Real = Field(gt=0, description="moving-average window T [s]")
    total: bool = Field(
        True,
        description="counts in the total non-propulsive power; false for probes that are part "
        "of another probe's power (e.g. a bus behind a generator whose shaft is probed)",
    )
    description: str = ""


class SystemInstance(BaseModel):
    """A reusable system fragment included under an instance prefix."""

    model_config = _FROZEN
    file: str
    parameters: dict[str, ParameterValue] = Field(
        default_factory=dict, description="'component.parameter' overrides inside the system"
    )


class _Body(BaseModel):
    """What both manifests and system fragments may contain."""

    model_config = _ON_FIRST_USE
    components: dict[str, ComponentDecl] = Field(default_factory=dict)
    nodes: dict[str, NodeDecl] = Field(default_factory=dict)
    connections: tuple[Annotated[ConnectionDecl, BeforeValidator(_parse_arrow)], ...] = ()
    inputs: tuple[InputBinding, ...] = ()
    probes: dict[str, ProbeDecl] = Field(default_factory=dict)
    fuel: tuple[str, ...] = Field((), description="fuel-flow increase signals [kg/s], summed")
    baseline_fuel: tuple[str, ...] = Field(
        (), description="baseline fuel-flow signals [kg/s] (no offtake), summed, for the % figure"
    )
    systems: dict[str, SystemInstance] = Field(default_factory=dict)


class _ManifestFile(_Body):
    model_config = ConfigDict(defer_build=False)  # every manifest validates one: built at import
    name: str
    description: str = ""
    profile: str | None = None
    grid: Grid
    solver: Solver = Field(default_factory=Solver)
    record: Record = Field(default_factory=Record)


class _PointFile(BaseModel):
    """A manifest that fills the slots of a template manifest (a point of a design space)."""

    model_config = _ON_FIRST_USE
    name: str
    description: str = ""
    template: str = Field(description="manifest whose systems use '{slot}' as file")
    variants: dict[str, str] = Field(description="slot -> system file (relative to this file)")
    parameters: dict[str, ParameterValue] = Field(
        default_factory=dict, description="'component.parameter' overrides"
    )


class _SystemFile(_Body):
    system: str
    description: str = ""
    ports: dict[str, str] = Field(
        default_factory=dict, description="port name -> internal 'comp.var' or node name"
    )


def frozen(arch: Architecture) -> Architecture:
    """``arch`` with every manifest model as a :class:`~vib.architecture.Frozen` value.

    The same fields, dumps and digest, no pydantic class: what an isolated child that has
    not imported this module can unpickle and run (``vib run``, :mod:`vib.architecture`).
    """
    changes = {name: _frozen(getattr(arch, name)) for name in Architecture.__dataclass_fields__}
    return Architecture(**changes)


def _frozen(value: Any) -> Any:
    if isinstance(value, BaseModel):
        fields = {name: _frozen(getattr(value, name)) for name in type(value).model_fields}
        return Frozen(type(value).__name__, fields, value.model_dump())
    if isinstance(value, tuple):
        return tuple(_frozen(v) for v in value)
    if isinstance(value, list):
        return [_frozen(v) for v in value]
    if isinstance(value, dict):
        return {k: _frozen(v) for k, v in value.items()}
    return value


# ---------------------------------------------------------------------------------------
# YAML with line numbers


#: Parsed YAML documents by (file, SHA-256 of its bytes, node and depth limits): a design
#: space's 39 architectures include the same system fragments, which are parsed once per
#: process, not once per architecture (PyYAML's pure-Python parser is most of a plan's time).
_PARSED: dict[tuple[str, str, int, int], yamlio.Document] = {}
_PARSED_MAX = 512
#: Validated system fragments by the same key (pydantic models are frozen: shared safely).
_SYSTEMS: dict[tuple[str, str, int, int], tuple[_SystemFile, dict[tuple[Any, ...], int]]] = {}


def read_yaml(path: Path) -> tuple[Any, dict[tuple[Any, ...], int]]:
    """Read a manifest-side YAML file (manifest, system, design space) with its line map.

    The file is read (and its size limit checked) on every call; it is parsed again only
    when its bytes changed. The caller gets its own copy of the data.
    """
    _key, doc = _parsed_yaml(path)
    return _copy_plain(doc.data, {}), dict(doc.lines)


def _parsed_yaml(path: Path) -> tuple[tuple[str, str, int, int], yamlio.Document]:
    """The file's content key and its parsed document (shared: not to be modified)."""
    raw = yamlio.read_file(path, max_bytes=yamlio.limit("bytes"))
    key = (str(Path(path).resolve()), hashlib.sha256(raw).hexdigest(), yamlio.limit("nodes"), yamlio.limit("depth"))
    doc = _PARSED.get(key)
    if doc is None:
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            doc = yamlio.load_file(path)  # raises the located "not UTF-8" problem
        else:
            doc = yamlio.parse(text, path)
        if len(_PARSED) >= _PARSED_MAX:
            _PARSED.clear()
            _SYSTEMS.clear()
            _LABELS.clear()
        _PARSED[key] = doc
    return key, doc


def _copy_plain(value: Any, memo: dict[int, Any]) -> Any:
    """A copy of YAML data (dicts, lists, scalars); shared nodes (aliases) stay shared."""
    if isinstance(value, dict):
        done = memo.get(id(value))
        if done is None:
            done = memo[id(value)] = {}
            for k, v in value.items():
                done[k] = _copy_plain(v, memo)
        return done
    if isinstance(value, list):
        done = memo.get(id(value))
        if done is None:
            done = memo[id(value)] = []
            done.extend(_copy_plain(v, memo) for v in value)
        return done
    if isinstance(value, tuple):  # !!omap / !!pairs entries
        return tuple(_copy_plain(v, memo) for v in value)
    if isinstance(value, set):  # !!set: of hashable, immutable keys
        return set(value)
    return value  # str, int, float, bool, None, bytes, datetime: immutable


def pydantic_problems(
    error: ValidationError, path: Path, lines: Mapping[tuple[Any, ...], int]
) -> list[Problem]:
    problems = []
    for err in error.errors():
        # pydantic inserts validator/union-member names such as "function-before[...]" or
        # "str" into loc; keep only the parts that address the data
        loc = tuple(p for p in err["loc"] if isinstance(p, int) or "[" not in p)
        line = None
        for n in range(len(loc), -1, -1):
            if loc[:n] in lines:
                line = lines[loc[:n]]
                break
        dotted = _dotted(loc)
        message = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            message = "unknown field"
        elif err["type"] == "missing":
            message = "field required"
        if "input" in err and err["type"] not in ("missing", "extra_forbidden") and "(got" not in message:
            got = err["input"]
            if not isinstance(got, dict | list):
                message += f" (got {_short_repr(got)})"
        problems.append(Problem(message, path=str(path), line=line, loc=dotted))
    return problems


def _short_repr(value: Any, width: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= width else f"{text[: width - 15]}... ({len(text)} characters)"


def _name_problems(data: Mapping[str, Any], path: Path, lines: Mapping[tuple[Any, ...], int]) -> list[Problem]:
    """Instance names may not contain the characters that separate references."""
    problems = []
    for section in ("components", "nodes", "systems"):
        entries = data.get(section)
        if not isinstance(entries, dict):
            continue
        for name in entries:
            text = str(name)
            if not text or any(c in text for c in "./ ") or "->" in text:
                problems.append(
                    Problem(
                        f"invalid name {text!r}: names may not contain '.', '/', ' ' or '->'",
                        path=str(path),
                        line=lines.get((section, name)),
                        loc=f"{section}.{text}",
                    )
                )
    return problems


def _validate(cls: type[_Body], data: Any, path: Path, lines: Mapping[tuple[Any, ...], int]) -> Any:
    if not isinstance(data, dict):
        raise ManifestError([Problem("expected a mapping at the top level", path=str(path), line=1)])
    problems = _name_problems(data, path, lines)
    try:
        model = cls.model_validate(data)
    except ValidationError as e:
        problems += pydantic_problems(e, path, lines)
        model = None
    if problems:
        raise ManifestError(sorted(problems, key=lambda p: (p.path or "", p.line or 0)))
    return model


def _dotted(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


# ---------------------------------------------------------------------------------------
# Loading and flattening


@dataclass
class _Flat:
    components: dict[str, ComponentDecl] = field(default_factory=dict)
    fmu_paths: dict[str, Path | None] = field(default_factory=dict)
    nodes: dict[str, NodeDecl] = field(default_factory=dict)
    connections: list[ConnectionDecl] = field(default_factory=list)
    inputs: list[InputBinding] = field(default_factory=list)
    probes: dict[str, ProbeDecl] = field(default_factory=dict)
    fuel: list[str] = field(default_factory=list)
    baseline_fuel: list[str] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)
    sources: dict[str, tuple[str, int]] = field(default_factory=dict)
    labels: dict[str, str] = field(default_factory=dict)
    reported: set[str] = field(default_factory=set)
    problems: list[Problem] = field(default_factory=list)
    systems: int = 0  # system instances expanded so far (capped by max_systems())
    parsed: dict[Path, tuple[_SystemFile, dict[tuple[Any, ...], int]]] = field(default_factory=dict)


def _is_path(fmu: str) -> bool:
    return fmu.lower().endswith(".fmu") or "/" in fmu or "\\" in fmu


def load_architecture(path: str | Path, *, substitutions: Mapping[str, str] | None = None) -> Architecture:
    """Read, validate and flatten an architecture manifest.

    Parameters
    ----------
    path
        The manifest YAML file.
    substitutions
        ``{slot: file}``: a system whose ``file`` is ``"{slot}"`` includes that file instead
        (how a design space fills the slots of its template manifest).

    Returns
    -------
    Architecture
        Systems expanded under their prefixes, FMU paths resolved relative to the file that
        names them, the profile path resolved relative to the manifest.

    Raises
    ------
    ManifestError
        Listing every problem found, each ``file:line: field: message``.
    """
    path = Path(path)
    if path.suffix.lower() in (".ssp", ".ssd"):
        # lazy: cycle manifest -> ssp (ssp builds manifest objects; ALLOWED_UPWARD in tests/test_import_graph.py)
        from vib.ssp import load_ssp  # SSP 1.0 archive or system structure file

        return load_ssp(path)
    data, lines = read_yaml(path)
    if isinstance(data, dict) and "template" in data:
        return _load_point(path, data, lines)
    if substitutions:
        data = _substitute(data, substitutions, path, lines)
    model = _validate(_ManifestFile, data, path, lines)
    flat = _Flat()
    for key, line in lines.items():
        if key and key[0] in ("name", "description", "profile", "grid", "solver", "record"):
            flat.sources[_dotted(key)] = (str(path), line)
    _flatten(model, path, lines, "", flat, stack=(path.resolve(),), overrides={})
    profile = None
    if model.profile is not None:
        profile = (path.parent / model.profile).resolve()
    arch = Architecture(
        name=model.name,
        description=model.description,
        path=path,
        profile=profile,
        grid=model.grid,
        solver=model.solver,
        record=model.record,
        components=flat.components,
        fmu_paths=flat.fmu_paths,
        nodes=flat.nodes,
        connections=tuple(flat.connections),
        inputs=tuple(flat.inputs),
        probes=flat.probes,
        fuel=tuple(flat.fuel),
        baseline_fuel=tuple(flat.baseline_fuel),
        files=tuple(flat.files),
        sources=flat.sources,
        labels=flat.labels,
    )
    flat.problems += check_references(arch, flat.reported)
    if flat.problems:
        raise ManifestError(flat.problems)
    return arch


def _load_point(path: Path, data: dict[str, Any], lines: Mapping[tuple[Any, ...], int]) -> Architecture:
    point = _validate(_PointFile, data, path, lines)  # type: ignore[arg-type]
    template = (path.parent / point.template).resolve()
    if template == path.resolve():
        raise ManifestError([Problem("a manifest cannot be its own template", str(path), lines.get(("template",)), "template")])
    subs = {slot: str((path.parent / f).resolve()) for slot, f in point.variants.items()}
    if not template.exists():
        raise ManifestError([Problem(f"template not found: {template}", str(path), lines.get(("template",)), "template")])
    base = load_architecture(template, substitutions=subs)
    arch = replaced(base, name=point.name, description=point.description or base.description,
                    path=path, files=(path, *base.files))
    return arch.with_parameters(point.parameters) if point.parameters else arch


def _substitute(
    data: Any, substitutions: Mapping[str, str], path: Path, lines: Mapping[tuple[Any, ...], int]
) -> Any:
    """Fill ``file: "{slot}"`` placeholders of the top-level systems."""
    if not isinstance(data, dict) or not isinstance(data.get("systems"), dict):
        return data
    systems = {}
    problems = []
    slots = {
        inst["file"][1:-1]
        for inst in data["systems"].values()
        if isinstance(inst, dict) and isinstance(inst.get("file"), str)
        and inst["file"].startswith("{") and inst["file"].endswith("}")
    }
    for extra in sorted(set(substitutions) - slots):
        problems.append(Problem(
            f"variant given for slot '{extra}', but the template has no such slot"
            + (f" (slots: {', '.join(sorted(slots))})" if slots else " (it has no slots)"),
            path=str(path), line=lines.get(("systems",)), loc="systems",
        ))
    for name, inst in data["systems"].items():
        if isinstance(inst, dict) and isinstance(inst.get("file"), str):
            text = inst["file"]
            if text.startswith("{") and text.endswith("}"):
                slot = text[1:-1]
                if slot not in substitutions:
                    problems.append(Problem(
                        f"no variant given for slot '{slot}'" + suggestion(slot, substitutions),
                        path=str(path), line=lines.get(("systems", name, "file")), loc=f"systems.{name}.file",
                    ))
                else:
                    inst = {**inst, "file": substitutions[slot]}
        systems[name] = inst
    if problems:
        raise ManifestError(problems)
    return {**data, "systems": systems}


#: ``_dotted(key)`` of the YAML keys flattening labels (the same keys in every architecture
#: of a design space); cleared with the parse cache.
_LABELS: dict[tuple[Any, ...], str] = {}
#: Flattened copies of a fragment's frozen models by (the model, the update): the same
#: fragment flattened at the same place again (the 39 architectures of a design space) gives
#: the same object instead of a new ``model_copy``. Each entry holds the model and the update
#: whose ``id`` its key uses, so that no key can name another object.
_UPDATED: dict[tuple[Any, ...], tuple[Any, Any, Any]] = {}
_UPDATED_MAX = 200_000


def _updated(model: Any, shared: bool, **update: Any) -> Any:
    """``model.model_copy(update=update)``; ``shared`` (a model of a cached fragment, not of
    the manifest itself, which is validated afresh each time): shared between equal updates
    of the same model.

    Update values are text, tuples of text or of models (by identity) and parameter dicts of
    scalars (by type and ``repr``: 1, 1.0, True and -0.0 stay apart, as in the digest)."""
    if not shared:
        return model.model_copy(update=update)
    parts: list[Any] = [id(model)]
    for name, value in update.items():
        if isinstance(value, str):
            part: Any = value
        elif isinstance(value, dict):
            part = tuple((k, type(v).__name__, repr(v)) for k, v in value.items())
        elif isinstance(value, tuple):
            part = tuple(("s", v) if isinstance(v, str) else ("o", id(v)) for v in value)
        else:
            return model.model_copy(update=update)
        parts += (name, part)
    key = tuple(parts)
    hit = _UPDATED.get(key)
    if hit is not None and hit[0] is model:
        return hit[2]
    copy = model.model_copy(update=update)
    if len(_UPDATED) >= _UPDATED_MAX:
        _UPDATED.clear()
    _UPDATED[key] = (model, update, copy)
    return copy


def _flatten(
    body: _Body,
    path: Path,
    lines: Mapping[tuple[Any, ...], int],
    prefix: str,
    flat: _Flat,
    stack: tuple[Path, ...],
    overrides: Mapping[str, Scalar],
) -> None:
    """Add the content of one file to ``flat`` under ``prefix`` (``'' `` or ``'sys/'``)."""
    flat.files.append(path)
    file = str(path)

    def src(key: tuple[Any, ...], dotted: str) -> None:
        label = _LABELS.get(key)
        if label is None:
            label = _LABELS[key] = _dotted(key)
        flat.labels[dotted] = label
        line = lines.get(key)
        if line is None:  # the closest enclosing key the file has
            for n in range(len(key) - 1, -1, -1):
                if key[:n] in lines:
                    line = lines[key[:n]]
                    break
        if line is not None:
            flat.sources[dotted] = (file, line)

    shared = bool(prefix)  # an included fragment: (but for an SSP) the _SYSTEMS cache's models
    # names of this file's instances -> flat names; system ports resolved by the parent
    local_systems: dict[str, dict[str, str]] = {}
    for sys_name, inst in body.systems.items():
        sys_path = (path.parent / inst.file).resolve()
        src(("systems", sys_name), f"systems.{prefix}{sys_name}")
        flat.systems += 1
        if flat.systems > max_systems():
            raise ManifestError([
                Problem(
                    f"more than {max_systems()} system instances once includes are expanded "
                    "(systems that include systems multiply; set VIB_MAX_SYSTEMS to raise the limit)",
                    path=file, line=lines.get(("systems", sys_name)), loc=f"systems.{sys_name}",
                )
            ])
        if sys_path in stack:
            flat.problems.append(
                Problem(
                    f"include cycle: {' -> '.join(p.name for p in (*stack, sys_path))}",
                    path=file,
                    line=lines.get(("systems", sys_name, "file")),
                    loc=f"systems.{sys_name}.file",
                )
            )
            continue
        if sys_path in flat.parsed:  # a fragment included many times is read once
            sub, sub_lines = flat.parsed[sys_path]
        else:
            try:
                sub, sub_lines = _read_system(sys_path)
            except _IncludeError as e:
                flat.problems += [
                    Problem(
                        f"cannot include {inst.file}: {p}",
                        path=file,
                        line=lines.get(("systems", sys_name, "file")),
                        loc=f"systems.{sys_name}.file",
                    )
                    for p in e.problems
                ]
                continue
            except ManifestError as e:
                flat.problems += e.problems
                continue
            flat.parsed[sys_path] = (sub, sub_lines)
        sub_prefix = f"{prefix}{sys_name}/"
        sub_overrides = {f"{sub_prefix}{k}": v for k, v in inst.parameters.items()}
        for k in inst.parameters:
            comp = split_ref(k)[0]
            if comp not in sub.components:
                flat.problems.append(
                    Problem(
                        f"unknown component {comp!r} in system '{sub.system}'"
                        + suggestion(comp, sub.components),
                        path=file,
                        line=lines.get(("systems", sys_name, "parameters", k)),
                        loc=f"systems.{sys_name}.parameters.{k}",
                    )
                )
        _flatten(
            sub, sys_path, sub_lines, sub_prefix, flat, (*stack, sys_path), {**overrides, **sub_overrides}
        )
        local_systems[sys_name] = {
            port: _prefix_ref(target, sub_prefix) for port, target in sub.ports.items()
        }
        for port in sub.ports:
            flat.sources[f"ports.{sub_prefix}{port}"] = (str(sys_path), sub_lines.get(("ports", port), 1))

    def resolve(ref: str, loc: str) -> str:
        """Map a reference written in this file to its flat name."""
        inst, var = split_ref(ref)
        if inst in local_systems:
            port_map = local_systems[inst]
            if var not in port_map:
                flat.reported.add(ref)
                flat.problems.append(
                    Problem(
                        f"system instance '{inst}' has no port {var!r}"
                        + suggestion(var, port_map)
                        + (f"; ports: {', '.join(sorted(port_map))}" if port_map else "; it has no ports"),
                        path=file,
                        line=flat.sources.get(loc, (file, None))[1],
                        loc=flat.labels.get(loc, loc),
                    )
                )
                return ref
            return port_map[var]
        return _prefix_ref(ref, prefix)

    for name, decl in body.components.items():
        flat_name = f"{prefix}{name}"
        params = dict(decl.parameters)
        for key, value in overrides.items():
            comp, var = split_ref(key)
            if comp == flat_name:
                params[var] = value
        fmu_path = (path.parent / decl.fmu).resolve() if _is_path(decl.fmu) else None
        flat.components[flat_name] = _updated(decl, shared, parameters=params)
        flat.fmu_paths[flat_name] = fmu_path
        src(("components", name), f"components.{flat_name}")
        for key in ("fmu", "fmi_version", "role", "unconnected", "map"):
            src(("components", name, key), f"components.{flat_name}.{key}")
        for p in decl.parameters:
            src(("components", name, "parameters", p), f"components.{flat_name}.parameters.{p}")
        for k in decl.map:
            src(("components", name, "map", k), f"components.{flat_name}.map.{k}")

    node_inputs_added: dict[str, list[NodeInput]] = {}
    for name, node in body.nodes.items():
        flat_name = f"{prefix}{name}"
        src(("nodes", name), f"nodes.{flat_name}")
        ins = []
        for i, ni in enumerate(node.inputs):
            loc = f"nodes.{flat_name}.inputs[{i}]"
            src(("nodes", name, "inputs", i), loc)
            ins.append(_updated(ni, shared, source=resolve(ni.source, loc)))
        flat.nodes[flat_name] = _updated(node, shared, inputs=tuple(ins))

    for i, conn in enumerate(body.connections):
        loc_base = f"connections[{len(flat.connections)}]"
        src(("connections", i), loc_base)
        source = resolve(conn.source, loc_base)
        target = resolve(conn.target, loc_base)
        if target in flat.nodes and "." not in target:
            # connecting into a node (e.g. a system's exposed bus) adds a summand
            added = node_inputs_added.setdefault(target, [])
            index = len(flat.nodes[target].inputs) + len(added)
            src(("connections", i), f"nodes.{target}.inputs[{index}]")
            added.append(NodeInput(source=source, gain=conn.gain))
            continue
        flat.connections.append(_updated(conn, shared, source=source, target=target))

    for node_name, extra in node_inputs_added.items():
        node = flat.nodes[node_name]
        flat.nodes[node_name] = node.model_copy(update={"inputs": (*node.inputs, *extra)})

    for i, binding in enumerate(body.inputs):
        loc = f"inputs[{len(flat.inputs)}]"
        src(("inputs", i), loc)
        flat.inputs.append(
            _updated(binding, shared, to=resolve(binding.to, loc), derivatives=tuple(resolve(d, loc) for d in binding.derivatives))
        )

    for name, probe in body.probes.items():
        flat_name = f"{prefix}{name}"
        loc = f"probes.{flat_name}"
        src(("probes", name), loc)
        flat.probes[flat_name] = _updated(probe, shared, signal=resolve(probe.signal, loc))

    for i, f in enumerate(body.fuel):
        loc = f"fuel[{len(flat.fuel)}]"
        src(("fuel", i), loc)
        flat.fuel.append(resolve(f, loc))
    for i, f in enumerate(body.baseline_fuel):
        loc = f"baseline_fuel[{len(flat.baseline_fuel)}]"
        src(("baseline_fuel", i), loc)
        flat.baseline_fuel.append(resolve(f, loc))


class _IncludeError(Exception):
    """An included file cannot be read (its problems are reported at the include site)."""

    def __init__(self, problems: tuple[Problem, ...]) -> None:
        super().__init__()
        self.problems = problems


def _read_system(path: Path) -> tuple[_SystemFile, dict[tuple[Any, ...], int]]:
    """Read and validate a system fragment (schema problems are located in the fragment).

    An SSP (``.ssp``/``.ssd``) is read as a system by :func:`vib.ssp.ssp_system_data`.
    """
    if path.suffix.lower() in (".ssp", ".ssd"):
        # lazy: cycle manifest -> ssp (ssp builds manifest objects; ALLOWED_UPWARD in tests/test_import_graph.py)
        from vib.ssp import ssp_system_data

        return _validate(_SystemFile, ssp_system_data(path), path, {}), {}
    try:
        key, doc = _parsed_yaml(path)
    except ManifestError as e:
        raise _IncludeError(e.problems) from None
    known = _SYSTEMS.get(key)
    if known is None:
        lines = dict(doc.lines)
        known = _SYSTEMS[key] = (_validate(_SystemFile, _copy_plain(doc.data, {}), path, lines), lines)
    return known


#: Most system instances a manifest may expand to (``VIB_MAX_SYSTEMS`` overrides): a
#: fragment that includes fragments multiplies, 9 instances over 6 levels is 9**6.
MAX_SYSTEMS = 10_000


def max_systems() -> int:
    """The most system instances once includes are expanded: :data:`MAX_SYSTEMS` or ``VIB_MAX_SYSTEMS``."""
    return env_limit("VIB_MAX_SYSTEMS", MAX_SYSTEMS)


def _prefix_ref(ref: str, prefix: str) -> str:
    return f"{prefix}{ref}" if prefix else ref


def check_references(arch: Architecture, reported: set[str]) -> list[Problem]:
    """Structural checks that need no FMU: references name existing instances/nodes."""
    problems: list[Problem] = []
    comps = arch.components
    nodes = arch.nodes

    def check_source(ref: str, loc: str) -> None:
        if ref in reported:
            return
        inst, var = split_ref(ref)
        if not var:
            if inst not in nodes:
                problems.append(
                    arch.problem(
                        loc,
                        f"unknown node {inst!r}" + suggestion(inst, [*nodes, *comps])
                        + " (a variable is written 'instance.variable')",
                    )
                )
        elif inst not in comps:
            problems.append(arch.problem(loc, f"unknown component {inst!r}" + suggestion(inst, comps)))

    def check_target(ref: str, loc: str) -> None:
        if ref in reported:
            return
        inst, var = split_ref(ref)
        if not var:
            problems.append(
                arch.problem(loc, f"target {ref!r} must be 'instance.variable' (an FMU input)")
            )
        elif inst not in comps:
            problems.append(arch.problem(loc, f"unknown component {inst!r}" + suggestion(inst, comps)))

    for name, node in nodes.items():
        for i, ni in enumerate(node.inputs):
            check_source(ni.source, f"nodes.{name}.inputs[{i}]")
    for i, conn in enumerate(arch.connections):
        check_source(conn.source, f"connections[{i}]")
        check_target(conn.target, f"connections[{i}]")
    for i, b in enumerate(arch.inputs):
        check_target(b.to, f"inputs[{i}]")
        for d in b.derivatives:
            check_target(d, f"inputs[{i}]")
    for name, probe in arch.probes.items():
        check_source(probe.signal, f"probes.{name}")
    for i, f in enumerate(arch.fuel):
        check_source(f, f"fuel[{i}]")
    for i, f in enumerate(arch.baseline_fuel):
        check_source(f, f"baseline_fuel[{i}]")
    if arch.grid.start is not None and arch.grid.stop is not None and arch.grid.stop <= arch.grid.start:
        problems.append(
            arch.problem(
                "grid.stop",
                f"stop must be after start (got start={arch.grid.start}, stop={arch.grid.stop})",
            )
        )
    elif arch.grid.start is not None and arch.grid.stop is not None:
        # the windows are checked against the interval that runs (overrides may lengthen it)
        problems += interval_problems(arch, arch.grid.start, arch.grid.stop, arch.grid.step, windows=False)
    if arch.profile is None and (arch.grid.start is None or arch.grid.stop is None):
        problems.append(arch.problem("grid", "no profile given, so grid.start and grid.stop are required"))
    return problems


