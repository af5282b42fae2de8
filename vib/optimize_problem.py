"""The problem ``vib optimize`` solves (:mod:`vib.optimize`): variables, objectives, constraints.

``--vary comp.param=LO:HI[:int]`` and ``--vary slot=A,B`` become :class:`Variable` s, an
objective key (``fuel``, ``PROBE.peak``, ``domain:D.STAT``, ``summary:SECTION.KEY``) a
:class:`Quantity` read from a run summary, ``'bus_1.peak <= 120 kW'`` a :class:`Constraint`
with its units checked through :mod:`vib.units`. :func:`load_problem` checks all of them
against the manifest or design space before any run (every problem at once, one
:class:`~vib.errors.StudyError`).
"""

from __future__ import annotations

import difflib
import itertools
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from vib.errors import StudyError, UnitError
from vib.fuel import engines_of, equipment_mass
from vib.manifest import load_architecture
from vib.simulation import load_components
from vib.study import (
    check_sets,
    load_space,
)
from vib.units import conversion, describe_dimensions, parse_unit

__all__ = [
    "Constraint",
    "Objective",
    "Problem",
    "Quantity",
    "Variable",
    "load_problem",
    "parse_constraint",
    "parse_objective",
    "parse_quantity",
    "parse_variable",
]

# ---------------------------------------------------------------------------------------
# Variables


@dataclass(frozen=True, slots=True)
class Variable:
    """One design variable.

    ``kind`` ``real``: a component parameter in ``[low, high]``; ``integer``: a whole-number
    parameter in ``low..high``; ``slot``: a design-space slot, one of ``choices``.
    """

    name: str
    kind: Literal["real", "integer", "slot"]
    low: float = 0.0
    high: float = 0.0
    choices: tuple[str, ...] = ()
    text: str = field(default="", compare=False)  # the --vary item, for messages

    def genome_bounds(self) -> tuple[float, float]:
        """The interval the optimisers search; integers and choices own a unit-wide cell each."""
        if self.kind == "real":
            return self.low, self.high
        if self.kind == "integer":
            return self.low - 0.5, self.high + 0.5
        return -0.5, len(self.choices) - 0.5

    def decode(self, gene: float) -> float | int | str:
        """The design value of a genome coordinate (rounded to the nearest cell, clipped)."""
        if self.kind == "real":
            return float(min(max(gene, self.low), self.high))
        if self.kind == "integer":
            return int(min(max(math.floor(gene + 0.5), self.low), self.high))
        return self.choices[int(min(max(math.floor(gene + 0.5), 0), len(self.choices) - 1))]

    def as_dict(self) -> dict[str, Any]:
        if self.kind == "slot":
            return {"name": self.name, "kind": self.kind, "choices": list(self.choices)}
        low: float | int = int(self.low) if self.kind == "integer" else self.low
        high: float | int = int(self.high) if self.kind == "integer" else self.high
        return {"name": self.name, "kind": self.kind, "low": low, "high": high}


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def parse_variable(text: str) -> Variable:
    """Read ``--vary``: ``comp.param=LO:HI`` (real), ``comp.param=LO:HI:int`` (integer), or
    ``slot=A,B,...`` (the variants of a design-space slot to choose from).

    Raises
    ------
    StudyError
        A malformed item, non-finite bounds, ``LO >= HI``, integer bounds that are not whole.
    """
    where = f"--vary {text!r}"
    key, sep, value = text.partition("=")
    key, value = key.strip(), value.strip()
    if not sep or not key or not value:
        msg = f"{where}: expected component.parameter=LO:HI[:int] or slot=VARIANT,VARIANT,..."
        raise StudyError(msg)
    if "." not in key:
        choices = tuple(v.strip() for v in value.split(","))
        if any(not c for c in choices) or len(set(choices)) != len(choices):
            msg = f"{where}: expected slot=VARIANT[,VARIANT...] with distinct, non-empty variants"
            raise StudyError(msg)
        return Variable(key, "slot", choices=choices, text=text)
    parts = [p.strip() for p in value.split(":")]
    kind: Literal["real", "integer"] = "real"
    if len(parts) == 3 and parts[2] in ("int", "integer"):
        kind = "integer"
        parts = parts[:2]
    if len(parts) != 2 or not all(re.fullmatch(_NUMBER, p) for p in parts):
        msg = f"{where}: expected component.parameter=LO:HI (numbers) or LO:HI:int"
        raise StudyError(msg)
    low, high = float(parts[0]), float(parts[1])
    if not (math.isfinite(low) and math.isfinite(high)):
        msg = f"{where}: the bounds must be finite"
        raise StudyError(msg)
    if low >= high:
        msg = f"{where}: the lower bound {parts[0]} must be below the upper bound {parts[1]}"
        raise StudyError(msg)
    if kind == "integer" and not (low.is_integer() and high.is_integer()):
        msg = f"{where}: the bounds of an integer variable must be whole numbers"
        raise StudyError(msg)
    return Variable(key, kind, low, high, text=text)


