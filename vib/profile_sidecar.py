"""Stage 1b, sidecar: the YAML that gives every profile channel its unit and treatment.

The schema (pydantic: this is an input boundary), its parsing with the file line of every
entry, and the problem helpers the profile modules share (all problems of a stage are
raised together, each naming its file and line).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Annotated, Any, Literal, NoReturn

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from vib import yamlio
from vib.errors import ManifestError, ProfileError, UnitError
from vib.units import Unit, describe_dimensions, parse_unit

__all__ = [
    "ChannelSpec",
    "Sidecar",
    "SidecarSpec",
    "decode_text",
    "file_line",
    "parse_sidecar",
    "profile_errors",
    "raise_all",
    "read_bytes",
]

Treatment = Literal["interpolate", "smooth", "hold", "linear"]
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

# --------------------------------------------------------------------------------------
# Sidecar schema (pydantic: this is an input boundary)

_FROZEN = ConfigDict(extra="forbid", frozen=True)
# Numbers of the sidecar: finite, and a bool or a string is not a number.
_Real = Annotated[float, Field(strict=True, allow_inf_nan=False)]
_Count = Annotated[int, Field(strict=True)]


class ChannelSpec(BaseModel):
    model_config = _FROZEN
    unit: str = Field(description="unit of the numbers in the data file")
    treatment: Treatment
    description: str = ""
    group: str | None = Field(None, description="plot group")
    degree: Literal[3, 5] | None = Field(None, description="interpolate: spline degree")
    method: Literal["spline", "lowpass"] | None = Field(None, description="smooth: method")
    lam: _Real | None = Field(None, gt=0, description="smooth/spline: lambda [s^3]; none = GCV")
    cutoff: _Real | None = Field(None, gt=0, description="smooth/lowpass: cutoff [Hz]")
    order: _Count | None = Field(None, ge=1, le=10, description="smooth/lowpass: filter order")

    @field_validator("unit", mode="before")
    @classmethod
    def _integer_unit_as_text(cls, value: object) -> object:
        # YAML reads `unit: 1` (dimensionless) as an integer
        if isinstance(value, int) and not isinstance(value, bool):
            return str(value)
        return value

    @model_validator(mode="after")
    def _options_match_treatment(self) -> ChannelSpec:
        allowed = {
            "interpolate": {"degree"},
            "smooth": {"method", "lam", "cutoff", "order"},
            "hold": set(),
            "linear": set(),
        }[self.treatment]
        for option in ("degree", "method", "lam", "cutoff", "order"):
            if getattr(self, option) is not None and option not in allowed:
                msg = f"option '{option}' does not apply to treatment '{self.treatment}'"
                raise ValueError(msg)
        method = self.method or "spline"
        if self.treatment == "smooth":
            if method == "spline" and (self.cutoff is not None or self.order is not None):
                msg = "options 'cutoff' and 'order' need method 'lowpass'"
                raise ValueError(msg)
            if method == "lowpass" and self.lam is not None:
                msg = "option 'lam' needs method 'spline'"
                raise ValueError(msg)
            if method == "lowpass" and self.cutoff is None:
                msg = "method 'lowpass' needs 'cutoff' [Hz]"
                raise ValueError(msg)
        return self


class _PhaseSpec(BaseModel):
    model_config = _FROZEN
    name: str = Field(min_length=1)
    start: _Real
    end: _Real

    @model_validator(mode="after")
    def _ordered(self) -> _PhaseSpec:
        if not (math.isfinite(self.start) and math.isfinite(self.end)):
            msg = "start and end must be finite"
            raise ValueError(msg)
        if not self.start < self.end:
            msg = f"start ({self.start:g}) must be before end ({self.end:g})"
            raise ValueError(msg)
        return self


class SidecarSpec(BaseModel):
    model_config = _FROZEN
    name: str | None = None
    description: str = ""
    data: str | None = Field(None, description="data file, relative to the sidecar")
    time_unit: str = "s"
    phases: tuple[_PhaseSpec, ...] = ()
    channels: dict[str, ChannelSpec] = Field(min_length=1)


@dataclass(frozen=True, slots=True)
class Sidecar:
    spec: SidecarSpec
    path: Path  # file the YAML text came from (sidecar or CSV with header block)
    raw: bytes  # bytes hashed for provenance (empty for a header block)
    lines: Mapping[tuple[str | int, ...], int]  # loc -> line, for later problems
    time_unit: Unit
    units: Mapping[str, Unit]


# --------------------------------------------------------------------------------------
# Problems


def raise_all(problems: Sequence[ProfileError]) -> NoReturn:
    """Raise the problems of a stage at once (:meth:`ProfileError.from_problems`)."""
    raise ProfileError.from_problems(problems)


def file_line(path: Path, line: int | None) -> str:
    return f"{path}:{line}" if line is not None else str(path)


# --------------------------------------------------------------------------------------
# Reading the sidecar


def read_bytes(path: Path, max_bytes: int | None = None) -> bytes:
    """Read a regular file (a FIFO, device or directory is refused, never read)."""
    try:
        return yamlio.read_file(path, max_bytes=max_bytes)
    except ManifestError as e:
        profile_errors(e)


def decode_text(raw: bytes, path: Path) -> str:
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        msg = f"not UTF-8 text (byte {e.start})"
        raise ProfileError(msg, path=file_line(path, line)) from e


def _line_for(lines: Mapping[Any, int], loc: tuple[str | int, ...]) -> int | None:
    while loc:
        if loc in lines:
            return lines[loc]
        loc = loc[:-1]
    return lines.get(())


def profile_errors(error: ManifestError) -> NoReturn:
    """Re-raise the YAML reader's problems as :class:`ProfileError` (file:line: message)."""
    raise_all([
        ProfileError(p.message if not p.loc else f"{p.loc}: {p.message}",
                     path=None if p.path is None else file_line(Path(p.path), p.line))
        for p in error.problems
    ])


