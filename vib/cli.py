"""Command-line interface: ``vib <subcommand>``.

Exit codes:

* 0: done;
* 1: a simulation ran and failed: an FMU crashed, hung past the time limit, exceeded the
  memory limit, returned an error status, produced NaN, or an algebraic loop did not
  converge (``vib run``), or at least one run of a study failed (``vib compare``);
* 2: bad input: argument values out of range or not numbers (checked before anything is
  simulated), an invalid manifest, profile or FMU, an output folder that cannot be written,
  a study folder locked by another study. One message on stderr, no traceback;
* 64 (``EX_USAGE`` of sysexits.h): the command line does not parse: an unknown command or
  option, a missing or extra argument, a value not among the choices (argparse's usage
  message on stderr);
* 130 / 143: interrupted by SIGINT (Ctrl-C) / stopped by SIGTERM; running children are
  killed and their temporary folders removed, finished runs of a study are kept.

Any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

# Start-up: ``vib --help``, ``vib <cmd> --help`` and usage errors import only what the parser
# needs (argparse, pathlib); vib.errors (dataclasses, typing), logging, signal and every
# command's modules are imported once a command runs (tests/test_startup.py). This is the
# reason for every function-level import in this module; they are not commented one by one.
import argparse
import importlib
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from vib import __version__

TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import Any

    from vib.contract import RunSummary

#: The exit code of a command line that does not parse (sysexits.h ``EX_USAGE``); bad
#: values and bad input files exit 2.
EX_USAGE = 64


def _run_failures() -> tuple[type[Exception], ...]:
    """What ends ``vib run`` with exit 1: the simulation ran and failed (not bad input)."""
    from vib.errors import (
        AlgebraicLoopError,
        FMUCallError,
        FMUCrashError,
        MemoryLimitError,
        NonFiniteValueError,
        RunTimeoutError,
    )

    return (FMUCrashError, RunTimeoutError, MemoryLimitError, FMUCallError, NonFiniteValueError,
            AlgebraicLoopError)  # fmt: skip


Handler = Callable[[argparse.Namespace], int]


class _Parser(argparse.ArgumentParser):
    """argparse with two exit codes: 2 for a refused value, :data:`EX_USAGE` for the rest.

    A value that an argument's type refuses (``--step -1``, ``--workers two``: the type raised
    while argparse converted it) is bad input, exit 2 like a bad file; a command line that
    does not fit the grammar (unknown option, missing argument, invalid choice) is a usage
    error. Subcommand parsers are of this class too (argparse makes them of the parent's).
    """

    def error(self, message: str) -> None:  # type: ignore[override]
        converting = sys.exc_info()[1]
        refused = converting is not None and isinstance(
            converting.__context__, argparse.ArgumentTypeError | ValueError | TypeError
        )
        self.print_usage(sys.stderr)
        self.exit(2 if refused else EX_USAGE, f"{self.prog}: error: {message}\n")

#: The least ``--memory-limit`` [MB]. The limit caps the *growth* of a run's address space
#: once it starts; mapping the libraries (lxml, the FMUs, the native kernel) takes several MB
#: of it, and a 4-FMU reference run needs 13 to 16 MB (below that it cannot read its model
#: descriptions, or its FMUs crash). 64 MB leaves room for the smallest real run.
MIN_MEMORY_MB = 64


# ---------------------------------------------------------------------------------------
# Argument types: out-of-range values are refused by argparse (exit 2) before any work


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        msg = f"expected a number (got {text!r})"
        raise argparse.ArgumentTypeError(msg) from None
    if not math.isfinite(value):
        msg = f"must be a finite number (got {text})"
        raise argparse.ArgumentTypeError(msg)
    return value


def _seconds(text: str) -> float:
    value = _number(text)
    if value <= 0:
        msg = f"must be a positive number of seconds (got {text})"
        raise argparse.ArgumentTypeError(msg)
    return value


def _timeout(text: str) -> float | str | None:
    if text.strip().lower() in ("auto", "none"):
        return None if text.strip().lower() == "none" else "auto"
    try:
        return _seconds(text)
    except argparse.ArgumentTypeError as e:
        msg = f"{e}; or 'auto' (derived from the grid) or 'none' (no limit)"
        raise argparse.ArgumentTypeError(msg) from None


def _whole(text: str, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        msg = f"expected a whole number{what} (got {text!r})"
        raise argparse.ArgumentTypeError(msg) from None
    if value < 1:
        msg = f"must be at least 1 (got {text})"
        raise argparse.ArgumentTypeError(msg)
    return value


def _workers(text: str) -> int:
    return _whole(text, " of runs")


def _count(text: str) -> int:
    return _whole(text, "")


def _megabytes(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        msg = f"expected a whole number of megabytes (got {text!r})"
        raise argparse.ArgumentTypeError(msg) from None
    if value < MIN_MEMORY_MB:
        msg = (
            f"must be at least {MIN_MEMORY_MB} MB (got {text}): it caps the growth of a run's "
            "address space, and loading the FMUs' and vib's libraries alone takes several MB"
        )
        raise argparse.ArgumentTypeError(msg)
    return value


def _samples(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        msg = f"expected a whole number of samples (got {text!r})"
        raise argparse.ArgumentTypeError(msg) from None
    if value < 2:
        msg = f"must be at least 2 samples for a distribution (got {text})"
        raise argparse.ArgumentTypeError(msg)
    return value


MAX_RUNS = 10_000  # vib.study.MAX_RUNS (not imported here: the parser stays light)

TIMEOUT_HELP = (
    "wall-clock limit per run [s], counted from its first communication point (start-up "
    "and FMU loading get at least 60 s of their own); 'auto' (default): "
    "600 s + 10 ms x components x steps; 'none': no limit"
)


def _cmd_build_fmus(args: argparse.Namespace) -> int:
    from vib import fmu_build

    built = fmu_build.build_fmus(
        names=args.names or None,
        fmi_versions=tuple(args.fmi_version) if args.fmi_version else (2, 3),
        out_dir=args.out,
    )
    for path in built:
        print(path)
    return 0


def _cmd_inspect(args: argparse.Namespace) -> int:
    from vib import fmu, fmu_build

    path = args.fmu
    if not path.exists():
        names = fmu_build.reference_names()
        if str(path) not in names:
            from vib.errors import FMULoadError

            raise FMULoadError(path, f"file not found, and not a reference FMU name ({', '.join(names)})")
        path = fmu.resolve_fmu(str(path), None, args.fmi_version)  # a reference FMU, as in manifests
    if args.json:
        print(_json(fmu.model_info_dict(fmu.read_model_info(path))))
    else:
        print(fmu.describe_fmu(path), end="")
    return 0


def _not_a_point_manifest(path: Path) -> str | None:
    """What to say when ``vib validate`` is given a design space or a template, else None."""
    import re

    from vib.errors import VibError
    from vib.manifest import read_yaml

    if path.suffix.lower() not in (".yaml", ".yml") or not path.is_file():
        return None
    try:
        data, _lines = read_yaml(path)
    except VibError:
        return None  # validate reports it
    if not isinstance(data, dict):
        return None
    if "slots" in data and "template" in data:
        slots = data.get("slots") or {}
        n = 1
        for variants in slots.values() if isinstance(slots, dict) else ():
            n *= max(len(variants or {}), 1)
        return (f"{path} is a design space ({len(slots)} slots, {n} combinations before its "
                f"constraints), not an architecture: run them with 'vib compare --space {path}' "
                "('--dry-run' lists the feasible ones), or validate one point manifest")
    if "variants" in data:
        return None  # a point manifest: validated as usual
    open_slots = sorted({m for system in (data.get("systems") or {}).values() if isinstance(system, dict)
                         for m in re.findall(r"\{(\w+)\}", str(system.get("file", "")))})
    if open_slots:
        return (f"{path} is a template with open slots ({', '.join(open_slots)}), not an architecture: "
                "validate a point manifest that fills them ('template:' plus 'variants:', e.g. "
                "architectures/conventional.yaml), or run a design space over it with 'vib compare --space'")
    return None


def _cmd_validate(args: argparse.Namespace) -> int:
    from vib.simulation import validate

    what = _not_a_point_manifest(args.manifest)
    if what is not None:
        print(f"vib validate: {what}", file=sys.stderr)
        return 2

    wired = validate(args.manifest, args.profile)
    arch = wired.architecture
    if args.json:
        print(_json({
            "manifest": str(arch.path), "ok": True, "components": list(arch.components),
            "nodes": list(arch.nodes), "connections": len(arch.connections),
            "profile_inputs": len(wired.profile_bindings),
            "loops": [{"name": lp.name, "variables": list(lp.variables),
                       "tear": [wired.slot_names[t] for t in lp.tear]} for lp in wired.loops],
            "notes": list(wired.notes),
        }))
        return 0
    print(
        f"{arch.path}: OK: {len(arch.components)} components, {len(arch.nodes)} nodes, "
        f"{len(arch.connections)} connections, {len(wired.profile_bindings)} profile inputs, "
        f"{len(wired.loops)} algebraic loop(s)"
    )
    for loop in wired.loops:
        tears = ", ".join(wired.slot_names[t] for t in loop.tear)
        print(f"  {loop.name}: {len(loop.variables)} variables, tearing {tears}")
    return 0


def _json(data: object) -> str:
    """JSON for --json output (numpy scalars and paths as plain values)."""
    import json

    return json.dumps(data, indent=2, default=lambda v: v.item() if hasattr(v, "item") else str(v))


def _format_criteria(summary: RunSummary) -> str:
    """The probes' criteria and the fuel delta as a text table."""
    rows = [("probe", "domain", "energy [kWh]", "average [kW]", "peak [kW]", "at [s]", "T [s]")]
    for name, c in summary.criteria.items():
        rows.append((
            name, c.domain, f"{c.energy_J / 3.6e6:.6g}", f"{c.average_W / 1e3:.4f}",
            f"{c.peak_W / 1e3:.4f}", f"{c.peak_time_s:.3f}", f"{c.window_s:g}",
        ))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(v.rjust(w) if i > 1 else v.ljust(w) for i, (v, w) in enumerate(zip(r, widths, strict=True))) for r in rows]
    fuel = summary.fuel
    if fuel is not None:
        text = f"fuel delta: {fuel.delta_kg:.4f} kg"
        if fuel.delta_percent is not None and fuel.baseline_kg is not None:
            text += f" ({fuel.delta_percent:.3f} % of {fuel.baseline_kg:.1f} kg baseline)"
        lines.append(text)
    lines += [f"note: {note}" for note in summary.notes]
    return "\n".join(lines)


