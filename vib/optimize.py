"""Stage 7b: optimisation over a manifest's parameters and a design space's variants.

``vib optimize`` sizes an architecture: it varies component parameters (continuous or
integer) and the variants of design-space slots (categorical), minimises one objective
taken from the run summary (differential evolution, then a compass-search polish) or finds
the Pareto set of several (NSGA-II), subject to constraints on any summary value. docs/optimize.md is the user's
guide; this docstring says how it is built.

Every evaluation is an ordinary study run (:mod:`vib.study`): a proposed design becomes a
:class:`~vib.study.RunSpec`, its content address is planned with
:func:`~vib.study.plan_runs`, and each generation's designs run together through
:func:`~vib.study.run_study`, in parallel on the local pool (``workers``) or on a Dask
cluster (``scheduler``). A finished run folder is skipped, so a design proposed twice runs
once, and an interrupted optimisation resumes: the optimisers are deterministic given their
seed (one :class:`numpy.random.Generator`, drawn only while proposing), so a rerun proposes
the same designs, finds their finished runs and repeats none of them. A budget
(``max_evaluations``) stops between or inside a generation; a rerun with a larger budget
replays the finished part and goes on, exactly as one uninterrupted run would.

Why our own optimisers rather than scipy's ``differential_evolution`` or pymoo: scipy
evaluates the constraints of each candidate on its own and before its objective, which
would run every simulation serially, once for the constraints; a generation must instead
be one batch of runs whose summaries give objectives and constraints together. The two
algorithms are short, textbook (Storn & Price 1997 best/1/bin with dither and Deb's 2000
feasibility rules; Deb et al. 2002 NSGA-II with constrained domination, SBX and polynomial
mutation), need no new dependency, and their every random draw is ours to replay.

Output, in the optimisation folder ``DIR``::

    DIR/optimization.json   the problem, every evaluation (design, run id, objectives,
                            constraint values, feasibility), the best design or the Pareto set
    DIR/comparison.csv|md   every distinct run, as a study (``vib report DIR`` reads it)
    DIR/runs/<run>/         the run folders (vib.study)
"""

from __future__ import annotations

import argparse
import difflib
import hashlib
import itertools
import json
import math
import os
import re
import time as _time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from vib import __version__
from vib.errors import StudyError, UnitError
from vib.fileio import atomic_write_bytes
from vib.fuel import engines_of, equipment_mass
from vib.manifest import load_architecture
from vib.record import check_writable_folder
from vib.simulation import load_components
from vib.study import (
    RunSpec,
    StudyResult,
    check_sets,
    load_space,
    plan_runs,
    run_study,
    write_comparison,
)
from vib.units import conversion, describe_dimensions, parse_unit

__all__ = [
    "Constraint",
    "Objective",
    "OptimizationResult",
    "Problem",
    "Quantity",
    "Variable",
    "load_problem",
    "optimize",
    "optimize_command",
    "parse_constraint",
    "parse_objective",
    "parse_quantity",
    "parse_variable",
]

#: The file an optimisation writes into its folder.
RESULT_NAME = "optimization.json"
#: Version of the optimization.json layout.
FORMAT_VERSION = 1

Array = npt.NDArray[np.float64]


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


# ---------------------------------------------------------------------------------------
# Evaluating a batch of designs as one study


class _BudgetSpent(Exception):
    """The evaluation budget ended inside or at the end of a batch."""


@dataclass
class OptimizationResult:
    """What :func:`optimize` did: the written data plus this session's counts and timings."""

    out_dir: Path
    data: dict[str, Any]
    executed: int = 0  # runs simulated in this session
    skipped: int = 0  # runs found finished (resumed, or a design proposed again)
    failed: int = 0
    seconds_total: float = 0.0
    seconds_in_runs: float = 0.0  # inside vib.study.run_study

    @property
    def best(self) -> dict[str, Any] | None:
        best = self.data.get("best")
        return best if isinstance(best, dict) else None

    @property
    def pareto(self) -> list[dict[str, Any]]:
        return list(self.data.get("pareto") or [])


