"""Stage 5: the recorded result of one run, and its folder on disk.

A run folder holds ``timeseries.parquet`` (index ``time`` [s], one column per
``instance.variable`` or node, SI units as declared by the FMUs; the units are stored in the
Parquet schema metadata), ``loops.parquet`` (per recorded point: ``<loop>.iterations`` and
``<loop>.residual`` of every algebraic loop, ``<node>.residual`` of every node) and
``summary.json`` (criteria, fuel, loop statistics, provenance). A study folder adds
``study.json`` and, for a failed run, ``runs/<run>/error.json``.

Every one of these files is read and written here and only here, through the pydantic models
of :mod:`vib.contract` (the on-disk contract, with its ``schema_version``). A file that does
not match gives one :class:`~vib.errors.VibError` naming the file and the field; a folder of
a newer schema names the vib that wrote it. Importing this module imports neither pydantic
nor numpy: :func:`write_series` (the Parquet files, whose metadata are
:class:`~vib.contract.ParquetMeta`'s fields) runs in ``vib run``'s child, which has no
pydantic, and :func:`complete_run` (the checked summary) in its parent.
Files are written to a temporary name in the same folder and renamed into place; an
existing run folder is never overwritten without ``force``.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar, cast

from vib import __version__
from vib.errors import VibError
from vib.fileio import (
    atomic_write_bytes,
    check_run_folder,
    check_writable_folder,
    current_umask,
    file_mode,
)
from vib.literals import SCHEMA_VERSION

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt
    import pandas as pd
    from pydantic import BaseModel, ValidationError

    from vib.architecture import Architecture
    from vib.contract import ParquetMeta, RunError, RunSummary, StudyState

__all__ = [
    "SCHEMA_VERSION",
    "RunResult",
    "SavedRun",
    "atomic_write_bytes",
    "check_run_folder",
    "check_writable_folder",
    "complete_run",
    "current_umask",
    "file_mode",
    "read_parquet_meta",
    "read_run",
    "read_run_error",
    "read_study_state",
    "read_summary",
    "summary_model",
    "write_run",
    "write_run_error",
    "write_series",
    "write_study_state",
    "write_summary",
]

_M = TypeVar("_M", bound="BaseModel")

if TYPE_CHECKING:
    FloatArray = npt.NDArray[np.float64]

_log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class RunResult:
    """Recorded time series of one run.

    Attributes
    ----------
    time
        Recorded communication points [s], shape (n,).
    values
        Shape (n, len(columns)); SI units as in ``units`` (every FMU value is converted from
        the unit its model description declares, through its ``UnitDefinitions``).
    loop_iterations, loop_residuals
        Per recorded point and algebraic loop: Newton iterations and max |residual|.
    node_residuals
        Per recorded point and node: max |node value - value set on the input it drives|
        (zero for nodes outside loops; the loop residual otherwise).
    """

    architecture: Architecture
    time: FloatArray
    values: FloatArray
    columns: tuple[str, ...]
    units: tuple[str, ...]
    loop_names: tuple[str, ...]
    loop_iterations: npt.NDArray[np.int64]
    loop_residuals: FloatArray
    node_names: tuple[str, ...]
    node_residuals: FloatArray
    step: float
    n_steps: int
    wall_time: float
    provenance: Mapping[str, Any] = field(default_factory=dict)
    #: ``{"time", "fmu_time", "instance", "reason"}`` when an FMU asked to end the run: the
    #: result then ends at ``time``, the last consistent communication point
    terminated: Mapping[str, Any] | None = None
    #: the engine that ran: ``{"name": "native" | "python", ...}``
    engine: Mapping[str, Any] = field(default_factory=dict)
    _cache: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def signal(self, name: str) -> FloatArray:
        """One recorded column by name."""
        try:
            return self.values[:, self.columns.index(name)]
        except ValueError:
            import difflib

            close = difflib.get_close_matches(name, self.columns, n=3)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            msg = f"no recorded signal {name!r}{hint}"
            raise VibError(msg) from None

    @property
    def frame(self) -> pd.DataFrame:
        """The time series as a DataFrame indexed by ``time`` [s], one column per signal.

        Built on first access and kept (the same object every time), like
        :attr:`SavedRun.frame`; units in :attr:`units` (``dict(zip(columns, units))``).
        """
        if "frame" not in self._cache:
            import pandas as pd  # pandas only when a frame is asked for

            df = pd.DataFrame(self.values, columns=list(self.columns))
            df.index = pd.Index(self.time, name="time")
            self._cache["frame"] = df
        frame: pd.DataFrame = self._cache["frame"]
        return frame


@dataclass(frozen=True, slots=True)
class SavedRun:
    """A run folder read back.

    Attributes
    ----------
    frame
        ``timeseries.parquet`` as a DataFrame indexed by ``time`` [s] (as :attr:`RunResult.frame`).
    units
        Column -> unit (SI from schema 2 on).
    summary
        ``summary.json`` as plain JSON values (validated; ``contents.as_json()``).
    contents
        ``summary.json`` as the typed :class:`vib.contract.RunSummary`.
    loops
        ``loops.parquet``: per point iterations and residuals (absent in old folders).
    """

    path: Path
    frame: pd.DataFrame
    units: Mapping[str, str]
    summary: Mapping[str, Any]
    contents: RunSummary
    loops: pd.DataFrame | None = None


def write_run(
    result: RunResult, out_dir: Path, summary: Mapping[str, Any] | RunSummary, *, force: bool = False
) -> Path:
    """Write ``timeseries.parquet``, ``loops.parquet`` and ``summary.json`` into ``out_dir``.

    ``summary`` (:func:`vib.simulation.run_summary`, plus a study's keys) is checked against
    :class:`vib.contract.RunSummary` before anything is written.

    Raises
    ------
    VibError
        If ``out_dir`` already holds a run and ``force`` is false.
    ValueError
        If ``summary`` does not match the contract (a bug in its writer), naming the field.
    """
    from vib.contract import ParquetMeta

    out_dir = Path(out_dir)
    model = _summary_to_write(summary, out_dir / "summary.json", SCHEMA_VERSION)
    ParquetMeta(schema_version=SCHEMA_VERSION, vib_version=__version__, units=dict(zip(result.columns, result.units, strict=True)),
                loops=list(result.loop_names))  # the metadata write_series writes, checked  # fmt: skip
    write_series(result, out_dir, force=force)
    _write_model(out_dir / "summary.json", model)  # last: it marks the run complete
    return out_dir


def write_series(result: RunResult, out_dir: Path, *, force: bool = False) -> Path:
    """Write ``timeseries.parquet`` and ``loops.parquet`` of a run into ``out_dir``.

    The first part of :func:`write_run`, without pydantic (``vib run``'s isolated child
    writes these while its parent checks the summary and writes it with
    :func:`complete_run`). The folder is not a finished run until ``summary.json`` is in it.

    Raises
    ------
    VibError
        If ``out_dir`` already holds a run and ``force`` is false.
    """
    import pyarrow as pa  # pyarrow only when a run is written or read

    out_dir = Path(out_dir)
    check_run_folder(out_dir, force=force)
    out_dir.mkdir(parents=True, exist_ok=True)
    arrays = [_arrow(result.time)] + [_arrow(result.values[:, j]) for j in range(len(result.columns))]  # noqa: PD011 - numpy
    meta = _parquet_meta(SCHEMA_VERSION, __version__, dict(zip(result.columns, result.units, strict=True)),
                         list(result.loop_names))  # fmt: skip
    table = pa.Table.from_arrays(arrays, names=["time", *result.columns]).replace_schema_metadata(meta)
    atomic_write_bytes(out_dir / "timeseries.parquet", memoryview(_parquet_buffer(table)))
    # per recorded point: Newton iterations and residual of every loop, node residuals
    names = ["time"]
    stats = [arrays[0]]
    for j, loop in enumerate(result.loop_names):
        names += [f"{loop}.iterations", f"{loop}.residual"]
        stats += [_arrow(result.loop_iterations[:, j]), _arrow(result.loop_residuals[:, j])]
    for j, node in enumerate(result.node_names):
        names.append(f"{node}.residual")
        stats.append(_arrow(result.node_residuals[:, j]))
    atomic_write_bytes(out_dir / "loops.parquet", memoryview(_parquet_buffer(pa.Table.from_arrays(stats, names=names))))
    return out_dir


def complete_run(out_dir: Path, summary: Mapping[str, Any] | RunSummary) -> RunSummary:
    """Write ``summary.json`` of a run whose Parquet files :func:`write_series` wrote.

    The same check and file as the end of :func:`write_run` (the summary at this vib's
    :data:`SCHEMA_VERSION`); written last, it marks the run complete. A summary that does not
    match the contract (a bug in its writer) leaves the folder without one, as an
    interrupted run would.

    Raises
    ------
    ValueError
        If ``summary`` does not match :class:`vib.contract.RunSummary`, naming the field.
    """
    return _write_summary(out_dir, summary, SCHEMA_VERSION)


#: The Parquet encoding of floating-point columns (every recorded signal, the time, the
#: residuals): BYTE_STREAM_SPLIT, Parquet's encoding for floats (pyarrow, pandas, polars,
#: DuckDB and Spark 3 read it), which puts the i-th byte of every value side by side so that
#: zstd finds the slowly changing sign, exponent and high mantissa bytes of a signal. The
#: 10^5-step VanDerPol chain's timeseries.parquet is 24 % smaller (3.6 against 4.7 MB) and
#: encoded in 60 % of the time. Integer columns (loop iterations) keep the plain encoding:
#: BYTE_STREAM_SPLIT of integers needs pyarrow >= 16 to write and to read.
FLOAT_ENCODING = "BYTE_STREAM_SPLIT"


def _column_encoding(table: Any) -> dict[str, str] | None:
    """:data:`FLOAT_ENCODING` for every floating-point column of ``table`` (None: no such column)."""
    import pyarrow as pa

    floats = {f.name: FLOAT_ENCODING for f in table.schema if pa.types.is_floating(f.type)}
    return floats or None


def _parquet_bytes(table: Any) -> bytes:
    """``table`` as the bytes of ``pyarrow.parquet.write_table(table, sink, compression="zstd",
    use_dictionary=False, column_encoding=<BYTE_STREAM_SPLIT for every float column>)``
    (see :data:`FLOAT_ENCODING`).

    No dictionary encoding: the recorded signals are floats that rarely repeat, so the
    dictionary is built and then dropped page by page; without it the seed example's
    timeseries.parquet is 18 % smaller (0.95 against 1.16 MB) and written in half the time
    (zstd still compresses constant and repeating columns to almost nothing).

    ``pyarrow.parquet`` is the Python layer over the writer of ``pyarrow._parquet``; importing
    it imports ``pyarrow.fs`` with its S3, GCS, Azure and HDFS modules and ``ssl`` (50 to 90 ms,
    more than the stepping of a 10^5-step chain), none of which writing into memory uses. This
    calls that writer with exactly the arguments ``write_table`` passes it for these options
    (``tests/test_startup.py`` compares the bytes with ``write_table``'s); when a pyarrow
    release renames them, it falls back to ``write_table``.
    """
    return cast(bytes, _parquet_buffer(table).to_pybytes())


def _parquet_buffer(table: Any) -> Any:
    """:func:`_parquet_bytes` as a pyarrow buffer (written to a file without a copy)."""
    import pyarrow as pa

    encoding = _column_encoding(table)
    sink = pa.BufferOutputStream()
    try:
        from pyarrow._parquet import ParquetWriter

        writer = ParquetWriter(sink, table.schema, version="2.6", compression="zstd", use_dictionary=False,
                               write_statistics=True, writer_engine_version="V2", data_page_version="1.0",
                               column_encoding=encoding)  # fmt: skip
    except (ImportError, TypeError):
        import pyarrow.parquet as pq

        sink = pa.BufferOutputStream()
        pq.write_table(table, sink, compression="zstd", use_dictionary=False, column_encoding=encoding)
    else:
        try:
            writer.write_table(table, row_group_size=None)
        finally:
            writer.close()
    return sink.getvalue()


def _arrow(values: npt.NDArray[Any]) -> Any:
    """A numpy column as an Arrow array, without importing pandas.

    ``pyarrow.array`` asks pandas whether a numpy array is a Series, importing it (0.4 to
    0.8 s, more than a short run); a native-endian number column is wrapped as the same
    array (same type, same buffer, no copy: the Parquet bytes are identical) instead.
    """
    import numpy as np
    import pyarrow as pa

    a = np.ascontiguousarray(values)
    if a.ndim == 1 and a.dtype.kind in "fiu" and a.dtype.isnative:
        return pa.Array.from_buffers(pa.from_numpy_dtype(a.dtype), len(a), [None, pa.py_buffer(a)])
    return pa.array(a)


def write_summary(out_dir: Path, summary: Mapping[str, Any] | RunSummary) -> RunSummary:
    """Write (replace) ``summary.json`` of a run folder, e.g. after recomputing its criteria.

    The summary keeps its ``schema_version`` (that of the folder it was read from: the
    time series is unchanged), 1 when it has none.

    Raises
    ------
    ValueError
        If ``summary`` does not match :class:`vib.contract.RunSummary`, naming the field.
    """
    return _write_summary(out_dir, summary, None)


def _write_summary(out_dir: Path, summary: Mapping[str, Any] | RunSummary, version: int | None) -> RunSummary:
    target = Path(out_dir) / "summary.json"
    model = _summary_to_write(summary, target, version)
    _write_model(target, model)
    return model


def summary_model(summary: Mapping[str, Any] | RunSummary) -> RunSummary:
    """A summary (:func:`vib.simulation.run_summary`, or read back) as the typed model.

    Raises
    ------
    ValueError
        If ``summary`` does not match :class:`vib.contract.RunSummary` (a bug in its
        writer), naming the field.
    """
    return _summary_to_write(summary, None, None)


def _summary_to_write(summary: Mapping[str, Any] | RunSummary, target: Path | None, version: int | None) -> RunSummary:
    from pydantic import ValidationError

    from vib.contract import RunSummary

    if isinstance(summary, RunSummary) and version is None:
        return summary
    data = summary.as_json() if isinstance(summary, RunSummary) else dict(summary)
    if version is not None:
        data = {"schema_version": version, **{k: v for k, v in data.items() if k != "schema_version"}}
    try:
        return RunSummary.model_validate(data)
    except ValidationError as e:
        where = "a run summary" if target is None else f"cannot write {target}"
        msg = f"{where}: " + _problems(e, "summary")
        raise ValueError(msg) from None


def _write_model(target: Path, model: BaseModel) -> None:
    data = model.model_dump(mode="json", exclude_unset=True)
    atomic_write_bytes(target, (json.dumps(data, indent=2) + "\n").encode())


def _parquet_meta(schema_version: int, vib_version: str | None, units: Mapping[str, str],
                  loops: list[str]) -> dict[bytes, bytes]:  # fmt: skip
    """The Parquet schema metadata of :class:`vib.contract.ParquetMeta`'s fields."""
    return {
        b"vib.units": json.dumps(units).encode(),
        b"vib.loops": json.dumps(loops).encode(),
        b"vib.schema": str(schema_version).encode(),
        b"vib.version": (vib_version or "?").encode(),
    }


def write_study_state(out_dir: Path, state: Mapping[str, Any] | StudyState) -> StudyState:
    """Write (replace) ``study.json`` of a study folder.

    Raises
    ------
    ValueError
        If ``state`` does not match :class:`vib.contract.StudyState`, naming the field.
    """
    from pydantic import ValidationError

    from vib.contract import StudyState

    target = Path(out_dir) / "study.json"
    data = state.as_json() if isinstance(state, StudyState) else dict(state)
    data = {"schema_version": SCHEMA_VERSION, "vib_version": __version__, **data}
    try:
        model = StudyState.model_validate(data)
    except ValidationError as e:
        msg = f"cannot write {target}: " + _problems(e, "study state")
        raise ValueError(msg) from None
    _write_model(target, model)
    return model


def write_run_error(folder: Path, run_id: str, error: str | None) -> None:
    """Write ``error.json`` of a run that failed in a study."""
    from vib.contract import RunError

    model = RunError(schema_version=SCHEMA_VERSION, vib_version=__version__, run_id=run_id, error=error)
    _write_model(Path(folder) / "error.json", model)


# --- reading ---------------------------------------------------------------------------------


def _problems(e: ValidationError, what: str, limit: int = 5) -> str:
    """The problems of a validation error, one ``field: message (got value)`` each."""
    lines = []
    for err in e.errors()[:limit]:
        loc = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in err["loc"]).lstrip(".") or what
        got = "" if err["type"] in ("missing", "json_invalid") else f" (got {_short(err['input'])})"
        lines.append(f"{loc}: {err['msg']}{got}")
    more = len(e.errors()) - limit
    if more > 0:
        lines.append(f"and {more} more")
    return "; ".join(lines)


def _short(value: Any) -> str:
    text = json.dumps(value) if isinstance(value, str | int | float | bool | None) else type(value).__name__
    return text if len(text) <= 60 else text[:57] + "..."


def _read_object(path: Path, what: str) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        msg = f"{path}: cannot read: {e}"
        raise VibError(msg) from e
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        msg = f"{path}:{e.lineno}:{e.colno}: not valid JSON ({e.msg}); is the file truncated?"
        raise VibError(msg) from e
    if not isinstance(data, dict):
        msg = f"{path}: not a vib {what} (a JSON object was expected)"
        raise VibError(msg)
    return data


def _schema_of(path: Path, version: Any, written_by: str) -> int:
    """The schema version of a file, refusing a bad one or one newer than this vib reads."""
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        msg = f"{path}: schema_version {version!r} is not a vib results schema version"
        raise VibError(msg)
    if version > SCHEMA_VERSION:
        msg = (f"{path}: written by vib {written_by}, schema {version}; this vib reads schema "
               f"{SCHEMA_VERSION} and older: upgrade vib (this is {__version__}) to read it")
        raise VibError(msg)
    return version


def _validated(model: type[_M], data: dict[str, Any], path: Path, version: int, written_by: str) -> _M:
    from pydantic import ValidationError

    try:
        return model.model_validate_json(json.dumps(data))  # JSON mode: arrays for tuples
    except ValidationError as e:
        problems = _problems(e, path.name)
        if version < SCHEMA_VERSION:
            msg = (f"{path}: written by vib {written_by}, schema {version}; this vib reads schema "
                   f"{SCHEMA_VERSION}, and older files only where they hold what it needs: {problems}")
        else:
            msg = f"{path}: {problems}"
        raise VibError(msg) from None


def _writer(data: Mapping[str, Any], *keys: str) -> str:
    node: Any = data
    for key in keys:
        node = node.get(key) if isinstance(node, Mapping) else None
    return node if isinstance(node, str) else "?"


def read_summary(path: str | Path) -> RunSummary:
    """Read and check ``summary.json`` (the file, or the run folder holding it).

    Raises
    ------
    VibError
        Unreadable, not JSON (e.g. truncated), of a newer schema (naming the vib that wrote
        it), or not matching :class:`vib.contract.RunSummary` (naming the field).
    """
    path = Path(path)
    if path.is_dir():
        path = path / "summary.json"
    data = _read_object(path, "run summary")
    written_by = _writer(data, "provenance", "vib_version")
    version = _schema_of(path, data.get("schema_version", 1), written_by)
    from vib.contract import RunSummary

    return _validated(RunSummary, data, path, version, written_by)


def read_study_state(study_dir: str | Path) -> StudyState:
    """Read and check ``study.json`` of a study folder.

    Raises
    ------
    VibError
        As :func:`read_summary`; ``study.json`` missing: not a study folder.
    """
    path = Path(study_dir) / "study.json"
    if not path.is_file():
        msg = f"{study_dir}: not a study folder: study.json is missing (written by vib compare)"
        raise VibError(msg)
    data = _read_object(path, "study state")
    written_by = _writer(data, "vib_version")
    version = _schema_of(path, data.get("schema_version", 1), written_by)
    from vib.contract import StudyState

    return _validated(StudyState, data, path, version, written_by)


def read_run_error(folder: str | Path) -> RunError | None:
    """``error.json`` of a failed study run, or ``None`` when the folder has none.

    Raises
    ------
    VibError
        As :func:`read_summary`.
    """
    path = Path(folder) / "error.json"
    if not path.is_file():
        return None
    data = _read_object(path, "run error")
    written_by = _writer(data, "vib_version")
    version = _schema_of(path, data.get("schema_version", 1), written_by)
    from vib.contract import RunError

    return _validated(RunError, data, path, version, written_by)


def read_parquet_meta(path: str | Path, raw: Mapping[bytes, bytes] | None) -> ParquetMeta:
    """The vib entries of ``timeseries.parquet``'s schema metadata ``raw`` (read from ``path``).

    Raises
    ------
    VibError
        As :func:`read_summary`.
    """
    return _read_parquet_meta(Path(path), raw)


def _read_parquet_meta(path: Path, raw: Mapping[bytes, bytes] | None) -> ParquetMeta:
    raw = raw or {}
    version_text = raw.get(b"vib.schema", b"1").decode(errors="replace")
    written_by = raw.get(b"vib.version", b"?").decode(errors="replace")
    try:
        version: Any = int(version_text)
    except ValueError:
        version = version_text
    version = _schema_of(path, version, written_by)
    data: dict[str, Any] = {"schema_version": version}
    for key, name in ((b"vib.units", "units"), (b"vib.loops", "loops")):
        if key in raw:
            try:
                data[name] = json.loads(raw[key])
            except (json.JSONDecodeError, UnicodeDecodeError) as e:
                msg = f"{path}: schema metadata {key.decode()}: not valid JSON ({e})"
                raise VibError(msg) from e
    if b"vib.version" in raw:
        data["vib_version"] = written_by
    from vib.contract import ParquetMeta

    return _validated(ParquetMeta, data, path, version, written_by)


def read_run(path: str | Path) -> SavedRun:
    """Read a run folder written by :func:`write_run`.

    Raises
    ------
    VibError
        Missing or unreadable files, naming which; a ``summary.json`` or Parquet metadata
        that does not match the contract, naming the file and the field; a folder of a newer
        schema, naming the vib that wrote it.
    """
    import pyarrow as pa  # pyarrow only when a run is written or read
    import pyarrow.parquet as pq

    path = Path(path)
    ts = path / "timeseries.parquet"
    sj = path / "summary.json"
    for p in (ts, sj):
        if not p.is_file():
            msg = f"{path}: not a run folder: {p.name} is missing"
            raise VibError(msg)
    contents = read_summary(sj)
    try:
        table = pq.read_table(ts)
    except (OSError, pa.ArrowException) as e:
        msg = f"{ts}: cannot read: {e}"
        raise VibError(msg) from e
    meta = _read_parquet_meta(ts, table.schema.metadata)
    version = min(contents.schema_version, meta.schema_version)
    if version < SCHEMA_VERSION:
        _log.warning("%s: written by vib %s, schema %d: values are in the units its FMUs declared "
                     "(SI for vib's reference FMUs), not converted to SI", path,
                     contents.provenance.vib_version, version)
    frame = table.to_pandas().set_index("time")
    loops = None
    lp = path / "loops.parquet"
    if lp.is_file():  # absent in folders written before it existed
        try:
            loops = pq.read_table(lp).to_pandas().set_index("time")
        except (OSError, pa.ArrowException) as e:
            msg = f"{lp}: cannot read: {e}"
            raise VibError(msg) from e
    return SavedRun(path, frame, meta.units, contents.as_json(), contents, loops)
