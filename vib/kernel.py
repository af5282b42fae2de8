"""Stage 4, native engine: run a :class:`~vib.graph.WiredSystem` in C, chunk by chunk.

The schedule of :mod:`vib.graph` is plain data (slot indices, gains, value references), so a
small C kernel (``vib/_kernel/vib_kernel.c``) can execute it for every communication point of
a chunk without returning to Python: profile inputs from the precomputed chunk, set/get/
doStep through the FMI function pointers fmpy already loaded, transfers, node sums,
algebraic loops by Newton, the NaN/inf check, recording with decimation. Python evaluates the
profile per chunk of :data:`vib.stepping.CHUNK` points (as the Python path does), calls the
kernel, and turns its error record into the same :class:`~vib.errors.VibError` the Python
path raises.

:class:`vib.master._Runner` (the Python engine) stays the reference implementation; the kernel transcribes it
operation by operation (compiled with ``-ffp-contract=off``), so results are **bit-identical**
to the Python path: transfers, nodes, exchanges and the loop solver's arithmetic are the same
IEEE operations in the same order. numpy's ``coef @ values`` (node sums, ``dx @ dx``),
``jac @ dx`` and ``np.linalg.solve`` run in BLAS/LAPACK; the kernel calls ``ddot``, ``dgemv``
and ``dgesv`` from the C functions scipy exports as capsules
(``scipy.linalg.cython_blas.__pyx_capi__``, ``cython_lapack``), each kept only when it passes
a bit-identity self-check against numpy (:func:`kernel_status` and the run's provenance,
``engine.blas``, say which). They are loaded (scipy.linalg imported) by the first system that
has node sums or loops; a system with neither calls no BLAS routine, and its ``engine.blas``
says ``none``. Without them it uses plain loops (sequential sums, Gaussian
elimination with partial pivoting); results then differ from the Python path by rounding
only: node sums by a few ulp of the sum of |terms|, loop solutions by at most the loop
tolerance ``atol + rtol*|x|`` (both solutions satisfy it), propagated through the FMUs.

Engine choice (``simulate_wired(..., engine=...)``):

* ``"python"``: the reference path;
* ``"native"``: the kernel, or a :class:`~vib.errors.VibError` saying why it cannot run;
* ``"auto"`` (default): native when every component is an :class:`~vib.fmu.FMUComponent`
  (raw FMI function pointers), the loop method is ``newton``, any tracker is a ctypes
  structure laid out like ``vib.isolation.Tracker`` (the kernel writes the component index and
  time into it before every FMU call) and the kernel compiles; else Python. With another tracker the Python path is used because the kernel does
  not update Python objects per FMU call (a crash report would name the wrong instance).

The kernel is compiled when vib is installed: the build hook (``hatch_build.py``) runs
``vib/_kernel/build.py`` with the C compiler Python was built with (or ``$CC``) and puts
``libvib_kernel.so`` into the wheel, or next to its source for ``pip install -e .``
(:data:`INSTALLED`). Only a source checkout without a library of its current source (vib
imported from a clone that was not installed, or the C source edited since) compiles it on
first use, with the same compiler and flags, into ``<build dir>/kernel/<source digest>/``
(an INFO log says so). Neither a library nor a compiler: the Python path under ``"auto"``
(an INFO log names the reason) and a clear error under ``"native"``.
"""

from __future__ import annotations

import ctypes
import functools
import logging
import shlex
import time as _time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from vib._kernel import build as _build
from vib.errors import (
    AlgebraicLoopError,
    TerminationRequested,
    VibError,
)
from vib.fmu import FMUComponent
from vib.fmu_build import default_build_dir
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

__all__ = ["KernelStatus", "NativeEngine", "kernel_status", "load_kernel"]

_log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

INSTALLED = Path(__file__).resolve().parent / "_kernel" / _build.library_name()
"""Where ``pip install`` (the build hook, ``hatch_build.py``) puts the kernel library."""
_ABI_VERSION = 13
_OP_WIDTH = 7
_LOOP_WIDTH = 7
_NODE_WIDTH = 5
_FLAG_INIT = 1
_OP_EXCHANGE, _OP_TRANSFER, _OP_NODESUM, _OP_LOOP = 0, 1, 2, 3
(_VK_OK, _VK_FMU_STATUS, _VK_FMU_TERMINATE, _VK_NONFINITE, _VK_LOOP_MAXITER, _VK_LOOP_SINGULAR,
 _VK_LOOP_NONFINITE) = range(7)
_FN_NAMES = {
    2: ("fmi2SetReal", "fmi2GetReal", "fmi2DoStep"),
    3: ("fmi3SetFloat64", "fmi3GetFloat64", "fmi3DoStep"),
}

_p = ctypes.c_void_p
_i64 = ctypes.c_int64
_f64 = ctypes.c_double


class _Error(ctypes.Structure):
    _fields_ = [*((name, _i64) for name in
                  ("code", "step", "op", "component", "function", "status", "loop", "iterations")),
                ("fmu_time", _f64)]


class _System(ctypes.Structure):
    """Mirror of ``vk_system`` in vib_kernel.c (every field 8 bytes; checked at load)."""

    _fields_ = [
        ("n_slots", _i64), ("values", _p),
        ("n_sched", _i64), ("n_late", _i64), ("ops", _p), ("idx", _p), ("vrs", _p), ("coef", _p),
        ("n_comps", _i64), ("fmi", _p), ("inst", _p), ("set_fn", _p), ("get_fn", _p), ("step_fn", _p),
        ("n_loops", _i64), ("loops", _p), ("loop_x", _p), ("loop_r", _p), ("loop_jac", _p),
        ("loop_has_jac", _p), ("iterations", _p), ("residuals", _p), ("work", _p), ("iwork", _p),
        ("rtol", _f64), ("atol", _f64), ("max_iter", _i64),
        ("ddot", _p), ("dgemv", _p), ("dgesv", _p), ("scalar_fast", _i64),
        ("n_bind", _i64), ("bind_slots", _p), ("n_xops", _i64), ("xops", _p),
        ("n_rec", _i64), ("rec_k", _p), ("n_rec_slots", _i64), ("rec_slots", _p),
        ("rec_values", _p), ("rec_iterations", _p), ("rec_residuals", _p),
        ("n_nodes", _i64), ("nodes", _p), ("rec_node_res", _p), ("rec_pos", _i64),
        ("t0", _f64), ("h", _f64), ("n_steps", _i64),
        ("err", _Error),
        ("track", _p),
        ("rec_a", _p), ("rec_b", _p),
        ("small_dot", _i64),
        ("rec_cols", _p), ("n_rec_plain", _i64),
    ]


# ---------------------------------------------------------------------------------------
# locating and loading


def kernel_dir() -> Path:
    """Folder of the fallback kernels compiled on first use: ``<build dir>/kernel``."""
    return default_build_dir() / "kernel"


