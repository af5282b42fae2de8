"""Optimiser overhead: time in vib.optimize versus in the runs, and evaluations/min, 1 vs 2 workers.

A differential-evolution optimisation of the seed example (generator droop R_source and
no-load loss P_0, objective: the shaft's peak power; each run 50 s at 10 ms in its own child
process, as in every study) is done from scratch with 1 and then 2 local workers, and then
replayed once (every run found finished). Reported per measurement:

* evaluations/min: evaluations over the optimisation's wall time;
* time in the runs: inside ``vib.study.run_study`` (child processes, run folders, the
  comparison written after every generation);
* the optimiser's overhead per evaluation: the rest of the wall time (proposing designs,
  planning their content addresses, writing optimization.json) over the evaluations;
* the replay: a rerun of the same optimisation, which proposes the same designs, finds
  their runs and executes none (its time per evaluation is the cost of resuming); its
  overhead is split into the once-per-session set-up (the first content address loads the
  manifest and FMU information) and the rest per evaluation.

    python bench/optimize_bench.py            # population 6 x 2 generations (12 evaluations)
    python bench/optimize_bench.py --smoke    # population 4 x 1 generation, for CI (asserts nothing about time)
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


def setup_seconds(problem: Any, out: Path) -> float:
    """What a session pays once: the first content address (the manifest and FMUs loaded)."""
    from vib.study import RunSpec, plan_runs

    t0 = time.perf_counter()
    plan_runs([RunSpec(str(problem.manifest), None, (("generator.R_source", 0.44),))], out, {})
    return time.perf_counter() - t0


def measure(problem: Any, out: Path, population: int, generations: int, workers: int) -> dict[str, float]:
    from vib.optimize import optimize

    result = optimize(problem, out, population=population, generations=generations, seed=0, polish=False,
                      workers=workers)
    n = result.data["evaluations"]
    if result.failed:
        msg = f"{result.failed} runs failed"
        raise SystemExit(msg)
    return {
        "evaluations": n, "executed": result.executed, "skipped": result.skipped,
        "total_s": result.seconds_total, "runs_s": result.seconds_in_runs,
        "overhead_ms": 1e3 * (result.seconds_total - result.seconds_in_runs) / n,
        "per_min": 60.0 * n / result.seconds_total,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smoke", action="store_true", help="tiny size for CI")
    parser.add_argument("--population", type=int, default=6)
    parser.add_argument("--generations", type=int, default=2)
    args = parser.parse_args(argv)
    population, generations = (4, 1) if args.smoke else (args.population, args.generations)
    from vib.optimize import load_problem

    problem = load_problem(manifest=ROOT / "architectures" / "seed_example.yaml",
                           vary=["generator.R_source=0.3:0.6", "generator.P_0=100:200"],
                           objectives=["engine_shaft.peak"])  # also builds the reference FMUs, unmeasured
    with tempfile.TemporaryDirectory(prefix="vib-bench-optimize-") as d:
        tmp = Path(d)
        one = measure(problem, tmp / "w1", population, generations, 1)
        two = measure(problem, tmp / "w2", population, generations, 2)
        replay = measure(problem, tmp / "w2", population, generations, 2)
        setup = setup_seconds(problem, tmp / "w2")
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    print(f"DE on the seed example, population {population} x {generations} generation(s) "
          f"({one['evaluations']:.0f} evaluations; runs of 50 s at 10 ms, each in its own child process)")
    for name, m in (("1 worker ", one), ("2 workers", two), ("replay, 2 workers", replay)):
        print(f"  {name}: {m['per_min']:7.1f} evaluations/min, {m['executed']:.0f} runs executed, "
              f"{m['skipped']:.0f} found finished; in runs {m['runs_s']:.2f} s of {m['total_s']:.2f} s "
              f"({100 * m['runs_s'] / m['total_s']:.1f} %); optimiser overhead {m['overhead_ms']:.1f} ms/evaluation")
    per_eval = 1e3 * (replay["total_s"] - replay["runs_s"] - setup) / replay["evaluations"]
    rest = f"{per_eval:.1f} ms" if per_eval > 0 else f"below this measurement's noise ({per_eval:+.1f} ms)"
    print(f"  of the replay's overhead: {setup:.2f} s once per session (the first content address loads the "
          f"manifest and FMUs), {rest} per evaluation (propose, plan, write optimization.json)")
    print(f"  speed-up 2 vs 1 workers: {two['per_min'] / one['per_min']:.2f}x; "
          f"replay vs first run: {replay['per_min'] / two['per_min']:.1f}x the evaluations/min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
