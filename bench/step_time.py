"""ns per step of the generated conveyor controller vs the handwritten one (not a test).

    .venv/bin/python bench/step_time.py [--seconds 0.5] [--reps 9] [--quick]

Both controllers are compiled with the same flags (the strict ones and -O2) into one
harness (bench/c/). Each is taken as its own main() binds it: the harness stands in for
rt_main and receives the rt_controller_t and the instance, so it calls reset and step
through the runtime's interface (double arrays, rt_step_info_t) exactly as rt_main does,
and names no generated function (a rename inside the generated code cannot break it).
The input is the receptor readings recorded from the nominal scenario; each measurement is
whole passes (reset + every period until the halt), the two alternate, and the figure is
the median of --reps measurements. The run is checked first: both must take every step
and end on the recorded outputs. Also prints the state's size and the -Os text sizes.
Target: generated / handwritten <= 1.00 of the medians. --quick: one short measurement
each, to show that the bench still builds and runs (the suite runs it).
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reactc.facts import strict_cflags  # noqa: E402
from reactc.resources import eigen_include  # noqa: E402

SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
HANDWRITTEN = ROOT / "examples" / "conveyor" / "handwritten.c"
SCENARIO = ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml"
CFLAGS = [*strict_cflags(), "-O2"]  # runtime/strict.mk, as every build
TARGET = 1.00


def sh(*cmd: str, cwd: Path | None = None) -> str:
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
    if done.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{done.stdout}{done.stderr}")
    return done.stdout


def text_size(obj: Path) -> int:
    return int(sh("size", str(obj)).splitlines()[1].split()[0])


def harness(gen: Path, exe: Path) -> None:
    """The step harness with both controllers, each through its own main()."""
    c_dir, rt = ROOT / "bench" / "c", ROOT / "runtime"
    objs = []
    for which, source, where in (("generated", "main.c", gen), ("handwritten", "handwritten.c", HANDWRITTEN.parent)):
        obj = exe.with_name(f"{which}.o")
        sh("gcc", *CFLAGS, f"-I{c_dir}", f"-I{where}", f"-I{rt / 'include'}", f"-DBENCH_WHICH={which}",
           f'-DBENCH_SOURCE="{source}"', "-c", str(c_dir / "adopt.c"), "-o", str(obj))
        objs.append(str(obj))
    sh("gcc", *CFLAGS, f"-I{c_dir}", f"-I{gen}", f"-I{rt / 'include'}", str(c_dir / "step_bench.c"), *objs,
       str(gen / "conveyor_grasp.c"), f"-L{rt / 'build'}", "-lreactc_rt", "-lreactc_sim", "-lstdc++", "-lm",
       "-o", str(exe))


def inputs_file(exe: Path, gen: Path, t: Path) -> tuple[Path, int]:
    """The nominal run's receptor readings, its initial and final outputs, in the columns the
    generated controller declares (step_bench --columns)."""
    receptors, outputs = (line.split() for line in sh(str(exe), "--columns").splitlines())
    trace, report = t / "nominal.csv", t / "nominal.json"
    subprocess.run([str(gen / "conveyor_grasp"), "--backend", "sim", "--scenario", str(SCENARIO),
                    "--trace", str(trace), "--report", str(report)], capture_output=True, check=True)
    with open(trace, newline="") as f:
        rows = list(csv.DictReader(f))
    scenario = json.loads(report.read_text())["scenario"]
    # the sim's initial effector values: an axis's `E.init.C`, a scalar's `E.init`, the belt 0
    init = [float(scenario.get(f"{c.partition('.')[0]}.init{'.' + c.partition('.')[2] if '.' in c else ''}", 0.0))
            for c in outputs]
    final = [float(rows[-1][c]) for c in outputs]
    lines = [f"{len(rows)} {len(receptors)} {len(outputs)}", " ".join(map(repr, init)), " ".join(map(repr, final))]
    lines += [" ".join(r[c] for c in receptors) for r in rows]
    path = t / "inputs.txt"
    path.write_text("\n".join(lines) + "\n")
    return path, len(rows)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=0.5, help="time per measurement")
    ap.add_argument("--reps", type=int, default=9, help="measurements per controller (median)")
    ap.add_argument("--quick", action="store_true", help="one short measurement each: the bench still works")
    args = ap.parse_args()
    seconds, reps = (0.01, 1) if args.quick else (args.seconds, args.reps)

    sh("make", "-s", "-C", str(ROOT / "runtime"), f"EIGEN_INC={eigen_include() or ''}")
    with tempfile.TemporaryDirectory(prefix="step-bench-") as tmp:
        t = Path(tmp)
        gen = t / "gen"
        sh(sys.executable, "-m", "reactc", "build", str(SPEC), "-o", str(gen), "-q")
        exe = t / "step_bench"
        harness(gen, exe)
        inputs, periods = inputs_file(exe, gen, t)
        res = {p[0]: p[1:] for p in (line.split() for line in sh(str(exe), str(inputs), str(seconds),
                                                                   str(reps)).splitlines())}
        os_obj = t / "conveyor_grasp_Os.o"
        sh("gcc", "-std=c99", "-Os", "-c", str(gen / "conveyor_grasp.c"), "-o", str(os_obj))
        hw_obj = t / "handwritten_Os.o"
        sh("gcc", "-std=c99", "-Os", "-Dmain=hw_main", f"-I{ROOT / 'runtime' / 'include'}", "-c",
           str(HANDWRITTEN), "-o", str(hw_obj))
        sizes = text_size(os_obj), text_size(hw_obj)
    state = json.loads(sh(sys.executable, "-m", "reactc", "size", "--json", str(SPEC)))["state"]

    g, h = float(res["generated"][0]), float(res["handwritten"][0])
    print(f"step time, conveyor controller, nominal scenario's receptor readings ({periods} periods per pass)")
    print("method: both controllers in one harness, the strict flags and -O2, called through the")
    print("        rt_controller_t their own main() hands to rt_main, no backend, no trace; whole")
    print(f"        passes (reset + {periods} steps), alternating, median of {reps} measurements of ~{seconds} s each")
    for name in ("generated", "handwritten"):
        med, lo, hi, n = res[name]
        print(f"  {name:<12} {float(med):8.2f} ns/step   (min {float(lo):.2f}, max {float(hi):.2f}; {n} steps each)")
    gmin, hmin = float(res["generated"][1]), float(res["handwritten"][1])
    print(f"  ratio generated/handwritten: {g / h:.3f} of the medians, {gmin / hmin:.3f} of the minima"
          f"   (target <= {TARGET:.2f}: {'met' if g / h <= TARGET else 'MISSED'})")
    print(f"state (reactc size): {state} bytes   (target <= 256: {'met' if state <= 256 else 'MISSED'})")
    print(f"text size at -Os: generated conveyor_grasp.o {sizes[0]} bytes (all of the controller:"
          f" reset, step, set_param, names); handwritten.c (main renamed) {sizes[1]} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
