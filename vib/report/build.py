"""``write_report``: plan the sections and figures of a report, draw them, write the page.

What a reader needs of a study is its ranking (the comparison table, one overview figure)
and a close look at a few runs. A study of up to :data:`ALL_FIGURES_UP_TO` runs shows the
figures of every run; a larger one (a design space of 39 runs) shows them for the best-
and the worst-ranked run, the baseline (the study's first run: a design space's first
feasible combination, every slot at its first variant, which ``architectures/space.yaml``
makes the conventional A320) and the runs named with ``--runs``; every other run gets its
table only. Figures are planned first and drawn one at a time afterwards; each run's data
is read column by column and forgotten once its figures are saved.

Sections written by other analyses (an optimisation, an uncertainty or sensitivity study)
join the page through one hook: :data:`EXTRA_SECTIONS` maps a file in the source folder
to a module whose ``html_section(out_dir, fig_dir) -> str`` returns an HTML fragment.
"""

from __future__ import annotations

import html
import importlib
import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vib.errors import ReportError, VibError
from vib.fileio import atomic_write_bytes
from vib.htmlparts import figure_html, save_png, table
from vib.report.data import (
    Pair,
    Run,
    comparison_rows,
    domain_signals,
    find_pairs,
    fmt,
    load_phases,
    load_study,
    match_run,
    name_runs,
    no_flow,
    pair_numbers,
    pair_probe,
    ranked_runs,
    run_from_folder,
    slug,
)
from vib.report.figures import (
    FEW_RUNS,
    figure_criteria,
    figure_domains,
    figure_energy_fuel,
    figure_fuel_breakdown,
    figure_pair,
)
from vib.report.html import (
    Section,
    actuator_table,
    comparison_html,
    criteria_table,
    loop_table,
    render_page,
    report_references,
)
from vib.report.steps import AddFigure, step_study_blocks

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from vib.report.data import PhaseCache

_log = logging.getLogger(__name__)

REPORT_FILE = "report.html"

#: Studies of at most this many runs show the figures of every run.
ALL_FIGURES_UP_TO = 6

#: Extra sections: (file in the source folder, module, section title). The module is
#: imported only when its file is there, and its ``html_section(out_dir, fig_dir)`` returns
#: the section's HTML (``out_dir`` the source folder, ``fig_dir`` the report folder, where
#: it writes its own figures and links them by file name).
EXTRA_SECTIONS: tuple[tuple[tuple[str, ...], str, str], ...] = (
    (("optimization.json",), "vib.optimize_report", "Optimization"),
    (("uncertainty.json", "sensitivity.json"), "vib.uncertainty_report", "Uncertainty and sensitivity"),
)


@dataclass
class PlannedFigure:
    name: str
    draw: Callable[[], Figure]
    alt: str
    run: Run | None = None  # whose data it reads (released once its figures are drawn)


def source_kind(source: Path) -> str:
    """``study``, ``run`` or ``analysis`` (only files of :data:`EXTRA_SECTIONS`)."""
    if not source.is_dir():
        msg = f"{source}: no such folder"
        raise ReportError(msg)
    if (source / "study.json").is_file():
        return "study"
    if (source / "summary.json").is_file():
        return "run"
    if any((source / f).is_file() for files, _, _ in EXTRA_SECTIONS for f in files):
        return "analysis"
    msg = (
        f"{source}: neither a study folder (no study.json, written by vib compare) nor a "
        "run folder (no summary.json, written by vib run)"
    )
    raise ReportError(msg)