def build_kernel(out_dir: Path | None = None) -> Path:
    """Return a kernel compiled from the current source, compiling it if needed (fallback).

    ``pip install`` puts the kernel next to its source (:data:`INSTALLED`); this compiles the
    source into ``out_dir/<source digest>/`` for a checkout that has no library of its current
    source, with the same compiler and flags as the install (``vib/_kernel/build.py``).

    Raises
    ------
    VibError
        No C compiler, or a compile error (the compiler's output included).
    """
    target = ((out_dir if out_dir is not None else kernel_dir()) / _build.source_digest()[:16]
              / _build.library_name())
    if target.is_file():
        return target
    try:
        command = _build.compile_library(target)
    except _build.KernelBuildError as e:
        msg = f"the native kernel is not available: {e}"
        raise VibError(msg) from e
    _log.info("compiled the native stepping kernel: %s", shlex.join(command))
    return target


@dataclass(frozen=True, slots=True)
class _Blas:
    ddot: int | None
    dgemv: int | None
    dgesv: int | None
    source: str
    scalar_fast: bool = False


#: What a system without node sums and algebraic loops uses: the kernel calls no BLAS
#: routine for it (``dot``, ``matvec`` and the linear solve serve only those), so scipy's
#: capsules are neither loaded nor checked.
NO_BLAS = _Blas(None, None, None, "none (no node sums or algebraic loops)")


@dataclass(frozen=True, slots=True)
class Kernel:
    """The loaded kernel library. Its BLAS routines (:attr:`blas`: scipy.linalg's capsules)
    and its spline evaluator (:attr:`bspline`: checked against scipy.interpolate) are found
    and self-checked on first use only, so a run that needs neither imports no scipy."""

    library: Path
    origin: str  # "installed" or "compiled on first use"
    run: Any  # ctypes function vk_run
    prepare: Any = None  # ctypes function vk_prepare
    sizeof_xop: int = 0
    vk_bspline: Any = None  # ctypes function vk_bspline, unchecked (see bspline)
    inputs: Any = None  # ctypes function vk_profile_inputs (with bspline: its self-check covers it)

    @property
    def blas(self) -> _Blas:
        """The BLAS/LAPACK routines for node sums and loops (imports scipy.linalg once)."""
        return _scipy_blas()

    @property
    def bspline(self) -> Any:
        """``vk_bspline`` if it reproduces scipy's ``BSpline`` bit for bit (checked once per
        process: imports scipy.interpolate), else None: scipy evaluates the splines."""
        return _checked_bspline(self.vk_bspline) if self.vk_bspline is not None else None

    def blas_for(self, wired: WiredSystem) -> _Blas:
        """:attr:`blas` when ``wired`` has node sums or algebraic loops, else :data:`NO_BLAS`."""
        return self.blas if _uses_blas(wired) else NO_BLAS


def _uses_blas(wired: WiredSystem) -> bool:
    """Whether the kernel calls BLAS for this system: numpy's ``@`` and ``solve`` appear in
    node sums and in loops only (``coef @ v``; ``dx @ dx``, ``jac @ dx``, the Newton step)."""
    return bool(wired.loops) or any(isinstance(op, NodeSum | Loop) for op in wired.schedule)


@dataclass(frozen=True, slots=True)
class KernelStatus:
    """Whether the native engine can run here.

    Attributes
    ----------
    available
        The kernel is installed (or compiled) and loaded.
    reason
        Why not, when ``available`` is false.
    library
        The kernel library.
    blas
        Which BLAS/LAPACK routines the kernel uses, e.g. ``"scipy.linalg.cython_blas/
        cython_lapack capsules (ddot, dgemv, dgesv, 1x1 inline; bit-identical to numpy)"``,
        or ``"plain C loops (...)"``.
    origin
        ``"installed"`` (built by ``pip install``) or ``"compiled on first use"``.
    """

    available: bool
    reason: str
    library: Path | None
    blas: str
    origin: str = ""


_ci = ctypes.c_int


def _self_check_ddot(fn: Any) -> bool:
    rng = np.random.default_rng(1234)
    one = _ci(1)
    for n in range(1, 41):
        x = rng.normal(size=n) * 10.0 ** rng.integers(-3, 4, size=n)
        y = rng.normal(size=n) * 10.0 ** rng.integers(-3, 4, size=n)
        got = 0.0 + fn(ctypes.byref(_ci(n)), x.ctypes.data, ctypes.byref(one), y.ctypes.data,
                       ctypes.byref(one))
        if got != float(x @ y):
            return False
    return True


def _self_check_dgemv(fn: Any) -> bool:
    rng = np.random.default_rng(4321)
    one, alpha, beta = _ci(1), _f64(1.0), _f64(0.0)
    for n in range(2, 9):
        a = rng.normal(size=(n, n))
        v = rng.normal(size=n)
        out = np.empty(n)
        nn = _ci(n)
        fn(ctypes.c_char_p(b"T"), ctypes.byref(nn), ctypes.byref(nn), ctypes.byref(alpha),
           a.ctypes.data, ctypes.byref(nn), v.ctypes.data, ctypes.byref(one), ctypes.byref(beta),
           out.ctypes.data, ctypes.byref(one))
        if not np.array_equal(out, a @ v):
            return False
    return True


def _self_check_dgesv(fn: Any) -> bool:
    rng = np.random.default_rng(2468)
    for n in range(1, 9):
        a = rng.normal(size=(n, n)) + 3.0 * np.eye(n)
        b = rng.normal(size=n)
        af = np.asfortranarray(a).copy(order="F")
        x = b.copy()
        ipiv = np.zeros(n, dtype=np.intc)
        nn, nrhs, info = _ci(n), _ci(1), _ci(0)
        fn(ctypes.byref(nn), ctypes.byref(nrhs), af.ctypes.data, ctypes.byref(nn), ipiv.ctypes.data,
           x.ctypes.data, ctypes.byref(nn), ctypes.byref(info))
        if info.value != 0 or not np.array_equal(x, np.linalg.solve(a, b)):
            return False
    return True


def _self_check_scalar() -> bool:
    """numpy's 1x1 ``solve(J, -r)`` is ``-r / J`` and its 1-term dot is ``0.0 + x*y``.

    Then the kernel skips the BLAS/LAPACK call for single-tear loops (most loops). The 400
    solves are one call on a stack of 1x1 systems: numpy's ``solve`` gufunc makes the same
    LAPACK ``dgesv`` call (n = 1, nrhs = 1) for each system of a stack as for one system
    alone (``solve1``, a vector right-hand side), without 400 calls' Python overhead.
    """
    rng = np.random.default_rng(97531)
    draws = rng.normal(size=(4, 400)) * 10.0 ** rng.integers(-6, 7, size=(4, 400))
    jac, r, x, y = draws
    solved = np.linalg.solve(jac.reshape(-1, 1, 1), (-r).reshape(-1, 1, 1))[:, 0, 0]
    if solved.tobytes() != (-r / jac).tobytes():
        return False
    return all(float(np.array([a]) @ np.array([b])) == 0.0 + a * b
               for a, b in zip(x.tolist(), y.tolist(), strict=True))


#: id of a ``vk_bspline`` function -> (the function, kept alive so that its id stays its
#: own; whether it passed :func:`_self_check_bspline`). ctypes functions are unhashable.
_BSPLINE_CHECKED: dict[int, tuple[Any, bool]] = {}


