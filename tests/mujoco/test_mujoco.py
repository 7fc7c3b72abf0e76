"""The mujoco backend (docs/mujoco.md): binding channels by name to a model's sensors,
actuators, joints and mocap bodies; substeps; the paper's cell (examples/conveyor/cell.xml)
against the sim's scenarios; bad models. Skipped, with the reason, where the reactc[mujoco]
extra is not installed (tests/mujoco/test_mujoco_absent.py runs anyway)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from reactc.resources import mujoco_paths

ROOT = Path(__file__).resolve().parents[2]
CONVEYOR = ROOT / "examples" / "conveyor"
CELL = CONVEYOR / "cell.xml"
SCENARIOS = CONVEYOR / "scenarios"

pytestmark = [pytest.mark.mujoco, pytest.mark.skipif(
    mujoco_paths() is None, reason="the reactc[mujoco] extra is not installed "
    "(pip install 'reactc[mujoco]'; make test installs it where it can)")]

PROBE_MODEL = """<mujoco model="probe">
  <option timestep="0.001"/>
  <worldbody>
    <body name="slider" pos="0 0 0.5">
      <joint name="slide" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.05 0.05 0.05" mass="1"/>
    </body>
    <body name="target" mocap="true" pos="0.2 0.3 0.4"/>
  </worldbody>
  <actuator>
    <position name="push" joint="slide" kp="200" kv="40"/>
  </actuator>
  <sensor>
    <jointpos name="slide_pos" joint="slide"/>
    <framepos name="pos" objtype="xbody" objname="slider"/>
    <framepos name="tpos" objtype="xbody" objname="target"/>
  </sensor>