def write_report(
    source: str | Path,
    out_dir: str | Path | None = None,
    *,
    force: bool = False,
    pair: Sequence[str] | None = None,
    step_study: bool = False,
    runs: Sequence[str] | None = None,
) -> Path:
    """Write ``report.html`` and its PNG figures for a study folder or a run folder.

    Parameters
    ----------
    source : str or Path
        A study folder (``study.json``, written by ``vib compare``) or a run folder
        (``summary.json`` + ``timeseries.parquet``, written by ``vib run``).
    out_dir : str or Path, optional
        Report folder (default: ``source/report``).
    force : bool
        Replace an existing report (default: refuse). The figures the old report showed and
        this one does not are removed.
    pair : sequence of two str, optional
        The inverse and the direct run to compare (a run folder name, a run-id prefix of at
        least 6 characters, a label or an architecture name, or the path of a run folder,
        which is then added to the report). By default every ``X`` / ``X_direct`` pair of
        architectures run on the same profile with the same parameters is compared.
    step_study : bool
        Also re-run each pair's manifests (with the runs' parameter overrides) at 10, 2 and
        1 ms on its first 10 s (:func:`vib.report.step_study`) and show the direct - inverse
        energy difference against the grid step (a table and a figure). A failure of these
        re-runs is shown in the section, not raised.
    runs : sequence of str, optional
        Runs to show with their figures besides those shown by default (named as for
        ``pair``), or ``["all"]`` for every run. By default a study of more than
        :data:`ALL_FIGURES_UP_TO` runs shows the figures of the best and the worst-ranked
        run and of its first run (the baseline) only.

    Returns
    -------
    Path
        The ``report.html`` written.

    Raises
    ------
    ReportError
        If ``source`` is neither a study nor a run folder, a file cannot be read or written,
        ``pair`` or ``runs`` names no run, several runs or a run without results, or a
        report (or one of its figures) exists and ``force`` is false. Nothing is written then.
    VibError
        If a run folder given as ``source`` or with ``pair`` cannot be read.
    """
    source = Path(source)
    out = Path(out_dir) if out_dir is not None else source / "report"
    kind = source_kind(source)
    page = out / REPORT_FILE
    if page.exists() and not force:  # before reading any time series
        msg = f"{page}: a report exists; pass --force to replace it (or choose another --out)"
        raise ReportError(msg)
    if out.exists() and not out.is_dir():
        msg = f"{out}: exists and is not a folder"
        raise ReportError(msg)
    if kind == "study":
        all_runs = load_study(source)
    elif kind == "run":
        all_runs = [run_from_folder(source)]
    else:
        all_runs = []
    pairs = find_pairs(all_runs, pair, source) if all_runs else []
    shown = figure_runs(all_runs, runs, source)
    name_runs(all_runs)
    sections, figures = plan(source, kind, all_runs, pairs, step_study, shown)
    clashes = [f.name for f in figures if (out / f.name).exists()]
    if clashes and not force:
        msg = (
            f"{out}: holds {clashes[0]} (and {len(clashes) - 1} more figures); pass --force "
            "to replace them"
        )
        raise ReportError(msg)
    old = []
    if page.exists():
        old = report_references(page.read_text(encoding="utf-8", errors="replace"))

    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        msg = f"{out}: cannot create the report folder: {e.strerror or e}"
        raise ReportError(msg) from e
    drawn_for: Run | None = None
    for planned in figures:
        if drawn_for is not None and planned.run is not drawn_for and drawn_for.data is not None:
            drawn_for.data.release()  # its figures are drawn: forget its columns
        drawn_for = planned.run
        save_png(planned.draw(), out / planned.name)
        _log.debug("wrote %s", out / planned.name)
    for run in all_runs:
        if run.data is not None:
            run.data.release()
    extra = extra_sections(source, out, sections)
    text = render_page(source, kind, all_runs, sections)
    try:
        atomic_write_bytes(page, text.encode("utf-8"))
    except OSError as e:
        msg = f"{page}: cannot write the report: {e.strerror or e}"
        raise ReportError(msg) from e
    written = {f.name for f in figures} | {n for s in extra for b in s.blocks for n in report_references(b)}
    for name in old:  # figures of the replaced report that this one does not show
        stale = out / name
        if name not in written and Path(name).name == name and name.endswith(".png"):
            stale.unlink(missing_ok=True)
    return page


def figure_runs(runs: list[Run], named: Sequence[str] | None, source: Path) -> list[Run]:
    """The runs shown with their figures: all of a small study, else best, worst, baseline.

    ``named`` (``--runs``) adds runs, or is ``["all"]``. The baseline is the study's first
    run (in study.json's order).
    """
    ok = [r for r in runs if r.ok]
    names = [n for n in (named or ()) if n.strip()]
    if len(ok) <= ALL_FIGURES_UP_TO or [n.strip().lower() for n in names] == ["all"]:
        return ok
    ranked = ranked_runs(ok)
    chosen = [ranked[0], ranked[-1], ok[0]]
    for ident in names:
        run = match_run(ident.strip(), runs, source, option="--runs")
        if not run.ok:
            msg = f"--runs: run {run.folder.name} has no results (status {run.status})"
            raise ReportError(msg)
        chosen.append(run)
    return [r for r in runs if any(r is c for c in chosen)]  # in the study's order


def why_shown(run: Run, ranked: Sequence[Run], baseline: Run | None) -> str:
    reasons = []
    if ranked and run is ranked[0]:
        reasons.append("the best-ranked run")
    if ranked and run is ranked[-1]:
        reasons.append("the worst-ranked run")
    if run is baseline:
        reasons.append("the baseline (the study's first run)")
    return ", ".join(reasons) or "named with --runs"


