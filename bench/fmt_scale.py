"""How `reactc fmt` scales with the length of one line, beside `reactc check` on the same spec.

    .venv/bin/python bench/fmt_scale.py [--runs 3] [--sizes 1000,2000,4000,8000] [--quick]

For n statements written on one line (`step { e += 0; e += 1; ... }`, a one-line block,
which fmt keeps on one line) and, for comparison, the same n statements one to a line, it
prints the median time of format_source and of the front end (parse and check) in this
process, their ratio, and fmt's time per statement. A time linear in the line's length
keeps the time per statement flat: its ratio between the largest and the smallest n is
about 1, where a quadratic one makes it n_max / n_min (fmt was quadratic: 8,000 statements
on one line took 10 s, where check took 1.4 s). Target: that ratio below 2 for either
layout. fmt parses three times (for the diagnostics, with every token kept, and its output
again, to prove that it kept the tokens), so about 3x check is its floor.
--quick runs two small sizes once, to show that the bench still works (the suite runs it).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

TARGET_GROWTH = 2.0  # time per statement, largest n over smallest


def spec(n: int, one_line: bool) -> str:
    stmts = [f"e += {i}" for i in range(n)]
    body = "{ " + "; ".join(stmts) + " }" if one_line else "{\n" + "".join(f"      {s}\n" for s in stmts) + "    }"
    return (f"controller long{n}\nperiod 1 ms\neffector e\ntask t {{\n"
            f"  main reaction m {{\n    step {body}\n  }}\n}}\n")


def median_time(fn, runs: int) -> float:
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--sizes", default="1000,2000,4000,8000")
    ap.add_argument("--quick", action="store_true", help="two small sizes, one run: the bench still works")
    args = ap.parse_args()
    sizes = [100, 200] if args.quick else [int(s) for s in args.sizes.split(",")]
    runs = 1 if args.quick else args.runs

    from reactc.driver import front_end
    from reactc.fmt import format_source

    format_source(spec(10, True))  # warm: both grammars built
    work = Path(tempfile.mkdtemp(prefix="reactc-bench-"))
    print(f"fmt and check in this process, median of {runs} run{'s' if runs != 1 else ''}")
    print(f"{'layout':<10} {'n':>6} {'fmt s':>8} {'check s':>8} {'fmt/check':>10} {'fmt us/stmt':>12}")
    missed = 0
    for one_line in (True, False):
        layout = "one line" if one_line else "lines"
        per_stmt = []
        for n in sizes:
            text = spec(n, one_line)
            path = work / f"long{n}.react"
            path.write_text(text)
            out = format_source(text)
            if format_source(out) != out:
                print(f"fmt is not idempotent on {n} statements", file=sys.stderr)
                return 1
            t_fmt = median_time(lambda: format_source(text), runs)
            t_check = median_time(lambda: front_end(str(path)), runs)
            per_stmt.append(t_fmt / n)
            print(f"{layout:<10} {n:>6} {t_fmt:>8.3f} {t_check:>8.3f} {t_fmt / t_check:>10.2f} {1e6 * t_fmt / n:>12.1f}")
        growth = per_stmt[-1] / per_stmt[0]
        ok = growth < TARGET_GROWTH
        missed += not ok
        print(f"{layout}: time per statement at n = {sizes[-1]} over n = {sizes[0]}: {growth:.2f} "
              f"(linear 1, quadratic {sizes[-1] / sizes[0]:g}); target < {TARGET_GROWTH:g} {'ok' if ok else 'MISSED'}")
    for p in work.iterdir():
        p.unlink()
    work.rmdir()
    return 1 if missed and not args.quick else 0


if __name__ == "__main__":
    sys.exit(main())
