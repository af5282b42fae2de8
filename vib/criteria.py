"""Stage 6, power criteria: recorded power signals -> energy, average, filtered and peak power.

Input: sampled signals (a time vector and one power vector per probe, as recorded in a
``RunResult``); output: :class:`PowerCriteria` per signal and the ``summary.json`` dictionary of
:func:`criteria_summary`. Pure numpy/scipy post-processing: no I/O, no FMUs.

Definitions (seed §4, implemented exactly). For a power signal P(t) on [t0, te] and a window
T in (0, te - t0]:

- energy         E(t) = ∫_{t0}^{t} P dτ, E(t0) = 0                            [J]
- average power  P_avg = E(te) / (te - t0)                                     [W]
- filtered power P_f(t) = (E(t) - E(t - T)) / T,  t in [t0 + T, te]            [W]
- peak power     P_peak = max_{t in [t0 + T, te]} P_f(t), and the time where it occurs.

Between samples P is a stated interpolant: ``"linear"`` (default) is the piecewise linear
interpolant through the samples; ``"cubic"`` is the C2 cubic spline through the samples with
not-a-knot end conditions (:class:`scipy.interpolate.CubicSpline`), for a caller who knows the
signal is smooth. Everything below is exact for that interpolant, up to round-off:

- E is the closed-form integral of the interpolant, piece by piece.
- The maximum of P_f is located like the seed's state events, without sampling: P_f is C1 with
  dP_f/dt = (P(t) - P(t - T)) / T, so on [t0 + T, te] the candidates are the sub-intervals'
  ends on the merged breakpoints {t_i} ∪ {t_i + T} (where P(t) or P(t - T) changes polynomial
  piece), which include both ends t0 + T and te, plus the roots of g(t) = P(t) - P(t - T)
  inside each sub-interval where g changes sign from + to - (a local maximum). On a
  sub-interval g is one polynomial: linear interpolation gives a line (its root in closed
  form), the cubic spline a cubic, which is split at the roots of g' (closed form) into at
  most three monotone pieces whose sign changes are solved by a bracketed Newton iteration
  (bisection fallback) to round-off. P_f is evaluated exactly at every candidate and the
  largest value is the peak; the largest grid sample is never reported as the peak. For
  T = te - t0 the only candidate is te and P_peak = P_avg to round-off.

Precision on long runs. P_f = (E(t) - E(t - T)) / T subtracts two large nearly equal numbers:
for 8 h at 1 ms (3e7 samples) a plain ``cumsum`` of the piece integrals loses about
log10(E / (P T)) digits to the subtraction plus the drift of a 3e7-term recursive sum. Here
E at the samples is stored as an unevaluated double-double sum (hi + lo): the piece integrals
are summed with ``cumsum`` inside blocks of 256 pieces and the block totals are combined with
an error-free (TwoSum) prefix scan, so E(t) - E(t - T) is formed from exact differences of the
hi parts, the lo parts and the local in-piece integrals. The error of a window integral is
then a few ulps of the window integral plus at most about 256 ulps of the block partial sums
it touches, independent of the run length (``tests/test_criteria.py`` checks 1e-13 relative
on an 8 h run against the closed form).

``summary.json`` schema (produced by :func:`criteria_summary`; every number a JSON float; the
typed models are :class:`vib.contract.Criteria` and the fields of :class:`vib.contract.RunSummary`):

.. code-block:: text

    {
      "interpolation": "linear" | "cubic",
      "start_s": t0, "stop_s": te,                     # the run interval [s]
      "criteria": {                                    # one entry per power probe
        "<probe>": {"energy_J": E(te), "average_W": P_avg, "peak_W": P_peak,
                    "peak_time_s": t at P_peak, "window_s": T,
                    "domain": "electric" | "mechanical" | "hydraulic" | "pneumatic"}
      },
      "domains": {                                     # only domains that have probes
        "<domain>": {"energy_J", "average_W", "peak_W", "peak_time_s", "window_s",
                     "probes": [probe names]}
      },
      "total": {"energy_J", "average_W", "peak_W", "peak_time_s", "window_s",
                "probes": [probe names]} | null,       # null when there are no probes
      "fuel": {"delta_kg": ∫ Δṁ_fuel dt,
               "baseline_kg": ∫ ṁ_fuel,baseline dt | null,
               "delta_percent": 100 · delta_kg / baseline_kg | null} | null
    }

A domain's criteria are those of the summed power of its probes (the peak of a sum is not the
sum of the peaks), with the window of its probes if they share one, else the smallest of their
windows. "total" is the non-propulsive power: the sum of every probe's power, with the smallest
window of all probes. It is a plain sum, so the probes must not overlap (e.g. do not probe both
a load's electric power and the generator shaft power that feeds it). "fuel" is null when no
fuel-flow increase is given; its baseline entries are null when no baseline fuel flow is given.
Power sign: positive power is drawn from upstream (load convention).

References
----------
Seed paper §4 "Power criteria": the definitions of P_Average, P_Filtered and P_Peak, the energy
function E(t), and the maximum located at the zero crossings of dP_Filtered/dt with both
interval ends included (Figures 8-9).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import get_args

import numpy as np
import numpy.typing as npt
from numpy.typing import NDArray

from vib.errors import CriteriaError
from vib.literals import Domain, Interpolation

__all__ = [
    "DOMAINS",
    "Domain",
    "Interpolation",
    "PowerCriteria",
    "criteria_summary",
    "energy_curve",
    "filtered_power",
    "fuel_delta",
    "fuel_delta_relative",
    "power_criteria",
    "running_peak",
]


DOMAINS: tuple[str, ...] = get_args(Domain)
_INTERPOLATIONS: tuple[str, ...] = get_args(Interpolation)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

# Pieces per block of the compensated prefix sum: the in-block cumsum error is at most about
# _BLOCK ulps of a block partial sum, whatever the run length.
_BLOCK = 256
# Sub-intervals handled per vectorised pass of the peak search (bounds the temporaries).
_CHUNK = 1 << 18
_NEWTON_MAX_ITER = 200
# A window longer than the run by this relative amount is taken as the whole run (round-off
# of a caller's te - t0).
_WINDOW_SLACK = 8.0 * np.finfo(np.float64).eps


@dataclass(frozen=True, slots=True)
class PowerCriteria:
    """Criteria of one power signal over its run [start, stop] (seed §4).

    Attributes
    ----------
    energy : float
        E(te) = ∫_{t0}^{te} P dt [J].
    average : float
        P_avg = E(te) / (te - t0) [W].
    peak : float
        P_peak = max of P_f(t) over [t0 + T, te] [W].
    peak_time : float
        Time t [s] at which P_f(t) = P_peak (the earliest candidate if P_f is flat there).
    window : float
        Window T of the moving average [s].
    start, stop : float
        t0 and te [s].
    interpolation : str
        The interpolant between samples: ``"linear"`` or ``"cubic"``.
    """

    energy: float
    average: float
    peak: float
    peak_time: float
    window: float
    start: float
    stop: float
    interpolation: str

    def as_dict(self) -> dict[str, float | str]:
        """Return the criteria with unit-suffixed keys, JSON-serialisable."""
        return {
            "energy_J": self.energy,
            "average_W": self.average,
            "peak_W": self.peak,
            "peak_time_s": self.peak_time,
            "window_s": self.window,
            "start_s": self.start,
            "stop_s": self.stop,
            "interpolation": self.interpolation,
        }


# --------------------------------------------------------------------------------------------
# Input checks


def _as_series(values: npt.ArrayLike, name: str) -> FloatArray:
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as e:
        msg = f"{name}: cannot be read as an array of numbers ({e})"
        raise CriteriaError(msg) from e
    if array.ndim != 1:
        msg = f"{name}: expected a one-dimensional array, got shape {array.shape}"
        raise CriteriaError(msg)
    bad = ~np.isfinite(array)
    if bad.any():
        k = int(np.argmax(bad))
        msg = f"{name}[{k}] = {array[k]}: every sample must be finite"
        raise CriteriaError(msg)
    return array


def _check_time(time: npt.ArrayLike) -> FloatArray:
    t = _as_series(time, "time")
    if t.size < 2:
        msg = f"time: need at least two samples, got {t.size}"
        raise CriteriaError(msg)
    step = np.diff(t)
    bad = step <= 0.0
    if bad.any():
        k = int(np.argmax(bad)) + 1
        kind = "duplicate" if step[k - 1] == 0.0 else "decreasing"
        msg = (
            f"time must be strictly increasing: time[{k}] = {float(t[k])!r} is not greater than "
            f"time[{k - 1}] = {float(t[k - 1])!r} ({kind})"
        )
        raise CriteriaError(msg)
    return t


def _check_signal(time: FloatArray, values: npt.ArrayLike, name: str) -> FloatArray:
    v = _as_series(values, name)
    if v.size != time.size:
        msg = f"{name}: has {v.size} samples but time has {time.size}"
        raise CriteriaError(msg)
    return v


def _check_interpolation(interpolation: str) -> None:
    if interpolation not in _INTERPOLATIONS:
        msg = f"unknown interpolation {interpolation!r}, expected 'linear' or 'cubic'"
        raise CriteriaError(msg)


def _check_window(window: float, t0: float, te: float) -> float:
    try:
        T = float(window)
    except (TypeError, ValueError) as e:
        msg = f"window: expected a number of seconds, got {window!r}"
        raise CriteriaError(msg) from e
    span = te - t0
    if not np.isfinite(T) or T <= 0.0:
        msg = f"window must be a finite number > 0 s, got {T!r} s"
        raise CriteriaError(msg)
    if T > span:  # noqa: SIM300 - T is the window, not a constant
        if T <= span * (1.0 + _WINDOW_SLACK):  # noqa: SIM300
            return span
        msg = (
            f"window {T!r} s is longer than the run, {span!r} s (from t0 = {t0!r} s "
            f"to te = {te!r} s)"
        )
        raise CriteriaError(msg)
    return T


# --------------------------------------------------------------------------------------------
# The interpolant and its exact, compensated integral


@dataclass(frozen=True, slots=True)
class _Interpolant:
    """Piecewise polynomial P through the samples and its energy at the samples.

    On piece i, t in [time[i], time[i+1]]: P(t) = sum_k coef[k][i] * x**(d-k), x = t - time[i],
    highest power first (d = 1 linear, d = 3 cubic). E at sample i is e_hi[i] + e_lo[i]
    (double-double).
    """

    time: FloatArray
    coef: tuple[FloatArray, ...]
    e_hi: FloatArray
    e_lo: FloatArray

    @property
    def degree(self) -> int:
        return len(self.coef) - 1


def _two_sum(a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Return s = fl(a + b) and the exact error e with a + b = s + e (Knuth's TwoSum)."""
    s = a + b
    bb = s - a
    e = (a - (s - bb)) + (b - bb)
    return s, e


