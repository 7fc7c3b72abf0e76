"""`reactc sweep` end to end on the conveyor: its outputs, determinism whatever --jobs (and
a Dask LocalCluster, marked `cluster`), several specs on identical worlds, resume after an
interrupt losing and duplicating nothing, and clear errors for bad options."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from reactc.cli import main
from reactc.sweep.stats import wilson

ROOT = Path(__file__).resolve().parent.parent.parent
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
NOMINAL = ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml"
REACTC = [sys.executable, "-m", "reactc"]
# A world where the outcome depends on the varied key and on the seed: barriers that flicker
# now and then, a calibration error from none to more than the proximity sensors can correct.
BASE = ["--scenario", str(NOMINAL), "--set", "barrier.noise=0.0005", "--vary", "calib.dx=-0.06:0.06:5",
        "--jitter", "cylinder.y=0.003", "--seed", "7"]


@pytest.fixture
def sweep(reactc):
    """`reactc sweep ARGS`, run from the checkout."""
    return lambda *args: reactc("sweep", *args, cwd=ROOT)


def rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def reference(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The sweep run with --jobs 1: every other way of running it must give these bytes."""
    out = tmp_path_factory.mktemp("sweep") / "ref"
    with pytest.MonkeyPatch.context() as m:  # what it prints is the setup's captured output
        m.chdir(ROOT)
        args = ["sweep", str(SPEC), *BASE, "--runs", "40", "--jobs", "1", "--batch-size", "30", "-o", str(out)]
        assert main(args) == 0
    return out


def test_outputs(reference: Path) -> None:
    eps = rows(reference / "episodes.csv")
    assert list(eps[0]) == ["spec", "point", "run", "seed", "calib.dx", "cylinder.y", "exit", "outcome", "halt",
                            "impact", "impact_time", "cycles", "settle_periods", "message"]
    assert len(eps) == 5 * 40
    assert [(int(e["point"]), int(e["run"])) for e in eps] == [(p, r) for p in range(5) for r in range(40)]
    assert {e["calib.dx"] for e in eps} == {"-0.06", "-0.03", "0", "0.03", "0.06"}
    assert len({e["seed"] for e in eps}) == 200 and len({e["cylinder.y"] for e in eps}) == 200
    outcomes = {e["outcome"] for e in eps}
    assert "grasped" in outcomes and outcomes - {"grasped"}  # the key matters
    assert (reference / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (reference / ".sweep").exists()
    assert sorted(p.name for p in reference.iterdir()) == ["episodes.csv", "summary.json", "sweep.png"]


def test_summary_adds_up_the_episodes(reference: Path) -> None:
    eps = rows(reference / "episodes.csv")
    summary = json.loads((reference / "summary.json").read_text())
    assert summary["episodes"] == 200 and summary["runs"] == 40 and summary["seed"] == 7
    assert len(summary["points"]) == 5
    for pt in summary["points"]:
        mine = [e for e in eps if int(e["point"]) == pt["point"]]
        assert pt["values"] == {"calib.dx": float(mine[0]["calib.dx"])}
        grasped = sum(e["outcome"] == "grasped" for e in mine)
        impacts = sum(e["impact"] == "true" for e in mine)
        assert pt["episodes"] == 40 and sum(pt["outcomes"].values()) == 40
        assert pt["success"]["count"] == grasped and pt["success"]["rate"] == grasped / 40
        assert (pt["success"]["low"], pt["success"]["high"]) == pytest.approx(wilson(grasped, 40))
        assert pt["impact"]["count"] == impacts


def test_episode_rows_equal_single_runs(reference: Path, tmp_path: Path, reactc) -> None:
    """An episode of the sweep is the run `reactc run` gives with the row's values."""
    eps = rows(reference / "episodes.csv")
    for e in (eps[0], eps[-1], next(e for e in eps if e["outcome"] != "grasped")):
        report = tmp_path / "r.json"
        done = reactc("run", str(SPEC), "--scenario", str(NOMINAL), "--set", "barrier.noise=0.0005",
                      "--set", f"calib.dx={e['calib.dx']}", "--set", f"cylinder.y={e['cylinder.y']}",
                      "--set", f"sim.seed={e['seed']}", "--report", str(report), cwd=ROOT)
        rep = json.loads(report.read_text())
        assert (rep["outcome"], str(rep["cycles"]), str(done.returncode)) == (e["outcome"], e["cycles"], e["exit"])


def test_jobs_do_not_change_the_results(reference: Path, tmp_path: Path, sweep) -> None:
    done = sweep(str(SPEC), *BASE, "--runs", "40", "--jobs", "2", "--batch-size", "7", "--no-plot",
                 "-o", str(tmp_path / "j2"))
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "j2" / "episodes.csv").read_bytes() == (reference / "episodes.csv").read_bytes()
    a = json.loads((reference / "summary.json").read_text())
    b = json.loads((tmp_path / "j2" / "summary.json").read_text())
    assert {**a, "seconds": 0} == {**b, "seconds": 0}


