"""vib.fuel: the itemised fuel breakdown (docs/data.md §9) against hand-derived values."""

from __future__ import annotations

import numpy as np
import pytest

from vib.fuel import LHV, comparison_columns, engines_of, fuel_breakdown


def _columns(t: np.ndarray) -> dict[str, np.ndarray]:
    # engine 1: 100 kW at cruise for the whole run (3.080036e-3 kg/s, fmus/Engine/README.md),
    # engine 2: 1.06 kg/s bleed (1.2161522e-2 kg/s) and one e-ECS inlet (1.878822e-3 kg/s)
    one = np.ones_like(t)
    return {
        "engine_1.mdot_fuel_shaft": 3.080036e-3 * one, "engine_1.mdot_fuel_bleed": 0 * one,
        "engine_1.mdot_fuel_ram": 0 * one, "engine_1.dmdot_dmass": 5.3515625e-6 * one,
        "engine_1.mdot_fuel_base": 0.3425 * one,
        "engine_2.mdot_fuel_shaft": 0 * one, "engine_2.mdot_fuel_bleed": 1.2161522e-2 * one,
        "engine_2.mdot_fuel_ram": 1.878822e-3 * one, "engine_2.dmdot_dmass": 5.3515625e-6 * one,
        "engine_2.mdot_fuel_base": 0.3425 * one,
    }  # fmt: skip


def test_terms_by_hand_and_conservation() -> None:
    t = np.linspace(0.0, 3600.0, 3601)  # one hour of cruise
    cols = _columns(t)
    b = fuel_breakdown(t, cols.__getitem__, ["engine_1", "engine_2"],
                       phases=[("a", 0.0, 1800.0), ("b", 1800.0, 3600.0)], equipment_mass_kg=100.0)
    terms = b["terms_kg"]
    assert terms["shaft"] == pytest.approx(3.080036e-3 * 3600, rel=1e-12)  # 11.09 kg/h
    assert terms["bleed"] == pytest.approx(1.2161522e-2 * 3600, rel=1e-12)  # 43.78 kg/h
    assert terms["ram_drag"] == pytest.approx(1.878822e-3 * 3600, rel=1e-12)  # 6.76 kg/h
    # weight: 100 kg x 2 x 5.35e-6 /s x 3600 s = 3.853 kg (TSFC g/(L/D) per kg, Breguet)
    assert terms["weight"] == pytest.approx(100 * 2 * 5.3515625e-6 * 3600, rel=1e-12)
    assert terms["total"] == pytest.approx(sum(v for k, v in terms.items() if k != "total"), rel=1e-14)
    assert b["baseline_kg"] == pytest.approx(2 * 0.3425 * 3600, rel=1e-12)
    # the fuel-equivalent non-propulsive power: the off-take terms (not the weight) as fuel power
    offtake = terms["shaft"] + terms["bleed"] + terms["ram_drag"]
    assert b["offtake_kg"] == pytest.approx(offtake, rel=1e-14)
    assert b["fuel_power_W"] == pytest.approx(offtake * LHV / 3600, rel=1e-12)  # 61.63 kg/h -> 739.6 kW
    assert b["fuel_flow_kg_per_h"] == pytest.approx(offtake, rel=1e-12)
    # the phases partition the run: their terms add up to the run's
    for key, value in terms.items():
        assert sum(p["terms_kg"][key] for p in b["phases"].values()) == pytest.approx(value, rel=1e-12)
    assert b["engines"]["engine_1"]["bleed"] == 0.0
    cols_out = comparison_columns({"fuel_breakdown": b})
    assert cols_out["fuel_ram_drag_kg"] == terms["ram_drag"]
    assert comparison_columns({}) == {}


def test_engines_of_the_fuel_list() -> None:
    assert engines_of(["engine_1.mdot_fuel_delta", "x.y", "engine_2.mdot_fuel_delta"]) == ["engine_1", "engine_2"]
    with pytest.raises(ValueError, match="at least two samples"):
        fuel_breakdown(np.array([0.0]), lambda _n: np.zeros(1), ["engine_1"])


MASSED = """\
name: massed
grid: {start: 0, stop: 10, step: 1}
components:
  gen: {fmu: Generator, mass: {value: 57.42, source: "docs/data.md §9.5 [V]"}}
  pack: {fmu: ECSPack, mass: {value: 140, source: "docs/data.md §9.5 [E]"}}
  load: {fmu: ElectricLoad}
"""


