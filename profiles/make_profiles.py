#!/usr/bin/env python
"""Generate vib's reference flight profiles, deterministically.

Usage::

    python profiles/make_profiles.py                 # seed_example + short_haul (+ plots)
    python profiles/make_profiles.py long_haul       # the 8 h scale-test profile (not committed)
    python profiles/make_profiles.py --out DIR --no-plots seed_example

Every number is seeded (``numpy.random.default_rng`` with a fixed seed per profile) and
written with fixed decimals, so that the same numpy/scipy/pyarrow versions reproduce the
committed files byte for byte; ``tests/test_profiles_reference.py`` checks that.
Parameters come from ``docs/data.md`` and are cited by section; the provenance tags
are docs/data.md's: [V] verified, [V-sim] simulator data, [R] recalled (not re-verified),
[D] derived or assumed here. See ``profiles/README.md`` for the channel list.

Sign conventions (also in every sidecar):
- surface angles are positive trailing-edge down (elevator: nose-down; rudder:
  trailing-edge left); spoilers and flaps positive deployed; gear 0 = down-locked,
  80 deg = retracted;
- every ``*_moment`` is the external (aerodynamic or gravity) moment acting on the surface
  about its hinge, positive in the direction of positive angle. It opposes the deflection,
  so the actuator supplies ``-moment`` (plus the inertia and friction of its own model).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt
from scipy.ndimage import gaussian_filter1d

Array = npt.NDArray[np.float64]

HERE = Path(__file__).resolve().parent
PROFILES = ("seed_example", "short_haul", "long_haul")
COMMITTED = ("seed_example", "short_haul")
SEEDS = {"seed_example": 2002_0601, "short_haul": 2002_0602, "long_haul": 2002_0603}

# ---------------------------------------------------------------------------------------
# Units (exact definitions; the generator does not use vib.units, so that loading the
# files through vib.units is an independent check of the conversions)
FT = 0.3048  # m
KT = 1852.0 / 3600.0  # m/s
DEG = math.pi / 180.0  # rad
RPM = 2.0 * math.pi / 60.0  # rad/s
G0 = 9.80665  # m/s2

# ---------------------------------------------------------------------------------------
# Sourced parameters
N2_100 = 14460.0  # rpm, CFM56-5B N2 at 100 % [R] (type certificate value, not re-verified)
CRUISE_FUEL_FLOW = 0.3425  # kg/s per engine, CFM56-5B4 cruise [D] docs/data.md §5.1
FF_TAKEOFF, FF_CLIMB_OUT, FF_APPROACH, FF_IDLE = 1.166, 0.961, 0.326, 0.107  # kg/s [V] §5.1
C_H_DELTA = 0.6  # 1/rad, |hinge-moment derivative| of a plain flap surface [R] §1.1, §6.3
C_H_ALPHA = 0.2  # 1/rad, |hinge moment per angle of attack| [R] §6.3
TAIL_EFFICIENCY = 0.9  # q_tail / q at the empennage [R] typical 0.85-0.95 (assumption)
AILERON_S, AILERON_C = 1.93, 0.58  # m2, m: §1.1 cruise hinge-moment check
ELEVATOR_SPAN, ELEVATOR_C = 6.0, 1.125  # m [V-sim] §1.1 FBW A320ElevatorFactory
RUDDER_SPAN, RUDDER_C = 6.65, 1.8  # m [V-sim] §1.1 FBW A320RudderFactory
SPOILER_SPAN, SPOILER_C = 1.785, 0.685  # m [V-sim] §1.1 FBW A320SpoilerFactory
FLAP_S, FLAP_C = 10.5, 1.5  # m2, m per wing [R] low confidence (not in docs/data.md)
GEAR_MASS, GEAR_LENGTH = 700.0, 3.45  # kg, m: main gear leg [V-sim] §2.1
GEAR_SWING = 80.0  # deg [V-sim] §2.1
CABIN_AIR_GROUND, CABIN_AIR_FL390 = 1.00, 1.06  # kg/s both packs [V-sim] §4.1 (DynTherM)
WAI_PER_WING = 0.3  # kg/s [R] low confidence §4.1 (0.2-0.5 per wing)
# Electro-thermal WIPS: half the energy of the pneumatic system (§3.3(b) [V] lavionnaire):
# 0.6 kg/s * 1005 J/(kg K) * (232 - (-10)) K = 146 kW thermal; half = 73 kW -> 75 kW [D].
WIPS_POWER = 75e3  # W
ELEC_TOTAL_KW = {  # FBW A32NX bus totals without galleys [V-sim] §3.3(a)
    "taxi_out": 58.6, "takeoff": 64.7, "initial_climb": 64.7, "climb": 74.4, "cruise": 74.4,
    "descent": 74.4, "approach": 58.5, "landing": 58.5, "taxi_in": 61.3,
}  # fmt: skip
AVIONICS_KW = 7.5  # 5-10 kW [R] §3.3(b)
LIGHTING_KW, LANDING_LIGHTS_KW = 4.5, 1.5  # 3-6 kW plus 1-2 kW [R] §3.3(b)
FUEL_PUMP_KW = 0.75  # each, 0.5-1 kW [R] §3.3(b); 6 running with centre fuel, then 4
HEATING_GROUND_KW, HEATING_FLIGHT_KW = 3.0, 4.5  # window/probe/drain 3-6 kW [R] §3.3(b)

# Aircraft performance (OpenAP, docs/data.md §5.1, §6.1, §9.2): A320 with CFM56-5B4 engines
AIRCRAFT, ENGINE = "A320", "CFM56-5B4"
TAKEOFF_MASS = 64000.0  # kg [D] §9.2: OEW 42.6 t + 150 pax x 95 kg + 7.2 t fuel (block + reserve)
F_MAX_SLS = 117.9e3  # N per engine, CFM56-5B4 rated thrust [V] §5.1
IDLE_SETTING = 0.07  # ICAO idle thrust setting [V] §6.1

PHASE_NAMES = (
    "taxi_out", "takeoff", "initial_climb", "climb", "cruise", "descent", "approach",
    "landing", "taxi_in",
)  # fmt: skip


# ---------------------------------------------------------------------------------------
# Atmosphere and airspeed


def isa_pressure(alt_m: Array) -> Array:
    """ISA static pressure [Pa] below 20 km (ICAO Doc 7488; standard, not in docs/data.md)."""
    tropo = 101325.0 * (1.0 - 2.25577e-5 * np.minimum(alt_m, 11000.0)) ** 5.25588
    return np.where(alt_m <= 11000.0, tropo, 22632.06 * np.exp(-(alt_m - 11000.0) / 6341.62))


def isa_density_ratio(alt_m: Array) -> Array:
    """ISA density over sea-level density, below 20 km."""
    temperature = 288.15 - 0.0065 * np.minimum(alt_m, 11000.0)
    return (isa_pressure(alt_m) / temperature) / (101325.0 / 288.15)


def mach_from_cas(cas: Array, pressure: Array) -> Array:
    """Mach number from calibrated airspeed [m/s] and static pressure [Pa] (subsonic)."""
    a0, p0 = 340.294, 101325.0
    qc = p0 * ((1.0 + 0.2 * (cas / a0) ** 2) ** 3.5 - 1.0)
    return np.sqrt(5.0 * ((qc / pressure + 1.0) ** (2.0 / 7.0) - 1.0))


def smooth_min(a: Array, b: Array | float, k: float) -> Array:
    """C-infinity minimum of a and b with blending scale k (error at most k ln 2)."""
    m = np.minimum(a, b)
    return m - k * np.log(np.exp(-(a - m) / k) + np.exp(-(b - m) / k))


# ---------------------------------------------------------------------------------------
# Smooth signal building blocks


def smoothstep(u: Array) -> Array:
    """Quintic minimum-jerk step 0 -> 1 on [0, 1] (C2 at both ends)."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10.0 + u * (-15.0 + 6.0 * u))