class _Evaluator:
    """Turns genome batches into study runs and records every evaluation."""

    def __init__(self, problem: Problem, out: Path, budget: int | None, run_batch: Callable[[list[Any]], dict[str, Any]]) -> None:
        self.problem = problem
        self.out = out
        self.budget = budget
        self.run_batch = run_batch
        self.history: list[dict[str, Any]] = []
        self.cache: dict[Any, Any] = {}
        self.by_run: dict[str, dict[str, Any]] = {}  # run id -> outcome record
        self.planned: dict[str, Any] = {}  # run id -> PlannedRun (every distinct run)
        self.phase = "search"  # "polish" once DE's compass-search refinement starts

    def design(self, genome: Array) -> dict[str, Any]:
        return {v.name: v.decode(float(g)) for v, g in zip(self.problem.variables, genome, strict=True)}

    def __call__(self, genomes: Array, generation: int) -> tuple[Array, Array]:
        """Objectives (minimised; inf for a failed design) and constraint violations (0: feasible)."""
        n = len(genomes)
        if self.budget is not None:
            n = min(n, self.budget - len(self.history))
        p = self.problem
        entries: list[dict[str, Any]] = []
        todo: list[Any] = []
        for genome in genomes[:n]:
            design = self.design(genome)
            slots = dict(p.fixed) | {v.name: str(design[v.name]) for v in p.variables if v.kind == "slot"}
            base = tuple(sorted(slots.items()))
            entry: dict[str, Any] = {"evaluation": len(self.history) + len(entries), "generation": generation,
                                     "phase": self.phase, "design": design}
            entries.append(entry)
            why = p.space.infeasible(slots) if p.space is not None else None
            if why is not None:
                entry.update(status="infeasible", error=f"not a feasible combination: {why}")
                continue
            applies = p.applies.get(base, frozenset())
            parameters = tuple((v.name, design[v.name]) for v in p.variables if v.name in applies)
            subs = tuple((s, str(p.space.slots[s][c])) for s, c in slots.items()) if p.space is not None else ()
            label = " ".join(f"{s}={c}" for s, c in slots.items())
            spec = RunSpec(str(p.manifest), str(p.profile) if p.profile else None, parameters, subs, label,
                           tuple(slots.items()))
            (run,) = plan_runs([spec], self.out, self.cache)
            entry["run_id"] = run.run_id
            entry["folder"] = os.path.relpath(run.folder, self.out)
            if run.run_id not in self.by_run and run.run_id not in {r.run_id for r in todo}:
                todo.append(run)
            self.planned.setdefault(run.run_id, run)
        if todo:
            self.by_run.update(self.run_batch(todo))
        F = np.full((len(genomes), len(p.objectives)), np.inf)
        CV = np.full(len(genomes), np.inf)
        for i, entry in enumerate(entries):
            if "run_id" in entry:
                self._score(entry, self.by_run[entry["run_id"]])
            if entry.get("feasible") is not None and entry["status"] == "ok":
                F[i] = [o.sense * v for o, v in zip(p.objectives, entry["objectives"], strict=True)]
                CV[i] = entry["violation"]
        self.history.extend(entries)
        if self.budget is not None and len(self.history) >= self.budget:
            raise _BudgetSpent
        return F, CV

    def _score(self, entry: dict[str, Any], outcome: dict[str, Any]) -> None:
        p = self.problem
        if outcome["status"] == "failed":
            entry.update(status="failed", error=outcome["error"])
            return
        summary = outcome["summary"] or {}
        if summary.get("terminated"):
            t = summary["terminated"]
            entry.update(status="failed", error=f"{t.get('instance')} terminated the run at t={t.get('time')} s")
            return
        design = entry["design"]
        objectives = [o.quantity.value(summary, design) for o in p.objectives]
        missing = [o.text for o, v in zip(p.objectives, objectives, strict=True) if v is None or not math.isfinite(v)]
        sides = [c.values(summary, design) for c in p.constraints]
        missing += [c.text for c, (a, b) in zip(p.constraints, sides, strict=True)
                    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b))]
        if missing:
            entry.update(status="failed", error=f"the run does not report {', '.join(missing)}")
            return
        values = [float(v) for v in objectives if v is not None]
        violation = sum(c.violation(float(a), float(b)) for c, (a, b) in zip(p.constraints, sides, strict=True)
                        if a is not None and b is not None)
        entry.update(status="ok", objectives=values,
                     constraints=[float(a) for a, _ in sides if a is not None],
                     violation=violation, feasible=violation == 0.0)


