"""Stage 3: Architecture + model information -> :class:`WiredSystem` (checked, scheduled).

Checks causality, one driver per input, value types, units (converting convertible units),
parameters, and that every input is driven, bound to the profile or allowed to stay at its
start value. Then it builds the feedthrough graph at variable level (an FMU output depends
on the inputs its ``ModelStructure`` lists; no list = every input), finds its strongly
connected components (Tarjan) and turns them, in topological order, into a **schedule held
as plain data**: arrays of slot indices, gains and offsets, so that the Python master and a
native kernel can execute exactly the same plan.

Every value exchanged lives in one float64 vector of *slots*: one per FMU output read, per
FMU input driven, and per node. Operations:

* :class:`Transfer` ``values[dst] = a * values[src] + b`` (connections, unit conversion);
* :class:`NodeSum` ``values[dst] = sum(coef * values[src])`` (bus, shaft, manifold);
* :class:`Exchange` set an FMU's inputs from slots, read its outputs into slots;
* :class:`Loop` an algebraic loop: a body of the ops above and the *tear* input slots whose
  values the loop solver iterates on (residual = recomputed tear values - guess).
"""

from __future__ import annotations

import difflib
import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, Protocol

import numpy as np
import numpy.typing as npt

from vib.architecture import Architecture, interface_for, split_ref
from vib.errors import Problem, UnitError, WiringError
from vib.fmu import ModelInfo, VariableInfo, exchangeable, resolve_element
from vib.units import Unit, conversion, describe_dimensions, parse_unit, si_unit

if TYPE_CHECKING:
    from vib.architecture import Frozen
    from vib.manifest import Integrator

#: SI exponents (kg m s A K mol cd rad) of power and of mass flow
_POWER = (1, 2, -3, 0, 0, 0, 0, 0)
_MASS_FLOW = (1, 0, -1, 0, 0, 0, 0, 0)

__all__ = [
    "Exchange",
    "Loop",
    "NodeSum",
    "Op",
    "ProfileBinding",
    "Transfer",
    "WiredSystem",
    "wire",
]

_log = logging.getLogger(__name__)

IntArray = npt.NDArray[np.intp]
FloatArray = npt.NDArray[np.float64]


class ProfileLike(Protocol):
    """What wiring needs of a profile: channel names and SI units."""

    @property
    def channels(self) -> Mapping[str, object]: ...


@dataclass(frozen=True, slots=True)
class Transfer:
    """``values[dst] = a * values[src] + b``, element-wise."""

    dst: IntArray
    src: IntArray
    a: FloatArray
    b: FloatArray


@dataclass(frozen=True, slots=True)
class NodeSum:
    """``values[dst] = coef @ values[src]``."""

    dst: int
    src: IntArray
    coef: FloatArray


@dataclass(frozen=True, slots=True)
class Exchange:
    """Set inputs of one component from slots, then read outputs into slots."""

    component: int
    set_slots: IntArray
    set_vars: tuple[str, ...]
    get_slots: IntArray
    get_vars: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Loop:
    """An algebraic loop (strongly connected component with more than one variable)."""

    name: str
    variables: tuple[str, ...]
    tear: IntArray
    body: tuple[Exchange | Transfer | NodeSum, ...]
    update: Transfer
    #: output slots the body's exchanges read only for the operations after the loop (see
    #: :func:`_fuse_post_loop_gets`): nothing in the loop reads them, and only their values
    #: at the final iterate (the solution) are looked at
    after: IntArray = field(default_factory=lambda: np.empty(0, dtype=np.intp))

    def residual_values(self, values: FloatArray) -> FloatArray:
        """``values`` as the non-finite check of a residual evaluation sees them.

        The slots in :attr:`after` hold, at an intermediate iterate, values of that iterate
        where the schedule with a separate exchange after the loop held those of the previous
        point: they are set to 0 in a copy, so that a NaN/inf of a residual names the same
        signals as it did, and an output no loop variable depends on neither causes nor
        hides the report (its value at the solution is checked with the communication point).
        """
        if not len(self.after):
            return values
        out = values.copy()
        out[self.after] = 0.0
        return out


Op = Exchange | Transfer | NodeSum | Loop


@dataclass(frozen=True, slots=True)
class ProfileBinding:
    """A profile channel (or its derivative) feeding an input slot: a * value_SI + b."""

    slot: int
    channel: str
    derivative: int
    a: float
    b: float


@dataclass(frozen=True, slots=True)
class ComponentPlan:
    """One instance to create: which FMU, which start values."""

    name: str
    info: ModelInfo
    parameters: Mapping[str, float | int | bool | str]
    #: FMI interface to run ("cs" or "me") and the model-exchange solver settings
    interface: Literal["cs", "me"] = "cs"
    integrator: Integrator | Frozen | None = None


@dataclass(frozen=True, slots=True)
class WiredSystem:
    """A checked system and its schedule (plain data)."""

    architecture: Architecture
    components: tuple[ComponentPlan, ...]
    slot_names: tuple[str, ...]
    slot_units: tuple[str, ...]
    profile_bindings: tuple[ProfileBinding, ...]
    schedule: tuple[Op, ...]
    late: tuple[Exchange, ...]
    loops: tuple[Loop, ...]
    node_slots: Mapping[str, int]
    node_targets: Mapping[str, tuple[tuple[int, float, float], ...]]
    record_slots: IntArray
    notes: tuple[str, ...] = field(default=())
    #: per slot: (a, b, SI unit name) with value_SI = a * value + b (the slot holds the
    #: value in the unit its FMU declares; nodes in the unit of their first input)
    slot_si: tuple[tuple[float, float, str], ...] = field(default=())
    #: per slot: the value before anything drives it (start values of unconnected inputs
    #: and of torn inputs, 0 elsewhere)
    initial_values: tuple[float, ...] = field(default=())

    def si_record(self) -> tuple[FloatArray, FloatArray, tuple[str, ...]]:
        """(a, b, units) converting the recorded columns to SI: ``a * raw + b``."""
        rows = [self.slot_si[int(s)] if self.slot_si else (1.0, 0.0, self.slot_units[int(s)])
                for s in self.record_slots]
        return (
            np.array([r[0] for r in rows], dtype=np.float64),
            np.array([r[1] for r in rows], dtype=np.float64),
            tuple(r[2] for r in rows),
        )

    def slot(self, name: str) -> int:
        """Index of a slot by its name (``instance.variable`` or node name)."""
        try:
            return self.slot_names.index(name)
        except ValueError:
            close = difflib.get_close_matches(name, self.slot_names, n=3)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            msg = f"no signal {name!r} in the wired system{hint}"
            raise WiringError([msg]) from None


