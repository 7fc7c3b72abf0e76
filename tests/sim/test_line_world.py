"""The production line in the sim: a stream of cylinders (count, spacing, jitter per seed),
the place location (a release there upright is a pick, elsewhere a drop), the report's line
fields, and a world without the line's keys reporting as before."""

from __future__ import annotations

from pathlib import Path

import pytest

from .conftest import DT, run_probe

W = 0.05
STEP = W * DT
FAR = ("robot.init.x=2.0", "robot.init.y=-0.5")
FAR_POSE = "2.0 -0.5 0.1 0 0 0 0.06"
FAST = ("robot.vmax=1000", "robot.amax=1e9")


def g1_rises(readings: list[list[float]]) -> list[int]:
    g1 = [int(r[2]) for r in readings]
    return [i for i in range(1, len(g1)) if g1[i] and not g1[i - 1]]


def test_stream_count_and_spacing(sim_probe: Path, tmp_path: Path) -> None:
    # 5 cylinders, 0.1 m apart, the first 0.05 m before G1: 0.55 m of belt shows them all
    probe = run_probe(sim_probe, tmp_path, f"6000 {STEP} {FAR_POSE}\n", *FAR,
                      "cylinder.x0=0.13", "stream.count=5", "stream.spacing=0.1")
    assert probe.code == 0, probe.stderr
    rises = g1_rises(probe.readings)
    assert len(rises) == 5
    assert [b - a for a, b in zip(rises, rises[1:])] == pytest.approx([0.1 / STEP] * 4, abs=1)
    assert probe.report["cylinders"] == 5 and probe.report["picks"] == 0


def test_stream_jitter_is_fixed_by_the_seed(sim_probe: Path, tmp_path: Path) -> None:
    def rises(seed: int) -> list[int]:
        probe = run_probe(sim_probe, tmp_path, f"12000 {STEP} {FAR_POSE}\n", *FAR,
                          "cylinder.x0=0.13", "stream.count=8", "stream.spacing=0.05",
                          "stream.jitter=0.03", f"sim.seed={seed}")
        assert probe.code == 0, probe.stderr
        return g1_rises(probe.readings)

    one, again, other = rises(1), rises(1), rises(2)
    assert one == again and one != other
    for r in (one, other):
        assert len(r) == 8
        gaps = [(b - a) * STEP for a, b in zip(r, r[1:])]
        assert all(0.05 - 2 * STEP <= g < 0.08 + 2 * STEP for g in gaps), gaps
        assert max(gaps) - min(gaps) > 0.005  # it does jitter


def test_stream_jitter_leaves_the_noise_as_it_was(sim_probe: Path, tmp_path: Path) -> None:
    """The jitter has its own draws: the sensor noise of a seed does not depend on it."""
    def g3(*sets: str) -> list[float]:
        probe = run_probe(sim_probe, tmp_path, f"300 0 {FAR_POSE}\n", *FAR,
                          "gripper.sensor_noise=0.3", "sim.seed=5", *sets)
        return [r[4] for r in probe.readings]

    assert g3() == g3("stream.count=50", "stream.jitter=0.1")


def test_overlapping_stream_is_refused(sim_probe: Path, tmp_path: Path) -> None:
    probe = run_probe(sim_probe, tmp_path, f"1 0 {FAR_POSE}\n", "stream.count=3",
                      "stream.spacing=0.03")
    assert probe.code == 2
    assert "stream.spacing = 0.03 is less than cylinder.diameter = 0.04" in probe.stderr


def test_a_long_stream_is_seen_whole(sim_probe: Path, tmp_path: Path) -> None:
    """1,000 cylinders 45 mm apart: every one that reaches G1 blocks it, in order."""
    periods = 20000  # 2 m of belt: 45 cylinders reach G1
    probe = run_probe(sim_probe, tmp_path, f"{periods} {STEP} {FAR_POSE}\n", *FAR, "sim.max_time=100",
                      "cylinder.x0=0.17", "stream.count=1000", "stream.spacing=0.045")
    rises = g1_rises(probe.readings)
    expected = [k for k in range(1000) if 0.17 - 0.045 * k + 0.02 + (periods - 1) * STEP > 0.2]
    assert len(rises) == len(expected) == 45
    assert [b - a for a, b in zip(rises, rises[1:])] == pytest.approx([0.045 / STEP] * 44, abs=1.5)


# --- the place -------------------------------------------------------------------

CYL = ("cylinder.x0=0.4", "cylinder.y=0.06")  # static belt: center (0.4, 0.06), r = 0.02
AT = ("robot.init.x=0.4", "robot.init.y=0.07", "robot.init.z=0.03", "gripper.init=0.05")


