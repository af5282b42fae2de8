"""``vib report``: an HTML page and its PNG figures for a study folder or a run folder."""

from __future__ import annotations

import argparse
import itertools
import json
import re
import shutil
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vib.errors import ReportError
from vib.study import plan_study, run_study

ROOT = Path(__file__).resolve().parent.parent
SEED = ROOT / "architectures" / "seed_example.yaml"
DIRECT = ROOT / "architectures" / "seed_example_direct.yaml"


class _Links(HTMLParser):
    """Every tag name and every src/href value of a page (independent of vib.report)."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[str] = []
        self.links: list[str] = []  # files
        self.anchors: list[str] = []  # links inside the page: "#id"

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        values = [v or "" for k, v in attrs if k in ("src", "href")]
        self.links += [v for v in values if not v.startswith("#")]
        self.anchors += [v for v in values if v.startswith("#")]


def parse(page: Path) -> _Links:
    parser = _Links()
    parser.feed(page.read_text(encoding="utf-8"))
    return parser


@pytest.fixture(scope="module")
def study(built_fmus, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The seed example, inverse and direct, plus a run that fails: a real three-run study."""
    root = tmp_path_factory.mktemp("report_study")
    # the seed manifest with a generator that refuses the spool speed (omega_min above it):
    # fmi2DoStep returns Error at the first step, so the study records a failed run
    broken = root / "broken_generator.yaml"
    broken.write_text(
        SEED.read_text()
        .replace("name: seed_example", "name: broken_generator")
        .replace("../profiles/seed_example", str(ROOT / "profiles" / "seed_example"))
        .replace("R_source: 0.44}", "R_source: 0.44, omega_min: 1.0e6}")
    )
    out = root / "study"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
        plan = plan_study([SEED, DIRECT, broken], out)
        result = run_study(plan, out, workers=2, quiet=True)
    assert [o.status for o in result.outcomes] == ["ok", "ok", "failed"]
    return out


@pytest.fixture(scope="module")
def report(study: Path) -> Path:
    from vib.report import write_report

    return write_report(study, study.parent / "report")


def run_folder(study: Path, architecture: str) -> Path:
    state = json.loads((study / "study.json").read_text())
    (entry,) = [r for r in state["runs"] if r["architecture"] == architecture]
    return study / entry["folder"]


def summary(study: Path, architecture: str) -> dict:
    return json.loads((run_folder(study, architecture) / "summary.json").read_text())


def table_after(page: str, heading: str) -> list[list[str]]:
    """The rows (cells as text) of the first table after a heading."""

    class Cells(HTMLParser):
        def __init__(self) -> None:
            super().__init__()
            self.rows: list[list[str]] = []
            self.cell: list[str] | None = None

        def handle_starttag(self, tag: str, attrs: object) -> None:
            if tag == "tr":
                self.rows.append([])
            elif tag in ("td", "th"):
                self.cell = []

        def handle_endtag(self, tag: str) -> None:
            if tag in ("td", "th") and self.cell is not None:
                self.rows[-1].append("".join(self.cell))
                self.cell = None

        def handle_data(self, data: str) -> None:
            if self.cell is not None:
                self.cell.append(data)

    rest = page[page.index(heading):]
    parser = Cells()
    parser.feed(rest[rest.index("<table>"):rest.index("</table>") + len("</table>")])
    return parser.rows


# --- the page and its figures --------------------------------------------------------------


def test_every_figure_is_a_readable_non_blank_png(report: Path) -> None:
    import matplotlib.image

    pngs = sorted(report.parent.glob("*.png"))
    names = {p.name for p in pngs}
    # inverse (r01) and direct (r02) each: the mission view and the Fig. 11 view of the one
    # probe; the failed run (r03) has none; one energy/fuel figure, one fuel-breakdown figure
    # (the seed example's Engine outputs the itemised terms); one direct-vs-inverse
    assert names == {
        "energy_fuel.png",
        "fuel_breakdown.png",
        "direct_vs_inverse_01.png",
        "r01-seed_example-domains.png",
        "r01-seed_example-engine_shaft.png",
        "r02-seed_example_direct-domains.png",
        "r02-seed_example_direct-engine_shaft.png",
    }
    for png in pngs:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png.name
        assert 10_000 < png.stat().st_size < 400_000, png.name
        image = matplotlib.image.imread(png)
        height, width = image.shape[:2]
        assert width >= 700 and height >= 250, png.name  # 100 dpi: 7 x 2.5 inch or more
        rgb = image[..., :3]
        # not blank: dark ink (lines, text) on a light background, and several colours
        assert np.ptp(rgb) > 0.8, png.name
        assert 0.005 < np.mean(rgb.max(axis=2) < 0.5) < 0.5, png.name
        codes = np.round(rgb * 255).astype(np.uint32)
        colours = np.unique((codes[..., 0] << 16) | (codes[..., 1] << 8) | codes[..., 2])
        assert colours.size > 50, png.name


def test_the_page_links_only_to_the_figures_it_wrote(report: Path) -> None:
    links = parse(report)
    text = report.read_text(encoding="utf-8")
    pngs = {p.name for p in report.parent.glob("*.png")}
    # the contents link to the sections' anchors; every other reference is a file name in
    # the report folder, and every figure is shown
    assert links.anchors and all(f' id="{a[1:]}"' in text for a in links.anchors)
    assert links.links
    assert all("/" not in link and "\\" not in link and ":" not in link for link in links.links)
    assert set(links.links) == pngs
    assert all((report.parent / link).is_file() for link in links.links)
    # self-contained: no script, no stylesheet link, no URL anywhere
    assert "script" not in links.tags
    assert "link" not in links.tags
    for scheme in ("http://", "https://", "file://", "//"):
        assert scheme not in text
    assert sorted(p.name for p in report.parent.iterdir()) == sorted([*pngs, "report.html"])


