"""Simulator speed: periods per second of the handwritten controller + the conveyor world.

    python3 bench/sim_speed.py [--runs 5] [--periods 10000000] [--trace-periods 500000]
                               [--stream N] [--quick]

One core (the process pins itself to CPU 0). The world is the nominal scenario with the
cylinder placed where it never arrives (cylinder.x0 = -1e9), so the controller stays in
task `measure` and every period runs: sim read, controller step, sim write (belt, robot
axes, cylinder/barrier geometry). Trace off, trace on and world trace on (the sim's
sim.world_trace, trace off), each to a temporary file, are each the median of --runs runs;
wall time of the whole process, start-up included. --stream N puts a stream of N
cylinders (stream.count, 0.05 m apart) behind the far one instead: the world still tests only
those near the barriers and the gripper, so the rate should barely change. The verdicts are
printed; the exit code is 0 whenever the bench ran.

Besides the rates, the trace writers' own speed: rows per second of what a trace adds to a
period, 1 / (1/on - 1/off), for the controller's trace (target >= 3 M rows/s) and the
world trace (>= 2 M rows/s), from wall time and, beside it, from the CPU time the run
used (user + sys: what a busy machine's wall time hides). --quick runs each once with few
periods, so that the suite keeps the bench running; its figures mean nothing.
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
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONVEYOR = ROOT / "examples" / "conveyor"
EXE = CONVEYOR / "build" / "handwritten"
NOMINAL = CONVEYOR / "scenarios" / "nominal.toml"
PERIOD = 0.002
TARGET = 5e6
TRACE_TARGET, WORLD_TARGET = 3e6, 2e6  # rows/s of the trace's own cost


def build() -> None:
    sys.path.insert(0, str(ROOT))
    from reactc.resources import eigen_include

    subprocess.run(["make", "-s", "-C", str(CONVEYOR), "handwritten",
                    f"EIGEN_INC={eigen_include() or ''}"], check=True)


STREAM: list[str] = []  # --stream N: the --set arguments of the stream


def one_run(periods: int, trace: Path | None, world: Path | None) -> tuple[float, float]:
    """Seconds of wall time and of CPU time (user + sys) for one run of `periods` periods."""
    cmd = [str(EXE), "--backend", "sim", "--scenario", str(NOMINAL),
           "--set", f"sim.max_time={periods * PERIOD!r}", "--set", "cylinder.x0=-1e9", *STREAM]
    if trace is not None:
        cmd += ["--trace", str(trace)]
    if world is not None:
        cmd += ["--set", f"sim.world_trace={world}"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if done.returncode != 4 or f"after {periods} periods" not in done.stderr:
        sys.exit(f"unexpected run: exit {done.returncode}: {done.stderr.strip()}")
    for written in (trace, world):
        if written is not None:
            written.unlink()
    return elapsed, cpu


def median_rate(periods: int, runs: int, trace: Path | None, world: Path | None = None) -> tuple[float, float]:
    """Periods per second, by the median wall time and by the median CPU time."""
    times = [one_run(periods, trace, world) for _ in range(runs)]
    return (periods / statistics.median(t[0] for t in times), periods / statistics.median(t[1] for t in times))


def own_rate(on: float, off: float) -> float:
    """Rows per second of what writing a row adds to a period."""
    return 1 / (1 / on - 1 / off) if on < off else float("inf")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--periods", type=int, default=10_000_000)
    ap.add_argument("--trace-periods", type=int, default=500_000)
    ap.add_argument("--stream", type=int, default=0, help="a stream of N cylinders (stream.count)")
    ap.add_argument("--quick", action="store_true", help="one short run of each, for the test suite")
    args = ap.parse_args()
    if args.quick:
        args.runs, args.periods, args.trace_periods = 1, 200_000, 20_000
    if args.stream:
        STREAM.extend(["--set", f"stream.count={args.stream}", "--set", "stream.spacing=0.05"])
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    build()
    off, off_cpu = median_rate(args.periods, args.runs, None)
    with tempfile.TemporaryDirectory() as tmp:
        on, on_cpu = median_rate(args.trace_periods, args.runs, Path(tmp) / "trace.csv")
        world, world_cpu = median_rate(args.trace_periods, args.runs, None, Path(tmp) / "world.csv")
    print(f"trace off: {off / 1e6:8.2f} M periods/s  ({args.periods} periods, median of {args.runs}; "
          f"by CPU time {off_cpu / 1e6:.2f})")
    print(f"trace on:  {on / 1e6:8.2f} M periods/s  ({args.trace_periods} periods, median of {args.runs}; "
          f"by CPU time {on_cpu / 1e6:.2f})")
    print(f"world on:  {world / 1e6:8.2f} M periods/s  ({args.trace_periods} periods, median of {args.runs}; "
          f"sim.world_trace, trace off; by CPU time {world_cpu / 1e6:.2f})")
    print(f"trace off / trace on: {off / on:.1f}x")
    trace_rows, world_rows = own_rate(on, off), own_rate(world, off)
    print(f"trace writer: {trace_rows / 1e6:.2f} M rows/s (by CPU time {own_rate(on_cpu, off_cpu) / 1e6:.2f}), "
          f"target >= {TRACE_TARGET / 1e6:g}: {'met' if trace_rows >= TRACE_TARGET else 'MISSED'}")
    print(f"world trace writer: {world_rows / 1e6:.2f} M rows/s (by CPU time "
          f"{own_rate(world_cpu, off_cpu) / 1e6:.2f}), target >= {WORLD_TARGET / 1e6:g}: "
          f"{'met' if world_rows >= WORLD_TARGET else 'MISSED'}")
    print(f"target >= {TARGET / 1e6:g} M periods/s trace off: {'met' if off >= TARGET else 'MISSED'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
