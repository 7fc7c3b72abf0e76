"""What a falsification writes: history.csv (read back by --resume), falsified.toml (the worst
world as a complete scenario, replayed at the end to check it gives the same outcome and
robustness), replay.sh, the replay's trace, report and picture, convergence.png, summary.json,
and the line on stdout."""

from __future__ import annotations

import csv
import io
import json
import math
import shlex
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

from .. import __version__
from ..errors import UsageError
from ..files import write_whole
from ..run import Invocation, read_report, settings as run_settings
from ..sweep.plan import SEED_KEY
from .box import Box
from .search import Point

FIXED = ["point", "method", "restart", "generation", "phase"]
AFTER = ["robustness", "verdict", "runs", "worst_run", "worst_seed", "outcomes", "run_robustness", "episodes"]


def _num(x: float) -> str:
    return repr(float(x)) if math.isfinite(x) else ("inf" if x > 0 else "-inf")


def history_csv(points: list[Point], box: Box, seeds, header: bool = True) -> str:
    """The points' rows (after the header line, unless header is False); seeds(index) gives
    a point's world seeds."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    if header:
        w.writerow([*FIXED, *box.names, *AFTER])
    for p in points:
        w.writerow([p.index, p.method, p.restart, p.generation, p.phase, *p.texts, _num(p.robustness),
                    "violated" if p.robustness < 0 else "satisfied", len(p.runs), p.worst_run,
                    seeds(p.index)[p.worst_run], " ".join(p.outcomes),
                    " ".join(_num(r) for r in p.runs), p.spent])
    return out.getvalue()


def read_history(path: Path, box: Box) -> dict[int, Point]:
    """The points of an interrupted search's history.csv, by index."""
    try:
        text = path.read_text()
    except OSError:
        return {}
    if not text.endswith("\n"):  # a row cut short by a crash: it runs again
        text = text[:text.rfind("\n") + 1]
    rows = list(csv.DictReader(io.StringIO(text)))
    kept = {}
    try:
        for row in rows:
            p = Point(int(row["point"]), row["method"], int(row["restart"]), int(row["generation"]),
                      [row[k] for k in box.names], float(row["robustness"]),
                      [float(x) for x in row["run_robustness"].split()], row["outcomes"].split(),
                      int(row["episodes"]), row["phase"])
            kept[p.index] = p
    except (KeyError, ValueError) as e:
        raise UsageError(f"--resume: {path} is not a falsification's history ({e}); remove the output "
                         "directory's .falsify to start again") from None
    return kept


def worst(points: list[Point]) -> Point | None:
    """The lowest robustness of the search (the first of a tie); the distance phase's points
    are not the search's answer."""
    mine = [p for p in points if p.phase == "search"]
    return min(mine, key=lambda p: (p.robustness, p.index)) if mine else None


def _toml_value(kind: str, value: object) -> str:
    if kind == "string":
        return json.dumps(str(value))  # a JSON string is a TOML basic string
    if kind == "bool":
        return "true" if value in (True, 1, "1", "true") else "false"
    if isinstance(value, str):
        return value  # inf, -inf, nan: TOML spells them so
    if kind == "int":
        return str(int(value))
    return repr(float(value))


def scenario_toml(scenario: dict, listed: dict, header: list[str]) -> tuple[str, list[str]]:
    """A complete scenario: every key of the world as the run's report gives it (the world's
    own account of what it ran, which leaves out what it did not use: the sim's line keys
    make a line world by their mere presence), and the params that differ from the spec's
    defaults, as --set texts (a scenario holds no params), from the binary's --settings."""
    kinds = {s["key"]: s["kind"] for s in listed["settings"]}
    lines = [f"# {h}" if h else "#" for h in header] + [""]
    for key, value in scenario.items():
        kind = kinds.get(key, "string" if isinstance(value, str) else "real")
        if kind == "string" and value == "":
            continue  # an unset path (sim.world_trace): what a scenario leaves out
        lines.append(f"{key} = {_toml_value(kind, value)}")
    params = [f"{p['key']}={_toml_value(p['kind'], p['value'])}" for p in listed["params"]
              if p["value"] != p["default"]]
    return "\n".join(lines) + "\n", params