def test_equipment_mass_and_weight_fuel_by_hand(tmp_path) -> None:
    from vib.fuel import equipment_mass, weight_criterion
    from vib.manifest import load_architecture

    path = tmp_path / "m.yaml"
    path.write_text(MASSED)
    arch = load_architecture(path)
    mass = equipment_mass(arch)
    assert mass["equipment_kg"] == pytest.approx(197.42, rel=1e-15)
    assert mass["by_component"]["gen"] == {"kg": 57.42, "source": "docs/data.md §9.5 [V]"}
    assert mass["by_system"] == {"aircraft": pytest.approx(197.42)}
    assert mass["unmassed"] == ["load"]
    # one hour of cruise, two engines at 0.3589 kg/s each for a 61 276 kg aircraft (the
    # short-haul FL350 point): dmdot/dm = 0.3589 / 61 276 = 5.8571e-6 1/s per engine. The
    # Breguet form TSFC g / (L/D) with TSFC = 0.3589 / 16 923 N = 2.1208e-5 kg/(N s) gives
    # the aircraft's 2 x 5.8571e-6 = 1.1714e-5 1/s for L/D = 2.1208e-5 * 9.80665 / 1.1714e-5
    # = 17.75 (A320 cruise); fuel = 197.42 kg x 1.1714e-5 /s x 3600 s = 8.326 kg
    t = np.linspace(0.0, 3600.0, 361)
    per_kg = 0.3589 / 61276.0
    cols = {f"engine_{i}.{k}": np.full_like(t, v) for i in (1, 2) for k, v in (
        ("mdot_fuel_shaft", 0.0), ("mdot_fuel_bleed", 0.0), ("mdot_fuel_ram", 0.0),
        ("dmdot_dmass", per_kg), ("mdot_fuel_base", 0.3589))}
    b = fuel_breakdown(t, cols.__getitem__, ["engine_1", "engine_2"], equipment_mass_kg=mass["equipment_kg"])
    weight = weight_criterion(arch, b)
    assert weight is not None
    assert 2 * per_kg == pytest.approx(2.1208e-5 * 9.80665 / 17.75, rel=1e-3)
    assert weight["fuel_kg"] == pytest.approx(8.326, rel=1e-3)
    assert weight["fuel_kg"] == pytest.approx(197.42 * 2 * per_kg * 3600, rel=1e-12)
    assert weight["fuel_kg_per_kg"] == pytest.approx(2 * per_kg * 3600, rel=1e-12)
    assert b["terms_kg"]["total"] == pytest.approx(weight["fuel_kg"], rel=1e-14)  # no off-take
    assert b["offtake_kg"] == 0.0
    # no component declares a mass: no weight criterion
    path.write_text(MASSED.replace(', mass: {value: 57.42, source: "docs/data.md §9.5 [V]"}', "")
                    .replace(', mass: {value: 140, source: "docs/data.md §9.5 [E]"}', ""))
    assert weight_criterion(load_architecture(path), b) is None


def test_a_negative_or_unsourced_mass_is_refused(tmp_path) -> None:
    from vib.errors import ManifestError
    from vib.manifest import load_architecture

    path = tmp_path / "m.yaml"
    path.write_text(MASSED.replace("value: 140", "value: -1"))
    with pytest.raises(ManifestError, match=r"m.yaml:5: components.pack.mass.value: .*greater than or equal to 0"):
        load_architecture(path)
    path.write_text(MASSED.replace(', source: "docs/data.md §9.5 [E]"', ""))
    with pytest.raises(ManifestError, match=r"m.yaml:5: components.pack.mass.source: .*[Ff]ield required"):
        load_architecture(path)


def test_reference_architectures_equipment_mass_by_hand() -> None:
    from pathlib import Path

    from vib.fuel import equipment_mass
    from vib.manifest import load_architecture

    root = Path(__file__).resolve().parents[1] / "architectures"
    conv = equipment_mass(load_architecture(root / "conventional.yaml"))
    mea = equipment_mass(load_architecture(root / "more_electric.yaml"))
    # docs/data.md §9.5, 15 flight-control actuators:
    # conventional 2 x 57.42 IDG + 2 x 140 pack + 2 x 15 EDP + 15 x 12 servo + 2 x 20 WAI
    assert conv["equipment_kg"] == pytest.approx(114.84 + 280 + 30 + 180 + 40, rel=1e-12)
    # more-electric 2 x 100 VFSG + 2 x 166 e-ECS + 2 x (15 + 39) EMP + 15 x 20 EMA + 2 x 30 WIPS
    assert mea["equipment_kg"] == pytest.approx(200 + 332 + 108 + 300 + 60, rel=1e-12)
    assert conv["unmassed"] == mea["unmassed"]  # the common equipment is left out of both
    assert all(c["source"].startswith("docs/data.md §9.5") for c in conv["by_component"].values())


