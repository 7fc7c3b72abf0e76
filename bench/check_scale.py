"""How `reactc check` scales with the number of subspaces: bit patterns and real intervals.

    .venv/bin/python bench/check_scale.py [--runs 5] [--sizes 10,100,1000] [--real float]
                                          [--against DIR] [--keep DIR] [--quick]

For n = 10, 100, 1000 subspaces, two families of generated specs, each subspace but the
neutral one naming its own corrective reaction:
  bits   b = ceil(log2 n) bools, `virtual v = bits(G1..Gb)`, subspace i is `v == i`
         (i < n), plus `rest: otherwise` for the 2^b - n patterns left (enumerated)
  real   one real receptor x and cuts a_1 < ... < a_{n-1}: `x < a_1`,
         `a_i <= x and x < a_{i+1}`, ..., `x >= a_{n-1}` (decided by interval sweeps)
  sum    two real receptors x, y and the same cuts of x + y (decided by z3's floating
         point, after the candidate readings); n <= 100 only: at 1000 the overlap query
         exceeds the default resource limit
Prints the median wall-clock time of `reactc check` in a fresh process (interpreter start
included) and of the check alone (in a process of its own, after one warm-up), plus the
conveyor example. --against DIR times another checkout's reactc on the same specs in the
same run, and prints the ratio of this tree's time to it. --quick: n = 10 only, one run
(what the test suite runs, so that the bench does not rot).
Targets: conveyor < 0.5 s wall; n = 1000 real intervals < 2 s wall. The verdicts are
printed; the exit code is 0 whenever the bench ran.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONVEYOR = ROOT / "examples" / "conveyor" / "conveyor.react"
TARGETS = {("conveyor", 0): 0.5, ("real", 1000): 2.0}


def _spec(name: str, decls: list[str], rules: list[str], reactions: list[str]) -> str:
    return "\n".join([f"controller {name}", "period 2 ms", "effector m", *decls,
                      "task go {", "  partition {", *rules, "  }",
                      "  main reaction run { step { m += dt } }", *reactions, "}", ""])


def bits_spec(n: int) -> str:
    b = max(1, math.ceil(math.log2(n)))
    names = [f"G{i + 1}" for i in range(b)]
    decls = [f"receptor {g} : bool" for g in names] + [f"virtual v = bits({', '.join(names)})"]
    rules = [f"    S{i}: v == 0b{i:0{b}b} -> {'continue' if i == 0 else f'R{i}'}" for i in range(n)]
    reactions = [f"  reaction R{i} {{ step {{ m += {i} * dt }} }}" for i in range(1, n)]
    if n < 2 ** b:
        rules.append("    rest: otherwise -> Rrest")
        reactions.append("  reaction Rrest { step { m = 0 } } then halt error \"unknown pattern\"")
    return _spec(f"bits{n}", decls, rules, reactions)


def real_spec(n: int) -> str:
    cuts = [round(0.01 * (i + 1), 2) for i in range(n - 1)]  # a_1 .. a_{n-1}
    rules = [f"    S0: x < {cuts[0]} -> continue"]
    rules += [f"    S{i}: {cuts[i - 1]} <= x and x < {cuts[i]} -> R{i}" for i in range(1, n - 1)]
    rules.append(f"    S{n - 1}: x >= {cuts[-1]} -> R{n - 1}")
    reactions = [f"  reaction R{i} {{ step {{ m += {i} * dt }} }}" for i in range(1, n)]
    return _spec(f"real{n}", ["receptor x : real"], rules, reactions)


def sum_spec(n: int) -> str:
    cuts = [round(0.01 * (i + 1), 2) for i in range(n - 1)]
    rules = [f"    S0: x + y < {cuts[0]} -> continue"]
    rules += [f"    S{i}: {cuts[i - 1]} <= x + y and x + y < {cuts[i]} -> R{i}" for i in range(1, n - 1)]
    rules.append(f"    S{n - 1}: x + y >= {cuts[-1]} -> R{n - 1}")
    rules.append("    rest: otherwise -> R1")  # x + y is NaN for x = inf, y = -inf
    reactions = [f"  reaction R{i} {{ step {{ m += {i} * dt }} }}" for i in range(1, n)]
    return _spec(f"sum{n}", ["receptor x : real", "receptor y : real"], rules, reactions)


def env_for(tree: Path) -> dict[str, str]:
    """The environment that runs the reactc of the checkout `tree`."""
    return dict(os.environ, PYTHONPATH=str(tree))


def wall(path: Path, runs: int, tree: Path, real: str) -> tuple[float, int]:
    times, code = [], 0
    for _ in range(runs):
        t = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "reactc", "check", "-q", str(path), *real_flag(real, tree)],
                              capture_output=True, text=True, env=env_for(tree))
        times.append(time.perf_counter() - t)
        code = done.returncode
        if code != 0:
            sys.stderr.write(done.stderr[:2000])
    return statistics.median(times), code


def real_flag(real: str, tree: Path) -> list[str]:
    return [] if real == "double" else ["--real", real]


_TIMER = """
import statistics, sys, time
from reactc.driver import front_end
path, runs, real = sys.argv[1], int(sys.argv[2]), sys.argv[3]
check = (lambda: front_end(path)) if real == "double" else (lambda: front_end(path, real))
check()  # warm: grammar built, z3 imported
times = []
for _ in range(runs):
    t = time.perf_counter()
    fe = check()
    times.append(time.perf_counter() - t)
    assert fe.model is not None and not fe.diags.items, [d.message for d in fe.diags.items][:5]