def _checked_bspline(fn: Any) -> Any:
    """``fn`` if it passes :func:`_self_check_bspline`, else None (checked once per function)."""
    known = _BSPLINE_CHECKED.get(id(fn))
    if known is None or known[0] is not fn:
        known = _BSPLINE_CHECKED[id(fn)] = (fn, _self_check_bspline(fn))
    return fn if known[1] else None


def _self_check_bspline(fn: Any) -> bool:
    """``vk_bspline`` reproduces scipy's ``BSpline(t, c, k)(x, nu)`` bit for bit (degrees 1 to
    5, every derivative, interpolating splines on uneven and even knots, repeated knots,
    times on the knots and at both ends)."""
    try:
        from scipy.interpolate import BSpline, make_interp_spline
    except ImportError:
        return False
    rng = np.random.default_rng(8642)
    for k in (1, 2, 3, 4, 5):
        for uneven in (True, False):
            n = 40 + 7 * k
            xs = np.cumsum(rng.uniform(0.05, 2.0, n)) if uneven else np.arange(n) * 0.1
            spl = make_interp_spline(xs, rng.normal(size=n) * 10.0 ** rng.integers(-3, 4), k=k)
            splines = [spl]
            if k >= 2:  # a knot of multiplicity k inside
                t = spl.t.copy()
                t[k + 5: 2 * k + 5] = t[k + 5]
                splines.append(BSpline(t, spl.c, k))
            for s in splines:
                x = np.sort(np.concatenate([rng.uniform(xs[0], xs[-1], 300), xs, xs[:1], xs[-1:]]))
                t = np.ascontiguousarray(s.t, dtype=np.float64)
                c = np.ascontiguousarray(s.c, dtype=np.float64)
                want = np.column_stack([np.asarray(s(x, nu=nu, extrapolate=True), dtype=np.float64)
                                        for nu in range(k + 1)])
                # every derivative alone, then all at once in a scrambled order
                orders = [[nu] for nu in range(k + 1)] + [list(rng.permutation(k + 1))]
                for nus in orders:
                    got = np.full(want.shape, -1.0)
                    nu_arr = np.array(nus, dtype=np.int64)
                    fn(t.ctypes.data, t.size, c.ctypes.data, k, nu_arr.ctypes.data, nu_arr.size,
                       x.ctypes.data, x.size, float(xs[0]), float(xs[-1]), got.ctypes.data,
                       nu_arr.ctypes.data, k + 1)
                    if want[:, nus].tobytes() != got[:, nus].tobytes():
                        return False
    return True


#: Longest sums the kernel may add up itself instead of calling ``ddot``: OpenBLAS's x86-64
#: ddot kernels handle blocks of 16 terms and add a shorter tail one term at a time.
_SMALL_DOT_MAX = 15


def small_dot_terms(reference: Callable[[FloatArray, FloatArray], float] | None = None,
                    seed: int = 1357, trials: int = 100) -> int:
    """The largest n <= :data:`_SMALL_DOT_MAX` such that numpy's ``x @ y`` (or
    ``reference``) equals the plain left-to-right sum ``0.0 + x[0]*y[0] + x[1]*y[1] + ...``
    for every length 1..n on ``trials`` random pairs whose terms span six orders of magnitude
    (so that any other order of additions rounds differently somewhere); 0 if already one
    term differs. The kernel then adds up node sums of at most that many terms itself,
    without a BLAS call (the same bits)."""
    ref = reference if reference is not None else (lambda x, y: float(x @ y))
    rng = np.random.default_rng(seed)
    for n in range(1, _SMALL_DOT_MAX + 1):
        xs = rng.normal(size=(trials, n)) * 10.0 ** rng.integers(-3, 4, size=(trials, n))
        ys = rng.normal(size=(trials, n)) * 10.0 ** rng.integers(-3, 4, size=(trials, n))
        plain = np.zeros(trials)
        for j in range(n):  # column by column: each trial's sum, left to right
            plain = plain + xs[:, j] * ys[:, j]
        if any(ref(x, y) != p for x, y, p in zip(xs, ys, plain.tolist(), strict=True)):
            return n - 1
    return _SMALL_DOT_MAX


@functools.lru_cache(maxsize=1)
def _small_dot() -> int:
    return small_dot_terms()


_capsule_name = ctypes.PYFUNCTYPE(ctypes.c_char_p, ctypes.py_object)(
    ("PyCapsule_GetName", ctypes.pythonapi))
_capsule_pointer = ctypes.PYFUNCTYPE(_p, ctypes.py_object, ctypes.c_char_p)(
    ("PyCapsule_GetPointer", ctypes.pythonapi))


def _capsule_address(module: Any, name: str) -> int:
    """The C function a Cython module exports in ``__pyx_capi__[name]`` (a PyCapsule)."""
    capsule = module.__pyx_capi__[name]
    return cast(int, _capsule_pointer(capsule, _capsule_name(capsule)))


@functools.lru_cache(maxsize=1)
def _scipy_blas() -> _Blas:
    """scipy's exported BLAS/LAPACK (Fortran interface, LP64), each kept only if it
    reproduces numpy's own ``x @ y``, ``A @ v`` and ``np.linalg.solve`` exactly."""
    try:
        from scipy.linalg import cython_blas, cython_lapack

        addrs = {"ddot": _capsule_address(cython_blas, "ddot"),
                 "dgemv": _capsule_address(cython_blas, "dgemv"),
                 "dgesv": _capsule_address(cython_lapack, "dgesv")}
    except (ImportError, AttributeError, KeyError, ValueError) as e:
        return _Blas(None, None, None, f"plain C loops (scipy's BLAS/LAPACK capsules: {e})")
    ddot_t = ctypes.CFUNCTYPE(_f64, _p, _p, _p, _p, _p)
    dgemv_t = ctypes.CFUNCTYPE(None, _p, _p, _p, _p, _p, _p, _p, _p, _p, _p, _p)
    dgesv_t = ctypes.CFUNCTYPE(None, _p, _p, _p, _p, _p, _p, _p, _p)
    ok = {"ddot": _self_check_ddot(ddot_t(addrs["ddot"])),
          "dgemv": _self_check_dgemv(dgemv_t(addrs["dgemv"])),
          "dgesv": _self_check_dgesv(dgesv_t(addrs["dgesv"]))}
    if not any(ok.values()):
        return _Blas(None, None, None,
                     "plain C loops (scipy's BLAS/LAPACK differ from numpy's in the last bits)")
    kept = [n for n, good in ok.items() if good]
    scalar = ok["ddot"] and ok["dgesv"] and _self_check_scalar()
    if scalar:
        kept.append("1x1 inline")
    source = (f"scipy.linalg.cython_blas/cython_lapack capsules ({', '.join(kept)}; "
              "bit-identical to numpy)")
    return _Blas(addrs["ddot"] if ok["ddot"] else None, addrs["dgemv"] if ok["dgemv"] else None,
                 addrs["dgesv"] if ok["dgesv"] else None, source, scalar)