def _smooth_ramp(x: Array, width: float) -> Array:
    """Ramp max(0, x) with its corner rounded over [-width/2, width/2] (C3).

    R(x) = width * P(x/width + 1/2) with P' = smoothstep: P(u) = 2.5u^4 - 3u^5 + u^6 on
    [0, 1], 0 below and u - 1/2 above, so R is exactly 0 left of the corner and exactly x
    right of it.
    """
    u = x / width + 0.5
    inner = u**4 * (2.5 + u * (-3.0 + u))
    return width * np.where(u <= 0.0, 0.0, np.where(u >= 1.0, u - 0.5, inner))


def rounded_pwl(t: Array, knots: Sequence[tuple[float, float]], width: float) -> Array:
    """Piecewise-linear function through ``knots`` with every corner rounded over ``width``.

    Constant before the first and after the last knot. A corner at t_i starts bending at
    t_i - width/2; segments must be longer than ``width``. The result is C3.
    """
    times = [k[0] for k in knots]
    values = [k[1] for k in knots]
    if any(b - a < width - 1e-9 for a, b in zip(times, times[1:], strict=False)):
        msg = f"knots closer than the rounding width {width} s: {times}"
        raise ValueError(msg)
    out = np.full_like(t, values[0])
    slopes = [0.0]
    slopes += [(values[i + 1] - values[i]) / (times[i + 1] - times[i]) for i in range(len(knots) - 1)]
    slopes += [0.0]
    for i, t_i in enumerate(times):
        kink = slopes[i + 1] - slopes[i]
        if kink != 0.0:
            out = out + kink * _smooth_ramp(t - t_i, width)
    return out


def band_noise(
    t: Array, rng: np.random.Generator, f_lo: float, f_hi: float, n: int = 24
) -> Array:
    """Unit-RMS band-limited noise: n sines, frequencies uniform in [f_lo, f_hi] Hz."""
    freq = rng.uniform(f_lo, f_hi, n)
    phase = rng.uniform(0.0, 2.0 * math.pi, n)
    out = np.zeros_like(t)
    for f, p in zip(freq, phase, strict=True):
        out += np.sin(2.0 * math.pi * f * t + p)
    return out * math.sqrt(2.0 / n)


def soft_positive(x: Array, width: float) -> Array:
    """Smooth max(0, x): 0 for x <= 0, x^3/(x^2 + width^2) above (C2 at 0, -> x)."""
    xp = np.maximum(x, 0.0)
    return xp**3 / (xp**2 + width**2)


def hinge_moment(q: Array, area: float, chord: float, angle_deg: Array) -> Array:
    """Aerodynamic hinge moment [N.m]: H = -q S c |C_h_delta| delta (§1.1, §6.3)."""
    return -q * area * chord * C_H_DELTA * angle_deg * DEG


# ---------------------------------------------------------------------------------------
# Writers (byte-deterministic)


def _normalise(values: Array, decimals: int) -> Array:
    return np.round(np.asarray(values, dtype=np.float64), decimals) + 0.0  # no "-0.0"


def write_csv(path: Path, columns: Sequence[tuple[str, Array, int]]) -> None:
    """Write columns with fixed decimals, '\\n' line ends, no index."""
    header = ",".join(name for name, _, _ in columns)
    cells = [
        np.char.mod(f"%.{decimals}f", _normalise(values, decimals))
        for _, values, decimals in columns
    ]
    rows = [",".join(row) for row in zip(*cells, strict=True)]
    _atomic_write(path, (header + "\n" + "\n".join(rows) + "\n").encode("ascii"))


