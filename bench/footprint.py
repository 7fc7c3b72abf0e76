"""The controller's footprint (docs/embedded.md): for the conveyor (its real a double, and a
float: --real float) and the 1,000-subspace spec of bench/compile_scale.py, on the host,
cortex-m4 and cortex-m0 at -Os: text (all of it, the step's, and what reset, set_param and
step link), rodata, state and stack bytes, and on the targets (QEMU, -icount) the max and median instructions per
step over a whole replay; examples/conveyor/handwritten.c, bound to the same harness by
bench/handwritten_hx.c, is the denominator of the ratios.

    .venv/bin/python bench/footprint.py [--no-qemu] [--quick] [--targets host,cortex-m4,...]

--quick: the conveyor (double and float) and the handwritten controller only, by default on
the host only (no cross compiler, no QEMU), to show that the bench still works (the suite
runs it; with --targets cortex-m4 too, where QEMU is, as the qemu tests do).
"""

from __future__ import annotations

import argparse
import json
import random
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from compile_scale import spec as scale_spec  # noqa: E402

from reactc import embedded, targets  # noqa: E402
from reactc.compilation import Compilation, Options  # noqa: E402
from reactc.cnames import prefix_of  # noqa: E402
from reactc.driver import front_end  # noqa: E402

CONVEYOR = ROOT / "examples" / "conveyor" / "conveyor.react"
HANDWRITTEN = ROOT / "examples" / "conveyor" / "handwritten.c"
TARGETS = ["host", "cortex-m4", "cortex-m0"]