# ---------------------------------------------------------------------------------------


def _suggest(name: str, choices: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, list(choices), n=3, cutoff=0.6)
    return f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""


def _unit_str(unit: Unit | None, name: str) -> str:
    if unit is None:
        return f"'{name}'" if name else "no unit"
    return f"'{name or unit.name}' [{describe_dimensions(unit)}]"


def _convert(
    src_unit: Unit | None, src_name: str, dst_unit: Unit | None, dst_name: str
) -> tuple[float, float] | str:
    """(a, b) with dst = a*src + b, or a message when incompatible."""
    if src_unit is None or dst_unit is None:
        return (1.0, 0.0)
    try:
        return conversion(src_unit, dst_unit)
    except UnitError:
        return (
            f"incompatible units: source {_unit_str(src_unit, src_name)}, "
            f"target {_unit_str(dst_unit, dst_name)}"
        )


class _Builder:
    def __init__(self, arch: Architecture, infos: Mapping[str, ModelInfo], profile: ProfileLike | None):
        self.arch = arch
        self.infos = infos
        self.profile = profile
        self.problems: list[Problem] = []
        self.notes: list[str] = []
        self.slot_names: list[str] = []
        self.slot_units: list[str] = []
        self.slot_unit_obj: list[Unit | None] = []
        self.index: dict[str, int] = {}
        # per input slot: how it is computed
        self.in_source: dict[int, tuple[int, float, float]] = {}
        self.profile_bindings: list[ProfileBinding] = []
        # owner of FMU slots: slot -> (component index, fmu variable name, is_input)
        self.owner: dict[int, tuple[int, str, bool]] = {}
        self.node_src: dict[int, tuple[list[int], list[float]]] = {}
        self.comp_index = {name: i for i, name in enumerate(arch.components)}
        self.arch_names = list(arch.components)
        # targets of connections/bindings that failed: not reported again as unconnected
        self.attempted: set[str] = set()
        # slot -> the (base) variable it holds an element of; public reference -> its slots
        # (one for a scalar, every element of an array; aliases share their base's slots)
        self.slot_var: dict[int, VariableInfo] = {}
        self.ref_slots: dict[str, list[int]] = {}
        # connections allowed to round a real source into an integer target
        self.rounding: set[int] = set()

    # -- helpers --------------------------------------------------------------------

    def err(self, loc: str, message: str) -> None:
        self.problems.append(self.arch.problem(loc, message))

    def fmu_var(self, comp: str, var: str) -> str:
        # an array element x[2] maps through its array's name
        base, sep, rest = var.partition("[")
        mapping = self.arch.components[comp].map
        if var in mapping:
            return mapping[var]
        return mapping.get(base, base) + sep + rest

    def variable(self, ref: str, loc: str) -> VariableInfo | None:
        comp, var = split_ref(ref)
        info = self.infos.get(comp)
        if info is None:
            return None
        decl = self.arch.components[comp]
        fmu_name = self.fmu_var(comp, var)
        reverse = {v: k for k, v in decl.map.items()}
        if fmu_name == var and var in reverse and reverse[var] != var:
            self.err(
                loc,
                f"{ref}: '{var}' is the FMU's own name of the role variable '{reverse[var]}' "
                f"(map: {{{reverse[var]}: {var}}}); refer to it as {comp}.{reverse[var]}",
            )
            return None
        try:
            v, _element = resolve_element(info, fmu_name)
        except KeyError:
            names = [n for n, x in info.variables.items() if x.causality in ("input", "output")]
            mapped = f" (mapped from '{var}')" if fmu_name != var else ""
            hint = _suggest(fmu_name, names)
            # lazy: only this message needs the role data (6 ms of every run's start-up)
            from vib.roles import ROLES

            role = ROLES.get(decl.role) if decl.role else None
            if not mapped and role is not None and var in {rv.name for rv in role.variables}:
                # a role variable the supplier names otherwise: say how to map it
                close = difflib.get_close_matches(fmu_name, names, n=3, cutoff=0.3)
                hint = (f"; '{var}' is a variable of the role '{decl.role}': if the FMU names it "
                        f"otherwise, add 'map: {{{var}: <name>}}' to the component"
                        + (f" (its inputs/outputs include {', '.join(repr(c) for c in close)})" if close else ""))
            self.err(loc, f"{comp} ({info.path.name}) has no variable '{fmu_name}'{mapped}" + hint)
            return None
        return v

    def add_slot(self, name: str, unit_name: str, unit: Unit | None) -> int:
        if name in self.index:
            return self.index[name]
        i = len(self.slot_names)
        self.slot_names.append(name)
        self.slot_units.append(unit_name)
        self.slot_unit_obj.append(unit)
        self.index[name] = i
        return i

    # -- stage 1: slots and checks ----------------------------------------------------

    def build_slots(self) -> None:
        arch = self.arch
        for ci, (name, decl) in enumerate(arch.components.items()):
            info = self.infos[name]
            reverse = {v: k for k, v in decl.map.items()}
            for k, v in decl.map.items():
                if v not in info.variables:
                    self.err(
                        f"components.{name}.map.{k}",
                        f"{name} ({info.path.name}) has no variable '{v}'"
                        + _suggest(v, list(info.variables)),
                    )
            for var in info.variables.values():
                if var.causality not in ("input", "output") or var.alias_of is not None:
                    continue
                if not exchangeable(info, var):
                    continue  # String, Binary, Clock: passed over unless connected (refused then)
                public = reverse.get(var.name, var.name)
                slots = []
                for element in var.element_names:
                    slot = self.add_slot(f"{name}.{public}{element[len(var.name):]}", var.unit_name, var.unit)
                    self.owner[slot] = (ci, element, var.causality == "input")
                    self.slot_var[slot] = var
                    slots.append(slot)
                self.ref_slots[f"{name}.{public}"] = slots
            # aliases are the variable they alias
            for var in info.variables.values():
                if var.alias_of is None or var.causality not in ("input", "output"):
                    continue
                base = info.base(var.name)
                base_ref = f"{name}.{reverse.get(base.name, base.name)}"
                if base_ref not in self.ref_slots:
                    continue
                public = reverse.get(var.name, var.name)
                self.ref_slots[f"{name}.{public}"] = self.ref_slots[base_ref]
                for element, slot in zip(var.element_names, self.ref_slots[base_ref], strict=True):
                    self.index.setdefault(f"{name}.{public}{element[len(var.name):]}", slot)
            self.check_parameters(name, info)

    def check_parameters(self, name: str, info: ModelInfo) -> None:
        decl = self.arch.components[name]
        for pname, value in decl.parameters.items():
            loc = f"components.{name}.parameters.{pname}"
            fmu_name = decl.map.get(pname, pname)
            var = info.variables.get(fmu_name)
            if var is None:
                params = [n for n, v in info.variables.items() if v.causality == "parameter"]
                self.err(loc, f"{name} ({info.path.name}) has no parameter '{fmu_name}'" + _suggest(fmu_name, params))
                continue
            if var.causality != "parameter":
                self.err(
                    loc,
                    f"'{fmu_name}' of {name} is not a parameter (causality '{var.causality}'); "
                    + ("drive it with a connection or a profile binding" if var.causality == "input" else "it cannot be set"),
                )
                continue
            if var.variability == "constant":
                self.err(loc, f"'{fmu_name}' of {name} is a constant and cannot be set")
                continue
            expected = {"real": (float, int), "integer": (int,), "boolean": (bool,), "string": (str,)}.get(var.type)
            if expected is None or (isinstance(value, bool) and var.type != "boolean") or not isinstance(value, expected):
                self.err(loc, f"expected a {var.type} value for '{fmu_name}' ({var.fmi_type}) (got {value!r})")
                continue
            if var.type in ("real", "integer"):
                v = float(value)
                if (var.min is not None and v < var.min) or (var.max is not None and v > var.max):
                    self.err(loc, f"value {value!r} is outside the range [{var.min}, {var.max}] of '{fmu_name}'")

    def source_slots(self, ref: str, loc: str) -> list[int] | None:
        """Slots of a connection/node/probe source: an FMU output (every element of an
        array, or one element ``x[i]``) or a node."""
        comp, var = split_ref(ref)
        if not var:
            return [self.index[ref]] if ref in self.index else None
        v = self.variable(ref, loc)
        if v is None:
            return None
        if v.causality != "output":
            self.err(loc, f"cannot use {ref} as a source: its causality is '{v.causality}', expected 'output'")
            return None
        if not exchangeable(self.infos[comp], v):
            self.err(loc, f"cannot connect {ref}: it is a {v.fmi_type} variable; vib exchanges numeric "
                     "variables only (Real/Float, Integer and IntN/UIntN, Boolean, Enumeration)")
            return None
        return self._slots_of(ref)

    def _slots_of(self, ref: str) -> list[int]:
        if ref in self.ref_slots:
            return list(self.ref_slots[ref])
        return [self.index[ref]]

    def source_slot(self, ref: str, loc: str) -> int | None:
        """The one slot of a scalar source (nodes, probes)."""
        slots = self.source_slots(ref, loc)
        if slots is None:
            return None
        if len(slots) != 1:
            self.err(loc, f"{ref} is an array of {len(slots)} elements; name one element, e.g. {ref}[1]")
            return None
        return slots[0]

    def signal_slot(self, ref: str, loc: str) -> int | None:
        """Slot of a recorded signal (probe, fuel): any exchanged input/output or a node."""
        if ref in self.index:
            return self.index[ref]
        _comp, var = split_ref(ref)
        if not var:
            return None  # unknown nodes are reported by the manifest stage
        v = self.variable(ref, loc)
        if v is None:
            return None
        if v.causality not in ("input", "output"):
            self.err(loc, f"cannot record {ref}: only inputs and outputs are exchanged and recorded "
                     f"(it is a {v.fmi_type} {v.causality})")
        elif v.shape:
            self.err(loc, f"{ref} is an array; name one element, e.g. {ref}[1]")
        else:
            self.err(loc, f"cannot record {ref}: {v.fmi_type} variables are not numeric")
        return None

    def check_signal_unit(self, slot: int | None, loc: str, ref: str, what: str, exps: tuple[int, ...],
                          unit_text: str) -> None:
        """A probe must be a power, a fuel signal a mass flow (in any unit of that dimension)."""
        if slot is None:
            return
        unit = self.slot_unit_obj[slot]
        if unit is None:
            if self.slot_units[slot]:
                self.err(loc, f"{what} {ref} has the unit '{self.slot_units[slot]}', which vib does not "
                         f"understand and the FMU does not define; expected {unit_text}")
            else:
                self.notes.append(f"{loc}: {ref} declares no unit; taken as {unit_text.split()[0]}")
            return
        if tuple(unit.exponents) != exps:
            self.err(loc, f"{what} {ref} has the unit {_unit_str(unit, self.slot_units[slot])}, "
                     f"expected {unit_text}")

    def target_slots(self, ref: str, loc: str, what: str) -> list[int] | None:
        v = self.variable(ref, loc)
        if v is None:
            return None
        comp, _var = split_ref(ref)
        if v.causality != "input":
            self.err(loc, f"cannot drive {ref} by {what}: its causality is '{v.causality}', expected 'input'")
            return None
        if not exchangeable(self.infos[comp], v):
            self.err(loc, f"cannot drive {ref}: it is a {v.fmi_type} variable; vib exchanges numeric "
                     "variables only (Real/Float, Integer and IntN/UIntN, Boolean, Enumeration)")
            return None
        slots = self._slots_of(ref)
        for slot in slots:
            if slot in self.in_source or any(b.slot == slot for b in self.profile_bindings):
                self.err(loc, f"{ref} is driven more than once (fan-in only through a node)")
                return None
        return slots

    def target_slot(self, ref: str, loc: str, what: str) -> int | None:
        slots = self.target_slots(ref, loc, what)
        if slots is None:
            return None
        if len(slots) != 1:
            self.err(loc, f"{ref} is an array of {len(slots)} elements; bind one element, e.g. {ref}[1]")
            return None
        return slots[0]

    def initial_value(self, slot: int) -> float:
        """The start value of an input element (what the FMU has until it is set), else 0."""
        var = self.slot_var.get(slot)
        if var is None or slot not in self.owner:
            return 0.0
        if var.shape:
            element = self.owner[slot][1]
            _v, flat = resolve_element(self.infos[self.arch_names[self.owner[slot][0]]], element)
            return float(var.start_values[flat]) if flat < len(var.start_values) else 0.0
        start = var.start
        if isinstance(start, bool):
            return 1.0 if start else 0.0
        if isinstance(start, int | float):
            return float(start)
        return 0.0

    def type_problem(self, src: int, dst: int, rounding: bool) -> str | None:
        """Why a value of slot ``src`` cannot drive input slot ``dst``, or None."""
        sv = self.slot_var.get(src)
        dv = self.slot_var.get(dst)
        s_type = "real" if sv is None else sv.type
        d_type = "real" if dv is None else dv.type
        if d_type == "real" or s_type == d_type or (d_type == "integer" and s_type == "boolean"):
            return None
        if rounding:
            return None
        s_name = "a node (Real)" if sv is None else f"{sv.fmi_type}"
        assert dv is not None
        return (f"a {s_name} source cannot drive the {dv.fmi_type} input {self.slot_names[dst]} without "
                "rounding; set 'rounding: true' on the connection to round to the nearest integer"
                + (" (non-zero is true)" if d_type == "boolean" else ""))

    def build_nodes(self) -> None:
        arch = self.arch
        # node slots first so that nodes can feed nodes
        for name, node in arch.nodes.items():
            unit_obj: Unit | None = None
            unit_name = node.unit or ""
            if node.unit:
                try:
                    unit_obj = parse_unit(node.unit)
                except UnitError as e:
                    self.err(f"nodes.{name}.unit", str(e))
            self.add_slot(name, unit_name, unit_obj)
        for name, node in arch.nodes.items():
            slot = self.index[name]
            srcs: list[int] = []
            coefs: list[float] = []
            for i, ni in enumerate(node.inputs):
                loc = f"nodes.{name}.inputs[{i}]"
                s = self.source_slot(ni.source, loc)
                if s is None:
                    continue
                if s == slot:
                    self.err(loc, f"node {name} cannot sum itself")
                    continue
                if self.slot_unit_obj[slot] is None and not self.slot_units[slot]:
                    # the node takes the unit of its first input
                    self.slot_unit_obj[slot] = self.slot_unit_obj[s]
                    self.slot_units[slot] = self.slot_units[s]
                conv = _convert(self.slot_unit_obj[s], self.slot_units[s], self.slot_unit_obj[slot], self.slot_units[slot])
                if isinstance(conv, str):
                    self.err(loc, f"cannot sum {ni.source} into node {name}: {conv}")
                    continue
                a, b = conv
                if b != 0.0:
                    self.err(loc, f"cannot sum {ni.source} into node {name}: affine unit conversion (offset {b}) is not a sum")
                    continue
                srcs.append(s)
                coefs.append(ni.gain * a)
            self.node_src[slot] = (srcs, coefs)

    def build_connections(self) -> None:
        for i, conn in enumerate(self.arch.connections):
            loc = f"connections[{i}]"
            self.attempted.add(conn.target)
            for gain_or_offset, value in (("gain", conn.gain), ("offset", conn.offset)):
                if not np.isfinite(value):
                    self.err(f"{loc}.{gain_or_offset}", f"{gain_or_offset} must be a finite number (got {value})")
            srcs = self.source_slots(conn.source, loc)
            dsts = self.target_slots(conn.target, loc, f"a connection from {conn.source}")
            if srcs is None or dsts is None:
                continue
            if len(srcs) != len(dsts):
                self.err(loc, f"cannot connect {conn.source} ({len(srcs)} value{'s' if len(srcs) > 1 else ''}) "
                         f"-> {conn.target} ({len(dsts)} value{'s' if len(dsts) > 1 else ''}): the sizes differ; "
                         "connect elements one by one (x[i] -> y[j])")
                continue
            for s, d in zip(srcs, dsts, strict=True):
                problem = self.type_problem(s, d, conn.rounding)
                if problem is not None:
                    self.err(loc, f"cannot connect {conn.source} -> {conn.target}: {problem}")
                    break
                if conn.suppress_unit_conversion:
                    a, b = 1.0, 0.0
                else:
                    conv = _convert(self.slot_unit_obj[s], self.slot_units[s], self.slot_unit_obj[d], self.slot_units[d])
                    if isinstance(conv, str):
                        self.err(loc, f"cannot connect {conn.source} -> {conn.target}: {conv}; "
                                 "set 'suppress_unit_conversion: true' on the connection to connect anyway")
                        break
                    a, b = conv
                self.in_source[d] = (s, conn.gain * a, conn.gain * b + conn.offset)

    def build_bindings(self) -> None:
        prof = self.profile
        for i, binding in enumerate(self.arch.inputs):
            loc = f"inputs[{i}]"
            channel = None
            if prof is not None:
                channel = prof.channels.get(binding.channel)
                if channel is None:
                    self.err(loc, f"the profile has no channel '{binding.channel}'" + _suggest(binding.channel, list(prof.channels)))
            for order, ref in enumerate((binding.to, *binding.derivatives)):
                self.attempted.add(ref)
                d = self.target_slot(ref, loc, f"profile channel '{binding.channel}'")
                if d is None:
                    continue
                a, b = 1.0, 0.0
                dv = self.slot_var.get(d)
                if dv is not None and dv.type != "real":
                    treatment = getattr(channel, "treatment", None)
                    if order > 0 or (channel is not None and treatment != "hold"):
                        self.err(loc, f"channel '{binding.channel}' ({treatment}) cannot drive the {dv.fmi_type} "
                                 f"input {ref}: only a 'hold' channel (piecewise constant) drives an "
                                 "integer or Boolean input (its samples are rounded; Boolean: non-zero is true)")
                        continue
                if channel is not None:
                    continuity = getattr(channel, "continuity", 2)
                    if order > 0 and continuity < order:
                        treatment = getattr(channel, "treatment", "?")
                        self.err(
                            loc,
                            f"{ref} needs derivative {order} of channel '{binding.channel}', but its "
                            f"treatment '{treatment}' is only C{max(continuity, 0)}"
                            + (" (discontinuous)" if continuity < 0 else "")
                            + "; use 'interpolate' or 'smooth'",
                        )
                        continue
                    si: Unit = getattr(channel, "si_unit")  # noqa: B009 - channels: object
                    if order:
                        exps = list(si.exponents)
                        exps[2] -= order
                        si = Unit(tuple(exps), 1.0, 0.0, f"({si.name})/s{order if order > 1 else ''}")
                    else:
                        si = Unit(si.exponents, 1.0, 0.0, si.name)
                    conv = _convert(si, si.name, self.slot_unit_obj[d], self.slot_units[d])
                    if isinstance(conv, str):
                        self.err(loc, f"channel '{binding.channel}' (unit {getattr(channel, 'unit', '?')!r}) cannot drive {ref}: {conv}")
                        continue
                    a, b = conv
                self.profile_bindings.append(
                    ProfileBinding(d, binding.channel, order, binding.gain * a, binding.gain * b + binding.offset)
                )

    def check_unconnected(self) -> None:
        bound = {b.slot for b in self.profile_bindings}
        for name, decl in self.arch.components.items():
            info = self.infos[name]
            missing = []
            for var in info.variables.values():
                if var.causality != "input":
                    continue
                if var.alias_of is not None or not exchangeable(info, var):
                    continue
                public = {v: k for k, v in decl.map.items()}.get(var.name, var.name)
                slots = self.ref_slots.get(f"{name}.{public}", [])
                if slots and any(s in self.in_source or s in bound for s in slots):
                    continue  # undriven elements of a partly connected array keep their start
                if any(self.slot_names[s] in self.attempted for s in slots):
                    continue
                if f"{name}.{public}" in self.attempted:
                    continue
                allowed = decl.unconnected == "allow" or (
                    isinstance(decl.unconnected, tuple) and public in decl.unconnected
                )
                if not allowed:
                    missing.append(public)
            if missing:
                self.err(
                    f"components.{name}",
                    f"inputs of {name} are neither connected nor bound to the profile: "
                    f"{', '.join(missing)}; connect them, or list them under 'unconnected:' to keep their start values",
                )
            if isinstance(decl.unconnected, tuple):
                for u in decl.unconnected:
                    v = info.variables.get(decl.map.get(u, u))
                    if v is None or v.causality != "input":
                        self.err(f"components.{name}.unconnected", f"'{u}' is not an input of {name}" + _suggest(u, [n for n, x in info.variables.items() if x.causality == "input"]))

    # -- stage 2: graph and schedule --------------------------------------------------

    def edges(self) -> dict[int, list[int]]:
        """Dependency edges: u -> v means v must be computed after u."""
        succ: dict[int, list[int]] = {i: [] for i in range(len(self.slot_names))}
        for d, (s, _a, _b) in self.in_source.items():
            succ[s].append(d)
        for n, (srcs, _c) in self.node_src.items():
            for s in srcs:
                succ[s].append(n)
        # feedthrough inside components
        for ci, name in enumerate(self.arch.components):
            info = self.infos[name]
            decl = self.arch.components[name]
            reverse = {v: k for k, v in decl.map.items()}
            inputs = {v.name: self.ref_slots[f"{name}.{reverse.get(v.name, v.name)}"] for v in info.variables.values()
                      if v.causality == "input" and f"{name}.{reverse.get(v.name, v.name)}" in self.ref_slots
                      and v.alias_of is None}
            for v in info.variables.values():
                ref = f"{name}.{reverse.get(v.name, v.name)}"
                if v.causality != "output" or v.alias_of is not None or ref not in self.ref_slots:
                    continue
                deps = inputs.keys() if v.dependencies is None else [
                    info.base(x).name for x in v.dependencies if x in info.variables and info.base(x).name in inputs]
                for o in self.ref_slots[ref]:
                    for x in deps:
                        for i_slot in inputs[x]:
                            succ[i_slot].append(o)
            del ci
        return succ

    def schedule(self) -> tuple[list[Op], list[Exchange], list[Loop]]:
        succ = self.edges()
        sccs = _tarjan(len(self.slot_names), succ)  # reverse topological order
        sccs.reverse()
        profile_slots = {b.slot for b in self.profile_bindings}
        n_comp = len(self.arch.components)
        # what each component has set / read so far in the pass
        set_done: list[set[int]] = [set() for _ in range(n_comp)]
        read_done: list[set[int]] = [set() for _ in range(n_comp)]
        final: set[int] = set(profile_slots)
        # inputs nobody drives keep their start value: final from the start, never set
        for slot, (ci, _v, is_in) in self.owner.items():
            if is_in and slot not in self.in_source and slot not in profile_slots:
                final.add(slot)
                set_done[ci].add(slot)
        comp_inputs: list[list[int]] = [[] for _ in range(n_comp)]
        comp_outputs: list[list[int]] = [[] for _ in range(n_comp)]
        for slot, (ci, _v, is_in) in sorted(self.owner.items()):
            (comp_inputs if is_in else comp_outputs)[ci].append(slot)
        out_deps: dict[int, set[int]] = {}
        for u, vs in succ.items():
            for v in vs:
                if v in self.owner and not self.owner[v][2]:
                    out_deps.setdefault(v, set()).add(u)

        ops: list[Op] = []
        loops: list[Loop] = []

        def exchange_for(ci: int, need: int, avail: set[int]) -> Exchange:
            sets = [s for s in comp_inputs[ci] if s in avail and s not in set_done[ci]]
            gets = [o for o in comp_outputs[ci] if o not in read_done[ci]
                    and out_deps.get(o, set()) <= (avail | set_done[ci] | set(sets))]
            if need not in gets:
                gets.append(need)
            set_done[ci].update(sets)
            read_done[ci].update(gets)
            return self._exchange(ci, sets, gets)

        for scc in sccs:
            if len(scc) == 1 and scc[0] not in succ[scc[0]]:
                v = scc[0]
                op = self._single(v, final, read_done, exchange_for)
                if op is not None:
                    _append(ops, op)
                final.add(v)
                continue
            loop = self._loop(scc, succ, final, set_done, read_done, comp_inputs, comp_outputs, out_deps, len(loops))
            if loop is None:
                continue
            loops.append(loop)
            ops.append(loop)
            final.update(scc)

        # inputs computed after their component was last exchanged (no feedthrough to any
        # output) must still be set before doStep
        late = []
        for ci in range(n_comp):
            rest = [s for s in comp_inputs[ci] if s not in set_done[ci]]
            if rest:
                late.append(self._exchange(ci, rest, []))
        return ops, late, loops

    def _exchange(self, ci: int, sets: list[int], gets: list[int]) -> Exchange:
        return Exchange(
            component=ci,
            set_slots=np.array(sets, dtype=np.intp),
            set_vars=tuple(self.owner[s][1] for s in sets),
            get_slots=np.array(gets, dtype=np.intp),
            get_vars=tuple(self.owner[o][1] for o in gets),
        )

    def _single(self, v: int, final: set[int], read_done: list[set[int]], exchange_for: object) -> Op | None:
        if v in self.in_source:
            s, a, b = self.in_source[v]
            return Transfer(np.array([v], np.intp), np.array([s], np.intp), np.array([a]), np.array([b]))
        if v in self.node_src:
            srcs, coefs = self.node_src[v]
            if not srcs:
                # a node nothing feeds (a subsystem's bus with no user here) is 0 throughout:
                # its slot starts at +0.0 (initial_value), the sum of no terms
                return None
            if len(srcs) == 1:
                # one term: 0.0 + coef * x (numpy's and the kernel's sum of one product) is
                # coef * x + 0.0, a transfer, which merges with its neighbours
                return Transfer(np.array([v], np.intp), np.array(srcs, np.intp), np.array(coefs, np.float64),
                                np.zeros(1))
            return NodeSum(v, np.array(srcs, np.intp), np.array(coefs, np.float64))
        if v in self.owner:
            ci, _var, is_in = self.owner[v]
            if is_in:
                return None  # profile-bound or left at start: nothing to compute
            if v in read_done[ci]:
                return None
            return exchange_for(ci, v, final)  # type: ignore[operator, no-any-return]
        return None

    def _loop(
        self,
        scc: list[int],
        succ: Mapping[int, list[int]],
        final: set[int],
        set_done: list[set[int]],
        read_done: list[set[int]],
        comp_inputs: list[list[int]],
        comp_outputs: list[list[int]],
        out_deps: Mapping[int, set[int]],
        number: int,
    ) -> Loop | None:
        members = set(scc)
        inner = {u: [v for v in succ[u] if v in members] for u in scc}
        tear = _choose_tears(members, inner, lambda u: u in self.in_source)
        # order the members with the tear edges cut
        cut = {u: [v for v in inner[u] if v not in tear] for u in scc}
        order = _toposort(list(members), cut)
        avail = set(final) | set(tear)
        body: list[Exchange | Transfer | NodeSum] = []
        loop_set: dict[int, set[int]] = {}
        for v in order:
            if v in tear:
                continue
            if v in self.in_source or v in self.node_src:
                op = self._single(v, avail, read_done, None)
                assert op is not None
                assert not isinstance(op, Loop)
                _append(body, op)
            elif v in self.owner and not self.owner[v][2]:
                ci = self.owner[v][0]
                # inside a loop every evaluation sets the loop's inputs again
                sets = [s for s in comp_inputs[ci] if s in avail and (s in members or s not in set_done[ci])]
                gets = [o for o in comp_outputs[ci] if o in members and o not in loop_set.setdefault(ci, set())
                        and out_deps.get(o, set()) <= (avail | set_done[ci])]
                if v not in gets:
                    gets.append(v)
                loop_set[ci].update(gets)
                set_done[ci].update(sets)
                read_done[ci].update(gets)
                body.append(self._exchange(ci, sets, gets))
            avail.add(v)
        tear_sorted = sorted(tear)
        update = Transfer(
            np.array(tear_sorted, np.intp),
            np.array([self.in_source[t][0] for t in tear_sorted], np.intp),
            np.array([self.in_source[t][1] for t in tear_sorted]),
            np.array([self.in_source[t][2] for t in tear_sorted]),
        )
        names = tuple(self.slot_names[u] for u in sorted(scc))
        comps = sorted({self.slot_names[u].split(".")[0] for u in scc if u in self.owner})
        name = f"loop{number + 1}: " + " <-> ".join(comps)
        _log.debug("algebraic loop %s over %s, tearing %s", name, names, [self.slot_names[t] for t in tear_sorted])
        return Loop(name, names, np.array(tear_sorted, np.intp), tuple(body), update)


