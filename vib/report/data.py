"""Reading what a report shows: study and run folders, their runs, pairs and numbers.

A run's time series is read column by column from its ``timeseries.parquet``
(:class:`RunData`): opening a run reads its summary and the Parquet footer only, and a
figure reads the columns it draws. A 39-run design space of 57 001 points x 83 columns
each would take about 1.5 GB as DataFrames; the report reads a few columns of a few runs.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from vib.contract import RunSummary
from vib.criteria import energy_curve
from vib.errors import ProfileError, ReportError, VibError
from vib.profile import load_profile
from vib.record import read_parquet_meta, read_study_state, read_summary

if TYPE_CHECKING:
    from vib.profile import Phase

    PhaseCache = dict[str, tuple[tuple[Phase, ...], str]]

FloatArray = npt.NDArray[np.float64]

DOMAINS = ("electric", "mechanical", "hydraulic", "pneumatic")  # = vib.criteria.DOMAINS
J_PER_KWH = 3.6e6
SLOT_WORD = re.compile(r"^([A-Za-z_][\w.-]*)=(\S+)$")


class RunData:
    """A run's recorded time series, read from ``timeseries.parquet`` one column at a time.

    Opening reads the file's footer only (column names, units). :meth:`column` reads one
    column (and keeps it: a figure and its checks read the same columns), :meth:`release`
    forgets what was read.

    Raises
    ------
    ReportError
        If the file is missing or is not a Parquet file with a ``time`` column.
    """

    def __init__(self, path: Path) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        self.path = path
        try:
            schema = pq.read_schema(path)
        except (OSError, pa.ArrowException) as e:
            msg = f"{path}: cannot read: {e}"
            raise ReportError(msg) from e
        names = list(schema.names)
        if "time" not in names:
            msg = f"{path}: has no 'time' column; was it written by vib run?"
            raise ReportError(msg)
        self.columns: tuple[str, ...] = tuple(n for n in names if n != "time")
        try:
            self.units: Mapping[str, str] = read_parquet_meta(path, schema.metadata).units
        except VibError as e:
            raise ReportError(str(e)) from None
        self._cache: dict[str, FloatArray] = {}

    def __contains__(self, name: object) -> bool:
        return name in self.columns

    def read(self, names: Sequence[str]) -> None:
        """Read the columns ``names`` (and ``time``) that are not read yet, in one pass."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        wanted = [n for n in dict.fromkeys(["time", *names]) if n not in self._cache]
        if not wanted:
            return
        missing = [n for n in wanted if n != "time" and n not in self.columns]
        if missing:
            msg = f"{self.path}: no column {missing[0]!r}"
            raise ReportError(msg)
        try:
            table = pq.read_table(self.path, columns=wanted)
        except (OSError, pa.ArrowException) as e:
            msg = f"{self.path}: cannot read: {e}"
            raise ReportError(msg) from e
        for name in wanted:
            self._cache[name] = np.asarray(table.column(name).to_numpy(), dtype=np.float64)

    def time(self) -> FloatArray:
        """The recorded times [s]."""
        self.read(())
        return self._cache["time"]

    def column(self, name: str) -> FloatArray:
        """One recorded signal (SI units, as recorded)."""
        self.read((name,))
        return self._cache[name]

    def get(self, name: str) -> FloatArray | None:
        """The signal ``name``, or ``None`` if the run did not record it."""
        return self.column(name) if name in self.columns else None

    def release(self) -> None:
        """Forget the columns read so far (they are read again when asked for)."""
        self._cache.clear()


@dataclass
class Run:
    """One run of the report: its folder, what the study says about it, and its data."""

    key: str  # unique file-name stem of its figures
    label: str  # shown in titles and tables
    architecture: str
    profile: str
    folder: Path
    status: str  # "ok" | "failed" | "pending" | "unreadable"
    error: str = ""
    data: RunData | None = None
    #: ``summary.json`` as JSON values (what the figures and tables read); ``contents`` is
    #: the same as the typed :class:`vib.contract.RunSummary` for a run read from its folder
    summary: Mapping[str, Any] = field(default_factory=dict)
    parameters: str = ""
    contents: RunSummary | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok" and self.data is not None

    @property
    def units(self) -> Mapping[str, str]:
        return self.data.units if self.data is not None else {}

    def typed(self) -> RunSummary:
        """The typed summary (:attr:`contents`); :class:`ReportError` for a run without one."""
        if self.contents is None:
            msg = f"{self.folder}: the run's summary.json was not read"
            raise ReportError(msg)
        return self.contents

    def time(self) -> FloatArray:
        assert self.data is not None
        return self.data.time()

    def column(self, name: str) -> FloatArray:
        """A recorded signal; :class:`ReportError` naming the file if it was not recorded."""
        assert self.data is not None
        return self.data.column(name)


