"""Build the reference component FMUs from C sources (``fmus/<Name>/`` -> ``<Name>.fmu``).

Stage: tooling beside stage 2 (the FMU layer). Input: a component source folder with
``config.h``, ``model.c``, ``FMI2.xml``, ``FMI3.xml`` and the shared framework in
``fmus/common/``. Output: a deterministic FMI 2.0 or 3.0 Co-Simulation FMU (zip) whose
binary is compiled with the FMI headers shipped inside the installed fmpy.

The same sources always give the same FMU bytes (fixed zip timestamps, sorted entries,
relative compile paths), and each FMU records a content hash of its sources and compiler
flags so :func:`reference_fmu` rebuilds only what is stale. FMUs are written to a temporary
file in the destination folder and moved into place atomically (``os.replace``), so parallel
workers never see a half-written FMU.
"""

from __future__ import annotations

import difflib
import functools
import hashlib
import json
import logging
import os
import re
import shlex
import shutil
import subprocess
import tempfile
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import BinaryIO

import fmpy

import vib
from vib.errors import FMUBuildError
from vib.fileio import atomic_write

__all__ = [
    "build_fmu",
    "build_fmus",
    "default_build_dir",
    "reference_fmu",
    "reference_names",
    "source_root",
]

_log = logging.getLogger(__name__)

FMI_VERSIONS: tuple[int, ...] = (2, 3)
"""FMI major versions a reference FMU can be built for."""

_COMMON = "common"
_BUILD_INFO = "documentation/vib_build.json"
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)
_STDERR_LINES = 40
_NO_COMPILER = (
    "no C compiler found (looked for $CC, cc, gcc, clang); install one, e.g. 'apt-get install gcc'"
)
_WARN_FLAGS = (
    "-std=c99",
    "-O2",
    "-fPIC",
    "-shared",
    "-fvisibility=hidden",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Werror",
    "-static-libgcc",
)


def source_root() -> Path:
    """Return the folder holding the reference FMU sources (``fmus/``).

    Returns
    -------
    pathlib.Path
        ``$VIB_FMU_SOURCES`` if set; else ``<repo>/fmus`` for an editable install;
        else the copy packaged inside vib (``vib/_fmus``).
    """
    override = os.environ.get("VIB_FMU_SOURCES")
    if override:
        return Path(override).expanduser().resolve()
    package_dir = Path(vib.__file__).resolve().parent
    repo_sources = package_dir.parent / "fmus"
    if (repo_sources / _COMMON).is_dir():
        return repo_sources
    return package_dir / "_fmus"


def reference_names() -> tuple[str, ...]:
    """Return the sorted names of the reference components (folders with a ``config.h``).

    Returns
    -------
    tuple of str
        Component folder names, which are also their model identifiers; ``common`` excluded.
    """
    root = source_root()
    if not root.is_dir():
        return ()
    return tuple(
        sorted(
            p.name
            for p in root.iterdir()
            if p.is_dir() and p.name != _COMMON and (p / "config.h").is_file()
        )
    )


def default_build_dir() -> Path:
    """Return the folder reference FMUs are built into.

    Returns
    -------
    pathlib.Path
        ``$VIB_BUILD_DIR`` if set; else ``<repo>/build/fmus`` when the sources live in a
        repository (the parent of :func:`source_root` holds ``pyproject.toml`` or ``.git``);
        else ``~/.cache/vib/fmus``.
    """
    override = os.environ.get("VIB_BUILD_DIR")
    if override:
        return Path(override).expanduser().resolve()
    repo = source_root().parent
    if (repo / "pyproject.toml").is_file() or (repo / ".git").exists():
        return repo / "build" / "fmus"
    return Path.home() / ".cache" / "vib" / "fmus"


def fmpy_headers() -> Path:
    return Path(fmpy.__file__).resolve().parent / "c-code"


def _platform(fmi_version: int) -> str:
    return str(fmpy.platform if fmi_version == 2 else fmpy.platform_tuple)


