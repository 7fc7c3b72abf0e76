"""The paper's claim, stress-tested: two-error maps, fair baselines, an ablation of v3, v4.

    python bench/stress.py [--study NAME ...] [--runs N] [--jobs J] [--tables] [--quick]

Every study is one or more `reactc sweep`s (docs/sweep.md), each of several specs together,
so the controllers compared run on identical worlds: the same seeds and drawn values,
episode for episode, with the jitter of bench/results.py (the cylinder's lateral place,
sigma 2 mm, and its arrival, sigma 5 mm). The sweeps write out/stress/<study>/...; the
figures go to docs/results/ (maps, baselines) and docs/refinement/ (ablation, weak band,
v4), and each study's tables to out/stress/<study>/table.md. `--tables` prints the tables
again from the last run's summary.json files without sweeping. `--quick` runs every study
with a few episodes on a coarse grid into out/stress-quick/ (the test suite's check that
the bench still runs); its figures are not copied into docs/.

The studies:
- map_dxdy, map_dxdy_noisy, map_dxripple, map_dxyaw: two-error heat maps, 15 x 15 cells,
  of open_loop, v2 (conveyor.react), v3 and v4; the 95 % success boundary drawn.
- eps: the open-loop grasp with its opening eps from 10 to 50 mm against calib.dx.
- line: line.react's stream with eps against the spacing of the cylinders (neighbours hit).
- refuse: open_loop_refuse.react (refuses by the measured diameter) against the diameter,
  with the two grippers of bench/results.py, beside v2, v3 and v4.
- ablation_equal, ablation_ripple, ablation_noisy: v2, v2_barrier, v2_debounce, v2_ramp,
  v3_fixed (v3 with k_p = 0, written from v3's text) and v3 against calib.dx.
- weakband: v3 and v4 on noisy.toml at 0.5 mm steps of calib.dx from -7 to +7 mm.
- search_box, search_box_noisy, search_falsify: a uniform random search of 5,000 episodes
  (--sample) over issue 25's box (dx +-20 mm, dy -10 .. +37.5 mm) and over the falsify
  problem's box (dx +-40 mm, dy -15 .. +40 mm, yaw +-0.1 rad, ripple 0 .. 0.15);
  search_box_eps50, search_box_noisy_eps50: the open loop with eps = 50 mm on the first box.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import results  # noqa: E402  (bench/results.py: the sweep runner and the tables)

ROOT = results.ROOT
EX = ROOT / "examples" / "conveyor"
SC = EX / "scenarios"
V2, OPEN = EX / "conveyor.react", EX / "open_loop.react"
V3, V4 = EX / "refine" / "v3.react", EX / "refine" / "v4.react"
REFUSE = EX / "open_loop_refuse.react"
ABL = EX / "ablation"
MAP_SPECS = [OPEN, V2, V3, V4]
DOCS_RESULTS = ROOT / "docs" / "results"
DOCS_REFINE = ROOT / "docs" / "refinement"


def v3_fixed(out: Path) -> Path:
    """v3 with k_p = 0: v3's range sensors, filters, back-off and centring, with v2's fixed
    correction speed (delta - 1) w. Written from v3's text, so the two cannot drift apart."""
    text = V3.read_text()
    line = "param k_p : real [0 .. 100] = 2 "
    if text.count(line) != 1:
        sys.exit(f"{V3}: expected one line starting `{line}`")
    out.mkdir(parents=True, exist_ok=True)
    path = out / "v3_fixed.react"
    path.write_text(text.replace(line, "param k_p : real [0 .. 100] = 0 "))
    return path


def ablation_specs(out: Path) -> list[Path]:
    return [V2, ABL / "v2_barrier.react", ABL / "v2_debounce.react", ABL / "v2_ramp.react",
            v3_fixed(out / "specs"), V3]


