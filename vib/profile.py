"""Stage 1b: flight profile (CSV or Parquet + YAML sidecar) -> :class:`Profile`.

A profile is a table with a ``time`` column and one column per channel, plus a sidecar
that gives every channel its unit, description and *treatment*, and lists the mission's
phases. On load every channel is converted to SI and turned into a curve that evaluates
value, first and second derivative at arbitrary times, vectorised over a whole grid:

``interpolate``
    Exact spline through the samples: cubic (``degree: 3``, C2, default) or quintic
    (``degree: 5``, C4), not-a-knot end conditions.
``smooth``
    Measured, noisy data. ``method: spline`` (default): cubic smoothing spline minimising
    ``sum (y_i - f(t_i))^2 + lam * integral f''(t)^2 dt`` (C2), with ``lam`` [s^3] given or
    chosen by generalised cross-validation (GCV). ``method: lowpass``: zero-phase
    Butterworth low-pass (``cutoff`` [Hz], ``order``) followed by a cubic interpolating
    spline through the filtered samples (C2). The smoothing residual (RMS and max, in SI)
    is reported per channel.
``linear``
    Piecewise linear (C0). The first derivative is the slope of the segment to the right
    of ``t`` (the last segment at the end); the second derivative is zero.
``hold``
    Piecewise constant, value of the last sample at or before ``t`` (zero-order hold; on/off
    states, flight phase). Derivatives are zero.

The file format and sidecar schema are documented in ``profiles/README.md``. The stage is
four modules: :mod:`vib.profile_sidecar` (the YAML schema), :mod:`vib.profile_read` (locating
and reading the files), :mod:`vib.profile_curves` (the treatments, windowed for long series)
and this one (checks across them, and the :class:`Profile`); spline fits are cached by
content in the user cache (:mod:`vib.profile_cache`). Row numbers
in errors: for a CSV file, the line number in the file (the column header is row 1 unless a
``#`` header block precedes it); for Parquet, the 1-based record number.

References
----------
Seed paper §3: "the measured signal is treated by filter or spline-interpolation" so that
the inverse model input is at least twice continuously differentiable.
D. Garcia, "Robust smoothing of gridded data in one and higher dimensions with missing
values", Comput. Stat. Data Anal. 54 (2010) 1167-1178: GCV in the DCT basis.
"""

from __future__ import annotations

import difflib
import threading
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal, TypeVar

import numpy as np
import numpy.typing as npt

from vib import yamlio
from vib.errors import ProfileError, UnitError
from vib.profile_cache import cache_key, load_fit, store_fit
from vib.profile_curves import Curve, CurveSpec, fit_curve, is_uniform, lowpass_min_samples
from vib.profile_read import (
    Table,
    data_for_sidecar,
    hash_file,
    read_csv,
    read_parquet,
    resolve,
    scan_csv,
)
from vib.profile_sidecar import (
    ChannelSpec,
    Sidecar,
    decode_text,
    file_line,
    parse_sidecar,
    raise_all,
    read_bytes,
)
from vib.units import Unit, describe_dimensions, parse_unit, si_unit

__all__ = [
    "Channel",
    "Extrapolation",
    "Phase",
    "Profile",
    "Treatment",
    "load_profile",
]

Treatment = Literal["interpolate", "smooth", "hold", "linear"]
Extrapolation = Literal["error", "hold"]
FloatArray = npt.NDArray[np.float64]

_T = TypeVar("_T")

# Evaluation times this close to the profile ends (relative to its duration) are inside.
_END_RTOL = 1e-9

@dataclass(frozen=True, slots=True)
class Phase:
    """A named flight phase ``[start, end)`` [s]; the last phase includes its end."""

    name: str
    start: float
    end: float


