"""`reactc falsify` end to end on the conveyor: the known counterexample (calib.dx = +-20 mm
with calib.dy = +10 mm, each alone harmless) found by every method, the worst world replayed
by `reactc run --scenario DIR/falsified.toml` bit for bit, the same history whatever --jobs
(and on a Dask LocalCluster, marked `cluster`), a search interrupted at random points and
resumed ending where an uninterrupted one does, the closest counterexample, noisy worlds,
and clear errors for bad input. A few dozen episodes each; bench/falsify.py does the big runs."""

from __future__ import annotations

import csv
import json
import os
import random
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("cma", reason="the falsify extra (cma, optuna) is not installed: pip install 'reactc[falsify]'")
pytest.importorskip("optuna", reason="the falsify extra (cma, optuna) is not installed: pip install 'reactc[falsify]'")

ROOT = Path(__file__).resolve().parent.parent.parent
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
SCENARIOS = ROOT / "examples" / "conveyor" / "scenarios"
NOMINAL = SCENARIOS / "nominal.toml"
# dx within +-20 mm and dy up to 12.5 mm: the controller grasps everywhere but near the two
# corners dx = +-20 mm, dy >= 10 mm (bench/falsify.py maps it), a few per cent of the box.
BOX = ["--vary", "calib.dx=-0.02:0.02", "--vary", "calib.dy=0:0.0125"]
BASE = [str(SPEC), "--scenario", str(NOMINAL), *BOX, "--require", "no_impact", "--seed", "3"]
LINE = re.compile(r"falsified no_impact: robustness -1 at calib\.dx=(\S+), calib\.dy=(\S+) after (\d+) episodes "
                  r"\((\w+)\)")


@pytest.fixture
def falsify(reactc, runtime_build):
    return lambda *args: reactc("falsify", *args, cwd=ROOT)


def rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def outcome(*sets: str, scenario: Path = NOMINAL) -> dict:
    """The report of one `reactc run` of the conveyor with these --set values."""
    from reactc.cli import main

    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "r.json"
        args = ["run", str(SPEC), "--scenario", str(scenario), "--report", str(report)]
        for s in sets:
            args += ["--set", s]
        main(args)
        return json.loads(report.read_text())


@pytest.mark.parametrize("method", ["cmaes", "tpe", "random"])
def test_finds_the_known_counterexample(falsify, tmp_path: Path, method: str) -> None:
    out = tmp_path / method
    done = falsify(*BASE, "--method", method, "--budget", "120", "--jobs", "2", "-o", out)
    assert done.returncode == 0, done.stderr
    m = LINE.search(done.stdout)
    assert m, done.stdout
    dx, dy, episodes = float(m.group(1)), float(m.group(2)), int(m.group(3))
    assert m.group(4) == method and 1 <= episodes <= 120
    assert abs(dx) > 0.012 and dy > 0.009  # a corner: both errors at once
    hist = rows(out / "history.csv")
    assert len(hist) == episodes or int(hist[-1]["episodes"]) >= episodes
    assert [int(h["point"]) for h in hist] == list(range(len(hist)))
    assert {h["method"] for h in hist} == {method}
    bad = [h for h in hist if h["verdict"] == "violated"]
    assert bad and int(bad[0]["episodes"]) == episodes and bad[0]["outcomes"] == "impact"
    assert all(h["robustness"] == ("1.0" if h["outcomes"] != "impact" else "-1.0") for h in hist)
    # each error alone is harmless: the counterexample needs both
    w = bad[0]
    assert outcome(f"calib.dx={w['calib.dx']}")["outcome"] == "grasped"
    assert outcome(f"calib.dy={w['calib.dy']}")["outcome"] == "grasped"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["falsified"] is True and summary["boolean"] is True
    assert summary["per_method"][method]["episodes_to_counterexample"] == episodes
    assert (out / "convergence.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "falsified.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / ".falsify").exists()