# ---------------------------------------------------------------------------------------
# The optimisers (deterministic given the Generator; every draw happens while proposing)


def _latin_hypercube(n: int, low: Array, high: Array, rng: np.random.Generator) -> Array:
    """``n`` points, one in each of ``n`` equal strata per dimension (McKay et al. 1979)."""
    d = len(low)
    u = (np.argsort(rng.random((d, n)), axis=1).T + rng.random((n, d))) / n
    return low + u * (high - low)


def _better(f_a: float, cv_a: float, f_b: float, cv_b: float) -> bool:
    """Deb's feasibility rules: feasible beats infeasible, then lower objective, then lower violation."""
    if cv_a == 0.0 and cv_b == 0.0:
        return f_a <= f_b
    if cv_a == 0.0 or cv_b == 0.0:
        return cv_a == 0.0
    return cv_a <= cv_b


def _differential_evolution(evaluate: Callable[[Array, int], tuple[Array, Array]], low: Array, high: Array,
                            population: int, generations: int, rng: np.random.Generator,
                            tol: float, decode: Callable[[Array], Any]) -> tuple[str, Array, float, float, int]:
    """DE/best/1/bin (Storn & Price 1997) with dither F ~ U(0.5, 1) per generation and CR 0.7
    (scipy's defaults), Deb's feasibility rules for selection, out-of-bounds trial coordinates
    redrawn uniformly (as scipy does).

    Returns why it stopped, the best member (genome, objective, violation) and the last
    generation's number."""
    d = len(low)
    pop = _latin_hypercube(population, low, high, rng)
    F, CV = evaluate(pop, 0)
    f = F[:, 0]

    def best_member() -> int:
        best = 0
        for i in range(1, population):
            if _better(f[i], CV[i], f[best], CV[best]) and not (f[i] == f[best] and CV[i] == CV[best]):
                best = i
        return best

    for g in range(1, generations):
        feasible = CV == 0.0
        if (feasible.all() and np.isfinite(f).all() and float(np.std(f)) <= tol * abs(float(np.mean(f)))) or \
                len({json.dumps(decode(x), sort_keys=True) for x in pop}) == 1:
            b = best_member()
            return "converged", pop[b].copy(), float(f[b]), float(CV[b]), g - 1
        best = best_member()
        scale = rng.uniform(0.5, 1.0)
        trials = np.empty_like(pop)
        for i in range(population):
            r1, r2 = rng.choice([j for j in range(population) if j not in (i, best)], 2, replace=False)
            mutant = pop[best] + scale * (pop[r1] - pop[r2])
            cross = rng.random(d) < 0.7
            cross[rng.integers(d)] = True
            trial = np.where(cross, mutant, pop[i])
            outside = (trial < low) | (trial > high)
            trial[outside] = low[outside] + rng.random(int(outside.sum())) * (high - low)[outside]
            trials[i] = trial
        Ft, CVt = evaluate(trials, g)
        for i in range(population):
            if _better(Ft[i, 0], CVt[i], f[i], CV[i]):
                pop[i], f[i], CV[i] = trials[i], Ft[i, 0], CVt[i]
    b = best_member()
    return "generations", pop[b].copy(), float(f[b]), float(CV[b]), generations - 1


