"""Orchestration overhead per FMU step: vib (Python and native engines) against plain C.

Two systems of cheap reference FMUs, N = 1, 3, 10, 30 instances:

* ``chain``: N ElectricLoads in a feed-forward chain (l1.P_demand <- profile,
  l(i+1).P_demand <- l(i).P_el); per point each instance gets one set and one get, then all
  step;
* ``loop``: one Generator and N-1 ElectricLoads on a bus (an algebraic loop on gen.I_load,
  solved by Newton at every point; the loads' demands follow the profile so that every point
  iterates).

For each, the time per FMU step (CPU time / (points x N)) of ``vib`` with
``engine="python"`` and ``engine="native"``, and of ``bench/c_driver.c``, a plain C driver
compiled here that dlopens the same FMU binaries and makes the same FMI calls in the same
order (for the loop: the same Newton rules) and does the rest of vib's work per point: it
evaluates the same profile functions at every point and records every point (time and every
value vib records) into a result buffer it allocates in its timed loop. ``C bare`` is the same
driver with the profile precomputed before its timed loop and nothing recorded (less work
than vib; shown for comparison with earlier figures). vib is timed as the difference of two run
lengths, so that loading, instantiation and initialisation cancel; the C driver times its
stepping loop. Times are CPU time of the stepping thread (``time.thread_time``,
``CLOCK_THREAD_CPUTIME_ID``): the machine is shared, and wall time would count whatever else
runs. All figures come from one process run; in every repeat the native run and the C runs
alternate (the load changes over minutes), and each figure is the minimum over the repeats
(``--stat median``: the median), of each run length for vib: interference only adds time.

Usage::

    python bench/overhead.py                 # N = 1 3 10 30, FMI 2, 5 repeats
    python bench/overhead.py --fmi 3 --n 3 10 --repeats 3
    python bench/overhead.py --smoke         # a few hundred points, for CI (no timing claims)
    python bench/overhead.py --profile native --n 10   # cProfile of one vib run
    python bench/overhead.py --split --n 1 3 10 --repeats 3  # vib-native: kernel, profile, rest
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import re
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vib.engine import Grid, simulate_wired
from vib.fmu_build import find_compiler, fmpy_headers, reference_fmu
from vib.graph import WiredSystem, wire
from vib.manifest import load_architecture
from vib.simulation import load_components
from vib.units import Unit, parse_unit

BENCH = Path(__file__).resolve().parent
Stat = Callable[[Sequence[float]], float]
STEP = 1e-3  # [s]


@dataclass
class Channel:
    """What wiring needs of a profile channel."""

    name: str
    si_unit: Unit
    continuity: int = 2
    treatment: str = "interpolate"
    unit: str = "W"


@dataclass
class AnalyticProfile:
    """Load demands as closed-form functions of time [W], evaluated vectorised per chunk."""

    funcs: dict[str, Callable[[np.ndarray], np.ndarray]]
    start: float = 0.0
    stop: float = 1e6
    path: Path = field(default_factory=lambda: Path("analytic"))

    @property
    def channels(self) -> dict[str, Channel]:
        return {n: Channel(n, parse_unit("W")) for n in self.funcs}

    def evaluate(self, channel: str, times: Any, derivative: int = 0) -> np.ndarray:
        del derivative
        return self.funcs[channel](np.asarray(times, dtype=np.float64))


def chain_manifest(n: int, fmi: int) -> tuple[str, AnalyticProfile]:
    """N ElectricLoads in a feed-forward chain; the profile drives the first demand."""
    lines = ["name: chain", f"grid: {{start: 0, stop: 1, step: {STEP}}}", "components:"]
    lines += [f"  l{i}: {{fmu: ElectricLoad, fmi_version: {fmi}, unconnected: [V_bus]}}" for i in range(1, n + 1)]
    if n > 1:
        lines.append("connections:")
        lines += [f"  - l{i}.P_el -> l{i + 1}.P_demand" for i in range(1, n)]
    lines += ["inputs:", "  - {channel: p, to: l1.P_demand}"]
    profile = AnalyticProfile({"p": lambda t: 20e3 + 5e3 * np.sin(3.0 * t)})
    return "\n".join(lines) + "\n", profile


def loop_manifest(n: int, fmi: int) -> tuple[str, AnalyticProfile]:
    """A Generator and N-1 ElectricLoads on one bus: an algebraic loop on gen.I_load."""
    loads = [f"l{i}" for i in range(1, n)]
    lines = [
        "name: loop", f"grid: {{start: 0, stop: 1, step: {STEP}}}", "components:",
        f"  gen: {{fmu: Generator, fmi_version: {fmi}, unconnected: [omega]}}",
    ]
    lines += [f"  {ld}: {{fmu: ElectricLoad, fmi_version: {fmi}}}" for ld in loads]
    lines += ["nodes:", f"  bus: {{domain: electric, inputs: [{', '.join(f'{ld}.I_bus' for ld in loads)}]}}"]
    lines += ["connections:", "  - bus -> gen.I_load"] + [f"  - gen.V_bus -> {ld}.V_bus" for ld in loads]
    lines += ["inputs:"] + [f"  - {{channel: p{i}, to: {ld}.P_demand}}" for i, ld in enumerate(loads)]
    m = len(loads)  # 60 kW in total, each load varying by 2 kW / m

    def demand(i: int) -> Callable[[np.ndarray], np.ndarray]:
        return lambda t: (60e3 + 2e3 * np.sin(3.0 * t + i)) / m

    funcs = {f"p{i}": demand(i) for i in range(m)}
    return "\n".join(lines) + "\n", AnalyticProfile(funcs)


MANIFESTS = {"chain": chain_manifest, "loop": loop_manifest}


def wired_system(kind: str, n: int, fmi: int, folder: Path) -> tuple[WiredSystem, AnalyticProfile]:
    text, profile = MANIFESTS[kind](n, fmi)
    path = folder / f"{kind}{n}_fmi{fmi}.yaml"
    path.write_text(text)
    arch = load_architecture(path)
    return wire(arch, load_components(arch), profile), profile


def grid_of(n_steps: int) -> Grid:
    return Grid(0.0, n_steps * STEP, STEP, n_steps)


def vib_sample(wired: WiredSystem, profile: AnalyticProfile, engine: str, n_long: int
               ) -> tuple[float, float, float]:
    """CPU time of one run of n_long // 5 points and of one of n_long points [s], and the
    checksum of the long run."""
    n_short = max(n_long // 5, 1)
    t0 = time.thread_time()
    simulate_wired(wired, profile, grid_of(n_short), engine=engine)  # type: ignore[arg-type]
    t1 = time.thread_time()
    result = simulate_wired(wired, profile, grid_of(n_long), engine=engine)  # type: ignore[arg-type]
    t2 = time.thread_time()
    return t1 - t0, t2 - t1, float(np.sum(result.values[:, result.columns.index(_checked(wired))]))


def vib_ns(samples: Sequence[tuple[float, float, float]], n_long: int, n_fmus: int, stat: Stat) -> float:
    """ns per FMU step from vib samples: the difference of the two run lengths (setup cancels),
    each length's CPU time taken as ``stat`` (min or median) over the repeats."""
    n_short = max(n_long // 5, 1)
    short = stat([a for a, _b, _c in samples])
    long = stat([b for _a, b, _c in samples])
    return (long - short) / ((n_long - n_short) * n_fmus) * 1e9


def _checked(wired: WiredSystem) -> str:
    names = wired.slot_names
    return "gen.P_el" if "gen.P_el" in names else max((s for s in names if s.endswith(".P_el")),
                                                       key=lambda s: int(s[1:].split(".")[0]))


# ---------------------------------------------------------------------------------------
# the plain C driver


def build_driver(folder: Path) -> Path:
    """Compile bench/c_driver.c with the machine's compiler and fmpy's FMI headers."""
    exe = folder / "c_driver"
    cmd = [*find_compiler("c_driver"), "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror",
           f"-I{fmpy_headers()}", str(BENCH / "c_driver.c"), "-o", str(exe), "-ldl", "-lm"]
    subprocess.run(cmd, check=True)
    return exe


def extracted(fmu: Path, folder: Path, copy: int) -> str:
    """One extracted copy of an FMU (vib also loads one copy per instance): 'so|uri|token'."""
    from vib.fmu import read_model_info

    info = read_model_info(fmu)
    target = folder / f"{fmu.stem}_{info.major}_{copy}"
    if not target.exists():
        with zipfile.ZipFile(fmu) as z:
            z.extractall(target)
    so = next((target / "binaries").glob(f"*/{info.model_identifier}.so"))
    return f"{so}|{(target / 'resources').as_uri()}|{info.token}"


def c_args(kind: str, n: int, fmi: int, folder: Path, shared: bool = False, bare: bool = False) -> list[str]:
    """The C driver's instance arguments; ``shared``: one loaded library for all instances;
    ``bare``: the profile precomputed before the timed loop and nothing recorded."""
    load = reference_fmu("ElectricLoad", fmi)
    if kind == "chain":
        args = [extracted(load, folder, 0 if shared else i) for i in range(n)]
    else:
        args = [extracted(load, folder, 0 if shared else i) for i in range(n - 1)]
        args += ["--gen", extracted(reference_fmu("Generator", fmi), folder, 0)]
    if bare:
        args.append("--bare")
    return args


def c_sample(driver: Path, kind: str, fmi: int, n_steps: int, args: Sequence[str]) -> tuple[float, float, float]:
    """One C driver run: ns per FMU step of its timed loop, mean Newton iterations, checksum."""
    out = subprocess.run([str(driver), kind, str(fmi), str(n_steps), repr(STEP), *args],
                         check=True, capture_output=True, text=True).stdout
    fields = dict(re.findall(r"(\w+)=(\S+)", out))
    return float(fields["ns_per_fmu_step"]), float(fields["mean_iterations"]), float(fields["checksum"])


# ---------------------------------------------------------------------------------------


@dataclass
class Row:
    kind: str
    n: int
    python: float
    native: float
    c: float
    c_shared: float
    c_bare: float
    iterations_vib: float
    iterations_c: float
    checksum_rel: float


def measure(kind: str, n: int, fmi: int, repeats: int, budget: float, folder: Path, driver: Path,
            stat: Stat) -> Row:
    """One row. The native and C runs alternate within every repeat (the machine's load
    changes over minutes: each repeat sees the same conditions for both); then the Python
    engine's repeats."""
    wired, profile = wired_system(kind, n, fmi, folder)
    n_native = max(int(budget / n), 200)
    n_python = max(int(budget / 15 / n), 200)
    variants = {"c": c_args(kind, n, fmi, folder), "c_shared": c_args(kind, n, fmi, folder, shared=True),
                "c_bare": c_args(kind, n, fmi, folder, shared=True, bare=True)}
    for engine in ("native", "python"):  # warm-up: the kernel's first load, first calls
        simulate_wired(wired, profile, grid_of(200), engine=engine)
    native: list[tuple[float, float, float]] = []
    c: dict[str, list[tuple[float, float, float]]] = {k: [] for k in variants}
    for _ in range(repeats):
        native.append(vib_sample(wired, profile, "native", n_native))
        for key, args in variants.items():
            c[key].append(c_sample(driver, kind, fmi, n_native, args))
    python = [vib_sample(wired, profile, "python", n_python) for _ in range(repeats)]
    res = simulate_wired(wired, profile, grid_of(n_native), engine="native")
    its_vib = float(res.loop_iterations.mean()) if res.loop_iterations.size else 0.0
    check_native, check_c = native[-1][2], c["c"][-1][2]
    c_ns = {key: stat([x for x, _i, _s in samples]) for key, samples in c.items()}
    return Row(kind, n, vib_ns(python, n_python, n, stat), vib_ns(native, n_native, n, stat),
               c_ns["c"], c_ns["c_shared"], c_ns["c_bare"], its_vib, c["c"][-1][1],
               abs(check_native - check_c) / abs(check_c))


def split(kind: str, n: int, fmi: int, repeats: int, budget: float, folder: Path) -> str:
    """Where vib-native's time goes: the kernel's ``vk_run`` calls, the profile's evaluation
    (``vib.stepping.profile_inputs`` as the native engine calls it) and the rest of
    ``simulate_wired``, each as the difference of two run lengths (minimum of the repeats),
    with every point recorded and with only the last one."""
    import dataclasses

    import vib.kernel as vk

    spent = {"run": 0.0, "profile": 0.0}
    kernel = vk.load_kernel()

    def timed(key: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def call(*a: Any, **kw: Any) -> Any:
            t0 = time.thread_time()
            try:
                return fn(*a, **kw)
            finally:
                spent[key] += time.thread_time() - t0
        return call

    wired, profile = wired_system(kind, n, fmi, folder)
    n_long = max(int(budget / n), 200)
    n_short = max(n_long // 5, 1)
    simulate_wired(wired, profile, grid_of(200), engine="native")  # warm-up: first load, first calls
    names = vars(vk)  # the module's globals, which _run looks the two functions up in
    saved = names["load_kernel"], names["profile_inputs"]
    patched = dataclasses.replace(kernel, run=timed("run", kernel.run))
    names["load_kernel"] = lambda out_dir=None: patched
    names["profile_inputs"] = timed("profile", saved[1])
    parts = []
    try:
        for decimation in (None, n_long):
            rows: dict[int, list[tuple[float, float, float]]] = {n_short: [], n_long: []}
            for _ in range(repeats):
                for points in (n_short, n_long):
                    spent.update(run=0.0, profile=0.0)
                    t0 = time.thread_time()
                    simulate_wired(wired, profile, grid_of(points), engine="native", decimation=decimation)
                    rows[points].append((time.thread_time() - t0, spent["run"], spent["profile"]))
            per = (n_long - n_short) * n / 1e9
            total, run, prof = (
                (min(r[i] for r in rows[n_long]) - min(r[i] for r in rows[n_short])) / per for i in range(3))
            what = "every point recorded" if decimation is None else "the last point recorded"
            parts.append(f"{what}: total {total:.1f}, vk_run {run:.1f}, profile {prof:.1f}, "
                         f"rest {total - run - prof:.1f}")
    finally:
        names["load_kernel"], names["profile_inputs"] = saved
    return f"{kind} N={n} (ns per FMU step) " + "; ".join(parts)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print a table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[1, 3, 10, 30], help="instances per system")
    ap.add_argument("--fmi", type=int, choices=(2, 3), default=2)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--stat", choices=("min", "median"), default="min",
                    help="of each run length's CPU time over the repeats (min: the least disturbed)")
    ap.add_argument("--budget", type=float, default=2e6, help="FMU steps per native/C run (Python: 1/15)")
    ap.add_argument("--kinds", nargs="+", choices=tuple(MANIFESTS), default=list(MANIFESTS))
    ap.add_argument("--smoke", action="store_true", help="tiny sizes, one repeat (CI)")
    ap.add_argument("--profile", choices=("python", "native"), help="cProfile one vib run instead")
    ap.add_argument("--split", action="store_true",
                    help="split vib-native's time (kernel, profile, rest) instead of the table")
    args = ap.parse_args(argv)
    if args.smoke:
        args.n, args.repeats, args.budget = [1, 3], 1, 3000.0
    with tempfile.TemporaryDirectory(prefix="vib-bench-") as tmp:
        folder = Path(tmp)
        if args.profile:
            for kind in args.kinds:
                wired, profile = wired_system(kind, args.n[0], args.fmi, folder)
                grid = grid_of(max(int(args.budget / args.n[0] / (15 if args.profile == "python" else 1)), 200))
                prof = cProfile.Profile()
                prof.runcall(simulate_wired, wired, profile, grid, engine=args.profile)
                print(f"--- cProfile: {kind} N={args.n[0]} engine={args.profile}, {grid.n_steps} points")
                pstats.Stats(prof).sort_stats("tottime").print_stats(12)
            return 0
        if args.split:
            for kind in args.kinds:
                for n in args.n:
                    if kind == "loop" and n < 2:
                        continue
                    print(split(kind, n, args.fmi, args.repeats, args.budget, folder), flush=True)
            return 0
        driver = build_driver(folder)
        stat: Stat = min if args.stat == "min" else statistics.median
        print(f"orchestration overhead, FMI {args.fmi}, step {STEP} s, {args.stat} of {args.repeats}; "
              "ns of CPU per FMU step (thread CPU time / (points x instances))")
        print("plain C: one loaded copy of the FMU library per instance; C 1-lib: all instances from "
              "one copy (as vib loads them); both evaluate the profile at every point and record every "
              "point, as vib does; ratios against the faster of the two. C bare: 1-lib, the profile "
              "precomputed before the timed loop, nothing recorded (less work than vib)")
        print(f"{'system':8s} {'N':>3s} {'vib-python':>11s} {'vib-native':>11s} {'plain C':>9s} {'C 1-lib':>8s} "
              f"{'native/C':>9s} {'python/C':>9s} {'C bare':>7s} {'nat/bare':>8s} {'iter vib':>9s} "
              f"{'iter C':>7s} {'|Δsum|':>8s}")
        for kind in args.kinds:
            for n in args.n:
                if kind == "loop" and n < 2:
                    continue
                r = measure(kind, n, args.fmi, args.repeats, args.budget, folder, driver, stat)
                best = min(r.c, r.c_shared)
                print(f"{r.kind:8s} {r.n:3d} {r.python:11.1f} {r.native:11.1f} {r.c:9.1f} {r.c_shared:8.1f} "
                      f"{r.native / best:9.2f} {r.python / best:9.1f} {r.c_bare:7.1f} "
                      f"{r.native / r.c_bare:8.2f} {r.iterations_vib:9.3f} "
                      f"{r.iterations_c:7.3f} {r.checksum_rel:8.1e}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
