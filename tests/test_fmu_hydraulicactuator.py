"""HydraulicActuator reference FMU: inverse servo ram through a crank lever (docs/data.md §1.1).

Expected values are recomputed from the README equations (theta = phi - phi_0):
    x = r*sin(theta), v = r*cos(theta)*phi_dot, a = r*(cos(theta)*phi_ddot - sin(theta)*phi_dot^2)
    F_rod = (tau_load + J_surface*phi_ddot)/(r*cos(theta)), F_piston = F_rod + m_rod*a
    Q = A*|v| + Q_leak_nom*p_sys/p_nom,  P_hyd = p_sys*Q
Same expressions as the C code: rel 1e-12.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest
from fmu_harness import Harness, instantiate

from vib.errors import FMUCallError
from vib.fmu_build import source_root

NAME = "HydraulicActuator"
VERSIONS = pytest.mark.parametrize("version", [2, 3], ids=["fmi2", "fmi3"])
FMUs = dict[tuple[str, int], Path]  # the built_fmus fixture: (name, FMI version) -> .fmu
REL = 1e-12
PSI = 6894.757293168
P_NOM = 3000 * PSI
# A320 aileron defaults, docs/data.md §1.1 (FBW A320AileronFactory) and README assumptions
R_ARM, AREA, Q_LEAK_NOM, M_ROD, J_SURFACE = 0.0525, 22.7e-4, 5.0e-6, 1.5, 2.76
INPUTS = ("phi", "phi_dot", "phi_ddot", "tau_load", "p_sys")
OUTPUTS = (
    "Q", "P_hyd", "F_rod", "v_rod", "x_rod", "a_rod", "F_piston", "dp_load", "P_mech", "Q_leak"
)


def _rows() -> list[dict[str, str]]:
    with (source_root() / NAME / f"{NAME}_ref.csv").open(newline="") as f:
        return list(csv.DictReader(f))


ROWS = _rows()
CASES = pytest.mark.parametrize("row", ROWS, ids=[r["case"] for r in ROWS])


def _formula(
    phi: float, phi_dot: float, phi_ddot: float, tau_load: float, p_sys: float,
    r: float = R_ARM, area: float = AREA, phi_0: float = 0.0,
) -> dict[str, float]:
    c, s = math.cos(phi - phi_0), math.sin(phi - phi_0)
    v = r * c * phi_dot
    a = r * (c * phi_ddot - s * phi_dot * phi_dot)
    tau_s = tau_load + J_SURFACE * phi_ddot
    f_rod = tau_s / (r * c)
    f_piston = f_rod + M_ROD * a
    q_leak = Q_LEAK_NOM * p_sys / P_NOM
    q = area * abs(v) + q_leak
    return {
        "Q": q, "P_hyd": p_sys * q, "F_rod": f_rod, "v_rod": v, "x_rod": r * s, "a_rod": a,
        "F_piston": f_piston, "dp_load": f_piston / area, "P_mech": tau_s * phi_dot,
        "Q_leak": q_leak,
    }


def _evaluate(
    path: Path, parameters: dict[str, float] | None = None, **inputs: float
) -> dict[str, float]:
    with Harness(path, parameters=parameters) as h:
        h.set(**inputs)
        return dict(zip(OUTPUTS, h.get(*OUTPUTS), strict=True))


def _inputs(row: dict[str, str]) -> dict[str, float]:
    return {k: float(row[k]) for k in INPUTS}


@CASES
def test_reference_csv_matches_formula(row: dict[str, str]) -> None:
    expected = _formula(*_inputs(row).values())
    assert {k: float(row[k]) for k in OUTPUTS} == pytest.approx(expected, rel=REL, abs=0.0)


@VERSIONS
@CASES
def test_outputs_match_reference_points(
    built_fmus: FMUs, version: int, row: dict[str, str]
) -> None:
    got = _evaluate(built_fmus[NAME, version], **_inputs(row))
    assert got == pytest.approx({k: float(row[k]) for k in OUTPUTS}, rel=REL, abs=1e-15)


@CASES
def test_fmi2_and_fmi3_identical(built_fmus: FMUs, row: dict[str, str]) -> None:
    inputs = _inputs(row)
    assert _evaluate(built_fmus[NAME, 2], **inputs) == _evaluate(built_fmus[NAME, 3], **inputs)


@VERSIONS
def test_defaults_reproduce_the_fbw_aileron_data(
    built_fmus: FMUs, version: int
) -> None:
    # docs/data.md §1.1: 4700 daN at 3000 psi (p*A = 46.95 kN), stall hinge moment ~2.5 kN.m
    # (46.95 kN * 0.0525 m = 2.465 kN.m: dp_load reaches p_sys exactly there), max flow
    # 3.302 gpm at ~100 deg/s.
    stall_moment = P_NOM * AREA * R_ARM
    stall = _evaluate(built_fmus[NAME, version], tau_load=stall_moment, p_sys=P_NOM)
    assert stall["F_piston"] == pytest.approx(46_953.3, rel=1e-5)
    assert stall["dp_load"] == pytest.approx(P_NOM, rel=REL)
    q_max = 3.302 * 3.785411784e-3 / 60
    fast = _evaluate(built_fmus[NAME, version], phi_dot=math.radians(100.2), p_sys=P_NOM)
    assert fast["Q"] - fast["Q_leak"] == pytest.approx(q_max, rel=1e-3)
    assert fast["P_hyd"] == pytest.approx(4.4e3, rel=0.01)  # "~4.3 kW" + 0.1 kW leakage


@VERSIONS
@pytest.mark.parametrize("phi_deg", [-20.0, 0.0, 12.0, 25.0], ids=["m20", "0", "12", "25"])
def test_lever_transmits_power_and_flow_ignores_direction(
    built_fmus: FMUs, version: int, phi_deg: float
) -> None:
    # virtual work through the lever: F_rod*v_rod = tau_s*phi_dot for any angle; the servo
    # valve meters supply flow A*|v| whichever way the rod moves and whatever the load sign.
    phi = math.radians(phi_deg)
    out = _evaluate(built_fmus[NAME, version], phi=phi, phi_dot=0.6, phi_ddot=-3.0, tau_load=900.0)
    back = _evaluate(
        built_fmus[NAME, version], phi=phi, phi_dot=-0.6, phi_ddot=-3.0, tau_load=-900.0
    )
    assert out["F_rod"] * out["v_rod"] == pytest.approx(out["P_mech"], rel=1e-12)
    assert back["Q"] == pytest.approx(out["Q"], rel=REL)
    assert out["P_hyd"] > 0.0 and back["P_hyd"] > 0.0
    assert out["P_hyd"] >= out["P_mech"]  # the valve throttles the difference


@VERSIONS
def test_rod_kinematics_are_derivatives(built_fmus: FMUs, version: int) -> None:
    # phi(t) = A*sin(w t): central differences of x_rod and v_rod along the trajectory equal
    # v_rod and a_rod to O(dt^2) = (1e-4)^2 * w^3 ~ 1e-7 relative.
    amplitude, w, t, dt = 0.4, 3.0, 0.37, 1e-4

    def at(time: float) -> dict[str, float]:
        return _evaluate(
            built_fmus[NAME, version], phi=amplitude * math.sin(w * time),
            phi_dot=amplitude * w * math.cos(w * time),
            phi_ddot=-amplitude * w * w * math.sin(w * time),
        )

    before, now, after = at(t - dt), at(t), at(t + dt)
    assert (after["x_rod"] - before["x_rod"]) / (2 * dt) == pytest.approx(now["v_rod"], rel=1e-6)
    assert (after["v_rod"] - before["v_rod"]) / (2 * dt) == pytest.approx(now["a_rod"], rel=1e-6)


@VERSIONS
def test_other_installations_by_parameters(built_fmus: FMUs, version: int) -> None:
    # rudder (docs/data.md §1.1: ram diameter 60 mm, arm 0.144 m) and a gear leg whose lever is
    # perpendicular to the rod at mid-swing phi_0 = 40 deg: at phi = 40 deg it behaves like the
    # neutral position.
    rudder = {"r_arm": 0.144, "A_piston": math.pi * 0.060**2 / 4}
    got = _evaluate(built_fmus[NAME, version], rudder, phi=0.1, phi_dot=0.3, tau_load=3000.0)
    assert got == pytest.approx(
        _formula(0.1, 0.3, 0.0, 3000.0, P_NOM, r=0.144, area=math.pi * 0.060**2 / 4),
        rel=REL,
        abs=1e-15,
    )
    leg = {"phi_0": math.radians(40.0)}
    mid = _evaluate(
        built_fmus[NAME, version], leg, phi=math.radians(40.0), phi_dot=0.2, tau_load=500.0
    )
    neutral = _evaluate(built_fmus[NAME, version], phi=0.0, phi_dot=0.2, tau_load=500.0)
    assert mid == pytest.approx(neutral, rel=1e-12, abs=1e-15)


@VERSIONS
@pytest.mark.parametrize(
    ("inputs", "message"),
    [
        (
            {"phi": 1.5},
            r"ail_act: input phi = 1\.5 rad is 1\.5 rad from "
            r"phi_0 = 0 rad, beyond phi_max = 1\.39626 rad",
        ),
        (
            {"p_sys": -1e5},
            r"ail_act: input p_sys = -100000 Pa is "
            r"negative: expected a gauge pressure >= 0",
        ),
    ],
    ids=["beyond_lever_range", "negative_pressure"],
)
def test_invalid_operating_points_are_errors(
    built_fmus: FMUs, version: int, inputs: dict[str, float], message: str
) -> None:
    with Harness(built_fmus[NAME, version], instance_name="ail_act") as h:
        h.set(**inputs)
        with pytest.raises(FMUCallError, match=message):
            h.get("Q")


@VERSIONS
@pytest.mark.parametrize(
    ("parameter", "value", "message"),
    [
        (
            "r_arm", 0.0,
            r"parameter r_arm \(value reference 16\) = 0 "
            r"m is invalid: expected a value in \(0, inf\]",
        ),
        (
            "phi_max", 1.6,
            r"parameter phi_max \(value reference 23\) = 1\.6 "
            r"rad is invalid: expected a value in \(0, 1\.5\]",
        ),
        ("A_piston", -1e-3, r"parameter A_piston \(value reference 17\) = -0\.001 m2 is invalid"),
    ],
    ids=["zero_arm", "lever_range_past_90deg", "negative_area"],
)
def test_invalid_parameters_are_refused(
    built_fmus: FMUs, version: int, parameter: str, value: float, message: str
) -> None:
    with pytest.raises(FMUCallError, match=message):
        instantiate(built_fmus[NAME, version], {parameter: value})


@VERSIONS
def test_outputs_cannot_be_set(built_fmus: FMUs, version: int) -> None:
    with Harness(built_fmus[NAME, version]) as h:
        with pytest.raises(FMUCallError, match=r"variable Q \(value reference 6\) is an output"):
            h.set(Q=1e-4)


@VERSIONS
def test_one_instance_follows_every_input_change(built_fmus: FMUs, version: int) -> None:
    """calculateValues recomputes the kinematics and forces only after an input other than
    p_sys was set (an algebraic loop changes p_sys alone): one instance driven through a
    sequence of sets, each followed by a get, matches the formula at every point, and a
    restored FMU state brings back the outputs of its own inputs."""
    sequence = [
        {"phi": 0.2, "phi_dot": 0.5, "phi_ddot": -2.0, "tau_load": 800.0, "p_sys": P_NOM},
        {"p_sys": 0.9 * P_NOM},              # the loop's iterate: only the supply flow moves
        {"p_sys": 0.95 * P_NOM},
        {"phi_dot": -0.7},                   # then each kinematic input alone
        {"phi": -0.3},
        {"phi_ddot": 4.0, "p_sys": P_NOM},
        {"tau_load": -1500.0},
        {"p_sys": 0.0},
    ]
    with Harness(built_fmus[NAME, version]) as h:
        now = {"phi": 0.0, "phi_dot": 0.0, "phi_ddot": 0.0, "tau_load": 0.0, "p_sys": P_NOM}
        state = None
        for i, change in enumerate(sequence):
            h.set(**change)
            now.update(change)
            got = dict(zip(OUTPUTS, h.get(*OUTPUTS), strict=True))
            assert got == pytest.approx(_formula(**now), rel=REL, abs=1e-15), (i, change)
            if i == 2:
                state, saved = h.get_state(), (dict(now), got)
        assert state is not None
        h.set_state(state)
        assert dict(zip(OUTPUTS, h.get(*OUTPUTS), strict=True)) == saved[1]
        h.free_state(state)
