"""Robustness curves of the paper's reactive controller against the open-loop baseline.

    python bench/results.py [--study NAME ...] [--runs N] [--quick [--out DIR]]     (make results runs them all)

Each study is one `reactc sweep` of examples/conveyor/conveyor.react and open_loop.react
together, so the two controllers run on identical worlds (the same seeds and drawn values,
episode for episode). Every episode has its own world: the sim's seed, and a per-episode
draw of the cylinder's lateral place and of its arrival time (JITTER below). The sweep
writes out/results/<study>/ (episodes.csv, summary.json, sweep.png); sweep.png is copied to
docs/results/<study>.png. The period study is the spec's `period` line, not a key: it
writes spec variants under out/results/period/specs/, runs one sweep per period and draws
docs/results/period.png from their summary.json files.

For each study a Markdown table is printed (and written to out/results/<study>/table.md):
per point and spec, the success rate with its 95 % Wilson interval, the impact rate, and the
rates of the other outcomes; consecutive points with the same results share a row. --tables
prints them again from the last run's summary.json files without sweeping. docs/results.md
holds the tables and figures of the last run. --quick runs every study with 2 episodes on
the two ends of each grid (one period, 20 ms) into out/results-quick/ (or --out), and copies no
figure into docs/: the suite's check that the bench still runs.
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
OUT = ROOT / "out" / "results"
DOCS: Path | None = ROOT / "docs" / "results"  # None: --quick, no figure copied
QUICK = False
SPECS = [ROOT / "examples" / "conveyor" / "conveyor.react", ROOT / "examples" / "conveyor" / "open_loop.react"]
NOMINAL = ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml"
REACTC = [sys.executable, "-m", "reactc"]
SEED = 1
# The spread every real cell has: the cylinder's lateral place (sigma 2 mm about 60 mm) and
# its arrival (x0 sigma 5 mm about the base value: 0.1 s at w = 50 mm/s, 50 control periods
# of 2 ms, so its phase against the period is uniform for every period studied).
JITTER = ["--jitter", "cylinder.y=0.002", "--jitter", "cylinder.x0=0.005"]

# name: (the sweep's options, the x column's label, the factor that turns a value into it)
STUDIES: dict[str, dict] = {
    "calib_dx": {"args": ["--vary", "calib.dx=-0.045:0.045:37"], "label": "calib.dx (mm)", "scale": 1e3},
    "calib_dy": {"args": ["--vary", "calib.dy=-0.02:0.045:27"], "label": "calib.dy (mm)", "scale": 1e3},
    "calib_yaw": {"args": ["--vary", "calib.yaw=-0.04:0.1:29"], "label": "calib.yaw (mrad)", "scale": 1e3},
    "barrier_noise": {"args": ["--vary", "barrier.noise=0:0.0002:21"], "label": "barrier.noise (1/period)",
                      "scale": 1},
    "barrier_dropout": {"args": ["--vary", "barrier.dropout=0:0.002:21"], "label": "barrier.dropout (1/period)",
                        "scale": 1},
    "conveyor_slip": {"args": ["--vary", "conveyor.slip=0:0.05:26"], "label": "conveyor.slip", "scale": 1},
    # Two grippers: the default (jaws open to 100 mm) and oversized.toml's (70 mm). x0 = 0.1
    # puts a cylinder of up to 100 mm wholly before G1 at t = 0 (nominal.toml's 0.15 does not:
    # a cylinder already across the beam at the start gives no rising edge, a bogus t_p1).
    # A refusal (halt error, reaction (9)) counts as a success: it is the right answer to an
    # object the jaws cannot embrace.
    "cylinder_diameter": {"args": ["--set", "cylinder.x0=0.1", "--vary", "cylinder.diameter=0.02:0.1:33",
                                   "--vary", "gripper.max_opening=0.07:0.1:2", "--success", "grasped,halted_error"],
                          "label": "cylinder.diameter (mm)", "scale": 1e3},
    "period": {},
}
PERIODS_MS = ["0.5", "0.75", "1", "2", "5", "10", "20", "50", "100", "200"]
PERIOD_VARY = ["--vary", "calib.dx=-0.02:0.02:5"]


def sweep(specs: list[Path], args: list[str], out: Path, runs: int, plot: bool = True,
          scenario: Path = NOMINAL, jobs: int = 2) -> dict:
    if out.exists():
        shutil.rmtree(out)
    cmd = [*REACTC, "sweep", *map(str, specs), "--scenario", str(scenario), *args, *JITTER,
           "--runs", str(runs), "--seed", str(SEED), "--jobs", str(jobs), "-o", str(out)]
    if not plot:
        cmd.append("--no-plot")
    print("$ reactc " + " ".join(str(Path(c).relative_to(ROOT)) if str(c).startswith(str(ROOT)) else c
                                 for c in cmd[len(REACTC):]), flush=True)
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"the sweep failed (exit {done.returncode}):\n{done.stderr}")
    return json.loads((out / "summary.json").read_text())


def _rate(r: dict) -> str:
    return f"{r['rate']:.3f} ({r['low']:.3f}–{r['high']:.3f})"


def _others(pt: dict) -> str:
    """The rates of the outcomes other than grasped and impact (halted_error among them, even
    where the study counts it as a success)."""
    n = pt["episodes"]
    rest = {k: v for k, v in pt["outcomes"].items() if k not in ("grasped", "impact") and v}
    return ", ".join(f"{k} {v / n:.3f}" for k, v in sorted(rest.items())) or "–"


def table(summary: dict, columns: list[tuple[str, str, float]]) -> str:
    """Rows by point, one group of columns per spec. columns: (key, label, scale); the last
    one varies fastest. Consecutive points (of the same values of the other keys) whose
    cells are all the same are one row, "a … b"."""
    specs = summary["specs"]
    by_point: dict[tuple, dict[str, dict]] = {}
    for pt in summary["points"]:
        key = tuple(pt["values"][k] for k, _, _ in columns)
        by_point.setdefault(key, {})[pt["spec"]] = pt
    head = [label for _, label, _ in columns]
    for s in specs:
        head += [f"{s}: success (95 % CI)", f"{s}: impact", f"{s}: other outcomes"]
    rows: list[tuple[list[float], list[str]]] = []  # (first and last key of the run, cells)
    for key in sorted(by_point):
        cells = []
        for s in specs:
            pt = by_point[key][s]
            cells += [_rate(pt["success"]), f"{pt['impact']['rate']:.3f}", _others(pt)]
        if rows and rows[-1][0][-1][:-1] == key[:-1] and rows[-1][1] == cells:
            rows[-1][0][-1] = key
        else:
            rows.append(([key, key], cells))
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (first, last), cells in rows:
        keys = [f"{v * scale:g}" for v, (_, _, scale) in zip(first, columns)]
        if last != first:
            keys[-1] += f" … {last[-1] * columns[-1][2]:g}"
        lines.append("| " + " | ".join(keys + cells) + " |")
    return "\n".join(lines)


def study_columns(name: str) -> list[tuple[str, str, float]]:
    st = STUDIES[name]
    keys = [a.split("=")[0] for a, prev in zip(st["args"][1:], st["args"]) if prev == "--vary"]
    columns = [(keys[0], st["label"], st["scale"])]
    columns += [(k, k + " (mm)", 1e3) for k in keys[1:]]  # gripper.max_opening
    return columns[1:] + columns[:1]  # the x key last: one block of rows per other value


def run_study(name: str, runs: int) -> None:
    out = OUT / name
    sweep(SPECS, coarse(STUDIES[name]["args"]) if QUICK else STUDIES[name]["args"], out, runs)
    if DOCS is not None:
        DOCS.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / "sweep.png", DOCS / f"{name}.png")


def study_table(name: str) -> tuple[str, int]:
    summary = json.loads((OUT / name / "summary.json").read_text())
    return table(summary, study_columns(name)), summary["episodes"]


def period_specs(out: Path) -> list[tuple[str, list[Path]]]:
    """conveyor-p<P>ms.react and open_loop-p<P>ms.react: the specs with `period P ms`."""
    specs_dir = out / "specs"
    specs_dir.mkdir(parents=True, exist_ok=True)
    made = []
    for p in PERIODS_MS:
        pair = []
        for spec in SPECS:
            text = spec.read_text()
            if text.count("\nperiod 2 ms\n") != 1:
                sys.exit(f"{spec}: expected one line `period 2 ms`")
            variant = specs_dir / f"{spec.stem}-p{p}ms.react"
            variant.write_text(text.replace("\nperiod 2 ms\n", f"\nperiod {p} ms\n"))
            pair.append(variant)
        made.append((p, pair))
    return made


def period_png(summaries: dict[str, dict], path: Path) -> None:
    """Success and impact rate against the period: one column per spec, one line per calib.dx
    (each nudged sideways a little, so that lines at the same rate stay visible)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5), sharex=True, sharey=True, constrained_layout=True)
    dxs = sorted({pt["values"]["calib.dx"] for s in summaries.values() for pt in s["points"]})
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    periods = [float(p) for p in PERIODS_MS]
    for col, spec in enumerate(("conveyor", "open_loop")):
        for i, dx in enumerate(dxs):
            nudge = 1 + 0.035 * (i - (len(dxs) - 1) / 2)
            for row, what in enumerate(("success", "impact")):
                ys, lo, hi = [], [], []
                for p in PERIODS_MS:
                    pt = next(q for q in summaries[p]["points"]
                              if q["spec"] == f"{spec}-p{p}ms" and q["values"]["calib.dx"] == dx)
                    ys.append(pt[what]["rate"])
                    lo.append(max(0.0, pt[what]["rate"] - pt[what]["low"]))  # 1 - 1e-16 < 1
                    hi.append(max(0.0, pt[what]["high"] - pt[what]["rate"]))
                axes[row][col].errorbar([x * nudge for x in periods], ys, yerr=[lo, hi], fmt="-o",
                                        color=colors[i % len(colors)], markersize=3.5, capsize=2,
                                        linewidth=1.2, label=f"calib.dx = {dx * 1e3:+g} mm")
        axes[0][col].set_title(f"{spec}.react", fontsize="medium")
        axes[1][col].set_xlabel("control period (ms), the spec's `period` line")
    axes[0][0].set_ylabel("success rate")
    axes[1][0].set_ylabel("impact rate")
    for ax in (a for r in axes for a in r):
        ax.set_xscale("log")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(True, alpha=0.3)
        ax.set_xticks(periods, PERIODS_MS)
        ax.minorticks_off()
    axes[0][1].legend(fontsize="small", loc="center right")
    runs = next(iter(summaries.values()))["runs"]
    fig.suptitle(f"grasped: {runs} episodes per point, 95 % Wilson interval as bars", fontsize="medium")
    fig.savefig(path, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)


