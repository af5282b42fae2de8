"""Stage 1b, treatments: one evaluator (:class:`Curve`) per profile channel, from its samples.

``hold`` and ``linear`` evaluate the samples directly; ``interpolate`` and ``smooth`` fit a
B-spline. Up to :data:`WHOLE_SERIES_MAX` samples a channel is fitted in one solve by scipy
(``make_interp_spline``, ``make_smoothing_spline``) and evaluated by its ``BSpline``, exactly as
vib always did. Longer series (a 10 h mission at 1 ms has 3.6e7 samples) are fitted in
overlapping windows, so that memory stays bounded by the samples plus one coefficient per
sample:

* **interpolating splines** (not-a-knot, degree 3 or 5) are fitted by ``make_interp_spline``
  on windows of :data:`WINDOW_CORE` samples plus :data:`INTERP_OVERLAP` samples on each side;
  each window keeps the coefficients of its core. A window's wrong end conditions perturb a
  coefficient ``d`` knots inside by about ``r^d`` times the data scale, ``r = 0.268``
  (``2 - sqrt(3)``, cubic) or ``0.431`` (quintic), the decay of the spline's cardinal
  function: below ``1e-30`` at the overlaps used, so the windowed fit equals the whole-series
  fit to rounding (tested: relative difference < 1e-12 on the values and derivatives).
* **smoothing splines** are solved by the Reinsch algorithm (Green & Silverman 1994, §2.3.3:
  ``(R + lam Q^T Q) gamma = Q^T y``, ``g = y - lam Q gamma``, a pentadiagonal positive
  definite band solved by LAPACK ``pbsv`` through ``scipy.linalg.solveh_banded``) on
  overlapping windows; the natural cubic spline through ``g`` with second derivatives
  ``gamma`` is converted to scipy's B-spline basis (knots at the samples, triple end knots) by
  the de Boor-Fix formula. The influence of a window end decays like ``exp(-d / (sqrt(2)
  s^(1/4)))`` with ``s = lam / h^3`` (the roots of ``1 + s (z - 2 + 1/z)^2``), so the overlap is
  ``60 s^(1/4) + 64`` samples (``exp(-42)``); tested against ``make_smoothing_spline`` of the
  whole series (relative difference < 1e-9).
* **GCV** (lambda not given) scores the DCT-GCV of :func:`gcv_lambda` jointly over up to
  :data:`GCV_WINDOWS` windows of :data:`GCV_WINDOW` samples spread evenly over the series:
  the GCV of the smoother that smooths each window on its own, ``N sum RSS_w / (N - sum
  tr H_w)^2``. The optimal ``lam`` of the sum-of-squares objective depends on the local noise
  and roughness per second, not on the length of the series, so windows at full sample
  density estimate the same ``lam`` (a subsample would not). Each window's ends add a little
  apparent signal, so windows must be long: on the bench's 1 h / 1 ms angle (two sines and
  0.05 deg noise) the whole-series DCT-GCV gives 0.092 s3, windows of 2^20 samples 0.065 s3,
  of 2^19 0.019 s3 (GCV is flat there: the spline's bandwidth ``(lam / h)^(1/4)`` differs by
  9 % and 48 %). The search uses a grid of step 1 in ``log10 s`` (0.25 for short series) and a
  bounded refinement. On a non-uniform grid the mean step stands in for ``h`` (the
  short-series path uses scipy's exact GCV there).

A long ``lowpass`` channel is filtered by ``sosfiltfilt`` over the whole series (a few
copies of the column, transiently), then interpolated by windows.

Windowed curves are evaluated by building, per block of sorted evaluation times, a
``BSpline`` over the few knots and coefficients that block touches: the same de Boor
arithmetic on the same numbers as a whole-series ``BSpline``, so the same bits.

References
----------
P. J. Green, B. W. Silverman, *Nonparametric Regression and Generalized Linear Models*,
Chapman & Hall 1994, §2.3 (Reinsch algorithm).
C. de Boor, *A Practical Guide to Splines*, Springer 2001, ch. IX (de Boor-Fix) and XIII.
D. Garcia, "Robust smoothing of gridded data in one and higher dimensions with missing
values", Comput. Stat. Data Anal. 54 (2010) 1167-1178: GCV in the DCT basis.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

__all__ = [
    "CONTINUITY",
    "DCT_GCV_MIN_SAMPLES",
    "GCV_WINDOW",
    "GCV_WINDOWS",
    "INTERP_OVERLAP",
    "WHOLE_SERIES_MAX",
    "WINDOW_CORE",
    "Curve",
    "CurveSpec",
    "FitResult",
    "fit_curve",
    "gcv_lambda",
    "is_uniform",
    "lowpass_min_samples",
]

Treatment = Literal["interpolate", "smooth", "hold", "linear"]
FloatArray = npt.NDArray[np.float64]

CONTINUITY = {"hold": -1, "linear": 0}
# Relative tolerance on the grid spacing for "uniformly sampled" (needed by the DCT-GCV
# and the low-pass filter); decimal time stamps in a CSV are off by ~1e-12 relative.
UNIFORM_RTOL = 1e-6
#: Longest series fitted in one solve (and by scipy, as before windowing existed).
WHOLE_SERIES_MAX = 1 << 20
#: Samples whose coefficients one window keeps.
WINDOW_CORE = 1 << 19
#: Samples added on each side of an interpolation window, by degree (r^d < 1e-30).
INTERP_OVERLAP = {3: 64, 5: 96}
#: GCV of a long series: at most this many windows of this many samples.
GCV_WINDOWS = 8
GCV_WINDOW = 1 << 20
# Below this many samples scipy's exact GCV is fast enough and the end fits have too few
# points, so it is used directly.
DCT_GCV_MIN_SAMPLES = 50
# Evaluation of a windowed curve: sorted times per block, knots per block.
_EVAL_POINTS = 1 << 16
_EVAL_SPAN = 1 << 16


@dataclass(frozen=True, slots=True)
class CurveSpec:
    """What a treatment needs to know (the sidecar's channel options, validated)."""

    treatment: Treatment
    degree: int | None = None
    method: str | None = None
    lam: float | None = None
    cutoff: float | None = None
    order: int | None = None


@dataclass(frozen=True, slots=True)
class Curve:
    """Evaluate one channel (SI) at times already inside the profile's range.

    A spline is either scipy's ``BSpline`` (``spline``) or, for a windowed fit, its
    coefficients ``coefs`` on knots derived from ``times``: ``pad`` copies of the first
    sample time, then ``times[first:last + 1]``, then copies of the last one.
    """

    treatment: Treatment
    times: FloatArray
    values: FloatArray
    spline: Any = None  # scipy.interpolate.BSpline (no stubs)
    degree: int = 0
    coefs: FloatArray | None = None
    pad: int = 0
    first: int = 0
    last: int = 0

    def __call__(self, t: FloatArray, derivative: int) -> FloatArray:
        if self.treatment == "hold":
            if derivative > 0:
                return np.zeros_like(t)
            idx = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.times.size - 1)
            return self.values[idx]
        if self.treatment == "linear":
            if derivative == 0:
                return np.interp(t, self.times, self.values)
            if derivative > 1:
                return np.zeros_like(t)
            # the slope of segment idx, computed only where needed (same operations as
            # np.diff(values) / np.diff(times) at idx)
            idx = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.times.size - 2)
            rise = self.values[idx + 1] - self.values[idx]
            run = self.times[idx + 1] - self.times[idx]
            slopes: FloatArray = rise / run
            return slopes
        if derivative > self.degree:
            return np.zeros_like(t)
        if self.spline is not None:
            return np.asarray(self.spline(t, nu=derivative, extrapolate=True), dtype=np.float64)
        return self._windowed(t, derivative)

    # -- windowed splines ------------------------------------------------------------

    def knots(self, j0: int, j1: int) -> FloatArray:
        """Knots ``j0 .. j1 - 1`` of the windowed spline (a new array)."""
        j = np.arange(j0, j1)
        n = self.times.size
        idx = self.first + (j - self.pad)
        idx = np.where(j < self.pad, 0, np.where(idx > self.last, n - 1, idx))
        knots: FloatArray = self.times[idx]
        return knots

    def _windowed(self, t: FloatArray, derivative: int) -> FloatArray:
        from scipy.interpolate import BSpline

        assert self.coefs is not None
        out = np.empty(t.shape, dtype=np.float64)
        if t.size == 0:
            return out
        order = None
        if t.size > 1 and bool(np.any(t[1:] < t[:-1])):
            order = np.argsort(t, kind="stable")
            ts = t[order]
        else:
            ts = t
        k = self.degree
        n_coefs = self.coefs.size
        sample = np.searchsorted(self.times, ts, side="right")  # index of the next sample
        result = np.empty(ts.shape, dtype=np.float64)
        i = 0
        while i < ts.size:
            j = int(np.searchsorted(sample, sample[i] + _EVAL_SPAN, side="left"))
            j = min(max(j, i + 1), i + _EVAL_POINTS, ts.size)
            # knot interval l of a time in [times[s-1], times[s]) is s - 1 - first + pad,
            # give or take one; k + 3 coefficients of margin on each side
            lo = int(sample[i]) - 1 - self.first + self.pad
            hi = int(sample[j - 1]) - 1 - self.first + self.pad
            c0 = max(0, lo - k - 3)
            c1 = min(n_coefs, hi + 4)
            local = BSpline(self.knots(c0, c1 + k + 1), self.coefs[c0:c1], k, extrapolate=True)
            result[i:j] = local(ts[i:j], nu=derivative)
            i = j
        if order is None:
            return result
        out[order] = result
        return out


