"""The analog proximity channels D3/D4: geometry, saturation, noise, and the old draws kept."""

from __future__ import annotations

import math
import statistics
from pathlib import Path

import pytest

from .conftest import run_probe

# A static cylinder: center (0.4, 0.06), r = 0.02 (the sim's default 40 mm diameter).
CX, CY, R = 0.4, 0.06, 0.02
CYL = (f"cylinder.x0={CX}", f"cylinder.y={CY}")
BOTH = ("--receptors", "G3,G4,D3,D4")


def expected(tip_x: float, tip_y: float, range_: float = 0.03) -> float:
    """The sensor's ray from (tip_x, tip_y) along +Y to the circle, saturated at the range."""
    if abs(tip_x - CX) >= R:
        return range_
    return min((CY - tip_y) - math.sqrt(R * R - (tip_x - CX) ** 2), range_)


def read(sim_probe: Path, tmp: Path, x: float, y: float, *sets: str, z: float = 0.03,
         opening: float = 0.05, periods: int = 1) -> list[list[float]]:
    """Per period: G3 G4 D3 D4, with the gripper standing at the pose."""
    pose = (f"robot.init.x={x!r}", f"robot.init.y={y!r}", f"robot.init.z={z!r}",
            f"gripper.init={opening!r}")
    probe = run_probe(sim_probe, tmp, f"{periods} 0 {x!r} {y!r} {z!r} 0 0 0 {opening!r}\n",
                      *CYL, *pose, *sets, extra=BOTH)
    assert probe.code == 0, probe.stderr
    return [row[2:] for row in probe.readings]


@pytest.mark.parametrize("x, y", [
    (0.393, 0.04),    # front tip at 0.418, 18 mm off the center: D4 sees the chord
    (0.407, 0.04),    # mirrored: rear tip at 0.382, D3
    (0.380, 0.035),   # front tip at 0.405: 5 mm off, the chord 0.4 mm nearer than the edge
    (0.4, 0.04),      # centered, 25 mm each side: both lines miss the circle
    (0.42, 0.039),    # rear tip 5 mm off the center
])
def test_distance_is_the_ray_to_the_circle(sim_probe: Path, tmp_path: Path, x: float,
                                            y: float) -> None:
    (g3, g4, d3, d4), = read(sim_probe, tmp_path, x, y)
    half = 0.05 / 2
    # noise off: the reading is the geometry, to the last bit
    assert d3 == expected(x - half, y)
    assert d4 == expected(x + half, y)


def test_hand_computed_value(sim_probe: Path, tmp_path: Path) -> None:
    # front tip (0.418, 0.04): 0.06 - sqrt(0.02^2 - 0.018^2) - 0.04 = 11.28 mm
    (_, _, d3, d4), = read(sim_probe, tmp_path, 0.393, 0.04)
    assert d4 == pytest.approx(0.06 - math.sqrt(0.0004 - 0.000324) - 0.04, abs=1e-15)
    assert d4 == pytest.approx(0.0112822, abs=1e-7)
    assert d3 == 0.03


def test_saturation_and_range_key(sim_probe: Path, tmp_path: Path) -> None:
    # 51.3 mm ahead: beyond the default 30 mm, seen with a 60 mm range
    (_, g4, _, d4), = read(sim_probe, tmp_path, 0.393, 0.0)
    assert (g4, d4) == (0, 0.03)
    (_, _, d3, d4), = read(sim_probe, tmp_path, 0.393, 0.0, "gripper.distance_range=0.06")
    assert d4 == expected(0.393 + 0.025, 0.0, 0.06) and d4 < 0.06 and d3 == 0.06


def test_tip_inside_the_circle_reads_zero(sim_probe: Path, tmp_path: Path) -> None:
    # front tip at (0.418, 0.055): inside the circle, 18 mm off its center
    (_, _, _, d4), = read(sim_probe, tmp_path, 0.393, 0.055)
    assert d4 == 0.0


def test_tips_above_the_top_see_nothing(sim_probe: Path, tmp_path: Path) -> None:
    (_, _, d3, d4), = read(sim_probe, tmp_path, 0.393, 0.04, z=0.07)
    assert (d3, d4) == (0.03, 0.03)


def test_calibration_moves_the_line_of_sight(sim_probe: Path, tmp_path: Path) -> None:
    # commanded centered; the true gripper 7 mm behind: the front tip 18 mm off the center
    (_, _, d3, d4), = read(sim_probe, tmp_path, 0.4, 0.04, "calib.dx=-0.007")
    assert d3 == 0.03 and d4 == pytest.approx(expected(0.393 + 0.025, 0.04), abs=1e-15)


def test_noise_is_gaussian_about_the_truth(sim_probe: Path, tmp_path: Path) -> None:
    sigma = 0.001
    rows = read(sim_probe, tmp_path, 0.393, 0.04, f"gripper.distance_noise={sigma}",
                periods=4000)
    truth = expected(0.393 + 0.025, 0.04)
    d4 = [r[3] for r in rows]
    assert abs(statistics.fmean(d4) - truth) < 1e-4
    assert statistics.stdev(d4) == pytest.approx(sigma, rel=0.06)
    # the clear rear sensor reads the range less its noise: clamped, never above the range
    d3 = [r[2] for r in rows]
    assert max(d3) == 0.03 and min(d3) < 0.03 - sigma and min(d3) >= 0.0
    # the same seed gives the same readings; another seed others
    assert read(sim_probe, tmp_path, 0.393, 0.04, f"gripper.distance_noise={sigma}",
                periods=4000) == rows
    other = read(sim_probe, tmp_path, 0.393, 0.04, f"gripper.distance_noise={sigma}",
                 "sim.seed=2", periods=4000)
    assert [r[3] for r in other] != d4