def test_comparison_markdown_shows_the_breakdown() -> None:
    from vib.study import markdown_table

    t = np.linspace(0.0, 3600.0, 3601)
    b = fuel_breakdown(t, _columns(t).__getitem__, ["engine_1", "engine_2"], equipment_mass_kg=100.0)
    rows = [{"architecture": "a", "profile": "p", "status": "ok", "fuel_delta_kg": b["offtake_kg"],
             **comparison_columns({"fuel_breakdown": b})},
            {"architecture": "b", "profile": "p", "status": "ok", "fuel_delta_kg": 1.0}]
    text = markdown_table(rows)
    assert "shaft + bleed enthalpy avg [kW]" in text  # the probe total, labelled for what it adds
    lines = text.splitlines()
    head = next(line for line in lines if line.startswith("| rank | architecture | profile | shaft [kg]"))
    cols = [c.strip() for c in head.strip("|").split("|")]
    row = next(line for line in lines[lines.index(head):] if line.startswith("| 2 | a |"))
    cells = dict(zip(cols, (c.strip() for c in row.strip("|").split("|")), strict=True))
    assert cells["ram drag [kg]"] == f"{1.878822e-3 * 3600:.2f}"  # 6.76
    assert cells["weight [kg]"] == f"{100 * 2 * 5.3515625e-6 * 3600:.2f}"  # 3.85
    assert cells["equipment [kg]"] == "100.00"
    assert cells["non-propulsive fuel power [kW]"] == f"{b['offtake_kg'] * LHV / 3600 / 1e3:.2f}"
    # the run without a breakdown keeps its rank, with empty cells
    assert lines[lines.index(head) + 2] == "| 1 | b | p |" + "  |" * (len(cols) - 3)


def test_report_stacks_the_breakdown_per_run() -> None:
    from pathlib import Path

    from matplotlib.patches import Rectangle

    from vib.report.data import Run as _Run
    from vib.report.figures import figure_fuel_breakdown as _figure_fuel_breakdown

    def run(i: int, terms: dict[str, float]) -> _Run:
        terms = {**terms, "total": sum(terms.values())}
        summary = {"fuel_breakdown": {"terms_kg": terms, "baseline_kg": 1000.0}}
        return _Run(f"r{i:02d}", f"arch {i}", f"arch{i}", "p", Path(), "ok", summary=summary)

    runs = [run(1, {"shaft": 20.0, "bleed": 80.0, "ram_drag": 0.0, "weight": 10.0}),
            run(2, {"shaft": 40.0, "bleed": 0.0, "ram_drag": 15.0, "weight": 20.0})]
    fig = _figure_fuel_breakdown(runs)
    ax = fig.axes[0]
    rects = [p for p in ax.patches if isinstance(p, Rectangle)]
    # stacked in the order shaft, bleed, ram drag, weight: (bottom, height) per run
    got = [(r.get_y(), r.get_height()) for r in rects]
    assert got == [(0, 20), (0, 40), (20, 80), (40, 0), (100, 0), (40, 15), (100, 10), (55, 20)]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "shaft off-take", "bleed", "ram drag", "equipment weight"]
    # one precision for every bar of the chart (the report labels bars consistently)
    assert [t.get_text() for t in ax.texts] == ["110.0 kg (11.0 %)", "75.0 kg (7.5 %)"]
    assert ax.get_ylabel() == "fuel over the mission [kg]"


def test_tornado_mass_bars_are_the_weight_term_by_hand() -> None:
    import importlib.util
    import sys
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "architectures" / "tornado.py"
    # not "tornado": that name is the web framework Dask's distributed imports
    name = "vib_tornado_study"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None
    assert spec.loader is not None
    tornado = importlib.util.module_from_spec(spec)
    sys.modules[name] = tornado  # dataclasses look their module up
    try:
        spec.loader.exec_module(tornado)
    except BaseException:
        del sys.modules[name]
        raise

    def summary(total: float, by: dict[str, float]) -> dict:
        return {"fuel_breakdown": {"terms_kg": {"total": total}, "weight_kg_per_kg": 0.05, "baseline_kg": 4000.0},
                "weight": {"by_component": {k: {"kg": v, "source": "x"} for k, v in by.items()}}}

    conv = summary(145.0, {"ecs/pack_1": 140.0, "ecs/pack_2": 140.0})
    mea = summary(120.0, {"ecs/cac_1": 166.0, "ecs/cac_2": 166.0})
    assert tornado.saving(conv, mea) == 25.0
    e_ecs = next(m for m in tornado.MASSES if m.instances == ("ecs/cac_1", "ecs/cac_2"))
    # e-ECS packs at 200 kg instead of 166: +68 kg x 0.05 kg/kg = 3.4 kg more fuel for the
    # more-electric aircraft: the saving drops to 21.6 kg
    assert tornado.mass_saving(conv, mea, e_ecs, e_ecs.high_factor) == pytest.approx(21.6, rel=1e-12)
    bleed = next(m for m in tornado.MASSES if m.instances == ("ecs/pack_1", "ecs/pack_2"))
    # bleed packs at 110 kg: -60 kg x 0.05 = -3 kg for the conventional one: saving 22 kg
    assert tornado.mass_saving(conv, mea, bleed, bleed.low_factor) == pytest.approx(22.0, rel=1e-12)
    text = tornado.rows_markdown([tornado.Bar("a", 20.0, 30.0), tornado.Bar("b", 24.0, 25.0)], 25.0, 4000.0)
    lines = text.splitlines()
    assert lines[4] == "| a | 20.00 | 30.00 | +10.00 | +0.250 |"  # widest first
    assert lines[5] == "| b | 24.00 | 25.00 | +1.00 | +0.025 |"