# ---------------------------------------------------------------------------------------
# Quantities of a run summary: objectives and constraints


#: Short names of summary values: name -> (path in summary.json, unit, what it is).
ALIASES: dict[str, tuple[tuple[str, ...], str, str]] = {
    "fuel": (("fuel", "delta_kg"), "kg", "mission fuel delta against the no-offtake baseline"),
    "fuel_percent": (("fuel", "delta_percent"), "%", "fuel delta in % of the baseline's fuel"),
    "fuel_total": (("fuel_breakdown", "terms_kg", "total"), "kg",
                   "itemised fuel: shaft + bleed + ram drag + carriage of the equipment weight"),
    "weight": (("weight", "equipment_kg"), "kg", "declared equipment mass"),
    "weight_fuel": (("weight", "fuel_kg"), "kg", "fuel to carry the equipment mass"),
    "peak": (("total", "peak_W"), "W", "peak of the total non-propulsive power"),
    "average": (("total", "average_W"), "W", "mission average of the total power"),
    "energy": (("total", "energy_J"), "J", "mission energy of the total power"),
}
#: Criteria of a probe, a domain or the total: name -> (key in summary.json, unit).
STATISTICS: dict[str, tuple[str, str]] = {
    "peak": ("peak_W", "W"), "average": ("average_W", "W"), "energy": ("energy_J", "J"),
    "peak_time": ("peak_time_s", "s"),
}
#: Top-level sections of summary.json a ``summary:`` path may start with.
SUMMARY_SECTIONS = ("criteria", "domains", "total", "fuel", "fuel_breakdown", "weight", "loops", "nodes")

_SUFFIX_UNITS = (("_kg_per_kg", "1"), ("_kg_per_h", "kg/h"), ("_kg", "kg"), ("_W", "W"), ("_J", "J"),
                 ("_s", "s"), ("_percent", "%"))  # fmt: skip


@dataclass(frozen=True, slots=True)
class Quantity:
    """A number read from a run: a path into its summary, or a design variable (``param:``).

    ``unit`` is the unit the value is stored in (SI except ``%``).
    """

    key: str
    path: tuple[str, ...]
    unit: str
    kind: Literal["alias", "probe", "domain", "summary", "param"] = "summary"

    def value(self, summary: Mapping[str, Any], design: Mapping[str, Any]) -> float | None:
        """The value in a run's summary (``None`` when the run does not report it)."""
        if self.kind == "param":
            v = design.get(self.path[0])
            return float(v) if isinstance(v, (int, float)) else None
        node: Any = summary
        for part in self.path:
            if not isinstance(node, Mapping) or part not in node:
                return None
            node = node[part]
        if isinstance(node, bool) or not isinstance(node, (int, float)):
            return None
        return float(node)


