"""Open FMU archives safely: checks before anything is written, limits while extracting.

FMUs come from suppliers and tools vib does not control, so an archive is treated as hostile
until it has passed these checks (each failure is a specific :class:`~vib.errors.FMULoadError`
naming the archive, and every problem of a kind is listed at once):

* it is a readable zip file;
* no entry has an absolute path (``/x``, ``C:x``), a ``..`` component, a backslash, a
  control character, a duplicate name, or is a symbolic link;
* at most ``max_files`` entries and at most ``max_total_bytes`` declared uncompressed bytes
  (zip bombs); while extracting, the bytes actually written are counted against the same
  limits, so a lying header cannot get past them;
* ``modelDescription.xml`` is present and well-formed, its root is ``fmiModelDescription``,
  its ``fmiVersion`` is 2.0 or 3.x, and its ``modelIdentifier`` is a plain C identifier
  (it becomes a file name);
* a binary for this platform is present (the message lists the platforms the FMU has).

Only then are the entries written, each with ``O_EXCL | O_NOFOLLOW`` below the destination
folder. On any failure, whatever was written is removed again.

This module sits beside stage 2 (:mod:`vib.fmu`); like it, it reads fmpy's platform names
so that the binary it checks for is the one fmpy will load.
"""

from __future__ import annotations

import logging
import os
import re
import shutil
import stat
import tempfile
import zipfile
import zlib
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO
from xml.etree import ElementTree

from vib.errors import FMULoadError

__all__ = [
    "ArchiveInfo",
    "MiB",
    "extracted",
    "inspect_archive",
    "platform_name",
    "safe_extract",
]

_log = logging.getLogger(__name__)

MiB = 1 << 20
"""One mebibyte [bytes]."""

DEFAULT_MAX_TOTAL_BYTES = 512 * MiB
DEFAULT_MAX_FILES = 10_000

_CHUNK = 1 << 20
_MAX_LISTED = 5
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_DRIVE = re.compile(r"[A-Za-z]:")


@dataclass(frozen=True, slots=True)
class ArchiveInfo:
    """What the checks found out about an FMU archive.

    Attributes
    ----------
    fmi_version
        ``fmiVersion`` of the model description (``"2.0"``, ``"3.0"``, ...).
    model_identifier
        The co-simulation ``modelIdentifier`` (the model-exchange one if there is no
        ``<CoSimulation>``).
    co_simulation
        Whether the model description has a ``<CoSimulation>`` element.
    platforms
        Platform folders under ``binaries/`` that hold at least one file, sorted.
    binary
        Archive name of this platform's binary, or ``None`` when it is missing.
    has_sources
        Whether the archive has a ``sources/`` folder.
    files, total_bytes
        Number of entries and declared uncompressed size [bytes].
    """

    path: Path
    fmi_version: str
    model_identifier: str
    co_simulation: bool
    platforms: tuple[str, ...]
    binary: str | None
    has_sources: bool
    files: int
    total_bytes: int

    @property
    def major(self) -> int:
        """FMI major version (2 or 3)."""
        return int(self.fmi_version.split(".")[0])


def platform_name(fmi_major: int) -> str:
    """Name of this platform's binaries folder for an FMI major version.

    Parameters
    ----------
    fmi_major
        2 (``linux64``, ``win64``, ``darwin64``) or 3 (``x86_64-linux``, ...).
    """
    import fmpy

    return str(fmpy.platform if fmi_major == 2 else fmpy.platform_tuple)


def _library_suffix() -> str:
    import fmpy

    return str(fmpy.sharedLibraryExtension)


def _listing(items: list[str]) -> str:
    shown = items[:_MAX_LISTED]
    more = f" and {len(items) - _MAX_LISTED} more" if len(items) > _MAX_LISTED else ""
    return "; ".join(shown) + more


def _unsafe_reason(info: zipfile.ZipInfo) -> str | None:
    """Why an entry may not be extracted, or None."""
    name = info.filename
    if any(ord(c) < 32 or c == "\x7f" for c in name):
        return "control character in its name"
    if "\\" in name:
        return "backslash in its path (FMI archives use '/')"
    if name.startswith("/") or _DRIVE.match(name):
        return "absolute path"
    if ".." in name.split("/"):
        return "'..' path component"
    mode = info.external_attr >> 16
    if info.create_system == 3 and stat.S_ISLNK(mode):
        return "symbolic link"
    return None


