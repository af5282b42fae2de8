"""Direct vs inverse model against the grid step: re-run a pair at 10, 2 and 1 ms."""

from __future__ import annotations

import html
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vib.errors import ReportError, VibError
from vib.htmlparts import table
from vib.manifest import load_architecture
from vib.report.data import (
    FloatArray,
    Pair,
    Run,
    actuator_energy,
    demand_components,
    demand_pairs,
    fmt,
)
from vib.report.figures import legend_inside, new_figure, style
from vib.report.html import Section

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from vib.manifest import Architecture
    from vib.record import RunResult

#: Adds a figure to a section: (section, file name, draw, caption).
AddFigure = Callable[[Section, str, Callable[[], "Figure"], str], None]


def result_column(result: RunResult) -> Callable[[str], FloatArray | None]:
    """A column getter of a simulation result: the signal as floats, ``None`` if absent.

    Reads ``result.columns`` / ``result.values`` (not a DataFrame: nothing is copied).
    """
    index = {name: j for j, name in enumerate(result.columns)}

    def get(name: str) -> FloatArray | None:
        j = index.get(name)
        return None if j is None else np.asarray(result.values[:, j], dtype=np.float64)

    return get


STEP_STUDY_STEPS: tuple[float, ...] = (0.01, 0.002, 0.001)
"""Grid steps [s] of the direct-vs-inverse step study (10, 2, 1 ms)."""
STEP_STUDY_WINDOW = 10.0
"""Length [s] of the window the step study re-runs (the first seconds of the runs)."""


@dataclass(frozen=True, slots=True)
class StepStudyRow:
    """Direct vs inverse at one grid step: probe and actuator energies, tracking error."""

    step: float  # [s]
    probe_inverse: float  # [J] probe energy (trapezoid of the sampled probe signal)
    probe_direct: float  # [J]
    actuator_inverse: float  # [J] inverse actuator's E_el (own integral or trapezoid)
    actuator_direct: float  # [J]
    actuator_direct_trapezoid: float  # [J] trapezoid of the direct model's sampled P_el
    max_tracking_error: float  # max |demand - actual| [deg for angles, else the unit]

    @property
    def probe_error_percent(self) -> float:
        return 100.0 * (self.probe_direct - self.probe_inverse) / self.probe_inverse

    @property
    def actuator_error_percent(self) -> float:
        return 100.0 * (self.actuator_direct - self.actuator_inverse) / self.actuator_inverse

    @property
    def trapezoid_error_percent(self) -> float:
        return (100.0 * (self.actuator_direct_trapezoid - self.actuator_inverse)
                / self.actuator_inverse)


def step_study(
    inverse: Architecture,
    direct: Architecture,
    probe: str = "engine_shaft",
    steps: Sequence[float] = STEP_STUDY_STEPS,
    start: float | None = None,
    stop: float | None = None,
) -> list[StepStudyRow]:
    """Re-run an inverse / direct pair at each grid step and compare their energies.

    Parameters
    ----------
    inverse, direct : Architecture
        The two architectures (on their manifests' profiles).
    probe : str
        The probe whose energy is compared (both must declare it).
    steps : sequence of float
        Communication steps [s].
    start, stop : float, optional
        Window [s] (default: the profile's).

    Returns
    -------
    list of StepStudyRow
        One row per step, in the order given.

    Raises
    ------
    ReportError
        If the direct architecture has no ``x.y_demand`` / ``x.y`` pair with a ``P_el`` in
        both runs, or ``probe`` is missing.
    """
    # lazy: only --step-study simulates (keeps `vib report` free of fmpy)
    from vib.simulation import run_summary, simulate

    rows = []
    for h in steps:
        inv = simulate(inverse, start=start, stop=stop, step=h)
        dire = simulate(direct, start=start, stop=stop, step=h)
        col_inv, col_dir = result_column(inv), result_column(dire)
        comps = demand_components(dire.columns)
        energies = [
            (actuator_energy(inv.time, col_inv, c), actuator_energy(dire.time, col_dir, c))
            for c in comps
        ]
        both = [(a, b) for a, b in energies if a is not None and b is not None]
        if not both:
            msg = (f"step study: {direct.name} has no x.y_demand / x.y pair of a component "
                   f"that records P_el in both {inverse.name} and {direct.name}")
            raise ReportError(msg)
        a_inv, a_dir = both[0]
        criteria = [run_summary(r)["criteria"] for r in (inv, dire)]
        if any(probe not in c for c in criteria):
            msg = f"step study: probe {probe!r} missing in {inverse.name} or {direct.name}"
            raise ReportError(msg)
        units = dict(zip(dire.columns, dire.units, strict=True))
        worst = 0.0
        at = {name: j for j, name in enumerate(dire.columns)}
        for demand, actual in zip(*demand_pairs(dire.columns), strict=True):
            err = np.asarray(dire.values[:, at[demand]] - dire.values[:, at[actual]],
                             dtype=np.float64)
            if units.get(actual, "") == "rad":
                err = np.degrees(err)
            worst = max(worst, float(np.max(np.abs(err))))
        rows.append(StepStudyRow(
            h, float(criteria[0][probe]["energy_J"]), float(criteria[1][probe]["energy_J"]),
            a_inv.energy, a_dir.energy, a_dir.trapezoid, worst,
        ))
    return rows