def _open(library: Path) -> Any:
    """Load a kernel library and check that it matches this module (ABI, struct size)."""
    try:
        lib = ctypes.CDLL(str(library))
    except OSError as e:
        msg = f"the native kernel is not available: cannot load {library}: {e}"
        raise VibError(msg) from e
    lib.vk_abi_version.restype = _i64
    lib.vk_sizeof_system.restype = _i64
    lib.vk_source_digest.restype = ctypes.c_char_p
    if lib.vk_abi_version() != _ABI_VERSION or lib.vk_sizeof_system() != ctypes.sizeof(_System):
        msg = (f"the native kernel is not available: {library} has ABI {lib.vk_abi_version()} / "
               f"{lib.vk_sizeof_system()} bytes, expected {_ABI_VERSION} / {ctypes.sizeof(_System)}")
        raise VibError(msg)
    return lib


def _installed() -> tuple[Any, str] | None:
    """The library ``pip install`` built, if it was built from the source beside it."""
    if not INSTALLED.is_file():
        _log.info("no native kernel was built at install time (%s); compiling it on first use "
                  "(pip install -e . builds it once)", INSTALLED)
        return None
    lib = _open(INSTALLED)
    if _build.SOURCE.is_file() and lib.vk_source_digest().decode() != _build.source_digest():
        _log.info("%s was built from another version of %s (edited since pip install); "
                  "compiling the current source on first use", INSTALLED, _build.SOURCE.name)
        return None
    return lib, "installed"


@functools.lru_cache(maxsize=4)
def _load(out_dir: Path) -> Kernel:
    found = _installed()
    if found is None:
        library = build_kernel(out_dir)
        lib, origin = _open(library), "compiled on first use"
    else:
        (lib, origin), library = found, INSTALLED
    run = lib.vk_run
    run.argtypes = [ctypes.POINTER(_System), _i64, _i64, _p, _i64, _i64]
    run.restype = _i64
    prepare = lib.vk_prepare
    prepare.argtypes = [ctypes.POINTER(_System)]
    prepare.restype = None
    lib.vk_sizeof_xop.restype = _i64
    bspline = lib.vk_bspline
    bspline.argtypes = [_p, _i64, _p, _i64, _p, _i64, _p, _i64, _f64, _f64, _p, _p, _i64]
    bspline.restype = None
    inputs = None
    if hasattr(lib, "vk_profile_inputs"):
        lib.vk_sizeof_inputs.restype = _i64
        if lib.vk_sizeof_inputs() == ctypes.sizeof(_InputsStruct):
            inputs = lib.vk_profile_inputs
            inputs.argtypes = [ctypes.POINTER(_InputsStruct), _p, _i64, _p, _p, _p, _p]
            inputs.restype = None
    return Kernel(library, origin, run, prepare, int(lib.vk_sizeof_xop()), bspline, inputs)


def load_kernel(out_dir: Path | None = None) -> Kernel:
    """Load the kernel: the one ``pip install`` built, else compile it on first use (cached).

    Parameters
    ----------
    out_dir
        Folder of kernels compiled on first use (default :func:`kernel_dir`).

    Raises
    ------
    VibError
        No installed kernel and no C compiler, a compile error, or a library that does not
        match this module.
    """
    return _load((out_dir if out_dir is not None else kernel_dir()).resolve())


def kernel_status() -> KernelStatus:
    """Whether the native engine is available here, which library, which BLAS."""
    try:
        k = load_kernel()
    except VibError as e:
        return KernelStatus(False, str(e), None, "")
    return KernelStatus(True, "", k.library, k.blas.source, k.origin)


# ---------------------------------------------------------------------------------------
# the schedule as arrays


def exact_node_targets(wired: WiredSystem) -> set[tuple[int, int, float, float]]:
    """The node targets ``(node slot, target slot, a, b)`` whose residual is 0 by construction.

    A node's residual at a recorded point is ``max |a * node + b - value of each input it
    drives|``. When the only operation that writes such an input is the node's transfer
    ``values[d] = a * values[node] + b`` (the same coefficients: the same two IEEE
    operations, no fused multiply-add) - not a loop's tear, not a profile input, not another
    transfer - the input holds exactly that value whenever the node has its final value of
    the point (the transfer runs after the node's sum, and after a loop's last evaluation
    both are at the solution), so the difference is +0.0; a non-finite value stops the run
    at the point's check before it is recorded. Only the targets that can differ (a loop's
    tear, typically) need the kernel's work per point.
    """
    writers: dict[int, list[tuple[int, float, float] | None]] = {}

    def walk(ops: Sequence[Exchange | Transfer | NodeSum | Loop]) -> None:
        for op in ops:
            if isinstance(op, Transfer):
                for d, src, a, b in zip(op.dst, op.src, op.a, op.b, strict=True):
                    writers.setdefault(int(d), []).append((int(src), float(a), float(b)))
            elif isinstance(op, Exchange):
                for d in op.get_slots:
                    writers.setdefault(int(d), []).append(None)
            elif isinstance(op, NodeSum):
                writers.setdefault(int(op.dst), []).append(None)
            else:
                for d in op.tear:
                    writers.setdefault(int(d), []).append(None)
                walk(op.body)

    walk(wired.schedule)
    walk(wired.late)
    for binding in wired.profile_bindings:
        writers.setdefault(binding.slot, []).append(None)
    return {
        (node, d, a, b)
        for name, node in wired.node_slots.items()
        for d, a, b in wired.node_targets[name]
        if writers.get(d) == [(node, float(a), float(b))]
    }


class _Plan:
    """The schedule flattened into the kernel's arrays (kept alive while the kernel runs)."""

    def __init__(self, wired: WiredSystem, components: Sequence[FMUComponent]) -> None:
        self.ops: list[list[int]] = []
        self.idx: list[int] = []
        self.vrs: list[int] = []
        self.coef: list[float] = []
        self.max_width = 1
        self.n_xops = 0
        loop_index = {id(lp): i for i, lp in enumerate(wired.loops)}
        self.components = components
        top = [*wired.schedule, *wired.late]
        pending: list[tuple[int, Loop]] = []
        for op in top:
            self.ops.append(self._op(op, loop_index))
            if isinstance(op, Loop):
                pending.append((len(self.ops) - 1, op))
        self.n_sched = len(wired.schedule)
        self.n_late = len(wired.late)
        loops: list[list[int]] = []
        vec_off = jac_off = 0
        self.work_loop = 0
        for lp in wired.loops:
            n = len(lp.tear)
            tear_off = self._ints(lp.tear)
            body_first = len(self.ops)
            for b in lp.body:
                self.ops.append(self._op(b, loop_index))
            update = len(self.ops)
            self.ops.append(self._op(lp.update, loop_index))
            loops.append([n, tear_off, body_first, len(lp.body), update, vec_off, jac_off])
            vec_off += n
            jac_off += n * n
            self.work_loop = max(self.work_loop, 5 * n + n * n)
        self.loops = np.array(loops, dtype=np.int64).reshape(-1, _LOOP_WIDTH)
        self.n_vec = vec_off
        self.n_jac = jac_off
        self.max_tear = max((len(lp.tear) for lp in wired.loops), default=1)

    def _ints(self, slots: Any) -> int:
        off = len(self.idx)
        self.idx += [int(s) for s in slots]
        self.vrs += [0] * len(slots)
        return off

    def _exchange_vrs(self, ex: Exchange, names: Sequence[str], slots: Any) -> int:
        info = self.components[ex.component].info
        off = len(self.idx)
        self.idx += [int(s) for s in slots]
        self.vrs += [info.variables[n].value_reference for n in names]
        return off

    def _reals(self, *arrays: Any) -> int:
        off = len(self.coef)
        for a in arrays:
            self.coef += [float(v) for v in a]
        return off

    def _op(self, op: Any, loop_index: Mapping[int, int]) -> list[int]:
        if isinstance(op, Exchange):
            set_off = self._exchange_vrs(op, op.set_vars, op.set_slots)
            get_off = self._exchange_vrs(op, op.get_vars, op.get_slots)
            self.max_width = max(self.max_width, len(op.set_slots), len(op.get_slots))
            self.n_xops += 1
            return [_OP_EXCHANGE, op.component, set_off, len(op.set_slots), get_off, len(op.get_slots),
                    self.n_xops - 1]
        if isinstance(op, Transfer):
            n = len(op.dst)
            dst = self._ints(op.dst)
            src = self._ints(op.src)
            self.max_width = max(self.max_width, n)
            # a transfer of one value also carries its two slots (the kernel reads them there)
            one = (int(op.dst[0]), int(op.src[0])) if n == 1 else (0, 0)
            return [_OP_TRANSFER, n, dst, src, self._reals(op.a, op.b), *one]
        if isinstance(op, NodeSum):
            n = len(op.src)
            self.max_width = max(self.max_width, n)
            return [_OP_NODESUM, int(op.dst), self._ints(op.src), n, self._reals(op.coef), 0, 0]
        return [_OP_LOOP, loop_index[id(op)], 0, 0, 0, 0, 0]


