"""The report's figures: matplotlib's object-oriented API on the Agg canvas.

No pyplot and no global backend switch: every figure is a :class:`matplotlib.figure.Figure`
with its own :class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`, saved as PNG by
:func:`save_png` and cleared (nothing keeps a drawn figure alive). Long series are drawn
as a min/max envelope per pixel column of the axes (:func:`envelope`), so every peak stays
visible while a 57 001-point mission is drawn with about two points per pixel; the criteria
are always computed from every sample.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from vib.criteria import energy_curve, filtered_power, running_peak
from vib.report.data import (
    DOMAINS,
    SLOT_WORD,
    FloatArray,
    Pair,
    PairNumbers,
    Run,
    column_texts,
    domain_powers,
    energy_kwh,
    no_flow,
    short_label,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure

    from vib.profile import Phase

DPI = 100
MAX_POINTS = 20000  # per line at most; longer series are drawn as a min/max envelope per bin
DOMAIN_COLOURS = {
    "electric": "#1f77b4",
    "mechanical": "#8c564b",
    "hydraulic": "#2ca02c",
    "pneumatic": "#d62728",
    "total": "#555555",
}
MINUTES_ABOVE = 1200.0  # runs longer than this [s] are plotted against minutes
FEW_RUNS = 6  # up to this many runs side by side as grouped bars; more: one row per run


def envelope(
    times: FloatArray, values: FloatArray, points: int = MAX_POINTS
) -> tuple[FloatArray, FloatArray]:
    """Downsample to about ``points`` points keeping each bin's minimum and maximum.

    Each of the ``points // 2`` bins (equal index ranges; equal time spans on a uniform
    grid, so one bin per pixel column when ``points`` is twice the axes' width in pixels)
    contributes its first minimum and its first maximum sample, in time order; the first
    and the last sample are kept, so the line spans the whole series. Series of at most
    ``points`` samples are returned as they are.
    """
    if times.size <= points:
        return times, values
    bins = max(1, points // 2)
    edges = np.linspace(0, times.size, bins + 1).astype(np.int64)
    starts = edges[:-1]
    if not np.isfinite(values).all():  # NaN: np.argmin semantics, bin by bin
        bounds = list(zip(starts, edges[1:], strict=True))
        lo = np.array([int(np.argmin(values[a:b])) for a, b in bounds]) + starts
        hi = np.array([int(np.argmax(values[a:b])) for a, b in bounds]) + starts
    else:
        sizes = np.diff(edges)
        # the first index of each bin where the value equals the bin's minimum (maximum)
        mins = np.repeat(np.minimum.reduceat(values, starts), sizes)
        maxs = np.repeat(np.maximum.reduceat(values, starts), sizes)
        at_min = np.flatnonzero(values == mins)
        at_max = np.flatnonzero(values == maxs)
        lo = at_min[np.searchsorted(at_min, starts)]
        hi = at_max[np.searchsorted(at_max, starts)]
    first, second = np.minimum(lo, hi), np.maximum(lo, hi)
    idx = np.column_stack((first, second)).ravel()
    # the series' first and last sample, when their bins did not choose them
    head = idx[:0] if idx[0] == 0 else np.array([0], dtype=idx.dtype)
    tail = idx[:0] if idx[-1] == times.size - 1 else np.array([times.size - 1], dtype=idx.dtype)
    idx = np.concatenate((head, idx, tail))
    return times[idx], values[idx]


def pixel_points(width_in: float) -> int:
    """Points of a line across a figure ``width_in`` inches wide: two per pixel column."""
    return 2 * int(width_in * DPI)


def new_figure(width: float, height: float) -> Figure:
    """A figure on its own Agg canvas (no pyplot, no global state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def time_axis(t0: float, t1: float) -> tuple[float, str]:
    """Scale [s per unit] and unit of a time axis for a run spanning [t0, t1] s."""
    return (60.0, "min") if t1 - t0 > MINUTES_ABOVE else (1.0, "s")


def wrapped(title: str, width_in: float, font_pt: float = 10.0) -> str:
    """``title`` in lines that fit a figure ``width_in`` wide (about 0.55 em per character)."""
    return "\n".join(textwrap.wrap(title, max(20, int(72.0 * width_in / (0.55 * font_pt)))))


def style(ax: Axes) -> None:
    ax.tick_params(labelsize=7)
    ax.set_axisbelow(True)  # grid behind bars and lines
    ax.grid(True, lw=0.3, color="0.85")


def legend_below(ax: Axes, ncols: int = 3) -> None:
    """The legend under the axes, in ``ncols`` columns: the plot keeps the page's width."""
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False,
              ncols=ncols)