def conveyor_input(work: Path) -> tuple[Path, list[str]]:
    """The sim's nominal run, recorded on the host: the replay input and its starting pose."""
    fe = front_end(str(CONVEYOR))
    binary, _ = Compilation(fe).binary
    trace, report = work / "conveyor.csv", work / "conveyor.json"
    subprocess.run([str(binary), "--backend", "sim", "--scenario",
                    str(ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml"),
                    "--trace", str(trace), "--report", str(report)], check=True, capture_output=True)
    sc = json.loads(report.read_text())["scenario"]
    pose = [f"init.robot.{k}={float(sc[f'robot.init.{k}'])!r}" for k in "xyzabc"]
    return trace, pose + [f"init.gripper={float(sc['gripper.init'])!r}"]


def scale_input(work: Path, n: int, rows: int = 2000) -> Path:
    """Random readings for the scale spec: every bit pattern and distance, fixed seed."""
    width = max(1, (n // 2 - 1).bit_length())
    rng = random.Random(1)
    f = work / "scale.csv"
    lines = [",".join(["t"] + [f"b{i}" for i in range(width)] + ["d"])]
    for r in range(rows):
        lines.append(",".join([str(r)] + [str(rng.randint(0, 1)) for _ in range(width)]
                              + [repr(rng.uniform(0, n - n // 2 + 1))]))
    f.write_text("\n".join(lines) + "\n")
    return f


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-qemu", action="store_true", help="sizes only: no instruction counts")
    ap.add_argument("--quick", action="store_true", help="the conveyor on the host, no QEMU: the bench still works")
    ap.add_argument("--targets", help=f"comma-separated, of {', '.join(TARGETS)} (default all; --quick: host)")
    args = ap.parse_args()
    qemu = not args.no_qemu and shutil.which("qemu-system-arm") is not None
    run_targets = args.targets.split(",") if args.targets else ["host"] if args.quick else TARGETS
    if not set(run_targets) <= set(TARGETS):
        ap.error(f"--targets {args.targets}: each of {', '.join(TARGETS)}")
    specs = [("conveyor", CONVEYOR, "double"), ("conveyor-float", CONVEYOR, "float")]
    rows: list[dict] = []
    notes: list[str] = []
    with tempfile.TemporaryDirectory(prefix="footprint-") as tmp:
        work = Path(tmp)
        inputs = {"conveyor": conveyor_input(work)}
        inputs["conveyor-float"] = inputs["conveyor"]
        if not args.quick:
            scale = work / "scale1000.react"
            scale.write_text(scale_spec(1000))
            inputs["scale1000"] = (scale_input(work, 1000), [])
            specs.append(("scale1000", scale, "double"))
        for label, path, real in specs:
            fe = front_end(str(path))
            assert fe.model is not None, label
            name = prefix_of(fe.model.spec.name)
            for tname in run_targets:
                t = targets.target(tname)
                d = work / f"{label}-{tname}"
                Compilation(fe, Options(real, False)).write(d)
                s = embedded.measure(t, d, name)
                row = dict(spec=label, target=tname, text=s.text, step_text=s.step_text, api_text=s.api_text,
                           rodata=s.rodata, state=s.state, stack=s.stack, linked_text=s.linked_text, max=None,
                           at=None, median=None)
                if qemu and t.machine:
                    elf = Compilation(fe, Options(real, False, target=tname)).build_target(d / "image")["elf"]
                    inp, sets = inputs[label]
                    run = embedded.run_qemu(t, elf, inp, None, sets)
                    row["max"], row["at"] = run.worst
                    row["median"] = run.median
                rows.append(row)
        for tname in run_targets:
            t = targets.target(tname)
            d = work / f"handwritten-{tname}"
            d.mkdir()
            s = embedded.measure(t, d, "conveyor", c_file=HANDWRITTEN, step="conveyor_step",
                                 api=("conveyor_reset", "conveyor_set_param", "conveyor_step"))
            row = dict(spec="handwritten", target=tname, text=s.text, step_text=s.step_text, api_text=s.api_text,
                       rodata=s.rodata, state=None, stack=s.stack, linked_text=None, max=None, at=None,
                       median=None)
            if qemu and t.machine:
                elf = embedded.link_image(t, d / "handwritten.elf", [ROOT / "bench" / "handwritten_hx.c"],
                                          [HANDWRITTEN.parent])
                inp, sets = inputs["conveyor"]
                trace = d / "trace.csv"
                run = embedded.run_qemu(t, elf, inp, trace, sets)
                row["max"], row["at"] = run.worst
                row["median"] = run.median
                same = trace.read_bytes() == inp.read_bytes()
                notes.append(f"handwritten on {tname}: trace {'equals' if same else 'DIFFERS from'} "
                             "the generated controller's")
            rows.append(row)

    def cell(v: object) -> str:
        return "-" if v is None else f"{v:g}" if isinstance(v, float) else str(v)

    cols = ["spec", "target", "text", "step_text", "api_text", "rodata", "state", "stack", "linked_text", "max", "at", "median"]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for r in rows:
        print("| " + " | ".join(cell(r[c]) for c in cols) + " |")
    print()
    for tname in run_targets:
        g = next(r for r in rows if r["spec"] == "conveyor" and r["target"] == tname)
        h = next(r for r in rows if r["spec"] == "handwritten" and r["target"] == tname)
        line = (f"{tname}: generated/handwritten text {g['text'] / h['text']:.2f} (target <= 1.2), "
                f"step's text {g['step_text'] / h['step_text']:.2f}, "
                f"reset+set_param+step {g['api_text'] / h['api_text']:.2f}")
        if g["median"] is not None and h["median"]:
            line += (f", instructions per step median {g['median'] / h['median']:.2f} "
                     f"max {g['max'] / h['max']:.2f}")
        print(line + f"; state {g['state']} B (target <= 256); step's text {g['step_text']} B"
              + (" (target <= 2048)" if tname == "cortex-m4" else ""))
    for tname in run_targets:
        g = next(r for r in rows if r["spec"] == "conveyor" and r["target"] == tname)
        f = next(r for r in rows if r["spec"] == "conveyor-float" and r["target"] == tname)
        line = (f"{tname}: --real float/double text {f['text'] / g['text']:.2f}, step's text "
                f"{f['step_text'] / g['step_text']:.2f}, state {f['state']} B against {g['state']} B")
        if g["median"] is not None and f["median"]:
            line += (f", instructions per step median {f['median'] / g['median']:.2f} "
                     f"max {f['max'] / g['max']:.2f}")
        print(line)
    for n in notes:
        print(n)


if __name__ == "__main__":
    main()