def parse_sidecar(text: str, path: Path, raw: bytes, first_line: int = 1) -> Sidecar:
    """Parse and validate sidecar YAML; ``first_line`` is the file line of the YAML's line 1."""
    try:
        doc = yamlio.parse(text, path, first_line=first_line)
    except ManifestError as e:
        profile_errors(e)
    data = doc.data
    if not isinstance(data, dict):
        msg = "sidecar must be a YAML mapping with at least 'channels'"
        raise ProfileError(msg, path=path)
    lines: dict[Any, int] = {
        tuple(str(p) if not isinstance(p, int) else p for p in loc): line
        for loc, line in doc.lines.items()
    }
    problems: list[ProfileError] = []
    try:
        spec = SidecarSpec.model_validate(data)
    except ValidationError as e:
        for err in e.errors():
            loc = tuple(err["loc"])
            where = ".".join(str(p) for p in loc)
            msg = err["msg"].removeprefix("Value error, ")
            bad = err.get("input")
            if err["type"] not in ("missing", "extra_forbidden") and isinstance(
                bad, (str, int, float, bool)
            ):
                msg += f" (got {bad!r})"
            text_ = f"{where}: {msg}" if where else msg
            problems.append(ProfileError(text_, path=file_line(path, _line_for(lines, loc))))
        raise_all(problems)
    if problems:
        raise_all(problems)

    def problem(loc: tuple[str | int, ...], message: str) -> None:
        where = ".".join(str(p) for p in loc)
        problems.append(ProfileError(f"{where}: {message}", path=file_line(path, _line_for(lines, loc))))

    units: dict[str, Unit] = {}
    for name, chan in spec.channels.items():
        if not _NAME.match(name) or name == "time":
            problem(("channels", name), _bad_name(name))
        try:
            units[name] = parse_unit(chan.unit)
        except UnitError as e:
            problem(("channels", name, "unit"), str(e))
    time_unit = Unit((0, 0, 1, 0, 0, 0, 0, 0), name="s")
    try:
        time_unit = parse_unit(spec.time_unit)
    except UnitError as e:
        problem(("time_unit",), str(e))
    else:
        if time_unit.exponents != (0, 0, 1, 0, 0, 0, 0, 0) or time_unit.offset != 0.0:
            problem(
                ("time_unit",),
                f"'{spec.time_unit}' [{describe_dimensions(time_unit)}] is not a unit of time",
            )
    names: dict[str, int] = {}
    for i, phase in enumerate(spec.phases):
        if phase.name in names:
            problem(("phases", i, "name"), f"duplicate phase name '{phase.name}'")
        names.setdefault(phase.name, i)
        if i > 0 and phase.start < spec.phases[i - 1].end:
            prev = spec.phases[i - 1]
            problem(
                ("phases", i, "start"),
                f"phase '{phase.name}' starts at {phase.start:g}, before the previous phase "
                f"'{prev.name}' ends ({prev.end:g}); phases must be sorted and not overlap",
            )
    if problems:
        raise_all(problems)
    return Sidecar(spec, path, raw, MappingProxyType(lines), time_unit, MappingProxyType(units))


def _bad_name(name: str) -> str:
    if name == "time":
        return "'time' is the time column, not a channel"
    return (
        f"'{name}' is not a valid channel name (letters, digits and '_', "
        "not starting with a digit)"
    )
