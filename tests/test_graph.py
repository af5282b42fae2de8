"""Wiring checks and the feedthrough schedule (fakes: no compiler needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fakes import FakeSpec, fake_info
from vib.errors import WiringError
from vib.graph import Exchange, Loop, NodeSum, Transfer, wire
from vib.manifest import load_architecture

GEN = FakeSpec(
    inputs={"I_load": ("A", 0.0), "omega": ("rad/s", 100.0)},
    outputs={"V_bus": ("V", ["I_load"]), "P_shaft": ("W", ["I_load"]), "tau": ("N.m", ["I_load", "omega"])},
    parameters={"R": ("Ohm", 0.1)},
)
ENGINE = FakeSpec(
    inputs={"P_shaft": ("W", 0.0), "omega_spool": ("rad/s", 1000.0)},
    outputs={"omega_out": ("rad/s", ["omega_spool"]), "mdot": ("kg/s", ["P_shaft"]), "m": ("kg", [])},
)
LOAD = FakeSpec(inputs={"V_bus": ("V", 270.0)}, outputs={"I_bus": ("A", None)})


def wired_from(tmp_path: Path, text: str, specs: dict[str, FakeSpec], **options: bool):
    p = tmp_path / "a.yaml"
    p.write_text(text)
    arch = load_architecture(p)
    return wire(arch, {n: fake_info(n, specs[arch.components[n].fmu]) for n in arch.components}, **options)


SPECS = {"gen": GEN, "engine": ENGINE, "load": LOAD}

CHAIN = """\
name: chain
grid: {start: 0, stop: 1, step: 0.1}
components:
  eng: {fmu: engine, unconnected: [omega_spool]}
  g: {fmu: gen}
  l1: {fmu: load}
  l2: {fmu: load}
nodes:
  bus: {domain: electric, inputs: [l1.I_bus, l2.I_bus]}
connections:
  - eng.omega_out -> g.omega
  - g.P_shaft -> eng.P_shaft
  - bus -> g.I_load
  - g.V_bus -> l1.V_bus
  - g.V_bus -> l2.V_bus
"""


def test_variable_level_feedthrough_avoids_a_spurious_engine_generator_loop(tmp_path) -> None:
    # at component level eng -> g (omega) and g -> eng (P_shaft) look like a loop, but
    # omega_out depends only on omega_spool: the only real loop is V_bus <-> load currents
    w = wired_from(tmp_path, CHAIN, SPECS)
    assert len(w.loops) == 1
    loop = w.loops[0]
    assert loop.name == "loop1: g <-> l1 <-> l2"
    assert set(loop.variables) == {"g.I_load", "g.V_bus", "l1.V_bus", "l2.V_bus", "l1.I_bus", "l2.I_bus", "bus"}
    assert [w.slot_names[t] for t in loop.tear] == ["g.I_load"]
    # schedule: engine speed first, generator speed, the loop, then engine fuel from P_shaft
    first = [op for op in w.schedule if isinstance(op, Exchange) and "omega_out" in op.get_vars]
    assert len(first) == 1
    assert w.components[first[0].component].name == "eng"
    assert "mdot" not in first[0].get_vars  # it needs P_shaft, known only after the loop
    eng_fuel = [i for i, op in enumerate(w.schedule) if isinstance(op, Exchange) and "mdot" in op.get_vars]
    assert len(eng_fuel) == 1
    op = w.schedule[eng_fuel[0]]
    assert isinstance(op, Exchange)
    assert op.set_vars == ("P_shaft",)
    assert eng_fuel[0] > w.schedule.index(loop)
    body = [type(op) for op in loop.body]
    assert NodeSum in body
    assert Transfer in body


BAD = """\
name: bad
grid: {start: 0, stop: 1, step: 0.1}
components:
  g: {fmu: gen, parameters: {R: abc, V_bus: 3, Rr: 1}}
  l1: {fmu: load}
  l2: {fmu: load}
  eng: {fmu: engine, unconnected: [omega_spol]}
connections:
  - g.V_bus -> l1.V_bus
  - l2.I_bus -> l1.V_bus
  - l1.V_bus -> g.I_load
  - g.V_bsu -> l2.V_bus
  - g.tau -> g.V_bus