def _dd_inclusive_scan(x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Return the prefix sums of x as double-doubles (hi, lo), by a Hillis-Steele scan."""
    hi = x.copy()
    lo = np.zeros_like(x)
    d = 1
    while d < x.size:
        s, e = _two_sum(hi[d:], hi[:-d])
        e += lo[d:] + lo[:-d]
        s2 = s + e
        lo[d:] = e - (s2 - s)
        hi[d:] = s2
        d *= 2
    return hi, lo


def _compensated_prefix(q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Return E_k = sum(q[:k]) for k = 0..len(q) as double-doubles (hi, lo), E_0 = 0."""
    m = q.size
    nb = -(-m // _BLOCK)
    blocks = np.zeros(nb * _BLOCK)
    blocks[:m] = q
    local = np.cumsum(blocks.reshape(nb, _BLOCK), axis=1)
    s_hi, s_lo = _dd_inclusive_scan(local[:, -1].copy())
    # exclusive block offsets
    off_hi = np.concatenate(([0.0], s_hi[:-1]))
    off_lo = np.concatenate(([0.0], s_lo[:-1]))
    s, e = _two_sum(np.broadcast_to(off_hi[:, None], local.shape), local)
    e += off_lo[:, None]
    hi = s + e
    lo = e - (hi - s)
    e_hi = np.empty(m + 1)
    e_lo = np.empty(m + 1)
    e_hi[0] = 0.0
    e_lo[0] = 0.0
    e_hi[1:] = hi.reshape(-1)[:m]
    e_lo[1:] = lo.reshape(-1)[:m]
    return e_hi, e_lo


def _build(time: FloatArray, values: FloatArray, interpolation: str) -> _Interpolant:
    h = np.diff(time)
    coef: tuple[FloatArray, ...]
    if interpolation == "linear":
        coef = (np.diff(values) / h, values[:-1])
        # trapezoid: the exact integral of the linear piece
        q = 0.5 * h * (values[:-1] + values[1:])
    else:
        # imported here: a linear run (vib run's default) needs no scipy
        from scipy.interpolate import CubicSpline

        c = CubicSpline(time, values, bc_type="not-a-knot").c
        coef = (c[0], c[1], c[2], c[3])
        q = _antiderivative_values(coef, None, h)
    e_hi, e_lo = _compensated_prefix(q)
    return _Interpolant(time=time, coef=coef, e_hi=e_hi, e_lo=e_lo)


def _gather(coef: tuple[FloatArray, ...], idx: IntArray | None) -> tuple[FloatArray, ...]:
    return coef if idx is None else tuple(c[idx] for c in coef)


def _antiderivative_values(
    coef: tuple[FloatArray, ...], idx: IntArray | None, x: FloatArray
) -> FloatArray:
    """∫_0^x P_i(y) dy on pieces idx, in closed form (Horner on c_k x^(k+1) / (k+1))."""
    cs = _gather(coef, idx)
    d = len(cs) - 1
    out = cs[0] * (x / (d + 1))
    for k, c in enumerate(cs[1:], start=1):
        out = (out + c / (d + 1 - k)) * x
    return out


def _window_integral(
    model: _Interpolant, i: IntArray, xi: FloatArray, j: IntArray, xj: FloatArray
) -> FloatArray:
    """∫_{t_j + xj}^{t_i + xi} P dt = E(t) - E(t - T), without cancellation of the large E."""
    return (model.e_hi[i] - model.e_hi[j]) + (
        (model.e_lo[i] - model.e_lo[j])
        + (_antiderivative_values(model.coef, i, xi) - _antiderivative_values(model.coef, j, xj))
    )


def _piece_of(time: FloatArray, t: FloatArray) -> IntArray:
    idx: IntArray = np.searchsorted(time, t, side="right") - 1
    return np.clip(idx, 0, time.size - 2)


def _filtered_at(model: _Interpolant, window: float, t: FloatArray) -> FloatArray:
    """P_f at arbitrary times t in [t0 + T, te]."""
    time = model.time
    lag = np.maximum(t - window, time[0])
    i = _piece_of(time, t)
    j = _piece_of(time, lag)
    return _window_integral(model, i, t - time[i], j, lag - time[j]) / window


# --------------------------------------------------------------------------------------------
# The exact peak search


@dataclass(frozen=True, slots=True)
class _Breakpoints:
    """Merged breakpoints u_0 = t0 + T < ... < u_K = te, and the pieces on [u_k, u_k+1].

    ``is_a[k-1]`` tells whether interior point u_k is a sample time (P(t) changes piece) or a
    shifted sample time t_j + T (P(t - T) changes piece).
    """

    points: FloatArray
    is_a: NDArray[np.bool_]
    i_start: int
    j_start: int


def _breakpoints(time: FloatArray, window: float) -> _Breakpoints:
    n = time.size
    te = float(time[-1])
    s = min(float(time[0]) + window, te)
    if s >= te:
        # T = te - t0: P_f is defined at te only
        return _Breakpoints(points=time[-1:], is_a=np.zeros(0, dtype=bool), i_start=0, j_start=0)
    ia = int(np.searchsorted(time, s, side="right"))
    a = time[ia : n - 1]
    shifted = time[:-1] + window
    mask = (shifted > s) & (shifted < te)
    if mask.any():
        ja = int(np.argmax(mask))
        b = shifted[mask]
        j_start = ja - 1
    else:
        b = shifted[:0]
        mid = 0.5 * (s + te) - window
        j_start = int(np.clip(np.searchsorted(time, mid, side="right") - 1, 0, n - 2))
    both = np.concatenate((a, b))
    # two sorted runs: the stable sort (timsort) merges them in linear time, sample times first
    order = np.argsort(both, kind="stable")
    interior = both[order]
    points = np.concatenate(([s], interior, [te]))
    return _Breakpoints(
        points=points,
        is_a=order < a.size,
        i_start=min(max(ia - 1, 0), n - 2),
        j_start=min(max(j_start, 0), n - 2),
    )


def _shift(coef: tuple[FloatArray, ...], delta: FloatArray) -> tuple[FloatArray, ...]:
    """Coefficients of x -> P(delta + x), highest power first (Taylor shift)."""
    if len(coef) == 2:
        c1, c0 = coef
        return c1, c0 + c1 * delta
    a, b, c, d = coef
    return (
        a,
        b + 3.0 * a * delta,
        c + delta * (2.0 * b + 3.0 * a * delta),
        d + delta * (c + delta * (b + a * delta)),
    )


def _cubic(g: tuple[FloatArray, ...], x: FloatArray) -> FloatArray:
    a, b, c, d = g
    return ((a * x + b) * x + c) * x + d


def _newton_bracketed(
    g: tuple[FloatArray, ...], lo: FloatArray, hi: FloatArray, scale: FloatArray
) -> FloatArray:
    """Root of the cubic g in (lo, hi] with g(lo) > 0 >= g(hi), g monotone there, to round-off.

    Newton steps, replaced by bisection whenever a step leaves the bracket; vectorised over
    all brackets, each finishing when its step is below a few ulps of ``scale``.
    """
    a, b, c, d = g
    x = 0.5 * (lo + hi)
    out = np.empty_like(x)
    act = np.arange(x.size)
    tol = 4.0 * np.finfo(np.float64).eps * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(_NEWTON_MAX_ITER):
            if act.size == 0:
                break
            ga = a[act], b[act], c[act], d[act]
            xa = x[act]
            gx = _cubic(ga, xa)
            dg = (3.0 * ga[0] * xa + 2.0 * ga[1]) * xa + ga[2]
            pos = gx > 0.0
            lo_a = np.where(pos, xa, lo[act])
            hi_a = np.where(pos, hi[act], xa)
            lo[act] = lo_a
            hi[act] = hi_a
            xn = xa - gx / dg
            outside = ~((xn > lo_a) & (xn < hi_a))
            xn = np.where(outside, 0.5 * (lo_a + hi_a), xn)
            done = (np.abs(xn - xa) <= tol[act]) | (gx == 0.0) | (hi_a - lo_a <= tol[act])
            x[act] = xn
            out[act[done]] = np.where(gx[done] == 0.0, xa[done], xn[done])
            act = act[~done]
        out[act] = x[act]
    return out


def _interior_maxima(
    degree: int, g: tuple[FloatArray, ...], length: FloatArray
) -> tuple[IntArray, FloatArray]:
    """Roots x in (0, L] of g on each sub-interval where g falls through zero (maxima of P_f).

    Returns the sub-interval index and the local coordinate of each root.
    """
    if degree == 1:
        slope, g0 = g
        g1 = g0 + slope * length
        sel = np.flatnonzero((g0 > 0.0) & (g1 <= 0.0))
        # g0 > 0 >= g1 makes g0 - g1 > 0: the line's root, inside the sub-interval
        x = length[sel] * (g0[sel] / (g0[sel] - g1[sel]))
        return sel, np.minimum(x, length[sel])
    a, b, c, _ = g
    # critical points of g: roots of 3a x^2 + 2b x + c, numerically stable quadratic formula
    qa, qb, qc = 3.0 * a, 2.0 * b, c
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = qb * qb - 4.0 * qa * qc
        sq = np.sqrt(np.maximum(disc, 0.0))
        q = -0.5 * (qb + np.copysign(sq, qb))
        quad = (qa != 0.0) & (disc >= 0.0)
        r1 = np.where(quad, q / qa, np.where(qb != 0.0, -qc / qb, 0.0))
        r2 = np.where(quad, np.where(q != 0.0, qc / q, r1), r1)
    r1 = np.clip(np.where(np.isfinite(r1), r1, 0.0), 0.0, length)
    r2 = np.clip(np.where(np.isfinite(r2), r2, 0.0), 0.0, length)
    ends = (np.zeros_like(length), np.minimum(r1, r2), np.maximum(r1, r2), length)
    values = [_cubic(g, e) for e in ends]
    subs: list[IntArray] = []
    roots: list[FloatArray] = []
    for seg in range(3):
        sel = np.flatnonzero((values[seg] > 0.0) & (values[seg + 1] <= 0.0))
        if sel.size == 0:
            continue
        gs = tuple(coef[sel] for coef in g)
        x = _newton_bracketed(gs, ends[seg][sel].copy(), ends[seg + 1][sel].copy(), length[sel])
        subs.append(sel)
        roots.append(x)
    if not subs:
        return np.zeros(0, dtype=np.intp), np.zeros(0)
    return np.concatenate(subs), np.concatenate(roots)


def _search(
    model: _Interpolant, window: float, *, collect: bool
) -> tuple[float, float, FloatArray | None, FloatArray | None]:
    """Return (peak time, peak P_f) and, if ``collect``, every candidate (times, P_f) sorted."""
    time = model.time
    te = float(time[-1])
    bp = _breakpoints(time, window)
    u_all = bp.points
    n_sub = u_all.size - 1
    best_t = te
    best_v = float(_filtered_at(model, window, np.array([te]))[0])
    all_t: list[FloatArray] = []
    all_v: list[FloatArray] = []
    i_off = bp.i_start
    j_off = bp.j_start
    for k0 in range(0, n_sub, _CHUNK):
        k1 = min(k0 + _CHUNK, n_sub)
        # pieces on sub-interval k: one more piece per sample (A) or shifted sample (B) passed
        labels = bp.is_a[max(k0 - 1, 0) : k1 - 1]
        count_a = np.cumsum(labels)
        count_b = np.cumsum(~labels)
        if k0 == 0:
            count_a = np.concatenate(([0], count_a))
            count_b = np.concatenate(([0], count_b))
        i = (i_off + count_a).astype(np.intp)
        j = (j_off + count_b).astype(np.intp)
        i_off = int(i[-1])
        j_off = int(j[-1])
        u = u_all[k0:k1]
        length = u_all[k0 + 1 : k1 + 1] - u
        di = u - time[i]
        dj = (u - window) - time[j]
        g = tuple(
            pi - pj
            for pi, pj in zip(
                _shift(_gather(model.coef, i), di), _shift(_gather(model.coef, j), dj), strict=True
            )
        )
        sub, x = _interior_maxima(model.degree, g, length)
        t_cand = np.concatenate((u, u[sub] + x))
        ic = np.concatenate((i, i[sub]))
        jc = np.concatenate((j, j[sub]))
        xi = np.concatenate((di, di[sub] + x))
        xj = np.concatenate((dj, dj[sub] + x))
        v_cand = _window_integral(model, ic, xi, jc, xj) / window
        k = int(np.argmax(v_cand))
        if v_cand[k] > best_v or (v_cand[k] == best_v and t_cand[k] < best_t):
            best_v = float(v_cand[k])
            best_t = float(t_cand[k])
        if collect:
            order = np.argsort(t_cand, kind="stable")
            all_t.append(t_cand[order])
            all_v.append(v_cand[order])
    if not collect:
        return best_t, best_v, None, None
    all_t.append(np.array([te]))
    all_v.append(_filtered_at(model, window, np.array([te])))
    return best_t, best_v, np.concatenate(all_t), np.concatenate(all_v)


# --------------------------------------------------------------------------------------------
# Public API


def _prepare(
    time: npt.ArrayLike, power: npt.ArrayLike, interpolation: str, name: str = "power"
) -> _Interpolant:
    _check_interpolation(interpolation)
    t = _check_time(time)
    p = _check_signal(t, power, name)
    return _build(t, p, interpolation)


def energy_curve(
    time: npt.ArrayLike, power: npt.ArrayLike, *, interpolation: Interpolation = "linear"
) -> FloatArray:
    """Return the energy E(t_k) = ∫_{t0}^{t_k} P dt at the samples (seed §4).

    Parameters
    ----------
    time : array_like, shape (n,)
        Sample times [s], strictly increasing, n >= 2.
    power : array_like, shape (n,)
        Power samples [W].
    interpolation : {"linear", "cubic"}
        Interpolant of P between samples.

    Returns
    -------
    ndarray, shape (n,)
        E at every sample [J], E[0] = 0: the exact integral of the interpolant, summed with
        the compensated prefix sum described in the module docstring.

    Raises
    ------
    CriteriaError
        On bad input (see :func:`power_criteria`).
    """
    model = _prepare(time, power, interpolation)
    return model.e_hi + model.e_lo


def filtered_power(
    time: npt.ArrayLike,
    power: npt.ArrayLike,
    window: float,
    *,
    interpolation: Interpolation = "linear",
    at: npt.ArrayLike | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Return the continuously moving average P_f(t) = (E(t) - E(t - T)) / T (seed §4).

    Parameters
    ----------
    time, power : array_like, shape (n,)
        Sample times [s] (strictly increasing) and power [W].
    window : float
        T [s], 0 < T <= te - t0.
    interpolation : {"linear", "cubic"}
        Interpolant of P between samples.
    at : array_like, optional
        Times [s] in [t0 + T, te] at which to evaluate P_f exactly. By default: t0 + T and
        every sample time after it.

    Returns
    -------
    t : ndarray
        The evaluation times [s].
    p_f : ndarray
        P_f at those times [W], exact for the interpolant.

    Raises
    ------
    CriteriaError
        On bad input (see :func:`power_criteria`), or if a time in ``at`` is outside
        [t0 + T, te] or not finite.
    """
    model = _prepare(time, power, interpolation)
    t = model.time
    T = _check_window(window, float(t[0]), float(t[-1]))
    s = min(float(t[0]) + T, float(t[-1]))
    if at is None:
        points = np.concatenate(([s], t[t > s]))
    else:
        points = _as_series(np.ravel(at) if np.ndim(at) == 0 else at, "at")
        outside = (points < s) | (points > t[-1])
        if outside.any():
            k = int(np.argmax(outside))
            msg = (
                f"at[{k}] = {float(points[k])!r} s is outside [t0 + T, te] = "
                f"[{s!r}, {float(t[-1])!r}] s, where the filtered power is defined"
            )
            raise CriteriaError(msg)
    return points, _filtered_at(model, T, points)


def running_peak(
    time: npt.ArrayLike,
    power: npt.ArrayLike,
    window: float,
    *,
    interpolation: Interpolation = "linear",
) -> tuple[FloatArray, FloatArray]:
    """Return max_{t0+T <= τ <= t} P_f(τ) at every peak candidate t, for plots.

    As the seed warns, this intermediate value is the peak power only at t = te: a later part
    of the run can still raise it.

    Parameters
    ----------
    time, power : array_like, shape (n,)
        Sample times [s] (strictly increasing) and power [W].
    window : float
        T [s], 0 < T <= te - t0.
    interpolation : {"linear", "cubic"}
        Interpolant of P between samples.

    Returns
    -------
    t : ndarray
        Every candidate time [s] of the exact peak search (the merged breakpoints, including
        t0 + T and te, and the interior maxima of P_f), increasing.
    peak : ndarray
        The running maximum of P_f at those times [W]; ``peak[-1]`` is P_peak.

    Raises
    ------
    CriteriaError
        On bad input (see :func:`power_criteria`).
    """
    model = _prepare(time, power, interpolation)
    T = _check_window(window, float(model.time[0]), float(model.time[-1]))
    _, _, t_cand, v_cand = _search(model, T, collect=True)
    assert t_cand is not None
    assert v_cand is not None
    return t_cand, np.maximum.accumulate(v_cand)


def power_criteria(
    time: npt.ArrayLike,
    power: npt.ArrayLike,
    window: float,
    *,
    interpolation: Interpolation = "linear",
) -> PowerCriteria:
    """Compute energy, average power and the exact peak of the filtered power (seed §4).

    Parameters
    ----------
    time : array_like, shape (n,)
        Sample times [s], finite and strictly increasing, n >= 2.
    power : array_like, shape (n,)
        Power samples [W], finite (positive = drawn from upstream).
    window : float
        Window T of the moving average [s], 0 < T <= te - t0. A window longer than the run by
        a few ulps (round-off of te - t0) is taken as te - t0.
    interpolation : {"linear", "cubic"}
        Interpolant of P between samples: piecewise linear (default) or the not-a-knot C2
        cubic spline, for a signal known to be smooth.

    Returns
    -------
    PowerCriteria
        E(te) [J], P_avg [W], P_peak [W] with its time [s], T, t0, te.

    Raises
    ------
    CriteriaError
        For fewer than two samples, a length mismatch, a non-finite sample, unsorted or
        duplicate times, a window <= 0 or longer than the run, or an unknown interpolation.
    """
    model = _prepare(time, power, interpolation)
    t0 = float(model.time[0])
    te = float(model.time[-1])
    T = _check_window(window, t0, te)
    energy = float(model.e_hi[-1] + model.e_lo[-1])
    peak_time, peak, _, _ = _search(model, T, collect=False)
    return PowerCriteria(
        energy=energy,
        average=energy / (te - t0),
        peak=peak,
        peak_time=peak_time,
        window=T,
        start=t0,
        stop=te,
        interpolation=interpolation,
    )


def fuel_delta(
    time: npt.ArrayLike,
    fuel_flow_increase: npt.ArrayLike,
    *,
    interpolation: Interpolation = "linear",
) -> float:
    """Return the extra fuel burnt, ∫ Δṁ_fuel dt over the run [kg].

    Parameters
    ----------
    time : array_like, shape (n,)
        Sample times [s], strictly increasing, n >= 2.
    fuel_flow_increase : array_like, shape (n,)
        Fuel-flow increase Δṁ_fuel [kg/s] against the same profile with no off-take
        (negative for a saving).
    interpolation : {"linear", "cubic"}
        Interpolant between samples.

    Returns
    -------
    float
        The exact integral of the interpolant [kg].

    Raises
    ------
    CriteriaError
        On bad input (see :func:`power_criteria`).
    """
    model = _prepare(time, fuel_flow_increase, interpolation, "fuel_flow_increase")
    return float(model.e_hi[-1] + model.e_lo[-1])


def fuel_delta_relative(fuel_delta_kg: float, baseline_fuel_kg: float) -> float:
    """Return the fuel delta as a fraction of a baseline fuel mass.

    Parameters
    ----------
    fuel_delta_kg : float
        Fuel delta [kg] (e.g. from :func:`fuel_delta`).
    baseline_fuel_kg : float
        Fuel burnt by the baseline [kg] (e.g. the same profile with no off-take, or a reference
        architecture), > 0.

    Returns
    -------
    float
        fuel_delta_kg / baseline_fuel_kg (a fraction, not percent).

    Raises
    ------
    CriteriaError
        If either number is not finite or the baseline is <= 0.
    """
    delta = float(fuel_delta_kg)
    base = float(baseline_fuel_kg)
    if not np.isfinite(delta):
        msg = f"fuel delta must be finite, got {delta!r} kg"
        raise CriteriaError(msg)
    if not np.isfinite(base) or base <= 0.0:
        msg = f"baseline fuel must be a finite mass > 0 kg, got {base!r} kg"
        raise CriteriaError(msg)
    return delta / base


def _entry(c: PowerCriteria) -> dict[str, float]:
    return {
        "energy_J": c.energy,
        "average_W": c.average,
        "peak_W": c.peak,
        "peak_time_s": c.peak_time,
        "window_s": c.window,
    }


def criteria_summary(
    time: npt.ArrayLike,
    probes: Mapping[str, tuple[npt.ArrayLike, Domain, float]],
    fuel_flow_increase: npt.ArrayLike | None = None,
    *,
    baseline_fuel_flow: npt.ArrayLike | None = None,
    interpolation: Interpolation = "linear",
) -> dict[str, object]:
    """Return the criteria of a run as the ``summary.json`` dictionary (schema: module doc).

    Parameters
    ----------
    time : array_like, shape (n,)
        Sample times [s] shared by every signal.
    probes : mapping
        Probe name -> (power samples [W], domain, window T [s]).
    fuel_flow_increase : array_like, shape (n,), optional
        Δṁ_fuel [kg/s]; gives ``fuel.delta_kg``.
    baseline_fuel_flow : array_like, shape (n,), optional
        Fuel flow of the baseline with no off-take [kg/s]; gives ``fuel.baseline_kg`` and
        ``fuel.delta_percent``. Needs ``fuel_flow_increase``.
    interpolation : {"linear", "cubic"}
        Interpolant of every signal between samples.

    Returns
    -------
    dict
        Per probe, per domain (summed power of its probes) and total non-propulsive power
        criteria, and the fuel delta; only str, float, list and None values.

    Raises
    ------
    CriteriaError
        On bad input, naming the probe; for an unknown domain; for a baseline fuel flow given
        without a fuel-flow increase, or whose integral is <= 0.
    """
    _check_interpolation(interpolation)
    t = _check_time(time)
    t0 = float(t[0])
    te = float(t[-1])
    powers: dict[str, FloatArray] = {}
    domains: dict[str, str] = {}
    windows: dict[str, float] = {}
    criteria: dict[str, dict[str, float | str]] = {}
    for name, probe in probes.items():
        try:
            power, domain, window = probe
        except (TypeError, ValueError) as e:
            msg = f"probe '{name}': expected (power, domain, window), got {probe!r}"
            raise CriteriaError(msg) from e
        if domain not in DOMAINS:
            msg = f"probe '{name}': unknown domain {domain!r}, expected one of {', '.join(DOMAINS)}"
            raise CriteriaError(msg)
        try:
            p = _check_signal(t, power, "power")
            c = power_criteria(t, p, window, interpolation=interpolation)
        except CriteriaError as e:
            msg = f"probe '{name}': {e}"
            raise CriteriaError(msg) from e
        powers[name] = p
        domains[name] = domain
        windows[name] = c.window
        criteria[name] = {**_entry(c), "domain": domain}

    by_domain: dict[str, dict[str, object]] = {}
    for dom in DOMAINS:
        names = [n for n in powers if domains[n] == dom]
        if not names:
            continue
        summed = np.sum([powers[n] for n in names], axis=0)
        c = power_criteria(t, summed, min(windows[n] for n in names), interpolation=interpolation)
        by_domain[dom] = {**_entry(c), "probes": names}

    total: dict[str, object] | None = None
    if powers:
        summed = np.sum(list(powers.values()), axis=0)
        c = power_criteria(t, summed, min(windows.values()), interpolation=interpolation)
        total = {**_entry(c), "probes": list(powers)}

    fuel: dict[str, float | None] | None = None
    if fuel_flow_increase is not None:
        delta = fuel_delta(t, fuel_flow_increase, interpolation=interpolation)
        baseline: float | None = None
        percent: float | None = None
        if baseline_fuel_flow is not None:
            model = _prepare(t, baseline_fuel_flow, interpolation, "baseline_fuel_flow")
            baseline = float(model.e_hi[-1] + model.e_lo[-1])
            percent = 100.0 * fuel_delta_relative(delta, baseline)
        fuel = {"delta_kg": delta, "baseline_kg": baseline, "delta_percent": percent}
    elif baseline_fuel_flow is not None:
        msg = "baseline_fuel_flow given without fuel_flow_increase"
        raise CriteriaError(msg)

    return {
        "interpolation": interpolation,
        "start_s": t0,
        "stop_s": te,
        "criteria": criteria,
        "domains": by_domain,
        "total": total,
        "fuel": fuel,
    }
