"""Uncertainty studies: seeded designs, Sobol estimators, end-to-end studies, profile families."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from test_study import write_study

from vib.cli import main
from vib.errors import StudyError
from vib.sampling import Distribution, draw, parse_distribution, parse_vary, saltelli_unit, sobol_indices
from vib.uncertainty import ranking_changes

# --- designs ---------------------------------------------------------------------------

INPUTS = ["lossy:gen.P_0=1500:6000", "lean:gen.P_0=1000:5000", "gen.k_loss=normal(1.5e-6,2e-7,1e-6,2e-6)"]


@pytest.mark.parametrize(("method", "n", "rows"), [("lhs", 6, 6), ("sobol", 8, 8), ("saltelli", 4, 4 * (3 + 2))],
                         ids=["lhs", "sobol", "saltelli"])
def test_the_same_seed_draws_the_same_samples(method, n, rows) -> None:
    inputs = parse_vary(INPUTS)
    a, b = draw(inputs, n, 11, method), draw(inputs, n, 11, method)
    assert a.points.shape == (rows, 3)
    np.testing.assert_array_equal(a.points, b.points)  # bit for bit
    assert a.roles == b.roles
    assert not np.array_equal(a.points, draw(inputs, n, 12, method).points)
    # every value inside its distribution's support
    assert np.all((a.points[:, 0] >= 1500) & (a.points[:, 0] <= 6000))
    assert np.all((a.points[:, 2] >= 1e-6) & (a.points[:, 2] <= 2e-6))


def test_latin_hypercube_puts_one_point_in_each_stratum() -> None:
    design = draw(parse_vary(["a.x=0:10", "b.y=-1:1"]), 7, 3, "lhs")
    for j in range(2):
        strata = np.floor(design.unit[:, j] * 7).astype(int)
        assert sorted(strata) == list(range(7))


def test_saltelli_rows_are_a_b_and_a_with_one_column_of_b() -> None:
    design = draw(parse_vary(["a.x=0:1", "b.y=0:1", "c.z=0:1"]), 4, 5, "saltelli")
    a, b = design.unit[:4], design.unit[4:8]
    assert design.roles[:8] == ("A",) * 4 + ("B",) * 4
    for i in range(3):
        ab = design.unit[8 + 4 * i: 12 + 4 * i]
        assert design.roles[8 + 4 * i] == f"AB{i + 1}"
        np.testing.assert_array_equal(ab[:, i], b[:, i])
        np.testing.assert_array_equal(np.delete(ab, i, axis=1), np.delete(a, i, axis=1))
    # uniform on [0, 1]: the values are the quantiles
    np.testing.assert_array_equal(design.points, design.unit)


def test_distribution_spellings() -> None:
    assert parse_distribution("2:5", "w") == Distribution("uniform", 2.0, 5.0)
    u = np.array([0.1, 0.5, 0.9])
    np.testing.assert_allclose(parse_distribution("2:5", "w").ppf(u), 2 + 3 * u, rtol=0, atol=1e-15)
    from scipy.stats import norm, truncnorm

    np.testing.assert_allclose(parse_distribution("normal(10, 2)", "w").ppf(u), norm.ppf(u, 10, 2), rtol=1e-14)
    # truncated to [9, 14]: standardised bounds (9-10)/2 = -0.5, (14-10)/2 = 2
    t = parse_distribution("normal(10,2,9,14)", "w").ppf(u)
    np.testing.assert_allclose(t, truncnorm.ppf(u, -0.5, 2.0, loc=10, scale=2), rtol=1e-14)
    assert np.all((t >= 9) & (t <= 14))


@pytest.mark.parametrize(
    ("items", "message"),
    [
        (["gen.P_0=5:1"], r"--vary gen.P_0=5:1: the lower bound 5 must be below the upper bound 1"),
        (["gen.P_0=3:3"], r"the lower bound 3 must be below the upper bound 3"),
        (["gen.P_0=normal(1,0)"], r"the standard deviation must be a positive finite number \(got 0\)"),
        (["gen.P_0=normal(1,1,2,3)"], r"the mean 1 must lie within the truncation \[2, 3\]"),
        (["gen.P_0=lots"], r"cannot read the distribution 'lots'; expected lo:hi \(uniform\), normal\(mean,sd\)"),
        (["gen.P_0"], r"--vary gen.P_0: expected \[NAME=\]\[ARCH:\]component.parameter=DIST"),
        (["a b=gen.P_0=1:2"], r"the input name 'a b' must be a word"),
        (["P_0=1:2"], r"'P_0' is not component.parameter"),
        (["gen.P_0=1:2", "gen.P_0=3:4"], r"gen.P_0 is already varied by --vary gen.P_0=1:2"),
    ],
    ids=["reversed", "empty", "sd0", "mean-outside", "spelling", "no-dist", "bad-name", "no-component", "twice"],
)
def test_bad_vary_items(items, message) -> None:
    with pytest.raises(StudyError, match=message):
        parse_vary(items)


def test_one_input_can_set_several_parameters() -> None:
    (u,) = parse_vary(["lossy:gen.P_0,lean:gen.P_0,eng.tsfc=1:2"])
    assert u.targets == (("lossy", "gen.P_0"), ("lean", "gen.P_0"), (None, "eng.tsfc"))
    assert u.name == "lossy:gen.P_0,lean:gen.P_0,eng.tsfc"
    named, nested = parse_vary(["losses=lossy:gen.P_0,lean:gen.P_0=1:2", "generation/gen_1.k_loss=normal(1,0.1)"])
    assert named.name == "losses"
    assert named.targets == (("lossy", "gen.P_0"), ("lean", "gen.P_0"))
    assert nested.targets == ((None, "generation/gen_1.k_loss"),)  # a component inside a system


# --- estimators --------------------------------------------------------------------------


def ishigami(x: np.ndarray, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])


def test_ishigami_sobol_indices_are_recovered() -> None:
    # analytic, x ~ U[-pi, pi]^3, a = 7, b = 0.1 (Ishigami & Homma 1990):
    # V1 = (1 + b pi^4/5)^2 / 2, V2 = a^2/8, V13 = b^2 pi^8 (1/18 - 1/50), V = V1 + V2 + V13
    a, b, pi4 = 7.0, 0.1, math.pi**4
    v1, v2, v13 = 0.5 * (1 + b * pi4 / 5) ** 2, a * a / 8, b * b * pi4 * pi4 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    s1_true, st_true = [v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v]
    assert s1_true == pytest.approx([0.3139, 0.4424, 0.0], abs=5e-5)
    assert st_true == pytest.approx([0.5576, 0.4424, 0.2437], abs=5e-5)

    n = 2**14
    ua, ub = saltelli_unit(3, n, seed=20260101)
    xa, xb = -math.pi + 2 * math.pi * ua, -math.pi + 2 * math.pi * ub
    f_ab = []
    for i in range(3):
        x = xa.copy()
        x[:, i] = xb[:, i]
        f_ab.append(ishigami(x))
    r = sobol_indices(ishigami(xa), ishigami(xb), np.array(f_ab), bootstrap=400, seed=1)
    for key, truth in (("S1", s1_true), ("ST", st_true)):
        for i in range(3):
            lo, hi = r[f"{key}_ci"][i]
            # within sampling error: the 95 % bootstrap interval holds the analytic value, and it
            # is narrow at N = 2^14 (measured widths 0.014-0.042, i.e. standard errors of
            # 0.004-0.011; asserted below 0.05), so the check bites. The bootstrap treats the
            # Sobol points as independent, so it is conservative for this quasi-random design.
            assert hi - lo < 0.05, (key, i, lo, hi)
            assert lo <= truth[i] <= hi, (key, i, r[key][i], truth[i])
            assert r[key][i] == pytest.approx(truth[i], abs=(hi - lo) / 2)


def test_sobol_indices_of_a_constant_output_are_undefined() -> None:
    r = sobol_indices(np.ones(8), np.ones(8), np.ones((2, 8)))
    assert r["variance"] == 0.0
    assert r["S1"] is None
    assert r["ST"] is None


def test_ranking_change_frequency_by_hand() -> None:
    # medians: x 2.0, y 2.5, z 3.0 -> reference x < y < z; scenario s1 swaps x and y,
    # s3 puts z first: 2 of 4 scenarios differ
    fuel = {"x": {"s0": 1.0, "s1": 3.0, "s2": 2.0, "s3": 2.0},
            "y": {"s0": 2.0, "s1": 2.5, "s2": 2.5, "s3": 2.6},
            "z": {"s0": 3.0, "s1": 3.5, "s2": 3.0, "s3": 1.0, "extra": 0.0}}  # 'extra': not in all
    r = ranking_changes(fuel, ["x", "y", "z"])
    assert r["scenarios"] == 4
    assert r["reference"] == ["x", "y", "z"]
    assert r["change_frequency"] == 0.5
    assert r["architectures"]["z"]["rank_counts"] == {"1": 1, "2": 0, "3": 3}
    assert r["architectures"]["z"]["best_frequency"] == 0.25
    assert r["architectures"]["y"]["rank_change_frequency"] == 0.5  # rank 1 in s1, 3 in s3


# --- end to end on reference FMUs ------------------------------------------------------

VARY = ["--vary", "lossy:gen.P_0=1500:6000", "--vary", "lean:gen.P_0=1000:5000", "--vary", "gen.k_loss=1e-6:2e-6"]


@pytest.fixture(scope="module")
def study(tmp_path_factory, built_fmus) -> tuple[Path, Path, list[str]]:
    """2 architectures x 5 Latin-hypercube samples on a 60 s profile, run once."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
        root = tmp_path_factory.mktemp("uncertainty")
        manifests, _profiles = write_study(root)
        out = root / "out"
        argv = ["compare", *map(str, manifests), "--sample", "5", *VARY, "--seed", "7", "--out", str(out),
                "--workers", "2", "--json"]
        assert main(argv) == 0
        yield root, out, argv