def _polish(evaluate: Callable[[Array, int], tuple[Array, Array]], x: Array, f: float, cv: float,
            variables: Sequence[Variable], first_generation: int, tol_x: float, iterations: int) -> str:
    """Refine the best design by a compass (pattern) search (Kolda, Lewis & Torczon 2003, §3).

    Each iteration polls, as one batch, ``x ± step`` along every real coordinate, and moves
    to the best poll by Deb's rules; when none improves, a second batch polls ``x ± 1`` along
    every integer coordinate (slots are left as they are); when that fails too, the real
    steps halve. It starts at a tenth of each
    range and stops once every step is below ``tol_x`` times its range (or after
    ``iterations`` batches). This does the job of scipy's final polish (L-BFGS-B there),
    without gradients, in parallel batches, and lands on an active constraint from the
    feasible side. Returns why it stopped."""
    real = [j for j, v in enumerate(variables) if v.kind == "real"]
    integer = [j for j, v in enumerate(variables) if v.kind == "integer"]
    if not real and not integer:
        return "nothing to polish"
    span = np.array([v.high - v.low for v in variables])
    step = 0.1 * span
    x = x.copy()
    for j in integer:  # the cell centre: the design's value
        x[j] = float(variables[j].decode(float(x[j])))
    batch = first_generation
    for _ in range(iterations):
        moved = False
        for coords in (real, integer):  # integers are polled only when the real polls fail
            polls = []
            for j in coords:
                for sign in (1.0, -1.0):
                    p = x.copy()
                    if variables[j].kind == "real":
                        p[j] = min(max(x[j] + sign * step[j], variables[j].low), variables[j].high)
                    else:
                        p[j] = x[j] + sign
                    if p[j] != x[j] and variables[j].low <= p[j] <= variables[j].high:
                        polls.append(p)
            if not polls:
                continue
            F, CV = evaluate(np.array(polls), batch)
            batch += 1
            best = None
            for i in range(len(polls)):
                improves = _better(F[i, 0], CV[i], f, cv) and not (F[i, 0] == f and CV[i] == cv)
                if improves and (best is None or _better(F[i, 0], CV[i], F[best, 0], CV[best])):
                    best = i
            if best is not None:
                x, f, cv = polls[best], float(F[best, 0]), float(CV[best])
                moved = True
                break
        if moved:
            continue
        if not real or all(step[j] < tol_x * span[j] for j in real):
            return "step"
        step[real] *= 0.5
    return "iterations"


def _dominates(fa: Array, cva: float, fb: Array, cvb: float) -> bool:
    """Constrained domination (Deb et al. 2002, §VI)."""
    if cva == 0.0 and cvb == 0.0:
        return bool(np.all(fa <= fb) and np.any(fa < fb))
    if cva == 0.0 or cvb == 0.0:
        return cva == 0.0
    return cva < cvb


def _fronts(F: Array, CV: Array) -> list[list[int]]:
    """Fast non-dominated sorting: the indices of each front, best first."""
    n = len(F)
    dominated: list[list[int]] = [[] for _ in range(n)]
    count = np.zeros(n, dtype=int)
    for i, j in itertools.combinations(range(n), 2):
        if _dominates(F[i], CV[i], F[j], CV[j]):
            dominated[i].append(j)
            count[j] += 1
        elif _dominates(F[j], CV[j], F[i], CV[i]):
            dominated[j].append(i)
            count[i] += 1
    fronts = [[i for i in range(n) if count[i] == 0]]
    while fronts[-1]:
        nxt = []
        for i in fronts[-1]:
            for j in dominated[i]:
                count[j] -= 1
                if count[j] == 0:
                    nxt.append(j)
        fronts.append(nxt)
    return fronts[:-1]


def _crowding(F: Array) -> Array:
    """Crowding distance of the points of one front (boundary points: infinite)."""
    n, m = F.shape
    dist = np.zeros(n)
    if n <= 2:
        return np.full(n, np.inf)
    for k in range(m):
        order = np.argsort(F[:, k], kind="stable")
        span = F[order[-1], k] - F[order[0], k]
        dist[order[0]] = dist[order[-1]] = np.inf
        if span > 0 and np.isfinite(span):
            dist[order[1:-1]] += (F[order[2:], k] - F[order[:-2], k]) / span
    return dist


def _rank_and_crowd(F: Array, CV: Array) -> tuple[Array, Array]:
    rank = np.zeros(len(F))  # front numbers (floats: one array type for both)
    crowd = np.zeros(len(F))
    for r, front in enumerate(_fronts(F, CV)):
        rank[front] = r
        finite = np.where(np.isfinite(F[front]), F[front], 0.0)
        crowd[front] = _crowding(finite)
    return rank, crowd