def find_compiler(name: str) -> list[str]:
    """Return the compiler command: ``$CC`` if it resolves, else cc, gcc or clang."""
    cc = os.environ.get("CC", "").strip()
    if cc:
        words = shlex.split(cc)
        if words and shutil.which(words[0]) is not None:
            return words
        _log.warning("CC=%r was not found on PATH; trying cc, gcc, clang", cc)
    for candidate in ("cc", "gcc", "clang"):
        found = shutil.which(candidate)
        if found is not None:
            return [candidate]
    raise FMUBuildError(name, _NO_COMPILER)


def _common_dir(src: Path) -> Path:
    sibling = src.parent / _COMMON
    if (sibling / "component.h").is_file():
        return sibling
    return source_root() / _COMMON


def _source_files(src: Path, common: Path) -> list[tuple[str, Path]]:
    """List the (flat archive name, path) of every C source and header, sorted."""
    files: dict[str, Path] = {}
    for folder in (common, src):
        for path in sorted(folder.iterdir()):
            if path.is_file() and path.suffix in {".c", ".h"}:
                if path.name in files:
                    raise FMUBuildError(
                        src.name,
                        f"source file name {path.name} appears both in {common} and in {src}; "
                        "rename the component's copy",
                    )
                files[path.name] = path
    return sorted(files.items())


def _check_sources(src: Path, fmi_version: int) -> None:
    name = src.name
    if fmi_version not in FMI_VERSIONS:
        raise FMUBuildError(name, f"unsupported FMI version {fmi_version!r}: expected 2 or 3")
    if not src.is_dir():
        raise FMUBuildError(name, f"source folder {src} does not exist")
    for required in ("config.h", "model.c", f"FMI{fmi_version}.xml"):
        if not (src / required).is_file():
            raise FMUBuildError(name, f"missing {required} in {src}")
    xml = (src / f"FMI{fmi_version}.xml").read_text(encoding="utf-8")
    match = re.search(r'modelIdentifier\s*=\s*"([^"]*)"', xml)
    if match is None or match.group(1) != name:
        got = "none" if match is None else f"'{match.group(1)}'"
        raise FMUBuildError(
            name,
            f"{src / f'FMI{fmi_version}.xml'}: modelIdentifier must equal the folder name "
            f"'{name}' (got {got})",
        )


@functools.lru_cache(maxsize=8)
def _lto_flags(compiler: tuple[str, ...]) -> tuple[str, ...]:
    """``("-flto",)`` when ``compiler`` is GCC (its link-time optimizer ships with it), else ().

    The framework's FMI entry points (``fmus/common``) and the component's get/set/calculate
    functions (``model.c``) are separate translation units; LTO inlines them into each other
    (the FMUs' share of a mission drops by about a quarter). It changes no arithmetic: no
    fast-math, ISO C (no contraction into fused multiply-adds). GCC is recognised by the name
    the command resolves to (``cc`` -> ``x86_64-linux-gnu-gcc-12``), without running it: this
    is part of every FMU's source hash, computed at each start. Clang needs a linker plugin
    that is not always installed, and an unrecognised compiler may lack LTO: both go without.
    """
    found = shutil.which(compiler[0]) if compiler else None
    if found is None:
        return ()
    name = Path(os.path.realpath(found)).name.lower()
    return ("-flto",) if "gcc" in name and "clang" not in name else ()


def _compile_command(compiler: Sequence[str], fmi_version: int) -> list[str]:
    """Return the compiler command line, relative to the temporary build folder."""
    return [
        *compiler,
        *_WARN_FLAGS,
        *_lto_flags(tuple(compiler)),
        f"-DFMI_VERSION={fmi_version}",
        f"-I{fmpy_headers()}",
        "-Isrc",
    ]