print(statistics.median(times))
"""


def in_process(path: Path, runs: int, tree: Path, real: str) -> float:
    """The check alone, timed inside a process of the tree's reactc."""
    done = subprocess.run([sys.executable, "-c", _TIMER, str(path), str(runs), real], capture_output=True,
                          text=True, env=env_for(tree))
    if done.returncode != 0:
        sys.stderr.write(done.stderr[-2000:])
        return math.nan
    return float(done.stdout.strip())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--sizes", default="10,100,1000")
    ap.add_argument("--real", choices=["double", "float"], default="double")
    ap.add_argument("--against", type=Path, metavar="DIR", help="another checkout to time side by side")
    ap.add_argument("--keep", type=Path, help="write the generated specs here")
    ap.add_argument("--quick", action="store_true", help="n = 10, one run (the test suite's)")
    args = ap.parse_args()
    if args.quick:
        args.runs, args.sizes = 1, "10"
    sizes = [int(s) for s in args.sizes.split(",")]
    work = Path(tempfile.mkdtemp(prefix="reactc-bench-"))
    cases = [("conveyor", 0, CONVEYOR)]
    for family, make in (("bits", bits_spec), ("real", real_spec), ("sum", sum_spec)):
        for n in (m for m in sizes if family != "sum" or m <= 100):
            p = work / f"{family}_{n}.react"
            p.write_text(make(n))
            cases.append((family, n, p))
    trees = [("this", ROOT)] + ([("against", args.against.resolve())] if args.against else [])
    print(f"reactc check --real {args.real}, median of {args.runs} runs; "
          + ", ".join(f"{name}: {tree}" for name, tree in trees))
    head = f"{'spec':<10} {'n':>5} {'lines':>6} {'wall s':>8} {'in-proc s':>10}"
    if args.against:
        head += f" {'against wall':>13} {'in-proc':>8} {'ratio':>6}"
    print(head + f" {'target':>8}")
    for family, n, p in cases:
        w, code = wall(p, args.runs, ROOT, args.real)
        ip = in_process(p, args.runs, ROOT, args.real)
        target = TARGETS.get((family, n))
        verdict = "" if target is None else (f"< {target}" + (" ok" if w < target else " MISSED"))
        lines = p.read_text().count("\n")
        row = f"{family:<10} {n or '':>5} {lines:>6} {w:>8.3f} {ip:>10.3f}"
        if args.against:
            bw, _ = wall(p, args.runs, args.against.resolve(), args.real)
            bip = in_process(p, args.runs, args.against.resolve(), args.real)
            row += f" {bw:>13.3f} {bip:>8.3f} {ip / bip if bip else math.nan:>6.2f}"
        status = "" if code == 0 else f"  (exit {code})"
        print(f"{row} {verdict:>8}{status}")
    if args.keep:
        args.keep.mkdir(parents=True, exist_ok=True)
        for _, _, p in cases[1:]:
            shutil.copy(p, args.keep / p.name)
    shutil.rmtree(work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