def test_falsified_toml_replays_bit_for_bit(falsify, reactc, tmp_path: Path) -> None:
    out = tmp_path / "f"
    assert falsify(*BASE, "--method", "random", "--budget", "60", "--jobs", "1", "-o", out).returncode == 0
    summary = json.loads((out / "summary.json").read_text())
    worst = [h for h in rows(out / "history.csv") if int(h["point"]) == summary["point"]][0]
    report = tmp_path / "replay.json"
    trace = tmp_path / "replay.csv"
    done = reactc("run", SPEC, "--scenario", out / "falsified.toml", "--report", report, "--trace", trace, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    data = json.loads(report.read_text())
    assert data["outcome"] == worst["outcomes"] == "impact" and data["impact"] is True
    # the replay's report is the search's own replay, byte for byte, and so is its trace
    assert report.read_bytes() == (out / "falsified.json").read_bytes()
    assert trace.read_bytes() == (out / "falsified.csv").read_bytes()
    toml = (out / "falsified.toml").read_text()
    assert f"calib.dx = {float(worst['calib.dx'])!r}" in toml and f"sim.seed = {worst['worst_seed']}" in toml
    assert summary["replay"]["replayed"] == {"outcome": "impact", "robustness": "-1.0"}
    assert (out / "replay.sh").read_text().splitlines()[-1] == summary["replay"]["command"]


def test_the_same_history_whatever_jobs_and_batches(falsify, tmp_path: Path) -> None:
    args = [*BASE, "--method", "cmaes,tpe,random", "--budget", "30", "--runs-per-point", "2", "--no-plot"]
    a = falsify(*args, "--jobs", "1", "-o", tmp_path / "a")
    b = falsify(*args, "--jobs", "2", "--batch-size", "3", "-o", tmp_path / "b")
    assert a.returncode == b.returncode == 0, a.stderr + b.stderr
    assert (tmp_path / "a" / "history.csv").read_bytes() == (tmp_path / "b" / "history.csv").read_bytes()
    assert a.stdout.replace(str(tmp_path / "a"), "") == b.stdout.replace(str(tmp_path / "b"), "")
    hist = rows(tmp_path / "a" / "history.csv")
    assert [h["method"] for h in hist][:1] == ["cmaes"] and {h["method"] for h in hist} == {"cmaes", "tpe", "random"}
    seeds = [h["worst_seed"] for h in hist]
    assert len(set(seeds)) == len(seeds)  # every point's worlds are its own


@pytest.mark.cluster
def test_dask_local_cluster_gives_the_same_history(falsify, tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    args = [*BASE, "--method", "cmaes,random", "--budget", "24", "--no-plot"]
    assert falsify(*args, "--jobs", "1", "-o", tmp_path / "local").returncode == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                                  dashboard_address=":0") as cluster:
        env = dict(os.environ, REACTC_CACHE=str(tmp_path / "worker-cache"))
        done = subprocess.run([sys.executable, "-m", "reactc", "falsify", *args, "--scheduler",
                               cluster.scheduler_address, "-o", str(tmp_path / "dask")],
                              capture_output=True, text=True, cwd=ROOT, timeout=600, env=env)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "dask" / "history.csv").read_bytes() == (tmp_path / "local" / "history.csv").read_bytes()