@dataclass(frozen=True, slots=True)
class Channel:
    """One profile channel, as declared in the sidecar, with its SI unit after loading.

    Attributes
    ----------
    name : str
        Column name (the contract used by manifests' input bindings).
    unit : str
        Unit declared in the sidecar (the unit of the numbers in the file).
    si_unit : Unit
        The SI unit the profile returns values in (``deg`` -> ``rad``, ``kN.m`` -> ``N.m``).
    treatment : {"interpolate", "smooth", "hold", "linear"}
    description : str
    continuity : int
        Highest continuous derivative order: hold -1, linear 0, cubic 2, quintic 4.
    residual_rms, residual_max : float or None
        Smoothing residual ``y_i - f(t_i)`` in SI (smoothed channels only, else None).
    group : str
        Plot group (sidecar ``group``, default the physical quantity of the unit).
    smoothing : str
        How a smoothed channel was smoothed (method and parameter), else "".
    """

    name: str
    unit: str
    si_unit: Unit
    treatment: Treatment
    description: str
    continuity: int
    residual_rms: float | None = None
    residual_max: float | None = None
    group: str = ""
    smoothing: str = ""



# --------------------------------------------------------------------------------------
# Profile


@dataclass(frozen=True, slots=True, eq=False)
class Profile:
    """A loaded flight profile: channels in SI, evaluable at arbitrary times.

    Create it with :func:`load_profile`. Immutable: sample arrays are read-only.

    Attributes
    ----------
    path : Path
        The data file (CSV or Parquet).
    name : str
    start, stop : float
        First and last sample time [s].
    sha256 : str
        SHA-256 of the data file's bytes followed by the sidecar's bytes.
    channels : Mapping[str, Channel]
        In column order.
    phases : tuple of Phase
        Sorted by start, non-overlapping.
    description : str
    sidecar : Path or None
        The sidecar file, or None when the CSV carries a ``#`` header block.
    extrapolation : {"error", "hold"}
        What :meth:`evaluate` does outside ``[start, stop]``.
    """

    path: Path
    name: str
    start: float
    stop: float
    sha256: str
    channels: Mapping[str, Channel]
    phases: tuple[Phase, ...]
    description: str
    sidecar: Path | None
    extrapolation: Extrapolation
    _times: FloatArray = field(repr=False)
    _curves: Mapping[str, Curve] = field(repr=False)

    @property
    def sample_times(self) -> FloatArray:
        """The sample times [s] (read-only)."""
        return self._times

    def channel(self, name: str) -> Channel:
        """Return the channel ``name``.

        Raises
        ------
        ProfileError
            If there is no such channel; the message suggests close names.
        """
        found = self.channels.get(name)
        if found is None:
            raise self._unknown(name)
        return found

    def samples(self, channel: str) -> FloatArray:
        """Return the raw samples of ``channel`` in SI (read-only), at :attr:`sample_times`."""
        curve = self._curves.get(channel)
        if curve is None:
            raise self._unknown(channel)
        return curve.values

    def evaluate(
        self, channel: str, times: npt.ArrayLike, derivative: int = 0
    ) -> npt.NDArray[np.float64]:
        """Evaluate a channel or one of its time derivatives, in SI, on a whole grid.

        Parameters
        ----------
        channel : str
            Channel name.
        times : float or array_like
            Times [s]; any shape.
        derivative : int
            0 for the value, 1 for d/dt [SI/s], 2 for d2/dt2 [SI/s2], ...

        Returns
        -------
        ndarray of float64
            Same shape as ``times``. With ``extrapolation="hold"``, values outside the range
            are the end values and derivatives there are zero.

        Raises
        ------
        ProfileError
            Unknown channel (with suggestions), a negative or non-integer ``derivative``,
            non-finite times, or times outside ``[start, stop]`` with
            ``extrapolation="error"`` (the message gives both intervals).
        """
        curve = self._curves.get(channel)
        if curve is None:
            raise self._unknown(channel)
        if isinstance(derivative, bool) or not isinstance(derivative, (int, np.integer)):
            msg = f"derivative must be a non-negative integer, got {derivative!r}"
            raise ProfileError(msg, path=self.path, column=channel)
        if derivative < 0:
            msg = f"derivative must be a non-negative integer, got {derivative}"
            raise ProfileError(msg, path=self.path, column=channel)
        t = np.asarray(times, dtype=np.float64)
        if t.size == 0:
            return np.empty(t.shape, dtype=np.float64)
        if not np.all(np.isfinite(t)):
            msg = "cannot evaluate at non-finite times (NaN or inf)"
            raise ProfileError(msg, path=self.path, column=channel)
        tol = _END_RTOL * max(1.0, self.stop - self.start)
        lo, hi = float(t.min()), float(t.max())
        outside = (t < self.start - tol) | (t > self.stop + tol)
        if self.extrapolation == "error" and (lo < self.start - tol or hi > self.stop + tol):
            msg = (
                f"cannot evaluate on [{lo:.9g}, {hi:.9g}] s: outside the profile's time range "
                f"[{self.start:.9g}, {self.stop:.9g}] s (load with extrapolation='hold' to "
                "hold the end values)"
            )
            raise ProfileError(msg, path=self.path, column=channel)
        flat = np.clip(t.ravel(), self.start, self.stop)
        values = curve(flat, int(derivative)).reshape(t.shape)
        if derivative > 0 and np.any(outside):
            values = np.where(outside, 0.0, values)
        return np.asarray(values, dtype=np.float64)

    def phase_at(self, times: npt.ArrayLike) -> npt.NDArray[np.int64]:
        """Return the index into :attr:`phases` at each time, or -1 outside every phase.

        Phases are half-open ``[start, end)``, except the last one, which includes its end.
        """
        t = np.asarray(times, dtype=np.float64)
        if not self.phases:
            return np.full(t.shape, -1, dtype=np.int64)
        starts = np.array([p.start for p in self.phases])
        ends = np.array([p.end for p in self.phases])
        idx = np.searchsorted(starts, t, side="right") - 1
        safe = np.clip(idx, 0, len(self.phases) - 1)
        last = safe == len(self.phases) - 1
        inside = (idx >= 0) & ((t < ends[safe]) | (last & (t <= ends[safe])))
        return np.where(inside, idx, -1).astype(np.int64)

    def check_unit(self, channel: str, unit: str | Unit) -> Channel:
        """Check that ``channel`` can drive an input in ``unit`` (same dimension).

        Returns
        -------
        Channel
            The channel; its values are in :attr:`Channel.si_unit`, convert them with
            :func:`vib.units.conversion`.

        Raises
        ------
        ProfileError
            Unknown channel, unparsable ``unit``, or different dimensions (the message
            names the declared unit, the requested one and both dimensions).
        """
        found = self.channel(channel)
        try:
            wanted = parse_unit(unit) if isinstance(unit, str) else unit
        except UnitError as e:
            raise ProfileError(str(e), path=self.path, column=channel) from e
        if not found.si_unit.is_compatible(wanted):
            msg = (
                f"unit '{found.unit}' [{describe_dimensions(found.si_unit)}] does not match the "
                f"binding's unit '{wanted}' [{describe_dimensions(wanted)}]"
            )
            raise ProfileError(msg, path=self.path, column=channel)
        return found

    def _unknown(self, name: str) -> ProfileError:
        close = difflib.get_close_matches(name, list(self.channels), n=3, cutoff=0.5)
        msg = f"unknown channel '{name}'"
        if close:
            msg += " (did you mean " + ", ".join(f"'{c}'" for c in close) + "?)"
        else:
            msg += f"; channels: {', '.join(self.channels)}"
        return ProfileError(msg, path=self.path)



