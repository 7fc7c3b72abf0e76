"""A controller binary stopped by SIGTERM or SIGINT finishes its period, leaves no temp
file and exits 5; `--trace -` streams to stdout; a symlinked output is written through to
its target, the link kept."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
NOMINAL = ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml"
EXIT_STOPPED = 5


@pytest.fixture(scope="module")
def conveyor(example_binary) -> Path:
    return example_binary(SPEC)


@pytest.mark.parametrize("signo", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_stop_signal_ends_the_run_cleanly(conveyor: Path, tmp_path: Path, signo: int) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.csv").write_text("old trace\n")
    trace, report = out / "old.csv", out / "r.json"
    proc = subprocess.Popen([str(conveyor), "--scenario", str(NOMINAL), "--set", "sim.max_time=1e6",
                             "--set", "cylinder.x0=-1000", "--trace", str(trace),
                             "--report", str(report)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.3)
    assert proc.poll() is None, "the run ended before the signal: " + proc.communicate()[1]
    assert any(p.name.startswith("old.csv.tmp") for p in out.iterdir())  # it was writing
    proc.send_signal(signo)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == EXIT_STOPPED, err
    assert f"stopped by signal {int(signo)} after" in err
    assert sorted(p.name for p in out.iterdir()) == ["old.csv"]  # no *.tmp*, no report
    assert trace.read_text() == "old trace\n"  # a stopped run replaces nothing


def test_help_names_exit_5_and_stdout(conveyor: Path) -> None:
    done = subprocess.run([str(conveyor), "--help"], capture_output=True, text=True)
    assert "5 stopped by SIGTERM or SIGINT" in done.stdout
    assert "(- for stdout)" in done.stdout


def test_trace_dash_streams_to_stdout(conveyor: Path, tmp_path: Path) -> None:
    file_trace = tmp_path / "t.csv"
    subprocess.run([str(conveyor), "--scenario", str(NOMINAL), "--trace", str(file_trace)],
                   capture_output=True, check=True)
    done = subprocess.run([str(conveyor), "--scenario", str(NOMINAL), "--trace", "-"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout == file_trace.read_text()
    assert list(tmp_path.iterdir()) == [file_trace]


def test_report_dash_streams_to_stdout(conveyor: Path) -> None:
    done = subprocess.run([str(conveyor), "--scenario", str(NOMINAL), "--report", "-"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["outcome"] == "grasped"


@pytest.mark.parametrize("flag", ["--trace", "--report"])
def test_a_symlinked_output_is_written_through(conveyor: Path, tmp_path: Path, flag: str) -> None:
    target = tmp_path / "data" / "real.out"
    target.parent.mkdir()
    target.write_text("old\n")
    link = tmp_path / "link.out"
    link.symlink_to(target)
    done = subprocess.run([str(conveyor), "--scenario", str(NOMINAL), flag, str(link)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert link.is_symlink() and link.resolve() == target
    text = target.read_text()
    assert text.startswith("t,task,") if flag == "--trace" else json.loads(text)["outcome"] == "grasped"
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["data", "link.out", "real.out"]


def test_a_dangling_symlink_creates_its_target(conveyor: Path, tmp_path: Path) -> None:
    link = tmp_path / "link.csv"
    link.symlink_to(tmp_path / "new.csv")
    done = subprocess.run([str(conveyor), "--scenario", str(NOMINAL), "--trace", str(link)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert link.is_symlink() and (tmp_path / "new.csv").read_text().startswith("t,task,")


def test_dev_null_is_written_into_not_replaced(conveyor: Path) -> None:
    """As root, renaming a temp file over /dev/null would replace the device."""
    done = subprocess.run([str(conveyor), "--scenario", str(NOMINAL), "--trace", "/dev/null"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert Path("/dev/null").is_char_device()


@pytest.mark.parametrize("signo", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_reactc_run_passes_a_stop_signal_on(runtime_build: Path, tmp_path: Path, signo: int) -> None:
    """A signal to `reactc run` stops the binary cleanly too, rather than killing it. The
    binary is put in reactc's build cache first (the one the command reads), so that the
    signal reaches a run, not a build."""
    from reactc.compilation import Compilation
    from reactc.driver import front_end

    fe = front_end(str(SPEC))
    Compilation(fe).binary
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "reactc", "run", str(SPEC), "--scenario", str(NOMINAL),
                             "--set", "sim.max_time=1e6", "--set", "cylinder.x0=-1000",
                             "--trace", str(out / "t.csv"), "--report", str(out / "r.json")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 30
    while not any(out.iterdir()) and time.time() < deadline:  # the binary has started
        time.sleep(0.05)
    time.sleep(0.2)
    proc.send_signal(signo)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == EXIT_STOPPED, err
    assert "stopped by signal" in err
    assert list(out.iterdir()) == []
