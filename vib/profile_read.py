"""Stage 1b, reading: locate a profile's files and read its data table, in bounded memory.

A CSV file is hashed, checked for UTF-8 and scanned for its header block, column header
and ragged lines in one streaming pass, then parsed chunk by chunk into float64 columns
allocated once; a Parquet file is read batch by batch into such columns. Bad cells
(empty, non-numeric, NaN, infinite) are kept as record indices per column and described
on demand by re-reading the cell, so nothing of the file but its numbers is held.
"""

from __future__ import annotations

import codecs
import csv
import hashlib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from vib import yamlio
from vib.errors import ManifestError, ProfileError
from vib.profile_sidecar import SidecarSpec, file_line, profile_errors

__all__ = [
    "CsvScan",
    "Table",
    "data_for_sidecar",
    "hash_file",
    "read_csv",
    "read_parquet",
    "resolve",
    "scan_csv",
]

FloatArray = npt.NDArray[np.float64]
_DATA_SUFFIXES = (".parquet", ".csv")
_SIDECAR_SUFFIXES = (".yaml", ".yml")

# --------------------------------------------------------------------------------------
# Locating files


def resolve(path: Path) -> tuple[Path | None, Path | None]:
    """Return (data file, sidecar) for a data file, sidecar or stem; either may be None."""
    suffix = path.suffix.lower()
    if suffix in _SIDECAR_SUFFIXES:
        if not path.exists():
            msg = "sidecar file not found"
            raise ProfileError(msg, path=path)
        return None, path
    if suffix in _DATA_SUFFIXES:
        if not path.exists():
            msg = "profile data file not found"
            raise ProfileError(msg, path=path)
        sidecars = [path.with_suffix(s) for s in _SIDECAR_SUFFIXES if path.with_suffix(s).exists()]
        return path, sidecars[0] if sidecars else None
    # a stem such as profiles/short_haul
    sidecars = [
        path.with_name(path.name + s)
        for s in _SIDECAR_SUFFIXES
        if path.with_name(path.name + s).exists()
    ]
    if sidecars:
        return None, sidecars[0]
    data = [
        path.with_name(path.name + s) for s in _DATA_SUFFIXES if path.with_name(path.name + s).exists()
    ]
    if not data:
        msg = (
            "no profile found: expected a sidecar (.yaml) or data file (.csv, .parquet) "
            "with this stem"
        )
        raise ProfileError(msg, path=path)
    return data[0], None


def data_for_sidecar(sidecar: Path, spec: SidecarSpec, lines: Mapping[Any, int]) -> Path:
    if spec.data is not None:
        data = sidecar.parent / spec.data
        if not data.exists():
            msg = f"data: file '{spec.data}' not found (looked for {data})"
            raise ProfileError(msg, path=file_line(sidecar, lines.get(("data",))))
        if data.suffix.lower() not in _DATA_SUFFIXES:
            msg = f"data: '{spec.data}' is neither .csv nor .parquet"
            raise ProfileError(msg, path=file_line(sidecar, lines.get(("data",))))
        return data
    found = [sidecar.with_suffix(s) for s in _DATA_SUFFIXES if sidecar.with_suffix(s).exists()]
    if not found:
        msg = "no data file: expected one of " + ", ".join(
            sidecar.with_suffix(s).name for s in _DATA_SUFFIXES
        ) + " beside the sidecar, or a 'data:' entry"
        raise ProfileError(msg, path=sidecar)
    if len(found) > 1:
        msg = (
            f"ambiguous data file: both {found[0].name} and {found[1].name} exist; "
            "name one with 'data:'"
        )
        raise ProfileError(msg, path=sidecar)
    return found[0]


# --------------------------------------------------------------------------------------
# Reading the data table


@dataclass(frozen=True, slots=True)
class Table:
    """Columns of a data file as read, with what is needed to point at a cell."""

    path: Path
    names: tuple[str, ...]
    columns: tuple[FloatArray, ...]  # float64, NaN where a cell is not a finite number
    bad: tuple[npt.NDArray[np.int64], ...]  # records whose cell is not a finite number, sorted
    describe_cell: Callable[[int, int], str]  # (record, column) -> what is wrong with it
    row_of: Callable[[int], int]  # record index -> row number shown to the user
    header_row: int | None