def legend_inside(ax: Axes) -> None:
    ax.legend(fontsize=7, loc="best", framealpha=0.85)


def shade_phases(ax: Axes, phases: Sequence[Phase], t0: float, t1: float, scale: float,
                 *, names: bool) -> float:
    """Shade the flight phases inside [t0, t1] s and (optionally) name them above the axis.

    Returns the height [pt] the names take above the axis (0 without names), so that a
    title can be set above them.
    """
    shades = ("#ececec", "#fafafa")
    span = t1 - t0
    height = 0.0
    for i, phase in enumerate(phases):
        a, b = max(phase.start, t0), min(phase.end, t1)
        if b <= a:
            continue
        ax.axvspan((a - t0) / scale, (b - t0) / scale, color=shades[i % 2], zorder=0, lw=0)
        if names:
            vertical = (b - a) < 0.08 * span
            ax.annotate(phase.name, xy=(((a + b) / 2 - t0) / scale, 1.0),
                        xycoords=("data", "axes fraction"), xytext=(0, 2),
                        textcoords="offset points", ha="center", va="bottom", fontsize=8,
                        rotation=90 if vertical else 0)
            # 8 pt text: about 0.5 em per character along the line, 1.2 em across it
            height = max(height, 2.0 + (0.5 * 8 * len(phase.name) if vertical else 1.2 * 8))
    return height


def focus(
    ax: Axes,
    tx: FloatArray,
    values: FloatArray,
    unit: str,
    time_unit: str,
    keep: tuple[float, float] | None = None,
) -> None:
    """Limit the y axis to the bulk of ``values`` when a few samples would squash it.

    A direct model's start-up transient (its controller catching up with the first demand)
    can be several times larger than the rest of the run. The axis then spans the 0.5-99.5 %
    quantile range widened by that range on both sides (so the run's real peaks stay in
    view), extended to ``keep`` (e.g. the filtered power and the criteria, which must stay
    visible), and the off-scale extreme is stated on the axis.
    """
    lo, hi = (float(q) for q in np.quantile(values, [0.005, 0.995]))
    bulk = hi - lo
    low, high = lo - bulk, hi + bulk
    if keep is not None:
        margin = 0.05 * (max(high, keep[1]) - min(low, keep[0]))
        low, high = min(low, keep[0] - margin), max(high, keep[1] + margin)
    outside = (values < low) | (values > high)
    if bulk <= 0.0 or not outside.any():
        return
    ax.set_ylim(low, high)
    k = int(np.argmax(np.abs(values - 0.5 * (lo + hi))))
    ax.text(0.005, 0.04, f"{int(np.count_nonzero(outside))} samples off scale; extreme "
            f"{values[k]:.4g} {unit} at t = {tx[k]:.4g} {time_unit}", transform=ax.transAxes,
            fontsize=7, color="0.3")


