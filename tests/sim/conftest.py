"""Fixtures of the sim tests: the probe program, the handwritten controller, run helpers."""

from __future__ import annotations

import csv
import json
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

from reactc.facts import strict_cflags
from reactc.resources import eigen_include

ROOT = Path(__file__).resolve().parents[2]
CONVEYOR = ROOT / "examples" / "conveyor"
SCENARIOS = CONVEYOR / "scenarios"
DT = 0.002


def _make(*args: str) -> None:
    eigen = eigen_include()
    done = subprocess.run(["make", "-s", *args, f"EIGEN_INC={eigen or ''}"],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.fail(f"make {' '.join(args)} failed:\n{done.stdout}{done.stderr}")


@pytest.fixture(scope="session")
def sim_probe(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """tests/sim/c/sim_probe.c linked with the sim backend (and the runtime's JSON helpers)."""
    exe = tmp_path_factory.mktemp("probe") / "sim_probe"
    cmd = ["cc", *strict_cflags(), "-O2",
           f"-I{ROOT / 'runtime' / 'include'}", str(Path(__file__).parent / "c" / "sim_probe.c"),
           "-o", str(exe), f"-L{runtime_build}", "-lreactc_sim", "-lreactc_rt", "-lstdc++",
           "-lm"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        pytest.fail("building sim_probe failed:\n" + done.stderr)
    return exe


@pytest.fixture(scope="session")
def handwritten(runtime_build: Path, build_lock) -> Path:
    """examples/conveyor/build/handwritten, built by its Makefile."""
    with build_lock(runtime_build, CONVEYOR / "build"):
        _make("-C", str(CONVEYOR), "handwritten")
    return CONVEYOR / "build" / "handwritten"


@dataclass
class Run:
    code: int
    stderr: str
    report: dict | None
    rows: list[dict[str, str]]
    trace_bytes: bytes


def run_controller(exe: Path, tmp: Path, *args: str, scenario: str | None = None,
                   tag: str = "run") -> Run:
    """Run a controller binary on the sim backend with a trace and a report."""
    trace, report = tmp / f"{tag}.csv", tmp / f"{tag}.json"
    cmd = [str(exe), "--backend", "sim", "--trace", str(trace), "--report", str(report)]
    if scenario is not None:
        cmd += ["--scenario", str(SCENARIOS / f"{scenario}.toml")]
    cmd += list(args)
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    rows: list[dict[str, str]] = []
    data = b""
    if trace.exists():
        data = trace.read_bytes()
        with trace.open(newline="") as f:
            rows = list(csv.DictReader(f))
    rep = json.loads(report.read_text()) if report.exists() else None
    return Run(done.returncode, done.stderr, rep, rows, data)


@dataclass
class Probe:
    code: int
    stderr: str
    readings: list[list[float]]  # per period: cycle, t, receptors...
    report: dict | None


def run_probe(exe: Path, tmp: Path, script: str, *sets: str,
              extra: tuple[str, ...] = ()) -> Probe:
    """Drive the sim backend with a script of `N dconveyor x y z a b c gripper` lines."""
    report = tmp / "probe.json"
    if report.exists():
        report.unlink()
    cmd = [str(exe), "--report", str(report), *extra, *sets]
    done = subprocess.run(cmd, input=script, capture_output=True, text=True, timeout=60)
    readings = [[float(x) for x in line.split()] for line in done.stdout.splitlines()]
    rep = json.loads(report.read_text()) if report.exists() else None
    return Probe(done.returncode, done.stderr, readings, rep)