# --------------------------------------------------------------------------------------
# Loading


def _default_group(unit: Unit) -> str:
    groups: dict[tuple[int, ...], str] = {
        (0, 0, 0, 0, 0, 0, 0, 1): "angle",
        (0, 0, -1, 0, 0, 0, 0, 1): "angular speed",
        (1, 2, -2, 0, 0, 0, 0, 0): "moment",
        (1, 2, -3, 0, 0, 0, 0, 0): "power",
        (1, 0, -1, 0, 0, 0, 0, 0): "mass flow",
        (0, 1, 0, 0, 0, 0, 0, 0): "length",
        (0, 1, -1, 0, 0, 0, 0, 0): "speed",
        (1, 1, -2, 0, 0, 0, 0, 0): "force",
        (1, -1, -2, 0, 0, 0, 0, 0): "pressure",
        (0, 0, 0, 0, 1, 0, 0, 0): "temperature",
        (0, 0, 0, 0, 0, 0, 0, 0): "dimensionless",
    }
    return groups.get(unit.exponents, describe_dimensions(unit))


def load_profile(path: str | Path, *, extrapolation: Extrapolation = "error", lazy: bool = False) -> Profile:
    """Load, validate and prepare a flight profile.

    Parameters
    ----------
    path : str or Path
        The data file (``.csv`` or ``.parquet``), its sidecar (``.yaml``), or the stem
        (``profiles/short_haul``). A CSV without a sidecar may carry the sidecar as a
        ``#``-commented YAML block before its column header.
    extrapolation : {"error", "hold"}
        Outside ``[start, stop]``, :meth:`Profile.evaluate` raises (``"error"``) or holds
        the end values with zero derivatives (``"hold"``).
    lazy : bool
        Fit each channel's curve on its first use (its :class:`Channel`, :meth:`samples`,
        :meth:`evaluate`) instead of all of them here. Everything that can be wrong with the
        profile is still checked here (fitting a checked channel raises nothing of its own),
        and the fits are the same; planning a study, which needs only the profile's
        :attr:`~Profile.sha256` and name, then neither imports scipy nor fits anything.

    Returns
    -------
    Profile

    Raises
    ------
    ProfileError
        Naming the file and, where it applies, the row and column (or the sidecar line):
        missing files, invalid YAML or schema, unknown units, missing, duplicate or
        undeclared columns, non-numeric, empty, NaN or infinite cells, time not strictly
        increasing, too few samples for a treatment, phases outside the time range, a
        low-pass cutoff at or above the Nyquist frequency. All problems of a stage are
        reported together.
    """
    if extrapolation not in ("error", "hold"):
        msg = f"extrapolation must be 'error' or 'hold', got {extrapolation!r}"
        raise ProfileError(msg, path=path)
    path = Path(path)
    data_path, sidecar_path = resolve(path)

    sidecar: Sidecar
    if sidecar_path is not None:
        raw_side = read_bytes(sidecar_path, yamlio.limit("bytes"))
        sidecar = parse_sidecar(decode_text(raw_side, sidecar_path), sidecar_path, raw_side)
        if data_path is None:
            data_path = data_for_sidecar(sidecar_path, sidecar.spec, sidecar.lines)
        elif sidecar.spec.data is not None and (
            (sidecar_path.parent / sidecar.spec.data).resolve() != data_path.resolve()
        ):
            msg = f"data: names '{sidecar.spec.data}', but the profile was opened as {data_path}"
            raise ProfileError(msg, path=file_line(sidecar_path, sidecar.lines.get(("data",))))
    assert data_path is not None

    if data_path.suffix.lower() == ".csv":
        scan = scan_csv(data_path)
        if sidecar_path is None:
            if scan.skip == 0:
                msg = (
                    f"no sidecar: expected {data_path.with_suffix('.yaml').name} beside the "
                    "data file, or a '#' YAML header block at the top of the CSV"
                )
                raise ProfileError(msg, path=data_path)
            sidecar = parse_sidecar(scan.block, data_path, b"", first_line=1)
        table = read_csv(data_path, scan)
        digest = scan.sha256
    else:
        if sidecar_path is None:
            msg = f"no sidecar: expected {data_path.with_suffix('.yaml').name} beside the data file"
            raise ProfileError(msg, path=data_path)
        digest = hash_file(data_path)
        table = read_parquet(data_path)

    return _assemble(table, sidecar, digest, extrapolation, lazy)


