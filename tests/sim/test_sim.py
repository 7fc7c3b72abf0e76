"""The conveyor world (runtime/sim) and the paper's handwritten controller on it."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import pytest

from .conftest import CONVEYOR, DT, ROOT, run_controller, run_probe

W = 0.05        # the spec's belt speed, m/s
STEP = W * DT   # belt travel per period
FAR = ("robot.init.x=2.0", "robot.init.y=-0.5")  # the gripper out of the way
FAR_POSE = "2.0 -0.5 0.1 0 0 0 0.06"


def edges(readings: list[list[float]], column: int) -> tuple[float, float]:
    """(first t the reading is 1, first t after that it is 0 again)."""
    on = [r[1] for r in readings if r[column] == 1]
    assert on, "the beam was never blocked"
    off = [r[1] for r in readings if r[1] > on[0] and r[column] == 0]
    return on[0], off[0]


# --- barriers ---------------------------------------------------------------------

@pytest.mark.parametrize("diameter", [0.02, 0.04, 0.07])
def test_g1_blocked_for_d_over_w(sim_probe: Path, tmp_path: Path, diameter: float) -> None:
    probe = run_probe(sim_probe, tmp_path, f"3000 {STEP} {FAR_POSE}\n", *FAR,
                      f"cylinder.diameter={diameter}", "cylinder.x0=0.1")
    assert probe.code == 0, probe.stderr
    t_p1, t_k1 = edges(probe.readings, 2)
    # the leading edge reaches x_G1 = 0.2 after (0.2 - 0.1 - d/2) / w, within a period
    assert abs(t_p1 - (0.1 - diameter / 2) / W) <= DT + 1e-9
    # d = w (t_k1 - t_p1) recovers the diameter to within a period's travel
    assert abs(W * (t_k1 - t_p1) - diameter) <= STEP + 1e-9


@pytest.mark.parametrize("y_c", [0.03, 0.06, 0.09])
@pytest.mark.parametrize("theta", [math.pi / 4, math.pi / 3])
def test_g2_delay_matches_eq5(sim_probe: Path, tmp_path: Path, y_c: float, theta: float) -> None:
    """Eq. (5) treats the cylinder as a point; the world has a circle of radius r.

    G1 fires when the leading point (xc + r, y_c) reaches x_G1, G2 when the circle touches
    its beam, i.e. when the center is r / sin(theta) behind the beam line. So eq. (5)
    recovers y = y_c - r (1 - sin theta) / cos theta, not y_c: 8.3 mm short for r = 20 mm
    at 45 degrees. Each edge is seen up to one period late, so the tolerance is two
    periods of belt travel times tan(theta).
    """
    r, x_g1, l = 0.02, 0.2, 0.1
    probe = run_probe(sim_probe, tmp_path, f"6000 {STEP} {FAR_POSE}\n", *FAR,
                      "cylinder.x0=0.1", f"cylinder.y={y_c}", f"barrier.theta={theta!r}")
    assert probe.code == 0, probe.stderr
    t_p1, _ = edges(probe.readings, 2)
    t_p2, _ = edges(probe.readings, 3)
    exact_delay = (l + y_c / math.tan(theta) - r / math.sin(theta) + r) / W
    assert abs((t_p2 - t_p1) - exact_delay) <= 2 * DT + 1e-9
    y_eq5 = (W * (t_p2 - t_p1) - l) * math.tan(theta)
    bias = r * (1 - math.sin(theta)) / math.cos(theta)
    assert abs(y_eq5 - (y_c - bias)) <= 2 * STEP * math.tan(theta) + 1e-9
    assert y_eq5 < y_c - bias / 2  # the point model's error is real, not noise


def test_lifted_cylinder_stops_blocking(sim_probe: Path, tmp_path: Path) -> None:
    probe = run_probe(sim_probe, tmp_path, f"1 0 {FAR_POSE}\n", *FAR, "cylinder.x0=0.2")
    assert probe.readings[0][2] == 1
    probe = run_probe(sim_probe, tmp_path, f"1 0 {FAR_POSE}\n", *FAR, "cylinder.x0=0.2",
                      "barrier.height=0")
    assert probe.readings[0][2] == 0


# --- gripper: proximity sensors, impact, grasp ------------------------------------

CYL = ("cylinder.x0=0.4", "cylinder.y=0.06")  # static belt: center (0.4, 0.06), r = 0.02


def at_pose(x: float, y: float, z: float = 0.03, opening: float = 0.05) -> tuple[str, ...]:
    return (f"robot.init.x={x!r}", f"robot.init.y={y!r}", f"robot.init.z={z!r}",
            f"gripper.init={opening!r}")


def sense(sim_probe: Path, tmp: Path, x: float, y: float, z: float = 0.03,
          opening: float = 0.05, *sets: str) -> int:
    """v = bits(G3, G4) seen with the gripper standing at the pose."""
    probe = run_probe(sim_probe, tmp, f"1 0 {x!r} {y!r} {z!r} 0 0 0 {opening!r}\n",
                      *CYL, *at_pose(x, y, z, opening), *sets)
    assert probe.code == 0, probe.stderr
    _, _, _, _, g3, g4 = probe.readings[0]
    return int(g3) * 2 + int(g4)


# Front finger 7 mm behind the centre line + 25 mm = 18 mm from the center: its line
# cuts the circle on a chord that starts at y = 0.06 - sqrt(r^2 - 0.018^2) = 0.051282.
CHORD_START = 0.06 - math.sqrt(0.02**2 - 0.018**2)


@pytest.mark.parametrize("x, gap, v", [
    (0.393, 0.003, 0b01),   # front finger's line cuts the circle, 3 mm ahead: G4
    (0.393, 0.006, 0b00),   # 6 mm ahead: beyond the 5 mm range
    (0.407, 0.003, 0b10),   # mirrored: the rear finger's line, G3
    (0.400, 0.003, 0b00),   # centered, 5 mm clear each side: nothing in either path
])
def test_proximity_sensor_geometry(sim_probe: Path, tmp_path: Path, x: float, gap: float,
                                   v: int) -> None:
    assert sense(sim_probe, tmp_path, x, CHORD_START - gap) == v


def test_proximity_sensors_too_large_and_height(sim_probe: Path, tmp_path: Path) -> None:
    # jaws 35 mm apart around a 40 mm cylinder: both lines cut it, on chords that start
    # at y = 0.06 - sqrt(r^2 - 0.0175^2) = 0.0503, 3.3 mm ahead of the tips
    assert sense(sim_probe, tmp_path, 0.4, 0.047, 0.03, 0.035) == 0b11
    # the same with the tips above the cylinder's top (0.06): they see nothing
    assert sense(sim_probe, tmp_path, 0.4, 0.047, 0.07, 0.035) == 0b00


FAST = ("robot.vmax=1000", "robot.amax=1e9")  # the gripper reaches each command at once


def test_impact_when_a_finger_enters_the_circle(sim_probe: Path, tmp_path: Path) -> None:
    y0 = CHORD_START - 0.003
    script = (f"2 0 0.393 {y0!r} 0.03 0 0 0 0.05\n"
              f"3 0 0.393 {CHORD_START + 0.001!r} 0.03 0 0 0 0.05\n")
    probe = run_probe(sim_probe, tmp_path, script, *CYL, *FAST, *at_pose(0.393, y0))
    assert probe.code == 0, probe.stderr
    rep = probe.report
    assert rep["impact"] is True and rep["outcome"] == "impact"
    assert rep["impact_cycle"] == 2 and rep["impact_time"] == pytest.approx(2 * DT)
    assert [int(r[5]) for r in probe.readings[:2]] == [1, 1]  # G4 saw it coming


@pytest.mark.parametrize("x, z", [(0.4, 0.03), (0.393, 0.07)])
def test_no_impact_when_clear_or_above(sim_probe: Path, tmp_path: Path, x: float,
                                       z: float) -> None:
    # centered, the fingers straddle it; offset but above the top, they pass over it
    script = f"50 0 {x!r} 0.07 {z!r} 0 0 0 0.05\n"
    probe = run_probe(sim_probe, tmp_path, script, *CYL, *at_pose(x, 0.0, z))
    assert probe.report["impact"] is False and probe.report["impact_time"] is None


def test_grasp_close_and_lift(sim_probe: Path, tmp_path: Path) -> None:
    script = ("1 0 0.4 0.07 0.03 0 0 0 0.05\n"
              "1 0 0.4 0.07 0.03 0 0 0 0.0399\n"   # close to d (slightly under)
              "1 0 0.4 0.07 0.08 0 0 0 0.0399\n")  # lift by 50 mm
    probe = run_probe(sim_probe, tmp_path, script, *CYL, *at_pose(0.4, 0.07))
    rep = probe.report
    assert rep["outcome"] == "grasped" and rep["grasped"] and not rep["impact"]
    assert rep["final"]["held"] is True
    assert rep["final"]["cylinder"][2] == pytest.approx(0.05, abs=1e-12)
    assert rep["settle_periods"] > 0  # the lift completed after the last command


def test_closing_too_wide_is_no_grasp(sim_probe: Path, tmp_path: Path) -> None:
    script = ("1 0 0.4 0.07 0.03 0 0 0 0.05\n"
              "1 0 0.4 0.07 0.03 0 0 0 0.045\n"    # > d + grasp.tolerance (42 mm)
              "1 0 0.4 0.07 0.08 0 0 0 0.045\n")
    rep = run_probe(sim_probe, tmp_path, script, *CYL, *at_pose(0.4, 0.07)).report
    assert rep["outcome"] == "missed" and rep["grasped"] is False
    assert rep["final"]["cylinder"][2] == 0


# --- the calibration transform ----------------------------------------------------

def test_calibration_transform_maps_the_commanded_pose(sim_probe: Path, tmp_path: Path) -> None:
    dx, dy, dz, yaw = 0.01, -0.002, 0.003, 0.1
    x, y, z = 0.5, 0.1, 0.05
    probe = run_probe(sim_probe, tmp_path, f"3 0 {x} {y} {z} 0 0 0 0.05\n",
                      *at_pose(x, y, z), f"calib.dx={dx}", f"calib.dy={dy}",
                      f"calib.dz={dz}", f"calib.yaw={yaw}")
    tip = probe.report["final"]["gripper"]
    assert tip[0] == pytest.approx(math.cos(yaw) * x - math.sin(yaw) * y + dx, abs=1e-12)
    assert tip[1] == pytest.approx(math.sin(yaw) * x + math.cos(yaw) * y + dy, abs=1e-12)
    assert tip[2] == pytest.approx(z + dz, abs=1e-12)


def test_calibration_error_moves_the_fingers_into_view(sim_probe: Path, tmp_path: Path) -> None:
    y = CHORD_START - 0.003
    assert sense(sim_probe, tmp_path, 0.4, y) == 0b00
    assert sense(sim_probe, tmp_path, 0.4, y, 0.03, 0.05, "calib.dx=-0.007") == 0b01
    assert sense(sim_probe, tmp_path, 0.4, y, 0.03, 0.05, "calib.dx=0.007") == 0b10


# --- channels ---------------------------------------------------------------------

@pytest.mark.parametrize("flag, value, message", [
    ("--receptors", "G1,G5",
     "no receptor channel 'G5' (available: G1 G2 G3 G4 D3 D4)"),
    ("--effectors", "conveyor,arm,gripper",
     "no effector channel 'arm' (available: conveyor robot gripper)"),
])
def test_missing_channel(sim_probe: Path, tmp_path: Path, flag: str, value: str,
                         message: str) -> None:
    probe = run_probe(sim_probe, tmp_path, "", extra=(flag, value))
    assert probe.code == 2
    assert message in probe.stderr


# --- the handwritten controller on the four scenarios -----------------------------

def reactions(rows: list[dict[str, str]]) -> set[str]:
    return {r["reaction"] for r in rows}


def test_nominal_grasps_without_impact(handwritten: Path, tmp_path: Path) -> None:
    run = run_controller(handwritten, tmp_path, scenario="nominal")
    assert run.code == 0, run.stderr
    rep = run.report
    assert (rep["outcome"], rep["impact"], rep["grasped"], rep["halt"]) == \
        ("grasped", False, True, "ok")
    assert rep["impact_time"] is None and rep["cycles"] == len(run.rows)
    assert reactions(run.rows) == {"wait", "move", "B00"}
    assert rep["scenario"]["sim.name"] == "nominal"
    assert rep["scenario"]["cylinder.diameter"] == 0.04
    grasp = [r for r in run.rows if r["task"] == "grasp"]
    assert [int(r["step"]) for r in grasp] == list(range(1, 61))
    assert float(run.rows[-1]["t"]) < 10


def test_nominal_trace_follows_the_period_semantics(handwritten: Path, tmp_path: Path) -> None:
    rows = run_controller(handwritten, tmp_path, scenario="nominal").rows
    # no edge in the first period; the first measure step is step 1 of `wait`
    assert (rows[0]["task"], rows[0]["reaction"], rows[0]["step"]) == ("measure", "wait", "1")
    # G2 falls -> t_k2 >= 0 -> the until holds in that same period: approach starts there
    fall = next(i for i in range(1, len(rows))
                if rows[i - 1]["G2"] == "1" and rows[i]["G2"] == "0")
    assert rows[fall - 1]["task"] == "measure"
    assert (rows[fall]["task"], rows[fall]["step"]) == ("approach", "1")
    # d = w (t_k1 - t_p1) from the G1 edges, and the approach opens the jaws to d + eps
    t = [float(r["t"]) for r in rows]
    rise1 = next(i for i in range(1, len(rows)) if rows[i]["G1"] == "1")
    fall1 = next(i for i in range(rise1, len(rows)) if rows[i]["G1"] == "0")
    d = W * (t[fall1] - t[rise1])
    assert float(rows[fall]["gripper"]) == pytest.approx(d + 0.01, abs=1e-15)
    # B00's close step commands gripper = d, the lift raises z by h_l and halts
    assert float(rows[-2]["gripper"]) == pytest.approx(d, abs=1e-15)
    assert float(rows[-1]["robot.z"]) - float(rows[-2]["robot.z"]) == pytest.approx(0.05)


def test_offset_survives_thanks_to_b01(handwritten: Path, tmp_path: Path) -> None:
    run = run_controller(handwritten, tmp_path, scenario="offset")
    assert run.code == 0, run.stderr
    assert (run.report["outcome"], run.report["impact"]) == ("grasped", False)
    fired = [r for r in run.rows if r["reaction"] == "B01"]
    assert len(fired) > 100 and all(r["subspace"] == "V01" and r["G4"] == "1" for r in fired)
    # B00 is suspended, not restarted: its steps still run 1..60 in order
    assert [int(r["step"]) for r in run.rows if r["reaction"] == "B00"] == list(range(1, 61))


def test_offset_ahead_fires_b10(handwritten: Path, tmp_path: Path) -> None:
    run = run_controller(handwritten, tmp_path, "--set", "calib.dx=0.007", scenario="offset")
    assert run.report["outcome"] == "grasped"
    assert "B10" in reactions(run.rows) and "B01" not in reactions(run.rows)


def test_offset_without_corrections_ends_in_impact(handwritten: Path, tmp_path: Path) -> None:
    run = run_controller(handwritten, tmp_path, "--set", "delta_fast=1", "--set",
                         "delta_slow=1", scenario="offset")
    rep = run.report
    assert rep["outcome"] == "impact" and rep["impact"] is True
    assert 5 < rep["impact_time"] < 20
    row = run.rows[rep["impact_cycle"]]
    assert float(row["t"]) == rep["impact_time"] and row["reaction"] == "B01"
    assert run.code == 4 and rep["halt"] == "none"  # stuck in B01 until sim.max_time


def test_oversized_halts_error(handwritten: Path, tmp_path: Path) -> None:
    run = run_controller(handwritten, tmp_path, scenario="oversized")
    assert run.code == 1
    assert "object too large" in run.stderr
    rep = run.report
    assert (rep["outcome"], rep["halt"], rep["impact"]) == ("halted_error", "error", False)
    last = run.rows[-1]
    assert (last["subspace"], last["reaction"], last["G3"], last["G4"]) == \
        ("V11", "B11", "1", "1")


def test_noisy_has_a_defined_outcome(handwritten: Path, tmp_path: Path) -> None:
    run = run_controller(handwritten, tmp_path, scenario="noisy")
    assert run.code == 0, run.stderr
    assert (run.report["outcome"], run.report["impact"]) == ("grasped", False)
    fired = [r["reaction"] for r in run.rows if r["reaction"] in ("B01", "B10")]
    assert sorted(fired) == ["B01", "B10", "B10"]  # spurious G3/G4 flips
    assert run.report["scenario"]["conveyor.ripple"] == 0.1


def test_same_seed_same_trace(handwritten: Path, tmp_path: Path) -> None:
    a = run_controller(handwritten, tmp_path, scenario="noisy", tag="a")
    b = run_controller(handwritten, tmp_path, scenario="noisy", tag="b")
    assert a.trace_bytes == b.trace_bytes and len(a.trace_bytes) > 100_000
    c = run_controller(handwritten, tmp_path, "--set", "sim.seed=2", scenario="noisy", tag="c")
    assert c.trace_bytes != a.trace_bytes


def test_set_overrides_scenario_and_timeout(handwritten: Path, tmp_path: Path) -> None:
    run = run_controller(handwritten, tmp_path, "--set", "sim.max_time=1", scenario="nominal")
    assert run.code == 4
    assert run.report["outcome"] == "timeout" and run.report["halt"] == "none"
    assert len(run.rows) == 500 and run.report["scenario"]["sim.max_time"] == 1


# --- scenario errors ----------------------------------------------------------------

@pytest.mark.parametrize("text, message", [
    ("sim.seed = 3\n# ok\ncylinder.diamter = 0.04\n",
     ":3: unknown scenario key 'cylinder.diamter'"),
    ("sim.seed = 3\ncylinder.diameter 0.04\n",
     ":2: expected KEY = VALUE, got 'cylinder.diameter 0.04'"),
    ("cylinder.diameter = 4cm\n", ":1: cylinder.diameter needs a number, not '4cm'"),
    ("barrier.noise = 2\n", ":1: barrier.noise = 2 is out of range [0, 1]"),
    ("[cylinder]\n", ":1: tables are not in the sim's TOML subset"),
    ("sim.seed = 1\nsim.seed = 2\n", ":2: sim.seed is set twice (first on line 1)"),
])
def test_bad_scenario_file(handwritten: Path, tmp_path: Path, text: str, message: str) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    done = subprocess.run([str(handwritten), "--backend", "sim", "--scenario", str(bad)],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert f"{bad}{message}" in done.stderr


def test_scenario_directory_is_an_error(handwritten: Path, tmp_path: Path) -> None:
    done = subprocess.run([str(handwritten), "--backend", "sim", "--scenario", str(tmp_path)],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert f"{tmp_path}: cannot read scenario: Is a directory" in done.stderr


@pytest.mark.parametrize("max_time", ["1.9e16", "1e300"])
def test_huge_max_time_does_not_end_the_run(handwritten: Path, tmp_path: Path,
                                            max_time: str) -> None:
    """max_time / period past LONG_MAX is clamped to it, not cast (undefined behaviour)."""
    run = run_controller(handwritten, tmp_path, "--set", f"sim.max_time={max_time}",
                         scenario="nominal")
    assert run.code == 0 and run.report["outcome"] == "grasped" and len(run.rows) > 1000


def test_bad_set_key(handwritten: Path) -> None:
    done = subprocess.run([str(handwritten), "--backend", "sim", "--set", "gripper.colour=1"],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert "unknown scenario key 'gripper.colour'" in done.stderr


def test_scenario_strings_and_comments(handwritten: Path, tmp_path: Path) -> None:
    f = tmp_path / "s.toml"
    f.write_text('sim.name = "a \\"quoted\\" # name"  # comment\nsim.max_time = 0.01\n')
    run = run_controller(handwritten, tmp_path, "--scenario", str(f))
    assert run.report["scenario"]["sim.name"] == 'a "quoted" # name'
    assert run.report["cycles"] == 5


def test_readme_documents_every_key(handwritten: Path, tmp_path: Path) -> None:
    # a line key given, so that the report lists the stream.* and place.* keys too
    keys = set(run_controller(handwritten, tmp_path, "--set", "sim.max_time=0.002",
                              "--set", "stream.count=0").report["scenario"])
    readme = (ROOT / "runtime" / "sim" / "README.md").read_text()
    table = readme.split("| key | default | unit | meaning |")[1]
    documented = {line.split("`")[1] for line in table.splitlines() if line.startswith("| `")}
    assert keys == documented and len(keys) > 40


# --- sanitizers -----------------------------------------------------------------------

# With the conveyor e2e sanitizer tests on one xdist worker: the other never waits for
# runtime/build-san to be built.
@pytest.mark.xdist_group("build-san")
def test_scenarios_under_asan_ubsan(runtime_build: Path, tmp_path: Path, build_lock) -> None:
    from reactc.resources import eigen_include

    with build_lock(ROOT / "runtime" / "build-san", CONVEYOR / "build" / "san"):
        done = subprocess.run(["make", "-s", "-j2", "-C", str(CONVEYOR), "handwritten", "SAN=1",
                               f"EIGEN_INC={eigen_include() or ''}"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    exe = CONVEYOR / "build" / "san" / "handwritten"
    for scenario, code, outcome in [("offset", 0, "grasped"), ("oversized", 1, "halted_error")]:
        run = run_controller(exe, tmp_path, scenario=scenario, tag=scenario)
        assert "runtime error" not in run.stderr and "Sanitizer" not in run.stderr, run.stderr
        assert (run.code, run.report["outcome"]) == (code, outcome)


# --- robot limits and several cylinders ---------------------------------------------

def test_robot_follows_under_speed_and_acceleration_limits(sim_probe: Path,
                                                           tmp_path: Path) -> None:
    amax = 50.0
    x0 = 1.0
    sets = (*FAR, f"robot.init.x={x0}", "sim.settle=false", f"robot.amax={amax}")
    # 10 periods after a 0.1 m step: still accelerating at amax, v_k = k amax dt
    rep = run_probe(sim_probe, tmp_path, "10 0 1.1 -0.5 0.1 0 0 0 0.06\n", *sets).report
    assert rep["final"]["gripper"][0] - x0 == pytest.approx(amax * DT * DT * 55, rel=1e-9)
    # given time, it arrives exactly and does not overshoot on the way
    rep = run_probe(sim_probe, tmp_path, "200 0 1.1 -0.5 0.1 0 0 0 0.06\n", *sets).report
    assert rep["final"]["gripper"][0] == 1.1


def test_several_cylinders_block_g1_in_turn(sim_probe: Path, tmp_path: Path) -> None:
    probe = run_probe(sim_probe, tmp_path, f"4000 {STEP} {FAR_POSE}\n", *FAR,
                      "cylinder.count=2", "cylinder.x0=0.1", "cylinder2.x0=-0.2",
                      "cylinder2.diameter=0.03")
    g1 = [int(r[2]) for r in probe.readings]
    rises = [i for i in range(1, len(g1)) if g1[i] and not g1[i - 1]]
    assert len(rises) == 2
    # leading edges 0.1 + 0.02 and -0.2 + 0.015 are 0.305 m apart
    assert rises[1] - rises[0] == pytest.approx(0.305 / STEP, abs=1)


def test_handwritten_faults_on_a_non_bool_reading(handwritten: Path, tmp_path: Path) -> None:
    feed = tmp_path / "feed.csv"
    feed.write_text("t,G1,G2,G3,G4\n0,0,0,0,0\n0.002,0,nan,0,0\n0.004,0,0,0,0\n")
    trace = tmp_path / "t.csv"
    done = subprocess.run([str(handwritten), "--backend", "replay", "--input", str(feed),
                           "--trace", str(trace)], capture_output=True, text=True)
    assert done.returncode == 3
    assert "fault: a receptor reading is not a bool" in done.stderr
    last = trace.read_text().splitlines()[-1].split(",")
    assert last[1:5] == ["measure", "fault", "", "0"]