def written_slots(plan: _Plan, bind_slots: Sequence[int] | IntArray) -> set[int]:
    """The slots the kernel can write during a communication point: those its op table's
    exchanges get, transfers and node sums write (loop bodies and updates included), the
    loops' tear variables and the profile bindings. Every other slot keeps its initial
    value for the whole run."""
    written = {int(x) for x in bind_slots}
    idx = plan.idx
    for op in plan.ops:
        if op[0] == _OP_EXCHANGE:
            written.update(idx[op[4]: op[4] + op[5]])
        elif op[0] == _OP_TRANSFER:
            written.update(idx[op[2]: op[2] + op[1]])
        elif op[0] == _OP_NODESUM:
            written.add(op[1])
    for row in plan.loops:
        written.update(idx[int(row[1]): int(row[1] + row[0])])
    return written


@dataclass(frozen=True, slots=True)
class _RecordPlan:
    """The recorded entries the kernel writes per point: ``slots``, SI ``a`` / ``b`` and
    ``columns`` (the first ``n_plain`` with ``a = 1``, ``b = +0.0``)."""

    slots: IntArray
    a: FloatArray
    b: FloatArray
    columns: IntArray
    n_plain: int


def record_plan(slots: IntArray, si_a: FloatArray, si_b: FloatArray, values: FloatArray,
                written: set[int]) -> _RecordPlan:
    """Which recorded columns the kernel writes per point, in which order.

    The record is zeroed and the kernel writes a value only when its bits are not all zero,
    so a column whose slot nothing writes (:func:`written_slots`: it holds its initial value
    throughout) and whose SI value ``value * a + b`` is +0.0 is never written: it is left
    out (the same bits, no work per point). The columns converted by ``a = 1``, ``b = +0.0``
    (``1 * v + 0.0`` is ``v``, -0.0 becoming +0.0) come first: the kernel writes ``v`` when
    ``v != 0``, without the two operations (the same bits again)."""
    plain: list[int] = []
    scaled: list[int] = []
    for j, slot in enumerate(int(x) for x in slots):
        a, b = np.float64(si_a[j]), np.float64(si_b[j])
        if slot not in written and (values[slot] * a + b).tobytes() == bytes(8):
            continue
        (plain if a == 1.0 and b == 0.0 and not np.signbit(b) else scaled).append(j)
    order = np.array(plain + scaled, dtype=np.int64)
    return _RecordPlan(np.ascontiguousarray(slots[order], dtype=np.int64),
                       np.ascontiguousarray(si_a[order], dtype=np.float64),
                       np.ascontiguousarray(si_b[order], dtype=np.float64), order, len(plain))


def _ptr(a: np.ndarray[Any, Any] | None) -> int | None:
    return None if a is None else int(a.ctypes.data)


# ---------------------------------------------------------------------------------------
# the run


def _ineligible(components: Sequence[Any]) -> str | None:
    for comp in components:
        if getattr(comp, "interface", None) == "me":
            return f"component {comp.name} is a model exchange FMU (integrated by the Python engine)"
        if not isinstance(comp, FMUComponent):
            return f"component {comp.name} is a {type(comp).__name__}, not an FMUComponent"
        if comp.info.major not in (2, 3) or getattr(comp, "_component", None) is None:
            return f"component {comp.name} has no FMI 2/3 instance"
    return None


def _is_shared_tracker(tracker: Any) -> bool:
    """A ctypes structure laid out like vk_track (vib.isolation.Tracker)."""
    fields = getattr(type(tracker), "_fields_", None)
    return isinstance(tracker, ctypes.Structure) and [f[:2] for f in fields or []] == [
        ("instance", ctypes.c_int64), ("time", ctypes.c_double)
    ]


def _static_reason(wired: WiredSystem, tracker: Any) -> str | None:
    method = wired.architecture.solver.method
    if method != "newton":
        return f"solver method {method!r} (the kernel implements 'newton' only)"
    if tracker is not None and not _is_shared_tracker(tracker):
        return "the tracker is not a ctypes structure (instance: int64, time: double) the kernel can write"
    for plan in wired.components:
        if plan.interface == "me":
            return f"component {plan.name} is a model exchange FMU (integrated by the Python engine)"
    for ex in all_exchanges(wired):
        info = wired.components[ex.component].info
        plain = "Real" if info.major == 2 else "Float64"
        for var in (*ex.set_vars, *ex.get_vars):
            v = info.variables.get(var)
            if v is None or v.shape or info.base(var).fmi_type not in ("Real", "Float64"):
                what = "an array element" if v is None or v.shape else f"a {info.base(var).fmi_type} variable"
                return (f"{wired.components[ex.component].name}.{var} is {what} "
                        f"(the kernel exchanges scalar {plain} values only)")
    return None


class NativeEngine:
    """The C kernel behind the engine interface of :mod:`vib.engine`."""

    name = "native"

    def reason(self, wired: WiredSystem, tracker: Any = None) -> str | None:
        """Why the kernel cannot run this system, before any component exists, or None."""
        return _static_reason(wired, tracker)

    def components_reason(self, components: Sequence[Any]) -> str | None:
        """Why the kernel cannot drive these component instances (or cannot be loaded)."""
        reason = _ineligible(components)
        if reason is None:
            try:
                load_kernel()
            except VibError as e:
                return str(e)
        return reason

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
        """Run on the kernel (``components`` passed :meth:`components_reason`). ``progress``
        is called between chunks of :data:`vib.stepping.CHUNK` points (about once a second).

        Raises
        ------
        FMUCallError, StepDiscardedError, AlgebraicLoopError, NonFiniteValueError
            Exactly as the Python engine.
        """
        kernel = load_kernel()
        wall0 = _time.perf_counter()
        blas = kernel.blas_for(wired).source
        _log.debug("%s: native engine (%d steps, BLAS: %s)", wired.architecture.name, grid.n_steps, blas)
        result = _run(kernel, wired, profile, grid, components, decimation, progress, tracker)
        return replace(result, wall_time=_time.perf_counter() - wall0,
                       engine={"name": "native", "kernel": kernel.origin, "blas": blas})