# name: what the study sweeps. "specs" a function of the output folder (for written specs),
# "scenario", "args" (the sweep's options), "runs" (the default episodes per point),
# "quick" (the --quick grid, replacing the --vary options), "figure" (where its figure goes,
# or None), "kind": "map" (a heat map per spec), "curve" (the sweep's own figure).
DX_MAP = "calib.dx=-0.028:0.028:15"  # 4 mm steps
STUDIES: dict[str, dict] = {
    "map_dxdy": {"specs": lambda o: MAP_SPECS, "scenario": SC / "nominal.toml", "kind": "map",
                 "args": ["--vary", "calib.dy=-0.0125:0.04:15", "--vary", DX_MAP],
                 "quick": ["--vary", "calib.dy=-0.0125:0.04:3", "--vary", "calib.dx=-0.028:0.028:3"],
                 "runs": 200, "figure": DOCS_RESULTS},
    "map_dxdy_noisy": {"specs": lambda o: MAP_SPECS, "scenario": SC / "noisy.toml", "kind": "map",
                       "args": ["--vary", "calib.dy=-0.0125:0.04:15", "--vary", DX_MAP],
                       "quick": ["--vary", "calib.dy=-0.0125:0.04:3", "--vary", "calib.dx=-0.028:0.028:3"],
                       "runs": 200, "figure": DOCS_RESULTS},
    "map_dxripple": {"specs": lambda o: MAP_SPECS, "scenario": SC / "nominal.toml", "kind": "map",
                     "args": ["--set", "conveyor.ripple_freq=2", "--vary", "conveyor.ripple=0:0.2:15",
                              "--vary", DX_MAP],
                     "quick": ["--set", "conveyor.ripple_freq=2", "--vary", "conveyor.ripple=0:0.2:3",
                               "--vary", "calib.dx=-0.028:0.028:3"],
                     "runs": 200, "figure": DOCS_RESULTS},
    "map_dxyaw": {"specs": lambda o: MAP_SPECS, "scenario": SC / "nominal.toml", "kind": "map",
                  "args": ["--vary", "calib.yaw=-0.035:0.105:15", "--vary", DX_MAP],
                  "quick": ["--vary", "calib.yaw=-0.035:0.105:3", "--vary", "calib.dx=-0.028:0.028:3"],
                  "runs": 200, "figure": DOCS_RESULTS},
    "eps": {"specs": lambda o: [OPEN], "scenario": SC / "nominal.toml", "kind": "map",
            "args": ["--vary", "eps=0.01:0.05:9", "--vary", "calib.dx=-0.03:0.03:25"],
            "quick": ["--vary", "eps=0.01:0.05:2", "--vary", "calib.dx=-0.03:0.03:3"],
            "runs": 200, "figure": DOCS_RESULTS},
    "line": {"specs": lambda o: [EX / "line.react"], "scenario": SC / "line.toml", "kind": "map",
             "args": ["--vary", "eps=0.01:0.05:5", "--vary", "stream.spacing=0.05:0.11:7"],
             "quick": ["--vary", "eps=0.01:0.05:2", "--vary", "stream.spacing=0.05:0.11:2"],
             "runs": 50, "figure": None, "success": "all_picked"},
    "ablation_equal": {"specs": ablation_specs, "scenario": SC / "equal.toml", "kind": "curve",
                       "args": ["--vary", "calib.dx=-0.02:0.02:9"], "quick": ["--vary", "calib.dx=0:0.02:2"],
                       "runs": 500, "figure": DOCS_REFINE},
    "ablation_ripple": {"specs": ablation_specs, "scenario": SC / "ripple.toml", "kind": "curve",
                        "args": ["--vary", "calib.dx=-0.02:0.02:9"], "quick": ["--vary", "calib.dx=0:0.02:2"],
                        "runs": 500, "figure": DOCS_REFINE},
    "ablation_noisy": {"specs": ablation_specs, "scenario": SC / "noisy.toml", "kind": "curve",
                       "args": ["--vary", "calib.dx=-0.02:0.02:9"], "quick": ["--vary", "calib.dx=0:0.02:2"],
                       "runs": 500, "figure": DOCS_REFINE},
    "weakband": {"specs": lambda o: [V3, V4], "scenario": SC / "noisy.toml", "kind": "curve",
                 "args": ["--vary", "calib.dx=-0.007:0.007:29"], "quick": ["--vary", "calib.dx=0.005:0.0055:2"],
                 "runs": 500, "figure": DOCS_REFINE},
    "search_box": {"specs": lambda o: MAP_SPECS, "scenario": SC / "nominal.toml", "kind": "search",
                   "args": ["--vary", "calib.dx=-0.02:0.02", "--vary", "calib.dy=-0.01:0.0375", "--sample", "5000"],
                   "quick": ["--vary", "calib.dx=-0.02:0.02", "--vary", "calib.dy=-0.01:0.0375", "--sample", "20"],
                   "runs": 1, "figure": None},
    "search_box_noisy": {"specs": lambda o: MAP_SPECS, "scenario": SC / "noisy.toml", "kind": "search",
                         "args": ["--vary", "calib.dx=-0.02:0.02", "--vary", "calib.dy=-0.01:0.0375",
                                  "--sample", "5000"],
                         "quick": ["--vary", "calib.dx=-0.02:0.02", "--vary", "calib.dy=-0.01:0.0375",
                                   "--sample", "20"],
                         "runs": 1, "figure": None},
    # the open loop at its widest opening of the eps study, on the same two boxes
    "search_box_eps50": {"specs": lambda o: [OPEN], "scenario": SC / "nominal.toml", "kind": "search",
                         "args": ["--set", "eps=0.05", "--vary", "calib.dx=-0.02:0.02", "--vary",
                                  "calib.dy=-0.01:0.0375", "--sample", "5000"],
                         "quick": ["--set", "eps=0.05", "--vary", "calib.dx=-0.02:0.02", "--vary",
                                   "calib.dy=-0.01:0.0375", "--sample", "20"],
                         "runs": 1, "figure": None},
    "search_box_noisy_eps50": {"specs": lambda o: [OPEN], "scenario": SC / "noisy.toml", "kind": "search",
                               "args": ["--set", "eps=0.05", "--vary", "calib.dx=-0.02:0.02", "--vary",
                                        "calib.dy=-0.01:0.0375", "--sample", "5000"],
                               "quick": ["--set", "eps=0.05", "--vary", "calib.dx=-0.02:0.02", "--vary",
                                         "calib.dy=-0.01:0.0375", "--sample", "20"],
                               "runs": 1, "figure": None},
    "search_falsify": {"specs": lambda o: MAP_SPECS, "scenario": SC / "nominal.toml", "kind": "search",
                       "args": ["--vary", "calib.dx=-0.04:0.04", "--vary", "calib.dy=-0.015:0.04",
                                "--vary", "calib.yaw=-0.1:0.1", "--vary", "conveyor.ripple=0:0.15",
                                "--set", "conveyor.ripple_freq=2", "--sample", "5000"],
                       "quick": ["--vary", "calib.dx=-0.04:0.04", "--vary", "calib.dy=-0.015:0.04",
                                 "--vary", "calib.yaw=-0.1:0.1", "--vary", "conveyor.ripple=0:0.15",
                                 "--set", "conveyor.ripple_freq=2", "--sample", "20"],
                       "runs": 1, "figure": None},
}
# The refusing baseline: one sweep per gripper, since d_max is a param of that spec only.
REFUSE_OPENINGS = ["0.07", "0.1"]
REFUSE_ARGS = ["--set", "cylinder.x0=0.1", "--vary", "cylinder.diameter=0.02:0.1:17",
               "--success", "grasped,halted_error"]