def period_summaries() -> dict[str, dict]:
    return {p: json.loads((OUT / "period" / f"p{p}ms" / "summary.json").read_text()) for p in PERIODS_MS}


def run_period(runs: int) -> None:
    out = OUT / "period"
    for p, pair in period_specs(out):
        sweep(pair, coarse(PERIOD_VARY) if QUICK else PERIOD_VARY, out / f"p{p}ms", runs, plot=False)
    period_png(period_summaries(), out / "period.png")
    if DOCS is not None:
        DOCS.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / "period.png", DOCS / "period.png")


def period_table() -> tuple[str, int]:
    summaries = period_summaries()
    merged = {"specs": ["conveyor", "open_loop"], "points": []}
    for p, s in summaries.items():
        for pt in s["points"]:
            merged["points"].append({**pt, "spec": pt["spec"].rsplit("-p", 1)[0],
                                     "values": {"period": float(p), **pt["values"]}})
    text = table(merged, [("period", "period (ms)", 1), ("calib.dx", "calib.dx (mm)", 1e3)])
    return text, sum(s["episodes"] for s in summaries.values())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", action="append", choices=list(STUDIES), metavar="NAME",
                    help=f"run only this study (repeatable): {', '.join(STUDIES)}")
    ap.add_argument("--runs", type=int, default=1000, help="episodes per point (default 1000)")
    ap.add_argument("--tables", action="store_true",
                    help="only print the tables of the last run (from its summary.json files)")
    ap.add_argument("--quick", action="store_true",
                    help="2 episodes on each grid's ends, into out/results-quick/: the bench still works")
    ap.add_argument("--out", type=Path, help="where the sweeps go (default out/results/, out/results-quick/)")
    a = ap.parse_args()
    global OUT, DOCS, QUICK, PERIODS_MS
    if a.quick:
        QUICK, DOCS, PERIODS_MS = True, None, ["20"]
        a.runs = 2
    OUT = a.out or ROOT / "out" / ("results-quick" if a.quick else "results")
    started = time.perf_counter()
    total = 0
    for name in a.study or list(STUDIES):
        t0 = time.perf_counter()
        if not a.tables:
            run_period(a.runs) if name == "period" else run_study(name, a.runs)
        text, episodes = period_table() if name == "period" else study_table(name)
        (OUT / name / "table.md").write_text(text + "\n")
        total += episodes
        took = "" if a.tables else f" in {time.perf_counter() - t0:.1f} s"
        print(f"\n## {name}: {episodes} episodes{took}\n\n{text}\n", flush=True)
    if not a.tables:
        print(f"all: {total} episodes in {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