@dataclass(frozen=True, slots=True)
class FitResult:
    curve: Curve
    continuity: int
    residual_rms: float | None
    residual_max: float | None
    summary: str


# --------------------------------------------------------------------------------------
# Grid checks


def is_uniform(times: FloatArray) -> bool:
    """Whether the sample times are equally spaced (to :data:`UNIFORM_RTOL`)."""
    if times.size <= WHOLE_SERIES_MAX:
        steps = np.diff(times)
        return bool(steps.max() - steps.min() <= UNIFORM_RTOL * steps.mean())
    lo, hi = _step_range(times)
    mean = (float(times[-1]) - float(times[0])) / (times.size - 1)
    return hi - lo <= UNIFORM_RTOL * mean


def _step_range(times: FloatArray) -> tuple[float, float]:
    """Smallest and largest time step, in chunks (no array of all the steps)."""
    lo, hi = math.inf, -math.inf
    for a in range(0, times.size - 1, WINDOW_CORE):
        steps = np.diff(times[a : a + WINDOW_CORE + 1])
        lo, hi = min(lo, float(steps.min())), max(hi, float(steps.max()))
    return lo, hi


def lowpass_min_samples(order: int) -> int:
    """Fewest samples ``sosfiltfilt`` accepts: more than its default pad length."""
    from scipy.signal import butter

    sos = np.asarray(butter(order, 0.1, output="sos"))
    zeros = min(int(np.sum(sos[:, 2] == 0)), int(np.sum(sos[:, 5] == 0)))
    return 3 * (2 * len(sos) + 1 - zeros) + 1


