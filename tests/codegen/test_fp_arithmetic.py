"""The generated controller computes in the arithmetic its partitions were proven in
(docs/generated-code.md, "Floating point"): `#pragma STDC FP_CONTRACT OFF` keeps a compiler
that honours it from fusing `a * b + c` into one fused multiply-add even when it is not
given -ffp-contract=off, and a compiler that evaluates wider than the type (x87,
FLT_EVAL_METHOD 2) stops at the #error instead of building a controller the proofs are
not about."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from reactc.compilation import Compilation, Options
from reactc.driver import front_end

SPEC = """controller fused
period 10 ms
effector m
receptor a : real
receptor b : real
receptor c : real
virtual v = a * b + c
task t {
  partition {
    P: v > 0 -> continue
    N: otherwise -> S
  }
  main reaction R { step { m = a * b + c } }
  reaction S { step { m = 0 } }
}
"""


@pytest.fixture(scope="module", params=["double", "float"])
def controller(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp(f"fused-{request.param}")
    spec = d / "fused.react"
    spec.write_text(SPEC)
    fe = front_end(str(spec), real=request.param)
    assert fe.model is not None
    Compilation(fe, Options(real=request.param, line_directives=False)).write(d / "out")
    return d / "out" / "fused.c"


def _compiles(cc: str, *flags: str) -> bool:
    """Whether cc takes these flags at all."""
    if shutil.which(cc) is None:
        return False
    done = subprocess.run([cc, *flags, "-x", "c", "-fsyntax-only", "-"], input="#include <float.h>\n"
                          "#include <math.h>\nint x;\n", capture_output=True, text=True)
    return done.returncode == 0


def test_the_controller_says_what_its_arithmetic_must_be(controller: Path) -> None:
    text = controller.read_text()
    pragma = text.index("#pragma STDC FP_CONTRACT OFF")
    check = text.index("#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0")
    assert text.index("#include <float.h>") < check < text.index("static ")
    assert pragma < text.index("static ")


@pytest.mark.skipif(not _compiles("clang", "-march=haswell"), reason="needs clang, which targets x86-64 FMA")
def test_clang_fuses_nothing_even_without_the_flag(controller: Path) -> None:
    """clang fuses a * b + c by default (-ffp-contract=on) on a target with an FMA: the
    pragma must stop it when the flags do not, and the same C without the pragma fuses
    (so this test can fail)."""
    include = ["-I", str(controller.parent), "-I", str(Path(__file__).resolve().parents[2] / "runtime" / "include")]
    asm = ["clang", "-std=c99", "-O2", "-march=haswell", "-S", "-o", "-", *include]
    with_pragma = subprocess.run([*asm, str(controller)], capture_output=True, text=True, check=True).stdout
    assert "vfmadd" not in with_pragma
    bare = controller.with_name("bare.c")
    bare.write_text(controller.read_text().replace("#pragma STDC FP_CONTRACT OFF", ""))
    without = subprocess.run([*asm, str(bare)], capture_output=True, text=True, check=True).stdout
    assert "vfmadd" in without


def _guard(controller: Path) -> str:
    """The controller's FLT_EVAL_METHOD check, after float.h (compiled alone: a -m32 build
    may lack 32-bit libc headers, but float.h is the compiler's own)."""
    text = controller.read_text()
    start = text.index("#if !defined(FLT_EVAL_METHOD)")
    return "#include <float.h>\n" + text[start:text.index("#endif", start) + len("#endif")] + "\nint x;\n"


@pytest.mark.skipif(not shutil.which("gcc"), reason="needs gcc")
def test_an_x87_build_stops_at_the_error(controller: Path) -> None:
    def build(*flags: str) -> subprocess.CompletedProcess:
        return subprocess.run(["gcc", "-std=c99", *flags, "-x", "c", "-fsyntax-only", "-"],
                              input=_guard(controller), capture_output=True, text=True)
    assert build().returncode == 0
    x87 = build("-m32", "-mfpmath=387")
    if "unrecognized" in x87.stderr or "not supported" in x87.stderr:
        pytest.skip("this gcc does not target 32-bit x86")
    assert x87.returncode != 0
    assert "FLT_EVAL_METHOD == 0" in x87.stderr