def test_fig11_shows_the_seed_criteria(study: Path) -> None:
    from vib.report.data import run_from_folder
    from vib.report.figures import figure_criteria

    run = run_from_folder(run_folder(study, "seed_example"))
    crit = run.summary["criteria"]["engine_shaft"]
    fig = figure_criteria(run, "engine_shaft", ())
    ax = fig.axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    peak_kw, avg_kw = crit["peak_W"] / 1e3, crit["average_W"] / 1e3
    assert set(lines) == {
        "P(t)",
        "P_f(t): moving average over T = 2 s",
        "running peak max P_f(τ), t0+T ≤ τ ≤ t\n(equals P_peak only at t = te)",
        f"P_avg = {avg_kw:.4g} kW",
        f"P_peak = {peak_kw:.4g} kW",
        f"peak at t = {crit['peak_time_s']:.4g} s",
    }
    assert "window T = 2 s" in fig.get_suptitle()
    assert ax.get_ylabel() == "power [kW]"
    # the horizontal lines are the summary's criteria, in kW
    assert lines[f"P_avg = {avg_kw:.4g} kW"].get_ydata()[0] == pytest.approx(avg_kw, rel=1e-15)
    assert lines[f"P_peak = {peak_kw:.4g} kW"].get_ydata()[0] == pytest.approx(peak_kw, rel=1e-15)
    marker = lines[f"peak at t = {crit['peak_time_s']:.4g} s"]
    # a 50 s run is plotted against seconds
    assert marker.get_xdata()[0] == pytest.approx(crit["peak_time_s"], rel=1e-15)
    # the running peak ends at P_peak (t = te) and never decreases; P_f at the samples never
    # exceeds the exact peak, which lies between samples (10 ms grid, P_f is C1: the sampled
    # maximum is within 1e-3 relative of it for this smooth signal)
    running_label = "running peak max P_f(τ), t0+T ≤ τ ≤ t\n(equals P_peak only at t = te)"
    running = lines[running_label].get_ydata()
    assert running[-1] == pytest.approx(peak_kw, rel=1e-12)
    assert np.all(np.diff(running) >= 0.0)
    p_f = lines["P_f(t): moving average over T = 2 s"]
    assert p_f.get_xdata()[0] == pytest.approx(2.0, abs=1e-12)  # P_f starts at t0 + T
    assert max(p_f.get_ydata()) <= peak_kw * (1 + 1e-12)
    assert max(p_f.get_ydata()) == pytest.approx(peak_kw, rel=1e-3)


# --- the numbers on the page ----------------------------------------------------------------


def test_direct_vs_inverse_energy_and_tracking_error(study: Path, report: Path) -> None:
    page = report.read_text(encoding="utf-8")
    heading = "<h2>Direct vs inverse model: seed_example_direct vs seed_example</h2>"
    assert heading in page
    e_inv = summary(study, "seed_example")["criteria"]["engine_shaft"]["energy_J"]
    e_dir = summary(study, "seed_example_direct")["criteria"]["engine_shaft"]["energy_J"]
    rows = table_after(page, heading)
    assert rows[0] == ["probe", "E inverse [J]", "E direct [J]", "ΔE [J]", "ΔE [%]"]
    assert rows[1] == ["engine_shaft", f"{e_inv:.6g}", f"{e_dir:.6g}", f"{e_dir - e_inv:.4g}",
                       f"{100 * (e_dir - e_inv) / e_inv:.3g}"]
    # the direct model draws more (its controller's error and effort): a few per cent
    assert 0.01 < (e_dir - e_inv) / e_inv < 0.2
    # tracking error: demand - actual of the direct run's surface angle, in degrees
    frame = pd.read_parquet(run_folder(study, "seed_example_direct") / "timeseries.parquet")
    error_deg = np.degrees(frame["ema.phi_demand"] - frame["ema.phi"])
    rms = float(np.sqrt(np.mean(error_deg**2)))
    biggest = float(np.max(np.abs(error_deg)))
    assert (f"tracking error of ema.phi (demand − actual): max |e| = {biggest:.3g} deg, "
            f"RMS {rms:.3g} deg") in page


def test_comparison_is_ranked_with_the_failed_run_last(study: Path, report: Path) -> None:
    page = report.read_text(encoding="utf-8")
    rows = table_after(page, "<h2>Comparison</h2>")
    head, body = rows[0], rows[1:]
    col = {name: i for i, name in enumerate(head)}
    # seed_example burns less fuel than its direct counterpart: rank 1; the failed run last
    assert [(r[col["rank"]], r[col["architecture"]]) for r in body] == [
        ("1", "seed_example"), ("2", "seed_example_direct"), ("-", "broken_generator")]
    s = summary(study, "seed_example")
    first = body[0]
    energy_kwh = s["domains"]["mechanical"]["energy_J"] / 3.6e6  # 1 kWh = 3.6e6 J
    assert first[col["mechanical E [kWh]"]] == f"{energy_kwh:.4g}"
    assert first[col["total peak [kW]"]] == f"{s['total']['peak_W'] / 1e3:.4g}"
    assert first[col["fuel Δ [kg]"]] == f"{s['fuel']['delta_kg']:.4g}"
    probe_peak_kw = s["criteria"]["engine_shaft"]["peak_W"] / 1e3
    assert first[col["peak engine_shaft [kW]"]] == f"{probe_peak_kw:.4g}"
    assert body[2][col["status"]].startswith("failed: ")
    assert "generator" in body[2][col["status"]]


def test_failed_run_is_shown_with_its_error_and_loops_are_listed(study: Path, report: Path) -> None:
    page = report.read_text(encoding="utf-8")
    state = json.loads((study / "study.json").read_text())
    error = next(r["error"] for r in state["runs"] if r["status"] == "failed")
    section = page[page.index("<h2>Run broken_generator</h2>"):]
    assert '<p class="error">failed: ' in section
    assert error.splitlines()[0][:60] in section.replace("&gt;", ">").replace("&#x27;", "'")
    rows = table_after(page, "<h2>Loop statistics</h2>")
    loops = summary(study, "seed_example")["loops"]
    (name, stats), = loops.items()
    assert rows[1][:6] == ["seed_example", name.partition(": ")[0], "ema, generator",
                           f"{stats['mean_iterations']:.3g}", str(stats["max_iterations"]),
                           f"{stats['max_residual']:.3g}"]
    assert [r[0] for r in rows[1:]] == ["seed_example", "seed_example_direct"]


