"""Scaling curves (not a test): how each cost grows with the size of what it works on, as
PNG figures for docs/performance.md and as the tables they are drawn from.

    .venv/bin/python bench/curves.py [--out docs/images/performance] [--runs 3] [--quick]

- line.png: the sim's periods per second (CPU time: user + sys) against the number of
  cylinders on the line: examples/conveyor/line.react (measure, approach, grasp, place,
  over and over) on scenarios/line.toml with stream.count N, sim.max_time fixed, trace
  off. One core (the process pins itself to CPU 0). Start-up (building and sorting the
  stream) is in the figure, so it shows where it starts to count.
- spec.png: `reactc check` and `reactc compile` wall time against the number of subspaces
  (bench/compile_scale.py's specs: half over the bits of bool receptors, half over real
  intervals), 10 to 10,000.
- sweep.png: `reactc sweep` episodes per second (wall) against --batch-size, one curve per
  --jobs, on 21 points x --sweep-runs runs of the conveyor on nominal.toml.

Each point is the median of --runs. The figures are written only by a full run (--quick
writes them to a temporary directory, with one run of small sizes, to show that the bench
still works: the suite runs it).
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
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

import compile_scale  # noqa: E402
import sim_speed  # noqa: E402

LINE = ROOT / "examples" / "conveyor" / "scenarios" / "line.toml"
LINE_SPEC = ROOT / "examples" / "conveyor" / "line.react"
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
NOMINAL = ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml"
REACTC = [sys.executable, "-m", "reactc"]


def cpu_run(cmd: list[str]) -> tuple[float, subprocess.CompletedProcess]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(cmd, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), done


def line_binary() -> Path:
    from reactc.compilation import Compilation
    from reactc.driver import front_end

    return Compilation(front_end(str(LINE_SPEC))).binary[0]


def line_curve(counts: list[int], seconds: float, runs: int) -> list[tuple[int, float, str]]:
    """(cylinders, periods/s by CPU time, the run's outcome line) for each count."""
    periods = round(seconds / sim_speed.PERIOD)
    exe = line_binary()
    out = []
    for n in counts:
        cmd = [str(exe), "--scenario", str(LINE), "--set", f"stream.count={n}",
               "--set", f"sim.max_time={seconds!r}"]
        times, last = [], None
        for _ in range(runs):
            cpu, last = cpu_run(cmd)
            if last.returncode not in (0, 1, 4):
                sys.exit(f"line run with {n} cylinders: exit {last.returncode}: {last.stderr.strip()}")
            times.append(cpu)
        assert last is not None
        ran = periods
        for word in last.stderr.split("after ")[1:]:
            if word.split()[0].isdigit():
                ran = int(word.split()[0])
        out.append((n, ran / statistics.median(times), last.stderr.strip().splitlines()[-1]))
    return out


def wall(cmd: list[str], cwd: Path | None = None) -> float:
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd[:5])}... exited {done.returncode}:\n{done.stderr[:2000]}")
    return elapsed


def spec_curve(sizes: list[int], runs: int, tmp: Path) -> list[tuple[int, int, float, float]]:
    """(subspaces, spec lines, check s, compile s) for each size, wall, medians."""
    out = []
    for n in sizes:
        path = tmp / f"scale{n}.react"
        path.write_text(compile_scale.spec(n))
        check = statistics.median(wall([*REACTC, "check", "-q", str(path)]) for _ in range(runs))
        comp = statistics.median(wall([*REACTC, "compile", str(path), "-o", str(tmp / f"out{n}")])
                                 for _ in range(runs))
        out.append((n, len(path.read_text().splitlines()), check, comp))
    return out


def sweep_curve(jobs: list[int], sizes: list[int], runs_per_point: int, runs: int,
                tmp: Path) -> dict[int, list[tuple[int, float]]]:
    """{jobs: [(batch size, episodes/s by wall time)]}."""
    episodes = 21 * runs_per_point
    out: dict[int, list[tuple[int, float]]] = {j: [] for j in jobs}
    for size in sizes:
        for j in jobs:
            times = []
            for i in range(runs):
                o = tmp / f"sweep-{j}-{size}-{i}"
                times.append(wall([*REACTC, "sweep", str(SPEC), "--scenario", str(NOMINAL), "--vary",
                                   "calib.dx=-0.02:0.02:21", "--runs", str(runs_per_point), "--seed", "1",
                                   "--jobs", str(j), "--batch-size", str(size), "--no-plot", "-o", str(o)],
                                  cwd=ROOT))
            out[j].append((size, episodes / statistics.median(times)))
    return out


