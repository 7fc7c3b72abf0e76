"""What `reactc` costs to start: `reactc --version` and `reactc check` of the conveyor.

    .venv/bin/python bench/startup.py [--runs 10] [--against DIR] [--quick]

Each command runs in a fresh process, --runs times after one run that warms the disk, the
modules' bytecode (__pycache__, even under PYTHONDONTWRITEBYTECODE) and the grammar's cache (the reactc cache: REACTC_CACHE, as a user's is); the medians of its
wall time and of its CPU time (user + system: what the process cost, whatever else the
machine was doing) are printed. Beside them: the interpreter alone (`python -c pass`, the floor no command goes
under), the check of the conveyor alone, in this process, warm (the work that is not
start-up), and what is left of the wall time when that check is taken away (the import
and start-up cost). One `python -X importtime` run of the check then lists the packages
that cost most to import, by their cumulative time. --against DIR times another checkout's
reactc beside this one (`python -m reactc` on each one's PYTHONPATH, their runs in turn).

Targets (issue 26 item 3): `reactc --version` < 0.05 s wall; `reactc check conveyor` <
0.1 s wall. The verdicts are printed; the exit code is 0 whenever the bench ran. --quick:
two runs each, to show that the bench still works (the suite runs it).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONVEYOR = ROOT / "examples" / "conveyor" / "conveyor.react"
TARGETS = {"version": 0.05, "check": 0.1}
# The children may write their bytecode (the warm-up run does), as an installed reactc has
# it: a process that compiles every module from source measures the compiler, not reactc.
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def reactc() -> list[str]:
    """How a user starts reactc: the console script beside this interpreter, else -m."""
    script = shutil.which("reactc", path=str(Path(sys.executable).parent))
    return [script] if script else [sys.executable, "-m", "reactc"]


def once(argv: list[str], env: dict[str, str], cwd: Path = ROOT) -> tuple[float, float]:
    """The wall time and CPU time (user + system) of one run of `argv` in a fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, cwd=cwd, env=env)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"{' '.join(argv)} exited {done.returncode}:\n{done.stderr}")
    return elapsed, after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime


def timed(argv: list[str], runs: int, env: dict[str, str] = ENV) -> tuple[float, float]:
    """The median wall time and CPU time of `argv` over `runs` fresh processes, after one
    warm-up run. On an idle machine the two are close; on a busy one the wall time grows
    with the wait for a core, and the CPU time says what the process itself cost."""
    once(argv, env)
    figures = [once(argv, env) for _ in range(runs)]
    return statistics.median(f[0] for f in figures), statistics.median(f[1] for f in figures)


def side_by_side(argv: list[str], checkouts: list[Path], runs: int) -> list[tuple[float, float]]:
    """`timed` for each checkout's reactc, their runs taken in turn, so that all see the same
    load: each run in its checkout, on its PYTHONPATH (`python -m` looks in the current
    directory first)."""
    envs = [{**ENV, "PYTHONPATH": str(d)} for d in checkouts]
    for env, d in zip(envs, checkouts):
        once(argv, env, d)
    figures: list[list[tuple[float, float]]] = [[] for _ in envs]
    for _ in range(runs):
        for k, (env, d) in enumerate(zip(envs, checkouts)):
            figures[k].append(once(argv, env, d))
    return [(statistics.median(f[0] for f in fs), statistics.median(f[1] for f in fs)) for fs in figures]


def in_process(runs: int) -> tuple[float, float]:
    """The median wall and CPU time of the conveyor's front end in this process, imports and
    grammar warm: the check's own work, which is not start-up."""
    from reactc.driver import front_end  # imported here: the bench's own start is not measured

    front_end(str(CONVEYOR))
    walls, cpus = [], []
    for _ in range(runs):
        start, cpu = time.perf_counter(), time.process_time()
        fe = front_end(str(CONVEYOR))
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
        assert fe.model is not None
    return statistics.median(walls), statistics.median(cpus)


