"""Stage 4, shared by the engines: the grid, profile inputs, component creation, results.

Both engines — :mod:`vib.master` (the Python reference) and :mod:`vib.kernel` (the native
kernel) — execute the same plain-data schedule of :mod:`vib.graph`; what they share lives
here so that neither imports the other, and :mod:`vib.engine` chooses between them:

* :class:`Grid` / :func:`make_grid`: the communication grid t_k = t0 + k·h from integers;
* :func:`profile_inputs`: the profile channels bound to inputs, evaluated per chunk of
  :data:`CHUNK` points;
* :class:`FMUFactory`: one component instance per plan (co-simulation FMUs);
* :func:`initial_values`, :func:`tear_guesses`: the value vector before the first point;
* :func:`build_result`: the engines' recorded slot values as a :class:`~vib.record.RunResult`
  in SI;
* :func:`check_finite`: the NaN/inf check with the signals' names.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from vib.errors import ManifestError, NonFiniteValueError, ProfileError, TerminationRequested
from vib.fmu import Component, FMUComponent
from vib.graph import ComponentPlan, Exchange, Loop, ProfileBinding, WiredSystem
from vib.record import RunResult

__all__ = [
    "CHUNK",
    "ComponentFactory",
    "FMUFactory",
    "Grid",
    "ProfileLike",
    "all_exchanges",
    "build_result",
    "check_finite",
    "initial_values",
    "make_grid",
    "node_residuals",
    "profile_inputs",
    "tear_guesses",
]

_log = logging.getLogger("vib.engine")

FloatArray = npt.NDArray[np.float64]

#: Steps per chunk of precomputed profile inputs (bounds memory on long missions).
CHUNK = 20_000


class ProfileLike(Protocol):
    """What the master needs of a profile."""

    @property
    def start(self) -> float: ...
    @property
    def stop(self) -> float: ...

    def evaluate(self, channel: str, times: Any, derivative: int = 0) -> FloatArray: ...


ComponentFactory = Callable[[ComponentPlan, Sequence[Exchange]], Component]


@dataclass(frozen=True, slots=True)
class Grid:
    """The communication grid t_k = start + k*step, k = 0..n_steps."""

    start: float
    stop: float
    step: float
    n_steps: int

    def times(self, k0: int = 0, k1: int | None = None) -> FloatArray:
        """Communication points k0..k1-1 (default: all), computed from integers."""
        k1 = self.n_steps + 1 if k1 is None else k1
        return self.start + np.arange(k0, k1, dtype=np.float64) * self.step


def make_grid(
    wired: WiredSystem,
    profile: ProfileLike | None,
    start: float | None = None,
    stop: float | None = None,
    step: float | None = None,
) -> Grid:
    """Combine the manifest grid, the profile's span and explicit overrides."""
    arch = wired.architecture
    g = arch.grid
    t0 = start if start is not None else g.start if g.start is not None else (profile.start if profile else None)
    te = stop if stop is not None else g.stop if g.stop is not None else (profile.stop if profile else None)
    h = step if step is not None else g.step
    problems = []
    if t0 is None or te is None:
        problems.append(arch.problem("grid", "start and stop are needed: give them in 'grid:' or a profile"))
    elif te <= t0:
        problems.append(arch.problem("grid", f"stop must be after start (got start={t0}, stop={te})"))
    if h <= 0:
        problems.append(arch.problem("grid.step", f"step must be positive (got {h})"))
    if problems:
        raise ManifestError(problems)
    assert t0 is not None
    assert te is not None
    n = round((te - t0) / h)
    if n < 1 or abs(t0 + n * h - te) > 1e-9 * max(1.0, abs(te), abs(t0)):
        raise ManifestError([
            arch.problem(
                "grid.step",
                f"the interval [{t0}, {te}] is not a whole number of steps of {h} "
                f"((stop-start)/step = {(te - t0) / h:.9g})",
            )
        ])
    if profile is not None and arch.inputs:
        eps = 1e-9 * max(1.0, abs(te))
        if t0 < profile.start - eps or te > profile.stop + eps:
            msg = (
                f"the simulation interval [{t0}, {te}] s extends beyond the profile "
                f"[{profile.start}, {profile.stop}] s"
            )
            raise ProfileError(msg, path=getattr(profile, "path", None))
    return Grid(float(t0), float(te), float(h), int(n))


def profile_inputs(
    profile: ProfileLike,
    bindings: Sequence[ProfileBinding],
    times: FloatArray,
    a: FloatArray,
    b: FloatArray,
) -> FloatArray:
    """Profile inputs at ``times``: one column per binding, ``a * value + b``.

    Each (channel, derivative) is evaluated once however many inputs it drives (a channel
    bound to both engines, a hinge moment to two servos), then scaled per binding.
    """
    out = np.empty((len(times), len(bindings)))
    done: dict[tuple[str, int], int] = {}
    for j, binding in enumerate(bindings):
        key = (binding.channel, binding.derivative)
        if key in done:
            out[:, j] = out[:, done[key]]
        else:
            out[:, j] = profile.evaluate(binding.channel, times, binding.derivative)
            done[key] = j
    out *= a  # in place: the same operations as out * a + b, no second array
    out += b
    return out