def _run(
    kernel: Kernel,
    wired: WiredSystem,
    profile: ProfileLike | None,
    grid: Grid,
    components: Sequence[FMUComponent],
    decimation: int | None,
    progress: Callable[[float], None] | None,
    tracker: Any = None,
) -> RunResult:
    dec = decimation or wired.architecture.record.decimation
    n = grid.n_steps
    rec_k = np.arange(0, n + 1, dec, dtype=np.int64)
    if rec_k[-1] != n:
        rec_k = np.append(rec_k, np.int64(n))
    n_rec = len(rec_k)
    slots = np.ascontiguousarray(wired.record_slots, dtype=np.int64)
    n_loops = len(wired.loops)
    # column-major and zeroed, as node_res below: the kernel skips writing +0.0, so a signal
    # that is 0 throughout costs no memory the OS has to provide
    data = np.zeros((n_rec, len(slots)), order="F")
    loop_iter = np.zeros((n_rec, n_loops), dtype=np.int64)
    loop_res = np.zeros((n_rec, n_loops))
    node_names = tuple(wired.node_targets)
    # column-major and zeroed: the kernel writes only nonzero residuals, so the columns of the
    # nodes outside the loops (zero throughout) are pages the OS never has to provide
    node_res = np.zeros((n_rec, len(node_names)), order="F")
    bindings = wired.profile_bindings
    bind_slots = np.array([b.slot for b in bindings], dtype=np.int64)
    bind_a = np.array([b.a for b in bindings])
    bind_b = np.array([b.b for b in bindings])

    plan = _Plan(wired, components)
    node_rows: list[list[int]] = []
    exact = exact_node_targets(wired)
    for column, nm in enumerate(node_names):
        # a target the node's own transfer alone writes has the residual 0 at every recorded
        # point: the kernel leaves its zero (the same bits, no work per point); a node left
        # with none has no row
        targets = [t for t in wired.node_targets[nm] if (wired.node_slots[nm], *t) not in exact]
        if not targets:
            continue
        dst_off = plan._ints([d for d, _a, _b in targets])
        ab_off = plan._reals([v for _d, a, b in targets for v in (a, b)])
        node_rows.append([wired.node_slots[nm], dst_off, len(targets), ab_off, column])
    nodes = np.array(node_rows, dtype=np.int64).reshape(-1, _NODE_WIDTH)
    ops = np.array(plan.ops, dtype=np.int64).reshape(-1, _OP_WIDTH)
    idx = np.array(plan.idx, dtype=np.int64)
    vrs = np.array(plan.vrs, dtype=np.uint32)
    coef = np.array(plan.coef, dtype=np.float64)

    values = initial_values(wired)
    loop_x = np.zeros(max(plan.n_vec, 1))
    for x, row in zip(tear_guesses(wired), plan.loops, strict=True):
        loop_x[row[5]: row[5] + row[0]] = x
    loop_r = np.zeros(max(plan.n_vec, 1))
    loop_jac = np.zeros(max(plan.n_jac, 1))
    has_jac = np.zeros(max(n_loops, 1), dtype=np.int64)
    iterations = np.zeros(max(n_loops, 1), dtype=np.int64)
    residuals = np.zeros(max(n_loops, 1))
    work = np.zeros(plan.work_loop + plan.max_width + 8)
    iwork = np.zeros(plan.max_tear + 1, dtype=np.intc)
    fmi = np.array([c.info.major for c in components], dtype=np.int64)
    inst = (_p * len(components))(*[int(ctypes.cast(c._component, _p).value or 0) for c in components])
    set_fn = (_p * len(components))(*[ctypes.cast(c._set_real, _p).value for c in components])
    get_fn = (_p * len(components))(*[ctypes.cast(c._get_real, _p).value for c in components])
    step_fn = (_p * len(components))(*[ctypes.cast(c._do_step_fn, _p).value for c in components])
    solver = wired.architecture.solver

    s = _System()
    s.n_slots = len(values)
    s.values = _ptr(values)
    s.n_sched, s.n_late = plan.n_sched, plan.n_late
    s.ops, s.idx, s.vrs, s.coef = _ptr(ops), _ptr(idx), _ptr(vrs), _ptr(coef)
    s.n_comps = len(components)
    s.fmi = _ptr(fmi)
    s.inst = ctypes.cast(inst, _p).value
    s.set_fn = ctypes.cast(set_fn, _p).value
    s.get_fn = ctypes.cast(get_fn, _p).value
    s.step_fn = ctypes.cast(step_fn, _p).value
    s.n_loops = n_loops
    s.loops = _ptr(plan.loops)
    s.loop_x, s.loop_r, s.loop_jac = _ptr(loop_x), _ptr(loop_r), _ptr(loop_jac)
    s.loop_has_jac, s.iterations, s.residuals = _ptr(has_jac), _ptr(iterations), _ptr(residuals)
    s.work, s.iwork = _ptr(work), _ptr(iwork)
    s.rtol, s.atol, s.max_iter = solver.tolerance, solver.abs_tolerance, solver.max_iterations
    blas = kernel.blas_for(wired)
    s.ddot, s.dgemv, s.dgesv = blas.ddot, blas.dgemv, blas.dgesv
    s.scalar_fast = int(blas.scalar_fast)
    # node sums of at most this many terms are added up by the kernel (numpy's x @ y of so
    # few terms is the plain sum, checked once per process), longer ones by ddot when the
    # kernel has it; a system without node sums or loops has none (no check)
    s.small_dot = _small_dot() if _uses_blas(wired) else 0
    s.n_bind = len(bindings)
    s.bind_slots = _ptr(bind_slots)
    xops = ctypes.create_string_buffer(max(plan.n_xops, 1) * kernel.sizeof_xop)
    s.n_xops = plan.n_xops
    s.xops = ctypes.addressof(xops)
    written = written_slots(plan, bind_slots)
    # the record is converted to SI as it is written (while the row is in cache), not in a
    # second pass over the whole record by build_result
    si_a, si_b, _units = wired.si_record()
    rec = record_plan(slots, si_a, si_b, values, written)
    s.n_rec = n_rec
    s.rec_k = _ptr(rec_k)
    s.n_rec_slots = len(rec.slots)
    s.rec_slots, s.rec_cols, s.n_rec_plain = _ptr(rec.slots), _ptr(rec.columns), rec.n_plain
    s.rec_a, s.rec_b = _ptr(rec.a), _ptr(rec.b)
    s.rec_values, s.rec_iterations, s.rec_residuals = _ptr(data), _ptr(loop_iter), _ptr(loop_res)
    s.n_nodes = len(nodes)
    s.nodes = _ptr(nodes)
    s.rec_node_res = _ptr(node_res)
    s.rec_pos = 0
    s.t0, s.h, s.n_steps = grid.start, grid.step, n
    s.track = ctypes.addressof(tracker) if tracker is not None else None
    kernel.prepare(ctypes.byref(s))

    splines = _native_splines(kernel, profile, bindings)
    # one buffer for every chunk's inputs (the kernel reads it during the call only): a fresh
    # array per chunk would have the OS zero CHUNK x n_bind x 8 bytes of new pages each time
    chunk_buf = np.empty((CHUNK, len(bindings))) if splines is not None else None

    def profile_chunk(k0: int) -> FloatArray:
        # the same arithmetic as the Python path's chunks
        assert profile is not None
        times = grid.times(k0, min(k0 + CHUNK, n + 1))
        if splines is None or not (times[0] >= profile.start and times[-1] <= profile.stop):
            return np.ascontiguousarray(profile_inputs(profile, bindings, times, bind_a, bind_b))
        assert chunk_buf is not None
        return _native_inputs(kernel, profile, bindings, splines, times, bind_a, bind_b,
                              out=chunk_buf[: len(times)])

    def call(k_begin: int, k_end: int, chunk: FloatArray | None, k0: int, flags: int) -> None:
        code = kernel.run(ctypes.byref(s), k_begin, k_end, _ptr(chunk), k0, flags)
        if code != _VK_OK:
            _raise(s.err, wired, grid, components, values, loop_r, plan)

    terminated: TerminationRequested | None = None

    if tracker is not None:
        tracker.time = grid.start
    for ci, comp in enumerate(components):
        if tracker is not None:
            tracker.instance = ci
        comp.enter_initialization(grid.start, grid.stop)
    chunk = profile_chunk(0) if bindings else None
    call(0, 1, chunk, 0, _FLAG_INIT)
    for ci, comp in enumerate(components):
        if tracker is not None:
            tracker.instance = ci
        comp.exit_initialization()
    next_progress = _time.perf_counter() + 1.0
    k0 = 0
    while k0 <= n:
        k1 = min(k0 + CHUNK, n + 1)
        if bindings and k0 > 0:
            chunk = profile_chunk(k0)
        try:
            call(k0, k1, chunk, k0, 0)
        except TerminationRequested as e:
            terminated = e
            break
        last = min(k1 - 1, n - 1)
        if progress is not None and _time.perf_counter() > next_progress and k1 <= n:
            progress(grid.start + last * grid.step)
            next_progress = _time.perf_counter() + 1.0
        k0 = k1
    r = int(s.rec_pos)
    if terminated is not None:
        # end at t_k, the last consistent communication point: values still hold it
        k = int(s.err.step)
        if r == 0 or rec_k[r - 1] != k:
            rec_k = rec_k.copy()
            rec_k[r] = k
            data[r] = values[slots] * si_a + si_b
            loop_iter[r] = iterations[:n_loops]
            loop_res[r] = residuals[:n_loops]
            node_res[r] = node_residuals(wired, values)
            r += 1
    else:
        t_end = (grid.start + (n - 1) * grid.step) + grid.step
        for comp in components:
            comp._time = t_end
        assert r == n_rec
    return build_result(
        wired, grid, rec_k[:r], data[:r], loop_iter[:r], loop_res[:r], node_res[:r],
        wall_time=0.0, terminated=terminated, engine={"name": "native"}, si=True,
    )


