"""Plots of flight profiles: every channel group against time, the flight phases shaded."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vib.errors import ReportError
from vib.fileio import atomic_write
from vib.report.data import FloatArray
from vib.report.figures import envelope, new_figure
from vib.units import parse_unit

if TYPE_CHECKING:
    from vib.profile import Profile


#: Pixel columns of a profile panel (12 inch figure at 100 dpi, less the legends' margin).
BAND_COLUMNS = 1000
#: A channel is too busy for the mission's scale when the median range of its samples within
#: one pixel column exceeds this fraction of its 1-99 % range: its line would fill the panel
#: (noise dominates). The reference profiles' surface angles and hinge moments are at 0.12 to
#: 0.30, every other channel below 0.002.
BUSY_FRACTION = 0.05
#: Length [s] of the zoom on a busy group: its busiest window.
ZOOM_WINDOW = 60.0


def busy_at_scale(values: FloatArray, columns: int = BAND_COLUMNS) -> bool:
    """True if the samples vary within a pixel column by :data:`BUSY_FRACTION` of their range."""
    if values.size < 4 * columns:
        return False
    finite = values[np.isfinite(values)]
    if finite.size < values.size:
        return False
    lo, hi = np.percentile(finite, [1.0, 99.0])
    if hi <= lo:
        return False
    edges = np.linspace(0, values.size, columns + 1).astype(np.int64)[:-1]
    ranges = np.maximum.reduceat(values, edges) - np.minimum.reduceat(values, edges)
    return bool(np.median(ranges) > BUSY_FRACTION * (hi - lo))


def column_range(
    times: FloatArray, values: FloatArray, columns: int
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Per column (equal index ranges): its start time, its minimum and its maximum.

    The last start is repeated at the last time, so that a ``step="post"`` band spans the
    whole series.
    """
    starts = np.linspace(0, values.size, columns + 1).astype(np.int64)[:-1]
    low = np.minimum.reduceat(values, starts)
    high = np.maximum.reduceat(values, starts)
    edges = np.append(times[starts], times[-1])
    return edges, np.append(low, low[-1]), np.append(high, high[-1])


def busiest_window(
    times: FloatArray, series: Sequence[FloatArray], window: float = ZOOM_WINDOW
) -> tuple[float, float] | None:
    """The ``window`` seconds where the series vary most: [start, end] s, or ``None``.

    Each series is scaled by its 1-99 % range; a window's activity is the sum over the
    series of the mean squared change from one sample to the next inside it (what makes a
    panel look like noise). ``None`` when the profile is shorter than three windows.
    """
    if not series or times[-1] - times[0] < 3 * window:
        return None
    activity = np.zeros(times.size - 1)
    for values in series:
        lo, hi = np.percentile(values, [1.0, 99.0])
        activity += (np.diff(values) / ((hi - lo) or 1.0)) ** 2
    cumulative = np.concatenate(([0.0], np.cumsum(activity)))
    ends = np.searchsorted(times, times + window)  # first sample at or after start + window
    valid = ends < times.size
    starts = np.flatnonzero(valid)
    totals = cumulative[ends[valid]] - cumulative[starts]
    best = int(starts[int(np.argmax(totals))])
    return float(times[best]), float(times[best]) + window