def parse_quantity(key: str) -> Quantity:
    """Read a quantity key (the spelling is documented in docs/optimize.md):

    ``fuel``, ``fuel_percent``, ``fuel_total``, ``weight``, ``weight_fuel``, ``peak``,
    ``average``, ``energy`` (:data:`ALIASES`); ``PROBE.STAT`` or ``probe:PROBE.STAT`` with STAT
    one of ``peak average energy peak_time``; ``domain:DOMAIN.STAT``; ``total.STAT``;
    ``summary:a.b.c`` (any number in summary.json); ``param:comp.param`` (a varied parameter).

    Raises
    ------
    StudyError
        A key of none of these forms (with the closest alias).
    """
    key = key.strip()
    if key in ALIASES:
        path, unit, _ = ALIASES[key]
        return Quantity(key, path, unit, "alias")
    prefix, colon, rest = key.partition(":")
    if not colon:
        prefix, rest = "", key
    if prefix == "param":
        if "." not in rest:
            msg = f"'{key}': expected param:component.parameter"
            raise StudyError(msg)
        return Quantity(key, (rest,), "", "param")
    if prefix == "summary":
        path = tuple(p for p in rest.split("."))
        if not rest or any(not p for p in path) or path[0] not in SUMMARY_SECTIONS:
            msg = f"'{key}': expected summary:SECTION.KEY[.KEY...] with SECTION one of {', '.join(SUMMARY_SECTIONS)}"
            raise StudyError(msg)
        unit = next((u for suffix, u in _SUFFIX_UNITS if path[-1].endswith(suffix)), "")
        if not unit:
            unit = "kg" if "terms_kg" in path else "1"
        return Quantity(key, path, unit, "summary")
    if prefix not in ("", "probe", "domain"):
        msg = f"'{key}': unknown prefix '{prefix}:' (probe:, domain:, summary:, param:)"
        raise StudyError(msg)
    name, dot, stat = rest.rpartition(".")
    if not dot or not name or stat not in STATISTICS:
        near = difflib.get_close_matches(key, list(ALIASES), n=2, cutoff=0.6)
        hint = f" (did you mean {', '.join(repr(n) for n in near)}?)" if near else ""
        msg = (f"'{key}': not a known quantity{hint}: use {', '.join(ALIASES)}, PROBE.STAT, "
               f"domain:DOMAIN.STAT, summary:PATH or param:COMP.PARAM, STAT one of {', '.join(STATISTICS)}")
        raise StudyError(msg)
    field_name, unit = STATISTICS[stat]
    if prefix == "domain":
        return Quantity(key, ("domains", name, field_name), unit, "domain")
    if prefix == "" and name == "total":
        return Quantity(key, ("total", field_name), unit, "alias")
    return Quantity(key, ("criteria", name, field_name), unit, "probe")


@dataclass(frozen=True, slots=True)
class Objective:
    """A quantity to minimise (``sense`` -1: to maximise)."""

    quantity: Quantity
    sense: int = 1

    @property
    def text(self) -> str:
        return ("max:" if self.sense < 0 else "") + self.quantity.key


def parse_objective(text: str) -> Objective:
    """Read ``--objective``: a quantity key (minimised), or ``max:KEY`` (maximised)."""
    text = text.strip()
    if text.startswith("max:"):
        return Objective(parse_quantity(text[4:]), -1)
    return Objective(parse_quantity(text.removeprefix("min:")), 1)


@dataclass(frozen=True, slots=True)
class Constraint:
    """``quantity OP bound`` with OP ``<=`` or ``>=``; the bound is a number (in the
    quantity's unit) or another quantity (``other``, converted by ``other_scale``: value in
    the left side's unit = a * other + b)."""

    text: str
    quantity: Quantity
    op: Literal["<=", ">="]
    bound: float | None = None
    other: Quantity | None = None
    bound_unit: str = ""  # as written after the number (converted once the units are known)
    other_scale: tuple[float, float] = (1.0, 0.0)

    def values(self, summary: Mapping[str, Any], design: Mapping[str, Any]) -> tuple[float | None, float | None]:
        """(left side, bound) of a run, in the left side's unit."""
        lhs = self.quantity.value(summary, design)
        if self.other is None:
            return lhs, self.bound
        rhs = self.other.value(summary, design)
        return lhs, None if rhs is None else self.other_scale[0] * rhs + self.other_scale[1]

    def violation(self, lhs: float, rhs: float) -> float:
        """How far the bound is exceeded, relative to the bound (0 when satisfied)."""
        excess = lhs - rhs if self.op == "<=" else rhs - lhs
        return max(0.0, excess) / max(abs(rhs), 1e-12)