class _InputsStruct(ctypes.Structure):
    """Mirror of ``vk_inputs`` in vib_kernel.c (every field 8 bytes; checked at load)."""

    _fields_ = [
        ("width", _i64), ("src", _p), ("lo", _f64), ("hi", _f64),
        ("n_groups", _i64), ("groups", _p), ("knots", _p), ("nus", _p), ("coefs", _p),
        ("member_q", _p), ("member_col", _p),
        ("n_holds", _i64), ("hold_t", _p), ("hold_v", _p), ("hold_n", _p), ("hold_col", _p),
    ]


def _pointers(arrays: Sequence[FloatArray]) -> Any:
    return (_p * max(len(arrays), 1))(*[a.ctypes.data for a in arrays])


@dataclass(frozen=True, slots=True)
class _InputPlan:
    """How ``vk_profile_inputs`` computes a chunk of profile inputs (built once per run).

    ``channels``: the channels the kernel evaluates (whole-series splines and ``hold``
    samples); ``own``: the (column, channel, derivative) that ``profile.evaluate`` computes
    (the first binding of each other (channel, derivative)); ``struct`` points into
    ``keep`` (the arrays it refers to, kept alive with it).
    """

    channels: frozenset[str]
    own: tuple[tuple[int, str, int], ...]
    struct: _InputsStruct
    keep: tuple[Any, ...]
    n_state: int


