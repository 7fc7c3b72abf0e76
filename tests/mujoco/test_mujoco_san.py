"""The mujoco backend under AddressSanitizer and UndefinedBehaviorSanitizer: the conveyor
controller built against runtime/build-san (the runtime and the backend instrumented; the
wheel's libmujoco is not, but its allocations go through ASan's allocator, so the leak check
covers them too) runs nominal to a grasp, a two-episode --batch and --settings with no report.
Skipped, with the reason, where the reactc[mujoco] extra is not installed."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from reactc.resources import mujoco_paths

ROOT = Path(__file__).resolve().parents[2]
CONVEYOR = ROOT / "examples" / "conveyor"
CELL = CONVEYOR / "cell.xml"
SCENARIOS = CONVEYOR / "scenarios"
ENV = dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1")
MARKERS = ("AddressSanitizer", "LeakSanitizer", "UndefinedBehaviorSanitizer", "runtime error:", "SUMMARY:")

pytestmark = [pytest.mark.mujoco, pytest.mark.skipif(
    mujoco_paths() is None, reason="the reactc[mujoco] extra is not installed "
    "(pip install 'reactc[mujoco]'; make test installs it where it can)")]


@pytest.fixture(scope="module")
def sanitized(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory, build_lock) -> Path:
    from reactc.resources import eigen_include

    san_build = ROOT / "runtime" / "build-san"
    with build_lock(san_build):
        done = subprocess.run(["make", "-s", "-j2", "-C", str(ROOT / "runtime"), "SAN=1",
                               f"EIGEN_INC={eigen_include() or ''}"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert (san_build / "libreactc_mujoco.a").is_file()
    out = tmp_path_factory.mktemp("mujoco-san") / "build"
    done = subprocess.run([sys.executable, "-m", "reactc", "compile", str(CONVEYOR / "conveyor.react"), "-o", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    flags = "-std=c99 -O1 -g -fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer -Wall -Wextra -Werror"
    done = subprocess.run(["make", "-s", "-C", str(out), f"RC_BUILD={san_build}", "SAN=1",
                           f"EIGEN_INC={eigen_include() or ''}", f"CFLAGS={flags}"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    binary = out / "conveyor_grasp"
    symbols = subprocess.run(["nm", str(binary)], capture_output=True, text=True).stdout
    assert "__asan_init" in symbols and "__ubsan_handle" in symbols       # really instrumented
    backend = subprocess.run(["nm", str(san_build / "libreactc_mujoco.a")], capture_output=True, text=True).stdout
    assert "__asan_report" in backend                                      # the backend too
    return binary


def run(binary: Path, *args: str) -> subprocess.CompletedProcess:
    done = subprocess.run([str(binary), "--backend", "mujoco", "--model", str(CELL), *args], capture_output=True,
                          text=True, env=ENV, timeout=300)
    for marker in MARKERS:
        assert marker not in done.stderr, done.stderr
    return done


@pytest.mark.xdist_group("build-san")  # one worker builds runtime/build-san (tests/sim/test_sim.py)
def test_one_episode_under_sanitizers(sanitized: Path, tmp_path: Path) -> None:
    report = tmp_path / "r.json"
    done = run(sanitized, "--scenario", str(SCENARIOS / "nominal.toml"), "--report", str(report))
    assert done.returncode == 0, done.stderr
    assert '"outcome": "grasped"' in report.read_text()


@pytest.mark.xdist_group("build-san")
def test_batch_settings_and_a_bad_model_under_sanitizers(sanitized: Path, tmp_path: Path) -> None:
    batch = tmp_path / "b.csv"
    batch.write_text("calib.dx,barrier.noise,sim.seed\n0,0.001,1\n0.01,0,2\n")
    done = run(sanitized, "--scenario", str(SCENARIOS / "noisy.toml"), "--batch", str(batch), "--results",
               str(tmp_path / "r.csv"))
    assert done.returncode == 0, done.stderr
    assert len((tmp_path / "r.csv").read_text().splitlines()) == 3
    done = run(sanitized, "--settings")
    assert done.returncode == 0 and '"key": "noise.G1"' in done.stdout, done.stderr
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body></worldbody>")
    done = subprocess.run([str(sanitized), "--backend", "mujoco", "--model", str(bad)], capture_output=True,
                          text=True, env=ENV, timeout=60)
    assert done.returncode == 2 and "XML parse error" in done.stderr
    for marker in MARKERS:
        assert marker not in done.stderr, done.stderr


@pytest.mark.xdist_group("build-san")
@pytest.mark.parametrize("timestep", ["0", "1e-300", "1e-12"])
def test_degenerate_timesteps_under_float_cast_overflow(sanitized: Path, tmp_path: Path, timestep: str) -> None:
    """period / timestep was cast to int unchecked: undefined behaviour that
    -fsanitize=float-cast-overflow reports (and x86 made INT_MIN substeps). Refused now, with
    no sanitizer report."""
    model = tmp_path / "cell.xml"
    model.write_text(re.sub(r'timestep="[^"]*"', f'timestep="{timestep}"', CELL.read_text(), count=1))
    done = subprocess.run([str(sanitized), "--backend", "mujoco", "--model", str(model)], capture_output=True,
                          text=True, env=ENV, timeout=60)
    assert done.returncode == 2 and "mujoco.timestep" in done.stderr, done.stderr
    for marker in MARKERS:
        assert marker not in done.stderr, done.stderr
