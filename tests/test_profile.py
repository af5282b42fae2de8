"""Tests for vib.profile: interpolation accuracy, C2 continuity, smoothing, validation."""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from scipy.interpolate import make_smoothing_spline

from vib.errors import ProfileError
from vib.profile import Profile, load_profile

Array = npt.NDArray[np.float64]


def write_csv(path: Path, columns: dict[str, Array | list[float]], fmt: str = "%.17g") -> Path:
    names = list(columns)
    rows = zip(*(np.asarray(columns[n], dtype=float) for n in names), strict=True)
    text = ",".join(names) + "\n" + "\n".join(",".join(fmt % v for v in row) for row in rows)
    path.write_text(text + "\n")
    return path


def sidecar(path: Path, channels: dict[str, str], extra: str = "") -> Path:
    """Write a sidecar; ``channels`` maps name -> inline YAML mapping body."""
    lines = [extra.rstrip()] if extra else []
    lines.append("channels:")
    lines += [f"  {name}: {{{body}}}" for name, body in channels.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def one_channel(
    tmp_path: Path, times: Array, values: Array, body: str, extra: str = ""
) -> Profile:
    write_csv(tmp_path / "p.csv", {"time": times, "x": values})
    sidecar(tmp_path / "p.yaml", {"x": body}, extra)
    return load_profile(tmp_path / "p")


# --------------------------------------------------------------------------------------
# Interpolation accuracy against analytic signals

OMEGA = 2 * math.pi * 0.5  # rad/s: 0.5 Hz sine


def test_cubic_interpolation_of_a_sine_within_hall_meyer_bounds(tmp_path: Path) -> None:
    # Hall & Meyer (J. Approx. Theory 16, 1976), uniform spacing h, clamped cubic spline:
    #   |f - s|   <= 5/384                 h^4 max|f''''|
    #   |f' - s'| <= (sqrt(3)/216 + 1/24)  h^3 max|f''''|
    #   |f''- s''|<= 3/8                   h^2 max|f''''|
    # with max|f''''| = omega^4 for f = sin(omega t). scipy's spline has not-a-knot ends,
    # whose end intervals are somewhat worse than clamped ones, so we allow a factor 2.
    # (For comparison, linear interpolation errs by h^2/8 omega^2 = 3.1e-3 here, 390 times
    # the cubic value bound.)
    h = 0.05
    t = np.arange(0.0, 10.0 + h / 2, h)
    profile = one_channel(tmp_path, t, np.sin(OMEGA * t), "unit: 1, treatment: interpolate")
    fine = np.linspace(0.0, 10.0, 40001)
    m4 = OMEGA**4
    for order, constant in ((0, 5 / 384), (1, math.sqrt(3) / 216 + 1 / 24), (2, 3 / 8)):
        exact = OMEGA**order * np.sin(OMEGA * fine + order * math.pi / 2)
        error = np.max(np.abs(profile.evaluate("x", fine, order) - exact))
        assert error <= 2 * constant * h ** (4 - order) * m4, f"derivative {order}"
    assert profile.channel("x").continuity == 2


def _interior_error(h: float, order: int, tmp_path: Path) -> float:
    t = np.arange(0.0, 10.0 + h / 2, h)
    profile = one_channel(
        tmp_path, t, np.sin(OMEGA * t), "unit: 1, treatment: interpolate, degree: 5"
    )
    fine = np.linspace(2.0, 8.0, 20001)  # away from the not-a-knot ends
    exact = OMEGA**order * np.sin(OMEGA * fine + order * math.pi / 2)
    return float(np.max(np.abs(profile.evaluate("x", fine, order) - exact)))


@pytest.mark.parametrize("order", [0, 1, 2], ids=["value", "d1", "d2"])
def test_quintic_interpolation_converges_at_order_6_minus_r(order: int, tmp_path: Path) -> None:
    # A quintic spline's r-th derivative errs by O(h^(6-r)) away from the ends: halving h
    # divides the error by 2^(6-r) (64, 32, 16). We require 2^(5.5-r), i.e. the order
    # within half a unit.
    coarse = _interior_error(0.1, order, tmp_path)
    fine = _interior_error(0.05, order, tmp_path)
    assert coarse / fine >= 2 ** (5.5 - order)


@pytest.mark.parametrize(
    ("degree", "poly"),
    [(3, [0.5, -2.0, 1.0, 3.0]), (5, [0.01, -0.2, 0.5, -1.0, 2.0, 1.0])],
    ids=["cubic", "quintic"],
)
def test_splines_reproduce_polynomials_of_their_degree(
    degree: int, poly: list[float], tmp_path: Path
) -> None:
    # not-a-knot interpolation is exact for polynomials up to the spline degree
    t = np.linspace(0.0, 4.0, 23)
    p = np.poly1d(poly)
    profile = one_channel(tmp_path, t, p(t), f"unit: 1, treatment: interpolate, degree: {degree}")
    fine = np.linspace(0.0, 4.0, 1001)
    for order in (0, 1, 2):
        expected = p.deriv(order)(fine) if order else p(fine)
        np.testing.assert_allclose(
            profile.evaluate("x", fine, order), expected, rtol=1e-9, atol=1e-9 * 10**order
        )


# --------------------------------------------------------------------------------------
# Continuity across knots, checked numerically


def _jumps(profile: Profile, knots: Array, order: int, eps: float) -> Array:
    left = profile.evaluate("x", knots - eps, order)
    right = profile.evaluate("x", knots + eps, order)
    return np.abs(right - left)


@pytest.mark.parametrize(
    ("body", "continuous", "discontinuous"),
    [
        ("treatment: interpolate", 2, 3),
        ("treatment: interpolate, degree: 5", 4, 5),
        ("treatment: smooth", 2, 3),
        ("treatment: smooth, method: lowpass, cutoff: 5", 2, 3),
        ("treatment: linear", 0, 1),
        ("treatment: hold", None, 0),
    ],
    ids=["cubic", "quintic", "smoothing-spline", "lowpass", "linear", "hold"],
)
def test_continuity_across_knots(
    body: str, continuous: int | None, discontinuous: int, tmp_path: Path
) -> None:
    # Rough data (random samples) so that a derivative that is not continuous visibly
    # jumps. Across a knot, a continuous derivative of order r changes by at most
    # 2 eps max|d^(r+1)|; with eps = 1e-7 s and h = 0.05 s that is < 1e-4 of its scale.
    rng = np.random.default_rng(1)
    t = np.arange(81) * 0.05
    profile = one_channel(tmp_path, t, rng.standard_normal(t.size), f"unit: 1, {body}")
    knots = t[5:-5]
    eps = 1e-7
    if continuous is not None:
        assert profile.channel("x").continuity == continuous
        for order in range(continuous + 1):
            scale = np.max(np.abs(profile.evaluate("x", t, order))) + 1.0
            assert np.max(_jumps(profile, knots, order, eps)) < 1e-4 * scale, f"order {order}"
    else:
        assert profile.channel("x").continuity == -1
    # the next derivative does jump somewhere: the test above is not vacuous
    scale = np.max(np.abs(profile.evaluate("x", t, discontinuous)))
    assert np.max(_jumps(profile, knots, discontinuous, eps)) > 1e-2 * scale


# --------------------------------------------------------------------------------------
# Smoothing noisy samples


def _signal(t: Array, order: int) -> Array:
    # sum of two sines plus a ramp; derivatives analytic
    w1, w2 = 2 * math.pi * 0.5, 2 * math.pi * 0.13
    if order == 0:
        return np.sin(w1 * t) + 0.5 * np.sin(w2 * t) + 0.2 * t
    if order == 1:
        return w1 * np.cos(w1 * t) + 0.5 * w2 * np.cos(w2 * t) + 0.2
    return -(w1**2) * np.sin(w1 * t) - 0.5 * w2**2 * np.sin(w2 * t)


SIGMA = 0.05


@pytest.fixture(scope="module")
def noisy(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Array, Array]:
    rng = np.random.default_rng(7)
    t = np.arange(2001) / 100.0  # 20 s at 100 Hz
    y = _signal(t, 0) + SIGMA * rng.standard_normal(t.size)
    folder = tmp_path_factory.mktemp("noisy")
    write_csv(folder / "p.csv", {"time": t, "x": y})
    return folder, t, y


def _rms(a: Array) -> float:
    return float(np.sqrt(np.mean(a**2)))


@pytest.mark.parametrize(
    "body",
    ["treatment: smooth", "treatment: smooth, method: lowpass, cutoff: 2.0, order: 4"],
    ids=["spline-gcv", "lowpass"],
)
def test_smoothing_recovers_a_known_signal(body: str, noisy: tuple[Path, Array, Array]) -> None:
    # Measured numbers (seed 7): spline-GCV residual 0.0474, value error 0.011, d1 error
    # 0.089 1/s, d2 error 1.2 1/s2 (RMS over the record, ends included); central finite
    # differences of the raw samples err by 3.5 1/s (theory: sigma/(sqrt(2) h) = 3.54) and
    # second differences by 1190 1/s2 (sigma sqrt(6)/h^2 = 1225). Low-pass 2 Hz: residual
    # 0.0484, value error 0.014, d1 error 0.17 1/s, d2 error 1.5 1/s2.
    folder, t, y = noisy
    sidecar(folder / "p.yaml", {"x": f"unit: 1, {body}"})
    profile = load_profile(folder / "p")
    chan = profile.channel("x")
    # residual ~ sigma sqrt(1 - dof/n) with dof/n of a few %; the sample RMS of n = 2001
    # normal draws scatters by sigma/sqrt(2n) = 1.6 %
    assert chan.residual_rms is not None
    assert 0.9 * SIGMA < chan.residual_rms < 1.03 * SIGMA
    assert chan.residual_max is not None
    assert 2.5 * SIGMA < chan.residual_max < 5.0 * SIGMA  # max of 2001 normals ~ 3.5 sigma
    value_error = _rms(profile.evaluate("x", t) - _signal(t, 0))
    assert value_error < 0.3 * SIGMA
    fd1 = np.gradient(y, t)
    fd2 = np.diff(y, 2) / 0.01**2
    d1_error = _rms(profile.evaluate("x", t, 1) - _signal(t, 1))
    d2_error = _rms(profile.evaluate("x", t[1:-1], 2) - _signal(t[1:-1], 2))
    fd1_error = _rms(fd1 - _signal(t, 1))
    fd2_error = _rms(fd2 - _signal(t[1:-1], 2))
    assert fd1_error == pytest.approx(SIGMA / (math.sqrt(2) * 0.01), rel=0.05)
    assert d1_error < fd1_error / 20, (d1_error, fd1_error)
    assert d2_error < fd2_error / 200, (d2_error, fd2_error)


def test_gcv_choice_matches_scipys_exact_gcv(noisy: tuple[Path, Array, Array]) -> None:
    # vib's fast DCT-GCV must smooth as well as scipy's exact (slow) GCV: compare the
    # errors against the true signal; on this record they agree within 2 %
    folder, t, y = noisy
    sidecar(folder / "p.yaml", {"x": "unit: 1, treatment: smooth"})
    profile = load_profile(folder / "p")
    assert "(GCV)" in profile.channel("x").smoothing
    reference = make_smoothing_spline(t, y)
    for order in (0, 1):
        ours = _rms(profile.evaluate("x", t, order) - _signal(t, order))
        theirs = _rms(reference(t, order) - _signal(t, order))
        assert ours < 1.25 * theirs, f"derivative {order}"


def test_given_lambda_is_used_as_is(noisy: tuple[Path, Array, Array]) -> None:
    folder, t, y = noisy
    sidecar(folder / "p.yaml", {"x": "unit: 1, treatment: smooth, lam: 0.003"})
    profile = load_profile(folder / "p")
    expected = make_smoothing_spline(t, y, lam=0.003)
    np.testing.assert_allclose(profile.evaluate("x", t, 1), expected(t, 1), rtol=1e-12, atol=1e-12)
    assert profile.channel("x").smoothing == "cubic smoothing spline, lam = 0.003 s3 (given)"


def test_non_uniform_grid_uses_scipys_gcv(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.05, 0.15, 120))
    y = _signal(t, 0) + SIGMA * rng.standard_normal(t.size)
    profile = one_channel(tmp_path, t, y, "unit: 1, treatment: smooth")
    assert profile.channel("x").smoothing == "cubic smoothing spline (scipy's exact GCV)"
    expected = make_smoothing_spline(t, y)
    np.testing.assert_allclose(profile.evaluate("x", t), expected(t), rtol=1e-10, atol=1e-10)