def _nsga2(evaluate: Callable[[Array, int], tuple[Array, Array]], low: Array, high: Array,
           population: int, generations: int, rng: np.random.Generator) -> str:
    """NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002): binary tournaments on (rank, crowding),
    simulated binary crossover (eta 15, probability 0.9, each coordinate with probability 0.5)
    and polynomial mutation (eta 20, probability 1/d per coordinate), elitist (mu + lambda)
    survival by constrained non-dominated sorting and crowding distance."""
    d = len(low)
    span = high - low
    pop = _latin_hypercube(population, low, high, rng)
    F, CV = evaluate(pop, 0)
    rank, crowd = _rank_and_crowd(F, CV)
    for g in range(1, generations):
        def pick(rank: Array = rank, crowd: Array = crowd) -> int:
            a, b = rng.choice(population, 2, replace=False)
            if rank[a] != rank[b]:
                return int(a if rank[a] < rank[b] else b)
            return int(a if crowd[a] >= crowd[b] else b)

        children = np.empty_like(pop)
        for k in range(0, population, 2):
            p1, p2 = pop[pick()].copy(), pop[pick()].copy()
            if rng.random() < 0.9:
                for j in range(d):
                    if rng.random() < 0.5 and abs(p1[j] - p2[j]) > 1e-14:
                        u = rng.random()
                        beta = (2 * u) ** (1 / 16) if u <= 0.5 else (1 / (2 * (1 - u))) ** (1 / 16)
                        c1 = 0.5 * ((1 + beta) * p1[j] + (1 - beta) * p2[j])
                        c2 = 0.5 * ((1 - beta) * p1[j] + (1 + beta) * p2[j])
                        p1[j], p2[j] = c1, c2
            for child in (p1, p2):
                for j in range(d):
                    if rng.random() < 1.0 / d:
                        u = rng.random()
                        delta = (2 * u) ** (1 / 21) - 1 if u < 0.5 else 1 - (2 * (1 - u)) ** (1 / 21)
                        child[j] += delta * span[j]
                np.clip(child, low, high, out=child)
            children[k] = p1
            if k + 1 < population:
                children[k + 1] = p2
        Fc, CVc = evaluate(children, g)
        allx, allF, allCV = np.vstack([pop, children]), np.vstack([F, Fc]), np.concatenate([CV, CVc])
        chosen: list[int] = []
        for front in _fronts(allF, allCV):
            if len(chosen) + len(front) <= population:
                chosen += front
                continue
            crowd_front = _crowding(np.where(np.isfinite(allF[front]), allF[front], 0.0))
            order = np.argsort(-crowd_front, kind="stable")
            chosen += [front[i] for i in order[: population - len(chosen)]]
            break
        pop, F, CV = allx[chosen], allF[chosen], allCV[chosen]
        rank, crowd = _rank_and_crowd(F, CV)
    return "generations"


# ---------------------------------------------------------------------------------------
# The optimisation


