"""Where a run's requirements are reported: the report JSON (verdict, robustness, first
violation), the --batch results and a sweep's episodes.csv and summary.json (req.NAME and
rob.NAME, satisfaction rates with Wilson intervals, robustness quantiles), `reactc plot`'s
robustness panel, `reactc report`'s table and `reactc graph`'s else edges."""

from __future__ import annotations

import csv
import io
import json
import subprocess
from pathlib import Path

import pytest

from reactc.compilation import Compilation
from reactc.pictures.graph import task_graph
from reactc.pictures.report import requirements_table
from reactc.plot import figure
from reactc.source import Source
from reactc.sweep.stats import quantiles, summarize_requirements

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.xdist_group("requirements_reporting")

SPEC = """\
controller rep
period 1 s
param lim = 2
effector e
receptor x : real
require below: x < lim
require soon: eventually[0 s, 2 s] x > 3
task go until time > 100 {
  require fast: not historically[0 s, 2 s] reaction == Slow else Slow
  partition {
    N: x < 100 -> continue
    O: otherwise -> Slow
  }
  main reaction m { repeat { e += 1 } }
  reaction Slow { step { e -= 1 } }
}
"""
INPUT = [1, 4, 1, 1, 1, 2.5, 1]


@pytest.fixture(scope="module")
def built(tmp_path_factory, runtime_build) -> tuple[Path, Path, Path]:
    d = tmp_path_factory.mktemp("rep")
    spec = d / "rep.react"
    spec.write_text(SPEC)
    comp = Compilation.of(str(spec))
    binary = comp.build(d / "out")
    inp = d / "in.csv"
    inp.write_text("t,x\n" + "".join(f"{i},{v}\n" for i, v in enumerate(INPUT)))
    return spec, binary, inp


def run(binary: Path, inp: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(binary), "--backend", "replay", "--input", str(inp), *args],
                          capture_output=True, text=True, timeout=60)


def test_the_report_says_how_each_requirement_went(built, tmp_path: Path) -> None:
    _, binary, inp = built
    done = run(binary, inp, "--report", str(tmp_path / "r.json"), "--trace", str(tmp_path / "t.csv"))
    assert done.returncode == 4, done.stderr
    req = json.loads((tmp_path / "r.json").read_text())["requirements"]
    assert list(req) == ["below", "soon", "fast"]
    assert req["below"] == {"verdict": "violated", "robustness": -2, "first_violation_period": 1,
                            "first_violation_time": 1, "first_fault_period": None, "periods": 7,
                            "horizon": 0, "formula": "x < lim"}
    # x > 3 within 2 s: from period 2 on nothing reaches 3 (the last periods judged at the end)
    assert req["soon"]["verdict"] == "violated" and req["soon"]["first_violation_period"] == 2
    assert req["soon"]["robustness"] == -2 and req["soon"]["horizon"] == 2 and req["soon"]["periods"] == 7
    assert req["fast"]["verdict"] == "satisfied" and req["fast"]["robustness"] == "inf"
    header = (tmp_path / "t.csv").read_text().splitlines()[0].split(",")
    assert header[-3:] == ["rob.below", "rob.soon", "rob.fast"]


def test_batch_results_carry_each_requirements_verdict_and_robustness(built) -> None:
    _, binary, inp = built
    done = subprocess.run([str(binary), "--backend", "replay", "--input", str(inp), "--batch", "-",
                           "--results", "-"], input="lim\n2\n5\n", capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    rows = list(csv.DictReader(io.StringIO(done.stdout)))
    assert list(rows[0])[-6:] == ["req.below", "rob.below", "req.soon", "rob.soon", "req.fast", "rob.fast"]
    assert [(r["req.below"], r["rob.below"]) for r in rows] == [("violated", "-2"), ("satisfied", "1")]
    assert rows[0]["req.fast"] == "satisfied" and rows[0]["rob.fast"] == "inf"


def test_a_summary_gives_rates_with_intervals_and_quantiles() -> None:
    rows = [{"req.a": v, "rob.a": r} for v, r in
            [("satisfied", "0.5"), ("satisfied", "1"), ("violated", "-2"), ("fault", "nan")]]
    got = summarize_requirements(rows)["a"]
    assert got["episodes"] == 4 and got["violated"] == 1 and got["fault"] == 1
    assert got["satisfied"]["count"] == 2 and got["satisfied"]["rate"] == 0.5
    assert 0.15 < got["satisfied"]["low"] < 0.5 < got["satisfied"]["high"] < 0.86  # Wilson, 95 %
    assert got["robustness"]["min"] == -2 and got["robustness"]["max"] == 1  # the NaN left out
    assert got["robustness"]["median"] == 0.5
    assert quantiles([float("inf"), 1.0])["max"] == "inf"


def test_the_plot_draws_a_robustness_panel_with_the_violation_marked(built, tmp_path: Path) -> None:
    _, binary, inp = built
    run(binary, inp, "--report", str(tmp_path / "r.json"), "--trace", str(tmp_path / "t.csv"))
    fig = figure(str(tmp_path / "t.csv"), report=str(tmp_path / "r.json"))
    axes = {ax.get_label(): ax for ax in fig.axes}
    assert {"rob.below", "rob.soon", "rob.fast"} <= set(axes)
    marks = [t.get_text() for t in axes["rob.below"].texts if t.get_gid() == "violation"]
    assert marks == [" violated at 1 s"]
    # rob.soon judges period n - 2 in the row of period n: drawn at the period it judges
    (line,) = axes["rob.soon"].get_lines()[:1]
    assert list(line.get_xdata())[0] == 0.0


def test_the_report_page_lists_the_requirements() -> None:
    table = requirements_table({"below": {"verdict": "violated", "robustness": -2, "first_violation_time": 1,
                                          "first_violation_period": 1, "formula": "x < lim"}})
    assert "<td>below</td><td>violated</td><td>-2</td><td>1 s (period 1)</td><td>x &lt; lim</td>" in table


def test_the_graph_draws_an_else_reaction_edge(built) -> None:
    spec, _, _ = built
    comp = Compilation.of(str(spec))
    dot = task_graph(comp.front.model.spec, Source(str(spec), SPEC))
    assert "task0:q0:w -> task0:r1:w [label=<violated>" in dot  # fast: else Slow
    assert "<i>require</i> fast: not historically[0 s, 2 s&#93; reaction == Slow <i>else</i> Slow" in dot
    assert "<b>requirements</b> (in every task)" in dot