REFUSE_QUICK = ["--set", "cylinder.x0=0.1", "--vary", "cylinder.diameter=0.06:0.08:2",
                "--success", "grasped,halted_error"]
STUDIES["refuse"] = {"kind": "refuse", "runs": 200, "figure": None}


def vary_keys(args: list[str]) -> list[str]:
    return [a.split("=")[0] for a, prev in zip(args[1:], args) if prev == "--vary"]


def grid(summary: dict, spec: str, ykey: str, xkey: str, what: str = "success"):
    """The success (or impact) rates of one spec as rows of ykey, columns of xkey."""
    pts = [p for p in summary["points"] if p["spec"] == spec]
    xs = sorted({p["values"][xkey] for p in pts})
    ys = sorted({p["values"][ykey] for p in pts})
    rate = {(p["values"][ykey], p["values"][xkey]): p[what]["rate"] for p in pts}
    return xs, ys, [[rate[(y, x)] for x in xs] for y in ys]


def unit(key: str) -> tuple[str, float]:
    """The label and the scale of a key in the tables and maps."""
    if key == "calib.yaw":
        return "calib.yaw (mrad)", 1e3
    if key.startswith("calib.") or key in ("eps", "stream.spacing", "cylinder.diameter"):
        return f"{key} (mm)", 1e3
    if key == "conveyor.ripple":
        return "conveyor.ripple (%)", 100
    return key, 1