def hbars(
    ax: Axes,
    y: FloatArray,
    widths: Sequence[float] | FloatArray,
    left: FloatArray | None = None,
    height: float = 0.7,
    **props: Any,
) -> PolyCollection:
    """Horizontal bars as one collection (a study of 39 runs draws some 350 bars).

    One :class:`~matplotlib.collections.PolyCollection` instead of a ``Rectangle`` patch
    per bar (``Axes.barh``): the same picture, drawn and laid out in a fraction of the time.
    Missing (NaN) widths draw no bar.
    """
    from matplotlib.collections import PolyCollection

    w = np.asarray(widths, dtype=np.float64)
    x0 = np.zeros_like(w) if left is None else np.asarray(left, dtype=np.float64)
    keep = np.isfinite(w) & np.isfinite(x0)
    x1 = x0 + np.where(keep, w, 0.0)
    lo, hi = y - height / 2, y + height / 2
    verts = [((a, b), (c, b), (c, d), (a, d)) for a, b, c, d, k in zip(x0, lo, x1, hi, keep, strict=True) if k]
    bars = PolyCollection(verts, **props)
    bars.sticky_edges.x.append(0.0)  # as Axes.barh: no margin below a bar's base at zero
    ax.add_collection(bars, autolim=False)
    if keep.any():
        ax.update_datalim(np.column_stack((np.concatenate((x0[keep], x1[keep])),
                                           np.concatenate((lo[keep], hi[keep])))))
    ax.autoscale_view()
    return bars


def from_zero(ax: Axes, axis: str) -> None:
    """Magnitudes compared across runs: the value axis includes zero."""
    if axis == "y":
        low, high = ax.get_ylim()
        ax.set_ylim(min(low, 0.0), max(high, 0.0))
    else:
        low, high = ax.get_xlim()
        ax.set_xlim(min(low, 0.0), max(high, 0.0))


# --- per run ------------------------------------------------------------------------------


def figure_criteria(run: Run, probe: str, phases: Sequence[Phase]) -> Figure:
    """The seed's Fig. 11 view of one probe: P, P_f, P_avg, P_peak and the running peak."""
    meta = run.summary["probes"][probe]
    crit = run.summary["criteria"][probe]
    interpolation = run.summary.get("interpolation", "linear")
    t = run.time()
    power = run.column(meta["signal"])
    window = float(crit["window_s"])
    t_f, p_f = filtered_power(t, power, window, interpolation=interpolation)
    t_r, p_r = running_peak(t, power, window, interpolation=interpolation)
    t0, t1 = float(t[0]), float(t[-1])
    scale, unit = time_axis(t0, t1)
    peak, average = crit["peak_W"] / 1e3, crit["average_W"] / 1e3
    peak_time = float(crit["peak_time_s"])

    width = 11.0
    points = pixel_points(width)
    fig = new_figure(width, 4.4)
    ax = fig.add_subplot()
    shade_phases(ax, phases, t0, t1, scale, names=len(phases) > 1)
    if window > 0.005 * (t1 - t0):  # visible at this scale
        ax.axvspan(0.0, window / scale, color="#dde6f0", zorder=0, lw=0,
                   label="t < t0 + T: P_f not defined")
    ax.plot(*envelope((t - t0) / scale, power / 1e3, points), color="#9ab6d3", lw=0.7,
            label="P(t)")
    ax.plot(*envelope((t_f - t0) / scale, p_f / 1e3, points), color="#1f4e79", lw=1.3,
            label=f"P_f(t): moving average over T = {window:g} s")
    ax.plot(*envelope((t_r - t0) / scale, p_r / 1e3, points), color="#d62728", lw=1.0, ls="--",
            label="running peak max P_f(τ), t0+T ≤ τ ≤ t\n(equals P_peak only at t = te)")
    ax.axhline(average, color="#2ca02c", lw=1.2, ls=":", label=f"P_avg = {average:.4g} kW")
    ax.axhline(peak, color="#d62728", lw=0.8, label=f"P_peak = {peak:.4g} kW")
    peak_x = (peak_time - t0) / scale
    shown = f"{peak_time:.4g} s" if unit == "s" else f"{peak_x:.4g} {unit}"
    ax.plot([peak_x], [peak], marker="v", ms=8, color="#d62728", ls="none",
            label=f"peak at t = {shown}")
    # inside the axes: to the left of a peak in the right half, under the peak line
    right = peak_x > 0.6 * (t1 - t0) / scale
    ax.annotate(f"P_peak {peak:.4g} kW at t = {shown}", xy=(peak_x, peak),
                xytext=(-10 if right else 10, -14), textcoords="offset points", fontsize=8,
                color="#d62728", ha="right" if right else "left", va="top",
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.8})
    # P(t) may hold a start-up transient far above the rest; P_f and the criteria stay in view
    keep = (min(float(np.min(p_f)) / 1e3, average), max(float(np.max(p_f)) / 1e3, peak))
    focus(ax, (t - t0) / scale, power / 1e3, "kW", unit, keep)
    ax.set_xlim(0.0, (t1 - t0) / scale)
    ax.set_xlabel(f"time since start [{unit}]", fontsize=8)
    ax.set_ylabel("power [kW]", fontsize=8)
    style(ax)
    legend_below(ax)
    fig.suptitle(wrapped(f"{run.label}: {probe} = {meta['signal']} ({meta['domain']}), "
                         f"window T = {window:g} s", width), fontsize=10)
    return fig


