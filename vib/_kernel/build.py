"""Compile the native stepping kernel (``vib_kernel.c``) into a shared library.

Used twice, with the same compiler choice and flags:

* at install time by the build backend (``hatch_build.py`` loads this file by path: it
  imports nothing from vib and nothing outside the standard library), which puts the library
  into the wheel, or next to this file for ``pip install -e .``;
* at run time by :mod:`vib.kernel` only as a fallback, for a source checkout that has no
  library of the current source (vib imported from a clone without installing it, or after
  editing the C source), into a cache folder.

The compiler is ``$CC`` if set, else the one Python was built with
(``sysconfig.get_config_var("CC")``), else ``cc``, ``gcc`` or ``clang`` on ``PATH``; MSVC's
``cl`` on Windows. The flags are the portable ones (``-std=c99 -O2 -fPIC -shared``), plus
``-ffp-contract=off`` and ``-fvisibility=hidden`` when the compiler accepts them (probed):
nothing GCC-only and no ``-Werror`` at the user's site (tests/test_kernel.py compiles the
source with ``-Wall -Wextra -Wpedantic -Werror`` on our side). The library embeds the
SHA-256 of its sources (:func:`source_digest`), so a stale library is recognised.
"""

from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Sequence
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "vib_kernel.c"
HEADERS = (HERE / "vk_fmi.h",)

#: Flags every C99 compiler driver (gcc, clang, icx, the system ``cc``) accepts.
BASE_FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared")
#: Kept when the compiler accepts them: no fused multiply-add (numpy rounds ``a*x + b``
#: twice; GCC in ISO C mode does not contract anyway, clang does unless told), and only the
#: ``VK_EXPORT`` symbols visible.
OPTIONAL_FLAGS = ("-ffp-contract=off", "-fvisibility=hidden")
#: Our own builds (tests): every warning is an error.
WARNING_FLAGS = ("-Wall", "-Wextra", "-Wpedantic", "-Werror")
MSVC_FLAGS = ("/nologo", "/O2", "/fp:precise", "/LD")

NO_COMPILER = (
    "no C compiler found (looked for $CC, the compiler Python was built with, cc, gcc, clang); "
    "install one, e.g. 'apt-get install gcc'"
)


class KernelBuildError(Exception):
    """No compiler, or the compiler failed (the message says which, with its output)."""


def library_name() -> str:
    """File name of the kernel library on this platform."""
    if sys.platform == "win32":
        return "vib_kernel.dll"
    if sys.platform == "darwin":
        return "libvib_kernel.dylib"
    return "libvib_kernel.so"


def source_digest() -> str:
    """SHA-256 (hex) of the kernel's C source and header: what the library was built from."""
    digest = hashlib.sha256()
    for path in (SOURCE, *HEADERS):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def find_compiler() -> list[str]:
    """The C compiler command (a list of words), or :class:`KernelBuildError`."""
    candidates: list[list[str]] = []
    env = os.environ.get("CC", "").strip()
    if env:
        candidates.append(shlex.split(env))
    built_with = sysconfig.get_config_var("CC")
    if isinstance(built_with, str) and built_with.strip():
        candidates.append(shlex.split(built_with))
    if sys.platform == "win32":
        candidates.append(["cl"])
    candidates += [["cc"], ["gcc"], ["clang"]]
    for words in candidates:
        if words and shutil.which(words[0]) is not None:
            return words
    raise KernelBuildError(NO_COMPILER)


def _is_msvc(compiler: Sequence[str]) -> bool:
    return Path(compiler[0]).stem.lower() == "cl"


def _accepts(compiler: Sequence[str], flag: str, work: Path) -> bool:
    probe = work / "probe.c"
    probe.write_text("int vk_probe(void) { return 0; }\n", encoding="ascii")
    result = subprocess.run([*compiler, flag, "-c", str(probe), "-o", str(work / "probe.o")],
                            capture_output=True, text=True, check=False)
    return result.returncode == 0


def compile_command(compiler: Sequence[str], out: Path, work: Path, *,
                    warnings_as_errors: bool = False) -> list[str]:
    """The command line that compiles :data:`SOURCE` into ``out`` (flags probed in ``work``)."""
    define = f"VK_SOURCE_DIGEST=\"{source_digest()}\""
    if _is_msvc(compiler):
        return [*compiler, *MSVC_FLAGS, f"/D{define}", f"/I{HERE}", str(SOURCE), f"/Fe{out}"]
    flags = [*BASE_FLAGS, *(f for f in OPTIONAL_FLAGS if _accepts(compiler, f, work))]
    if warnings_as_errors:
        flags += WARNING_FLAGS
    return [*compiler, *flags, f"-D{define}", f"-I{HERE}", str(SOURCE), "-o", str(out), "-lm"]


def compile_library(out: Path, *, warnings_as_errors: bool = False) -> list[str]:
    """Compile the kernel into ``out`` (written whole: compiled beside it, then renamed).

    Returns the command that was run. Raises :class:`KernelBuildError` with the compiler's
    output when it fails, or when there is no compiler.
    """
    compiler = find_compiler()
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="vib-kernel-") as tmp:
        work = Path(tmp)
        target = work / out.name
        command = compile_command(compiler, target, work, warnings_as_errors=warnings_as_errors)
        try:
            result = subprocess.run(command, capture_output=True, text=True, check=False, cwd=work)
        except OSError as e:
            msg = f"cannot run the C compiler {compiler[0]!r}: {e}"
            raise KernelBuildError(msg) from e
        if result.returncode != 0 or not target.is_file():
            detail = (result.stderr or result.stdout).strip()
            msg = (f"compiling {SOURCE.name} failed (exit code {result.returncode}):\n"
                   f"{shlex.join(command)}\n{detail}")
            raise KernelBuildError(msg)
        partial = out.with_name(f".{out.name}.{os.getpid()}.tmp")
        shutil.copyfile(target, partial)
        partial.chmod(0o755)
        partial.replace(out)
    return command