def map_png(summary: dict, ykey: str, xkey: str, path: Path, title: str) -> None:
    """One heat map of the success rate per spec, side by side, with the 0.95 contour."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    specs = summary["specs"]
    fig, axes = plt.subplots(1, len(specs), figsize=(3.3 * len(specs) + 1, 3.6), sharey=True,
                             constrained_layout=True, squeeze=False)
    (xl, xs_), (yl, ys_) = unit(xkey), unit(ykey)
    image = None
    for ax, spec in zip(axes[0], specs):
        xs, ys, z = grid(summary, spec, ykey, xkey)
        x, y = np.array(xs) * xs_, np.array(ys) * ys_
        image = ax.pcolormesh(x, y, np.array(z), vmin=0, vmax=1, cmap="viridis", shading="nearest")
        if len(xs) > 1 and len(ys) > 1 and np.nanmin(z) < 0.95 <= np.nanmax(z):
            ax.contour(x, y, np.array(z), levels=[0.95], colors="white", linewidths=1.5)
        ax.set_title(spec, fontsize="medium")
        ax.set_xlabel(xl)
    axes[0][0].set_ylabel(yl)
    fig.colorbar(image, ax=axes[0].tolist(), shrink=0.9, label="success rate")
    fig.suptitle(title, fontsize="medium")
    fig.savefig(path, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)


def matrix(summary: dict, spec: str, ykey: str, xkey: str) -> str:
    """A Markdown matrix of one spec's success rates: a row per y value, a column per x."""
    xs, ys, z = grid(summary, spec, ykey, xkey)
    imp = grid(summary, spec, ykey, xkey, "impact")[2]
    (xl, xs_), (yl, ys_) = unit(xkey), unit(ykey)
    head = [f"{yl} \\ {xl}"] + [f"{x * xs_:g}" for x in xs]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for y, row, irow in zip(ys, z, imp):
        cells = []
        for r, i in zip(row, irow):
            cell = "1" if r == 1 else f"{r:.2f}".lstrip("0") if r > 0 else "0"
            cells.append(cell + ("*" if i > 0 else ""))
        lines.append("| " + " | ".join([f"{y * ys_:g}"] + cells) + " |")
    return "\n".join(lines)


def search_table(summary: dict, episodes: Path) -> str:
    """Per spec: the success rate over the box, the impacts, and the impact nearest the
    nominal world (the smallest largest error among them, each key scaled to its box)."""
    import csv

    keys = [k for k in summary["vary"]]
    keys = [k.split("=")[0] for k in keys]
    lows = {k.split("=")[0]: float(k.split("=")[1].split(":")[0]) for k in summary["vary"]}
    highs = {k.split("=")[0]: float(k.split("=")[1].split(":")[1]) for k in summary["vary"]}
    rows = list(csv.DictReader(episodes.open()))
    lines = ["| spec | episodes | success (95 % CI) | impact | other outcomes | impact nearest the nominal world |",
             "|---|---|---|---|---|---|"]
    for spec in summary["specs"]:
        mine = [r for r in rows if r["spec"] == spec]
        n = len(mine)
        outcomes: dict[str, int] = {}
        for r in mine:
            outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
        ok = outcomes.get("grasped", 0)
        lo, hi = wilson(ok, n)
        hits = [r for r in mine if r["impact"] == "true"]

        def size(r: dict) -> float:  # the largest error, as a fraction of its half-box from 0
            return max(abs(float(r[k])) / max(abs(lows[k]), abs(highs[k])) for k in keys)

        near = min(hits, key=size) if hits else None
        where = ", ".join(f"{unit(k)[0].split()[0]}={float(near[k]) * unit(k)[1]:.3g}" for k in keys) if near else "–"
        rest = ", ".join(f"{k} {v / n:.3f}" for k, v in sorted(outcomes.items())
                         if k not in ("grasped", "impact")) or "–"
        lines.append(f"| {spec} | {n} | {ok / n:.3f} ({lo:.3f}–{hi:.3f}) | {len(hits) / n:.3f} | {rest} | {where} |")
    return "\n".join(lines)


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    if n == 0:
        return 0.0, 1.0
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * (p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5 / den
    return max(0.0, mid - half), min(1.0, mid + half)


def run(name: str, out: Path, runs: int | None, jobs: int, quick: bool) -> None:
    st = STUDIES[name]
    if name == "refuse":
        for opening in REFUSE_OPENINGS:
            args = ["--set", f"gripper.max_opening={opening}", *(REFUSE_QUICK if quick else REFUSE_ARGS)]
            results.sweep([REFUSE], args + ["--set", f"d_max={opening}"], out / name / f"refuse-{opening}",
                          runs or st["runs"], plot=False, jobs=jobs)
            results.sweep([V2, V3, V4], args, out / name / f"reactive-{opening}", runs or st["runs"],
                          plot=False, jobs=jobs)
        return
    args = list(st["quick"] if quick else st["args"])
    if "success" in st:
        args += ["--success", st["success"]]
    specs = st["specs"](out)  # written specs go to out/specs/, which no sweep clears
    plot = st["kind"] == "curve"
    summary = results.sweep(specs, args, out / name, runs or st["runs"], plot=plot, scenario=st["scenario"],
                            jobs=jobs)
    figure = None if quick else st["figure"]
    if st["kind"] == "map":
        ykey, xkey = vary_keys(args)
        png = out / name / "map.png"
        map_png(summary, ykey, xkey, png, f"{name}: success rate, {summary['runs']} episodes per cell "
                f"({st['scenario'].stem}.toml); white: the 0.95 contour")
        if figure is not None:
            figure.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(png, figure / f"{name}.png")
    elif plot and figure is not None:
        figure.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / name / "sweep.png", figure / f"{name}.png")