def _world_run(binary: Path, world, sets: list[str], report: Path) -> dict:
    """The report of one episode of the world with these --set values."""
    inv = replace(world, sets=(*world.sets, *sets), report=str(report))
    subprocess.run(inv.argv(binary), capture_output=True, text=True)
    data = read_report(report)
    if data is None or not isinstance(data.get("scenario"), dict):
        raise UsageError(f"the worst world's episode wrote no report ({' '.join(inv.argv(binary))})")
    return data


def convergence_png(points: list[Point], requirement: str) -> bytes | None:
    """Best robustness so far against the method's episodes, one line per method and
    restart (a restart's line starts where the one before it ended)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("reactc: matplotlib is not installed; convergence.png not drawn", file=sys.stderr)
        return None
    fig, ax = plt.subplots(figsize=(7, 4), dpi=100)
    lines: dict[tuple[str, int], tuple[list, list]] = {}
    best: dict[str, float] = {}
    for p in points:
        if p.phase != "search":
            continue  # the closest counterexample's points are all below 0 already
        key = (p.method, p.restart)
        b = min(best.get(p.method, math.inf), p.robustness)
        best[p.method] = b
        xs, ys = lines.setdefault(key, ([], []))
        xs.append(p.spent)
        ys.append(b)
    for (method, restart), (xs, ys) in lines.items():
        label = method if method != "cmaes" else f"cmaes restart {restart}"
        ax.step(xs, [y if math.isfinite(y) else math.nan for y in ys], where="post", label=label, marker=".")
    ax.axhline(0, color="black", linewidth=0.8)
    ax.set_xlabel("episodes (of the method)")
    ax.set_ylabel(f"lowest robustness of {requirement} so far")
    ax.set_title("convergence: below 0 is a counterexample")
    ax.legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _where(box: Box, point: Point) -> str:
    return ", ".join(f"{k}={float(t):.4g}" for k, t in zip(box.names, point.texts))


def replay_command(o, toml: Path, params: list[str]) -> str:
    """The `reactc run` line that replays a world of this search: its scenario file, and the
    varied params (a scenario holds the world's keys only) as --set; `reactc run` takes the
    binary's own flags."""
    inv = Invocation(backend=o.backend, model=o.model, scenario=str(toml), sets=tuple(params))
    cmd = ["reactc", "run", *inv.argv(o.spec)]
    if o.real != "double":
        cmd += ["--real", o.real]
    return " ".join(shlex.quote(c) for c in cmd)


def finish(o, out: Path, comp, binary: Path, world, box: Box, requirement, search, found: dict, closest,
           names: list[str], population: int, elapsed: float) -> list[str]:
    """Write the results; the lines for stdout."""
    top = worst(search.history)
    if top is None:
        raise UsageError("--budget: not one point ran")
    answer = closest if closest is not None else top
    run = answer.worst_run
    seed = search.seeds(answer.index)[run]
    sets = [f"{k}={t}" for k, t in zip(box.names, answer.texts)] + [f"{SEED_KEY}={seed}"]
    listed = run_settings(binary, replace(world, sets=(*world.sets, *sets)), "the worst world's settings are refused")
    verdict = "falsified" if answer.robustness < 0 else "not falsified"
    header = [f"{verdict} {requirement.name}: the worst world reactc falsify found for {o.spec}",
              f"point {answer.index} ({answer.method}), run {run}: robustness {_num(answer.runs[run])}, "
              f"outcome {answer.outcomes[run]}", ""]
    first = _world_run(binary, world, sets, out / "falsified.json")
    toml, params = scenario_toml(first["scenario"], listed, header)
    toml_path = out / "falsified.toml"
    write_whole(toml_path, toml)
    trace, report = out / "falsified.csv", out / "falsified.json"
    command = replay_command(o, toml_path, params)
    write_whole(out / "replay.sh", "#!/bin/sh\n# the worst world of the falsification, replayed\n"
                + command + "\n", mode=0o755)
    inv = replace(world, scenario=str(toml_path), sets=tuple(params), trace=str(trace), report=str(report))
    subprocess.run(inv.argv(binary), capture_output=True, text=True)
    data = read_report(report)
    replayed = None
    if data is not None:
        replayed = {"outcome": data.get("outcome"), "robustness": requirement.robustness(data)}
        if replayed["outcome"] != answer.outcomes[run] or replayed["robustness"] != answer.runs[run]:
            print(f"reactc: warning: the replay of {toml_path} ended {replayed['outcome']} with robustness "
                  f"{_num(replayed['robustness'])}, not as the search's episode did ({answer.outcomes[run]}, "
                  f"{_num(answer.runs[run])})", file=sys.stderr)
    pictures = []
    if o.plot and data is not None:
        try:
            from .. import plot

            plot.plot(str(trace), str(out / "falsified.png"), report=str(report), spec=o.spec, real=o.real)
            pictures.append(str(out / "falsified.png"))
        except UsageError as e:
            print(f"reactc: falsified.png not drawn: {e}", file=sys.stderr)
        png = convergence_png(search.history, requirement.name)
        if png is not None:
            write_whole(out / "convergence.png", png)
            pictures.append(str(out / "convergence.png"))

    def first_counterexample(pts: list[Point]):
        bad = [p for p in pts if p.robustness < 0]
        return bad[0].spent if bad else None

    per_method = {}
    for name in names:
        pts = found.get(name, [])
        low = min(pts, key=lambda p: (p.robustness, p.index)) if pts else None
        per_method[name] = {"episodes": pts[-1].spent if pts else 0,
                            "episodes_to_counterexample": first_counterexample(pts),
                            "lowest_robustness": None if low is None else _num(low.robustness),
                            "at": None if low is None else dict(zip(box.names, map(float, low.texts))),
                            "restarts": max((p.restart for p in pts), default=0)}
    nominal = box.nominal()
    summary = {
        "reactc": __version__, "spec": o.spec, "scenario": o.scenario, "sets": o.sets, "backend": o.backend,
        "model": o.model, "require": requirement.name, "boolean": requirement.boolean,
        "box": {k: [lo, hi] for k, lo, hi in zip(box.names, box.low, box.high)},
        "nominal": dict(zip(box.names, nominal)),
        "methods": names, "budget": o.budget, "runs_per_point": o.runs, "aggregate": o.aggregate,
        "population": population, "restarts": o.restarts, "seed": o.seed,
        "falsified": answer.robustness < 0, "robustness": _num(top.robustness),
        "at": dict(zip(box.names, map(float, top.texts))), "point": top.index,
        "episodes": sum(len(p.runs) for p in search.history),
        "per_method": per_method, "seconds": round(elapsed, 3),
        "replay": {"scenario": str(toml_path), "command": command, "seed": seed, "run": run,
                   "outcome": answer.outcomes[run], "robustness": _num(answer.runs[run]),
                   "replayed": None if replayed is None else {**replayed, "robustness": _num(replayed["robustness"])}},
    }
    if closest is not None:
        summary["closest"] = {"point": closest.index, "robustness": _num(closest.robustness),
                              "at": dict(zip(box.names, map(float, closest.texts))),
                              "distance": box.distance([float(t) for t in closest.texts]),
                              "error": {k: abs(float(t) - n) for k, t, n in zip(box.names, closest.texts, nominal)},
                              "episodes": sum(len(p.runs) for p in search.history if p.phase == "distance")}
    write_whole(out / "summary.json", json.dumps(summary, indent=1) + "\n")
    write_whole(out / "history.csv", history_csv(search.history, box, search.seeds))

    lines = []
    if top.robustness < 0:
        lines.append(f"falsified {requirement.name}: robustness {top.robustness:+.4g} at {_where(box, top)} "
                     f"after {top.spent} episodes ({top.method})")
    else:
        lines.append(f"not falsified in {summary['episodes']} episodes: lowest robustness {top.robustness:+.4g} "
                     f"at {_where(box, top)}")
    for name in names if len(names) > 1 else []:
        m = per_method[name]
        got = m["episodes_to_counterexample"]
        lines.append(f"  {name}: " + (f"first counterexample after {got} episodes" if got is not None else
                                     f"none in {m['episodes']} episodes") + f", lowest robustness {m['lowest_robustness']}")
    if closest is not None:
        c = summary["closest"]
        lines.append("closest counterexample: " + ", ".join(
            f"{k}={v:.4g} (error {c['error'][k]:.4g})" for k, v in c["at"].items())
            + f"; distance {c['distance']:.4g} of the box, {c['episodes']} episodes")
    lines.append(f"replay: {command}")
    lines.append(f"wrote {out / 'history.csv'}, {out / 'summary.json'}, {toml_path}"
                 + "".join(f", {p}" for p in pictures))
    return lines
