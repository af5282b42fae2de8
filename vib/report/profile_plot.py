"""Plots of flight profiles: every channel group against time, the flight phases shaded."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vib.errors import ReportError
from vib.fileio import atomic_write
from vib.report.figures import envelope, new_figure

if TYPE_CHECKING:
    from vib.profile import Profile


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
    the smoothed curve; hold channels are drawn as steps.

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
    from vib.units import parse_unit

    out_path = Path(out_path)
    if out_path.exists() and not overwrite:
        msg = f"{out_path}: file exists; replace it with --force"
        raise ReportError(msg)
    names = list(channels) if channels is not None else list(profile.channels)
    chans = [profile.channel(n) for n in names]  # raises ProfileError for unknown names
    groups: dict[str, list[str]] = {}
    for chan in chans:
        groups.setdefault(chan.group, []).append(chan.name)
    # a rate axis after every group with smoothed channels: d/dt of the smoothed curve
    # against finite differences of the raw samples, which is why smoothing matters
    panels: list[tuple[str, list[str], bool]] = []
    for group, members in groups.items():
        panels.append((group, members, False))
        smoothed = [n for n in members if profile.channel(n).treatment == "smooth"]
        if smoothed:
            panels.append((group, smoothed, True))

    span = profile.stop - profile.start
    minutes = span > 1200.0
    scale = 60.0 if minutes else 1.0
    t = profile.sample_times
    tx = (t - profile.start) / scale

    fig = new_figure(12.0, 1.0 + 1.75 * len(panels))
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    shades = ("#f2f2f2", "#ffffff")
    for ax_i, (group, members, rate) in enumerate(panels):
        ax = axes[ax_i]
        for i, phase in enumerate(profile.phases):
            ax.axvspan(
                (phase.start - profile.start) / scale,
                (phase.end - profile.start) / scale,
                color=shades[i % 2],
                zorder=0,
            )
        shown_unit = profile.channel(members[0]).unit
        plot_unit = parse_unit(shown_unit)
        if rate:
            for name in members:
                raw_rate = np.gradient(np.asarray(profile.samples(name)), t) / plot_unit.factor
                fitted_rate = profile.evaluate(name, t, derivative=1) / plot_unit.factor
                ax.plot(*envelope(tx, raw_rate), color="0.7", lw=0.5,
                        label=f"d/dt {name}: finite differences of the samples")  # fmt: skip
                ax.plot(*envelope(tx, fitted_rate), lw=1.0, label=f"d/dt {name}: smoothed")
                span_fit = float(np.ptp(fitted_rate)) or 1.0
                centre_fit = float(np.mean(fitted_rate))
                ax.set_ylim(centre_fit - 0.75 * span_fit, centre_fit + 0.75 * span_fit)
            per_second = shown_unit if shown_unit.isalpha() else f"({shown_unit or '1'})"
            ax.set_ylabel(f"{group} rate\n[{per_second}/s]", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(True, lw=0.3, color="0.85")
            ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
            continue
        for name in members:
            chan = profile.channel(name)
            raw = plot_unit.from_si(np.asarray(profile.samples(name)))
            if chan.treatment == "smooth":
                ax.plot(*envelope(tx, raw), color="0.7", lw=0.5, label=f"{name} (samples)")
                fitted = plot_unit.from_si(profile.evaluate(name, t))
                ax.plot(*envelope(tx, fitted), lw=1.0, label=f"{name} ({chan.smoothing})")
            elif chan.treatment == "hold":
                ax.step(*envelope(tx, raw), where="post", lw=0.9, label=name)
            else:
                ax.plot(*envelope(tx, raw), lw=0.8, label=name)
        ax.set_ylabel(f"{group}\n[{shown_unit or '1'}]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, lw=0.3, color="0.85")
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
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
    axes[-1].set_xlabel(f"time since start [{'min' if minutes else 's'}]", fontsize=8)
    axes[-1].set_xlim(0.0, span / scale)
    fig.suptitle(f"{profile.name} ({profile.path.name})", fontsize=10)

    try:
        atomic_write(out_path, lambda f: fig.savefig(f, format="png", metadata={"Software": None}))
    except OSError as e:
        msg = f"{out_path}: cannot write the figure: {e.strerror or e}"
        raise ReportError(msg) from e
    return out_path