def _classify_text(text: str) -> str:
    stripped = text.strip()
    if not stripped:
        return "empty cell (missing value)"
    try:
        value = float(stripped)
    except ValueError:
        return f"non-numeric value {stripped!r}"
    if math.isnan(value):
        return f"NaN value {stripped!r}"
    return f"infinite value {stripped!r}"


# Bytes per read when streaming a data file (hash, UTF-8 check, line scan) and records per
# pandas chunk: memory for a CSV is the float64 columns plus one chunk, not copies of the text.
_STREAM_BYTES = 1 << 22
_CSV_CHUNK_ROWS = 1 << 20


@dataclass(frozen=True, slots=True)
class CsvScan:
    """What one streaming pass over a CSV file finds (nothing of the numbers is kept)."""

    sha256: Any  # hashlib object of the file's bytes
    skip: int  # leading '#' lines
    block: str  # their YAML text
    header: str | None  # the column header line, None for an empty file
    n_records: int  # data lines, trailing blank lines not counted
    problem: ProfileError | None  # the first ragged or empty line, raised once the sidecar is read


def _stream(path: Path) -> Any:
    """Yield the bytes of a regular file in chunks (a FIFO or a device is refused)."""
    try:
        f = yamlio.open_regular(path)
    except ManifestError as e:
        profile_errors(e)
    with f:
        while chunk := f.read(_STREAM_BYTES):
            yield chunk


def hash_file(path: Path) -> Any:
    digest = hashlib.sha256()
    for chunk in _stream(path):
        digest.update(chunk)
    return digest


def scan_csv(path: Path) -> CsvScan:
    """Hash, check UTF-8 and scan the lines of a CSV file in one pass of bounded memory.

    Finds the ``#`` header block, the column header, the number of data records and the
    first line whose field count differs from the header's (a blank line inside the data
    counts; blank lines at the end are ignored).
    """
    digest = hashlib.sha256()
    decoder = codecs.getincrementaldecoder("utf-8-sig")()
    offset = newlines = 0  # bytes and line breaks before the current chunk
    partial = ""
    block: list[str] = []
    header: str | None = None
    n_fields = 0
    line_no = 0  # 1-based number of the line being looked at
    records = last_filled = 0  # data lines seen; data lines up to the last non-blank one
    pending_blank: int | None = None
    problem: ProfileError | None = None

    def take(line: str) -> None:
        nonlocal header, n_fields, records, last_filled, pending_blank, problem
        if header is None:
            if line.startswith("#") and len(block) == line_no - 1:
                block.append(line[1:].removeprefix(" "))
                return
            header = line
            n_fields = len(next(csv.reader([line]), []))
            return
        records += 1
        blank = not line.strip()
        if not blank:
            last_filled = records
            if pending_blank is not None and problem is None:
                problem = _field_count_problem(path, "", pending_blank, n_fields)
            pending_blank = None
        if problem is None and line.count(",") != n_fields - 1:
            # cheap check for ragged rows; quoted commas are not expected in numeric data
            got = len(next(csv.reader([line]), []))
            if got != n_fields:
                if blank:
                    if pending_blank is None:
                        pending_blank = line_no
                else:
                    problem = _field_count_problem(path, line, line_no, n_fields)

    for chunk in _stream(path):
        digest.update(chunk)
        try:
            text = decoder.decode(chunk)
        except UnicodeDecodeError as e:
            buffered = len(e.object) - len(chunk)  # bytes of a sequence begun in the last chunk
            start = offset - buffered + e.start
            line = newlines + chunk[: max(e.start - buffered, 0)].count(b"\n") + 1
            msg = f"not UTF-8 text (byte {start})"
            raise ProfileError(msg, path=file_line(path, line)) from e
        offset += len(chunk)
        newlines += chunk.count(b"\n")
        lines = (partial + text).split("\n")
        partial = lines.pop()
        for line in lines:
            line_no += 1
            take(line.removesuffix("\r"))
    try:
        tail = decoder.decode(b"", final=True)
    except UnicodeDecodeError as e:
        msg = f"not UTF-8 text (byte {offset - len(e.object) + e.start})"
        raise ProfileError(msg, path=file_line(path, newlines + 1)) from e
    partial += tail
    if partial:
        line_no += 1
        take(partial.removesuffix("\r"))
    return CsvScan(digest, len(block), "\n".join(block), header, last_filled, problem)