"""


def test_every_wiring_problem_is_reported_with_its_line(tmp_path) -> None:
    with pytest.raises(WiringError) as info:
        wired_from(tmp_path, BAD, SPECS)
    text = str(info.value)
    expected = [
        "a.yaml:4: components.g.parameters.R: expected a real value for 'R' (Float64) (got 'abc')",
        "a.yaml:4: components.g.parameters.V_bus: 'V_bus' of g is not a parameter (causality 'output'); it cannot be set",
        "a.yaml:4: components.g.parameters.Rr: g (g.fake) has no parameter 'Rr' (did you mean 'R'?)",
        "a.yaml:10: connections[1]: l1.V_bus is driven more than once (fan-in only through a node)",
        "a.yaml:11: connections[2]: cannot use l1.V_bus as a source: its causality is 'input', expected 'output'",
        "a.yaml:12: connections[3]: g (g.fake) has no variable 'V_bsu' (did you mean 'V_bus'?)",
        "a.yaml:13: connections[4]: cannot drive g.V_bus by a connection from g.tau: its causality is 'output', expected 'input'",
        "a.yaml:4: components.g: inputs of g are neither connected nor bound to the profile: omega;",
        "a.yaml:7: components.eng.unconnected: 'omega_spol' is not an input of eng (did you mean 'omega_spool'?)",
        "a.yaml:7: components.eng: inputs of eng are neither connected nor bound to the profile: P_shaft, omega_spool",
    ]
    for e in expected:
        assert e in text, e
    assert text.startswith("wiring: ")


def test_variable_name_mapping_lets_a_vendor_fmu_replace_a_reference_one(tmp_path) -> None:
    vendor = FakeSpec(inputs={"Iload": ("A", 0.0), "w": ("rad/s", 0.0)},
                      outputs={"Vdc": ("V", ["Iload"]), "Pm": ("W", ["Iload"]), "T": ("N.m", None)},
                      parameters={"Rsrc": ("Ohm", 0.1)})
    text = CHAIN.replace("g: {fmu: gen}", "g: {fmu: vendor, map: {V_bus: Vdc, I_load: Iload, omega: w, P_shaft: Pm, tau: T, R: Rsrc}, parameters: {R: 0.2}}")
    w = wired_from(tmp_path, text, {**SPECS, "vendor": vendor})
    # recorded names keep the role's names; the exchange uses the vendor's
    assert "g.V_bus" in w.slot_names
    assert "g.Vdc" not in w.slot_names
    g = [p for p in w.components if p.name == "g"][0]
    assert g.parameters == {"Rsrc": 0.2}
    loop = w.loops[0]
    assert isinstance(loop, Loop)
    gvars = {v for op in loop.body if isinstance(op, Exchange) and w.components[op.component].name == "g" for v in op.get_vars}
    assert "Vdc" in gvars


def test_unconnected_allow_keeps_start_values(tmp_path) -> None:
    text = "name: u\ngrid: {start: 0, stop: 1, step: 0.5}\ncomponents:\n  g: {fmu: gen, unconnected: allow}\n"
    w = wired_from(tmp_path, text, SPECS)
    ex = [op for op in w.schedule if isinstance(op, Exchange)]
    assert len(ex) == 1
    assert ex[0].set_vars == ()  # inputs stay at their start values, never set


PUMP = FakeSpec(inputs={"Q_demand": ("m3/s", 0.0)}, outputs={"p_sys": ("Pa", ["Q_demand"])})
ACT = FakeSpec(inputs={"p_sys": ("Pa", 2e7)}, outputs={"Q": ("m3/s", ["p_sys"])})


def test_one_tear_whatever_the_declaration_order(tmp_path) -> None:
    # pressure <-> flows of three actuators through a circuit node: every cycle passes
    # through the pump's flow demand, so one tear variable is enough even when the
    # consumers are declared before the source
    text = """\
name: hyd
grid: {start: 0, stop: 1, step: 0.5}
components:
  a1: {fmu: act}
  a2: {fmu: act}
  a3: {fmu: act}
  pump: {fmu: pump}
nodes:
  circuit: {domain: hydraulic, inputs: [a1.Q, a2.Q, a3.Q]}
connections:
  - circuit -> pump.Q_demand
  - pump.p_sys -> a1.p_sys
  - pump.p_sys -> a2.p_sys
  - pump.p_sys -> a3.p_sys