def write_parquet(path: Path, columns: Sequence[tuple[str, Array, int]]) -> None:
    """Write float64 columns (rounded to fixed decimals) with zstd, no timestamps."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({name: _normalise(values, decimals) for name, values, decimals in columns})
    tmp = path.with_name(path.name + ".tmp")
    pq.write_table(
        table,
        tmp,
        compression="zstd",
        compression_level=9,
        use_dictionary=True,
        use_byte_stream_split=False,
        write_statistics=False,
        store_schema=False,
        data_page_version="1.0",
        version="2.6",
    )
    os.replace(tmp, path)


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


@dataclass(frozen=True)
class ChannelMeta:
    name: str
    unit: str
    treatment: str
    description: str
    group: str
    decimals: int
    degree: int | None = None


def write_sidecar(
    path: Path,
    name: str,
    description: str,
    data_file: str,
    phases: Sequence[tuple[str, float, float]],
    channels: Sequence[ChannelMeta],
) -> None:
    """Write the YAML sidecar by hand (fixed key order; strings JSON-quoted, valid YAML)."""
    q = lambda s: json.dumps(s, ensure_ascii=False)  # noqa: E731
    lines = [
        "# Generated by profiles/make_profiles.py; do not edit (regenerate instead).",
        f"name: {name}",
        f"description: {q(description)}",
        f"data: {data_file}",
        "time_unit: s",
        "phases:",
    ]
    lines += [f"  - {{name: {p}, start: {s:.1f}, end: {e:.1f}}}" for p, s, e in phases]
    lines.append("channels:")
    for c in channels:
        lines += [
            f"  {c.name}:",
            f"    unit: {q(c.unit)}",
            f"    treatment: {c.treatment}",
        ]
        if c.degree is not None:
            lines.append(f"    degree: {c.degree}")
        lines += [f"    group: {q(c.group)}", f"    description: {q(c.description)}"]
    _atomic_write(path, ("\n".join(lines) + "\n").encode("utf-8"))


# ---------------------------------------------------------------------------------------
# seed_example: the seed paper's Fig. 11 case (50 s, aileron angle and hinge moment)


def seed_example_signals() -> dict[str, Array]:
    """Return the seed example's time grid, true signals and 'measured' signals.

    Keys: ``time`` [s], ``angle``/``moment`` (true, deg and N.m), ``angle_measured``,
    ``moment_measured``, ``spool_speed`` [rpm], ``fuel_flow_base`` [kg/s], and ``q`` [Pa].
    """
    rng = np.random.default_rng(SEEDS["seed_example"])
    t = np.arange(5001) / 100.0  # s
    # Cruise point of §1.1: FL370, M 0.78 -> q = 0.7 p M^2 = 9.2 kPa.
    q = 0.7 * float(isa_pressure(np.array([37000 * FT]))[0]) * 0.78**2
    # Turbulence corrections, §6.3 "light turbulence": sigma 0.8 deg, 0.1-1 Hz.
    turbulence = 0.8 * band_noise(t, rng, 0.1, 1.0)
    # Roll manoeuvre (§6.3 turn entry/exit): 6 deg for 3 s at roll-in, -6 deg at roll-out.
    roll = rounded_pwl(t, [(10.0, 0.0), (11.0, 6.0), (14.0, 6.0), (15.5, 0.0)], 0.5)
    roll -= rounded_pwl(t, [(32.0, 0.0), (33.0, 6.0), (36.0, 6.0), (37.5, 0.0)], 0.5)
    angle = turbulence + roll  # deg
    # Gust angle of attack (sigma 0.3 deg, 0.2-2 Hz) adds C_h_alpha * alpha to the moment.
    gust_alpha = 0.3 * band_noise(t, rng, 0.2, 2.0)
    moment = hinge_moment(q, AILERON_S, AILERON_C, angle)
    moment -= q * AILERON_S * AILERON_C * C_H_ALPHA * gust_alpha * DEG
    # Sensor noise [D]: RVDT 0.05 deg, strain-gauge hinge moment 5 N.m (white, 100 Hz).
    angle_meas = angle + 0.05 * rng.standard_normal(t.size)
    moment_meas = moment + 5.0 * rng.standard_normal(t.size)
    return {
        "time": t,
        "angle": angle,
        "moment": moment,
        "angle_measured": angle_meas,
        "moment_measured": moment_meas,
        "spool_speed": np.full_like(t, 0.93 * N2_100),  # rpm, 93 % N2 in cruise [R]
        "fuel_flow_base": np.full_like(t, CRUISE_FUEL_FLOW),
        "q": np.full_like(t, q),
    }


def make_seed_example(out: Path) -> list[Path]:
    """50 s of 'measured' aileron angle and hinge moment at cruise, 100 Hz with noise."""
    sig = seed_example_signals()
    q = float(sig["q"][0])
    data = out / "seed_example.csv"
    write_csv(
        data,
        [
            ("time", sig["time"], 2),
            ("aileron_angle", sig["angle_measured"], 4),
            ("aileron_moment", sig["moment_measured"], 2),
            ("spool_speed", sig["spool_speed"], 1),
            ("fuel_flow_base", sig["fuel_flow_base"], 4),
        ],
    )
    k_delta = q * AILERON_S * AILERON_C * C_H_DELTA * DEG
    channels = [
        ChannelMeta(
            "aileron_angle", "deg", "smooth",
            "Aileron deflection, positive trailing-edge down, as measured (RVDT noise "
            "sigma 0.05 deg [D]): cruise turbulence corrections (sigma 0.8 deg, 0.1-1 Hz) and "
            "a roll manoeuvre of +-6 deg (docs/data.md §6.3).",
            "aileron angle", 4,
        ),
        ChannelMeta(
            "aileron_moment", "N.m", "smooth",
            f"Aerodynamic hinge moment on the aileron, positive in the direction of positive "
            f"angle (the actuator supplies minus this), as measured (noise sigma 5 N.m [D]): "
            f"H = -q S c (C_h_delta delta + C_h_alpha alpha_gust), q = {q:.0f} Pa (FL370, "
            f"M 0.78), S = 1.93 m2, c = 0.58 m, C_h_delta = 0.6/rad -> {k_delta:.1f} N.m/deg "
            "(docs/data.md §1.1), C_h_alpha = 0.2/rad [R], gust alpha sigma 0.3 deg.",
            "aileron moment", 2,
        ),
        ChannelMeta(
            "spool_speed", "rpm", "interpolate",
            "Engine HP spool speed N2, constant cruise 93 % of 14460 rpm (CFM56-5B 100 % N2 "
            "[R]).",
            "spool speed", 1,
        ),
        ChannelMeta(
            "fuel_flow_base", "kg/s", "hold",
            "Baseline fuel flow per engine without off-takes: CFM56-5B4 cruise 22.24 kN x "
            "0.0154 kg/(kN s) = 0.3425 kg/s (docs/data.md §5.1).",
            "fuel flow", 4,
        ),
    ]  # fmt: skip
    side = out / "seed_example.yaml"
    write_sidecar(
        side,
        "seed_example",
        "The seed paper's Fig. 11 example: 50 s of aileron angle and hinge moment in cruise "
        "(FL370, M 0.78), 100 Hz 'measured' data with sensor noise, so that the inverse EMA "
        "model needs smoothed phi, phi_dot and phi_ddot. Synthetic, seeded "
        f"(numpy seed {SEEDS['seed_example']}).",
        data.name,
        [("cruise", 0.0, 50.0)],
        channels,
    )
    return [data, side]


# ---------------------------------------------------------------------------------------
# Missions (short_haul, long_haul)


@dataclass(frozen=True)
class Mission:
    """A mission's timeline and events; everything else follows docs/data.md §6."""

    name: str
    durations_min: tuple[float, ...]  # per PHASE_NAMES
    cruise_levels: tuple[tuple[float, float], ...]  # (minutes into cruise, flight level ft)
    turns: dict[str, int]  # phase -> number of turns (roll-in/roll-out pairs)
    turbulence: tuple[tuple[float, float], ...]  # (minutes into cruise, duration min)
    galley_cruise: tuple[tuple[float, float], ...]  # (minutes into cruise, kW) steps
    description: str
    data_file: str
    extra: dict[str, float] = field(default_factory=dict)
    # profile families (vib/uncertainty.py): a derived mission keeps its base's noise seed
    # and may switch the icing periods off
    seed: int | None = None
    icing: bool = True


SHORT_HAUL = Mission(
    name="short_haul",
    # docs/data.md §6.2 durations; cruise shortened from 38 to 30.1 min so that the block time
    # is the table's 1 h 35 min (the listed durations add up to 102.9 min; 500 NM leaves
    # about 225 NM = 30 min at 450 kt TAS after a 22 min climb and a 17 min descent).
    durations_min=(12.0, 0.7, 2.2, 22.0, 30.1, 17.0, 4.0, 1.0, 6.0),
    cruise_levels=((0.0, 35000.0),),
    turns={"climb": 2, "cruise": 2, "descent": 2, "approach": 2},
    turbulence=((12.0, 5.0),),
    galley_cruise=((0.0, 25.0), (20.0, 12.0)),
    description=(
        "A320-class short-haul mission, about 500 NM and 95 min block (docs/data.md §6.2): "
        "taxi-out with flight-control check, take-off, initial climb, climb to FL350, "
        "cruise at M 0.78 with turns and a moderate-turbulence patch, descent with "
        "speedbrakes, approach with flap steps and gear extension, landing roll with ground "
        "spoilers, taxi-in. Surfaces per §6.3 statistics and §1.1 limits; loads per §3.3, "
        "§4.1, §5.1. Synthetic, seeded."
    ),
    data_file="short_haul.parquet",
)

LONG_HAUL = Mission(
    name="long_haul",
    durations_min=(15.0, 0.7, 2.2, 24.0, 410.0, 20.0, 4.0, 1.0, 8.0),
    cruise_levels=((0.0, 35000.0), (120.0, 37000.0), (300.0, 39000.0)),
    turns={"climb": 2, "cruise": 8, "descent": 2, "approach": 2},
    turbulence=((45.0, 10.0), (200.0, 15.0), (350.0, 8.0)),
    galley_cruise=((0.0, 25.0), (40.0, 12.0), (300.0, 25.0), (330.0, 12.0)),
    description=(
        "Scale-test mission of more than 8 h with the short_haul channels and A320-class "
        "systems (an A320 does not fly 8 h; use it for run time and memory, not for fuel "
        "figures): cruise with step climbs FL350 -> FL370 -> FL390. Generated on demand, "
        "not committed. Synthetic, seeded."
    ),
    data_file="long_haul.parquet",
)


def _phase_bounds(mission: Mission) -> list[tuple[str, float, float]]:
    bounds = []
    start = 0.0
    for name, minutes in zip(PHASE_NAMES, mission.durations_min, strict=True):
        end = start + round(minutes * 60.0, 1)
        bounds.append((name, start, end))
        start = end
    return bounds


def _first_crossing(t: Array, alt_ft: Array, level: float, t0: float, t1: float, up: bool) -> float:
    window = (t >= t0) & (t <= t1)
    hit = (alt_ft >= level) if up else (alt_ft <= level)
    idx = np.flatnonzero(window & hit)
    if idx.size == 0:
        msg = f"altitude never crosses {level} ft in [{t0}, {t1}] s"
        raise ValueError(msg)
    return float(t[idx[0]])