@dataclass
class Pair:
    """An inverse and a direct run of the same system."""

    inverse: Run
    direct: Run
    how: str  # why they were paired, for the report


def slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "_", text).strip("_") or "run"


def fmt(value: Any, digits: int = 4) -> str:
    """A number with ``digits`` significant digits, blank for missing values."""
    if value is None:
        return ""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not np.isfinite(number):
        return ""
    return f"{number:.{digits}g}"


def column_texts(values: Sequence[float | None], digits: int = 4) -> list[str]:
    """One column's numbers with the same decimals: ``digits`` significant for the largest.

    A column read down compares like with like: every cell has as many decimals as the
    largest magnitude needs for ``digits`` significant digits (so the decimal points line up
    when right-aligned). Columns spanning more than six decades fall back to ``digits``
    significant digits per cell. Missing and non-finite values are blank.
    """
    finite = [abs(v) for v in values if v is not None and np.isfinite(v)]
    biggest = max(finite, default=0.0)
    if biggest == 0.0:
        return ["" if v is None or not np.isfinite(v) else "0" for v in values]
    # the exponent of the largest magnitude once rounded (0.99999 -> 1.000, not 0.99999)
    exponent = int(f"{biggest:.{digits - 1}e}".partition("e")[2])
    decimals = max(0, digits - 1 - exponent)
    if decimals > 9:
        return [fmt(v, digits) for v in values]
    texts = []
    for v in values:
        if v is None or not np.isfinite(v):
            texts.append("")
            continue
        text = f"{v:.{decimals}f}"
        texts.append(f"{0.0:.{decimals}f}" if float(text) == 0.0 else text)  # no "-0.00"
    return texts


def _checked(read: Callable[[Path], Any], path: Path) -> Any:
    """What ``read`` (a :mod:`vib.record` reader) returns, its error as a :class:`ReportError`."""
    try:
        return read(path)
    except ReportError:
        raise
    except VibError as e:
        raise ReportError(str(e)) from None


def open_run_folder(folder: Path) -> tuple[RunData, RunSummary]:
    """A run folder's time series (unread) and its summary, read through :mod:`vib.record`."""
    ts, sj = folder / "timeseries.parquet", folder / "summary.json"
    for p in (ts, sj):
        if not p.is_file():
            msg = f"{folder}: not a run folder: {p.name} is missing"
            raise ReportError(msg)
    summary: RunSummary = _checked(read_summary, sj)
    return RunData(ts), summary


def run_from_folder(
    folder: Path, status: str = "ok", architecture: str = "", profile: str = ""
) -> Run:
    data, contents = open_run_folder(folder)
    prof = contents.provenance.profile
    return Run(
        key="",
        label=contents.label or contents.architecture or folder.name,
        architecture=architecture or contents.architecture or folder.name,
        profile=profile or (Path(prof.file).stem if prof is not None and prof.file else "-"),
        folder=folder,
        status=status,
        data=data,
        summary=contents.as_json(),
        parameters=" ".join(f"{k}={v}" for k, v in contents.parameters.items()),
        contents=contents,
    )


def load_study(source: Path) -> list[Run]:
    """The runs of a study folder, in ``study.json``'s order (read through :mod:`vib.record`)."""
    state = _checked(read_study_state, source)
    runs: list[Run] = []
    for entry in state.runs:
        folder = source / entry.folder
        arch, prof = entry.architecture, entry.profile
        params = " ".join(f"{k}={v}" for k, v in entry.spec.parameters)
        if entry.status in ("ok", "skipped"):
            try:
                run = run_from_folder(folder, "ok", arch, prof)
                run.parameters = run.parameters or params
            except VibError as e:  # one broken run folder must not hide the others
                run = Run("", arch, arch, prof, folder, "unreadable", str(e), parameters=params)
        else:
            run = Run("", arch, arch, prof, folder, entry.status, entry.error or "", parameters=params)
        runs.append(run)
    return runs