_CONSTRAINT = re.compile(r"^(?P<lhs>.+?)\s*(?P<op><=|>=|=<|=>|<|>)\s*(?P<rhs>.+)$")


def parse_constraint(text: str) -> Constraint:
    """Read ``--constraint``: ``KEY <= VALUE UNIT``, ``KEY >= VALUE UNIT`` or ``KEY <= KEY``.

    ``<`` and ``>`` read as ``<=`` and ``>=`` (a simulated value is never exactly on a
    bound). The unit is parsed by :mod:`vib.units` and must have the key's dimension;
    a dimensional key needs one (``bus_1.peak <= 120 kW``).

    Raises
    ------
    StudyError
        A malformed constraint, an unknown key, a unit that does not parse or has another
        dimension.
    """
    where = f"--constraint {text!r}"
    m = _CONSTRAINT.match(text.strip())
    if m is None:
        msg = f"{where}: expected KEY <= VALUE [UNIT], KEY >= VALUE [UNIT] or KEY <= KEY"
        raise StudyError(msg)
    op: Literal["<=", ">="] = "<=" if m["op"] in ("<=", "=<", "<") else ">="
    try:
        quantity = parse_quantity(m["lhs"])
    except StudyError as e:
        msg = f"{where}: {e}"
        raise StudyError(msg) from None
    rhs = m["rhs"].strip()
    number = re.match(rf"^({_NUMBER})\s*(.*)$", rhs)
    if number is None:
        try:
            other = parse_quantity(rhs)
        except StudyError as e:
            msg = f"{where}: the bound is neither a number nor a quantity: {e}"
            raise StudyError(msg) from None
        scale = (1.0, 0.0)
        if quantity.kind != "param" and other.kind != "param":  # param: units are known later
            left, right = parse_unit(quantity.unit or "1"), parse_unit(other.unit or "1")
            if not left.is_compatible(right):
                msg = f"{where}: '{quantity.key}' [{quantity.unit}] and '{other.key}' [{other.unit}] have different dimensions"
                raise StudyError(msg)
            scale = conversion(right, left)
        return Constraint(text.strip(), quantity, op, None, other, "", scale)
    value, unit_text = float(number[1]), number[2].strip()
    if not math.isfinite(value):
        msg = f"{where}: the bound must be finite"
        raise StudyError(msg)
    try:
        unit = parse_unit(unit_text or "1")
    except UnitError as e:
        msg = f"{where}: {e}"
        raise StudyError(msg) from None
    if quantity.kind == "param":  # a parameter's unit is its FMU's: converted in load_problem
        return Constraint(text.strip(), quantity, op, value, bound_unit=unit_text)
    target = parse_unit(quantity.unit or "1")
    if not unit_text and describe_dimensions(target) != "1":
        msg = f"{where}: give the bound's unit: '{quantity.key}' is in {quantity.unit} (e.g. {value:g} {quantity.unit})"
        raise StudyError(msg)
    if not unit.is_compatible(target):
        msg = (f"{where}: unit '{unit_text}' [{describe_dimensions(unit)}] does not measure '{quantity.key}' "
               f"[{quantity.unit}, {describe_dimensions(target)}]")
        raise StudyError(msg)
    a, b = conversion(unit, target)
    return Constraint(text.strip(), quantity, op, a * value + b, bound_unit=unit_text)


# ---------------------------------------------------------------------------------------
# The problem: what to vary on which architectures, checked before any run


