"""Stage 7b: optimisation over a manifest's parameters and a design space's variants.

``vib optimize`` sizes an architecture: it varies component parameters (continuous or
integer) and the variants of design-space slots (categorical), minimises one objective
taken from the run summary (differential evolution, then a compass-search polish) or finds
the Pareto set of several (NSGA-II), subject to constraints on any summary value. docs/optimize.md is the user's
guide; this docstring says how it is built.

Every evaluation is an ordinary study run (:mod:`vib.study`): a proposed design becomes a
:class:`~vib.study.RunSpec`, its content address is planned with
:func:`~vib.study.plan_runs`, and each generation's designs run together through
:func:`~vib.study.run_study`, in parallel on the local pool (``workers``) or on a Dask
cluster (``scheduler``). A finished run folder is skipped, so a design proposed twice runs
once, and an interrupted optimisation resumes: the optimisers are deterministic given their
seed (one :class:`numpy.random.Generator`, drawn only while proposing), so a rerun proposes
the same designs, finds their finished runs and repeats none of them. A budget
(``max_evaluations``) stops between or inside a generation; a rerun with a larger budget
replays the finished part and goes on, exactly as one uninterrupted run would.

Why our own optimisers rather than scipy's ``differential_evolution`` or pymoo: scipy
evaluates the constraints of each candidate on its own and before its objective, which
would run every simulation serially, once for the constraints; a generation must instead
be one batch of runs whose summaries give objectives and constraints together. The two
algorithms are short, textbook (Storn & Price 1997 best/1/bin with dither and Deb's 2000
feasibility rules; Deb et al. 2002 NSGA-II with constrained domination, SBX and polynomial
mutation), need no new dependency, and their every random draw is ours to replay.

The problem (variables, objectives, constraints and their checks) is
:mod:`vib.optimize_problem`, the two optimisers :mod:`vib.optimize_search`; this module
evaluates batches of designs as studies, drives the search and writes the result.

Output, in the optimisation folder ``DIR``::

    DIR/optimization.json   the problem, every evaluation (design, run id, objectives,
                            constraint values, feasibility), the best design or the Pareto set
    DIR/comparison.csv|md   every distinct run, as a study (``vib report DIR`` reads it)
    DIR/runs/<run>/         the run folders (vib.study)
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import time as _time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from vib import __version__
from vib import optimize_search as search
from vib.errors import StudyError
from vib.fileio import atomic_write_bytes
from vib.optimize_problem import (
    Constraint,
    Objective,
    Problem,
    Quantity,
    Variable,
    load_problem,
    parse_constraint,
    parse_objective,
    parse_quantity,
    parse_variable,
)
from vib.record import check_writable_folder
from vib.study import (
    RunSpec,
    StudyResult,
    plan_runs,
    run_study,
    write_comparison,
)

__all__ = [
    "Constraint",
    "Objective",
    "OptimizationResult",
    "Problem",
    "Quantity",
    "Variable",
    "load_problem",
    "optimize",
    "optimize_command",
    "parse_constraint",
    "parse_objective",
    "parse_quantity",
    "parse_variable",
]

#: The file an optimisation writes into its folder.
RESULT_NAME = "optimization.json"
#: Version of the optimization.json layout.
FORMAT_VERSION = 1

Array = npt.NDArray[np.float64]


# ---------------------------------------------------------------------------------------
# Evaluating a batch of designs as one study


class _BudgetSpent(Exception):
    """The evaluation budget ended inside or at the end of a batch."""


@dataclass
class OptimizationResult:
    """What :func:`optimize` did: the written data plus this session's counts and timings."""

    out_dir: Path
    data: dict[str, Any]
    executed: int = 0  # runs simulated in this session
    skipped: int = 0  # runs found finished (resumed, or a design proposed again)
    failed: int = 0
    seconds_total: float = 0.0
    seconds_in_runs: float = 0.0  # inside vib.study.run_study

    @property
    def best(self) -> dict[str, Any] | None:
        best = self.data.get("best")
        return best if isinstance(best, dict) else None

    @property
    def pareto(self) -> list[dict[str, Any]]:
        return list(self.data.get("pareto") or [])


