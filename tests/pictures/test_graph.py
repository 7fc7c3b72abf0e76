"""`reactc graph`: the task graph names every task, subspace and reaction; its DOT parses
with Graphviz; spec text cannot break out of a label; broken partitions are drawn with
their gaps and overlaps in red at the witness; bad output names are refused."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from reactc.driver import front_end
from reactc.pictures.graph import html, task_graph
from reactc.pictures.maps import draw_partition

ROOT = Path(__file__).resolve().parents[2]
DIAG = ROOT / "tests" / "diagnostics"
SPECS = sorted((ROOT / "examples").glob("*/*.react")) + sorted((ROOT / "examples").glob("*/refine/*.react")) + \
    sorted((ROOT / "tests" / "golden").glob("*/spec.react"))[:6]
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")


@pytest.fixture
def graph(reactc):
    """`reactc graph ARGS`, run from the checkout."""
    return lambda *args: reactc("graph", *args, cwd=ROOT)


def names_in(spec_path: Path) -> set[str]:
    spec = front_end(str(spec_path)).model.spec
    out = {t.name for t in spec.tasks} | {r.name for t in spec.tasks for r in t.reactions}
    out |= {s.ident.name for t in spec.tasks for p in t.partitions for s in p.subspaces if s.ident}
    return out


@needs_dot
@pytest.mark.parametrize("spec", SPECS, ids=lambda p: str(p.relative_to(ROOT)))
def test_svg_names_every_task_subspace_and_reaction(spec: Path, tmp_path: Path, graph) -> None:
    done = graph(str(spec), "-o", str(tmp_path / "g.svg"))
    assert done.returncode == 0, done.stderr
    svg = (tmp_path / "g.svg").read_text()
    texts = set(re.findall(r">([^<>]*)</text>", svg))
    words = {w for t in texts for w in re.split(r"[\s:,()]+", t)}
    missing = names_in(spec) - words
    assert not missing, f"not in the SVG: {missing}"
    for line in done.stdout.splitlines():
        assert Path(line.removeprefix("wrote ")).is_file()


@needs_dot
def test_conveyor_graph_shows_the_paper_structure(tmp_path: Path) -> None:
    dot = task_graph(front_end(str(ROOT / "examples/conveyor/conveyor.react")).model.spec,
                     front_end(str(ROOT / "examples/conveyor/conveyor.react")).source)
    assert re.search(r"task0 -> task1 \[label=<until holds>\]", dot)
    assert re.search(r"task2 -> halt\d \[label=<B00 ends>\]", dot)
    assert 'halt error &quot;object too large&quot;' in dot
    assert "main reaction B00</b></font>: steps i_T - 2, atomic step, atomic step" in dot
    assert "<td align=\"left\">v == 0b01</td><td align=\"left\" port=\"s1\">B01</td>" in dot
    done = subprocess.run(["dot", "-Tcanon"], input=dot, capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "", done.stderr


def test_dot_without_graphviz_and_its_error_for_svg(tmp_path: Path, reactc) -> None:
    env = {"PATH": str(tmp_path), "HOME": str(tmp_path), "REACTC_CACHE": str(tmp_path / "cache")}
    spec = str(ROOT / "examples/conveyor/conveyor.react")
    done = reactc("graph", spec, "-o", str(tmp_path / "g.dot"), "--no-maps", cwd=ROOT, env=env)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "g.dot").read_text().startswith("digraph reactc {")
    done = reactc("graph", spec, "-o", str(tmp_path / "g.svg"), cwd=ROOT, env=env)
    assert done.returncode == 2
    assert "needs Graphviz's dot" in done.stderr and "apt-get install graphviz" in done.stderr
    assert not (tmp_path / "g.svg").exists()


@pytest.mark.parametrize("out,message", [("g.txt", "must end in .dot, .svg or .png"), ("g", "must end in")])
def test_bad_output_names(tmp_path: Path, out: str, message: str, graph) -> None:
    done = graph(str(ROOT / "examples/conveyor/conveyor.react"), "-o", str(tmp_path / out))
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_spec_with_syntax_errors_draws_nothing(tmp_path: Path, graph) -> None:
    bad = tmp_path / "bad.react"
    bad.write_text("controller x\nperiod 10 ms\ntask t {\n")
    done = graph(str(bad), "-o", str(tmp_path / "g.dot"))
    assert done.returncode == 2 and "does not parse" in done.stderr
    assert not (tmp_path / "g.dot").exists()


def test_html_escaping_keeps_spec_text_inside_its_label() -> None:
    assert html('a<b>&"c"\n]') == "a&lt;b&gt;&amp;&quot;c&quot; &#93;"
    assert html("é\x00\x1b") == "&#233;&#0;&#27;"


@needs_dot
def test_hostile_message_stays_a_label(tmp_path: Path, graph) -> None:
    spec = tmp_path / "evil.react"
    spec.write_text('controller evil\nperiod 10 ms\neffector m\nreceptor d : real [0 .. 1]\n'
                    'task t {\n  partition {\n    a: d < 0.5 -> continue\n'
                    '    b: d >= 0.5 -> halt error "</td></tr></table>>]; x [label=1]; y -> z; <b>é"\n  }\n'
                    '  main reaction r { step { m += 1 } }\n}\n')
    done = graph(str(spec), "-o", str(tmp_path / "g.dot"), "--no-maps")
    assert done.returncode == 0, done.stderr
    dot = (tmp_path / "g.dot").read_text()
    canon = subprocess.run(["dot", "-Tcanon"], input=dot, capture_output=True, text=True)
    assert canon.returncode == 0, canon.stderr
    nodes = set(re.findall(r"^\s*(\w+)\s+\[", canon.stdout, re.M)) - {"graph", "node", "edge"}
    assert nodes == {"start", "task0", "halt0", "halt1"}, nodes
    import html as xml

    svg = subprocess.run(["dot", "-Tsvg"], input=dot, capture_output=True, text=True).stdout
    texts = [xml.unescape(t) for t in re.findall(r">([^<>]*)</text>", svg)]
    assert 'halt error "</td></tr></table>>]; x [label=1]; y -> z; <b>é"' in texts


def drawing(name: str):
    fe = front_end(str(DIAG / f"{name}.react"))
    assert fe.model is None and fe.proof is not None  # broken on purpose, and proven all the same
    (task,) = [t for t in fe.checked.spec.tasks if t.partitions]
    return draw_partition(fe.checked, fe.proof, task)


@pytest.mark.parametrize("name,witness", [("partition_gap_boundary", 0.3), ("partition_overlap_boundary", 0.3)])
def test_interval_gap_and_overlap_are_red_at_the_witness(name: str, witness: float) -> None:
    d = drawing(name)
    assert d.kind == "intervals" and d.broken
    assert [m["d"] for m in d.marks] == [witness]
    assert any(p.lo <= witness <= p.hi for p in d.bad)
    red = [ln for ln in d.figure.axes[0].get_lines() if ln.get_color() == "#d1242f"]
    assert any(min(ln.get_xdata()) <= witness <= max(ln.get_xdata()) for ln in red)


@pytest.mark.parametrize("name,reading", [("partition_overlap_bits", {"v": 1}), ("partition_gap_bits", {"v": 2})])
def test_table_rows_of_gaps_and_overlaps_are_red(name: str, reading: dict) -> None:
    d = drawing(name)
    assert d.kind == "table" and d.broken and d.bad == [reading]
    table = d.figure.axes[0].tables[0]
    cells = table.get_celld()
    red_rows = {r for (r, c), cell in cells.items() if r > 0 and cell.get_facecolor()[:3] == (209 / 255, 36 / 255, 47 / 255)}
    assert len(red_rows) == 1
    (row,) = red_rows
    assert cells[(row, 0)].get_text().get_text() == f"0b{reading['v']:02b}"


def test_two_readings_map_is_red_at_the_witness() -> None:
    d = drawing("partition_mixed_bool_real")
    assert d.kind == "grid" and d.broken
    xs, ys, index, red = d.cells
    (w,) = d.marks
    col = min(range(len(xs)), key=lambda i: abs(xs[i] - w["G1"]))
    row = min(range(len(ys)), key=lambda i: abs(ys[i] - w["d"]))
    assert index[row, col] == red
    assert index[0, 0] != red  # G1 false: idle


def test_a_sound_partition_has_no_red() -> None:
    fe = front_end(str(ROOT / "examples/distance/distance.react"))
    (task,) = [t for t in fe.model.spec.tasks if t.partitions]
    d = draw_partition(fe.model, fe.proof, task)
    assert d.kind == "intervals" and not d.broken and d.bad == []


@needs_dot
def test_broken_spec_is_drawn_and_exits_1(tmp_path: Path, graph) -> None:
    done = graph(str(DIAG / "partition_gap_boundary.react"), "-o", str(tmp_path / "g.svg"))
    assert done.returncode == 1
    assert "does not cover every reading" in done.stderr and "gaps and overlaps in red, witness d = 0.3" in done.stderr
    assert (tmp_path / "g.svg").is_file() and (tmp_path / "g.go.partition.svg").is_file()


def test_check_does_not_import_plotting() -> None:
    done = subprocess.run([sys.executable, "-X", "importtime", "-m", "reactc", "check",
                           str(ROOT / "examples/conveyor/conveyor.react")], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0
    imported = {line.split("|")[-1].strip().split(".")[0] for line in done.stderr.splitlines() if "|" in line}
    assert not imported & {"matplotlib", "numpy", "tqdm", "distributed", "jinja2"}, imported & {"matplotlib", "numpy"}