# --- single runs, pairs given by hand, refusals ----------------------------------------------


def test_report_of_one_run_folder(study: Path, tmp_path: Path) -> None:
    from vib.report import write_report

    page = write_report(run_folder(study, "seed_example"), tmp_path / "one")
    assert sorted(p.name for p in page.parent.glob("*.png")) == [
        "energy_fuel.png", "fuel_breakdown.png", "r01-seed_example-domains.png",
        "r01-seed_example-engine_shaft.png"]
    text = page.read_text(encoding="utf-8")
    assert "Direct vs inverse" not in text
    assert "from the runs&#x27; summaries" in text
    assert set(parse(page).links) == {p.name for p in page.parent.glob("*.png")}


def test_pair_given_by_folder_path_and_unknown_pair(study: Path, tmp_path: Path) -> None:
    from vib.report import write_report

    inverse, direct = run_folder(study, "seed_example"), run_folder(study, "seed_example_direct")
    # a run folder report, paired with a run folder given by path: it joins the report
    page = write_report(inverse, tmp_path / "pair", pair=[str(inverse), str(direct)])
    text = page.read_text(encoding="utf-8")
    assert "Direct vs inverse model: seed_example_direct vs seed_example" in text
    assert (page.parent / "direct_vs_inverse_01.png").is_file()
    with pytest.raises(ReportError, match=r"--pair 'nope': no run of .*study has this folder name, "
                       r"run id, label or architecture, and it is not a run folder \(runs: "):
        write_report(study, tmp_path / "bad", pair=["seed_example", "nope"])
    with pytest.raises(ReportError,
                       match=r"--pair: run .*broken_generator.* has no results \(status failed\)"):
        write_report(study, tmp_path / "bad", pair=["seed_example", "broken_generator"])
    assert not (tmp_path / "bad").exists()


def test_no_overwrite_without_force_and_force_replaces_everything(
    study: Path, tmp_path: Path
) -> None:
    from vib.report import write_report

    out = tmp_path / "rep"
    first = write_report(run_folder(study, "seed_example_direct"), out)
    old = first.read_bytes()
    stamp = first.stat().st_mtime_ns
    with pytest.raises(ReportError,
                       match=r"rep/report\.html: a report exists; pass --force to replace it"):
        write_report(study, out)
    assert first.read_bytes() == old
    assert first.stat().st_mtime_ns == stamp
    # figures without a page are protected too
    (tmp_path / "figs").mkdir()
    (tmp_path / "figs" / "energy_fuel.png").write_bytes(b"mine")
    with pytest.raises(ReportError,
                       match=r"figs: holds energy_fuel\.png \(and 0 more figures\); pass --force"):
        write_report(study, tmp_path / "figs")
    assert (tmp_path / "figs" / "energy_fuel.png").read_bytes() == b"mine"
    # --force: the study's report replaces the single run's, and the old run's figures
    # (r01-seed_example_direct-*, now r02-*) are removed; nothing is left but the new report
    page = write_report(study, out, force=True)
    assert page.read_bytes() != old
    assert not list(out.glob("r01-seed_example_direct-*"))
    assert {p.name for p in out.glob("*.png")} == set(parse(page).links)
    assert not list(out.glob(".*"))  # no temporary files left


def test_neither_study_nor_run_folder(tmp_path: Path) -> None:
    from vib.report import write_report

    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ReportError,
                       match=r"empty: neither a study folder \(no study\.json, written by "
                       r"vib compare\) nor a run folder \(no summary\.json, written by vib run\)"):
        write_report(empty)
    assert list(empty.iterdir()) == []
    with pytest.raises(ReportError, match=r"missing: no such folder"):
        write_report(tmp_path / "missing")
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "study.json").write_text('{"runs": [\n  {"folder": "x",}\n]}')
    with pytest.raises(ReportError, match=r"bad/study\.json:2:\d+: not valid JSON"):
        write_report(bad)
    (bad / "study.json").write_text('{"runs": {}}')  # read through vib.record: the field named
    with pytest.raises(ReportError,
                       match=r"bad/study\.json: .*runs: Input should be a valid array"):
        write_report(bad)
    assert not (bad / "report").exists()


