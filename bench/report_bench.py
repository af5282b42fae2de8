#!/usr/bin/env python
"""Time and peak memory of ``vib report`` on a study folder (issue 15, target 3).

Usage::

    python bench/report_bench.py STUDY_DIR            # e.g. a 39-run design space
    python bench/report_bench.py STUDY_DIR --vib /path/to/another/checkout
    python bench/report_bench.py --smoke              # a 2-run study of the seed example

Make the design-space study once (about 10 min on 2 cores)::

    python -m vib compare --space architectures/space.yaml --out /tmp/space39

Each measurement runs ``vib report STUDY_DIR --out <tmp> --force`` in a fresh Python process
(imports included, as a user waits for them) that reports its own peak resident set size
(``resource.getrusage(RUSAGE_SELF).ru_maxrss``), its wall time and its CPU time (user +
system: less sensitive to a loaded machine than the wall time); the bench prints them with
the number of PNGs written. ``--vib`` puts another checkout first on ``PYTHONPATH`` (to measure
the code before a change against the same study). Nothing is asserted: the numbers depend on
the machine and its load.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: Runs in the child (``python -P``: the working directory is not put on sys.path, so
#: ``--vib`` decides which vib is imported): the CLI, then its resource usage as the last line.
_CHILD = """
import json, resource, sys, time
t0 = time.perf_counter()
from vib.cli import main
code = main(sys.argv[1:])
wall = time.perf_counter() - t0
usage = resource.getrusage(resource.RUSAGE_SELF)  # ru_maxrss: kilobytes on Linux
print(json.dumps({"exit": code, "wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime,
                  "peak_mb": usage.ru_maxrss / 1024}))
"""


def measure(study: Path, out: Path, vib_root: Path, extra: list[str]) -> dict[str, float]:
    """One ``vib report`` in a fresh process: wall time, peak RSS [MB], PNGs written."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(vib_root), *filter(None, [os.environ.get("PYTHONPATH")])])}
    command = [sys.executable, "-P", "-c", _CHILD, "report", str(study), "--out", str(out), "--force",
               *extra]
    t0 = time.perf_counter()
    proc = subprocess.run(command, capture_output=True, text=True, env=env, check=False)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0 or not proc.stdout.strip():
        msg = f"vib report failed (exit {proc.returncode}):\n{proc.stderr[-3000:]}"
        raise SystemExit(msg)
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    if result["exit"] != 0:
        msg = f"vib report exited {result['exit']}:\n{proc.stderr[-3000:]}"
        raise SystemExit(msg)
    return {"process_s": elapsed, "report_s": result["wall_s"], "cpu_s": result["cpu_s"],
            "peak_mb": result["peak_mb"],
            "pngs": len(list(out.glob("*.png")))}


def smoke_study(folder: Path) -> Path:
    """A 2-run study (the seed example, inverse and direct) on its 50 s profile."""
    study = folder / "study"
    command = [sys.executable, "-m", "vib", "compare", str(ROOT / "architectures" / "seed_example.yaml"),
               str(ROOT / "architectures" / "seed_example_direct.yaml"), "--out", str(study), "--quiet"]
    subprocess.run(command, check=True, capture_output=True, text=True,
                   env={**os.environ, "PYTHONPATH": str(ROOT)})
    return study


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("study", type=Path, nargs="?", help="study folder (written by vib compare)")
    parser.add_argument("--vib", type=Path, default=ROOT, help="vib checkout to measure (default: this one)")
    parser.add_argument("--repeat", type=int, default=1, help="measurements (default 1)")
    parser.add_argument("--runs", default=None, help="passed to vib report --runs")
    parser.add_argument("--smoke", action="store_true", help="a 2-run seed-example study, once")
    args = parser.parse_args(argv)
    if args.study is None and not args.smoke:
        parser.error("give a study folder, or --smoke")
    extra = ["--runs", args.runs] if args.runs else []
    with tempfile.TemporaryDirectory(prefix="vib-report-bench-") as tmp:
        study = smoke_study(Path(tmp)) if args.smoke else args.study
        runs = len(json.loads((study / "study.json").read_text(encoding="utf-8"))["runs"])
        print(f"vib report of {study} ({runs} runs), vib from {args.vib}")
        print(f"{'#':>2}  {'process [s]':>11}  {'report [s]':>10}  {'CPU [s]':>7}  "
              f"{'peak RSS [MB]':>13}  {'PNGs':>4}")
        for i in range(1 if args.smoke else args.repeat):
            r = measure(study, Path(tmp) / f"report{i}", args.vib, extra)
            print(f"{i + 1:>2}  {r['process_s']:>11.1f}  {r['report_s']:>10.1f}  {r['cpu_s']:>7.1f}  "
                  f"{r['peak_mb']:>13.0f}  {r['pngs']:>4}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