def run_child(
    arch: Any, out: Path, profile: Path | None, force: bool, grid: tuple[float | None, float | None, float | None],
    engine: str, *, complete: bool = True,
) -> tuple[str, int, float, dict[str, Any]]:
    """``vib run``'s work in its isolated child: simulate, write the run folder, summarize.

    ``complete=False``: the Parquet files only; the caller checks the summary and writes it
    (:func:`vib.record.complete_run`).
    """
    from vib.isolation import propose_grid_timeout, tracking
    from vib.simulation import run_to_folder

    source = profile if profile is not None else arch.profile
    prof = None
    if source is not None:  # vib.profile only for a run with a profile
        from vib.profile import load_profile

        prof = load_profile(source)
    start, stop, step = grid
    propose_grid_timeout(arch, prof, start, stop, step)
    result, summary = run_to_folder(
        arch, out, profile=prof, force=force, start=start, stop=stop, step=step, engine=engine,
        complete=complete, **tracking(),
    )
    return result.architecture.name, result.n_steps, result.wall_time, summary


def run_manifest_child(
    out: Path, profile: Path | None, force: bool, grid: tuple[float | None, float | None, float | None], engine: str,
) -> tuple[str, int, float, dict[str, Any]]:
    """``vib run``'s simulation, in the isolated child, of the architecture its parent validates.

    One interpreter starts, and its work is split over two processes (two cores): the
    parent (:func:`_cmd_run`) forks this child as soon as the arguments are parsed
    (:func:`vib.isolation.run_isolated` ``fork=True``), then checks the run folder and loads
    and validates the manifest (pydantic, PyYAML) in the order ``vib run`` always had, while
    this child imports numpy, fmpy, pyarrow and the simulation, none of which import
    pydantic. The parent sends the architecture as :func:`vib.manifest.frozen` values
    (:mod:`vib.architecture`); bad input is refused in the parent, before any simulation
    time is spent (this child is then killed). The child simulates and writes the Parquet
    files; the parent checks the summary and writes ``summary.json`` (last: it marks the
    run complete). Returns the architecture's name, the steps, the wall time and the summary.
    """
    import gc

    from vib.isolation import isolation_context

    # Start-up (the modules) allocates objects that stay alive: the cyclic collector's passes
    # over them cost more than the stepping of a 10^5-step chain. It is off until the
    # modules of every run are imported and the architecture is here; then what exists is
    # frozen (never traversed again: this is a one-run process) and it runs as usual.
    enabled = gc.isenabled()
    gc.disable()
    # numpy's OpenBLAS starts a thread per core when it is imported, and the threads spin
    # waiting for work for a while: 50-100 ms of the core the parent validates on. A run's
    # BLAS calls (node sums, the Newton steps of loops of a few unknowns) are far below
    # OpenBLAS's threading thresholds and run on one thread anyway: the same bits
    # (tests/test_startup.py). A value the user set is kept.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    try:
        for module in ("vib.simulation", "pyarrow"):  # the run's, and writing its folder
            importlib.import_module(module)
        context = isolation_context()
        if context is None:
            msg = "run_manifest_child runs under vib.isolation.run_isolated(..., feed=...)"
            raise RuntimeError(msg)
        arch = context.fed()
    finally:
        gc.freeze()
        if enabled:
            gc.enable()
    return run_child(arch, out, profile, force, grid, engine, complete=False)