def figure_domains(run: Run, phases: Sequence[Phase]) -> Figure:
    """Non-propulsive power per domain over the mission, flight phases shaded."""
    panels = domain_powers(run)
    t = run.time()
    t0, t1 = float(t[0]), float(t[-1])
    scale, unit = time_axis(t0, t1)
    width = 11.0
    points = pixel_points(width)
    fig = new_figure(width, 1.5 + 1.7 * len(panels))
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (name, power, crit) in zip(axes, panels, strict=True):
        names_pt = shade_phases(ax, phases, t0, t1, scale, names=ax is axes[0])
        colour = DOMAIN_COLOURS.get(name, "C0")
        what = name if name != "total" else "total (probes counted in the total)"
        ax.plot(*envelope((t - t0) / scale, power / 1e3, points), color=colour, lw=0.8,
                label=f"{what}: {' + '.join(crit['probes'])}")
        ax.axhline(crit["average_W"] / 1e3, color=colour, lw=0.8, ls=":",
                   label=f"P_avg = {crit['average_W'] / 1e3:.4g} kW, "
                   f"P_peak = {crit['peak_W'] / 1e3:.4g} kW (T = {crit['window_s']:g} s)")
        ax.set_ylabel(f"{name}\n[kW]", fontsize=8)
        # the panel's key as its title (a legend per panel would take the panels' room)
        ax.set_title(f"{what}: {' + '.join(crit['probes'])}: P_avg = "
                     f"{crit['average_W'] / 1e3:.4g} kW (dotted), P_peak = "
                     f"{crit['peak_W'] / 1e3:.4g} kW (T = {crit['window_s']:g} s)",
                     loc="left", fontsize=8, color=colour if name != "total" else "0.2",
                     pad=3 + names_pt)
        if no_flow(power):
            ax.set_ylim(-1.0, 1.0)
            ax.text(0.5, 0.5, "no flow (|P| ≤ 1 µW throughout the run)", transform=ax.transAxes,
                    ha="center", va="center", fontsize=9, color="0.3",
                    bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": "0.8"})
        style(ax)
    axes[-1].set_xlim(0.0, (t1 - t0) / scale)
    axes[-1].set_xlabel(f"time since start [{unit}]", fontsize=8)
    fig.suptitle(wrapped(f"{run.label}: non-propulsive power per domain ({run.profile})", width),
                 fontsize=10)
    return fig


# --- across runs --------------------------------------------------------------------------


#: The stacked terms of the fuel-breakdown figure: (summary key, label, colour).
FUEL_TERMS = (
    ("shaft", "shaft off-take", "#1f77b4"),
    ("bleed", "bleed", "#2ca02c"),
    ("ram_drag", "ram drag", "#9467bd"),
    ("weight", "equipment weight", "#8c564b"),
)


def _fuel_terms(runs: Sequence[Run]) -> list[tuple[str, str, np.ndarray[Any, np.dtype[np.float64]]]]:
    """(label, colour, kg per run) of every fuel-breakdown term that is not zero throughout."""
    out = []
    for key, label, colour in FUEL_TERMS:
        values = np.array([float(((r.summary.get("fuel_breakdown") or {}).get("terms_kg") or {})
                                 .get(key, 0.0)) for r in runs])
        if np.any(values):
            out.append((label, colour, values))
    return out


def figure_energy_fuel_many(runs: Sequence[Run], groups: Sequence[str]) -> Figure:
    """Many runs, the study's overview: one row per run, a bar chart per domain and the fuel.

    Runs with a fuel breakdown have their fuel bars stacked by cause (shaft off-take, bleed,
    ram drag, equipment weight), the fuel delta (off-takes only) marked on each bar.
    """
    fueled = any(r.summary.get("fuel") for r in runs)
    broken_down = all(r.summary.get("fuel_breakdown") for r in runs)
    columns = [*groups, *(["fuel"] if fueled else [])]
    fig = new_figure(16.0, 1.8 + 0.24 * len(runs))
    # not sharey: shared axes would update all 39 ticks of every chart at each draw (half
    # the figure's time); the run names are ticks of the first chart only
    axes = fig.subplots(1, len(columns), squeeze=False,
                        width_ratios=[1.0] * len(groups) + ([1.6] if fueled else []))[0]
    y = np.arange(len(runs), dtype=np.float64)
    for ax, column in zip(axes, columns, strict=True):
        if column == "fuel":
            values = [float((r.summary.get("fuel") or {}).get("delta_kg", np.nan)) for r in runs]
            if broken_down:
                left = np.zeros(len(runs))
                for label, colour, kg in _fuel_terms(runs):
                    hbars(ax, y, kg, left, facecolors=colour, label=label, edgecolors="white",
                          linewidths=0.3)
                    left += kg
                ax.plot(values, y, marker="|", ms=9, mew=1.6, color="black", ls="none",
                        label="fuel delta (off-takes only)")
                ax.set_xlabel("fuel [kg]", fontsize=8)
                ax.set_title("fuel by cause, and the fuel delta", fontsize=9)
                # under the axis label: 4 font sizes (28 pt) below the axes
                ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, 0.0),
                          borderaxespad=4.0, frameon=False, ncols=3)
            else:
                hbars(ax, y, values, facecolors="#ff7f0e")
                ax.set_xlabel("fuel delta [kg]", fontsize=8)
                ax.set_title("fuel delta", fontsize=9)
            ax.axvline(0.0, color="0.3", lw=0.6)
        else:
            hbars(ax, y, [energy_kwh(r, column) for r in runs], facecolors=DOMAIN_COLOURS[column],
                  hatch="//" if column == "total" else None, edgecolors="white", linewidths=0.3)
            ax.set_xlabel("energy [kWh]", fontsize=8)
            ax.set_title(column if column != "total" else "total (probes in the total)", fontsize=9)
            from_zero(ax, "x")
        style(ax)
    for ax in axes:
        ax.set_ylim(len(runs) - 0.4, -0.6)  # the best-ranked run on top
        if ax is not axes[0]:
            ax.set_yticks([])
    axes[0].set_yticks(y, [short_label(r.label) for r in runs], fontsize=7)
    slots = [m.group(1) for m in map(SLOT_WORD.match, runs[0].label.split()) if m]
    key = f"; runs: {' / '.join(slots)}" if short_label(runs[0].label) != runs[0].label else ""
    fig.suptitle("energy per domain and fuel per run (ranked by fuel delta, then total "
                 f"peak){key}", fontsize=10)
    return fig