def test_smoothing_residual_is_in_si(tmp_path: Path) -> None:
    # the same data declared in deg: residual in rad = residual in deg * pi/180
    rng = np.random.default_rng(5)
    t = np.arange(600) / 50.0
    y = np.sin(t) + 0.1 * rng.standard_normal(t.size)
    plain = one_channel(tmp_path, t, y, "unit: 1, treatment: smooth, lam: 0.01")
    (tmp_path / "deg").mkdir()
    deg = one_channel(tmp_path / "deg", t, y, "unit: deg, treatment: smooth, lam: 0.01")
    assert deg.channel("x").residual_rms == pytest.approx(
        plain.channel("x").residual_rms * math.pi / 180, rel=1e-9
    )
    assert plain.channel("x").residual_rms is not None


# --------------------------------------------------------------------------------------
# hold, linear, phases, extrapolation


@pytest.fixture
def steps(tmp_path: Path) -> Profile:
    write_csv(
        tmp_path / "s.csv",
        {"time": [0.0, 1.0, 2.0, 4.0], "on": [0, 1, 1, 0], "ramp": [0.0, 2.0, 2.0, 6.0]},
    )
    sidecar(
        tmp_path / "s.yaml",
        {"on": "unit: 1, treatment: hold", "ramp": "unit: kW, treatment: linear"},
        "phases:\n  - {name: a, start: 0, end: 1}\n  - {name: b, start: 2, end: 4}",
    )
    return load_profile(tmp_path / "s.csv")


