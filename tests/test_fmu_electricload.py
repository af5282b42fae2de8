"""ElectricLoad reference FMU: constant-power / constant-impedance load.

See fmus/ElectricLoad/README.md.

Reference points come from ``ElectricLoad_ref.csv`` (hand-derived; rows list their parameters)
and are recomputed here from
    r = V_bus/V_nom, P_el = P_demand*((1 - k_Z) + k_Z*r*r), I_bus = P_el/V_bus.
Same expressions, same order, IEEE double: rel 1e-12 is rounding slack only.
"""

from __future__ import annotations

import math

import pytest
from fmu_harness import FMUs, Harness, instantiate, reference_rows

from vib.errors import FMUCallError

NAME = "ElectricLoad"
VERSIONS = pytest.mark.parametrize("version", [2, 3], ids=["fmi2", "fmi3"])
REL = 1e-12
PARAMETERS = ("V_nom", "k_Z", "V_min")
INPUTS = ("P_demand", "V_bus")
OUTPUTS = ("P_el", "I_bus")
ROWS = reference_rows(NAME)
CASES = pytest.mark.parametrize("row", ROWS, ids=[r["case"] for r in ROWS])


def _values(row: dict[str, str], keys: tuple[str, ...]) -> dict[str, float]:
    return {k: float(row[k]) for k in keys}


def _formula(p: dict[str, float], p_demand: float, v_bus: float) -> tuple[float, float]:
    r = v_bus / p["V_nom"]
    p_el = p_demand * ((1.0 - p["k_Z"]) + p["k_Z"] * r * r)
    return p_el, p_el / v_bus


@CASES
def test_reference_csv_matches_formula(row: dict[str, str]) -> None:
    expected = _formula(_values(row, PARAMETERS), float(row["P_demand"]), float(row["V_bus"]))
    assert tuple(float(row[k]) for k in OUTPUTS) == pytest.approx(expected, rel=REL, abs=0.0)


@VERSIONS
@CASES
def test_outputs_match_reference_points(
    built_fmus: FMUs, version: int, row: dict[str, str]
) -> None:
    params = _values(row, PARAMETERS)
    with Harness(built_fmus[NAME, version], parameters=params) as h:
        h.set(**_values(row, INPUTS))
        got = h.get(*OUTPUTS)
    assert got == pytest.approx(tuple(float(row[k]) for k in OUTPUTS), rel=REL, abs=0.0)
    assert got == pytest.approx(
        _formula(params, float(row["P_demand"]), float(row["V_bus"])), rel=REL, abs=0.0
    )


@CASES
def test_fmi2_and_fmi3_identical(built_fmus: FMUs, row: dict[str, str]) -> None:
    results = []
    for version in (2, 3):
        with Harness(built_fmus[NAME, version], parameters=_values(row, PARAMETERS)) as h:
            h.set(**_values(row, INPUTS))
            results.append(h.get(*OUTPUTS))
    assert results[0] == results[1]


@VERSIONS
@pytest.mark.parametrize(
    "v_bus", [200.0, 250.0, 270.0, 290.0], ids=["V200", "V250", "V270", "V290"]
)
def test_constant_power_and_constant_impedance_limits(
    built_fmus: FMUs, version: int, v_bus: float
) -> None:
    # k_Z = 0: P independent of V, I = P/V; k_Z = 1: I = (P/V_nom^2) V, i.e. a resistor of
    # R = V_nom^2/P = 270^2/1e4 = 7.29 Ohm
    with Harness(built_fmus[NAME, version]) as h:
        h.set(P_demand=1e4, V_bus=v_bus)
        p_const, i_const = h.get("P_el", "I_bus")
    with Harness(built_fmus[NAME, version], parameters={"k_Z": 1.0}) as h:
        h.set(P_demand=1e4, V_bus=v_bus)
        i_imp = h.get1("I_bus")
    assert p_const == 1e4
    assert i_const == pytest.approx(1e4 / v_bus, rel=REL)
    assert i_imp == pytest.approx(v_bus / 7.29, rel=REL)


@VERSIONS
def test_below_v_min_is_an_error_naming_v_bus_and_instance(
    built_fmus: FMUs, version: int
) -> None:
    with Harness(built_fmus[NAME, version], instance_name="galley_1") as h:
        h.set(P_demand=5e3, V_bus=49.0)
        expected = r"instance galley_1: V_bus = 49 V is below V_min = 50 V"
        with pytest.raises(FMUCallError, match=expected):
            h.get("I_bus")
    with Harness(built_fmus[NAME, version], instance_name="galley_2") as h:
        h.set(V_bus=0.0)
        with pytest.raises(FMUCallError, match="DoStep"):
            h.step(0.1)
        assert h.log[-1].endswith("instance galley_2: V_bus = 0 V is below V_min = 50 V")


@VERSIONS
@pytest.mark.parametrize(
    ("parameter", "value", "message"),
    [
        ("k_Z", 1.5, r"k_Z \(value reference 6\) = 1\.5 is invalid: expected 0 <= k_Z <= 1"),
        ("k_Z", -0.1, r"parameter k_Z \(value reference 6\) = -0\.1 is invalid"),
        ("V_nom", 0.0, r"parameter V_nom \(value reference 5\) = 0 V is invalid: expected > 0 V"),
        ("V_min", -1.0, r"parameter V_min \(value reference 7\) = -1 V is invalid: expected > 0 V"),
    ],
    ids=["k_Z_above_one", "k_Z_negative", "V_nom_zero", "V_min_negative"],
)
def test_invalid_parameters_are_refused(
    built_fmus: FMUs, version: int, parameter: str, value: float, message: str
) -> None:
    with pytest.raises(FMUCallError, match=message):
        instantiate(built_fmus[NAME, version], parameters={parameter: value})


@VERSIONS
def test_outputs_cannot_be_set(built_fmus: FMUs, version: int) -> None:
    with Harness(built_fmus[NAME, version]) as h:
        expected = r"variable I_bus \(value reference 4\) is an output"
        with pytest.raises(FMUCallError, match=expected):
            h.set(I_bus=1.0)


@VERSIONS
@pytest.mark.parametrize("k_z", [0.0, 0.3])
def test_constant_power_is_the_formula_bit_for_bit(built_fmus: FMUs, version: int, k_z: float) -> None:
    """With k_Z = 0 the FMU skips r = V_bus/V_nom ((1 - 0) + 0*r*r is 1 exactly): P_el and
    I_bus are still the README formula's bits, P_el = P_demand * ((1 - k_Z) + k_Z*r*r),
    I_bus = P_el / V_bus, over one instance driven through several bus voltages (an
    algebraic loop's iterates), down to V_min and for a load feeding the bus."""
    with Harness(built_fmus[NAME, version], parameters={"k_Z": k_z}) as h:
        for p_demand, v_bus in [(5000.0, 270.0), (5000.0, 268.123456789), (-1200.0, 281.5),
                                (-0.0, 270.0), (7777.7, 50.0)]:
            h.set(P_demand=p_demand, V_bus=v_bus)
            r = v_bus / 270.0
            p_el = p_demand * ((1.0 - k_z) + k_z * r * r)
            got = h.get("P_el", "I_bus")
            assert got == (p_el, p_el / v_bus)
            assert math.copysign(1.0, got[0]) == math.copysign(1.0, p_el)
