"""Sweep speed: episodes per second of `reactc sweep` against one process per episode and
against what the world and controller alone can do.

    python3 bench/sweep_speed.py [--repeat 3] [--runs 500] [--single 300] [--quick]

The workload is the README's sweep: the conveyor on nominal.toml, calib.dx over 21 points
from -0.02 to 0.02, --runs episodes per point (10,500 at the default). Printed, each the
median of --repeat runs, side by side in one run:

- the sweep's wall time (the whole `reactc sweep` command) and episodes/s, --jobs 1 and 2;
- one process per episode: the controller binary run once per episode (trace off, no
  report), --single episodes drawn from the same rows, as the per-episode cost;
- the bound: whole episodes of the workload in one `--batch` of the controller binary, per
  core (the sweep's own rows, 2,000 of them, in one process: no Python, no planning);
- beside it, as it was printed before: the grasp phase's periods/s (task grasp, reaction
  B01 running, 10^6 periods) over the mean periods per episode. It is not a bound: a grasp
  period costs the world ~2.5x a measure period (the fingers' segments and the proximity
  sensors against the cylinder, Eigen's transform of each point: perf puts 28% of it in
  Transform * Vector3d and 16% in distance_to_segment), and an episode's periods are mostly
  the measure phase's, so whole episodes run faster than the grasp phase says;
- the machine's own parallel scaling: two batch processes at once against one;
- the Dask path's overhead per batch: the same small sweep (21 points x --dask-runs, in
  batches of --dask-batch) through `--scheduler` on a local Dask cluster of two worker
  processes, against `--jobs 2`, (wall difference) / batches, after a first sweep that
  lets the workers build the spec into their cache. Without Dask distributed (the
  reactc[cluster] extra) it says so; --quick leaves it out unless --dask is given (the
  suite runs that under its `cluster` marker).

Targets: per-episode cost of the sweep <= 0.1 x one process per episode; 10,000 episodes
in < 2 s wall with --jobs 2 on an idle machine; within 1.3 x of the bound measured in the
same run. The ratio to one process per episode cannot fall below the batches' own ratio
(printed beside it): that one is the episode's cost against the episode plus a process's
start-up, whatever the Python side does. --quick: 5 runs per point,
once, and short side runs, to show that the bench still works (the suite runs it).
"""

from __future__ import annotations

import argparse
import csv
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
NOMINAL = ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml"
REACTC = [sys.executable, "-m", "reactc"]


def binary() -> Path:
    sys.path.insert(0, str(ROOT))
    from reactc.compilation import Compilation
    from reactc.driver import front_end

    fe = front_end(str(SPEC))
    return Compilation(fe).binary[0]


def timed(cmd: list[str], **kw) -> tuple[float, subprocess.CompletedProcess]:
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, **kw)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd[:4])}... exited {done.returncode}:\n{done.stderr}")
    return elapsed, done


def sweep_once(runs: int, jobs: int, out: Path) -> tuple[float, float, list[dict]]:
    """Wall time of the whole command, the time its batches took (summary.json "seconds":
    start-up, checking and writing the outputs left out), and the episodes."""
    cmd = [*REACTC, "sweep", str(SPEC), "--scenario", str(NOMINAL), "--vary", "calib.dx=-0.02:0.02:21",
           "--runs", str(runs), "--seed", "1", "--jobs", str(jobs), "--no-plot", "-o", str(out)]
    elapsed, _ = timed(cmd, cwd=ROOT)
    batches = json.loads((out / "summary.json").read_text())["seconds"]
    with open(out / "episodes.csv", newline="") as f:
        return elapsed, batches, list(csv.DictReader(f))