def _run_feed(manifest: Path, fmi_version: int | None, out: Path, force: bool) -> Callable[[Callable[[Any], None]], None]:
    """What ``vib run``'s parent does while its child starts (see :func:`run_manifest_child`).

    pydantic looks for plugins when it builds its first validator: it reads the entry points
    of every installed distribution (6 ms here, more in a larger environment). vib's models
    use none: the search is skipped while the validators are built and the manifest is
    loaded (``PYDANTIC_DISABLE_PLUGINS=__all__``), unless the variable is set already (the
    user's value is kept); the environment is as it was afterwards (the child has its copy
    from before). A plugin only observes validations: the results and errors are the same.
    """

    def feed(send: Callable[[Any], None]) -> None:
        import gc

        enabled = gc.isenabled()
        gc.disable()  # class building and validation: nothing to collect
        preset = os.environ.get("PYDANTIC_DISABLE_PLUGINS")
        if preset is None:
            os.environ["PYDANTIC_DISABLE_PLUGINS"] = "__all__"
        try:
            from vib.fileio import check_run_folder, check_writable_folder

            check_run_folder(out, force=force)
            check_writable_folder(out, "run folder")
            from vib.contract import RunSummary
            from vib.manifest import frozen, load_architecture

            arch = load_architecture(manifest)
            if fmi_version:
                arch = arch.with_fmi_version(fmi_version)
            send(frozen(arch))
            # while the child simulates: the summary's validator (built on first use) and its
            # writer, which check and write the summary when the child is done
            RunSummary.model_rebuild()
            importlib.import_module("vib.record")
        finally:
            if preset is None:
                os.environ.pop("PYDANTIC_DISABLE_PLUGINS", None)
            if enabled:
                gc.enable()

    return feed