def pick_script(tip_x: float, tip_y: float, tip_z: float, c: float = 0.0) -> str:
    """Close on the cylinder (tips 10 mm past its center, 30 mm up), lift, carry, put the
    tips at (tip_x, tip_y, tip_z) turned by c about X (a tilt), open, retreat."""
    at = f"{tip_x!r} {tip_y!r}"
    return ("1 0 0.4 0.07 0.03 0 0 0 0.05\n"
            "1 0 0.4 0.07 0.03 0 0 0 0.0399\n"
            "1 0 0.4 0.07 0.08 0 0 0 0.0399\n"
            f"1 0 {at} 0.08 0 0 {c!r} 0.0399\n"
            f"1 0 {at} {tip_z!r} 0 0 {c!r} 0.0399\n"
            f"1 0 {at} {tip_z!r} 0 0 {c!r} 0.05\n"
            f"1 0 {at} 0.1 0 0 {c!r} 0.05\n")


PLACE = ("place.x=0.5", "place.y=-0.15", "place.z=0.02", "place.tolerance=0.005")


def test_a_release_at_the_place_is_a_pick(sim_probe: Path, tmp_path: Path) -> None:
    # the base is 10 mm behind the tips and 30 mm below them
    probe = run_probe(sim_probe, tmp_path, pick_script(0.5, -0.14, 0.05), *CYL, *AT, *FAST, *PLACE)
    rep = probe.report
    assert probe.code == 0, probe.stderr
    assert (rep["picks"], rep["drops"], rep["impacts"], rep["cylinders"]) == (1, 0, 0, 1)
    assert rep["outcome"] == "all_picked"
    assert rep["pick_times"] == [pytest.approx(5 * DT)]
    assert rep["picks_per_minute"] == pytest.approx(1 / (7 * DT / 60))
    assert rep["final"]["held"] is False
    assert rep["scenario"]["place.z"] == 0.02


@pytest.mark.parametrize("tip", [
    (0.5, -0.14 + 0.006, 0.05),   # 6 mm off in y
    (0.5, -0.14, 0.05 + 0.006),   # released 6 mm above the place
    (0.8, 0.2, 0.05),             # somewhere else altogether
])
def test_a_release_elsewhere_is_a_drop(sim_probe: Path, tmp_path: Path, tip: tuple) -> None:
    rep = run_probe(sim_probe, tmp_path, pick_script(*tip), *CYL, *AT, *FAST, *PLACE).report
    assert (rep["picks"], rep["drops"]) == (0, 1)
    assert rep["outcome"] == "missed" and rep["pick_times"] == []
    assert rep["final"]["cylinder"][2] == 0  # back on the belt


def test_a_tilted_release_is_a_drop(sim_probe: Path, tmp_path: Path) -> None:
    # turned 0.2 rad about X, the cylinder's axis is 0.2 rad off vertical (the base moves
    # too, so the place's tolerance is wide here)
    script = pick_script(0.5, -0.14, 0.05, 0.2)
    sets = (*CYL, *AT, *FAST, "place.x=0.5", "place.y=-0.15", "place.z=0.02", "place.tolerance=0.05")
    rep = run_probe(sim_probe, tmp_path, script, *sets).report
    assert (rep["picks"], rep["drops"]) == (0, 1)
    rep = run_probe(sim_probe, tmp_path, script, *sets, "place.tilt=0.3").report
    assert (rep["picks"], rep["drops"]) == (1, 0)


def test_without_the_line_keys_the_report_is_as_before(sim_probe: Path, tmp_path: Path) -> None:
    rep = run_probe(sim_probe, tmp_path, pick_script(0.5, -0.14, 0.05), *CYL, *AT, *FAST).report
    assert rep["outcome"] == "missed"  # the single-cylinder judgement: not lifted at the end
    for field in ("cylinders", "picks", "drops", "impacts", "picks_per_minute", "pick_times"):
        assert field not in rep
    assert not [k for k in rep["scenario"] if k.startswith(("stream.", "place."))]


def test_impacts_count_each_cylinder_hit(sim_probe: Path, tmp_path: Path) -> None:
    # two cylinders 60 mm apart; the open jaws sweep across both along Y, low
    script = "40 0 0.4 0.0 0.03 0 0 0 0.02\n40 0 0.4 0.2 0.03 0 0 0 0.02\n"
    rep = run_probe(sim_probe, tmp_path, script, "cylinder.x0=0.41", "cylinder.y=0.06",
                    "stream.count=2", "stream.spacing=0.06", "robot.init.x=0.4",
                    "robot.init.y=0.0", "robot.init.z=0.03", "gripper.init=0.02",
                    "robot.vmax=0.5").report
    # the fingers at 0.39 and 0.41 cut the first (0.41) and not the second (0.35)
    assert rep["impact"] is True and rep["impacts"] == 1
    script = "40 0 0.38 0.0 0.03 0 0 0 0.08\n40 0 0.38 0.2 0.03 0 0 0 0.08\n"
    rep = run_probe(sim_probe, tmp_path, script, "cylinder.x0=0.41", "cylinder.y=0.06",
                    "stream.count=2", "stream.spacing=0.06", "robot.init.x=0.38",
                    "robot.init.y=0.0", "robot.init.z=0.03", "gripper.init=0.08",
                    "robot.vmax=0.5").report
    # the fingers at 0.34 and 0.42 cut both
    assert rep["impacts"] == 2
