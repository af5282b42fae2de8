"""Long profiles: windowed spline fits against whole-series fits, evaluation bits, memory.

The windowed paths of :mod:`vib.profile_curves` are taken above ``WHOLE_SERIES_MAX`` samples
(2^20); the tests lower the thresholds so that a few thousand samples span several windows,
and compare with scipy's whole-series fit of the same samples.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest
from scipy.interpolate import BSpline, make_interp_spline, make_smoothing_spline

import vib.profile_curves as curves
import vib.profile_read
from vib.profile import load_profile
from vib.profile_curves import CurveSpec, fit_curve

Array = npt.NDArray[np.float64]


@pytest.fixture
def small_windows(monkeypatch: pytest.MonkeyPatch) -> None:
    """Windows of 700 samples for series above 1000 samples."""
    monkeypatch.setattr(curves, "WHOLE_SERIES_MAX", 1000)
    monkeypatch.setattr(curves, "WINDOW_CORE", 700)
    monkeypatch.setattr(curves, "GCV_WINDOW", 800)


def series(n: int, seed: int = 3, noise: float = 0.0, uniform: bool = True) -> tuple[Array, Array]:
    rng = np.random.default_rng(seed)
    if uniform:
        t = np.arange(n) * 0.01
    else:
        t = np.cumsum(rng.uniform(0.005, 0.015, n))
    y = np.sin(2 * math.pi * 0.3 * t) + 0.4 * np.cos(2 * math.pi * 1.1 * t) + 2.0
    return t, y + noise * rng.standard_normal(n)


def dense(t: Array) -> Array:
    # the samples, the midpoints and random times in between
    rng = np.random.default_rng(11)
    mids = 0.5 * (t[1:] + t[:-1])
    return np.concatenate([t, mids, rng.uniform(t[0], t[-1], 3000)])


def max_rel(a: Array, b: Array) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("degree", [3, 5])
@pytest.mark.parametrize("uniform", [True, False], ids=["uniform", "non-uniform"])
def test_windowed_interpolation_equals_the_whole_series_fit(
    degree: int, uniform: bool, small_windows: None
) -> None:
    t, y = series(5000, uniform=uniform)
    fit = fit_curve(CurveSpec("interpolate", degree=degree), t, y)
    assert fit.curve.spline is None and fit.curve.coefs is not None  # the windowed path
    whole = make_interp_spline(t, y, k=degree)
    x = dense(t)
    # the cardinal function decays by 0.268 (cubic) / 0.431 (quintic) per knot: after the
    # 64 / 96 samples of overlap the window ends are below 1e-30, so only rounding is left
    # (the quintic's higher derivatives amplify the round-off of the band solve)
    for nu in range(degree + 1):
        tol = 1e-12 if nu <= 2 else 1e-10
        assert max_rel(fit.curve(x, nu), whole(x, nu)) < tol, nu
    np.testing.assert_allclose(fit.curve(t, 0), y, rtol=0, atol=1e-12)


@pytest.mark.parametrize("lam", [1e-7, 1e-4, 1e-2])
@pytest.mark.parametrize("uniform", [True, False], ids=["uniform", "non-uniform"])
def test_windowed_smoothing_equals_scipys_whole_series_fit(
    lam: float, uniform: bool, small_windows: None
) -> None:
    # s = lam/h^3 from 0.1 (barely smooths) to 1e4 (overlap 60 s^(1/4) + 64 = 664 samples,
    # about a window's core)
    t, y = series(5000, noise=0.05, uniform=uniform)
    fit = fit_curve(CurveSpec("smooth", lam=lam), t, y)
    assert fit.curve.coefs is not None
    assert fit.summary == f"cubic smoothing spline, lam = {lam:.4g} s3 (given, windowed)"
    whole = make_smoothing_spline(t, y, lam=lam)
    x = dense(t)
    for nu in range(3):
        assert max_rel(fit.curve(x, nu), whole(x, nu)) < 1e-9, nu
    residual = y - whole(t)
    assert fit.residual_rms == pytest.approx(float(np.sqrt(np.mean(residual**2))), rel=1e-9)
    assert fit.residual_max == pytest.approx(float(np.max(np.abs(residual))), rel=1e-7)


def test_heavy_smoothing_windows_agree_to_the_rounding_of_the_band_solve(small_windows: None) -> None:
    # lam = 1 s3, s = 1e6: the band system is ill-conditioned, and even scipy's fit of the
    # time-reversed series differs from its own by ~5e-10 (values) to ~7e-10 (derivatives).
    # Windows with the overlap 60 s^(1/4) + 64 (1962 samples) agree with one solve of the
    # whole series at that rounding floor; with half the overlap the window ends show.
    t, y = series(20_000, noise=0.05)
    g, gamma = curves._reinsch(t, y, 1.0)
    one = BSpline(np.r_[[t[0]] * 3, t, [t[-1]] * 3], curves._natural_to_bspline(t, g, gamma, 0, t.size + 2), 3)
    x = dense(t)
    windowed = fit_curve(CurveSpec("smooth", lam=1.0), t, y).curve
    errors = [max_rel(windowed(x, nu), one(x, nu)) for nu in range(3)]
    assert errors[0] < 1e-10 and errors[1] < 3e-9 and errors[2] < 2e-7, errors
    reference = make_smoothing_spline(t, y, lam=1.0)
    assert max_rel(one(x, 0), reference(x, 0)) < 1e-8


def test_the_reinsch_solve_is_the_smoothing_spline_of_one_window() -> None:
    # one window covering the series: the natural spline's values at the samples are the
    # smoothing spline's, and its B-spline coefficients are scipy's
    t, y = series(400, noise=0.05, uniform=False)
    g, gamma = curves._reinsch(t, y, 1e-3)
    whole = make_smoothing_spline(t, y, lam=1e-3)
    np.testing.assert_allclose(g, whole(t), rtol=0, atol=1e-11)
    np.testing.assert_allclose(gamma, whole(t, 2), rtol=0, atol=1e-8)
    assert gamma[0] == 0.0 and gamma[-1] == 0.0  # natural ends
    coefs = curves._natural_to_bspline(t, g, gamma, 0, t.size + 2)
    np.testing.assert_allclose(coefs, whole.c, rtol=0, atol=1e-11)


def test_windowed_evaluation_is_the_whole_bspline_bit_for_bit(small_windows: None) -> None:
    # the evaluator builds a local BSpline per block: the same knots and coefficients as one
    # BSpline over the whole series, so the same de Boor arithmetic and the same bits, for
    # unsorted times, repeated times, the ends and the samples themselves
    t, y = series(5000)
    for spec in (CurveSpec("interpolate", degree=3), CurveSpec("interpolate", degree=5),
                 CurveSpec("smooth", lam=1e-3)):  # fmt: skip
        curve = fit_curve(spec, t, y).curve
        assert curve.coefs is not None
        whole = BSpline(curve.knots(0, curve.coefs.size + curve.degree + 1), curve.coefs, curve.degree)
        rng = np.random.default_rng(5)
        x = np.concatenate([rng.uniform(t[0], t[-1], 20_000), t[::7], [t[0], t[-1], t[-1]]])
        rng.shuffle(x)
        for nu in range(curve.degree + 1):
            assert np.array_equal(curve(x, nu), whole(x, nu)), (spec, nu)


def test_windowed_gcv_chooses_the_whole_series_lambda(small_windows: None) -> None:
    # GCV's lam depends on the noise and the roughness per second, not on the series'
    # length: windows at full density choose (nearly) the same lam as the whole series
    t, y = series(6000, noise=0.05)
    monkeypatch_free = curves.WHOLE_SERIES_MAX
    whole = curves._gcv_choose([curves._gcv_terms(t, y)], float(np.mean(np.diff(t))))
    windowed = curves.gcv_lambda(t, y)
    assert curves.WHOLE_SERIES_MAX == monkeypatch_free < t.size  # the windowed path ran
    assert 0.5 < windowed / whole < 2.0
    fit = fit_curve(CurveSpec("smooth"), t, y)
    assert "(GCV, windowed)" in fit.summary
    truth = series(6000)[1]
    # the smoothed curve is much closer to the noise-free signal than the samples
    assert float(np.sqrt(np.mean((fit.curve(t, 0) - truth) ** 2))) < 0.3 * 0.05
    assert fit.residual_rms == pytest.approx(0.05, rel=0.1)


def test_a_long_profile_loads_windowed_and_evaluates(tmp_path: Path, small_windows: None) -> None:
    t, y = series(4000, noise=0.02)
    clean = series(4000)[1]
    lines = ["time,a,b,c"] + [f"{u:.17g},{v:.17g},{w:.17g},{v:.17g}" for u, v, w in zip(t, y, clean, strict=True)]
    (tmp_path / "p.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "p.yaml").write_text(
        "channels:\n  a: {unit: deg, treatment: smooth, lam: 0.001}\n"
        "  b: {unit: 1, treatment: interpolate}\n  c: {unit: 1, treatment: linear}\n"
    )
    profile = load_profile(tmp_path / "p")
    assert "windowed" in profile.channel("a").smoothing
    x = dense(t)
    np.testing.assert_allclose(
        profile.evaluate("b", x, 1), make_interp_spline(t, clean, k=3)(x, 1), rtol=1e-12, atol=0
    )
    deg = math.pi / 180
    expected = make_smoothing_spline(t, y * deg, lam=1e-3)(x, 2)
    assert max_rel(profile.evaluate("a", x, 2), expected) < 1e-9
    # linear: the slope of the segment to the right, as np.diff would give
    slopes = np.diff(y) / np.diff(t)
    idx = np.clip(np.searchsorted(t, x, side="right") - 1, 0, t.size - 2)
    assert np.array_equal(profile.evaluate("c", x, 1), slopes[idx])


def test_loading_a_long_csv_stays_within_twice_its_numbers(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # 2^19 samples of time + 3 channels: 16.8 MB of float64 numbers. The load keeps the
    # columns and one coefficient per sample for each of the two splines (8.4 MB), so about
    # 1.5x the numbers, plus one window's work (2^14 samples here); a whole-series fit needs
    # ~10 bands of the series per spline. Measured: 1.62x.
    import tracemalloc

    n = 1 << 19
    monkeypatch.setattr(curves, "WHOLE_SERIES_MAX", 1 << 16)
    monkeypatch.setattr(curves, "WINDOW_CORE", 1 << 14)
    monkeypatch.setattr(curves, "GCV_WINDOW", 1 << 14)
    monkeypatch.setattr(vib.profile_read, "_CSV_CHUNK_ROWS", 1 << 14)
    monkeypatch.setattr(vib.profile_read, "_STREAM_BYTES", 1 << 20)
    t, y = series(n, noise=0.01)
    data = np.column_stack([t, y, y, np.round(y)])
    np.savetxt(tmp_path / "m.csv", data, fmt="%.10g", delimiter=",", header="time,a,b,c", comments="")
    (tmp_path / "m.yaml").write_text(
        "channels:\n  a: {unit: 1, treatment: smooth}\n  b: {unit: 1, treatment: interpolate}\n"
        "  c: {unit: 1, treatment: hold}\n"
    )
    raw = 4 * n * 8
    load_profile(tmp_path / "m")  # imports pandas and scipy's modules outside the trace
    tracemalloc.start()
    try:
        profile = load_profile(tmp_path / "m")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert "(GCV, windowed)" in profile.channel("a").smoothing
    assert peak < 2.0 * raw, peak / raw