def _source_hash(src: Path, fmi_version: int, compiler: Sequence[str]) -> str:
    """Hash of everything that determines the FMU: sources, XML, README, flags, headers."""
    common = _common_dir(src)
    digest = hashlib.sha256()

    def add(label: str, data: bytes) -> None:
        digest.update(label.encode() + b"\0" + len(data).to_bytes(8, "little") + data)

    add("fmi_version", str(fmi_version).encode())
    add("command", json.dumps(_compile_command(compiler, fmi_version)).encode())
    add("fmpy", str(fmpy.__version__).encode())
    for arcname, path in _source_files(src, common):
        add(f"src/{arcname}", path.read_bytes())
    for extra in (f"FMI{fmi_version}.xml", "README.md"):
        path = src / extra
        add(extra, path.read_bytes() if path.is_file() else b"")
    headers = fmpy_headers()
    prefix = f"fmi{fmi_version}"
    for header in sorted(headers.glob(f"{prefix}*.h")):
        add(f"headers/{header.name}", header.read_bytes())
    return digest.hexdigest()


def _trim(text: str) -> str:
    lines = text.strip().splitlines()
    if len(lines) > _STDERR_LINES:
        lines = [*lines[:_STDERR_LINES], f"... ({len(lines) - _STDERR_LINES} more lines)"]
    return "\n".join(lines)


def _fmi2_model_description(xml: str, source_names: Sequence[str]) -> str:
    """Add the FMI 2 ``<SourceFiles>`` listing to a self-closing ``<CoSimulation .../>``."""
    if "<SourceFiles" in xml:
        return xml
    files = "".join(f'      <File name="{n}"/>\n' for n in source_names if n.endswith(".c"))
    listing = f">\n    <SourceFiles>\n{files}    </SourceFiles>\n  </CoSimulation>"
    new, count = re.subn(r"(<CoSimulation\b[^>]*?)\s*/>", lambda m: m.group(1) + listing, xml)
    return new if count == 1 else xml


def _build_description(name: str, source_names: Sequence[str]) -> str:
    sources = "".join(
        f'      <SourceFile name="{n}"/>\n' for n in source_names if n.endswith(".c")
    )
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<fmiBuildDescription fmiVersion="3.0">\n'
        f'  <BuildConfiguration modelIdentifier="{name}">\n'
        '    <SourceFileSet language="C99">\n'
        f"{sources}"
        '      <PreprocessorDefinition name="FMI_VERSION" value="3"/>\n'
        '      <IncludeDirectory name="."/>\n'
        "    </SourceFileSet>\n"
        "  </BuildConfiguration>\n"
        "</fmiBuildDescription>\n"
    )


def _write_zip(target: Path, entries: dict[str, bytes]) -> None:
    """Write a deterministic zip (sorted entries, fixed timestamps) atomically to target."""

    def write(stream: BinaryIO) -> None:
        with zipfile.ZipFile(stream, "w") as zf:
            for arcname in sorted(entries):
                info = zipfile.ZipInfo(arcname, date_time=_ZIP_DATE)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = (0o755 if arcname.endswith(".so") else 0o644) << 16
                info.create_system = 3  # Unix, independent of the building host
                zf.writestr(info, entries[arcname], compresslevel=9)

    atomic_write(target, write)