class FMUFactory:
    """Create one component per plan: a co-simulation FMU instance, or a model-exchange FMU
    integrated over each communication step (:mod:`vib.model_exchange`)."""

    def __call__(self, plan: ComponentPlan, exchanges: Sequence[Exchange]) -> Component:
        del exchanges  # ports are prepared per exchange by the engine
        if plan.interface == "me":
            # lazy: only a run with a model-exchange FMU imports it
            from vib.model_exchange import IntegratorOptions, ModelExchangeComponent

            options = IntegratorOptions(**plan.integrator.model_dump()) if plan.integrator is not None else None
            return ModelExchangeComponent(plan.name, plan.info, plan.parameters, options)
        return FMUComponent(plan.name, plan.info, plan.parameters)


def all_exchanges(w: WiredSystem) -> list[Exchange]:
    out: list[Exchange] = []
    for op in (*w.schedule, *w.late):
        if isinstance(op, Exchange):
            out.append(op)
        elif isinstance(op, Loop):
            out += [b for b in op.body if isinstance(b, Exchange)]
    return out



def build_result(
    wired: WiredSystem,
    grid: Grid,
    rec_k: npt.NDArray[np.int64] | npt.NDArray[np.intp],
    raw: FloatArray,
    loop_iterations: npt.NDArray[np.int64],
    loop_residuals: FloatArray,
    node_residuals: FloatArray,
    *,
    wall_time: float,
    terminated: TerminationRequested | None,
    engine: Mapping[str, Any],
    si: bool = False,
) -> RunResult:
    """The RunResult of either engine: recorded slot values converted to SI.

    Slots hold values in the units their FMUs declare; the result holds SI (``a * raw + b``
    per column, from the units' definitions), with the SI unit names. Node residuals are
    scaled to SI too. ``raw`` is converted in place (each engine hands over its own array):
    the same ``raw * a + b`` without two temporaries of the record's size. ``si``: ``raw``
    is in SI already (the kernel converts each row as it records it, the same arithmetic).
    """
    a, b, units = wired.si_record()
    values = raw
    if not si:
        if np.any(a != 1.0):  # x * 1.0 is x exactly: skipping it changes no bit
            np.multiply(values, a, out=values)
        np.add(values, b, out=values)
    node_a = np.array([abs(wired.slot_si[wired.node_slots[nm]][0]) if wired.slot_si else 1.0
                       for nm in wired.node_targets], dtype=np.float64)
    if len(node_a) and not node_residuals.flags.c_contiguous:
        # the native engine's column-major residuals (or their first rows): a column of zeros
        # (a node outside the loops) stays as it is (0 * a = 0 for a finite a >= 0), and so do
        # its pages, which the kernel never touched
        for j, scale in enumerate(node_a):
            column = node_residuals[:, j]
            if scale != 1.0 and (not np.isfinite(scale) or column.any()):
                np.multiply(column, scale, out=column)
    elif len(node_a):  # in place, like values: each engine hands over its own array
        np.multiply(node_residuals, node_a, out=node_residuals)
    times = np.asarray(rec_k).astype(np.float64)  # start + k * step, in place
    times *= grid.step
    times += grid.start
    term = None
    if terminated is not None:
        term = {
            "time": float(grid.start + int(rec_k[-1]) * grid.step) if len(rec_k) else grid.start,
            "fmu_time": terminated.fmu_time,
            "instance": terminated.instance,
            "reason": terminated.reason,
        }
        _log.info("%s: %s; the run ends at t=%.6g s", wired.architecture.name, terminated, term["time"])
    return RunResult(
        architecture=wired.architecture,
        time=times,
        values=values,
        columns=tuple(wired.slot_names[int(s)] for s in wired.record_slots),
        units=units,
        loop_names=tuple(lp.name for lp in wired.loops),
        loop_iterations=loop_iterations,
        loop_residuals=loop_residuals,
        node_names=tuple(wired.node_targets),
        node_residuals=node_residuals,
        step=grid.step,
        n_steps=grid.n_steps if terminated is None else int(rec_k[-1]),
        wall_time=wall_time,
        provenance={},
        terminated=term,
        engine=dict(engine),
    )



def check_finite(wired: WiredSystem, values: FloatArray, t: float) -> None:
    if np.isfinite(values).all():
        return
    bad = np.flatnonzero(~np.isfinite(values))
    names = [f"{wired.slot_names[i]} = {values[i]}" for i in bad[:5]]
    instance = wired.slot_names[bad[0]].split(".")[0]
    raise NonFiniteValueError(instance, names, t)


def initial_values(wired: WiredSystem) -> FloatArray:
    """The value vector before the first communication point: inputs nobody drives at their
    start values (so they are recorded as what the FMU has), 0 elsewhere."""
    if wired.initial_values:
        return np.array(wired.initial_values, dtype=np.float64)
    return np.zeros(len(wired.slot_names))


def tear_guesses(wired: WiredSystem) -> list[FloatArray]:
    """Start guesses of every loop's tear variables: the torn inputs' start values."""
    start = initial_values(wired)
    return [np.array([start[int(s)] for s in loop.tear], dtype=np.float64) for loop in wired.loops]


def node_residuals(wired: WiredSystem, values: FloatArray) -> FloatArray:
    """Per node: max |a * node + b - value of the input it drives| (0 outside loops)."""
    names = tuple(wired.node_targets)
    res = np.zeros(len(names))
    for j, name in enumerate(names):
        s = wired.node_slots[name]
        for d, a, b in wired.node_targets[name]:
            res[j] = max(res[j], abs(a * values[s] + b - values[d]))
    return res