"""
    w = wired_from(tmp_path, text, {"act": ACT, "pump": PUMP})
    assert len(w.loops) == 1
    assert [w.slot_names[t] for t in w.loops[0].tear] == ["pump.Q_demand"]


def fmi_calls(w) -> tuple[int, list[int]]:
    """Set/get calls per point outside the loops, and per evaluation of each loop body."""
    def calls(ex: Exchange) -> int:
        return int(len(ex.set_slots) > 0) + int(len(ex.get_slots) > 0)
    top = sum(calls(op) for op in (*w.schedule, *w.late) if isinstance(op, Exchange))
    return top, [sum(calls(b) for b in lp.body if isinstance(b, Exchange)) for lp in w.loops]


def test_outputs_read_only_after_a_loop_come_from_its_last_body_evaluation(tmp_path) -> None:
    # g.P_shaft depends on g.I_load (a tear of the loop) but no loop variable depends on it:
    # the unfused schedule reads it after the loop in a get of its own; the fused one in the
    # body's exchange of g, whose last evaluation is at the solution (every output read:
    # prune=False, so that g.tau, which nothing uses, is still read)
    plain = wired_from(tmp_path, CHAIN, SPECS, prune=False)
    p = tmp_path / "a.yaml"
    arch = load_architecture(p)
    unfused = wire(arch, {n: fake_info(n, SPECS[arch.components[n].fmu]) for n in arch.components},
                   fuse=False, prune=False)
    g = [c.name for c in plain.components].index("g")

    def g_exchanges(w):
        return [op for op in w.schedule if isinstance(op, Exchange) and op.component == g]

    assert [(op.set_vars, op.get_vars) for op in g_exchanges(unfused)] == [((), ("P_shaft",)), (("omega",), ("tau",))]
    assert unfused.schedule.index(g_exchanges(unfused)[0]) == unfused.schedule.index(unfused.loops[0]) + 1
    assert len(unfused.loops[0].after) == 0
    # fused: the get-only exchange is gone, the one with a set (omega, computed after the
    # loop) stays; the body's exchange of g reads V_bus and P_shaft in one call
    assert [(op.set_vars, op.get_vars) for op in g_exchanges(plain)] == [(("omega",), ("tau",))]
    body = [op for op in plain.loops[0].body if isinstance(op, Exchange) and op.component == g]
    assert [(op.set_vars, op.get_vars) for op in body] == [(("I_load",), ("V_bus", "P_shaft"))]
    assert [plain.slot_names[s] for s in plain.loops[0].after] == ["g.P_shaft"]
    assert fmi_calls(plain) == (fmi_calls(unfused)[0] - 1, fmi_calls(unfused)[1])
    # everything else is the same schedule
    assert [type(op) for op in plain.schedule] == [type(op) for op in unfused.schedule if not (
        isinstance(op, Exchange) and op.component == g and not len(op.set_slots))]


def _ex(comp: int, sets: list[int], gets: list[int]) -> Exchange:
    return Exchange(comp, np.array(sets, np.intp), tuple(f"u{s}" for s in sets),
                    np.array(gets, np.intp), tuple(f"y{s}" for s in gets))


def _tr(dst: int, src: int) -> Transfer:
    return Transfer(np.array([dst], np.intp), np.array([src], np.intp), np.array([1.0]), np.array([0.0]))


def _loop(body: list, tear: int = 0, update_src: int = 2) -> Loop:
    return Loop("loop", ("x",), np.array([tear], np.intp), tuple(body), _tr(tear, update_src))


def test_a_get_after_a_loop_is_fused_only_under_its_conditions() -> None:
    from vib.graph import _fuse_post_loop_gets

    # component 0 in the loop: tear slot 0 -> sets u0, reads y2 (the loop's) and, after the
    # loop, y3 and y4; component 1 outside the loop
    def body() -> list:
        return [_ex(0, [0], [2])]

    def fused(ops: list) -> list:
        out = _fuse_post_loop_gets(ops)
        lp = out[0]
        assert isinstance(lp, Loop)
        return [tuple(int(s) for s in lp.body[0].get_slots), tuple(int(s) for s in lp.after), len(out)]

    # fused: a get-only exchange of a body component, nothing in between touches its slots
    assert fused([_loop(body()), _ex(0, [], [3, 4]), _tr(10, 3)]) == [(2, 3, 4), (3, 4), 2]
    # fused past operations that do not touch its slots; transfers it separated rejoined
    assert fused([_loop(body()), _tr(10, 2), _ex(1, [11], [12]), _ex(0, [], [3])]) == [(2, 3), (3,), 3]
    rejoined = _fuse_post_loop_gets([_loop(body()), _tr(10, 2), _ex(0, [], [3]), _tr(11, 2)])
    assert len(rejoined) == 2
    assert isinstance(rejoined[1], Transfer)
    assert rejoined[1].dst.tolist() == [10, 11]
    # kept: it sets an input (computed after the loop, the component changes state)
    assert fused([_loop(body()), _ex(0, [5], [3])]) == [(2,), (), 2]
    # kept: another exchange of its component in between
    assert fused([_loop(body()), _ex(0, [5], [6]), _ex(0, [], [3])]) == [(2,), (), 3]
    # kept: something in between reads (saw the previous point's value) or writes a slot it reads
    assert fused([_loop(body()), _tr(10, 3), _ex(0, [], [3])]) == [(2,), (), 3]
    assert fused([_loop(body()), _tr(3, 10), _ex(0, [], [3])]) == [(2,), (), 3]
    # kept: the loop reads it (the body, the update) or writes it
    assert fused([_loop([*body(), _tr(7, 3)]), _ex(0, [], [3])]) == [(2,), (), 2]
    assert fused([_loop(body(), update_src=3), _ex(0, [], [3])]) == [(2,), (), 2]
    # kept: after the next loop, or its component not in the loop
    assert fused([_loop(body()), _loop([_ex(1, [20], [21])], tear=20, update_src=21), _ex(0, [], [3])]) == [(2,), (), 3]
    assert fused([_loop(body()), _ex(1, [], [3])]) == [(2,), (), 2]
    # with two exchanges of the component in the body: fused into the last one
    two = _fuse_post_loop_gets([_loop([_ex(0, [0], [2]), _tr(8, 2), _ex(0, [8], [9])]), _ex(0, [], [3])])
    assert [tuple(int(s) for s in b.get_slots) for b in two[0].body if isinstance(b, Exchange)] == [(2,), (9, 3)]


PROBED = CHAIN + """\
record: {signals: probes}
probes:
  shaft: {signal: g.P_shaft, domain: mechanical, window: 0.2}
