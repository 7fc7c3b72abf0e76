"""The sweep's plan without running anything: --vary/--sample/--jitter parsing and their
errors, the grid, the seeds and draws, and the Wilson interval against hand-computed values."""

from __future__ import annotations

import math

import pytest

from reactc.errors import UsageError
from reactc.sweep.plan import Key, episode_seed, episode_values, make_plan, parse_jitter, parse_vary
from reactc.sweep.stats import summarize_point, wilson

KEYS = {
    "calib.dx": Key("calib.dx", "real", 0.0),
    "calib.dy": Key("calib.dy", "real", 0.0),
    "cylinder.y": Key("cylinder.y", "real", 0.06),
    "barrier.noise": Key("barrier.noise", "real", 0.01, 0.0, 1.0),
    "cylinder.count": Key("cylinder.count", "int", 1, 1, 4),
    "sim.seed": Key("sim.seed", "int", 1, 0, 2 ** 53),
    "sim.name": Key("sim.name", "string", 0.0),
    "delta_fast": Key("delta_fast", "real", 1.1, 1.0, 2.0, is_param=True),
}


def plan(vary=(), jitter=(), sample=None, runs=3, seed=1):
    return make_plan(KEYS, list(vary), list(jitter), sample, runs, seed)


def test_grid_values_are_clean_and_exact_at_the_ends() -> None:
    v = parse_vary("calib.dx=-0.02:0.02:21")
    grid = v.grid()
    assert len(grid) == 21 and grid[0] == -0.02 and grid[-1] == 0.02
    assert grid[11] == 0.002 and grid[10] == 0.0
    assert parse_vary("calib.dx=0.5:0.5:1").grid() == [0.5]
    assert parse_vary("calib.dx=0:1").n is None


@pytest.mark.parametrize("text,message", [
    ("calib.dx", "expected KEY=LO:HI:N"),
    ("calib.dx=1", "expected KEY=LO:HI:N"),
    ("calib.dx=a:b:3", "expected KEY=LO:HI:N"),
    ("calib.dx=0.02:-0.02:21", "LO 0.02 is above HI -0.02"),
    ("calib.dx=0:1:0", "N must be at least 1"),
    ("calib.dx=0:1:1", "a grid of 1 point takes one value"),
    ("calib.dx=0:1:-2", "expected KEY=LO:HI:N"),
])
def test_vary_syntax_errors(text: str, message: str) -> None:
    with pytest.raises(UsageError, match=message):
        parse_vary(text)


@pytest.mark.parametrize("text,message", [
    ("cylinder.y", "expected KEY=SIGMA"),
    ("cylinder.y=0", "SIGMA must be a positive number"),
    ("cylinder.y=-1", "SIGMA must be a positive number"),
])
def test_jitter_syntax_errors(text: str, message: str) -> None:
    with pytest.raises(UsageError, match=message):
        parse_jitter(text)


@pytest.mark.parametrize("kwargs,message", [
    (dict(vary=["calib.dxx=0:1:3"]), r"not a param of the spec nor a setting of the sim \(did you mean calib.dx"),
    (dict(jitter=["cylindr.y=0.1"]), r"--jitter cylindr.y: not a param.*did you mean cylinder.y"),
    (dict(vary=["sim.seed=1:5:5"]), "the sweep sets sim.seed of every episode from --seed"),
    (dict(vary=["sim.name=1:5:5"]), "a string setting cannot be varied"),
    (dict(vary=["barrier.noise=0:2:3"]), r"2 is outside barrier.noise's range \[0, 1\]"),
    (dict(vary=["delta_fast=0.5:1.5:3"]), r"0.5 is outside delta_fast's range \[1, 2\]"),
    (dict(vary=["cylinder.count=1:4:3"]), "cylinder.count is int; 2.5 is not an integer"),
    (dict(vary=["calib.dx=0:1:3", "calib.dx=0:2:3"]), "--vary calib.dx: given twice"),
    (dict(jitter=["cylinder.y=0.1", "cylinder.y=0.2"]), "--jitter cylinder.y: given twice"),
    (dict(vary=["calib.dx=0:1"]), "has no N: give --sample N"),
    (dict(vary=["calib.dx=0:1:3"], sample=5), "--sample N draws the --vary KEY=LO:HI ranges"),
    (dict(vary=["calib.dx=0:1"], sample=0), "--sample 0: must be at least 1"),
    (dict(runs=0), "--runs 0: must be at least 1"),
    (dict(seed=-1), "--seed -1"),
])
def test_plan_errors(kwargs: dict, message: str) -> None:
    with pytest.raises(UsageError, match=message):
        plan(**kwargs)


def test_grids_make_the_product_last_fastest() -> None:
    p = plan(vary=["calib.dx=0:1:2", "calib.dy=0:2:3"])
    assert p.points == [{"calib.dx": dx, "calib.dy": dy} for dx in (0.0, 1.0) for dy in (0.0, 1.0, 2.0)]
    assert p.columns == ["calib.dx", "calib.dy"] and p.episodes == 6 * 3