def test_seed_changes_the_worlds(reference: Path, tmp_path: Path, sweep) -> None:
    args = [a if a != "7" else "8" for a in BASE]
    done = sweep(str(SPEC), *args, "--runs", "40", "--no-plot", "-o", str(tmp_path / "s8"))
    assert done.returncode == 0, done.stderr
    assert [e["seed"] for e in rows(tmp_path / "s8" / "episodes.csv")] != \
        [e["seed"] for e in rows(reference / "episodes.csv")]


def test_several_specs_see_identical_worlds(reference: Path, tmp_path: Path, sweep) -> None:
    """A second spec (the same controller without its B01/B10 corrections' speed-up) runs the
    very same episodes: the same seeds and values row for row, and its own outcomes."""
    slow = tmp_path / "slow.react"
    slow.write_text(SPEC.read_text().replace("= 1.1  ", "= 1.0  ").replace("= 0.9  ", "= 1.0  "))
    assert slow.read_text() != SPEC.read_text()
    done = sweep(str(SPEC), str(slow), *BASE, "--runs", "40", "--no-plot", "-o", str(tmp_path / "two"))
    assert done.returncode == 0, done.stderr
    eps = rows(tmp_path / "two" / "episodes.csv")
    first = [e for e in eps if e["spec"] == "conveyor"]
    second = [e for e in eps if e["spec"] == "slow"]
    assert len(first) == len(second) == 200
    world = ("point", "run", "seed", "calib.dx", "cylinder.y")
    assert [tuple(e[k] for k in world) for e in first] == [tuple(e[k] for k in world) for e in second]
    ref = rows(reference / "episodes.csv")
    assert [e["outcome"] for e in first] == [e["outcome"] for e in ref]
    assert [e["cycles"] for e in first] != [e["cycles"] for e in second]  # another controller
    summary = json.loads((tmp_path / "two" / "summary.json").read_text())
    assert summary["specs"] == ["conveyor", "slow"] and len(summary["points"]) == 10


