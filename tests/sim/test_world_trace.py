"""The sim's world trace (--set sim.world_trace=F): one row of ground truth per period,
consistent with the controller's trace and the report, written whole or not at all, and
refused by a --batch."""

from __future__ import annotations

import csv
import math
import signal
import subprocess
import time
from pathlib import Path

import pytest

from .conftest import CONVEYOR, ROOT, SCENARIOS, run_controller

COLUMNS = ["t", "belt", "cylinder_x", "cylinder_y", "cylinder_z", "cylinder_r", "held",
           "tip_x", "tip_y", "tip_z", "opening", "rear_tip_x", "rear_tip_y", "rear_root_x",
           "rear_root_y", "front_tip_x", "front_tip_y", "front_root_x", "front_root_y",
           "G1", "G2", "G3", "G4", "impact"]
FINGER_LENGTH = 0.05  # gripper.finger_length of the example scenarios


def read_world(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        return list(reader.fieldnames or []), list(reader)


def leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


def test_nominal_world_matches_trace_and_report(handwritten: Path, tmp_path: Path) -> None:
    world = tmp_path / "world.csv"
    run = run_controller(handwritten, tmp_path, "--set", f"sim.world_trace={world}",
                         scenario="nominal")
    assert run.code == 0, run.stderr
    header, rows = read_world(world)
    assert header == COLUMNS
    # one row per period, on the trace's own clock (the same text, so they join on t)
    assert len(rows) == len(run.rows) == run.report["cycles"]
    assert [r["t"] for r in rows] == [r["t"] for r in run.rows]
    # no noise in nominal: each period's readings are the truth they were drawn from
    for w, r in zip(rows, run.rows):
        assert [w[g] for g in ("G1", "G2", "G3", "G4")] == [r[g] for g in ("G1", "G2", "G3", "G4")]
    assert all(r["impact"] == "0" for r in rows)
    # the jaws close in the next to last period; the last row is the world before the lift
    assert rows[-1]["held"] == "1" and rows[-2]["held"] == "0"
    assert run.report["final"]["held"] is True
    # the belt carries the cylinder: x = x0 + belt while it is not held
    for r in rows[:-1]:
        assert float(r["cylinder_x"]) == pytest.approx(0.15 + float(r["belt"]), abs=1e-12)
    # the fingers: jaws at tip_x -+ opening/2, bars reaching back by the finger length
    for r in rows[::50]:
        tip_x, opening = float(r["tip_x"]), float(r["opening"])
        assert float(r["rear_tip_x"]) == pytest.approx(tip_x - opening / 2, abs=1e-12)
        assert float(r["front_tip_x"]) == pytest.approx(tip_x + opening / 2, abs=1e-12)
        assert float(r["rear_root_y"]) == pytest.approx(float(r["tip_y"]) - FINGER_LENGTH, abs=1e-12)
        assert float(r["cylinder_r"]) == 0.02
    assert run.report["scenario"]["sim.world_trace"] == str(world)


def test_impact_row_is_at_the_reports_impact_time(handwritten: Path, tmp_path: Path) -> None:
    world = tmp_path / "world.csv"
    run = run_controller(handwritten, tmp_path, "--set", "delta_fast=1", "--set", "delta_slow=1",
                         "--set", f"sim.world_trace={world}", scenario="offset")
    rep = run.report
    assert rep["outcome"] == "impact" and run.code == 4  # ran to sim.max_time: still committed
    _, rows = read_world(world)
    hits = [i for i, r in enumerate(rows) if r["impact"] == "1"]
    assert hits == [rep["impact_cycle"]]
    assert float(rows[hits[0]]["t"]) == rep["impact_time"]
    # the calibration's yaw turns the fingers, which keep their length
    for r in rows[::100]:
        bar = math.hypot(float(r["rear_tip_x"]) - float(r["rear_root_x"]),
                         float(r["rear_tip_y"]) - float(r["rear_root_y"]))
        assert bar == pytest.approx(FINGER_LENGTH, abs=1e-12)
    assert float(rows[0]["front_tip_y"]) != float(rows[0]["rear_tip_y"])


def test_truth_is_before_the_noise(handwritten: Path, tmp_path: Path) -> None:
    world = tmp_path / "world.csv"
    run = run_controller(handwritten, tmp_path, "--set", f"sim.world_trace={world}",
                         scenario="noisy")
    _, rows = read_world(world)
    flips = sum(w[g] != r[g] for w, r in zip(rows, run.rows) for g in ("G3", "G4"))
    assert 0 < flips < len(rows) // 10  # sensor_noise = 0.01 flips some readings, not the truth


def test_no_world_trace_unless_asked(handwritten: Path, tmp_path: Path) -> None:
    run = run_controller(handwritten, tmp_path, "--set", "sim.max_time=0.01", scenario="nominal")
    assert run.report["scenario"]["sim.world_trace"] == ""
    assert leftovers(tmp_path) == ["run.csv", "run.json"]


@pytest.mark.parametrize("extra", [
    ("--set", "no.such.key=1"),                 # a later --set fails before the run
    ("--trace", "missing/dir/t.csv"),           # an output that cannot be created
    ("--set", "sim.max_time=-1"),               # a value out of range
], ids=["bad-key", "bad-trace", "bad-value"])
def test_a_usage_error_writes_no_world(handwritten: Path, tmp_path: Path, extra: tuple) -> None:
    out = tmp_path / "out"
    out.mkdir()
    done = subprocess.run([str(handwritten), "--scenario", str(SCENARIOS / "nominal.toml"),
                           "--set", f"sim.world_trace={out / 'w.csv'}", *extra],
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert leftovers(out) == []


def test_an_unwritable_world_trace_is_a_usage_error(handwritten: Path, tmp_path: Path) -> None:
    done = subprocess.run([str(handwritten), "--set", f"sim.world_trace={tmp_path / 'no' / 'w.csv'}"],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert "backend 'sim' cannot start: world trace: cannot write" in done.stderr
    # a write that fails (the disk is full) is found when the world trace is committed
    done = subprocess.run([str(handwritten), "--scenario", str(SCENARIOS / "nominal.toml"),
                           "--set", "sim.world_trace=/dev/full"], capture_output=True, text=True)
    assert done.returncode == 2
    assert "backend 'sim': world trace: cannot write '/dev/full'" in done.stderr


REFUSED = "sim.world_trace is written by a single run, not by a --batch"


@pytest.mark.parametrize("how", ["set", "column", "scenario"])
def test_a_batch_refuses_the_world_trace(handwritten: Path, tmp_path: Path, how: str) -> None:
    world, results = tmp_path / "w.csv", tmp_path / "r.csv"
    batch = tmp_path / "batch.csv"
    args = [str(handwritten), "--batch", str(batch), "--results", str(results)]
    if how == "column":
        batch.write_text(f'sim.seed,sim.world_trace\n1,""\n2,{world}\n')
    else:
        batch.write_text("sim.seed\n1\n2\n")
    if how == "set":
        args += ["--set", f"sim.world_trace={world}"]
    if how == "scenario":
        scenario = tmp_path / "s.toml"
        scenario.write_text(f'sim.world_trace = "{world}"\n')
        args += ["--scenario", str(scenario)]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 2 and REFUSED in done.stderr, done.stderr
    if how == "column":
        assert f"{batch}:3: " in done.stderr  # the row that names one; "" (none) is fine
    assert not world.exists() and not results.exists()


@pytest.mark.parametrize("signo", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_stopped_run_leaves_no_world(handwritten: Path, tmp_path: Path, signo: int) -> None:
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen([str(handwritten), "--scenario", str(SCENARIOS / "nominal.toml"),
                             "--set", "sim.max_time=1e6", "--set", "cylinder.x0=-1000",
                             "--set", f"sim.world_trace={out / 'w.csv'}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.3)
    assert proc.poll() is None, "the run ended before the signal: " + proc.communicate()[1]
    assert any(p.name.startswith("w.csv.tmp") for p in out.iterdir())  # it was writing
    proc.send_signal(signo)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 5, err
    assert leftovers(out) == []


def test_reactc_run_world_sets_the_key(runtime_build: Path, tmp_path: Path, reactc) -> None:
    world = tmp_path / "out" / "w.csv"  # its directory is made, as for --trace
    done = reactc("run", str(CONVEYOR / "conveyor.react"), "--scenario", str(SCENARIOS / "nominal.toml"),
                  "--set", "sim.max_time=0.1", "--world", str(world))
    assert done.returncode == 4, done.stderr
    assert f"world trace: {world}" in done.stdout
    header, rows = read_world(world)
    assert header == COLUMNS and len(rows) == 50
    distance = ROOT / "examples" / "distance"
    done = reactc("run", str(distance / "distance.react"), "--backend", "replay", "--input",
                  str(distance / "approach.csv"), "--world", str(tmp_path / "w2.csv"))
    assert done.returncode == 2
    assert "--world writes the sim's world trace; it needs --backend sim" in done.stderr
    assert not (tmp_path / "w2.csv").exists()