def test_hold_is_zero_order_hold(steps: Profile) -> None:
    np.testing.assert_array_equal(
        steps.evaluate("on", [0.0, 0.999, 1.0, 1.5, 3.999, 4.0]), [0, 0, 1, 1, 1, 0]
    )
    np.testing.assert_array_equal(steps.evaluate("on", [0.5, 1.0], derivative=1), [0, 0])


def test_linear_values_and_right_slopes(steps: Profile) -> None:
    # kW -> W on load; slopes 2000 W/s on [0,1), 0 on [1,2), 2000 W/s on [2,4]
    np.testing.assert_allclose(steps.evaluate("ramp", [0.5, 1.5, 3.0]), [1000, 2000, 4000])
    np.testing.assert_allclose(
        steps.evaluate("ramp", [0.0, 0.5, 1.0, 1.5, 2.0, 4.0], derivative=1),
        [2000, 2000, 0, 0, 2000, 2000],
    )
    np.testing.assert_array_equal(steps.evaluate("ramp", [0.5, 3.0], derivative=2), [0, 0])


def test_phase_at(steps: Profile) -> None:
    # [0, 1) is 'a', [1, 2) is in no phase, [2, 4] is 'b' (the last phase includes its end)
    np.testing.assert_array_equal(
        steps.phase_at([0.0, 0.99, 1.0, 1.5, 2.0, 4.0, 4.5, -1.0]), [0, 0, -1, -1, 1, 1, -1, -1]
    )
    assert [p.name for p in steps.phases] == ["a", "b"]


def test_evaluate_keeps_shape_and_accepts_scalars(steps: Profile) -> None:
    grid = np.linspace(0.0, 4.0, 12).reshape(3, 4)
    assert steps.evaluate("ramp", grid).shape == (3, 4)
    assert steps.evaluate("ramp", 0.5).shape == ()
    assert float(steps.evaluate("ramp", 0.5)) == pytest.approx(1000.0)
    assert steps.evaluate("ramp", []).shape == (0,)


def test_evaluation_outside_the_profile_is_an_error(steps: Profile) -> None:
    with pytest.raises(
        ProfileError,
        match=r"s\.csv: column 'ramp': cannot evaluate on \[-0\.5, 3\] s: outside the "
        r"profile's time range \[0, 4\] s \(load with extrapolation='hold'",
    ):
        steps.evaluate("ramp", [-0.5, 3.0])
    with pytest.raises(ProfileError, match=r"cannot evaluate on \[1, 4\.5\] s"):
        steps.evaluate("ramp", np.array([1.0, 4.5]))
    # round-off at the ends is inside: 4 + 1e-12 evaluates as 4
    assert float(steps.evaluate("ramp", 4.0 + 1e-12)) == pytest.approx(6000.0)


def test_hold_extrapolation(steps: Profile) -> None:
    held = load_profile(steps.path, extrapolation="hold")
    np.testing.assert_allclose(held.evaluate("ramp", [-1.0, 5.0]), [0.0, 6000.0])
    np.testing.assert_allclose(held.evaluate("ramp", [-1.0, 3.0, 5.0], derivative=1), [0, 2000, 0])


@pytest.mark.parametrize(
    ("call", "pattern"),
    [
        (lambda p: p.evaluate("rmap", 1.0), r"s\.csv: unknown channel 'rmap' \(did you mean 'ramp'\?\)"),
        (lambda p: p.evaluate("zzz", 1.0), r"unknown channel 'zzz'; channels: on, ramp"),
        (lambda p: p.evaluate("ramp", 1.0, -1), r"column 'ramp': derivative must be a non-negative"),
        (lambda p: p.evaluate("ramp", 1.0, 1.5), r"derivative must be a non-negative integer, got 1\.5"),
        (lambda p: p.evaluate("ramp", [1.0, math.nan]), r"cannot evaluate at non-finite times"),
        (lambda p: p.samples("nope"), r"unknown channel 'nope'"),
        (lambda p: p.channel("On"), r"unknown channel 'On' \(did you mean 'on'\?\)"),
    ],
    ids=["suggestion", "list", "negative-derivative", "float-derivative", "nan-time", "samples",
         "case"],
)  # fmt: skip
def test_evaluation_errors(call: Callable[[Profile], object], pattern: str, steps: Profile) -> None:
    with pytest.raises(ProfileError, match=pattern):
        call(steps)


def test_bad_extrapolation_policy(steps: Profile) -> None:
    with pytest.raises(ProfileError, match=r"extrapolation must be 'error' or 'hold', got 'clamp'"):
        load_profile(steps.path, extrapolation="clamp")  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------
# Units


