"""MuJoCo's periods per second beside the sim's: the conveyor's nominal run in both worlds
(the same controller binary), and the mobile example in MuJoCo (it has no sim world).

    python bench/mujoco_speed.py [--repeats 5] [--quick]          (make bench runs it)

Each measurement is the controller binary alone (built through reactc's cache, as `reactc
run` builds it), pinned to one CPU, running the episode K times in one process (`--batch`,
a fresh world each time, as `reactc sweep` runs them), with `sim.settle=0` (no periods run on
after the halt, which the count would not show) and no trace. Time is the process's CPU time
(user + system), not wall time, which on a shared machine says more about the neighbours.
The time of one episode is (cpu(K episodes) - cpu(1 episode)) / (K - 1): process start-up is
left out, opening the backend (for MuJoCo, reading and compiling the model) is in. `periods/s` is the episode's
periods over that time, the median of --repeats such measurements; the ratio is the sim's
rate over MuJoCo's. K is 200 for the sim and 6 for MuJoCo, so that each takes a while.
Without the reactc[mujoco] extra it says so and exits 0. --quick: batches of 3 and 2
episodes, once, to show that the bench still works (the suite runs it).
"""

from __future__ import annotations

import argparse
import csv
import io
import os
import resource
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

CONVEYOR = ROOT / "examples" / "conveyor"
MOBILE = ROOT / "examples" / "mobile"
NOMINAL = CONVEYOR / "scenarios" / "nominal.toml"


def binary(spec: Path) -> Path:
    from reactc.compilation import Compilation
    from reactc.driver import front_end

    fe = front_end(str(spec))
    if fe.model is None:
        sys.exit(f"{spec} has errors")
    return Compilation(fe).binary[0]


def timed(cmd: list[str], episodes: int) -> tuple[float, int]:
    """CPU seconds (user and system) of `episodes` runs of the same episode in one process, and
    its periods."""
    batch = "sim.settle\n" + "0\n" * episodes
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run([*cmd, "--batch", "-", "--results", "-"], input=batch, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    elapsed = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    rows = list(csv.DictReader(io.StringIO(done.stdout)))
    if done.returncode != 0 or len(rows) != episodes or len({r["cycles"] for r in rows}) != 1:
        sys.exit(f"unexpected batch: exit {done.returncode}: {done.stderr.strip()}")
    return elapsed, int(rows[0]["cycles"])


def measure(cmd: list[str], episodes: int, repeats: int) -> dict:
    """The median over `repeats` of one episode's time, from batches of `episodes` and of 1."""
    times = []
    for _ in range(repeats):
        many, periods = timed(cmd, episodes)
        one, _ = timed(cmd, 1)
        times.append((many - one) / (episodes - 1))
    episode = statistics.median(times)
    return {"periods": periods, "episode": episode, "rate": periods / episode}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="runs of each, the median is taken (default 5)")
    ap.add_argument("--quick", action="store_true", help="small batches, once: the bench still works")
    args = ap.parse_args()
    if args.quick:
        args.repeats = 1
    k_sim, k_mujoco = (3, 2) if args.quick else (200, 6)
    from reactc.resources import mujoco_paths

    if mujoco_paths() is None:
        print("mujoco_speed: the reactc[mujoco] extra is not installed (pip install 'reactc[mujoco]'); skipped")
        return 0
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    conveyor, mobile = binary(CONVEYOR / "conveyor.react"), binary(MOBILE / "mobile.react")
    cell, arena = str(CONVEYOR / "cell.xml"), str(MOBILE / "arena.xml")
    rows = [
        ("conveyor nominal", "sim", measure([str(conveyor), "--backend", "sim", "--scenario", str(NOMINAL)],
                                            k_sim, args.repeats)),
        ("conveyor nominal", "mujoco", measure([str(conveyor), "--backend", "mujoco", "--model", cell,
                                                "--scenario", str(NOMINAL)], k_mujoco, args.repeats)),
        ("mobile", "mujoco", measure([str(mobile), "--backend", "mujoco", "--model", arena], k_mujoco,
                                     args.repeats)),
    ]
    print(f"{'run':<18} {'backend':<8} {'periods':>8} {'episode s':>10} {'periods/s':>12}"
          f"   (median of {args.repeats}, one CPU)")
    for name, backend, r in rows:
        print(f"{name:<18} {backend:<8} {r['periods']:>8} {r['episode']:>10.5f} {r['rate']:>12,.0f}")
    sim, mj, mob = rows[0][2], rows[1][2], rows[2][2]
    print(f"conveyor nominal: sim / mujoco = {sim['rate'] / mj['rate']:,.0f}x in periods/s; mujoco runs "
          f"{mj['rate'] * 0.002:.1f}x real time at the 2 ms period")
    print(f"mobile: mujoco runs {mob['rate'] * 0.02:.0f}x real time at the 20 ms period")
    return 0


if __name__ == "__main__":
    sys.exit(main())