def draw(path: Path, title: str, xlabel: str, ylabel: str, curves: dict[str, list[tuple[float, float]]],
         logy: bool = False) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=110)
    for (label, points), marker in zip(curves.items(), "osd^v"):
        ax.plot([p[0] for p in points], [p[1] for p in points], marker=marker, label=label)
    ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    if len(curves) > 1:
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)


def line_figure(a: argparse.Namespace, out: Path) -> Path:
    line = line_curve(a.counts, a.line_seconds, a.runs)
    print(f"line: periods/s by CPU time against cylinders (line.toml, sim.max_time {a.line_seconds:g} s, "
          f"median of {a.runs}, one core)")
    for n, rate, outcome in line:
        print(f"  {n:>7} cylinders  {rate / 1e6:7.2f} M periods/s   {outcome}")
    draw(out / "line.png", "the sim on a production line (line.toml), trace off, one core",
         "cylinders on the line (stream.count)", "M periods/s (CPU time)",
         {"periods/s": [(n, r / 1e6) for n, r, _ in line]})
    return out / "line.png"


def spec_figure(a: argparse.Namespace, out: Path, tmp: Path) -> Path:
    spec = spec_curve(a.sizes, a.runs, tmp)
    print(f"spec size: wall s of `reactc check` and `reactc compile` (median of {a.runs})")
    for n, lines, check, comp in spec:
        print(f"  {n:>7} subspaces  {lines:>7} lines  check {check:8.3f} s  compile {comp:8.3f} s")
    draw(out / "spec.png", "check and compile against the spec's size (wall)", "subspaces",
         "seconds (wall)", {"reactc check": [(n, c) for n, _, c, _ in spec],
                            "reactc compile": [(n, c) for n, _, _, c in spec]}, logy=True)
    return out / "spec.png"


def sweep_figure(a: argparse.Namespace, out: Path, tmp: Path) -> Path:
    jobs = [1, 2]
    sweep = sweep_curve(jobs, a.batch_sizes, a.sweep_runs, a.runs, tmp)
    print(f"sweep: episodes/s (wall) of {21 * a.sweep_runs} episodes against --batch-size "
          f"(median of {a.runs})")
    for j in jobs:
        print(f"  --jobs {j}: " + "  ".join(f"{size}: {rate:.0f}" for size, rate in sweep[j]))
    draw(out / "sweep.png", f"reactc sweep, {21 * a.sweep_runs} conveyor episodes (wall)", "--batch-size",
         "episodes/s", {f"--jobs {j}": [(s, r) for s, r in sweep[j]] for j in jobs})
    return out / "sweep.png"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "performance")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--counts", type=int, nargs="+", default=[1, 10, 100, 1000, 10000])
    ap.add_argument("--line-seconds", type=float, default=120.0, help="sim.max_time of each line run")
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000, 10000], help="subspaces")
    ap.add_argument("--batch-sizes", type=int, nargs="+", default=[10, 50, 250, 1000])
    ap.add_argument("--sweep-runs", type=int, default=100, help="episodes per point of the sweep (21 points)")
    ap.add_argument("--curves", nargs="+", choices=["line", "spec", "sweep"], default=["line", "spec", "sweep"])
    ap.add_argument("--quick", action="store_true", help="small sizes, once: the bench still works")
    a = ap.parse_args()
    if a.quick:
        a.runs, a.counts, a.line_seconds, a.sizes, a.batch_sizes, a.sweep_runs = 1, [1, 10], 2.0, [10, 20], [5, 50], 5
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    sim_speed.build()
    with tempfile.TemporaryDirectory(prefix="curves-") as tmp_name:
        tmp = Path(tmp_name)
        out = tmp / "figures" if a.quick else a.out
        out.mkdir(parents=True, exist_ok=True)

        figures = []
        if "line" in a.curves:
            figures.append(line_figure(a, out))
        # the other curves run on both cores, as a user's sweep does
        if hasattr(os, "sched_setaffinity"):
            os.sched_setaffinity(0, set(range(os.cpu_count() or 1)))
        if "spec" in a.curves:
            figures.append(spec_figure(a, out, tmp))
        if "sweep" in a.curves:
            figures.append(sweep_figure(a, out, tmp))
        print(f"figures: {', '.join(str(f) for f in figures)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