def test_statistics_are_numpys_on_the_run_summaries(study) -> None:
    _root, out, _argv = study
    doc = json.loads((out / "uncertainty.json").read_text())
    assert doc["architectures"] == ["lossy", "lean"]
    assert doc["runs"] == 10
    cells = doc["cells"]
    assert len(cells) == 10
    for arch in ("lossy", "lean"):
        summaries = []
        for c in (c for c in cells if c["architecture"] == arch):
            folder = next(out.glob(f"runs/*-{c['run_id'][:12]}"))
            summary = json.loads((folder / "summary.json").read_text())
            assert summary["run_id"] == c["run_id"]
            # the run got its sample's parameters
            values = doc["design"]["samples"][c["sample"]]["values"]
            assert summary["parameters"] == {"gen.P_0": values[f"{arch}:gen.P_0"], "gen.k_loss": values["gen.k_loss"]}
            summaries.append(summary)
        for criterion, get in (("fuel_delta_kg", lambda s: s["fuel"]["delta_kg"]),
                               ("total_peak_W", lambda s: s["total"]["peak_W"]),
                               ("energy:shaft_J", lambda s: s["criteria"]["shaft"]["energy_J"])):
            x = np.array([get(s) for s in summaries])
            (st,) = [s for s in doc["statistics"] if s["architecture"] == arch and s["criterion"] == criterion]
            assert st["n"] == 5
            assert st["median"] == np.median(x)
            assert st["p05"] == np.quantile(x, 0.05)
            assert st["p95"] == np.quantile(x, 0.95)
            assert st["mean"] == np.mean(x)
    # fuel grows with the no-load loss P_0 (same k_loss in both architectures in a sample):
    # a sample ranks lossy first exactly when its lossy P_0 is below its lean P_0
    samples = doc["design"]["samples"]
    ref = doc["ranking"]["calm"]["reference"]
    flips = [(s["values"]["lossy:gen.P_0"] < s["values"]["lean:gen.P_0"]) != (ref[0] == "lossy") for s in samples]
    assert doc["ranking"]["calm"]["change_frequency"] == sum(flips) / len(samples)
    assert 0 < sum(flips) < len(samples)  # the chosen ranges make the ranking change sometimes
    table = (out / "uncertainty.csv").read_text().splitlines()
    assert table[0] == "architecture,profile,criterion,n,median,p05,p95,mean,sd,min,max"