def figure_energy_fuel(runs: Sequence[Run]) -> Figure:
    """Energy per domain per run as grouped bars [kWh], and the fuel delta per run [kg]."""
    domains = [
        d for d in DOMAINS if any(d in (r.summary.get("domains") or {}) for r in runs)
    ]
    # the total is the sum of the probes counted in it: shown when it is not a single domain
    groups = [*domains, "total"] if len(domains) > 1 else domains
    if len(runs) > FEW_RUNS:
        return figure_energy_fuel_many(runs, groups)
    fueled = [r for r in runs if r.summary.get("fuel")]
    width_in = max(8.0, 2.0 + 0.4 * len(runs) * (len(groups) + 1))
    fig = new_figure(width_in, 7.0 if fueled else 4.5)
    axes = fig.subplots(2 if fueled else 1, 1, squeeze=False,
                        height_ratios=[3, 2] if fueled else None)[:, 0]
    x = np.arange(len(runs), dtype=np.float64)
    width = 0.8 / len(groups)
    ax = axes[0]
    for j, group in enumerate(groups):
        values = [energy_kwh(r, group) for r in runs]
        bars = ax.bar(
            x - 0.4 + (j + 0.5) * width, values, width, color=DOMAIN_COLOURS[group],
            label=group if group != "total" else "total (probes counted in the total)",
            hatch="//" if group == "total" else None, edgecolor="white", lw=0.3,
        )
        if len(runs) * len(groups) <= 30:  # values on the bars while they stay legible
            ax.bar_label(bars, labels=column_texts(values, 3), fontsize=7, padding=1)
    labels = ["\n".join(textwrap.wrap(r.label, 22)) for r in runs]
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel("energy over the run [kWh]", fontsize=8)
    ax.set_title("energy per domain (runs ranked by fuel delta, then total peak)", fontsize=9)
    from_zero(ax, "y")
    style(ax)
    legend_below(ax, ncols=len(groups))
    if fueled:
        ax = axes[1]
        values = [((r.summary.get("fuel") or {}).get("delta_kg", np.nan)) for r in runs]
        bars = ax.bar(x, [np.nan if v is None else v for v in values], 0.5, color="#ff7f0e")
        fuels = [r.summary.get("fuel") or {} for r in runs]
        kg = column_texts([f.get("delta_kg") for f in fuels], 3)
        pcts = column_texts([f.get("delta_percent") for f in fuels], 3)
        texts = [
            (f"{k} kg" + (f" ({p} %)" if p else "")) if f else "no fuel signal"
            for f, k, p in zip(fuels, kg, pcts, strict=True)
        ]
        ax.bar_label(bars, labels=texts, fontsize=7, padding=2)
        ax.axhline(0.0, color="0.3", lw=0.6)
        ax.margins(y=0.15)
        ax.set_xticks(x, labels, fontsize=7)
        ax.set_ylabel("fuel delta [kg]", fontsize=8)
        ax.set_title("fuel delta against the same mission without off-takes "
                     "(% of the mission's baseline fuel)", fontsize=9)
        style(ax)
    return fig