def _assemble(
    table: Table, sidecar: Sidecar, data_digest: Any, extrapolation: Extrapolation, lazy: bool
) -> Profile:
    """Check the table against the sidecar, convert to SI and fit every channel (``lazy``: on
    first use)."""
    columns = _check_columns(table, sidecar)
    _check_cells(table, columns)
    times = _sample_times(table, sidecar, columns["time"])
    start, stop = float(times[0]), float(times[-1])
    problems = _check_treatments(table.path, sidecar, times)
    phases = _phases(sidecar, start, stop, problems)
    if problems:
        raise_all(problems)

    data_sha256 = data_digest.hexdigest()
    pending = {
        name: _to_si(name, sidecar, table.columns[columns[name]], data_sha256)
        for name in table.names
        if name != "time"
    }
    fits = _Fits(pending, times)
    if lazy:
        channels: Mapping[str, Channel] = _Fitted(fits, lambda fit: fit[0])
        curves: Mapping[str, Curve] = _Fitted(fits, lambda fit: fit[1])
    else:
        done = {name: fits.fit(name) for name in pending}
        channels = MappingProxyType({name: chan for name, (chan, _) in done.items()})
        curves = MappingProxyType({name: curve for name, (_, curve) in done.items()})
    digest = data_digest.copy()  # SHA-256 of the data file's bytes, then the sidecar's
    digest.update(sidecar.raw)
    data_path = table.path
    return Profile(
        path=data_path,
        name=sidecar.spec.name or data_path.stem,
        start=start,
        stop=stop,
        sha256=digest.hexdigest(),
        channels=channels,
        phases=tuple(phases),
        description=sidecar.spec.description,
        sidecar=None if sidecar.raw == b"" and sidecar.path == data_path else sidecar.path,
        extrapolation=extrapolation,
        _times=times,
        _curves=curves,
    )