def _check_entries(path: Path, infos: list[zipfile.ZipInfo], max_total_bytes: int, max_files: int) -> int:
    if len(infos) > max_files:
        msg = (
            f"unsafe archive: {len(infos)} entries exceed the limit of {max_files} files "
            "(possible zip bomb)"
        )
        raise FMULoadError(path, msg)
    unsafe = []
    seen: set[str] = set()
    duplicates = []
    for info in infos:
        reason = _unsafe_reason(info)
        if reason is not None:
            unsafe.append(f"{info.filename!r} ({reason})")
        key = info.filename.rstrip("/")
        if key in seen:
            duplicates.append(repr(info.filename))
        seen.add(key)
    if unsafe:
        count = f"{len(unsafe)} unsafe entries: " if len(unsafe) > 1 else "unsafe entry "
        raise FMULoadError(path, f"unsafe archive: {count}{_listing(unsafe)}")
    if duplicates:
        raise FMULoadError(path, f"unsafe archive: duplicate entries: {_listing(duplicates)}")
    total = sum(i.file_size for i in infos)
    if total > max_total_bytes:
        msg = (
            f"unsafe archive: {total} bytes uncompressed exceed the limit of "
            f"{max_total_bytes} bytes ({max_total_bytes / MiB:g} MiB) (possible zip bomb)"
        )
        raise FMULoadError(path, msg)
    return total


def _read_entry(path: Path, zf: zipfile.ZipFile, info: zipfile.ZipInfo) -> bytes:
    """Read one entry fully, never more than its declared size."""
    chunks: list[bytes] = []
    try:
        with zf.open(info) as src:
            _copy_limited(path, info.filename, src, chunks.append, info.file_size, info.file_size)
    except (zipfile.BadZipFile, zlib.error, EOFError, RuntimeError, NotImplementedError) as e:
        raise FMULoadError(path, f"corrupt archive entry {info.filename!r}: {e}") from e
    return b"".join(chunks)


def _parse_model_description(path: Path, data: bytes) -> ElementTree.Element:
    try:
        root = ElementTree.fromstring(data)
    except ElementTree.ParseError as e:
        line, column = e.position  # expat: 1-based line, 0-based column
        what = re.sub(r": line \d+, column \d+$", "", str(e))
        msg = f"malformed modelDescription.xml: line {line}, column {column + 1}: {what}"
        raise FMULoadError(path, msg) from e
    if root.tag != "fmiModelDescription":
        msg = (
            f"malformed modelDescription.xml: the root element is <{root.tag}>, "
            "expected <fmiModelDescription>"
        )
        raise FMULoadError(path, msg)
    return root


def inspect_archive(
    fmu: str | Path,
    *,
    max_total_bytes: int = DEFAULT_MAX_TOTAL_BYTES,
    max_files: int = DEFAULT_MAX_FILES,
    require_binary: bool = True,
) -> ArchiveInfo:
    """Check an FMU archive without extracting it.

    Parameters
    ----------
    fmu
        The ``.fmu`` file.
    max_total_bytes
        Limit on the declared uncompressed size of all entries [bytes].
    max_files
        Limit on the number of entries.
    require_binary
        Raise when there is no binary for this platform (else ``binary`` is ``None``).

    Returns
    -------
    ArchiveInfo

    Raises
    ------
    FMULoadError
        ``<file>: <what>``: file not found; not a zip archive; unsafe archive (entries
        listed with the reason); no or malformed ``modelDescription.xml``; unsupported FMI
        version; invalid model identifier; no binary for this platform.
    """
    path = Path(fmu)
    try:
        st = path.stat()
    except OSError:
        st = None
    key = (str(path), st and (st.st_mtime_ns, st.st_size, st.st_ino), max_total_bytes, max_files, require_binary)
    if st is not None and key in _INSPECTED:
        return _INSPECTED[key]  # the same file, unchanged since it passed
    info = _inspect(path, max_total_bytes, max_files, require_binary)
    if st is not None:
        if len(_INSPECTED) >= 1024:
            _INSPECTED.clear()
        _INSPECTED[key] = info
    return info


