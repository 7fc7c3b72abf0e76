"""Every bench still runs: each bench/*.py in its --quick mode (seconds), checked for its exit
code and the lines it prints, never for its figures (a bench measures; a test must pass on a
busy machine). One test per bench; a new bench without one fails the first test here."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "bench"
CONVEYOR_BUILD = ROOT / "examples" / "conveyor" / "build"

# Benches whose --quick test lives beside the tests of what they exercise.
ELSEWHERE = {"stress.py": ROOT / "tests" / "examples" / "test_ablation.py"}


def benches() -> set[str]:
    """bench/*.py that are benches (a main), not the helpers they share."""
    return {p.name for p in BENCH.glob("*.py") if 'if __name__ == "__main__":' in p.read_text()}


def quick(bench: str, *args: str, timeout: float = 600) -> list[str]:
    """Run `bench --quick ARGS`; it must exit 0. Its stdout's lines."""
    done = subprocess.run([sys.executable, str(BENCH / bench), "--quick", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)
    assert done.returncode == 0, f"{bench} --quick exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return done.stdout.splitlines()


def has(lines: list[str], start: str) -> bool:
    return any(line.startswith(start) for line in lines)


def test_every_bench_has_a_quick_test() -> None:
    here = Path(__file__).read_text()
    for name in sorted(benches()):
        text = ELSEWHERE[name].read_text() if name in ELSEWHERE else here
        assert f'"{name}"' in text and '"--quick"' in text, f"bench/{name} has no --quick test"
        assert "--quick" in (BENCH / name).read_text(), f"bench/{name} has no --quick mode"


def test_check_scale() -> None:
    lines = quick("check_scale.py")
    assert lines[1].split() == ["spec", "n", "lines", "wall", "s", "in-proc", "s", "target"]
    assert [line.split()[0] for line in lines[2:]] == ["conveyor", "bits", "real", "sum"]


def test_compile_scale() -> None:
    lines = quick("compile_scale.py")
    assert lines[0].split()[:3] == ["subspaces", "spec", "lines"]
    assert lines[1].split()[0] == "10" and has(lines, "target < ")


def test_fmt_scale() -> None:
    lines = quick("fmt_scale.py")
    assert lines[1].split() == ["layout", "n", "fmt", "s", "check", "s", "fmt/check", "fmt", "us/stmt"]
    assert sum(line.startswith("one line: time per statement") for line in lines) == 1
    assert sum(line.startswith("lines: time per statement") for line in lines) == 1


def test_footprint() -> None:
    lines = quick("footprint.py")
    assert "| conveyor | host |" in "\n".join(lines) and "| handwritten | host |" in "\n".join(lines)
    assert has(lines, "host: generated/handwritten text") and has(lines, "host: --real float/double text")


@pytest.mark.qemu
def test_footprint_on_cortex_m4() -> None:
    """The instruction counts too: both controllers through the bare-metal harness on QEMU."""
    if not (shutil.which("arm-none-eabi-gcc") and shutil.which("qemu-system-arm")):
        pytest.skip("needs arm-none-eabi-gcc and qemu-system-arm (make tools installs them)")
    lines = quick("footprint.py", "--targets", "cortex-m4")
    assert has(lines, "| conveyor | cortex-m4 |") and has(lines, "| handwritten | cortex-m4 |")
    assert "instructions per step median" in next(line for line in lines if line.startswith("cortex-m4: generated"))
    assert "handwritten on cortex-m4: trace equals the generated controller's" in lines


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="--realtime needs Linux")
def test_realtime_jitter() -> None:
    lines = quick("realtime_jitter.py")
    assert lines[0] == "--realtime, 50 periods of 2 ms, 1 run"
    assert lines[1].split() == ["run", "median", "us", "p99", "us", "max", "us", "overruns", "dropped"]
    assert lines[2].split()[0] == "1" and lines[3].split()[0] == "med"


def test_step_time(runtime_build: Path, build_lock) -> None:
    with build_lock(runtime_build):  # it makes the runtime (up to date: nothing to do)
        lines = quick("step_time.py")
    assert has(lines, "  generated ") and has(lines, "  handwritten ")
    assert has(lines, "  ratio generated/handwritten: ") and has(lines, "state (reactc size): ")


def test_sim_speed(runtime_build: Path, build_lock) -> None:
    with build_lock(runtime_build, CONVEYOR_BUILD):  # it makes examples/conveyor/build/handwritten
        lines = quick("sim_speed.py")
    assert [line.split(":")[0] for line in lines[:3]] == ["trace off", "trace on", "world on"]
    assert any(line.startswith("trace writer:") and "target >= 3" in line for line in lines), lines
    assert any(line.startswith("world trace writer:") and "target >= 2" in line for line in lines), lines
    phases = [line.split()[1] for line in lines if line.startswith("  phase ")]
    assert phases == ["measure", "approach", "grasp", "halt+settle"], lines


def test_curves(runtime_build: Path, build_lock) -> None:
    with build_lock(runtime_build, CONVEYOR_BUILD):  # it makes examples/conveyor/build/handwritten
        lines = quick("curves.py")
    assert [line.split(":")[0] for line in lines if not line.startswith("  ")] == ["line", "spec size", "sweep",
                                                                                   "figures"]
    assert [line.split()[0] for line in lines if "cylinders" in line and line.startswith("  ")] == ["1", "10"]
    assert lines[-1].count(".png") == 3


def test_sweep_speed(runtime_build: Path) -> None:
    lines = quick("sweep_speed.py")
    assert lines[0].startswith("workload: 105 episodes")
    assert has(lines, "sweep --jobs 1:") and has(lines, "sweep --jobs 2:") and has(lines, "targets:")
    assert has(lines, "dask: not measured")


@pytest.mark.cluster
def test_sweep_speed_dask(runtime_build: Path) -> None:
    pytest.importorskip("distributed")
    lines = quick("sweep_speed.py", "--dask")
    assert any(line.startswith("dask: 42 episodes in 42 batches:") and "ms per batch" in line for line in lines)


def test_results(tmp_path: Path, runtime_build: Path) -> None:
    """A study of two keys, and the period study (spec variants, its own figure)."""
    lines = quick("results.py", "--out", str(tmp_path), "--study", "cylinder_diameter", "--study", "period")
    assert [line.split(" in ")[0] for line in lines if line.startswith("## ")] == [
        "## cylinder_diameter: 16 episodes", "## period: 8 episodes"]
    assert (tmp_path / "cylinder_diameter" / "sweep.png").stat().st_size > 0
    assert (tmp_path / "period" / "period.png").stat().st_size > 0


def test_refinement(tmp_path: Path, runtime_build: Path) -> None:
    lines = quick("refinement.py", "--out", str(tmp_path), "--study", "cylinder_diameter")
    assert [line.split(" in ")[0] for line in lines if line.startswith("## ")] == ["## cylinder_diameter: 24 episodes"]
    assert (tmp_path / "cylinder_diameter" / "table.md").read_text().startswith("| gripper.max_opening (mm) |")


@pytest.mark.mujoco
def test_mujoco_speed(runtime_build: Path) -> None:
    lines = quick("mujoco_speed.py")
    assert lines[0].split()[:3] == ["run", "backend", "periods"]
    assert [line.split()[-4] for line in lines[1:4]] == ["sim", "mujoco", "mujoco"]


@pytest.mark.mujoco
def test_mujoco_cross(tmp_path: Path, runtime_build: Path) -> None:
    lines = quick("mujoco_cross.py", "--out", str(tmp_path))
    assert [line.split(" (")[0] for line in lines if line.startswith("## ")] == ["## calib_dx", "## noisy"]
    assert (tmp_path / "mujoco_calib_dx.png").stat().st_size > 0


def test_startup() -> None:
    lines = quick("startup.py", "--against", str(ROOT))  # this checkout beside itself
    assert lines[1].split()[:4] == ["what", "wall", "s", "cpu"]
    assert [line.split()[0] for line in lines[2:7]] == ["python", "reactc", "reactc", "the", "start-up"]
    assert has(lines, "heaviest imports of `reactc check`") and has(lines, "side by side with")
    assert [line.split()[1] for line in lines[-2:]] == ["--version", "check"]


def test_falsify(runtime_build: Path) -> None:
    pytest.importorskip("cma", reason="the falsify extra (cma, optuna) is not installed")
    pytest.importorskip("optuna", reason="the falsify extra (cma, optuna) is not installed")
    lines = quick("falsify.py")
    assert lines[0] == "falsify: episodes to the first counterexample, over 2 seeds, budget 40 episodes"
    rows = [line.split()[:2] for line in lines[2:] if line.split()[:1] in (["corner"], ["a"])]
    assert [r[1] for r in rows if r[0] == "corner"][:3] == ["cmaes", "tpe", "random"]
    assert has(lines, "target (a): reactc's best method") and has(lines, "(c) the MuJoCo cell")