def _check_columns(table: Table, sidecar: Sidecar) -> dict[str, int]:
    """The data's columns against the sidecar's channels: name -> first column index."""
    spec = sidecar.spec
    data_path, header = table.path, table.header_row
    problems: list[ProfileError] = []
    first_index: dict[str, int] = {}
    for i, name in enumerate(table.names):
        if not name:
            problems.append(
                ProfileError(f"column {i + 1} has no name", path=data_path, row=header)
            )
            continue
        if name in first_index:
            problems.append(
                ProfileError(
                    f"duplicate column (columns {first_index[name] + 1} and {i + 1})",
                    path=data_path,
                    row=header,
                    column=name,
                )
            )
            continue
        first_index[name] = i
        if name != "time" and name not in spec.channels:
            close = difflib.get_close_matches(name, list(spec.channels), n=3, cutoff=0.6)
            hint = (" (did you mean " + ", ".join(f"'{c}'" for c in close) + "?)") if close else ""
            problems.append(
                ProfileError(
                    f"column is not declared in the sidecar's channels{hint}",
                    path=data_path,
                    row=header,
                    column=name,
                )
            )
    if "time" not in first_index:
        problems.append(ProfileError("missing column 'time' [s]", path=data_path, row=header))
    for name in spec.channels:
        if name not in first_index:
            line = sidecar.lines.get(("channels", name))
            problems.append(
                ProfileError(
                    f"missing column '{name}' declared in {file_line(sidecar.path, line)}",
                    path=data_path,
                    row=header,
                )
            )
    if problems:
        raise_all(problems)
    return first_index


def _check_cells(table: Table, columns: Mapping[str, int]) -> None:
    """Every cell a finite number: the first bad cell per column, with the count of others."""
    problems: list[ProfileError] = []
    for name, i in columns.items():
        records = table.bad[i]
        if records.size:
            what = table.describe_cell(int(records[0]), i)
            if records.size > 1:
                what += f" (and {records.size - 1} more bad cells in this column)"
            problems.append(
                ProfileError(what, path=table.path, row=table.row_of(int(records[0])), column=name)
            )
    if problems:
        raise_all(problems)