@dataclass(frozen=True)
class Problem:
    """A checked optimisation problem.

    ``manifest`` is a point manifest, or the template of ``space`` (then ``fixed`` holds
    the slots that are not varied). ``applies`` maps each feasible slot combination (sorted
    items; ``()`` for a manifest) to the varied parameters whose component it has;
    ``units`` gives each varied parameter's FMU unit.
    """

    manifest: Path
    profile: Path | None
    variables: tuple[Variable, ...]
    objectives: tuple[Objective, ...]
    constraints: tuple[Constraint, ...]
    space: Any = None  # vib.study.DesignSpace
    fixed: Mapping[str, str] = field(default_factory=dict)
    applies: Mapping[tuple[tuple[str, str], ...], frozenset[str]] = field(default_factory=dict)
    units: Mapping[str, str] = field(default_factory=dict)  # parameter -> its FMU unit

    def describe(self) -> dict[str, Any]:
        """The problem as JSON data (what makes two optimisations the same problem)."""
        return {
            "manifest": str(self.manifest),
            "space": str(self.space.path) if self.space is not None else None,
            "profile": str(self.profile) if self.profile is not None else None,
            "fixed_slots": dict(self.fixed),
            "variables": [v.as_dict() | ({"unit": self.units[v.name]} if v.name in self.units else {})
                          for v in self.variables],
            "objectives": [{"key": o.quantity.key, "sense": "max" if o.sense < 0 else "min",
                            "unit": o.quantity.unit or self.units.get(o.quantity.path[0], "")}
                           for o in self.objectives],
            "constraints": [{"text": c.text, "key": c.quantity.key, "op": c.op, "bound": c.bound,
                             "bound_key": c.other.key if c.other is not None else None,
                             "unit": c.quantity.unit or self.units.get(c.quantity.path[0], "")}
                            for c in self.constraints],
        }


