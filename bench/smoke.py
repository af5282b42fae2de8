"""Run every benchmark at smoke size: each must run to the end; nothing is asserted about time.

CI runs ``python bench/smoke.py``. Each benchmark runs in its own process with ``--smoke``;
the script exits non-zero if any of them fails, and prints their output.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
SCRIPTS = ("criteria_bench.py", "overhead.py", "peers.py", "mission.py", "study_throughput.py",
           "startup.py", "report_bench.py", "optimize_bench.py")


def main() -> int:
    """Run each benchmark with --smoke; return the number of failures."""
    failures = 0
    for name in SCRIPTS:
        script = BENCH / name
        if not script.is_file():
            print(f"== {name}: not present, skipped")
            continue
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, str(script), "--smoke"], capture_output=True, text=True, check=False)
        status = "ok" if proc.returncode == 0 else f"FAILED (exit {proc.returncode})"
        print(f"== {name} --smoke: {status} in {time.perf_counter() - t0:.1f} s")
        print(proc.stdout.rstrip())
        if proc.returncode != 0:
            print(proc.stderr.rstrip())
            failures += 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
