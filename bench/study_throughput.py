"""Study throughput: runs/min of the seed example swept over a parameter, local and on Dask.

Each run is a separate child process (as in every study), so the figure includes process
start-up, FMU extraction and loading, the simulation, the criteria and writing the run
folder. Measured in one process, one after the other, so that the ratios compare like with
like on a machine whose load changes:

* the local pool with 1 and 2 workers;
* with ``--dask``, a Dask ``LocalCluster`` of 1 and 2 worker processes (one thread each;
  ``vib.cluster``: inputs shipped as blobs, results shipped back and written by the client).

Every configuration first runs a one-run study that is not counted (*warm-up*): it starts
the local forkserver, or the Dask workers' forkservers and imports; its time, less that of
a warm run, is the **cold start** a fresh worker costs once. The counted study then runs
``--runs`` runs (steady state, as on a cluster that stays up between studies).

The shipping overhead per run is the difference of the seconds per run of Dask and of the
local pool with one worker, next to the parts ``vib.cluster`` measures per run
(:attr:`vib.cluster.RemoteOutcome.timing`: prepare, inputs laid out on the worker, results
read back, collect) and the bytes shipped (inputs once per worker, results every run).

    python bench/study_throughput.py            # 8 runs per measurement
    python bench/study_throughput.py --dask     # and on Dask with 1 and 2 workers
    python bench/study_throughput.py --smoke    # 2 runs, for CI (asserts nothing about time)
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
SEED = ROOT / "architectures" / "seed_example.yaml"


@dataclass
class Measurement:
    runs_per_min: list[float] = field(default_factory=list)  # one per round
    cold_s: float = float("nan")  # the one-run warm-up study [s]
    timing: list[dict[str, float]] = field(default_factory=list)  # per counted Dask run


def _study(n_runs: int, first: float, out: Path, workers: int, scheduler: str | None) -> float:
    """Seconds for a study of ``n_runs`` runs whose R_source values start at ``first``."""
    from vib.study import plan_study, run_study

    values = ",".join(f"{first + 0.0001 * i:.4f}" for i in range(n_runs))
    plan = plan_study([SEED], out, sets=[f"generator.R_source={values}"])
    assert len(plan) == n_runs
    t0 = time.perf_counter()
    result = run_study(plan, out, workers=workers, scheduler=scheduler, quiet=True)
    elapsed = time.perf_counter() - t0
    if result.failed:
        msg = f"{len(result.failed)} runs failed: {result.failed[0].error}"
        raise SystemExit(msg)
    return elapsed


def measure(m: Measurement, n_runs: int, workers: int, tmp: Path, scheduler: str | None, round_: int) -> None:
    """Round 0 starts with a one-run warm-up study; then ``n_runs`` counted runs."""
    import vib.cluster

    remote = vib.cluster.run_remote

    def recording(*args: Any, **kwargs: Any) -> Iterator[Any]:
        for outcome in remote(*args, **kwargs):
            m.timing.append(dict(outcome.timing))
            yield outcome

    out = tmp / f"{'dask' if scheduler else 'local'}-w{workers}"
    if round_ == 0:
        m.cold_s = _study(1, 0.3000, out, workers, scheduler)
    vib.cluster.run_remote = recording  # type: ignore[assignment]  # vib.study imports it per study
    try:
        elapsed = _study(n_runs, 0.4000 + 0.01 * round_, out, workers, scheduler)
    finally:
        vib.cluster.run_remote = remote  # type: ignore[assignment]
    m.runs_per_min.append(60.0 * n_runs / elapsed)


def shipped_bytes(tmp: Path) -> tuple[int, int]:
    """(input bytes, result bytes) of one run of the study."""
    from vib.cluster import prepare_job
    from vib.study import plan_study

    run = plan_study([SEED], tmp / "sizes")[0]
    job = prepare_job(run.run_id, run.folder, run.spec.manifest)
    inputs = sum(len(b) for b in job.blobs.values())
    folder = next((tmp / "local-w1" / "runs").iterdir())
    results = sum(p.stat().st_size for p in folder.iterdir() if p.name != "error.json")
    return inputs, results


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smoke", action="store_true", help="tiny size for CI")
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--rounds", type=int, default=3, help="measurements of each configuration, interleaved")
    parser.add_argument("--dask", action="store_true", help="also on a Dask LocalCluster (1 and 2 workers)")
    args = parser.parse_args(argv)
    n, rounds = (2, 1) if args.smoke else (args.runs, args.rounds)
    configs: list[tuple[str, int]] = [("local", 1), ("local", 2)] + ([("dask", 1), ("dask", 2)] if args.dask else [])
    results = {c: Measurement() for c in configs}
    with tempfile.TemporaryDirectory(prefix="vib-bench-study-") as d, contextlib.ExitStack() as stack:
        tmp = Path(d)
        # build the reference FMUs once, outside the measurement
        from vib.simulation import validate

        validate(SEED)
        scheduler: dict[tuple[str, int], str | None] = {c: None for c in configs}
        if args.dask:
            from distributed import LocalCluster

            for w in (1, 2):  # both up for the whole benchmark (an idle worker costs next to nothing)
                cluster = stack.enter_context(LocalCluster(n_workers=w, threads_per_worker=1, processes=True,
                                                           host="127.0.0.1", dashboard_address=None))
                scheduler["dask", w] = cluster.scheduler_address
        load = os.getloadavg()[0]
        for r in range(rounds):  # interleaved: a change of the machine's load hits every configuration
            for c in configs:
                measure(results[c], n, c[1], tmp, scheduler[c], r)
        load_after = os.getloadavg()[0]
        sizes = shipped_bytes(tmp) if args.dask else None
    one = results["local", 1].runs_per_min
    print(f"machine: {os.cpu_count()} cores, Python {sys.version.split()[0]}, "
          f"load average {load:.1f} before, {load_after:.1f} after")
    print(f"studies of {n} seed-example runs (50 s at 10 ms, each in its own child process), {rounds} round(s) "
          "after a 1-run warm-up; median runs/min, and the median of each round's ratio to the local pool's 1 worker")
    for (kind, w), m in results.items():
        name = f"{'local' if kind == 'local' else 'Dask, '} {w} worker{'s' if w > 1 else ''}"
        ratio = statistics.median(x / y for x, y in zip(m.runs_per_min, one, strict=True))
        print(f"  {name:17}: {statistics.median(m.runs_per_min):7.1f} runs/min  ({ratio:.2f}x local 1 worker; "
              f"rounds {', '.join(f'{x:.1f}' for x in m.runs_per_min)}; cold start + 1 run {m.cold_s:.1f} s)")
    if args.dask and sizes is not None:
        d1, d2 = results["dask", 1], results["dask", 2]
        per_run = statistics.median(60 / x - 60 / y for x, y in zip(d1.runs_per_min, one, strict=True))
        timing = d1.timing + d2.timing

        def median(key: str) -> float:
            values = [t[key] for t in timing if key in t]
            return statistics.median(values) if values else float("nan")

        ratio = statistics.median(x / y for x, y in zip(d2.runs_per_min, d1.runs_per_min, strict=True))
        print(f"  Dask 2 vs 1 workers: {ratio:.2f}x")
        print(f"  shipping overhead per run (Dask vs local, 1 worker): {per_run:+.2f} s; measured parts "
              f"(median): prepare {median('prepare') * 1e3:.0f} ms, inputs laid out {median('inputs') * 1e3:.0f} ms, "
              f"results read {median('results') * 1e3:.0f} ms, collect {median('collect') * 1e3:.0f} ms; "
              f"the isolated run itself {median('run'):.2f} s")
        print(f"  bytes per run: inputs {sizes[0] / 1e3:.0f} kB (shipped once per worker), "
              f"results {sizes[1] / 1e3:.0f} kB (every run)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
