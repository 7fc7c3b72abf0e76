"""`reactc plot`: the panels a trace gives (checked on matplotlib's objects, not pixels), the
report's and the world trace's marks, every example's trace, and bad inputs (exit 2, one
line, nothing written)."""

from __future__ import annotations

import shlex
import struct
import subprocess
import sys
from pathlib import Path

import pytest

from reactc import plot
from reactc.cli import main

ROOT = Path(__file__).resolve().parents[2]
CONVEYOR = ROOT / "examples" / "conveyor"
NOMINAL = CONVEYOR / "scenarios" / "nominal.toml"
OFFSET = CONVEYOR / "scenarios" / "offset.toml"

HAND_HEADER = "t,task,subspace,reaction,step,G3,x_t,v,robot.x,robot.y,gripper"


def hand_trace(path: Path, rows: int = 20) -> Path:
    """A trace as a binary writes one: a bool receptor, a real and an int virtual, effectors."""
    lines = [HAND_HEADER]
    for k in range(rows):
        task, sub, reaction = ("measure", "", "wait") if k < 8 else ("grasp", "V00" if k % 5 else "V01", "B00")
        lines.append(f"{k * 0.002:.17g},{task},{sub},{reaction},{k % 4 + 1},{k % 3 == 0:d},"
                     f"{0.1 * k:.17g},{k % 4},{0.3 + 0.001 * k:.17g},{-0.05 + 0.002 * k:.17g},0.06")
    path.write_text("\n".join(lines) + "\n")
    return path


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def by_label(fig) -> dict:
    return {ax.get_label(): ax for ax in fig.get_axes()}


@pytest.fixture
def cli_figures(monkeypatch: pytest.MonkeyPatch) -> list:
    """The figures `reactc plot` builds in this test, in order: a test checks the figure the
    command rendered, rather than building it again."""
    made = []
    build = plot.figure

    def figure(*args, **kwargs):
        made.append(build(*args, **kwargs))
        return made[-1]

    monkeypatch.setattr(plot, "figure", figure)
    return made


def mark_labels(ax) -> list[str]:
    """The labels of the vertical marks (halt, fault, impact), written over the top panel."""
    return [t.get_text() for t in ax.texts if t.get_gid() == "mark"]


# --- the panels of a hand-made trace -------------------------------------------------------

def test_hand_made_trace_has_a_panel_per_column(tmp_path: Path, cli_figures: list) -> None:
    trace = hand_trace(tmp_path / "t.csv")
    out = tmp_path / "t.png"
    assert main(["plot", str(trace), "-o", str(out), "-q"]) == 0
    (fig,) = cli_figures
    axes = fig.get_axes()
    assert [ax.get_label() for ax in axes] == ["task", "subspace", "reaction", "G3", "x_t", "v",
                                               "robot.x", "robot.y", "gripper"]
    assert [ax.get_ylabel() for ax in axes] == [ax.get_label() for ax in axes]
    panels = by_label(fig)
    # G3 is 0/1 only: a band (no y ticks); the categories are bands with a legend of their values
    assert list(panels["G3"].get_yticks()) == [] and panels["G3"].get_ylim() == (0, 1)
    legend = [t.get_text() for t in panels["reaction"].get_legend().get_texts()]
    assert legend == ["wait", "B00"]
    assert [t.get_text() for t in panels["subspace"].get_legend().get_texts()] == ["V00", "V01"]
    # curves share the time axis, which ends with the last period
    assert len(panels["robot.x"].get_lines()) == 1
    assert panels["gripper"].get_xlim() == pytest.approx((0.0, 0.04))
    assert panels["gripper"].get_xlabel() == "t [s]"
    # 11 in wide; 1.1 in of margins, four 0.45 in bands, five 1.1 in curves; 100 dpi
    assert png_size(out) == (1100, 840)
    assert [p.name for p in tmp_path.iterdir()] != [] and not list(tmp_path.glob(".*tmp"))


