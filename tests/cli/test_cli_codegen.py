"""CLI contracts of compile / build / run (README.md): atomic writes, --no-line, the exit
codes 0/1/2 with their messages, `build` naming its binary, and a missing backend channel
failing at start-up with exit 2."""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from reactc.cli import main

ROOT = Path(__file__).resolve().parents[2]
CONVEYOR = ROOT / "examples" / "conveyor" / "conveyor.react"
NOMINAL = ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml"

BROKEN = """controller broken
period 1 ms
effector out
receptor a : bool
task t {
  partition {
    yes: a -> continue
  }
  main reaction r { step { out = undefined_name } }
}
"""

PROBE = """controller probe
period 2 ms
param w = 0.05
effector conveyor
receptor x : real from "nosuch"
task t {
  main reaction r { steps 10 { conveyor += w * dt + x * 0 } }
}
"""


def snapshot(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def test_compile_writes_the_four_files(tmp_path: Path, reactc) -> None:
    done = reactc("compile", str(CONVEYOR), "-o", str(tmp_path / "out"))
    assert (done.returncode, done.stdout, done.stderr) == (0, "", "")
    assert sorted(snapshot(tmp_path / "out")) == ["Makefile", "conveyor_grasp.c", "conveyor_grasp.h", "main.c"]


def test_compile_with_errors_leaves_an_existing_dir_as_it_was(tmp_path: Path, reactc) -> None:
    out = tmp_path / "out"
    assert reactc("compile", str(CONVEYOR), "-o", str(out)).returncode == 0
    (out / "notes.txt").write_text("mine\n")
    before = snapshot(out)
    spec = tmp_path / "broken.react"
    spec.write_text(BROKEN)
    done = reactc("compile", str(spec), "-o", str(out))
    assert done.returncode == 1
    assert f"{spec}:9:34: error: " in done.stderr and "undefined_name" in done.stderr
    assert "Traceback" not in done.stderr
    assert snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.react", "out"]  # no staging left


def test_compile_with_errors_creates_no_dir(tmp_path: Path, reactc) -> None:
    spec = tmp_path / "broken.react"
    spec.write_text(BROKEN)
    done = reactc("compile", str(spec), "-o", str(tmp_path / "new" / "out"))
    assert done.returncode == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.react"]


def test_no_line(tmp_path: Path, reactc) -> None:
    assert reactc("compile", str(CONVEYOR), "-o", str(tmp_path / "a")).returncode == 0
    assert reactc("compile", str(CONVEYOR), "-o", str(tmp_path / "b"), "--no-line").returncode == 0
    with_line, without = snapshot(tmp_path / "a"), snapshot(tmp_path / "b")
    assert b"#line" in with_line["conveyor_grasp.c"]
    for name, data in without.items():
        assert b"#line" not in data, name
    # the same code otherwise: dropping the directive lines of the first gives the second
    stripped = b"\n".join(x for x in with_line["conveyor_grasp.c"].split(b"\n") if not x.startswith(b"#line "))
    assert stripped == without["conveyor_grasp.c"]


@pytest.mark.parametrize("args,message", [
    (["compile", "spec-that-does-not-exist.react", "-o", "OUT"],
     "reactc: error: cannot read spec-that-does-not-exist.react: No such file or directory"),
    (["compile", ".", "-o", "OUT"], "reactc: error: cannot read .: Is a directory"),
    (["compile", str(CONVEYOR)], "the following arguments are required: -o/--output"),
    (["compile"], "the following arguments are required: SPEC"),
    (["compile", str(CONVEYOR), "-o", "OUT", "--bogus"], "unrecognized arguments: --bogus"),
    (["frobnicate"], "invalid choice: 'frobnicate'"),
    (["build", "spec-that-does-not-exist.react", "-o", "OUT"], "cannot read spec-that-does-not-exist.react"),
    (["run", "spec-that-does-not-exist.react"], "cannot read spec-that-does-not-exist.react"),
])
def test_usage_errors_exit_2(args: list[str], message: str, tmp_path: Path, reactc) -> None:
    done = reactc(*args, cwd=tmp_path)
    assert done.returncode == 2, done.stdout + done.stderr
    assert message in done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "OUT").exists()