def test_interrupted_sweep_resumes_losing_and_duplicating_nothing(reference: Path, tmp_path: Path, sweep) -> None:
    out = tmp_path / "int"
    args = [*REACTC, "sweep", str(SPEC), *BASE, "--runs", "40", "--jobs", "1", "--batch-size", "4", "-o", str(out)]
    # SIGINT as a terminal delivers it, even when this suite runs with it ignored (nohup, a
    # background job): Python keeps an ignored SIGINT ignored, and the sweep would run on.
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    done_dir = out / ".sweep" / "done"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (done_dir.is_dir() and len(list(done_dir.glob("*.csv"))) >= 3):
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    kept = sorted(done_dir.glob("*.csv"))
    assert 3 <= len(kept) < 50, err  # 200 episodes in batches of 4
    assert "sweep interrupted:" in err and "resume with: reactc sweep" in err and "--resume" in err
    assert not (out / "episodes.csv").exists()
    assert not [p for p in out.rglob("*.tmp")]
    # the options must be the same ones
    other = sweep(str(SPEC), *BASE, "--runs", "41", "--resume", "-o", str(out))
    assert other.returncode == 2 and "was started with other runs" in other.stderr
    again = sweep(str(SPEC), *BASE, "--runs", "40", "-o", str(out))
    assert again.returncode == 2 and "holds an unfinished sweep" in again.stderr and "--resume" in again.stderr
    # finished batches are renamed into place unsynced: one a system crash left short (cut
    # mid-row, or empty) is run again, not read as done
    text = kept[0].read_text()
    kept[0].write_text(text[: len(text) - 5])
    kept[1].write_text("")
    resumed = sweep(str(SPEC), *BASE, "--runs", "40", "--jobs", "2", "--resume", "-o", str(out))
    assert resumed.returncode == 0, resumed.stderr
    assert f"({200 - 4 * (len(kept) - 2)} run now" in resumed.stdout
    assert (out / "episodes.csv").read_bytes() == (reference / "episodes.csv").read_bytes()
    assert not (out / ".sweep").exists()
    nothing = sweep(str(SPEC), *BASE, "--runs", "40", "--resume", "-o", str(out))
    assert nothing.returncode == 2 and "holds no unfinished sweep" in nothing.stderr


def test_json_and_quiet_progress(reference: Path, tmp_path: Path, sweep) -> None:
    done = sweep(str(SPEC), *BASE, "--runs", "40", "--json", "--no-plot", "-o", str(tmp_path / "j"))
    assert done.returncode == 0, done.stderr
    printed = json.loads(done.stdout)
    assert printed == json.loads((tmp_path / "j" / "summary.json").read_text())
    assert done.stderr == ""  # no progress bar when stderr is not a terminal
    assert not (tmp_path / "j" / "sweep.png").exists()


def test_param_and_sampled_sweep(runtime_build: Path, tmp_path: Path, sweep) -> None:
    done = sweep(str(SPEC), "--scenario", str(NOMINAL), "--set", "calib.dx=0.02", "--vary", "delta_fast=1:2",
                 "--sample", "6", "--runs", "3", "--no-plot", "-o", str(tmp_path / "p"))
    assert done.returncode == 0, done.stderr
    eps = rows(tmp_path / "p" / "episodes.csv")
    assert len(eps) == 18 and len({e["delta_fast"] for e in eps}) == 6
    assert all(1 <= float(e["delta_fast"]) <= 2 for e in eps)


@pytest.mark.parametrize("args,message", [
    (["--vary", "calib.dxx=0:1:3"], "--vary calib.dxx: not a param of the spec nor a setting of the sim "
                                    "(did you mean calib.dx"),
    (["--vary", "calib.dx=0.02:-0.02:21"], "LO 0.02 is above HI -0.02"),
    (["--vary", "calib.dx=0:1:0"], "N must be at least 1"),
    (["--vary", "calib.dx=0:1"], "give --sample N"),
    (["--jitter", "barrier.noise=-1"], "SIGMA must be a positive number"),
    (["--runs", "0"], "--runs 0: must be at least 1"),
    (["--jobs", "0"], "--jobs 0: must be at least 1"),
    (["--set", "calib.dx=x"], "the scenario or a --set value is refused"),
    (["--scenario", "/nonexistent.toml"], "cannot read /nonexistent.toml"),
])
def test_bad_options_exit_2(runtime_build: Path, tmp_path: Path, args: list[str], message: str, sweep) -> None:
    done = sweep(str(SPEC), *args, "-o", str(tmp_path / "o"))
    assert done.returncode == 2, done.stderr
    assert message in done.stderr, done.stderr
    assert "Traceback" not in done.stderr and not (tmp_path / "o").exists()


def test_a_param_missing_from_one_spec(runtime_build: Path, tmp_path: Path, sweep) -> None:
    other = ROOT / "examples" / "distance" / "distance.react"
    done = sweep(str(SPEC), str(other), "--vary", "delta_fast=1:2:2", "-o", str(tmp_path / "o"))
    assert done.returncode == 2
    assert "delta_fast is a param of" in done.stderr and "but not of" in done.stderr