def heaviest_imports(argv: list[str], top: int) -> list[tuple[str, float]]:
    """The top-level packages of one `python -X importtime` run of argv, by cumulative time."""
    done = subprocess.run([sys.executable, "-X", "importtime", *argv], capture_output=True, text=True, cwd=ROOT,
                          env=ENV)
    by_package: dict[str, float] = {}
    for line in done.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        _, cumulative, name = (part.strip() for part in line[len("import time:"):].split("|"))
        if not cumulative.isdigit():
            continue  # the header line
        # a package's own line (`lark`, not `lark.lexer`); reactc's by its modules and subpackages
        if name.count(".") == 0 or (name.startswith("reactc.") and name.count(".") == 1):
            by_package[name] = max(by_package.get(name, 0.0), int(cumulative) / 1e6)
    return sorted(by_package.items(), key=lambda kv: -kv[1])[:top]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--quick", action="store_true", help="two runs each (the suite runs this)")
    ap.add_argument("--against", metavar="DIR", help="also time the reactc of another checkout, side by side")
    args = ap.parse_args()
    runs = 2 if args.quick else args.runs
    cmd = reactc()
    env_note = f"REACTC_CACHE={os.environ['REACTC_CACHE']}" if "REACTC_CACHE" in os.environ else "default cache"
    print(f"start-up of {' '.join(Path(c).name for c in cmd)}: median of {runs} fresh processes ({env_note})")

    floor = timed([sys.executable, "-c", "pass"], runs)
    version = timed([*cmd, "--version"], runs)
    check = timed([*cmd, "check", str(CONVEYOR)], runs)
    inside = in_process(runs)

    print(f"{'what':<34} {'wall s':>8} {'cpu s':>8} {'target s':>9}  verdict (on wall; on cpu)")
    print(f"{'python -c pass (the floor)':<34} {floor[0]:>8.3f} {floor[1]:>8.3f}")
    for name, (w, c) in (("version", version), ("check", check)):
        label = "reactc --version" if name == "version" else "reactc check conveyor.react"
        target = TARGETS[name]
        verdict = "; ".join(f"{'met' if f < target else 'MISSED'} {f / target:.2f} x" for f in (w, c))
        print(f"{label:<34} {w:>8.3f} {c:>8.3f} {target:>9.3f}  {verdict}")
    print(f"{'the check alone, in-process':<34} {inside[0]:>8.3f} {inside[1]:>8.3f}")
    beyond = (check[0] - inside[0], check[1] - inside[1])
    print(f"{'start-up beyond the check':<34} {beyond[0]:>8.3f} {beyond[1]:>8.3f}  "
          f"(cpu: the interpreter {floor[1]:.3f}, reactc's imports and set-up {beyond[1] - floor[1]:.3f})")

    print("heaviest imports of `reactc check` (cumulative s, one -X importtime run):")
    for package, seconds in heaviest_imports(["-m", "reactc", "check", str(CONVEYOR)], 8):
        print(f"  {package:<28} {seconds:>8.3f}")
    if args.against:
        compare(Path(args.against).resolve(), runs)
    return 0


def compare(other: Path, runs: int) -> None:
    """Both checkouts' `python -m reactc`, each on its own PYTHONPATH, their runs in turn."""
    if not (other / "reactc" / "__init__.py").is_file():
        sys.exit(f"{other}: not a reactc checkout (no reactc/__init__.py)")
    print(f"side by side with {other} (python -m reactc, median of {runs}, runs in turn):")
    print(f"{'what':<34} {'wall s':>8} {'vs':>8} {'cpu s':>8} {'vs':>8} {'cpu ratio':>10}")
    for label, argv in (("reactc --version", ["--version"]), ("reactc check conveyor.react", ["check", str(CONVEYOR)])):
        (w, c), (w2, c2) = side_by_side([sys.executable, "-m", "reactc", *argv], [ROOT, other], runs)
        print(f"{label:<34} {w:>8.3f} {w2:>8.3f} {c:>8.3f} {c2:>8.3f} {c / c2:>10.2f}")


if __name__ == "__main__":
    sys.exit(main())