def make_mission(mission: Mission, out: Path) -> list[Path]:
    """Generate a mission's Parquet data file and sidecar."""
    seed = SEEDS[mission.name] if mission.seed is None else mission.seed
    rng = np.random.default_rng(seed)
    phases = _phase_bounds(mission)
    ph = {name: (s, e) for name, s, e in phases}
    stop = phases[-1][2]
    t = np.arange(int(round(stop * 10.0)) + 1) / 10.0  # 10 Hz grid [s]

    # -- phase index (hold)
    phase_idx = np.zeros_like(t)
    for i, (_, s, _) in enumerate(phases):
        phase_idx[t >= s] = i

    # -- altitude [ft]: rounded piecewise-linear (§6.1 OpenAP climb/descent schedule)
    to_s, to_e = ph["takeoff"]
    t_liftoff = to_s + 38.0  # roll 33 s, rotation 5 s within the 42 s phase
    ic_s, ic_e = ph["initial_climb"]
    cl_s, cl_e = ph["climb"]
    cr_s, cr_e = ph["cruise"]
    de_s, de_e = ph["descent"]
    ap_s, ap_e = ph["approach"]
    la_s, la_e = ph["landing"]
    t_touchdown = la_s + 8.0
    first_fl = mission.cruise_levels[0][1]
    # climb segments to FL150 / FL240 / top at 2000 / 1400 / 1000 fpm (OpenAP, §6.1),
    # time-scaled to the phase length
    seg = np.array([(15000 - 3000) / 2000, (24000 - 15000) / 1400, (first_fl - 24000) / 1000])
    seg_t = np.cumsum(seg / seg.sum() * (cl_e - cl_s))
    knots: list[tuple[float, float]] = [
        (t_liftoff + 2.0, 0.0),  # corner rounded over 4 s: rises from exactly t_liftoff
        (ic_e, 3000.0),
        (cl_s + seg_t[0], 15000.0),
        (cl_s + seg_t[1], 24000.0),
        (cl_e, first_fl),
    ]
    level = first_fl
    for minutes, fl in mission.cruise_levels[1:]:
        t_step = cr_s + minutes * 60.0
        knots += [(t_step, level), (t_step + (fl - level) / 1000.0 * 60.0, fl)]  # 1000 fpm
        level = fl
    # descent to FL240 at 1000 fpm, to FL100 at 3500 fpm, to 3000 ft: time-scaled
    dseg = np.array([(level - 24000) / 1000, (24000 - 10000) / 3500, (10000 - 3000) / 1500])
    dseg_t = np.cumsum(dseg / dseg.sum() * (de_e - de_s))
    knots += [
        (de_s, level),
        (de_s + dseg_t[0], 24000.0),
        (de_s + dseg_t[1], 10000.0),
        (de_e, 3000.0),
        (ap_e, 50.0),
        (t_touchdown - 2.0, 0.0),  # flare: reaches exactly 0 at touchdown
    ]
    altitude = np.maximum(rounded_pwl(t, knots, 4.0), 0.0)
    alt_m = altitude * FT
    pressure = isa_pressure(alt_m)

    # -- airspeed [kt CAS on the ground = ground speed] and Mach
    t_fl100_up = _first_crossing(t, altitude, 10000.0, cl_s, cl_e, up=True)
    t_fl100_dn = _first_crossing(t, altitude, 10000.0, de_s, de_e, up=False)
    tx_s, tx_e = ph["taxi_out"]
    ti_s, ti_e = ph["taxi_in"]
    speed_knots = [
        (tx_s + 240.0, 0.0), (tx_s + 270.0, 15.0), (tx_e - 150.0, 15.0), (tx_e - 120.0, 0.0),
        (to_s, 0.0), (t_liftoff, 150.0), (ic_s + 20.0, 175.0), (ic_e, 175.0),
        (cl_s + 30.0, 250.0), (t_fl100_up, 250.0), (t_fl100_up + 60.0, 290.0),
        (t_fl100_dn - 60.0, 290.0), (t_fl100_dn, 250.0), (ap_s, 250.0), (ap_s + 60.0, 200.0),
        (ap_s + 120.0, 170.0), (ap_s + 150.0, 150.0), (ap_s + 200.0, 137.0),
        (t_touchdown, 137.0), (la_e - 5.0, 20.0), (la_e + 20.0, 15.0), (ti_e - 90.0, 15.0),
        (ti_e - 60.0, 0.0),
    ]  # fmt: skip
    cas_kt = np.maximum(rounded_pwl(t, speed_knots, 4.0), 0.0)
    mach = smooth_min(mach_from_cas(cas_kt * KT, pressure), 0.78, 0.002)  # M 0.78 cap, §6.1
    q = 0.7 * pressure * mach**2  # dynamic pressure [Pa]

    # -- engine: spool speed N2 [% of 14460 rpm] and baseline fuel flow [kg/s per engine]
    # Both engines run at ground idle (60 % [R]) from t = 0 to the end: the start on APU
    # power and the shut-down at the gate are outside the profile, so that engine-driven
    # generators and pumps always turn.
    n2_knots = [
        (to_s + 2.0, 60.0), (to_s + 8.0, 98.0), (ic_s + 60.0, 98.0), (ic_s + 66.0, 96.0),
        (cl_e - 10.0, 95.0), (cl_e + 10.0, 93.0), (de_s, 93.0), (de_s + 8.0, 72.0),
        (ap_s, 72.0), (ap_s + 8.0, 82.0), (t_touchdown + 2.0, 82.0), (t_touchdown + 6.0, 88.0),
        (t_touchdown + 21.0, 88.0), (t_touchdown + 28.0, 60.0),
    ]  # fmt: skip  (cruise 93 %, flight idle 72 %, approach 82 %, reverse 88 % [R])
    n2_pct = rounded_pwl(t, n2_knots, 3.0)
    spool_rpm = n2_pct / 100.0 * N2_100
    fuel = np.full_like(t, FF_IDLE)
    sigma_ratio = isa_density_ratio(alt_m)
    sigma_3000 = float(isa_density_ratio(np.array([3000.0 * FT]))[0])
    # climb: ICAO climb-out flow lapsed with density, (sigma/sigma_3000ft)^0.8 [D assumption]
    ff_climb = FF_CLIMB_OUT * np.minimum(sigma_ratio / sigma_3000, 1.0) ** 0.8
    segments = [
        ((to_s, ic_s + 60.0), FF_TAKEOFF),
        ((ic_s + 60.0, ic_e), FF_CLIMB_OUT),
        ((cl_s, cl_e), ff_climb),
        ((cr_s, cr_e), CRUISE_FUEL_FLOW),
        ((ap_s, t_touchdown + 2.0), FF_APPROACH),
        ((t_touchdown + 6.0, t_touchdown + 24.0), 0.5),  # reverse thrust [D]
    ]
    for (a, b), value in segments:
        sel = (t >= a) & (t < b)
        fuel[sel] = value[sel] if isinstance(value, np.ndarray) else value
    for a, b, value in _cruise_step_climbs(t, mission, cr_s, ff_climb):
        fuel[(t >= a) & (t < b)] = value[(t >= a) & (t < b)]
    # engines spool over about 5 s: linear ramps between the levels (treatment linear)
    fuel = _ramp_steps(t, fuel, 5.0)

    # -- flaps [deg] (A320 CONF 2 = 15, CONF 3 = 20, FULL = 35 deg flap [R]) and droop
    flap = rounded_pwl(
        t,
        [
            (tx_e - 240.0, 0.0), (tx_e - 225.0, 15.0), (ic_s + 50.0, 15.0), (ic_s + 80.0, 0.0),
            (ap_s + 60.0, 0.0), (ap_s + 80.0, 15.0), (ap_s + 110.0, 15.0), (ap_s + 118.0, 20.0),
            (ap_s + 140.0, 20.0), (ap_s + 160.0, 35.0), (ti_s + 30.0, 35.0), (ti_s + 70.0, 0.0),
        ],
        3.0,
    )  # fmt: skip
    droop = 5.0 * smoothstep(flap / 10.0)  # ailerons droop 5 deg with flaps extended, §1.1

    # -- landing gear [deg]: retraction at lift-off + 5 s in about 10 s, extension near
    #    1800 ft in about 12 s (§6.2, §2.1 8-12 s [R])
    t_gear_up = t_liftoff + 5.0
    t_gear_dn = _first_crossing(t, altitude, 1800.0, ap_s, ap_e, up=False)
    # (corners are rounded over 2 s: a knot 1 s after the start makes the motion start there)
    gear = rounded_pwl(
        t, [(t_gear_up + 1.0, 0.0), (t_gear_up + 10.0, GEAR_SWING), (t_gear_dn + 1.0, GEAR_SWING),
            (t_gear_dn + 12.0, 0.0)], 2.0
    )  # fmt: skip
    # weight moment of the leg about its pivot, CG at half length [D]; the uplock takes the
    # load within 1 s after retraction and gives it back 1 s before extension starts
    lock = rounded_pwl(
        t, [(t_gear_up + 11.0, 1.0), (t_gear_up + 12.0, 0.0), (t_gear_dn - 1.5, 0.0),
            (t_gear_dn - 0.5, 1.0)], 0.5
    )  # fmt: skip
    gear_moment = -GEAR_MASS * G0 * GEAR_LENGTH / 2.0 * np.sin(gear * DEG) * lock

    # -- primary surfaces [deg]
    sigma = _Envelopes(t, phases)
    calm_band, gust_band = (0.05, 0.5), (0.2, 1.0)  # Hz, §6.3
    # §6.3 "approach (manual, gusty)": the manual part is the final approach below about
    # 1000 ft at 150-137 kt, so the approach gust levels apply from 100 s into the phase
    # into the landing flare (the first approach minutes fly on autopilot at 250-170 kt)
    final = (ap_s + 100.0, la_s + 20.0)

    def final_approach(value: float) -> list[tuple[float, float, float]]:
        return [(final[0], final[1], value)]

    roll = (
        sigma.build({"takeoff": 0.2, "initial_climb": 0.5, "climb": 0.5, "cruise": 0.35,
                     "descent": 0.5, "approach": 0.5, "landing": 0.3})
        * band_noise(t, rng, *calm_band)
        + sigma.build({"initial_climb": 1.0, "climb": 0.5, "landing": 0.5},
                      patches=_patches(mission, cr_s, 1.5) + final_approach(2.5))
        * band_noise(t, rng, *gust_band)
    )  # fmt: skip
    pitch = (
        sigma.build({"takeoff": 0.2, "initial_climb": 0.5, "climb": 0.3, "cruise": 0.2,
                     "descent": 0.3, "approach": 0.5, "landing": 0.3})
        * band_noise(t, rng, *calm_band)
        + sigma.build({"initial_climb": 0.5, "climb": 0.3, "landing": 0.3},
                      patches=_patches(mission, cr_s, 0.7) + final_approach(1.5))
        * band_noise(t, rng, *gust_band)
    )  # fmt: skip
    yaw = (
        sigma.build({"takeoff": 0.5, "initial_climb": 0.3, "climb": 0.15, "cruise": 0.1,
                     "descent": 0.15, "approach": 0.5, "landing": 0.5})
        * band_noise(t, rng, *calm_band)
        + sigma.build({"takeoff": 1.0, "landing": 1.0},
                      patches=_patches(mission, cr_s, 0.4) + final_approach(1.5))
        * band_noise(t, rng, *gust_band)
    )  # fmt: skip
    load_alleviation = sigma.build({"cruise": 0.1, "climb": 0.1, "descent": 0.1}) * band_noise(
        t, rng, *gust_band
    )
    # turns (§6.3): roll-in pulse of 3-8 deg for 2-5 s, roll-out the opposite; ~1-2 deg
    # elevator pull during the turn; rudder coordination ~15 % of the aileron pulse
    for phase_name, count in mission.turns.items():
        s, e = ph[phase_name]
        slots = np.linspace(s + 20.0, e - 20.0, count + 1)
        for k in range(count):
            hold = float(np.round(rng.uniform(2.0, 5.0), 1))
            slot = float(slots[k + 1] - slots[k])
            length = float(np.round(rng.uniform(25.0, min(50.0, slot - 15.0)), 1))
            start = float(np.round(rng.uniform(slots[k], slots[k + 1] - length - 10.0), 1))
            amp = float(rng.uniform(3.0, 8.0)) * (1.0 if rng.uniform() < 0.5 else -1.0)
            for t0, sign in ((start, 1.0), (start + length, -1.0)):
                pulse = rounded_pwl(
                    t, [(t0, 0.0), (t0 + 1.0, amp), (t0 + 1.0 + hold, amp),
                        (t0 + 2.5 + hold, 0.0)], 0.5
                )  # fmt: skip
                roll += sign * pulse
                yaw += 0.15 * sign * pulse
            pitch -= rounded_pwl(
                t, [(start + 2.0, 0.0), (start + 6.0, 1.5), (start + length - 2.0, 1.5),
                    (start + length + 2.0, 0.0)], 1.0
            )  # fmt: skip
    # flight-control check during taxi-out: full-ish sweeps at low speed (no aero load)
    chk = tx_s + 360.0
    roll += rounded_pwl(t, [(chk, 0.0), (chk + 1.5, 25.0), (chk + 3.5, 25.0),
                            (chk + 6.0, -25.0), (chk + 8.0, -25.0), (chk + 9.5, 0.0)], 0.5)
    pitch += rounded_pwl(t, [(chk + 12.0, 0.0), (chk + 13.5, -25.0), (chk + 15.5, -25.0),
                             (chk + 18.0, 15.0), (chk + 20.0, 15.0), (chk + 21.5, 0.0)], 0.5)
    yaw += rounded_pwl(t, [(chk + 24.0, 0.0), (chk + 25.5, 25.0), (chk + 27.5, 25.0),
                           (chk + 30.5, -25.0), (chk + 32.5, -25.0), (chk + 34.0, 0.0)], 0.5)
    # take-off rotation: -10 deg (nose-up) at 3 deg/s, relaxing to -6 deg at lift-off and
    # -3 deg in the initial climb; flare before touchdown (§6.3)
    pitch += rounded_pwl(
        t, [(t_liftoff - 5.5, 0.0), (t_liftoff - 2.2, -10.0), (t_liftoff, -6.0),
            (t_liftoff + 8.0, -3.0), (ic_e, -1.0), (cl_s + 120.0, 0.0)], 1.0
    )  # fmt: skip
    pitch += rounded_pwl(
        t, [(t_touchdown - 7.0, 0.0), (t_touchdown - 3.0, -4.0), (t_touchdown + 1.0, -2.0),
            (t_touchdown + 5.0, 1.0), (t_touchdown + 12.0, 0.0)], 1.0
    )  # fmt: skip
    # crosswind rudder on the take-off and landing rolls [D]
    yaw += rounded_pwl(t, [(to_s + 5.0, 0.0), (to_s + 15.0, 3.0), (t_liftoff - 2.0, 3.0),
                           (t_liftoff + 4.0, 0.0)], 2.0)  # fmt: skip
    yaw += rounded_pwl(t, [(t_touchdown - 6.0, 0.0), (t_touchdown, -4.0),
                           (la_e - 20.0, -2.0), (la_e, 0.0)], 2.0)  # fmt: skip

    aileron_l = roll + droop + load_alleviation
    aileron_r = -roll + droop + load_alleviation
    elevator = pitch
    rudder = yaw
    # left spoiler 4: roll spoiler when the left aileron goes up by more than 3 deg (gain 2,
    # so 0-10 deg for 3-8 deg aileron, §6.3; smoothly limited to 35 deg, §1.1; also on the
    # ground during the control check), speedbrake in descent (rate-limited ~5 deg/s,
    # 20 deg, §6.3 <= 25-35), ground spoiler 50 deg within ~1.5 s of touchdown (FBW range
    # 0-50 deg), the sum smoothly limited to 50 deg.
    spoiler = 35.0 * np.tanh(2.0 * soft_positive(-roll - 3.0, 2.0) / 35.0)
    # the roll-spoiler pulses of approach gusts last ~0.5 s: a Gaussian lag of 0.25 s
    # (the spoiler servo's bandwidth [D]) keeps them resolved by the 10 Hz samples, so
    # that the interpolating spline does not undershoot below 0 deg between samples
    spoiler = gaussian_filter1d(spoiler, 2.5, mode="nearest")
    sb = de_s + 180.0
    spoiler += rounded_pwl(t, [(sb, 0.0), (sb + 4.0, 20.0), (sb + 124.0, 20.0),
                               (sb + 128.0, 0.0)], 1.0)  # fmt: skip
    spoiler += rounded_pwl(t, [(t_touchdown + 1.0, 0.0), (t_touchdown + 3.0, 50.0),
                               (la_e - 6.0, 50.0), (la_e - 2.0, 0.0)], 1.0)  # fmt: skip
    spoiler = smooth_min(spoiler, 50.0, 0.3)

    # -- hinge moments [N.m] (§1.1, §6.3: H = -q S c C_h_delta delta)
    q_tail = TAIL_EFFICIENCY * q
    moments = {
        "aileron_l": hinge_moment(q, AILERON_S, AILERON_C, aileron_l),
        "aileron_r": hinge_moment(q, AILERON_S, AILERON_C, aileron_r),
        "elevator": hinge_moment(q_tail, ELEVATOR_SPAN * ELEVATOR_C, ELEVATOR_C, elevator),
        "rudder": hinge_moment(q_tail, RUDDER_SPAN * RUDDER_C, RUDDER_C, rudder),
        "spoiler": hinge_moment(q, SPOILER_SPAN * SPOILER_C, SPOILER_C, spoiler),
        "flap": hinge_moment(q, FLAP_S, FLAP_C, flap),
        "gear": gear_moment,
    }

    # -- engine thrust, throttle, fuel flow and aircraft mass from the OpenAP A320/CFM56-5B4
    #    performance model (§9.2), replacing the ICAO-level schedule above in flight
    tas = mach * isa_speed_of_sound(alt_m)  # m/s
    in_air = (t >= t_liftoff) & (t < t_touchdown)
    toga = (t >= to_s) & (t < ic_s + 60.0)
    from openap import FuelFlow, Thrust

    t_toga = Thrust(AIRCRAFT, ENGINE).takeoff(tas=tas / KT, alt=altitude) / 2.0
    ratio_grid = np.linspace(0.03, 1.0, 971)
    ff_grid = FuelFlow(AIRCRAFT, ENGINE).at_thrust(2.0 * ratio_grid * F_MAX_SLS) / 2.0
    reverse_thrust = float(np.interp(0.5, ff_grid, ratio_grid)) * F_MAX_SLS  # 0.5 kg/s [D]
    in_reverse = (t >= t_touchdown + 6.0) & (t < t_touchdown + 24.0)
    perf = engine_performance(
        t, altitude, tas, flap, gear, in_air, np.where(toga, t_toga, 0.0),
        np.where(in_reverse, reverse_thrust, 0.0), np.full_like(t, FF_IDLE),
    )
    # engines spool over about 5 s: linear ramps between the levels (as before)
    thrust = _ramp_steps(t, perf["thrust"], 5.0)
    throttle = _ramp_steps(t, perf["throttle"], 5.0)
    fuel = _ramp_steps(t, perf["fuel"], 5.0)
    aircraft_mass = perf["mass"]

    # -- cabin fresh air [kg/s], both packs (§4.1), with altitude between ground and FL390
    cabin = CABIN_AIR_GROUND + (CABIN_AIR_FL390 - CABIN_AIR_GROUND) * altitude / 39000.0

    # -- electrical loads [kW] by phase (§3.3): non-galley loads add up to the FBW totals
    landing_lights = altitude < 10000.0
    centre_empty = cr_s + 0.5 * (cr_e - cr_s)
    n_pumps = np.where(t < centre_empty, 6.0, 4.0)
    avionics = np.full_like(t, AVIONICS_KW)
    lighting = LIGHTING_KW + LANDING_LIGHTS_KW * landing_lights
    pumps = FUEL_PUMP_KW * n_pumps
    airborne = (t >= t_liftoff) & (t < t_touchdown)
    heating = np.where(airborne, HEATING_FLIGHT_KW, HEATING_GROUND_KW)
    total = np.zeros_like(t)
    for name, s, _ in phases:
        total[t >= s] = ELEC_TOTAL_KW[name]
    nominal = AVIONICS_KW + LIGHTING_KW + pumps + heating
    misc = np.maximum(total - nominal, 0.0)
    galley = np.zeros_like(t)
    galley[(t >= tx_s + 300.0) & (t < tx_e - 300.0)] = 5.0  # coffee makers on the ground
    galley[(t >= cl_s + 600.0) & (t < cl_e)] = 10.0
    for minutes, kw in mission.galley_cruise:
        galley[(t >= cr_s + minutes * 60.0) & (t < cr_e)] = kw
    galley[(t >= de_s) & (t < de_s + 300.0)] = 8.0
    galley[(t >= de_s + 300.0) & (t < ti_s)] = 0.0

    # -- icing: wing anti-ice in climb between 8000 and 18000 ft and in descent between
    #    16000 and 6000 ft [D scenario]; pneumatic WAI and its electro-thermal equivalent
    ice_on = np.zeros(t.size, dtype=bool)
    a = _first_crossing(t, altitude, 8000.0, cl_s, cl_e, up=True)
    b = _first_crossing(t, altitude, 18000.0, cl_s, cl_e, up=True)
    ice_on |= (t >= a) & (t < b)
    a = _first_crossing(t, altitude, 16000.0, de_s, de_e, up=False)
    b = _first_crossing(t, altitude, 6000.0, de_s, de_e, up=False)
    ice_on |= (t >= a) & (t < b)
    if not mission.icing:
        ice_on[:] = False
    wai = 2.0 * WAI_PER_WING * ice_on
    wips = WIPS_POWER * ice_on

    columns: list[tuple[ChannelMeta, Array]] = []

    def add(meta: ChannelMeta, values_in_unit: Array) -> None:
        columns.append((meta, values_in_unit))

    add(ChannelMeta("phase", "1", "hold", "Flight phase index into the sidecar's phases "
                    "(0 taxi_out ... 8 taxi_in).", "phase", 0), phase_idx)
    # altitude and Mach drive models by value only (no derivatives): linear interpolation
    # cannot overshoot the samples, so Mach stays >= 0 on the ground (a spline rings ~1e-9)
    add(ChannelMeta("altitude", "ft", "linear", "Pressure altitude (ISA), climb and "
                    "descent rates after OpenAP A320 (docs/data.md §6.1).", "altitude", 2),
        altitude)
    add(ChannelMeta("mach", "1", "linear", "Mach number from the CAS schedule of "
                    "docs/data.md §6.1 (250/290 kt, M 0.78 cap; ground speed on the ground).",
                    "Mach", 5), mach)
    add(ChannelMeta("spool_speed", "rpm", "interpolate", "Engine HP spool speed N2 [R]: "
                    "ground idle 60 %, take-off 98 %, climb 95-96 %, cruise 93 %, flight idle "
                    "72 %, approach 82 %, reverse 88 % of 14460 rpm.", "spool speed", 2),
        spool_rpm)
    add(ChannelMeta("fuel_flow_base", "kg/s", "linear", "Baseline fuel flow per engine "
                    "without off-takes, from the net thrust with OpenAP's A320/CFM56-5B4 fuel "
                    "model (docs/data.md §9.2); ground idle at the ICAO databank 0.107 kg/s "
                    "(§5.1); reverse 0.5 kg/s [D].", "mass flow", 5), fuel)
    add(ChannelMeta("thrust", "kN", "linear", "Baseline net thrust per engine (OpenAP, "
                    "docs/data.md §9.2): drag + m g sin(gamma) + m dV/dt in flight within "
                    "[flight idle, max climb], take-off rating to 60 s into the initial climb, "
                    "ICAO idle (7 % of 117.9 kN) on the ground.", "thrust", 4), thrust / 1e3)
    add(ChannelMeta("throttle", "1", "linear", "Thrust setting at the altitude and Mach: "
                    "0.07 + 0.93 (F - F_idle)/(F_max - F_idle), 0.07 = idle (ICAO ground idle, "
                    "OpenAP flight idle), 1 = maximum rating (take-off, max climb in flight), "
                    "docs/data.md §9.2.", "thrust", 5), throttle)
    add(ChannelMeta("tas", "m/s", "linear", "True airspeed: Mach x ISA speed of sound (ground "
                    "speed on the ground).", "Mach", 3), tas)
    add(ChannelMeta("aircraft_mass", "kg", "linear", "Aircraft mass: 64 t at the start "
                    "(docs/data.md §9.2) less the baseline fuel of both engines.", "mass", 1),
        aircraft_mass)
    surfaces = (
        ("aileron_l", aileron_l, "Left aileron, positive trailing-edge down; roll "
         "commands, 5 deg droop with flaps, load alleviation; limits +-25 deg +5 (§1.1).",
         "N.m", AILERON_S, AILERON_C, "q"),
        ("aileron_r", aileron_r, "Right aileron, positive trailing-edge down (roll is "
         "antisymmetric).", "N.m", AILERON_S, AILERON_C, "q"),
        ("elevator", elevator, "Elevator (one side), positive trailing-edge down (nose-down); "
         "rotation -10 deg, flare, turn pull (§6.3).", "kN.m", ELEVATOR_SPAN * ELEVATOR_C,
         ELEVATOR_C, "0.9 q"),
        ("rudder", rudder, "Rudder, positive trailing-edge left; crosswind, coordination, "
         "yaw damper (§6.3); limits +-30 deg (§1.1).", "kN.m", RUDDER_SPAN * RUDDER_C,
         RUDDER_C, "0.9 q"),
        ("spoiler", spoiler, "Left spoiler 4, positive deployed: roll assistance, speedbrake "
         "20 deg in descent, ground spoiler 50 deg (§6.3, FBW range 0-50 deg §1.1).", "N.m",
         SPOILER_SPAN * SPOILER_C, SPOILER_C, "q"),
        ("flap", flap, "Trailing-edge flap (one wing), positive extended: CONF 2 15 deg for "
         "take-off, CONF 3 20 deg, FULL 35 deg [R].", "kN.m", FLAP_S, FLAP_C, "q"),
    )  # fmt: skip
    for name, angle, text, munit, area, chord, qtext in surfaces:
        add(ChannelMeta(f"{name}_angle", "deg", "interpolate", text,
                        "flap and gear angles" if name == "flap" else "primary surface angles",
                        4, degree=5), angle)
        add(ChannelMeta(f"{name}_moment", munit, "interpolate",
                        f"Aerodynamic hinge moment on the {name.replace('_', ' ')}, positive in "
                        f"the direction of positive angle (the actuator supplies minus this): "
                        f"H = -{qtext} S c C_h_delta delta, S = {area:.3g} m2, c = {chord:g} m, "
                        "C_h_delta = 0.6/rad [R] (docs/data.md §1.1, §6.3)"
                        + (", flap geometry [R, low confidence]." if name == "flap" else "."),
                        "flap and gear moments" if name == "flap" else "primary hinge moments",
                        2 if munit == "N.m" else 5), moments[name] / (1e3 if munit == "kN.m" else 1.0))  # fmt: skip
    add(ChannelMeta("gear_angle", "deg", "interpolate", "One main-gear leg, 0 = down-locked, "
                    "80 deg = retracted; up 5 s after lift-off in 10 s, down near 1800 ft in "
                    "12 s (docs/data.md §2.1, §6.2).", "flap and gear angles", 4, degree=5), gear)
    add(ChannelMeta("gear_moment", "kN.m", "interpolate", "Weight moment of one main-gear "
                    "leg about its pivot, positive toward retraction: -m g (L/2) sin(angle), "
                    "m = 700 kg, L = 3.45 m (docs/data.md §2.1), zero while the uplock holds the "
                    "leg.", "flap and gear moments", 5), gear_moment / 1e3)
    add(ChannelMeta("cabin_air_demand", "kg/s", "linear", "ECS fresh-air flow, both packs: "
                    "1.00 kg/s on the ground to 1.06 kg/s at FL390 (docs/data.md §4.1, DynTherM), "
                    "linear in altitude [D].", "mass flow", 5), cabin)
    elec = (
        ("elec_avionics", avionics, "Avionics and flight deck, 7.5 kW (5-10 kW [R] §3.3b)."),
        ("elec_lighting", lighting, "Cabin and exterior lighting 4.5 kW plus 1.5 kW landing/taxi "
         "lights below 10000 ft (§3.3b [R])."),
        ("elec_fuel_pumps", pumps, "Fuel pumps, 0.75 kW each: 6 running while the centre tank "
         "feeds (until mid-cruise), then 4 (§3.3b [R])."),
        ("elec_heating", heating, "Window, probe and drain heating: 3 kW on the ground, 4.5 kW "
         "in flight (§3.3b [R])."),
        ("elec_galley", galley, "Galleys and IFE, intermittent: 5 kW taxi, 10 kW late climb, "
         "25 kW meal service then 12 kW in cruise, 8 kW early descent (§3.3b [R])."),
        ("elec_misc", misc, "All other bus loads, so that the non-galley loads add up to the "
         "FBW A32NX phase totals 58.6/64.7/74.4/58.5/61.3 kW (docs/data.md §3.3a [V-sim])."),
    )  # fmt: skip
    for name, values, text in elec:
        add(ChannelMeta(name, "kW", "hold", text, "electrical loads", 3), values)
    add(ChannelMeta("wai_bleed", "kg/s", "hold", "Pneumatic wing anti-ice bleed demand, both "
                    "wings (each engine supplies its wing): 0.3 kg/s per wing [R, low "
                    "confidence] (docs/data.md §4.1) while icing: climb 8000-18000 ft, descent "
                    "16000-6000 ft [D].", "mass flow", 4), wai)
    add(ChannelMeta("wips_power", "W", "hold", "Electro-thermal wing ice protection, same "
                    "icing periods: 75 kW = half the 146 kW thermal power of the pneumatic "
                    "system (docs/data.md §3.3b: half the energy [V]) [D].", "electrical loads",
                    0), wips)

    data = out / mission.data_file
    write_parquet(data, [("time", t, 1)] + [(m.name, v, m.decimals) for m, v in columns])
    side = out / f"{mission.name}.yaml"
    write_sidecar(
        side,
        mission.name,
        mission.description + f" numpy seed {seed}.",
        data.name,
        phases,
        [m for m, _ in columns],
    )
    return [data, side]