def _reads(op: Op) -> set[int]:
    """Slots an operation reads (a loop: its body's and its update's)."""
    if isinstance(op, Exchange):
        return {int(s) for s in op.set_slots}
    if isinstance(op, Loop):
        out = {int(s) for s in op.update.src}
        for b in op.body:
            out |= _reads(b)
        return out
    return {int(s) for s in op.src}


def _writes(op: Op) -> set[int]:
    """Slots an operation writes (a loop: its tear slots and its body's)."""
    if isinstance(op, Exchange):
        return {int(s) for s in op.get_slots}
    if isinstance(op, Transfer):
        return {int(s) for s in op.dst}
    if isinstance(op, NodeSum):
        return {op.dst}
    out = {int(s) for s in op.tear}
    for b in op.body:
        out |= _writes(b)
    return out


def _fuse_post_loop_gets(ops: Sequence[Op]) -> list[Op]:
    """Read a loop component's outputs for after the loop in its last exchange of the body.

    The schedule reads, after a loop, the outputs of the loop's components that the loop
    does not need (a pump's shaft power, an actuator's hydraulic power, a load's electric
    power) in an exchange of their own: a get without sets, one FMI call per component and
    point. Each loop solve ends with a body evaluation at the solution (Newton's method: the
    residual at the final iterate is the last evaluation, also when the guess converges at
    once; the scipy methods: one evaluation at their result), so the body's last exchange
    of that component leaves it with the inputs the separate get sees. Reading those
    outputs in that exchange too (one call with more value references; a get after the
    sets of the same call, which FMI 2 and 3 allow in every state the body's exchange runs
    in) leaves their values after the loop the same bits, and the separate call goes.

    A get-only exchange P after loop L is fused into the last exchange B of its component
    in L's body when

    1. P sets nothing (its component's inputs are the ones B set at the solution);
    2. P comes before the next loop, and no exchange of its component lies between L and P
       (the component is called in no other way between B's last call and P);
    3. no operation between L and P reads or writes a slot P reads (they saw the value of
       the previous point before and would see the new one), and no operation of L (body,
       update, tear) does: the values read at intermediate iterates are used by nothing,
       so every value the loop and the operations up to P compute stays the same.

    Non-finite values: the communication point's check of every slot sees the fused slots
    with their values at the solution, the same bits as before, so it reports the same
    signals; an intermediate iterate's NaN in a fused slot is overwritten by the solution's
    value before that check.
    The residual check, which names the non-finite signals when a residual is NaN/inf,
    leaves the fused slots out (:meth:`Loop.residual_values`), as they held the previous
    point's finite values there before; hence 2.'s "before the next loop", so that at any
    later loop's residual every fused slot of an earlier loop already holds its new value,
    as it did. FMI errors: the fused values are read at every iterate, so an FMU that
    refuses the get of one of them at an intermediate iterate fails there (it would have
    failed at the solution's get otherwise).
    """
    out = list(ops)
    i = 0
    while i < len(out):
        loop = out[i]
        if not isinstance(loop, Loop):
            i += 1
            continue
        body = list(loop.body)
        last = {b.component: n for n, b in enumerate(body) if isinstance(b, Exchange)}
        in_loop = _reads(loop) | _writes(loop)
        between_reads: set[int] = set()
        between_writes: set[int] = set()
        called: set[int] = set()
        fused: list[int] = []
        j = i + 1
        while j < len(out) and not isinstance(out[j], Loop):
            op = out[j]
            if isinstance(op, Exchange):
                gets = {int(s) for s in op.get_slots}
                if (op.component in last and op.component not in called and not len(op.set_slots)
                        and not gets & (in_loop | between_reads | between_writes)):
                    b = body[last[op.component]]
                    assert isinstance(b, Exchange)
                    body[last[op.component]] = Exchange(
                        b.component, b.set_slots, b.set_vars,
                        np.concatenate([b.get_slots, op.get_slots]), b.get_vars + op.get_vars,
                    )
                    fused += [int(s) for s in op.get_slots]
                    in_loop |= gets
                    called.add(op.component)
                    del out[j]
                    continue
                called.add(op.component)
            between_reads |= _reads(op)
            between_writes |= _writes(op)
            j += 1
        if fused:
            out[i] = Loop(loop.name, loop.variables, loop.tear, tuple(body), loop.update,
                          np.concatenate([loop.after, np.array(fused, dtype=np.intp)]))
        i += 1
    # transfers that became neighbours are merged as the schedule merges them
    merged: list[Op] = []
    for op in out:
        _append(merged, op)
    return merged