def pair_architecture(run: Run) -> Architecture:
    """The architecture a run was made from: its recorded manifest and parameter overrides."""
    manifest = run.contents.provenance.manifest if run.contents is not None else None
    if not manifest or not Path(manifest).is_file():
        msg = (f"{run.folder / 'summary.json'}: the run's manifest {manifest!r} is not "
               "readable: cannot re-run it for the step study")
        raise ReportError(msg)
    arch = load_architecture(manifest)
    params = run.contents.parameters if run.contents is not None else {}
    return arch.with_parameters(dict(params)) if params else arch


def step_study_blocks(
    sec: Section, index: int, pair: Pair, probe: str, figure: AddFigure
) -> None:
    """Re-run the pair at 10/2/1 ms on its first STEP_STUDY_WINDOW seconds: table + figure."""
    t = pair.inverse.time()
    start = float(t[0])
    stop = min(float(t[-1]), start + STEP_STUDY_WINDOW)
    try:
        inverse, direct = (pair_architecture(r) for r in (pair.inverse, pair.direct))
        rows = step_study(inverse, direct, probe, start=start, stop=stop)
    except VibError as e:
        sec.blocks.append(f'<p class="error">step study: {html.escape(str(e))}</p>')
        return
    sec.blocks.append(
        f'<p class="small">against the grid step: both manifests re-run on [{start:.6g}, '
        f"{stop:.6g}] s at each step (vib report --step-study); ΔE = direct − inverse. The "
        "direct model's demand is a staircase on the grid, so its controller's current "
        "kicks, and what a trapezoid of the sampled power makes of them, shrink with the "
        "step; what remains as the step shrinks is the modelling difference</p>"
    )
    head = ["step [ms]", f"ΔE {probe} [%]", "ΔE_el actuator, own integrals [%]",
            "ΔE_el actuator, both trapezoid [%]", "max |tracking error|"]
    sec.blocks.append(table(head, [
        [fmt(1e3 * r.step, 3), fmt(r.probe_error_percent, 3),
         fmt(r.actuator_error_percent, 3), fmt(r.trapezoid_error_percent, 3),
         fmt(r.max_tracking_error, 3)]
        for r in rows
    ]))
    figure(sec, f"direct_vs_inverse_{index:02d}_steps.png", lambda: figure_step_study(rows, probe),
           "direct − inverse energy difference against the grid step")


def figure_step_study(rows: Sequence[StepStudyRow], probe: str) -> Figure:
    fig = new_figure(6.5, 3.6)
    ax = fig.subplots()
    h = np.array([1e3 * r.step for r in rows])
    ax.plot(h, [r.probe_error_percent for r in rows], "o-", label=f"ΔE {probe}")
    ax.plot(h, [r.actuator_error_percent for r in rows], "s-",
            label="ΔE_el actuator (own integrals)")
    ax.plot(h, [r.trapezoid_error_percent for r in rows], "^--",
            label="ΔE_el actuator (trapezoids)")
    ax.set_xscale("log")
    ax.set_xticks(h, [f"{v:g}" for v in h])
    ax.minorticks_off()
    ax.set_xlabel("grid step [ms]", fontsize=8)
    ax.set_ylabel("direct − inverse [%]", fontsize=8)
    ax.axhline(0.0, color="0.3", lw=0.5)
    ax.set_title("direct vs inverse energy difference against the grid step", fontsize=9)
    style(ax)
    legend_inside(ax)
    return fig
