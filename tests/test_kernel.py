"""Native stepping kernel (vib.kernel): same results and same errors as the Python master.

Every case runs the same wired system twice, ``engine="python"`` (the reference
``vib.master._Runner``) and ``engine="native"``, on the reference FMUs (FMI 2 and FMI 3), and
checks the physics against hand-derived values.
"""

from __future__ import annotations

import ctypes
import logging
import math
import re
import shutil
import subprocess
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fakes import FakeFactory, FakeSpec
from vib import kernel
from vib.errors import AlgebraicLoopError, FMUCallError, NonFiniteValueError, VibError
from vib.fmu import FMUComponent
from vib.graph import Exchange, WiredSystem, wire
from vib.manifest import load_architecture
from vib.engine import Grid, make_grid, simulate_wired
from vib.record import RunResult
from vib.simulation import load_components
from vib.units import Unit, parse_unit

FMI = pytest.mark.parametrize("fmi", [2, 3], ids=["fmi2", "fmi3"])


@dataclass
class Channel:
    name: str
    si_unit: Unit
    continuity: int = 2
    treatment: str = "interpolate"
    unit: str = ""


@dataclass
class AnalyticProfile:
    """Channels given as functions of time (SI): name -> (f, f', f'')."""

    funcs: dict[str, tuple[Callable[..., Any], ...]]
    units: dict[str, str] = field(default_factory=dict)
    start: float = 0.0
    stop: float = 10.0
    path: Path = Path("analytic-profile")

    @property
    def channels(self) -> dict[str, Channel]:
        return {n: Channel(n, parse_unit(self.units.get(n, "1"))) for n in self.funcs}

    def evaluate(self, channel: str, times: Any, derivative: int = 0) -> np.ndarray:
        t = np.asarray(times, dtype=float)
        return np.asarray(self.funcs[channel][derivative](t), dtype=float) + 0.0 * t


@pytest.fixture
def build_dir(built_fmus, monkeypatch) -> Path:
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    return built_fmus.out_dir


def system(tmp_path: Path, text: str, fmi: int, profile: AnalyticProfile | None) -> tuple[WiredSystem, Grid]:
    path = tmp_path / f"arch_{fmi}.yaml"
    path.write_text(text.replace("FMI", str(fmi)))
    arch = load_architecture(path)
    wired = wire(arch, load_components(arch), profile)
    return wired, make_grid(wired, profile)


def both(wired: WiredSystem, grid: Grid, profile: AnalyticProfile | None, **kw: Any) -> tuple[RunResult, RunResult]:
    python = simulate_wired(wired, profile, grid, engine="python", **kw)
    native = simulate_wired(wired, profile, grid, engine="native", **kw)
    return python, native


def assert_identical(python: RunResult, native: RunResult) -> None:
    # bit for bit: the kernel performs the same IEEE operations in the same order
    assert native.columns == python.columns
    np.testing.assert_array_equal(native.time, python.time)
    np.testing.assert_array_equal(native.values, python.values)
    np.testing.assert_array_equal(native.loop_iterations, python.loop_iterations)
    np.testing.assert_array_equal(native.loop_residuals, python.loop_residuals)
    np.testing.assert_array_equal(native.node_residuals, python.node_residuals)


def numpy_blas() -> bool:
    """scipy's BLAS/LAPACK passed the bit-identity check against numpy (the usual case)."""
    return "bit-identical to numpy" in kernel.kernel_status().blas


# ---------------------------------------------------------------------------------------
# feed-forward chain

CHAIN = """\
name: chain
grid: {start: 0, stop: 2, step: 0.01}
components:
  l1: {fmu: ElectricLoad, fmi_version: FMI, unconnected: [V_bus]}
  l2: {fmu: ElectricLoad, fmi_version: FMI, unconnected: [V_bus]}
  l3: {fmu: ElectricLoad, fmi_version: FMI, unconnected: [V_bus], parameters: {k_Z: 0.5}}
  l4: {fmu: ElectricLoad, fmi_version: FMI, unconnected: [V_bus]}
connections:
  - l1.P_el -> l2.P_demand
  - {from: l2.P_el, to: l3.P_demand, gain: 0.9}
  - {from: l3.P_el, to: l4.P_demand, gain: 0.5, offset: 1000}
inputs:
  - {channel: p, to: l1.P_demand}
"""

POWER = AnalyticProfile({"p": (lambda t: 20e3 + 5e3 * np.sin(3 * t), None, None)}, units={"p": "W"})


@FMI
def test_feed_forward_chain_is_bit_identical(tmp_path, build_dir, fmi: int) -> None:
    wired, grid = system(tmp_path, CHAIN, fmi, POWER)
    python, native = both(wired, grid, POWER)
    assert_identical(python, native)
    # at V_bus = V_nom = 270 V (the start value) every load passes its demand through:
    # P_el = P_d ((1 - k_Z) + k_Z (270/270)^2) = P_d, I_bus = P_el / 270 V; the links apply
    # their gain and offset: P4 = 0.5 * 0.9 * p(t) + 1000 W
    p = 20e3 + 5e3 * np.sin(3 * native.time)
    np.testing.assert_array_equal(native.signal("l1.P_el"), p)
    np.testing.assert_allclose(native.signal("l4.P_el"), 0.5 * (0.9 * p) + 1000.0, rtol=1e-15)
    np.testing.assert_allclose(native.signal("l4.I_bus"), (0.45 * p + 1000.0) / 270.0, rtol=1e-15)
    assert len(native.time) == 201


@FMI
def test_decimated_recording_is_the_same_points(tmp_path, build_dir, fmi: int) -> None:
    wired, grid = system(tmp_path, CHAIN, fmi, POWER)
    python, native = both(wired, grid, POWER, decimation=7)
    assert_identical(python, native)
    # every 7th of the 201 points, and the last one (k = 200) although 200 % 7 != 0
    np.testing.assert_array_equal(native.time, np.append(np.arange(0, 201, 7), 200) * 0.01)


# ---------------------------------------------------------------------------------------
# algebraic loops

BUS = """\
name: bus
grid: {start: 0, stop: 1, step: 0.05}
solver: {tolerance: 1.0e-12, abs_tolerance: 0}
components:
  gen: {fmu: Generator, fmi_version: FMI, unconnected: [omega]}
  a: {fmu: ElectricLoad, fmi_version: FMI}
  b: {fmu: ElectricLoad, fmi_version: FMI}
nodes:
  bus: {domain: electric, inputs: [a.I_bus, b.I_bus]}
connections:
  - bus -> gen.I_load
  - gen.V_bus -> a.V_bus
  - gen.V_bus -> b.V_bus
inputs:
  - {channel: pa, to: a.P_demand}
  - {channel: pb, to: b.P_demand}
"""

BUS_PROFILE = AnalyticProfile(
    {"pa": (lambda t: 50e3 + 20e3 * t, None, None), "pb": (lambda t: 20e3 + 5e3 * np.cos(t), None, None)},
    units={"pa": "W", "pb": "W"},
)


