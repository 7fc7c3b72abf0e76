"""`--real float` (docs/embedded.md): the language's real as a C float, for a single-precision
FPU. The literals are the nearest singles, every spec compiles warning-free with it (gcc and
clang, -Wdouble-promotion included), the conveyor still grasps with the same sequence of
tasks, subspaces, reactions and steps, the target computes what the host does, and a param
that no float holds is refused."""

from __future__ import annotations

import csv
import math
import shutil
import struct
import subprocess
from pathlib import Path

import pytest

from reactc import embedded, targets
from reactc.compilation import Compilation, Options
from reactc.cnames import prefix_of
from reactc.driver import front_end
from reactc.expr.literals import c_real, to_float32
from reactc.facts import strict_cflags

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
SCENARIOS = ROOT / "examples" / "conveyor" / "scenarios"
SPECS = sorted((ROOT / "tests" / "golden").glob("*/spec.react")) + sorted((ROOT / "examples").glob("*/*.react"))
STRICT = [*strict_cflags(), "-Wdouble-promotion", "-fsyntax-only"]
DISCRETE = ["task", "subspace", "reaction", "step"]


def _single(text: str) -> float:
    """What a C compiler makes of a float literal: the decimal rounded to a single."""
    return struct.unpack("<f", struct.pack("<f", float(text.rstrip("f"))))[0]


@pytest.mark.parametrize("v", [0.1, 0.002, 1e-6, 0.7853981633974483, 1 / 3, 3.0, 16777217.0, 1e38,
                               3.4028235e38, 1e-45, -2.5, 0.0])
def test_a_float_literal_is_the_nearest_single(v: float) -> None:
    text = c_real(v, "float")
    assert text.endswith("f") and any(ch in text for ch in ".e")
    assert _single(text) == to_float32(v)
    assert len(text.rstrip("f")) <= len(repr(v)) + 4  # the shortest that reads back, not 17 digits


def test_beyond_a_float_is_an_infinity() -> None:
    assert c_real(1e39, "float") == "HUGE_VALF" and c_real(-1e300, "float") == "(-HUGE_VALF)"
    assert c_real(math.nan, "float") == "NAN"
    assert c_real(0.1) == "0.1"  # double as before


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_every_spec_compiles_strictly_with_float(cc: str, tmp_path: Path, runtime_build: Path) -> None:
    if shutil.which(cc) is None:
        pytest.skip(f"{cc} is not installed (`make test` installs clang with apt where it may)")
    failures = []
    for i, spec in enumerate(SPECS):
        fe = front_end(str(spec))
        assert fe.model is not None, spec
        out = tmp_path / str(i)
        Compilation(fe, Options(real="float")).write(out)
        name = prefix_of(fe.model.spec.name)
        done = subprocess.run([cc, *STRICT, f"-I{ROOT / 'runtime' / 'include'}", str(out / f"{name}.c"),
                               str(out / "main.c")], capture_output=True, text=True)
        if done.returncode != 0:
            failures.append(f"{spec}:\n{done.stderr}")
    assert not failures, "\n".join(failures)


def test_the_state_holds_floats(tmp_path: Path) -> None:
    fe = front_end(str(SPEC))
    Compilation(fe, Options(real="float")).write(tmp_path)
    header = (tmp_path / "conveyor_grasp.h").read_text()
    assert "double" not in header.split("conveyor_grasp_reset")[0]  # inputs, outputs, state
    assert "float gripper;" in header
    c_text = (tmp_path / "conveyor_grasp.c").read_text()
    assert "tanf(" in c_text and "fabsf(" in c_text and "#define RC_DT 0.002f" in c_text


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def binaries(runtime_build: Path) -> dict[str, Path]:
    fe = front_end(str(SPEC))
    return {real: Compilation(fe, Options(real=real)).binary[0] for real in ("double", "float")}


def test_float_and_double_are_two_builds(binaries: dict[str, Path]) -> None:
    fe = front_end(str(SPEC))
    assert Compilation(fe, Options(real="float")).cache_key != Compilation(fe, Options(real="double")).cache_key \
        == Compilation(fe).cache_key
    assert binaries["float"] != binaries["double"]


