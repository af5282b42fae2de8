"""Itemised fuel breakdown of a run: shaft off-take, bleed, ram drag, weight, baseline.

The engine FMU (``fmus/Engine``, docs/data.md §9.1) outputs its fuel-flow increase split by
cause: ``mdot_fuel_shaft``, ``mdot_fuel_bleed``, ``mdot_fuel_ram``, and the weight
sensitivity ``dmdot_dmass`` (extra fuel flow per kg of aircraft mass, the differential
Breguet form of docs/data.md §9.3). A manifest records them (``record: variables:``); this
module integrates them per engine and per flight phase with the same rule as the
summary's ``fuel.delta_kg`` (:func:`vib.criteria.fuel_delta`), so that the terms add up to
that total.

Pure numpy: :func:`fuel_breakdown` takes the time grid and a column getter, so it works from
a :class:`~vib.master.RunResult` (``result.signal``) as well as from recorded columns.

The fuel-equivalent non-propulsive power is the off-take cost as fuel power,
``Δṁ_fuel · LHV`` [W] (LHV 43.2 MJ/kg, docs/data.md §5.2), and as kg/h.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from vib.criteria import fuel_delta
from vib.errors import VibError

__all__ = [
    "LHV",
    "TERMS",
    "comparison_columns",
    "engines_of",
    "equipment_mass",
    "fuel_breakdown",
    "run_breakdown",
    "weight_criterion",
]

#: Lower heating value of Jet A-1 [J/kg] (docs/data.md §5.2).
LHV = 43.2e6
#: The itemised terms and the engine output each is integrated from.
TERMS = {"shaft": "mdot_fuel_shaft", "bleed": "mdot_fuel_bleed", "ram_drag": "mdot_fuel_ram"}
_WEIGHT = "dmdot_dmass"

Column = Callable[[str], npt.NDArray[np.float64]]


def engines_of(fuel_signals: Sequence[str]) -> list[str]:
    """Engine instance names from a manifest's ``fuel:`` list (``engine_1.mdot_fuel_delta``)."""
    return [s.rsplit(".", 1)[0] for s in fuel_signals if s.endswith(".mdot_fuel_delta")]


def _integral(time: npt.NDArray[np.float64], values: npt.NDArray[np.float64]) -> float:
    return float(fuel_delta(time, values))


