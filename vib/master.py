"""Stage 4, Python engine: the reference implementation of the co-simulation master.

The master makes every communication point consistent (no Jacobi one-step delay):

1. profile inputs at t_k (values and the derivatives inverse models need) go into their slots;
2. the schedule of :mod:`vib.graph` runs in topological order of the feedthrough graph:
   transfers, node sums, FMU exchanges (set inputs, get outputs), and algebraic loops solved
   by Newton's method on the tear variables (finite-difference Jacobian, reused across steps
   while it converges; scipy's Broyden/hybrid methods on request), with iterations and
   residual recorded every step; non-convergence raises :class:`AlgebraicLoopError`;
3. the consistent values at t_k are recorded;
4. every FMU does ``doStep(t_k, h)``; time is ``t0 + k*h`` from the integer k.

The FMI 2.0 and 3.0 start-up sequences live in :class:`vib.fmu.FMUComponent`; here the
master solves the system once in initialization mode, leaves it, and solves t0 again. An FMU
that asks to terminate ends the run at the last consistent point. :class:`PythonEngine` runs
on components it is given (created and closed by :func:`vib.engine.simulate_wired`); the native
kernel (:mod:`vib.kernel`) transcribes :class:`_Runner` operation by operation.
"""

from __future__ import annotations

import logging
import math
import time as _time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from vib.errors import (
    AlgebraicLoopError,
    FMUCallError,
    TerminationRequested,
)
from vib.graph import Exchange, Loop, NodeSum, Transfer, WiredSystem
from vib.record import RunResult
from vib.stepping import (
    CHUNK,
    Grid,
    ProfileLike,
    all_exchanges,
    build_result,
    check_finite,
    initial_values,
    node_residuals,
    profile_inputs,
    tear_guesses,
)

__all__ = ["PythonEngine"]

_log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]


@dataclass
class _LoopState:
    loop: Loop
    x: FloatArray
    jac: FloatArray | None = None


