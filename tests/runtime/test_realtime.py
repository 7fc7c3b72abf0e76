"""--realtime: the period loop on absolute deadlines, its jitter figures, overruns, and the
flags' errors. Run against an echo controller built with a 2 ms period (Linux only)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="--realtime needs Linux")

PERIOD = 0.002


@pytest.fixture(scope="module")
def echo_fast(echo_builder, repo_root: Path, runtime_build: Path,
              tmp_path_factory: pytest.TempPathFactory) -> Path:
    """echo with a 2 ms period."""
    out = tmp_path_factory.mktemp("echo_fast") / "echo_fast"
    return echo_builder(repo_root, runtime_build, out, extra=[f"-DECHO_PERIOD={PERIOD}"])


def run(binary: Path, *args: str, prefix: tuple[str, ...] = ()) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*prefix, str(binary), *args], capture_output=True, text=True,
                          timeout=30)


@pytest.fixture(scope="module")
def realtime_clock(repo_root: Path, runtime_build: Path, strict_c: list[str],
                   tmp_path_factory: pytest.TempPathFactory) -> Path:
    """tests/runtime/c/realtime_clock.c: the runtime's real-time loop on a simulated clock."""
    out = tmp_path_factory.mktemp("realtime_clock") / "realtime_clock"
    done = subprocess.run(["cc", *strict_c, f"-I{repo_root / 'runtime' / 'include'}",
                           str(Path(__file__).parent / "c" / "realtime_clock.c"), f"-L{runtime_build}",
                           "-lreactc_rt", "-lm",
                           "-o", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out


@pytest.mark.parametrize("script, figures", [
    # periods, period, work, slow work every 10th, lateness 50 us every 4th else 10 us
    ((100, 2000, 300, 5000, 10, 50, 4, 10), (100, 10, 20, 10, 50, 50, 239010)),
    # no slow period: no overrun, every deadline kept, the run ends in the 100th period
    ((100, 2000, 300, 300, 10, 50, 4, 10), (100, 0, 0, 10, 50, 50, 198310)),
    # work that ends exactly on the next deadline is on time; 1 ns more would be late
    ((10, 2000, 1990, 1990, 1, 10, 1, 10), (10, 0, 0, 10, 10, 10, 20000)),
    # every period 2.5 periods long: each one overruns and drops two deadlines
    ((20, 2000, 5000, 5000, 1, 0, 1, 0), (20, 20, 40, 0, 0, 0, 119000)),
    # lateness past the histogram (20 ms) still gives the exact maximum
    ((5, 2000, 0, 0, 1, 30000, 5, 0), (5, 1, 15, 0, 0, 30000, 38000)),
])
def test_overruns_dropped_deadlines_and_lateness_on_a_simulated_clock(realtime_clock: Path, script: tuple,
                                                                      figures: tuple) -> None:
    """The accounting, exactly: what a period's work and a late wake-up do to the overruns,
    the dropped deadlines (no catch-up) and the lateness figures, on a clock the test keeps."""
    done = subprocess.run([str(realtime_clock), *map(str, script)], capture_output=True, text=True, timeout=30)
    assert done.returncode == 0, done.stderr
    periods, overruns, skipped, median, p99, maximum, end = done.stdout.split()
    assert (int(periods), int(overruns), int(skipped), float(median), float(p99), float(maximum), int(end)) == figures


def test_a_replay_reports_its_realtime_figures(echo_fast: Path, tmp_path: Path) -> None:
    """A real run on the machine's clock: the figures are there and consistent. How large
    they are depends on the machine's load; bench/realtime_jitter.py measures them."""
    n = 200
    src = tmp_path / "in.csv"
    src.write_text("t,SPD,CMD\n" + "".join(f"{k * PERIOD!r},0.5,0\n" for k in range(n)))
    report = tmp_path / "report.json"
    done = run(echo_fast, "--input", str(src), "--set", f"limit={n}", "--realtime", "--report", str(report))
    assert done.returncode == 0, done.stderr
    got = json.loads(report.read_text())
    assert got["outcome"] == "halted_ok" and got["cycles"] == n
    rt = got["realtime"]
    assert rt["period_us"] == 2000 and rt["periods"] == n
    jitter = rt["jitter_us"]
    assert 0 <= jitter["median"] <= jitter["p99"] <= jitter["max"]
    assert isinstance(rt["overruns"], int) and 0 <= rt["overruns"] <= n
    assert rt["skipped_deadlines"] >= rt["overruns"]
    assert rt["max_overruns"] is None
    assert "echo: realtime: wake-up lateness median" in done.stderr


def test_without_realtime_the_replay_runs_flat_out(echo_fast: Path, tmp_path: Path) -> None:
    """100,000 periods of 2 ms: paced, they would take 200 s, past the timeout."""
    n = 100_000
    src = tmp_path / "in.csv"
    src.write_text("t,SPD,CMD\n" + "".join(f"{k * PERIOD!r},0.5,0\n" for k in range(n)))
    report = tmp_path / "report.json"
    done = subprocess.run([str(echo_fast), "--input", str(src), "--set", f"limit={n}", "--report", str(report)],
                          capture_output=True, text=True, timeout=100)
    assert done.returncode == 0, done.stderr
    assert json.loads(report.read_text())["cycles"] == n
    assert "realtime" not in json.loads(report.read_text())
    assert "realtime" not in done.stderr


SLOW = ("--backend", "clock", "--set", "n=100", "--set", "limit=1000", "--set", "slow_us=5000",
        "--set", "slow_every=10")


def test_a_slow_read_is_counted_as_an_overrun_and_skips_ahead(echo_fast: Path) -> None:
    """Bounds that hold however loaded the machine is (the exact accounting is the simulated
    clock's test above): every 10th read sleeps 5 ms, 2.5 periods, so at least those 10
    periods overrun, and the deadlines are absolute, so the run cannot end before the 100th."""
    began = time.monotonic()
    done = run(echo_fast, *SLOW, "--realtime")
    wall = time.monotonic() - began
    assert done.returncode == 4, done.stderr  # the clock ran out after n periods
    line = done.stderr.splitlines()[-1]
    assert line.startswith("echo: realtime: wake-up lateness median"), line
    overruns = int(line.split("; ")[1].split(" ")[0])
    assert 10 <= overruns <= 100, line
    assert wall >= 0.198, wall  # deadline 99 is 99 periods after the first


def test_max_overruns_halts_with_exit_6(echo_fast: Path, tmp_path: Path) -> None:
    trace = tmp_path / "trace.csv"
    done = run(echo_fast, *SLOW, "--realtime", "--max-overruns", "3", "--trace", str(trace))
    assert done.returncode == 6, done.stderr
    assert "halted by overruns after" in done.stderr
    cycles = int(done.stderr.split("halted by overruns after ")[1].split(" ")[0])
    assert 3 <= cycles <= 21  # the 3rd slow read, in period 20, at the latest
    assert len(trace.read_text().splitlines()) == cycles + 1  # the trace is written


def test_max_overruns_in_the_generic_report(echo_fast: Path, tmp_path: Path) -> None:
    src = tmp_path / "in.csv"
    src.write_text("t,SPD,CMD\n" + "".join(f"{k * PERIOD!r},0.5,0\n" for k in range(50)))
    report = tmp_path / "report.json"
    done = run(echo_fast, "--input", str(src), "--set", "limit=50", "--realtime",
               "--max-overruns", "5", "--report", str(report))
    assert done.returncode in (0, 6), done.stderr
    rt = json.loads(report.read_text())["realtime"]
    assert rt["max_overruns"] == 5 and rt["periods"] <= 50


@pytest.mark.parametrize("args, message", [
    (("--priority", "10"), "--priority is of a --realtime run"),
    (("--cpu", "0"), "--cpu is of a --realtime run"),
    (("--max-overruns", "2"), "--max-overruns is of a --realtime run"),
    (("--realtime", "--max-overruns", "0"), "bad --max-overruns '0'"),
    (("--realtime", "--cpu", "x"), "bad --cpu 'x'"),
    (("--realtime", "--cpu", "100000"), "--cpu 100000: not a CPU number"),
    (("--realtime", "--priority", "100"), "SCHED_FIFO priorities are 1 to 99"),
])
def test_bad_realtime_flags_are_usage_errors(echo_fast: Path, args: tuple[str, ...],
                                             message: str) -> None:
    done = run(echo_fast, "--backend", "clock", *args)
    assert done.returncode == 2
    assert message in done.stderr, done.stderr


def test_a_cpu_outside_the_allowed_set_is_an_error(echo_fast: Path) -> None:
    allowed = os.sched_getaffinity(0)
    outside = max(allowed) + 1
    if outside >= 1024:
        pytest.skip("every CPU number is allowed")
    done = run(echo_fast, "--backend", "clock", "--realtime", "--cpu", str(outside))
    assert done.returncode == 2
    assert f"--cpu {outside}: cannot run on that CPU" in done.stderr
    done = run(echo_fast, "--backend", "clock", "--realtime", "--cpu", str(min(allowed)))
    assert done.returncode == 4, done.stderr


def test_priority_without_the_privilege_is_a_clear_error(echo_fast: Path) -> None:
    setpriv = shutil.which("setpriv")
    if os.geteuid() == 0:
        if setpriv is None:
            pytest.skip("root, and no setpriv to drop the privilege")
        prefix: tuple[str, ...] = (setpriv, "--reuid=65534", "--regid=65534", "--clear-groups",
                                   "--inh-caps=-all", "--bounding-set=-all")
    else:
        prefix = ()
    done = run(echo_fast, "--backend", "clock", "--realtime", "--priority", "10", prefix=prefix)
    if done.returncode == 4:
        pytest.skip("this user may use SCHED_FIFO (an rtprio limit)")
    assert done.returncode == 2, done.stderr
    assert "cannot switch to SCHED_FIFO: Operation not permitted" in done.stderr


def test_realtime_is_not_for_a_batch(echo_fast: Path, tmp_path: Path) -> None:
    rows = tmp_path / "rows.csv"
    rows.write_text("limit\n3\n")
    done = run(echo_fast, "--backend", "clock", "--batch", str(rows), "--results", "-",
               "--realtime")
    assert done.returncode == 2
    assert "--realtime is of one run" in done.stderr


def test_help_lists_the_flags_and_exit_6(echo_fast: Path) -> None:
    done = run(echo_fast, "--help")
    assert done.returncode == 0
    for flag in ("--realtime", "--priority N", "--cpu K", "--max-overruns N"):
        assert flag in done.stdout
    assert "6 too many" in done.stdout
