"""A recorded sim run, replayed with its starting pose, is reproduced byte for byte by the
generated controller under the replay backend and by the reference interpreter."""

from __future__ import annotations

import io
import json
import subprocess
from pathlib import Path

import pytest

from reactc import interp
from reactc.driver import front_end
from reactc.lower import lower

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
SCENARIOS = ROOT / "examples" / "conveyor" / "scenarios"


@pytest.fixture(scope="module")
def binary(example_binary) -> Path:
    return example_binary(SPEC)


def _initial_pose(report: Path) -> dict[str, float]:
    scenario = json.loads(report.read_text())["scenario"]
    pose = {f"init.robot.{k}": float(scenario[f"robot.init.{k}"]) for k in "xyzabc"}
    pose["init.gripper"] = float(scenario["gripper.init"])
    return pose


@pytest.mark.parametrize("scenario, code", [("nominal", 0), ("offset", 0), ("oversized", 1)])
def test_sim_run_replays_exactly(binary: Path, tmp_path: Path, scenario: str, code: int) -> None:
    sim_trace, report, replayed = tmp_path / "sim.csv", tmp_path / "r.json", tmp_path / "replay.csv"
    ran = subprocess.run([str(binary), "--backend", "sim", "--scenario", str(SCENARIOS / f"{scenario}.toml"),
                          "--trace", str(sim_trace), "--report", str(report)], capture_output=True, text=True)
    assert ran.returncode == code, ran.stderr
    pose = _initial_pose(report)
    sets = [x for k, v in pose.items() for x in ("--set", f"{k}={v!r}")]
    again = subprocess.run([str(binary), "--backend", "replay", "--input", str(sim_trace),
                            "--trace", str(replayed), *sets], capture_output=True, text=True)
    assert again.returncode == code, again.stderr
    assert replayed.read_bytes() == sim_trace.read_bytes()

    fe = front_end(str(SPEC))

    source, _, model = fe.source, fe.diags, fe.model
    out = io.StringIO()
    assert interp.run(lower(model, str(SPEC), source.text), sim_trace, out, pose) == code
    assert out.getvalue().encode() == sim_trace.read_bytes()


def test_replay_init_names_an_effector(binary: Path, tmp_path: Path) -> None:
    rows = tmp_path / "in.csv"
    rows.write_text("t,G1,G2,G3,G4\n0,0,0,0,0\n")
    done = subprocess.run([str(binary), "--backend", "replay", "--input", str(rows), "--set", "init.nosuch=1"],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert "init.nosuch names no effector output" in done.stderr