@contextmanager
def _optimize_lock(out: Path) -> Iterator[None]:
    """One optimisation at a time per folder (the study lock is taken per batch)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not a POSIX system: no locking
        yield
        return

    path = out / ".vib-optimize.lock"
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            msg = f"{out}: another optimisation is writing to this folder (lock file {path}); choose another --out"
            raise StudyError(msg) from None
        yield
    finally:
        os.close(fd)


#: The compass search's end: every real step below this fraction of its variable's range.
POLISH_TOL = 1e-3
#: The compass search's most batches.
POLISH_ITERATIONS = 30


def default_population(problem: Problem) -> int:
    """8, or 4 per variable when there are more than 2 (even, for NSGA-II's pairs)."""
    n = max(8, 4 * len(problem.variables))
    return n + n % 2


def optimize(
    problem: Problem,
    out_dir: str | Path,
    *,
    population: int | None = None,
    generations: int = 20,
    max_evaluations: int | None = None,
    seed: int = 0,
    tol: float = 1e-6,
    polish: bool = True,
    workers: int | None = None,
    scheduler: str | None = None,
    timeout: float | str | None = "auto",
    memory_limit_mb: int | None = None,
    force: bool = False,
    quiet: bool = True,
) -> OptimizationResult:
    """Optimise ``problem``, one batch of study runs per generation, into ``out_dir``.

    One objective: differential evolution; several: NSGA-II (module docstring). A design
    whose run fails, is cut short by an FMU, does not report an objective, or is not a
    feasible combination of the space counts as infeasible (it is kept in the history with
    its error). ``optimization.json`` is rewritten atomically after every generation.

    Parameters
    ----------
    population
        Designs per generation (default :func:`default_population`; at least 4).
    generations
        Generations at most (the first is the initial Latin hypercube sample).
    max_evaluations
        Stop after this many evaluations (proposed designs, repeats included).
    seed
        Seed of the optimiser's random generator; the same seed proposes the same designs.
    tol
        DE stops when every member is feasible and the objective's standard deviation is
        at most ``tol`` times its mean's magnitude, or when all members are one design.
    polish
        With one objective, refine DE's best design by a compass search (:func:`_polish`).
    force
        Replace an ``optimization.json`` that describes another problem (finished runs are
        reused either way: they are content-addressed).

    Raises
    ------
    StudyError
        Bad settings, a folder holding another problem's optimisation (without ``force``),
        a folder locked by another optimisation or study.
    """
    t_start = _time.perf_counter()
    pop_size = population if population is not None else default_population(problem)
    multi = len(problem.objectives) > 1
    if pop_size < 4:
        msg = f"--population {pop_size}: at least 4 designs per generation"
        raise StudyError(msg)
    pop_size += pop_size % 2 if multi else 0
    if generations < 1:
        msg = f"--generations {generations}: at least 1"
        raise StudyError(msg)
    if seed < 0:
        msg = f"--seed {seed}: expected a whole number >= 0"
        raise StudyError(msg)
    if not problem.variables:
        msg = "nothing to vary: give --vary component.parameter=LO:HI (or a --space with several variants)"
        raise StudyError(msg)
    out = Path(out_dir)
    check_writable_folder(out, "optimisation folder")
    out.mkdir(parents=True, exist_ok=True)
    algorithm = {"name": "nsga2" if multi else "differential_evolution", "population": pop_size, "seed": seed,
                 "polish": polish and not multi}
    described = problem.describe() | {"algorithm": algorithm}
    identity = hashlib.sha256(json.dumps(described, sort_keys=True).encode()).hexdigest()
    previous = out / RESULT_NAME
    if previous.is_file() and not force:
        try:
            old = json.loads(previous.read_text(encoding="utf-8")).get("problem_id")
        except (OSError, json.JSONDecodeError, AttributeError):
            old = None
        if old != identity:
            msg = (f"{previous}: holds an optimisation of another problem (variables, objectives, "
                   "constraints, seed or population differ); choose another --out or use --force")
            raise StudyError(msg)

    result = OptimizationResult(out, {})

    def run_batch(todo: list[Any]) -> dict[str, Any]:
        t0 = _time.perf_counter()
        study = run_study(todo, out, workers=workers, scheduler=scheduler, timeout=timeout,
                          memory_limit_mb=memory_limit_mb, quiet=quiet)
        result.seconds_in_runs += _time.perf_counter() - t0
        outcomes = {}
        for o in study.outcomes:
            result.executed += o.status in ("ok", "failed")
            result.skipped += o.status == "skipped"
            result.failed += o.status == "failed"
            outcomes[o.run.run_id] = {"status": "failed" if o.status == "failed" else "ok",
                                      "summary": o.summary, "error": o.error}
        return outcomes

    evaluator = _Evaluator(problem, out, max_evaluations, run_batch)
    bounds = np.array([v.genome_bounds() for v in problem.variables], dtype=np.float64)
    low, high = bounds[:, 0], bounds[:, 1]
    rng = np.random.default_rng(seed)

    def write(stopped: str) -> None:
        data = _result_data(problem, evaluator.history, described, identity, stopped,
                            {"generations": generations, "max_evaluations": max_evaluations, "tol": tol})
        result.data = data
        atomic_write_bytes(out / RESULT_NAME, (json.dumps(data, indent=2, allow_nan=False) + "\n").encode())

    def evaluate(genomes: Array, generation: int) -> tuple[Array, Array]:
        F, CV = evaluator(genomes, generation)
        write("running")
        return F, CV

    with _optimize_lock(out):
        try:
            if multi:
                stopped = _nsga2(evaluate, low, high, pop_size, generations, rng)
            else:
                stopped, x, f, cv, last = _differential_evolution(evaluate, low, high, pop_size, generations, rng,
                                                                  tol, evaluator.design)
                if polish and math.isfinite(f):
                    evaluator.phase = "polish"
                    stopped += ", polish: " + _polish(evaluate, x, f, cv, problem.variables, last + 1,
                                                      POLISH_TOL, POLISH_ITERATIONS)
        except _BudgetSpent:
            stopped = "max_evaluations"
        write(stopped)
        if evaluator.planned:  # every distinct run as one study table (all finished: skipped)
            plan = list(evaluator.planned.values())
            t0 = _time.perf_counter()
            write_comparison(StudyResult(out, run_study(plan, out, workers=1, quiet=True).outcomes))
            result.seconds_in_runs += _time.perf_counter() - t0
    result.seconds_total = _time.perf_counter() - t_start
    return result


def _result_data(problem: Problem, history: list[dict[str, Any]], described: dict[str, Any], identity: str,
                 stopped: str, budget: dict[str, Any]) -> dict[str, Any]:
    """The content of optimization.json."""
    ok = [h for h in history if h.get("feasible")]
    data: dict[str, Any] = {
        "vib_version": __version__,
        "format": FORMAT_VERSION,
        "problem_id": identity,
        **described,
        "budget": budget,
        "stopped": stopped,
        "evaluations": len(history),
        "distinct_runs": len({h["run_id"] for h in history if "run_id" in h}),
        "feasible_evaluations": len(ok),
        "history": history,
    }
    senses = [o.sense for o in problem.objectives]
    if len(senses) == 1:
        best = None
        for h in ok:  # the first of the lowest (history order: deterministic)
            if best is None or senses[0] * h["objectives"][0] < senses[0] * best["objectives"][0]:
                best = h
        data["best"] = best
    else:
        seen: set[str] = set()
        unique = []
        for h in ok:
            if h["run_id"] not in seen:
                seen.add(h["run_id"])
                unique.append(h)
        pts = [np.array([s * v for s, v in zip(senses, h["objectives"], strict=True)]) for h in unique]
        pareto = [h for i, h in enumerate(unique)
                  if not any(_dominates(pts[j], 0.0, pts[i], 0.0) for j in range(len(unique)) if j != i)]
        data["pareto"] = sorted(pareto, key=lambda h: (h["objectives"], h["evaluation"]))
    return data


# ---------------------------------------------------------------------------------------
# Command line (a lazy subcommand of vib.cli)


def optimize_command(args: argparse.Namespace) -> int:
    """``vib optimize`` (its parser is :func:`vib.cli.add_optimize_parser`)."""
    if args.tol < 0 or not math.isfinite(args.tol):
        msg = f"--tol {args.tol}: expected a finite number >= 0"
        raise StudyError(msg)
    problem = load_problem(manifest=args.manifest, space=args.space, profile=args.profile, vary=args.vary,
                           objectives=args.objective, constraints=args.constraint)
    if args.dry_run:
        print(json.dumps(problem.describe(), indent=2))
        return 0
    result = optimize(problem, args.out, population=args.population, generations=args.generations,
                      max_evaluations=args.max_evaluations, seed=args.seed, tol=args.tol,
                      polish=not args.no_polish, workers=args.workers,
                      scheduler=args.scheduler, timeout=args.timeout, memory_limit_mb=args.memory_limit,
                      force=args.force, quiet=args.quiet or args.json)
    data = result.data
    chosen = [data["best"]] if data.get("best") else list(data.get("pareto") or [])
    if args.json:
        print(json.dumps({
            "out": str(args.out), "stopped": data["stopped"], "evaluations": data["evaluations"],
            "executed": result.executed, "skipped": result.skipped, "failed": result.failed,
            "best": data.get("best"), "pareto": data.get("pareto"),
        }, indent=2))
    else:
        print(_format_result(problem, data, result))
    return 0 if chosen else 1


def _format_result(problem: Problem, data: Mapping[str, Any], result: OptimizationResult) -> str:
    lines = [(f"{data['algorithm']['name']}: {data['evaluations']} evaluations ({result.executed} runs executed, "
              f"{result.skipped} found finished, {result.failed} failed), stopped: {data['stopped']}")]
    chosen = [data["best"]] if data.get("best") else list(data.get("pareto") or [])
    if not chosen:
        lines.append("no feasible design found")
    head = [v.name for v in problem.variables] + [o.text for o in problem.objectives]
    if chosen:
        lines.append("best design:" if data.get("best") else f"Pareto set ({len(chosen)} designs):")
        lines.append("  " + "  ".join(head) + "  run")
        for h in chosen:
            cells = [_fmt(h["design"][v.name]) for v in problem.variables] + [_fmt(x) for x in h["objectives"]]
            lines.append("  " + "  ".join(cells) + f"  {h['run_id'][:12]}")
    lines.append(f"-> {Path(result.out_dir) / RESULT_NAME}")
    return "\n".join(lines)


def _fmt(value: object) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)
