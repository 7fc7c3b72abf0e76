"""How `reactc compile` scales with the size of the spec (not a test): generated specs with
10 / 100 / 1,000 subspaces and reactions, half over bits of bool receptors (switch) and
half over real intervals (decision tree); wall clock of the command, median of 3.

    .venv/bin/python bench/compile_scale.py [--sizes 10 100 1000] [--profile N] [--quick]

--quick: n = 10 once, to show that the bench still works (the suite runs it).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET_S = 3.0


def spec(n: int) -> str:
    """A controller with n subspaces (and n corrective reactions) in two tasks."""
    n_bits = n // 2
    n_real = n - n_bits
    width = max(1, (n_bits - 1).bit_length())
    lines = [f"// generated: {n} subspaces and reactions", f"controller scale{n}", "period 1 ms",
             "param gain = 0.5", "effector out { x y }"]
    lines += [f"receptor b{i} : bool" for i in range(width)]
    lines += ["receptor d : real [0 .. 1000]", f"virtual v = bits({', '.join(f'b{i}' for i in range(width))})"]
    # task 1: a bits partition, one subspace per value (the ones past n_bits go to the last)
    lines += ["task bits_task {", "  partition {", "    s0: v == 0 -> continue"]
    for j in range(1, n_bits):
        pred = f"v == {j}" if j < n_bits - 1 else f"v >= {j}"
        lines.append(f"    s{j}: {pred} -> r{j}")
    if n_bits == 1:
        lines[-1] = "    s0: v >= 0 -> continue"
    lines += ["  }", "  main reaction go { steps 100 { out.x += gain * dt } }"]
    lines += [f"  reaction r{j} {{ step {{ out.y += {j} * dt }} }}" for j in range(1, n_bits)]
    lines += ["}"]
    # task 2: real intervals [k, k+1)
    lines += ["task real_task {", "  partition {", "    i0: d < 1 -> continue"]
    for j in range(1, n_real):
        pred = f"d >= {j} and d < {j + 1}" if j < n_real - 1 else f"d >= {j}"
        lines.append(f"    i{j}: {pred} -> q{j}")
    if n_real == 1:
        lines[-1] = "    i0: d >= 0 -> continue"
    lines += ["  }", "  main reaction go2 { steps 100 { out.x -= gain * dt } }"]
    lines += [f"  reaction q{j} {{ step {{ out.y -= {j} * dt }} }}" for j in range(1, n_real)]
    lines += ["}"]
    return "\n".join(lines) + "\n"


def time_compile(path: Path, out: Path) -> float:
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "reactc", "compile", str(path), "-o", str(out)],
                          capture_output=True, text=True)
    t1 = time.perf_counter()
    if done.returncode != 0:
        sys.exit(f"compile of {path} failed:\n{done.stderr[:3000]}")
    return t1 - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000])
    ap.add_argument("--profile", type=int, metavar="N", help="also cProfile the compile of size N")
    ap.add_argument("--quick", action="store_true", help="n = 10, one run: the bench still works")
    args = ap.parse_args()
    runs = 1 if args.quick else 3
    if args.quick:
        args.sizes = [10]
    with tempfile.TemporaryDirectory(prefix="compile-scale-") as tmp:
        t = Path(tmp)
        rows = []
        for n in args.sizes:
            path = t / f"scale{n}.react"
            path.write_text(spec(n))
            times = [time_compile(path, t / f"out{n}") for _ in range(runs)]
            c_lines = sum(1 for _ in (t / f"out{n}" / f"scale{n}.c").open())
            rows.append((n, len(path.read_text().splitlines()), c_lines, statistics.median(times), min(times)))
        print(f"{'subspaces':>10} {'spec lines':>11} {'C lines':>9} {'median s':>9} {'min s':>7}")
        for n, sl, cl, med, lo in rows:
            print(f"{n:>10} {sl:>11} {cl:>9} {med:>9.3f} {lo:>7.3f}")
        print(f"target < {TARGET_S} s at the largest size: {'met' if rows[-1][3] < TARGET_S else 'MISSED'}"
              f" ({rows[-1][3]:.3f} s)")
        if args.profile:
            path = t / f"scale{args.profile}.react"
            path.write_text(spec(args.profile))
            prof = t / "prof.out"
            subprocess.run([sys.executable, "-m", "cProfile", "-o", str(prof), "-m", "reactc", "compile",
                            str(path), "-o", str(t / "prof")], check=True, capture_output=True)
            import pstats

            pstats.Stats(str(prof)).sort_stats("cumulative").print_stats(25)


if __name__ == "__main__":
    main()
