"""The conveyor's three designs on identical worlds: does each refinement grasp more often?

    python bench/refinement.py [--study NAME ...] [--runs N] [--tables] [--quick [--out DIR]]   (make refinement)

v1 (examples/conveyor/refine/v1.react: any proximity reading aborts), v2 (the paper's
controller, refine/v2.react -> ../conveyor.react) and v3 (refine/v3.react: the analog
distances D3/D4, filtered) run in one `reactc sweep` per study, so the three see the same
episodes: the same world seed and the same drawn values, episode for episode. Every episode
draws the cylinder's lateral place and its arrival (JITTER). Each sweep writes
out/refinement/<study>/ (episodes.csv, summary.json, sweep.png, table.md); sweep.png is
copied to docs/refinement/<study>.png. A Markdown table is printed per study: per point
and spec the success rate with its 95 % Wilson interval, the impact rate and the other
outcomes' rates; consecutive points with the same cells share a row. --tables prints them
again from the last run without sweeping. docs/refinement.md holds the last run's. --quick
runs every study with 2 episodes on the two ends of each grid into out/refinement-quick/
(or --out), and copies no figure into docs/: the suite's check that the bench still runs.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

from benchlib import coarse

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "out" / "refinement"
DOCS: Path | None = ROOT / "docs" / "refinement"  # None: --quick, no figure copied
QUICK = False
REFINE = ROOT / "examples" / "conveyor" / "refine"
SPECS = [REFINE / "v1.react", REFINE / "v2.react", REFINE / "v3.react"]
SCENARIOS = ROOT / "examples" / "conveyor" / "scenarios"
REACTC = [sys.executable, "-m", "reactc"]
SEED = 1
JITTER = ["--jitter", "cylinder.y=0.002", "--jitter", "cylinder.x0=0.005"]

# name: the scenario, the sweep's options, the specs, the x key's label and scale, episodes
# per point (None: --runs)
STUDIES: dict[str, dict] = {
    "calib_dx": {"scenario": "nominal", "args": ["--vary", "calib.dx=-0.06:0.06:25"],
                 "specs": SPECS, "label": "calib.dx (mm)", "scale": 1e3},
    # x0 = 0.1 puts a cylinder of up to 100 mm wholly before G1 at t = 0; a refusal (halt
    # error, reaction (9)) is the right answer to an object the jaws cannot embrace.
    "cylinder_diameter": {"scenario": "nominal",
                          "args": ["--set", "cylinder.x0=0.1", "--vary", "cylinder.diameter=0.02:0.1:17",
                                   "--vary", "gripper.max_opening=0.07:0.1:2",
                                   "--success", "grasped,halted_error"],
                          "specs": SPECS, "label": "cylinder.diameter (mm)", "scale": 1e3},
    "noisy_calib_dx": {"scenario": "noisy", "args": ["--vary", "calib.dx=-0.05:0.05:21"],
                       "specs": SPECS, "label": "calib.dx (mm), noisy.toml", "scale": 1e3, "runs": 500},
    "barrier_noise": {"scenario": "nominal", "args": ["--vary", "barrier.noise=0:0.0004:9"],
                      "specs": SPECS, "label": "barrier.noise (1/period)", "scale": 1},
    # v3's own weakness: the noise of the distances it reads (v2 does not read them, so it
    # is the reference), with a calibration error that needs correcting
    "distance_noise": {"scenario": "nominal",
                       "args": ["--set", "calib.dx=0.02", "--vary", "gripper.distance_noise=0:0.006:13"],
                       "specs": SPECS[1:], "label": "gripper.distance_noise (mm), calib.dx = 20 mm",
                       "scale": 1e3},
}


def rel(p: object) -> str:
    s = str(p)
    return str(Path(s).relative_to(ROOT)) if s.startswith(str(ROOT) + "/") else s


def sweep_command(name: str, runs: int) -> list[str]:
    st = STUDIES[name]
    runs = runs if QUICK else st.get("runs") or runs
    return [*map(str, st["specs"]), "--scenario", str(SCENARIOS / f"{st['scenario']}.toml"),
            *(coarse(st["args"]) if QUICK else st["args"]), *JITTER, "--runs", str(runs), "--seed", str(SEED),
            "--jobs", "2", "-o", str(OUT / name)]


def run_study(name: str, runs: int) -> None:
    out = OUT / name
    if out.exists():
        shutil.rmtree(out)
    cmd = sweep_command(name, runs)
    print("$ reactc sweep " + " ".join(rel(c) for c in cmd), flush=True)
    done = subprocess.run([*REACTC, "sweep", *cmd], cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"the sweep failed (exit {done.returncode}):\n{done.stderr}")
    if DOCS is not None:
        DOCS.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / "sweep.png", DOCS / f"{name}.png")


def varied(name: str) -> list[str]:
    args = STUDIES[name]["args"]
    return [a.split("=")[0] for prev, a in zip(args, args[1:]) if prev == "--vary"]


def cell(pt: dict) -> list[str]:
    s, n = pt["success"], pt["episodes"]
    rest = {k: v for k, v in pt["outcomes"].items() if k not in ("grasped", "impact") and v}
    others = ", ".join(f"{k} {v / n:.3f}" for k, v in sorted(rest.items())) or "–"
    return [f"{s['rate']:.3f} ({s['low']:.3f}–{s['high']:.3f})", f"{pt['impact']['rate']:.3f}", others]


def table(name: str) -> tuple[str, int]:
    """Rows by point (the first varied key last, so one block per value of the others)."""
    summary = json.loads((OUT / name / "summary.json").read_text())
    st = STUDIES[name]
    keys = varied(name)
    keys = keys[1:] + keys[:1]
    labels = [f"{k} (mm)" for k in keys[:-1]] + [st["label"]]
    scales = [1e3] * (len(keys) - 1) + [st["scale"]]
    specs = summary["specs"]
    by_point: dict[tuple, dict[str, dict]] = {}
    for pt in summary["points"]:
        by_point.setdefault(tuple(pt["values"][k] for k in keys), {})[pt["spec"]] = pt
    head = list(labels)
    for s in specs:
        head += [f"{s}: success (95 % CI)", f"{s}: impact", f"{s}: other outcomes"]
    rows: list[list] = []  # [first key, last key, cells]
    for key in sorted(by_point):
        cells = [c for s in specs for c in cell(by_point[key][s])]
        if rows and rows[-1][1][:-1] == key[:-1] and rows[-1][2] == cells:
            rows[-1][1] = key
        else:
            rows.append([key, key, cells])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for first, last, cells in rows:
        shown = [f"{v * k:g}" for v, k in zip(first, scales)]
        if last != first:
            shown[-1] += f" … {last[-1] * scales[-1]:g}"
        lines.append("| " + " | ".join(shown + cells) + " |")
    return "\n".join(lines), summary["episodes"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", action="append", choices=list(STUDIES), metavar="NAME",
                    help=f"run only this study (repeatable): {', '.join(STUDIES)}")
    ap.add_argument("--runs", type=int, default=200, help="episodes per point (default 200)")
    ap.add_argument("--tables", action="store_true", help="only print the tables of the last run")
    ap.add_argument("--quick", action="store_true",
                    help="2 episodes on each grid's ends, into out/refinement-quick/: the bench still works")
    ap.add_argument("--out", type=Path, help="where the sweeps go (default out/refinement/, out/refinement-quick/)")
    a = ap.parse_args()
    global OUT, DOCS, QUICK
    if a.quick:
        QUICK, DOCS = True, None
        a.runs = 2
    OUT = a.out or ROOT / "out" / ("refinement-quick" if a.quick else "refinement")
    started = time.perf_counter()
    total = 0
    for name in a.study or list(STUDIES):
        t0 = time.perf_counter()
        if not a.tables:
            run_study(name, a.runs)
        text, episodes = table(name)
        (OUT / name / "table.md").write_text(text + "\n")
        total += episodes
        took = "" if a.tables else f" in {time.perf_counter() - t0:.1f} s"
        print(f"\n## {name}: {episodes} episodes{took}\n\n{text}\n", flush=True)
    if not a.tables:
        print(f"all: {total} episodes in {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
