"""The report's optimisation section: chosen design, convergence history, Pareto front.

Reads an optimisation folder's ``optimization.json`` (:mod:`vib.optimize`) and returns an
HTML fragment for ``vib report``'s page; its figures are PNGs drawn with matplotlib's
object-oriented API (no pyplot, no display: the Agg canvas) and written atomically into the
report folder, referenced by file name (the page lives in that folder, as vib report's do).
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from vib.errors import VibError
from vib.htmlparts import figure_html, save_png, table

__all__ = ["CONVERGENCE_PNG", "PARETO_PNG", "html_section"]

CONVERGENCE_PNG = "optimization_convergence.png"
PARETO_PNG = "optimization_pareto.png"

#: Display scale of stored units (SI except %): unit -> (factor, display unit).
_DISPLAY = {"W": (1e-3, "kW"), "J": (1 / 3.6e6, "kWh")}


def _display(unit: str) -> tuple[float, str]:
    return _DISPLAY.get(unit, (1.0, unit))


def _label(text: str, unit: str) -> str:
    shown = _display(unit)[1]
    return f"{text} [{shown}]" if shown and shown != "1" else text


def _num(value: Any, unit: str = "") -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    if isinstance(value, int):
        return str(value)
    scale, _ = _display(unit)
    return f"{value * scale:.6g}"


def _architecture(entry: Mapping[str, Any], slots: Sequence[str], fixed: Mapping[str, str]) -> str:
    """The architecture a design is: its varied slots' variants (the fixed slots are the same
    for every design: the section's text names them), or '-' when no slot is varied."""
    del fixed
    design = entry["design"]
    return " ".join(f"{s}={design[s]}" for s in slots) or "-"


def html_section(out_dir: Path, fig_dir: Path) -> str:
    """The optimisation section of a report for the optimisation folder ``out_dir``.

    Writes ``optimization_convergence.png`` (and, with several objectives,
    ``optimization_pareto.png``) into ``fig_dir`` and returns an HTML fragment (``<h2>``,
    tables, ``<figure>``s whose ``img src`` is the PNG's file name) to place in a page in
    ``fig_dir``. Returns ``""`` when ``out_dir`` holds no ``optimization.json``.

    Raises
    ------
    VibError
        ``optimization.json`` cannot be read, or a figure cannot be written.
    """
    path = Path(out_dir) / "optimization.json"
    if not path.is_file():
        return ""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as e:
        msg = f"{path}: cannot read the optimisation: {e}"
        raise VibError(msg) from None
    variables = data["variables"]
    objectives = data["objectives"]
    constraints = data.get("constraints") or []
    history = data["history"]
    slots = [v["name"] for v in variables if v["kind"] == "slot"]
    fixed = data.get("fixed_slots") or {}
    multi = len(objectives) > 1
    chosen = list(data.get("pareto") or []) if multi else ([data["best"]] if data.get("best") else [])

    blocks = ["<h2>Optimisation</h2>"]
    algorithm = data["algorithm"]
    what = data.get("space") or data.get("manifest")
    failed = sum(h["status"] == "failed" for h in history)
    infeasible = sum(h["status"] == "ok" and not h.get("feasible") for h in history)
    blocks.append(
        f'<p class="small">{html.escape(algorithm["name"])} (population {algorithm["population"]}, seed '
        f'{algorithm["seed"]}) on {html.escape(str(what))}: {data["evaluations"]} evaluations, '
        f'{data["distinct_runs"]} distinct runs, {data["feasible_evaluations"]} feasible, {infeasible} '
        f'violating a constraint, {failed} failed; stopped: {html.escape(str(data["stopped"]))}</p>')
    goal = ", ".join(f'{o["sense"]} {o["key"]}' for o in objectives)
    if fixed:
        blocks.append(f"<p>Fixed slots: {html.escape(', '.join(f'{k}={v}' for k, v in fixed.items()))}</p>")
    blocks.append(f"<p>Objective{'s' if multi else ''}: {html.escape(goal)}"
                  + (f"; subject to {html.escape('; '.join(c['text'] for c in constraints))}" if constraints else "")
                  + "</p>")
    if not chosen:
        blocks.append('<p class="error">No feasible design was found.</p>')
    else:
        head = ["architecture"] if slots else []
        head += [v["name"] + (f' [{v["unit"]}]' if v.get("unit") and v["unit"] != "1" else "")
                 for v in variables if v["kind"] != "slot"]
        head += [_label(f'{o["sense"]} {o["key"]}', o["unit"]) for o in objectives]
        head += [_label(c["key"], c["unit"]) for c in constraints] + ["run"]
        rows = []
        for h in chosen:
            row = [_architecture(h, slots, fixed)] if slots else []
            row += [_num(h["design"][v["name"]]) for v in variables if v["kind"] != "slot"]
            row += [_num(x, o["unit"]) for x, o in zip(h["objectives"], objectives, strict=True)]
            row += [_num(x, c["unit"]) for x, c in zip(h.get("constraints") or [], constraints, strict=True)]
            row.append(h["run_id"][:12])
            rows.append(row)
        title = f"Pareto set ({len(chosen)} designs)" if multi else "Chosen design"
        blocks.append(f"<h3>{title}</h3>")
        blocks.append(table(head, rows))
    fig_dir = Path(fig_dir)
    save_png(_convergence(history, objectives), fig_dir / CONVERGENCE_PNG)
    blocks.append(figure_html(CONVERGENCE_PNG, "convergence: each evaluation's objective and the best feasible so far"))
    if multi:
        save_png(_pareto(history, chosen, objectives, slots, fixed), fig_dir / PARETO_PNG)
        blocks.append(figure_html(PARETO_PNG, f"Pareto front of {objectives[0]['key']} and {objectives[1]['key']}, "
                              "labelled by architecture; grey: the other feasible evaluations"))
    return "\n".join(blocks) + "\n"