def single_processes(exe: Path, episodes: list[dict], n: int) -> float:
    """Seconds per episode, one process each (every len/n-th episode of the sweep)."""
    picked = episodes[:: max(1, len(episodes) // n)][:n]
    start = time.perf_counter()
    for e in picked:
        done = subprocess.run([str(exe), "--scenario", str(NOMINAL), "--set", f"calib.dx={e['calib.dx']}",
                               "--set", f"sim.seed={e['seed']}"], capture_output=True)
        if str(done.returncode) != e["exit"]:
            sys.exit(f"a single run disagrees with the sweep's row {e}")
    return (time.perf_counter() - start) / len(picked)


def reactc_runs(episodes: list[dict], n: int) -> float:
    """Seconds per episode as a user would run them one by one: `reactc run` each (the
    build cache warm, the report read back for the outcome line)."""
    picked = episodes[:: max(1, len(episodes) // n)][:n]
    start = time.perf_counter()
    for e in picked:
        subprocess.run([*REACTC, "run", str(SPEC), "--scenario", str(NOMINAL), "--set", f"calib.dx={e['calib.dx']}",
                        "--set", f"sim.seed={e['seed']}"], capture_output=True, cwd=ROOT, check=True)
    return (time.perf_counter() - start) / len(picked)


def grasp_rate(exe: Path, periods: int = 1_000_000) -> float:
    """Periods/s with the controller in task grasp: a calibration error the corrections cannot
    remove (delta = 1), so B01 runs until sim.max_time."""
    cmd = [str(exe), "--scenario", str(NOMINAL), "--set", "calib.dx=0.01", "--set", "delta_fast=1",
           "--set", "delta_slow=1", "--set", f"sim.max_time={periods * 0.002!r}"]
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 4 or f"after {periods} periods" not in done.stderr:
        sys.exit(f"unexpected grasp-phase run: {done.stderr}")
    return periods / elapsed


def batch_rate(exe: Path, batch: str) -> tuple[float, float]:
    """Episodes/s and periods/s of one --batch process running the rows of batch."""
    start = time.perf_counter()
    done = subprocess.run([str(exe), "--scenario", str(NOMINAL), "--batch", "-", "--results", "-"], input=batch,
                          capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"unexpected batch run: {done.stderr}")
    rows = list(csv.DictReader(done.stdout.splitlines()))
    return len(rows) / elapsed, sum(int(r["cycles"]) for r in rows) / elapsed


def parallel_scaling(exe: Path, batch: str) -> float:
    """Throughput of two batch processes at once over one alone (2.0 on two free cores)."""
    def run(k: int) -> float:
        start = time.perf_counter()
        procs = [subprocess.Popen([str(exe), "--scenario", str(NOMINAL), "--batch", "-", "--results", "/dev/null"],
                                  stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                  text=True) for _ in range(k)]
        for p in procs:
            p.stdin.write(batch)
            p.stdin.close()
        for p in procs:
            p.wait()
        return time.perf_counter() - start
    one, two = run(1), run(2)
    return 2 * one / two


def dask_overhead(runs: int, batch: int, repeat: int, tmp: Path) -> tuple[float, float, int] | None:
    """Median wall seconds of the sweep with --jobs 2 and through a local Dask cluster of two
    workers, and its batch count; None without Dask distributed."""
    try:
        import distributed
    except ImportError:
        return None
    import os

    episodes = 21 * runs
    batches = -(-episodes // batch)  # the sweep cuts its episodes, in order, into batches
    cmd = [*REACTC, "sweep", str(SPEC), "--scenario", str(NOMINAL), "--vary", "calib.dx=-0.02:0.02:21",
           "--runs", str(runs), "--seed", "1", "--batch-size", str(batch), "--no-plot"]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                                  dashboard_address=":0") as cluster:
        env = dict(os.environ, REACTC_CACHE=str(tmp / "worker-cache"))
        remote = [*cmd, "--scheduler", cluster.scheduler_address]
        timed([*remote, "-o", str(tmp / "dask-warm")], cwd=ROOT, env=env)  # the workers build the spec
        local_t, dask_t = [], []
        for i in range(repeat):
            local_t.append(timed([*cmd, "--jobs", "2", "-o", str(tmp / f"local-{i}")], cwd=ROOT)[0])
            dask_t.append(timed([*remote, "-o", str(tmp / f"dask-{i}")], cwd=ROOT, env=env)[0])
    return statistics.median(local_t), statistics.median(dask_t), batches


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--runs", type=int, default=500, help="episodes per point (21 points)")
    ap.add_argument("--single", type=int, default=300, help="episodes run one process each")
    ap.add_argument("--quick", action="store_true", help="a small sweep, once: the bench still works")
    ap.add_argument("--dask-runs", type=int, default=50, help="episodes per point of the Dask sweep")
    ap.add_argument("--dask-batch", type=int, default=25, help="its --batch-size")
    ap.add_argument("--dask", action=argparse.BooleanOptionalAction, default=None,
                    help="measure the Dask path (default: yes, but not with --quick)")
    a = ap.parse_args()
    if a.dask is None:
        a.dask = not a.quick
    if a.quick:
        a.repeat, a.runs, a.single, a.dask_runs, a.dask_batch = 1, 5, 5, 2, 1
    side = 2 if a.quick else 20  # `reactc run`s per repeat
    grasp_periods = 100_000 if a.quick else 1_000_000
    exe = binary()
    tmp = Path(tempfile.mkdtemp(prefix="sweep-speed-"))
    walls: dict[int, list[float]] = {1: [], 2: []}
    inner: dict[int, list[float]] = {1: [], 2: []}
    episodes: list[dict] = []
    singles, rates, scalings, runs, bounds = [], [], [], [], []
    for i in range(a.repeat):  # interleaved, so that a noisy neighbour hits every figure alike
        for jobs in (1, 2):
            out = tmp / f"j{jobs}-{i}"
            wall, batches, episodes = sweep_once(a.runs, jobs, out)
            walls[jobs].append(wall)
            inner[jobs].append(batches)
        singles.append(single_processes(exe, episodes, a.single))
        runs.append(reactc_runs(episodes, side))
        rates.append(grasp_rate(exe, grasp_periods))
        rows = ["calib.dx,sim.seed"] + [f"{e['calib.dx']},{e['seed']}" for e in episodes[:2000]]
        bounds.append(batch_rate(exe, "\n".join(rows) + "\n"))
        scalings.append(parallel_scaling(exe, "\n".join(rows) + "\n"))
    n = len(episodes)
    mean_periods = statistics.fmean(int(e["cycles"]) for e in episodes)
    w1, w2 = statistics.median(walls[1]), statistics.median(walls[2])
    b1, b2 = statistics.median(inner[1]), statistics.median(inner[2])
    single = statistics.median(singles)
    per_run = statistics.median(runs)
    rate = statistics.median(rates)
    grasp_bound = rate / mean_periods
    bound1 = statistics.median(b[0] for b in bounds)
    batch_periods = statistics.median(b[1] for b in bounds)
    scaling = statistics.median(scalings)
    print(f"workload: {n} episodes (21 points x {a.runs} runs), mean {mean_periods:.0f} periods each; "
          f"medians of {a.repeat} runs")
    for jobs, w, b in ((1, w1, b1), (2, w2, b2)):
        print(f"sweep --jobs {jobs}: {w:7.2f} s wall  {n / w:8.0f} episodes/s  {w / n * 1e3:.3f} ms/episode;"
              f" its batches {b:.2f} s, {n / b:.0f} episodes/s")
    print(f"one process per episode: {single * 1e3:.3f} ms/episode ({1 / single:.0f} episodes/s), "
          f"{len(singles) and a.single} episodes")
    print(f"one `reactc run` per episode: {per_run * 1e3:.1f} ms/episode, {side} episodes")
    print(f"bound: whole episodes in one --batch, {bound1:.0f} episodes/s ({batch_periods / 1e6:.2f} M periods/s) "
          f"on one core, {bound1 * scaling:.0f} on this machine's two ({scaling:.2f}x parallel scaling)")
    print(f"grasp phase alone: {rate / 1e6:.2f} M periods/s ({grasp_bound:.0f} episodes/s if every period were "
          f"a grasp period: not a bound, see the docstring)")
    print("targets:")
    print(f"  per-episode cost, sweep --jobs 1 / one process each: {w1 / n / single:.3f} wall, "
          f"{b1 / n / single:.3f} batches only (<= 0.1); against one `reactc run` each: {w1 / n / per_run:.4f}")
    print(f"  {n} episodes with --jobs 2: {w2:.2f} s wall ({10000 / n * w2:.2f} s per 10,000; "
          f"< 2 s on an idle machine)")
    print(f"  sweep wall / the bound's time, --jobs 1: {w1 / (n / bound1):.2f} (<= 1.3); --jobs 2 against "
          f"the machine's two-process bound: {w2 / (n / (bound1 * scaling)):.2f} (<= 1.3)")
    dask = dask_overhead(a.dask_runs, a.dask_batch, a.repeat, tmp) if a.dask else None
    if not a.dask:
        print("dask: not measured (--no-dask, or --quick without --dask)")
    elif dask is None:
        print("dask: not measured: Dask distributed is not installed (pip install 'reactc[cluster]')")
    else:
        local_s, dask_s, batches = dask
        print(f"dask: {21 * a.dask_runs} episodes in {batches} batches: --jobs 2 {local_s:.2f} s, a local cluster "
              f"of 2 workers {dask_s:.2f} s wall; overhead {(dask_s - local_s) / batches * 1e3:.1f} ms per batch")
    return 0


if __name__ == "__main__":
    sys.exit(main())