def test_columns_told_apart_without_and_with_the_spec(tmp_path: Path) -> None:
    trace = plot.read_trace(str(hand_trace(tmp_path / "t.csv")))
    kinds = {s.name: (s.role, s.ty) for s in plot.classify(trace)}
    assert kinds == {"G3": ("value", "bool"), "x_t": ("value", "real"), "v": ("value", "int"),
                     "robot.x": ("effector", "real"), "robot.y": ("effector", "real"),
                     "gripper": ("effector", "real")}  # after robot.*: an effector, scalar or not


def test_only_picks_panels_in_its_order(tmp_path: Path) -> None:
    trace = hand_trace(tmp_path / "t.csv")
    fig = plot.figure(str(trace), only="robot.x,G3,task,G3")
    assert [ax.get_label() for ax in fig.get_axes()] == ["robot.x", "G3", "task"]
    out = tmp_path / "t.svg"
    assert main(["plot", str(trace), "--only", "robot.x,G3,task", "-o", str(out), "-q"]) == 0
    assert out.read_text().startswith("<?xml")


def test_time_window(tmp_path: Path) -> None:
    trace = hand_trace(tmp_path / "t.csv")
    fig = plot.figure(str(trace), window="0.01:0.02")
    assert by_label(fig)["task"].get_xlim() == pytest.approx((0.01, 0.022))
    fig = plot.figure(str(trace), window=":0.004")
    assert by_label(fig)["task"].get_xlim() == pytest.approx((0.0, 0.006))


def test_the_same_inputs_give_the_same_bytes(tmp_path: Path) -> None:
    trace = hand_trace(tmp_path / "t.csv")
    for suffix in ("png", "svg"):
        a, b = tmp_path / f"a.{suffix}", tmp_path / f"b.{suffix}"
        assert main(["plot", str(trace), "-o", str(a), "-q"]) == 0
        assert main(["plot", str(trace), "-o", str(b), "-q"]) == 0
        assert a.read_bytes() == b.read_bytes()


def test_a_fault_row_is_marked(tmp_path: Path) -> None:
    trace = hand_trace(tmp_path / "t.csv")
    text = trace.read_text().rstrip("\n").split("\n")
    text[-1] = text[-1].replace(",grasp,V00,B00,", ",grasp,fault,,").replace(",grasp,V01,B00,", ",grasp,fault,,")
    trace.write_text("\n".join(text) + "\n")
    fig = plot.figure(str(trace))
    panels = by_label(fig)
    assert "fault" in [t.get_text() for t in panels["subspace"].get_legend().get_texts()]
    assert mark_labels(panels["task"]) == ["fault"]
    assert any(line.get_xdata()[0] == pytest.approx(0.038) for line in panels["v"].get_lines()[1:])