def figure_fuel_breakdown(runs: Sequence[Run]) -> Figure:
    """One stacked bar per run: the fuel of shaft off-take, bleed, ram drag and weight [kg].

    The terms come from ``summary["fuel_breakdown"]["terms_kg"]`` (docs/data.md §9); the
    label on top is their total and its share of the mission's baseline fuel. For more than
    :data:`FEW_RUNS` runs the overview (:func:`figure_energy_fuel_many`) stacks the same terms.
    """
    width_in = max(8.0, 3.0 + 1.1 * len(runs))
    fig = new_figure(width_in, 5.0)
    ax = fig.subplots()
    x = np.arange(len(runs), dtype=np.float64)
    bottom = np.zeros(len(runs))
    for label, colour, values in _fuel_terms(runs):
        ax.bar(x, values, 0.55, bottom=bottom, color=colour, label=label, edgecolor="white", lw=0.3)
        bottom += values
    totals: list[float | None] = []
    pcts: list[float | None] = []
    for r in runs:
        b = r.summary["fuel_breakdown"]
        total = float(b["terms_kg"]["total"])
        totals.append(total)
        pcts.append(100.0 * total / b["baseline_kg"] if b.get("baseline_kg") else None)
    texts = [f"{k} kg" + (f" ({p} %)" if p else "") for k, p in
             zip(column_texts(totals, 4), column_texts(pcts, 3), strict=True)]
    for xi, top, text in zip(x, bottom, texts, strict=True):
        ax.annotate(text, (xi, top), xytext=(0, 3), textcoords="offset points", ha="center", fontsize=7)
    ax.margins(y=0.12)
    ax.set_xticks(x, ["\n".join(textwrap.wrap(r.label, 22)) for r in runs], fontsize=7)
    ax.set_ylabel("fuel over the mission [kg]", fontsize=8)
    ax.set_title("fuel breakdown: off-takes and equipment weight "
                 "(% of the mission's baseline fuel; docs/data.md §9)", fontsize=9)
    style(ax)
    from_zero(ax, "y")
    legend_below(ax, ncols=4)
    return fig


