"""The runtime's batch mode (--batch F --results F): every row an episode from a fresh world
and controller, its --results row equal to the report of a single run with the same --set
values, bad rows refused before any episode runs, and nothing half-written."""

from __future__ import annotations

import csv
import json
import signal
import subprocess
import time
from pathlib import Path

import pytest

# The module's fixtures build and run once: under xdist the module stays on one worker.
pytestmark = pytest.mark.xdist_group("test_batch")

ROOT = Path(__file__).resolve().parent.parent.parent
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
SCENARIOS = ROOT / "examples" / "conveyor" / "scenarios"
NOMINAL = str(SCENARIOS / "nominal.toml")
RESULT_FIELDS = ["row", "exit", "outcome", "halt", "impact", "impact_time", "cycles", "settle_periods",
                 "message"]

# Rows that end every way the sim judges a run: grasped, corrected, impact (with its time),
# missed, halt error with its message, timeout.
ROWS = [
    {"calib.dx": "0", "sim.seed": "1"},
    {"calib.dx": "0.01", "sim.seed": "2"},
    {"calib.dx": "-0.007", "calib.dy": "-0.008", "calib.yaw": "0.02", "delta_fast": "1", "delta_slow": "1",
     "sim.seed": "3"},
    {"calib.dx": "0.1", "sim.seed": "4"},
    {"cylinder.diameter": "0.08", "gripper.max_opening": "0.07", "sim.seed": "5"},
    {"sim.max_time": "1", "sim.seed": "6"},
    {"barrier.noise": "0.01", "sim.seed": "7"},
]
KEYS = ["calib.dx", "calib.dy", "calib.yaw", "delta_fast", "delta_slow", "cylinder.diameter", "gripper.max_opening", "sim.max_time", "barrier.noise",
        "sim.seed"]
DEFAULTS = {"calib.dx": "0", "calib.dy": "0", "calib.yaw": "0", "delta_fast": "1.1", "delta_slow": "0.9", "cylinder.diameter": "0.04", "gripper.max_opening": "0.1",
            "sim.max_time": "30", "barrier.noise": "0"}


@pytest.fixture(scope="module")
def conveyor(example_binary) -> Path:
    return example_binary(SPEC)


def write_batch(path: Path, rows: list[dict[str, str]], keys: list[str] = KEYS) -> Path:
    lines = [",".join(keys)] + [",".join(row.get(k, DEFAULTS.get(k, "")) for k in keys) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def run_batch(binary: Path, batch: Path, results: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(binary), "--scenario", NOMINAL, *extra, "--batch", str(batch),
                           "--results", str(results)], capture_output=True, text=True, timeout=120)