# --------------------------------------------------------------------------------------
# GCV


@dataclass(frozen=True, slots=True)
class _GcvTerms:
    n: int
    power: FloatArray  # squared DCT-II coefficients of the detrended samples
    eig2: FloatArray  # squared eigenvalues of the second-difference penalty


def _gcv_terms(times: FloatArray, values: FloatArray, eig2: FloatArray | None = None) -> _GcvTerms:
    from scipy.fft import dct

    n = values.size
    x = times - times[0]
    length = float(x[-1])
    m = max(10, n // 50)
    slope_a = float(np.polyfit(x[:m], values[:m], 2)[1])
    slope_b = float(np.polyfit(x[-m:] - length, values[-m:], 2)[1])
    detrended = values - (slope_a * x + (slope_b - slope_a) * x**2 / (2.0 * length))
    power = dct(detrended, type=2, norm="ortho") ** 2
    return _GcvTerms(n, power, _eigenvalues(n) if eig2 is None else eig2)


def _eigenvalues(n: int) -> FloatArray:
    """Squared eigenvalues of the second-difference penalty in the DCT-II basis."""
    eig2: FloatArray = (2.0 - 2.0 * np.cos(np.pi * np.arange(n) / n)) ** 2
    return eig2


def _gcv_choose(terms: list[_GcvTerms], h: float, grid_step: float = 0.25) -> float:
    from scipy.optimize import minimize_scalar

    n = sum(w.n for w in terms)

    def gcv(log_s: float) -> float:
        rss = dof = 0.0
        for w in terms:
            gain = 1.0 / (1.0 + 10.0**log_s * w.eig2)
            rss += float(np.sum((1.0 - gain) ** 2 * w.power))
            dof += float(np.sum(gain))
        return n * rss / max(n - dof, 1e-300) ** 2

    grid = np.arange(-8.0, 24.0 + 1e-9, grid_step)
    scores = np.array([gcv(float(v)) for v in grid])
    best = float(grid[int(np.argmin(scores))])
    result = minimize_scalar(
        gcv, bounds=(best - grid_step, best + grid_step), method="bounded", options={"xatol": 1e-4}
    )
    log_s = float(result.x) if gcv(float(result.x)) <= gcv(best) else best
    return float(10.0**log_s * h**3)


def gcv_lambda(times: FloatArray, values: FloatArray) -> float:
    """Choose the smoothing spline's lambda [s^3] by GCV on a uniform grid.

    The cubic smoothing spline's penalty ``lam * integral f''^2`` is, on a grid of spacing
    h, ``(lam / h^3) * sum (second difference)^2``: the Whittaker smoother with
    ``s = lam / h^3``. With reflective ends its penalty is diagonal in the orthonormal
    DCT-II basis with eigenvalues ``(2 - 2 cos(pi k / n))^2``, so the GCV score
    ``n * RSS / (n - tr H)^2`` costs O(n) per ``s`` (Garcia 2010), where scipy's own GCV
    for ``make_smoothing_spline`` costs seconds per 10^4 samples. Before the transform a
    quadratic with the data's end slopes (local quadratic fits over 2 % of the samples at
    each end) is removed, so that the even extension behind the DCT has no corners at the
    ends; left in, they look like signal and GCV under-smooths. GCV is minimised over
    ``log10 s`` on a grid and refined with a bounded scalar search. The result is the GCV
    choice for the discrete smoother, a close estimate of the spline's own GCV choice.

    A series longer than :data:`WHOLE_SERIES_MAX` is scored jointly over windows (see the
    module docstring).
    """
    n = values.size
    if n <= WHOLE_SERIES_MAX:
        h = float(np.mean(np.diff(times)))
        return _gcv_choose([_gcv_terms(times, values)], h)
    h = (float(times[-1]) - float(times[0])) / (n - 1)
    window = min(GCV_WINDOW, n)
    count = min(GCV_WINDOWS, -(-n // window))
    starts = [0] if count == 1 else [round(i * (n - window) / (count - 1)) for i in range(count)]
    eig2 = _eigenvalues(window)  # the same for every window
    terms = [_gcv_terms(times[a : a + window], values[a : a + window], eig2) for a in starts]
    # the GCV score is smooth in log10 s: a grid of step 1 and a bounded search over +-1
    # find the minimum the short path's step 0.25 finds, with a third of the evaluations
    return _gcv_choose(terms, h, grid_step=1.0)


# --------------------------------------------------------------------------------------
# Windowed fits


def _windows(n: int, overlap: int) -> Iterator[tuple[int, int, int, int]]:
    """(window start, window end, core start, core end) sample indices covering 0..n."""
    for c0 in range(0, n, WINDOW_CORE):
        c1 = min(n, c0 + WINDOW_CORE)
        yield max(0, c0 - overlap), min(n, c1 + overlap), c0, c1


def _windowed_interp(times: FloatArray, values: FloatArray, degree: int) -> Curve:
    """Not-a-knot interpolating spline of a long series, fitted window by window.

    Knots (scipy's ``_not_a_knot``, odd degree): ``degree + 1`` copies of ``times[0]``,
    ``times[m + 1 : n - m - 1]`` with ``m = (degree - 1) / 2``, ``degree + 1`` copies of
    ``times[-1]``; ``n`` coefficients. A window's knots are the global knots shifted by its
    start, so its coefficient ``i`` is the global coefficient ``start + i``.
    """
    from scipy.interpolate import make_interp_spline

    n = times.size
    m = (degree - 1) // 2
    coefs = np.empty(n, dtype=np.float64)
    for a, b, c0, c1 in _windows(n, INTERP_OVERLAP[degree]):
        spline = make_interp_spline(times[a:b], values[a:b], k=degree)
        coefs[c0:c1] = spline.c[c0 - a : c1 - a]
    coefs.setflags(write=False)
    return Curve("interpolate", times, values, None, degree, coefs, degree + 1, m + 1, n - m - 2)


def _reinsch(times: FloatArray, values: FloatArray, lam: float) -> tuple[FloatArray, FloatArray]:
    """Natural cubic smoothing spline of one window: values ``g`` and second derivatives
    ``gamma`` at the samples (Green & Silverman §2.3.3)."""
    from scipy.linalg import solveh_banded

    h = np.diff(times)
    inv = 1.0 / h
    m = times.size
    # Q^T y and the bands of R + lam Q^T Q (interior knots 1 .. m-2)
    qty = np.diff(values) * inv
    qty = qty[1:] - qty[:-1]
    q_lo, q_mid, q_hi = inv[:-1], -(inv[:-1] + inv[1:]), inv[1:]  # column j of Q: rows j-1, j, j+1
    diag = (h[:-1] + h[1:]) / 3.0 + lam * (q_lo**2 + q_mid**2 + q_hi**2)
    off1 = h[1:-1] / 6.0 + lam * (q_mid[:-1] * q_lo[1:] + q_hi[:-1] * q_mid[1:])
    off2 = lam * (q_hi[:-2] * q_lo[2:])
    bands = np.zeros((3, m - 2))
    bands[0, 2:] = off2
    bands[1, 1:] = off1
    bands[2] = diag
    gamma = np.zeros(m)
    gamma[1:-1] = solveh_banded(bands, qty, overwrite_ab=True, overwrite_b=True, check_finite=False)
    # g = y - lam Q gamma
    q_gamma = np.zeros(m)
    q_gamma[:-2] += q_lo * gamma[1:-1]
    q_gamma[1:-1] += q_mid * gamma[1:-1]
    q_gamma[2:] += q_hi * gamma[1:-1]
    return values - lam * q_gamma, gamma


def _natural_to_bspline(times: FloatArray, g: FloatArray, gamma: FloatArray, j0: int, j1: int) -> FloatArray:
    """B-spline coefficients ``j0 .. j1 - 1`` of the natural cubic spline (values ``g``,
    second derivatives ``gamma`` at ``times``) on knots ``[t0]*3 + times + [t_end]*3``.

    de Boor-Fix at the middle knot ``b = T[j+2]`` of ``a = T[j+1], b, c = T[j+3]``:
    ``c_j = f(b) - (2b - a - c)/3 f'(b) + (b - a)(b - c)/6 f''(b)``.
    """
    m = times.size
    j = np.arange(j0, j1)

    def knot(k: npt.NDArray[np.int64]) -> FloatArray:
        return times[np.clip(k - 3, 0, m - 1)]

    a, b, c = knot(j + 1), knot(j + 2), knot(j + 3)
    i = np.clip(j - 1, 0, m - 1)  # b == times[i]
    right = np.minimum(i, m - 2)  # the interval whose cubic gives f'(b)
    h = times[right + 1] - times[right]
    slope = (g[right + 1] - g[right]) / h
    d1 = np.where(
        i < m - 1,
        slope - h * (2.0 * gamma[right] + gamma[right + 1]) / 6.0,
        slope + h * (gamma[right] + 2.0 * gamma[right + 1]) / 6.0,
    )
    result: FloatArray = g[i] - (2.0 * b - a - c) / 3.0 * d1 + (b - a) * (b - c) / 6.0 * gamma[i]
    return result


def smoothing_overlap(lam: float, h: float) -> int:
    """Samples of overlap for a smoothing window: ``60 s^(1/4) + 64``, ``s = lam / h^3``."""
    s = max(1.0, lam / h**3)
    return math.ceil(60.0 * math.sqrt(math.sqrt(s))) + 64


def _windowed_smooth(times: FloatArray, values: FloatArray, lam: float) -> Curve:
    n = times.size
    lo, _ = _step_range(times)
    overlap = smoothing_overlap(lam, lo)
    coefs = np.empty(n + 2, dtype=np.float64)
    for a, b, c0, c1 in _windows(n, overlap):
        g, gamma = _reinsch(times[a:b], values[a:b], lam)
        # global coefficient j is window coefficient j - a; the core's samples c0..c1-1 own
        # coefficients c0+1 .. c1 (plus 0 and n+1 at the ends)
        k0 = 0 if c0 == 0 else c0 + 1
        k1 = n + 2 if c1 == n else c1 + 1
        coefs[k0:k1] = _natural_to_bspline(times[a:b], g, gamma, k0 - a, k1 - a)
    coefs.setflags(write=False)
    return Curve("smooth", times, values, None, 3, coefs, 3, 0, n - 1)


def _residual(curve: Curve, times: FloatArray, values: FloatArray) -> tuple[float, float]:
    """RMS and max of ``values - curve(times)``, in chunks."""
    if curve.coefs is None:
        fitted = np.asarray(curve.spline(times), dtype=np.float64)
        residual = values - fitted
        return float(np.sqrt(np.mean(residual**2))), float(np.max(np.abs(residual)))
    total, peak = 0.0, 0.0
    for a in range(0, times.size, WINDOW_CORE):
        r = values[a : a + WINDOW_CORE] - curve(times[a : a + WINDOW_CORE], 0)
        total += float(np.dot(r, r))
        peak = max(peak, float(np.max(np.abs(r))))
    return math.sqrt(total / times.size), peak


# --------------------------------------------------------------------------------------
# One channel


def fit_curve(spec: CurveSpec, times: FloatArray, values: FloatArray) -> FitResult:
    """Fit the channel's treatment to its samples (SI)."""
    from scipy.interpolate import make_interp_spline

    long = times.size > WHOLE_SERIES_MAX
    if spec.treatment in ("hold", "linear"):
        return FitResult(Curve(spec.treatment, times, values), CONTINUITY[spec.treatment], None, None, "")
    if spec.treatment == "interpolate":
        degree = spec.degree or 3
        if long:
            return FitResult(_windowed_interp(times, values, degree), degree - 1, None, None, "")
        spline = make_interp_spline(times, values, k=degree)
        return FitResult(Curve("interpolate", times, values, spline, degree), degree - 1, None, None, "")
    if (spec.method or "spline") == "lowpass":
        from scipy.signal import butter, sosfiltfilt

        order = spec.order or 4
        fs = 1.0 / float(np.mean(np.diff(times)))
        assert spec.cutoff is not None  # the sidecar model requires it for method 'lowpass'
        sos = butter(order, spec.cutoff, btype="low", fs=fs, output="sos")
        fitted = np.asarray(sosfiltfilt(sos, values), dtype=np.float64)
        summary = f"zero-phase Butterworth low-pass, order {order}, cutoff {spec.cutoff:g} Hz"
        if long:
            curve = _windowed_interp(times, fitted, 3)
            curve = Curve("smooth", times, values, None, 3, curve.coefs, curve.pad, curve.first, curve.last)
        else:
            spline = make_interp_spline(times, fitted, k=3)
            curve = Curve("smooth", times, values, spline, 3)
        residual = values - fitted
        del fitted
        rms = float(np.sqrt(np.mean(residual**2)))
        peak = float(np.max(np.abs(residual)))
        return FitResult(curve, 2, rms, peak, summary)
    from scipy.interpolate import make_smoothing_spline

    lam: float | None
    if spec.lam is not None:
        lam, how = spec.lam, "given"
    elif times.size >= DCT_GCV_MIN_SAMPLES and (long or is_uniform(times)):
        lam, how = gcv_lambda(times, values), "GCV"
    else:
        lam, how = None, "GCV"
    if long:
        assert lam is not None
        curve = _windowed_smooth(times, values, lam)
        how += ", windowed"
    else:
        spline = make_smoothing_spline(times, values, lam=lam)
        curve = Curve("smooth", times, values, spline, 3)
    summary = "cubic smoothing spline" + (
        f", lam = {lam:.4g} s3 ({how})" if lam is not None else " (scipy's exact GCV)"
    )
    rms, peak = _residual(curve, times, values)
    return FitResult(curve, 2, rms, peak, summary)
