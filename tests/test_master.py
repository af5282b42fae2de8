"""Master on pure-Python fakes: consistent communication points, loops, nodes, units, errors."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from fakes import FakeFactory, FakeSpec
from vib.errors import AlgebraicLoopError, FMUCallError, NonFiniteValueError, WiringError
from vib.graph import Loop, wire
from vib.manifest import load_architecture
from vib.engine import make_grid, simulate_wired
from vib.units import Unit, parse_unit


@dataclass
class Channel:
    name: str
    si_unit: Unit
    continuity: int = 2
    treatment: str = "interpolate"
    unit: str = ""


@dataclass
class FakeProfile:
    """Analytic channels: name -> (f, f', f'') in SI."""

    funcs: dict[str, tuple]
    units: dict[str, str] = field(default_factory=dict)
    start: float = 0.0
    stop: float = 10.0
    path: Path = Path("fake-profile")

    @property
    def channels(self) -> dict[str, Channel]:
        return {n: Channel(n, parse_unit(self.units.get(n, "1"))) for n in self.funcs}

    def evaluate(self, channel: str, times, derivative: int = 0):
        return np.asarray(self.funcs[channel][derivative](np.asarray(times, dtype=float)), dtype=float)


def arch_file(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "arch.yaml"
    p.write_text(text)
    return p


def run(tmp_path, text, specs, profile=None, **grid):
    arch = load_architecture(arch_file(tmp_path, text))
    factory = FakeFactory(specs)
    wired = wire(arch, factory.infos(), profile)
    g = make_grid(wired, profile, **grid)
    return simulate_wired(wired, profile, g, factory=factory), factory, wired


GAIN = FakeSpec(inputs={"u": ("", 0.0)}, outputs={"y": ("", ["u"])}, parameters={"k": ("", 1.0)},
                fn=lambda i, p, s, t: {"y": p["k"] * i["u"]})


def test_step_propagates_through_a_chain_within_the_same_point(tmp_path) -> None:
    # a -> b -> c, each y = k*u, with direct feedthrough; the profile steps from 0 to 1 at
    # t = 0.5. A consistent master shows c.y = ka*kb*kc*u(t_k) at the same t_k: no
    # one-step delay per link (a Jacobi master would show the step at t_k + 2h).
    text = """\
name: chain
grid: {start: 0, stop: 1, step: 0.1}
components:
  c: {fmu: x, parameters: {k: 5.0}}
  b: {fmu: x, parameters: {k: 3.0}}
  a: {fmu: x, parameters: {k: 2.0}}
connections:
  - b.y -> c.u
  - a.y -> b.u
inputs:
  - {channel: s, to: a.u}
"""
    prof = FakeProfile({"s": (lambda t: (t >= 0.5 - 1e-12).astype(float), None, None)})
    res, factory, wired = run(tmp_path, text, {"a": GAIN, "b": GAIN, "c": GAIN}, prof)
    u = (res.time >= 0.5 - 1e-12).astype(float)
    np.testing.assert_array_equal(res.signal("c.y"), 30.0 * u)
    # evaluation order at every point is a, b, c although the manifest lists c first
    gets = [e[1] for e in factory.log if e[0] == "get"]
    assert gets[:3] == ["a", "b", "c"]
    assert wired.loops == ()


def test_time_grid_from_integers(tmp_path) -> None:
    text = "name: t\ngrid: {start: 0.1, stop: 100.1, step: 0.1}\ncomponents:\n  a: {fmu: x, unconnected: allow}\n"
    res, factory, _ = run(tmp_path, text, {"a": GAIN})
    # t_k = t0 + k*h exactly as computed from k (no accumulated t += h drift)
    np.testing.assert_array_equal(res.time, 0.1 + np.arange(1001) * 0.1)
    steps = [e[2] for e in factory.log if e[0] == "step"]
    assert len(steps) == 1000
    assert steps[-1] == 0.1 + 999 * 0.1


GEN = FakeSpec(
    inputs={"I": ("A", 0.0)},
    outputs={"V": ("V", ["I"]), "P": ("W", ["I"])},
    parameters={"V0": ("V", 270.0), "R": ("Ohm", 0.1)},
    fn=lambda i, p, s, t: {"V": p["V0"] - p["R"] * i["I"], "P": (p["V0"] - p["R"] * i["I"]) * i["I"]},
)
LOAD = FakeSpec(
    inputs={"V": ("V", 270.0), "P_demand": ("W", 0.0)},
    outputs={"I": ("A", None)},  # no dependency list: depends on every input
    fn=lambda i, p, s, t: {"I": i["P_demand"] / i["V"]},
)

LOOP = """\
name: loop
grid: {start: 0, stop: 2, step: 0.5}
solver: {tolerance: 1.0e-12, abs_tolerance: 0}
components:
  gen: {fmu: g}
  l1: {fmu: l}
  l2: {fmu: l}
nodes:
  bus: {domain: electric, inputs: [l1.I, {from: l2.I, gain: 1.0}]}
connections:
  - bus -> gen.I
  - gen.V -> l1.V
  - gen.V -> l2.V
inputs:
  - {channel: p1, to: l1.P_demand}
  - {channel: p2, to: l2.P_demand}
"""


def test_generator_droop_loop_matches_closed_form(tmp_path) -> None:
    # V = V0 - R*I and I = (P1 + P2)/V  =>  V^2 - V0*V + R*P = 0, the stable root
    # V = (V0 + sqrt(V0^2 - 4 R P)) / 2  with P = P1 + P2.
    prof = FakeProfile({"p1": (lambda t: 50e3 + 10e3 * t, None, None), "p2": (lambda t: 20e3 + 0 * t, None, None)},
                       units={"p1": "W", "p2": "W"})
    res, _f, wired = run(tmp_path, LOOP, {"gen": GEN, "l1": LOAD, "l2": LOAD}, prof)
    assert len(wired.loops) == 1
    loop = wired.loops[0]
    assert isinstance(loop, Loop)
    # one tear variable suffices: the bus current into the generator
    assert [wired.slot_names[t] for t in loop.tear] == ["gen.I"]
    P = 70e3 + 10e3 * res.time
    V = (270.0 + np.sqrt(270.0**2 - 4 * 0.1 * P)) / 2
    np.testing.assert_allclose(res.signal("gen.V"), V, rtol=1e-12)
    # power balance: generator output = sum of the loads' powers V*I (to the loop tolerance)
    np.testing.assert_allclose(res.signal("gen.P"), res.signal("gen.V") * (res.signal("l1.I") + res.signal("l2.I")), rtol=1e-11)
    assert res.loop_iterations.max() <= 6
    assert res.loop_residuals.max() <= 1e-12 * 300
    assert res.node_residuals.max() <= 1e-12 * 300


def test_loop_solved_by_scipy_methods(tmp_path) -> None:
    prof = FakeProfile({"p1": (lambda t: 50e3 + 0 * t, None, None), "p2": (lambda t: 20e3 + 0 * t, None, None)},
                       units={"p1": "W", "p2": "W"})
    text = LOOP.replace("abs_tolerance: 0}", "abs_tolerance: 0, method: hybr}")
    res, _f, _w = run(tmp_path, text, {"gen": GEN, "l1": LOAD, "l2": LOAD}, prof)
    V = (270.0 + math.sqrt(270.0**2 - 4 * 0.1 * 70e3)) / 2
    np.testing.assert_allclose(res.signal("gen.V"), V, rtol=1e-12)


def test_non_converging_loop_names_loop_time_and_residual(tmp_path) -> None:
    # x = x^2 + 1 has no real solution: the loop must fail loudly, never be skipped
    sq = FakeSpec(inputs={"u": ("", 0.0)}, outputs={"y": ("", ["u"])}, fn=lambda i, p, s, t: {"y": i["u"] ** 2 + 1.0})
    text = """\
name: bad
grid: {start: 0, stop: 1, step: 0.5}
solver: {max_iterations: 20}
components:
  a: {fmu: s}
  b: {fmu: x}
connections:
  - a.y -> b.u
  - b.y -> a.u
"""
    with pytest.raises(AlgebraicLoopError, match=r"algebraic loop \[loop1: a <-> b\] at t=0.000000 s did not converge: residual .* after \d+ iterations") as info:
        run(tmp_path, text, {"a": sq, "b": GAIN})
    assert info.value.residual > 0.1


def test_unit_conversion_on_connections(tmp_path) -> None:
    src = FakeSpec(outputs={"P": ("kW", []), "n": ("rpm", [])}, fn=lambda i, p, s, t: {"P": 2.5, "n": 6000.0})
    dst = FakeSpec(inputs={"P": ("W", 0.0), "w": ("rad/s", 0.0)}, outputs={"y": ("", None)},
                   fn=lambda i, p, s, t: {"y": 0.0})
    text = """\
name: units
grid: {start: 0, stop: 1, step: 1}
components:
  s: {fmu: s}
  d: {fmu: d}
connections:
  - s.P -> d.P
  - {from: s.n, to: d.w, gain: 2.0, offset: 1.0}
"""
    res, _f, _w = run(tmp_path, text, {"s": src, "d": dst})
    assert res.signal("d.P")[0] == pytest.approx(2500.0, rel=1e-15)
    # target = gain*convert(source) + offset: 2 * 6000 rpm * 2pi/60 + 1
    assert res.signal("d.w")[0] == pytest.approx(2 * 6000 * 2 * math.pi / 60 + 1.0, rel=1e-15)


def test_incompatible_units_are_an_error_unless_suppressed(tmp_path) -> None:
    src = FakeSpec(outputs={"P": ("W", [])}, fn=lambda i, p, s, t: {"P": 3.0})
    dst = FakeSpec(inputs={"v": ("V", 0.0)}, outputs={"y": ("", None)}, fn=lambda i, p, s, t: {"y": i["v"]})
    text = "name: u\ngrid: {start: 0, stop: 1, step: 1}\ncomponents:\n  s: {fmu: s}\n  d: {fmu: d}\nconnections:\n  - s.P -> d.v\n"
    with pytest.raises(WiringError, match=r"arch.yaml:7: connections\[0\]: cannot connect s.P -> d.v: incompatible units: source 'W' \[kg.m2.s-3\], target 'V' \[kg.m2.s-3.A-1\]; set 'suppress_unit_conversion: true'"):
        run(tmp_path, text, {"s": src, "d": dst})
    text2 = text.replace("  - s.P -> d.v\n", "  - {from: s.P, to: d.v, suppress_unit_conversion: true}\n")
    res, _f, _w = run(tmp_path, text2, {"s": src, "d": dst})
    assert res.signal("d.y")[0] == 3.0


def test_profile_derivatives_feed_derivative_inputs(tmp_path) -> None:
    act = FakeSpec(inputs={"phi": ("rad", 0.0), "w": ("rad/s", 0.0), "a": ("rad/s2", 0.0)},
                   outputs={"y": ("", None)}, fn=lambda i, p, s, t: {"y": i["phi"] + 10 * i["w"] + 100 * i["a"]})
    text = """\
name: d
grid: {start: 0, stop: 1, step: 0.25}
components:
  act: {fmu: a}
inputs:
  - {channel: ang, to: act.phi, derivatives: [act.w, act.a]}
"""
    # the channel is in degrees in the profile's SI form (rad): phi = sin t
    prof = FakeProfile({"ang": (np.sin, np.cos, lambda t: -np.sin(t))}, units={"ang": "rad"})
    res, _f, _w = run(tmp_path, text, {"act": act}, prof)
    t = res.time
    np.testing.assert_allclose(res.signal("act.y"), np.sin(t) + 10 * np.cos(t) - 100 * np.sin(t), rtol=1e-14)


def test_derivative_of_a_held_channel_is_refused(tmp_path) -> None:
    act = FakeSpec(inputs={"phi": ("rad", 0.0), "w": ("rad/s", 0.0)}, outputs={"y": ("", None)}, fn=lambda i, p, s, t: {"y": 0})
    text = "name: d\ngrid: {start: 0, stop: 1, step: 0.5}\ncomponents:\n  act: {fmu: a}\ninputs:\n  - {channel: ang, to: act.phi, derivatives: [act.w]}\n"

    class Held(FakeProfile):
        @property
        def channels(self):
            return {"ang": Channel("ang", parse_unit("rad"), continuity=-1, treatment="hold")}

    with pytest.raises(WiringError, match=r"arch.yaml:6: inputs\[0\]: act.w needs derivative 1 of channel 'ang', but its treatment 'hold' is only C0 \(discontinuous\)"):
        run(tmp_path, text, {"act": act}, Held({"ang": (np.sin, np.cos, np.sin)}))


def test_non_feedthrough_input_is_set_before_do_step(tmp_path) -> None:
    # integrator: x' = u, output x has no direct feedthrough (dependencies = []); its input
    # comes from a downstream component, so it is set after the integrator's outputs were
    # read ('late' set) but before doStep: x(t_k) = sum_{j<k} u(t_j)*h with u = b.y = 2*x + 1
    integ = FakeSpec(inputs={"u": ("", 0.0)}, outputs={"x": ("", [])},
                     fn=lambda i, p, s, t: {"x": s.get("x", 0.0)},
                     step=lambda s, i, p, t, h: s.__setitem__("x", s.get("x", 0.0) + i["u"] * h))
    lin = FakeSpec(inputs={"u": ("", 0.0)}, outputs={"y": ("", ["u"])}, fn=lambda i, p, s, t: {"y": 2 * i["u"] + 1})
    text = "name: i\ngrid: {start: 0, stop: 1, step: 0.1}\ncomponents:\n  i: {fmu: i}\n  b: {fmu: b}\nconnections:\n  - i.x -> b.u\n  - b.y -> i.u\n"
    res, _f, wired = run(tmp_path, text, {"i": integ, "b": lin})
    assert wired.loops == ()  # no algebraic loop: the integrator breaks it
    x = [0.0]
    for _ in range(10):
        x.append(x[-1] + (2 * x[-1] + 1) * 0.1)
    np.testing.assert_allclose(res.signal("i.x"), x, rtol=1e-14)


def test_fmu_failure_mid_run_names_instance_and_time(tmp_path) -> None:
    bad = FakeSpec(inputs={"u": ("", 0.0)}, outputs={"y": ("", ["u"])}, fn=lambda i, p, s, t: {"y": i["u"]}, fail_at=0.3)
    text = "name: f\ngrid: {start: 0, stop: 1, step: 0.1}\ncomponents:\n  a: {fmu: x, unconnected: allow}\n"
    with pytest.raises(FMUCallError, match=r'a \(a.fake\) at t=0.300000 s: fmi2GetReal returned Error; FMU log: "fake failure"'):
        run(tmp_path, text, {"a": bad})


def test_nan_output_is_reported_with_instance_variable_and_time(tmp_path) -> None:
    nan = FakeSpec(outputs={"y": ("", [])}, fn=lambda i, p, s, t: {"y": math.nan if t >= 0.5 else 1.0})
    text = "name: n\ngrid: {start: 0, stop: 1, step: 0.25}\ncomponents:\n  a: {fmu: x}\n"
    with pytest.raises(NonFiniteValueError, match=r"a at t=0.500000 s: non-finite value\(s\): a.y = nan"):
        run(tmp_path, text, {"a": nan})


def test_components_are_closed_after_an_error(tmp_path) -> None:
    nan = FakeSpec(outputs={"y": ("", [])}, fn=lambda i, p, s, t: {"y": math.nan})
    text = "name: n\ngrid: {start: 0, stop: 1, step: 0.25}\ncomponents:\n  a: {fmu: x}\n  b: {fmu: x, unconnected: allow}\n"
    arch = load_architecture(arch_file(tmp_path, text))
    factory = FakeFactory({"a": nan, "b": GAIN})
    wired = wire(arch, factory.infos(), None)
    with pytest.raises(NonFiniteValueError):
        simulate_wired(wired, None, make_grid(wired, None), factory=factory)
    assert all(c.closed for c in factory.instances.values())


def test_failing_step_is_a_vib_error(tmp_path) -> None:
    def boom(s, i, p, t, h):
        if t >= 0.2:
            msg = "diverged"
            raise RuntimeError(msg)

    spec = FakeSpec(outputs={"y": ("", [])}, fn=lambda i, p, s, t: {"y": 0.0}, step=boom)
    text = "name: n\ngrid: {start: 0, stop: 1, step: 0.1}\ncomponents:\n  a: {fmu: x}\n"
    with pytest.raises(FMUCallError, match=r"a at t=0.200000 s: doStep returned Error; diverged"):
        run(tmp_path, text, {"a": spec})


def test_tracker_names_the_component_being_called_and_the_time(tmp_path) -> None:
    # an isolated child reports a crash "near t=..." in "instance" from these two fields
    seen: list[tuple[int, float]] = []

    class Tracker:
        def __init__(self) -> None:
            self.time = math.nan
            self._instance = -1

        @property
        def instance(self) -> int:
            return self._instance

        @instance.setter
        def instance(self, value: int) -> None:
            self._instance = value
            seen.append((value, self.time))

    text = "name: t\ngrid: {start: 0, stop: 1, step: 0.5}\ncomponents:\n  a: {fmu: x, unconnected: allow}\n  b: {fmu: x}\nconnections:\n  - a.y -> b.u\n"
    arch = load_architecture(arch_file(tmp_path, text))
    factory = FakeFactory({"a": GAIN, "b": GAIN})
    wired = wire(arch, factory.infos(), None)
    tracker = Tracker()
    simulate_wired(wired, None, make_grid(wired, None), factory=factory, tracker=tracker)
    names = [wired.components[i].name for i, _t in seen]
    assert set(names) == {"a", "b"}
    assert tracker.time == 1.0
    assert (0, 0.5) in seen and (1, 0.5) in seen


def test_record_only_probes_and_fuel(tmp_path) -> None:
    text = """\
name: rec
grid: {start: 0, stop: 1, step: 0.5}
record: {signals: probes, variables: [b.u]}
components:
  a: {fmu: x, unconnected: allow}
  b: {fmu: x}
connections:
  - a.y -> b.u
probes:
  p: {signal: b.y, domain: electric, window: 0.5}
fuel: [a.y]
"""
    res, _f, wired = run(tmp_path, text, {"a": GAIN, "b": GAIN})
    assert res.columns == ("a.y", "b.u", "b.y")
    assert len(wired.slot_names) == 4  # a.u is exchanged but not recorded


def test_nan_inside_a_loop_is_a_non_finite_value_not_a_convergence_failure(tmp_path) -> None:
    sick = FakeSpec(
        inputs={"V": ("V", 270.0), "P_demand": ("W", 0.0)},
        outputs={"I": ("A", None)},
        fn=lambda i, p, s, t: {"I": math.nan if t >= 0.5 else i["P_demand"] / i["V"]},
    )
    text = LOOP.replace("stop: 2", "stop: 1")
    prof = FakeProfile({"p1": (lambda t: 5e3 + 0 * t, None, None), "p2": (lambda t: 1e3 + 0 * t, None, None)},
                       units={"p1": "W", "p2": "W"})
    with pytest.raises(NonFiniteValueError, match=r"at t=0.500000 s: non-finite value\(s\): .*l2.I = nan"):
        run(tmp_path, text, {"gen": GEN, "l1": LOAD, "l2": sick}, prof)


def test_profile_inputs_evaluate_each_channel_once() -> None:
    from vib.graph import ProfileBinding
    from vib.engine import profile_inputs

    calls: list[tuple[str, int]] = []

    class Counting(FakeProfile):
        def evaluate(self, channel, times, derivative=0):
            calls.append((channel, derivative))
            return super().evaluate(channel, times, derivative)

    prof = Counting({"m": (np.sin, np.cos, None)})
    bindings = [ProfileBinding(0, "m", 0, 1.0, 0.0), ProfileBinding(1, "m", 0, 2.0, 1.0), ProfileBinding(2, "m", 1, 1.0, 0.0)]
    t = np.linspace(0.0, 1.0, 5)
    out = profile_inputs(prof, bindings, t, np.array([1.0, 2.0, 1.0]), np.array([0.0, 1.0, 0.0]))
    # a channel bound to two inputs is evaluated once and scaled per binding
    assert calls == [("m", 0), ("m", 1)]
    np.testing.assert_array_equal(out[:, 1], 2.0 * np.sin(t) + 1.0)
    np.testing.assert_array_equal(out[:, 2], np.cos(t))


def run_both_schedules(tmp_path, text, specs, profile):
    """The fused schedule (the default) and the one with a get of its own after each loop."""
    arch = load_architecture(arch_file(tmp_path, text))
    out = []
    for fuse in (True, False):
        factory = FakeFactory(specs)
        wired = wire(arch, factory.infos(), profile, fuse=fuse)
        out.append((simulate_wired(wired, profile, make_grid(wired, profile), factory=factory), factory, wired))
    return out


def test_outputs_read_after_a_loop_in_its_body_are_the_values_at_the_solution(tmp_path) -> None:
    # gen.P depends on the tear gen.I, nothing in the loop on gen.P: read in the body's
    # exchange of gen, its value after the loop is the one of the last evaluation, at the
    # solution: exactly what a get after the loop reads, with one call less per point
    prof = FakeProfile({"p1": (lambda t: 50e3 + 10e3 * t, None, None), "p2": (lambda t: 20e3 + 0 * t, None, None)},
                       units={"p1": "W", "p2": "W"})
    (res, f_fused, fused), (plain, f_plain, unfused) = run_both_schedules(
        tmp_path, LOOP, {"gen": GEN, "l1": LOAD, "l2": LOAD}, prof)
    assert [fused.slot_names[s] for s in fused.loops[0].after] == ["gen.P"]
    assert len(unfused.loops[0].after) == 0
    assert res.columns == plain.columns
    np.testing.assert_array_equal(res.values, plain.values)
    np.testing.assert_array_equal(res.loop_iterations, plain.loop_iterations)
    np.testing.assert_array_equal(res.loop_residuals, plain.loop_residuals)
    np.testing.assert_array_equal(res.node_residuals, plain.node_residuals)
    # independently: P = (V0 - R I) I at the recorded (final) tear value I, the same IEEE
    # operations as the fake's, so the same bits (an earlier iterate's I would differ)
    current = res.signal("gen.I")
    np.testing.assert_array_equal(res.signal("gen.P"), (270.0 - 0.1 * current) * current)
    assert res.loop_iterations.max() >= 1
    gen_gets = [[e for e in f.log if e[0] == "get" and e[1] == "gen"] for f in (f_fused, f_plain)]
    points = len(res.time) + 1  # and the point in initialization mode
    assert len(gen_gets[1]) - len(gen_gets[0]) == points  # the separate get of every point is gone
    assert all(e[2] == ("V", "P") for e in gen_gets[0])


def test_a_fused_output_non_finite_at_an_intermediate_iterate_only_is_no_error(tmp_path) -> None:
    # gen.Q is inf at I = 0 exactly: the start guess of the tear gen.I at t = 0, never the
    # solution. Read in the body, the first evaluation sees inf; the solution's value is
    # finite, the run is the one of the unfused schedule
    gen = FakeSpec(inputs=GEN.inputs, outputs={**GEN.outputs, "Q": ("W", ["I"])}, parameters=GEN.parameters,
                   fn=lambda i, p, s, t: {**GEN.fn(i, p, s, t), "Q": math.inf if i["I"] == 0.0 else i["I"]})
    prof = FakeProfile({"p1": (lambda t: 50e3 + 0 * t, None, None), "p2": (lambda t: 20e3 + 0 * t, None, None)},
                       units={"p1": "W", "p2": "W"})
    (res, factory, fused), (plain, _f, _w) = run_both_schedules(tmp_path, LOOP, {"gen": gen, "l1": LOAD, "l2": LOAD}, prof)
    assert sorted(fused.slot_names[s] for s in fused.loops[0].after) == ["gen.P", "gen.Q"]
    seen = [e[3][e[2].index("Q")] for e in factory.log if e[0] == "get" and e[1] == "gen"]
    assert math.isinf(seen[0])
    assert np.isfinite(res.signal("gen.Q")).all()
    np.testing.assert_array_equal(res.values, plain.values)


def test_a_non_finite_residual_names_the_same_signals_with_fused_outputs(tmp_path) -> None:
    # from t = 0.5 s l2 draws an infinite current; its power P_el (not a loop variable,
    # read in the body) is infinite too at that iterate. The residual's report names the
    # loop's signals, as the unfused schedule, where P_el still held the last point's value
    sick = FakeSpec(
        inputs={"V": ("V", 270.0), "P_demand": ("W", 0.0)},
        outputs={"I": ("A", None), "P_el": ("W", ["V", "P_demand"])},
        fn=lambda i, p, s, t: {"I": math.inf if t >= 0.5 else i["P_demand"] / i["V"],
                               "P_el": math.inf if t >= 0.5 else i["P_demand"]},
    )
    prof = FakeProfile({"p1": (lambda t: 5e3 + 0 * t, None, None), "p2": (lambda t: 1e3 + 0 * t, None, None)},
                       units={"p1": "W", "p2": "W"})
    arch = load_architecture(arch_file(tmp_path, LOOP.replace("stop: 2", "stop: 1")))
    messages = []
    for fuse in (True, False):
        factory = FakeFactory({"gen": GEN, "l1": LOAD, "l2": sick})
        wired = wire(arch, factory.infos(), prof, fuse=fuse)
        assert ("l2.P_el" in [wired.slot_names[s] for s in wired.loops[0].after]) is fuse
        with pytest.raises(NonFiniteValueError) as info:
            simulate_wired(wired, prof, make_grid(wired, prof), factory=factory)
        messages.append(str(info.value))
    assert messages[0] == messages[1]
    assert "l2.I = inf" in messages[0]
    assert "P_el" not in messages[0]


def test_a_node_nothing_feeds_is_zero_without_an_operation(tmp_path) -> None:
    # the sum of no terms is +0.0, the slot's value from the start: no per-point NodeSum
    from vib.graph import NodeSum

    text = """\
name: spare
grid: {start: 0, stop: 1, step: 0.5}
components:
  b: {fmu: x}
nodes:
  spare: {domain: electric, inputs: []}
connections:
  - spare -> b.u
"""
    res, _f, wired = run(tmp_path, text, {"b": GAIN})
    assert not [op for op in wired.schedule if isinstance(op, NodeSum)]
    for name in ("spare", "b.u", "b.y"):
        column = res.signal(name)
        np.testing.assert_array_equal(column, 0.0)
        assert not np.signbit(column).any()


def test_a_node_of_one_input_is_a_transfer_with_the_sum_bits(tmp_path) -> None:
    # 0.0 + g * x (the sum of one product) is g * x + 0.0: the same bits, -0.0 included
    # (g * 0.0 = -0.0 for g < 0; plus +0.0 it is +0.0 either way)
    from vib.graph import NodeSum, Transfer

    text = """\
name: one
grid: {start: 0, stop: 1, step: 0.25}
components:
  b: {fmu: x}
nodes:
  single: {domain: electric, inputs: [{from: b.y, gain: -0.3}]}
inputs:
  - {channel: s, to: b.u}
"""
    prof = FakeProfile({"s": (lambda t: np.where(t < 0.5, 0.0, 1.0 / 3.0 + t), None, None)})
    res, _f, wired = run(tmp_path, text, {"b": GAIN}, prof)
    node = wired.slot("single")
    assert not [op for op in wired.schedule if isinstance(op, NodeSum)]
    assert [op for op in wired.schedule if isinstance(op, Transfer) and node in op.dst.tolist()]
    y = res.signal("b.y")
    expected = np.array([0.0 + (-0.3) * v for v in y])
    np.testing.assert_array_equal(res.signal("single"), expected)
    zeros = res.signal("single")[:2]
    np.testing.assert_array_equal(zeros, 0.0)
    assert not np.signbit(zeros).any()