def _cmd_run(args: argparse.Namespace) -> int:
    from vib.errors import VibError
    from vib.isolation import run_isolated

    out = args.out or Path("runs") / Path(args.manifest).stem
    if args.start is not None and args.stop is not None and args.stop <= args.start:
        msg = f"--stop {args.stop:g} must be after --start {args.start:g}"
        raise VibError(msg)
    # in a child process: a crashing or hanging FMU ends the run with a message, not vib; this
    # process checks the folder and the manifest meanwhile (run_manifest_child)
    try:
        name, n_steps, wall, summary = run_isolated(
            run_manifest_child, out, args.profile, args.force, (args.start, args.stop, args.step), args.engine,
            timeout=args.timeout, memory_limit_mb=args.memory_limit, fork=True,
            feed=_run_feed(args.manifest, args.fmi_version, out, args.force),
        )
    except _run_failures() as e:
        print(f"vib run: the run failed: {e}", file=sys.stderr)
        return 1
    from vib.record import complete_run

    model = complete_run(out, summary)
    if args.json:
        print(_json(summary))
    else:
        print(f"{name}: {n_steps} steps in {wall:.2f} s -> {out}")
        print(_format_criteria(model))
    return 0


def _cmd_criteria(args: argparse.Namespace) -> int:
    from vib.record import read_run, summary_model, write_summary
    from vib.simulation import recompute_criteria

    run = read_run(args.run_dir)
    summary = recompute_criteria(run, window=args.window)
    checked = write_summary(args.run_dir, summary) if args.write else summary_model(summary)
    if args.json:
        print(_json(checked.as_json()))
    else:
        print(_format_criteria(checked))
    if args.write:
        print(f"wrote {Path(args.run_dir) / 'summary.json'}", file=sys.stderr)
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    import json

    from vib.errors import StudyError
    from vib.study import comparison_rows, plan_study, run_study, summary_table

    if not args.manifests and args.space is None:
        msg = "give one or more manifests, or --space SPACE"
        raise StudyError(msg)
    out = args.out
    if not args.dry_run:
        from vib.record import check_writable_folder

        check_writable_folder(out, "study folder")  # before planning and simulating
    if args.sample is not None or args.vary or args.sensitivity or args.method or args.seed is not None:
        from vib import uncertainty  # docs/uncertainty.md

        return uncertainty.command(args)
    if args.profile_family is not None:  # generated missions, cached in OUT/profiles (vib/uncertainty.py)
        from vib.uncertainty import family_profiles

        args.profile = [*(args.profile or ()), *family_profiles(args.profile_family, out)]
    plan = plan_study(args.manifests, out, profiles=args.profile or (), sets=args.set or (), space=args.space,
                      max_runs=args.max_runs)  # fmt: skip
    if args.dry_run:
        for run in plan:
            print(f"{run.run_id[:12]}  {run.architecture}  x  {run.profile}")
        print(f"{len(plan)} runs")
        return 0
    if (out / "comparison.csv").exists() and not args.force and not (out / "study.json").exists():
        msg = f"{out}: holds a comparison.csv that vib did not write as a study; choose another --out or use --force"
        raise StudyError(msg)
    scheduler = args.scheduler
    if args.cluster is not None:
        from vib.cluster import cluster_argument

        scheduler = cluster_argument(args.cluster, args.scheduler)
    result = run_study(
        plan, out, workers=args.workers, scheduler=scheduler, force=args.force,
        timeout=args.timeout, memory_limit_mb=args.memory_limit, quiet=args.quiet or args.json,
    )
    failed = result.failed
    if args.json:
        print(json.dumps({
            "out": str(out),
            "runs": len(result.outcomes),
            "failed": len(failed),
            "skipped": sum(o.status == "skipped" for o in result.outcomes),
            "results": [
                {"architecture": o.run.architecture, "profile": o.run.profile, "status": o.status,
                 "run_id": o.run.run_id, "error": o.error,
                 "fuel_delta_kg": o.contents.fuel.delta_kg if o.contents and o.contents.fuel else None,
                 "total_peak_W": o.contents.total.peak_W if o.contents and o.contents.total else None}
                for o in result.outcomes
            ],
        }, indent=2))
    elif not args.quiet:
        print(summary_table(comparison_rows(result)), end="")
        print(f"{len(result.outcomes)} runs, {len(failed)} failed -> {out}/comparison.csv, comparison.md "
              "(every domain's energy and average, every probe's peak, the itemised fuel)")
    for o in failed:
        print(f"vib compare: run {o.run.architecture} x {o.run.profile} failed: {o.error}", file=sys.stderr)
    return 1 if failed else 0


