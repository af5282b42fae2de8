"""Files written atomically, with the permissions a plain ``open()`` would give.

The one place vib writes result and build files (run folders, studies, reports, built FMUs,
the native kernel, SSP archives): into a temporary file in the destination folder, renamed
into place (atomic on POSIX), so a reader never sees half a file and an interrupted write
leaves the old file or nothing. ``mkstemp`` creates ``0o600`` files; the result gets
``0o666`` minus the umask (``0o777`` minus the umask for executables), as ``open()`` would.

Also the checks of an output folder before any work is done (:func:`check_writable_folder`,
:func:`check_run_folder`): ``vib run``'s parent makes them without importing numpy or
pydantic (:mod:`vib.record` re-exports them).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from vib.errors import VibError

__all__ = ["atomic_write", "atomic_write_bytes", "current_umask", "file_mode"]

_UMASK_LOCK = threading.Lock()


def current_umask() -> int:
    """The process umask, read without changing it (``/proc``), else by setting it back."""
    with contextlib.suppress(OSError, ValueError, IndexError), Path("/proc/self/status").open(encoding="ascii") as f:
        for line in f:
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    with _UMASK_LOCK:  # os.umask can only be read by setting it: keep other threads out
        mask = os.umask(0o077)
        os.umask(mask)
    return mask


def file_mode(*, executable: bool = False) -> int:
    """The permissions a new file gets from ``open()``: ``0o666`` (``0o777``) without the umask."""
    return (0o777 if executable else 0o666) & ~current_umask()


def atomic_write(path: Path, write: Callable[[BinaryIO], object], *, executable: bool = False) -> None:
    """Call ``write(stream)`` on a temporary file next to ``path``, then rename it into place.

    The parent folder is created if needed; on any failure the temporary file is removed and
    ``path`` is untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            os.fchmod(f.fileno(), file_mode(executable=executable))
            write(f)
        Path(tmp).replace(path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: Path, data: bytes | memoryview, *, executable: bool = False) -> None:
    """Write ``data`` (bytes, or a view of a buffer such as pyarrow's) to ``path`` atomically
    (see :func:`atomic_write`)."""
    atomic_write(path, lambda f: f.write(data), executable=executable)


def check_writable_folder(folder: Path, what: str = "output folder") -> None:
    """Refuse an output folder that cannot be created or written, before any work is done.

    Walks up to the first existing ancestor: it must be a folder (not a file), and a
    temporary file must be creatable in it (in ``folder`` itself when it exists). Creating
    a file is the only test that also holds for root (who passes permission checks) and
    for read-only file systems; nothing is left behind.

    Raises
    ------
    VibError
        ``<folder>: cannot write the <what>: <reason>``.
    """
    folder = Path(folder)

    reason = None
    probe = folder
    while not probe.exists():
        if probe.is_symlink():  # a dangling symlink
            reason = f"{probe} is a symbolic link to nothing"
            break
        parent = probe.parent
        if parent == probe:
            break
        probe = parent
    if reason is None and probe.exists() and not probe.is_dir():
        reason = f"{probe} is a file, not a folder" if probe != folder else "it is a file, not a folder"
    if reason is None:
        try:
            fd, tmp = tempfile.mkstemp(prefix=".vib-write-test.", dir=probe)
        except OSError as e:
            reason = f"{probe}: {e.strerror or e}"
    if reason is not None:
        msg = f"{folder}: cannot write the {what}: {reason}"
        raise VibError(msg)
    os.close(fd)
    Path(tmp).unlink(missing_ok=True)


def check_run_folder(out_dir: Path, *, force: bool) -> None:
    """Refuse a folder that already holds a run (unless ``force``) or is not a folder.

    Raises
    ------
    VibError
        Naming the folder and the file found.
    """
    existing = [p for p in (out_dir / "timeseries.parquet", out_dir / "summary.json") if p.exists()]
    if existing and not force:
        msg = f"{out_dir}: already holds a run ({existing[0].name}); use --force to overwrite it"
        raise VibError(msg)
    if out_dir.exists() and not out_dir.is_dir():
        msg = f"{out_dir}: exists and is not a folder"
        raise VibError(msg)