def test_list_keys(runtime_build: Path, sweep) -> None:
    done = sweep(str(SPEC), "--scenario", str(ROOT / "examples" / "conveyor" / "scenarios" / "offset.toml"),
                 "--list-keys")
    assert done.returncode == 0, done.stderr
    lines = {line.split()[0]: line.split() for line in done.stdout.splitlines()}
    assert lines["calib.dx"][1:4] == ["sim", "real", "-0.007"]
    assert lines["delta_fast"][1:4] == ["param", "real", "1.1"] and lines["delta_fast"][4:] == ["[1,", "2]"]


def test_base_values_come_from_the_scenario_and_set(runtime_build: Path, tmp_path: Path, sweep) -> None:
    """The binary's --settings lists only defaults: a key's base value (what --list-keys shows
    and what --jitter draws about) must still be the scenario's or the last --set's."""
    offset = str(ROOT / "examples" / "conveyor" / "scenarios" / "offset.toml")
    done = sweep(str(SPEC), "--scenario", offset, "--set", "delta_fast=1.3", "--set", "sim.max_time=12",
                 "--set", "cylinder.y=0.05", "--set", "cylinder.y=0.07", "--list-keys")
    assert done.returncode == 0, done.stderr
    lines = {line.split()[0]: line.split()[3] for line in done.stdout.splitlines()}
    assert (lines["calib.yaw"], lines["delta_fast"], lines["sim.max_time"], lines["cylinder.y"]) == \
        ("0.02", "1.3", "12", "0.07")
    assert lines["calib.dz"] == "0" and lines["delta_slow"] == "0.9"  # defaults where nothing is given
    done = sweep(str(SPEC), "--scenario", offset, "--jitter", "calib.dx=1e-6", "--runs", "4", "--no-plot",
                 "-o", str(tmp_path / "j"))
    assert done.returncode == 0, done.stderr
    assert all(abs(float(e["calib.dx"]) + 0.007) < 1e-5 for e in rows(tmp_path / "j" / "episodes.csv"))


@pytest.mark.cluster
def test_dask_local_cluster_gives_the_same_bytes(reference: Path, tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                                  dashboard_address=":0") as cluster:  # any free port: two run at once
        env = dict(os.environ, REACTC_CACHE=str(tmp_path / "worker-cache"))
        # the workers build the spec from its text into their own cache (not this one's)
        done = subprocess.run([*REACTC, "sweep", str(SPEC), *BASE, "--runs", "40", "--batch-size", "30",
                               "--scheduler", cluster.scheduler_address, "-o", str(tmp_path / "dask")],
                              capture_output=True, text=True, cwd=ROOT, timeout=600, env=env)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "dask" / "episodes.csv").read_bytes() == (reference / "episodes.csv").read_bytes()


def test_the_readme_sweep_command(runtime_build: Path, tmp_path: Path, sweep) -> None:
    """README.md's sweep command, as written there, with fewer runs and another output."""
    import re
    import shlex

    text = (ROOT / "README.md").read_text()
    m = re.search(r"^ {4}\.venv/bin/reactc sweep (.*?)(?:\n\n)", text, re.S | re.M)
    assert m, "README.md has no sweep command"
    argv = shlex.split(m.group(1).replace("\\\n", " "))
    assert argv[argv.index("--runs") + 1] == "500" and argv[argv.index("-o") + 1] == "out/sweep-dx"
    argv[argv.index("--runs") + 1] = "5"
    argv[argv.index("-o") + 1] = str(tmp_path / "dx")
    done = sweep(*argv)
    assert done.returncode == 0, done.stderr
    assert len(rows(tmp_path / "dx" / "episodes.csv")) == 21 * 5
    assert done.stdout.startswith("sweep: 21 points x 5 runs x 1 spec = 105 episodes")
    assert "calib.dx=0.002 " in done.stdout and (tmp_path / "dx" / "sweep.png").is_file()
