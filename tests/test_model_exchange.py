"""Model-exchange FMUs inside the co-simulation (vib/model_exchange.py).

Every case runs the test FMUs of ``tests/me_fmus.py`` (our own C, FMI 2 and FMI 3) and checks
them against analytic solutions and against ``fmpy.simulate_fmu(..., fmi_type="ModelExchange")``.
Tolerances: the solvers run at rtol = 1e-9 / atol = 1e-10 (stiff case 1e-8 / 1e-10); global
errors of such runs over O(1 s) stay below ~1e-7 of the O(1) state values, so 1e-6 leaves a
margin of ten for error accumulation without hiding an O(h) mistake (h >= 0.01 here).
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu
from me_fmus import MODELS, MEFMUs

import vib
from vib.errors import TerminationRequested, FMUCallError, ManifestError
from vib.fmu import read_model_info
from vib.model_exchange import EVENT_TIME_TOLERANCE, IntegratorOptions, ModelExchangeComponent

FMI = pytest.mark.parametrize("fmi", [2, 3], ids=["fmi2", "fmi3"])

G, E, H0 = 9.81, 0.7, 1.0


@pytest.fixture(scope="session")
def me_fmus(tmp_path_factory: pytest.TempPathFactory) -> MEFMUs:
    return MEFMUs(tmp_path_factory.mktemp("me_fmus"))


def manifest(tmp_path: Path, fmu: Path, variables: list[str], *, stop: float, step: float,
             extra: str = "", name: str = "m") -> Path:
    """An architecture with one ME component ``name`` and its outputs recorded."""
    text = (
        f"name: alone\ngrid: {{start: 0, stop: {stop}, step: {step}}}\n"
        f"components:\n  {name}: {{fmu: {fmu}, unconnected: allow{extra}}}\n"
        f"record: {{variables: [{', '.join(f'{name}.{v}' for v in variables)}]}}\n"
    )
    path = tmp_path / "arch.yaml"
    path.write_text(text)
    return path


def drive(fmu: Path, outputs: list[str], *, stop: float, step: float, options: IntegratorOptions,
          parameters: dict[str, float] | None = None) -> tuple[np.ndarray, np.ndarray, ModelExchangeComponent]:
    """Step one component by hand as the master does; outputs at every communication point."""
    comp = ModelExchangeComponent("m", read_model_info(fmu), parameters or {}, options)
    port = comp.port([], outputs)
    n = round(stop / step)
    out = np.zeros((n + 1, len(outputs)))
    try:
        comp.enter_initialization(0.0, stop)
        port.get(out[0])
        comp.exit_initialization()
        for k in range(n + 1):
            port.get(out[k])
            if k < n:
                comp.do_step(k * step, step)
    finally:
        comp.close()
    return np.arange(n + 1) * step, out, comp


# ---------------------------------------------------------------------------------------
# The test FMUs themselves


@FMI
@pytest.mark.parametrize("name", sorted(MODELS))
def test_me_fmus_are_valid_and_offer_model_exchange(me_fmus: MEFMUs, name: str, fmi: int) -> None:
    path = me_fmus(name, fmi)
    assert validate_fmu(str(path)) == []
    info = read_model_info(path)
    assert info.interfaces == (("cs", "me") if MODELS[name].cs else ("me",))
    assert info.n_states == len(MODELS[name].states)


# ---------------------------------------------------------------------------------------
# Bouncing ball: state events


def ball_impacts(n: int) -> np.ndarray:
    # free fall from H0: t1 = sqrt(2 H0 / g); the k-th bounce leaves with e^k g t1 and flies
    # 2 e^k t1, so t_n = t1 (1 + 2 sum_{k=1}^{n-1} e^k)
    t1 = math.sqrt(2 * H0 / G)
    return np.array([t1 * (1 + 2 * sum(E**k for k in range(1, j))) for j in range(1, n + 1)])


def ball_height(t: np.ndarray) -> np.ndarray:
    impacts = ball_impacts(30)
    t1 = impacts[0]
    h = np.where(t < t1, H0 - 0.5 * G * t**2, 0.0)
    for j, tj in enumerate(impacts):
        v = E ** (j + 1) * G * t1  # speed leaving the (j+1)-th bounce
        nxt = impacts[j + 1] if j + 1 < len(impacts) else np.inf
        inside = (t >= tj) & (t < nxt)
        h = np.where(inside, v * (t - tj) - 0.5 * G * (t - tj) ** 2, h)
    return h


@FMI
@pytest.mark.parametrize("method", ["cvode", "bdf", "radau", "lsoda", "rk45"])
def test_bouncing_ball_bounce_times_and_heights_match_the_analytic_solution(me_fmus: MEFMUs, fmi: int, method: str) -> None:
    t, out, comp = drive(me_fmus("BouncingBall", fmi), ["h", "v", "bounces", "t_bounce"], stop=2.0, step=0.01,
                         options=IntegratorOptions(method=method, rtol=1e-9, atol=1e-10))  # type: ignore[arg-type]
    impacts = ball_impacts(4)  # 0.4515, 1.0837, 1.5261, 1.8359 s: four bounces before t = 2 s
    located = np.array([te for te, kind in comp.events if kind == "state"])
    np.testing.assert_allclose(located, impacts, rtol=0, atol=1e-6)
    # the FMU saw each event at the located time, after the domain change (h <= 0)
    assert out[-1, 2] == 4.0
    assert out[-1, 3] == located[-1]
    np.testing.assert_allclose(out[:, 0], ball_height(t), rtol=0, atol=1e-6)
    # speed just after the last bounce: v+ = e^4 g t1, then -g per second; an event-time
    # error dt shifts v by g dt, hence 10 * 1e-6 (scipy's BDF is the least accurate, ~1e-7 s)
    v_after = E**4 * G * impacts[0]
    i = np.searchsorted(t, impacts[-1])
    np.testing.assert_allclose(out[i, 1], v_after - G * (t[i] - impacts[-1]), rtol=0, atol=1e-5)


def test_state_events_are_located_to_the_event_tolerance(me_fmus: MEFMUs) -> None:
    # a tight solver tolerance leaves the bisection as the limit: first impact to ~1e-12 s
    _, _, comp = drive(me_fmus("BouncingBall", 2), ["h"], stop=0.5, step=0.1,
                       options=IntegratorOptions(method="rk45", rtol=1e-12, atol=1e-14))
    (te,) = [te for te, kind in comp.events if kind == "state"]
    assert abs(te - ball_impacts(1)[0]) < 100 * EVENT_TIME_TOLERANCE


@FMI
def test_bouncing_ball_matches_fmpy(me_fmus: MEFMUs, tmp_path: Path, fmi: int) -> None:
    fmu = me_fmus("BouncingBall", fmi)
    res = vib.simulate(manifest(tmp_path, fmu, ["h", "v"], stop=2.0, step=0.125,
                                extra=", interface: me, integrator: {rtol: 1.0e-9, atol: 1.0e-10}"))
    ref = fmpy.simulate_fmu(str(fmu), fmi_type="ModelExchange", record_events=False, stop_time=2.0, output_interval=0.125,
                            relative_tolerance=1e-9, output=["h", "v"])
    np.testing.assert_array_equal(res.time, ref["time"])
    np.testing.assert_allclose(res.signal("m.h"), ref["h"], rtol=0, atol=1e-6)
    np.testing.assert_allclose(res.signal("m.v"), ref["v"], rtol=0, atol=1e-6)


@FMI
def test_vib_run_integrates_a_model_exchange_fmu_as_simulate_does(me_fmus: MEFMUs, tmp_path: Path, fmi: int) -> None:
    """``vib run``'s child gets the architecture as frozen values (vib.architecture): the
    interface and the integrator settings reach the solver as from the validated models, and
    the run folder holds the bits of an in-process ``simulate``."""
    import os
    import subprocess
    import sys

    from vib.record import read_run

    fmu = me_fmus("BouncingBall", fmi)
    path = manifest(tmp_path, fmu, ["h", "v"], stop=2.0, step=0.125,
                    extra=", interface: me, integrator: {method: radau, rtol: 1.0e-9, atol: 1.0e-10}")
    out = tmp_path / "run"
    root = Path(__file__).resolve().parents[1]
    env = {**os.environ, "PYTHONPATH": str(root) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    done = subprocess.run([sys.executable, "-m", "vib", "run", str(path), "--out", str(out)],
                          capture_output=True, text=True, env=env, check=False, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr
    saved = read_run(out)
    res = vib.simulate(path)
    assert tuple(saved.frame.columns) == res.columns
    assert np.array_equal(saved.frame.to_numpy(), res.values)
    assert saved.units["m.h"] == "m"


# ---------------------------------------------------------------------------------------
# Stiff linear system


def stiff_exact(t: np.ndarray, k: float = 1e4) -> tuple[np.ndarray, np.ndarray]:
    # x1' = -x1, x1(0) = 1 -> e^-t; x2' + k x2 = k e^-t, x2(0) = 0 -> k/(k-1) (e^-t - e^-kt)
    return np.exp(-t), k / (k - 1) * (np.exp(-t) - np.exp(-k * t))


@FMI
@pytest.mark.parametrize("method", ["cvode", "bdf", "radau", "lsoda"])
def test_stiff_linear_system_matches_the_analytic_solution(me_fmus: MEFMUs, fmi: int, method: str) -> None:
    t, out, _ = drive(me_fmus("StiffLinear", fmi), ["x1", "x2"], stop=1.0, step=0.02,
                      options=IntegratorOptions(method=method, rtol=1e-8, atol=1e-10))  # type: ignore[arg-type]
    x1, x2 = stiff_exact(t)
    np.testing.assert_allclose(out[:, 0], x1, rtol=0, atol=1e-6)
    np.testing.assert_allclose(out[:, 1], x2, rtol=0, atol=1e-6)


@FMI
def test_stiff_linear_system_matches_fmpy(me_fmus: MEFMUs, tmp_path: Path, fmi: int) -> None:
    fmu = me_fmus("StiffLinear", fmi)
    res = vib.simulate(manifest(tmp_path, fmu, ["x1", "x2"], stop=1.0, step=0.0625,
                                extra=", integrator: {rtol: 1.0e-8, atol: 1.0e-10}"))
    ref = fmpy.simulate_fmu(str(fmu), fmi_type="ModelExchange", record_events=False, stop_time=1.0, output_interval=0.0625,
                            relative_tolerance=1e-8, output=["x1", "x2"])
    np.testing.assert_allclose(res.signal("m.x1"), ref["x1"], rtol=0, atol=1e-6)
    np.testing.assert_allclose(res.signal("m.x2"), ref["x2"], rtol=0, atol=1e-6)
    x1, x2 = stiff_exact(res.time)
    np.testing.assert_allclose(res.signal("m.x1"), x1, rtol=0, atol=1e-6)
    np.testing.assert_allclose(res.signal("m.x2"), x2, rtol=0, atol=1e-6)


# ---------------------------------------------------------------------------------------
# Time events


@FMI
@pytest.mark.parametrize("step", [0.1, 0.25, 0.05], ids=["events-on-grid", "events-inside-steps", "fine"])
def test_stair_steps_exactly_at_its_time_events(me_fmus: MEFMUs, fmi: int, step: float) -> None:
    t, out, comp = drive(me_fmus("Stair", fmi), ["y", "x", "t_step"], stop=2.0, step=step,
                         options=IntegratorOptions(rtol=1e-9, atol=1e-12))
    # the FMU's own event instants, computed with the same double operations: 0.3 + j*0.4
    instants = [0.3 + j * 0.4 for j in range(5)]  # 0.3 ... 1.9
    assert [te for te, kind in comp.events if kind == "time"] == instants
    # value at t_k: the number of instants passed (the post-event value at an instant)
    passed = np.array([sum(tj <= tk + 1e-12 for tj in instants) for tk in t], dtype=float)
    np.testing.assert_array_equal(out[:, 0], passed)
    # x' = y: x(t) = sum_j max(0, t - t_j) shows the steps happened at t_j, not at a grid point
    x = np.array([sum(max(0.0, tk - tj) for tj in instants) for tk in t])
    np.testing.assert_allclose(out[:, 1], x, rtol=0, atol=1e-9)
    last = [instants[int(p) - 1] if p else -1.0 for p in passed]
    np.testing.assert_array_equal(out[:, 2], last)


@FMI
def test_stair_matches_fmpy(me_fmus: MEFMUs, tmp_path: Path, fmi: int) -> None:
    # instants 0.25 + j*0.5 and the 0.125 grid are exact binary fractions, as fmpy needs
    # (it cannot step 5.6e-17 s from 0.3 to 3*0.1)
    fmu = me_fmus("Stair", fmi)
    res = vib.simulate(manifest(tmp_path, fmu, ["y", "x"], stop=2.0, step=0.125,
                                extra=", parameters: {t0: 0.25, dt: 0.5}"))
    ref = fmpy.simulate_fmu(str(fmu), fmi_type="ModelExchange", record_events=False, stop_time=2.0, output_interval=0.125,
                            relative_tolerance=1e-9, output=["y", "x"], start_values={"t0": 0.25, "dt": 0.5})
    np.testing.assert_array_equal(res.signal("m.y"), ref["y"])
    np.testing.assert_allclose(res.signal("m.x"), ref["x"], rtol=0, atol=1e-9)


# ---------------------------------------------------------------------------------------
# Step events and termination


@FMI
@pytest.mark.parametrize("method", ["cvode", "lsoda"])
def test_step_events_are_handled_where_the_fmu_asks(me_fmus: MEFMUs, fmi: int, method: str) -> None:
    t, out, comp = drive(me_fmus("Wrap", fmi), ["s", "n"], stop=3.5, step=0.05,
                         options=IntegratorOptions(method=method, max_step=0.01))  # type: ignore[arg-type]
    # s + n = t whatever step the event came at (the event moved 1 from s to n)
    np.testing.assert_allclose(out[:, 0] + out[:, 1], t, rtol=0, atol=1e-9)
    step_events = [te for te, kind in comp.events if kind == "step"]
    assert len(step_events) == 3
    # a step event comes at the first completed step with s >= 1: within one solver step
    assert all(0 <= te - (j + 1) <= 0.01 + 1e-12 for j, te in enumerate(step_events))


@FMI
def test_a_termination_request_is_raised_for_the_engines(me_fmus: MEFMUs, fmi: int) -> None:
    # Wrap with n_max = 2 sets terminateSimulation in the event iteration of its second step
    # event (s reaches 1 the second time, at t ~ 2): the step from t_k = 2.0 asks to stop
    with pytest.raises(TerminationRequested) as e:
        drive(me_fmus("Wrap", fmi), ["s"], stop=3.0, step=0.1, options=IntegratorOptions(max_step=0.01),
              parameters={"n_max": 2.0})
    assert e.value.instance == "m"
    assert 1.9 <= e.value.time <= 2.0 + 1e-9
    assert e.value.time <= e.value.fmu_time <= e.value.time + 0.1 + 1e-9


# ---------------------------------------------------------------------------------------
# Inputs over a step


@pytest.mark.parametrize("mode", ["hold", "extrapolate"])
def test_inputs_held_or_extrapolated(me_fmus: MEFMUs, mode: str) -> None:
    # Lag x' = (u - x)/T driven by the ramp u(t_k) = t_k set at each communication point.
    # hold: x_{k+1} = u_k + (x_k - u_k) e^{-h/T} (zero-order hold, exact);
    # extrapolate: the first step has no slope yet (held: x(h) = 0), from then on u(t) = t
    # exactly, so x(t) = t - T + (T - h) e^{-(t - h)/T}.
    T, h, n = 0.5, 0.1, 20
    comp = ModelExchangeComponent("lag", read_model_info(me_fmus("Lag", 3)), {"T": T, "D": 0.0},
                                  IntegratorOptions(rtol=1e-10, atol=1e-12, inputs=mode))  # type: ignore[arg-type]
    port = comp.port(["u"], ["y"])
    y = np.zeros(1)
    got = []
    try:
        comp.enter_initialization(0.0, n * h)
        port.set(np.array([0.0]))
        comp.exit_initialization()
        for k in range(n + 1):
            port.set(np.array([k * h]))
            port.get(y)
            got.append(y[0])
            if k < n:
                comp.do_step(k * h, h)
    finally:
        comp.close()
    t = np.arange(n + 1) * h
    if mode == "hold":
        x = [0.0]
        for k in range(n):
            x.append(t[k] + (x[-1] - t[k]) * math.exp(-h / T))
        expected = np.array(x)
    else:
        expected = np.where(t >= h, t - T + (T - h) * np.exp(-(t - h) / T), 0.0)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-8)


# ---------------------------------------------------------------------------------------
# In an architecture: algebraic loop through direct feedthrough


def loop_reference(n: int, h: float, r: float, K: float, Tl: float, Dl: float, Ts: float, Ds: float) -> dict[str, np.ndarray]:
    # lag.u = r - K src.y, src.u = lag.y, y = x + D u for both. At t_k the loop gives
    # lag.y = (x_l + D_l r - D_l K x_s) / (1 + D_l D_s K); over [t_k, t_k+h] each input is
    # held, and a lag with a held input is exact: x_{k+1} = u_k + (x_k - u_k) e^{-h/T}.
    xl = xs = 0.0
    out: dict[str, list[float]] = {"lag.y": [], "lag.u": [], "src.y": []}
    for _ in range(n + 1):
        yl = (xl + Dl * r - Dl * K * xs) / (1 + Dl * Ds * K)
        us = yl
        ys = xs + Ds * us
        ul = r - K * ys
        out["lag.y"].append(yl)
        out["lag.u"].append(ul)
        out["src.y"].append(ys)
        xl = ul + (xl - ul) * math.exp(-h / Tl)
        xs = us + (xs - us) * math.exp(-h / Ts)
    return {k: np.array(v) for k, v in out.items()}


@FMI
@pytest.mark.parametrize("source", ["cs", "me"])
def test_me_fmu_in_an_algebraic_loop_matches_the_analytic_answer(
    me_fmus: MEFMUs, tmp_path: Path, fmi: int, source: str, caplog: pytest.LogCaptureFixture
) -> None:
    lag = me_fmus("Lag", fmi)
    integ = "integrator: {rtol: 1.0e-10, atol: 1.0e-12}"
    text = f"""\