class _Runner:
    """Executes a schedule on one value vector."""

    def __init__(self, wired: WiredSystem, components: Sequence[Any]):
        self.w = wired
        # inputs nobody drives hold their start values (recorded as what the FMU has)
        self.values = initial_values(wired)
        self.components = components
        self.ports: dict[int, Any] = {}
        solver = wired.architecture.solver
        self.rtol = solver.tolerance
        self.atol = solver.abs_tolerance
        self.max_iter = solver.max_iterations
        self.method = solver.method
        self.loop_states = [_LoopState(lp, np.zeros(len(lp.tear))) for lp in wired.loops]
        self.iterations = np.zeros(len(wired.loops), dtype=np.int64)
        self.residuals = np.zeros(len(wired.loops))
        self.time = 0.0
        self.tracker: Any = None
        # start guesses of tear variables: the start values of the torn inputs
        for st, x in zip(self.loop_states, tear_guesses(wired), strict=True):
            st.x = x

    # -- ops ------------------------------------------------------------------------

    def run_ops(self, ops: Sequence[Any]) -> None:
        # gathers go into buffers made once in prepare(): no array is allocated per op
        values = self.values
        tracker = self.tracker
        bufs = self._bufs
        for op in ops:
            if isinstance(op, Exchange):
                if tracker is not None:
                    tracker.instance = op.component
                port = self.ports[id(op)]
                set_buf, get_buf = bufs[id(op)]
                if len(op.set_slots):
                    np.take(values, op.set_slots, out=set_buf)
                    port.set(set_buf)
                if len(op.get_slots):
                    port.get(get_buf)
                    values[op.get_slots] = get_buf
            elif isinstance(op, Transfer):
                # values[dst] = a * values[src] + b, in the same order of operations
                tmp = bufs[id(op)][0]
                np.take(values, op.src, out=tmp)
                np.multiply(op.a, tmp, out=tmp)
                np.add(tmp, op.b, out=tmp)
                values[op.dst] = tmp
            elif isinstance(op, NodeSum):
                tmp = bufs[id(op)][0]
                np.take(values, op.src, out=tmp)
                values[op.dst] = float(op.coef @ tmp)
            else:
                self.solve_loop(self.loop_states[self.w.loops.index(op)])

    _bufs: dict[int, tuple[FloatArray, FloatArray]]

    def prepare(self, exchanges: Mapping[int, Any]) -> None:
        self.ports = dict(exchanges)
        self._bufs = {}
        ops: list[Any] = [*self.w.schedule, *self.w.late]
        for lp in self.w.loops:
            ops += lp.body
        empty = np.empty(0)
        for op in ops:
            if isinstance(op, Exchange):
                self._bufs[id(op)] = (np.empty(len(op.set_slots)), np.zeros(len(op.get_slots)))
            elif isinstance(op, Transfer):
                self._bufs[id(op)] = (np.empty(len(op.dst)), empty)
            elif isinstance(op, NodeSum):
                self._bufs[id(op)] = (np.empty(len(op.src)), empty)

    # -- loops ----------------------------------------------------------------------

    def _residual(self, st: _LoopState, x: FloatArray) -> FloatArray:
        lp = st.loop
        self.values[lp.tear] = x
        self.run_ops(lp.body)
        up = lp.update
        new = up.a * self.values[up.src] + up.b
        r = new - x
        if not np.all(np.isfinite(r)):
            # an FMU inside the loop produced NaN/inf: say which signal, not "no convergence"
            # (the outputs read only for after the loop are not the loop's: left out)
            check_finite(self.w, lp.residual_values(self.values), self.time)
        return r

    def _converged(self, r: FloatArray, x: FloatArray) -> bool:
        return bool(np.all(np.abs(r) <= self.atol + self.rtol * np.maximum(np.abs(x), np.abs(x + r))))

    def _jacobian(self, st: _LoopState, x: FloatArray, r: FloatArray) -> FloatArray:
        n = len(x)
        jac = np.empty((n, n))
        for j in range(n):
            dx = 1.49e-8 * max(1.0, abs(x[j]))
            xp = x.copy()
            xp[j] += dx
            jac[:, j] = (self._residual(st, xp) - r) / dx
        return jac

    def solve_loop(self, st: _LoopState) -> None:
        lp = st.loop
        i = self.w.loops.index(lp)
        if self.method != "newton":
            self._solve_scipy(st, i)
            return
        x = st.x.copy()
        r = self._residual(st, x)
        iterations = 0
        fresh = False
        prev_norm = math.inf
        while not self._converged(r, x):
            if iterations >= self.max_iter:
                raise AlgebraicLoopError(
                    lp.name, self.time, float(np.max(np.abs(r))), iterations,
                    detail=f"tear variables {', '.join(self.w.slot_names[t] for t in lp.tear)}",
                )
            norm = float(np.max(np.abs(r)))
            if st.jac is None or (iterations > 0 and norm > 0.5 * prev_norm and not fresh):
                st.jac = self._jacobian(st, x, r)
                fresh = True
            else:
                fresh = False
            prev_norm = norm
            try:
                dx = np.linalg.solve(st.jac, -r)
            except np.linalg.LinAlgError:
                raise AlgebraicLoopError(
                    lp.name, self.time, norm, iterations, detail="singular Jacobian"
                ) from None
            if not np.all(np.isfinite(dx)):
                raise AlgebraicLoopError(lp.name, self.time, norm, iterations, detail="non-finite Newton step")
            x = x + dx
            r_new = self._residual(st, x)
            # Broyden's rank-one update keeps the reused Jacobian accurate (superlinear
            # convergence) without extra residual evaluations
            dr = r_new - r
            denom = float(dx @ dx)
            if denom > 0.0:
                st.jac = st.jac + np.outer(dr - st.jac @ dx, dx) / denom
            r = r_new
            iterations += 1
        # values are consistent with x (the last residual evaluation was at x)
        st.x = x
        self.iterations[i] = iterations
        self.residuals[i] = float(np.max(np.abs(r))) if len(r) else 0.0

    def _solve_scipy(self, st: _LoopState, i: int) -> None:
        from scipy import optimize

        lp = st.loop
        count = [0]

        def fun(x: FloatArray) -> FloatArray:
            count[0] += 1
            return self._residual(st, np.asarray(x, dtype=np.float64))

        # one call per method: scipy's stubs type method and options together
        if self.method == "broyden":
            method = "broyden1"
            sol = optimize.root(fun, st.x, method="broyden1", options={"maxiter": self.max_iter})
        else:
            method = "hybr"
            maxfev = self.max_iter * (len(st.x) + 1)
            # scipy-stubs misspell hybr's "maxfev" option as "maxffev"
            options = {"maxfev": maxfev}
            sol = optimize.root(fun, st.x, method="hybr", options=options)  # type: ignore[call-overload]
        x = np.asarray(sol.x, dtype=np.float64)
        r = self._residual(st, x)
        if not self._converged(r, x):
            raise AlgebraicLoopError(lp.name, self.time, float(np.max(np.abs(r))), count[0], detail=f"scipy {method}: {sol.message}")
        st.x = x
        self.iterations[i] = count[0]
        self.residuals[i] = float(np.max(np.abs(r)))


class PythonEngine:
    """The reference engine: runs every operation of the schedule in numpy."""

    name = "python"

    def reason(self, wired: WiredSystem, tracker: Any = None) -> str | None:
        """Why this engine cannot run the system (never: it runs everything)."""
        del wired, tracker
        return None

    def run(
        self,
        wired: WiredSystem,
        profile: ProfileLike | None,
        grid: Grid,
        components: Sequence[Any],
        *,
        decimation: int | None = None,
        progress: Callable[[float], None] | None = None,
        tracker: Any = None,
    ) -> RunResult:
        """Run the co-simulation on ``components`` (one per plan, not yet initialized).

        Raises
        ------
        FMUCallError, StepDiscardedError, AlgebraicLoopError, NonFiniteValueError
            With the instance, time and the FMU's last log message.
        """
        return _run(wired, profile, grid, components, decimation, progress, tracker)


