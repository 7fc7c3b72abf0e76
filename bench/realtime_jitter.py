"""How late the --realtime loop wakes up on this machine, and how often a period overruns.

    .venv/bin/python bench/realtime_jitter.py [--periods 2000] [--period-ms 2] [--runs 3]
                                              [--priority N] [--cpu K] [--quick]

Builds a one-receptor controller (`reactc build`) with the given period, replays an input
of --periods rows through it with --realtime, and prints the wake-up lateness (median,
p99, max, in us) and the overruns that the binary's report gives, per run and as medians
over the runs. These figures are the machine's, not reactc's: they grow with its load,
which is why no test asserts them (tests/runtime/test_realtime.py checks the accounting on
a simulated clock instead). --priority and --cpu are passed on (SCHED_FIFO needs the
privilege). --quick: 50 periods, one run, to show that the bench still works.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def spec(period_ms: float) -> str:
    return (f"controller tick\nperiod {period_ms:g} ms\neffector out\nreceptor x : real\n"
            "task run until x > 1e300 {\n  main reaction go { repeat { out = x } }\n}\n")


def reactc_command() -> list[str]:
    script = Path(sys.executable).with_name("reactc")
    return [str(script)] if script.exists() else [sys.executable, "-m", "reactc"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--periods", type=int, default=2000)
    ap.add_argument("--period-ms", type=float, default=2.0)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--priority", type=int)
    ap.add_argument("--cpu", type=int)
    ap.add_argument("--quick", action="store_true", help="50 periods, one run: the bench still works")
    args = ap.parse_args()
    periods, runs = (50, 1) if args.quick else (args.periods, args.runs)
    if not sys.platform.startswith("linux"):
        print("--realtime needs Linux; nothing measured")
        return 0
    with tempfile.TemporaryDirectory(prefix="reactc-bench-") as tmp:
        work = Path(tmp)
        (work / "tick.react").write_text(spec(args.period_ms))
        built = subprocess.run([*reactc_command(), "build", "-q", str(work / "tick.react"), "-o", str(work / "out")],
                               capture_output=True, text=True)
        if built.returncode != 0:
            sys.stderr.write(built.stdout + built.stderr)
            return 1
        dt = args.period_ms / 1000
        (work / "in.csv").write_text("t,x\n" + "".join(f"{k * dt!r},0\n" for k in range(periods)))
        cmd = [str(work / "out" / "tick"), "--backend", "replay", "--input", str(work / "in.csv"), "--realtime",
               "--report", str(work / "report.json")]
        if args.priority is not None:
            cmd += ["--priority", str(args.priority)]
        if args.cpu is not None:
            cmd += ["--cpu", str(args.cpu)]
        print(f"--realtime, {periods} periods of {args.period_ms:g} ms, {runs} run{'s' if runs != 1 else ''}")
        print(f"{'run':>4} {'median us':>10} {'p99 us':>8} {'max us':>8} {'overruns':>9} {'dropped':>8}")
        rows = []
        for k in range(runs):
            done = subprocess.run(cmd, capture_output=True, text=True)
            if done.returncode not in (0, 4):  # 4: the input ran out, as it should
                sys.stderr.write(done.stderr)
                return 1
            rt = json.loads((work / "report.json").read_text())["realtime"]
            j = rt["jitter_us"]
            rows.append((j["median"], j["p99"], j["max"], rt["overruns"], rt["skipped_deadlines"]))
            print(f"{k + 1:>4} {j['median']:>10g} {j['p99']:>8g} {j['max']:>8g} {rt['overruns']:>9} "
                  f"{rt['skipped_deadlines']:>8}")
        med = [statistics.median(col) for col in zip(*rows)]
        print(f"{'med':>4} {med[0]:>10g} {med[1]:>8g} {med[2]:>8g} {med[3]:>9g} {med[4]:>8g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