def test_a_rerun_skips_every_run_and_writes_the_same_document(study, capsys, monkeypatch, built_fmus) -> None:
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    _root, out, argv = study
    before = (out / "uncertainty.json").read_bytes()
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("runs/*/summary.json")}
    capsys.readouterr()
    assert main(argv) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["skipped"] == report["runs"] == 10
    assert {p: p.stat().st_mtime_ns for p in out.glob("runs/*/summary.json")} == stamps
    assert (out / "uncertainty.json").read_bytes() == before


def test_dry_run_lists_the_samples(study, capsys, monkeypatch, built_fmus) -> None:
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    root, out, argv = study
    dry = [a for a in argv if a != "--json"] + ["--dry-run"]
    dry[dry.index(str(out))] = str(root / "dry")
    capsys.readouterr()
    assert main(dry) == 0
    text = capsys.readouterr().out
    assert "lhs design, seed 7: 5 samples of lossy:gen.P_0, lean:gen.P_0, gen.k_loss" in text
    assert "lossy: lossy:gen.P_0 -> gen.P_0; gen.k_loss -> gen.k_loss" in text
    assert "10 runs (2 architecture(s) x 1 profile(s) x 5 samples)" in text
    assert not (root / "dry").exists()


def test_report_section(study, tmp_path) -> None:
    from vib.uncertainty_report import html_section

    _root, out, _argv = study
    fragment = html_section(out, tmp_path / "fig")
    assert fragment.startswith('<section id="uncertainty">')
    assert '<img src="uncertainty_boxes.png"' in fragment
    assert (tmp_path / "fig" / "uncertainty_boxes.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "<th>ranking differs</th>" in fragment
    assert "uncertainty_sobol.png" not in fragment  # no Saltelli design here
    assert html_section(tmp_path, tmp_path / "fig") == ""  # not an uncertainty study


def test_saltelli_study_on_the_pool_and_a_dask_cluster(tmp_path, built_fmus, monkeypatch, capsys) -> None:
    distributed = pytest.importorskip("distributed", reason="the dask extra is not installed")
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    manifests, _profiles = write_study(tmp_path)
    args = [str(manifests[0]), "--sensitivity", "--sample", "2", "--vary", "gen.P_0=1500:6000",
            "--vary", "gen.k_loss=1e-6:2e-6", "--seed", "3", "--quiet"]
    assert main(["compare", *args, "--out", str(tmp_path / "local"), "--workers", "2"]) == 0
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp://", host="127.0.0.1",
                                  dashboard_address=":0") as cluster:
        assert main(["compare", *args, "--out", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address]) == 0
    for name in ("uncertainty.json", "uncertainty.csv", "samples.csv", "sensitivity.json"):
        assert (tmp_path / "local" / name).read_bytes() == (tmp_path / "dask" / name).read_bytes(), name
    doc = json.loads((tmp_path / "local" / "uncertainty.json").read_text())
    assert doc["design"]["rows"] == 2 * (2 + 2)
    # the indices are the estimator's on the runs' fuel deltas, in the A, B, AB1, AB2 order
    fuel = {c["sample"]: c["criteria"]["fuel_delta_kg"] for c in doc["cells"]}
    f = np.array([fuel[i] for i in range(8)]).reshape(4, 2)
    sens = json.loads((tmp_path / "local" / "sensitivity.json").read_text())
    (entry,) = [s for s in sens["indices"] if s["criterion"] == "fuel_delta_kg"]
    expected = sobol_indices(f[0], f[1], f[2:], seed=3)
    assert entry["S1"] == expected["S1"]
    assert entry["ST"] == expected["ST"]
    assert entry["ST_ci"] == expected["ST_ci"]
    from vib.uncertainty_report import html_section

    assert '<img src="uncertainty_sobol.png"' in html_section(tmp_path / "local", tmp_path / "fig")


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--sample", "1"], r"--sample: must be at least 2 samples for a distribution \(got 1\)"),
        (["--sample", "many"], r"--sample: expected a whole number of samples"),
        (["--sample", "4", "--seed", "x"], r"--seed: invalid int value: 'x'"),
        (["--sample", "6", "--method", "sobol"], r"--sample 6: the sobol design needs a power of 2 .*; try 4 or 8"),
        (["--vary", "gen.P_0=1:2"], r"--vary, --seed, --method and --sensitivity need --sample N"),
        (["--method", "sobol"], r"--vary, --seed, --method and --sensitivity need --sample N"),
        (["--sample", "4", "--sensitivity", "--method", "lhs", "--vary", "gen.P_0=1:2"],
         r"--sensitivity uses the Saltelli design; it cannot be combined with --method lhs"),
        (["--sample", "4", "--vary", "gen.P_0=9:1"], r"the lower bound 9 must be below the upper bound 1"),
        (["--sample", "4", "--vary", "gen.P_00=1:2"],
         r"(?m)--vary gen.P_00: gen \(Generator.fmu\) of lossy has no parameter 'P_00' \(did you mean 'P_0'\?\)$"),
        (["--sample", "4", "--vary", "genn.P_0=1:2"], r"lossy has no component 'genn' \(did you mean 'gen'\?\)"),
        (["--sample", "4", "--vary", "wide:gen.P_0=1:2"], r"--vary wide:gen.P_0: no architecture named 'wide' \(architectures: lossy, lean\)"),
        (["--sample", "4", "--vary", "gen.V_bus=1:2"], r"'V_bus' of gen \(Generator.fmu\) is not a settable parameter"),
        (["--sample", "4"], r"--sample needs at least one --vary"),
        (["--sample", "4", "--vary", "gen.P_0=1:2", "--set", "gen.P_0=3"], r"gen.P_0 is also fixed by --set"),
        (["--sample", "4", "--vary", "gen.P_0=1:2", "--set", "gen.nope=3"],
         r"lossy.yaml \(sample 0\): --set gen.nope=3: gen \(Generator.fmu\) has no parameter 'nope'"),
    ],
    ids=["n1", "n-text", "seed", "sobol-n", "no-sample", "method-alone", "sensitivity-lhs", "lo-hi", "unknown-param",
         "unknown-comp", "qualifier",
         "not-parameter", "no-vary", "set-and-vary", "bad-set"],
)
def test_bad_uncertainty_arguments_exit_2_before_anything_runs(tmp_path, built_fmus, monkeypatch, capsys, extra,
                                                               message) -> None:
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    manifests, _profiles = write_study(tmp_path)
    out = tmp_path / "out"
    assert main(["compare", *map(str, manifests), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    import re

    assert re.search(message, err.strip().splitlines()[-1] if "usage:" in err else err), err
    assert not (out / "runs").exists()
    assert err.count("has no parameter 'nope'") in (0, 2)  # once per architecture, not per sample


def test_a_parameter_of_some_architectures_only_must_be_qualified(tmp_path, built_fmus, monkeypatch, capsys) -> None:
    from test_study import ARCH

    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    manifests, _profiles = write_study(tmp_path)
    other = tmp_path / "other.yaml"  # its generator is called 'alt'
    other.write_text(ARCH.format(name="other", profile="calm", p0=3000.0).replace("gen", "alt"))
    argv = ["compare", str(manifests[0]), str(other), "--sample", "4", "--out", str(tmp_path / "out"), "--dry-run"]
    assert main([*argv, "--vary", "gen.P_0=1000:2000"]) == 2
    err = capsys.readouterr().err
    assert ("--vary gen.P_0: other has no component 'gen' (did you mean 'eng'?) (it is a parameter of lossy: qualify it, "
            "--vary lossy:gen.P_0=..., to vary it there only)") in err
    # qualified, one input sets both generators
    assert main([*argv, "--vary", "lossy:gen.P_0,other:alt.P_0=1000:2000"]) == 0
    out = capsys.readouterr().out
    assert "lossy: lossy:gen.P_0,other:alt.P_0 -> gen.P_0" in out
    assert "other: lossy:gen.P_0,other:alt.P_0 -> alt.P_0" in out
    assert "8 runs (2 architecture(s) x 1 profile(s) x 4 samples)" in out


def test_fixed_sets_and_samples_reach_the_run_specs(tmp_path, built_fmus, monkeypatch) -> None:
    from vib.uncertainty import plan_uncertainty

    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    manifests, profiles = write_study(tmp_path)
    design = draw(parse_vary(["loss=gen.P_0=1000:2000"]), 3, 1, "lhs")
    plan = plan_uncertainty(manifests[:1], tmp_path / "out", design, profiles=profiles, fixed=[("gen.V_ref", 200.0)])
    assert plan.profiles == ["calm", "busy"]
    assert [(c.profile, c.sample) for c in plan.cells] == [("calm", 0), ("calm", 1), ("calm", 2), ("busy", 0),
                                                           ("busy", 1), ("busy", 2)]
    assert len({r.run_id for r in plan.runs}) == len(plan.runs) == 6
    for run, cell in zip(plan.runs, plan.cells, strict=True):
        assert run.run_id == cell.run_id
        assert run.spec.parameters == (("gen.V_ref", 200.0), ("gen.P_0", float(design.points[cell.sample, 0])))


def test_failed_runs_are_counted_and_left_out_of_the_statistics(tmp_path, built_fmus, monkeypatch, capsys) -> None:
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    manifests, _profiles = write_study(tmp_path)
    out = tmp_path / "out"
    # omega_min above the spool speed (14460 rpm = 1514.2 rad/s): the generator returns Error
    argv = ["compare", str(manifests[1]), "--sample", "2", "--vary", "gen.omega_min=100:3000", "--seed", "5",
            "--out", str(out), "--workers", "2", "--quiet"]
    assert main(argv) == 1
    assert "vib compare: run lean x calm failed:" in capsys.readouterr().err
    doc = json.loads((out / "uncertainty.json").read_text())
    omega = 14460 * 2 * math.pi / 60
    ok = [s["values"]["gen.omega_min"] < omega for s in doc["design"]["samples"]]
    assert ok == [False, True]  # seed 5: 2415 and 457 rad/s
    assert [c["status"] for c in doc["cells"]] == ["failed", "ok"]
    assert doc["failed_cells"] == 1
    (fuel,) = [s for s in doc["statistics"] if s["criterion"] == "fuel_delta_kg"]
    assert fuel["n"] == sum(ok)
    assert doc["ranking"]["calm"]["scenarios"] == sum(ok)


# --- profile families ------------------------------------------------------------------


def test_family_members_become_missions(tmp_path, monkeypatch) -> None:
    """The member -> Mission mapping, without running the generator (its own test below)."""
    import vib.profile_family as unc

    family = tmp_path / "fam.yaml"
    family.write_text("name: fam\nbase: short_haul\ngrid:\n  stage_nm: [400, 800]\n  cruise_fl: [330]\n"
                      "members:\n  - {cruise_min: 12, icing: false}\n")
    module = unc._make_profiles_module(Path(unc.__file__).resolve().parents[1] / "profiles" / "make_profiles.py")
    made = []

    def fake_make_mission(mission, out):
        made.append(mission)
        (out / f"{mission.name}.yaml").write_text("fake")
        return []

    monkeypatch.setattr(module, "make_mission", fake_make_mission)
    monkeypatch.setattr(unc, "_make_profiles_module", lambda path: module)
    paths = unc.family_profiles(family, tmp_path / "out")
    assert [p.name for p in paths] == ["fam_cruise12_icingoff.yaml", "fam_cruise330_stage400.yaml",
                                       "fam_cruise330_stage800.yaml"]
    m12, m400, m800 = made
    # 500 NM <-> 30.1 min cruise at 450 kt: 400 NM -> 30.1 - 100/450*60 = 16.77 -> 16.8 min
    assert m400.durations_min[4] == 16.8
    assert m800.durations_min[4] == round(30.1 + 300 / 450 * 60, 1) == 70.1
    assert m400.cruise_levels == ((0.0, 33000.0),)
    assert m12.durations_min[4] == 12.0
    assert m12.icing is False
    assert m400.icing is True
    assert m12.seed == module.SEEDS["short_haul"]  # the base mission's noise
    # events inside cruise shrink with it (the turbulence patch at 12-17 min of 30.1 min)
    assert m12.turbulence[0] == pytest.approx((12 * 12 / 30.1, 5 * 12 / 30.1))
    assert m800.turbulence == module.SHORT_HAUL.turbulence
    # cached: nothing is generated again
    made.clear()
    assert unc.family_profiles(family, tmp_path / "out") == paths
    assert made == []


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("base: medium_haul\nmembers: [{}]\n", r"base: 'medium_haul': expected short_haul or long_haul"),
        ("members: [{isa_dev: 15}]\n", r"member 0: unknown parameter 'isa_dev' .*a hot or cold day is an FMU parameter"),
        ("members: [{cruise_fl: 450}]\n", r"member 0: cruise_fl: expected a number in \[250, 390\] \(got 450\)"),
        ("members: [{icing: maybe}]\n", r"member 0: icing: expected true or false"),
        ("name: x\n", r"no members"),
    ],
    ids=["base", "unknown", "range", "bool", "empty"],
)
def test_bad_family_files(tmp_path, text, message) -> None:
    from vib.profile_family import family_profiles

    family = tmp_path / "fam.yaml"
    family.write_text(text)
    with pytest.raises(StudyError, match=message):
        family_profiles(family, tmp_path / "out")


