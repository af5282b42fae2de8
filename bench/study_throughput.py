"""Study throughput: runs/s of the seed example swept over a parameter, 1 vs 2 workers.

Each run is a separate child process (as in every study), so the figure includes process
start-up, FMU extraction and loading, the simulation, the criteria and writing the run
folder. The two figures are measured in the same invocation and reported as a ratio.

    python bench/study_throughput.py            # 8 runs per measurement
    python bench/study_throughput.py --smoke    # 2 runs, for CI (asserts nothing about time)
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def measure(n_runs: int, workers: int, tmp: Path) -> float:
    from vib.study import plan_study, run_study

    values = ",".join(f"{0.40 + 0.01 * i:.2f}" for i in range(n_runs))
    out = tmp / f"w{workers}"
    plan = plan_study([ROOT / "architectures" / "seed_example.yaml"], out, sets=[f"generator.R_source={values}"])
    assert len(plan) == n_runs
    t0 = time.perf_counter()
    result = run_study(plan, out, workers=workers, quiet=True)
    elapsed = time.perf_counter() - t0
    failed = result.failed
    if failed:
        msg = f"{len(failed)} runs failed: {failed[0].error}"
        raise SystemExit(msg)
    return n_runs / elapsed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smoke", action="store_true", help="tiny size for CI")
    parser.add_argument("--runs", type=int, default=8)
    args = parser.parse_args(argv)
    n = 2 if args.smoke else args.runs
    with tempfile.TemporaryDirectory(prefix="vib-bench-study-") as d:
        tmp = Path(d)
        # build the reference FMUs once, outside the measurement
        from vib.simulation import validate

        validate(ROOT / "architectures" / "seed_example.yaml")
        one = measure(n, 1, tmp)
        two = measure(n, 2, tmp)
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    print(f"study of {n} seed-example runs (50 s at 10 ms, each in its own child process)")
    print(f"  1 worker : {one:6.2f} runs/s")
    print(f"  2 workers: {two:6.2f} runs/s")
    print(f"  speed-up 2 vs 1 workers: {two / one:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