def test_command_line_functions(
    study: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from vib.report import add_report_parser, report_command

    parser = argparse.ArgumentParser(prog="vib")
    add_report_parser(parser.add_subparsers(dest="command"))
    out = tmp_path / "cli"
    args = parser.parse_args(["report", str(study), "--out", str(out), "--pair", "seed_example",
                              "seed_example_direct"])
    assert args.handler is report_command
    assert report_command(args) == 0
    assert capsys.readouterr().out == f"{out / 'report.html'}\n"
    assert (out / "direct_vs_inverse_01.png").is_file()
    again = parser.parse_args(["report", str(study), "--out", str(out)])
    with pytest.raises(ReportError, match="a report exists"):
        report_command(again)
    forced = parser.parse_args(["report", str(study), "--out", str(out), "--force"])
    assert report_command(forced) == 0


def test_a_copied_run_whose_profile_is_gone_is_reported_without_phases(
    study: Path, tmp_path: Path
) -> None:
    from vib.report import write_report

    folder = tmp_path / "moved"
    shutil.copytree(run_folder(study, "seed_example"), folder)
    s = json.loads((folder / "summary.json").read_text())
    s["provenance"]["profile"]["file"] = str(tmp_path / "gone.csv")
    (folder / "summary.json").write_text(json.dumps(s))
    page = write_report(folder)
    assert page == folder / "report" / "report.html"
    assert "flight phases not shown: cannot load the profile:" in page.read_text(encoding="utf-8")
    assert (folder / "report" / "r01-seed_example-domains.png").is_file()


# --- plotting helpers -----------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["random", "ties", "steps", "nan"])
@pytest.mark.parametrize(
    "n", [20_001, 57_001, 1_000_003], ids=["just-over", "95min-at-0.1s", "1e6"]
)
def test_envelope_keeps_each_bins_first_minimum_and_maximum(kind: str, n: int) -> None:
    from vib.report.figures import MAX_POINTS, envelope

    rng = np.random.default_rng(n)
    t = np.arange(n) * 0.1
    v = {
        "random": rng.normal(size=n),
        "ties": np.round(rng.normal(size=n)),
        "steps": np.repeat(rng.normal(size=n // 100 + 1), 100)[:n],
        "nan": rng.normal(size=n),
    }[kind]
    if kind == "nan":
        v[rng.integers(0, n, 5)] = np.nan
    tx, vx = envelope(t, v)
    # reference: bin by bin, np.argmin / np.argmax (first occurrence; NaN wins), time order
    edges = np.linspace(0, n, MAX_POINTS // 2 + 1).astype(np.int64)
    idx = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        lo, hi = a + int(np.argmin(v[a:b])), a + int(np.argmax(v[a:b]))
        idx += sorted((lo, hi))
    # and the series' first and last sample, so that the line spans the whole series
    idx = [0] * int(idx[0] != 0) + idx + [n - 1] * int(idx[-1] != n - 1)
    np.testing.assert_array_equal(tx, t[idx])
    np.testing.assert_array_equal(vx, v[idx])
    assert MAX_POINTS <= tx.size <= MAX_POINTS + 2
    short = np.arange(10.0)
    assert envelope(short, short)[0] is short  # short series are drawn as they are


def test_mission_view_shades_and_names_the_phases_inside_the_run(study: Path) -> None:
    from vib.profile import Phase
    from vib.report.data import run_from_folder
    from vib.report.figures import envelope, figure_domains, pixel_points

    run = run_from_folder(run_folder(study, "seed_example"))  # t = 0 ... 50 s
    phases = (Phase("before", -10.0, 10.0), Phase("inside", 10.0, 30.0), Phase("after", 60.0, 80.0))
    fig = figure_domains(run, phases)
    (ax,) = fig.axes  # one domain (mechanical): one panel
    spans = sorted((p.get_x(), p.get_x() + p.get_width()) for p in ax.patches)
    # "before" is clipped to the run's start, "after" is outside the run: not drawn
    assert spans == [(0.0, 10.0), (10.0, 30.0)]
    assert sorted(t.get_text() for t in ax.texts) == ["before", "inside"]
    (power, average) = ax.get_lines()
    s = run.summary["domains"]["mechanical"]
    assert average.get_ydata()[0] == pytest.approx(s["average_W"] / 1e3, rel=1e-15)
    # the panel draws the domain's summed probes: here the one probe, in kW
    # (5001 samples on a 1100 px wide axis: a min/max envelope of two points per pixel
    # column, which keeps the extremes and both ends)
    frame = pd.read_parquet(run_folder(study, "seed_example") / "timeseries.parquet")
    p_kw = frame["generator.P_shaft"].to_numpy() / 1e3
    t = frame["time"].to_numpy()
    assert len(p_kw) == 5001
    expected_t, expected_p = envelope(t, p_kw, pixel_points(11.0))
    assert 2200 <= len(expected_p) <= 2202
    np.testing.assert_allclose(power.get_ydata(), expected_p, rtol=1e-15)
    np.testing.assert_allclose(power.get_xdata(), expected_t, rtol=1e-15)
    assert max(power.get_ydata()) == p_kw.max() and min(power.get_ydata()) == p_kw.min()
    assert power.get_xdata()[0] == t[0] and power.get_xdata()[-1] == t[-1]
    assert ax.get_ylabel() == "mechanical\n[kW]"
    assert ax.get_xlabel() == "time since start [s]"


def fake_run(i: int, electric_j: float, mechanical_j: float, fuel_kg: float | None) -> object:
    """A run with a summary only (the energy/fuel figure reads nothing else)."""
    from vib.report.data import Run

    summary = {
        "domains": {"electric": {"energy_J": electric_j}, "mechanical": {"energy_J": mechanical_j}},
        "total": {"energy_J": mechanical_j},  # the electric probes feed the shafts: not counted
        "fuel": None if fuel_kg is None else {"delta_kg": fuel_kg, "delta_percent": None},
    }
    return Run(f"r{i:02d}", f"arch {i}", f"arch{i}", "p", Path("."), "ok", summary=summary)


@pytest.mark.parametrize("n_runs", [2, 9], ids=["grouped-bars", "one-row-per-run"])
def test_energy_bars_are_the_summaries_energies_in_kwh(n_runs: int) -> None:
    from matplotlib.patches import Rectangle

    from vib.report.figures import FEW_RUNS, figure_energy_fuel

    # 3.6e6 J = 1 kWh: run i has i kWh electric, 2 i kWh mechanical (and total), fuel i/10 kg
    runs = [fake_run(i, 3.6e6 * i, 7.2e6 * i, 0.1 * i) for i in range(1, n_runs + 1)]
    fig = figure_energy_fuel(runs)

    def bars(ax) -> list[float]:
        if n_runs <= FEW_RUNS:  # Axes.bar: a Rectangle per bar
            return [p.get_height() for p in ax.patches if isinstance(p, Rectangle)]
        # many runs: one collection of rectangles per chart; a bar's width is its x extent
        return [float(np.ptp(path.vertices[:, 0])) for c in ax.collections for path in c.get_paths()]

    expected = {
        "electric": [float(i) for i in range(1, n_runs + 1)],
        "mechanical": [2.0 * i for i in range(1, n_runs + 1)],
        "total": [2.0 * i for i in range(1, n_runs + 1)],
        "fuel": [0.1 * i for i in range(1, n_runs + 1)],
    }
    if n_runs <= FEW_RUNS:  # one axis of grouped bars (domain by domain), one of fuel
        energy_ax, fuel_ax = fig.axes
        assert bars(energy_ax) == pytest.approx(
            expected["electric"] + expected["mechanical"] + expected["total"], rel=1e-15)
        assert energy_ax.get_ylabel() == "energy over the run [kWh]"
        assert bars(fuel_ax) == pytest.approx(expected["fuel"], rel=1e-15)
        assert fuel_ax.get_ylabel() == "fuel delta [kg]"
    else:  # one axis per domain, the total and the fuel, one bar per run
        axes = fig.axes
        assert [ax.get_title() for ax in axes] == [
            "electric", "mechanical", "total (probes in the total)", "fuel delta"]
        for ax, key in zip(axes, ["electric", "mechanical", "total", "fuel"], strict=True):
            assert bars(ax) == pytest.approx(expected[key], rel=1e-15)
        ticks = [t.get_text() for t in axes[0].get_yticklabels()]
        assert ticks == [f"arch {i}" for i in range(1, n_runs + 1)]


def test_a_start_up_transient_is_off_scale_and_stated_while_the_criteria_stay_in_view(
    study: Path, built_fmus, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from vib.report.data import run_from_folder
    from vib.report.figures import figure_criteria

    # the direct EMA started at rest (start_at_demand: 0) while the profile starts at about
    # -1.2 deg: its controller draws about 1.2 kW for a few steps, five times the 0.24 kW
    # peak of the run (the manifest itself starts at the demand and has no such transient)
    text = DIRECT.read_text()
    assert "parameters: {start_at_demand: 1}" in text
    at_rest = tmp_path / "seed_example_direct.yaml"
    at_rest.write_text(
        text.replace("parameters: {start_at_demand: 1}", "parameters: {start_at_demand: 0}")
        .replace("../profiles/seed_example", str(ROOT / "profiles" / "seed_example"))
    )
    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    run_study(plan_study([at_rest], tmp_path / "at_rest"), tmp_path / "at_rest", quiet=True)
    run = run_from_folder(run_folder(tmp_path / "at_rest", "seed_example_direct"))
    crit = run.summary["criteria"]["engine_shaft"]
    p_kw = run.column("generator.P_shaft") / 1e3
    k = int(np.argmax(p_kw))
    ax = figure_criteria(run, "engine_shaft", ()).axes[0]
    bottom, top = ax.get_ylim()
    assert crit["peak_W"] / 1e3 < top < p_kw[k]
    assert bottom <= crit["average_W"] / 1e3
    hidden = int(np.count_nonzero((p_kw < bottom) | (p_kw > top)))
    assert 0 < hidden < 10
    (note,) = [t.get_text() for t in ax.texts if "off scale" in t.get_text()]
    assert note == (f"{hidden} samples off scale; extreme {p_kw[k]:.4g} kW at "
                    f"t = {run.time()[k]:.4g} s")
    # the inverse model has no such transient: its axis shows every sample
    inverse = run_from_folder(run_folder(study, "seed_example"))
    ax = figure_criteria(inverse, "engine_shaft", ()).axes[0]
    assert not [t for t in ax.texts if "off scale" in t.get_text()]


def test_report_domain_order_is_the_criteria_domains() -> None:
    from vib.criteria import DOMAINS
    from vib.report.data import DOMAINS as REPORT_DOMAINS

    assert REPORT_DOMAINS == DOMAINS


# --- direct vs inverse, done right (issue 14 item 7) ----------------------------------------


def test_direct_model_starts_at_the_demand(study: Path) -> None:
    # start_at_demand: the state is trimmed to the first demand (-1.19 deg) in initialization,
    # so the tracking error is 0 at t0 and what remains is the controller's lag (0.2 deg),
    # not the 1.19 deg start-up step of a model started at phi = 0
    frame = pd.read_parquet(run_folder(study, "seed_example_direct") / "timeseries.parquet")
    error_deg = np.degrees(frame["ema.phi_demand"] - frame["ema.phi"]).to_numpy()
    assert np.degrees(frame["ema.phi_demand"].iloc[0]) == pytest.approx(-1.19, abs=0.01)
    assert error_deg[0] == 0.0
    assert 0.05 < np.max(np.abs(error_deg)) < 0.25


def test_direct_vs_inverse_actuator_energy_uses_each_models_own_integral(
    study: Path, report: Path
) -> None:
    from vib.criteria import energy_curve

    page = report.read_text(encoding="utf-8")
    rows = table_after(page, "actuator electrical energy:")
    assert rows[0] == ["actuator", "E_el inverse [J]", "E_el direct [J]", "ΔE_el [%]",
                       "ΔE_el, both trapezoid [%]"]
    from vib.record import read_run

    inv = read_run(run_folder(study, "seed_example")).frame  # indexed by time [s]
    dire = read_run(run_folder(study, "seed_example_direct")).frame
    # the inverse EMA has no energy state: the trapezoid of its P_el; the direct one
    # integrates E_el inside the FMU at its 0.1 ms RK4 substep
    assert "ema.E_el" not in inv.columns
    e_inv = energy_curve(inv.index.to_numpy(), inv["ema.P_el"].to_numpy())[-1]
    e_dir = dire["ema.E_el"].iloc[-1] - dire["ema.E_el"].iloc[0]
    trap_dir = energy_curve(dire.index.to_numpy(), dire["ema.P_el"].to_numpy())[-1]
    assert rows[1] == [
        "ema", f"{e_inv:.6g} (∫P_el dt (trapezoid))", f"{e_dir:.6g} (own E_el)",
        f"{100 * (e_dir - e_inv) / e_inv:.3g}", f"{100 * (trap_dir - e_inv) / e_inv:.3g}",
    ]
    # on the 10 ms grid the sampled power of the direct model is dominated by the current
    # kicks at the demand's staircase steps: its trapezoid overstates the energy the FMU
    # integrates by tens of per cent, while the own integrals differ by a few per cent
    assert 0.0 < (e_dir - e_inv) / e_inv < 0.1
    assert trap_dir - e_dir > 0.2 * e_inv


def test_step_study_converges_as_the_grid_step_shrinks(built_fmus, monkeypatch) -> None:
    from vib.manifest import load_architecture
    from vib.report import step_study

    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    rows = step_study(load_architecture(SEED), load_architecture(DIRECT), stop=4.0,
                      steps=(0.01, 0.002, 0.001))
    assert [r.step for r in rows] == [0.01, 0.002, 0.001]
    # the inverse EMA's energy is a smooth function of the profile: independent of the step
    inv = [r.actuator_inverse for r in rows]
    assert max(inv) - min(inv) < 1e-3 * inv[0]
    # the controller's kicks at the staircase demand shrink with the step: so do the direct
    # model's own energy and the direct - inverse difference, at the probe and the actuator
    for a, b in itertools.pairwise(rows):
        assert b.actuator_direct < a.actuator_direct
        assert 0.0 < b.actuator_error_percent < a.actuator_error_percent
        assert 0.0 < b.probe_error_percent < a.probe_error_percent
    # the trapezoid of the sampled power misses the kicks' shape: it approaches the FMU's own
    # integral as the step shrinks (gap more than 5x smaller from 10 ms to 1 ms)
    gap = [r.actuator_direct_trapezoid - r.actuator_direct for r in rows]
    assert gap[0] > 0.0
    assert 0.0 < gap[2] < gap[0] / 5.0
    # the controller lag (not a start-up step): a fraction of a degree at every step
    assert all(0.05 < r.max_tracking_error < 0.25 for r in rows)


def test_report_step_study_table_and_figure(study: Path, tmp_path: Path, built_fmus,
                                            monkeypatch) -> None:
    from vib.report import STEP_STUDY_WINDOW, write_report

    monkeypatch.setenv("VIB_BUILD_DIR", str(built_fmus.out_dir))
    page = write_report(study, tmp_path / "steps", step_study=True)
    text = page.read_text(encoding="utf-8")
    assert f"re-run on [0, {STEP_STUDY_WINDOW:.6g}] s at each step" in text
    rows = table_after(text, "against the grid step:")
    assert rows[0] == ["step [ms]", "ΔE engine_shaft [%]", "ΔE_el actuator, own integrals [%]",
                       "ΔE_el actuator, both trapezoid [%]", "max |tracking error|"]
    assert [r[0] for r in rows[1:]] == ["10", "2", "1"]
    assert (page.parent / "direct_vs_inverse_01_steps.png").stat().st_size > 0


def test_report_without_step_study_does_not_re_run(report: Path) -> None:
    assert "against the grid step" not in report.read_text(encoding="utf-8")
    assert not (report.parent / "direct_vs_inverse_01_steps.png").exists()


def test_step_study_of_a_run_whose_manifest_is_gone_is_stated(
    study: Path, tmp_path: Path
) -> None:
    from vib.report.data import run_from_folder
    from vib.report.steps import pair_architecture

    copy = tmp_path / "run"
    shutil.copytree(run_folder(study, "seed_example"), copy)
    summary_file = copy / "summary.json"
    data = json.loads(summary_file.read_text())
    data["provenance"]["manifest"] = str(tmp_path / "gone.yaml")
    summary_file.write_text(json.dumps(data))
    with pytest.raises(ReportError, match=r"gone\.yaml.*not readable.*step study"):
        pair_architecture(run_from_folder(copy))


def test_cli_has_a_step_study_flag() -> None:
    from vib.report import add_report_parser

    parser = argparse.ArgumentParser()
    add_report_parser(parser.add_subparsers())
    args = parser.parse_args(["report", "somewhere", "--step-study"])
    assert args.step_study is True
    assert parser.parse_args(["report", "somewhere"]).step_study is False


# --- the page as a reviewer reads it: table order, precision, folding, no-flow probes -------


def test_column_texts_share_the_decimals_of_the_largest_magnitude() -> None:
    from vib.report.data import column_texts

    # 4 significant digits for the largest |value| (123.456 -> 1 decimal), the same for all
    assert column_texts([123.456, 0.04, -7.0, None, float("nan")]) == [
        "123.5", "0.0", "-7.0", "", ""]
    assert column_texts([0.0002704, 0.0031]) == ["0.000270", "0.003100"]
    assert column_texts([65.2, 108.9], 3) == ["65", "109"]
    assert column_texts([0.99999, 0.5]) == ["1.000", "0.500"]  # 1.000 after rounding
    assert column_texts([0.0, None]) == ["0", ""]
    assert column_texts([-0.00001, 12.0]) == ["0.00", "12.00"]  # no "-0.00"
    # more than nine decimals: each value with its own four significant digits
    assert column_texts([1.5e-12, 2.25e-13]) == ["1.5e-12", "2.25e-13"]


def design_row(i: int, fuel: float, **slots: str) -> dict:
    return {"architecture": " ".join(f"{k}={v}" for k, v in slots.items()), "profile": "p",
            "parameters": "", "status": "ok", "error": "", "fuel_delta_kg": fuel,
            "fuel_delta_percent": fuel / 40.0, "total_peak_W": 1000.0 * i,
            "total_energy_J": 3.6e6 * i, "electric_energy_J": 3.6e6, "electric_peak_W": 10.0,
            "electric_average_W": 5.0, **{f"slot:{k}": v for k, v in slots.items()}}


def test_comparison_of_a_design_space_leads_with_the_ranking_and_shows_slots_once() -> None:
    from vib.report.html import comparison_html

    rows = [design_row(1, 3.0, gen="dc", ecs="bleed"), design_row(2, 1.5, gen="ac", ecs="elec")]
    page = comparison_html(rows)
    head, *body = table_after("<h2>x</h2>" + page, "<h2>x</h2>")
    # the slot columns stand for the architecture (its name is the same slot=value words)
    assert head[:7] == ["rank", "ecs", "gen", "fuel Δ [kg]", "fuel Δ [%]", "total peak [kW]",
                        "total E [kWh]"]
    assert "architecture" not in head and "profile" not in head  # one profile: not repeated
    assert body == [
        ["1", "elec", "ac", "1.500", "0.03750", "2.000", "2.000", "", "1.000", "0.005000",
         "0.01000", "ok"],
        ["2", "bleed", "dc", "3.000", "0.07500", "1.000", "1.000", "", "1.000", "0.005000",
         "0.01000", "ok"],
    ]
    assert '<th class="n">fuel Δ [kg]</th>' in page and '<td class="n">1.500</td>' in page
    assert "<details>" not in page  # two runs: one table


def test_a_long_comparison_shows_the_top_ten_and_folds_the_whole_table() -> None:
    from vib.report.html import comparison_html

    rows = [design_row(i, 20.0 - i, gen=f"g{i}") for i in range(1, 16)]
    page = comparison_html(rows)
    short = table_after("<h2>x</h2>" + page, "<h2>x</h2>")
    assert short[0] == ["rank", "gen", "fuel Δ [kg]", "fuel Δ [%]", "total peak [kW]"]
    assert [r[:2] for r in short[1:]] == [[str(k), f"g{16 - k}"] for k in range(1, 11)]
    folded = page[page.index("<details>"):]
    assert "<summary>all 15 runs, all " in folded
    whole = table_after(folded, "<summary>")
    assert len(whole) == 16 and whole[-1][:2] == ["15", "g1"]


def test_a_probe_without_flow_says_so_instead_of_a_figure(study: Path, tmp_path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    from vib.report.build import run_section
    from vib.report.data import run_from_folder

    folder = tmp_path / "run"
    shutil.copytree(run_folder(study, "seed_example"), folder)
    signal = summary(study, "seed_example")["probes"]["engine_shaft"]["signal"]
    table = pq.read_table(folder / "timeseries.parquet")
    noise = 1e-17 * np.sin(np.arange(table.num_rows))  # round-off, no power
    table = table.set_column(table.schema.get_field_index(signal), signal, pa.array(noise))
    pq.write_table(table, folder / "timeseries.parquet")
    run = run_from_folder(folder)
    run.key = "r01-x"
    drawn: list[str] = []
    section = run_section(run, {}, lambda sec, name, draw, alt: drawn.append(name))
    assert drawn == ["r01-x-domains.png"]  # the mission view (its panel says "no flow")
    (note,) = [b for b in section.blocks if 'class="noflow"' in b]
    assert f"engine_shaft ({signal}, mechanical): no flow; |P| ≤ 1 µW over the whole run" in note
    from vib.report.figures import figure_domains

    (ax,) = figure_domains(run, ()).axes
    assert [t.get_text() for t in ax.texts] == ["no flow (|P| ≤ 1 µW throughout the run)"]
    assert ax.get_ylim() == (-1.0, 1.0)  # not a 1e-17 kW axis


def test_contents_link_to_every_section(report: Path) -> None:
    links = parse(report)
    text = report.read_text(encoding="utf-8")
    sections = re.findall(r'<section id="([^"]+)">\n<h2>', text)
    assert links.anchors == [f"#{s}" for s in sections]
    assert len(set(sections)) == len(sections) >= 6
    assert sections[0] == "sec-comparison"


def test_design_points_named_by_their_slots_get_slot_columns_and_many_runs_fold_contents(
) -> None:
    from vib.report.html import Section, comparison_html, render_page

    # rows from the runs' summaries (no comparison.csv): the slots are only in the name
    rows = [{k: v for k, v in design_row(i, float(i), gen=f"g{i}", ecs="bleed").items()
             if not k.startswith("slot:")} for i in (2, 1)]
    head, *body = table_after("<h2>x</h2>" + comparison_html(rows), "<h2>x</h2>")
    assert head[:4] == ["rank", "ecs", "gen", "fuel Δ [kg]"]
    assert [r[:3] for r in body] == [["1", "bleed", "g1"], ["2", "bleed", "g2"]]
    sections = [Section("Comparison", 2), *(Section(f"Run r{i}", 2) for i in range(9))]
    page = render_page(Path("."), "study", [], sections)
    nav = page[page.index("<nav"):page.index("</nav>")]
    assert nav.index('href="#sec-comparison"') < nav.index("<details><summary>9 runs</summary>")
    assert nav.count("<li>") == 1 + 1 + 9 and 'href="#sec-run-r8"' in nav


# --- vib plot-profile ---------------------------------------------------------------------


def test_plot_profile_cli_writes_next_to_the_profile_and_refuses_to_overwrite(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from vib.cli import main

    profiles = tmp_path / "profiles"
    profiles.mkdir()
    for name in ("seed_example.csv", "seed_example.yaml"):
        shutil.copy(ROOT / "profiles" / name, profiles / name)
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the working directory gets nothing
    png = profiles / "seed_example.png"
    assert main(["plot-profile", str(profiles / "seed_example.yaml")]) == 0
    assert capsys.readouterr().out == f"{png}\n"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert list(elsewhere.iterdir()) == []
    before = png.read_bytes()
    # again: refused, in the command line's words, and the file is kept
    assert main(["plot-profile", str(profiles / "seed_example.yaml"),
                 "--channel", "spool_speed"]) == 2
    err = capsys.readouterr().err
    assert err == (f"vib plot-profile: error: {png}: exists; use --force to replace it, or --out "
                   "to write elsewhere\n")
    assert "overwrite=True" not in err
    assert png.read_bytes() == before
    # --force replaces it (one channel: another figure)
    assert main(["plot-profile", str(profiles / "seed_example.yaml"), "--channel", "spool_speed",
                 "--force"]) == 0
    assert png.read_bytes() != before
    # --out: a file, or a folder to write <name>.png into
    capsys.readouterr()
    assert main(["plot-profile", str(profiles / "seed_example.yaml"), "--out", str(elsewhere)]) == 0
    assert capsys.readouterr().out == f"{elsewhere / 'seed_example.png'}\n"
    assert main(["plot-profile", str(profiles / "seed_example.yaml"), "--out",
                 str(elsewhere / "seed_example.png")]) == 2
    assert "use --force" in capsys.readouterr().err


# --- profile plots: busy groups as bands, and a zoom on their busiest window --------------


def test_a_channel_is_busy_when_it_spans_its_range_within_a_pixel_column() -> None:
    from vib.report.profile_plot import BAND_COLUMNS, busy_at_scale

    t = np.arange(57_001) * 0.1  # a 95 min mission at 10 Hz: 57 samples per pixel column
    # a 1 Hz oscillation covers its whole range inside every 5.7 s column
    assert busy_at_scale(np.sin(2 * np.pi * t))
    # a climb (a ramp) and steps move by 1/1000 of their range per column at most
    assert not busy_at_scale(t / t[-1])
    assert not busy_at_scale(np.floor(t / 600.0))
    # too few samples to fill the columns: drawn as a line
    assert not busy_at_scale(np.sin(2 * np.pi * t[: 3 * BAND_COLUMNS]))


def test_column_range_is_each_columns_minimum_and_maximum() -> None:
    from vib.report.profile_plot import column_range

    t = np.arange(6.0)
    v = np.array([1.0, -2.0, 3.0, 0.5, 4.0, -1.0])
    edges, low, high = column_range(t, v, 3)  # columns [1, -2], [3, 0.5], [4, -1]
    np.testing.assert_array_equal(edges, [0.0, 2.0, 4.0, 5.0])
    np.testing.assert_array_equal(low, [-2.0, 0.5, -1.0, -1.0])
    np.testing.assert_array_equal(high, [1.0, 3.0, 4.0, 4.0])


def test_the_busiest_window_is_where_the_series_change_most() -> None:
    from vib.report.profile_plot import busiest_window

    rng = np.random.default_rng(7)
    t = np.arange(57_001) * 0.1
    quiet = 0.1 * rng.normal(size=t.size)
    burst = quiet.copy()
    inside = (t >= 3000.0) & (t < 3060.0)
    burst[inside] *= 10.0  # 100x the squared changes for 60 s
    window = busiest_window(t, [quiet, burst])
    assert window is not None
    start, end = window
    assert end - start == 60.0
    # the window holds the burst: its start within one sample of the burst's
    assert abs(start - 3000.0) <= 0.1 + 1e-9
    # a profile shorter than three windows gets no zoom
    assert busiest_window(t[:1500], [burst[:1500]]) is None


# --- large studies: per-run figures for the runs a reader needs; extra sections ------------


def test_a_large_study_draws_figures_for_the_best_the_worst_and_the_baseline(study: Path) -> None:
    from vib.report.build import figure_runs
    from vib.report.data import Run, RunData

    data = RunData(run_folder(study, "seed_example") / "timeseries.parquet")
    fuels = [3.0, 1.0, 5.0, 2.0, 9.0, 4.0, 0.5, 7.0, 6.0]  # best: #7 (0.5 kg), worst: #5 (9 kg)
    runs = [Run("", f"arch {i}", f"arch{i}", "p", Path(f"run{i}"), "ok", data=data,
                summary={"fuel": {"delta_kg": f}, "total": {"peak_W": 1.0}})
            for i, f in enumerate(fuels, 1)]
    runs.append(Run("", "broken", "broken", "p", Path("run10"), "failed"))
    names = [r.label for r in figure_runs(runs, None, Path("."))]
    assert names == ["arch 1", "arch 5", "arch 7"]  # baseline (the first run), worst, best
    # --runs adds runs (by folder name, label or architecture), in the study's order
    named = figure_runs(runs, ["run3", "arch 8"], Path("."))
    assert [r.label for r in named] == ["arch 1", "arch 3", "arch 5", "arch 7", "arch 8"]
    assert figure_runs(runs, ["all"], Path(".")) == runs[:9]
    with pytest.raises(ReportError, match=r"--runs 'nope': no run of \. has this folder name"):
        figure_runs(runs, ["nope"], Path("."))
    with pytest.raises(ReportError, match=r"--runs: run run10 has no results \(status failed\)"):
        figure_runs(runs, ["broken"], Path("."))
    # a small study: every run with its figures
    assert figure_runs(runs[:6], None, Path(".")) == runs[:6]


def test_cli_runs_option_takes_comma_separated_names() -> None:
    from vib.report import add_report_parser

    parser = argparse.ArgumentParser()
    add_report_parser(parser.add_subparsers())
    args = parser.parse_args(["report", "x", "--runs", "a,b", "--runs", "c"])
    assert args.runs == [["a", "b"], ["c"]]
    with pytest.raises(SystemExit):
        parser.parse_args(["report", "x", "--runs", ","])


def test_extra_sections_join_the_page_through_the_hook(
    study: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sys
    import types

    from vib.report import write_report

    source = tmp_path / "study"
    shutil.copytree(study, source)
    (source / "optimization.json").write_text("{}")
    (source / "uncertainty.json").write_text("{}")
    calls: list[tuple[Path, Path]] = []

    def html_section(out_dir: Path, fig_dir: Path) -> str:
        calls.append((out_dir, fig_dir))
        (fig_dir / "optimization_front.png").write_bytes(b"\x89PNG\r\n\x1a\n")
        return '<p>front</p><img src="optimization_front.png" alt="front">'

    module = types.ModuleType("vib.optimize_report")
    module.html_section = html_section  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "vib.optimize_report", module)
    # vib.uncertainty_report is not installed here: its section says so, the page is written
    monkeypatch.setitem(sys.modules, "vib.uncertainty_report", None)
    out = tmp_path / "report"
    page = write_report(source, out)
    assert calls == [(source, out)]
    text = page.read_text(encoding="utf-8")
    sections = re.findall(r'<section id="([^"]+)">\n<h2>([^<]+)</h2>', text)
    titles = [t for _, t in sections]
    # after the cross-run sections, before the runs; each with its anchor in the contents
    assert titles.index("Optimization") == titles.index("Loop statistics") + 1
    assert titles.index("Uncertainty and sensitivity") == titles.index("Optimization") + 1
    assert titles[titles.index("Uncertainty and sensitivity") + 1].startswith("Run ")
    links = parse(page)
    assert "#sec-optimization" in links.anchors and "#sec-uncertainty-and-sensitivity" in links.anchors
    assert "<p>front</p>" in text
    assert "vib.uncertainty_report is not available" in text
    # the section's own figure is kept when the report is replaced
    write_report(source, out, force=True)
    assert (out / "optimization_front.png").is_file()
