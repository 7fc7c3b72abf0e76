"""examples/conveyor/refine/v4.react: the conveyor's fourth refinement. Its approach has a
partition over the jaws' distance classes, and its B00 closes in with the jaws eps_b wider
than the sights looked. It checks clean, keeps v3's params, refines v3 in task grasp (and
`reactc refine` names what changed elsewhere), grasps on the scenarios, reacts during the
approach where v3 is hit (docs/refinement.md: an X and a Y error together), and grasps the
traced episode of v3's weak band on noisy.toml."""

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
V3, V4 = REFINE / "v3.react", REFINE / "v4.react"
SCENARIOS = ROOT / "examples" / "conveyor" / "scenarios"

# The v3 episode of docs/refinement.md's weak band (calib.dx = +5.5 mm on noisy.toml): the
# rear finger starts B00 0.36 mm beside the cylinder's flank, and the ripple carries the
# flank into it at step 52 (impact at 5.868 s).
WEAK_BAND = ["--set", "calib.dx=0.0055", "--set", "sim.seed=8743000618698253",
             "--set", "cylinder.y=0.058905312131196604", "--set", "cylinder.x0=0.1469708413811527"]


@pytest.fixture(scope="module")
def binaries(example_binary) -> dict[str, Path]:
    return {"v3": example_binary(V3), "v4": example_binary(V4)}


def sim_run(binary: Path, tmp: Path, scenario: str, *sets: str) -> tuple[int, dict, Path]:
    trace, report = tmp / f"{binary.name}-{scenario}.csv", tmp / f"{binary.name}-{scenario}.json"
    done = subprocess.run([str(binary), "--backend", "sim", "--scenario", str(SCENARIOS / f"{scenario}.toml"),
                           *sets, "--trace", str(trace), "--report", str(report)],
                          capture_output=True, text=True, timeout=120)
    return done.returncode, json.loads(report.read_text()), trace


def test_v4_checks_clean(reactc) -> None:
    done = reactc("check", V4.relative_to(ROOT))
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert done.stdout.strip() == f"{V4.relative_to(ROOT)}: ok (3 tasks)"
    assert reactc("fmt", "--check", V4).returncode == 0


def test_v4_keeps_the_params_of_v3() -> None:
    def params(path: Path) -> dict[str, str]:
        return {line.split()[1]: line.split("=")[0].split(":", 1)[1].strip()
                for line in path.read_text().splitlines() if line.startswith("param ")}
    v3, v4 = params(V3), params(V4)
    assert {k: v4.get(k) for k in v3} == v3
    assert set(v4) - set(v3) == {"eps_b"}


def test_v4_refines_v3_in_the_grasp(reactc) -> None:
    """The grasp's partition is v3's: every subspace refines its namesake (exit 0). The
    approach, which has no partition in v3, and B00 are listed as changed."""
    done = reactc("refine", V3, V4)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == ("grasp: V00 refines V00; V01 refines V01; V02 refines V02; V03 refines V03; "
                        "V10 refines V10; V20 refines V20; V30 refines V30; V11 refines V11")
    assert "changed: task approach: reaction move changed" in lines
    assert "changed: task approach: reactions B01, B02, C01, B10, B20, C10, B11 added" in lines
    assert "changed: task grasp: reaction B00 changed" in lines
    # and back: v3's grasp refines v4's as well (the same partition), the approach is named again
    assert reactc("refine", V4, V3).returncode == 0


@pytest.mark.parametrize("scenario, code, outcome", [
    ("nominal", 0, "grasped"), ("noisy", 0, "grasped"), ("offset", 0, "grasped"),
    ("oversized", 1, "halted_error"),
])
def test_v4_on_the_scenarios(binaries: dict[str, Path], tmp_path: Path, scenario: str, code: int,
                             outcome: str) -> None:
    rc, report, _ = sim_run(binaries["v4"], tmp_path, scenario)
    assert (rc, report["outcome"], report["impact"]) == (code, outcome, False)


@pytest.mark.parametrize("dx, jaw", [("0.02", "A10"), ("-0.02", "A01")])
def test_v4_reacts_in_the_approach_where_v3_is_hit(binaries: dict[str, Path], tmp_path: Path, dx: str,
                                                   jaw: str) -> None:
    """calib.dx = +-20 mm with calib.dy = +10 mm: v3's approach drives a finger into the
    cylinder; v4's sees it from the approach (the rear jaw for +dx, the front for -dx),
    corrects X with Y held, and grasps."""
    sets = ("--set", f"calib.dx={dx}", "--set", "calib.dy=0.01")
    rc, report, trace = sim_run(binaries["v3"], tmp_path, "nominal", *sets)
    assert report["outcome"] == "impact"
    hit = next(r for r in csv.DictReader(trace.open()) if float(r["t"]) >= report["impact_time"])
    assert hit["task"] == "approach"
    rc, report, trace = sim_run(binaries["v4"], tmp_path, "nominal", *sets)
    assert (rc, report["outcome"], report["impact"]) == (0, "grasped", False)
    rows = list(csv.DictReader(trace.open()))
    approach = [r for r in rows if r["task"] == "approach"]
    assert jaw in {r["subspace"] for r in approach}
    # Y does not move while a jaw corrects: in each period of the reaction after its first
    runs = [(a, b) for a, b in zip(approach, approach[1:]) if a["subspace"] == b["subspace"] == jaw]
    assert runs and all(a["robot.y"] == b["robot.y"] for a, b in runs)


def test_v4_grasps_the_weak_band_episode_of_v3(binaries: dict[str, Path], tmp_path: Path) -> None:
    rc, report, _ = sim_run(binaries["v3"], tmp_path, "noisy", *WEAK_BAND)
    assert (report["outcome"], report["impact_time"]) == ("impact", 5.868)
    rc, report, trace = sim_run(binaries["v4"], tmp_path, "noisy", *WEAK_BAND)
    assert (rc, report["outcome"]) == (0, "grasped")
    rows = list(csv.DictReader(trace.open()))
    opened = float([r for r in rows if r["task"] == "approach"][-1]["gripper"])  # d + eps
    closing = [float(r["gripper"]) for r in rows if r["reaction"] == "B00" and r["step"] == "1"]
    assert closing and all(abs(g - (opened + 0.004)) < 1e-12 for g in closing)  # + eps_b


def test_c_and_interpreter_agree_on_v4(binaries: dict[str, Path], tmp_path: Path) -> None:
    """The C and the interpreter give the same trace, byte for byte, on v4's sim trace of the
    combined-error world (the approach's reactions run in it)."""
    rc, report, sim_trace = sim_run(binaries["v4"], tmp_path, "nominal", "--set", "calib.dx=0.02",
                                    "--set", "calib.dy=0.01")
    assert rc == 0
    scenario = report["scenario"]
    pose = {f"init.robot.{k}": float(scenario[f"robot.init.{k}"]) for k in "xyzabc"}
    pose["init.gripper"] = float(scenario["gripper.init"])
    fe = front_end(str(V4))
    controller = lower(fe.model, str(V4), fe.source.text)
    out = io.StringIO()
    assert interp.run(controller, sim_trace, out, pose) == 0
    assert out.getvalue().encode() == sim_trace.read_bytes()
