"""Safe extraction of FMU archives: every hostile or broken archive gives its own error."""

from __future__ import annotations

import io
import stat
import warnings
import zipfile
from pathlib import Path

import fmpy
import pytest

from broken_fmus import forge_declared_size, rewrite_fmu, symlink_entry
from vib.archive import MiB, _copy_limited, extracted, inspect_archive, safe_extract
from vib.errors import FMULoadError

FMI = pytest.mark.parametrize("fmi", [2, 3], ids=["fmi2", "fmi3"])


@pytest.fixture
def engine(built_fmus, fmi: int) -> Path:
    return built_fmus["Engine", fmi]


def _platform(fmi: int) -> str:
    return fmpy.platform if fmi == 2 else fmpy.platform_tuple


@FMI
def test_extracts_every_entry_into_dest(engine: Path, tmp_path: Path, fmi: int) -> None:
    dest = tmp_path / "new" / "dest"
    assert safe_extract(engine, dest) == dest
    with zipfile.ZipFile(engine) as z:
        names = {i.filename for i in z.infolist() if not i.is_dir()}
        for name in names:
            assert (dest / name).read_bytes() == z.read(name)
    written = {str(p.relative_to(dest)) for p in dest.rglob("*") if p.is_file()}
    assert written == names
    assert (dest / "binaries" / _platform(fmi) / "Engine.so").is_file()


@FMI
def test_inspect_reports_version_identifier_and_platforms(engine: Path, fmi: int) -> None:
    info = inspect_archive(engine)
    assert info.fmi_version == f"{fmi}.0"
    assert info.major == fmi
    assert info.model_identifier == "Engine"
    assert info.co_simulation
    assert info.platforms == (_platform(fmi),)
    assert info.binary == f"binaries/{_platform(fmi)}/Engine.so"
    assert info.has_sources


def _assert_nothing_extracted(root: Path, dest: Path) -> None:
    """No file anywhere below ``root`` except the FMU itself; ``dest`` gone or empty."""
    files = [p for p in root.rglob("*") if p.is_file() and p.suffix != ".fmu"]
    assert files == []
    assert not dest.exists() or not any(dest.iterdir())


@pytest.mark.parametrize(
    ("name", "reason"),
    [
        ("../evil.txt", "'..' path component"),
        ("binaries/../../evil.txt", "'..' path component"),
        ("/tmp/vib-test-evil/evil.txt", "absolute path"),
        ("C:/evil.txt", "absolute path"),
        ("..\\evil.txt", "backslash in its path (FMI archives use '/')"),
        ("documentation/bell\x07.txt", "control character in its name"),
    ],
    ids=["dotdot", "nested-dotdot", "absolute", "drive", "backslash", "control"],
)
@pytest.mark.parametrize("fmi", [2], ids=["fmi2"])
def test_unsafe_entry_names_are_refused_before_anything_is_written(
    engine: Path, tmp_path: Path, name: str, reason: str
) -> None:
    hostile = rewrite_fmu(engine, tmp_path / "hostile.fmu", add={name: b"owned"})
    dest = tmp_path / "a" / "b" / "dest"
    with pytest.raises(FMULoadError, match="unsafe archive") as e:
        safe_extract(hostile, dest)
    assert str(e.value) == f"{hostile}: unsafe archive: unsafe entry {name!r} ({reason})"
    _assert_nothing_extracted(tmp_path, dest)
    assert not Path("/tmp/vib-test-evil").exists()


@pytest.mark.parametrize("fmi", [2], ids=["fmi2"])
def test_every_unsafe_entry_is_listed_at_once(engine: Path, tmp_path: Path) -> None:
    hostile = rewrite_fmu(
        engine, tmp_path / "hostile.fmu", add={"../a.txt": b"", "/abs.txt": b""},
        extra=[symlink_entry("binaries/link", "/etc/passwd")],
    )  # fmt: skip
    with pytest.raises(FMULoadError) as e:
        safe_extract(hostile, tmp_path / "dest")
    assert str(e.value) == (
        f"{hostile}: unsafe archive: 3 unsafe entries: '../a.txt' ('..' path component); "
        "'/abs.txt' (absolute path); 'binaries/link' (symbolic link)"
    )


@pytest.mark.parametrize("fmi", [3], ids=["fmi3"])
def test_symlink_entries_are_refused(engine: Path, tmp_path: Path) -> None:
    info, target = symlink_entry("resources/data", "../../../../etc/passwd")
    assert stat.S_ISLNK(info.external_attr >> 16)
    hostile = rewrite_fmu(engine, tmp_path / "link.fmu", extra=[(info, target)])
    with pytest.raises(FMULoadError, match=r"unsafe entry 'resources/data' \(symbolic link\)$"):
        safe_extract(hostile, tmp_path / "dest")
    _assert_nothing_extracted(tmp_path, tmp_path / "dest")