def test_interrupted_at_random_points_and_resumed_ends_where_it_would(falsify, tmp_path: Path,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    from reactc.falsify import search

    args = [*BASE, "--method", "cmaes,tpe", "--budget", "24", "--runs-per-point", "2", "--batch-size", "4",
            "--population", "4", "--jobs", "1", "--no-plot"]
    whole = tmp_path / "whole"
    assert falsify(*args, "-o", whole).returncode == 0
    expected = (whole / "history.csv").read_bytes()
    real_run_jobs = search.run_jobs
    for stop_at in random.Random(5).sample(range(1, 10), 3):
        out = tmp_path / f"stop{stop_at}"
        calls = {"n": 0}

        def interrupting(pool, jobs, on_done, max_pending):
            calls["n"] += 1
            if calls["n"] == stop_at:
                raise KeyboardInterrupt
            return real_run_jobs(pool, jobs, on_done, max_pending)

        with monkeypatch.context() as m:
            m.setattr(search, "run_jobs", interrupting)
            done = falsify(*args, "-o", out)
        if done.returncode == 0:  # it ended before the stop came
            assert (out / "history.csv").read_bytes() == expected
            continue
        assert done.returncode == 130, done.stderr
        assert "resume with: reactc falsify" in done.stderr and "--resume" in done.stderr
        kept = rows(out / "history.csv") if (out / "history.csv").exists() else []
        assert (out / ".falsify").is_dir() and len(kept) < len(rows(whole / "history.csv"))
        again = falsify(*args, "-o", out, "--resume")
        assert again.returncode == 0, again.stderr
        assert (out / "history.csv").read_bytes() == expected
        assert again.stdout.replace(str(out), "") == falsify(*args, "-o", tmp_path / "w2").stdout.replace(
            str(tmp_path / "w2"), "")


def test_resume_with_other_options_is_refused(falsify, tmp_path: Path, monkeypatch) -> None:
    from reactc.falsify import search

    def stop(*a):
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(search, "run_jobs", stop)
        assert falsify(*BASE, "--budget", "10", "-o", tmp_path / "o").returncode == 130
    done = falsify(*BASE, "--budget", "12", "-o", tmp_path / "o", "--resume")
    assert done.returncode == 2 and "other budget" in done.stderr
    done = falsify(*BASE, "--budget", "10", "-o", tmp_path / "o")
    assert done.returncode == 2 and "add --resume" in done.stderr


def test_not_falsified_is_a_result(falsify, tmp_path: Path) -> None:
    done = falsify(str(SPEC), "--scenario", str(NOMINAL), "--vary", "calib.dx=-0.01:0.01", "--vary",
                   "calib.dy=0:0.005", "--require", "no_impact", "--budget", "12", "-o", tmp_path / "o")
    assert done.returncode == 0, done.stderr
    assert re.search(r"not falsified in 12 episodes: lowest robustness \+1 at calib\.dx=\S+, calib\.dy=\S+",
                     done.stdout), done.stdout
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["falsified"] is False and summary["episodes"] == 12
    assert len(rows(tmp_path / "o" / "history.csv")) == 12


def test_closest_counterexample(falsify, tmp_path: Path) -> None:
    done = falsify(*BASE, "--method", "random", "--budget", "60", "--minimise-distance", "--no-plot",
                   "-o", tmp_path / "o")
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    c = summary["closest"]
    assert float(c["robustness"]) < 0
    # it is no farther than the first counterexample, and still a corner: dx near 18 mm or more
    first = summary["at"]
    assert c["distance"] <= max(abs(first["calib.dx"]) / 0.04, first["calib.dy"] / 0.0125) + 1e-12
    assert c["error"]["calib.dx"] > 0.012 and c["error"]["calib.dy"] > 0.009
    assert "closest counterexample: calib.dx=" in done.stdout
    hist = rows(tmp_path / "o" / "history.csv")
    assert {h["phase"] for h in hist} == {"search", "distance"}
    # and falsified.toml is that world
    assert f"calib.dy = {c['at']['calib.dy']!r}" in (tmp_path / "o" / "falsified.toml").read_text()


def test_noisy_world_runs_per_point_and_aggregate(falsify, tmp_path: Path) -> None:
    args = [str(SPEC), "--scenario", str(SCENARIOS / "noisy.toml"), *BOX, "--require", "no_impact",
            "--method", "random", "--budget", "12", "--runs-per-point", "3", "--no-plot"]
    done = falsify(*args, "--aggregate", "mean", "-o", tmp_path / "mean")
    assert done.returncode == 0, done.stderr
    for h in rows(tmp_path / "mean" / "history.csv"):
        runs = [float(x) for x in h["run_robustness"].split()]
        assert len(runs) == 3 and int(h["runs"]) == 3
        assert float(h["robustness"]) == sum(runs) / 3
    assert len(rows(tmp_path / "mean" / "history.csv")) == 4  # 12 episodes of 3 runs
    done = falsify(*args, "--aggregate", "quantile:0.5", "-o", tmp_path / "q")
    assert done.returncode == 0
    for h in rows(tmp_path / "q" / "history.csv"):
        assert float(h["robustness"]) == sorted(float(x) for x in h["run_robustness"].split())[1]


def test_an_optimiser_that_raises_names_the_method_and_keeps_the_history(falsify, tmp_path: Path,
                                                                         monkeypatch) -> None:
    from reactc.falsify import methods

    def broken(self, xs, ys):
        raise FloatingPointError("the covariance is not positive definite")

    monkeypatch.setattr(methods.CmaEs, "tell", broken)
    done = falsify(str(SPEC), "--scenario", str(NOMINAL), "--vary", "calib.dx=-0.01:0.01", "--vary",
                   "calib.dy=0:0.005", "--require", "no_impact", "--budget", "30", "-o", tmp_path / "o")
    assert done.returncode == 2
    assert "--method cmaes: the optimiser failed: FloatingPointError: the covariance" in done.stderr
    assert "Traceback" not in done.stderr and "resume with:" in done.stderr
    assert len(rows(tmp_path / "o" / "history.csv")) == 6  # its first population


@pytest.mark.parametrize("args, message", [
    (["--vary", "calib.dq=0:1"], "--vary calib.dq: not a param of the spec nor a setting of the sim (did you mean"),
    (["--vary", "calib.dx=0.02:-0.02"], "LO 0.02 is above HI -0.02"),
    (["--vary", "calib.dx=0.01:0.01"], "an empty box"),
    (["--vary", "calib.dx=-0.02:0.02:5"], "not a grid"),
    (["--vary", "sim.seed=0:10"], "the falsification sets sim.seed"),
])
def test_bad_box_lists_the_keys(falsify, tmp_path: Path, args: list[str], message: str) -> None:
    done = falsify(str(SPEC), "--scenario", str(NOMINAL), *args, "--require", "no_impact", "-o", tmp_path / "o")
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert "the keys there are: " in done.stderr and "calib.dy" in done.stderr and "eps" in done.stderr
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("args, message", [
    (["--require", "no_impactt"], "not a world rule nor a requirement of the spec; the requirements there are: "
                                  "no_impact, success"),
    (["--require", "no_impact", "--method", "annealing"], "--method annealing: not a method; the methods are "
                                                          "cmaes, tpe, random"),
    (["--require", "no_impact", "--budget", "0"], "--budget 0: must be at least 1"),
    (["--require", "no_impact", "--aggregate", "median"], "--aggregate median: expected min, mean or quantile:Q"),
    (["--require", "no_impact", "--runs-per-point", "5", "--budget", "4"], "more than --budget 4"),
    (["--require", "no_impact", "--vary", "eps=0:0.5"], "0.5 is outside eps's range [0, 0.1]"),
])
def test_bad_options(falsify, tmp_path: Path, args: list[str], message: str | None) -> None:
    done = falsify(str(SPEC), "--scenario", str(NOMINAL), "--vary", "calib.dx=-0.02:0.02", *args,
                   "-o", tmp_path / "o")
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    if message is not None:
        assert message in done.stderr, done.stderr
    assert not (tmp_path / "o").exists()


def test_a_world_that_times_out_is_an_episode_with_its_outcome(falsify, tmp_path: Path) -> None:
    """The grasp takes about 5.9 s: a world stopped at 2 s ends every episode unfinished,
    which breaks `success` at the first point and leaves `no_impact` holding."""
    args = [str(SPEC), "--scenario", str(NOMINAL), "--set", "sim.max_time=2", *BOX, "--method", "random",
            "--budget", "6", "--no-plot"]
    done = falsify(*args, "--require", "success", "-o", tmp_path / "s")
    assert done.returncode == 0, done.stderr
    assert "falsified success: robustness -1 at" in done.stdout and "after 1 episodes (random)" in done.stdout
    hist = rows(tmp_path / "s" / "history.csv")
    assert len(hist) == 6 and {h["outcomes"] for h in hist} == {"timeout"}
    done = falsify(*args, "--require", "no_impact", "-o", tmp_path / "n")
    assert done.returncode == 0 and "not falsified in 6 episodes" in done.stdout
