"""The report's HTML: tables, figure blocks, the contents and the page (no scripts, no URLs)."""

from __future__ import annotations

import html
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np

from vib import __version__
from vib.htmlparts import table
from vib.report.data import (
    DOMAINS,
    J_PER_KWH,
    SLOT_WORD,
    ActuatorEnergy,
    Run,
    column_texts,
    fmt,
    rank_key,
)


@dataclass
class Section:
    """Part of the HTML: a heading, HTML blocks (figures are drawn later)."""

    title: str
    level: int
    blocks: list[str] = field(default_factory=list)


CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto;
       max-width: 1320px; padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.5em; }
h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; margin-top: 2em; }
table { border-collapse: collapse; font-size: 0.8em; margin: 0.6em 0; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; vertical-align: top; }
th { background: #f0f0f0; font-weight: 600; }
td.n, th.n { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.scroll { overflow-x: auto; max-width: 100%; }
.comparison td:first-child, .comparison th:first-child { text-align: right; }
.comparison tr:nth-child(even) td { background: #fafafa; }
nav.contents { font-size: 0.85em; margin: 0.4em 0 0.8em; }
nav.contents ul { display: inline; padding: 0; margin: 0 0 0 0.4em; }
nav.contents li { display: inline; }
nav.contents details { display: inline-block; vertical-align: top; }
nav.contents li + li::before { content: " · "; color: #999; }
details > summary { cursor: pointer; font-size: 0.85em; color: #1f4e79; margin: 0.4em 0; }
.noflow { font-size: 0.85em; color: #555; border: 1px dashed #ccc; padding: 0.4em 0.8em; }
.note { color: #6a4d00; background: #fff6dc; padding: 0.3em 0.6em; }
.error { color: #8b0000; background: #fde8e8; padding: 0.3em 0.6em; white-space: pre-wrap; }
figure { margin: 0.8em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.8em; color: #555; } .small { font-size: 0.8em; color: #555; }
"""

def strip_slots(architecture: str, choice: Mapping[str, str]) -> str:
    """The architecture name without the ``slot=value`` words the slot columns show."""
    words = [w for w in architecture.split() if w not in {f"{k}={v}" for k, v in choice.items()}]
    return " ".join(words)


def with_slots(row: Mapping[str, Any]) -> Mapping[str, Any]:
    """The row with ``slot:`` keys read from a design point's name when it has none.

    A design space's runs are named ``slot=variant ...`` (vib.study); the runs' summaries
    (a study without comparison.csv) do not carry the slots, the name does.
    """
    if any(str(k).startswith("slot:") for k in row):
        return row
    words = str(row.get("architecture", "")).split()
    found = [SLOT_WORD.match(w) for w in words]
    if not words or not all(found):
        return row
    return {**row, **{f"slot:{m.group(1)}": m.group(2) for m in found if m}}


LONG_TABLE = 12  # more rows than this: the top runs in a short table, the rest folded


def comparison_html(rows: Sequence[Mapping[str, Any]]) -> str:
    """The ranked comparison table: the ranking key first, in kg, kW and kWh.

    The columns lead with what the ranking reads (rank, architecture, fuel delta in kg and
    %, total peak power), then the total and per-domain energies and powers, the per-probe
    peaks, and the run's profile, parameters and status. A design space's slot columns stand
    for the architecture (its name is the same ``slot=value`` words). Numbers are
    right-aligned, each column with one number of decimals. More than ``LONG_TABLE`` runs:
    the first ten are shown with the leading columns, and the whole table is folded below.
    """
    ranked = [with_slots(r) for r in sorted(rows, key=rank_key)]
    keys = {k for r in ranked for k in r}
    slots = sorted(k for k in keys if k.startswith("slot:"))
    domains = [d for d in DOMAINS if f"{d}_energy_J" in keys]
    peaks = sorted(k for k in keys if k.startswith("peak:"))
    params = any(r.get("parameters") for r in rows)
    profiles = len({str(r.get("profile", "")) for r in rows}) > 1
    names = [
        strip_slots(str(r.get("architecture", "")), {k[5:]: str(r.get(k) or "") for k in slots})
        for r in ranked
    ]
    show_name = not slots or any(names)
    lead: list[tuple[str, str, float]] = [  # (header, key, scale to the shown unit)
        ("fuel Δ [kg]", "fuel_delta_kg", 1.0), ("fuel Δ [%]", "fuel_delta_percent", 1.0),
        ("total peak [kW]", "total_peak_W", 1e-3),
    ]
    rest: list[tuple[str, str, float]] = [
        ("total E [kWh]", "total_energy_J", 1 / J_PER_KWH),
        ("total avg [kW]", "total_average_W", 1e-3),
    ]
    for d in domains:
        rest += [(f"{d} E [kWh]", f"{d}_energy_J", 1 / J_PER_KWH),
                 (f"{d} avg [kW]", f"{d}_average_W", 1e-3),
                 (f"{d} peak [kW]", f"{d}_peak_W", 1e-3)]
    rest += [(f"peak {k[5:].removesuffix('_W')} [kW]", k, 1e-3) for k in peaks]
    numeric = lead + rest
    texts = {
        key: column_texts([None if r.get(key) is None else float(r[key]) * f for r in ranked])
        for _, key, f in numeric
    }
    head = ["rank", *(["architecture"] if show_name else []),
            *(k.removeprefix("slot:") for k in slots), *(h for h, _, _ in numeric),
            *(["profile"] if profiles or not slots else []),
            *(["parameters"] if params else []), "status"]
    body = []
    for i, (r, name) in enumerate(zip(ranked, names, strict=True)):
        ok = r.get("status") == "ok"
        cells = [str(i + 1) if ok else "-", *([name] if show_name else [])]
        cells += [str(r.get(k) or "") for k in slots]
        cells += [texts[key][i] for _, key, _ in numeric]
        if profiles or not slots:
            cells.append(str(r.get("profile", "")))
        if params:
            cells.append(str(r.get("parameters") or ""))
        error = str(r.get("error") or "").strip().splitlines()
        first = error[0] if error else ""
        more = " …" if len(error) > 1 or len(first) > 160 else ""
        cells.append("ok" if ok else f"failed: {first[:160]}{more}")
        body.append(cells)
    if len(body) <= LONG_TABLE:
        return table(head, body, cls="comparison")
    n_lead = 1 + show_name + len(slots) + len(lead)
    short = table(head[:n_lead], [c[:n_lead] for c in body[:10]], cls="comparison")
    return (
        f"{short}\n<details><summary>all {len(body)} runs, all {len(head)} columns"
        f"</summary>\n{table(head, body, cls='comparison')}\n</details>"
    )


def criteria_table(run: Run) -> str:
    head = ["probe", "signal", "domain", "E [kWh]", "P_avg [kW]", "P_peak [kW]", "at t [s]",
            "T [s]", "in total"]
    rows = []
    probes = run.summary.get("probes") or {}
    for name, c in (run.summary.get("criteria") or {}).items():
        meta = probes.get(name) or {}
        rows.append([name, str(meta.get("signal", "")), str(c.get("domain", "")),
                     fmt(c["energy_J"] / J_PER_KWH), fmt(c["average_W"] / 1e3),
                     fmt(c["peak_W"] / 1e3), fmt(c["peak_time_s"], 6), fmt(c["window_s"]),
                     "yes" if meta.get("total", True) else "no"])
    for domain, c in (run.summary.get("domains") or {}).items():
        rows.append([f"domain {domain}", " + ".join(c["probes"]), domain,
                     fmt(c["energy_J"] / J_PER_KWH), fmt(c["average_W"] / 1e3),
                     fmt(c["peak_W"] / 1e3), fmt(c["peak_time_s"], 6), fmt(c["window_s"]), ""])
    total = run.summary.get("total")
    if total:
        rows.append(["total", " + ".join(total["probes"]), "",
                     fmt(total["energy_J"] / J_PER_KWH), fmt(total["average_W"] / 1e3),
                     fmt(total["peak_W"] / 1e3), fmt(total["peak_time_s"], 6),
                     fmt(total["window_s"]), ""])
    text = table(head, rows)
    fuel = run.summary.get("fuel")
    if fuel:
        pct = fuel.get("delta_percent")
        base = fuel.get("baseline_kg")
        share = f" = {fmt(pct)} % of the baseline {fmt(base)} kg" if pct is not None else ""
        text += f"<p>fuel delta: {fmt(fuel['delta_kg'])} kg{share}</p>"
    return text


def loop_table(runs: Sequence[Run]) -> str:
    head = ["run", "loop", "components", "mean iterations / step", "max iterations / step",
            "max residual", "steps", "max node residual"]
    rows = []
    for r in runs:
        if not r.ok:
            continue
        nodes = r.summary.get("nodes") or {}
        worst = max(nodes.items(), key=lambda kv: kv[1].get("max_residual", 0.0), default=None)
        node_text = f"{fmt(worst[1]['max_residual'], 3)} ({worst[0]})" if worst else ""
        steps = str((r.summary.get("run") or {}).get("steps", ""))
        loops = r.summary.get("loops") or {}
        if not loops:
            rows.append([r.label, "no algebraic loop", "", "", "", "", steps, node_text])
        for name, stats in loops.items():
            short, _, members = name.partition(": ")
            rows.append([r.label, short, members.replace(" <-> ", ", "),
                         fmt(stats.get("mean_iterations"), 3),
                         str(stats.get("max_iterations", "")),
                         fmt(stats.get("max_residual"), 3), steps, node_text])
    return table(head, rows)


def actuator_how(a: ActuatorEnergy) -> str:
    return "own E_el" if a.own else "∫P_el dt (trapezoid)"


def actuator_table(actuators: Sequence[tuple[ActuatorEnergy, ActuatorEnergy]]) -> str:
    head = ["actuator", "E_el inverse [J]", "E_el direct [J]", "ΔE_el [%]",
            "ΔE_el, both trapezoid [%]"]
    rows = []
    for a_inv, a_dir in actuators:
        d = 100.0 * (a_dir.energy - a_inv.energy) / a_inv.energy if a_inv.energy else np.nan
        d_trap = (100.0 * (a_dir.trapezoid - a_inv.trapezoid) / a_inv.trapezoid
                  if a_inv.trapezoid else np.nan)
        rows.append([a_inv.component, f"{fmt(a_inv.energy, 6)} ({actuator_how(a_inv)})",
                     f"{fmt(a_dir.energy, 6)} ({actuator_how(a_dir)})", fmt(d, 3), fmt(d_trap, 3)])
    note = (
        '<p class="small">actuator electrical energy: each model\'s own integral where it has '
        "one (E_el integrated inside the FMU at its internal step), else the trapezoid of its "
        "sampled P_el; the last column integrates both sampled powers: the direct model's "
        "P_el is sampled at its controller's current kicks (each demand step on the grid) "
        "and the trapezoid stretches them over the step</p>"
    )
    return note + table(head, rows)


class _References(HTMLParser):
    """Collect every src/href attribute of an HTML page."""

    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.links += [v for k, v in attrs if k in ("src", "href") and v]


def report_references(page: str) -> list[str]:
    """Every ``src`` and ``href`` value of an HTML page (to check a report's links)."""
    parser = _References()
    parser.feed(page)
    return parser.links


FOLDED_RUNS = 6  # more run sections than this: their contents entries are folded


def section_anchors(sections: Sequence[Section]) -> list[str]:
    """A unique ``id`` per section, from its title (``sec-comparison``, ``sec-run-x-2``)."""
    seen: set[str] = set()
    out = []
    for s in sections:
        base = "sec-" + (re.sub(r"[^a-z0-9]+", "-", s.title.lower()).strip("-") or "section")
        anchor, n = base, 1
        while anchor in seen:
            n += 1
            anchor = f"{base}-{n}"
        seen.add(anchor)
        out.append(anchor)
    return out


def render_page(source: Path, kind: str, runs: Sequence[Run], sections: Sequence[Section]) -> str:
    title = f"vib report: {source.resolve().name}"
    intro = (
        f"{kind} folder {source.resolve()}; {len(runs)} run(s), {sum(r.ok for r in runs)} with "
        f"results; vib {__version__}. Power is positive when drawn from upstream (load "
        "convention). Criteria (seed §4): P_avg = E(te)/(te − t0), "
        "P_f(t) = (E(t) − E(t − T))/T, P_peak = max of P_f over [t0 + T, te]."
    )
    anchors = section_anchors(sections)

    def items(pairs: Sequence[tuple[Section, str]]) -> str:
        return "".join(f'<li><a href="#{a}">{html.escape(s.title)}</a></li>' for s, a in pairs)

    named = list(zip(sections, anchors, strict=True))
    per_run = [(s, a) for s, a in named if s.title.startswith("Run ")]
    contents = items([(s, a) for s, a in named if not s.title.startswith("Run ")])
    if len(per_run) > FOLDED_RUNS:  # many runs: their links folded, the table stays on screen
        contents += (f'<li><details><summary>{len(per_run)} runs</summary><ul>'
                     f"{items(per_run)}</ul></details></li>")
    else:
        contents += items(per_run)
    lines = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(title)}</title>",
        f"<style>{CSS}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f'<p class="small">{html.escape(intro)}</p>',
        f'<nav class="contents"><span>Contents:</span><ul>{contents}</ul></nav>',
    ]
    for s, a in zip(sections, anchors, strict=True):
        lines.append(f'<section id="{a}">')
        lines.append(f"<h{s.level}>{html.escape(s.title)}</h{s.level}>")
        lines += s.blocks
        lines.append("</section>")
    lines.append("</body></html>")
    return "\n".join(lines) + "\n"