def _convergence(history: Sequence[Mapping[str, Any]], objectives: Sequence[Mapping[str, Any]]) -> Any:
    """One panel per objective: feasible evaluations (dots), violating ones (crosses), failed
    ones (ticks at the bottom), and the best feasible value so far (step line)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.0, 2.6 * len(objectives) + 0.6), dpi=110, layout="constrained")
    axes = fig.subplots(len(objectives), 1, sharex=True, squeeze=False)[:, 0]
    for k, (ax, o) in enumerate(zip(axes, objectives, strict=True)):
        scale, _ = _display(o["unit"])
        sign = -1.0 if o["sense"] == "max" else 1.0
        ok = [(h["evaluation"], h["objectives"][k] * scale) for h in history if h["status"] == "ok" and h.get("feasible")]
        bad = [(h["evaluation"], h["objectives"][k] * scale) for h in history if h["status"] == "ok" and not h.get("feasible")]
        failed = [h["evaluation"] for h in history if h["status"] != "ok"]
        if ok:
            ax.plot(*zip(*ok, strict=True), "o", ms=3.5, color="tab:blue", label="feasible")
        if bad:
            ax.plot(*zip(*bad, strict=True), "x", ms=4, color="tab:red", label="violates a constraint")
        if failed:
            ax.plot(failed, [0.0] * len(failed), "|", ms=8, color="0.4", transform=ax.get_xaxis_transform(),
                    label="failed / infeasible combination")
        best, xs, ys = math.inf, [], []
        for h in history:
            if h["status"] == "ok" and h.get("feasible") and sign * h["objectives"][k] < best:
                best = sign * h["objectives"][k]
            if math.isfinite(best):
                xs.append(h["evaluation"])
                ys.append(sign * best * scale)
        if xs:
            ax.step(xs, ys, where="post", color="black", lw=1.2, label="best feasible so far")
        polish = [h["evaluation"] for h in history if h.get("phase") == "polish"]
        if polish:
            ax.axvspan(min(polish) - 0.5, max(polish) + 0.5, color="0.92", zorder=0, label="compass-search polish")
        ax.set_ylabel(_label(o["key"], o["unit"]), fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, lw=0.3)
        if k == 0:
            ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("evaluation", fontsize=8)
    return fig


def _pareto(history: Sequence[Mapping[str, Any]], chosen: Sequence[Mapping[str, Any]],
            objectives: Sequence[Mapping[str, Any]], slots: Sequence[str], fixed: Mapping[str, str]) -> Any:
    """The first two objectives: every feasible evaluation in grey, the Pareto set coloured and
    labelled by architecture, joined in the order of the first objective."""
    from matplotlib.figure import Figure

    sx, sy = _display(objectives[0]["unit"])[0], _display(objectives[1]["unit"])[0]
    fig = Figure(figsize=(8.0, 5.6), dpi=110, layout="constrained")
    ax = fig.subplots()
    others = [(h["objectives"][0] * sx, h["objectives"][1] * sy) for h in history if h["status"] == "ok" and h.get("feasible")]
    if others:
        ax.plot(*zip(*others, strict=True), "o", ms=3, color="0.75", label="feasible evaluations")
    points = sorted(chosen, key=lambda h: h["objectives"][0])
    if points:
        ax.plot([h["objectives"][0] * sx for h in points], [h["objectives"][1] * sy for h in points], "-", lw=0.8,
                color="0.3")
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for h in points:
        groups.setdefault(_architecture(h, slots, fixed), []).append(h)
    colors = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive"]
    for i, (arch, members) in enumerate(groups.items()):
        ax.plot([h["objectives"][0] * sx for h in members], [h["objectives"][1] * sy for h in members], "o", ms=6,
                color=colors[i % len(colors)], label=f"Pareto: {arch}" if arch != "-" else "Pareto set")
        if arch != "-" and len(points) <= 12:
            for h in members:
                ax.annotate(arch, (h["objectives"][0] * sx, h["objectives"][1] * sy), xytext=(4, 4),
                            textcoords="offset points", fontsize=6)
    ax.set_xlabel(_label(f'{objectives[0]["sense"]} {objectives[0]["key"]}', objectives[0]["unit"]), fontsize=8)
    ax.set_ylabel(_label(f'{objectives[1]["sense"]} {objectives[1]["key"]}', objectives[1]["unit"]), fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    if len(objectives) > 2:
        ax.set_title(f"first two of {len(objectives)} objectives", fontsize=8)
    return fig