def test_sample_draws_inside_the_range_and_depends_on_the_seed() -> None:
    a = plan(vary=["calib.dx=-0.01:0.01", "delta_fast=1:2"], sample=200)
    assert len(a.points) == 200
    assert all(-0.01 <= pt["calib.dx"] <= 0.01 and 1 <= pt["delta_fast"] <= 2 for pt in a.points)
    assert a.points == plan(vary=["calib.dx=-0.01:0.01", "delta_fast=1:2"], sample=200).points
    assert a.points != plan(vary=["calib.dx=-0.01:0.01", "delta_fast=1:2"], sample=200, seed=2).points
    mean = sum(pt["calib.dx"] for pt in a.points) / 200
    assert abs(mean) < 0.002  # uniform on [-0.01, 0.01]: sd of the mean 0.0004


def test_sample_times_grid() -> None:
    p = plan(vary=["calib.dy=0:1:2", "calib.dx=0:1"], sample=4)
    assert len(p.points) == 8 and [pt["calib.dy"] for pt in p.points] == [0.0] * 4 + [1.0] * 4


def test_seeds_are_per_point_and_run_and_fixed_by_seed() -> None:
    seeds = {episode_seed(1, p, r) for p in range(30) for r in range(30)}
    assert len(seeds) == 900 and all(0 <= s < 2 ** 53 for s in seeds)
    assert episode_seed(1, 3, 4) == episode_seed(1, 3, 4) != episode_seed(2, 3, 4)


def test_jitter_is_gaussian_about_the_base_and_truncated_to_the_range() -> None:
    p = plan(jitter=["cylinder.y=0.002", "barrier.noise=0.02"], runs=4000)
    ys = [float(episode_values(p, 0, r)["cylinder.y"]) for r in range(4000)]
    mean = sum(ys) / len(ys)
    sd = math.sqrt(sum((y - mean) ** 2 for y in ys) / (len(ys) - 1))
    assert abs(mean - 0.06) < 0.0002 and abs(sd - 0.002) < 0.0002
    noise = [float(episode_values(p, 0, r)["barrier.noise"]) for r in range(4000)]
    assert min(noise) >= 0 and max(noise) <= 1  # base 0.01, sigma 0.02: half the draws would be < 0
    # the same draws whatever else is asked: a draw depends on (seed, point, run, key) only
    q = plan(jitter=["cylinder.y=0.002"], runs=4000)
    assert [episode_values(q, 0, r)["cylinder.y"] for r in range(50)] == \
        [episode_values(p, 0, r)["cylinder.y"] for r in range(50)]


def test_jitter_about_a_varied_value() -> None:
    p = plan(vary=["calib.dx=0.01:0.01:1"], jitter=["calib.dx=0.001"], runs=2000)
    xs = [float(episode_values(p, 0, r)["calib.dx"]) for r in range(2000)]
    assert abs(sum(xs) / len(xs) - 0.01) < 0.0001
    assert p.columns == ["calib.dx"]


def test_values_are_the_texts_the_binary_reads() -> None:
    p = plan(vary=["cylinder.count=1:4:4", "calib.dx=-0.02:0.02:3"], runs=1)
    rows = [episode_values(p, i, 0) for i in range(len(p.points))]
    assert [r["cylinder.count"] for r in rows[:3]] == ["1", "1", "1"]
    assert [r["calib.dx"] for r in rows[:3]] == ["-0.02", "0", "0.02"]
    assert all(r["sim.seed"].isdigit() for r in rows)


# Wilson score intervals at z = 1.96, computed by hand from
#   (p + z^2/2n ± z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)
# e.g. 8 of 10: center (0.8 + 0.19208) / 1.38416 = 0.71674, half 1.41602 * 0.16001 = 0.22658.
@pytest.mark.parametrize("k,n,low,high", [
    (8, 10, 0.4902, 0.9433),
    (0, 10, 0.0, 0.2775),
    (10, 10, 0.7225, 1.0),
    (50, 100, 0.4038, 0.5962),
    (1, 1000, 0.00018, 0.00565),
    (999, 1000, 0.99435, 0.99982),
])
def test_wilson_against_hand_computed_values(k: int, n: int, low: float, high: float) -> None:
    lo, hi = wilson(k, n)
    assert lo == pytest.approx(low, abs=5e-5) and hi == pytest.approx(high, abs=5e-5)


def test_wilson_of_nothing_and_the_summary_counts() -> None:
    assert wilson(0, 0) is None
    rows = [{"outcome": o, "impact": i, "cycles": c} for o, i, c in
            [("grasped", "false", "10"), ("impact", "true", "20"), ("grasped", "false", "30"),
             ("halted_error", "false", "40")]]
    s = summarize_point(rows, frozenset({"grasped"}))
    assert s["episodes"] == 4 and s["outcomes"] == {"grasped": 2, "halted_error": 1, "impact": 1}
    assert s["success"]["count"] == 2 and s["success"]["rate"] == 0.5
    assert (s["success"]["low"], s["success"]["high"]) == wilson(2, 4)
    assert s["impact"]["rate"] == 0.25 and s["mean_cycles"] == 25
    s = summarize_point(rows, frozenset({"grasped", "halted_error"}))
    assert s["success"]["count"] == 3