def test_a_generated_family_profile_is_cached_and_varies_what_it_says(tmp_path) -> None:
    pytest.importorskip("openap", reason="profiles/make_profiles.py needs openap (the test extra)")
    from vib.profile import load_profile
    from vib.profile_family import family_profiles

    family = tmp_path / "fam.yaml"
    family.write_text("name: fam\nmembers:\n  - {cruise_min: 8, cruise_fl: 330, icing: false}\n  - {stage_nm: 500}\n")
    path, nominal = family_profiles(family, tmp_path / "out")
    profile = load_profile(path)
    phases = {p.name: p for p in profile.phases}
    assert phases["cruise"].end - phases["cruise"].start == 8 * 60.0
    import pandas as pd

    table = pd.read_parquet(path.with_suffix(".parquet"))
    assert table["altitude"].max() == pytest.approx(33000.0, abs=1.0)
    assert (table["wips_power"] == 0).all()
    assert (table["wai_bleed"] == 0).all()
    # the base mission's own parameters give the committed short_haul data, sample for sample
    committed = pd.read_parquet(Path(__file__).resolve().parents[1] / "profiles" / "short_haul.parquet")
    pd.testing.assert_frame_equal(pd.read_parquet(nominal.with_suffix(".parquet")), committed, check_exact=True)
    stamp = path.stat().st_mtime_ns
    assert family_profiles(family, tmp_path / "out") == [path, nominal]
    assert path.stat().st_mtime_ns == stamp


def test_vib_report_of_an_uncertainty_study_carries_the_section(study, tmp_path) -> None:
    _root, out, _argv = study
    assert main(["report", str(out), "--out", str(tmp_path / "rep")]) == 0
    page = (tmp_path / "rep" / "report.html").read_text(encoding="utf-8")
    assert "Uncertainty and sensitivity" in page  # its own heading in the contents
    assert '<img src="uncertainty_boxes.png"' in page
    assert (tmp_path / "rep" / "uncertainty_boxes.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert 'class="error"' not in page
