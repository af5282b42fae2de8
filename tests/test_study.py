"""Studies: design-space enumeration, planning, parallel/resumed/failing runs, Dask."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vib.cli import main
from vib.errors import ManifestError, ProfileError, StudyError
from vib.study import load_space, parse_sets, plan_study, run_study

# --- design spaces ---------------------------------------------------------------------

SPACE = """\
name: toy
template: t.yaml
slots:
  generation: {IDG: g1.yaml, VFSG: g2.yaml, DC: g3.yaml}
  flight_controls: {hydraulic: f1.yaml, EMA: f2.yaml, EHA: f3.yaml}
  ecs: {bleed: e1.yaml, electric: e2.yaml}
constraints:
  - {if: {ecs: electric}, then: {generation: [VFSG, DC]}, reason: an electric ECS needs large generators}
  - {forbid: {generation: IDG, flight_controls: [EMA, EHA]}}
"""


def write_space(root: Path, text: str = SPACE) -> Path:
    for f in ("t.yaml", "g1.yaml", "g2.yaml", "g3.yaml", "f1.yaml", "f2.yaml", "f3.yaml", "e1.yaml", "e2.yaml"):
        (root / f).write_text("system: x\n")
    p = root / "space.yaml"
    p.write_text(text)
    return p


def test_design_space_enumeration_and_constraints(tmp_path) -> None:
    space = load_space(write_space(tmp_path))
    combos = list(space.combinations())
    assert len(combos) == 3 * 3 * 2
    feasible = space.feasible()
    # counting by hand: 18 in all; electric ECS with IDG is out (3 combos: any fcs);
    # IDG with EMA/EHA is out (2 combos with bleed ECS; the electric ones are already out)
    # -> 18 - 3 - 2 = 13
    assert len(feasible) == 13
    why = dict((tuple(c.values()), r) for c, r in combos)
    assert why[("IDG", "hydraulic", "electric")] == "an electric ECS needs large generators"
    assert why[("IDG", "EMA", "bleed")] == "forbidden: generation=IDG, flight_controls=EMA|EHA"
    assert why[("DC", "EMA", "electric")] is None


def test_design_space_errors(tmp_path) -> None:
    bad = SPACE.replace("then: {generation: [VFSG, DC]}", "then: {generation: [VFSG, AC]}").replace("e2.yaml}", "missing.yaml}")
    with pytest.raises(ManifestError) as info:
        load_space(write_space(tmp_path, bad))
    text = str(info.value)
    assert "space.yaml:6: slots.ecs.electric: system file not found" in text
    assert "space.yaml:8: constraints[0].then.generation: unknown variant 'AC' of slot 'generation' (variants: IDG, VFSG, DC)" in text


def test_parameter_sets_are_swept() -> None:
    sets = parse_sets(["gen.R_source=0.01,0.02", "ema.N=1000"])
    assert sets == [(("gen.R_source", 0.01), ("ema.N", 1000)), (("gen.R_source", 0.02), ("ema.N", 1000))]
    with pytest.raises(StudyError, match=r"--set 'oops': expected component.parameter=value"):
        parse_sets(["oops"])


# --- running studies on reference FMUs --------------------------------------------------

SIDECAR = """\
name: {name}
data: {name}.csv
channels:
  P: {{unit: kW, treatment: linear}}
  N2: {{unit: rpm, treatment: hold}}
  fuel: {{unit: kg/s, treatment: hold}}
"""

ARCH = """\
name: {name}
grid: {{step: 1.0}}
profile: {profile}
components:
  eng: {{fmu: Engine, unconnected: [mdot_bleed, thrust, throttle, D_ram, m_aircraft]}}
  gen: {{fmu: Generator, parameters: {{P_0: {p0}}}}}
  load: {{fmu: ElectricLoad}}
connections:
  - eng.omega_out -> gen.omega
  - gen.P_shaft -> eng.P_shaft
  - load.I_bus -> gen.I_load
  - gen.V_bus -> load.V_bus
inputs:
  - {{channel: P, to: load.P_demand}}
  - {{channel: N2, to: eng.omega_spool}}
  - {{channel: fuel, to: eng.mdot_fuel_base}}
