"""The paper's task end to end: the generated conveyor controller against the sim on every
scenario (outcomes, reactions, exit codes, determinism), its trace against the handwritten
controller's, the demo command, and a run under ASan + UBSan."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from reactc.cli import main

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
SCENARIOS = ROOT / "examples" / "conveyor" / "scenarios"
STRING_COLUMNS = ("task", "subspace", "reaction", "step")


@pytest.fixture(scope="session")
def conveyor_bin(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("conveyor") / "build"
    printed = io.StringIO()  # what build prints; its errors go to the setup's captured output
    with contextlib.redirect_stdout(printed):
        assert main(["build", str(SPEC), "-o", str(out)]) == 0
    binary = out / "conveyor_grasp"
    assert printed.getvalue().strip() == f"built {binary}"
    return binary


@pytest.fixture(scope="session")
def handwritten_bin(runtime_build: Path, build_lock) -> Path:
    with build_lock(runtime_build, ROOT / "examples" / "conveyor" / "build"):
        done = subprocess.run(["make", "-s", "-C", str(ROOT / "examples" / "conveyor"), "handwritten",
                               f"PYTHON={sys.executable}"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return ROOT / "examples" / "conveyor" / "build" / "handwritten"


class Run:
    def __init__(self, code: int, trace: Path, report: dict, stderr: str):
        self.code, self.trace, self.report, self.stderr = code, trace, report, stderr

    def rows(self) -> list[dict[str, str]]:
        with open(self.trace, newline="") as f:
            return list(csv.DictReader(f))


def run(binary: Path, scenario: str, where: Path, *extra: str, env: dict | None = None) -> Run:
    where.mkdir(parents=True, exist_ok=True)
    trace, report = where / f"{scenario}.csv", where / f"{scenario}.json"
    done = subprocess.run([str(binary), "--backend", "sim", "--scenario", str(SCENARIOS / f"{scenario}.toml"),
                           "--trace", str(trace), "--report", str(report), *extra],
                          capture_output=True, text=True, timeout=120, env=env)
    data = json.loads(report.read_text()) if report.exists() else {}
    return Run(done.returncode, trace, data, done.stderr)


@pytest.fixture(scope="session")
def runs(conveyor_bin: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Run]:
    where = tmp_path_factory.mktemp("runs")
    return {s: run(conveyor_bin, s, where) for s in ("nominal", "offset", "oversized", "noisy")}


def reactions(r: Run) -> set[str]:
    return {row["reaction"] for row in r.rows()}


def test_nominal_grasps(runs: dict[str, Run]) -> None:
    r = runs["nominal"]
    assert r.code == 0, r.stderr
    assert (r.report["outcome"], r.report["impact"], r.report["grasped"], r.report["halt"]) == \
        ("grasped", False, True, "ok")
    rows = r.rows()
    assert [row["task"] for row in (rows[0], rows[-1])] == ["measure", "grasp"]
    assert rows[-1]["reaction"] == "B00" and rows[-1]["step"] == "60"  # (7) ran to its i_T-th step
    assert r.report["cycles"] == len(rows)


def test_offset_is_corrected(runs: dict[str, Run]) -> None:
    r = runs["offset"]
    assert r.code == 0, r.stderr
    assert (r.report["outcome"], r.report["impact"]) == ("grasped", False)
    assert reactions(r) & {"B01", "B10"}, reactions(r)


def test_oversized_halts_with_error(runs: dict[str, Run]) -> None:
    r = runs["oversized"]
    assert r.code == 1
    assert (r.report["outcome"], r.report["halt"], r.report["impact"]) == ("halted_error", "error", False)
    rows = r.rows()
    assert "B11" in reactions(r)
    assert (rows[-1]["subspace"], rows[-1]["reaction"]) == ("V11", "B11")
    assert "object too large" in r.stderr


def test_noisy_is_defined_and_deterministic(runs: dict[str, Run], conveyor_bin: Path, tmp_path: Path) -> None:
    r = runs["noisy"]
    assert r.report["outcome"] in ("grasped", "missed", "impact", "halted_error")
    assert r.code in (0, 1)
    again = run(conveyor_bin, "noisy", tmp_path)
    assert again.code == r.code
    assert again.trace.read_bytes() == r.trace.read_bytes()
    assert again.report == r.report


@pytest.mark.parametrize("scenario", ["nominal", "offset"])
def test_generated_trace_equals_handwritten(scenario: str, runs: dict[str, Run], handwritten_bin: Path,
                                            tmp_path: Path) -> None:
    gen = runs[scenario]
    hand = run(handwritten_bin, scenario, tmp_path)
    assert hand.code == gen.code
    g_rows, h_rows = gen.rows(), hand.rows()
    with open(gen.trace) as f, open(hand.trace) as g:
        assert f.readline() == g.readline()  # same header: same columns in the same order
    assert len(g_rows) == len(h_rows)
    for n, (a, b) in enumerate(zip(g_rows, h_rows), start=2):
        for col in a:
            if col in STRING_COLUMNS:
                assert a[col] == b[col], f"{scenario} line {n} {col}: {a[col]!r} vs handwritten {b[col]!r}"
            else:
                assert abs(float(a[col]) - float(b[col])) <= 1e-9, \
                    f"{scenario} line {n} {col}: {a[col]} vs handwritten {b[col]}"
    # Today the two controllers agree to the last bit: the traces are byte-identical.
    assert gen.trace.read_bytes() == hand.trace.read_bytes()
    assert hand.report == gen.report


def test_demo_command(runtime_build: Path, tmp_path: Path, reactc) -> None:
    trace, report = tmp_path / "out" / "nominal.csv", tmp_path / "out" / "nominal.json"
    done = reactc("run", str(SPEC), "--scenario", str(SCENARIOS / "nominal.toml"), "--trace", str(trace),
                  "--report", str(report), env={"REACTC_CACHE": str(tmp_path / "cache")})
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.splitlines()[0].startswith("outcome: grasped, no impact, ")
    assert f"trace: {trace}" in done.stdout and f"report: {report}" in done.stdout
    assert json.loads(report.read_text())["outcome"] == "grasped"
    assert trace.read_text().startswith("t,task,subspace,reaction,step,G1,G2,G3,G4,x_t,v,conveyor,robot.x,")


@pytest.fixture(scope="session")
def sanitized_bin(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory, build_lock) -> Path:
    from reactc.resources import eigen_include

    san_build = ROOT / "runtime" / "build-san"
    with build_lock(san_build):
        done = subprocess.run(["make", "-s", "-j2", "-C", str(ROOT / "runtime"), "SAN=1", f"EIGEN_INC={eigen_include() or ''}"],
                              capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    out = tmp_path_factory.mktemp("san") / "build"
    assert main(["compile", str(SPEC), "-o", str(out)]) == 0  # errors: in the setup's captured output
    flags = "-std=c99 -O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -Wall -Wextra -Werror"
    done = subprocess.run(["make", "-s", "-C", str(out), f"RC_BUILD={san_build}", "SAN=1",
                           f"EIGEN_INC={eigen_include() or ''}", f"CFLAGS={flags}"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    symbols = subprocess.run(["nm", str(out / "conveyor_grasp")], capture_output=True, text=True).stdout
    assert "__asan_init" in symbols and "__ubsan_handle" in symbols  # really instrumented
    return out / "conveyor_grasp"


@pytest.mark.xdist_group("build-san")  # see tests/sim/test_sim.py: one worker builds and runs
@pytest.mark.parametrize("scenario,code,outcome", [("nominal", 0, "grasped"), ("oversized", 1, "halted_error")])
def test_under_sanitizers(scenario: str, code: int, outcome: str, sanitized_bin: Path, runs: dict[str, Run],
                          tmp_path: Path) -> None:
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=0", UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1")
    r = run(sanitized_bin, scenario, tmp_path, env=env)
    assert r.code == code, r.stderr
    for marker in ("AddressSanitizer", "UndefinedBehaviorSanitizer", "runtime error:", "SUMMARY:"):
        assert marker not in r.stderr, r.stderr
    assert r.report["outcome"] == outcome
    assert r.trace.read_bytes() == runs[scenario].trace.read_bytes()


@pytest.mark.xdist_group("build-san")
def test_batch_under_sanitizers(sanitized_bin: Path, conveyor_bin: Path, tmp_path: Path) -> None:
    """The batch reader and the per-episode open/close of the sim, under ASan + UBSan: the
    results equal the plain build's."""
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1")
    batch = tmp_path / "b.csv"
    batch.write_text("# offsets\r\ncalib.dx,cylinder.diameter,sim.seed\r\n0,0.04,1\n0.01,0.08,2\n-0.02,0.03,3\n")
    outs = []
    for binary in (sanitized_bin, conveyor_bin):
        results = tmp_path / f"r{len(outs)}.csv"
        done = subprocess.run([str(binary), "--scenario", str(SCENARIOS / "nominal.toml"), "--batch", str(batch),
                               "--results", str(results)], capture_output=True, text=True, env=env, timeout=300)
        assert done.returncode == 0, done.stderr
        for marker in ("AddressSanitizer", "LeakSanitizer", "runtime error:", "SUMMARY:"):
            assert marker not in done.stderr, done.stderr
        outs.append(results.read_bytes())
    assert outs[0] == outs[1]
    bad = tmp_path / "bad.csv"
    bad.write_text("calib.dx,sim.seed\n0,1\n0\n")
    done = subprocess.run([str(sanitized_bin), "--batch", str(bad), "--results", str(tmp_path / "x.csv")],
                          capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 2 and "bad.csv:3: 1 value for 2 columns" in done.stderr
    assert "Sanitizer" not in done.stderr