def build_fmu(src: Path, fmi_version: int, out_dir: Path) -> Path:
    """Compile and package one reference FMU.

    Parameters
    ----------
    src : pathlib.Path
        Component source folder ``fmus/<Name>/``; the folder name is the model identifier.
        The framework is taken from the sibling ``common/`` folder if it exists, else from
        :func:`source_root`.
    fmi_version : int
        2 or 3.
    out_dir : pathlib.Path
        Build root; the FMU is written to ``out_dir/fmi{N}/<Name>.fmu``.

    Returns
    -------
    pathlib.Path
        Path of the written FMU.

    Raises
    ------
    FMUBuildError
        Missing sources, a modelIdentifier that differs from the folder name, no C compiler,
        or a compile error (the compiler's stderr is included, trimmed).
    """
    src = Path(src).resolve()
    name = src.name
    _check_sources(src, fmi_version)
    compiler = find_compiler(name)
    common = _common_dir(src)
    sources = _source_files(src, common)
    source_names = [arcname for arcname, _ in sources]
    source_hash = _source_hash(src, fmi_version, compiler)
    library = f"{name}{fmpy.sharedLibraryExtension}"

    with tempfile.TemporaryDirectory(prefix=f"vib-build-{name}-") as tmp_dir:
        tmp = Path(tmp_dir)
        (tmp / "src").mkdir()
        for arcname, path in sources:
            shutil.copyfile(path, tmp / "src" / arcname)
        command = [
            *_compile_command(compiler, fmi_version),
            *(f"src/{n}" for n in source_names if n.endswith(".c")),
            "-o",
            library,
            "-lm",
        ]
        _log.debug("compiling %s (FMI %d): %s", name, fmi_version, shlex.join(command))
        try:
            result = subprocess.run(command, cwd=tmp, capture_output=True, text=True, check=False)
        except OSError as e:
            raise FMUBuildError(name, f"cannot run the C compiler {compiler[0]!r}: {e}") from e
        if result.returncode != 0:
            detail = _trim(result.stderr or result.stdout)
            raise FMUBuildError(
                name,
                f"compilation failed (FMI {fmi_version}, exit code {result.returncode}):\n{detail}",
            )
        binary = (tmp / library).read_bytes()

    xml = (src / f"FMI{fmi_version}.xml").read_text(encoding="utf-8")
    entries: dict[str, bytes] = {
        f"binaries/{_platform(fmi_version)}/{library}": binary,
    }
    if fmi_version == 2:
        entries["modelDescription.xml"] = _fmi2_model_description(xml, source_names).encode()
    else:
        entries["modelDescription.xml"] = xml.encode()
        entries["sources/buildDescription.xml"] = _build_description(name, source_names).encode()
    for arcname, path in sources:
        entries[f"sources/{arcname}"] = path.read_bytes()
    readme = src / "README.md"
    if readme.is_file():
        entries["documentation/README.md"] = readme.read_bytes()
    info = {
        "component": name,
        "fmi_version": fmi_version,
        "source_hash": source_hash,
        "compile": [*_WARN_FLAGS, *_lto_flags(tuple(compiler)), f"-DFMI_VERSION={fmi_version}"],
    }
    entries[_BUILD_INFO] = (json.dumps(info, indent=2, sort_keys=True) + "\n").encode()

    target = Path(out_dir) / f"fmi{fmi_version}" / f"{name}.fmu"
    _write_zip(target, entries)
    _log.debug("wrote %s", target)
    return target


def _resolve_name(name: str) -> Path:
    names = reference_names()
    if name in names:
        return source_root() / name
    lowered = {n.lower(): n for n in names}
    close = difflib.get_close_matches(name.lower(), list(lowered), n=1, cutoff=0.5)
    hint = f"; did you mean '{lowered[close[0]]}'?" if close else ""
    known = ", ".join(names) if names else "(none)"
    raise FMUBuildError(
        name, f"unknown reference FMU '{name}' in {source_root()}; known: {known}{hint}"
    )


def build_fmus(
    names: Sequence[str] | None = None,
    fmi_versions: Sequence[int] = FMI_VERSIONS,
    out_dir: Path | None = None,
) -> list[Path]:
    """Build reference FMUs (always, even when up to date).

    Parameters
    ----------
    names : sequence of str, optional
        Components to build; default every name in :func:`reference_names`.
    fmi_versions : sequence of int
        FMI versions to build for, each 2 or 3.
    out_dir : pathlib.Path, optional
        Build root; default :func:`default_build_dir`.

    Returns
    -------
    list of pathlib.Path
        The written FMUs, in the order (name, version).

    Raises
    ------
    FMUBuildError
        An unknown component name (with the closest known name), or a failed build.
    """
    chosen = tuple(names) if names else reference_names()
    for version in fmi_versions:
        if version not in FMI_VERSIONS:
            raise FMUBuildError(
                ",".join(chosen), f"unsupported FMI version {version!r}: expected 2 or 3"
            )
    folders = [_resolve_name(n) for n in chosen]
    root = default_build_dir() if out_dir is None else Path(out_dir)
    built = []
    for folder in folders:
        for version in fmi_versions:
            _log.info("building reference FMU %s (FMI %d) ...", folder.name, version)
            built.append(build_fmu(folder, version, root))
    return built


