"""End-to-end tests of the C runtime: argv, binding, the period loop, trace, replay, report."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

HEADER = "t,task,subspace,reaction,step,SPD,CMD,fast,count,ratio,belt,arm.x,arm.y,arm.z\n"


def run(binary: Path, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(binary), *args], capture_output=True, text=True, cwd=cwd,
                          timeout=30)


def write_input(tmp_path: Path, rows: list[str], header: str = "t,SPD,CMD",
                name: str = "in.csv", newline: str = "\n") -> Path:
    path = tmp_path / name
    path.write_bytes((newline.join([header, *rows]) + newline).encode())
    return path


def timed(rows: list[str], period: float = 0.25) -> list[str]:
    """rows with a t of "0" given the time of their period (a replay warns when a row's t
    is not its period's): ["0,1,0", "0,2,0"] -> ["0,1,0", "0.25,2,0"]."""
    out, n = [], 0
    for row in rows:
        if row and row.split(",")[0] == "0":
            row = f"{n * period!r}," + row.split(",", 1)[1] if n else row
        if row:
            n += 1
        out.append(row)
    return out


def replay(binary: Path, tmp_path: Path, rows: list[str], *extra: str,
           header: str = "t,SPD,CMD") -> tuple[subprocess.CompletedProcess[str], str]:
    """Run echo on rows via replay with a trace; returns the process and the trace text.
    A row whose t is "0" is given its period's time."""
    src = write_input(tmp_path, timed(rows), header)
    trace = tmp_path / "trace.csv"
    done = run(binary, "--input", str(src), "--trace", str(trace), *extra)
    return done, trace.read_text() if trace.exists() else ""


# --- trace format -----------------------------------------------------------------------

EXPECTED_TRACE = HEADER + (
    "0,run,V0,,0,0.5,0,0,1,0.25,0.5,0.25,0,-0.5\n"
    "0.25,run,V1,B1,2,2,0,1,2,1,2,1.25,0,-2\n"
    "0.5,run,V1,B1,3,inf,0,1,3,inf,inf,inf,0,-inf\n"
    "0.75,run,V0,,0,-inf,0,0,4,-inf,-inf,nan,0,inf\n"
    "1,run,V0,,0,0.10000000000000001,0,0,5,0.050000000000000003,0.10000000000000001,nan,0,"
    "-0.10000000000000001\n"
)


def test_trace_is_byte_exact(echo_bin: Path, tmp_path: Path) -> None:
    done, trace = replay(echo_bin, tmp_path, ["0,0.5,0", "0,2,0", "0,inf,0", "0,-inf,0", "0,0.1,0"])
    assert done.returncode == 0, done.stderr
    assert trace == EXPECTED_TRACE
    assert done.stderr == "echo: halt ok after 5 periods (1.25 s)\n"
    assert done.stdout == ""


def test_trace_prints_negative_nan_as_nan_and_faults(echo_bin: Path, tmp_path: Path) -> None:
    done, trace = replay(echo_bin, tmp_path, ["0,1,0", "0,-nan,0", "0,1,0"])
    assert done.returncode == 3
    assert trace.splitlines()[-1] == "0.25,run,fault,,0,nan,0,0,2,nan,1,0.5,0,-1"
    assert len(trace.splitlines()) == 3  # header + two periods, the faulting one included
    assert "-nan" not in trace
    assert done.stderr == "echo: fault after 2 periods (0.5 s)\n"


def test_int_and_bool_virtuals_and_large_values(echo_bin: Path, tmp_path: Path) -> None:
    done, trace = replay(echo_bin, tmp_path, ["0,1e300,7", "0,-0.0,-3", "0,5e-324,0"])
    assert done.returncode == 4
    rows = [r.split(",") for r in trace.splitlines()[1:]]
    assert [r[5] for r in rows] == ["1.0000000000000001e+300", "-0", "4.9406564584124654e-324"]
    assert [r[6] for r in rows] == ["7", "-3", "0"]   # CMD: int receptor printed as a double
    assert [r[7] for r in rows] == ["1", "0", "0"]    # fast: bool
    assert [r[8] for r in rows] == ["1", "2", "3"]    # count: int
    assert [float(r[5]) for r in rows][0] == 1e300


# --- exit codes and messages ------------------------------------------------------------

def test_halt_error_exit_1_with_message_and_report(echo_bin: Path, tmp_path: Path) -> None:
    report = tmp_path / "report.json"
    done, trace = replay(echo_bin, tmp_path, ["0,0,0", "0,0,1", "0,0,0"], "--report", str(report))
    assert done.returncode == 1
    assert done.stderr == ("echo: halt error: CMD asked to stop in period 2\n"
                           "echo: halt error after 2 periods (0.5 s)\n")
    assert len(trace.splitlines()) == 3
    assert json.loads(report.read_text()) == {
        "outcome": "halted_error", "halt": "error", "cycles": 2,
        "message": "CMD asked to stop in period 2"}


def test_ran_out_of_input_exit_4(echo_bin: Path, tmp_path: Path) -> None:
    report = tmp_path / "report.json"
    done, trace = replay(echo_bin, tmp_path, ["0,0,0"] * 3, "--set", "limit=100",
                         "--report", str(report))
    assert done.returncode == 4
    assert done.stderr == "echo: ran out of input or time after 3 periods (0.75 s)\n"
    assert [r.split(",")[0] for r in trace.splitlines()[1:]] == ["0", "0.25", "0.5"]
    assert json.loads(report.read_text()) == {
        "outcome": "input_end", "halt": "none", "cycles": 3, "message": None}


def test_halt_ok_report(echo_bin: Path, tmp_path: Path) -> None:
    report = tmp_path / "r.json"
    done, _ = replay(echo_bin, tmp_path, ["0,0,0"] * 9, f"--report={report}")
    assert done.returncode == 0
    assert report.read_text() == (
        '{"outcome": "halted_ok", "halt": "ok", "cycles": 5, "message": null}\n')


# --- --set ------------------------------------------------------------------------------

def test_set_params_change_behaviour(echo_bin: Path, tmp_path: Path) -> None:
    rows = ["0,2,0"] * 9
    done, trace = replay(echo_bin, tmp_path, rows, "--set", "limit=2", "--set=gain=2.5",
                         "--set", "invert=true")
    assert done.returncode == 0
    lines = trace.splitlines()
    assert len(lines) == 3
    assert {line.split(",")[10] for line in lines[1:]} == {"-5"}  # belt = -gain * SPD
    assert done.stderr == "echo: halt ok after 2 periods (0.5 s)\n"
    done, trace = replay(echo_bin, tmp_path, rows, "--set", "invert=0", "--set", "limit=07")
    assert len(trace.splitlines()) == 8 and trace.splitlines()[1].split(",")[10] == "2"


@pytest.mark.parametrize("setting, expected", [
    ("limit=abc", "bad --set limit=abc: param 'limit' is int, 'abc' is not an integer"),
    ("limit=2.5", "bad --set limit=2.5: param 'limit' is int, '2.5' is not an integer"),
    ("invert=yes", "bad --set invert=yes: param 'invert' is bool, 'yes' is not true, false, 0 or 1"),
    ("gain=nan", "bad --set gain=nan: param 'gain' is real, 'nan' is not a finite number"),
    ("gain=", "bad --set gain=: param 'gain' is real, '' is not a finite number"),
    ("gain= 1", "bad --set gain= 1: param 'gain' is real, ' 1' is not a finite number"),
    ("limit=0", "bad --set: echo rejects limit=0 (outside the param's declared range?)"),
    ("limit", "bad --set 'limit': expected NAME=VALUE"),
    ("=3", "bad --set '=3': expected NAME=VALUE"),
])
def test_bad_set_value(echo_bin: Path, tmp_path: Path, setting: str, expected: str) -> None:
    done, trace = replay(echo_bin, tmp_path, ["0,0,0"], "--set", setting)
    assert done.returncode == 2
    assert done.stderr == f"echo: error: {expected}\n"
    assert trace == ""


def test_unknown_set_key_goes_to_backend(echo_bin: Path, tmp_path: Path) -> None:
    done, _ = replay(echo_bin, tmp_path, ["0,0,0"], "--set", "speed=3")
    assert done.returncode == 2
    assert done.stderr == ("echo: error: bad --set speed=3: 'speed' is not a param of echo nor a "
                           "setting of backend 'replay': replay has no setting 'speed' "
                           "(it takes init.EFFECTOR=VALUE)\n")
    done = run(echo_bin, "--backend", "clock", "--set", "m=1")
    assert done.returncode == 2
    assert "clock has no setting 'm'" in done.stderr


# --- argv -------------------------------------------------------------------------------

@pytest.mark.parametrize("args, expected", [
    (["--frobnicate"], "unknown option '--frobnicate' (see --help)"),
    (["--frob=1"], "unknown option '--frob' (see --help)"),
    (["stray"], "unexpected argument 'stray' (see --help)"),
    (["--trace"], "missing value for --trace"),
    (["--input="], "missing value for --input"),
    (["--backend", "nope"], "unknown backend 'nope' (available: replay clock)"),
])
def test_usage_errors(echo_bin: Path, args: list[str], expected: str) -> None:
    done = run(echo_bin, *args)
    assert done.returncode == 2
    assert done.stderr == f"echo: error: {expected}\n"


def test_help(echo_bin: Path) -> None:
    done = run(echo_bin, "--input", "x", "--help")
    assert done.returncode == 0
    assert done.stdout.startswith("usage: echo [--backend NAME]")
    assert "backends: replay (default) clock" in done.stdout
    assert "  limit                int  default 5\n" in done.stdout
    assert "  gain                 real default 1\n" in done.stdout
    assert done.stderr == ""


@pytest.mark.parametrize("args, rows, code", [
    (["--help", "--backend", "nosuch"], None, 0),  # --help stops before any stage
    (["--backend", "nosuch"], ["0,1,0"], 2),         # RT_ERR_USAGE from a stage
    ([], ["0,1"], 2),                                 # RT_ERR_INPUT from the loop
    ([], ["0,1,0"] * 5, 0),
    ([], ["0,1,0"], 4),
])
def test_exit_code_is_mapped_in_one_place(echo_bin: Path, tmp_path: Path, args: list[str],
                                          rows: list[str] | None, code: int) -> None:
    extra = ["--input", str(write_input(tmp_path, rows))] if rows is not None else []
    assert run(echo_bin, *extra, *args).returncode == code


def test_missing_input(echo_bin: Path, tmp_path: Path) -> None:
    done = run(echo_bin)
    assert done.returncode == 2
    assert done.stderr == ("echo: error: cannot open backend 'replay': replay needs --input F, "
                           "a trace CSV to read receptors from\n")
    done = run(echo_bin, "--input", str(tmp_path / "absent.csv"))
    assert done.returncode == 2
    assert f"cannot read '{tmp_path / 'absent.csv'}': No such file or directory" in done.stderr


def test_missing_channel_names_it(echo_bin: Path, tmp_path: Path) -> None:
    done, trace = replay(echo_bin, tmp_path, ["0,1"], header="t,SPD")
    assert done.returncode == 2
    assert done.stderr == (
        "echo: error: receptor 'cmd': cannot bind channel 'CMD' on backend 'replay': "
        f"replay input {tmp_path / 'in.csv'} has no column 'CMD'\n")
    assert trace == ""


def test_backend_set_report_and_initial_outputs(echo_bin: Path, tmp_path: Path) -> None:
    report, trace = tmp_path / "r.json", tmp_path / "t.csv"
    done = run(echo_bin, "--backend=clock", "--set", "n=2", "--report", str(report),
               "--trace", str(trace))
    assert done.returncode == 4
    assert json.loads(report.read_text()) == {
        "backend": "clock", "status": 0, "ran_out": 1, "cycles": 2, "written": 2}
    # arm starts from the clock's initial outputs (2, 3, 4), not from zero
    assert trace.read_text().splitlines()[1] == "0,run,V0,,0,0,0,0,1,0,0,2,0,-0"


# --- replay -----------------------------------------------------------------------------

def receptor_columns(trace: str) -> list[tuple[str, ...]]:
    return [tuple(line.split(",")[i] for i in (0, 5, 6)) for line in trace.splitlines()]


def test_replay_round_trip(echo_bin: Path, tmp_path: Path) -> None:
    a, b, c = (tmp_path / f"{x}.csv" for x in "abc")
    done = run(echo_bin, "--backend", "clock", "--set", "n=6", "--set", "limit=9",
               "--trace", str(a))
    assert done.returncode == 4
    assert run(echo_bin, "--input", str(a), "--trace", str(b), "--set", "limit=9").returncode == 4
    assert receptor_columns(a.read_text()) == receptor_columns(b.read_text())
    assert [r[1] for r in receptor_columns(b.read_text())[1:]] == [
        "0", "0.5", "1", "1.5", "2", "2.5"]
    run(echo_bin, "--input", str(b), "--trace", str(c), "--set", "limit=9")
    assert c.read_bytes() == b.read_bytes()


def test_replay_of_exact_trace_is_identical(echo_bin: Path, tmp_path: Path) -> None:
    src = tmp_path / "src.csv"
    src.write_text(EXPECTED_TRACE)
    trace = tmp_path / "again.csv"
    done = run(echo_bin, "--input", str(src), "--trace", str(trace))
    assert done.returncode == 0
    assert trace.read_text() == EXPECTED_TRACE


def test_replay_accepts_crlf_blank_tail_and_ignores_other_columns(echo_bin: Path,
                                                                  tmp_path: Path) -> None:
    src = write_input(tmp_path, ["zz,0.5,junk,0", "?,2,,0", "", ""],
                      header="t,SPD,note,CMD", newline="\r\n")
    trace = tmp_path / "t.csv"
    done = run(echo_bin, "--input", str(src), "--trace", str(trace), "--set", "limit=9")
    assert done.returncode == 4, done.stderr
    assert trace.read_text() == HEADER + EXPECTED_TRACE.splitlines(keepends=True)[1] + \
        EXPECTED_TRACE.splitlines(keepends=True)[2]


@pytest.mark.parametrize("rows, header, expected", [
    (["0,1,0", "0.25,abc,0"], "t,SPD,CMD", ":3: column 'SPD': 'abc' is not a number"),
    (["0,1,0", "0.25,1,"], "t,SPD,CMD", ":3: column 'CMD': '' is not a number"),
    (["0,1,0", "0.25,1"], "t,SPD,CMD", ":3: row has 2 fields, the header has 3"),
    (["0,1,0,9"], "t,SPD,CMD", ":2: row has 4 fields, the header has 3"),
    (["0,1,0", "", "0.25,1,0"], "t,SPD,CMD", ":3: blank line inside the trace"),
    (["0,1,0"], "time,SPD,CMD", ":1: the header has no 't' column; expected a trace CSV"),
])
def test_malformed_replay_input(echo_bin: Path, tmp_path: Path, rows: list[str], header: str,
                                expected: str) -> None:
    done, trace = replay(echo_bin, tmp_path, rows, header=header)
    assert done.returncode == 2
    path = tmp_path / "in.csv"
    assert done.stderr.startswith("echo: error: ")
    assert f"{path}{expected}\n" in done.stderr
    assert trace == ""


def test_replay_warns_once_when_t_is_not_the_period(echo_bin: Path, tmp_path: Path) -> None:
    """A log recorded every 0.1 s, replayed by a controller of period 0.25 s: the first row
    that is off by more than half a period is named, once, and the replay goes on."""
    done, trace = replay(echo_bin, tmp_path, ["0,1,0", "0.1,2,0", "0.2,3,0"])
    path = tmp_path / "in.csv"
    warnings = [line for line in done.stderr.splitlines() if line.startswith("replay: warning:")]
    assert warnings == [f"replay: warning: {path}:3: t = 0.1, but this row is period 1, at t = 0.25 (the "
                        "controller's period is 0.25 s): was the log recorded at another rate, or are rows "
                        "missing? Replaying one row per period."]
    assert len(trace.splitlines()) == 4  # header and three periods, as before
    done, _ = replay(echo_bin, tmp_path, ["0,1,0", "0.25,2,0", "0.5000001,3,0"])
    assert "warning" not in done.stderr


def test_replay_rejects_overlong_line(echo_bin: Path, tmp_path: Path) -> None:
    done, _ = replay(echo_bin, tmp_path, ["0,1," + "0" * 70000])
    assert done.returncode == 2
    assert f"{tmp_path / 'in.csv'}:2: line longer than 65536 bytes" in done.stderr


def test_empty_replay_input(echo_bin: Path, tmp_path: Path) -> None:
    (tmp_path / "e.csv").write_text("")
    done = run(echo_bin, "--input", str(tmp_path / "e.csv"))
    assert done.returncode == 2
    assert f"{tmp_path / 'e.csv'}:1: no header line; expected a trace CSV" in done.stderr


# --- atomic outputs ---------------------------------------------------------------------

def test_trace_and_report_are_written_atomically(echo_bin: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    trace, report = out / "trace.csv", out / "report.json"
    trace.write_text("old trace\n")
    report.write_text("old report\n")
    bad = write_input(tmp_path, ["0,1,0", "0,1,0", "0,x,0"], name="bad.csv")
    done = run(echo_bin, "--input", str(bad), "--trace", str(trace), "--report", str(report))
    assert done.returncode == 2 and f"{bad}:4: column 'SPD'" in done.stderr
    assert trace.read_text() == "old trace\n" and report.read_text() == "old report\n"
    assert sorted(p.name for p in out.iterdir()) == ["report.json", "trace.csv"]
    good = write_input(tmp_path, ["0,1,0"] * 5, name="good.csv")
    done = run(echo_bin, "--input", str(good), "--trace", str(trace), "--report", str(report))
    assert done.returncode == 0
    assert trace.read_text().startswith(HEADER) and len(trace.read_text().splitlines()) == 6
    assert json.loads(report.read_text())["outcome"] == "halted_ok"
    assert sorted(p.name for p in out.iterdir()) == ["report.json", "trace.csv"]


def test_unwritable_trace_is_a_usage_error(echo_bin: Path, tmp_path: Path) -> None:
    good = write_input(tmp_path, ["0,1,0"])
    target = tmp_path / "no" / "such" / "t.csv"
    done = run(echo_bin, "--input", str(good), "--trace", str(target))
    assert done.returncode == 2
    assert done.stderr == f"echo: error: trace: cannot write '{target}': No such file or directory\n"


# --- the Makefile -----------------------------------------------------------------------

def make(runtime: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["make", "-s", "-j2", "-C", str(runtime), *args],
                          capture_output=True, text=True)


def tree(root: Path) -> dict[str, float]:
    return {str(p.relative_to(root)): p.stat().st_mtime for p in root.rglob("*")}


def test_makefile_builds_out_of_tree_and_incrementally(repo_root: Path, tmp_path: Path) -> None:
    copy = tmp_path / "installed" / "runtime"
    shutil.copytree(repo_root / "runtime", copy,
                    ignore=shutil.ignore_patterns("build", "build-san"))
    before = tree(copy)
    out = tmp_path / "out"
    done = make(copy, f"BUILD={out}", "rt")
    assert done.returncode == 0, done.stderr
    assert tree(copy) == before  # nothing written beside the sources
    assert (out / "libreactc_rt.a").is_file()
    members = subprocess.run(["ar", "t", str(out / "libreactc_rt.a")], capture_output=True,
                             text=True).stdout.split()
    assert {"rt_main.o", "rt_trace.o", "replay.o"} <= set(members)
    assert make(copy, f"BUILD={out}", "-q", "rt").returncode == 0  # up to date
    os.utime(copy / "include" / "rt.h")
    assert make(copy, f"BUILD={out}", "-q", "rt").returncode == 1  # header change is seen


@pytest.mark.skipif(shutil.which("clang") is None, reason="clang is not installed")
def test_runtime_is_warning_free_under_clang(repo_root: Path, tmp_path: Path,
                                            echo_builder) -> None:
    done = make(repo_root / "runtime", "CC=clang", f"BUILD={tmp_path / 'b'}", "rt")
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stderr == ""
    binary = echo_builder(repo_root, tmp_path / "b", tmp_path / "echo-clang", compiler="clang")
    trace_done, trace = replay(binary, tmp_path, ["0,0.5,0", "0,2,0", "0,inf,0", "0,-inf,0",
                                                  "0,0.1,0"])
    assert trace_done.returncode == 0
    assert trace == EXPECTED_TRACE


# --- no heap in the period loop --------------------------------------------------------

def test_period_loop_never_allocates(repo_root: Path, runtime_build: Path, tmp_path: Path,
                                     echo_builder) -> None:
    wrap = ["-DECHO_COUNT_HEAP", "-Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc"]
    binary = echo_builder(repo_root, runtime_build, tmp_path / "echo-heap", wrap)
    rows = [f"{i / 4},{i % 3},0" for i in range(2000)]
    done, trace = replay(binary, tmp_path, rows, "--set", "limit=5000",
                         "--report", str(tmp_path / "r.json"))
    assert done.returncode == 4
    assert len(trace.splitlines()) == 2001
    counts = done.stderr.splitlines()[-1]
    before = int(counts.split()[2])
    assert before > 5  # the wrapper does see the runtime's start-up allocations
    assert counts == f"heap calls: {before} before the loop, 0 in it"


def test_every_failed_allocation_says_out_of_memory(repo_root: Path, runtime_build: Path,
                                                    tmp_path: Path, echo_builder) -> None:
    """Fail each start-up heap call of the runtime in turn: each is a clean exit 2 that
    says "out of memory", with no trace or report left behind."""
    wrap = ["-DECHO_COUNT_HEAP", "-Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc"]
    binary = echo_builder(repo_root, runtime_build, tmp_path / "echo-oom", wrap)
    src = write_input(tmp_path, ["0,1,0"] * 3)
    out = tmp_path / "out"
    out.mkdir()
    args = [str(binary), "--input", str(src), "--trace", str(out / "t.csv"),
            "--report", str(out / "r.json"), "--set", "limit=9"]
    done = subprocess.run(args, capture_output=True, text=True, timeout=30)
    assert done.returncode == 4
    calls = int(done.stderr.splitlines()[-1].split()[2])
    assert calls > 5
    for p in out.iterdir():
        p.unlink()
    for n in range(1, calls + 1):
        done = subprocess.run(args, capture_output=True, text=True, timeout=30,
                              env={**os.environ, "ECHO_FAIL_HEAP": str(n)})
        assert done.returncode == 2 and "out of memory" in done.stderr, (n, done.stderr)
        assert list(out.iterdir()) == [], n


# --- sanitizers -------------------------------------------------------------------------

# runtime/build-san, the sanitized runtime of the checkout that the conveyor's sanitizer
# tests link too: built once (make keeps it up to date), by the one worker of their group.
@pytest.mark.xdist_group("build-san")
def test_under_address_and_undefined_sanitizers(repo_root: Path, tmp_path: Path,
                                                echo_builder, build_lock) -> None:
    build = repo_root / "runtime" / "build-san"
    with build_lock(build):
        made = subprocess.run(["make", "-s", "-j2", "-C", str(repo_root / "runtime"), "SAN=1",
                               f"BUILD={build}", "rt"], capture_output=True, text=True)
    assert made.returncode == 0, made.stdout + made.stderr
    san = ["-fsanitize=address,undefined", "-fno-omit-frame-pointer", "-g"]
    binary = echo_builder(repo_root, build, tmp_path / "echo-san", san)
    cases = [
        (["0,0.5,0", "0,2,0", "0,inf,0", "0,-inf,0", "0,0.1,0"], [], 0),
        (["0,0,0", "0,0,1"], [], 1),
        (["0,1,0", "0,nan,0"], [], 3),
        (["0,1,0"], ["--set", "limit=9", "--report", str(tmp_path / "r.json")], 4),
        (["0,1,0", "0,1"], [], 2),
        (["0,1,0"], ["--set", "bogus=1"], 2),
    ]
    for rows, extra, code in cases:
        done, trace = replay(binary, tmp_path, rows, *extra)
        assert done.returncode == code, done.stderr
        assert "Sanitizer" not in done.stderr and "runtime error" not in done.stderr
    done, trace = replay(binary, tmp_path, cases[0][0])
    assert trace == EXPECTED_TRACE


@pytest.mark.parametrize("directory, target", [("runtime", "sim"),
                                               ("examples/conveyor", "handwritten")])
def test_makefiles_find_eigen_through_reactc_resources(repo_root: Path, tmp_path: Path,
                                                       directory: str, target: str) -> None:
    """One Eigen finder: `python -m reactc.resources eigen` prints eigen_include(), and
    both Makefiles compile the sim with it when EIGEN_INC is not given (or given empty)."""
    import sys

    from reactc.resources import eigen_include

    eigen = eigen_include()
    if eigen is None:
        pytest.skip("no Eigen on this machine")
    done = subprocess.run([sys.executable, "-m", "reactc.resources", "eigen"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0 and done.stdout == f"{eigen}\n"
    for given in ([], ["EIGEN_INC="]):
        done = subprocess.run(["make", "-n", "-C", str(repo_root / directory), target,
                               f"BUILD={tmp_path / 'b'}", *given],
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        assert f"-isystem {eigen} " in done.stdout


def test_replay_reads_stdin(echo_bin: Path, tmp_path: Path) -> None:
    src = write_input(tmp_path, timed(["0,1,0", "0,2,0"]), "t,SPD,CMD")
    done = subprocess.run([str(echo_bin), "--input", "-", "--trace", "-", "--set", "limit=9"],
                          input=src.read_text(), capture_output=True, text=True)
    assert done.returncode == 4, done.stderr
    assert done.stdout.splitlines()[0].startswith("t,task,")
    assert len(done.stdout.splitlines()) == 3
