"""The mujoco backend (docs/mujoco.md): binding channels by name to a model's sensors,
actuators, joints and mocap bodies; substeps; the paper's cell (examples/conveyor/cell.xml)
against the sim's scenarios; bad models. Skipped, with the reason, where the reactc[mujoco]
extra is not installed (tests/test_mujoco_absent.py runs anyway)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from reactc.resources import mujoco_paths

ROOT = Path(__file__).resolve().parent.parent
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
@pytest.mark.parametrize("case", ["missing", "malformed", "not_mjcf", "no_model"])
def test_bad_models_are_clear_errors(bins: dict[str, Path], tmp_path: Path, case: str) -> None:
    model = tmp_path / "m.xml"
    if case == "malformed":
        model.write_text("<mujoco><worldbody><body></worldbody>")
    elif case == "not_mjcf":
        model.write_text("<html></html>")
    args = () if case == "no_model" else ("--model", str(model))
    done = run(bins["conveyor"], *args)
    assert done.returncode == 2, done.stderr
    expected = {"missing": "cannot read model", "malformed": f"model {model}",
                "not_mjcf": f"model {model}", "no_model": "needs --model"}[case]
    assert expected in done.stderr, done.stderr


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