def _field_count_problem(path: Path, line: str, line_no: int, n_fields: int) -> ProfileError:
    got = len(next(csv.reader([line]), []))
    msg = f"expected {n_fields} fields as in the header, got {got}"
    if not line.strip():
        msg = f"empty line ({msg})"
    return ProfileError(msg, path=path, row=line_no)


def _line_text(path: Path, index: int) -> str:
    """The text of 0-based line ``index`` of a text file, read by streaming to it."""
    with path.open(encoding="utf-8-sig", newline="") as f:
        for i, line in enumerate(f):
            if i == index:
                return line.rstrip("\r\n")
    return ""


def read_csv(path: Path, scan: CsvScan) -> Table:
    """Read the numbers of a scanned CSV file chunk by chunk into float64 columns."""

    skip = scan.skip
    if scan.header is None:
        msg = "no column header line (the file is empty)"
        raise ProfileError(msg, path=path, row=skip + 1)
    header = next(csv.reader([scan.header]), [])
    names = tuple(h.strip() for h in header)
    for sep, label in ((";", "';' (semicolon)"), ("\t", "a tab")):
        if len(names) == 1 and sep in scan.header:
            msg = (
                f"the column header is one field containing {label}: vib reads comma-separated "
                "values (',' between fields, '.' as the decimal point); convert the file, e.g. "
                "pandas.read_csv(path, sep=...).to_csv(path, index=False)"
            )
            raise ProfileError(msg, path=path, row=skip + 1)
    if scan.problem is not None:
        raise scan.problem
    first = skip + 2  # file line of the first data record
    n = scan.n_records

    def row_of(record: int) -> int:
        return first + record

    def cell_text(record: int, col: int) -> str:
        fields = next(csv.reader([_line_text(path, record + first - 1)]), [])
        return fields[col] if col < len(fields) else ""

    columns = [np.empty(n, dtype=np.float64) for _ in names]
    bad: list[list[npt.NDArray[np.int64]]] = [[] for _ in names]
    if n > 0:
        try:
            f = path.open(encoding="utf-8-sig", newline="")
        except OSError as e:
            msg = f"cannot read file: {e.strerror or e}"
            raise ProfileError(msg, path=path) from e
        with f:
            _read_chunks(f, first - 1, n, len(names), columns, bad, path)
    return Table(
        path,
        names,
        tuple(columns),
        tuple(_indices(b) for b in bad),
        lambda record, col: _classify_text(cell_text(record, col)),
        row_of,
        skip + 1,
    )


def _read_chunks(
    f: Any, skip_lines: int, n: int, n_columns: int, columns: list[FloatArray],
    bad: list[list[npt.NDArray[np.int64]]], path: Path,
) -> None:  # fmt: skip
    """Parse ``n`` records after ``skip_lines`` lines of text file ``f`` into the columns."""
    import pandas as pd

    for _ in range(skip_lines):  # past the '#' block and the header (not parsed as CSV)
        f.readline()
    k = 0
    try:
        chunks = pd.read_csv(
            f,
            nrows=n,
            header=None,
            names=list(range(n_columns)),
            na_filter=False,
            skip_blank_lines=False,
            engine="c",
            chunksize=_CSV_CHUNK_ROWS,
        )
        for frame in chunks:
            m = len(frame)
            for i in range(n_columns):
                series = frame[i]
                if series.dtype.kind in "iufb":
                    values = series.to_numpy(dtype=np.float64)
                else:
                    values = pd.to_numeric(series.astype(str).str.strip(), errors="coerce").to_numpy(
                        dtype=np.float64, na_value=np.nan
                    )
                _store(values, columns[i], bad[i], k)
            k += m
    except (ValueError, pd.errors.ParserError) as e:
        msg = f"cannot parse CSV: {e}"
        raise ProfileError(msg, path=path) from e
    if k != n:
        msg = f"cannot parse CSV: read {k} records, expected {n}"
        raise ProfileError(msg, path=path)