def test_dropout_reads_the_range(sim_probe: Path, tmp_path: Path) -> None:
    rows = read(sim_probe, tmp_path, 0.393, 0.04, "gripper.distance_dropout=0.5", periods=2000)
    d4 = [r[3] for r in rows]
    lost = sum(1 for v in d4 if v == 0.03)
    assert set(d4) == {0.03, expected(0.393 + 0.025, 0.04)}
    assert 850 < lost < 1150
    (_, _, _, d4), = read(sim_probe, tmp_path, 0.393, 0.04, "gripper.distance_dropout=1")
    assert d4 == 0.03


def test_binding_d3_d4_keeps_the_old_readings(sim_probe: Path, tmp_path: Path) -> None:
    """The D3/D4 draws come from their own stream: G1..G4 read what they read without them."""
    noise = ("barrier.noise=0.05", "barrier.dropout=0.05", "gripper.sensor_noise=0.2",
             "gripper.distance_noise=0.002", "gripper.distance_dropout=0.1")
    script = "3000 0.0001 0.393 0.04 0.03 0 0 0 0.05\n"
    pose = ("robot.init.x=0.393", "robot.init.y=0.04", "robot.init.z=0.03", "cylinder.x0=0.3")
    old = run_probe(sim_probe, tmp_path, script, *pose, *noise,
                    extra=("--receptors", "G1,G2,G3,G4"))
    new = run_probe(sim_probe, tmp_path, script, *pose, *noise,
                    extra=("--receptors", "G1,D3,G2,G3,D4,G4"))
    assert old.code == new.code == 0, old.stderr + new.stderr
    assert [r[:6] for r in old.readings] == [[r[0], r[1], r[2], r[4], r[5], r[7]]
                                             for r in new.readings]
    assert len({r[6] for r in new.readings}) > 100  # D4 really was noisy
    # and without the D channels the new keys change nothing
    plain = run_probe(sim_probe, tmp_path, script, *pose, *noise[:3],
                      extra=("--receptors", "G1,G2,G3,G4"))
    assert plain.readings == old.readings


def test_distance_channel_must_be_real(sim_probe: Path, tmp_path: Path) -> None:
    # the probe binds a channel named D... as a real; any other kind is refused by the sim,
    # which the e2e test of v3 checks through a spec (tests/examples/test_v3.py)
    probe = run_probe(sim_probe, tmp_path, "", extra=("--receptors", "G1,D5"))
    assert probe.code == 2
    assert "no receptor channel 'D5' (available: G1 G2 G3 G4 D3 D4)" in probe.stderr


def test_sensor_dropout_loses_only_sightings(sim_probe: Path, tmp_path: Path) -> None:
    """gripper.sensor_dropout: a G3/G4 reading that sees the cylinder reads false with that
    probability (before the flips); one that sees nothing is never changed by it."""
    # front tip at 0.418, 18 mm off the center, 3 mm before the circle: G4 (5 mm of sight)
    # reads true, G3 false
    y = CY - math.sqrt(R * R - 0.018 ** 2) - 0.003
    (g3, g4, _, _), = read(sim_probe, tmp_path, 0.393, y)
    assert (g3, g4) == (0, 1)
    rows = read(sim_probe, tmp_path, 0.393, y, "gripper.sensor_dropout=0.5", periods=2000)
    lost = sum(1 for r in rows if r[1] == 0)
    assert {r[0] for r in rows} == {0}  # G3 saw nothing: never made true
    assert 850 < lost < 1150
    rows = read(sim_probe, tmp_path, 0.393, y, "gripper.sensor_dropout=1", periods=50)
    assert {(r[0], r[1]) for r in rows} == {(0, 0)}


def test_sensor_dropout_at_zero_draws_nothing(sim_probe: Path, tmp_path: Path) -> None:
    """A sensor_dropout of 0 leaves every other reading's draws as they were: the same seed
    gives the same noisy G1..G4 with the key unset and set to 0."""
    noise = ("barrier.noise=0.05", "barrier.dropout=0.05", "gripper.sensor_noise=0.2")
    script = "3000 0.0001 0.393 0.04 0.03 0 0 0 0.05\n"
    pose = ("robot.init.x=0.393", "robot.init.y=0.04", "robot.init.z=0.03", "cylinder.x0=0.3")
    plain = run_probe(sim_probe, tmp_path, script, *pose, *noise, extra=("--receptors", "G1,G2,G3,G4"))
    zero = run_probe(sim_probe, tmp_path, script, *pose, *noise, "gripper.sensor_dropout=0",
                     extra=("--receptors", "G1,G2,G3,G4"))
    assert plain.code == zero.code == 0, plain.stderr + zero.stderr
    assert plain.readings == zero.readings
    some = run_probe(sim_probe, tmp_path, script, *pose, *noise, "gripper.sensor_dropout=0.3",
                     extra=("--receptors", "G1,G2,G3,G4"))
    assert some.readings != plain.readings