def _recorded_hash(path: Path) -> str | None:
    try:
        with zipfile.ZipFile(path) as zf:
            info = json.loads(zf.read(_BUILD_INFO))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile):
        return None
    value = info.get("source_hash") if isinstance(info, dict) else None
    return value if isinstance(value, str) else None


#: Reference FMUs found up to date in this process: (name, version, build dir, environment)
#: -> (target, the files its check read, their stat stamps then). A design space of 39
#: architectures x 37 components asks for the same few FMUs 1443 times; each later ask
#: costs one ``stat`` per file instead of reading and hashing the sources again.
_UP_TO_DATE: dict[tuple[str, int, str, tuple[str, ...]], tuple[Path, tuple[Path, ...], object]] = {}


def _hash_inputs(src: Path, fmi_version: int, target: Path) -> tuple[Path, ...]:
    """Every file and folder whose change can make ``target`` stale (see :func:`_source_hash`)."""
    common = _common_dir(src)
    headers = fmpy_headers()
    return (
        target, src.parent, src, common, headers,
        *(path for _arcname, path in _source_files(src, common)),
        src / f"FMI{fmi_version}.xml", src / "README.md",
        *sorted(headers.glob(f"fmi{fmi_version}*.h")),
    )


def _stamp(paths: Sequence[Path]) -> object:
    """(mtime, size, inode) of each path (None for a missing one)."""
    out: list[tuple[int, int, int] | None] = []
    for p in paths:
        try:
            st = p.stat()
        except OSError:
            out.append(None)
            continue
        out.append((st.st_mtime_ns, st.st_size, st.st_ino))
    return tuple(out)


def reference_fmu(name: str, fmi_version: int = 2, build_dir: Path | None = None) -> Path:
    """Return the path of a built reference FMU, building it when missing or stale.

    Parameters
    ----------
    name : str
        Component name, one of :func:`reference_names`.
    fmi_version : int
        2 or 3.
    build_dir : pathlib.Path, optional
        Build root; default :func:`default_build_dir`.

    Returns
    -------
    pathlib.Path
        ``build_dir/fmi{N}/<name>.fmu``, whose recorded source hash matches the sources.

    Raises
    ------
    FMUBuildError
        An unknown name (listing the known ones and suggesting the closest), or a failed build.
    """
    env = tuple(os.environ.get(v, "") for v in ("VIB_FMU_SOURCES", "VIB_BUILD_DIR", "CC", "PATH"))
    memo_key = (name, fmi_version, str(build_dir), env)
    known = _UP_TO_DATE.get(memo_key)
    if known is not None and _stamp(known[1]) == known[2]:
        return known[0]  # nothing it was checked against has changed since
    src = _resolve_name(name)
    _check_sources(src, fmi_version)
    root = default_build_dir() if build_dir is None else Path(build_dir)
    target = root / f"fmi{fmi_version}" / f"{name}.fmu"
    compiler = find_compiler(name)
    if target.is_file() and _recorded_hash(target) == _source_hash(src, fmi_version, compiler):
        inputs = _hash_inputs(src, fmi_version, target)
        _UP_TO_DATE[memo_key] = (target, inputs, _stamp(inputs))
        return target
    _log.info("building reference FMU %s (FMI %d) ...", name, fmi_version)
    built = build_fmu(src, fmi_version, root)
    inputs = _hash_inputs(src, fmi_version, built)
    _UP_TO_DATE[memo_key] = (built, inputs, _stamp(inputs))
    return built