def isa_speed_of_sound(alt_m: Array) -> Array:
    """ISA speed of sound [m/s] below 20 km."""
    temperature = 288.15 - 0.0065 * np.minimum(alt_m, 11000.0)
    return np.sqrt(1.4 * 287.05287 * temperature)


def engine_performance(
    t: Array, altitude: Array, tas: Array, flap: Array, gear: Array, airborne: Array,
    takeoff_thrust: Array, reverse: Array, ground_fuel: Array,
) -> dict[str, Array]:
    """Per-engine net thrust [N], throttle [1], fuel flow [kg/s] and aircraft mass [kg].

    OpenAP (docs/data.md §9.2): airborne, the thrust is what the flight path needs,
    T = D(m, V, h, flaps, gear) + m g sin(gamma) + m dV/dt (drag polar of the A320), limited
    to [flight idle, max climb]; on the ground it is ICAO idle (7 % of rated thrust), the
    take-off rating during the take-off run and initial climb (``takeoff_thrust``) and the
    reverse level (``reverse``). Fuel flow from the thrust with OpenAP's fuel model, except
    on the ground at idle, where the ICAO databank idle flow applies (``ground_fuel``).
    The mass follows the fuel burnt by both engines (two fixed-point passes).
    """
    from openap import Drag, FuelFlow, Thrust

    thrust_model, drag_model = Thrust(AIRCRAFT, ENGINE), Drag(AIRCRAFT)
    fuel_model = FuelFlow(AIRCRAFT, ENGINE)
    dt = np.diff(t, prepend=t[0])
    alt_ft = altitude
    tas_kt = tas / KT
    vs_fpm = np.gradient(altitude, t) * 60.0
    accel = np.gradient(tas, t)
    gamma = np.arctan2(vs_fpm * FT / 60.0, np.maximum(tas, 1.0))
    gear_down = gear < 0.5 * GEAR_SWING
    t_max_air = thrust_model.climb(tas=tas_kt, alt=alt_ft, roc=vs_fpm) / 2.0
    t_idle_air = thrust_model.descent_idle(tas=tas_kt, alt=alt_ft) / 2.0
    mass = np.full_like(t, TAKEOFF_MASS)
    for _ in range(3):
        drag = np.where(
            flap > 0.5,
            drag_model.nonclean(mass=mass, tas=tas_kt, alt=alt_ft, flap_angle=flap, vs=vs_fpm,
                                landing_gear=False),
            drag_model.clean(mass=mass, tas=tas_kt, alt=alt_ft, vs=vs_fpm),
        )
        # extended gear: OpenAP adds its gear drag through landing_gear=True (flaps needed)
        drag_gear = drag_model.nonclean(mass=mass, tas=tas_kt, alt=alt_ft, flap_angle=flap,
                                        vs=vs_fpm, landing_gear=True)
        drag = np.where(gear_down & (flap > 0.5), drag_gear, drag)
        need = (drag + mass * G0 * np.sin(gamma) + mass * accel) / 2.0
        air = np.clip(need, t_idle_air, t_max_air)
        thrust = np.where(airborne, air, IDLE_SETTING * F_MAX_SLS)
        thrust = np.where(takeoff_thrust > 0.0, takeoff_thrust, thrust)
        thrust = np.where(reverse > 0.0, reverse, thrust)
        fuel = fuel_model.at_thrust(2.0 * thrust) / 2.0
        fuel = np.where(airborne | (takeoff_thrust > 0.0) | (reverse > 0.0), fuel, ground_fuel)
        mass = TAKEOFF_MASS - np.cumsum(2.0 * fuel * dt)
    # thrust setting between idle (ICAO 0.07) and the maximum rating (1): take-off rating on
    # the ground and in the take-off segment, max climb in flight; flight idle in the air,
    # ICAO ground idle on the ground
    t_toga = thrust_model.takeoff(tas=tas_kt, alt=alt_ft) / 2.0
    t_max = np.where(airborne & ~(takeoff_thrust > 0.0), t_max_air, t_toga)
    t_idle = np.where(airborne, t_idle_air, IDLE_SETTING * F_MAX_SLS)
    setting = (thrust - t_idle) / np.maximum(t_max - t_idle, 1.0)
    throttle = IDLE_SETTING + (1.0 - IDLE_SETTING) * np.clip(setting, 0.0, 1.0)
    return {"thrust": thrust, "throttle": throttle, "fuel": fuel, "mass": mass}


