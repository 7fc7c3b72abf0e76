"""examples/conveyor/refine/v3.react: the conveyor's third refinement, on the analog
proximity channels D3/D4. It checks clean, grasps on the nominal and noisy worlds, its C and
the interpreter agree on a replay of its sim trace, one noisy period changes nothing it
does, and `reactc refine` says it does not refine v2 (it reads other sensors)."""

from __future__ import annotations

import csv
import io
import json
import subprocess
from pathlib import Path

import pytest

from reactc import interp
from reactc.driver import front_end
from reactc.lower import lower

ROOT = Path(__file__).resolve().parents[2]
REFINE = ROOT / "examples" / "conveyor" / "refine"
V3 = REFINE / "v3.react"
SCENARIOS = ROOT / "examples" / "conveyor" / "scenarios"


@pytest.fixture(scope="module")
def binary(example_binary) -> Path:
    return example_binary(V3)


@pytest.fixture(scope="module")
def controller():
    fe = front_end(str(V3))
    return lower(fe.model, str(V3), fe.source.text)


def sim_run(binary: Path, tmp: Path, scenario: str, *sets: str) -> tuple[int, dict, Path]:
    trace, report = tmp / f"{scenario}.csv", tmp / f"{scenario}.json"
    done = subprocess.run([str(binary), "--backend", "sim", "--scenario", str(SCENARIOS / f"{scenario}.toml"),
                           *sets, "--trace", str(trace), "--report", str(report)],
                          capture_output=True, text=True, timeout=120)
    return done.returncode, json.loads(report.read_text()), trace


def initial_pose(report: dict) -> dict[str, float]:
    scenario = report["scenario"]
    pose = {f"init.robot.{k}": float(scenario[f"robot.init.{k}"]) for k in "xyzabc"}
    pose["init.gripper"] = float(scenario["gripper.init"])
    return pose


def interpret(controller, feed: Path, params: dict[str, float]) -> tuple[int, list[dict[str, str]]]:
    out = io.StringIO()
    code = interp.run(controller, feed, out, dict(params))
    return code, list(csv.DictReader(io.StringIO(out.getvalue())))


def test_v3_checks_clean(reactc) -> None:
    done = reactc("check", V3.relative_to(ROOT))
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert done.stdout.strip() == f"{V3.relative_to(ROOT)}: ok (3 tasks)"


def test_v3_keeps_the_params_of_v2() -> None:
    """A --set of v2 means the same in v3: every param of v2 is a param of v3, same type."""
    def params(path: Path) -> dict[str, str]:
        return {line.split()[1]: line.split("=")[0].split(":", 1)[1].strip()
                for line in path.read_text().splitlines() if line.startswith("param ")}
    v2, v3 = params(REFINE / "v2.react"), params(V3)
    assert {k: v3.get(k) for k in v2} == v2


@pytest.mark.parametrize("scenario, code, outcome", [
    ("nominal", 0, "grasped"), ("noisy", 0, "grasped"), ("offset", 0, "grasped"),
    ("oversized", 1, "halted_error"),
])
def test_v3_on_the_scenarios(binary: Path, tmp_path: Path, scenario: str, code: int, outcome: str) -> None:
    rc, report, _ = sim_run(binary, tmp_path, scenario)
    assert (rc, report["outcome"], report["impact"]) == (code, outcome, False)


def test_v3_grasps_where_v2_is_hit(binary: Path, tmp_path: Path) -> None:
    # docs/results.md: v2 is hit at calib.dx = +40 mm (its sensors see 5 mm ahead); v3 sees 30 mm
    rc, report, trace = sim_run(binary, tmp_path, "nominal", "--set", "calib.dx=0.04")
    assert (rc, report["outcome"]) == (0, "grasped")
    subspaces = {row["subspace"] for row in csv.DictReader(trace.open()) if row["task"] == "grasp"}
    assert {"V00", "V10", "V30"} <= subspaces  # the rear jaw saw it, the gripper slowed, centred