def test_output_dir_that_is_a_file_exits_2_and_keeps_the_file(tmp_path: Path, reactc) -> None:
    target = tmp_path / "out"
    target.write_text("precious\n")
    done = reactc("compile", str(CONVEYOR), "-o", str(target))
    assert done.returncode == 2 and done.stderr.startswith("reactc: error: ")
    assert "Traceback" not in done.stderr
    assert target.read_text() == "precious\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_spec_errors_exit_1_for_build(tmp_path: Path, reactc) -> None:
    spec = tmp_path / "broken.react"
    spec.write_text(BROKEN)
    done = reactc("build", str(spec), "-o", str(tmp_path / "out"))
    assert done.returncode == 1 and "undefined_name" in done.stderr
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def probe(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    where = tmp_path_factory.mktemp("probe")
    spec = where / "probe.react"
    spec.write_text(PROBE)
    out = io.StringIO()  # what build prints; its errors go to the setup's captured output
    with contextlib.redirect_stdout(out):
        assert main(["build", str(spec), "-o", str(where / "out")]) == 0
    binary = where / "out" / "probe"
    assert out.getvalue() == f"built {binary}\n"
    return binary


def test_build_prints_the_binary(probe: Path) -> None:
    assert probe.is_file() and os.access(probe, os.X_OK)


def _mtimes(d: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in d.iterdir()}


def test_warm_make_rebuilds_nothing(probe: Path) -> None:
    """make again after `reactc build`: nothing recompiled, nothing relinked, nothing printed."""
    before = _mtimes(probe.parent)
    done = subprocess.run(["make", "--no-print-directory", "-C", str(probe.parent)],
                          capture_output=True, text=True)
    assert (done.returncode, done.stdout, done.stderr) == (0, "", "")
    assert _mtimes(probe.parent) == before


def test_make_relinks_when_a_runtime_library_changed(probe: Path, runtime_build: Path,
                                                     tmp_path: Path) -> None:
    from reactc.build import locked

    out, libs = tmp_path / "out", tmp_path / "rt"
    shutil.copytree(probe.parent, out)  # copies keep their mtimes: both up to date
    with locked(runtime_build / ".lock"):  # no build of another worker's is writing it meanwhile
        shutil.copytree(runtime_build, libs, ignore=shutil.ignore_patterns("*.lock"))
    make = ["make", "--no-print-directory", "-C", str(out), f"RC_BUILD={libs}"]
    # not the flags of a make this suite runs under (`make -s test` would silence the recipe)
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    # The runtime may have been built again since the probe was (another test of the run
    # can rebuild it), so the first make may relink; the second must find all up to date.
    first = subprocess.run(make, capture_output=True, text=True, env=env)
    assert first.returncode == 0, first.stdout + first.stderr
    again = subprocess.run(make, capture_output=True, text=True, env=env)
    assert (again.returncode, again.stdout) == (0, ""), again.stdout + again.stderr
    before = _mtimes(out)
    # newer than everything in out by a whole second, whatever the file system's clock grain
    newer = max(before.values()) + 1_000_000_000
    os.utime(libs / "libreactc_sim.a", ns=(newer, newer))
    done = subprocess.run(make, capture_output=True, text=True, env=env)
    assert done.returncode == 0 and "-o probe" in done.stdout, done.stdout + done.stderr
    after = _mtimes(out)
    assert after["probe"] > before["probe"]
    assert {k: v for k, v in after.items() if k != "probe"} == \
        {k: v for k, v in before.items() if k != "probe"}


def test_missing_channel_fails_at_startup(probe: Path, tmp_path: Path) -> None:
    trace = tmp_path / "t.csv"
    done = subprocess.run([str(probe), "--backend", "sim", "--scenario", str(NOMINAL), "--trace", str(trace)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert "'nosuch'" in done.stderr and "receptor 'x'" in done.stderr
    assert done.stderr.count("\n") <= 2  # one clear line, not a cascade


def test_missing_channel_via_run(runtime_build: Path, tmp_path: Path, reactc) -> None:
    spec = tmp_path / "probe.react"
    spec.write_text(PROBE)
    done = reactc("run", str(spec), "--scenario", str(NOMINAL), env={"REACTC_CACHE": str(tmp_path / "cache")})
    assert done.returncode == 2
    assert "cannot bind channel 'nosuch'" in done.stderr
