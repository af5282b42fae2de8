"""A pure-Python Component for master and wiring tests without a C compiler.

A :class:`FakeSpec` declares the variables (with units and output dependencies, like an
FMU's ModelStructure) and an output function; :func:`fake_info` turns it into the same
:class:`~vib.fmu.ModelInfo` the FMU layer produces, and :class:`FakeFactory` creates
:class:`FakeComponent` instances for the master, logging every call for order tests.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vib.errors import FMUCallError
from vib.fmu import ModelInfo, VariableInfo
from vib.units import parse_unit

Values = dict[str, float]


@dataclass
class FakeSpec:
    """Variables and behaviour of a fake component.

    ``outputs`` maps name -> (unit, dependencies); dependencies ``None`` = all inputs.
    ``fn(inputs, parameters, state, time) -> outputs``; ``step(state, inputs, parameters,
    t, h)`` advances the state (a dict) over one step.
    """

    inputs: Mapping[str, tuple[str, float]] = field(default_factory=dict)
    outputs: Mapping[str, tuple[str, Sequence[str] | None]] = field(default_factory=dict)
    parameters: Mapping[str, tuple[str, float]] = field(default_factory=dict)
    fn: Callable[[Values, Values, dict[str, Any], float], Values] = lambda i, p, s, t: {}
    step: Callable[[dict[str, Any], Values, Values, float, float], None] | None = None
    fail_at: float | None = None


def fake_info(name: str, spec: FakeSpec) -> ModelInfo:
    """ModelInfo for a fake, as the FMU layer would read it from a model description."""
    variables: dict[str, VariableInfo] = {}
    vr = 1

    def add(vname: str, causality: str, unit: str, start: float | None, deps: Sequence[str] | None) -> None:
        nonlocal vr
        variables[vname] = VariableInfo(
            name=vname,
            value_reference=vr,
            causality=causality,
            variability="fixed" if causality == "parameter" else "continuous",
            type="real",
            fmi_type="Float64",
            unit_name=unit,
            unit=parse_unit(unit) if unit else None,
            start=start,
            min=None,
            max=None,
            description="",
            line=None,
            dependencies=None if deps is None else tuple(deps),
        )
        vr += 1

    for p, (unit, start) in spec.parameters.items():
        add(p, "parameter", unit, start, None)
    for i, (unit, start) in spec.inputs.items():
        add(i, "input", unit, start, None)
    for o, (unit, deps) in spec.outputs.items():
        add(o, "output", unit, None, deps)
    return ModelInfo(
        path=Path(f"{name}.fake"),
        sha256="0" * 64,
        fmi_version="2.0",
        model_name=name,
        model_identifier=name,
        token="{fake}",
        generation_tool="tests/fakes.py",
        variables=variables,
        can_get_set_state=True,
        can_handle_variable_step=True,
        default_step=None,
        platforms=("python",),
    )


class FakePort:
    def __init__(self, comp: FakeComponent, inputs: Sequence[str], outputs: Sequence[str]):
        self.comp = comp
        self.inputs = tuple(inputs)
        self.outputs = tuple(outputs)

    def set(self, values: np.ndarray) -> None:
        self.comp.log.append(("set", self.comp.name, self.inputs, tuple(float(v) for v in values)))
        for n, v in zip(self.inputs, values, strict=True):
            self.comp.inputs[n] = float(v)

    def get(self, out: np.ndarray) -> None:
        c = self.comp
        if c.spec.fail_at is not None and c.time >= c.spec.fail_at - 1e-12:
            # what an FMU returning Error does through vib.fmu
            raise FMUCallError(c.name, "fmi2GetReal", 3, time=c.time, fmu=f"{c.name}.fake", log="fake failure")
        vals = c.spec.fn(dict(c.inputs), dict(c.parameters), c.state, c.time)
        c.evaluations += 1
        out[:] = [vals[n] for n in self.outputs]
        c.log.append(("get", c.name, self.outputs, tuple(float(v) for v in out)))


class FakeComponent:
    """Component protocol in pure Python."""

    def __init__(self, name: str, spec: FakeSpec, parameters: Mapping[str, float], log: list[Any]):
        self.name = name
        self.spec = spec
        self.parameters = {p: s for p, (_u, s) in spec.parameters.items()} | dict(parameters)
        self.inputs = {i: s for i, (_u, s) in spec.inputs.items()}
        self.state: dict[str, Any] = {}
        self.time = 0.0
        self.log = log
        self.evaluations = 0
        self.closed = False

    def port(self, inputs: Sequence[str], outputs: Sequence[str]) -> FakePort:
        return FakePort(self, inputs, outputs)

    def enter_initialization(self, start: float, stop: float) -> None:
        self.time = start
        self.log.append(("init", self.name))

    def exit_initialization(self) -> None:
        self.log.append(("exit_init", self.name))

    def do_step(self, time: float, step: float) -> None:
        self.log.append(("step", self.name, time))
        if self.spec.step is not None:
            self.spec.step(self.state, dict(self.inputs), dict(self.parameters), time, step)
        self.time = time + step

    def close(self) -> None:
        self.closed = True
        self.log.append(("close", self.name))


class FakeFactory:
    """Creates FakeComponents by component name; ``log`` records every call in order."""

    def __init__(self, specs: Mapping[str, FakeSpec]):
        self.specs = dict(specs)
        self.log: list[Any] = []
        self.instances: dict[str, FakeComponent] = {}

    def infos(self) -> dict[str, ModelInfo]:
        return {name: fake_info(name, spec) for name, spec in self.specs.items()}

    def __call__(self, plan: Any, exchanges: Sequence[Any]) -> FakeComponent:
        comp = FakeComponent(plan.name, self.specs[plan.name], plan.parameters, self.log)
        self.instances[plan.name] = comp
        return comp