@pytest.mark.parametrize("fmi", [2], ids=["fmi2"])
def test_duplicate_entries_are_refused(engine: Path, tmp_path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # zipfile warns "Duplicate name"
        hostile = rewrite_fmu(
            engine, tmp_path / "dup.fmu", add={"modelDescription.xml": b"<fmiModelDescription/>"}
        )
    with pytest.raises(FMULoadError, match=r"unsafe archive: duplicate entries: 'modelDescription\.xml'$"):
        safe_extract(hostile, tmp_path / "dest")


@pytest.mark.parametrize("fmi", [2], ids=["fmi2"])
def test_oversized_content_is_refused_as_a_zip_bomb(engine: Path, tmp_path: Path) -> None:
    # 2 MiB of zeros compress to a few kB; with a 1 MiB limit the declared total is too big
    bomb = rewrite_fmu(engine, tmp_path / "bomb.fmu", add={"resources/zeros.bin": bytes(2 * MiB)})
    total = sum(i.file_size for i in zipfile.ZipFile(bomb).infolist())
    with pytest.raises(FMULoadError) as e:
        safe_extract(bomb, tmp_path / "dest", max_total_bytes=MiB)
    assert str(e.value) == (
        f"{bomb}: unsafe archive: {total} bytes uncompressed exceed the limit of 1048576 bytes "
        "(1 MiB) (possible zip bomb)"
    )
    _assert_nothing_extracted(tmp_path, tmp_path / "dest")


@pytest.mark.parametrize("fmi", [2], ids=["fmi2"])
def test_a_forged_huge_declared_size_is_refused_with_the_default_limit(engine: Path, tmp_path: Path) -> None:
    bomb = rewrite_fmu(engine, tmp_path / "forged.fmu", add={"resources/big.bin": b"x" * 100})
    forge_declared_size(bomb, "resources/big.bin", 600 * MiB)
    with pytest.raises(FMULoadError, match=r"exceed the limit of 536870912 bytes \(512 MiB\) \(possible zip bomb\)"):
        safe_extract(bomb, tmp_path / "dest")


@pytest.mark.parametrize("fmi", [2], ids=["fmi2"])
def test_a_header_declaring_less_than_the_data_cannot_get_more_through(engine: Path, tmp_path: Path) -> None:
    # declared 10 bytes, real 100 kB: zipfile stops at the declared size and the CRC fails
    liar = rewrite_fmu(engine, tmp_path / "liar.fmu", add={"resources/lie.bin": b"y" * 100_000})
    forge_declared_size(liar, "resources/lie.bin", 10)
    dest = tmp_path / "dest"
    with pytest.raises(FMULoadError, match=r"corrupt archive entry 'resources/lie\.bin': Bad CRC-32"):
        safe_extract(liar, dest)
    assert not dest.exists()  # created by safe_extract, removed again with what was written


@pytest.mark.parametrize("fmi", [2], ids=["fmi2"])
def test_a_failed_extraction_empties_a_given_folder(engine: Path, tmp_path: Path) -> None:
    liar = rewrite_fmu(engine, tmp_path / "liar.fmu", add={"resources/lie.bin": b"y" * 100_000})
    forge_declared_size(liar, "resources/lie.bin", 10)
    dest = tmp_path / "given"
    dest.mkdir()
    with pytest.raises(FMULoadError, match="corrupt archive entry"):
        safe_extract(liar, dest)
    assert dest.is_dir()
    assert list(dest.iterdir()) == []


def test_streaming_copy_enforces_both_limits(tmp_path: Path) -> None:
    out: list[bytes] = []
    data = b"z" * (3 * MiB)
    assert _copy_limited(tmp_path, "e", io.BytesIO(data), out.append, 3 * MiB, 3 * MiB) == 3 * MiB
    assert b"".join(out) == data
    with pytest.raises(FMULoadError, match=r"entry 'e' expands beyond its declared size of 1048576 bytes"):
        _copy_limited(tmp_path, "e", io.BytesIO(data), [].append, MiB, 10 * MiB)
    with pytest.raises(FMULoadError, match=r"extracting 'e' exceeds the limit on the uncompressed size"):
        _copy_limited(tmp_path, "e", io.BytesIO(data), [].append, 10 * MiB, 2 * MiB)


def test_too_many_files_are_refused(tmp_path: Path) -> None:
    many = tmp_path / "many.fmu"
    with zipfile.ZipFile(many, "w") as z:
        for i in range(10_001):
            z.writestr(f"resources/{i}", b"")
    with pytest.raises(FMULoadError) as e:
        safe_extract(many, tmp_path / "dest")
    assert str(e.value) == (
        f"{many}: unsafe archive: 10001 entries exceed the limit of 10000 files (possible zip bomb)"
    )
    with pytest.raises(FMULoadError, match="10001 entries exceed the limit of 50 files"):
        inspect_archive(many, max_files=50)


def test_not_a_zip_and_missing_files(tmp_path: Path) -> None:
    text = tmp_path / "notes.fmu"
    text.write_text("hello")
    with pytest.raises(FMULoadError, match=r"notes\.fmu: not an FMU: the file is not a zip archive$"):
        safe_extract(text, tmp_path / "dest")
    with pytest.raises(FMULoadError, match=r"missing\.fmu: file not found$"):
        safe_extract(tmp_path / "missing.fmu", tmp_path / "dest")
    empty = tmp_path / "empty.fmu"
    with zipfile.ZipFile(empty, "w") as z:
        z.writestr("binaries/readme.txt", "x")
    with pytest.raises(FMULoadError, match=r"empty\.fmu: not an FMU: the archive has no modelDescription\.xml$"):
        safe_extract(empty, tmp_path / "dest")
    assert not (tmp_path / "dest").exists()


def _with_description(tmp_path: Path, xml: str, name: str = "md.fmu") -> Path:
    path = tmp_path / name
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", xml)
    return path


@pytest.mark.parametrize(
    ("xml", "message"),
    [
        ("<fmiModelDescription fmiVersion='2.0'><oops", r"malformed modelDescription\.xml: line 1, column 39: unclosed token$"),
        ("<foo fmiVersion='2.0'/>", r"malformed modelDescription\.xml: the root element is <foo>, expected <fmiModelDescription>$"),
        ("<fmiModelDescription/>", r"malformed modelDescription\.xml: no fmiVersion attribute$"),
        ("<fmiModelDescription fmiVersion='1.0'/>", r"unsupported FMI version '1\.0': vib supports FMI 2\.0 and 3\.0 co-simulation$"),
        ("<fmiModelDescription fmiVersion='4.0'/>", r"unsupported FMI version '4\.0'"),
        ("<fmiModelDescription fmiVersion='2.0'/>", r"declares neither <CoSimulation> nor <ModelExchange>$"),
        ("<fmiModelDescription fmiVersion='2.0'><CoSimulation modelIdentifier='../../evil'/></fmiModelDescription>",
         r"invalid modelIdentifier '\.\./\.\./evil' \(expected a C identifier: letters, digits and '_'\)$"),
    ],
    ids=["truncated", "root", "no-version", "fmi1", "fmi4", "no-interface", "identifier"],
)  # fmt: skip
def test_bad_model_descriptions(tmp_path: Path, xml: str, message: str) -> None:
    path = _with_description(tmp_path, xml)
    with pytest.raises(FMULoadError, match=message) as e:
        inspect_archive(path)
    assert str(e.value).startswith(f"{path}: ")


@FMI
def test_missing_binary_says_which_platforms_the_fmu_has(engine: Path, tmp_path: Path, fmi: int) -> None:
    here = _platform(fmi)
    source_only = rewrite_fmu(engine, tmp_path / "src.fmu", keep=lambda n: not n.startswith("binaries/"))
    with pytest.raises(FMULoadError) as e:
        safe_extract(source_only, tmp_path / "dest")
    assert str(e.value) == (
        f"{source_only}: no binary for this platform ({here}): expected binaries/{here}/Engine.so; "
        "it has no binaries, only sources/ (vib does not compile source FMUs)"
    )
    bare = rewrite_fmu(
        engine, tmp_path / "bare.fmu",
        keep=lambda n: not n.startswith(("binaries/", "sources/")),
    )  # fmt: skip
    with pytest.raises(FMULoadError, match=r"\.so; it has no binaries at all$"):
        safe_extract(bare, tmp_path / "dest")
    with zipfile.ZipFile(engine) as z:
        binary = z.read(f"binaries/{here}/Engine.so")
    elsewhere = rewrite_fmu(
        engine, tmp_path / "win.fmu", keep=lambda n: not n.startswith("binaries/"),
        add={"binaries/win64/Engine.dll": binary, "binaries/darwin64/Engine.dylib": binary},
    )  # fmt: skip
    with pytest.raises(FMULoadError, match=r"\.so; it has binaries for: darwin64, win64$"):
        safe_extract(elsewhere, tmp_path / "dest")
    assert not (tmp_path / "dest").exists()
    info = inspect_archive(elsewhere, require_binary=False)
    assert info.binary is None
    assert info.platforms == ("darwin64", "win64")


@pytest.mark.parametrize("fmi", [2], ids=["fmi2"])
def test_dest_must_be_an_empty_folder(engine: Path, tmp_path: Path) -> None:
    dest = tmp_path / "full"
    dest.mkdir()
    (dest / "keep.txt").write_text("mine")
    with pytest.raises(FMULoadError, match=rf"cannot extract into {dest}: not an empty folder$"):
        safe_extract(engine, dest)
    assert (dest / "keep.txt").read_text() == "mine"


@pytest.mark.parametrize("fmi", [3], ids=["fmi3"])
def test_extracted_removes_its_folder_also_on_failure(engine: Path) -> None:
    with extracted(engine) as folder:
        assert (folder / "modelDescription.xml").is_file()
        kept = folder
    assert not kept.exists()
    with pytest.raises(RuntimeError, match="inside"), extracted(engine) as folder:
        kept = folder
        raise RuntimeError("inside")
    assert not kept.exists()