def test_channels_are_converted_to_si_on_load(tmp_path: Path) -> None:
    t = np.linspace(0.0, 3.0, 4)
    write_csv(
        tmp_path / "u.csv",
        {
            "time": t,
            "angle": [0, 90, 180, 270],
            "speed": [3000, 3000, 6000, 6000],
            "torque": [1, 2, 3, 4],
            "temp": [20, 20, 20, 20],
            "alt": [0, 1000, 2000, 3000],
        },
    )
    sidecar(
        tmp_path / "u.yaml",
        {
            "angle": "unit: deg, treatment: interpolate",
            "speed": "unit: rpm, treatment: linear",
            "torque": "unit: kN.m, treatment: linear",
            "temp": "unit: degC, treatment: hold",
            "alt": "unit: ft, treatment: linear",
        },
    )
    p = load_profile(tmp_path / "u.yaml")
    # 90 deg/s slope = pi/2 rad/s; 3000 rpm = 100 pi rad/s; 1 kN.m = 1000 N.m;
    # 20 degC = 293.15 K; 1000 ft = 304.8 m (exact definitions)
    np.testing.assert_allclose(p.evaluate("angle", [1.0, 2.0]), [math.pi / 2, math.pi])
    np.testing.assert_allclose(p.evaluate("angle", 1.5, 1), math.pi / 2)
    np.testing.assert_allclose(p.evaluate("speed", 0.0), 100 * math.pi)
    np.testing.assert_allclose(p.evaluate("speed", 1.5, 1), 100 * math.pi)  # rad/s2
    np.testing.assert_allclose(p.evaluate("torque", 2.5), 3500.0)
    np.testing.assert_allclose(p.evaluate("temp", 1.0), 293.15)
    np.testing.assert_allclose(p.evaluate("alt", 3.0), 914.4)
    names = {n: c.si_unit.name for n, c in p.channels.items()}
    assert names == {"angle": "rad", "speed": "rad/s", "torque": "N.m", "temp": "K", "alt": "m"}
    assert p.channel("speed").unit == "rpm"
    np.testing.assert_allclose(p.samples("torque"), [1000, 2000, 3000, 4000])


def test_time_unit_is_converted(tmp_path: Path) -> None:
    write_csv(tmp_path / "m.csv", {"time": [0, 1, 2], "x": [0, 60, 120]})
    sidecar(
        tmp_path / "m.yaml",
        {"x": "unit: 1, treatment: linear"},
        "time_unit: min\nphases:\n  - {name: all, start: 0, end: 2}",
    )
    p = load_profile(tmp_path / "m")
    assert (p.start, p.stop) == (0.0, 120.0)
    assert p.phases[0].end == 120.0
    assert float(p.evaluate("x", 90.0, 1)) == pytest.approx(1.0)  # 60 per min = 1 per s


def test_check_unit_against_a_binding(steps: Profile) -> None:
    assert steps.check_unit("ramp", "W").name == "ramp"
    assert steps.check_unit("ramp", "kVA").name == "ramp"
    with pytest.raises(
        ProfileError,
        match=r"s\.csv: column 'ramp': unit 'kW' \[kg\.m2\.s-3\] does not match the binding's "
        r"unit 'N\.m' \[kg\.m2\.s-2\]",
    ):
        steps.check_unit("ramp", "N.m")
    with pytest.raises(ProfileError, match=r"column 'ramp': cannot parse unit 'Wt'"):
        steps.check_unit("ramp", "Wt")


# --------------------------------------------------------------------------------------
# Files: resolution, header block, Parquet, provenance, immutability


def test_data_file_sidecar_and_stem_load_the_same_profile(steps: Profile) -> None:
    folder = steps.path.parent
    loaded = [load_profile(folder / n) for n in ("s", "s.csv", "s.yaml", str(folder / "s"))]
    assert {p.sha256 for p in loaded} == {steps.sha256}
    expected = hashlib.sha256((folder / "s.csv").read_bytes() + (folder / "s.yaml").read_bytes())
    assert steps.sha256 == expected.hexdigest()
    assert steps.sidecar == folder / "s.yaml"
    assert steps.name == "s"


def test_csv_with_a_header_block(tmp_path: Path) -> None:
    path = tmp_path / "h.csv"
    path.write_text(
        "# name: with_header\n"
        "# channels:\n"
        "#   x: {unit: deg, treatment: linear}\n"
        "time,x\n0,0\n1,abc\n"
    )
    with pytest.raises(ProfileError, match=r"h\.csv: row 6: column 'x': non-numeric value 'abc'"):
        load_profile(path)
    path.write_text(path.read_text().replace("abc", "10"))
    p = load_profile(tmp_path / "h")
    assert p.name == "with_header"
    assert p.sidecar is None
    assert float(p.evaluate("x", 1.0)) == pytest.approx(math.radians(10))


def test_header_block_errors_point_at_csv_lines(tmp_path: Path) -> None:
    path = tmp_path / "h.csv"
    path.write_text("# channels:\n#   x: {unit: dgs, treatment: linear}\ntime,x\n0,0\n1,1\n")
    with pytest.raises(ProfileError, match=r"h\.csv:2: channels\.x\.unit: cannot parse unit 'dgs'"):
        load_profile(path)


def test_parquet_profile(tmp_path: Path) -> None:
    table = pa.table({"time": [0.0, 1.0, 2.0, 3.0], "x": pa.array([1, 2, 3, 4], pa.int64())})
    pq.write_table(table, tmp_path / "q.parquet")
    sidecar(tmp_path / "q.yaml", {"x": "unit: kN, treatment: linear"})
    p = load_profile(tmp_path / "q")
    assert p.path == tmp_path / "q.parquet"
    np.testing.assert_allclose(p.evaluate("x", 1.5), 2500.0)


@pytest.mark.parametrize(
    ("column", "pattern"),
    [
        (pa.array([1.0, None, 3.0, 4.0]), r"q\.parquet: row 2: column 'x': missing value \(null\)"),
        (pa.array([1.0, 2.0, math.inf, 4.0]), r"row 3: column 'x': infinite value inf"),
        (pa.array([1.0, 2.0, 3.0, math.nan]), r"row 4: column 'x': NaN value nan"),
        (pa.array(["1", "2", "x3", "4"]), r"row 3: column 'x': non-numeric value 'x3'"),
        (pa.array([b"1", b"2", b"3", b"4"]), r"row 1: column 'x': non-numeric value b'1' "
                                             r"\(type binary\)"),
    ],
    ids=["null", "inf", "nan", "string", "binary"],
)  # fmt: skip
def test_parquet_cell_errors_count_records_from_1(
    column: pa.Array, pattern: str, tmp_path: Path
) -> None:
    pq.write_table(pa.table({"time": [0.0, 1.0, 2.0, 3.0], "x": column}), tmp_path / "q.parquet")
    sidecar(tmp_path / "q.yaml", {"x": "unit: 1, treatment: linear"})
    with pytest.raises(ProfileError, match=pattern):
        load_profile(tmp_path / "q")