class _Evaluator:
    """Turns genome batches into study runs and records every evaluation."""

    def __init__(self, problem: Problem, out: Path, budget: int | None, run_batch: Callable[[list[Any]], dict[str, Any]]) -> None:
        self.problem = problem
        self.out = out
        self.budget = budget
        self.run_batch = run_batch
        self.history: list[dict[str, Any]] = []
        self.cache: dict[Any, Any] = {}
        self.by_run: dict[str, dict[str, Any]] = {}  # run id -> outcome record
        self.planned: dict[str, Any] = {}  # run id -> PlannedRun (every distinct run)
        self.phase = "search"  # "polish" once DE's compass-search refinement starts

    def design(self, genome: Array) -> dict[str, Any]:
        return {v.name: v.decode(float(g)) for v, g in zip(self.problem.variables, genome, strict=True)}

    def __call__(self, genomes: Array, generation: int) -> tuple[Array, Array]:
        """Objectives (minimised; inf for a failed design) and constraint violations (0: feasible)."""
        n = len(genomes)
        if self.budget is not None:
            n = min(n, self.budget - len(self.history))
        p = self.problem
        entries: list[dict[str, Any]] = []
        todo: list[Any] = []
        for genome in genomes[:n]:
            design = self.design(genome)
            slots = dict(p.fixed) | {v.name: str(design[v.name]) for v in p.variables if v.kind == "slot"}
            base = tuple(sorted(slots.items()))
            entry: dict[str, Any] = {"evaluation": len(self.history) + len(entries), "generation": generation,
                                     "phase": self.phase, "design": design}
            entries.append(entry)
            why = p.space.infeasible(slots) if p.space is not None else None
            if why is not None:
                entry.update(status="infeasible", error=f"not a feasible combination: {why}")
                continue
            applies = p.applies.get(base, frozenset())
            parameters = tuple((v.name, design[v.name]) for v in p.variables if v.name in applies)
            subs = tuple((s, str(p.space.slots[s][c])) for s, c in slots.items()) if p.space is not None else ()
            label = " ".join(f"{s}={c}" for s, c in slots.items())
            spec = RunSpec(str(p.manifest), str(p.profile) if p.profile else None, parameters, subs, label,
                           tuple(slots.items()))
            (run,) = plan_runs([spec], self.out, self.cache)
            entry["run_id"] = run.run_id
            entry["folder"] = os.path.relpath(run.folder, self.out)
            if run.run_id not in self.by_run and run.run_id not in {r.run_id for r in todo}:
                todo.append(run)
            self.planned.setdefault(run.run_id, run)
        if todo:
            self.by_run.update(self.run_batch(todo))
        F = np.full((len(genomes), len(p.objectives)), np.inf)
        CV = np.full(len(genomes), np.inf)
        for i, entry in enumerate(entries):
            if "run_id" in entry:
                self._score(entry, self.by_run[entry["run_id"]])
            if entry.get("feasible") is not None and entry["status"] == "ok":
                F[i] = [o.sense * v for o, v in zip(p.objectives, entry["objectives"], strict=True)]
                CV[i] = entry["violation"]
        self.history.extend(entries)
        if self.budget is not None and len(self.history) >= self.budget:
            raise _BudgetSpent
        return F, CV

    def _score(self, entry: dict[str, Any], outcome: dict[str, Any]) -> None:
        p = self.problem
        if outcome["status"] == "failed":
            entry.update(status="failed", error=outcome["error"])
            return
        summary = outcome["summary"] or {}
        if summary.get("terminated"):
            t = summary["terminated"]
            entry.update(status="failed", error=f"{t.get('instance')} terminated the run at t={t.get('time')} s")
            return
        design = entry["design"]
        objectives = [o.quantity.value(summary, design) for o in p.objectives]
        missing = [o.text for o, v in zip(p.objectives, objectives, strict=True) if v is None or not math.isfinite(v)]
        sides = [c.values(summary, design) for c in p.constraints]
        missing += [c.text for c, (a, b) in zip(p.constraints, sides, strict=True)
                    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b))]
        if missing:
            entry.update(status="failed", error=f"the run does not report {', '.join(missing)}")
            return
        values = [float(v) for v in objectives if v is not None]
        violation = sum(c.violation(float(a), float(b)) for c, (a, b) in zip(p.constraints, sides, strict=True)
                        if a is not None and b is not None)
        entry.update(status="ok", objectives=values,
                     constraints=[float(a) for a, _ in sides if a is not None],
                     violation=violation, feasible=violation == 0.0)