def _sample_times(table: Table, sidecar: Sidecar, column: int) -> FloatArray:
    """The time column in seconds (read-only), checked strictly increasing."""
    raw_t = table.columns[column]
    n = raw_t.size
    if n < 2:
        msg = f"the profile has {n} sample{'s' if n != 1 else ''}; at least 2 are needed"
        raise ProfileError(msg, path=table.path)
    unit = sidecar.time_unit
    if unit.factor == 1.0 and unit.offset == 0.0:
        # seconds: convert in place (the same operations as Unit.to_si, so the same bits),
        # no second copy of the column
        times = raw_t
        times *= unit.factor
        times += unit.offset
    else:
        times = unit.to_si(raw_t)
    bad = np.flatnonzero(np.diff(times) <= 0)
    if bad.size:
        k = int(bad[0])
        time_unit = sidecar.spec.time_unit
        msg = (
            f"time is not strictly increasing: {raw_t[k + 1]:.9g} {time_unit} follows "
            f"{raw_t[k]:.9g} {time_unit} at row {table.row_of(k)}"
        )
        raise ProfileError(msg, path=table.path, row=table.row_of(k + 1), column="time")
    times.setflags(write=False)
    return times


def _min_samples(spec: ChannelSpec) -> int:
    if spec.treatment == "interpolate":
        return (spec.degree or 3) + 1
    if spec.treatment == "smooth":
        if (spec.method or "spline") == "lowpass":
            return lowpass_min_samples(spec.order or 4)
        return 5
    return 2 if spec.treatment == "linear" else 1


def _treatment_label(spec: ChannelSpec) -> str:
    if spec.treatment == "interpolate":
        return f"treatment 'interpolate' (degree {spec.degree or 3})"
    if spec.treatment == "smooth":
        return f"treatment 'smooth' (method '{spec.method or 'spline'}')"
    return f"treatment '{spec.treatment}'"


def _check_treatments(data_path: Path, sidecar: Sidecar, times: FloatArray) -> list[ProfileError]:
    """Each treatment against the samples: enough of them; low-pass: uniform, below Nyquist."""
    problems: list[ProfileError] = []
    n = times.size
    for name, chan in sidecar.spec.channels.items():
        need = _min_samples(chan)
        if n < need:
            problems.append(
                ProfileError(
                    f"too few samples for {_treatment_label(chan)}: need at least {need}, "
                    f"got {n}",
                    path=data_path,
                    column=name,
                )
            )
        if chan.treatment == "smooth" and (chan.method or "spline") == "lowpass" and n >= 2:
            line = sidecar.lines.get(("channels", name, "cutoff"))
            steps = np.diff(times)
            if not is_uniform(times):
                problems.append(
                    ProfileError(
                        f"channels.{name}: method 'lowpass' needs uniformly sampled data "
                        f"(time steps from {steps.min():.6g} to {steps.max():.6g} s)",
                        path=file_line(sidecar.path, line),
                    )
                )
            else:
                nyquist = 0.5 / float(np.mean(steps))
                assert chan.cutoff is not None
                if chan.cutoff >= nyquist:
                    problems.append(
                        ProfileError(
                            f"channels.{name}.cutoff: {chan.cutoff:g} Hz must be below the "
                            f"Nyquist frequency {nyquist:g} Hz of the samples",
                            path=file_line(sidecar.path, line),
                        )
                    )
            del steps
    return problems


def _phases(sidecar: Sidecar, start: float, stop: float, problems: list[ProfileError]) -> list[Phase]:
    """The sidecar's phases in seconds; those outside the time range add to ``problems``."""
    spec, scale = sidecar.spec, sidecar.time_unit
    tol = _END_RTOL * max(1.0, stop - start)
    phases: list[Phase] = []
    for i, ph in enumerate(spec.phases):
        p_start, p_end = scale.to_si(ph.start), scale.to_si(ph.end)
        if p_start < start - tol or p_end > stop + tol:
            line = sidecar.lines.get(("phases", i))
            problems.append(
                ProfileError(
                    f"phases[{i}] '{ph.name}' [{ph.start:g}, {ph.end:g}] {spec.time_unit} is "
                    f"outside the data's time range [{start:.9g}, {stop:.9g}] s",
                    path=file_line(sidecar.path, line),
                )
            )
        phases.append(Phase(ph.name, p_start, p_end))
    return phases