def test_matplotlib_is_only_imported_by_plot() -> None:
    code = ("import sys; from reactc.cli import main; import reactc.plot; "
            f"main(['check', '-q', {str(CONVEYOR / 'conveyor.react')!r}]); "
            "print('matplotlib' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.strip() == "False", done.stderr


# --- runs of the examples ------------------------------------------------------------------

@pytest.fixture
def nominal(runtime_build: Path, tmp_path: Path, reactc) -> dict[str, Path]:
    """The conveyor's nominal run: trace, report and world trace (through `reactc run --world`)."""
    files = {k: tmp_path / f"nominal.{k}" for k in ("csv", "json")} | {"world": tmp_path / "world" / "w.csv"}
    done = reactc("run", str(CONVEYOR / "conveyor.react"), "--scenario", str(NOMINAL), "--trace",
                      str(files["csv"]), "--report", str(files["json"]), "--world", str(files["world"]))
    assert done.returncode == 0, done.stderr
    assert f"world trace: {files['world']}" in done.stdout
    return files


def test_nominal_with_report_and_world(nominal: dict[str, Path], tmp_path: Path, cli_figures: list) -> None:
    spec = str(CONVEYOR / "conveyor.react")
    out = tmp_path / "nominal.png"
    assert main(["plot", str(nominal["csv"]), "--report", str(nominal["json"]), "--world",
                 str(nominal["world"]), "--spec", spec, "-o", str(out), "-q"]) == 0
    (fig,) = cli_figures
    panels = by_label(fig)
    assert {"world:x", "world:y", "world:top"} <= set(panels)
    assert panels["world:x"].get_ylabel() == "tips x −\ncylinder x [m]"
    assert panels["world:top"].get_xlabel() == "x − cylinder x [m] (along the belt)"
    assert mark_labels(panels["task"]) == ["halt ok: grasped"]
    assert "outcome: grasped, no impact, 2938 periods" in fig._suptitle.get_text()
    # with the spec v is the int it is declared (0 throughout), not a 0/1 band
    assert list(panels["v"].get_yticks()) != [] and panels["G1"].get_ylim() == (0, 1)
    width, height = png_size(out)
    assert width == 1650 and height == round(100 * fig.get_size_inches()[1])


def test_offset_impact_is_marked(runtime_build: Path, tmp_path: Path, reactc) -> None:
    trace, report, world = tmp_path / "t.csv", tmp_path / "r.json", tmp_path / "w.csv"
    done = reactc("run", str(CONVEYOR / "conveyor.react"), "--scenario", str(OFFSET), "--set", "delta_fast=1",
                      "--set", "delta_slow=1", "--trace", str(trace), "--report", str(report), "--world", str(world))
    assert done.returncode == 4, done.stderr
    fig = plot.figure(str(trace), str(report), str(world), only="task,G4,world:x,world:top")
    panels = by_label(fig)
    assert mark_labels(panels["task"]) == ["ran out: impact", "impact at 10.206 s"]
    top = [line.get_label() for line in panels["world:top"].get_lines()]
    assert "impact, t = 10.206 s" in top
    # without the report the world trace's impact row is marked all the same
    fig = plot.figure(str(trace), world=str(world), only="task")
    assert mark_labels(by_label(fig)["task"]) == ["impact at 10.206 s"]


def _example_runs() -> list[tuple[Path, list[str]]]:
    """Every example spec, with how its trace is made: its replay input beside it, else the
    conveyor's nominal world."""
    runs = []
    for spec in sorted((ROOT / "examples").rglob("*.react")):
        replays = sorted(spec.parent.glob("*.csv"))
        how = ["--backend", "replay", "--input", str(replays[0])] if replays else ["--scenario", str(NOMINAL)]
        runs.append((spec, how))
    return runs


@pytest.mark.parametrize("spec,how", _example_runs(), ids=lambda v: v.stem if isinstance(v, Path) else "")
def test_every_examples_trace_plots(runtime_build: Path, tmp_path: Path, spec: Path, how: list[str],
                                    reactc) -> None:
    trace, report = tmp_path / "t.csv", tmp_path / "r.json"
    done = reactc("run", str(spec), *how, "--trace", str(trace), "--report", str(report))
    assert trace.exists(), done.stderr
    # with --spec (the kinds from the spec) for every example; by the values alone (no
    # --spec) once, for the conveyor (test_columns_told_apart_without_and_with_the_spec covers the rules)
    for extra in ([["--spec", str(spec)]] + ([[]] if spec.stem == "conveyor" else [])):
        out = tmp_path / "plot.png"
        done = reactc("plot", str(trace), "--report", str(report), *extra, "-o", str(out))
        assert done.returncode == 0, done.stderr
        assert png_size(out)[0] == 1100


# --- bad inputs ----------------------------------------------------------------------------

BAD_INPUTS = [
    # (name, files to write, arguments after TRACE, message)
    ("missing", {}, [], "cannot read {d}/t.csv: No such file or directory"),
    ("binary", {"t.csv": b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR"}, [], "{d}/t.csv:1: not a trace CSV"),
    ("nul", {"t.csv": HAND_HEADER.encode() + b"\n0,a,,,1,0\0,1,1,1,1,1\n"}, [], "{d}/t.csv:2: NUL byte in the line"),
    ("no-fixed-columns", {"t.csv": b"t,range\n0,1\n"}, [],
     "{d}/t.csv:1: not a trace CSV (t,task,subspace,reaction,step, then the values): the header has no "
     "columns 'task', 'subspace', 'reaction', 'step'"),
    ("bad-number", {"t.csv": b"t,task,subspace,reaction,step,x\n0,a,,,1,1\n0.1,a,,,1,1,5\n"}, [],
     "{d}/t.csv:3: row has 7 fields, the header has 6"),
    ("unparseable", {"t.csv": b"t,task,subspace,reaction,step,x\n0,a,,,1,1\n0.1,a,,,1,0x1\n"}, [],
     "{d}/t.csv:3: column 'x': '0x1' is not a number"),
    ("only-header", {"t.csv": b"t,task,subspace,reaction,step\n"}, [], "{d}/t.csv: no rows to plot"),
    ("only-unknown", None, ["--only", "robot.x,robot.q"],
     "--only: no panel 'robot.q' in {d}/t.csv; the panels are task,subspace,reaction,G3,x_t,v,robot.x,"
     "robot.y,gripper"),
    ("only-world", None, ["--only", "world:top"], "(the world:* panels need --world W.csv)"),
    ("format", None, ["-o", "{d}/out.jpg"], "the image is written as .png or .svg"),
    ("report-not-json", {"r.json": b"{oops"}, ["--report", "{d}/r.json"], "{d}/r.json:1: not a JSON report"),
    ("report-other-run", {"r.json": b'{"cycles": 7}'}, ["--report", "{d}/r.json"],
     "the report counts 7 periods, but {d}/t.csv has 20 rows"),
    ("world-not-world", None, ["--world", "{d}/t.csv"], "{d}/t.csv:1: not a world trace CSV"),
    ("spec-other", None, ["--spec", str(ROOT / "examples" / "distance" / "distance.react")],
     "{d}/t.csv:1: not a trace of controller 'keep_distance'"),
    ("time", None, ["--time", "5:1"], "--time 5:1: T0 must not be after T1"),
    ("out-dir", None, ["-o", "{d}/t.csv/x.png"], "cannot write {d}/t.csv/x.png"),
]


@pytest.mark.parametrize("name,files,args,message", BAD_INPUTS, ids=[b[0] for b in BAD_INPUTS])
def test_bad_input_is_exit_2_and_writes_nothing(tmp_path: Path, name: str, files: dict | None, args: list[str],
                                                message: str, reactc) -> None:
    d = tmp_path
    if name != "missing" and "t.csv" not in (files or {}):
        hand_trace(d / "t.csv")
    for fname, data in (files or {}).items():
        (d / fname).write_bytes(data)
    out = d / "out.png"
    out.write_bytes(b"old")  # a failed plot leaves what was there
    before = sorted(p.name for p in d.iterdir())
    args = [a.format(d=d) for a in args]
    if "-o" not in args:
        args += ["-o", str(out)]
    done = reactc("plot", str(d / "t.csv"), *args)
    assert done.returncode == 2, done.stderr
    assert done.stderr == f"reactc: error: {done.stderr.removeprefix('reactc: error: ')}"
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert message.format(d=d) in done.stderr
    assert sorted(p.name for p in d.iterdir()) == before and out.read_bytes() == b"old"


def doc_commands() -> list[str]:
    """The `reactc ...` commands of docs/plot.md's examples, continuation lines joined."""
    text = (ROOT / "docs" / "plot.md").read_text().replace("\\\n", " ")
    lines = [line.strip() for line in text.splitlines() if line.startswith("    reactc ")]
    return [line for line in lines if "-o F.png|F.svg" not in line and "[" not in line]


def test_the_docs_commands_run_as_written(runtime_build: Path, tmp_path: Path, reactc) -> None:
    commands = doc_commands()
    assert len(commands) == 5
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    for command in commands:
        done = reactc(*shlex.split(command)[1:], cwd=tmp_path)
        assert done.returncode == 0, f"{command}\n{done.stderr}"
    assert {p.name for p in (tmp_path / "out").glob("*.*g")} == {"nominal.png", "grasp.png", "distance.svg"}