def load_problem(
    *,
    manifest: str | Path | None = None,
    space: str | Path | None = None,
    profile: str | Path | None = None,
    vary: Sequence[str] = (),
    objectives: Sequence[str] = (),
    constraints: Sequence[str] = (),
) -> Problem:
    """Parse and check an optimisation problem against its architectures' FMUs.

    Every problem is reported at once: a malformed ``--vary``/``--objective``/
    ``--constraint``, a parameter that no architecture has (with "did you mean"), a value
    type or FMU range the parameter refuses (:func:`vib.study.check_sets` on both bounds),
    a slot or variant the space does not have, a probe, domain, fuel or weight quantity that
    an architecture cannot report, a constraint unit of the wrong dimension.

    Raises
    ------
    StudyError
        One line per problem, before any run starts.
    VibError
        The manifest, space or profile itself is invalid (file:line messages).
    """
    if (manifest is None) == (space is None):
        msg = "give either a manifest or --space SPACE (not both)"
        raise StudyError(msg)
    problems: list[str] = []
    variables: list[Variable] = []
    for text in vary:
        try:
            variables.append(parse_variable(text))
        except StudyError as e:
            problems.append(str(e))
    names = [v.name for v in variables]
    for name in sorted({n for n in names if names.count(n) > 1}):
        problems.append(f"--vary: '{name}' is varied more than once")
    objs: list[Objective] = []
    for text in objectives:
        try:
            objs.append(parse_objective(text))
        except StudyError as e:
            problems.append(f"--objective {e}")
    if not objectives:
        problems.append("give at least one --objective (e.g. --objective fuel)")
    cons: list[Constraint] = []
    for text in constraints:
        try:
            cons.append(parse_constraint(text))
        except StudyError as e:
            problems.append(str(e))

    # the architectures: one manifest, or each allowed feasible combination of the space
    ds = None
    fixed: dict[str, str] = {}
    bases: dict[tuple[tuple[str, str], ...], str | None] = {}
    if space is not None:
        ds = load_space(space)
        template = ds.template
        allowed: dict[str, list[str]] = {slot: list(v) for slot, v in ds.slots.items()}
        for var in [v for v in variables if v.kind == "slot"]:
            if var.name not in ds.slots:
                problems.append(f"--vary {var.name}=...: {ds.path.name} has no slot '{var.name}' "
                                f"(slots: {', '.join(ds.slots)})")
                continue
            unknown = [c for c in var.choices if c not in ds.slots[var.name]]
            if unknown:
                problems.append(f"--vary {var.name}=...: unknown variant(s) {', '.join(unknown)} of slot "
                                f"'{var.name}' (variants: {', '.join(ds.slots[var.name])})")
                continue
            allowed[var.name] = list(var.choices)
        # a slot given one variant is fixed, not a variable
        variables = [v for v in variables if not (v.kind == "slot" and len(allowed.get(v.name, ())) == 1
                                                  and v.name in ds.slots)]
        slot_vars = {v.name for v in variables if v.kind == "slot"}
        # a slot not named in --vary is varied over all its variants (fixed if it has one)
        for slot, choices in allowed.items():
            if slot in slot_vars:
                continue
            if len(choices) == 1:
                fixed[slot] = choices[0]
            else:
                variables.append(Variable(slot, "slot", choices=tuple(choices)))
        for values in itertools.product(*allowed.values()):
            choice = dict(zip(allowed, values, strict=True))
            bases[tuple(sorted(choice.items()))] = ds.infeasible(choice)
        if not any(why is None for why in bases.values()):
            problems.append(f"{ds.path}: no feasible combination of the allowed variants")
    else:
        template = Path(str(manifest))
        for var in [v for v in variables if v.kind == "slot"]:
            problems.append(f"--vary {var.name}=...: slots are varied over a design space: give --space "
                            "(or write component.parameter=LO:HI)")
        bases[()] = None

    params = [v for v in variables if v.kind != "slot"]
    applies: dict[tuple[tuple[str, str], ...], frozenset[str]] = {}
    units: dict[str, str] = {}
    found: set[str] = set()
    seen_problem: set[str] = set()
    first_arch: dict[str, Any] = {}
    for base, why in bases.items():
        if why is not None:
            continue
        label = " ".join(f"{s}={v}" for s, v in base)
        subs = {slot: str(ds.slots[slot][v]) for slot, v in base} if ds is not None else {}
        arch = load_architecture(template, substitutions=subs)
        infos = load_components(arch)
        mine = frozenset(v.name for v in params if v.name.partition(".")[0] in arch.components)
        applies[base] = mine
        for var in params:
            if var.name not in mine:
                continue
            found.add(var.name)
            bounds: list[tuple[str, Any]] = [(var.name, int(var.low) if var.kind == "integer" else var.low),
                                             (var.name, int(var.high) if var.kind == "integer" else var.high)]
            try:
                check_sets(arch, infos, bounds)
            except StudyError as e:
                for line in str(e).splitlines():  # "--set k=v: why" -> "--vary k=lo:hi: why"
                    line = re.sub(r"^--set [^:]*: ", f"--vary {var.text}: ".replace("\\", "\\\\"), line)
                    if line not in seen_problem:
                        seen_problem.add(line)
                        problems.append(line)
            comp, _, name = var.name.partition(".")
            info = infos[comp].variables.get(arch.components[comp].map.get(name, name))
            if info is not None:
                units.setdefault(var.name, info.unit_name or "1")
        for q in [o.quantity for o in objs] + [c.quantity for c in cons] + [c.other for c in cons if c.other]:
            for line in _quantity_problems(q, arch, params):
                text = f"'{q.key}': {line}" + (f" (architecture {label})" if label else "")
                if text not in seen_problem:
                    seen_problem.add(text)
                    problems.append(text)
        first_arch.setdefault("arch", arch)
    some = first_arch.get("arch")
    for var in params:
        if var.name in found or some is None:
            continue
        comp = var.name.partition(".")[0]
        near = difflib.get_close_matches(comp, list(some.components), n=3, cutoff=0.6)
        hint = f" (did you mean {', '.join(repr(c) for c in near)}?)" if near else ""
        where = "no architecture of the space" if ds is not None else some.name
        problems.append(f"--vary {var.name}=...: {where} has a component '{comp}'{hint}")
    checked: list[Constraint] = []
    for c in cons:  # the param: quantities get their FMU units (bounds converted to them)
        filled = _with_parameter_units(c, units)
        if isinstance(filled, str):
            problems.append(filled)
        else:
            checked.append(filled)
    if problems:
        raise StudyError("cannot optimise:\n  " + "\n  ".join(problems))
    cons = checked
    return Problem(template.resolve(), Path(profile).resolve() if profile is not None else None,
                   tuple(variables), tuple(objs), tuple(cons), ds, fixed, applies, units)