def plot_profile(
    profile: Profile,
    out_path: Path,
    channels: Sequence[str] | None = None,
    *,
    overwrite: bool = False,
) -> Path:
    """Plot a profile's channels against time, one axis per channel group, phases shaded.

    Each group (the sidecar's ``group``, by default the physical quantity) is drawn in the
    declared unit of its first channel. Smoothed channels show the raw samples (light) and
    the smoothed curve; hold channels are drawn as steps. A group whose samples vary within
    a pixel column by a good part of their range (:func:`busy_at_scale`: surface angles and
    hinge moments over a mission) is drawn as a min/max band per pixel column, and a panel
    under it zooms on its busiest :data:`ZOOM_WINDOW` seconds (:func:`busiest_window`) with
    every sample.

    Parameters
    ----------
    profile : Profile
    out_path : Path
        PNG file to write.
    channels : sequence of str, optional
        Channels to draw, in this order (default: all, in column order).
    overwrite : bool
        Replace an existing file (default: refuse).

    Returns
    -------
    Path
        ``out_path``.

    Raises
    ------
    ProfileError
        If a requested channel does not exist (with suggestions).
    ReportError
        If ``out_path`` exists and ``overwrite`` is false, or it cannot be written.
    """
    out_path = Path(out_path)
    if out_path.exists() and not overwrite:
        msg = f"{out_path}: file exists; replace it with --force"
        raise ReportError(msg)
    names = list(channels) if channels is not None else list(profile.channels)
    chans = [profile.channel(n) for n in names]  # raises ProfileError for unknown names
    groups: dict[str, list[str]] = {}
    for chan in chans:
        groups.setdefault(chan.group, []).append(chan.name)
    span = profile.stop - profile.start
    minutes = span > 1200.0
    scale = 60.0 if minutes else 1.0
    t = profile.sample_times
    tx = (t - profile.start) / scale
    si = {n: np.asarray(profile.samples(n), dtype=np.float64) for n in names}

    # a rate axis after every group with smoothed channels: d/dt of the smoothed curve
    # against finite differences of the raw samples, which is why smoothing matters; a
    # group too busy for the mission's scale is drawn as a min/max band per pixel column,
    # and followed by a zoom on its busiest ZOOM_WINDOW seconds, every sample shown
    panels: list[tuple[str, list[str], str]] = []
    zooms: dict[str, tuple[float, float]] = {}
    for group, members in groups.items():
        busy = [n for n in members if busy_at_scale(si[n])]
        panels.append((group, members, "band" if busy else "values"))
        smoothed = [n for n in members if profile.channel(n).treatment == "smooth"]
        if smoothed:
            panels.append((group, smoothed, "rate"))
        window = busiest_window(t, [si[n] for n in busy]) if busy else None
        if window is not None:
            zooms[group] = window
            panels.append((group, members, "zoom"))

    fig = new_figure(12.0, 1.0 + 1.75 * len(panels))
    axes = fig.subplots(len(panels), 1, squeeze=False)[:, 0]
    mains = [ax for ax, (_, _, kind) in zip(axes, panels, strict=True) if kind != "zoom"]
    for ax in mains[1:]:
        ax.sharex(mains[0])
    shades = ("#f2f2f2", "#ffffff")
    for ax_i, (group, members, kind) in enumerate(panels):
        ax = axes[ax_i]
        lo, hi = (zooms[group] if kind == "zoom" else (profile.start, profile.stop))
        for i, phase in enumerate(profile.phases):
            a, b = max(phase.start, lo), min(phase.end, hi)
            if b > a:
                ax.axvspan((a - profile.start) / (1.0 if kind == "zoom" else scale),
                           (b - profile.start) / (1.0 if kind == "zoom" else scale),
                           color=shades[i % 2], zorder=0)
        shown_unit = profile.channel(members[0]).unit
        plot_unit = parse_unit(shown_unit)
        ax.tick_params(labelsize=7)
        ax.grid(True, lw=0.3, color="0.85")
        if kind == "rate":
            for name in members:
                raw_rate = np.gradient(si[name], t) / plot_unit.factor
                fitted_rate = profile.evaluate(name, t, derivative=1) / plot_unit.factor
                ax.plot(*envelope(tx, raw_rate), color="0.7", lw=0.5,
                        label=f"d/dt {name}: finite differences of the samples")  # fmt: skip
                ax.plot(*envelope(tx, fitted_rate), lw=1.0, label=f"d/dt {name}: smoothed")
                span_fit = float(np.ptp(fitted_rate)) or 1.0
                centre_fit = float(np.mean(fitted_rate))
                ax.set_ylim(centre_fit - 0.75 * span_fit, centre_fit + 0.75 * span_fit)
            per_second = shown_unit if shown_unit.isalpha() else f"({shown_unit or '1'})"
            ax.set_ylabel(f"{group} rate\n[{per_second}/s]", fontsize=8)
        elif kind == "zoom":
            inside = (t >= lo) & (t <= hi)
            for name in members:
                chan = profile.channel(name)
                values = plot_unit.from_si(si[name][inside])
                draw = ax.step if chan.treatment == "hold" else ax.plot
                kwargs = {"where": "post"} if chan.treatment == "hold" else {}
                draw(t[inside] - profile.start, values, lw=0.8, label=name, **kwargs)
            ax.set_xlim(lo - profile.start, hi - profile.start)
            ax.set_ylabel(f"{group}\n[{shown_unit or '1'}]", fontsize=8)
            during = ", ".join(p.name for p in profile.phases if p.start < hi and p.end > lo)
            ax.set_title(f"zoom: {group}, the busiest {hi - lo:g} s (t = {lo - profile.start:g} to "
                         f"{hi - profile.start:g} s{', ' + during if during else ''}), every sample",
                         fontsize=8, loc="left")
            ax.set_xlabel("time since start [s]", fontsize=7, labelpad=1)
        else:
            for name in members:
                chan = profile.channel(name)
                raw = plot_unit.from_si(si[name])
                if kind == "band" and busy_at_scale(si[name]):
                    edges, low, high = column_range(tx, raw, BAND_COLUMNS)
                    ax.fill_between(edges, low, high, step="post", lw=0, alpha=0.45,
                                    label=f"{name} (min to max per {span / BAND_COLUMNS:.3g} s)")
                elif chan.treatment == "smooth":
                    ax.plot(*envelope(tx, raw), color="0.7", lw=0.5, label=f"{name} (samples)")
                    fitted = plot_unit.from_si(profile.evaluate(name, t))
                    ax.plot(*envelope(tx, fitted), lw=1.0, label=f"{name} ({chan.smoothing})")
                elif chan.treatment == "hold":
                    ax.step(*envelope(tx, raw), where="post", lw=0.9, label=name)
                else:
                    ax.plot(*envelope(tx, raw), lw=0.8, label=name)
            if group in zooms:
                a, b = zooms[group]
                ax.axvspan((a - profile.start) / scale, (b - profile.start) / scale, fc="none",
                           ec="black", lw=0.8, zorder=3, label="zoomed below")
            ax.set_ylabel(f"{group}\n[{shown_unit or '1'}]", fontsize=8)
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
    for ax in mains[:-1]:
        ax.tick_params(labelbottom=False)
    top = axes[0]
    for phase in profile.phases:
        centre = ((phase.start + phase.end) / 2 - profile.start) / scale
        top.annotate(
            phase.name,
            xy=(centre, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(0, 2),
            textcoords="offset points",
            ha="center",
            va="bottom",
            fontsize=6,
            rotation=90 if (phase.end - phase.start) < 0.06 * span else 0,
        )
    mains[-1].set_xlabel(f"time since start [{'min' if minutes else 's'}]", fontsize=8)
    mains[0].set_xlim(0.0, span / scale)
    fig.suptitle(f"{profile.name} ({profile.path.name})", fontsize=10)

    try:
        atomic_write(out_path, lambda f: fig.savefig(f, format="png", metadata={"Software": None}))
    except OSError as e:
        msg = f"{out_path}: cannot write the figure: {e.strerror or e}"
        raise ReportError(msg) from e
    return out_path