def tables(name: str, out: Path) -> tuple[str, int]:
    st = STUDIES[name]
    if name == "refuse":
        parts, total = [], 0
        for opening in REFUSE_OPENINGS:
            for which in ("refuse", "reactive"):
                s = json.loads((out / name / f"{which}-{opening}" / "summary.json").read_text())
                total += s["episodes"]
                parts.append(f"gripper.max_opening = {float(opening) * 1e3:g} mm, {which}:\n\n" +
                             results.table(s, [("cylinder.diameter", "cylinder.diameter (mm)", 1e3)]))
        return "\n\n".join(parts), total
    summary = json.loads((out / name / "summary.json").read_text())
    keys = vary_keys(summary_args(summary))
    if st["kind"] == "search":
        return search_table(summary, out / name / "episodes.csv"), summary["episodes"]
    if st["kind"] == "map":
        ykey, xkey = keys
        text = "\n\n".join(f"{spec} (success rate; * some impact):\n\n" + matrix(summary, spec, ykey, xkey)
                           for spec in summary["specs"])
        return text, summary["episodes"]
    return results.table(summary, [(k, *unit(k)) for k in keys]), summary["episodes"]


def summary_args(summary: dict) -> list[str]:
    return [x for v in summary["vary"] for x in ("--vary", v)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", action="append", choices=list(STUDIES), metavar="NAME",
                    help=f"run only this study (repeatable): {', '.join(STUDIES)}")
    ap.add_argument("--runs", type=int, help="episodes per point (default: each study's own)")
    ap.add_argument("--jobs", type=int, default=2, help="the sweeps' --jobs (default 2)")
    ap.add_argument("--tables", action="store_true", help="only print the tables of the last run")
    ap.add_argument("--quick", action="store_true",
                    help="every study on a coarse grid with 2 episodes a point, into out/stress-quick/")
    ap.add_argument("--out", type=Path, help="where the sweeps go (default out/stress/, out/stress-quick/)")
    a = ap.parse_args()
    out = a.out or ROOT / "out" / ("stress-quick" if a.quick else "stress")
    runs = 2 if a.quick and a.runs is None else a.runs
    started = time.perf_counter()
    total = 0
    for name in a.study or list(STUDIES):
        t0 = time.perf_counter()
        if not a.tables:
            run(name, out, runs, a.jobs, a.quick)
        text, episodes = tables(name, out)
        (out / name).mkdir(parents=True, exist_ok=True)
        (out / name / "table.md").write_text(text + "\n")
        total += episodes
        took = "" if a.tables else f" in {time.perf_counter() - t0:.1f} s"
        print(f"\n## {name}: {episodes} episodes{took}\n\n{text}\n", flush=True)
    if not a.tables:
        print(f"all: {total} episodes in {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