class _Envelopes:
    """Per-phase standard deviations with 20 s rounded transitions at phase boundaries."""

    def __init__(self, t: Array, phases: Sequence[tuple[str, float, float]]) -> None:
        self.t = t
        self.phases = phases

    def build(
        self, sigma: dict[str, float], patches: Sequence[tuple[float, float, float]] = ()
    ) -> Array:
        knots: list[tuple[float, float]] = []
        for name, s, e in self.phases:
            value = sigma.get(name, 0.0)
            half = min(10.0, (e - s) / 4.0)
            knots += [(s + half, value), (e - half, value)]
        out = rounded_pwl(self.t, knots, 2.0)
        for start, end, value in patches:  # turbulence patches on top
            out += rounded_pwl(
                self.t, [(start, 0.0), (start + 30.0, value), (end - 30.0, value), (end, 0.0)],
                5.0,
            )
        return out


def _patches(mission: Mission, cruise_start: float, sigma: float) -> list[tuple[float, float, float]]:
    return [
        (cruise_start + a * 60.0, cruise_start + (a + d) * 60.0, sigma)
        for a, d in mission.turbulence
    ]


def _cruise_step_climbs(
    t: Array, mission: Mission, cruise_start: float, ff_climb: Array
) -> list[tuple[float, float, Array]]:
    """Climb fuel flow during the step climbs inside cruise (1000 fpm)."""
    out = []
    level = mission.cruise_levels[0][1]
    for minutes, fl in mission.cruise_levels[1:]:
        a = cruise_start + minutes * 60.0
        out.append((a, a + (fl - level) / 1000.0 * 60.0, ff_climb))
        level = fl
    return out


