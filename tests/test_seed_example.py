"""The seed paper's example (Fig. 10/11) with the reference FMUs, inverse and direct."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vib.manifest import load_architecture
from vib.simulation import run_summary, simulate

ROOT = Path(__file__).resolve().parent.parent
SEED = ROOT / "architectures" / "seed_example.yaml"
DIRECT = ROOT / "architectures" / "seed_example_direct.yaml"


@pytest.fixture
def build_dir(built_fmus, monkeypatch) -> Path:
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    return built_fmus.out_dir


@pytest.fixture
def seed_runs(build_dir):
    arch = load_architecture(SEED)
    return {v: simulate(arch.with_fmi_version(v)) for v in (2, 3)}


def test_fmi2_and_fmi3_builds_give_identical_results(seed_runs) -> None:
    r2, r3 = seed_runs[2], seed_runs[3]
    assert r2.columns == r3.columns
    np.testing.assert_array_equal(r2.values, r3.values)
    assert r2.provenance["fmus"]["ema"]["fmi_version"] == "2.0"
    assert r3.provenance["fmus"]["ema"]["fmi_version"] == "3.0"


def test_power_balance_at_every_step(seed_runs) -> None:
    df = seed_runs[2].frame
    # engine offtake = consumer power + modelled generator losses (loop tolerance 1e-12)
    np.testing.assert_allclose(df["engine.P_shaft"], df["ema.P_el"] + df["generator.P_loss"], rtol=1e-9)
    # EMA: electrical power = surface power + its modelled losses (incl. rotor kinetic power)
    np.testing.assert_allclose(df["ema.P_el"], df["ema.P_mech"] + df["ema.P_loss"], rtol=1e-9, atol=1e-9)
    # the droop loop is consistent: V = V_ref - R I with I the EMA's bus current
    np.testing.assert_allclose(df["generator.V_bus"], 270.0 - 0.44 * df["ema.I_bus"], rtol=1e-12)


def test_inverse_model_matches_the_profile_exactly(seed_runs, build_dir) -> None:
    from vib.profile import load_profile

    res = seed_runs[2]
    prof = load_profile(ROOT / "profiles" / "seed_example")
    t = res.time
    # the inverse EMA is fed the C2 spline and its derivatives: no tracking error by definition
    np.testing.assert_array_equal(res.signal("ema.phi"), prof.evaluate("aileron_angle", t))
    np.testing.assert_array_equal(res.signal("ema.phi_dot"), prof.evaluate("aileron_angle", t, 1))
    np.testing.assert_array_equal(res.signal("ema.omega_motor"), 1200.0 * prof.evaluate("aileron_angle", t, 1))


def test_direct_model_tracks_within_its_controller_error(seed_runs, build_dir) -> None:
    inverse = seed_runs[2]
    direct = simulate(DIRECT)
    demand = direct.signal("ema.phi_demand")
    err = direct.signal("ema.phi") - demand
    # the controller lags: the error is small against the motion but not zero
    amplitude = np.ptp(demand)
    assert 0 < np.max(np.abs(err)) < 0.1 * amplitude
    np.testing.assert_allclose(direct.signal("ema.tracking_error"), demand - direct.signal("ema.phi"), atol=1e-12)
    # ... and the power it computes differs from the inverse model's exact answer
    s_inv, s_dir = run_summary(inverse), run_summary(direct)
    e_inv = s_inv["criteria"]["engine_shaft"]["energy_J"]
    e_dir = s_dir["criteria"]["engine_shaft"]["energy_J"]
    assert e_dir != pytest.approx(e_inv, rel=1e-3)
    assert abs(e_dir - e_inv) / e_inv < 0.5


def test_seed_criteria_window(seed_runs) -> None:
    from vib.criteria import filtered_power

    res = seed_runs[2]
    c = run_summary(res)["criteria"]["engine_shaft"]
    assert c["window_s"] == 2.0
    # the exact peak is at least every filtered value on the grid, and is attained
    t_f, p_f = filtered_power(res.time, res.signal("generator.P_shaft"), 2.0)
    assert c["peak_W"] >= p_f.max()
    _t, at_peak = filtered_power(res.time, res.signal("generator.P_shaft"), 2.0, at=[c["peak_time_s"]])
    assert at_peak[0] == pytest.approx(c["peak_W"], rel=1e-12)
    assert t_f[0] == pytest.approx(2.0)


def test_native_kernel_and_python_reference_agree_bit_for_bit(seed_runs, build_dir) -> None:
    from vib.kernel import kernel_status

    # Both engines pinned: engine="native" raises instead of falling back to Python when
    # the kernel cannot run the system, so this compares two different implementations.
    status = kernel_status()
    assert status.available, f"the native kernel does not build here: {status.reason}"
    native = simulate(SEED, engine="native")
    python = simulate(SEED, engine="python")
    np.testing.assert_array_equal(native.values, python.values)
    np.testing.assert_array_equal(native.loop_iterations, python.loop_iterations)
    np.testing.assert_array_equal(native.loop_residuals, python.loop_residuals)
    np.testing.assert_array_equal(native.node_residuals, python.node_residuals)
    # and "auto" (the fixture's runs) is one of them
    np.testing.assert_array_equal(seed_runs[2].values, native.values)


def test_opposing_load_draws_more_power_than_an_aiding_one(built_fmus) -> None:  # type: ignore[no-untyped-def]
    """The manifest's sign: an aerodynamic moment opposing the motion (H < 0 while phi rises,
    seed Fig. 6/7) makes the inverse EMA draw more electrical power than an aiding one."""
    from fmu_harness import Harness

    from vib.manifest import load_architecture

    arch = load_architecture("architectures/seed_example.yaml")
    gain = next(b.gain for b in arch.inputs if b.channel == "aileron_moment")
    power = {}
    for name, moment in (("opposing", -500.0), ("aiding", 500.0)):
        with Harness(built_fmus["EMA", 2]) as h:
            h.set(phi=0.05, phi_dot=0.3, phi_ddot=0.0, tau_load=gain * moment, V_bus=270.0)
            power[name] = h.get1("P_el")
    assert power["opposing"] > power["aiding"]
