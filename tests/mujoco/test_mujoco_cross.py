"""The two conveyor worlds side by side (docs/mujoco.md, "Cross-check"): the sim and MuJoCo's
examples/conveyor/cell.xml, the same controller binary. Barrier instants within a period,
the same outcome for calibration offsets the reactive controller corrects, and success rates
under noisy.toml whose 95 % Wilson intervals overlap (noise is drawn differently in the two
worlds, so a seed need not agree; bench/mujoco_cross.py runs more episodes). Skipped, with the
reason, where the reactc[mujoco] extra is not installed."""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

import pytest

from reactc.resources import mujoco_paths

ROOT = Path(__file__).resolve().parents[2]
CONVEYOR = ROOT / "examples" / "conveyor"
SPEC = CONVEYOR / "conveyor.react"
CELL = CONVEYOR / "cell.xml"
SCENARIOS = CONVEYOR / "scenarios"
WORLDS = {"sim": ["--backend", "sim"], "mujoco": ["--backend", "mujoco", "--model", str(CELL)]}
PERIOD = 0.002
LAG = 0.002  # s: the cylinder's 0.1 mm start-up slip in MuJoCo, at the belt's 50 mm/s

pytestmark = [pytest.mark.mujoco, pytest.mark.skipif(
    mujoco_paths() is None, reason="the reactc[mujoco] extra is not installed "
    "(pip install 'reactc[mujoco]'; make test installs it where it can)")]


@pytest.fixture(scope="module")
def binary(runtime_build: Path) -> Path:
    from reactc.compilation import Compilation
    from reactc.driver import front_end

    fe = front_end(str(SPEC))
    return Compilation(fe).binary[0]


def edges(trace: Path, column: str) -> list[tuple[float, str]]:
    """(t, new value) at every change of a bool column, the first row's value included."""
    with open(trace, newline="") as f:
        out, before = [], None
        for row in csv.DictReader(f):
            if row[column] != before:
                out.append((float(row["t"]), row[column]))
                before = row[column]
    return out


@pytest.mark.parametrize("scenario", ["nominal", "offset"])
def test_barrier_instants_agree_within_a_period(binary: Path, tmp_path: Path, scenario: str) -> None:
    """In MuJoCo the cylinder starts at rest on a belt that jumps to 50 mm/s: it slips about
    0.1 mm behind the belt in the first periods, one period of belt travel (LAG), and rides
    with it from then on. So each MuJoCo instant is the sim's one period later, give or take
    one: a period more where the sim's edge falls exactly on a period's end (G1's fall at
    1.4 s, when the sim counts the tangent beam as clear)."""
    got = {}
    for world, args in WORLDS.items():
        trace = tmp_path / f"{world}.csv"
        done = subprocess.run([str(binary), *args, "--scenario", str(SCENARIOS / f"{scenario}.toml"),
                               "--trace", str(trace)], capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
        got[world] = {g: edges(trace, g) for g in ("G1", "G2")}
    for g in ("G1", "G2"):
        sim, mj = got["sim"][g], got["mujoco"][g]
        # G1 and G2 each rise and fall once as the cylinder rides through (then it is lifted
        # above the beams), at the same instants to within one period
        assert [v for _, v in sim] == [v for _, v in mj] == ["0", "1", "0"], (g, sim, mj)
        for (ts, _), (tm, _) in zip(sim[1:], mj[1:]):
            assert abs(tm - ts - LAG) <= PERIOD + 1e-9, (scenario, g, sim, mj)
            assert 0 <= tm - ts <= 2 * PERIOD + 1e-9, (scenario, g, sim, mj)


def batch_outcomes(binary: Path, tmp_path: Path, world: str, keys: list[str], rows: list[list[str]],
                   *extra: str) -> list[dict[str, str]]:
    batch, results = tmp_path / f"{world}-batch.csv", tmp_path / f"{world}-results.csv"
    batch.write_text("\n".join([",".join(keys), *(",".join(r) for r in rows)]) + "\n")
    done = subprocess.run([str(binary), *WORLDS[world], *extra, "--batch", str(batch), "--results", str(results)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with open(results, newline="") as f:
        return list(csv.DictReader(f))


def test_held_offsets_within_the_envelope_give_the_same_outcome(binary: Path, tmp_path: Path) -> None:
    """The reactive controller corrects X offsets to +-35 mm in the sim (docs/results.md) and Y
    offsets from -10 to +37.5 mm; inside those, both worlds grasp."""
    keys = ["calib.dx", "calib.dy", "sim.seed"]
    rows = [[dx, "0", "1"] for dx in ("-0.03", "-0.02", "-0.01", "0.01", "0.02", "0.03")]
    rows += [["0", dy, "1"] for dy in ("-0.008", "0.03")] + [["0.015", "0.01", "1"]]
    outcomes = {w: [r["outcome"] for r in batch_outcomes(binary, tmp_path, w, keys, rows, "--scenario",
                                                          str(SCENARIOS / "nominal.toml"))] for w in WORLDS}
    assert outcomes["sim"] == outcomes["mujoco"] == ["grasped"] * len(rows)


def test_noisy_success_rates_overlap(runtime_build: Path, tmp_path: Path) -> None:
    from reactc.cli import main

    summaries = {}
    for world, runs in (("sim", "200"), ("mujoco", "40")):
        out = tmp_path / world
        args = ["sweep", str(SPEC), *WORLDS[world], "--scenario", str(SCENARIOS / "noisy.toml"), "--runs", runs,
                "--seed", "1", "--jobs", "2", "--batch-size", "20", "--no-plot", "-o", str(out)]
        assert main(args) == 0
        summaries[world] = json.loads((out / "summary.json").read_text())["points"][0]["success"]
    sim, mj = summaries["sim"], summaries["mujoco"]
    assert sim["low"] <= mj["high"] and mj["low"] <= sim["high"], (sim, mj)
    assert 0.2 < sim["rate"] < 0.95 and 0.2 < mj["rate"] < 0.95   # the noise does matter in both
