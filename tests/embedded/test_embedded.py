"""The controller on a microcontroller (docs/embedded.md): the step cross-compiles
warning-free for the Cortex-M targets, `reactc size` sizes it, and the bare-metal harness
replays a trace on QEMU to the same bytes as the host (the conveyor's sim runs, and cases of
the semantics suite against the reference interpreter)."""

from __future__ import annotations

import io
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from reactc import embedded, interp, targets
from reactc.compilation import Compilation, Options
from reactc.embedded import target_sets
from reactc.cnames import prefix_of
from reactc.driver import front_end
from reactc.lower import lower

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
SCENARIOS = ROOT / "examples" / "conveyor" / "scenarios"
pytestmark = pytest.mark.xdist_group("test_embedded")

INSTALL = ("apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm; `make test` "
           "installs them where it runs as root with apt")
_no_arm = pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None,
                             reason=f"the cross compiler arm-none-eabi-gcc is not installed ({INSTALL})")
# A cross toolchain is an extra: these tests carry the `qemu` mark with the emulator's,
# so the core suite (-m "not qemu") leaves them out.
NEEDS_ARM = [pytest.mark.qemu, _no_arm]


def needs_arm(test):
    return pytest.mark.qemu(_no_arm(test))


def _skip_without_qemu() -> None:
    if shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None:
        pytest.skip(f"arm-none-eabi-gcc or qemu-system-arm is not installed ({INSTALL})")

STRICT_SPECS = {f"golden/{p.parent.name}": p for p in sorted((ROOT / "tests" / "golden").glob("*/spec.react"))}
STRICT_SPECS.update({f"example/{p.parent.name}/{p.stem}": p for p in sorted((ROOT / "examples").glob("*/*.react"))})


@needs_arm
@pytest.mark.parametrize("tname, real", [("cortex-m4", "double"), ("cortex-m0", "double"), ("cortex-m4", "float")])
@pytest.mark.parametrize("key", list(STRICT_SPECS))
def test_step_cross_compiles_strictly(key: str, tname: str, real: str, tmp_path: Path) -> None:
    """-Werror with the strict flags and -Wdouble-promotion, at -Os, for the target's CPU."""
    fe = front_end(str(STRICT_SPECS[key]))
    assert fe.model is not None
    Compilation(fe, Options(real=real)).write(tmp_path / "c")
    name = prefix_of(fe.model.spec.name)
    obj = embedded.compile_object(targets.target(tname), tmp_path / "c" / f"{name}.c", tmp_path / "c")
    assert obj.stat().st_size > 0


@needs_arm
def test_build_target_writes_object_and_image(tmp_path: Path, reactc) -> None:
    done = reactc("build", str(SPEC), "--target", "cortex-m4", "-o", str(tmp_path / "m4"))
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "m4" / "conveyor_grasp.o").is_file()
    assert (tmp_path / "m4" / "conveyor_grasp.elf").is_file()
    assert "cortex-m4 elf" in done.stdout
    # the harness's image has no undefined symbol and starts with its vector table
    nm = subprocess.run(["arm-none-eabi-nm", "-u", str(tmp_path / "m4" / "conveyor_grasp.elf")],
                        capture_output=True, text=True)
    assert nm.stdout.strip() == ""


@pytest.mark.parametrize("tname", ["host", pytest.param("cortex-m4", marks=NEEDS_ARM),
                                   pytest.param("cortex-m0", marks=NEEDS_ARM)])
