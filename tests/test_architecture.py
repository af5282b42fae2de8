"""vib.architecture and vib.manifest.frozen: the validated architecture without pydantic.

``vib run``'s parent validates the manifest and sends its isolated child the architecture
as frozen values (vib.cli.run_manifest_child); the child, which never imports pydantic,
must see every field, dump and digest the models had, and run the same bits.
"""

from __future__ import annotations

import json
import pickle
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pydantic import BaseModel
from test_startup import fresh_python

from vib.architecture import Architecture, Frozen, interface_for
from vib.errors import ManifestError
from vib.manifest import ComponentDecl, frozen, load_architecture

ROOT = Path(__file__).resolve().parents[1]


def _manifests() -> list[Path]:
    """The repository's architecture manifests (not the design space or aircraft data)."""
    found = []
    for path in sorted((ROOT / "architectures").glob("*.yaml")):
        try:
            load_architecture(path)
        except ManifestError:
            continue
        found.append(path)
    return found


MANIFESTS = _manifests()

PLAIN_CHAIN = """\
name: plain_chain
grid: {start: 0, stop: 2, step: 0.01}
components:
  l1: {fmu: ElectricLoad, fmi_version: 2, unconnected: [V_bus, P_demand], parameters: {V_nom: 270.0}}
  l2: {fmu: ElectricLoad, fmi_version: 2, unconnected: [V_bus]}
connections:
  - {from: l1.P_el, to: l2.P_demand, gain: 0.5}
probes:
  load: {signal: l2.P_el, domain: electric, window: 0.5}
"""


@pytest.fixture(scope="module")
def build_env(built_fmus: Any) -> Iterator[Path]:
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
        yield built_fmus.out_dir


def _same(model: Any, value: Any, where: str) -> None:
    """``value`` is ``model`` frozen: the same fields, recursively, and the same dumps."""
    if isinstance(model, BaseModel):
        assert isinstance(value, Frozen), where
        assert value.kind == type(model).__name__, where
        assert value.model_dump() == model.model_dump(), where
        for name in type(model).model_fields:
            _same(getattr(model, name), getattr(value, name), f"{where}.{name}")
    elif isinstance(model, dict):
        assert isinstance(value, dict), where
        assert list(value) == list(model), where
        for key in model:
            _same(model[key], value[key], f"{where}[{key!r}]")
    elif isinstance(model, tuple | list):
        assert type(value) is type(model), where
        assert len(value) == len(model), where
        for i, (m, v) in enumerate(zip(model, value, strict=True)):
            _same(m, v, f"{where}[{i}]")
    else:
        assert type(value) is type(model), where
        assert value == model, where


def test_the_repository_has_manifests_to_check() -> None:
    assert {p.name for p in MANIFESTS} >= {"conventional.yaml", "more_electric.yaml", "seed_example.yaml"}


@pytest.mark.parametrize("path", MANIFESTS, ids=lambda p: p.stem)
def test_frozen_keeps_every_field_dump_and_the_digest(path: Path) -> None:
    arch = load_architecture(path)
    cold = frozen(arch)
    for name in Architecture.__dataclass_fields__:
        _same(getattr(arch, name), getattr(cold, name), name)
    assert cold.canonical() == arch.canonical()
    assert cold.digest() == arch.digest()
    again = pickle.loads(pickle.dumps(cold))
    assert again == cold
    assert again.digest() == arch.digest()
    assert frozen(cold) == cold  # nothing left to freeze


def test_frozen_values_are_immutable_hashable_and_name_their_kind() -> None:
    arch = load_architecture(ROOT / "architectures" / "seed_example.yaml")
    grid = frozen(arch).grid
    with pytest.raises(AttributeError, match="Grid is frozen: cannot set 'step'"):
        grid.step = 1.0
    with pytest.raises(AttributeError, match="Grid has no field 'stpe'"):
        _ = grid.stpe
    assert hash(grid) == hash(frozen(arch).grid)
    assert grid == frozen(arch).grid
    assert grid != frozen(arch).solver
    assert repr(grid).startswith("Grid(")
    dump = grid.model_dump()
    dump["step"] = -1.0  # a copy: the value is unchanged
    assert grid.model_dump()["step"] == arch.grid.step


@pytest.mark.parametrize("asked", [None, "cs", "me"])
@pytest.mark.parametrize("offered", [("cs",), ("me",), ("cs", "me"), ()])
def test_interface_for_is_the_same_for_a_model_and_its_frozen_values(asked: str | None, offered: tuple[str, ...]) -> None:
    decl = ComponentDecl(fmu="Generator", interface=asked)
    cold = frozen(Architecture(
        name="x", description="", path=Path("x.yaml"), profile=None, grid=None, solver=None, record=None,  # type: ignore[arg-type]
        components={"c": decl}, fmu_paths={"c": None}, nodes={}, connections=(), inputs=(), probes={},
        fuel=(), baseline_fuel=(), files=(),
    )).components["c"]  # fmt: skip
    expected = asked if asked is not None else ("cs" if "cs" in offered or "me" not in offered else "me")
    assert decl.interface_for(offered) == interface_for(decl, offered) == interface_for(cold, offered) == expected


def test_a_frozen_architecture_runs_bit_for_bit_as_the_validated_one(build_env: Path) -> None:
    from vib.simulation import run_summary, simulate

    arch = load_architecture(ROOT / "architectures" / "seed_example.yaml")
    warm = simulate(arch, stop=20.0)
    cold = simulate(frozen(arch), stop=20.0)
    assert cold.columns == warm.columns
    assert np.array_equal(cold.time, warm.time)
    assert np.array_equal(cold.values, warm.values)
    assert np.array_equal(cold.loop_residuals, warm.loop_residuals)
    a, b = run_summary(warm), run_summary(cold)
    for summary in (a, b):
        summary["run"].pop("wall_time_s", None)
    assert json.dumps(b, sort_keys=True, default=str) == json.dumps(a, sort_keys=True, default=str)


def test_a_frozen_architecture_runs_in_a_process_without_pydantic(build_env: Path, tmp_path: Path) -> None:
    """What vib run's child does: unpickle the frozen architecture, simulate, write the Parquet
    files; pydantic, PyYAML and the manifest module are never imported."""
    (tmp_path / "chain.yaml").write_text(PLAIN_CHAIN)
    arch = load_architecture(tmp_path / "chain.yaml")
    blob = tmp_path / "arch.pickle"
    blob.write_bytes(pickle.dumps(frozen(arch)))
    code = (
        "import json, pickle, sys\n"
        "from pathlib import Path\n"
        "from vib.simulation import run_to_folder\n"
        f"arch = pickle.loads(Path({str(blob)!r}).read_bytes())\n"
        f"result, summary = run_to_folder(arch, Path({str(tmp_path / 'run')!r}), complete=False)\n"
        "heavy = sorted(m for m in ('pydantic', 'yaml', 'vib.manifest', 'vib.contract') if m in sys.modules)\n"
        "print(json.dumps([heavy, summary['provenance']['manifest_digest'], result.values[-1].tolist()]))\n"
    )
    (heavy, digest, last), _ = fresh_python(code)
    assert heavy == []
    assert digest == arch.digest()
    from vib.simulation import simulate

    assert last == simulate(arch).values[-1].tolist()
    assert (tmp_path / "run" / "timeseries.parquet").is_file()
    assert not (tmp_path / "run" / "summary.json").exists()  # the parent's to write (complete_run)