def _run(
    wired: WiredSystem,
    profile: ProfileLike | None,
    grid: Grid,
    components: Sequence[Any],
    decimation: int | None,
    progress: Callable[[float], None] | None,
    tracker: Any,
) -> RunResult:
    dec = decimation or wired.architecture.record.decimation
    by_comp: dict[int, list[Exchange]] = {}
    for ex in all_exchanges(wired):
        by_comp.setdefault(ex.component, []).append(ex)

    n = grid.n_steps
    rec_k = np.arange(0, n + 1, dec)
    if rec_k[-1] != n:
        rec_k = np.append(rec_k, n)
    n_rec = len(rec_k)
    slots = wired.record_slots
    data = np.empty((n_rec, len(slots)))
    loop_iter = np.zeros((n_rec, len(wired.loops)), dtype=np.int64)
    loop_res = np.zeros((n_rec, len(wired.loops)))
    node_names = tuple(wired.node_targets)
    node_res = np.zeros((n_rec, len(node_names)))
    bindings = wired.profile_bindings
    bind_slots = np.array([b.slot for b in bindings], dtype=np.intp)
    bind_a = np.array([b.a for b in bindings], dtype=np.float64)
    bind_b = np.array([b.b for b in bindings], dtype=np.float64)

    wall0 = _time.perf_counter()
    ports: dict[int, Any] = {}
    runner = _Runner(wired, components)
    runner.tracker = tracker
    for ci, comp in enumerate(components):
        for ex in by_comp.get(ci, []):
            ports[id(ex)] = _make_port(comp, ex)
    runner.prepare(ports)

    def profile_chunk(k0: int) -> FloatArray:
        assert profile is not None
        return profile_inputs(profile, bindings, grid.times(k0, min(k0 + CHUNK, n + 1)), bind_a, bind_b)

    def communication_point(k: int, chunk: FloatArray | None, k0: int) -> None:
        runner.time = grid.start + k * grid.step
        if tracker is not None:
            tracker.time = runner.time
        if len(bindings):
            assert chunk is not None
            runner.values[bind_slots] = chunk[k - k0]
        runner.run_ops(wired.schedule)
        runner.run_ops(wired.late)
        check_finite(wired, runner.values, runner.time)

    for ci, comp in enumerate(components):
        if tracker is not None:
            tracker.instance = ci
        comp.enter_initialization(grid.start, grid.stop)
    chunk = profile_chunk(0) if bindings else None
    k0 = 0
    communication_point(0, chunk, k0)
    for ci, comp in enumerate(components):
        if tracker is not None:
            tracker.instance = ci
        comp.exit_initialization()
    r = 0
    terminated: TerminationRequested | None = None
    next_progress = _time.perf_counter() + 1.0
    for k in range(n + 1):
        if bindings and k - k0 >= CHUNK:
            k0 = k
            chunk = profile_chunk(k0)
        communication_point(k, chunk, k0)
        if r < n_rec and rec_k[r] == k:
            data[r] = runner.values[slots]
            loop_iter[r] = runner.iterations
            loop_res[r] = runner.residuals
            node_res[r] = node_residuals(wired, runner.values)
            r += 1
        if k == n:
            break
        t = grid.start + k * grid.step
        for ci, comp in enumerate(components):
            if tracker is not None:
                tracker.instance = ci
            try:
                comp.do_step(t, grid.step)
            except TerminationRequested as e:
                terminated = e
                break
            except FMUCallError:
                raise
            except Exception as e:  # a fake or foreign component failing
                raise FMUCallError(wired.components[ci].name, "doStep", "Error", time=t, detail=str(e)) from e
        if terminated is not None:
            # end at t_k, the last consistent communication point (recorded even when
            # the decimation skips it)
            if r == 0 or rec_k[r - 1] != k:
                rec_k = rec_k.copy()
                rec_k[r] = k
                data[r] = runner.values[slots]
                loop_iter[r] = runner.iterations
                loop_res[r] = runner.residuals
                node_res[r] = node_residuals(wired, runner.values)
                r += 1
            break
        if progress is not None and _time.perf_counter() > next_progress:
            progress(t)
            next_progress = _time.perf_counter() + 1.0
    wall = _time.perf_counter() - wall0
    return build_result(
        wired, grid, rec_k[:r], data[:r], loop_iter[:r], loop_res[:r], node_res[:r],
        wall_time=wall, terminated=terminated, engine={"name": "python"},
    )


def _make_port(comp: Any, ex: Exchange) -> Any:
    return comp.port(ex.set_vars, ex.get_vars)


