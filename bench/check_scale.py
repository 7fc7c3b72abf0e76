"""How `reactc check` scales with the number of subspaces: bit patterns and real intervals.

    .venv/bin/python bench/check_scale.py [--runs 5] [--sizes 10,100,1000] [--keep DIR] [--quick]

For n = 10, 100, 1000 subspaces, two families of generated specs, each subspace but the
neutral one naming its own corrective reaction:
  bits   b = ceil(log2 n) bools, `virtual v = bits(G1..Gb)`, subspace i is `v == i`
         (i < n), plus `rest: otherwise` for the 2^b - n patterns left (enumerated)
  real   one real receptor x and cuts a_1 < ... < a_{n-1}: `x < a_1`,
         `a_i <= x and x < a_{i+1}`, ..., `x >= a_{n-1}` (decided by z3)
Prints the median wall-clock time of `reactc check` in a fresh process (interpreter start
included) and of the check alone in this process, plus the conveyor example.
Targets: conveyor < 0.5 s wall; n = 1000 real intervals < 2 s wall. The verdicts are
printed; the exit code is 0 whenever the bench ran. --quick: n = 10 once, to show that the
bench still works (the suite runs it).
"""

from __future__ import annotations

import argparse
import math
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


def reactc_command() -> list[str]:
    script = Path(sys.executable).with_name("reactc")
    return [str(script)] if script.exists() else [sys.executable, "-m", "reactc"]


def wall(path: Path, runs: int) -> float:
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        done = subprocess.run(reactc_command() + ["check", "-q", str(path)], capture_output=True, text=True)
        times.append(time.perf_counter() - t)
        if done.returncode != 0:
            sys.exit(f"reactc check {path} exited {done.returncode}:\n{done.stderr[:2000]}")
    return statistics.median(times)


def in_process(path: Path, runs: int) -> float:
    from reactc.driver import front_end

    front_end(str(path))  # warm: grammar built, z3 imported
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fe = front_end(str(path))
        _, diags, model = fe.source, fe.diags, fe.model
        times.append(time.perf_counter() - t)
        assert model is not None and not diags.items, [d.message for d in diags.items][:5]
    return statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--sizes", default="10,100,1000")
    ap.add_argument("--keep", type=Path, help="write the generated specs here")
    ap.add_argument("--quick", action="store_true", help="n = 10, one run: the bench still works")
    args = ap.parse_args()
    if args.quick:
        args.sizes, args.runs = "10", 1
    sizes = [int(s) for s in args.sizes.split(",")]
    work = Path(tempfile.mkdtemp(prefix="reactc-bench-"))
    cases = [("conveyor", 0, CONVEYOR)]
    for family, make in (("bits", bits_spec), ("real", real_spec)):
        for n in sizes:
            p = work / f"{family}_{n}.react"
            p.write_text(make(n))
            cases.append((family, n, p))
    print(f"reactc check, median of {args.runs} runs ({' '.join(reactc_command())})")
    print(f"{'spec':<10} {'n':>5} {'lines':>6} {'wall s':>8} {'in-proc s':>10} {'target':>8}")
    for family, n, p in cases:
        w = wall(p, args.runs)
        ip = in_process(p, args.runs)
        target = TARGETS.get((family, n))
        verdict = "" if target is None else (f"< {target}" + (" ok" if w < target else " MISSED"))
        lines = p.read_text().count("\n")
        print(f"{family:<10} {n or '':>5} {lines:>6} {w:>8.3f} {ip:>10.3f} {verdict:>8}")
    if args.keep:
        args.keep.mkdir(parents=True, exist_ok=True)
        for _, _, p in cases[1:]:
            shutil.copy(p, args.keep / p.name)
    shutil.rmtree(work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