def test_size_of_the_conveyor(tname: str, reactc) -> None:
    done = reactc("size", str(SPEC), "--target", tname, "--json")
    assert done.returncode == 0, done.stderr
    s = json.loads(done.stdout)
    assert s["target"] == tname
    assert "conveyor_grasp_step" in s["functions"] and s["text"] == sum(s["functions"].values())
    assert s["data"] == 0 and s["bss"] == 0  # no globals
    assert 0 < s["state"] <= 256 and s["inputs"] == 4 * 8 and s["outputs"] == 8 * 8
    assert s["stack"] > 0
    assert 0 < s["step_text"] <= s["api_text"] <= s["text"]
    # the const tables by name: the params' (10 names, offsets, ranges), their defaults
    assert s["rodata_objects"]["rc_params"] >= 10 * (11 + 2 * 8)
    assert s["rodata_objects"]["rc_param_defaults"] == 10 * 8
    assert sum(s["rodata_objects"].values()) <= s["rodata"]
    if tname != "host":
        assert s["linked_text"] > s["text"]  # libm and the soft-float double helpers


def test_size_table_is_readable(reactc) -> None:
    done = reactc("size", str(SPEC))
    assert done.returncode == 0, done.stderr
    assert "conveyor_grasp_step" in done.stdout and "RAM: state" in done.stdout and "stack:" in done.stdout
    assert "rodata by object: rc_params " in done.stdout and "reset, set_param, step and their calls" in done.stdout


def test_target_sets() -> None:
    assert target_sets(["init.robot.x=0.3", "w=0.06", "flag=true"]) == [
        "init.robot.x=0.3", "set.w=0.06", "set.flag=1"]


def test_run_target_needs_replay(reactc) -> None:
    done = reactc("run", str(SPEC), "--target", "cortex-m4", "--backend", "sim")
    assert done.returncode == 2 and "--backend replay --input" in done.stderr


# ---- on QEMU ---------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def images(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The conveyor's harness image per target, built once per module when first asked for."""
    if shutil.which("arm-none-eabi-gcc") is None:
        pytest.skip(f"arm-none-eabi-gcc is not installed ({INSTALL})")
    return {}


def _image(images: dict[str, Path], tname: str, tmp_path_factory: pytest.TempPathFactory) -> Path:
    if tname not in images:
        fe = front_end(str(SPEC))
        images[tname] = Compilation(fe, Options(target=tname)).build_target(tmp_path_factory.mktemp(tname) / "c")["elf"]
    return images[tname]


def _pose(report: Path) -> list[str]:
    scenario = json.loads(report.read_text())["scenario"]
    pose = [f"init.robot.{k}={float(scenario[f'robot.init.{k}'])!r}" for k in "xyzabc"]
    return pose + [f"init.gripper={float(scenario['gripper.init'])!r}"]


@pytest.mark.qemu
@pytest.mark.parametrize("tname", ["cortex-m4", "cortex-m0"])
@pytest.mark.parametrize("scenario, code", [("nominal", 0), ("offset", 0)])
@pytest.mark.usefixtures("runtime_build")
def test_conveyor_on_qemu_traces_as_the_host(images: dict[str, Path], tmp_path_factory: pytest.TempPathFactory,
                                             tmp_path: Path, tname: str, scenario: str, code: int) -> None:
    """The sim's run, recorded on the host, replayed on the host and on the target (the M4 on
    an MPS2 board, the M0 on a micro:bit): one trace."""
    _skip_without_qemu()
    image = _image(images, tname, tmp_path_factory)
    fe = front_end(str(SPEC))
    binary, _ = Compilation(fe).binary
    sim, report, host, target = (tmp_path / n for n in ("sim.csv", "r.json", "host.csv", "target.csv"))
    ran = subprocess.run([str(binary), "--backend", "sim", "--scenario", str(SCENARIOS / f"{scenario}.toml"),
                          "--trace", str(sim), "--report", str(report)], capture_output=True, text=True)
    assert ran.returncode == code, ran.stderr
    pose = _pose(report)
    again = subprocess.run([str(binary), "--backend", "replay", "--input", str(sim), "--trace", str(host),
                            *[x for kv in pose for x in ("--set", kv)]], capture_output=True, text=True)
    assert again.returncode == code, again.stderr
    run = embedded.run_qemu(targets.target(tname), image, sim, target, pose)
    assert run.code == code, run.stderr
    assert target.read_bytes() == host.read_bytes() == sim.read_bytes()
    assert len(run.instructions) == len(host.read_text().splitlines()) - 1
    worst, at = run.worst
    assert 0 < run.median <= worst and 0 <= at < len(run.instructions)