def fuel_breakdown(
    time: npt.ArrayLike,
    column: Column,
    engines: Sequence[str],
    *,
    phases: Sequence[tuple[str, float, float]] = (),
    equipment_mass_kg: float | None = None,
) -> dict[str, Any]:
    """The itemised fuel of a run [kg], per engine and per flight phase.

    Parameters
    ----------
    time
        Sample times [s].
    column
        ``column("engine_1.mdot_fuel_shaft")`` returns that recorded signal.
    engines
        Engine instance names (see :func:`engines_of`).
    phases
        ``(name, start, end)`` of the profile's phases; a sample belongs to the phase whose
        ``[start, end)`` holds it (the last phase includes its end).
    equipment_mass_kg
        Equipment mass whose carriage is charged as the ``weight`` term; ``None`` leaves the
        term out and reports only ``weight_kg_per_kg`` (fuel per kg of equipment).

    Returns
    -------
    dict
        ``{"terms_kg": {shaft, bleed, ram_drag, [weight], total}, "baseline_kg",
        "weight_kg_per_kg", "fuel_power_W", "fuel_flow_kg_per_h", "engines": {name: {...}},
        "phases": {name: {...}}}``; ``total`` is the off-take total (shaft + bleed + ram
        drag, + weight when given).
    """
    t = np.asarray(time, dtype=np.float64)
    if t.size < 2 or not engines:
        msg = "fuel_breakdown needs at least two samples and one engine"
        raise ValueError(msg)
    duration = float(t[-1] - t[0])
    flows: dict[str, dict[str, npt.NDArray[np.float64]]] = {}
    for e in engines:
        flows[e] = {term: np.asarray(column(f"{e}.{out}"), dtype=np.float64) for term, out in TERMS.items()}
        flows[e]["weight_per_kg"] = np.asarray(column(f"{e}.{_WEIGHT}"), dtype=np.float64)
        flows[e]["baseline"] = np.asarray(column(f"{e}.mdot_fuel_base"), dtype=np.float64)

    def summarise(mask: npt.NDArray[np.float64]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        per_engine: dict[str, dict[str, float]] = {}
        for e, f in flows.items():
            terms = {term: _integral(t, f[term] * mask) for term in TERMS}
            per_kg = _integral(t, f["weight_per_kg"] * mask)
            if equipment_mass_kg is not None:
                terms["weight"] = per_kg * equipment_mass_kg
            terms["total"] = sum(terms.values())
            per_engine[e] = {**terms, "baseline": _integral(t, f["baseline"] * mask),
                             "weight_kg_per_kg": per_kg}
        keys = list(next(iter(per_engine.values())))
        summed = {k: sum(v[k] for v in per_engine.values()) for k in keys}
        out["terms_kg"] = {k: summed[k] for k in keys if k not in ("baseline", "weight_kg_per_kg")}
        out["baseline_kg"] = summed["baseline"]
        out["weight_kg_per_kg"] = summed["weight_kg_per_kg"]
        out["engines"] = per_engine
        return out

    result = summarise(np.ones_like(t))
    result["offtake_kg"] = sum(result["terms_kg"][k] for k in TERMS)  # = summary fuel.delta_kg
    total = result["terms_kg"]["total"]
    # the non-propulsive power as fuel: the off-take terms only (weight is not a power draw)
    offtake = result["offtake_kg"]
    result["fuel_power_W"] = offtake * LHV / duration if duration > 0 else 0.0
    result["fuel_flow_kg_per_h"] = offtake * 3600.0 / duration if duration > 0 else 0.0
    result["delta_percent"] = 100.0 * total / result["baseline_kg"] if result["baseline_kg"] > 0 else None
    result["equipment_mass_kg"] = equipment_mass_kg
    if phases:
        result["phases"] = {}
        for i, (name, start, end) in enumerate(phases):
            last = i == len(phases) - 1
            mask = ((t >= start) & ((t <= end) if last else (t < end))).astype(np.float64)
            p = summarise(mask)
            span = max(min(end, float(t[-1])) - max(start, float(t[0])), 0.0)
            p["duration_s"] = span
            result["phases"][name] = {k: v for k, v in p.items() if k != "engines"}
    return result


def comparison_columns(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The comparison-table columns of a run's ``summary["fuel_breakdown"]`` (kg)."""
    b = summary.get("fuel_breakdown")
    if not b:
        return {}
    cols: dict[str, Any] = {f"fuel_{k}_kg": v for k, v in b["terms_kg"].items()}
    cols["fuel_baseline_kg"] = b["baseline_kg"]
    if b.get("equipment_mass_kg") is not None:
        cols["equipment_kg"] = b["equipment_mass_kg"]
    cols["fuel_weight_kg_per_kg"] = b["weight_kg_per_kg"]
    cols["fuel_power_kW"] = b["fuel_power_W"] / 1e3
    cols["fuel_flow_kg_per_h"] = b["fuel_flow_kg_per_h"]
    cols["fuel_total_percent"] = b.get("delta_percent")
    return cols


def run_breakdown(result: Any) -> dict[str, Any] | None:
    """``fuel_breakdown`` of a :class:`~vib.master.RunResult`, or ``None`` when its engines do
    not record the itemised outputs (e.g. a supplier engine without them)."""
    arch = result.architecture
    engines = engines_of(arch.fuel)
    if not engines:
        return None
    try:
        for e in engines:
            for out in (*TERMS.values(), _WEIGHT):
                result.signal(f"{e}.{out}")
    except VibError:  # a signal that was not recorded: no breakdown
        return None
    phases: list[tuple[str, float, float]] = []
    if arch.profile is not None:
        from vib.profile import load_profile  # only for a run with a profile

        phases = [(p.name, p.start, p.end) for p in load_profile(arch.profile).phases]
    mass = equipment_mass(arch)
    total = mass["equipment_kg"] if mass["by_component"] else None
    return fuel_breakdown(result.time, result.signal, engines, phases=phases, equipment_mass_kg=total)


def equipment_mass(arch: Any) -> dict[str, Any]:
    """The equipment masses an architecture declares (``components.<name>.mass``), summed.

    Returns ``{"equipment_kg", "by_component": {name: {"kg", "source"}}, "by_system":
    {system: kg}, "unmassed": [names]}``; a component's system is the part of its flattened
    name before the first ``/`` (``generation/gen_1`` -> ``generation``), or ``aircraft`` for a
    top-level component. ``unmassed`` lists the components that declare no mass: the sum
    covers only the declared ones (docs/data.md §9.5).
    """
    by_component: dict[str, dict[str, Any]] = {}
    by_system: dict[str, float] = {}
    unmassed: list[str] = []
    for name, decl in arch.components.items():
        if decl.mass is None:
            unmassed.append(name)
            continue
        by_component[name] = {"kg": float(decl.mass.value), "source": decl.mass.source}
        system = name.split("/", 1)[0] if "/" in name else "aircraft"
        by_system[system] = by_system.get(system, 0.0) + float(decl.mass.value)
    return {
        "equipment_kg": float(sum(c["kg"] for c in by_component.values())),
        "by_component": by_component,
        "by_system": by_system,
        "unmassed": sorted(unmassed),
    }


def weight_criterion(arch: Any, breakdown: Mapping[str, Any] | None) -> dict[str, Any] | None:
    """The seed's weight criterion: equipment mass and the fuel its carriage costs.

    ``fuel_kg`` is the breakdown's ``weight`` term: the mass times the mission integral of
    the engines' ``dmdot_dmass`` (differential Breguet, docs/data.md §9.3), ``None`` when the
    run has no breakdown. ``None`` when no component declares a mass.
    """
    mass = equipment_mass(arch)
    if not mass["by_component"]:
        return None
    out = dict(mass)
    out["fuel_kg"] = breakdown["terms_kg"].get("weight") if breakdown else None
    out["fuel_kg_per_kg"] = breakdown["weight_kg_per_kg"] if breakdown else None
    return out