#: Archives that passed :func:`inspect_archive`, by (path, mtime, size, inode, limits): a
#: study checks the same few FMUs for every component of every architecture it plans.
_INSPECTED: dict[tuple[object, ...], ArchiveInfo] = {}


def _inspect(path: Path, max_total_bytes: int, max_files: int, require_binary: bool) -> ArchiveInfo:
    if not path.is_file():
        raise FMULoadError(path, "file not found" if not path.exists() else "not a file")
    if not zipfile.is_zipfile(path):
        raise FMULoadError(path, "not an FMU: the file is not a zip archive")
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError, ValueError) as e:
        raise FMULoadError(path, f"not an FMU: cannot read the zip archive ({e})") from e
    with zf:
        infos = zf.infolist()
        total = _check_entries(path, infos, max_total_bytes, max_files)
        by_name = {i.filename: i for i in infos}
        md_info = by_name.get("modelDescription.xml")
        if md_info is None:
            raise FMULoadError(path, "not an FMU: the archive has no modelDescription.xml")
        root = _parse_model_description(path, _read_entry(path, zf, md_info))
    version = root.get("fmiVersion")
    if version is None:
        raise FMULoadError(path, "malformed modelDescription.xml: no fmiVersion attribute")
    if version != "2.0" and not version.startswith("3."):
        msg = f"unsupported FMI version {version!r}: vib supports FMI 2.0 and 3.0 co-simulation"
        raise FMULoadError(path, msg)
    cs = root.find("CoSimulation")
    me = root.find("ModelExchange")
    element = cs if cs is not None else me
    if element is None:
        msg = "modelDescription.xml declares neither <CoSimulation> nor <ModelExchange>"
        raise FMULoadError(path, msg)
    identifier = element.get("modelIdentifier") or ""
    if not _IDENTIFIER.match(identifier):
        msg = (
            f"modelDescription.xml: invalid modelIdentifier {identifier!r} "
            "(expected a C identifier: letters, digits and '_')"
        )
        raise FMULoadError(path, msg)
    platforms = sorted(
        {
            i.filename.split("/")[1]
            for i in infos
            if i.filename.startswith("binaries/") and not i.is_dir() and i.filename.count("/") >= 2
        }
    )
    major = 2 if version == "2.0" else 3
    here = platform_name(major)
    expected = f"binaries/{here}/{identifier}{_library_suffix()}"
    binary = expected if expected in by_name and not by_name[expected].is_dir() else None
    has_sources = any(i.filename.startswith("sources/") for i in infos)
    if binary is None and require_binary:
        if platforms:
            has = f"it has binaries for: {', '.join(platforms)}"
        elif has_sources:
            has = "it has no binaries, only sources/ (vib does not compile source FMUs)"
        else:
            has = "it has no binaries at all"
        raise FMULoadError(path, f"no binary for this platform ({here}): expected {expected}; {has}")
    return ArchiveInfo(
        path=path,
        fmi_version=version,
        model_identifier=identifier,
        co_simulation=cs is not None,
        platforms=tuple(platforms),
        binary=binary,
        has_sources=has_sources,
        files=len(infos),
        total_bytes=total,
    )


def _copy_limited(
    path: Path,
    name: str,
    src: IO[bytes],
    write: Callable[[bytes], object],
    entry_limit: int,
    total_left: int,
) -> int:
    """Stream ``src`` to ``write`` in chunks; refuse more than either limit [bytes].

    Returns the number of bytes copied.
    """
    copied = 0
    while True:
        chunk = src.read(_CHUNK)
        if not chunk:
            return copied
        copied += len(chunk)
        if copied > entry_limit:
            msg = (
                f"unsafe archive: entry {name!r} expands beyond its declared size of "
                f"{entry_limit} bytes"
            )
            raise FMULoadError(path, msg)
        if copied > total_left:
            msg = (
                f"unsafe archive: extracting {name!r} exceeds the limit on the uncompressed "
                "size (possible zip bomb)"
            )
            raise FMULoadError(path, msg)
        write(chunk)


def _inside(root: Path, target: Path) -> bool:
    real_root = os.path.realpath(root)
    real = os.path.realpath(target)
    return real == real_root or real.startswith(real_root + os.sep)


def _clean(dest: Path, created: bool) -> None:
    if created:
        shutil.rmtree(dest, ignore_errors=True)
        return
    for child in dest.iterdir():
        if child.is_dir() and not child.is_symlink():
            shutil.rmtree(child, ignore_errors=True)
        else:
            child.unlink(missing_ok=True)


