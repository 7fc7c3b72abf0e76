"""Simulator speed: periods per second of the handwritten controller + the conveyor world.

    python3 bench/sim_speed.py [--runs 5] [--periods 10000000] [--trace-periods 500000]
                               [--stream N] [--episodes 4000] [--against EXE] [--quick]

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

Every phase of a real episode, separately: the nominal episode's periods by the
controller's task (measure, approach, grasp: from its trace), then the world after the halt
(the lift the grasp's last period commands, carried out while the world settles: the
controller has stopped, the world runs on until the robot is at rest). Each phase's rate is
a difference: --episodes nominal episodes in one --batch, cut by sim.max_time at the
phase's last period, less the same cut at its first, over the periods between (start-up
and each episode's set-up cancel out). CPU time (user + sys), median of --runs, the target
>= 15 M periods/s beside each. --against EXE times a second binary of the same controller
alternately with the first, run for run, and prints its rates beside (before / after a
change, measured side by side in one run).
"""

from __future__ import annotations

import argparse
import json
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
PHASE_TARGET = 15e6  # periods/s of every phase, trace off, one core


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


def phases(exe: Path) -> list[tuple[str, int, int]]:
    """(name, first, end) periods of each phase of the nominal episode: the controller's tasks
    from its trace; then the halt and the world's settling, from its report."""
    with tempfile.TemporaryDirectory() as tmp:
        trace, report = Path(tmp) / "t.csv", Path(tmp) / "r.json"
        subprocess.run([str(exe), "--scenario", str(NOMINAL), "--trace", str(trace), "--report", str(report)],
                       check=True, capture_output=True)
        with open(trace) as f:
            tasks = [row.split(",", 2)[1] for row in f.read().splitlines()[1:]]
        settled = json.loads(report.read_text())["settle_periods"]
    out: list[tuple[str, int, int]] = []
    for k, task in enumerate(tasks):
        if not out or out[-1][0] != task:
            out.append((task, k, k))
        out[-1] = (task, out[-1][1], k + 1)
    last = out[-1]  # the halting period goes with the settling: a cut before it stops short of the halt
    out[-1] = (last[0], last[1], last[2] - 1)
    out.append(("halt+settle", last[2] - 1, last[2] + settled))
    return out


def batch_cpu(exe: Path, periods: int | None, episodes: int) -> float:
    """CPU seconds of one --batch of `episodes` nominal episodes, each cut at `periods` periods
    (None: run to its end)."""
    rows = ("sim.seed\n" + "1\n" * episodes if periods is None
            else "sim.max_time\n" + f"{periods * PERIOD!r}\n" * episodes)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run([str(exe), "--scenario", str(NOMINAL), "--batch", "-", "--results", "/dev/null"],
                          input=rows, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"unexpected batch run: exit {done.returncode}: {done.stderr.strip()}")
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def phase_rates(exes: list[Path], episodes: int, runs: int) -> tuple[list[tuple[str, int, int]], list[list[float]]]:
    """Each phase's periods/s by CPU time for each binary: the median over `runs` of
    (cut at the phase's end - cut at its start); the binaries alternate run for run."""
    spans = phases(exes[0])
    cuts = sorted({first for _, first, _ in spans} | {end for _, _, end in spans[:-1]})
    every: list[int | None] = [*cuts, None]
    cpu: list[dict[int | None, list[float]]] = [{c: [] for c in every} for _ in exes]
    for _ in range(runs):
        for cut in every:
            for i, exe in enumerate(exes):
                cpu[i][cut].append(batch_cpu(exe, cut, episodes))
    rates: list[list[float]] = []
    for i in range(len(exes)):
        med = {c: statistics.median(v) for c, v in cpu[i].items() if c is not None}
        med[spans[-1][2]] = statistics.median(cpu[i][None])  # the uncut episode ends where the settling ends
        # a phase too short to rise above the noise of its two batches has no figure (nan)
        rates.append([(end - first) * episodes / (med[end] - med[first]) if med[end] > med[first] else float("nan")
                      for _, first, end in spans])
    return spans, rates


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--periods", type=int, default=10_000_000)
    ap.add_argument("--trace-periods", type=int, default=500_000)
    ap.add_argument("--stream", type=int, default=0, help="a stream of N cylinders (stream.count)")
    ap.add_argument("--episodes", type=int, default=4000, help="nominal episodes per batch, for the phases")
    ap.add_argument("--against", type=Path, help="a second binary of the controller, timed alternately")
    ap.add_argument("--quick", action="store_true", help="one short run of each, for the test suite")
    args = ap.parse_args()
    if args.quick:
        args.runs, args.periods, args.trace_periods, args.episodes = 1, 200_000, 20_000, 20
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
    exes = [EXE, *([args.against] if args.against else [])]
    spans, rates = phase_rates(exes, args.episodes, args.runs)
    print(f"phases of the nominal episode, trace off, M periods/s by CPU time ({args.episodes} episodes per batch, "
          f"median of {args.runs}" + (f"; beside it {args.against}" if args.against else "") + "):")
    for k, (name, first, end) in enumerate(spans):
        figures = "  ".join(f"{r[k] / 1e6:6.2f}" for r in rates)
        rate = rates[0][k]
        verdict = "too short to time" if rate != rate else "met" if rate >= PHASE_TARGET else "MISSED"
        print(f"  phase {name:<12} {end - first:5d} periods  {figures}  target >= {PHASE_TARGET / 1e6:g}: {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