"""


def _gets(w) -> set[str]:
    names = set()
    for op in (*w.schedule, *w.late):
        for ex in (op.body if isinstance(op, Loop) else (op,)):
            if isinstance(ex, Exchange):
                names |= {f"{w.components[ex.component].name}.{v}" for v in ex.get_vars}
    return names


def test_outputs_nothing_uses_are_not_read_when_only_probes_are_recorded(tmp_path) -> None:
    # g.tau and eng.mdot / eng.m feed nothing; with signals: probes they are not recorded
    # either, so no exchange reads them; eng.omega_out feeds g.omega, g.P_shaft the engine
    # and the probe, the loads' I_bus the bus, g.V_bus the loads: those stay
    everything = wired_from(tmp_path, PROBED, SPECS, prune=False)
    assert {"g.tau", "eng.mdot", "eng.m"} <= _gets(everything)
    pruned = wired_from(tmp_path, PROBED, SPECS)
    assert _gets(pruned) == _gets(everything) - {"g.tau", "eng.mdot", "eng.m"}
    assert _gets(pruned) == {"eng.omega_out", "g.P_shaft", "g.V_bus", "l1.I_bus", "l2.I_bus"}
    # an exchange left with sets only keeps them (g.omega is still set before doStep)
    g = [c.name for c in pruned.components].index("g")
    assert [(op.set_vars, op.get_vars) for op in pruned.schedule
            if isinstance(op, Exchange) and op.component == g] == [(("omega",), ())]
    # the engine's exchange that only read mdot and m is gone: it set nothing
    eng = [c.name for c in pruned.components].index("eng")
    assert [(op.set_vars, op.get_vars) for op in pruned.schedule
            if isinstance(op, Exchange) and op.component == eng] == [((), ("omega_out",)), (("P_shaft",), ())]
    assert fmi_calls(pruned)[0] < fmi_calls(everything)[0]
    # recorded or listed in record.variables: read again
    listed = wired_from(tmp_path, PROBED.replace("{signals: probes}", "{signals: probes, variables: [g.tau]}"), SPECS)
    assert _gets(listed) == _gets(pruned) | {"g.tau"}
    assert _gets(wired_from(tmp_path, CHAIN, SPECS)) == _gets(everything)  # signals: all (the default)