def plan(
    source: Path,
    kind: str,
    runs: Sequence[Run],
    pairs: Sequence[Pair],
    step_study: bool = False,
    shown: Sequence[Run] | None = None,
) -> tuple[list[Section], list[PlannedFigure]]:
    """The report's sections and the figures they show (drawn afterwards)."""
    sections: list[Section] = []
    figures: list[PlannedFigure] = []
    owner: list[Run | None] = [None]  # the run whose section is being planned

    def figure(section: Section, name: str, draw: Callable[[], Figure], alt: str) -> None:
        figures.append(PlannedFigure(name, draw, alt, owner[0]))
        section.blocks.append(figure_html(name, alt))

    if kind == "analysis":
        return sections, figures
    rows, where = comparison_rows(source, kind, runs)
    sections.append(Section("Comparison", 2, [
        (
            '<p class="small">ranked by fuel delta, then total peak power (failed runs last); '
            f"from {html.escape(where)}; energies in kWh, powers in kW (peaks: P_peak over each "
            "probe's window T), fuel in kg</p>"
        ),
        comparison_html(rows),
    ]))
    ok = ranked_runs([r for r in runs if r.ok])  # bars in the table's order
    if ok:
        many = len(ok) > FEW_RUNS
        sec = Section("Overview: energy per domain and fuel" if many
                      else "Energy per domain and fuel delta", 2)
        figure(sec, "energy_fuel.png", lambda: figure_energy_fuel(ok),
               "energy per domain per run [kWh] and fuel per run [kg]" + (
                   ", stacked by cause, with the fuel delta marked"
                   if many and all(r.summary.get("fuel_breakdown") for r in ok) else ""))
        sections.append(sec)
    broken_down = [r for r in ok if r.summary.get("fuel_breakdown")]
    if broken_down and len(ok) <= FEW_RUNS:  # more runs: the overview stacks the same terms
        sec = Section("Fuel breakdown", 2)
        figure(sec, "fuel_breakdown.png", lambda: figure_fuel_breakdown(broken_down),
               "fuel per run [kg] stacked by cause: shaft off-take, bleed, ram drag, equipment weight")
        sections.append(sec)
    for i, pair in enumerate(pairs, 1):
        sections.append(pair_section(i, pair, figure, step_study))
    sections.append(Section("Loop statistics", 2, [
        (
            '<p class="small">Newton iterations of each algebraic loop per communication step '
            "and the largest residual over the run</p>"
        ),
        loop_table(runs),
    ]))
    cache: PhaseCache = {}
    shown = list(runs) if shown is None else list(shown)
    baseline = next((r for r in runs if r.ok), None)
    selective = len(shown) < sum(r.ok for r in runs)
    for run in runs:
        owner[0] = run
        with_figures = any(run is s for s in shown)
        sec = run_section(run, cache, figure, figures=with_figures)
        if selective and with_figures:
            sec.blocks.insert(1, f'<p class="small">shown with figures: '
                              f"{html.escape(why_shown(run, ok, baseline))}</p>")
        elif selective and run.ok:
            sec.blocks.insert(1, '<p class="small">table only; its figures: <code>vib report '
                              f"{html.escape(str(source))} --runs "
                              f"{html.escape(run.folder.name)}</code></p>")
        sections.append(sec)
    owner[0] = None
    return sections, figures


def pair_section(
    index: int, pair: Pair, figure: AddFigure, step_study: bool = False
) -> Section:
    sec = Section(f"Direct vs inverse model: {pair.direct.label} vs {pair.inverse.label}", 2)
    sec.blocks.append(
        f'<p class="small">paired: {html.escape(pair.how)}; errors are direct − inverse</p>'
    )
    probe = pair_probe(pair)
    if probe is None:
        sec.blocks.append('<p class="note">the two runs share no probe: no power comparison</p>')
        return sec
    try:
        numbers = pair_numbers(pair, probe)
    except ReportError as e:
        sec.blocks.append(f'<p class="error">{html.escape(str(e))}</p>')
        return sec
    head = ["probe", "E inverse [J]", "E direct [J]", "ΔE [J]", "ΔE [%]"]
    row = [probe, fmt(numbers.energy_inverse, 6), fmt(numbers.energy_direct, 6),
           fmt(numbers.energy_error, 4), fmt(numbers.energy_error_percent, 3)]
    sec.blocks.append(table(head, [row]))
    if numbers.actuators:
        sec.blocks.append(actuator_table(numbers.actuators))
    for actual, unit, err in numbers.tracking:
        biggest, rms = np.max(np.abs(err)), np.sqrt(np.mean(err**2))
        text = (
            f"tracking error of {actual} (demand − actual): max |e| = {fmt(biggest, 3)} "
            f"{unit}, RMS {fmt(rms, 3)} {unit}"
        )
        sec.blocks.append(f"<p>{html.escape(text)}</p>")
    if not numbers.tracking:
        sec.blocks.append(
            f'<p class="note">{html.escape(pair.direct.label)} records no '
            "<code>x_demand</code> / <code>x</code> pair: no tracking error</p>"
        )
    figure(sec, f"direct_vs_inverse_{index:02d}.png", lambda: figure_pair(pair, numbers),
           f"direct vs inverse: tracking error, power at {probe}, power and energy difference")
    if step_study:
        step_study_blocks(sec, index, pair, probe, figure)
    return sec