def _cmd_plot_profile(args: argparse.Namespace) -> int:
    from vib.errors import ReportError
    from vib.profile import load_profile
    from vib.report import plot_profile

    profile = load_profile(args.profile)
    # next to the profile's data file (never silently into the working directory)
    out = args.out or profile.path.with_name(f"{profile.name}.png")
    if out.is_dir():
        out = out / f"{profile.name}.png"
    if out.exists() and not args.force:
        msg = f"{out}: exists; use --force to replace it, or --out to write elsewhere"
        raise ReportError(msg)
    path = plot_profile(profile, out, args.channel or None, overwrite=args.force)
    print(path)
    return 0


#: Subcommands whose parsers live in other modules: ``vib --help`` lists them with this help
#: and imports nothing; their full parser is built only when the command is given. vib.check
#: reads FMUs through numpy and fmpy, so its parser lives in the light vib.check_cli (``vib
#: check --help`` imports neither); vib.report (numpy, matplotlib) likewise in vib.report_cli;
#: vib.ssp imports lxml and pydantic.
_LAZY_COMMANDS = {
    "check": ("vib.cli", "_add_check_parser",
              "check a (supplier) FMU: archive, model description, binary, role contract, smoke run"),
    "report": ("vib.cli", "_add_report_parser",
               "write an HTML report with figures for a study or a run folder"),
    # its parser is below (vib.ssp imports lxml and pydantic: ``export-ssp --help`` needs neither)
    "export-ssp": ("vib.cli", "add_ssp_parser",
                   "write an architecture as an SSP 1.0 archive (SSD + SSV + FMUs)"),
    "optimize": ("vib.cli", "add_optimize_parser",
                 "size an architecture: optimise parameters and variants for objectives"),
}


def _cmd_check(args: argparse.Namespace) -> int:
    from vib.check import check_command

    return check_command(args)


def _add_check_parser(subparsers: Any) -> None:
    from vib.check_cli import add_check_parser

    add_check_parser(subparsers, _cmd_check)


def _cmd_report(args: argparse.Namespace) -> int:
    from vib.report import report_command

    return report_command(args)


def _add_report_parser(subparsers: Any) -> None:
    from vib.report_cli import add_report_parser

    add_report_parser(subparsers, _cmd_report)


def _cmd_export_ssp(args: argparse.Namespace) -> int:
    from vib.ssp import export_ssp

    out = export_ssp(args.manifest, args.out, args.profile, force=args.force)
    print(f"wrote {out}")
    return 0


def _cmd_optimize(args: argparse.Namespace) -> int:
    from vib.optimize import optimize_command

    return optimize_command(args)