SEMANTICS = ["halt_main_ok", "halt_task_error", "fault_halts", "int_overflow_add", "int_div_zero", "edges",
             "corrective_abort", "effector_nan", "input_runs_out", "atomic_steps", "until_time",
             "repeat_resume", "virtual_range", "require_tie", "require_future", "require_reaction",
             "require_since", "require_nan", "require_int_fault"]


# The M0 (micro:bit) runs a few of them: soft-float, no hardware divide, 16 KB of RAM.
ON_M0 = ["effector_nan", "int_overflow_add", "int_div_zero", "edges", "corrective_abort"]


@pytest.mark.qemu
@pytest.mark.parametrize("case_name, tname, real", [(c, "cortex-m4", "double") for c in SEMANTICS]
                         + [(c, "cortex-m0", "double") for c in ON_M0]
                         + [(c, "cortex-m4", "float") for c in SEMANTICS])
def test_semantics_case_on_qemu(case_name: str, tname: str, real: str, tmp_path: Path,
                                capsys: pytest.CaptureFixture[str]) -> None:
    """A case of the semantics suite, replayed on the target, traces as the reference
    interpreter does (which the host binary matches byte for byte, test_semantics.py);
    with --real float, as the interpreter does in singles (the M4's FPU computes them).
    The input's t is the row's index, not its period's time: the target warns of it as the
    host reads it (the runtime's one trace reader), in the interpreter's words."""
    _skip_without_qemu()
    sys.path.insert(0, str(ROOT / "tests" / "semantics"))
    from test_semantics import parse_case

    case = parse_case(ROOT / "tests" / "semantics" / f"{case_name}.case")
    spec = tmp_path / f"{case.name}.react"
    spec.write_text(case.spec)
    inp = tmp_path / "input.csv"
    rows = [",".join([str(i)] + values) for i, (values, _) in enumerate(case.rows)]
    inp.write_text("\n".join([",".join(["t"] + case.inputs)] + rows) + "\n")
    fe = front_end(str(spec))
    assert fe.model is not None
    params = {k: float({"true": 1, "false": 0}.get(v, v)) for k, _, v in (s.partition("=") for s in case.sets)}
    out, said = io.StringIO(), io.StringIO()
    capsys.readouterr()
    code = interp.run(lower(fe.model, str(spec), fe.source.text, real=real), inp, out, params, summary=said)
    warned = capsys.readouterr().err.replace(str(inp), "in.csv")  # run_qemu reads its copy, in.csv
    assert code == case.exit or real == "float"
    elf = Compilation(fe, Options(real=real, target=tname)).build_target(tmp_path / "c")["elf"]
    trace = tmp_path / "target.csv"
    run = embedded.run_qemu(targets.target(tname), elf, inp, trace, target_sets(case.sets))
    assert run.code == code, run.stderr
    assert trace.read_text() == out.getvalue()
    # how it ended, in the host binary's words: the halt error's message, the fault's cause
    assert run.stderr == warned + said.getvalue()


@needs_arm
def test_footprint_bench_prints_the_table() -> None:
    done = subprocess.run([sys.executable, str(ROOT / "bench" / "footprint.py"), "--no-qemu"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "| conveyor | cortex-m4 |" in done.stdout and "| handwritten | cortex-m4 |" in done.stdout
    assert "generated/handwritten text" in done.stdout


def test_embedded_doc_names_what_exists() -> None:
    doc = (ROOT / "docs" / "embedded.md").read_text()
    for f in embedded.HARNESS + ["mps2.ld", "microbit.ld", "hx.h"]:
        assert (ROOT / "runtime" / "embedded" / f).is_file()
        assert f"`{f}`" in doc or f == "hx.h"
    for t in targets.TARGETS:
        assert f"`{t}`" in doc
