"""`reactc sweep --backend mujoco --model F.xml`: the same sweep machinery over MuJoCo
episodes (the batch mode of the mujoco backend, its --settings for the keys a sweep may move).
Skipped, with the reason, where the reactc[mujoco] extra is not installed."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from reactc.resources import mujoco_paths

ROOT = Path(__file__).resolve().parent.parent.parent
CONVEYOR = ROOT / "examples" / "conveyor"
SPEC = CONVEYOR / "conveyor.react"
CELL = CONVEYOR / "cell.xml"
NOMINAL = CONVEYOR / "scenarios" / "nominal.toml"
REACTC = [sys.executable, "-m", "reactc"]
WORLD = ["--backend", "mujoco", "--model", str(CELL), "--scenario", str(NOMINAL)]
BASE = [*WORLD, "--set", "barrier.noise=0.0005", "--vary", "calib.dx=-0.02:0.02:3", "--runs", "3", "--seed", "5"]

pytestmark = [pytest.mark.mujoco, pytest.mark.skipif(
    mujoco_paths() is None, reason="the reactc[mujoco] extra is not installed "
    "(pip install 'reactc[mujoco]'; make test installs it where it can)")]


def sweep(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([*REACTC, "sweep", *args], capture_output=True, text=True, cwd=ROOT, timeout=600,
                          env=env)


def rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def reference(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("mjsweep") / "ref"
    done = sweep(str(SPEC), *BASE, "--jobs", "2", "--batch-size", "4", "--no-plot", "-o", str(out))
    assert done.returncode == 0, done.stderr
    return out


def test_episodes_are_mujoco_runs(reference: Path, tmp_path: Path) -> None:
    summary = json.loads((reference / "summary.json").read_text())
    assert summary["backend"] == "mujoco" and summary["model"] == str(CELL)
    eps = rows(reference / "episodes.csv")
    assert [e["calib.dx"] for e in eps] == ["-0.02"] * 3 + ["0"] * 3 + ["0.02"] * 3
    from reactc.compilation import Compilation
    from reactc.driver import front_end

    fe = front_end(str(SPEC))
    binary, _ = Compilation(fe).binary
    for e in (eps[0], eps[5], eps[7]):  # each row is the report of that run alone, in MuJoCo
        report = tmp_path / "r.json"
        done = subprocess.run([str(binary), *WORLD, "--set", "barrier.noise=0.0005", "--set",
                               f"calib.dx={e['calib.dx']}", "--set", f"sim.seed={e['seed']}", "--report",
                               str(report)], capture_output=True, text=True, timeout=120)
        rep = json.loads(report.read_text())
        assert rep["backend"] == "mujoco"
        assert (e["exit"], e["outcome"], e["cycles"]) == (str(done.returncode), rep["outcome"], str(rep["cycles"]))


def test_jobs_and_batches_do_not_change_the_results(reference: Path, tmp_path: Path) -> None:
    done = sweep(str(SPEC), *BASE, "--jobs", "1", "--batch-size", "9", "--no-plot", "-o", str(tmp_path / "one"))
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "one" / "episodes.csv").read_bytes() == (reference / "episodes.csv").read_bytes()


@pytest.mark.parametrize("args,message", [
    (["--vary", "barrier.x_g1=0.2:0.3:2"], "0.3 is outside barrier.x_g1's range [0.2, 0.2]"),
    (["--vary", "calib.dxx=0:1:3"], f"nor a setting of the mujoco backend with {CELL} (did you mean calib.dx"),
    (["--set", "barrier.noise=2"], "barrier.noise: 2 is out of range: it must be in [0, 1]"),
    (["--set", "noise.G9=0.1", "--vary", "calib.dx=0:0.01:2"], "names channel 'G9', which no receptor binds"),
])
def test_bad_keys_exit_2(runtime_build: Path, tmp_path: Path, args: list[str], message: str) -> None:
    done = sweep(str(SPEC), *WORLD, *args, "--runs", "1", "-o", str(tmp_path / "o"))
    assert done.returncode == 2, done.stderr
    assert message in done.stderr, done.stderr
    assert "Traceback" not in done.stderr and not (tmp_path / "o" / "episodes.csv").exists()


def test_list_keys_of_the_model(runtime_build: Path) -> None:
    done = sweep(str(SPEC), *WORLD, "--set", "calib.dx=0.004", "--list-keys")
    assert done.returncode == 0, done.stderr
    lines = {line.split()[0]: line.split() for line in done.stdout.splitlines()}
    assert lines["calib.dx"][1:4] == ["mujoco", "real", "0.004"]
    assert lines["noise.G1"][1:4] == ["mujoco", "real", "0"] and lines["barrier.l"][4:] == ["[0.1,", "0.1]"]
    assert lines["delta_fast"][1] == "param"


@pytest.mark.cluster
def test_dask_workers_get_the_model(reference: Path, tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                                  dashboard_address=":0") as cluster:  # any free port: two run at once
        env = dict(os.environ, REACTC_CACHE=str(tmp_path / "worker-cache"))
        done = sweep(str(SPEC), *BASE, "--batch-size", "4", "--no-plot", "--scheduler", cluster.scheduler_address,
                     "-o", str(tmp_path / "dask"), env=env)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "dask" / "episodes.csv").read_bytes() == (reference / "episodes.csv").read_bytes()
