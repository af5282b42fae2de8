"""Start-up and study planning: what a user waits for around the stepping, as ratios.

Each figure is the wall time of a fresh process (the machine is shared: ratios measured in
one run, each the median of the repeats, interleaved so that load changes hit all alike):

* ``python -c pass`` and ``vib --help`` / ``vib <cmd> --help`` for every command
  (target: <= 5x ``python -c pass``);
* the imports baselines ``python -c "import numpy, fmpy"`` and
  ``python -c "import numpy, scipy, pandas, fmpy, pydantic"``;
* ``vib run`` of the VanDerPol -> Feedthrough -> Feedthrough chain (``bench/fmus``, FMI 2,
  h = 1 ms, 10^5 steps, every point recorded as ``vib run`` does) against its stepping
  time (``simulate_wired`` of the same system in this process, warm, FMU instantiation
  included) plus the numpy + fmpy imports (target: <= 2x);
* ``vib compare --space architectures/space.yaml --dry-run`` (39 runs planned) against the
  five-package imports (target: <= 3x), with the plan cache (the profile known by its bytes,
  as in every plan after the first) and without it (``VIB_PLAN_CACHE=off``: the profile
  loaded and its splines fitted, as in a first plan);
* a finished two-run study started again (every run skipped; target: < 3 s).

``vib`` is run as the console script does (``from vib.cli import console``) with this
interpreter and this checkout first on ``PYTHONPATH``; byte-code caching is on
(``PYTHONDONTWRITEBYTECODE`` is removed), as in an installed vib.

Usage::

    python bench/startup.py             # 7 repeats (~5 min on a loaded 2-core machine)
    python bench/startup.py --repeats 3
    python bench/startup.py --smoke     # 1 repeat, a 10^3-step chain, the chain as the study (CI)
    python bench/startup.py --run-only  # only python -c pass, the numpy + fmpy imports and vib run
    python bench/startup.py --run-only --before ../main   # and vib run of another checkout, interleaved

``--before DIR`` adds ``vib run`` of the checkout ``DIR`` (its ``vib`` first on ``PYTHONPATH``;
the same interpreter, the same chain manifest and FMUs) to the cases, so that a change is
measured against what it replaces in one interleaved run on a shared machine.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(BENCH))

#: ``-P``: the working directory is not put first on ``sys.path`` (``python -c`` would put it
#: there), so that ``PYTHONPATH`` alone says which checkout's vib runs: ``--before DIR``
#: measured this checkout twice without it (the runs start in this checkout's folder).
VIB = [sys.executable, "-P", "-c", "import sys\nfrom vib.cli import console\nsys.exit(console())"]
PY = sys.executable
STEP = 1e-3


def _env(root: Path = ROOT) -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPATH"] = os.pathsep.join([str(root), *filter(None, [env.get("PYTHONPATH")])])
    return env


#: CPU time [s] (user + system) of each measured process tree, by its argv, in call order
CPU: dict[tuple[str, ...], list[float]] = {}


def _wall(argv: Sequence[str], env: dict[str, str], ok: Sequence[int] = (0,)) -> float:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(list(argv), capture_output=True, text=True, env=env, cwd=ROOT, check=False)
    seconds = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)  # the process and its children, reaped
    CPU.setdefault(tuple(argv) + (env.get("PYTHONPATH", ""),), []).append(
        after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    if done.returncode not in ok:
        msg = f"{' '.join(map(str, argv[len(VIB):] if argv[: len(VIB)] == VIB else argv))}: exit {done.returncode}\n{done.stderr[-2000:]}"
        raise RuntimeError(msg)
    return seconds


def commands() -> list[str]:
    from vib import cli

    sub = next(a for a in cli._parser()._actions if isinstance(a, argparse._SubParsersAction))
    return list(sub.choices)


def chain(folder: Path, steps: int) -> tuple[Path, float]:
    """The chain's manifest (``steps`` points of 1 ms) and its stepping time in this process [s]."""
    from peers import bench_fmu, manifest

    from vib.engine import Grid, simulate_wired
    from vib.graph import wire
    from vib.manifest import load_architecture
    from vib.simulation import load_components

    fmus = {n: bench_fmu(n, 2) for n in ("VanDerPol", "Feedthrough")}
    path = folder / "chain.yaml"
    path.write_text(manifest(3, 2, fmus).replace("stop: 1,", f"stop: {steps * STEP:g},"))
    arch = load_architecture(path)
    wired = wire(arch, load_components(arch), None)
    times = []
    for _ in range(3):  # warm: the first call loads the kernel
        t0 = time.perf_counter()
        simulate_wired(wired, None, Grid(0.0, steps * STEP, STEP, steps), engine="auto")
        times.append(time.perf_counter() - t0)
    return path, min(times[1:])


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--smoke", action="store_true", help="1 repeat, tiny sizes (CI)")
    parser.add_argument("--run-only", action="store_true",
                        help="only python -c pass, import numpy, fmpy and vib run of the chain")
    parser.add_argument("--before", type=Path, default=None, metavar="DIR",
                        help="also vib run of the checkout DIR (e.g. the main branch), interleaved")
    args = parser.parse_args(argv)
    repeats = 1 if args.smoke else args.repeats
    steps = 1000 if args.smoke else 100_000
    env = _env()
    with tempfile.TemporaryDirectory(prefix="vib-startup-") as tmp:
        folder = Path(tmp)
        manifest, stepping = chain(folder, steps)
        if args.smoke:  # the chain stands in for the design space and the seed study
            plan = [*VIB, "compare", str(manifest), "--set", "vdp.mu=1,2", "--dry-run", "--out", str(folder / "dry")]
            study = [*VIB, "compare", str(manifest), "--set", "vdp.mu=1,2", "--out", str(folder / "study"), "--quiet"]
        else:
            plan = [*VIB, "compare", "--space", "architectures/space.yaml", "--dry-run", "--out", str(folder / "dry")]
            study = [*VIB, "compare", "architectures/seed_example.yaml", "--set", "generator.R_source=0.4,0.5",
                     "--out", str(folder / "study"), "--quiet"]  # fmt: skip
        if not args.run_only:
            _wall(study, env)  # the study's runs, once: its reruns skip them all
        no_cache = {**env, "VIB_PLAN_CACHE": "off"}
        envs = {"plan, no plan cache": no_cache}
        cases: dict[str, list[str]] = {
            "python -c pass": [PY, "-c", "pass"],
            "import numpy, fmpy": [PY, "-c", "import numpy, fmpy"],
            "import numpy, scipy, pandas, fmpy, pydantic": [PY, "-c", "import numpy, scipy, pandas, fmpy, pydantic"],
            "vib --help": [*VIB, "--help"],
            **{f"vib {c} --help": [*VIB, c, "--help"] for c in commands()},
            "vib run (chain)": [*VIB, "run", str(manifest), "--out", str(folder / "run"), "--force"],
            "plan (--dry-run)": plan,
            "plan, no plan cache": plan,
            "rerun, all skipped": study,
        }
        if args.run_only:
            cases = {k: v for k, v in cases.items() if k in ("python -c pass", "import numpy, fmpy", "vib run (chain)")}
        if args.before is not None:
            cases["vib run (chain), --before"] = [*VIB, "run", str(manifest), "--out", str(folder / "run-before"),
                                                  "--force"]  # fmt: skip
            envs["vib run (chain), --before"] = _env(args.before.resolve())
        for name, argv_ in cases.items():  # warm the byte-code and page caches
            _wall(argv_, envs.get(name, env))
        times: dict[str, list[float]] = {k: [] for k in cases}
        for _ in range(repeats):
            for name, argv_ in cases.items():
                times[name].append(_wall(argv_, envs.get(name, env)))
    t = {k: statistics.median(v) for k, v in times.items()}
    bare = t["python -c pass"]
    print(f"start-up and planning, median of {repeats} (wall time of a fresh process):")
    print(f"  python -c pass: {bare * 1e3:.0f} ms")
    width = max(len("stepping of the chain"), *(len(k) for k in t))
    for name in [k for k in t if k.startswith("vib ") and k.endswith("--help")]:
        print(f"  {name:<{width}}  {t[name] * 1e3:7.0f} ms  {t[name] / bare:5.2f}x python -c pass   (target <= 5)")
    base_run = t["import numpy, fmpy"]
    print(f"  {'import numpy, fmpy':<{width}}  {base_run * 1e3:7.0f} ms")
    print(f"  {'stepping of the chain':<{width}}  {stepping * 1e3:7.0f} ms  ({steps} steps, in this process)")
    run = t["vib run (chain)"]
    print(f"  {'vib run (chain)':<{width}}  {run * 1e3:7.0f} ms  {run / (stepping + base_run):5.2f}x (stepping + import numpy, fmpy)"
          "   (target <= 2)")  # fmt: skip
    if args.before is not None:
        before = t["vib run (chain), --before"]
        print(f"  {'vib run (chain), --before':<{width}}  {before * 1e3:7.0f} ms  "
              f"{before / (stepping + base_run):5.2f}x (stepping + import numpy, fmpy); this checkout takes "
              f"{run / before:.3f} of its time ({args.before})")  # fmt: skip
    # CPU time of the process trees (user + system, median of the repeats): what a run costs
    # a loaded machine, where a second core is not free (vib run's parent and child overlap)
    cpu = {name: statistics.median(CPU[tuple(cases[name]) + (envs.get(name, env).get("PYTHONPATH", ""),)][1:])
           for name in ("import numpy, fmpy", "vib run (chain)", "vib run (chain), --before") if name in cases}  # fmt: skip
    print("  CPU time of the process tree: " + ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in cpu.items()))
    if args.run_only:
        return 0
    base_plan = t["import numpy, scipy, pandas, fmpy, pydantic"]
    print(f"  {'import numpy, scipy, pandas, fmpy, pydantic':<{width}}  {base_plan * 1e3:7.0f} ms")
    what = "chain x 2 sets" if args.smoke else "space.yaml, 39 runs"
    print(f"  {'plan (--dry-run)':<{width}}  {t['plan (--dry-run)'] * 1e3:7.0f} ms  "
          f"{t['plan (--dry-run)'] / base_plan:5.2f}x the five imports   (target <= 3; {what})")  # fmt: skip
    print(f"  {'plan, no plan cache':<{width}}  {t['plan, no plan cache'] * 1e3:7.0f} ms  "
          f"{t['plan, no plan cache'] / base_plan:5.2f}x the five imports   (the profile loaded)")  # fmt: skip
    print(f"  {'rerun, all skipped':<{width}}  {t['rerun, all skipped']:7.2f} s    (target < 3 s; 2 runs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
