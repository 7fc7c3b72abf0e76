"""The sim's conveyor world against MuJoCo's cell (examples/conveyor/cell.xml), by reactc sweep.

    python bench/mujoco_cross.py [--study calib_dx|noisy ...] [--runs N] [--noisy-runs N] [--redraw]
                                 [--quick [--out DIR]]

calib_dx: the calibration-error curve, calib.dx from -20 to +20 mm in 2.5 mm steps, of the
reactive controller (conveyor.react) and the open-loop baseline (open_loop.react) together,
one `reactc sweep` per world, --runs episodes per point (default 20). As in
bench/results.py every episode has its own world: a draw of the cylinder's lateral place
(sigma 2 mm) and of its arrival (x0, sigma 5 mm). The figure, success and impact rate against
calib.dx for the four (world, controller) pairs with their 95 % Wilson intervals, goes to
docs/results/mujoco_calib_dx.png.

noisy: examples/conveyor/scenarios/noisy.toml over --noisy-runs seeds (default 500) in each
world; the success rates with their 95 % Wilson intervals, and whether those overlap.

Each sweep writes out/mujoco_cross/<study>-<world>/ (episodes.csv, summary.json); a Markdown
table of each study is printed, as docs/mujoco.md quotes it, with the sweep commands. Needs
the reactc[mujoco] extra. --quick: calib_dx at its two ends and noisy, 2 episodes each,
into out/mujoco_cross-quick/ (or --out), the figure there too and not in docs/: the suite's
check that the bench still runs.
"""

from __future__ import annotations

import argparse
import io
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

from benchlib import coarse

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "out" / "mujoco_cross"
FIGURE = ROOT / "docs" / "results" / "mujoco_calib_dx.png"
CONVEYOR = ROOT / "examples" / "conveyor"
SPECS = [CONVEYOR / "conveyor.react", CONVEYOR / "open_loop.react"]
NOMINAL = CONVEYOR / "scenarios" / "nominal.toml"
NOISY = CONVEYOR / "scenarios" / "noisy.toml"
WORLDS = {"sim": [], "mujoco": ["--backend", "mujoco", "--model", str(CONVEYOR / "cell.xml")]}
JITTER = ["--jitter", "cylinder.y=0.002", "--jitter", "cylinder.x0=0.005"]
REACTC = [sys.executable, "-m", "reactc"]
QUICK = False


def rel(p: Path) -> str:
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(p)


def shown(cmd: list[str]) -> str:
    return "reactc " + " ".join(str(Path(c).relative_to(ROOT)) if c.startswith(str(ROOT)) else c
                                for c in cmd[len(REACTC):])


def sweep(args: list[str], out: Path) -> dict:
    if out.exists():
        shutil.rmtree(out)
    cmd = [*REACTC, "sweep", *args, "--seed", "1", "--jobs", "2", "--no-plot", "-o", str(out)]
    print("$ " + shown(cmd), flush=True)
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"the sweep failed (exit {done.returncode}):\n{done.stderr}")
    return json.loads((out / "summary.json").read_text())


def rate(r: dict) -> str:
    return f"{r['rate']:.3f} ({r['low']:.3f}–{r['high']:.3f})"


def calib_dx(runs: int, redraw: bool) -> str:
    if redraw:  # the figure and table again, from the last run's summary.json files
        summaries = {w: json.loads((OUT / f"calib_dx-{w}" / "summary.json").read_text()) for w in WORLDS}
        runs = summaries["sim"]["runs"]
    else:
        grid = ["--vary", "calib.dx=-0.02:0.02:17"]
        grid = coarse(grid) if QUICK else grid
        summaries = {w: sweep([*map(str, SPECS), *args, "--scenario", str(NOMINAL), *grid, *JITTER,
                               "--runs", str(runs)], OUT / f"calib_dx-{w}")
                     for w, args in WORLDS.items()}
    draw(summaries, runs)
    head = ["calib.dx (mm)"] + [f"{w} {s}: success (impact)" for w in WORLDS for s in ("conveyor", "open_loop")]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    by = {(w, pt["spec"], pt["values"]["calib.dx"]): pt for w, s in summaries.items() for pt in s["points"]}
    for dx in sorted({k[2] for k in by}):
        cells = [f"{dx * 1e3:g}"]
        for w in WORLDS:
            for s in ("conveyor", "open_loop"):
                pt = by[(w, s, dx)]
                cells.append(f"{pt['success']['rate']:.2f} ({pt['impact']['rate']:.2f})")
        lines.append("| " + " | ".join(cells) + " |")
    mean = {w: {pt["spec"] + f"@{pt['values']['calib.dx'] * 1e3:g}": pt["mean_cycles"] for pt in s["points"]}
            for w, s in summaries.items()}
    cycles = ", ".join(f"{k}: sim {mean['sim'][k]:.0f}, mujoco {mean['mujoco'][k]:.0f}"
                       for k in ("conveyor@0", "conveyor@10", "conveyor@20", "conveyor@-20") if k in mean["sim"])
    return "\n".join(lines) + f"\n\nmean periods, {cycles}"