def _ramp_steps(t: Array, values: Array, ramp: float) -> Array:
    """Replace every jump in a piecewise signal by a linear ramp over ``ramp`` seconds.

    Implemented as a causal moving average over ``ramp`` (a jump becomes a ramp that starts
    at the jump); smooth parts are delayed by ramp/2, which is negligible for these loads.
    """
    n = int(round(ramp / (t[1] - t[0])))
    kernel = np.ones(n) / n
    padded = np.concatenate([np.full(n - 1, values[0]), values])
    return np.convolve(padded, kernel, mode="valid")


# ---------------------------------------------------------------------------------------
# Plots and command line


GENERATORS: dict[str, Callable[[Path], list[Path]]] = {
    "seed_example": make_seed_example,
    "short_haul": lambda out: make_mission(SHORT_HAUL, out),
    "long_haul": lambda out: make_mission(LONG_HAUL, out),
}


def generate(name: str, out: Path, *, plot: bool = False) -> list[Path]:
    """Generate profile ``name`` into ``out``; return the files written."""
    out.mkdir(parents=True, exist_ok=True)
    files = GENERATORS[name](out)
    if plot:
        from vib.profile import load_profile
        from vib.report import plot_profile

        files.append(
            plot_profile(load_profile(files[1]), out / f"{name}.png", overwrite=True)
        )
    return files


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help=f"any of {', '.join(PROFILES)} (default: "
                        f"{', '.join(COMMITTED)})")
    parser.add_argument("--out", type=Path, default=HERE, help="output folder (default: here)")
    parser.add_argument("--no-plots", action="store_true", help="do not write the PNG plots")
    args = parser.parse_args(argv)
    unknown = [n for n in args.names if n not in PROFILES]
    if unknown:
        parser.error(f"unknown profile {unknown[0]!r}; choose from {', '.join(PROFILES)}")
    for name in args.names or COMMITTED:
        for path in generate(name, args.out, plot=not args.no_plots):
            print(path)  # noqa: T201
    return 0


if __name__ == "__main__":
    sys.exit(main())