@pytest.mark.parametrize("scenario", ["nominal", "noisy"])
def test_c_and_interpreter_agree_on_a_replay_of_the_sim_trace(binary: Path, controller, tmp_path: Path,
                                                               scenario: str) -> None:
    rc, report, sim_trace = sim_run(binary, tmp_path, scenario)
    assert rc == 0
    pose = initial_pose(report)
    replayed = tmp_path / "replay.csv"
    sets = [x for k, v in pose.items() for x in ("--set", f"{k}={v!r}")]
    again = subprocess.run([str(binary), "--backend", "replay", "--input", str(sim_trace),
                            "--trace", str(replayed), *sets], capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert replayed.read_bytes() == sim_trace.read_bytes()
    out = io.StringIO()
    assert interp.run(controller, sim_trace, out, pose) == 0
    assert out.getvalue().encode() == sim_trace.read_bytes()


ACTS = ("task", "subspace", "reaction", "step", "conveyor", "robot.x", "robot.y", "robot.z", "gripper")


def flicker(rows: list[dict[str, str]], tmp: Path, where: int, **cells: str) -> Path:
    """The replay input of `rows` with `cells` changed in row `where` only."""
    feed = tmp / "flicker.csv"
    with feed.open("w", newline="") as f:
        out = csv.DictWriter(f, fieldnames=["t", "G1", "G2", "D3", "D4"], extrasaction="ignore")
        out.writeheader()
        for i, row in enumerate(rows):
            out.writerow({**row, **cells} if i == where else row)
    return feed


def test_one_noisy_period_changes_nothing(binary: Path, controller, tmp_path: Path) -> None:
    """A one-period barrier flicker (which re-fires v2's rise/fall handlers and rewrites
    t_p1 ... t_k2) and a one-period reading of both jaws in range (v2's B11) leave what v3
    does unchanged; with the filters off (k_b = k_d = 1) the same inputs derail it."""
    rc, report, sim_trace = sim_run(binary, tmp_path, "nominal")
    assert rc == 0
    rows = list(csv.DictReader(sim_trace.open()))
    pose = initial_pose(report)
    blocked = next(i for i, r in enumerate(rows) if r["G1"] == "1") + 100
    grasp = next(i for i, r in enumerate(rows) if r["task"] == "grasp") + 5
    assert rows[blocked]["G1"] == "1" and rows[grasp]["subspace"] == "V00"
    cases = [(blocked, {"G1": "0"}), (blocked + 1000, {"G1": "1"}),
             (grasp, {"D3": "0.01", "D4": "0.01"})]
    base_code, base = interpret(controller, sim_trace, {**pose, "k_b": 1, "k_d": 1})  # unfiltered, no flicker
    assert base_code == 0
    for where, cells in cases:
        feed = flicker(rows, tmp_path, where, **cells)
        code, got = interpret(controller, feed, pose)
        assert code == 0, (where, cells)
        assert [[r[k] for k in ACTS] for r in got] == [[r[k] for k in ACTS] for r in rows], (where, cells)
        unfiltered, raw = interpret(controller, feed, {**pose, "k_b": 1, "k_d": 1})
        assert unfiltered != 0 or [[r[k] for k in ACTS] for r in raw] != [[r[k] for k in ACTS] for r in base]
    # the filtered one-period "both in range" is v2's halt error without the filter
    unfiltered, _ = interpret(controller, flicker(rows, tmp_path, grasp, D3="0.01", D4="0.01"),
                              {**pose, "k_b": 1, "k_d": 1})
    assert unfiltered == 1


def test_a_distance_channel_must_be_declared_real(runtime_build: Path, tmp_path: Path, reactc) -> None:
    spec = tmp_path / "booldist.react"
    spec.write_text("controller booldist\nperiod 2 ms\nreceptor D3 : bool\neffector conveyor\n"
                    "task t { main reaction m { step { conveyor += 0 } } }\n")
    done = reactc("run", spec, "--scenario", SCENARIOS / "nominal.toml")
    assert done.returncode == 2
    assert "receptor channel 'D3' is a distance in m: declare it real" in done.stderr


def test_v3_does_not_refine_v2(reactc) -> None:
    """v3 classifies on s3/s4, filtered classes of D3/D4, which v2 does not read: as the
    proof sees it, any of them lies beside any G3/G4 of v2, so no subspace of v3 lies inside
    one of v2's. `reactc refine` says so (exit 1), with a witness per subspace of v2."""
    done = reactc("refine", REFINE / "v2.react", V3)
    assert done.returncode == 1, done.stderr
    assert done.stdout.splitlines()[0] == "grasp: does not refine"
    assert "changed: task grasp: reactions B02, C01, C10, B20 added" in done.stdout
    assert ("v3.react:155:5: error: subspace V00 of task 'grasp' meets more than one subspace "
            "of the old partition, so the new partition does not refine it") in done.stderr
    assert "note: witness: G3 = 1, G4 = 1, s3 = 0, s4 = 0 lies in V00 and in OLD's V11" in done.stderr
    # and v1 -> v2 still refines, v3 -> v2 does not either
    assert reactc("refine", REFINE / "v1.react", REFINE / "v2.react").returncode == 0
    assert reactc("refine", V3, REFINE / "v2.react").returncode == 1