def _drop_unread_gets(ops: Sequence[Op], keep: set[int]) -> list[Op]:
    """The schedule without the reads of outputs nothing uses.

    The schedule reads every output of a component whose dependencies are known at its
    exchange, also those that feed nothing: no connection, node, loop, transfer and no
    recorded signal (probes, fuel signals and ``record.variables`` are recorded; with
    ``record: {signals: all}`` every slot is, so nothing is dropped). ``keep`` is the slots
    some operation reads plus the recorded ones; every other output is not read (a get has
    no effect on an FMU's state in FMI 2 or 3, so every value read is the same bits), and
    an exchange left with neither sets nor gets goes (neighbouring transfers merge as the
    schedule merges them). Such a slot keeps its start value (0.0 for an output) for the
    whole run; a NaN or infinity in it is then not reported, since vib does not read it.
    """
    out: list[Op] = []
    for op in ops:
        if isinstance(op, Exchange):
            kept = _read_only(op, keep)
            if kept is not None:
                _append(out, kept)
            continue
        if isinstance(op, Loop):
            body: list[Exchange | Transfer | NodeSum] = []
            for b in op.body:
                kept_b = _read_only(b, keep) if isinstance(b, Exchange) else b
                if kept_b is not None:
                    _append(body, kept_b)
            after = op.after[np.isin(op.after, np.fromiter(keep, dtype=np.intp, count=len(keep)))]
            op = Loop(op.name, op.variables, op.tear, tuple(body), op.update, after)
        _append(out, op)
    return out