probes:
  shaft: {{signal: gen.P_shaft, domain: mechanical, window: 5}}
fuel: [eng.mdot_fuel_delta]
baseline_fuel: [eng.mdot_fuel_base]
"""


def write_study(root: Path) -> tuple[list[Path], list[Path]]:
    profiles = []
    for name, level in (("calm", 20.0), ("busy", 60.0)):
        t = np.arange(0, 61.0)
        pd.DataFrame({"time": t, "P": level + 10 * np.sin(t / 5), "N2": 14460.0, "fuel": 0.34}).to_csv(root / f"{name}.csv", index=False)
        (root / f"{name}.yaml").write_text(SIDECAR.format(name=name))
        profiles.append(root / f"{name}.yaml")
    manifests = []
    for name, p0 in (("lossy", 6000.0), ("lean", 2000.0)):
        m = root / f"{name}.yaml"
        m.write_text(ARCH.format(name=name, profile="calm", p0=p0))
        manifests.append(m)
    return manifests, profiles


@pytest.fixture
def build_dir(built_fmus, monkeypatch) -> Path:
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    return built_fmus.out_dir


def test_two_by_two_study_matches_individual_runs_and_resumes(tmp_path, build_dir, capsys) -> None:
    from vib.simulation import run_summary, simulate

    manifests, profiles = write_study(tmp_path)
    out = tmp_path / "out"
    argv = ["compare", *map(str, manifests), "--profile", str(profiles[0]), "--profile", str(profiles[1]),
            "--out", str(out), "--workers", "2", "--json"]
    assert main(argv) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["runs"] == 4
    assert report["failed"] == 0
    table = pd.read_csv(out / "comparison.csv")
    assert len(table) == 4
    # every row equals the run done on its own
    for _, row in table.iterrows():
        manifest = tmp_path / f"{row['architecture']}.yaml"
        s = run_summary(simulate(manifest, tmp_path / f"{row['profile']}.yaml"))
        assert row["mechanical_peak_W"] == pytest.approx(s["domains"]["mechanical"]["peak_W"], rel=1e-9)
        assert row["fuel_delta_kg"] == pytest.approx(s["fuel"]["delta_kg"], rel=1e-9)
    assert "| rank |" in (out / "comparison.md").read_text()

    # a rerun skips every finished run and gives the same table
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("runs/*/summary.json")}
    assert main(argv) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["skipped"] == 4
    assert {p: p.stat().st_mtime_ns for p in out.glob("runs/*/summary.json")} == stamps
    pd.testing.assert_frame_equal(pd.read_csv(out / "comparison.csv"), table)


def test_interrupted_study_resumes_without_rerunning_finished_runs(tmp_path, build_dir) -> None:
    manifests, profiles = write_study(tmp_path)
    out = tmp_path / "out"
    plan = plan_study(manifests, out, profiles=profiles)
    # "interrupt" after the first run: only it is executed
    first = run_study(plan[:1], out, workers=1, quiet=True)
    assert [o.status for o in first.outcomes] == ["ok"]
    done = Path(plan[0].folder) / "summary.json"
    stamp = done.stat().st_mtime_ns
    again = run_study(plan, out, workers=2, quiet=True)
    assert [o.status for o in again.outcomes] == ["skipped", "ok", "ok", "ok"]
    assert done.stat().st_mtime_ns == stamp
    # a changed parameter is a different run (content-addressed)
    other = plan_study(manifests[:1], out, profiles=profiles[:1], sets=["gen.P_0=3000"])
    assert other[0].run_id != plan[0].run_id


def test_a_run_folder_counts_as_complete_only_for_its_own_run_id(tmp_path, build_dir) -> None:
    from vib.study import _complete

    manifests, profiles = write_study(tmp_path)
    out = tmp_path / "out"
    plan = plan_study(manifests, out, profiles=profiles[:1])
    assert [o.status for o in run_study(plan, out, workers=1, quiet=True).outcomes] == ["ok", "ok"]
    assert _complete(plan[0]) is not None
    # the folder of run 0 now claims another run's id (e.g. written by an older plan)
    summary_path = Path(plan[0].folder) / "summary.json"
    summary = json.loads(summary_path.read_text())
    summary["run_id"] = plan[1].run_id
    summary_path.write_text(json.dumps(summary))
    assert _complete(plan[0]) is None
    again = run_study(plan, out, workers=1, quiet=True)
    assert [o.status for o in again.outcomes] == ["ok", "skipped"]  # run 0 is run again
    assert json.loads(summary_path.read_text())["run_id"] == plan[0].run_id


def test_a_failing_run_is_reported_while_the_others_finish(tmp_path, build_dir, capsys) -> None:
    manifests, profiles = write_study(tmp_path)
    # omega_min above the spool speed: the generator returns Error at the first step
    bad = tmp_path / "broken.yaml"
    bad.write_text(ARCH.format(name="broken", profile="calm", p0=6000.0).replace("P_0: 6000.0", "P_0: 6000.0, omega_min: 5000.0"))
    out = tmp_path / "out"
    code = main(["compare", str(manifests[0]), str(bad), str(manifests[1]), "--out", str(out), "--workers", "2"])
    assert code == 1
    captured = capsys.readouterr()
    assert "3 runs, 1 failed" in captured.out
    assert "run broken x calm failed:" in captured.err
    assert "gen (Generator.fmu)" in captured.err
    table = pd.read_csv(out / "comparison.csv")
    assert list(table["status"]) == ["ok", "failed", "ok"]
    assert "omega" in table.loc[1, "error"]
    md = (out / "comparison.md").read_text()
    rows = [line for line in md.split("\n\n")[0].splitlines() if line.startswith("| ")]  # the ranking table
    assert rows[-1].startswith("| - | broken")  # failed runs rank last
    assert rows[-1].endswith("| failed [1] |")
    # the whole message below the table, never cut
    assert f"1. broken x calm: {table.loc[1, 'error']}" in md.splitlines()


def test_dask_local_cluster_gives_identical_numbers(tmp_path, build_dir) -> None:
    distributed = pytest.importorskip("distributed", reason="the dask extra is not installed")
    manifests, profiles = write_study(tmp_path)
    local = run_study(plan_study(manifests, tmp_path / "local", profiles=profiles), tmp_path / "local", workers=2, quiet=True)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=":0") as cluster:
        remote = run_study(plan_study(manifests, tmp_path / "dask", profiles=profiles), tmp_path / "dask",
                           scheduler=cluster.scheduler_address, quiet=True)
    assert [o.status for o in remote.outcomes] == ["ok"] * 4
    for a, b in zip(local.outcomes, remote.outcomes, strict=True):
        assert a.run.run_id == b.run.run_id
        assert a.summary["criteria"] == b.summary["criteria"]
        assert a.summary["fuel"] == b.summary["fuel"]


def test_compare_needs_something_to_compare(capsys) -> None:
    assert main(["compare"]) == 2
    assert "give one or more manifests, or --space SPACE" in capsys.readouterr().err


def test_progress_bar_shows_each_running_runs_simulated_time(capsys) -> None:
    from types import SimpleNamespace

    from vib.study import PlannedRun, RunOutcome, RunSpec, _Progress

    progress = _Progress(total=2, quiet=False)
    progress.tty = True  # as on a terminal
    run = PlannedRun(RunSpec("a.yaml"), "f" * 64, "/tmp/x", "conventional", "short_haul")
    progress.start(run, SimpleNamespace(time=1234.4))
    progress.refresh()
    err = capsys.readouterr().err
    assert "0/2 runs (0 failed)" in err
    assert "conventional x short_haul t=1234 s" in err
    progress.update(RunOutcome(run, "ok"))
    err = capsys.readouterr().err
    assert "[###############...............] 1/2 runs" in err
    assert "t=1234" not in err  # a finished run is no longer listed


def test_the_printed_summary_leads_with_the_fuel_and_ranks_like_comparison_md() -> None:
    from vib.study import markdown_table, summary_table

    rows = [
        {"architecture": "heavy", "profile": "p", "status": "ok", "fuel_delta_kg": 20.0, "fuel_delta_percent": 2.0,
         "fuel_total_kg": 31.25, "fuel_total_percent": 3.125, "electric_peak_W": 99_440.0,
         "mechanical_peak_W": 128_700.0, "total_energy_J": 3.6e9},
        {"architecture": "light", "profile": "p", "status": "ok", "fuel_delta_kg": 10.0, "fuel_delta_percent": 1.0,
         "fuel_total_kg": 12.5, "fuel_total_percent": 1.25, "electric_peak_W": 229_290.0,
         "mechanical_peak_W": 249_540.0, "total_energy_J": 1.8e9},
        {"architecture": "broken", "profile": "p", "status": "failed", "error": "gen (Generator.fmu) crashed at t=3 s"},
    ]
    lines = summary_table(rows).splitlines()
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    assert head[:7] == ["rank", "architecture", "profile", "fuel Δ off-takes [kg]", "[%]", "with weight [kg]", "[%]"]
    cells = [[c.strip() for c in line.strip("|").split("|")] for line in lines[2:5]]
    assert [c[1] for c in cells] == ["light", "heavy", "broken"]  # ranked by the fuel delta, failures last
    light = dict(zip(head[7:], cells[0][7:], strict=True))
    assert cells[0][3:7] == ["10.0", "1.00", "12.5", "1.25"]
    assert light == {"electric peak [kW]": "229.3", "mechanical peak [kW]": "249.5",
                     "shaft + bleed E [kWh]": "500.0", "status": "ok"}
    assert cells[2][0] == "-" and cells[2][-1] == "failed [1]"
    assert "1. broken x p: gen (Generator.fmu) crashed at t=3 s" in lines  # the message in full
    # the same ranking as the full table
    full = [line.split("|")[2].strip() for line in markdown_table(rows).splitlines()[2:5]]
    assert full == ["light", "heavy", "broken"]


@pytest.mark.parametrize("cache", ["off", "on"])
@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda csv, side: csv.write_text(csv.read_text().replace("\n3.0,", "\n3.0x,", 1)),
         "calm.csv: row 5: column 'time': non-numeric value '3.0x'"),
        (lambda csv, side: side.write_text(side.read_text().replace("treatment: linear", "treatment: smooth, method: lowpass, cutoff: 0.5")),
         "channels.P.cutoff: 0.5 Hz must be below the Nyquist frequency 0.5 Hz"),
        (lambda csv, side: side.write_text(side.read_text() + "phases:\n  - {name: cruise, start: 0, end: 90}\n"),
         "phases[0] 'cruise' [0, 90] s is outside the data's time range [0, 60] s"),
    ],
    ids=["cell", "lowpass", "phase"],
)  # fmt: skip
def test_a_bad_profile_is_refused_when_the_study_is_planned(tmp_path, build_dir, monkeypatch, capsys, cache, edit,
                                                            message) -> None:  # fmt: skip
    # planning loads the profile without fitting it (vib.profile.load_profile(lazy=True)): it
    # must still refuse what a load refuses, before any run, with the load's own message
    from vib.profile import load_profile

    monkeypatch.setenv("VIB_PLAN_CACHE", "off" if cache == "off" else str(tmp_path / "cache"))
    manifests, profiles = write_study(tmp_path)
    out = tmp_path / "out"
    if cache == "on":  # a good profile known to the plan cache, then edited: checked again
        assert len(plan_study(manifests, out, profiles=profiles[:1])) == 2
    edit(tmp_path / "calm.csv", tmp_path / "calm.yaml")
    with pytest.raises(ProfileError) as loaded:
        load_profile(tmp_path / "calm")
    assert message in str(loaded.value)
    with pytest.raises(StudyError) as info:
        plan_study(manifests, out, profiles=profiles[:1])
    assert str(loaded.value) in str(info.value)
    capsys.readouterr()
    assert main(["compare", *map(str, manifests), "--profile", str(profiles[0]), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err
    assert not (out / "runs").exists()