def test_profile_is_immutable(steps: Profile) -> None:
    with pytest.raises(ValueError, match="read-only"):
        steps.samples("ramp")[0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        steps.sample_times[0] = 1.0
    with pytest.raises(TypeError):
        steps.channels["x"] = steps.channels["on"]  # type: ignore[index]
    with pytest.raises(AttributeError):
        steps.name = "other"  # type: ignore[misc]


# --------------------------------------------------------------------------------------
# Validation errors: data


def _csv(tmp_path: Path, text: str, channels: dict[str, str] | None = None) -> Path:
    (tmp_path / "d.csv").write_text(text)
    sidecar(tmp_path / "d.yaml", channels or {"x": "unit: 1, treatment: linear"})
    return tmp_path / "d"


DATA_ERRORS = [
    ("time,x\n0,1\n1,abc\n2,3\n", r"d\.csv: row 3: column 'x': non-numeric value 'abc'$"),
    ("time,x\n0,1\n1,\n2,3\n", r"d\.csv: row 3: column 'x': empty cell \(missing value\)$"),
    ("time,x\n0,1\n1,nan\n2,3\n", r"row 3: column 'x': NaN value 'nan'$"),
    ("time,x\n0,1\n1,2\n2,-inf\n", r"row 4: column 'x': infinite value '-inf'$"),
    ("time,x\n0,1\n1,1e999\n2,3\n", r"row 3: column 'x': infinite value '1e999'$"),
    ("time,x\n0,a\n1,b\n2,c\n", r"row 2: column 'x': non-numeric value 'a' \(and 2 more bad "
                                r"cells in this column\)$"),
    ("time,x\n0,a\nb,1\n", r"^2 problems:\n  .*d\.csv: row 3: column 'time': non-numeric value "
                           r"'b'\n  .*d\.csv: row 2: column 'x': non-numeric value 'a'$"),
    ("time,x\n0,1\n1,2\n1,3\n", r"d\.csv: row 4: column 'time': time is not strictly "
                                r"increasing: 1 s follows 1 s at row 3$"),
    ("time,x\n0,1\n2,2\n1,3\n", r"row 4: column 'time': time is not strictly increasing: 1 "
                                r"s follows 2 s at row 3$"),
    ("time,x,x\n0,1,1\n1,2,2\n", r"d\.csv: row 1: column 'x': duplicate column \(columns 2 "
                                 r"and 3\)$"),
    ("time,x,y\n0,1,1\n1,2,2\n", r"d\.csv: row 1: column 'y': column is not declared in the "
                                 r"sidecar's channels$"),
    ("time,xx\n0,1\n1,2\n", r"column 'xx': column is not declared in the sidecar's channels "
                            r"\(did you mean 'x'\?\)"),
    ("t,x\n0,1\n1,2\n", r"missing column 'time' \[s\]"),
    ("time\n0\n1\n", r"d\.csv: row 1: missing column 'x' declared in .*d\.yaml:2$"),
    ("time,\n0,1\n1,2\n", r"row 1: column 2 has no name"),
    ("time,x\n0,1\n1,2,3\n", r"d\.csv: row 3: expected 2 fields as in the header, got 3$"),
    ("time,x\n0,1\n\n1,2\n", r"d\.csv: row 3: empty line \(expected 2 fields"),
    ("time,x\n0,1\n", r"d\.csv: the profile has 1 sample; at least 2 are needed$"),
    ("", r"d\.csv: row 1: no column header line \(the file is empty\)$"),
]


@pytest.mark.parametrize(
    ("text", "pattern"),
    DATA_ERRORS,
    ids=["non-numeric", "empty", "nan", "inf", "overflow", "many-bad", "two-columns",
         "time-equal", "time-decreasing", "duplicate-column", "undeclared-column",
         "undeclared-suggestion", "no-time", "missing-column", "unnamed-column",
         "ragged-row", "blank-line", "one-sample", "empty-file"],
)  # fmt: skip
def test_data_errors(text: str, pattern: str, tmp_path: Path) -> None:
    with pytest.raises(ProfileError, match=pattern):
        load_profile(_csv(tmp_path, text))


def test_trailing_blank_lines_are_ignored(tmp_path: Path) -> None:
    p = load_profile(_csv(tmp_path, "time,x\n0,1\n1,2\n\n\n"))
    assert p.stop == 1.0


@pytest.mark.parametrize(
    ("body", "n", "pattern"),
    [
        ("treatment: interpolate", 3, r"treatment 'interpolate' \(degree 3\): need at least 4, "
                                      r"got 3"),
        ("treatment: interpolate, degree: 5", 5, r"treatment 'interpolate' \(degree 5\): need "
                                                 r"at least 6, got 5"),
        ("treatment: smooth", 4, r"treatment 'smooth' \(method 'spline'\): need at least 5, "
                                 r"got 4"),
        ("treatment: smooth, method: lowpass, cutoff: 1", 15,
         r"treatment 'smooth' \(method 'lowpass'\): need at least 16, got 15"),
        ("treatment: smooth, method: lowpass, cutoff: 1, order: 3", 12,
         r"treatment 'smooth' \(method 'lowpass'\): need at least 13, got 12"),
    ],
    ids=["cubic", "quintic", "spline", "lowpass", "lowpass-odd"],
)  # fmt: skip
def test_too_few_samples(body: str, n: int, pattern: str, tmp_path: Path) -> None:
    # sosfiltfilt pads 3 (2 sections + 1 - first-order sections) samples each side and needs
    # more samples than that: order 4 = 2 second-order sections -> 15 (need 16); order 3 =
    # one second- and one first-order section -> 12 (need 13). n + 1 samples then load.
    t = np.arange(n) * 0.1  # 10 Hz: Nyquist 5 Hz
    write_csv(tmp_path / "d.csv", {"time": t, "x": t})
    sidecar(tmp_path / "d.yaml", {"x": f"unit: 1, {body}"})
    with pytest.raises(ProfileError, match=r"d\.csv: column 'x': too few samples for " + pattern):
        load_profile(tmp_path / "d")
    t = np.arange(n + 1) * 0.1
    write_csv(tmp_path / "d.csv", {"time": t, "x": t})
    assert load_profile(tmp_path / "d").channel("x").continuity >= 2


def test_lowpass_needs_a_cutoff_below_nyquist_and_a_uniform_grid(tmp_path: Path) -> None:
    t = np.arange(40) * 0.1  # 10 Hz -> Nyquist 5 Hz
    write_csv(tmp_path / "d.csv", {"time": t, "x": t})
    sidecar(tmp_path / "d.yaml", {"x": "unit: 1, treatment: smooth, method: lowpass, cutoff: 5"})
    with pytest.raises(
        ProfileError,
        match=r"d\.yaml:2: channels\.x\.cutoff: 5 Hz must be below the Nyquist frequency 5 Hz",
    ):
        load_profile(tmp_path / "d")
    t[5:] += 0.03
    write_csv(tmp_path / "d.csv", {"time": t, "x": t})
    with pytest.raises(ProfileError, match=r"method 'lowpass' needs uniformly sampled data"):
        load_profile(tmp_path / "d")


# --------------------------------------------------------------------------------------
# Validation errors: sidecar


def _side(tmp_path: Path, yaml_text: str) -> Path:
    write_csv(tmp_path / "d.csv", {"time": [0, 1, 2, 3, 4], "x": [0, 1, 2, 3, 4]})
    (tmp_path / "d.yaml").write_text(yaml_text)
    return tmp_path / "d"


SIDECAR_ERRORS = [
    ("channels:\n  x: {unit: dgs, treatment: linear}\n",
     r"d\.yaml:2: channels\.x\.unit: cannot parse unit 'dgs': unknown symbol 'dgs' \(did you "
     r"mean 'deg'"),
    ("channels:\n  x: {unit: 1, treatment: spline}\n",
     r"d\.yaml:2: channels\.x\.treatment: Input should be 'interpolate', 'smooth', 'hold' or "
     r"'linear' \(got 'spline'\)"),
    ("channels:\n  x:\n    unit: 1\n    treatment: linear\n    colour: red\n",
     r"d\.yaml:5: channels\.x\.colour: Extra inputs are not permitted$"),
    ("channels:\n  x: {treatment: linear}\n", r"d\.yaml:2: channels\.x\.unit: Field required$"),
    ("channels:\n  x: {unit: 1, treatment: smooth, degree: 5}\n",
     r"d\.yaml:2: channels\.x: option 'degree' does not apply to treatment 'smooth'"),
    ("channels:\n  x: {unit: 1, treatment: interpolate, degree: 4}\n",
     r"channels\.x\.degree: Input should be 3 or 5 \(got 4\)"),
    ("channels:\n  x: {unit: 1, treatment: smooth, method: lowpass}\n",
     r"channels\.x: method 'lowpass' needs 'cutoff' \[Hz\]"),
    ("channels:\n  x: {unit: 1, treatment: smooth, lam: -1}\n",
     r"channels\.x\.lam: Input should be greater than 0 \(got -1\)"),
    ("channels:\n  x: {unit: 1, treatment: smooth, cutoff: 2}\n",
     r"channels\.x: options 'cutoff' and 'order' need method 'lowpass'"),
    ("channels:\n  x: {unit: 1, treatment: linear}\n  x: {unit: 1, treatment: hold}\n",
     r"d\.yaml:3: duplicate key 'x' in channels \(first at line 2\)"),
    ("channels: {}\n", r"d\.yaml:1: channels: Dictionary should have at least 1 item"),
    ("name: x\n", r"d\.yaml:1: channels: Field required"),
    ("- a\n- b\n", r"d\.yaml: sidecar must be a YAML mapping with at least 'channels'"),
    ("channels:\n  x: {unit: 1, treatment: linear\n",
     r"d\.yaml:3: invalid YAML: expected ',' or '}', but got '<stream end>'"),
    ("time_unit: m\nchannels:\n  x: {unit: 1, treatment: linear}\n",
     r"d\.yaml:1: time_unit: 'm' \[m\] is not a unit of time"),
    ("channels:\n  x: {unit: 1, treatment: linear}\n  2x: {unit: 1, treatment: linear}\n",
     r"d\.yaml:3: channels\.2x: '2x' is not a valid channel name"),
    ("channels:\n  x: {unit: 1, treatment: linear}\n  time: {unit: s, treatment: linear}\n",
     r"channels\.time: 'time' is the time column, not a channel"),
    ("phases:\n  - {name: a, start: 0, end: 2}\n  - {name: b, start: 1, end: 3}\n"
     "channels:\n  x: {unit: 1, treatment: linear}\n",
     r"d\.yaml:3: phases\.1\.start: phase 'b' starts at 1, before the previous phase 'a' ends "
     r"\(2\); phases must be sorted and not overlap"),
    ("phases:\n  - {name: a, start: 2, end: 2}\nchannels:\n  x: {unit: 1, treatment: linear}\n",
     r"d\.yaml:2: phases\.0: start \(2\) must be before end \(2\)"),
    ("phases:\n  - {name: a, start: 0, end: 1}\n  - {name: a, start: 1, end: 2}\n"
     "channels:\n  x: {unit: 1, treatment: linear}\n",
     r"d\.yaml:3: phases\.1\.name: duplicate phase name 'a'"),
    ("phases:\n  - {name: a, start: 0, end: 9}\nchannels:\n  x: {unit: 1, treatment: linear}\n",
     r"d\.yaml:2: phases\[0\] 'a' \[0, 9\] s is outside the data's time range \[0, 4\] s"),
    ("channels:\n  x: {unit: dgs, treatment: linear}\ntime_unit: h2\n",
     r"^2 problems:\n  .*d\.yaml:2: channels\.x\.unit: .*\n  .*d\.yaml:3: time_unit: 'h2' "
     r"\[s2\] is not a unit of time$"),
]


@pytest.mark.parametrize(
    ("text", "pattern"),
    SIDECAR_ERRORS,
    ids=["unknown-unit", "bad-treatment", "extra-key", "missing-unit", "option-mismatch",
         "bad-degree", "lowpass-no-cutoff", "negative-lam", "cutoff-for-spline", "duplicate-key",
         "no-channels", "channels-missing", "not-a-mapping", "yaml-syntax", "time-unit",
         "bad-name", "time-channel", "phase-overlap", "phase-empty", "phase-name",
         "phase-outside", "all-problems"],
)  # fmt: skip
def test_sidecar_errors(text: str, pattern: str, tmp_path: Path) -> None:
    with pytest.raises(ProfileError, match=pattern):
        load_profile(_side(tmp_path, text))


def test_missing_files(tmp_path: Path) -> None:
    with pytest.raises(ProfileError, match=r"nothing: no profile found: expected a sidecar"):
        load_profile(tmp_path / "nothing")
    with pytest.raises(ProfileError, match=r"gone\.csv: profile data file not found"):
        load_profile(tmp_path / "gone.csv")
    with pytest.raises(ProfileError, match=r"gone\.yaml: sidecar file not found"):
        load_profile(tmp_path / "gone.yaml")
    write_csv(tmp_path / "lonely.csv", {"time": [0, 1], "x": [0, 1]})
    with pytest.raises(ProfileError, match=r"lonely\.csv: no sidecar: expected lonely\.yaml"):
        load_profile(tmp_path / "lonely.csv")
    sidecar(tmp_path / "empty.yaml", {"x": "unit: 1, treatment: linear"})
    with pytest.raises(ProfileError, match=r"empty\.yaml: no data file: expected one of"):
        load_profile(tmp_path / "empty")


def test_data_entry_in_the_sidecar(tmp_path: Path) -> None:
    write_csv(tmp_path / "numbers.csv", {"time": [0, 1], "x": [0, 1]})
    sidecar(tmp_path / "named.yaml", {"x": "unit: 1, treatment: linear"}, "data: numbers.csv")
    assert load_profile(tmp_path / "named").path == tmp_path / "numbers.csv"
    sidecar(tmp_path / "wrong.yaml", {"x": "unit: 1, treatment: linear"}, "data: missing.csv")
    with pytest.raises(ProfileError, match=r"wrong\.yaml:1: data: file 'missing\.csv' not found"):
        load_profile(tmp_path / "wrong")
    write_csv(tmp_path / "both.csv", {"time": [0, 1], "x": [0, 1]})
    write_csv(tmp_path / "other.csv", {"time": [0, 1], "x": [0, 1]})
    sidecar(tmp_path / "both.yaml", {"x": "unit: 1, treatment: linear"}, "data: other.csv")
    with pytest.raises(ProfileError, match=r"both\.yaml:1: data: names 'other\.csv', but the "
                       r"profile was opened as .*both\.csv"):  # fmt: skip
        load_profile(tmp_path / "both.csv")


def test_ambiguous_data_files(tmp_path: Path) -> None:
    write_csv(tmp_path / "a.csv", {"time": [0, 1], "x": [0, 1]})
    pq.write_table(pa.table({"time": [0.0, 1.0], "x": [0.0, 1.0]}), tmp_path / "a.parquet")
    sidecar(tmp_path / "a.yaml", {"x": "unit: 1, treatment: linear"})
    with pytest.raises(ProfileError, match=r"a\.yaml: ambiguous data file: both a\.parquet and "
                       r"a\.csv exist; name one with 'data:'"):  # fmt: skip
        load_profile(tmp_path / "a")


# --------------------------------------------------------------------------------------
# CSV read in bounded memory: streamed, chunk size invisible in the result

STREAM_CASES = {
    "header-block-crlf": b'# name: hb\n# channels:\n#   x: {unit: "1", treatment: linear, description: "it\'s"}\n'
                         b"time,x\r\n0,1.5\r\n1,2.25\r\n2,1e3\r\n\r\n\r\n",
    "bom-utf8-cell": "\ufeff# channels:\n#   x: {unit: 1, treatment: hold}\ntime,x\n0,1\n1,\u00e9\n".encode(),
    "bad-utf8-after-bom": b"\xef\xbb\xbf# channels:\n#   x: {unit: 1, treatment: hold}\ntime,x\n0,1\n1,\xc3\xa9\xff\n",
    "blank-inside": b"# channels:\n#   x: {unit: 1, treatment: hold}\ntime,x\n0,1\n\n1,2\n\n",
    "ragged": b"# channels:\n#   x: {unit: 1, treatment: hold}\ntime,x\n0,1\n1,2\n2,3,4\n",
    "cells": b"# channels:\n#   x: {unit: 1, treatment: hold}\ntime,x\n0,1\n1, 2 \n2,abc\n3,nan\n",
    "good": b"# channels:\n#   x: {unit: 1, treatment: linear}\ntime,x\n" + b"".join(
        b"%d,%.17g\n" % (i, math.sin(i)) for i in range(40)
    ),
}  # fmt: skip


def _outcome(path: Path) -> object:
    try:
        p = load_profile(path)
    except ProfileError as e:
        return str(e)
    return p.sha256, p.sample_times.tobytes(), {c: p.samples(c).tobytes() for c in p.channels}


@pytest.mark.parametrize("name", list(STREAM_CASES))
def test_csv_streaming_is_independent_of_the_chunk_sizes(
    name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import vib.profile_read

    path = tmp_path / "s.csv"
    path.write_bytes(STREAM_CASES[name])
    whole = _outcome(path)
    for stream_bytes, rows in ((1, 1), (2, 3), (7, 2), (64, 5)):
        # 1- and 2-byte reads split every multi-byte character and CRLF across reads
        monkeypatch.setattr(vib.profile_read, "_STREAM_BYTES", stream_bytes)
        monkeypatch.setattr(vib.profile_read, "_CSV_CHUNK_ROWS", rows)
        assert _outcome(path) == whole


@pytest.mark.parametrize(
    ("name", "pattern"),
    [("bad-utf8-after-bom", r"s\.csv:5: not UTF-8 text \(byte 64\)$"),  # the file offset, BOM included
     ("blank-inside", r"s\.csv: row 5: empty line \(expected 2 fields as in the header, got 0\)$"),
     ("ragged", r"s\.csv: row 6: expected 2 fields as in the header, got 3$"),
     ("cells", r"s\.csv: row 6: column 'x': non-numeric value 'abc' \(and 1 more bad cells in this column\)$"),
     ("bom-utf8-cell", r"s\.csv: row 5: column 'x': non-numeric value '\u00e9'$")],
    ids=["bad-utf8", "blank-inside", "ragged", "cells", "bom"],
)  # fmt: skip
def test_streamed_csv_errors(name: str, pattern: str, tmp_path: Path) -> None:
    path = tmp_path / "s.csv"
    path.write_bytes(STREAM_CASES[name])
    with pytest.raises(ProfileError, match=pattern):
        load_profile(path)


def test_trailing_blank_lines_and_crlf_are_ignored(tmp_path: Path) -> None:
    path = tmp_path / "s.csv"
    path.write_bytes(STREAM_CASES["header-block-crlf"])
    p = load_profile(path)
    assert p.samples("x").tolist() == [1.5, 2.25, 1000.0]


def test_csv_is_read_without_copies_of_its_text(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # 200 000 rows of three 17-digit numbers: 11.4 MB of text, 4.8 MB of float64 columns and
    # 0.6 MB of bad-cell masks. Reading the whole text (a str) and splitting it into lines
    # costs > 2x the file size in Python objects before parsing; streamed, the peak is the
    # columns, the masks, one read (64 kB) and one chunk of 2000 records (measured 6.6 MB).
    import tracemalloc

    import vib.profile_read

    n = 200_000
    t = np.arange(n, dtype=float) * 0.01
    path = write_csv(tmp_path / "big.csv", {"time": t, "a": np.sin(t) + 1 / 3, "b": np.cos(t) + 1 / 7})
    size = path.stat().st_size
    monkeypatch.setattr(vib.profile_read, "_CSV_CHUNK_ROWS", 2_000)
    monkeypatch.setattr(vib.profile_read, "_STREAM_BYTES", 1 << 16)
    tracemalloc.start()
    try:
        scan = vib.profile_read.scan_csv(path)
        table = vib.profile_read.read_csv(path, scan)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert table.columns[1][-1] == float("%.17g" % (math.sin(t[-1]) + 1 / 3))
    assert size > 11_000_000
    assert peak < 0.75 * size


# --------------------------------------------------------------------------------------
# load_profile(lazy=True): every check of a load, the fits on first use


def _message(load: Callable[[], object]) -> str:
    with pytest.raises(ProfileError) as info:
        load()
    return str(info.value)


@pytest.mark.parametrize(
    ("kind", "text"),
    [*(("data", t) for t, _ in DATA_ERRORS), *(("sidecar", t) for t, _ in SIDECAR_ERRORS)],
)
def test_a_lazy_load_refuses_a_bad_profile_with_the_same_error(kind: str, text: str, tmp_path: Path) -> None:
    stem = _csv(tmp_path, text) if kind == "data" else _side(tmp_path, text)
    assert _message(lambda: load_profile(stem, lazy=True)) == _message(lambda: load_profile(stem))


def test_a_lazy_load_checks_the_treatments_against_the_samples(tmp_path: Path) -> None:
    t = np.arange(40) * 0.1  # 10 Hz: Nyquist 5 Hz
    write_csv(tmp_path / "d.csv", {"time": t[:3], "x": t[:3]})
    sidecar(tmp_path / "d.yaml", {"x": "unit: 1, treatment: interpolate"})
    assert "need at least 4, got 3" in _message(lambda: load_profile(tmp_path / "d", lazy=True))
    write_csv(tmp_path / "d.csv", {"time": t, "x": t})
    sidecar(tmp_path / "d.yaml", {"x": "unit: 1, treatment: smooth, method: lowpass, cutoff: 5"})
    assert "below the Nyquist frequency" in _message(lambda: load_profile(tmp_path / "d", lazy=True))
    sidecar(tmp_path / "d.yaml", {"x": "unit: 1, treatment: linear"}, "phases:\n  - {name: p, start: 0, end: 9}")
    assert "outside the data's time range" in _message(lambda: load_profile(tmp_path / "d", lazy=True))


def test_a_lazy_profile_fits_each_channel_once_on_first_use(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import vib.profile

    monkeypatch.setenv("VIB_PROFILE_CACHE", "off")
    fitted: list[str] = []
    fit = vib.profile.fit_curve

    def counting(spec: object, times: Array, values: Array) -> object:
        fitted.append(str(getattr(spec, "treatment", "")))
        return fit(spec, times, values)  # type: ignore[arg-type]

    monkeypatch.setattr(vib.profile, "fit_curve", counting)
    t = np.arange(200) * 0.05  # 20 Hz
    rng = np.random.default_rng(3)
    columns = {"time": t, "a": np.sin(t), "b": np.cos(t) + 0.01 * rng.standard_normal(t.size),
               "c": np.sin(2 * t) + 0.01 * rng.standard_normal(t.size), "d": t**2, "e": np.floor(t)}  # fmt: skip
    pq.write_table(pa.table(columns), tmp_path / "m.parquet")  # the Parquet reader too
    sidecar(tmp_path / "m.yaml", {"a": "unit: deg, treatment: interpolate, degree: 5",
                                  "b": "unit: kN, treatment: smooth",
                                  "c": "unit: 1, treatment: smooth, method: lowpass, cutoff: 2",
                                  "d": "unit: m, treatment: linear", "e": "unit: 1, treatment: hold"},
            "name: mission\nphases:\n  - {name: all, start: 0, end: 9.95}")  # fmt: skip
    eager = load_profile(tmp_path / "m")
    assert len(fitted) == 5
    fitted.clear()

    lazy = load_profile(tmp_path / "m", lazy=True)
    assert (lazy.sha256, lazy.name, lazy.phases, lazy.start, lazy.stop) == (
        eager.sha256, eager.name, eager.phases, eager.start, eager.stop)  # fmt: skip
    assert list(lazy.channels) == list(eager.channels) == ["a", "b", "c", "d", "e"]
    assert len(lazy.channels) == 5
    assert "b" in lazy.channels
    assert "z" not in lazy.channels
    assert lazy.channels.get("z") is None
    assert fitted == []  # names, membership: nothing fitted
    with pytest.raises(ProfileError, match="unknown channel 'bb'"):
        lazy.evaluate("bb", 1.0)
    assert fitted == []

    assert lazy.channel("b") == eager.channel("b")  # residuals and the GCV choice included
    assert fitted == ["smooth"]
    grid = np.linspace(0.0, 9.95, 397)
    for name in eager.channels:
        for k in (0, 1, 2):
            assert lazy.evaluate(name, grid, k).tobytes() == eager.evaluate(name, grid, k).tobytes()
        assert lazy.samples(name).tobytes() == eager.samples(name).tobytes()
    assert sorted(fitted) == ["hold", "interpolate", "linear", "smooth", "smooth"]  # each once
    assert dict(lazy.channels) == dict(eager.channels)
    assert len(fitted) == 5