def _read_only(op: Exchange, keep: set[int]) -> Exchange | None:
    """``op`` reading only the slots in ``keep``; None when it then sets and gets nothing."""
    idx = [i for i, s in enumerate(op.get_slots) if int(s) in keep]
    if len(idx) == len(op.get_slots):
        return op
    if not idx and not len(op.set_slots):
        return None
    return Exchange(op.component, op.set_slots, op.set_vars, op.get_slots[idx], tuple(op.get_vars[i] for i in idx))


def _append(ops: list[Any], op: object) -> None:
    """Append, merging consecutive transfers into one vectorised transfer."""
    if isinstance(op, Transfer) and ops and isinstance(ops[-1], Transfer):
        last = ops[-1]
        # a transfer may only merge if it does not read what the previous one writes
        if not np.isin(op.src, last.dst).any():
            ops[-1] = Transfer(
                np.concatenate([last.dst, op.dst]),
                np.concatenate([last.src, op.src]),
                np.concatenate([last.a, op.a]),
                np.concatenate([last.b, op.b]),
            )
            return
    ops.append(op)


def _tarjan(n: int, succ: Mapping[int, list[int]]) -> list[list[int]]:
    """Strongly connected components, iteratively (reverse topological order)."""
    index = [-1] * n
    low = [0] * n
    on_stack = [False] * n
    stack: list[int] = []
    out: list[list[int]] = []
    counter = 0
    for root in range(n):
        if index[root] != -1:
            continue
        work = [(root, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on_stack[v] = True
            children = succ[v]
            recurse = False
            for j in range(i, len(children)):
                w = children[j]
                if index[w] == -1:
                    work.append((v, j + 1))
                    work.append((w, 0))
                    recurse = True
                    break
                if on_stack[w]:
                    low[v] = min(low[v], index[w])
            if recurse:
                continue
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    comp.append(w)
                    if w == v:
                        break
                out.append(sorted(comp))
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[v])
    return out


def _toposort(nodes: list[int], succ: Mapping[int, list[int]]) -> list[int]:
    indeg = {u: 0 for u in nodes}
    for u in nodes:
        for v in succ[u]:
            indeg[v] += 1
    ready = sorted(u for u in nodes if indeg[u] == 0)
    out = []
    while ready:
        u = ready.pop(0)
        out.append(u)
        for v in sorted(succ[u]):
            indeg[v] -= 1
            if indeg[v] == 0:
                ready.append(v)
        ready.sort()
    if len(out) != len(nodes):
        msg = "internal error: cycle left after tearing"
        raise AssertionError(msg)
    return out


def _cyclic_size(members: set[int], succ: Mapping[int, list[int]]) -> int:
    """Number of vertices that still lie on a cycle (in a non-trivial SCC)."""
    order = sorted(members)
    local = {u: i for i, u in enumerate(order)}
    graph = {local[u]: [local[v] for v in succ[u] if v in members] for u in order}
    return sum(len(c) for c in _tarjan(len(order), graph) if len(c) > 1 or c[0] in graph[c[0]])


def _choose_tears(members: set[int], inner: Mapping[int, list[int]], tearable: Callable[[int], bool]) -> set[int]:
    """Greedy feedback set of input slots: cut the incoming edges of the chosen slots.

    Each round tears the candidate that leaves the fewest variables on a cycle (ties: more
    incoming edges, then declaration order), so the loop solver iterates on as few
    coupling variables as possible whatever order the manifest declares things in.
    """
    tear: set[int] = set()
    candidates = sorted(u for u in members if tearable(u))

    def cut_graph(extra: int | None = None) -> dict[int, list[int]]:
        cut = tear | ({extra} if extra is not None else set())
        return {u: [v for v in inner[u] if v not in cut] for u in members}

    while _cyclic_size(members, cut_graph()):
        indeg = {u: 0 for u in members}
        for u in members:
            for v in cut_graph()[u]:
                indeg[v] += 1
        best = min(
            (u for u in candidates if u not in tear),
            key=lambda u: (_cyclic_size(members, cut_graph(u)), -indeg[u], u),
        )
        tear.add(best)
    return tear


def wire(
    arch: Architecture, infos: Mapping[str, ModelInfo], profile: ProfileLike | None = None,
    *, fuse: bool = True, prune: bool = True,
) -> WiredSystem:
    """Check an architecture against its FMUs and build the schedule.

    Parameters
    ----------
    arch
        The flattened architecture.
    infos
        Model information per component name.
    profile
        The flight profile, to check channel names, units and smoothness of bindings.
    fuse
        Read the outputs of a loop's components that only the operations after the loop
        use in the loop body's exchanges (:func:`_fuse_post_loop_gets`; the same values,
        fewer FMI calls). False keeps an exchange of their own after the loop: the
        schedule to compare against.
    prune
        Read only the outputs something uses: a connection, node, loop, probe, fuel signal
        or the record (:func:`_drop_unread_gets`; the same values of everything vib uses,
        fewer values and calls). False reads every output of every component at every
        point: the schedule to compare against.

    Raises
    ------
    WiringError
        Listing every problem found.
    """
    b = _Builder(arch, infos, profile)
    b.build_slots()
    b.build_nodes()
    b.build_connections()
    b.build_bindings()
    b.check_unconnected()
    wanted: list[int | None] = []
    power = "a power (W, kW, hp, ...)"
    flow = "a mass flow (kg/s, kg/h, lb/h, ...)"
    for name, probe in arch.probes.items():
        slot = b.signal_slot(probe.signal, f"probes.{name}")
        b.check_signal_unit(slot, f"probes.{name}.signal", probe.signal, "probe", _POWER, power)
        wanted.append(slot)
    for i, f in enumerate(arch.fuel):
        slot = b.signal_slot(f, f"fuel[{i}]")
        b.check_signal_unit(slot, f"fuel[{i}]", f, "fuel signal", _MASS_FLOW, flow)
        wanted.append(slot)
    for i, f in enumerate(arch.baseline_fuel):
        slot = b.signal_slot(f, f"baseline_fuel[{i}]")
        b.check_signal_unit(slot, f"baseline_fuel[{i}]", f, "baseline fuel signal", _MASS_FLOW, flow)
        wanted.append(slot)
    for i, extra in enumerate(arch.record.variables):
        wanted.append(b.signal_slot(extra, f"record.variables[{i}]"))
    if b.problems:
        raise WiringError(b.problems)
    ops, late, loops = b.schedule()
    if fuse:
        ops = _fuse_post_loop_gets(ops)
    record_slots = (
        np.arange(len(b.slot_names), dtype=np.intp)
        if arch.record.signals == "all"
        else np.array(sorted({s for s in wanted if s is not None} | {b.index[n] for n in arch.nodes}), dtype=np.intp)
    )
    if prune:
        keep = {int(s) for s in record_slots}
        for op in (*ops, *late):
            keep |= _reads(op)
        ops = _drop_unread_gets(ops, keep)
    loops = [op for op in ops if isinstance(op, Loop)]
    node_targets: dict[str, list[tuple[int, float, float]]] = {n: [] for n in arch.nodes}
    for d, (s, a, off) in b.in_source.items():
        name = b.slot_names[s]
        if name in node_targets:
            node_targets[name].append((d, a, off))
    return WiredSystem(
        architecture=arch,
        components=tuple(
            ComponentPlan(name, infos[name], {decl.map.get(k, k): v for k, v in decl.parameters.items()},
                          interface_for(decl, infos[name].interfaces), decl.integrator)
            for name, decl in arch.components.items()
        ),
        slot_names=tuple(b.slot_names),
        slot_units=tuple(b.slot_units),
        profile_bindings=tuple(b.profile_bindings),
        schedule=tuple(ops),
        late=tuple(late),
        loops=tuple(loops),
        node_slots={n: b.index[n] for n in arch.nodes},
        node_targets={k: tuple(v) for k, v in node_targets.items()},
        record_slots=record_slots,
        notes=tuple(b.notes),
        slot_si=tuple(_si_of(u, n) for u, n in zip(b.slot_unit_obj, b.slot_units, strict=True)),
        initial_values=tuple(b.initial_value(i) for i in range(len(b.slot_names))),
    )


def _si_of(unit: Unit | None, name: str) -> tuple[float, float, str]:
    """(a, b, SI name) with SI = a * value + b for a slot's unit."""
    if unit is None:
        return (1.0, 0.0, name)
    return (unit.factor, unit.offset, si_unit(unit).name)