def _native_splines(kernel: Kernel, profile: ProfileLike | None,
                    bindings: Sequence[Any]) -> _InputPlan | None:
    """The plan of the profile inputs the kernel evaluates: the whole-series B-splines
    (knots, coefficients, degree) of the bound channels of a :class:`vib.profile.Profile`,
    grouped by knot vector and degree (one group computes its B-splines once per time for
    all its channels), and the ``hold`` channels (sample times and samples); None when there
    are none or the kernel cannot evaluate splines (``vk_bspline`` failed its self-check,
    :func:`_self_check_bspline`, made on first use: then ``vk_profile_inputs``, which shares
    its code, is not used either)."""
    if profile is None:
        return None
    from vib.profile import Profile  # vib.profile imports scipy lazily; so does this

    if kernel.inputs is None or not isinstance(profile, Profile) or kernel.bspline is None:
        return None
    curves = getattr(profile, "_curves", {})
    splines: dict[str, tuple[FloatArray, FloatArray, int]] = {}
    holds: dict[str, tuple[FloatArray, FloatArray]] = {}
    for binding in bindings:
        curve = curves.get(binding.channel)
        if curve is None or binding.channel in splines or binding.channel in holds:
            continue
        if curve.treatment == "hold":
            times = np.ascontiguousarray(curve.times, dtype=np.float64)
            held = np.ascontiguousarray(curve.values, dtype=np.float64)
            if times.ndim == 1 and times.size >= 1 and held.shape == times.shape:
                holds[binding.channel] = (times, held)
            continue
        spline = getattr(curve, "spline", None)
        if spline is None or curve.treatment not in ("interpolate", "smooth"):
            continue
        c = np.asarray(spline.c)
        if c.ndim != 1 or c.dtype != np.float64 or spline.k != curve.degree or not 0 <= spline.k <= 31:
            continue
        t = np.ascontiguousarray(spline.t, dtype=np.float64)
        if t.size - spline.k - 1 != c.size or t.size < 2 * spline.k + 2:
            continue
        splines[binding.channel] = (t, np.ascontiguousarray(c), int(spline.k))
    if not splines and not holds:
        return None

    src: list[int] = []
    first: dict[tuple[str, int], int] = {}
    own: list[tuple[int, str, int]] = []
    # group -> (knots, degree, derivatives, members (coefficients, derivative, column))
    groups: list[tuple[FloatArray, int, list[int], list[tuple[FloatArray, int, int]]]] = []
    hold_cols: list[tuple[FloatArray, FloatArray, int]] = []
    for j, binding in enumerate(bindings):
        key = (binding.channel, binding.derivative)
        if key in first:
            src.append(first[key])
            continue
        first[key] = j
        src.append(j)
        found = splines.get(binding.channel)
        if binding.channel in holds and binding.derivative == 0:
            hold_cols.append((*holds[binding.channel], j))
        elif found is not None and binding.derivative <= found[2]:
            t, c, k = found
            group = next((g for g in groups if g[1] == k and g[0].size == t.size
                          and (g[0] is t or np.array_equal(g[0], t))), None)
            if group is None:
                group = (t, k, [], [])
                groups.append(group)
            if binding.derivative not in group[2]:
                group[2].append(binding.derivative)
            group[3].append((c, binding.derivative, j))
        else:
            own.append((j, binding.channel, binding.derivative))
    rows: list[list[int]] = []
    nus: list[int] = []
    member_q: list[int] = []
    member_col: list[int] = []
    coefs: list[FloatArray] = []
    for t, k, derivs, members in groups:
        rows.append([t.size, k, len(nus), len(derivs), len(coefs), len(members)])
        nus += derivs
        for c, d, j in members:
            coefs.append(c)
            member_q.append(derivs.index(d))
            member_col.append(j)
    keep: list[Any] = [np.array(src, dtype=np.int64),
                       np.array(rows or [[0] * 6], dtype=np.int64),
                       np.array(nus or [0], dtype=np.int64),
                       np.array(member_q or [0], dtype=np.int64),
                       np.array(member_col or [0], dtype=np.int64),
                       np.array([h[0].size for h in hold_cols] or [0], dtype=np.int64),
                       np.array([h[2] for h in hold_cols] or [0], dtype=np.int64)]
    knots = _pointers([g[0] for g in groups])
    coef_ptrs = _pointers(coefs)
    hold_t = _pointers([h[0] for h in hold_cols])
    hold_v = _pointers([h[1] for h in hold_cols])
    keep += [knots, coef_ptrs, hold_t, hold_v, [g[0] for g in groups], coefs, hold_cols]
    st = _InputsStruct()
    st.width, st.src = len(bindings), _ptr(keep[0])
    st.lo, st.hi = profile.start, profile.stop
    st.n_groups, st.groups, st.nus = len(groups), _ptr(keep[1]), _ptr(keep[2])
    st.knots, st.coefs = ctypes.cast(knots, _p).value, ctypes.cast(coef_ptrs, _p).value
    st.member_q, st.member_col = _ptr(keep[3]), _ptr(keep[4])
    st.n_holds, st.hold_n, st.hold_col = len(hold_cols), _ptr(keep[5]), _ptr(keep[6])
    st.hold_t, st.hold_v = ctypes.cast(hold_t, _p).value, ctypes.cast(hold_v, _p).value
    return _InputPlan(frozenset(splines) | frozenset(holds), tuple(own), st, tuple(keep),
                      len(groups) + len(hold_cols))


def _native_inputs(kernel: Kernel, profile: ProfileLike, bindings: Sequence[Any],
                   plan: _InputPlan, times: FloatArray, a: FloatArray,
                   b: FloatArray, out: FloatArray | None = None) -> FloatArray:
    """:func:`vib.stepping.profile_inputs` with the splines and held samples evaluated, the
    duplicate columns copied and every column scaled by ``vk_profile_inputs`` in one call
    (``times`` inside the profile: nothing is clipped, no derivative zeroed outside), the
    other channels by ``profile.evaluate``; the same bits. ``out``: a C-contiguous
    ``(len(times), len(bindings))`` array to fill (default a new one)."""
    if out is None:
        out = np.empty((len(times), len(bindings)))
    assert out.shape == (len(times), len(bindings))
    assert out.flags.c_contiguous
    times = np.ascontiguousarray(times, dtype=np.float64)
    a = np.ascontiguousarray(a, dtype=np.float64)
    b = np.ascontiguousarray(b, dtype=np.float64)
    assert a.shape == b.shape == (len(bindings),)
    curves = getattr(profile, "_curves", {})
    for j, channel, derivative in plan.own:
        curve = curves.get(channel)
        if curve is None:
            out[:, j] = profile.evaluate(channel, times, derivative)
        else:
            # what profile.evaluate computes for finite times inside [start, stop] (its
            # checks pass and its clip changes no time): the curve at these times
            out[:, j] = curve(times, derivative)
    state = np.zeros(max(plan.n_state, 1), dtype=np.int64)
    kernel.inputs(ctypes.byref(plan.struct), times.ctypes.data, len(times), a.ctypes.data,
                  b.ctypes.data, out.ctypes.data, state.ctypes.data)
    return out


def _raise(
    err: _Error,
    wired: WiredSystem,
    grid: Grid,
    components: Sequence[FMUComponent],
    values: FloatArray,
    loop_r: FloatArray,
    plan: _Plan,
) -> None:
    """Raise what the Python path raises for the kernel's error record."""
    k = int(err.step)
    t = grid.start + k * grid.step
    code = int(err.code)
    if code in (_VK_FMU_STATUS, _VK_FMU_TERMINATE):
        comp = components[int(err.component)]
        function = _FN_NAMES[comp.info.major][int(err.function)]
        if int(err.function) == 2:
            comp._time = t  # do_step sets the time before the call
        else:
            # the time do_step left (t_{k-1} + h), or the start time before any step
            comp._time = grid.start if k == 0 else (grid.start + (k - 1) * grid.step) + grid.step
        if code == _VK_FMU_TERMINATE:
            raise TerminationRequested(comp.name, t, float(err.fmu_time), comp.last_log())
        if int(err.function) == 2 and int(err.status) == 2:
            comp.check_terminated(t, grid.step)  # FMI 2: Discard + fmi2Terminated
        raise comp._fail(function, int(err.status))
    if code == _VK_NONFINITE:
        # err.loop: -1 for the point's check of every slot, else the loop whose residual was
        # NaN/inf (checked as the Python path checks it)
        li = int(err.loop)
        check_finite(wired, values if li < 0 else wired.loops[li].residual_values(values), t)
        msg = f"internal error: the kernel reported a non-finite value at t={t} but none was found"
        raise AssertionError(msg)
    li = int(err.loop)
    lp = wired.loops[li]
    row = plan.loops[li]
    r = loop_r[row[5]: row[5] + row[0]]
    norm = float(np.max(np.abs(r)))
    iterations = int(err.iterations)
    if code == _VK_LOOP_MAXITER:
        raise AlgebraicLoopError(
            lp.name, t, norm, iterations,
            detail=f"tear variables {', '.join(wired.slot_names[int(x)] for x in lp.tear)}",
        )
    if code == _VK_LOOP_SINGULAR:
        raise AlgebraicLoopError(lp.name, t, norm, iterations, detail="singular Jacobian")
    if code == _VK_LOOP_NONFINITE:
        raise AlgebraicLoopError(lp.name, t, norm, iterations, detail="non-finite Newton step")
    msg = f"internal error: unknown kernel return code {code}"
    raise AssertionError(msg)