def test_the_conveyor_grasps_the_same_way_in_float(binaries: dict[str, Path], tmp_path: Path) -> None:
    traces = {}
    for real, binary in binaries.items():
        traces[real] = tmp_path / f"{real}.csv"
        done = subprocess.run([str(binary), "--backend", "sim", "--scenario", str(SCENARIOS / "nominal.toml"),
                               "--trace", str(traces[real])], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
    d, f = _rows(traces["double"]), _rows(traces["float"])
    assert len(d) == len(f) == 2938
    assert [[r[c] for c in DISCRETE] for r in d] == [[r[c] for c in DISCRETE] for r in f]
    for col in ("conveyor", "robot.x", "robot.y", "robot.z", "gripper"):
        worst = max(abs(float(a[col]) - float(b[col])) for a, b in zip(d, f))
        assert 0 < worst < 1e-5, col  # float, not double, and within 10 um over the whole run


@pytest.mark.parametrize("scenario, code", [("offset", 0), ("noisy", 0), ("oversized", 1)])
def test_the_scenarios_end_as_in_double(binaries: dict[str, Path], scenario: str, code: int) -> None:
    for real, binary in binaries.items():
        done = subprocess.run([str(binary), "--backend", "sim", "--scenario", str(SCENARIOS / f"{scenario}.toml")],
                              capture_output=True, text=True)
        assert done.returncode == code, (real, done.stderr)


def test_a_param_no_float_holds_is_refused(tmp_path: Path, runtime_build: Path, reactc) -> None:
    spec = tmp_path / "p.react"
    spec.write_text("controller p\nperiod 1 s\nparam k = 1.0\neffector e\n"
                    "task t { main reaction r { steps 2 { e = k } } }\n")
    inp = tmp_path / "in.csv"
    inp.write_text("t\n0\n1\n2\n")
    env = {"REACTC_CACHE": str(tmp_path / "cache")}
    big = reactc("run", str(spec), "--backend", "replay", "--input", str(inp), "--real", "float",
                 "--set", "k=1e39", env=env)
    assert big.returncode == 2 and "rejects k=" in big.stderr, big.stderr
    trace = tmp_path / "t.csv"
    ok = reactc("run", str(spec), "--backend", "replay", "--input", str(inp), "--real", "float",
                "--set", "k=3e38", "--trace", str(trace), env=env)
    assert ok.returncode == 0, ok.stderr
    assert float(_rows(trace)[-1]["e"]) == to_float32(3e38)


@pytest.mark.qemu
def test_the_target_computes_in_float_what_the_host_does(binaries: dict[str, Path], tmp_path: Path) -> None:
    if shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None:
        pytest.skip("arm-none-eabi-gcc or qemu-system-arm is not installed (apt-get install gcc-arm-none-eabi "
                    "libnewlib-arm-none-eabi qemu-system-arm)")
    sim, host, target = (tmp_path / n for n in ("sim.csv", "host.csv", "target.csv"))
    done = subprocess.run([str(binaries["double"]), "--backend", "sim", "--scenario",
                           str(SCENARIOS / "nominal.toml"), "--trace", str(sim)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    again = subprocess.run([str(binaries["float"]), "--backend", "replay", "--input", str(sim),
                            "--trace", str(host)], capture_output=True, text=True)
    assert again.returncode == 4, again.stderr  # no starting pose given: the input runs out
    fe = front_end(str(SPEC))
    sizes = {}
    for real in ("double", "float"):
        elf = Compilation(fe, Options(real, False, target="cortex-m4")).build_target(tmp_path / real)["elf"]
        run = embedded.run_qemu(targets.target("cortex-m4"), elf, sim, target if real == "float" else None, [])
        assert run.code == 4, run.stderr
        sizes[real] = run.worst[0]
    assert target.read_bytes() == host.read_bytes()
    assert sizes["float"] * 2 < sizes["double"]  # the FPU does what soft-float calls did


def test_readings_beyond_a_float_become_infinities_as_in_the_interpreter(tmp_path: Path, runtime_build: Path,
                                                                        reactc) -> None:
    """The binding converts each double reading to the nearest float, an infinity beyond
    (rc_single), and the interpreter rounds the same way: one trace."""
    spec = tmp_path / "r.react"
    spec.write_text("controller r\nperiod 1 s\nreceptor d : real\neffector e\nvirtual v = d * 0.5\n"
                    "task t { main reaction m { steps 20 { e = 1 } } }\n")
    values = ["3.4028234663852886e38", "3.4028235677973362e38", "3.4028235677973366e38", "1e39", "-1e300",
              "1e-46", "0.1", "-0"]
    inp = tmp_path / "in.csv"
    inp.write_text("t,d\n" + "".join(f"{i},{v}\n" for i, v in enumerate(values)))
    env = {"REACTC_CACHE": str(tmp_path / "cache")}
    c_trace, py_trace = tmp_path / "c.csv", tmp_path / "py.csv"
    ran = reactc("run", str(spec), "--backend", "replay", "--input", str(inp), "--real", "float",
                 "--trace", str(c_trace), env=env)
    interp = reactc("interp", str(spec), "--input", str(inp), "--real", "float", "--trace", str(py_trace))
    assert ran.returncode == interp.returncode == 4, ran.stderr + interp.stderr
    assert c_trace.read_text() == py_trace.read_text()
    virtuals = [float(r["v"]) for r in _rows(c_trace)]
    half = 3.4028234663852886e38 * 0.5
    assert virtuals[:5] == [half, half, math.inf, math.inf, -math.inf]  # FLT_MAX, still FLT_MAX, then inf
    assert virtuals[5] == 0.0 and virtuals[6] == to_float32(to_float32(0.1) * 0.5)


def test_an_int_becomes_the_nearest_single_in_one_rounding(tmp_path: Path) -> None:
    """C converts an int64_t to float in one rounding; through a double it would round twice
    beyond 2^53 (these values were found so: each differs that way)."""
    from reactc.expr.literals import int_to_float32

    src = tmp_path / "i2f.c"
    src.write_text("#include <stdio.h>\n#include <stdint.h>\n#include <stdlib.h>\n"
                   "int main(void) { char line[64]; while (fgets(line, sizeof line, stdin)) {\n"
                   "  float f = (float)(int64_t)strtoll(line, NULL, 10); printf(\"%.17g\\n\", (double)f); }\n"
                   "  return 0; }\n")
    exe = tmp_path / "i2f"
    subprocess.run(["cc", "-std=c99", "-o", str(exe), str(src)], check=True)
    xs = [-1945966050214412320, 423641503764578336, 2**63 - 1, -2**63, 2**53 + 1, 16777217, -16777219,
          (1 << 60) + (1 << 36) + 1, (1 << 40) + (1 << 16), 12345]
    out = subprocess.run([str(exe)], input="".join(f"{x}\n" for x in xs), capture_output=True, text=True,
                         check=True).stdout.split()
    assert [int_to_float32(x) for x in xs] == [float(o) for o in out]
    assert to_float32(float(xs[0])) != int_to_float32(xs[0])  # the double way rounds twice