@dataclass(frozen=True, slots=True)
class _Pending:
    """One channel converted to SI, before its fit."""

    name: str
    spec: ChannelSpec
    unit: Unit
    curve_spec: CurveSpec
    time_unit: tuple[float, float]
    data_sha256: str
    values: FloatArray


def _to_si(name: str, sidecar: Sidecar, values: FloatArray, data_sha256: str) -> _Pending:
    """Convert one column to SI in place: what its fit needs."""
    chan = sidecar.spec.channels[name]
    unit = sidecar.units[name]
    # in place (the table's columns were allocated for this load): no second copy of the
    # data; the same operations as Unit.to_si, so the same bits
    values *= unit.factor
    values += unit.offset
    values.setflags(write=False)
    spec = CurveSpec(chan.treatment, chan.degree, chan.method, chan.lam, chan.cutoff, chan.order)
    time_unit = (sidecar.time_unit.factor, sidecar.time_unit.offset)
    return _Pending(name, chan, unit, spec, time_unit, data_sha256, values)


class _Fits:
    """The channels' fits, each made once, when first asked for (from any thread)."""

    def __init__(self, pending: Mapping[str, _Pending], times: FloatArray) -> None:
        self.names = tuple(pending)
        self._pending = dict(pending)
        self._times = times
        self._done: dict[str, tuple[Channel, Curve]] = {}
        self._lock = threading.Lock()

    def fit(self, name: str) -> tuple[Channel, Curve]:
        """The channel ``name`` (one of :attr:`names`) and its curve."""
        done = self._done.get(name)
        if done is None:
            with self._lock:
                done = self._done.get(name)
                if done is None:
                    done = self._done[name] = _fit(self._pending[name], self._times)
                    del self._pending[name]  # the curve keeps the samples
        return done


class _Fitted(Mapping[str, _T]):
    """``Profile.channels`` or the curves of a lazily fitted profile: names without fitting,
    a channel fitted when it is looked up (``pick`` takes its channel or its curve)."""

    def __init__(self, fits: _Fits, pick: Callable[[tuple[Channel, Curve]], _T]) -> None:
        self._fits = fits
        self._pick = pick

    def __getitem__(self, name: str) -> _T:
        if name not in self._fits.names:
            raise KeyError(name)
        return self._pick(self._fits.fit(name))

    def get(self, name: str, default: Any = None) -> Any:  # a fit's own KeyError is not "unknown"
        return self[name] if name in self._fits.names else default

    def __contains__(self, name: object) -> bool:
        return name in self._fits.names

    def __iter__(self) -> Iterator[str]:
        return iter(self._fits.names)

    def __len__(self) -> int:
        return len(self._fits.names)


def _fit(pending: _Pending, times: FloatArray) -> tuple[Channel, Curve]:
    """Fit one channel's treatment (or take the cached fit)."""
    spec, values, unit, chan = pending.curve_spec, pending.values, pending.unit, pending.spec
    key = cache_key(pending.data_sha256, pending.name, spec, (unit.factor, unit.offset), pending.time_unit)
    fit = load_fit(key, spec, times, values)
    if fit is None:
        fit = fit_curve(spec, times, values)
        store_fit(key, spec, fit)
    channel = Channel(
        name=pending.name,
        unit=chan.unit,
        si_unit=si_unit(unit),
        treatment=chan.treatment,
        description=chan.description,
        continuity=fit.continuity,
        residual_rms=fit.residual_rms,
        residual_max=fit.residual_max,
        group=chan.group or _default_group(unit),
        smoothing=fit.summary,
    )
    return channel, fit.curve