def add_optimize_parser(subparsers: Any) -> None:
    """Register ``vib optimize`` (its work is in :mod:`vib.optimize`, imported when it runs)."""
    p = subparsers.add_parser(
        "optimize", help="size an architecture: optimise parameters and variants for objectives",
        description="Vary component parameters (--vary comp.param=LO:HI[:int]) and design-space slots "
        "(--space, --vary slot=A,B) to minimise one objective (differential evolution) or find the "
        "Pareto set of several (NSGA-II), subject to --constraint. Each evaluation is a study run: "
        "a rerun resumes and repeats nothing. See docs/optimize.md.",
    )
    p.add_argument("manifest", type=Path, nargs="?", default=None, help="architecture manifest (or give --space)")
    p.add_argument("--space", type=Path, default=None, help="design space: its slots become categorical variables")
    p.add_argument("--profile", type=Path, default=None, help="profile instead of the manifest's")
    p.add_argument("--vary", action="append", default=[], metavar="COMP.PARAM=LO:HI[:int] | SLOT=A,B",
                   help="a design variable (repeatable)")
    p.add_argument("--objective", action="append", default=[], metavar="[max:]KEY",
                   help="minimise KEY: fuel, fuel_percent, fuel_total, weight, weight_fuel, peak, average, "
                   "energy, PROBE.peak|average|energy, domain:D.STAT, summary:PATH (repeatable: Pareto set)")
    p.add_argument("--constraint", action="append", default=[], metavar="'KEY<=VALUE UNIT'",
                   help="e.g. 'bus_1.peak <= 120 kW' (repeatable)")
    p.add_argument("--out", type=Path, default=Path("optimization"), help="output folder (default: optimization)")
    p.add_argument("--population", type=_count, default=None, metavar="N",
                   help="designs per generation (default: max(8, 4 per variable))")
    p.add_argument("--generations", type=_count, default=20, metavar="N", help="generations at most (default 20)")
    p.add_argument("--max-evaluations", type=_count, default=None, metavar="N",
                   help="stop after N evaluations (a rerun with a larger N goes on)")
    p.add_argument("--seed", type=int, default=0, help="seed of the optimiser (default 0)")
    p.add_argument("--tol", type=float, default=1e-6, help="DE convergence: relative spread of the objective")
    p.add_argument("--no-polish", action="store_true",
                   help="one objective: skip the compass-search refinement of DE's best design")
    p.add_argument("--workers", type=_workers, default=None, help="local runs at a time (default: cores)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS|FILE",
                   help="Dask scheduler: tcp://host:8786 or its scheduler.json (docs/cluster.md)")
    p.add_argument("--timeout", type=_timeout, default="auto", metavar="SECONDS",
                   help="wall-clock limit per run [s]; 'auto' (default): derived from the grid; 'none': no limit "
                   "(as vib compare)")
    p.add_argument("--memory-limit", type=_megabytes, default=None, metavar="MB",
                   help=f"memory limit per run [MB] (at least {MIN_MEMORY_MB})")
    p.add_argument("--dry-run", action="store_true", help="check the problem and stop")
    p.add_argument("--force", action="store_true", help="replace an optimization.json of another problem")
    p.add_argument("--quiet", action="store_true", help="no progress")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(handler=_cmd_optimize)


def add_ssp_parser(subparsers: Any) -> None:
    """Register ``vib export-ssp MANIFEST [--profile P] --out X.ssp [--force]``."""
    p = subparsers.add_parser(
        "export-ssp",
        help="write an architecture as an SSP 1.0 archive (SSD + SSV + FMUs)",
        description="Write an architecture as an SSP 1.0 archive: components, connections with "
        "their transformations, parameters (SSV), the FMUs, nodes as generated summing FMUs and the "
        "profile as a generated source FMU. See docs/ssp.md.",
    )
    p.add_argument("manifest", type=Path, help="architecture manifest (YAML)")
    p.add_argument("--profile", type=Path, default=None, help="profile instead of the manifest's")
    p.add_argument("--out", type=Path, required=True, help="the .ssp file to write")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(handler=_cmd_export_ssp)


#: The help line of each built-in command in ``vib --help`` (the lazy ones: :data:`_LAZY_COMMANDS`).
_COMMAND_HELP = {
    "build-fmus": "compile the reference FMUs (FMI 2.0 and 3.0)",
    "inspect": "print the variables and capabilities of an FMU",
    "validate": "check a manifest against its FMUs and profile",
    "run": "simulate one architecture and assess its power criteria",
    "compare": "run and compare architectures x profiles (x parameter sets)",
    "plot-profile": "plot a flight profile's channels with its phases",
    "criteria": "recompute the power criteria of a saved run",
}


def _add_build_fmus_parser(sub: Any) -> None:
    p = sub.add_parser("build-fmus", help=_COMMAND_HELP["build-fmus"])
    p.add_argument("names", nargs="*", help="components to build (default: all)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default: build/fmus)")
    p.add_argument(
        "--fmi-version", type=int, choices=(2, 3), action="append", help="only this FMI version"
    )
    p.set_defaults(handler=_cmd_build_fmus)