def _store(values: FloatArray, column: FloatArray, bad: list[npt.NDArray[np.int64]], k: int) -> None:
    """Put one chunk of a column at record ``k``: NaN and the record index where not finite."""
    finite = np.isfinite(values)
    if finite.all():
        column[k : k + values.size] = values
        return
    column[k : k + values.size] = np.where(finite, values, np.nan)
    bad.append(np.flatnonzero(~finite).astype(np.int64) + k)


def _indices(parts: list[npt.NDArray[np.int64]]) -> npt.NDArray[np.int64]:
    return np.concatenate(parts) if parts else np.empty(0, dtype=np.int64)


#: Records per batch when reading a Parquet file.
_PARQUET_BATCH_ROWS = 1 << 20


def read_parquet(path: Path) -> Table:
    """Read a Parquet file batch by batch into float64 columns allocated once."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        # no pre-buffering, the pool's freed pages returned after every batch: the peak is
        # the columns plus one row group's decoding, not the file's size again
        source = pq.ParquetFile(path, pre_buffer=False)
        try:
            schema = source.schema_arrow
            n = source.metadata.num_rows
            group_rows = [source.metadata.row_group(g).num_rows for g in range(source.num_row_groups)]
            names = tuple(schema.names)
            types = [schema.field(i).type for i in range(len(names))]
            columns = [np.empty(n, dtype=np.float64) for _ in names]
            bad: list[list[npt.NDArray[np.int64]]] = [[] for _ in names]
            k = 0
            for batch in source.iter_batches(batch_size=_PARQUET_BATCH_ROWS, use_threads=False):
                m = batch.num_rows
                for i, typ in enumerate(types):
                    col = batch.column(i)
                    if pa.types.is_float64(typ):
                        values = _float64_values(col)
                    elif pa.types.is_integer(typ) or pa.types.is_floating(typ) or pa.types.is_boolean(typ):
                        import pyarrow.compute as pc  # only to cast (0.1 s to import)

                        values = _float64_values(pc.cast(col, pa.float64()))
                    elif pa.types.is_string(typ) or pa.types.is_large_string(typ):
                        values = np.array([_to_float(t) for t in col.to_pylist()], dtype=np.float64)
                    else:
                        values = np.full(m, np.nan)
                    _store(values, columns[i], bad[i], k)
                    del col, values
                del batch
                pa.default_memory_pool().release_unused()
                k += m
        finally:
            source.close()
    except (OSError, pa.ArrowException) as e:
        msg = f"cannot read Parquet file: {e}"
        raise ProfileError(msg, path=path) from e
    if k != n:
        msg = f"cannot read Parquet file: read {k} records, the metadata says {n}"
        raise ProfileError(msg, path=path)

    def describe(record: int, col: int) -> str:
        group, first = 0, 0  # the row group holding the record, read again for the message
        while first + group_rows[group] <= record:
            first += group_rows[group]
            group += 1
        with pq.ParquetFile(path) as again:
            value = again.read_row_group(group, columns=None).column(col)[record - first].as_py()
        if value is None:
            return "missing value (null)"
        if isinstance(value, str):
            return _classify_text(value)
        if isinstance(value, float):
            return f"NaN value {value!r}" if math.isnan(value) else f"infinite value {value!r}"
        return f"non-numeric value {value!r} (type {types[col]})"

    return Table(path, names, tuple(columns), tuple(_indices(b) for b in bad), describe, lambda r: r + 1, None)


def _float64_values(array: Any) -> FloatArray:
    """A float64 Arrow array's values, NaN where null, read from its buffers.

    Not ``Array.to_numpy`` or ``pc.fill_null``: both import pandas (0.4 s or more), which a
    profile's load does not otherwise need."""
    n = len(array)
    if n == 0:
        return np.empty(0, dtype=np.float64)
    validity, data = array.buffers()
    values = np.frombuffer(data, dtype=np.float64, count=n, offset=array.offset * 8)
    if array.null_count:
        bits = np.unpackbits(np.frombuffer(validity, dtype=np.uint8), bitorder="little")
        valid = bits[array.offset : array.offset + n].astype(bool)
        values = np.where(valid, values, np.nan)
    return values


def _to_float(text: str | None) -> float:
    if text is None:
        return math.nan
    try:
        return float(text)
    except ValueError:
        return math.nan