# --- direct vs inverse --------------------------------------------------------------------


def figure_pair(pair: Pair, numbers: PairNumbers) -> Figure:
    """Direct vs inverse: tracking error, P of both, P difference and energy difference."""
    t = numbers.time
    t0, t1 = float(t[0]), float(t[-1])
    scale, unit = time_axis(t0, t1)
    tx = (t - t0) / scale
    n = 3 + bool(numbers.tracking)
    width = 11.0
    points = pixel_points(width)
    fig = new_figure(width, 1.2 + 1.9 * n)
    axes = list(fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0])
    if numbers.tracking:
        ax = axes.pop(0)
        for actual, err_unit, err in numbers.tracking:
            rms = float(np.sqrt(np.mean(err**2)))
            ax.plot(*envelope(tx, err, points), lw=0.8,
                    label=f"{actual}_demand − {actual}: max |e| = {np.max(np.abs(err)):.3g} "
                    f"{err_unit}, RMS {rms:.3g} {err_unit}")
        ax.axhline(0.0, color="0.3", lw=0.5)
        units = sorted({u for _, u, _ in numbers.tracking})
        ax.set_ylabel(f"tracking error\n[{', '.join(units)}]", fontsize=8)
        ax.set_title(f"direct model {pair.direct.label}: tracking error "
                     "(the inverse model follows the profile exactly)", fontsize=9)
        if len(numbers.tracking) == 1:
            focus(ax, tx, numbers.tracking[0][2], units[0], unit)
        style(ax)
        legend_inside(ax)
    ax_p, ax_dp, ax_de = axes
    probe = numbers.probe
    ax_p.plot(*envelope(tx, numbers.power_inverse / 1e3, points), color="#1f4e79", lw=0.8,
              label=f"inverse: {pair.inverse.label}")
    ax_p.plot(*envelope(tx, numbers.power_direct / 1e3, points), color="#ff7f0e", lw=0.8,
              label=f"direct: {pair.direct.label}")
    ax_p.set_ylabel(f"P {probe}\n[kW]", fontsize=8)
    ax_p.set_title(f"power at the probe {probe} "
                   f"({pair.inverse.summary['probes'][probe]['signal']})", fontsize=9)
    diff = numbers.power_direct - numbers.power_inverse
    ax_dp.plot(*envelope(tx, diff / 1e3, points), color="#7f3c8d", lw=0.8,
               label=f"P_direct − P_inverse: max |ΔP| = {np.max(np.abs(diff)) / 1e3:.3g} kW")
    ax_dp.axhline(0.0, color="0.3", lw=0.5)
    ax_dp.set_ylabel("ΔP [kW]", fontsize=8)
    d_energy = energy_curve(t, diff)
    ax_de.plot(*envelope(tx, d_energy, points), color="#7f3c8d", lw=1.0,
               label=f"E_direct(t) − E_inverse(t); at te: {numbers.energy_error:.4g} J "
               f"({numbers.energy_error_percent:+.3g} % of {numbers.energy_inverse:.4g} J)")
    ax_de.axhline(0.0, color="0.3", lw=0.5)
    ax_de.set_ylabel("ΔE [J]", fontsize=8)
    focus(ax_p, np.concatenate((tx, tx)),
          np.concatenate((numbers.power_inverse, numbers.power_direct)) / 1e3, "kW", unit)
    focus(ax_dp, tx, diff / 1e3, "kW", unit)
    for ax in (ax_p, ax_dp, ax_de):
        style(ax)
        legend_inside(ax)
    ax_de.set_xlim(0.0, (t1 - t0) / scale)
    ax_de.set_xlabel(f"time since start [{unit}]", fontsize=8)
    fig.suptitle(
        f"direct vs inverse model: {pair.direct.label} − {pair.inverse.label}", fontsize=10
    )
    return fig