def read_results(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames == RESULT_FIELDS
        return list(reader)


def json_text(value: object) -> str:
    """A report field as the --results CSV spells it: null is empty, booleans lower case."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def test_rows_equal_single_runs(conveyor: Path, tmp_path: Path) -> None:
    batch = write_batch(tmp_path / "b.csv", ROWS)
    done = run_batch(conveyor, batch, tmp_path / "r.csv")
    assert done.returncode == 0, done.stderr
    assert done.stderr.strip() == f"conveyor_grasp: {len(ROWS)} episodes run"
    results = read_results(tmp_path / "r.csv")
    assert [r["row"] for r in results] == [str(i + 1) for i in range(len(ROWS))]
    raw_report_text = {}
    for i, row in enumerate(ROWS):
        report = tmp_path / f"single{i}.json"
        sets = [a for k in KEYS for a in ("--set", f"{k}={row.get(k, DEFAULTS.get(k, ''))}")]
        single = subprocess.run([str(conveyor), "--scenario", NOMINAL, *sets, "--report", str(report)],
                                capture_output=True, text=True, timeout=120)
        rep = json.loads(report.read_text())
        raw_report_text[i] = report.read_text()
        got = results[i]
        assert got["exit"] == str(single.returncode), (row, got, single.stderr)
        for field in ("outcome", "halt", "impact", "cycles", "settle_periods"):
            assert got[field] == json_text(rep[field]), (row, field, got, rep)
        # the number as the report wrote it, byte for byte (not only the same double)
        if rep["impact_time"] is None:
            assert got["impact_time"] == ""
        else:
            assert f'"impact_time": {got["impact_time"]},' in raw_report_text[i]
        if rep["halt"] == "error":
            assert got["message"] == "object too large"
    outcomes = [r["outcome"] for r in results]
    assert outcomes[:6] == ["grasped", "grasped", "impact", "missed", "halted_error", "timeout"]
    assert results[5]["exit"] == "4" and results[5]["halt"] == "none" and results[5]["message"] == ""


def test_episodes_do_not_leak_into_each_other(conveyor: Path, tmp_path: Path) -> None:
    """The same row after a different one gives the same result: world and controller reset."""
    alone = write_batch(tmp_path / "alone.csv", [ROWS[1]])
    after = write_batch(tmp_path / "after.csv", [ROWS[2], ROWS[4], ROWS[1]])
    assert run_batch(conveyor, alone, tmp_path / "a.csv").returncode == 0
    assert run_batch(conveyor, after, tmp_path / "b.csv").returncode == 0
    a, b = read_results(tmp_path / "a.csv")[0], read_results(tmp_path / "b.csv")[2]
    assert {k: v for k, v in a.items() if k != "row"} == {k: v for k, v in b.items() if k != "row"}


def test_row_overrides_set_and_set_applies_to_every_row(conveyor: Path, tmp_path: Path) -> None:
    batch = tmp_path / "b.csv"
    batch.write_text("sim.seed\n1\n2\n")
    done = run_batch(conveyor, batch, tmp_path / "r.csv", "--set", "cylinder.diameter=0.08", "--set",
                     "gripper.max_opening=0.07")
    assert done.returncode == 0, done.stderr
    assert [r["outcome"] for r in read_results(tmp_path / "r.csv")] == ["halted_error"] * 2
    batch.write_text("cylinder.diameter\n0.04\n")
    done = run_batch(conveyor, batch, tmp_path / "r.csv", "--set", "cylinder.diameter=0.08", "--set",
                     "gripper.max_opening=0.07")
    assert [r["outcome"] for r in read_results(tmp_path / "r.csv")] == ["grasped"]


def test_comments_blank_lines_and_crlf(conveyor: Path, tmp_path: Path) -> None:
    batch = tmp_path / "b.csv"
    batch.write_bytes(b"# a comment\r\ncalib.dx,sim.seed\r\n\r\n0,1\r\n# another\r\n0.01,2\r\n")
    done = run_batch(conveyor, batch, tmp_path / "r.csv")
    assert done.returncode == 0, done.stderr
    assert [r["cycles"] for r in read_results(tmp_path / "r.csv")] == ["2938", "3429"]


def test_empty_batch_writes_the_header(conveyor: Path, tmp_path: Path) -> None:
    batch = tmp_path / "b.csv"
    batch.write_text("calib.dx\n")
    done = run_batch(conveyor, batch, tmp_path / "r.csv")
    assert done.returncode == 0, done.stderr
    assert read_results(tmp_path / "r.csv") == []


@pytest.mark.parametrize("text,message", [
    ("calib.dx,sim.seed\n0,1\n0.01\n", "b.csv:3: 1 value for 2 columns"),
    ("calib.dx,sim.seed\n0,1,2\n", "b.csv:2: 3 values for 2 columns"),
    ("calib.dx,sim.seed\n0,\n", "b.csv:2: no value for 'sim.seed' (column 2)"),
    ("calib.dx,calib.dx\n0,1\n", "b.csv:1: the header names 'calib.dx' twice"),
    ("calib.dx,,sim.seed\n0,1,2\n", "b.csv:1: column 2 of the header is ''"),
    ("calib.dx=1\n0\n", "b.csv:1: column 1 of the header is 'calib.dx=1'"),
    ("", "b.csv:1: empty: expected a header of --set names"),
    ("calib.dx,sim.seed\n0,1\n0,1\n0,1\n0.01,x\n",
     "b.csv:5: bad sim.seed=x: sim.seed needs a number, not 'x'"),
    ("calib.dxx\n0\n", "b.csv:2: bad calib.dxx=0: 'calib.dxx' is not a param of conveyor_grasp"),
    ("delta_fast\n1.5\n5\n", "b.csv:3: conveyor_grasp rejects delta_fast=5 (outside the param's declared range?)"),
    ("delta_fast\nfast\n", "b.csv:2: bad delta_fast=fast: param 'delta_fast' is real, 'fast' is not a finite number"),
    ("barrier.noise\n0.5\n1.5\n", "b.csv:3: bad barrier.noise=1.5"),
])
def test_bad_rows_are_located_and_run_nothing(conveyor: Path, tmp_path: Path, text: str, message: str) -> None:
    batch = tmp_path / "b.csv"
    batch.write_text(text)
    results = tmp_path / "r.csv"
    done = run_batch(conveyor, batch, results)
    assert done.returncode == 2
    line = done.stderr.strip().splitlines()[0]
    assert line.startswith(f"conveyor_grasp: error: {tmp_path / message.split(':')[0]}:"), line
    assert message.split(":", 1)[1] in line, line
    assert "episodes run" not in done.stderr
    assert list(tmp_path.iterdir()) == [batch]  # no results, no temp file


def test_nul_byte_and_missing_file(conveyor: Path, tmp_path: Path) -> None:
    batch = tmp_path / "b.csv"
    batch.write_bytes(b"calib.dx\n0\x00\n")
    done = run_batch(conveyor, batch, tmp_path / "r.csv")
    assert done.returncode == 2 and "holds a NUL byte" in done.stderr
    done = run_batch(conveyor, tmp_path / "none.csv", tmp_path / "r.csv")
    assert done.returncode == 2 and "cannot read" in done.stderr and "none.csv" in done.stderr


@pytest.mark.parametrize("flags,message", [
    (["--batch", "B"], "--batch needs --results F"),
    (["--results", "R"], "--results is written by a --batch run"),
    (["--batch", "B", "--results", "R", "--trace", "T"], "--trace is of one run"),
    (["--batch", "B", "--results", "R", "--report", "T"], "--report is of one run"),
])
def test_flag_combinations(conveyor: Path, flags: list[str], message: str) -> None:
    done = subprocess.run([str(conveyor), *flags], capture_output=True, text=True)
    assert done.returncode == 2 and message in done.stderr, done.stderr


def test_results_to_stdout_and_batch_from_stdin(conveyor: Path) -> None:
    done = subprocess.run([str(conveyor), "--scenario", NOMINAL, "--batch", "-", "--results", "-"],
                          input="calib.dx\n0\n", capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[1].startswith("1,0,grasped,ok,false,,2938,")


def test_replay_backend_gives_the_generic_outcome(conveyor: Path, tmp_path: Path) -> None:
    trace = tmp_path / "t.csv"
    subprocess.run([str(conveyor), "--scenario", NOMINAL, "--trace", str(trace)], check=True,
                   capture_output=True)
    batch = tmp_path / "b.csv"
    batch.write_text("delta_fast\n1.1\n1.2\n")
    done = subprocess.run([str(conveyor), "--backend", "replay", "--input", str(trace), "--set",
                           "init.robot.x=0.3", "--set", "init.robot.y=-0.05", "--set", "init.robot.z=0.1",
                           "--set", "init.gripper=0.06", "--batch", str(batch), "--results",
                           str(tmp_path / "r.csv")], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    rows = read_results(tmp_path / "r.csv")
    assert [(r["outcome"], r["halt"], r["impact"], r["settle_periods"], r["cycles"]) for r in rows] == \
        [("halted_ok", "ok", "", "", "2938")] * 2


def test_stop_signal_writes_no_results(conveyor: Path, tmp_path: Path) -> None:
    batch = tmp_path / "b.csv"
    batch.write_text("sim.seed\n" + "".join(f"{i}\n" for i in range(1, 400)))
    proc = subprocess.Popen([str(conveyor), "--scenario", NOMINAL, "--set", "cylinder.x0=-1e9",
                             "--set", "sim.max_time=10000", "--batch", str(batch), "--results",
                             str(tmp_path / "r.csv")], stderr=subprocess.PIPE, text=True)
    time.sleep(0.3)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 5, err
    assert "no results written" in err and "in episode 1 of 399" in err
    assert list(tmp_path.iterdir()) == [batch]


def test_settings_lists_params_and_scenario_keys(conveyor: Path, tmp_path: Path) -> None:
    """--settings names every key --set and a batch header take: the spec's params with their
    defaults, and the sim's scenario keys with their kinds and ranges (the report's keys)."""
    done = subprocess.run([str(conveyor), "--settings"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    listed = json.loads(done.stdout)
    assert listed["controller"] == "conveyor_grasp" and listed["backend"] == "sim"
    params = {p["key"]: p for p in listed["params"]}
    assert params["delta_fast"] == {"key": "delta_fast", "kind": "real", "value": 1.1, "default": 1.1}
    settings = {s["key"]: s for s in listed["settings"]}
    report = tmp_path / "r.json"
    subprocess.run([str(conveyor), "--set", "sim.max_time=0", "--report", str(report)], capture_output=True)
    # a run that is not a line run reports every key but the stream's and the place's
    line_keys = [k for k in settings if k.startswith(("stream.", "place."))]
    assert line_keys and [k for k in settings if k not in line_keys] == list(json.loads(report.read_text())["scenario"])
    assert settings["barrier.noise"]["min"] == 0 and settings["barrier.noise"]["max"] == 1
    assert settings["calib.dx"]["min"] == "-inf" and settings["sim.seed"]["kind"] == "int"
    # the values once --scenario and --set are applied
    done = subprocess.run([str(conveyor), "--scenario", str(SCENARIOS / "offset.toml"), "--set", "delta_fast=1.5",
                           "--set", "barrier.noise=0.25", "--settings"], capture_output=True, text=True)
    listed = json.loads(done.stdout)
    values = {s["key"]: s["value"] for s in listed["settings"] + listed["params"]}
    assert values["calib.dx"] == -0.007 and values["barrier.noise"] == 0.25 and values["delta_fast"] == 1.5
    assert values["sim.name"] == "offset" and values["sim.settle"] is True
    done = subprocess.run([str(conveyor), "--settings", "--set", "calib.dx=x"], capture_output=True, text=True)
    assert done.returncode == 2 and "bad --set calib.dx=x" in done.stderr
    done = subprocess.run([str(conveyor), "--settings", "--backend", "replay"], capture_output=True, text=True)
    assert done.returncode == 0 and json.loads(done.stdout)["settings"] == []