# ---------------------------------------------------------------------------------------
# The optimisation


@contextmanager
def _optimize_lock(out: Path) -> Iterator[None]:
    """One optimisation at a time per folder (the study lock is taken per batch)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not a POSIX system: no locking
        yield
        return

    path = out / ".vib-optimize.lock"
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            msg = f"{out}: another optimisation is writing to this folder (lock file {path}); choose another --out"
            raise StudyError(msg) from None
        yield
    finally:
        os.close(fd)


#: The compass search's end: every real step below this fraction of its variable's range.
POLISH_TOL = 1e-3
#: The compass search's most batches.
POLISH_ITERATIONS = 30


def default_population(problem: Problem) -> int:
    """8, or 4 per variable when there are more than 2 (even, for NSGA-II's pairs)."""
    n = max(8, 4 * len(problem.variables))
    return n + n % 2


def optimize(
    problem: Problem,
    out_dir: str | Path,
    *,
    population: int | None = None,
    generations: int = 20,
    max_evaluations: int | None = None,
    seed: int = 0,
    tol: float = 1e-6,
    polish: bool = True,
    workers: int | None = None,
    scheduler: str | None = None,
    timeout: float | str | None = "auto",
    memory_limit_mb: int | None = None,
    force: bool = False,
    quiet: bool = True,
) -> OptimizationResult:
    """Optimise ``problem``, one batch of study runs per generation, into ``out_dir``.

    One objective: differential evolution; several: NSGA-II (module docstring). A design
    whose run fails, is cut short by an FMU, does not report an objective, or is not a
    feasible combination of the space counts as infeasible (it is kept in the history with
    its error). ``optimization.json`` is rewritten atomically after every generation.

    Parameters
    ----------
    population
        Designs per generation (default :func:`default_population`; at least 4).
    generations
        Generations at most (the first is the initial Latin hypercube sample).
    max_evaluations
        Stop after this many evaluations (proposed designs, repeats included).
    seed
        Seed of the optimiser's random generator; the same seed proposes the same designs.
    tol
        DE stops when every member is feasible and the objective's standard deviation is
        at most ``tol`` times its mean's magnitude, or when all members are one design.
    polish
        With one objective, refine DE's best design by a compass search (:func:`vib.optimize_search.polish`).
    force
        Replace an ``optimization.json`` that describes another problem (finished runs are
        reused either way: they are content-addressed).

    Raises
    ------
    StudyError
        Bad settings, a folder holding another problem's optimisation (without ``force``),
        a folder locked by another optimisation or study.
    """
    t_start = _time.perf_counter()
    pop_size = population if population is not None else default_population(problem)
    multi = len(problem.objectives) > 1
    if pop_size < 4:
        msg = f"--population {pop_size}: at least 4 designs per generation"
        raise StudyError(msg)
    pop_size += pop_size % 2 if multi else 0
    if generations < 1:
        msg = f"--generations {generations}: at least 1"
        raise StudyError(msg)
    if seed < 0:
        msg = f"--seed {seed}: expected a whole number >= 0"
        raise StudyError(msg)
    if not problem.variables:
        msg = "nothing to vary: give --vary component.parameter=LO:HI (or a --space with several variants)"
        raise StudyError(msg)
    out = Path(out_dir)
    check_writable_folder(out, "optimisation folder")
    out.mkdir(parents=True, exist_ok=True)
    algorithm = {"name": "nsga2" if multi else "differential_evolution", "population": pop_size, "seed": seed,
                 "polish": polish and not multi}
    described = problem.describe() | {"algorithm": algorithm}
    identity = hashlib.sha256(json.dumps(described, sort_keys=True).encode()).hexdigest()
    previous = out / RESULT_NAME
    if previous.is_file() and not force:
        try:
            old = json.loads(previous.read_text(encoding="utf-8")).get("problem_id")
        except (OSError, json.JSONDecodeError, AttributeError):
            old = None
        if old != identity:
            msg = (f"{previous}: holds an optimisation of another problem (variables, objectives, "
                   "constraints, seed or population differ); choose another --out or use --force")
            raise StudyError(msg)

    result = OptimizationResult(out, {})

    def run_batch(todo: list[Any]) -> dict[str, Any]:
        t0 = _time.perf_counter()
        study = run_study(todo, out, workers=workers, scheduler=scheduler, timeout=timeout,
                          memory_limit_mb=memory_limit_mb, quiet=quiet)
        result.seconds_in_runs += _time.perf_counter() - t0
        outcomes = {}
        for o in study.outcomes:
            result.executed += o.status in ("ok", "failed")
            result.skipped += o.status == "skipped"
            result.failed += o.status == "failed"
            outcomes[o.run.run_id] = {"status": "failed" if o.status == "failed" else "ok",
                                      "summary": o.summary, "error": o.error}
        return outcomes

    evaluator = _Evaluator(problem, out, max_evaluations, run_batch)
    bounds = np.array([v.genome_bounds() for v in problem.variables], dtype=np.float64)
    low, high = bounds[:, 0], bounds[:, 1]
    rng = np.random.default_rng(seed)

    def write(stopped: str) -> None:
        data = _result_data(problem, evaluator.history, described, identity, stopped,
                            {"generations": generations, "max_evaluations": max_evaluations, "tol": tol})
        result.data = data
        atomic_write_bytes(out / RESULT_NAME, (json.dumps(data, indent=2, allow_nan=False) + "\n").encode())

    def evaluate(genomes: Array, generation: int) -> tuple[Array, Array]:
        F, CV = evaluator(genomes, generation)
        write("running")
        return F, CV

    with _optimize_lock(out):
        try:
            if multi:
                stopped = search.nsga2(evaluate, low, high, pop_size, generations, rng)
            else:
                stopped, x, f, cv, last = search.differential_evolution(evaluate, low, high, pop_size, generations, rng,
                                                                  tol, evaluator.design)
                if polish and math.isfinite(f):
                    evaluator.phase = "polish"
                    stopped += ", polish: " + search.polish(evaluate, x, f, cv, problem.variables, last + 1,
                                                      POLISH_TOL, POLISH_ITERATIONS)
        except _BudgetSpent:
            stopped = "max_evaluations"
        write(stopped)
        if evaluator.planned:  # every distinct run as one study table (all finished: skipped)
            plan = list(evaluator.planned.values())
            t0 = _time.perf_counter()
            write_comparison(StudyResult(out, run_study(plan, out, workers=1, quiet=True).outcomes))
            result.seconds_in_runs += _time.perf_counter() - t0
    result.seconds_total = _time.perf_counter() - t_start
    return result


def _result_data(problem: Problem, history: list[dict[str, Any]], described: dict[str, Any], identity: str,
                 stopped: str, budget: dict[str, Any]) -> dict[str, Any]:
    """The content of optimization.json."""
    ok = [h for h in history if h.get("feasible")]
    data: dict[str, Any] = {
        "vib_version": __version__,
        "format": FORMAT_VERSION,
        "problem_id": identity,
        **described,
        "budget": budget,
        "stopped": stopped,
        "evaluations": len(history),
        "distinct_runs": len({h["run_id"] for h in history if "run_id" in h}),
        "feasible_evaluations": len(ok),
        "history": history,
    }
    senses = [o.sense for o in problem.objectives]
    if len(senses) == 1:
        best = None
        for h in ok:  # the first of the lowest (history order: deterministic)
            if best is None or senses[0] * h["objectives"][0] < senses[0] * best["objectives"][0]:
                best = h
        data["best"] = best
    else:
        seen: set[str] = set()
        unique = []
        for h in ok:
            if h["run_id"] not in seen:
                seen.add(h["run_id"])
                unique.append(h)
        pts = [np.array([s * v for s, v in zip(senses, h["objectives"], strict=True)]) for h in unique]
        pareto = [h for i, h in enumerate(unique)
                  if not any(search.dominates(pts[j], 0.0, pts[i], 0.0) for j in range(len(unique)) if j != i)]
        data["pareto"] = sorted(pareto, key=lambda h: (h["objectives"], h["evaluation"]))
    return data


# ---------------------------------------------------------------------------------------
# Command line (a lazy subcommand of vib.cli)


def optimize_command(args: argparse.Namespace) -> int:
    """``vib optimize`` (its parser is :func:`vib.cli.add_optimize_parser`)."""
    if args.tol < 0 or not math.isfinite(args.tol):
        msg = f"--tol {args.tol}: expected a finite number >= 0"
        raise StudyError(msg)
    problem = load_problem(manifest=args.manifest, space=args.space, profile=args.profile, vary=args.vary,
                           objectives=args.objective, constraints=args.constraint)
    if args.dry_run:
        print(json.dumps(problem.describe(), indent=2))
        return 0
    result = optimize(problem, args.out, population=args.population, generations=args.generations,
                      max_evaluations=args.max_evaluations, seed=args.seed, tol=args.tol,
                      polish=not args.no_polish, workers=args.workers,
                      scheduler=args.scheduler, timeout=args.timeout, memory_limit_mb=args.memory_limit,
                      force=args.force, quiet=args.quiet or args.json)
    data = result.data
    chosen = [data["best"]] if data.get("best") else list(data.get("pareto") or [])
    if args.json:
        print(json.dumps({
            "out": str(args.out), "stopped": data["stopped"], "evaluations": data["evaluations"],
            "executed": result.executed, "skipped": result.skipped, "failed": result.failed,
            "best": data.get("best"), "pareto": data.get("pareto"),
        }, indent=2))
    else:
        print(_format_result(problem, data, result))
    return 0 if chosen else 1


def _format_result(problem: Problem, data: Mapping[str, Any], result: OptimizationResult) -> str:
    lines = [(f"{data['algorithm']['name']}: {data['evaluations']} evaluations ({result.executed} runs executed, "
              f"{result.skipped} found finished, {result.failed} failed), stopped: {data['stopped']}")]
    chosen = [data["best"]] if data.get("best") else list(data.get("pareto") or [])
    if not chosen:
        lines.append("no feasible design found")
    head = [v.name for v in problem.variables] + [o.text for o in problem.objectives]
    if chosen:
        lines.append("best design:" if data.get("best") else f"Pareto set ({len(chosen)} designs):")
        lines.append("  " + "  ".join(head) + "  run")
        for h in chosen:
            cells = [_fmt(h["design"][v.name]) for v in problem.variables] + [_fmt(x) for x in h["objectives"]]
            lines.append("  " + "  ".join(cells) + f"  {h['run_id'][:12]}")
    lines.append(f"-> {Path(result.out_dir) / RESULT_NAME}")
    return "\n".join(lines)


def _fmt(value: object) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)