def run_section(run: Run, cache: PhaseCache, figure: AddFigure, *, figures: bool = True) -> Section:
    """A run's section: its criteria table, and (``figures``) its mission and probe figures."""
    sec = Section(f"Run {run.label}", 2)
    meta = f"architecture {run.architecture}, profile {run.profile}, folder {run.folder}"
    sec.blocks.append(f'<p class="small">{html.escape(meta)}</p>')
    if not run.ok:
        error = f"{run.status}: {run.error or 'no results'}"
        sec.blocks.append(f'<p class="error">{html.escape(error)}</p>')
        return sec
    assert run.data is not None
    if run.summary.get("description"):
        sec.blocks.append(f"<p>{html.escape(str(run.summary['description']))}</p>")
    sec.blocks.append(criteria_table(run))
    if not figures:
        return sec
    phases, note = load_phases(run, cache)
    if note:
        sec.blocks.append(f'<p class="note">{html.escape(note)}</p>')
    probes = run.summary.get("probes") or {}
    criteria = run.summary.get("criteria") or {}
    try:
        panels = domain_signals(run)
        # the columns of every figure of the run in one read; a missing one is reported here
        run.data.read([s for _, signals, _ in panels for s in signals])
    except (ReportError, KeyError) as e:
        text = str(e) if isinstance(e, ReportError) else f"{run.folder / 'summary.json'}: no probe {e}"
        sec.blocks.append(f'<p class="error">{html.escape(text)}</p>')
    else:
        if run.summary.get("domains"):
            figure(sec, f"{run.key}-domains.png", partial(figure_domains, run, phases),
                   f"{run.label}: non-propulsive power per domain, flight phases shaded")
    for probe, meta_p in probes.items():
        if probe not in criteria:
            continue
        if meta_p["signal"] not in run.data:
            text = f"{run.label}: probe {probe}: no column {meta_p['signal']} in the time series"
            sec.blocks.append(f'<p class="error">{html.escape(text)}</p>')
            continue
        if no_flow(run.column(meta_p["signal"])):
            text = (f"{probe} ({meta_p['signal']}, {meta_p.get('domain', '')}): no flow; "
                    "|P| ≤ 1 µW over the whole run, nothing to plot")
            sec.blocks.append(f'<p class="noflow">{html.escape(text)}</p>')
            continue
        figure(sec, f"{run.key}-{slug(probe)}.png",
               partial(figure_criteria, run, probe, phases),
               f"{run.label}: {probe}: P, P_f (T = {criteria[probe]['window_s']:g} s), P_avg, "
               "P_peak and the running peak (seed Fig. 11)")
    return sec


def extra_sections(source: Path, fig_dir: Path, sections: list[Section]) -> list[Section]:
    """Add the sections of :data:`EXTRA_SECTIONS` whose files ``source`` holds; return them.

    Each module is imported only then (it may not be installed with this vib; a missing
    module or a failing section is stated in the section, the report is still written).
    They go before the per-run sections, after the cross-run ones.
    """
    at = next((i for i, s in enumerate(sections) if s.title.startswith("Run ")), len(sections))
    added = []
    for files, module, title in EXTRA_SECTIONS:
        if not any((source / f).is_file() for f in files):
            continue
        sec = Section(title, 2)
        try:
            # lazy: imported only for a folder that holds its file (optional analyses)
            fragment = importlib.import_module(module).html_section(source, fig_dir)
        except ImportError as e:
            sec.blocks.append(f'<p class="error">{html.escape(f"{module} is not available: {e}")}</p>')
        except VibError as e:
            sec.blocks.append(f'<p class="error">{html.escape(str(e))}</p>')
        else:
            sec.blocks.append(str(fragment))
        sections.insert(at, sec)
        added.append(sec)
        at += 1
    return added