def draw(summaries: dict[str, dict], runs: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True, constrained_layout=True)
    # the sim's lines wide and pale under MuJoCo's, so that both show where they coincide
    styles = {("sim", "conveyor"): ("C0", "-", "o", 5), ("mujoco", "conveyor"): ("C1", "--", "s", 1.5),
              ("sim", "open_loop"): ("C2", "-", "^", 5), ("mujoco", "open_loop"): ("C3", "--", "v", 1.5)}
    for (world, spec), (color, line, marker, width) in styles.items():
        pts = sorted((pt for pt in summaries[world]["points"] if pt["spec"] == spec),
                     key=lambda pt: pt["values"]["calib.dx"])
        xs = [pt["values"]["calib.dx"] * 1e3 for pt in pts]
        for ax, what in zip(axes, ("success", "impact")):
            ys = [pt[what]["rate"] for pt in pts]
            ax.plot(xs, ys, line, color=color, marker=marker, markersize=4 + width, linewidth=width,
                    alpha=0.5 if world == "sim" else 1, label=f"{spec}.react, {world}")
            ax.fill_between(xs, [pt[what]["low"] for pt in pts], [pt[what]["high"] for pt in pts], color=color,
                            alpha=0.12, linewidth=0)
    axes[0].set_ylabel("success rate (grasped)")
    axes[1].set_ylabel("impact rate")
    axes[1].set_xlabel("calib.dx (mm): the robot stands this far along the belt from where it is believed")
    for ax in axes:
        ax.set_ylim(-0.03, 1.03)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="small", loc="center right")
    fig.suptitle(f"sim and MuJoCo (cell.xml), {runs} episodes per point, 95 % Wilson interval as a band",
                 fontsize="medium")
    from reactc.files import write_whole

    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    figure = OUT / FIGURE.name if QUICK else FIGURE
    figure.parent.mkdir(parents=True, exist_ok=True)
    write_whole(figure, png.getvalue())
    print(f"wrote {rel(figure)}")


def noisy(runs: int) -> str:
    got = {}
    for w, args in WORLDS.items():
        s = sweep([str(SPECS[0]), *args, "--scenario", str(NOISY), "--runs", str(runs)], OUT / f"noisy-{w}")
        got[w] = s["points"][0]
    lines = ["| world | success (95 % CI) | impact | outcomes | mean periods |", "|---|---|---|---|---|"]
    for w, pt in got.items():
        outcomes = ", ".join(f"{k} {v}" for k, v in sorted(pt["outcomes"].items()) if v)
        lines.append(f"| {w} | {rate(pt['success'])} | {pt['impact']['rate']:.3f} | {outcomes} | "
                     f"{pt['mean_cycles']:.0f} |")
    a, b = got["sim"]["success"], got["mujoco"]["success"]
    overlap = a["low"] <= b["high"] and b["low"] <= a["high"]
    return "\n".join(lines) + f"\n\nthe 95 % intervals {'overlap' if overlap else 'DO NOT overlap'}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", action="append", choices=["calib_dx", "noisy"], metavar="NAME",
                    help="run only this study (repeatable): calib_dx, noisy")
    ap.add_argument("--runs", type=int, default=20, help="calib_dx: episodes per point (default 20)")
    ap.add_argument("--noisy-runs", type=int, default=500, help="noisy: episodes per world (default 500)")
    ap.add_argument("--redraw", action="store_true", help="calib_dx: redraw the figure from the last run")
    ap.add_argument("--quick", action="store_true",
                    help="2 episodes, calib_dx's two ends, into out/mujoco_cross-quick/: the bench still works")
    ap.add_argument("--out", type=Path,
                    help="where the sweeps go (default out/mujoco_cross/, out/mujoco_cross-quick/)")
    a = ap.parse_args()
    global OUT, QUICK
    if a.quick:
        QUICK, a.runs, a.noisy_runs = True, 2, 2
    OUT = a.out or ROOT / "out" / ("mujoco_cross-quick" if a.quick else "mujoco_cross")
    sys.path.insert(0, str(ROOT))
    from reactc.resources import mujoco_paths

    if mujoco_paths() is None:
        sys.exit("mujoco_cross: the reactc[mujoco] extra is not installed (pip install 'reactc[mujoco]')")
    for name in a.study or ["calib_dx", "noisy"]:
        t0 = time.perf_counter()
        if a.redraw and name != "calib_dx":
            continue
        text = calib_dx(a.runs, a.redraw) if name == "calib_dx" else noisy(a.noisy_runs)
        print(f"\n## {name} ({time.perf_counter() - t0:.0f} s)\n\n{text}\n", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