def _with_parameter_units(c: Constraint, units: Mapping[str, str]) -> Constraint | str:
    """Fill in the FMU units of the ``param:`` quantities of a constraint, or say why not."""
    where = f"--constraint {c.text!r}"
    lhs = c.quantity
    if lhs.kind == "param":
        lhs = Quantity(lhs.key, lhs.path, units.get(lhs.path[0], "1"), "param")
    try:
        target = parse_unit(lhs.unit or "1")
        if c.other is None:
            bound = c.bound
            if c.quantity.kind == "param" and c.bound is not None and c.bound_unit:
                a, b = conversion(parse_unit(c.bound_unit), target)
                bound = a * c.bound + b
            return Constraint(c.text, lhs, c.op, bound, None, c.bound_unit)
        other, scale = c.other, (1.0, 0.0)
        if other.kind == "param":
            other = Quantity(other.key, other.path, units.get(other.path[0], "1"), "param")
        if lhs.kind == "param" or other.kind == "param":
            scale = conversion(parse_unit(other.unit or "1"), target)
    except UnitError as e:
        return f"{where}: {e}"
    return Constraint(c.text, lhs, c.op, None, other, "", scale)


def _quantity_problems(q: Quantity, arch: Any, params: Sequence[Variable]) -> list[str]:
    """Why an architecture cannot report a quantity (empty when it can)."""
    probes = dict(arch.probes)
    if q.kind == "param":
        return [] if q.path[0] in {v.name for v in params} else ["not a varied parameter (--vary it)"]
    if q.kind == "probe":
        name = q.path[1]
        if name not in probes:
            near = difflib.get_close_matches(name, list(probes), n=3, cutoff=0.6)
            hint = f" (did you mean {', '.join(repr(n) for n in near)}?)" if near else ""
            return [f"{arch.name} has no probe '{name}'{hint} (probes: {', '.join(probes) or 'none'})"]
    if q.kind == "domain":
        domains = sorted({p.domain for p in probes.values()})
        if q.path[1] not in domains:
            return [f"{arch.name} has no probe in domain '{q.path[1]}' (domains: {', '.join(domains) or 'none'})"]
    if q.path[0] == "total" and not any(p.total for p in probes.values()):
        return [f"{arch.name} has no probe counted in the total"]
    if q.path[0] == "fuel" and not arch.fuel:
        return [f"{arch.name} declares no fuel signals (fuel:)"]
    if q.key == "fuel_percent" and not arch.baseline_fuel:
        return [f"{arch.name} declares no baseline fuel signals (baseline_fuel:), so no fuel %"]
    if q.path[0] == "fuel_breakdown" and not engines_of(arch.fuel):
        return [f"{arch.name} has no engine fuel signals (ENGINE.mdot_fuel_delta) for a fuel breakdown"]
    if q.path[0] == "weight":
        if not equipment_mass(arch)["by_component"]:
            return [f"{arch.name}: no component declares a mass (components.<name>.mass)"]
        if q.path[1] == "fuel_kg" and not engines_of(arch.fuel):
            return [f"{arch.name} has no engine fuel signals for the weight's fuel"]
    return []
