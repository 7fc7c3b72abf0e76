"""ns per step of the generated conveyor controller vs the handwritten one (not a test).

Both controllers are compiled with the same flags (-O2) into one harness (bench/c/) and
called through the same runtime step interface (double arrays, rt_step_info_t) on the
receptor readings recorded from the nominal scenario, in whole passes (reset + every
period until the halt), alternating, median of the repetitions. Also prints
sizeof(conveyor_grasp_state) and the -Os text size of the generated controller.

    .venv/bin/python bench/step_time.py [--seconds 0.5] [--reps 7]
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reactc.facts import strict_cflags  # noqa: E402
from reactc.resources import eigen_include  # noqa: E402

SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
SCENARIO = ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml"
RECEPTORS = ["G1", "G2", "G3", "G4"]
OUTPUTS = ["conveyor", "robot.x", "robot.y", "robot.z", "robot.a", "robot.b", "robot.c", "gripper"]
CFLAGS = [*strict_cflags(), "-O2"]  # runtime/strict.mk, as every build


def sh(*cmd: str, cwd: Path | None = None) -> str:
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
    if done.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{done.stdout}{done.stderr}")
    return done.stdout


def initial_outputs() -> list[float]:
    """The sim's initial effector values for the nominal scenario (belt at 0)."""
    sc = tomllib.loads(SCENARIO.read_text())
    flat = {f"{a}.{b}": v for a, t in sc.items() for b, v in (t.items() if isinstance(t, dict) else [])}

    def get(key: str, default: float = 0.0) -> float:
        node: object = sc
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                return flat.get(key, default)
            node = node[part]
        return float(node)  # type: ignore[arg-type]

    return [0.0] + [get(f"robot.init.{k}") for k in "xyzabc"] + [get("gripper.init")]


def text_size(obj: Path) -> int:
    line = sh("size", str(obj)).splitlines()[1].split()
    return int(line[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=0.5, help="time per measurement")
    ap.add_argument("--reps", type=int, default=9, help="measurements per controller (median)")
    args = ap.parse_args()

    sh("make", "-s", "-C", str(ROOT / "runtime"), f"EIGEN_INC={eigen_include() or ''}")
    with tempfile.TemporaryDirectory(prefix="step-bench-") as tmp:
        t = Path(tmp)
        gen = t / "gen"
        sh(sys.executable, "-m", "reactc", "build", str(SPEC), "-o", str(gen), "-q")
        trace = t / "nominal.csv"
        subprocess.run([str(gen / "conveyor_grasp"), "--backend", "sim", "--scenario", str(SCENARIO),
                        "--trace", str(trace)], capture_output=True, check=True)
        with open(trace, newline="") as f:
            rows = list(csv.DictReader(f))
        init = initial_outputs()
        final = [float(rows[-1][c]) for c in OUTPUTS]
        lines = [f"{len(rows)} {len(RECEPTORS)} {len(OUTPUTS)}", " ".join(map(repr, init)),
                 " ".join(map(repr, final))]
        lines += [" ".join(r[c] for c in RECEPTORS) for r in rows]
        inputs = t / "inputs.txt"
        inputs.write_text("\n".join(lines) + "\n")

        c_dir, rt = ROOT / "bench" / "c", ROOT / "runtime"
        exe = t / "step_bench"
        sh("gcc", *CFLAGS, f"-I{c_dir}", f"-I{gen}", f"-I{rt / 'include'}", f"-I{ROOT / 'examples' / 'conveyor'}",
           str(c_dir / "step_bench.c"), str(c_dir / "gen_ctl.c"), str(gen / "conveyor_grasp.c"),
           str(c_dir / "hw_ctl.c"), f"-L{rt / 'build'}", "-lreactc_rt", "-lreactc_sim", "-lstdc++", "-lm",
           "-o", str(exe))
        out = sh(str(exe), str(inputs), str(args.seconds), str(args.reps))
        res = {p[0]: p[1:] for p in (line.split() for line in out.splitlines())}

        os_obj = t / "conveyor_grasp_Os.o"
        sh("gcc", "-std=c99", "-Os", "-c", str(gen / "conveyor_grasp.c"), "-o", str(os_obj))
        hw_obj = t / "handwritten_Os.o"
        sh("gcc", "-std=c99", "-Os", "-Dmain=hw_main", f"-I{rt / 'include'}", "-c",
           str(ROOT / "examples" / "conveyor" / "handwritten.c"), "-o", str(hw_obj))
        sizes = text_size(os_obj), text_size(hw_obj)

    g, h = float(res["generated"][0]), float(res["handwritten"][0])
    print(f"step time, conveyor controller, nominal scenario's receptor readings ({len(rows)} periods per pass)")
    print("method: both controllers in one harness, gcc -std=c99 -O2, called through the runtime's")
    print("        step interface (rt_controller_t.step: double arrays + rt_step_info_t) as rt_main calls")
    print(f"        them, no backend, no trace; whole passes (reset + {len(rows)} steps), alternating,")
    print(f"        median of {args.reps} measurements of ~{args.seconds} s each")
    for name in ("generated", "handwritten"):
        med, lo, hi, n = res[name]
        print(f"  {name:<12} {float(med):8.2f} ns/step   (min {float(lo):.2f}, max {float(hi):.2f}; {n} steps each)")
    gmin, hmin = float(res["generated"][1]), float(res["handwritten"][1])
    print(f"  ratio generated/handwritten: {g / h:.3f} of the medians, {gmin / hmin:.3f} of the minima"
          f"   (target <= 1.10: {'met' if g / h <= 1.10 else 'MISSED'})")
    size = int(res["state_size"][0])
    print(f"sizeof(conveyor_grasp_state) = {size} bytes   (target <= 256: {'met' if size <= 256 else 'MISSED'});"
          f" handwritten conveyor_state_t = {res['state_size'][1]} bytes")
    print(f"text size at -Os: generated conveyor_grasp.o {sizes[0]} bytes (all of the controller:"
          f" reset, step, set_param, names); handwritten.c (main renamed) {sizes[1]} bytes")


if __name__ == "__main__":
    main()
