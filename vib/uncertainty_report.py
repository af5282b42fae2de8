"""Report section of an uncertainty study: distributions, ranking changes, Sobol indices.

Reads what :mod:`vib.uncertainty` wrote into a study folder (``uncertainty.json``,
``sensitivity.json``) and returns an HTML fragment for the study report:

- box plots of the main criteria (fuel delta, total peak power, equipment weight when it
  varies) per architecture and profile; the box spans the quartiles, the whiskers the 5 % and
  95 % quantiles that ``uncertainty.csv`` reports, the line is the median, the diamond the mean;
- the distribution table (median [5 %, 95 %], mean) and the ranking-change table;
- with the Saltelli design, a bar chart of the first-order (S1) and total (ST) Sobol indices
  of the fuel delta to each input, with their bootstrap confidence intervals.

Figures are drawn with matplotlib's object-oriented API on the Agg canvas and written
atomically as PNG (no timestamps in the file, so the same study gives the same bytes).
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vib.errors import ReportError
from vib.htmlparts import figure_html, save_png, table

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["html_section"]

#: criterion -> (label, scale from SI) of the box plots, in this order
BOX_CRITERIA = {
    "fuel_delta_kg": ("fuel Δ [kg]", 1.0),
    "total_peak_W": ("total peak [kW]", 1e-3),
    "weight_kg": ("equipment weight [kg]", 1.0),
}


def html_section(out_dir: Path, fig_dir: Path, *, href_prefix: str = "") -> str:
    """The uncertainty section of a study folder's report, or ``""`` without one.

    Parameters
    ----------
    out_dir
        The study folder (holds ``uncertainty.json`` and, for the Saltelli design,
        ``sensitivity.json``).
    fig_dir
        Where the PNG figures are written (created if needed).
    href_prefix
        Prefix of the figures' ``src`` attributes: ``""`` when the HTML page is written
        into ``fig_dir``, else the path from the page to ``fig_dir`` ending in ``/``.

    Raises
    ------
    ReportError
        An unreadable ``uncertainty.json`` / ``sensitivity.json``, a figure that cannot be
        written.
    """
    out_dir, fig_dir = Path(out_dir), Path(fig_dir)
    doc = _read(out_dir / "uncertainty.json")
    if doc is None:
        return ""
    sens = _read(out_dir / "sensitivity.json")
    parts = ['<section id="uncertainty">', "<h2>Uncertainty and robustness</h2>", _design_html(doc)]
    series = _series(doc)
    criteria = [c for c in BOX_CRITERIA if _varies(series, c)]
    if criteria:
        name = "uncertainty_boxes.png"
        save_png(_figure_boxes(series, criteria), fig_dir / name)
        parts.append(figure_html(href_prefix + name, "Distribution per architecture and profile (box: quartiles, "
                                               "whiskers: 5 % and 95 %, line: median, diamond: mean)"))
    parts.append(_stats_html(doc))
    parts.append(_ranking_html(doc))
    if sens is not None:
        fuel = [s for s in sens.get("indices", []) if s["criterion"] == "fuel_delta_kg" and s.get("S1") is not None]
        if fuel:
            name = "uncertainty_sobol.png"
            save_png(_figure_sobol(fuel), fig_dir / name)
            conf = round(100 * fuel[0]["confidence"])
            parts.append(figure_html(href_prefix + name, f"Sobol indices of the fuel Δ (Saltelli 2010 S1, Jansen ST) with "
                                                   f"{conf} % bootstrap intervals"))
            parts.append(_sobol_html(fuel))
    parts.append("</section>")
    return "\n".join(parts) + "\n"


def _read(path: Path) -> dict[str, Any] | None:
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        msg = f"{path}: cannot read: {e}"
        raise ReportError(msg) from e
    if not isinstance(data, dict):
        msg = f"{path}: expected a JSON object"
        raise ReportError(msg)
    return data


def _series(doc: Mapping[str, Any]) -> dict[tuple[str, str], dict[str, list[float]]]:
    """(architecture, profile) -> criterion -> values over the distribution rows."""
    roles = {"sample", "A", "B"}
    out: dict[tuple[str, str], dict[str, list[float]]] = {}
    for a in doc["architectures"]:
        for p in doc["profiles"]:
            out[(a, p)] = {}
    for c in doc["cells"]:
        if c["status"] != "ok" or c["role"] not in roles:
            continue
        d = out.setdefault((c["architecture"], c["profile"]), {})
        for k, v in c["criteria"].items():
            d.setdefault(k, []).append(float(v))
    return out


def _varies(series: Mapping[tuple[str, str], Mapping[str, Sequence[float]]], criterion: str) -> bool:
    values = [v for s in series.values() for v in s.get(criterion, [])]
    return len(values) > 0 and (criterion != "weight_kg" or max(values) > min(values))


def _new_figure(width: float, height: float) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def _figure_boxes(series: Mapping[tuple[str, str], Mapping[str, Sequence[float]]], criteria: Sequence[str]) -> Figure:
    keys = [k for k in series if any(series[k].get(c) for c in criteria)]
    profiles = sorted({p for _a, p in keys})
    labels = [a if len(profiles) == 1 else f"{a}\n{p}" for a, p in keys]
    width = max(6.0, 1.2 * len(keys) + 2.0)
    fig = _new_figure(min(width, 14.0), 3.2 * len(criteria))
    axes = fig.subplots(len(criteria), 1, squeeze=False)[:, 0]
    for ax, criterion in zip(axes, criteria, strict=True):
        label, scale = BOX_CRITERIA[criterion]
        data = [np.asarray(series[k].get(criterion, [math.nan]), dtype=float) * scale for k in keys]
        ax.boxplot(data, whis=(5, 95), showmeans=True, showfliers=True,
                   meanprops={"marker": "D", "markerfacecolor": "white", "markeredgecolor": "black", "markersize": 5})
        ax.set_xticks(range(1, len(keys) + 1), labels, fontsize=8)
        ax.set_ylabel(label, fontsize=9)
        ax.grid(axis="y", alpha=0.3)
        ax.tick_params(axis="y", labelsize=8)
    return fig


def _figure_sobol(indices: Sequence[Mapping[str, Any]]) -> Figure:
    fig = _new_figure(8.0, 2.6 * len(indices) + 0.4)
    axes = fig.subplots(len(indices), 1, squeeze=False)[:, 0]
    for ax, s in zip(axes, indices, strict=True):
        names = list(s["inputs"])
        x = np.arange(len(names), dtype=float)
        for offset, key, color in ((-0.2, "S1", "#4878d0"), (0.2, "ST", "#ee854a")):
            values = np.asarray(s[key], dtype=float)
            ci = np.asarray(s[f"{key}_ci"], dtype=float)
            err = np.vstack([values - ci[:, 0], ci[:, 1] - values]).clip(min=0.0)
            ax.bar(x + offset, values, width=0.4, color=color, label=key, yerr=err, capsize=3)
        ax.set_xticks(x, names, fontsize=8)
        ax.axhline(0.0, color="black", linewidth=0.6)
        ax.set_ylabel("Sobol index", fontsize=9)
        ax.set_title(f"{s['architecture']} x {s['profile']} (N = {s['n']})", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    return fig


def _design_html(doc: Mapping[str, Any]) -> str:
    d = doc["design"]
    text = (f"<p>{html.escape(d['method'])} design, seed {d['seed']}, N = {d['n']} ({d['rows']} parameter sets), "
            f"{len(doc['architectures'])} architecture(s) x {len(doc['profiles'])} profile(s): "
            f"{doc['runs']} study runs, {doc['failed_cells']} failed cell(s).</p>")
    rows = [[u["name"], u["spelling"], ", ".join((f"{t['architecture']}: " if t["architecture"] else "") + t["parameter"]
                                                  for t in u["targets"])] for u in d["inputs"]]
    return text + "\n" + table(["input", "distribution", "parameters"], rows)


def _fmt(v: float, scale: float) -> str:
    return format(v * scale, ".4g")


def _stats_html(doc: Mapping[str, Any]) -> str:
    scales = {"fuel_delta_kg": ("fuel Δ [kg]", 1.0), "total_peak_W": ("total peak [kW]", 1e-3),
              "total_energy_J": ("total energy [kWh]", 1 / 3.6e6), "weight_kg": ("equipment [kg]", 1.0)}
    rows = []
    for s in doc["statistics"]:
        if s["criterion"] in scales:
            label, scale = scales[s["criterion"]]
            rows.append([s["architecture"], s["profile"], label, _fmt(s["median"], scale),
                         f"[{_fmt(s['p05'], scale)}, {_fmt(s['p95'], scale)}]", _fmt(s["mean"], scale), str(s["n"])])
    return "<h3>Distributions</h3>\n" + table(["architecture", "profile", "criterion", "median", "5 % to 95 %", "mean", "n"], rows)


def _ranking_html(doc: Mapping[str, Any]) -> str:
    parts = ["<h3>Ranking by fuel Δ</h3>",
             ("<p>Reference: the architectures sorted by their median fuel Δ; a scenario (profile and "
             "parameter set) changes the ranking when its own order differs from the reference.</p>")]
    rows = []
    for group, r in doc["ranking"].items():
        if r["change_frequency"] is None:
            continue
        for a in r["reference"]:
            info = r["architectures"][a]
            counts = ", ".join(f"{k}: {v}" for k, v in info["rank_counts"].items())
            rows.append([group, str(info["reference_rank"]), a, format(info["median_fuel_delta_kg"], ".4g"),
                         f"{100 * info['best_frequency']:.1f} %", f"{100 * info['rank_change_frequency']:.1f} %",
                         counts, f"{100 * r['change_frequency']:.1f} % of {r['scenarios']}"])
    parts.append(table(["profile", "reference rank", "architecture", "median fuel Δ [kg]", "ranked first",
                         "rank differs", "rank counts", "ranking differs"], rows))
    return "\n".join(parts)


def _sobol_html(indices: Sequence[Mapping[str, Any]]) -> str:
    rows = []
    for s in indices:
        for i, name in enumerate(s["inputs"]):
            rows.append([s["architecture"], s["profile"], name,
                         f"{s['S1'][i]:.3f} [{s['S1_ci'][i][0]:.3f}, {s['S1_ci'][i][1]:.3f}]",
                         f"{s['ST'][i]:.3f} [{s['ST_ci'][i][0]:.3f}, {s['ST_ci'][i][1]:.3f}]"])
    return table(["architecture", "profile", "input", "S1 [CI]", "ST [CI]"], rows)