def _add_inspect_parser(sub: Any) -> None:
    p = sub.add_parser(
        "inspect", help=_COMMAND_HELP["inspect"],
        description="Print an FMU's interfaces, capabilities and variables (name, causality, type, "
        "unit, start, direct dependencies, aliases). FMU is a file, or the name of a reference FMU "
        "(as a manifest's fmu: accepts), built on first use.",
    )
    p.add_argument("fmu", type=Path, help="an .fmu file, or a reference FMU name such as Generator")
    p.add_argument("--json", action="store_true", help="print the model information as JSON")
    p.add_argument("--fmi-version", type=int, choices=(2, 3), default=2,
                   help="FMI version of a reference FMU (default 2)")
    p.set_defaults(handler=_cmd_inspect)


def _add_validate_parser(sub: Any) -> None:
    p = sub.add_parser("validate", help=_COMMAND_HELP["validate"])
    p.add_argument("manifest", type=Path, help="architecture manifest (YAML) or SSP file")
    p.add_argument("--profile", type=Path, default=None, help="profile instead of the manifest's")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(handler=_cmd_validate)


def _add_run_parser(sub: Any) -> None:
    p = sub.add_parser("run", help=_COMMAND_HELP["run"])
    p.add_argument("manifest", type=Path, help="architecture manifest (YAML) or SSP file")
    p.add_argument("--profile", type=Path, default=None, help="profile instead of the manifest's")
    p.add_argument("--json", action="store_true", help="print the run's summary as JSON")
    p.add_argument("--out", type=Path, default=None, help="run folder (default: runs/<manifest>)")
    p.add_argument("--force", action="store_true", help="overwrite an existing run folder")
    p.add_argument("--start", type=_number, default=None, help="start time [s]")
    p.add_argument("--stop", type=_number, default=None, help="stop time [s]")
    p.add_argument("--step", type=_seconds, default=None, help="communication step [s]")
    p.add_argument("--timeout", type=_timeout, default="auto", metavar="SECONDS", help=TIMEOUT_HELP)
    p.add_argument("--memory-limit", type=_megabytes, default=None, metavar="MB",
                   help=f"memory limit of the run [MB] (at least {MIN_MEMORY_MB})")
    p.add_argument("--fmi-version", type=int, choices=(2, 3), default=None,
                   help="build and use the reference FMUs for this FMI version (default 2)")
    p.add_argument("--engine", choices=("auto", "native", "python"), default="auto",
                   help="stepping engine: native C kernel, the Python reference, or auto (default)")
    p.set_defaults(handler=_cmd_run)


def _add_compare_parser(sub: Any) -> None:
    p = sub.add_parser("compare", help=_COMMAND_HELP["compare"])
    p.add_argument("manifests", nargs="*", type=Path, help="architecture manifests")
    p.add_argument("--space", type=Path, default=None, help="design space: every feasible combination")
    p.add_argument("--profile", type=Path, action="append", help="profile (repeatable; default: each manifest's)")
    p.add_argument("--set", action="append", metavar="COMP.PARAM=V[,V...]", help="parameter values (repeatable; lists are swept)")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    p.add_argument("--workers", type=_workers, default=None, help="local runs at a time (default: cores)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS|FILE",
                   help="Dask scheduler: tcp://host:8786 or its scheduler.json (docs/cluster.md)")
    p.add_argument("--cluster", type=Path, default=None, metavar="FILE.yaml",
                   help="build a Dask cluster for the study: local, SLURM, PBS, ... (docs/cluster.md)")
    p.add_argument("--timeout", type=_timeout, default="auto", metavar="SECONDS", help=TIMEOUT_HELP)
    p.add_argument("--memory-limit", type=_megabytes, default=None, metavar="MB",
                   help=f"memory limit per run [MB] (at least {MIN_MEMORY_MB})")
    p.add_argument("--force", action="store_true", help="rerun runs that are already complete")
    p.add_argument("--max-runs", type=_workers, default=MAX_RUNS, metavar="N",
                   help=f"refuse a study of more runs than this (default {MAX_RUNS})")
    p.add_argument("--dry-run", action="store_true", help="list the planned runs and stop")
    p.add_argument("--quiet", action="store_true", help="no progress and no table")
    p.add_argument("--json", action="store_true", help="print a machine-readable summary")
    u = p.add_argument_group("uncertainty (docs/uncertainty.md)")
    u.add_argument("--sample", type=_samples, default=None, metavar="N",
                   help="draw N parameter sets of the --vary inputs (Saltelli: N base rows)")
    u.add_argument("--vary", action="append", metavar="[NAME=][ARCH:]COMP.PARAM=DIST",
                   help="uncertain input; DIST lo:hi, normal(mean,sd) or normal(mean,sd,lo,hi) (repeatable)")
    u.add_argument("--seed", type=int, default=None, help="seed of the sampling design (default 0)")
    u.add_argument("--method", choices=("lhs", "sobol", "saltelli"), default=None,
                   help="Latin hypercube (default), Sobol sequence, or Saltelli's design (Sobol indices)")
    u.add_argument("--sensitivity", action="store_true", help="Sobol indices: same as --method saltelli")
    u.add_argument("--profile-family", type=Path, default=None, metavar="FILE.yaml",
                   help="profiles generated by profiles/make_profiles.py from mission parameters")
    p.set_defaults(handler=_cmd_compare)


