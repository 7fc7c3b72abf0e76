"""The specs of docs/refinement.md's ablation (examples/conveyor/ablation/) and docs/results.md's
refusing baseline (examples/conveyor/open_loop_refuse.react): they check clean and formatted,
keep the params of the spec they extend, and do what the docs say in single runs; and
bench/stress.py --quick still runs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples" / "conveyor"
ABL = EX / "ablation"
SCENARIOS = EX / "scenarios"
VARIANTS = ["v2_barrier", "v2_debounce", "v2_ramp"]


def params(path: Path) -> dict[str, str]:
    return {line.split()[1]: line.split("=")[0].split(":", 1)[1].strip()
            for line in path.read_text().splitlines() if line.startswith("param ")}


@pytest.mark.parametrize("name", VARIANTS)
def test_variant_checks_and_keeps_v2s_params(reactc, name: str) -> None:
    spec = ABL / f"{name}.react"
    done = reactc("check", spec)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert reactc("fmt", "--check", spec).returncode == 0
    v2 = params(EX / "refine" / "v2.react")
    assert {k: params(spec).get(k) for k in v2} == v2


def test_each_variant_adds_one_part() -> None:
    """The chain: v2 -> + the barrier filter -> + the bits' filter -> + the growing correction."""
    added = [set(params(ABL / f"{n}.react")) for n in VARIANTS]
    v2 = set(params(EX / "refine" / "v2.react"))
    assert added[0] - v2 == {"k_b"}
    assert added[1] - added[0] == {"k_d"}
    assert added[2] - added[1] == {"a_r", "v_max"}


def run(binary: Path, tmp: Path, scenario: str, *sets: str) -> dict:
    report = tmp / f"{binary.name}-{scenario}.json"
    subprocess.run([str(binary), "--backend", "sim", "--scenario", str(SCENARIOS / f"{scenario}.toml"), *sets,
                    "--report", str(report)], capture_output=True, text=True, timeout=120)
    return json.loads(report.read_text())


@pytest.mark.parametrize("name", VARIANTS)
def test_variant_grasps_nominal_and_corrects(example_binary, tmp_path: Path, name: str) -> None:
    binary = example_binary(ABL / f"{name}.react")
    assert run(binary, tmp_path, "nominal")["outcome"] == "grasped"
    assert run(binary, tmp_path, "nominal", "--set", "calib.dx=0.02")["outcome"] == "grasped"


def test_the_bits_filter_ignores_one_flipped_reading(example_binary, tmp_path: Path) -> None:
    """A G3/G4 flip of 1 % per period triggers v2's B11 (halted_error) in most episodes at
    calib.dx = 20 mm (docs/refinement.md); with the bits debounced over 3 periods the
    flips need 3 in a row, and this world grasps."""
    sets = ("--set", "calib.dx=0.02", "--set", "gripper.sensor_noise=0.01", "--set", "sim.seed=3")
    assert run(example_binary(EX / "refine" / "v2.react"), tmp_path, "nominal", *sets)["outcome"] != "grasped"
    assert run(example_binary(ABL / "v2_debounce.react"), tmp_path, "nominal", *sets)["outcome"] == "grasped"


def test_refusing_baseline(reactc, example_binary, tmp_path: Path) -> None:
    spec = EX / "open_loop_refuse.react"
    assert reactc("check", spec).returncode == 0 and reactc("fmt", "--check", spec).returncode == 0
    base = params(EX / "open_loop.react")
    assert {k: params(spec).get(k) for k in base} == base and set(params(spec)) - set(base) == {"d_max"}
    binary = example_binary(spec)
    assert run(binary, tmp_path, "nominal")["outcome"] == "grasped"
    # oversized.toml: an 80 mm cylinder, 70 mm jaws. Told d_max = 70 mm it refuses before
    # the approach moves the jaws (no impact); open_loop.react reaches for it and is hit.
    report = run(binary, tmp_path, "oversized", "--set", "d_max=0.07")
    assert (report["outcome"], report["impact"]) == ("halted_error", False)
    assert run(example_binary(EX / "open_loop.react"), tmp_path, "oversized")["outcome"] == "impact"


def test_equal_noise_scenario_matches_the_distances_budget() -> None:
    """equal.toml's G3/G4 rates are D3/D4's false and missed sightings: 0.99 Phi(-5) and the
    dropout, from noisy.toml's sigma, range and v3's d_clear."""
    from statistics import NormalDist
    import tomllib

    def flat(table: dict, prefix: str = "") -> dict:
        out = {}
        for k, v in table.items():
            out.update(flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {prefix + k: v})
        return out

    equal = flat(tomllib.loads((SCENARIOS / "equal.toml").read_text()))
    noisy = flat(tomllib.loads((SCENARIOS / "noisy.toml").read_text()))
    d_clear = float((EX / "refine" / "v3.react").read_text().split("param d_clear :")[1].split("=")[1].split()[0])
    sigma, lost, rng = noisy["gripper.distance_noise"], noisy["gripper.distance_dropout"], 0.03
    false_sighting = (1 - lost) * NormalDist().cdf((d_clear - rng) / sigma)
    assert equal["gripper.sensor_noise"] == pytest.approx(false_sighting, rel=1e-3)
    assert equal["gripper.sensor_dropout"] == lost
    rest = {k: v for k, v in equal.items() if not k.startswith(("gripper.sensor_", "sim.name"))}
    assert rest == {k: v for k, v in noisy.items() if k not in ("gripper.sensor_noise", "sim.name")}


def stress(tmp: Path, *studies: str) -> subprocess.CompletedProcess:
    args = [x for s in studies for x in ("--study", s)]
    return subprocess.run([sys.executable, str(ROOT / "bench" / "stress.py"), "--quick", "--jobs", "1",
                           "--out", str(tmp), *args], capture_output=True, text=True, timeout=900)


def test_stress_bench_quick(tmp_path: Path) -> None:
    done = stress(tmp_path, "map_dxdy", "search_box")
    assert done.returncode == 0, done.stderr
    assert "## map_dxdy: 72 episodes" in done.stdout and "## search_box: 160 episodes" in done.stdout
    assert (tmp_path / "map_dxdy" / "map.png").stat().st_size > 0
    assert "| v4 | 40 |" in (tmp_path / "search_box" / "table.md").read_text()


@pytest.mark.slow
def test_stress_bench_quick_every_study(tmp_path: Path) -> None:
    done = stress(tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("\n## ") == 16