@FMI
def test_generator_bus_loop_is_bit_identical(tmp_path, build_dir, fmi: int) -> None:
    wired, grid = system(tmp_path, BUS, fmi, BUS_PROFILE)
    assert [len(lp.tear) for lp in wired.loops] == [1]
    python, native = both(wired, grid, BUS_PROFILE)
    assert_identical(python, native)
    # V = 270 - R I and I = (Pa + Pb)/V (constant-power loads) => V^2 - 270 V + R P = 0,
    # stable root V = (270 + sqrt(270^2 - 4 R P)) / 2 with R = 0.0243 Ohm
    t = native.time
    P = 50e3 + 20e3 * t + 20e3 + 5e3 * np.cos(t)
    V = (270.0 + np.sqrt(270.0**2 - 4 * 0.0243 * P)) / 2
    np.testing.assert_allclose(native.signal("gen.V_bus"), V, rtol=1e-12)
    assert native.loop_iterations.max() >= 1  # the loop is really iterated at every point
    assert native.node_residuals.max() <= 1e-12 * 300  # |bus - gen.I_load| within the tolerance


def _steps(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # pa: 50 kW, a jump to 150 kW at t = 0.25 s; pb: 20 kW, from 0.5 s a ramp of 1 mW/s,
    # from 0.7 s a ramp of 10 kW/s (starting at 21 kW)
    pa = np.where(t < 0.25 - 1e-9, 50e3, 150e3) + 0.0 * t
    pb = np.where(t < 0.5 - 1e-9, 20e3, np.where(t < 0.7 - 1e-9, 20e3 + 1e-3 * (t - 0.5),
                                                 21e3 + 1e4 * (t - 0.7)))
    return pa, pb


STEPS_PROFILE = AnalyticProfile(
    {"pa": (lambda t: _steps(t)[0], None, None), "pb": (lambda t: _steps(t)[1], None, None)},
    units={"pa": "W", "pb": "W"},
)


@FMI
def test_loop_newton_with_zero_one_and_several_iterations(tmp_path, build_dir, fmi: int) -> None:
    # The kernel's one-tear-variable residual and its resolved ops, on every path of the
    # solver: a constant demand (the last solution is still one: 0 iterations), a jump (the
    # kept Jacobian, refreshed when the residual does not halve: several), a ramp of 1 mW/s
    # (1 iteration) and a steep ramp (the Broyden-updated Jacobian: 3).
    wired, grid = system(tmp_path, BUS, fmi, STEPS_PROFILE)
    python, native = both(wired, grid, STEPS_PROFILE)
    assert_identical(python, native)
    its = native.loop_iterations[:, 0]
    t = native.time
    assert (its[t < 0.25 - 1e-9] == 0).all()
    assert its[np.isclose(t, 0.25)][0] >= 3  # the jump
    assert (its[(t > 0.25 + 1e-9) & (t < 0.5 - 1e-9)] == 0).all()
    assert (its[(t > 0.5 + 1e-9) & (t < 0.7 - 1e-9)] == 1).all()
    assert (its[t > 0.7 + 1e-9] >= 2).all()
    pa, pb = _steps(t)
    v = (270.0 + np.sqrt(270.0**2 - 4 * 0.0243 * (pa + pb))) / 2
    np.testing.assert_allclose(native.signal("gen.V_bus"), v, rtol=1e-12)


def wide_bus(n_loads: int) -> str:
    loads = [f"l{i}" for i in range(n_loads)]
    lines = ["name: wide", "grid: {start: 0, stop: 0.2, step: 0.02}",
             "solver: {tolerance: 1.0e-12, abs_tolerance: 0}", "components:",
             "  gen: {fmu: Generator, fmi_version: FMI, unconnected: [omega]}"]
    lines += [f"  {ld}: {{fmu: ElectricLoad, fmi_version: FMI}}" for ld in loads]
    lines += ["nodes:", f"  bus: {{domain: electric, inputs: [{', '.join(f'{ld}.I_bus' for ld in loads)}]}}"]
    lines += ["connections:", "  - bus -> gen.I_load"] + [f"  - gen.V_bus -> {ld}.V_bus" for ld in loads]
    lines += ["inputs:"] + [f"  - {{channel: p{i}, to: {ld}.P_demand}}" for i, ld in enumerate(loads)]
    return "\n".join(lines) + "\n"


def wide_demand(i: int) -> Callable[[np.ndarray], np.ndarray]:
    # load i: 100 W * 1.6^i (0.1 to 73 kW: the bus currents span three orders of magnitude,
    # so that a sum in another order rounds differently), +10 % per second
    return lambda t: 100.0 * 1.6**i * (1.0 + 0.1 * t)


@pytest.mark.parametrize("n_loads", [kernel._SMALL_DOT_MAX, kernel._SMALL_DOT_MAX + 2])
def test_node_sums_short_and_long_are_bit_identical(tmp_path, build_dir, n_loads: int) -> None:
    # A bus node of 15 terms is added up by the kernel itself (numpy's ddot adds a sum that
    # short one term at a time), one of 17 goes through ddot: numpy's bits either way.
    prof = AnalyticProfile({f"p{i}": (wide_demand(i), None, None) for i in range(n_loads)},
                           units={f"p{i}": "W" for i in range(n_loads)})
    wired, grid = system(tmp_path, wide_bus(n_loads), 2, prof)
    python, native = both(wired, grid, prof)
    if numpy_blas():
        assert_identical(python, native)
    else:
        np.testing.assert_allclose(native.values, python.values, rtol=1e-12)
    # constant-power loads of P = sum of p_i in all on the generator: V^2 - 270 V + R P = 0
    p = sum(wide_demand(i)(native.time) for i in range(n_loads))
    v = (270.0 + np.sqrt(270.0**2 - 4 * 0.0243 * p)) / 2
    np.testing.assert_allclose(native.signal("gen.V_bus"), v, rtol=1e-12)
    np.testing.assert_allclose(native.signal("bus"), p / v, rtol=1e-11)


def test_short_sums_are_the_plain_sum_only_where_numpy_agrees() -> None:
    # the kernel adds up node sums of at most small_dot_terms() terms itself: the longest
    # length up to which the reference is the left-to-right sum 0.0 + x0*y0 + x1*y1 + ...
    def left_to_right(x: np.ndarray, y: np.ndarray) -> float:
        total = 0.0
        for a, b in zip(x.tolist(), y.tolist(), strict=True):
            total += a * b
        return total

    def pairs_from(n0: int) -> Callable[[np.ndarray, np.ndarray], float]:
        # left to right below n0 terms, else two partial sums (as a SIMD kernel would)
        def ref(x: np.ndarray, y: np.ndarray) -> float:
            if len(x) < n0:
                return left_to_right(x, y)
            return 0.0 + (left_to_right(x[0::2], y[0::2]) + left_to_right(x[1::2], y[1::2]))
        return ref

    assert kernel.small_dot_terms(left_to_right) == kernel._SMALL_DOT_MAX
    assert kernel.small_dot_terms(pairs_from(6)) == 5
    assert kernel.small_dot_terms(lambda x, y: float(sum(reversed((x * y).tolist())))) == 2
    assert kernel.small_dot_terms(lambda x, y: left_to_right(x, y) * (1 + 2**-52)) == 0
    if numpy_blas():  # numpy's own x @ y here, which the kernel's sums must reproduce
        n = kernel.small_dot_terms()
        rng = np.random.default_rng(5)
        for m in range(1, n + 1):
            x, y = rng.normal(size=m), rng.normal(size=m)
            assert float(x @ y) == left_to_right(x, y)


CROSS = """\
name: cross
grid: {start: 0, stop: 1, step: 0.1}
solver: {tolerance: 1.0e-12, abs_tolerance: 0}
components:
  g1: {fmu: Generator, fmi_version: FMI, unconnected: [omega]}
  g2: {fmu: Generator, fmi_version: FMI, unconnected: [omega]}
  a: {fmu: ElectricLoad, fmi_version: FMI}
  b: {fmu: ElectricLoad, fmi_version: FMI}
  c: {fmu: ElectricLoad, fmi_version: FMI}
nodes:
  bus1: {domain: electric, inputs: [a.I_bus, c.I_bus]}
connections:
  - bus1 -> g1.I_load
  - g1.V_bus -> a.V_bus
  - g1.V_bus -> c.V_bus
  - b.I_bus -> g2.I_load
  - g2.V_bus -> b.V_bus
  - {from: g2.P_el, to: a.P_demand, gain: 0.1, offset: 20000}
  - {from: g1.P_el, to: b.P_demand, gain: 0.1, offset: 30000}
inputs:
  - {channel: pc, to: c.P_demand}
"""

CROSS_PROFILE = AnalyticProfile({"pc": (lambda t: 10e3 + 10e3 * t, None, None)}, units={"pc": "W"})


def cross_expected(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # P1 = Pa + Pc = 0.1 P2 + 20 kW + Pc and P2 = Pb = 0.1 P1 + 30 kW (generator P_el = V I
    # = the constant-power demand) => P1 = (23 kW + Pc) / 0.99, P2 = 0.1 P1 + 30 kW;
    # V_i = (270 + sqrt(270^2 - 4 R P_i)) / 2
    pc = 10e3 + 10e3 * t
    p1 = (23e3 + pc) / 0.99
    p2 = 0.1 * p1 + 30e3
    return tuple((270.0 + np.sqrt(270.0**2 - 4 * 0.0243 * p)) / 2 for p in (p1, p2))  # type: ignore[return-value]


@FMI
def test_loop_with_two_tear_variables(tmp_path, build_dir, fmi: int) -> None:
    wired, grid = system(tmp_path, CROSS, fmi, CROSS_PROFILE)
    assert len(wired.loops) == 1 and len(wired.loops[0].tear) >= 2
    python, native = both(wired, grid, CROSS_PROFILE)
    if numpy_blas():
        assert_identical(python, native)  # numpy's own ddot/dgemv/dgesv: same arithmetic
    else:
        np.testing.assert_allclose(native.values, python.values, rtol=5e-12)
    v1, v2 = cross_expected(native.time)
    np.testing.assert_allclose(native.signal("g1.V_bus"), v1, rtol=1e-11)
    np.testing.assert_allclose(native.signal("g2.V_bus"), v2, rtol=1e-11)


@pytest.fixture
def plain_c(monkeypatch):
    """The kernel without BLAS/LAPACK: its own sums and Gaussian elimination."""
    kernel._load.cache_clear()
    monkeypatch.setattr(kernel, "_scipy_blas", lambda: kernel._Blas(None, None, None, "plain C loops"))
    yield
    kernel._load.cache_clear()


@FMI
def test_plain_c_loops_agree_within_the_loop_tolerance(tmp_path, build_dir, plain_c, fmi: int) -> None:
    assert kernel.kernel_status().blas == "plain C loops"
    wired, grid = system(tmp_path, CROSS, fmi, CROSS_PROFILE)
    python, native = both(wired, grid, CROSS_PROFILE)
    # Both solutions pass |r_i| <= rtol |x_i| (rtol = 1e-12, atol = 0). The coupling map has
    # contraction factor ~0.1 (the cross gains; d(I)/d(I) through the droop is ~1e-4), so
    # each is within rtol/(1 - 0.1) of the exact fixed point: they differ by < 2.3e-12
    # relative; nodes differ by rounding (a few ulp). 5e-12 covers both.
    np.testing.assert_allclose(native.values, python.values, rtol=5e-12, atol=0)
    np.testing.assert_array_equal(native.time, python.time)
    v1, _v2 = cross_expected(native.time)
    np.testing.assert_allclose(native.signal("g1.V_bus"), v1, rtol=1e-11)


# ---------------------------------------------------------------------------------------
# errors: the same exception, the same message, the same fields


def same_error(wired: WiredSystem, grid: Grid, profile: Any, kind: type[Exception]) -> Exception:
    with pytest.raises(kind) as py:
        simulate_wired(wired, profile, grid, engine="python")
    with pytest.raises(kind) as nat:
        simulate_wired(wired, profile, grid, engine="native")
    assert type(nat.value) is type(py.value)
    assert str(nat.value) == str(py.value)
    fields = ("instance", "fmi_function", "status", "time", "fmu", "log", "loop", "residual",
              "iterations", "variables")
    for f in fields:
        assert getattr(nat.value, f, None) == getattr(py.value, f, None), f
    return nat.value


SAG = """\
name: sag
grid: {start: 0, stop: 1, step: 0.1}
components:
  load: {fmu: ElectricLoad, fmi_version: FMI}
inputs:
  - {channel: p, to: load.P_demand}
  - {channel: v, to: load.V_bus}
"""


@FMI
def test_fmu_error_mid_run(tmp_path, build_dir, fmi: int) -> None:
    # the bus voltage collapses to 40 V at t = 0.3 s, below V_min = 50 V: the load's
    # fmiGetReal/GetFloat64 returns Error at that communication point
    prof = AnalyticProfile({"p": (lambda t: 1e3 + 0 * t, None, None),
                            "v": (lambda t: np.where(t < 0.3 - 1e-9, 270.0, 40.0), None, None)},
                           units={"p": "W", "v": "V"})
    wired, grid = system(tmp_path, SAG, fmi, prof)
    err = same_error(wired, grid, prof, FMUCallError)
    fn = "fmi2GetReal" if fmi == 2 else "fmi3GetFloat64"
    assert re.match(rf"load \(ElectricLoad.fmu\) at t=0.300000 s: {fn} returned Error; FMU log: "
                    r'".*V_bus = 40 V is below V_min = 50 V"', str(err)), str(err)


STEP_FAIL = """\
name: stepfail
grid: {start: 0, stop: 0.1, step: 0.01}
components:
  ema: {fmu: EMADirect, fmi_version: FMI, unconnected: allow, parameters: {dt_max: 1.0e-10}}
"""


@FMI
def test_do_step_error(tmp_path, build_dir, fmi: int) -> None:
    # h / dt_max = 1e8 RK4 substeps exceeds the FMU's limit of 1e7: doStep returns Error
    wired, grid = system(tmp_path, STEP_FAIL, fmi, None)
    err = same_error(wired, grid, None, FMUCallError)
    fn = "fmi2DoStep" if fmi == 2 else "fmi3DoStep"
    assert str(err).startswith(f"ema (EMADirect.fmu) at t=0.000000 s: {fn} returned Error; FMU log: ")
    assert "needs 100000000 RK4 substeps" in str(err)


@FMI
def test_non_converging_loop(tmp_path, build_dir, fmi: int) -> None:
    # the bus loop needs 2-3 Newton iterations; with max_iterations 1 it must fail loudly
    text = BUS.replace("abs_tolerance: 0}", "abs_tolerance: 0, max_iterations: 1}")
    wired, grid = system(tmp_path, text, fmi, BUS_PROFILE)
    err = same_error(wired, grid, BUS_PROFILE, AlgebraicLoopError)
    assert re.match(r"algebraic loop \[loop1: a <-> b <-> gen\] at t=0.000000 s did not converge: "
                    r"residual .* after 1 iterations \(tear variables gen.I_load\)", str(err)), str(err)


SELF = """\
name: self
grid: {start: 0, stop: 1, step: 0.5}
components:
  load: {fmu: ElectricLoad, fmi_version: FMI, unconnected: [V_bus]}
connections:
  - {from: load.P_el, to: load.P_demand, offset: 1000}
"""


@FMI
def test_singular_loop(tmp_path, build_dir, fmi: int) -> None:
    # P_demand = P_el + 1000 W with P_el = P_demand has no solution: the residual is 1000 W
    # whatever the guess, the finite-difference Jacobian is exactly 0
    wired, grid = system(tmp_path, SELF, fmi, None)
    err = same_error(wired, grid, None, AlgebraicLoopError)
    assert "residual 1.000e+03 after 0 iterations (singular Jacobian)" in str(err)


OVERFLOW = """\
name: overflow
grid: {start: 0, stop: 1, step: 0.25}
components:
  load: {fmu: ElectricLoad, fmi_version: FMI, parameters: {k_Z: 1.0}}
inputs:
  - {channel: p, to: load.P_demand}
  - {channel: v, to: load.V_bus}
"""


@FMI
def test_non_finite_value(tmp_path, build_dir, fmi: int) -> None:
    # impedance load at V = 2 V_nom draws 4 P_d: P_d = 1e308 W from t = 0.5 s overflows to inf
    prof = AnalyticProfile({"p": (lambda t: np.where(t < 0.5 - 1e-9, 1e3, 1e308), None, None),
                            "v": (lambda t: 540.0 + 0 * t, None, None)}, units={"p": "W", "v": "V"})
    wired, grid = system(tmp_path, OVERFLOW, fmi, prof)
    err = same_error(wired, grid, prof, NonFiniteValueError)
    assert str(err) == "load at t=0.500000 s: non-finite value(s): load.P_el = inf, load.I_bus = inf"


def test_components_are_closed_after_a_kernel_error(tmp_path, build_dir) -> None:
    made: list[FMUComponent] = []

    def factory(plan, exchanges):
        comp = FMUComponent(plan.name, plan.info, plan.parameters)
        made.append(comp)
        return comp

    wired, grid = system(tmp_path, SELF, 2, None)
    with pytest.raises(AlgebraicLoopError):
        simulate_wired(wired, None, grid, factory=factory, engine="native")
    assert made and all(c._fmu is None for c in made)


# ---------------------------------------------------------------------------------------
# engine choice


def test_auto_runs_fmus_natively(tmp_path, build_dir, caplog) -> None:
    wired, grid = system(tmp_path, CHAIN, 2, POWER)
    with caplog.at_level(logging.DEBUG, logger="vib.kernel"):
        auto = simulate_wired(wired, POWER, grid)
    assert "chain: native engine" in caplog.text
    assert_identical(simulate_wired(wired, POWER, grid, engine="python"), auto)


GAIN = FakeSpec(inputs={"u": ("", 0.0)}, outputs={"y": ("", ["u"])}, parameters={"k": ("", 1.0)},
                fn=lambda i, p, s, t: {"y": p["k"] * i["u"]})
FAKES = """\
name: fakes
grid: {start: 0, stop: 1, step: 0.25}
components:
  a: {fmu: x, parameters: {k: 2.0}, unconnected: allow}
  b: {fmu: x, parameters: {k: 3.0}}
connections:
  - a.y -> b.u
"""


def fake_system(tmp_path: Path) -> tuple[WiredSystem, Grid, FakeFactory]:
    path = tmp_path / "fakes.yaml"
    path.write_text(FAKES)
    factory = FakeFactory({"a": GAIN, "b": GAIN})
    wired = wire(load_architecture(path), factory.infos(), None)
    return wired, make_grid(wired, None), factory


def test_fakes_run_on_the_python_path_under_auto(tmp_path) -> None:
    wired, grid, factory = fake_system(tmp_path)
    auto = simulate_wired(wired, None, grid, factory=factory)
    wired2, grid2, factory2 = fake_system(tmp_path)
    python = simulate_wired(wired2, None, grid2, factory=factory2, engine="python")
    np.testing.assert_array_equal(auto.values, python.values)
    assert factory.log == factory2.log  # the same calls in the same order, closed once
    assert all(c.closed for c in factory.instances.values())


def test_native_refuses_fakes(tmp_path) -> None:
    wired, grid, factory = fake_system(tmp_path)
    with pytest.raises(VibError, match=r"engine 'native' cannot run fakes: component a is a "
                       r"FakeComponent, not an FMUComponent; use engine 'auto' or 'python'"):
        simulate_wired(wired, None, grid, factory=factory, engine="native")
    assert all(c.closed for c in factory.instances.values())


class Tracker:
    def __init__(self) -> None:
        self.time = math.nan
        self.instance = -1


def test_a_python_object_tracker_selects_the_python_path(tmp_path, build_dir) -> None:
    wired, grid = system(tmp_path, CHAIN, 2, POWER)
    tracker = Tracker()
    simulate_wired(wired, POWER, grid, tracker=tracker)
    assert tracker.time == 2.0 and tracker.instance == 3  # updated per call: the Python path
    with pytest.raises(VibError, match=r"engine 'native' cannot run chain: the tracker is not a ctypes structure"):
        simulate_wired(wired, POWER, grid, tracker=Tracker(), engine="native")


def test_the_kernel_writes_a_shared_tracker(tmp_path, build_dir) -> None:
    # vib.isolation's tracker lives in shared memory; the kernel writes the component index
    # and t_k into it before every FMU call, so a crash report names the FMU and the time
    from vib.isolation import Tracker as SharedTracker

    wired, grid = system(tmp_path, CHAIN, 2, POWER)
    tracker = SharedTracker(-1, math.nan)
    native = simulate_wired(wired, POWER, grid, tracker=tracker, engine="native")
    assert tracker.time == 2.0
    assert tracker.instance == 3  # the last FMU called: the last doStep of the last step
    python = simulate_wired(wired, POWER, grid, engine="python")
    np.testing.assert_array_equal(native.values, python.values)


def test_scipy_loop_methods_select_the_python_path(tmp_path, build_dir) -> None:
    text = BUS.replace("abs_tolerance: 0}", "abs_tolerance: 0, method: hybr}")
    wired, grid = system(tmp_path, text, 2, BUS_PROFILE)
    auto = simulate_wired(wired, BUS_PROFILE, grid)
    t = auto.time
    P = 50e3 + 20e3 * t + 20e3 + 5e3 * np.cos(t)
    np.testing.assert_allclose(auto.signal("gen.V_bus"), (270.0 + np.sqrt(270.0**2 - 4 * 0.0243 * P)) / 2, rtol=1e-12)
    with pytest.raises(VibError, match=r"engine 'native' cannot run bus: solver method 'hybr' "
                       r"\(the kernel implements 'newton' only\)"):
        simulate_wired(wired, BUS_PROFILE, grid, engine="native")


def test_unknown_engine(tmp_path, build_dir) -> None:
    wired, grid = system(tmp_path, CHAIN, 2, POWER)
    with pytest.raises(VibError, match=r"unknown engine 'fast': expected 'auto', 'native' or 'python'"):
        simulate_wired(wired, POWER, grid, engine="fast")  # type: ignore[arg-type]


def test_without_a_compiler(tmp_path, build_dir, monkeypatch, caplog) -> None:
    # a source checkout without an installed kernel (vib imported from a clone that was not
    # pip-installed) and no compiler: "native" refuses, "auto" falls back to Python, saying why
    wired, grid = system(tmp_path, CHAIN, 2, POWER)  # FMUs resolved while cc is on PATH
    python = simulate_wired(wired, POWER, grid, engine="python")
    empty = tmp_path / "empty-bin"
    empty.mkdir()
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("PATH", str(empty))
    monkeypatch.setattr(kernel, "INSTALLED", tmp_path / "not-installed" / "libvib_kernel.so")
    monkeypatch.setattr(kernel, "kernel_dir", lambda: tmp_path / "kernel-cache")
    kernel._load.cache_clear()
    try:
        with pytest.raises(VibError, match=r"the native kernel is not available: no C compiler found "
                           r"\(looked for \$CC, the compiler Python was built with, cc, gcc, clang\)"):
            kernel.load_kernel()
        assert not kernel.kernel_status().available
        with pytest.raises(VibError, match=r"engine 'native' cannot run chain: the native kernel is not available"):
            simulate_wired(wired, POWER, grid, engine="native")
        with caplog.at_level(logging.INFO, logger="vib"):
            auto = simulate_wired(wired, POWER, grid)  # falls back to the Python path
        assert "chain: running on the Python engine: the native kernel is not available: no C compiler" in caplog.text
        assert auto.engine["name"] == "python" and "no C compiler" in auto.engine["fallback"]
        np.testing.assert_array_equal(auto.values, python.values)
    finally:
        kernel._load.cache_clear()


def test_fallback_compile_is_cached_by_source_digest(tmp_path) -> None:
    first = kernel.build_kernel(tmp_path)
    mtime = first.stat().st_mtime_ns
    assert first.parent.parent == tmp_path and first.name == "libvib_kernel.so"
    assert first.parent.name == kernel._build.source_digest()[:16]
    assert kernel.build_kernel(tmp_path) == first
    assert first.stat().st_mtime_ns == mtime  # not rebuilt


def test_a_stale_installed_kernel_is_not_used(tmp_path, monkeypatch, caplog) -> None:
    # pip install -e . built the library; then vib_kernel.c was edited: the library's embedded
    # source digest no longer matches, so the current source is compiled on first use
    stale = tmp_path / "installed" / "libvib_kernel.so"
    stale.parent.mkdir()
    shutil.copyfile(kernel.build_kernel(tmp_path / "a"), stale)  # its digest: the current source
    monkeypatch.setattr(kernel, "INSTALLED", stale)
    kernel._load.cache_clear()
    try:
        assert kernel.load_kernel(tmp_path / "cache").origin == "installed"
        kernel._load.cache_clear()
        monkeypatch.setattr(kernel._build, "source_digest", lambda: "0" * 64)
        with caplog.at_level(logging.INFO, logger="vib.kernel"):
            k = kernel.load_kernel(tmp_path / "cache")
        assert k.origin == "compiled on first use"
        assert k.library == (tmp_path / "cache" / ("0" * 16) / "libvib_kernel.so").resolve()
        assert "was built from another version of vib_kernel.c" in caplog.text
    finally:
        kernel._load.cache_clear()


@pytest.mark.parametrize(("abi", "size"), [(11, None), (None, 8)], ids=["abi", "size"])
def test_a_library_of_another_abi_is_refused(tmp_path, abi: int | None, size: int | None) -> None:
    # a kernel built before the last change of vk_system (ABI 11: node rows without their
    # column, no rec_cols) would read the arrays of this vib.kernel wrongly: refused by name
    from vib._kernel import build

    abi = abi if abi is not None else kernel._ABI_VERSION
    size = size if size is not None else ctypes.sizeof(kernel._System)
    src = tmp_path / "old.c"
    src.write_text("#include <stdint.h>\n"
                   f"int64_t vk_abi_version(void) {{ return {abi}; }}\n"
                   f"int64_t vk_sizeof_system(void) {{ return {size}; }}\n"
                   'const char *vk_source_digest(void) { return ""; }\n')
    lib = tmp_path / "libold.so"
    subprocess.run([*build.find_compiler(), "-shared", "-fPIC", str(src), "-o", str(lib)], check=True)
    want = (f"the native kernel is not available: {lib} has ABI {abi} / {size} bytes, expected "
            f"{kernel._ABI_VERSION} / {ctypes.sizeof(kernel._System)}")
    with pytest.raises(VibError) as info:
        kernel._open(lib)
    assert str(info.value) == want


def test_the_kernel_compiles_without_warnings(tmp_path) -> None:
    # the user's build uses portable flags only; our own build treats every warning as an error
    from vib._kernel import build

    out = tmp_path / "libvib_kernel.so"
    command = build.compile_library(out, warnings_as_errors=True)
    assert "-Werror" in command and out.is_file()


def test_the_fmi_declarations_match_the_standard_headers(tmp_path) -> None:
    # vk_fmi.h declares the six FMI functions the kernel calls (the kernel is built without
    # the FMI headers); assigning fmpy's official function types to them compiles without an
    # incompatible-pointer warning only if every parameter type is the same
    from vib._kernel import build
    from vib.fmu_build import fmpy_headers

    src = tmp_path / "compat.c"
    src.write_text(
        '#include "fmi2FunctionTypes.h"\n#include "fmi3FunctionTypes.h"\n'
        "#define VK_FMI2_STATUS fmi2Status\n#define VK_FMI3_STATUS fmi3Status\n"
        '#include "vk_fmi.h"\n'
        '_Static_assert(sizeof(fmi2Status) == sizeof(int) && sizeof(fmi3Status) == sizeof(int), "status");\n'
        '_Static_assert(fmi2Error == 3 && fmi3Error == 3, "status values");\n'
        "fmi2SetRealTYPE *a1; fmi2GetRealTYPE *a2; fmi2DoStepTYPE *a3;\n"
        "fmi3SetFloat64TYPE *a4; fmi3GetFloat64TYPE *a5; fmi3DoStepTYPE *a6;\n"
        "vk_fmi2_set_real *b1; vk_fmi2_get_real *b2; vk_fmi2_do_step *b3;\n"
        "vk_fmi3_set_float64 *b4; vk_fmi3_get_float64 *b5; vk_fmi3_do_step *b6;\n"
        "void vk_compat(void) { b1 = a1; b2 = a2; b3 = a3; b4 = a4; b5 = a5; b6 = a6; }\n"
    )
    done = subprocess.run(
        [*build.find_compiler(), "-std=c11", "-Wall", "-Wextra", "-Werror", "-c", str(src),
         f"-I{fmpy_headers()}", f"-I{build.HERE}", "-o", str(tmp_path / "compat.o")],
        capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    # and the check bites: a wrong declaration is an error
    src.write_text(src.read_text().replace("b6 = a6;", "b6 = a3;"))
    done = subprocess.run(
        [*build.find_compiler(), "-std=c11", "-Werror", "-c", str(src), f"-I{fmpy_headers()}",
         f"-I{build.HERE}", "-o", str(tmp_path / "compat.o")], capture_output=True, text=True, check=False)
    assert done.returncode != 0 and "incompatible" in done.stderr


def test_blas_comes_from_scipy_capsules_and_is_in_the_provenance(tmp_path, build_dir) -> None:
    blas = kernel._scipy_blas()
    assert blas.source.startswith("scipy.linalg.cython_blas/cython_lapack capsules (")
    assert blas.ddot is not None and blas.dgesv is not None  # the routines numpy uses, here
    wired, grid = system(tmp_path, CROSS, 2, CROSS_PROFILE)  # a node sum and a loop
    native = simulate_wired(wired, CROSS_PROFILE, grid, engine="native")
    assert native.engine == {"name": "native", "kernel": kernel.load_kernel().origin,
                             "blas": blas.source}


def test_a_system_without_node_sums_or_loops_uses_no_blas(tmp_path, build_dir) -> None:
    """The feed-forward chain calls no BLAS routine: its provenance says so, and it is
    bit-identical to the Python engine all the same."""
    wired, grid = system(tmp_path, CHAIN, 2, POWER)
    assert not kernel._uses_blas(wired)
    python, native = both(wired, grid, POWER)
    assert_identical(python, native)
    assert native.engine == {"name": "native", "kernel": kernel.load_kernel().origin,
                             "blas": "none (no node sums or algebraic loops)"}
    (tmp_path / "cross").mkdir()
    crossed, _ = system(tmp_path / "cross", CROSS, 2, CROSS_PROFILE)
    assert kernel._uses_blas(crossed)


# -- profile splines evaluated by the kernel (vk_bspline) ------------------------------------

REPO = Path(__file__).resolve().parent.parent


def _bindings(profile: Any) -> list[Any]:
    from vib.graph import ProfileBinding

    out = []
    for name, curve in profile._curves.items():
        for d in range(curve.degree + 2 if curve.spline is not None else 1):
            out.append(ProfileBinding(len(out), name, d, 1.5, -0.25))
    # one channel bound twice (the duplicate column is a copy) with another scaling
    out.append(ProfileBinding(len(out), out[0].channel, out[0].derivative, -2.0, 3.0))
    return out


@pytest.mark.parametrize("name", ["short_haul", "seed_example"])
def test_kernel_splines_are_scipys_bits(name: str) -> None:
    """The kernel's inputs (splines and held samples in C) equal vib.stepping.profile_inputs (scipy) bit for bit:
    the quintic and cubic interpolating splines of the short-haul profile and the GCV smoothing
    splines of the seed example, every derivative up to the degree (and one beyond: zeros),
    hold and linear channels, on the grid, on the samples and at random times."""
    from vib.profile import load_profile
    from vib.stepping import profile_inputs

    k = kernel.load_kernel()
    assert k.bspline is not None
    prof = load_profile(REPO / "profiles" / f"{name}.yaml")
    bindings = _bindings(prof)
    splines = kernel._native_splines(k, prof, bindings)
    assert splines is not None
    native = {c for c, cu in prof._curves.items() if cu.spline is not None or cu.treatment == "hold"}
    assert native == set(splines.channels)
    a = np.array([b.a for b in bindings])
    b = np.array([b.b for b in bindings])
    rng = np.random.default_rng(3)
    samples = prof.sample_times
    cases = [
        prof.start + np.arange(20_000) * 0.01 * (prof.stop - prof.start) / 5700.0,
        samples[: 5000].copy(),
        np.sort(rng.uniform(prof.start, prof.stop, 5000)),
        np.array([prof.start, prof.stop]),
        rng.uniform(prof.start, prof.stop, 300),  # unsorted: the interval search goes both ways
    ]
    for times in cases:
        times = times[(times >= prof.start) & (times <= prof.stop)]
        want = profile_inputs(prof, bindings, times, a, b)
        got = kernel._native_inputs(k, prof, bindings, splines, times, a, b)
        assert got.tobytes() == want.tobytes()


def test_kernel_spline_reproduces_a_cubic_and_its_derivatives() -> None:
    """A not-a-knot cubic through samples of p(t) = t^3 - 2t is p itself: vk_bspline gives
    p, p' = 3t^2 - 2, p'' = 6t and p''' = 6 (to rounding, 1e-12 of the scale)."""
    from scipy.interpolate import make_interp_spline

    xs = np.linspace(-2.0, 3.0, 41)
    spl = make_interp_spline(xs, xs**3 - 2 * xs, k=3)
    k = kernel.load_kernel()
    t = np.ascontiguousarray(spl.t)
    c = np.ascontiguousarray(spl.c)
    x = np.linspace(-2.0, 3.0, 997)
    exact = [x**3 - 2 * x, 3 * x**2 - 2, 6 * x, np.full_like(x, 6.0)]
    for nu, want in enumerate(exact):
        got = np.empty_like(x)
        nus, cols = np.array([nu], dtype=np.int64), np.zeros(1, dtype=np.int64)
        k.bspline(t.ctypes.data, t.size, c.ctypes.data, 3, nus.ctypes.data, 1, x.ctypes.data,
                  x.size, -2.0, 3.0, got.ctypes.data, cols.ctypes.data, 1)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * 30)


def test_a_spline_evaluator_off_by_one_ulp_fails_the_self_check() -> None:
    """The self-check that decides whether the kernel evaluates splines is not vacuous."""
    import ctypes

    real = kernel.load_kernel().bspline
    assert kernel._self_check_bspline(real)

    def off(t, nt, c, kk, nus, n_nu, x, n, lo, hi, out, cols, stride):  # type: ignore[no-untyped-def]
        real(t, nt, c, kk, nus, n_nu, x, n, lo, hi, out, cols, stride)
        if kk == 5 and n_nu > 1:  # only when all derivatives are evaluated at once
            cell = ctypes.cast(out, ctypes.POINTER(ctypes.c_double))
            cell[7 * stride + 2] = float(np.nextafter(cell[7 * stride + 2], np.inf))

    assert not kernel._self_check_bspline(off)


# ---------------------------------------------------------------------------------------
# outputs read after a loop, in the loop body (vib.graph._fuse_post_loop_gets)


def unfused(wired: WiredSystem, profile: Any) -> WiredSystem:
    return wire(wired.architecture, load_components(wired.architecture), profile, fuse=False)


@FMI
@pytest.mark.parametrize("profile", [BUS_PROFILE, STEPS_PROFILE], ids=["smooth", "steps"])
def test_outputs_read_after_a_loop_in_its_body_are_bit_identical(tmp_path, build_dir, fmi: int, profile) -> None:
    # the generator's P_el, P_loss, P_shaft, tau_shaft and the loads' P_el depend on the
    # loop but the loop not on them: the fused schedule reads them in the body's exchanges
    # (at every iterate, the last at the solution), the unfused one in a get after the loop
    wired, grid = system(tmp_path, BUS, fmi, profile)
    plain = unfused(wired, profile)
    after = {wired.slot_names[s] for s in wired.loops[0].after}
    assert after == {"gen.P_el", "gen.P_loss", "gen.P_shaft", "gen.tau_shaft", "a.P_el", "b.P_el"}
    assert len(plain.loops[0].after) == 0
    python, native = both(wired, grid, profile)
    assert_identical(python, native)
    plain_python, plain_native = both(plain, grid, profile)
    assert_identical(plain_python, native)
    assert_identical(plain_native, native)
    # independently: P_el = V_bus I_load at the recorded (final) tear value, bit for bit
    # (Generator's model.c, the same two IEEE operations; an earlier iterate's would differ)
    current = native.signal("gen.I_load")
    np.testing.assert_array_equal(native.signal("gen.P_el"), (270.0 - 0.0243 * current) * current)
    assert native.loop_iterations.max() >= 1


NONFINITE_LOOP = BUS.replace(
    "  b: {fmu: ElectricLoad, fmi_version: FMI}",
    "  b: {fmu: ElectricLoad, fmi_version: FMI, parameters: {k_Z: 1.0}}",
).replace("unconnected: [omega]}", "unconnected: [omega], parameters: {V_ref: 540.0}}")


@FMI
def test_a_non_finite_residual_names_the_same_signals_with_fused_outputs(tmp_path, build_dir, fmi: int) -> None:
    # from t = 0.5 s b demands 1e308 W as an impedance load at V = 2 V_nom: P_el = 4e308 W
    # overflows to inf, and I_bus = P_el / V_bus, the bus and the residual with it. b.P_el
    # (read in the body for after the loop) is inf at that iterate; the residual's report
    # names the loop's signals, as the unfused schedule (b.P_el held the last point's value)
    prof = AnalyticProfile({"pa": (lambda t: 1e3 + 0 * t, None, None),
                            "pb": (lambda t: np.where(t < 0.5 - 1e-9, 1e3, 1e308), None, None)},
                           units={"pa": "W", "pb": "W"})
    wired, grid = system(tmp_path, NONFINITE_LOOP, fmi, prof)
    assert "b.P_el" in {wired.slot_names[s] for s in wired.loops[0].after}
    err = same_error(wired, grid, prof, NonFiniteValueError)
    plain = same_error(unfused(wired, prof), grid, prof, NonFiniteValueError)
    assert str(err) == str(plain)
    assert str(err) == "b at t=0.500000 s: non-finite value(s): b.I_bus = inf, bus = inf"


POINT_NONFINITE = BUS.replace("unconnected: [omega]}", "unconnected: [omega], parameters: {R_source: 0.0, k_loss: 1.0e10}}")


@FMI
def test_a_fused_output_non_finite_at_the_solution_is_reported_as_before(tmp_path, build_dir, fmi: int) -> None:
    # V_bus = 270 V whatever the current (R_source = 0): from t = 0.5 s the loads draw
    # 1e150 W each, the generator's P_el = 2e150 W is finite and P_loss = P_0 + k P_el^2
    # (k = 1e10 /W) overflows, P_shaft and tau_shaft with it: outputs read in the body, inf
    # at the solution (the loop converges: the current does not change V_bus)
    prof = AnalyticProfile({"pa": (lambda t: np.where(t < 0.5 - 1e-9, 1e3, 1e150), None, None),
                            "pb": (lambda t: np.where(t < 0.5 - 1e-9, 1e3, 1e150), None, None)},
                           units={"pa": "W", "pb": "W"})
    wired, grid = system(tmp_path, POINT_NONFINITE, fmi, prof)
    err = same_error(wired, grid, prof, NonFiniteValueError)
    plain = same_error(unfused(wired, prof), grid, prof, NonFiniteValueError)
    assert str(err) == str(plain)
    assert str(err) == ("gen at t=0.500000 s: non-finite value(s): gen.P_loss = inf, gen.P_shaft = inf, "
                        "gen.tau_shaft = inf")


def unpruned(wired: WiredSystem, profile: Any) -> WiredSystem:
    return wire(wired.architecture, load_components(wired.architecture), profile, prune=False)


PROBED_BUS = BUS + """\
record: {signals: probes}
probes:
  el: {signal: gen.P_el, domain: electric, window: 0.2}
"""


@FMI
@pytest.mark.parametrize("profile", [BUS_PROFILE, STEPS_PROFILE], ids=["smooth", "steps"])
def test_outputs_nothing_uses_are_not_read_and_the_rest_keeps_its_bits(tmp_path, build_dir, fmi: int, profile) -> None:
    # signals: probes records the probe gen.P_el and the bus; gen.P_loss, P_shaft,
    # tau_shaft and the loads' P_el feed nothing and are not recorded: not read at all
    wired, grid = system(tmp_path, PROBED_BUS, fmi, profile)
    plain = unpruned(wired, profile)

    def reads(w: WiredSystem) -> set[str]:
        return {w.slot_names[int(s)] for lp in w.loops for b in lp.body if isinstance(b, Exchange) for s in b.get_slots}

    assert reads(plain) - reads(wired) == {"gen.P_loss", "gen.P_shaft", "gen.tau_shaft", "a.P_el", "b.P_el"}
    python, native = both(wired, grid, profile)
    assert_identical(python, native)
    plain_python, plain_native = both(plain, grid, profile)
    assert_identical(plain_python, native)
    assert_identical(plain_native, native)
    assert native.columns == ("gen.P_el", "bus")
    assert native.loop_iterations.max() >= 1


@FMI
def test_a_non_finite_output_nothing_reads_is_not_seen_when_only_probes_are_recorded(tmp_path, build_dir, fmi: int) -> None:
    # gen.P_loss overflows from t = 0.5 s (see the test above with every signal recorded);
    # with signals: probes nothing uses it, so it is not read and the run completes, while
    # the schedule reading every output stops there, as vib did before (README: "With
    # `record: {signals: probes}` an output that feeds nothing ... is not read at all")
    prof = AnalyticProfile({"pa": (lambda t: np.where(t < 0.5 - 1e-9, 1e3, 1e150), None, None),
                            "pb": (lambda t: np.where(t < 0.5 - 1e-9, 1e3, 1e150), None, None)},
                           units={"pa": "W", "pb": "W"})
    text = POINT_NONFINITE + "record: {signals: probes}\nprobes:\n  el: {signal: gen.P_el, domain: electric, window: 0.2}\n"
    wired, grid = system(tmp_path, text, fmi, prof)
    python, native = both(wired, grid, prof)
    assert_identical(python, native)
    assert np.isfinite(native.values).all() and native.time[-1] == grid.stop
    err = same_error(unpruned(wired, prof), grid, prof, NonFiniteValueError)
    assert "gen.P_loss = inf" in str(err)
    # recorded: read, and the run stops as before
    listed = text.replace("{signals: probes}", "{signals: probes, variables: [gen.P_loss]}")
    wired, grid = system(tmp_path, listed, fmi, prof)
    assert "gen.P_loss = inf" in str(same_error(wired, grid, prof, NonFiniteValueError))


def test_node_targets_written_only_by_their_transfer_are_left_to_the_zero(tmp_path, build_dir) -> None:
    # bus -> gen.I_load is the loop's tear (the Newton iterate, not the transfer's value):
    # its residual needs the kernel; gen.V_bus -> a.V_bus / b.V_bus through a node would be
    # written by the node's transfer alone. The residuals stay the Python path's bits.
    from vib.kernel import exact_node_targets

    text = BUS.replace("nodes:\n", "nodes:\n  vbus: {domain: electric, inputs: [gen.V_bus]}\n").replace(
        "  - gen.V_bus -> a.V_bus\n  - gen.V_bus -> b.V_bus\n", "  - vbus -> a.V_bus\n  - vbus -> b.V_bus\n")
    wired, grid = system(tmp_path, text, 2, BUS_PROFILE)
    exact = {(wired.slot_names[n], wired.slot_names[d]) for n, d, _a, _b in exact_node_targets(wired)}
    assert exact == {("vbus", "a.V_bus"), ("vbus", "b.V_bus")}
    python, native = both(wired, grid, BUS_PROFILE)
    assert_identical(python, native)
    bus = list(native.node_names).index("bus")
    assert native.node_residuals[:, bus].max() > 0  # the tear's residual is really computed
    assert not native.node_residuals[:, list(native.node_names).index("vbus")].any()


def test_record_plan_leaves_out_constant_zero_columns_and_copies_identity_ones() -> None:
    # slots 1, 2 and 4 are written per point, 0, 3 and 5 keep their initial values
    slots = np.array([0, 1, 2, 3, 4, 5], dtype=np.int64)
    values = np.array([0.0, 7.0, 0.0, -0.0, 1.0, 3.0])
    si_a = np.array([2.0, 2.0, 1.0, 1.0, 1.0, 1.0])
    si_b = np.array([0.0, 0.0, 0.0, 0.0, -0.0, 0.0])
    rec = kernel.record_plan(slots, si_a, si_b, values, written={1, 2, 4})
    # column 0: 2 * 0 + 0 and column 3: 1 * -0.0 + 0.0 are +0.0 throughout: never written;
    # column 5 is constant but 3 m: written; identity conversions (a = 1, b = +0.0) first,
    # b = -0.0 is not one (1 * -0.0 + -0.0 is -0.0, which the record keeps)
    assert rec.columns.tolist() == [2, 5, 1, 4]
    assert rec.n_plain == 2
    assert rec.slots.tolist() == [2, 5, 1, 4]
    assert rec.a.tolist() == [1.0, 1.0, 2.0, 1.0]
    assert np.signbit(rec.b).tolist() == [False, False, False, True]


def walk_written(wired: WiredSystem) -> set[int]:
    """Every slot the schedule writes, from the graph's operations (not the kernel's tables)."""
    from vib.graph import Loop, NodeSum, Transfer

    out = {b.slot for b in wired.profile_bindings}

    def walk(ops: Any) -> None:
        for op in ops:
            if isinstance(op, Exchange):
                out.update(int(s) for s in op.get_slots)
            elif isinstance(op, Transfer):
                out.update(int(s) for s in op.dst)
            elif isinstance(op, NodeSum):
                out.add(int(op.dst))
            elif isinstance(op, Loop):
                out.update(int(s) for s in op.tear)
                walk(op.body)
                walk([op.update])

    walk(wired.schedule)
    walk(wired.late)
    return out


@pytest.mark.parametrize("text", [CHAIN, BUS], ids=["chain", "bus"])
def test_written_slots_are_every_slot_the_schedule_writes(tmp_path, build_dir, text: str) -> None:
    wired, _grid = system(tmp_path, text, 2, POWER if text is CHAIN else BUS_PROFILE)
    plan = kernel._Plan(wired, list(wired.components))  # component plans: their .info
    written = kernel.written_slots(plan, [b.slot for b in wired.profile_bindings])
    assert written == walk_written(wired)
    # the others are the inputs nobody drives (start values) and nothing else
    assert set(range(len(wired.slot_names))) - written


@pytest.mark.parametrize("start", [0.0, -0.0, 230.0])
def test_a_recorded_constant_signal_keeps_its_bits(tmp_path, build_dir, start: float) -> None:
    # l1.V_bus is unconnected: nothing writes it, it is recorded as its start value (here
    # replaced): +0.0 and -0.0 give a column the kernel never writes (SI: 1 * v + 0.0 = +0.0
    # in both engines), 230 V one it writes at every point
    from dataclasses import replace

    wired, grid = system(tmp_path, CHAIN, 2, POWER)
    slot = wired.slot("l1.V_bus")
    initial = list(wired.initial_values)
    initial[slot] = start
    wired = replace(wired, initial_values=tuple(initial))
    python, native = both(wired, grid, POWER)
    assert_identical(python, native)
    column = native.signal("l1.V_bus")
    assert column.tobytes() == np.full(len(native.time), start + 0.0).tobytes()