def _add_plot_profile_parser(sub: Any) -> None:
    p = sub.add_parser("plot-profile", help=_COMMAND_HELP["plot-profile"])
    p.add_argument("profile", type=Path, help="profile data file, sidecar or stem")
    p.add_argument("--out", type=Path, default=None,
                   help="PNG file or folder (default: <name>.png next to the profile's data file)")
    p.add_argument("--channel", action="append", help="only these channels (repeatable)")
    p.add_argument("--force", action="store_true", help="overwrite an existing PNG")
    p.set_defaults(handler=_cmd_plot_profile)


def _add_criteria_parser(sub: Any) -> None:
    p = sub.add_parser("criteria", help=_COMMAND_HELP["criteria"])
    p.add_argument("run_dir", type=Path, help="run folder written by vib run or vib compare")
    p.add_argument("--window", type=_seconds, default=None, help="window T [s] for every probe")
    p.add_argument("--write", action="store_true", help="update the run's summary.json")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(handler=_cmd_criteria)


def _parser(command: str | None = None) -> argparse.ArgumentParser:
    """vib's parser; only ``command``'s subparser is built in full.

    Every other command is listed with its help line alone (as ``vib --help`` shows it): the
    full parsers of all commands took 7 ms to build (argparse makes a help formatter, which
    asks the terminal its size, for every argument), most of a ``vib --help`` and more than a
    third of what ``vib run``'s parent does before its child starts. ``command`` is the first
    word that is not an option (:func:`main`); None or an unknown word builds none in full.
    """
    parser = _Parser(
        prog="vib",
        description="Virtual Iron Bird: co-simulate aircraft equipment FMUs and assess "
        "their non-propulsive power and fuel cost.",
    )
    parser.add_argument("--version", action="version", version=f"vib {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    builtin: dict[str, Callable[[Any], None]] = {
        "build-fmus": _add_build_fmus_parser, "inspect": _add_inspect_parser, "validate": _add_validate_parser,
        "run": _add_run_parser, "compare": _add_compare_parser, "plot-profile": _add_plot_profile_parser,
    }  # fmt: skip
    commands: list[tuple[str, Callable[[Any], None] | tuple[str, str], str]] = [
        *((name, add, _COMMAND_HELP[name]) for name, add in builtin.items()),
        *((name, (module, function), text) for name, (module, function, text) in _LAZY_COMMANDS.items()),
        ("criteria", _add_criteria_parser, _COMMAND_HELP["criteria"]),
    ]
    for name, add, text in commands:
        if name != command:
            sub.add_parser(name, help=text, add_help=False)
        elif callable(add):
            add(sub)
        else:
            getattr(importlib.import_module(add[0]), add[1])(sub)
    return parser


class _Terminated(BaseException):
    """SIGTERM, raised in the main thread so that every ``finally`` runs (children killed)."""


def _on_sigterm(signum: int, frame: object) -> None:
    raise _Terminated


def main(argv: Sequence[str] | None = None) -> int:
    """Run the vib command line; return the process exit code (see the module doc)."""
    words = list(sys.argv[1:] if argv is None else argv)
    parser = _parser(next((w for w in words if not w.startswith("-")), None))
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # a usage error (64) or a refused value (2), printed; --help, --version (0)
        return e.code if isinstance(e.code, int) else EX_USAGE
    import contextlib
    import logging
    import signal

    from vib.errors import VibError

    level = logging.DEBUG if args.verbose else logging.INFO
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    handler: Handler = args.handler
    previous = None
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread: leave SIGTERM alone
        previous = None
    try:
        return handler(args)
    except VibError as e:
        print(f"vib {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"vib {args.command}: interrupted", file=sys.stderr)
        return 128 + signal.SIGINT
    except _Terminated:
        print(f"vib {args.command}: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM
    except BrokenPipeError:
        # the reader went away (``vib inspect X --json | head``): stop quietly, as cat does
        with contextlib.suppress(OSError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def console() -> int:
    """The ``vib`` console script and ``python -m vib``: :func:`main`, whose code the process
    exits with right after. What the command built is frozen first (:func:`gc.freeze`): the
    interpreter's last collections at exit then skip it (20-50 ms after a ``vib run`` here,
    for objects that exit frees anyway). Callers in a longer-lived process use :func:`main`.
    """
    import gc

    code = main()
    gc.freeze()
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(console())