</mujoco>
"""

PROBE_SPEC = """controller probe
period 2 ms
effector push
effector target { x y z }
receptor p : real [-10 .. 10] from "slide_pos"
receptor z : real [-10 .. 10] from "pos[2]"
receptor tx : real [-10 .. 10] from "tpos[0]"
task hold {
  main reaction r { steps 1000 { push = 0.1; target.x = 0.5 } } then halt ok
}
"""

MISSING_SENSOR = PROBE_SPEC.replace('from "tpos[0]"', 'from "nosuch"')
MISSING_EFFECTOR = PROBE_SPEC.replace("effector push", 'effector push from "shove"')

BELT_SPEC = """controller belt_only
period 2 ms
param w : real [0 .. 1] = 0.05
effector conveyor
task run {
  main reaction go { steps 1000 { conveyor += w * dt } } then halt ok
}
"""


def build(spec: Path, out: Path, *make_args: str) -> Path:
    done = subprocess.run([sys.executable, "-m", "reactc", "compile", str(spec), "-o", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    made = subprocess.run(["make", "-s", "-C", str(out), *make_args], capture_output=True, text=True)
    assert made.returncode == 0, made.stdout + made.stderr
    return out


@pytest.fixture(scope="module")
def bins(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    if mujoco_paths() is None:
        pytest.skip("the reactc[mujoco] extra is not installed")
    root = tmp_path_factory.mktemp("mujoco")
    (root / "probe.xml").write_text(PROBE_MODEL)
    out = {"probe.xml": root / "probe.xml"}
    for name, text in (("probe", PROBE_SPEC), ("missing_sensor", MISSING_SENSOR),
                       ("missing_effector", MISSING_EFFECTOR), ("belt_only", BELT_SPEC)):
        spec = root / f"{name}.react"
        spec.write_text(text)
        out[name] = build(spec, root / name) / ("probe" if name.startswith(("probe", "missing")) else name)
    out["conveyor"] = build(CONVEYOR / "conveyor.react", root / "conveyor") / "conveyor_grasp"
    return out


def run(binary: Path, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([str(binary), "--backend", "mujoco", *args], capture_output=True,
                          text=True, timeout=timeout)


def report_of(binary: Path, tmp_path: Path, *args: str) -> tuple[int, dict, str]:
    rep = tmp_path / "r.json"
    done = run(binary, *args, "--report", str(rep))
    return done.returncode, json.loads(rep.read_text()) if rep.exists() else {}, done.stderr


def trace_rows(path: Path) -> tuple[list[str], list[list[str]]]:
    rows = [r.split(",") for r in path.read_text().splitlines()]
    return rows[0], rows[1:]


@pytest.mark.xdist_group("mujoco")
def test_binds_sensor_component_actuator_and_mocap(bins: dict[str, Path], tmp_path: Path) -> None:
    trace = tmp_path / "t.csv"
    done = run(bins["probe"], "--model", str(bins["probe.xml"]), "--trace", str(trace))
    assert done.returncode == 0, done.stderr
    header, rows = trace_rows(trace)
    last = dict(zip(header, rows[-1]))
    assert abs(float(last["slide_pos"]) - 0.1) < 0.005   # the actuator's servo got there
    assert abs(float(last["pos[2]"]) - 0.5) < 1e-6       # a sensor's component
    assert abs(float(last["tpos[0]"]) - 0.5) < 1e-9      # the mocap body moved to its command
    assert float(dict(zip(header, rows[0]))["tpos[0]"]) == pytest.approx(0.2)  # where it began


@pytest.mark.xdist_group("mujoco")
def test_missing_sensor_is_a_binding_error_listing_the_model(bins: dict[str, Path]) -> None:
    done = run(bins["missing_sensor"], "--model", str(bins["probe.xml"]))
    assert done.returncode == 2
    assert "no sensor 'nosuch'" in done.stderr
    assert "sensors: slide_pos pos tpos" in done.stderr


@pytest.mark.xdist_group("mujoco")
def test_missing_effector_is_a_binding_error_listing_the_model(bins: dict[str, Path]) -> None:
    done = run(bins["missing_effector"], "--model", str(bins["probe.xml"]))
    assert done.returncode == 2
    assert "'shove'" in done.stderr
    assert "actuators: push" in done.stderr and "joints: slide" in done.stderr
    assert "mocap bodies: target" in done.stderr


@pytest.mark.xdist_group("mujoco")
def test_substeps_must_be_whole(bins: dict[str, Path], tmp_path: Path) -> None:
    done = run(bins["probe"], "--model", str(bins["probe.xml"]), "--set", "mujoco.timestep=0.0007")
    assert done.returncode == 2
    assert "not a whole number of the model's timestep" in done.stderr
    code, rep, err = report_of(bins["probe"], tmp_path, "--model", str(bins["probe.xml"]),
                               "--set", "mujoco.timestep=0.0005")
    assert code == 0, err
    assert rep["substeps"] == 4 and rep["timestep"] == 0.0005
    odd = tmp_path / "odd.xml"
    odd.write_text(PROBE_MODEL.replace('timestep="0.001"', 'timestep="0.0015"'))
    done = run(bins["probe"], "--model", str(odd))
    assert done.returncode == 2 and "1.33333 substeps" in done.stderr


@pytest.mark.xdist_group("mujoco")
def test_a_cylinder_on_the_belt_moves_at_the_commanded_speed(bins: dict[str, Path], tmp_path: Path) -> None:
    code, rep, err = report_of(bins["belt_only"], tmp_path, "--model", str(CELL), "--set", "sim.settle=0",
                               "--set", "outcome.success=cylinder.x > 0", "--set", "outcome.impact=none")
    assert code == 0, err
    belt = rep["final"]["conveyor"]
    assert belt == pytest.approx(0.05 * 2.0, abs=1e-9)            # 1000 periods of w dt
    assert rep["final"]["cylinder"][0] - 0.15 == pytest.approx(belt, abs=5e-4)
    assert rep["outcome"] == "grasped" and "impact" not in rep  # no impact rule: no notion


def edges(header: list[str], rows: list[list[str]], column: str) -> list[float]:
    """The times column changes value, in order."""
    i, out, before = header.index(column), [], "0"
    for r in rows:
        if r[i] != before:
            out.append(float(r[0]))
            before = r[i]
    return out


@pytest.mark.xdist_group("mujoco")
def test_barriers_change_at_the_hand_computed_instants(bins: dict[str, Path], tmp_path: Path) -> None:
    """40 mm cylinder, center at 0.15 m, belt at 0.05 m/s. G1 (x = 0.2): the leading edge
    arrives at (0.2 - 0.02 - 0.15) / 0.05 = 0.6 s, the trailing one leaves at 1.4 s. G2 (through
    (0.3, 0) at 45 deg): the center at y = 0.06 is within r of it while |0.36 - x| < 0.02 sqrt 2,
    from x = 0.33172 (3.634 s) to 0.38828 (4.766 s)."""
    trace = tmp_path / "t.csv"
    done = run(bins["conveyor"], "--model", str(CELL), "--scenario", str(SCENARIOS / "nominal.toml"),
               "--trace", str(trace))
    assert done.returncode == 0, done.stderr
    header, rows = trace_rows(trace)
    g1, g2 = edges(header, rows, "G1"), edges(header, rows, "G2")
    assert g1[:2] == pytest.approx([0.6, 1.4], abs=0.006)
    assert g2[:2] == pytest.approx([3.634, 4.766], abs=0.006)


@pytest.mark.xdist_group("mujoco")
def test_nominal_grasps(bins: dict[str, Path], tmp_path: Path) -> None:
    code, rep, err = report_of(bins["conveyor"], tmp_path, "--model", str(CELL),
                               "--scenario", str(SCENARIOS / "nominal.toml"))
    assert code == 0, err
    assert rep["backend"] == "mujoco" and rep["outcome"] == "grasped"
    assert rep["impact"] is False and rep["grasped"] is True and rep["halt"] == "ok"
    assert 2900 <= rep["cycles"] <= 3000            # the sim: 2938
    assert rep["final"]["cylinder"][2] > 0.055       # lifted, in the jaws
    assert rep["scenario"]["sim.name"] == "nominal"


@pytest.mark.xdist_group("mujoco")
def test_offset_without_correction_is_an_impact(bins: dict[str, Path], tmp_path: Path) -> None:
    base = ("--model", str(CELL), "--scenario", str(SCENARIOS / "offset.toml"))
    code, rep, err = report_of(bins["conveyor"], tmp_path, *base)
    assert code == 0 and rep["outcome"] == "grasped", err   # B01 corrects the 7 mm
    code, rep, err = report_of(bins["conveyor"], tmp_path, *base, "--set", "delta_fast=1",
                               "--set", "delta_slow=1")
    assert rep["outcome"] == "impact" and rep["impact"] is True, err
    assert 9.5 < rep["impact_time"] < 11                    # the sim: 10.206 s


@pytest.mark.xdist_group("mujoco")
def test_oversized_halts_error(bins: dict[str, Path], tmp_path: Path) -> None:
    code, rep, err = report_of(bins["conveyor"], tmp_path, "--model", str(CELL),
                               "--scenario", str(SCENARIOS / "oversized.toml"))
    assert code == 1 and "object too large" in err
    assert rep["outcome"] == "halted_error" and rep["impact"] is False


@pytest.mark.xdist_group("mujoco")
def test_scenario_keys_the_model_fixes_or_lacks(bins: dict[str, Path], tmp_path: Path) -> None:
    done = run(bins["conveyor"], "--model", str(CELL), "--set", "barrier.x_g1=0.25")
    assert done.returncode == 2 and "fixes it at 0.2" in done.stderr
    done = run(bins["conveyor"], "--model", str(CELL), "--set", "barrier.colour=3")
    assert done.returncode == 2 and "unknown scenario key 'barrier.colour'" in done.stderr
    code, rep, err = report_of(bins["conveyor"], tmp_path, "--model", str(CELL), "--scenario",
                               str(SCENARIOS / "nominal.toml"), "--set", "cylinder.x0=0.12")
    assert code == 0 and rep["outcome"] == "grasped", err   # a later cylinder, still grasped
    assert rep["scenario"]["cylinder.x0"] == "0.12"


@pytest.mark.xdist_group("mujoco")
@pytest.mark.parametrize("case", ["missing", "malformed", "not_mjcf", "no_model", "empty", "directory",
                                  "does_not_compile"])
def test_bad_models_are_clear_errors(bins: dict[str, Path], tmp_path: Path, case: str) -> None:
    model = tmp_path / "m.xml"
    if case == "malformed":
        model.write_text("<mujoco><worldbody><body></worldbody>")
    elif case == "not_mjcf":
        model.write_text("<html></html>")
    elif case == "empty":
        model.write_text("")
    elif case == "directory":
        model.mkdir()
    elif case == "does_not_compile":
        model.write_text(PROBE_MODEL.replace('joint="slide" kp', 'joint="nosuch" kp'))
    args = () if case == "no_model" else ("--model", str(model))
    done = run(bins["conveyor"], *args)
    assert done.returncode == 2, done.stderr
    expected = {"missing": "cannot read model", "malformed": f"model {model}: XML parse error",
                "not_mjcf": f"model {model}", "no_model": "needs --model",
                "empty": f"model {model}: ParseXML: empty file", "directory": "Is a directory",
                "does_not_compile": "unknown transmission target 'nosuch'"}[case]
    assert expected in done.stderr, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr  # one line, no crash


@pytest.mark.xdist_group("mujoco")
@pytest.mark.parametrize("text,message", [
    ("barrier.colour = 3\n", "s.toml:1: barrier.colour: unknown scenario key 'barrier.colour'"),
    ("sim.seed = 1\nbarrier.x_g1 = 0.25\n", "s.toml:2: barrier.x_g1: scenario key barrier.x_g1 = 0.25, "
     "but the model"),
    ("gripper.sensor_noise = 2\n", "s.toml:1: gripper.sensor_noise: 2 is out of range: it must be in [0, 1]"),
    ("sim.max_time = -1\n", "s.toml:1: sim.max_time: -1 is out of range"),
    ("calib.dx 0.01\n", "s.toml:1: expected KEY = VALUE"),
    ("sim.name = \"open\n", "s.toml:1: bad string: \"open"),
    ("sim.name = open\n", "s.toml:1: sim.name needs a quoted string, not 'open'"),
    ("calib.dx = 1__0\n", "s.toml:1: calib.dx needs a number, not '1__0'"),
    ("calib.dx = 0\ncalib.dx = 0.01\n", "s.toml:2: calib.dx is set twice (first on line 1)"),
    ("outcome.success = 'cylinder above 3'\n", "s.toml:1: outcome.success: expected 'BODY.x|y|z OP VALUE'"),
])
def test_bad_scenario_files_are_clear_errors(bins: dict[str, Path], tmp_path: Path, text: str, message: str) -> None:
    scenario = tmp_path / "s.toml"
    scenario.write_text(text)
    done = run(bins["conveyor"], "--model", str(CELL), "--scenario", str(scenario))
    assert done.returncode == 2 and message in done.stderr, done.stderr
    missing = run(bins["conveyor"], "--model", str(CELL), "--scenario", str(tmp_path / "none.toml"))
    assert missing.returncode == 2 and "cannot read scenario" in missing.stderr


@pytest.mark.xdist_group("mujoco")
@pytest.mark.parametrize("path, reason", [("/proc/self/mem", "Input/output error"), ("DIR", "Is a directory")])
def test_a_scenario_that_cannot_be_read_is_an_error(bins: dict[str, Path], tmp_path: Path, path: str,
                                                    reason: str) -> None:
    path = str(tmp_path) if path == "DIR" else path
    done = run(bins["conveyor"], "--model", str(CELL), "--scenario", path)
    assert done.returncode == 2 and f"{path}: cannot read scenario: {reason}" in done.stderr, done.stderr


@pytest.mark.xdist_group("mujoco")
def test_the_scenario_file_is_read_as_the_sim_reads_it(bins: dict[str, Path], tmp_path: Path) -> None:
    """The one TOML reader of the worlds: escapes, literal strings, 1_000, comments."""
    scenario = tmp_path / "s.toml"
    scenario.write_text('sim.name = "a\\tb \\u00e9 # not a comment"  # a comment\n'
                        "sim.max_time = 1_0\noutcome.success_name = 'held'\n")
    done = run(bins["conveyor"], "--model", str(CELL), "--scenario", str(scenario), "--settings")
    assert done.returncode == 0, done.stderr
    rows = {r["key"]: r["value"] for r in json.loads(done.stdout)["settings"]}
    assert rows["sim.name"] == "a\tb \u00e9 # not a comment"
    assert rows["sim.max_time"] == 10 and rows["outcome.success_name"] == "held"


@pytest.mark.xdist_group("mujoco")
def test_deterministic(bins: dict[str, Path], tmp_path: Path) -> None:
    traces = []
    for i in range(2):
        trace = tmp_path / f"t{i}.csv"
        done = run(bins["conveyor"], "--model", str(CELL), "--scenario", str(SCENARIOS / "offset.toml"),
                   "--trace", str(trace))
        assert done.returncode == 0, done.stderr
        traces.append(trace.read_bytes())
    assert traces[0] == traces[1]


def test_reactc_run_with_the_cell(runtime_build: Path) -> None:
    """The issue's command, through reactc run (its build cache, --backend mujoco, --model)."""
    done = subprocess.run([sys.executable, "-m", "reactc", "run", str(CONVEYOR / "conveyor.react"),
                           "--backend", "mujoco", "--model", str(CELL),
                           "--scenario", str(SCENARIOS / "nominal.toml")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("outcome: grasped, no impact, ")
    done = subprocess.run([sys.executable, "-m", "reactc", "run", str(CONVEYOR / "conveyor.react"),
                           "--model", str(CELL)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and "needs --backend mujoco" in done.stderr


# --- --batch, --settings --------------------------------------------------------------------

RESULT_FIELDS = ["row", "exit", "outcome", "halt", "impact", "impact_time", "cycles", "settle_periods", "message"]
BATCH_KEYS = ["calib.dx", "calib.dy", "calib.yaw", "delta_fast", "delta_slow", "cylinder.diameter", "gripper.max_opening", "sim.max_time",
              "barrier.noise", "sim.seed"]
# Rows that end each way the cell judges a run: grasped, corrected, impact (with its time),
# halt error with its message, timeout, noise; and the first row again, after all the others.
BATCH_ROWS = [
    ["0", "0", "0", "1.1", "0.9", "0.04", "0.1", "30", "0", "1"],
    ["0.01", "0", "0", "1.1", "0.9", "0.04", "0.1", "30", "0", "2"],
    ["-0.007", "-0.008", "0.02", "1", "1", "0.04", "0.1", "12", "0", "3"],
    ["0", "0", "0", "1.1", "0.9", "0.08", "0.07", "30", "0", "4"],
    ["0", "0", "0", "1.1", "0.9", "0.04", "0.1", "1", "0", "5"],
    ["0", "0", "0", "1.1", "0.9", "0.04", "0.1", "30", "0.001", "6"],
    ["0", "0", "0", "1.1", "0.9", "0.04", "0.1", "30", "0", "1"],
]


def read_results(path: Path) -> list[dict[str, str]]:
    import csv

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


@pytest.mark.xdist_group("mujoco")
def test_batch_rows_equal_single_runs(bins: dict[str, Path], tmp_path: Path) -> None:
    """Every episode of a --batch is a fresh model and data: its --results row is the report
    of a single run with the same --set values, to the byte, and an episode run after six
    others is the one run first."""
    batch = tmp_path / "b.csv"
    batch.write_text("\n".join([",".join(BATCH_KEYS), *(",".join(r) for r in BATCH_ROWS)]) + "\n")
    base = ("--model", str(CELL), "--scenario", str(SCENARIOS / "nominal.toml"))
    done = run(bins["conveyor"], *base, "--batch", str(batch), "--results", str(tmp_path / "r.csv"))
    assert done.returncode == 0, done.stderr
    assert done.stderr.strip() == f"conveyor_grasp: {len(BATCH_ROWS)} episodes run"
    results = read_results(tmp_path / "r.csv")
    assert [r["outcome"] for r in results] == ["grasped", "grasped", "impact", "halted_error", "timeout",
                                               results[5]["outcome"], "grasped"]
    for i, row in enumerate(BATCH_ROWS[:6]):
        sets = [a for k, v in zip(BATCH_KEYS, row) for a in ("--set", f"{k}={v}")]
        rep = tmp_path / f"single{i}.json"
        single = run(bins["conveyor"], *base, *sets, "--report", str(rep))
        report = json.loads(rep.read_text())
        got = results[i]
        assert got["exit"] == str(single.returncode), (row, got, single.stderr)
        for field in ("outcome", "halt", "impact", "cycles", "settle_periods"):
            assert got[field] == json_text(report[field]), (row, field, got, report)
        if report["impact_time"] is None:
            assert got["impact_time"] == ""
        else:  # the number as the report wrote it, byte for byte
            assert f'"impact_time": {got["impact_time"]},' in rep.read_text()
    assert results[3]["message"] == "object too large"
    assert {k: v for k, v in results[6].items() if k != "row"} == {k: v for k, v in results[0].items() if k != "row"}


@pytest.mark.xdist_group("mujoco")
def test_batch_refuses_a_bad_row_before_any_episode(bins: dict[str, Path], tmp_path: Path) -> None:
    results = tmp_path / "r.csv"
    for bad, message in (("barrier.x_g1\n0.2\n0.25\n", "b.csv:3: bad barrier.x_g1=0.25"),
                         ("barrier.noise\n0\n1.5\n", "b.csv:3: bad barrier.noise=1.5"),
                         ("mujoco.timestep\n0.001\n0.0007\n", "not a whole number of the model's timestep")):
        batch = tmp_path / "b.csv"
        batch.write_text(bad)
        done = run(bins["conveyor"], "--model", str(CELL), "--batch", str(batch), "--results", str(results))
        assert done.returncode == 2 and message in done.stderr, done.stderr
        assert not results.exists()


def settings_of(binary: Path, *args: str) -> dict[str, dict]:
    done = run(binary, *args, "--settings")
    assert done.returncode == 0, done.stderr
    return {s["key"]: s for s in json.loads(done.stdout)["settings"]}


@pytest.mark.xdist_group("mujoco")
def test_settings_list_the_models_keys(bins: dict[str, Path]) -> None:
    keys = settings_of(bins["conveyor"], "--model", str(CELL), "--scenario", str(SCENARIOS / "offset.toml"),
                       "--set", "noise.G3=0.002")
    assert keys["calib.dx"]["value"] == -0.007 and keys["calib.dx"]["default"] == 0   # the scenario's
    assert keys["offset.robot.x"]["value"] == -0.007                                 # what calib.dx sets
    assert keys["noise.G3"]["value"] == 0.002 and keys["noise.G3"]["default"] == 0
    assert (keys["barrier.x_g1"]["min"], keys["barrier.x_g1"]["max"]) == (0.2, 0.2)  # the model fixes it
    assert keys["init.robot.x"]["default"] == 0.3 and keys["body.cylinder.y"]["default"] == 0.06
    assert keys["sim.seed"]["kind"] == "int" and keys["barrier.noise"]["max"] == 1
    assert keys["mujoco.timestep"]["value"] == 0.001 and keys["sim.name"]["value"] == "offset"
    assert keys["outcome.success_name"]["value"] == "grasped"
    probe = settings_of(bins["probe"], "--model", str(bins["probe.xml"]), "--set", "mujoco.timestep=0.0005")
    assert "calib.dx" not in probe and "barrier.noise" not in probe   # no robot, no barriers
    assert probe["mujoco.timestep"]["value"] == 0.0005 and probe["mujoco.timestep"]["default"] == 0.001
    assert {"init.push", "init.slide", "init.target.x", "init.target.c", "noise.slide_pos", "noise.pos[2]"} <= set(probe)
    assert probe["init.target.y"]["default"] == 0.3                    # the mocap body's place


# --- noise ----------------------------------------------------------------------------------

def column(trace: Path, name: str) -> list[float]:
    header, rows = trace_rows(trace)
    i = header.index(name)
    return [float(r[i]) for r in rows]


@pytest.mark.xdist_group("mujoco")
def test_gaussian_noise_from_the_scenario_and_from_mjcf(bins: dict[str, Path], tmp_path: Path) -> None:
    """The probe's commands do not depend on what it reads, so a noisy trace is the clean one
    plus the noise: 1000 draws whose spread is the sigma asked for, from the scenario's
    noise.CH or else the MJCF noise attribute (which mj_step itself does not apply)."""
    import statistics

    def trace(model: Path, *sets: str) -> Path:
        out = tmp_path / f"t{len(list(tmp_path.iterdir()))}.csv"
        done = run(bins["probe"], "--model", str(model), "--trace", str(out), *sets)
        assert done.returncode == 0, done.stderr
        return out

    clean = column(trace(bins["probe.xml"]), "slide_pos")
    noisy = column(trace(bins["probe.xml"], "--set", "noise.slide_pos=0.01"), "slide_pos")
    diff = [a - b for a, b in zip(noisy, clean)]
    assert abs(statistics.mean(diff)) < 0.002 and 0.009 < statistics.stdev(diff) < 0.011
    assert column(trace(bins["probe.xml"], "--set", "noise.slide_pos=0.01", "--set", "sim.seed=2"),
                  "slide_pos") != noisy                                   # another seed, other draws
    mjcf = tmp_path / "noisy.xml"
    mjcf.write_text(PROBE_MODEL.replace('<jointpos name="slide_pos" joint="slide"/>',
                                        '<jointpos name="slide_pos" joint="slide" noise="0.01"/>'))
    assert column(trace(mjcf), "slide_pos") == noisy                       # the same sigma, the same draws
    assert column(trace(mjcf, "--set", "noise.slide_pos=0"), "slide_pos") == clean
    assert column(trace(bins["probe.xml"], "--set", "dropout.slide_pos=1"), "slide_pos") == [-1.0] * len(clean)
    # a channel's noise is its own stream: noise on another channel leaves its draws as they were
    both = trace(bins["probe.xml"], "--set", "noise.slide_pos=0.01", "--set", "noise.pos[2]=0.01")
    assert column(both, "slide_pos") == noisy and column(both, "pos[2]") != column(trace(bins["probe.xml"]), "pos[2]")


@pytest.mark.xdist_group("mujoco")
def test_barrier_flips_and_dropouts(bins: dict[str, Path], tmp_path: Path) -> None:
    """G1 is clear until 0.6 s and blocked until 1.4 s. barrier.noise (the sim's key) flips
    both barriers' readings with its probability; barrier.dropout loses a blocked one."""
    def g1(*sets: str) -> list[float]:
        trace = tmp_path / "t.csv"
        done = run(bins["conveyor"], "--model", str(CELL), "--scenario", str(SCENARIOS / "nominal.toml"),
                   "--set", "sim.max_time=1.4", "--trace", str(trace), *sets)
        assert done.returncode in (0, 1, 4), done.stderr   # the noise may well end the task early
        return column(trace, "G1")

    clean = g1()
    assert sum(clean[:295]) == 0 and sum(clean[305:695]) == 390
    flipped = g1("--set", "barrier.noise=0.2")
    assert len(flipped) >= 295 and 0.13 < sum(flipped[:295]) / 295 < 0.27                      # clear, read true 20 % of the time
    assert g1("--set", "barrier.dropout=1")[:700] == [0.0] * 700        # every blocked reading lost
    lost = g1("--set", "dropout.G1=0.5")
    assert sum(lost[:295]) == 0 and 0.4 < sum(lost[305:695]) / 390 < 0.6
    assert g1("--set", "barrier.noise=0.2", "--set", "sim.seed=1") == flipped   # the seed fixes the draws


@pytest.mark.xdist_group("mujoco")
def test_noisy_scenario_runs_and_is_deterministic(bins: dict[str, Path], tmp_path: Path) -> None:
    """noisy.toml as the sim reads it: barrier and jaw-sensor flips, the belt's ripple, and D3/D4
    noise, which applies only where the controller binds D3/D4 (conveyor.react does not)."""
    traces = []
    for seed in ("1", "1", "2"):
        trace = tmp_path / f"t{len(traces)}.csv"
        done = run(bins["conveyor"], "--model", str(CELL), "--scenario", str(SCENARIOS / "noisy.toml"),
                   "--set", f"sim.seed={seed}", "--set", "sim.max_time=3", "--trace", str(trace))
        assert done.returncode in (0, 1, 4), done.stderr
        traces.append(trace.read_bytes())
    assert traces[0] == traces[1] and traces[0] != traces[2]


@pytest.mark.xdist_group("mujoco")
def test_slip_and_ripple_of_an_effector(bins: dict[str, Path], tmp_path: Path) -> None:
    """belt_only commands 0.05 m/s for 2 s: 0.1 m. With conveyor.slip 0.25 the belt makes
    0.075 m; with a 10 % ripple at 0.25 Hz, 0.1 + 0.1 * 0.05 * 4 / pi (the integral of the
    sine over half its period)."""
    import math

    def belt(*sets: str) -> float:
        code, rep, err = report_of(bins["belt_only"], tmp_path, "--model", str(CELL), "--set", "sim.settle=0",
                                   "--set", "outcome.impact=none", *sets)
        assert code == 0, err
        return rep["final"]["conveyor"]

    assert belt("--set", "conveyor.slip=0.25") == pytest.approx(0.075, abs=1e-9)
    assert belt("--set", "ripple.conveyor=0.1", "--set", "ripple_freq.conveyor=0.25") == \
        pytest.approx(0.1 + 0.1 * 0.05 * 4 / math.pi, abs=2e-5)


@pytest.mark.xdist_group("mujoco")
@pytest.mark.parametrize("sets,message", [
    (["noise.G9=0.1"], "scenario key noise.G9 names channel 'G9', which no receptor binds"),
    (["flip.x_t=0.1"], "scenario key flip.x_t names channel 'x_t', which no receptor binds"),
    (["slip.belt=0.1"], "scenario key slip.belt names channel 'belt', which no effector binds"),
    (["noise.G1=-1"], "noise.G1: -1 is out of range: it must be >= 0"),
    (["flip.G1=1.5"], "flip.G1: 1.5 is out of range: it must be in [0, 1]"),
    (["barrier.dropout=x"], "barrier.dropout: 'x' is not a finite number"),
    (["sim.seed=1.5"], "sim.seed: 1.5 is not an integer"),
    (["sim.max_time=0"], "sim.max_time: 0 is out of range: it must be in (0, 1000000000]"),
    (["cylinder.diameter=0"], "cylinder.diameter: 0 is out of range: it must be in [0.0001, 1]"),
    (["drive.vmax=inf"], "drive.vmax: 'inf' is not a finite number"),
])
def test_bad_scenario_values_are_clear_errors(bins: dict[str, Path], sets: list[str], message: str) -> None:
    args = [a for kv in sets for a in ("--set", kv)]
    done = run(bins["conveyor"], "--model", str(CELL), *args)
    assert done.returncode == 2 and message in done.stderr, done.stderr


# --- outcome names --------------------------------------------------------------------------

@pytest.mark.xdist_group("mujoco")
def test_the_scenario_names_the_success_and_failure(bins: dict[str, Path], tmp_path: Path) -> None:
    base = ("--model", str(CELL), "--scenario", str(SCENARIOS / "nominal.toml"))
    code, rep, err = report_of(bins["conveyor"], tmp_path, *base, "--set", "outcome.success_name=lifted")
    assert code == 0 and rep["outcome"] == "lifted" and rep["lifted"] is True and "grasped" not in rep, err
    code, rep, err = report_of(bins["conveyor"], tmp_path, *base, "--set", "outcome.success=cylinder.z > 1",
                               "--set", "outcome.failure_name=dropped")
    assert code == 0 and rep["outcome"] == "dropped" and rep["grasped"] is False, err
    for value, message in (("impact", "'impact' is an outcome the backend reports on its own"),
                           ("Lifted", "'Lifted' is not an outcome name"),
                           ("missed", "outcome.success_name and outcome.failure_name are both 'missed'")):
        done = run(bins["conveyor"], *base, "--set", f"outcome.success_name={value}")
        assert done.returncode == 2 and message in done.stderr, done.stderr


# --- degenerate physics (docs/mujoco.md, "When the physics cannot go on") ---------------------

@pytest.mark.xdist_group("mujoco")
@pytest.mark.parametrize("timestep, says", [
    ("0", "mujoco.timestep = 0: MuJoCo's timestep must be a finite number above 0"),
    ("1e-300", "more than the limit of 100000"),
    ("1e-12", "more than the limit of 100000"),
])
def test_a_timestep_that_cannot_run_is_refused(bins: dict[str, Path], tmp_path: Path, timestep: str,
                                               says: str) -> None:
    """A timestep of 0 made 'substeps': -2147483648 and never stepped, exit 0; 1e-12 ran 2e9
    steps a period. Now exit 2, naming the key and the limit, from the model or from --set."""
    model = tmp_path / "m.xml"
    model.write_text(PROBE_MODEL.replace('timestep="0.001"', f'timestep="{timestep}"'))
    done = run(bins["probe"], "--model", str(model))
    assert done.returncode == 2 and says in done.stderr, done.stderr
    if timestep != "0":  # --set refuses 0 as out of its range already
        done = run(bins["probe"], "--model", str(bins["probe.xml"]), "--set", f"mujoco.timestep={timestep}")
        assert done.returncode == 2 and says in done.stderr and "not a param" not in done.stderr, done.stderr


@pytest.mark.xdist_group("mujoco")
def test_diverging_physics_ends_the_run_as_a_backend_fault(bins: dict[str, Path], tmp_path: Path) -> None:
    """gear=1e300: MuJoCo resets the state on every step (mjWARN_BADQACC) and the run looked
    normal, positions 0. Now the first such warning ends it: exit 7, outcome backend_fault, the
    warning's text in the report and on stderr; the trace has the period that ran."""
    model = tmp_path / "m.xml"
    model.write_text(PROBE_MODEL.replace('<position name="push" joint="slide" kp="200" kv="40"/>',
                                         '<motor name="push" joint="slide" gear="1e300"/>'))
    trace, report = tmp_path / "t.csv", tmp_path / "r.json"
    done = run(bins["probe"], "--model", str(model), "--trace", str(trace), "--report", str(report))
    assert done.returncode == 7, done.stderr
    got = json.loads(report.read_text())
    assert got["outcome"] == "backend_fault" and got["halt"] == "none"
    assert "QACC" in got["backend_fault"], got
    assert "probe: backend fault: MuJoCo: " in done.stderr and "QACC" in done.stderr
    assert len(trace.read_text().splitlines()) == 1 + got["cycles"]


@pytest.mark.xdist_group("mujoco")
def test_a_known_key_with_a_bad_value_says_what_is_wrong(bins: dict[str, Path]) -> None:
    done = run(bins["probe"], "--model", str(bins["probe.xml"]), "--set", "mujoco.timestep=0.004")
    assert done.returncode == 2 and "not a whole number" in done.stderr, done.stderr
    assert "not a param" not in done.stderr
    done = run(bins["probe"], "--model", str(bins["probe.xml"]), "--set", "sim.seed=9007199254740993")
    assert done.returncode == 2 and "not exact as a double" in done.stderr, done.stderr
    done = run(bins["probe"], "--model", str(bins["probe.xml"]), "--set", "nosuch.key=1")
    assert done.returncode == 2 and "is not a param of probe nor a setting of backend 'mujoco'" in done.stderr
