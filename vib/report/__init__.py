"""Reports: figures and tables. The only vib package that imports matplotlib.

The last stage: a study folder (``study.json``, ``comparison.md``, ``runs/<run>/``, written by
:mod:`vib.study`) or one run folder (``timeseries.parquet`` + ``summary.json``, written by
:mod:`vib.record`) -> a report folder holding ``report.html`` and the PNG figures it shows:

- per run and probe, the seed's Fig. 11 view: P(t), the filtered power P_f(t) over the
  probe's window T, P_avg and P_peak, the peak at its time, and the running peak (which is
  the peak power only at t = te, as the seed warns);
- per run, the non-propulsive power of each domain (the sum of its probes, as the summary's
  ``domains`` defines them) over the mission, with the profile's flight phases shaded;
- energy per domain per run as grouped bars, and the fuel delta per run;
- the ranked comparison table and the loop statistics;
- for an inverse and a direct model of the same system (architectures ``X`` and
  ``X_direct`` on the same profile, e.g. ``seed_example`` and ``seed_example_direct``, or
  an explicit pair): the direct model's tracking error and the power and energy error
  (direct - inverse) it causes.

The HTML is self-contained (inline CSS, no scripts, no external URLs); its only links are
relative ``src`` attributes of the PNGs written next to it. Nothing is overwritten without
``force``; every file is written to a temporary name and renamed into place.

Figures are drawn with matplotlib's object-oriented API on the Agg canvas (no pyplot, no
global backend switch). Long series are drawn as a min/max envelope per pixel column
(plotting only; the criteria are computed from every sample). A study of more than six runs
shows per-run figures for the best, the worst and the baseline run (and ``--runs``); every
run has its table.

The package, along its seams:

- :mod:`vib.report.data`: reading study and run folders (time series column by column),
  naming and pairing runs, the numbers the page shows;
- :mod:`vib.report.figures`: the report's figures; :mod:`vib.report.profile_plot`:
  :func:`plot_profile`;
- :mod:`vib.report.html`: tables and the page; :mod:`vib.report.steps`: the step study;
- :mod:`vib.report.build`: :func:`write_report` (plan, draw, write; the extra-section hook);
- :mod:`vib.report.cli`: the ``vib report`` subcommand.

References
----------
Seed paper §4 (P_Average, P_Filtered, P_Peak, E(t)) and Fig. 11 (P, P_Filtered and the
criteria at the engine shaft of the Fig. 10 example, T = 2 s); §3 Fig. 4-7 (direct and
inverse actuator models).
"""

from vib.report.build import REPORT_FILE, write_report
from vib.report.cli import add_report_parser, report_command
from vib.report.html import report_references
from vib.report.profile_plot import plot_profile
from vib.report.steps import STEP_STUDY_STEPS, STEP_STUDY_WINDOW, StepStudyRow, step_study

__all__ = [
    "REPORT_FILE",
    "STEP_STUDY_STEPS",
    "STEP_STUDY_WINDOW",
    "StepStudyRow",
    "add_report_parser",
    "plot_profile",
    "report_command",
    "report_references",
    "step_study",
    "write_report",
]
