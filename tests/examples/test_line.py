"""The production line end to end: examples/conveyor/line.react on scenarios/line.toml picks
every one of the 10 cylinders without an impact, and its recorded run, replayed, is
reproduced byte for byte by the binary's replay backend and by the interpreter."""

from __future__ import annotations

import io
import json
import subprocess
from pathlib import Path

import pytest

from reactc import interp
from reactc.run import outcome_line
from reactc.driver import front_end
from reactc.lower import lower

# The module's fixtures build and run once: under xdist the module stays on one worker.
pytestmark = pytest.mark.xdist_group("test_line")

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "examples" / "conveyor" / "line.react"
LINE = ROOT / "examples" / "conveyor" / "scenarios" / "line.toml"


@pytest.fixture(scope="module")
def binary(example_binary) -> Path:
    return example_binary(SPEC)


@pytest.fixture(scope="module")
def line_run(binary: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    where = tmp_path_factory.mktemp("line-run")
    trace, report = where / "line.csv", where / "line.json"
    done = subprocess.run([str(binary), "--backend", "sim", "--scenario", str(LINE),
                           "--trace", str(trace), "--report", str(report)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return trace, json.loads(report.read_text())


def test_every_cylinder_is_picked(line_run: tuple[Path, dict]) -> None:
    _, rep = line_run
    assert rep["outcome"] == "all_picked" and rep["halt"] == "ok"
    assert (rep["cylinders"], rep["picks"], rep["drops"], rep["impacts"]) == (10, 10, 0, 0)
    assert rep["impact"] is False
    # one pick per 0.3 m of belt at w = 0.05 m/s once the line runs: every 6 s
    gaps = [b - a for a, b in zip(rep["pick_times"], rep["pick_times"][1:])]
    assert all(g == pytest.approx(6.0, abs=0.01) for g in gaps[1:]), gaps
    assert rep["picks_per_minute"] == pytest.approx(10 / (rep["cycles"] * 0.002 / 60))
    assert rep["picks_per_minute"] > 8.5
    assert outcome_line(rep).startswith("outcome: all_picked, 10/10 picked, 0 drops, no impact, 8.")


def test_the_trace_goes_round_the_line(line_run: tuple[Path, dict]) -> None:
    trace, _ = line_run
    tasks = [row.split(",")[1] for row in trace.read_text().splitlines()[1:]]
    runs = [t for i, t in enumerate(tasks) if i == 0 or t != tasks[i - 1]]
    assert runs == ["measure", "approach", "grasp", "place"] * 10 + ["measure"]


def _initial_pose(report: dict) -> dict[str, float]:
    scenario = report["scenario"]
    pose = {f"init.robot.{k}": float(scenario[f"robot.init.{k}"]) for k in "xyzabc"}
    pose["init.gripper"] = float(scenario["gripper.init"])
    return pose


def test_the_line_replays_exactly(binary: Path, line_run: tuple[Path, dict], tmp_path: Path) -> None:
    sim_trace, rep = line_run
    pose = _initial_pose(rep)
    replayed = tmp_path / "replay.csv"
    sets = [x for k, v in pose.items() for x in ("--set", f"{k}={v!r}")]
    again = subprocess.run([str(binary), "--backend", "replay", "--input", str(sim_trace),
                            "--trace", str(replayed), *sets], capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert replayed.read_bytes() == sim_trace.read_bytes()

    fe = front_end(str(SPEC))
    out = io.StringIO()
    assert interp.run(lower(fe.model, str(SPEC), fe.source.text), sim_trace, out, pose) == 0
    assert out.getvalue().encode() == sim_trace.read_bytes()
