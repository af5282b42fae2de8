"""Whole missions: the conventional and more-electric architectures over a flight profile.

For each manifest (default ``architectures/conventional.yaml`` and
``architectures/more_electric.yaml``; a missing one is skipped with a message) the script
runs its profile (the manifest's, ``short_haul``) at a 10 ms step and reports the wall time
(and the CPU time of the simulating thread: the machine may be shared; split into user and
system time, the latter mostly the OS zeroing the record's fresh pages, which varies from run to
run in a VM) of the simulation (:func:`vib.engine.simulate_wired`, FMU loading included, wiring not),
communication points per second, the Newton iterations, and the peak resident memory of the
process. With ``--long-haul`` it also generates the 8 h ``long_haul`` profile
(``profiles/make_profiles.py long_haul`` into a temporary folder) and runs the first
manifest over it at 1 ms with recording decimated (``--long-decimation``, default every
1000th point = 1 s), to show that memory stays bounded: the master evaluates the profile in
chunks of ``vib.stepping.CHUNK`` points and preallocates only the decimated record.

Every case runs in its own child process pinned to one core (``sched_setaffinity``,
``OPENBLAS_NUM_THREADS=1``), so that the peak memory is the case's own and the time is
single-core time.

Usage::

    python bench/mission.py                              # both architectures, native engine
    python bench/mission.py --engine python native       # both engines side by side
    python bench/mission.py --manifest architectures/conventional.yaml --long-haul
    python bench/mission.py --smoke                      # the first 60 s only, and --memory at 36 s (CI)
    python bench/mission.py --manifest architectures/conventional.yaml --repeat 3 --save-record new.npz
    python bench/mission.py --compare-records old.npz new.npz   # bit-identical? max abs diff
    python bench/mission.py --manifest architectures/conventional.yaml --fmi 3  # FMI 3 FMUs
    python bench/mission.py --csv-hours 1                # load a 1 h, 1 ms CSV profile: peak RSS
    python bench/mission.py --memory --hours 10 --dt 1e-3  # a 10 h, 1 ms mission: peak RSS
    python bench/mission.py --memory --smoke             # the same for 36 s (CI)

``--memory`` generates a profile of ``--hours`` at ``--dt`` (Parquet, or CSV with
``--format csv``) with the channels of ``architectures/seed_example.yaml`` (time, aileron
angle and hinge moment, spool speed, base fuel flow: 5 float64 columns), once with the three
continuous channels ``interpolate`` (noise-free) and once with angle and moment ``smooth``
(GCV, sensor noise) and the spool speed ``interpolate``; each case loads the profile and runs
the seed example over it at ``--dt`` (native engine, every 1000th point recorded) in a child
process. Reported: the raw size (rows x 5 x 8 bytes), the child's peak RSS
(``resource.getrusage(RUSAGE_SELF).ru_maxrss``, or ``VmHWM``, which unlike ``ru_maxrss``
does not start from the parent's peak after ``exec``), their ratio, and the RSS before loading.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DEFAULT_MANIFESTS = (REPO / "architectures" / "conventional.yaml", REPO / "architectures" / "more_electric.yaml")


def one_case(manifest: str, profile: str | None, step: float, engine: str, decimation: int | None,
             stop: float | None, save: str | None = None, fmi: int | None = None) -> dict[str, object]:
    """Run one case in this process (the child) and return its figures; ``save``: write the
    recorded arrays there (``.npz``, for :func:`compare_records`); ``fmi``: run every
    reference FMU of the manifest in this FMI version (``Architecture.with_fmi_version``)."""
    from vib.graph import wire
    from vib.manifest import load_architecture
    from vib.engine import make_grid, simulate_wired
    from vib.profile import load_profile
    from vib.simulation import load_components

    arch = load_architecture(manifest)
    if fmi is not None:
        arch = arch.with_fmi_version(fmi)
    prof = load_profile(profile if profile is not None else arch.profile)  # type: ignore[arg-type]
    wired = wire(arch, load_components(arch), prof)
    grid = make_grid(wired, prof, step=step, stop=None if stop is None else prof.start + stop)
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0, c0, u0 = time.perf_counter(), time.thread_time(), _thread_times()
    result = simulate_wired(wired, prof, grid, engine=engine, decimation=decimation)  # type: ignore[arg-type]
    wall, cpu, u1 = time.perf_counter() - t0, time.thread_time() - c0, _thread_times()
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    its = result.loop_iterations
    if save is not None:
        import numpy as np

        np.savez(save, time=result.time, values=result.values, loop_iterations=its,
                 loop_residuals=result.loop_residuals, node_residuals=result.node_residuals)
    return {
        "manifest": Path(manifest).name + ("" if fmi is None else f" (FMI {fmi})"),
        "profile": Path(str(prof.path)).name,
        "engine": engine,
        "components": len(wired.components),
        "slots": len(wired.slot_names),
        "loops": len(wired.loops),
        "points": grid.n_steps + 1,
        "step_s": grid.step,
        "span_s": grid.stop - grid.start,
        "wall_s": wall,
        "cpu_s": cpu,
        # the thread's CPU in user and kernel mode: the kernel's share is mostly the OS
        # providing the record's fresh pages (zeroing them), which varies from run to run in
        # a VM; the user share is the simulation's own work
        "user_s": u1[0] - u0[0],
        "system_s": u1[1] - u0[1],
        "points_per_s": (grid.n_steps + 1) / wall,
        "ns_per_fmu_step": wall / ((grid.n_steps + 1) * len(wired.components)) * 1e9,
        "mean_iterations": float(its.mean()) if its.size else 0.0,
        "recorded_points": len(result.time),
        "record_mb": result.values.nbytes / 1e6,
        "peak_rss_mb": rss1 / 1e3,
        "rss_before_run_mb": rss0 / 1e3,
    }


def _thread_times() -> tuple[float, float]:
    """User and system CPU time of the calling thread (Linux; else the process's)."""
    who = getattr(resource, "RUSAGE_THREAD", resource.RUSAGE_SELF)
    usage = resource.getrusage(who)
    return usage.ru_utime, usage.ru_stime


def compare_records(a: Path, b: Path) -> bool:
    """Print, per recorded array of two saved runs, whether they are bit-identical and their
    largest absolute difference; True when all are bit-identical."""
    import numpy as np

    same = True
    with np.load(a) as x, np.load(b) as y:
        for name in x.files:
            u, v = x[name], y[name] if name in y.files else None
            if v is None or u.shape != v.shape:
                print(f"  {name}: shape {u.shape} against {None if v is None else v.shape}")
                same = False
                continue
            identical = u.tobytes() == v.tobytes()
            diff = float(np.max(np.abs(u.astype(np.float64) - v.astype(np.float64)))) if u.size else 0.0
            print(f"  {name}: shape {u.shape}, bit-identical {identical}, max abs diff {diff:.3g}")
            same = same and identical
    return same


def run_child(args: list[str]) -> dict[str, object]:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    out = subprocess.run([sys.executable, __file__, "--child", *args], check=False, capture_output=True,
                         text=True, env=env)
    if out.returncode != 0:
        tail = (out.stderr or out.stdout).strip().splitlines()[-3:]
        return {"error": " | ".join(tail)}
    return json.loads(out.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def run_csv_child(path: Path) -> dict[str, object]:
    proc = subprocess.run([sys.executable, __file__, "--csv-child", str(path)], capture_output=True, text=True,
                          check=False)
    if proc.returncode != 0:
        return {"error": (proc.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(proc.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def long_haul_profile(folder: Path) -> Path:
    """Generate profiles/long_haul into folder (it is not committed)."""
    subprocess.run([sys.executable, str(REPO / "profiles" / "make_profiles.py"), "--out", str(folder),
                    "--no-plots", "long_haul"], check=True, capture_output=True)
    return folder / "long_haul"


def csv_load_case(path: str) -> dict[str, object]:
    """Load one CSV profile in this process (the child): time and peak RSS against its size."""
    from vib.profile import load_profile

    # VmHWM (peak RSS of this address space) starts afresh at exec; ru_maxrss may carry the
    # parent's peak across fork + exec
    rss0 = _vm_hwm_kb()
    t0 = time.perf_counter()
    prof = load_profile(path)
    wall = time.perf_counter() - t0
    rss1 = _vm_hwm_kb()
    n = prof.sample_times.size
    raw = n * (1 + len(prof.channels)) * 8
    return {"rows": n, "channels": len(prof.channels), "file_mb": Path(path).stat().st_size / 1e6,
            "raw_mb": raw / 1e6, "wall_s": wall, "peak_rss_mb": rss1 / 1e3, "rss_before_mb": rss0 / 1e3}


def _vm_hwm_kb() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def write_csv_profile(folder: Path, hours: float, step: float) -> Path:
    """A CSV profile of ``hours`` at ``step`` [s]: linear load and hold states (no spline)."""
    import numpy as np
    import pandas as pd

    n = round(hours * 3600 / step) + 1
    t = np.arange(n) * step
    frame = pd.DataFrame({"time": t, "load": 20.0 + 10.0 * np.sin(t / 60.0),
                          "N2": np.where(t < 600, 12000.0, 14460.0), "fuel": 0.3425})
    path = folder / "mission.csv"
    frame.to_csv(path, index=False, chunksize=1 << 20)
    (folder / "mission.yaml").write_text(
        "channels:\n  load: {unit: kW, treatment: linear}\n  N2: {unit: rpm, treatment: hold}\n"
        "  fuel: {unit: kg/s, treatment: hold}\n"
    )
    return path


def show_csv(r: dict[str, object]) -> None:
    if "error" in r:
        print(f"  failed: {r['error']}")
        return
    print(f"  CSV profile {r['rows']} rows x {r['channels']} channels: file {r['file_mb']:.0f} MB, "
          f"raw float64 {r['raw_mb']:.0f} MB  load {r['wall_s']:.1f} s  peak RSS {r['peak_rss_mb']:.0f} MB "
          f"(before loading {r['rss_before_mb']:.0f} MB)", flush=True)


SEED_MANIFEST = REPO / "architectures" / "seed_example.yaml"
MEMORY_TREATMENTS = {
    "interpolate": {"aileron_angle": "interpolate", "aileron_moment": "interpolate"},
    "smooth": {"aileron_angle": "smooth", "aileron_moment": "smooth"},
}


def write_mission_profile(folder: Path, hours: float, dt: float, treatment: str, fmt: str) -> Path:
    """The seed example's four channels over ``hours`` at ``dt``, written chunk by chunk.

    Angle [deg]: 3 sin(2 pi 0.2 t) + 1.5 sin(2 pi 0.05 t + 1); hinge moment [N.m]: -108.1 N.m
    per degree (docs/data.md §1.1); spool speed [rpm]: 93 % of 14460 +- 200; base fuel flow
    0.3425 kg/s. For ``smooth`` the angle and moment carry sensor noise (sigma 0.05 deg, 5 N.m).
    """
    import numpy as np

    n = round(hours * 3600 / dt) + 1
    noisy = treatment == "smooth"
    chunk = 1 << 20
    names = ["time", "aileron_angle", "aileron_moment", "spool_speed", "fuel_flow_base"]

    def block(k0: int) -> dict[str, object]:
        t = np.arange(k0, min(n, k0 + chunk), dtype=np.float64) * dt
        angle = 3.0 * np.sin(2 * np.pi * 0.2 * t) + 1.5 * np.sin(2 * np.pi * 0.05 * t + 1.0)
        moment = -108.1 * angle
        if noisy:
            rng = np.random.default_rng(20020603 + k0)
            angle = angle + 0.05 * rng.standard_normal(t.size)
            moment = moment + 5.0 * rng.standard_normal(t.size)
        spool = 0.93 * 14460.0 + 200.0 * np.sin(2 * np.pi * t / 600.0)
        return dict(zip(names, [t, angle, moment, spool, np.full(t.size, 0.3425)], strict=True))

    if fmt == "parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        path = folder / "mission.parquet"
        schema = pa.schema([(name, pa.float64()) for name in names])
        with pq.ParquetWriter(path, schema) as writer:
            for k0 in range(0, n, chunk):
                writer.write_table(pa.table(block(k0), schema=schema))
    else:
        path = folder / "mission.csv"
        with path.open("w") as f:
            f.write(",".join(names) + "\n")
            for k0 in range(0, n, chunk):
                np.savetxt(f, np.column_stack(list(block(k0).values())), fmt="%.17g", delimiter=",")
    chans = MEMORY_TREATMENTS[treatment]
    (folder / "mission.yaml").write_text(
        f"data: {path.name}\nchannels:\n"
        f"  aileron_angle: {{unit: deg, treatment: {chans['aileron_angle']}}}\n"
        f"  aileron_moment: {{unit: N.m, treatment: {chans['aileron_moment']}}}\n"
        "  spool_speed: {unit: rpm, treatment: interpolate}\n"
        "  fuel_flow_base: {unit: kg/s, treatment: hold}\n"
    )
    return folder / "mission.yaml"


def memory_case(sidecar: str, dt: float, decimation: int) -> dict[str, object]:
    """Load the profile and run the seed example over it (the child); peak RSS by getrusage."""
    from vib.engine import make_grid, simulate_wired
    from vib.graph import wire
    from vib.manifest import load_architecture
    from vib.profile import load_profile
    from vib.simulation import load_components

    def rss_mb() -> float:
        # the peak RSS of this process, in kB on Linux; after fork + exec ru_maxrss starts from
        # the parent's peak (the generator of the profile), VmHWM afresh: take VmHWM if
        # /proc has it
        return min(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, _vm_hwm_kb()) / 1e3

    rss_start = rss_mb()
    t0 = time.perf_counter()
    prof = load_profile(sidecar)
    load_s = time.perf_counter() - t0
    rss_load = rss_mb()
    arch = load_architecture(SEED_MANIFEST)
    wired = wire(arch, load_components(arch), prof)
    grid = make_grid(wired, prof, step=dt, start=prof.start, stop=prof.stop)
    t0 = time.perf_counter()
    result = simulate_wired(wired, prof, grid, engine="native", decimation=decimation)
    run_s = time.perf_counter() - t0
    rows = prof.sample_times.size
    raw = rows * (1 + len(prof.channels)) * 8
    return {"rows": rows, "raw_mb": raw / 1e6, "file_mb": Path(str(prof.path)).stat().st_size / 1e6,
            "load_s": load_s, "run_s": run_s, "points": grid.n_steps + 1, "recorded": len(result.time),
            "rss_start_mb": rss_start, "rss_after_load_mb": rss_load, "peak_rss_mb": rss_mb(),
            "smoothing": {n: c.smoothing for n, c in prof.channels.items() if c.smoothing}}


def show_memory(label: str, r: dict[str, object]) -> None:
    if "error" in r:
        print(f"  {label}: failed: {r['error']}")
        return
    raw, peak = float(r["raw_mb"]), float(r["peak_rss_mb"])  # type: ignore[arg-type]
    print(f"  {label:11s} {r['rows']} rows: raw {raw:.0f} MB, file {r['file_mb']:.0f} MB; load {r['load_s']:.1f} s, "
          f"run {r['points']} points in {r['run_s']:.1f} s; RSS at start {r['rss_start_mb']:.0f} MB, "
          f"after load {r['rss_after_load_mb']:.0f} MB, peak {peak:.0f} MB = {peak / raw:.2f} x raw "
          f"({(peak - float(r['rss_start_mb'])) / raw:.2f} x above the start)", flush=True)  # type: ignore[arg-type]
    for name, how in dict(r["smoothing"]).items():  # type: ignore[call-overload]
        print(f"      {name}: {how}")


def run_memory(hours: float, dt: float, fmt: str, treatments: Sequence[str]) -> bool:
    """Run the memory cases; False if one of them failed."""
    ok = True
    print(f"memory: a {hours:g} h profile at {dt:g} s ({fmt}), loaded and run in a child process "
          "(native engine, every 1000th point recorded)")
    for treatment in treatments:
        with tempfile.TemporaryDirectory(prefix="vib-memory-") as tmp:
            sidecar = write_mission_profile(Path(tmp), hours, dt, treatment, fmt)
            # a cold load: the fits' cache in the temporary folder, empty (written by the load)
            env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1",
                       VIB_PROFILE_CACHE=str(Path(tmp) / "cache"))
            out = subprocess.run([sys.executable, __file__, "--memory-child", str(sidecar), repr(dt), "1000"],
                                 check=False, capture_output=True, text=True, env=env)
            if out.returncode != 0:
                r: dict[str, object] = {"error": " | ".join((out.stderr or out.stdout).strip().splitlines()[-3:])}
            else:
                r = json.loads(out.stdout.strip().splitlines()[-1])
            show_memory(treatment, r)
            ok = ok and "error" not in r
    return ok


def show(r: dict[str, object]) -> None:
    if "error" in r:
        print(f"  failed: {r['error']}")
        return
    print(f"  {r['manifest']:18s} {r['profile']:10s} {r['engine']:6s} h={r['step_s']:g} s  "
          f"{r['components']} FMUs, {r['loops']} loops  {r['points']:>9d} points  "
          f"wall {r['wall_s']:7.2f} s (CPU {r['cpu_s']:.2f} s: user {r['user_s']:.2f}, system "
          f"{r['system_s']:.2f})  {r['points_per_s']:9.0f} points/s  "
          f"{r['ns_per_fmu_step']:6.0f} ns/FMU-step  iter {r['mean_iterations']:.2f}  "
          f"record {r['recorded_points']} pts = {r['record_mb']:.1f} MB  peak RSS {r['peak_rss_mb']:.0f} MB",
          flush=True)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the mission cases, each in a child process on one core."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--manifest", action="append", type=Path, help="architecture manifest (repeatable)")
    ap.add_argument("--step", type=float, default=0.01, help="communication step [s] (default 10 ms)")
    ap.add_argument("--engine", nargs="+", choices=("native", "python"), default=["native"])
    ap.add_argument("--long-haul", action="store_true", help="also the 8 h long_haul profile at 1 ms")
    ap.add_argument("--long-step", type=float, default=1e-3)
    ap.add_argument("--long-decimation", type=int, default=1000)
    ap.add_argument("--stop", type=float, help="simulate only the first STOP seconds")
    ap.add_argument("--smoke", action="store_true", help="first 60 s, native engine (CI)")
    ap.add_argument("--csv-hours", type=float, help="load a CSV profile of this many hours at --csv-step")
    ap.add_argument("--csv-step", type=float, default=1e-3)
    ap.add_argument("--memory", action="store_true", help="peak RSS of a generated --hours/--dt mission")
    ap.add_argument("--hours", type=float, default=1.0, help="--memory: profile length [h] (default 1)")
    ap.add_argument("--dt", type=float, default=1e-3, help="--memory: sample and step time [s] (default 1 ms)")
    ap.add_argument("--format", choices=("parquet", "csv"), default="parquet", help="--memory: data file format")
    ap.add_argument("--treatment", nargs="+", choices=tuple(MEMORY_TREATMENTS), default=list(MEMORY_TREATMENTS))
    ap.add_argument("--memory-child", nargs=3, help=argparse.SUPPRESS)
    ap.add_argument("--repeat", type=int, default=1,
                    help="run each case N times (cases interleaved round by round; min and median CPU)")
    ap.add_argument("--save-record", type=Path,
                    help="write the first manifest's recorded arrays to this .npz (native engine)")
    ap.add_argument("--compare-records", nargs=2, type=Path, metavar=("A", "B"),
                    help="compare two --save-record files: bit-identical? largest difference")
    ap.add_argument("--fmi", type=int, choices=(2, 3),
                    help="run the manifests' reference FMUs in this FMI version (default: the manifest's)")
    ap.add_argument("--child", nargs=8, help=argparse.SUPPRESS)
    ap.add_argument("--csv-child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.memory_child:
        sidecar, dt, decimation = args.memory_child
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
        print(json.dumps(memory_case(sidecar, float(dt), int(decimation))))
        return 0
    if args.memory:
        hours = 0.01 if args.smoke else args.hours
        return 0 if run_memory(hours, args.dt, args.format, args.treatment) else 1
    if args.csv_child:
        print(json.dumps(csv_load_case(args.csv_child)))
        return 0
    if args.csv_hours is not None:
        with tempfile.TemporaryDirectory(prefix="vib-csv-") as tmp:
            path = write_csv_profile(Path(tmp), args.csv_hours, args.csv_step)
            print(f"CSV profile of {args.csv_hours:g} h at {args.csv_step:g} s, loaded in a child process")
            show_csv(run_csv_child(path))
        return 0
    if args.compare_records:
        return 0 if compare_records(*args.compare_records) else 1
    if args.child:
        manifest, profile, step, engine, decimation, stop, save, fmi = args.child
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
        r = one_case(manifest, None if profile == "-" else profile, float(step), engine,
                     None if decimation == "-" else int(decimation), None if stop == "-" else float(stop),
                     None if save == "-" else save, None if fmi == "-" else int(fmi))
        print(json.dumps(r))
        return 0
    if args.smoke:
        args.stop, args.engine = 60.0, ["native"]
    manifests = args.manifest or list(DEFAULT_MANIFESTS)
    present = []
    for m in manifests:
        if m.is_file():
            present.append(m)
        else:
            print(f"skipped {m}: the manifest does not exist (yet)")
    stop = "-" if args.stop is None else repr(args.stop)
    fmi = "-" if args.fmi is None else str(args.fmi)
    print(f"missions at h = {args.step} s, one core per case")
    cpu: dict[tuple[str, str], list[float]] = {}
    for rnd in range(max(args.repeat, 1)):
        for m in present:
            for engine in args.engine:
                save = str(args.save_record) if args.save_record and rnd == 0 and m == present[0] else "-"
                r = run_child([str(m), "-", repr(args.step), engine, "-", stop, save, fmi])
                show(r)
                if "cpu_s" in r:
                    cpu.setdefault((m.name, engine), []).append(float(r["cpu_s"]))  # type: ignore[arg-type]
    if args.repeat > 1:
        for (name, engine), times in cpu.items():
            ordered = sorted(times)
            print(f"  {name} {engine}: CPU min {ordered[0]:.2f} s, median {ordered[len(ordered) // 2]:.2f} s "
                  f"over {len(ordered)} runs")
    if args.long_haul and present:
        with tempfile.TemporaryDirectory(prefix="vib-longhaul-") as tmp:
            prof = long_haul_profile(Path(tmp))
            print(f"long haul at h = {args.long_step} s, recording every {args.long_decimation}th point")
            for engine in args.engine:
                show(run_child([str(present[0]), str(prof), repr(args.long_step), engine,
                                str(args.long_decimation), stop, "-", fmi]))
    if args.smoke:  # the memory cases too, at 36 s
        return 0 if run_memory(0.01, args.dt, args.format, args.treatment) else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