name: droop
grid: {{start: 0, stop: 2, step: 0.05}}
components:
  src: {{fmu: {lag}, interface: {source}, parameters: {{T: 0.3, D: 0.4}}{', ' + integ if source == 'me' else ''}}}
  lag: {{fmu: {lag}, interface: me, {integ}, parameters: {{T: 0.5, D: 0.5}}}}
connections:
  - lag.y -> src.u
  - {{from: src.y, to: lag.u, gain: -2.0, offset: 1.0}}
record: {{variables: [lag.interface_used, src.interface_used]}}
"""
    path = tmp_path / "droop.yaml"
    path.write_text(text)
    with caplog.at_level(logging.INFO, logger="vib.engine"):
        res = vib.simulate(path)
    assert "model exchange" in caplog.text
    assert res.loop_names  # the feedthrough made an algebraic loop
    assert res.signal("lag.interface_used")[-1] == 2.0
    assert res.signal("src.interface_used")[-1] == (1.0 if source == "cs" else 2.0)
    ref = loop_reference(40, 0.05, 1.0, 2.0, 0.5, 0.5, 0.3, 0.4)
    for name, values in ref.items():
        np.testing.assert_allclose(res.signal(name), values, rtol=0, atol=1e-8, err_msg=name)
    # the steady state of the loop: x = u for both, so lag.u = r / (1 + K (1 + D_l)(1 + D_s))
    assert res.signal("lag.u")[-1] == pytest.approx(1.0 / (1 + 2.0 * 1.5 * 1.4), abs=2e-3)


def test_native_engine_refuses_model_exchange_with_the_reason(me_fmus: MEFMUs, tmp_path: Path) -> None:
    path = manifest(tmp_path, me_fmus("Stair", 2), ["y"], stop=1.0, step=0.1)
    with pytest.raises(vib.VibError, match="model exchange"):
        vib.simulate(path, engine="native")


# ---------------------------------------------------------------------------------------
# Choosing the interface


@FMI
def test_fmu_offering_both_runs_cs_by_default_and_me_on_request(me_fmus: MEFMUs, tmp_path: Path, fmi: int) -> None:
    fmu = me_fmus("Lag", fmi)
    default = vib.simulate(manifest(tmp_path, fmu, ["interface_used", "y"], stop=1.0, step=0.1))
    me = vib.simulate(manifest(tmp_path, fmu, ["interface_used", "y"], stop=1.0, step=0.1, extra=", interface: me"))
    assert set(default.signal("m.interface_used")) == {1.0}
    assert set(me.signal("m.interface_used")) == {2.0}


def test_interface_me_on_a_cs_only_fmu_is_refused(tmp_path: Path, tmp_path_factory: pytest.TempPathFactory) -> None:
    from broken_fmus import shared_faulty

    faulty = shared_faulty(tmp_path_factory)(2)
    path = manifest(tmp_path, faulty, ["P_el"], stop=1.0, step=0.1, extra=", interface: me")
    with pytest.raises(ManifestError, match=r"arch\.yaml:4: components\.m\.interface: Faulty\.fmu offers no "
                       r"model exchange \(it offers co-simulation\)"):
        vib.validate(path)


def test_interface_cs_on_an_me_only_fmu_is_refused(me_fmus: MEFMUs, tmp_path: Path) -> None:
    path = manifest(tmp_path, me_fmus("Stair", 2), ["y"], stop=1.0, step=0.1, extra=", interface: cs")
    with pytest.raises(ManifestError, match=r"components\.m\.interface: Stair\.fmu offers no co-simulation "
                       r"\(it offers model exchange\)"):
        vib.validate(path)


def test_integrator_without_model_exchange_is_refused(me_fmus: MEFMUs, tmp_path: Path) -> None:
    lag = me_fmus("Lag", 2)
    path = manifest(tmp_path, lag, ["y"], stop=1.0, step=0.1, extra=", interface: cs, integrator: {rtol: 1.0e-6}")
    with pytest.raises(ManifestError, match=r"components\.m.*'integrator' applies to model exchange only"):
        vib.validate(path)
    path = manifest(tmp_path, lag, ["y"], stop=1.0, step=0.1, extra=", integrator: {rtol: 1.0e-6}")
    with pytest.raises(ManifestError, match=r"components\.m\.integrator: Lag\.fmu runs as co-simulation"):
        vib.validate(path)


def test_unknown_integrator_method_is_refused_with_the_line(me_fmus: MEFMUs, tmp_path: Path) -> None:
    path = manifest(tmp_path, me_fmus("Stair", 2), ["y"], stop=1.0, step=0.1, extra=", integrator: {method: euler}")
    with pytest.raises(ManifestError, match=r"arch\.yaml:4: components\.m\.integrator\.method"):
        vib.validate(path)


@FMI
def test_discrete_input_change_is_an_event(me_fmus: MEFMUs, fmi: int) -> None:
    # the Ramp FMU refuses a discrete input outside event mode: vib must enter event mode
    # to change it. x' = rate, rate = 1 then 2 from t = 0.5: x = t, then 0.5 + 2 (t - 0.5)
    h, n = 0.1, 10
    comp = ModelExchangeComponent("ramp", read_model_info(me_fmus("Ramp", fmi)), {}, IntegratorOptions())
    port = comp.port(["rate"], ["x"])
    x = np.zeros(1)
    got = []
    try:
        comp.enter_initialization(0.0, n * h)
        port.set(np.array([1.0]))
        comp.exit_initialization()
        for k in range(n + 1):
            rate = 1.0 if k * h < 0.5 - 1e-12 else 2.0
            port.set(np.array([rate]))
            port.set(np.array([rate]))  # setting the same value again is no new event
            port.get(x)
            got.append(x[0])
            if k < n:
                comp.do_step(k * h, h)
    finally:
        comp.close()
    t = np.arange(n + 1) * h
    np.testing.assert_allclose(got, np.where(t <= 0.5, t, 0.5 + 2 * (t - 0.5)), rtol=0, atol=1e-9)
    assert [(round(te, 12), kind) for te, kind in comp.events if kind == "input"] == [(0.5, "input")]


def test_me_component_runs_isolated(me_fmus: MEFMUs, tmp_path: Path) -> None:
    # studies run each simulation in a child process through the isolation factory
    from vib.isolation import simulate_isolated

    path = manifest(tmp_path, me_fmus("BouncingBall", 3), ["h", "bounces"], stop=1.0, step=0.1,
                    extra=", integrator: {rtol: 1.0e-9, atol: 1.0e-10}")
    res = simulate_isolated(path, timeout=120)
    np.testing.assert_allclose(res.signal("m.h"), ball_height(res.time), rtol=0, atol=1e-6)
    assert res.signal("m.bounces")[-1] == 1.0


@FMI
@pytest.mark.parametrize("method", ["cvode", "rk45"])
def test_fmu_without_states_gets_its_state_event_located(me_fmus: MEFMUs, fmi: int, method: str) -> None:
    # z = t - 0.55 crosses inside the step [0.5, 0.6]; with no states to integrate the
    # location is the bisection on time alone: within the event tolerance of 0.55
    t, out, comp = drive(me_fmus("Switch", fmi), ["y", "t_switch"], stop=1.0, step=0.1,
                         options=IntegratorOptions(method=method))  # type: ignore[arg-type]
    np.testing.assert_array_equal(out[:, 0], (t > 0.55).astype(float))
    assert 0.55 < out[-1, 1] <= 0.55 + EVENT_TIME_TOLERANCE
    assert [kind for _, kind in comp.events] == ["initial", "state"]


@pytest.mark.parametrize("method", ["cvode", "bdf"])
def test_non_finite_derivatives_are_one_clear_error(me_fmus: MEFMUs, method: str) -> None:
    with pytest.raises(FMUCallError, match=r"^m \(BouncingBall\.fmu\) at t=0\.000000 s: " + method
                       + r" returned Error; non-finite state or derivative at t=0 s: state 2 of 2 = 0\.0, "
                       r"its derivative = -inf$"):
        drive(me_fmus("BouncingBall", 2), ["h"], stop=1.0, step=0.1,
              options=IntegratorOptions(method=method), parameters={"g": math.inf})  # type: ignore[arg-type]