def safe_extract(
    fmu: str | Path,
    dest: str | Path,
    *,
    max_total_bytes: int = DEFAULT_MAX_TOTAL_BYTES,
    max_files: int = DEFAULT_MAX_FILES,
    require_binary: bool = True,
    skip: Callable[[str], bool] | None = None,
) -> Path:
    """Check an FMU archive (see the module docstring) and extract it into ``dest``.

    Parameters
    ----------
    fmu
        The ``.fmu`` file.
    dest
        Destination folder: created if missing, else it must be empty (e.g. a fresh
        :func:`tempfile.mkdtemp`).
    max_total_bytes
        Limit on the uncompressed size [bytes], checked on the declared sizes and again on
        the bytes written.
    max_files
        Limit on the number of entries.
    require_binary
        Refuse an archive without a binary for this platform.
    skip
        Entries (by archive name) for which it returns True are not extracted; they are
        checked all the same.

    Returns
    -------
    pathlib.Path
        ``dest``, holding the extracted FMU.

    Raises
    ------
    FMULoadError
        Any check of :func:`inspect_archive`; a destination that is not an empty folder; a
        corrupt entry (bad CRC, truncated data) or an entry that expands beyond its declared
        size. Whatever was written into ``dest`` is removed (``dest`` itself too when this
        call created it).
    """
    path = Path(fmu)
    out = Path(dest)
    inspect_archive(
        path, max_total_bytes=max_total_bytes, max_files=max_files, require_binary=require_binary
    )
    created = not out.exists()
    if created:
        out.mkdir(parents=True)
    elif not out.is_dir() or any(out.iterdir()):
        raise FMULoadError(path, f"cannot extract into {out}: not an empty folder")
    try:
        _extract_all(path, out, max_total_bytes, skip)
    except BaseException:
        _clean(out, created)
        raise
    return out


def _extract_all(path: Path, out: Path, max_total_bytes: int, skip: Callable[[str], bool] | None = None) -> None:
    left = max_total_bytes
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    flags |= getattr(os, "O_BINARY", 0)
    with zipfile.ZipFile(path) as zf:
        for info in zf.infolist():
            if skip is not None and skip(info.filename):
                continue
            target = out.joinpath(*[p for p in info.filename.split("/") if p])
            if target == out:
                continue
            try:
                if info.is_dir():
                    target.mkdir(parents=True, exist_ok=True)
                    continue
                target.parent.mkdir(parents=True, exist_ok=True)
                if not _inside(out, target.parent):
                    msg = f"unsafe archive: entry {info.filename!r} resolves outside {out}"
                    raise FMULoadError(path, msg)  # noqa: TRY301 - re-raised as is below
                mode = 0o755 if (info.external_attr >> 16) & 0o111 else 0o644
                fd = os.open(target, flags, mode)
                with os.fdopen(fd, "wb") as dst, zf.open(info) as src:
                    left -= _copy_limited(path, info.filename, src, dst.write, info.file_size, left)
            except FMULoadError:
                raise
            except (zipfile.BadZipFile, zlib.error, EOFError) as e:
                raise FMULoadError(path, f"corrupt archive entry {info.filename!r}: {e}") from e
            except (RuntimeError, NotImplementedError) as e:  # encrypted, unknown compression
                raise FMULoadError(path, f"cannot extract entry {info.filename!r}: {e}") from e
            except OSError as e:
                raise FMULoadError(path, f"cannot extract entry {info.filename!r}: {e}") from e


@contextmanager
def extracted(
    fmu: str | Path,
    *,
    max_total_bytes: int = DEFAULT_MAX_TOTAL_BYTES,
    max_files: int = DEFAULT_MAX_FILES,
    require_binary: bool = True,
) -> Iterator[Path]:
    """Extract an FMU into a private temporary folder that is removed on exit.

    Yields
    ------
    pathlib.Path
        The folder holding the extracted FMU (removed afterwards, also on failure).
    """
    tmp = Path(tempfile.mkdtemp(prefix="vib-fmu-"))
    try:
        yield safe_extract(
            fmu,
            tmp,
            max_total_bytes=max_total_bytes,
            max_files=max_files,
            require_binary=require_binary,
        )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
