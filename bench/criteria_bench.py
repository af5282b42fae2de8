"""Benchmark vib.criteria on long signals (10^7 samples by default).

Times :func:`vib.criteria.power_criteria` (energy, average and the exact peak search) and
:func:`vib.criteria.energy_curve` for the linear and cubic interpolants, on an uneven ~1 ms
grid with a noisy multi-tone power signal (the noise gives P(t) - P(t - T) millions of sign
changes, the worst case for the peak search). Prints wall time, samples per second and the
peak resident memory of the process.

Usage::

    python bench/criteria_bench.py            # 10^7 samples, linear and cubic
    python bench/criteria_bench.py --n 1e6    # another size
    python bench/criteria_bench.py --smoke    # 10^4 samples: a quick check that it runs (CI)
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from vib.criteria import Interpolation, energy_curve, power_criteria

WINDOW = 2.0  # [s], the seed's Figure 11 window


def _signal(n: int, seed: int = 0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """An uneven grid of mean step 1 ms and P = 100 kW + tones + 1 kW noise [W]."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.5e-3, 1.5e-3, n))
    p = (
        1e5
        + 2e4 * np.sin(2 * np.pi * t / 7.0)
        + 5e3 * np.sin(2 * np.pi * t / 0.9)
        + rng.normal(0.0, 1e3, n)
    )
    return t, p


def _timed(func: Callable[[], object]) -> tuple[float, object]:
    start = time.perf_counter()
    out = func()
    return time.perf_counter() - start, out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print one line per case."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=float, default=1e7, help="number of samples (default 1e7)")
    parser.add_argument("--smoke", action="store_true", help="10^4 samples, for CI")
    parser.add_argument(
        "--interpolation",
        choices=("linear", "cubic"),
        action="append",
        help="only this interpolant (repeatable; default both)",
    )
    args = parser.parse_args(argv)
    n = 10_000 if args.smoke else int(args.n)
    interpolations: list[Interpolation] = args.interpolation or ["linear", "cubic"]
    t, p = _signal(n)
    print(f"criteria benchmark: {n} samples over {t[-1] - t[0]:.1f} s, window T = {WINDOW} s")
    for interpolation in interpolations:
        wall, crit = _timed(lambda i=interpolation: power_criteria(t, p, WINDOW, interpolation=i))
        wall_e, _ = _timed(lambda i=interpolation: energy_curve(t, p, interpolation=i))
        rss_gb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
        print(
            f"  {interpolation:6s} power_criteria {wall:7.3f} s  {n / wall:12.4g} samples/s | "
            f"energy_curve {wall_e:7.3f} s  {n / wall_e:12.4g} samples/s | "
            f"peak RSS so far {rss_gb:.2f} GB"
        )
        print(f"         {crit}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