def name_runs(runs: Sequence[Run]) -> None:
    """Give every run a unique label (architecture, then profile/parameters if they vary)."""
    many_profiles = len({r.profile for r in runs}) > 1
    for run in runs:
        label = run.label
        if many_profiles:
            label += f" × {run.profile}"
        if run.parameters:
            label += f" [{run.parameters}]"
        run.label = label
    seen: dict[str, int] = {}
    for run in runs:
        seen[run.label] = seen.get(run.label, 0) + 1
    counts: dict[str, int] = {}
    for i, run in enumerate(runs, 1):
        if seen[run.label] > 1:
            counts[run.label] = counts.get(run.label, 0) + 1
            run.label += f" #{counts[run.label]}"
        run.key = f"r{i:02d}-{slug(run.label)[:48]}"


def match_run(ident: str, runs: list[Run], source: Path, option: str = "--pair") -> Run:
    """The run named on the command line: folder name or path, run-id prefix, label, architecture.

    A run folder outside ``source`` is added to ``runs``.
    """
    path = Path(ident)
    for run in runs:
        same_path = path.exists() and path.resolve() == run.folder.resolve()
        if ident in (run.folder.name, run.label) or same_path:
            return run
    by_id = [
        r for r in runs
        if len(ident) >= 6 and r.contents is not None and (r.contents.run_id or "").startswith(ident)
    ]
    by_arch = [r for r in runs if ident == r.architecture]
    for found in (by_id, by_arch):
        if len(found) == 1:
            return found[0]
        if len(found) > 1:
            names = ", ".join(r.folder.name for r in found)
            msg = f"{option} {ident!r}: matches {len(found)} runs ({names}); give a run folder name"
            raise ReportError(msg)
    if (path / "summary.json").is_file():  # a run folder outside the source: add it
        run = run_from_folder(path)
        runs.append(run)
        return run
    names = ", ".join(r.folder.name for r in runs) or "none"
    msg = (
        f"{option} {ident!r}: no run of {source} has this folder name, run id, label or "
        f"architecture, and it is not a run folder (runs: {names})"
    )
    raise ReportError(msg)


def find_pairs(runs: list[Run], pair: Sequence[str] | None, source: Path) -> list[Pair]:
    if pair is not None:
        if len(pair) != 2:
            msg = f"--pair: expected two runs (inverse, direct), got {len(pair)}"
            raise ReportError(msg)
        inverse, direct = (match_run(p, runs, source) for p in pair)
        if inverse is direct:
            msg = f"--pair {pair[0]!r} {pair[1]!r}: both name one run ({inverse.folder.name})"
            raise ReportError(msg)
        for r in (inverse, direct):
            if not r.ok:
                msg = f"--pair: run {r.folder.name} has no results (status {r.status})"
                raise ReportError(msg)
        return [Pair(inverse, direct, "given with --pair")]
    pairs = []
    for inverse in runs:
        for direct in runs:
            same = (
                direct.architecture == f"{inverse.architecture}_direct"
                and direct.profile == inverse.profile
                and direct.parameters == inverse.parameters
            )
            if same and inverse.ok and direct.ok:
                how = (
                    f"architectures {inverse.architecture} and {direct.architecture} "
                    f"on the profile {inverse.profile}"
                )
                pairs.append(Pair(inverse, direct, how))
    return pairs


def load_phases(run: Run, cache: PhaseCache) -> tuple[tuple[Phase, ...], str]:
    """The flight phases of the run's profile, and a note when they are unavailable."""
    prof = run.contents.provenance.profile if run.contents is not None else None
    file = prof.file if prof is not None else None
    if prof is None or not file:
        return (), "the run has no profile: no flight phases"
    if file not in cache:
        try:
            loaded = load_profile(file)
        except ProfileError as e:
            cache[file] = ((), f"flight phases not shown: cannot load the profile: {e}")
        else:
            note = ""
            if prof.sha256 and loaded.sha256 != prof.sha256:
                note = f"{file} has changed since the run: its phases may not match"
            cache[file] = (loaded.phases, note)
    return cache[file]


# --- ranking ------------------------------------------------------------------------------


def fuel_peak_key(summary: Mapping[str, Any]) -> tuple[float, float]:
    """The study's ranking of one run: fuel delta, then total peak power (missing: last)."""
    fuel = (summary.get("fuel") or {}).get("delta_kg")
    peak = (summary.get("total") or {}).get("peak_W")
    return (np.inf if fuel is None else float(fuel), np.inf if peak is None else float(peak))


def ranked_runs(runs: Sequence[Run]) -> list[Run]:
    """Runs in the comparison table's order: fuel delta, then total peak power (stable)."""
    return sorted(runs, key=lambda run: fuel_peak_key(run.summary))


