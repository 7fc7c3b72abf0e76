"""The open-loop baseline (examples/conveyor/open_loop.react) against the reactive spec
(conveyor.react) in the same simulated worlds: the baseline grasps when nothing is off,
and a calibration error the reactions absorb wrecks it. Its trace shows it reads no
proximity sensor and classifies nothing."""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CONVEYOR = ROOT / "examples" / "conveyor"
SCENARIOS = CONVEYOR / "scenarios"


@pytest.fixture(scope="module")
def binaries(example_binary) -> dict[str, Path]:
    return {"reactive": example_binary(CONVEYOR / "conveyor.react"),
            "open": example_binary(CONVEYOR / "open_loop.react")}


def _run(binary: Path, scenario: str, where: Path, *sets: str) -> tuple[int, dict, list[dict[str, str]]]:
    trace, report = where / f"{binary.name}.csv", where / f"{binary.name}.json"
    args = [str(binary), "--scenario", str(SCENARIOS / f"{scenario}.toml"), "--trace", str(trace),
            "--report", str(report)]
    for s in sets:
        args += ["--set", s]
    done = subprocess.run(args, capture_output=True, text=True, timeout=60)
    with open(trace, newline="") as f:
        rows = list(csv.DictReader(f))
    return done.returncode, json.loads(report.read_text()), rows


def test_open_loop_grasps_nominal(binaries: dict[str, Path], tmp_path: Path) -> None:
    code, report, rows = _run(binaries["open"], "nominal", tmp_path)
    assert code == 0
    assert report["outcome"] == "grasped" and report["impact"] is False and report["halt"] == "ok"
    # the same periods as the reactive spec, which needs no correction here: 2383 + 495 + 60
    assert report["cycles"] == 2938 == len(rows)


def test_open_loop_reads_no_jaw_sensor_and_classifies_nothing(binaries: dict[str, Path], tmp_path: Path) -> None:
    _, _, rows = _run(binaries["open"], "nominal", tmp_path)
    header = list(rows[0])
    assert header[:5] == ["t", "task", "subspace", "reaction", "step"]
    assert "G3" not in header and "G4" not in header and "v" not in header
    assert {"G1", "G2", "x_t"} <= set(header)
    grasp = [r for r in rows if r["task"] == "grasp"]
    assert len(grasp) == 60  # B00's i_T steps, none interrupted
    assert {r["subspace"] for r in grasp} == {""}
    assert {r["reaction"] for r in grasp} == {"B00"}
    assert [int(r["step"]) for r in grasp] == list(range(1, 61))


@pytest.mark.parametrize("scenario, sets", [("offset", ()), ("nominal", ("calib.dx=-0.005",)),
                                            ("nominal", ("calib.dx=0.01",))],
                         ids=["offset", "dx=-5mm", "dx=+10mm"])
def test_reactions_absorb_what_wrecks_the_plan(binaries: dict[str, Path], tmp_path: Path,
                                               scenario: str, sets: tuple[str, ...]) -> None:
    (tmp_path / "r").mkdir()
    (tmp_path / "o").mkdir()
    r_code, reactive, r_rows = _run(binaries["reactive"], scenario, tmp_path / "r", *sets)
    o_code, open_loop, _ = _run(binaries["open"], scenario, tmp_path / "o", *sets)
    assert r_code == 0 and reactive["outcome"] == "grasped" and reactive["impact"] is False
    assert any(r["reaction"] in ("B01", "B10") for r in r_rows)  # it took corrections to get there
    # The plan runs to its halt ok (exit 0); a finger meets the cylinder during B00's close-in.
    assert o_code == 0 and open_loop["halt"] == "ok"
    assert open_loop["outcome"] == "impact" and open_loop["impact"] is True
    assert open_loop["cycles"] == 2938
    assert 2878 * 0.002 <= open_loop["impact_time"] < 2938 * 0.002  # within task grasp's 60 periods