def rank_key(row: Mapping[str, Any]) -> tuple[float, float, float]:
    """The study's ranking (comparison.md): failed runs last, then fuel delta, then peak."""
    fuel, peak = row.get("fuel_delta_kg"), row.get("total_peak_W")
    return (0.0 if row.get("status") == "ok" else 1.0,
            np.inf if fuel is None else float(fuel), np.inf if peak is None else float(peak))


def comparison_rows(
    source: Path, kind: str, runs: Sequence[Run]
) -> tuple[list[dict[str, Any]], str]:
    """The comparison rows (SI values, as in comparison.csv) and where they come from."""
    csv = source / "comparison.csv"
    if kind == "study" and csv.is_file():
        import pandas as pd

        try:
            table = pd.read_csv(csv)
        except (OSError, ValueError) as e:
            msg = f"{csv}: cannot read: {e}"
            raise ReportError(msg) from e
        rows = [
            {str(k): (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in r.items()}
            for r in table.to_dict(orient="records")
        ]
        return rows, "comparison.csv"
    # lazy: a study with its comparison.csv (the usual case) does not need vib.study (fmpy)
    from vib.study import PlannedRun, RunOutcome, RunSpec, StudyResult
    from vib.study import comparison_rows as study_rows

    outcomes = []
    for r in runs:
        c = r.contents
        spec = RunSpec(
            manifest=c.provenance.manifest if c is not None else "",
            parameters=tuple(c.parameters.items()) if c is not None else (),
        )
        run_id = (c.run_id or "") if c is not None else ""
        planned = PlannedRun(spec, run_id, str(r.folder), r.architecture, r.profile)
        status = "ok" if r.ok else "failed"
        outcomes.append(RunOutcome(planned, status, dict(r.summary) or None, r.error or None))
    where = "the runs' summaries"
    if kind == "study":
        where += " (the study has no comparison.csv)"
    return study_rows(StudyResult(source, outcomes)), where


def short_label(label: str) -> str:
    """A design point's ``slot=variant ...`` name as its variants (``a / b / c``)."""
    found = [SLOT_WORD.match(w) for w in label.split()]
    if not found or not all(found):
        return label
    return " / ".join(m.group(2) for m in found if m)


def energy_kwh(run: Run, group: str) -> float:
    domains = run.summary.get("domains") or {}
    entry = run.summary.get("total") if group == "total" else domains.get(group)
    return float(entry["energy_J"]) / J_PER_KWH if entry else np.nan


# --- probes and domains -------------------------------------------------------------------


NO_FLOW_W = 1e-6  # a probe whose |P| never exceeds this [W] carries no power ("no flow")


def no_flow(power: FloatArray) -> bool:
    """True when the power is zero up to round-off: nothing to plot but noise."""
    finite = power[np.isfinite(power)]
    return finite.size > 0 and float(np.max(np.abs(finite))) <= NO_FLOW_W


def domain_signals(run: Run) -> list[tuple[str, list[str], Mapping[str, Any]]]:
    """(name, probe signals, criteria) per domain, then the total, from the summary."""
    probes = run.summary.get("probes") or {}
    domains = run.summary.get("domains") or {}
    ordered = [d for d in DOMAINS if d in domains] + [d for d in domains if d not in DOMAINS]
    out = [(d, [probes[p]["signal"] for p in domains[d]["probes"]], domains[d]) for d in ordered]
    total = run.summary.get("total")
    if total and len(out) > 1:
        out.append(("total", [probes[p]["signal"] for p in total["probes"]], total))
    return out


def domain_powers(run: Run) -> list[tuple[str, FloatArray, Mapping[str, Any]]]:
    """(name, summed power [W], criteria) per domain, then the total, from the summary."""
    panels = domain_signals(run)
    assert run.data is not None
    run.data.read([s for _, signals, _ in panels for s in signals])
    return [(name, np.sum([run.column(s) for s in signals], axis=0), crit)
            for name, signals, crit in panels]


# --- direct vs inverse --------------------------------------------------------------------


def demand_pairs(columns: Sequence[str]) -> tuple[list[str], list[str]]:
    """The ``x.y_demand`` columns and their ``x.y`` counterparts."""
    cols = set(columns)
    demands = [c for c in columns if c.endswith("_demand") and c.removesuffix("_demand") in cols]
    return demands, [c.removesuffix("_demand") for c in demands]


def demand_components(columns: Sequence[str]) -> list[str]:
    """Components of a direct model: the ``x`` of every ``x.y_demand`` / ``x.y`` pair."""
    cols = set(columns)
    found = []
    for c in columns:
        if c.endswith("_demand") and c.removesuffix("_demand") in cols and "." in c:
            comp = c.split(".", 1)[0]
            if comp not in found:
                found.append(comp)
    return found


def pair_probe(pair: Pair) -> str | None:
    """The probe both runs record the same signal with; ``engine_shaft`` if there is one."""
    a, b = pair.inverse.typed().probes, pair.direct.typed().probes
    common = [p for p in a if p in b and a[p].signal == b[p].signal]
    if "engine_shaft" in common:
        return "engine_shaft"
    return common[0] if common else None


@dataclass(frozen=True, slots=True)
class ActuatorEnergy:
    """Electrical energy of one component over a run, and how it was obtained."""

    component: str
    energy: float  # [J]
    own: bool  # True: the FMU's own integral E_el (end - start); False: trapezoid of P_el
    trapezoid: float  # [J] trapezoid of the sampled P_el, for comparison


def actuator_energy(
    time: FloatArray, column: Callable[[str], FloatArray | None], component: str
) -> ActuatorEnergy | None:
    """``component``'s electrical energy: its own ``E_el`` when it has one, else ∫P_el dt.

    A model that integrates ``E_el`` inside the FMU at its internal step (EMADirect: RK4 at
    dt_max) integrates the current kicks between communication points that a trapezoid of
    ``P_el`` sampled on the grid misses; an algebraic model (the inverse EMA) has no energy
    state and its ``P_el`` is a smooth function of the sampled profile, so the trapezoid is
    its energy. ``None`` if the component records no ``P_el``.
    """
    p_el = column(f"{component}.P_el")
    if p_el is None:
        return None
    trap = float(energy_curve(time, p_el)[-1])
    e_el = column(f"{component}.E_el")
    if e_el is not None:
        return ActuatorEnergy(component, float(e_el[-1] - e_el[0]), True, trap)
    return ActuatorEnergy(component, trap, False, trap)


@dataclass(frozen=True, slots=True)
class PairNumbers:
    probe: str
    energy_inverse: float  # [J]
    energy_direct: float  # [J]
    time: FloatArray
    power_inverse: FloatArray
    power_direct: FloatArray  # on the inverse run's grid
    tracking: tuple[tuple[str, str, FloatArray], ...]  # (actual column, unit, demand - actual)
    # per direct-model component: (inverse, direct) electrical energy
    actuators: tuple[tuple[ActuatorEnergy, ActuatorEnergy], ...] = ()

    @property
    def energy_error(self) -> float:
        return self.energy_direct - self.energy_inverse

    @property
    def energy_error_percent(self) -> float:
        return 100.0 * self.energy_error / self.energy_inverse if self.energy_inverse else np.nan


def pair_numbers(pair: Pair, probe: str) -> PairNumbers:
    inv, dire = pair.inverse, pair.direct
    assert inv.data is not None
    assert dire.data is not None
    signal = inv.typed().probes[probe].signal
    t = inv.time()
    t_d = dire.time()
    p_inv = inv.column(signal)
    p_dir = dire.column(signal)
    same_grid = t.shape == t_d.shape and np.allclose(
        t, t_d, rtol=0.0, atol=1e-9 * max(1.0, abs(t[-1]))
    )
    if not same_grid:
        inside = (t >= t_d[0]) & (t <= t_d[-1])  # compare on the overlap, direct interpolated
        t, p_inv = t[inside], p_inv[inside]
        p_dir = np.interp(t, t_d, p_dir)
    tracking = []
    for demand, actual in zip(*demand_pairs(dire.data.columns), strict=True):
        err = dire.column(demand) - dire.column(actual)
        unit = dire.units.get(actual, "")
        if unit == "rad":
            err, unit = np.degrees(err), "deg"
        tracking.append((actual, unit, np.interp(t, t_d, err)))
    actuators = []
    for comp in demand_components(dire.data.columns):
        a_inv = actuator_energy(inv.time(), inv.data.get, comp)
        a_dir = actuator_energy(t_d, dire.data.get, comp)
        if a_inv is not None and a_dir is not None:
            actuators.append((a_inv, a_dir))
    return PairNumbers(probe, float(inv.typed().criteria[probe].energy_J),
                       float(dire.typed().criteria[probe].energy_J),
                       t, p_inv, p_dir, tuple(tracking), tuple(actuators))
