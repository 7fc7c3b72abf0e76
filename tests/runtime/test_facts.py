"""The facts C and Python share (reactc/facts.py, runtime/include/rt_facts.h, runtime/strict.mk):
the header is what the table generates, the C and the Python say the same, and no copy of a
fact is written anywhere else."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from reactc import facts
from reactc.compilation import Compilation, Options
from reactc.cnames import prefix_of
from reactc.driver import front_end
from reactc.interp import Interpreter, ParamError
from reactc.lower import lower

ROOT = Path(__file__).resolve().parents[2]
RUNTIME = ROOT / "runtime"


def test_the_header_is_what_the_table_generates():
    assert (ROOT / facts.HEADER_PATH).read_text() == facts.c_header(), \
        "runtime/include/rt_facts.h is stale: run python -m reactc.facts"
    done = subprocess.run([str(ROOT / ".venv" / "bin" / "python"), "-m", "reactc.facts", "--check"],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr


def test_the_int_bound_reads_as_its_c_text():
    assert float(facts.INT_VALUE_MAX_C) == facts.INT_VALUE_MAX
    assert facts.INT_VALUE_MAX < 2.0**63  # every integer double within it converts to int64_t


PROBE = r"""
#include "rt.h"
#include "rt_report.h"
#include "rt_value.h"
#include <stdio.h>

int main(void)
{
    static const char *const reserved[] = {RT_RESERVED_OUTCOMES};
    size_t i;
    printf("columns %s\n", RT_TRACE_FIXED_COLUMNS);
    printf("kinds %s %s %s\n", rt_kind_name(RT_BOOL), rt_kind_name(RT_INT), rt_kind_name(RT_REAL));
    printf("kind-numbers %d %d %d\n", (int)RT_BOOL, (int)RT_INT, (int)RT_REAL);
    printf("ok %d %s %s\n", RT_EXIT_HALT_OK, rt_report_outcome(RT_HALT_OK, 0), rt_report_halt(RT_HALT_OK));
    printf("error %d %s %s\n", RT_EXIT_HALT_ERROR, rt_report_outcome(RT_HALT_ERROR, 0),
           rt_report_halt(RT_HALT_ERROR));
    printf("fault %d %s %s\n", RT_EXIT_FAULT, rt_report_outcome(RT_FAULT, 0), rt_report_halt(RT_FAULT));
    printf("end %d %s %s\n", RT_EXIT_END, rt_report_outcome(RT_RUNNING, 1), rt_report_halt(RT_RUNNING));
    printf("usage %d stopped %d overrun %d\n", RT_EXIT_USAGE, RT_EXIT_STOPPED, RT_EXIT_OVERRUN);
    printf("reserved");
    for (i = 0; i < sizeof reserved / sizeof reserved[0]; i++)
        printf(" %s", reserved[i]);
    printf("\n");
    return 0;
}
"""


def test_the_runtime_says_what_the_table_says(runtime_build: Path, tmp_path: Path):
    """The runtime's own functions (rt_kind_name, rt_report_outcome, rt_report_halt), compiled
    strictly, against the Python table."""
    src = tmp_path / "probe.c"
    src.write_text(PROBE)
    exe = tmp_path / "probe"
    subprocess.run(["cc", *facts.strict_cflags(), f"-I{RUNTIME / 'include'}", str(src), f"-L{runtime_build}",
                    "-lreactc_rt", "-lm", "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.splitlines()
    e = facts.ENDING
    assert out == [
        f"columns {','.join(facts.TRACE_FIXED_COLUMNS)}",
        f"kinds {' '.join(facts.KINDS)}",
        "kind-numbers 0 1 2",
        *(f"{word} {e[n].exit} {e[n].outcome} {e[n].halt}"
          for word, n in (("ok", "HALT_OK"), ("error", "HALT_ERROR"), ("fault", "FAULT"), ("end", "END"))),
        f"usage {e['USAGE'].exit} stopped {e['STOPPED'].exit} overrun {e['OVERRUN'].exit}",
        f"reserved {' '.join(facts.RESERVED_OUTCOMES)}",
    ]


# --- no copies ---------------------------------------------------------------------------

def _sources(*patterns: str) -> list[Path]:
    return sorted(p for pattern in patterns for p in ROOT.glob(pattern)
                  if "build" not in p.relative_to(ROOT).parts[:2] and p.is_file())


C_SOURCES = ("runtime/**/*.c", "runtime/**/*.h", "runtime/**/*.cpp", "runtime/**/*.hpp", "templates/*")
# "fault" aside: it is also the language's word, the subspace a trace row names at a fault.
WORDS = sorted({o for e in facts.ENDINGS for o in (e.outcome, e.says) if o not in (None, "fault")}
               | {*facts.WORLD_OUTCOMES, facts.SUCCESS_OUTCOME, facts.FAILURE_OUTCOME})


@pytest.mark.parametrize("word", WORDS)
def test_no_c_source_spells_an_outcome_word(word: str):
    """The outcome and summary words are spelled in rt_facts.h alone (as a C string)."""
    pattern = re.compile(rf'"{re.escape(word)}"')
    found = [str(p.relative_to(ROOT)) for p in _sources(*C_SOURCES)
             if p.name != "rt_facts.h" and pattern.search(p.read_text(errors="replace"))]
    assert not found, f'"{word}" is written in {found}: use rt_facts.h'


def test_no_source_spells_the_trace_columns():
    columns = ",".join(facts.TRACE_FIXED_COLUMNS)
    in_c = [p for p in _sources(*C_SOURCES) if p.name != "rt_facts.h" and columns in p.read_text(errors="replace")]
    tuple_text = re.compile(r"""["']t["'],\s*["']task["'],\s*["']subspace["']""")
    in_py = [p for p in _sources("reactc/**/*.py") if p.name != "facts.py" and tuple_text.search(p.read_text())]
    assert not in_c and not in_py, f"the trace's columns are written again in {in_c + in_py}"


@pytest.mark.parametrize("word", sorted({*facts.GENERIC_OUTCOMES, facts.ENDING["OVERRUN"].outcome} - {"fault"}))
def test_no_python_module_spells_a_generic_outcome(word: str):
    pattern = re.compile(rf"""["']{re.escape(word)}["']""")
    found = [str(p.relative_to(ROOT)) for p in _sources("reactc/**/*.py")
             if p.name != "facts.py" and pattern.search(p.read_text())]
    assert not found, f"'{word}' is written in {found}: use reactc.facts"


def test_the_harness_numbers_the_kinds_as_the_runtime():
    hx = (RUNTIME / "embedded" / "hx.h").read_text()
    assert '#include "rt_facts.h"' in hx and "HX_REAL" not in hx and "HX_BOOL" not in hx


# --- the strict flags ------------------------------------------------------------------------

def test_the_strict_flags_are_strict():
    c, cxx = facts.strict_flags("RC_STRICT_CFLAGS"), facts.strict_flags("RC_STRICT_CXXFLAGS")
    assert {"-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Wshadow", "-Werror",
            "-ffp-contract=off"} <= set(c)
    assert {"-std=c++17", "-Werror", "-ffp-contract=off"} <= set(cxx)
    assert facts.strict_cflags() == c


@pytest.mark.parametrize("makefile", ["runtime/Makefile", "templates/Makefile", "examples/conveyor/Makefile"])
def test_every_makefile_includes_the_fragment(makefile: str):
    text = (ROOT / makefile).read_text()
    assert re.search(r"^include \S*strict\.mk$", text, re.M), f"{makefile} does not include strict.mk"
    assert "-Wconversion" not in text and "-std=c99 " not in text, f"{makefile} writes the flags again"


BUILD_FILES = ("**/Makefile", "**/*.mk", "reactc/**/*.py", "tests/**/*.py", "bench/**/*.py", "templates/*",
               "runtime/**/*.c", "runtime/**/*.cpp", "runtime/**/*.h")


def test_no_build_uses_fast_math():
    """-ffast-math (or -Ofast, or its parts) would let the compiler assume no NaN and reassociate:
    the checker's proofs and the fault tests would no longer hold for the binary."""
    banned = re.compile(r"-(ffast-math|Ofast|ffinite-math-only|fassociative-math|funsafe-math-optimizations)\b")
    here = Path(__file__).resolve()
    found = [str(p.relative_to(ROOT)) for p in _sources(*BUILD_FILES)
             if ".venv" not in p.parts and p != here and p.name != "strict.mk"
             and banned.search(p.read_text(errors="replace"))]
    assert not found, f"fast math in {found}"


def test_no_python_lists_the_strict_flags():
    """Python builds read runtime/strict.mk (facts.strict_cflags); a list of the flags is a copy."""
    listed = re.compile(r"""["']-Wconversion["']""")
    here = Path(__file__).resolve()
    found = [str(p.relative_to(ROOT)) for p in _sources("reactc/**/*.py", "tests/**/*.py", "bench/**/*.py")
             if p != here and listed.search(p.read_text())]
    assert not found, f"the strict flags are listed again in {found}"


def test_a_generated_build_uses_the_fragment(runtime_build: Path, tmp_path: Path):
    spec = tmp_path / "s.react"
    spec.write_text("controller s\nperiod 1 ms\neffector e\nreceptor r : real\n"
                    "task t { main reaction m { step { e = r * 2 + 1 } } }\n")
    fe = front_end(str(spec))
    Compilation(fe).write(tmp_path / "out")
    done = subprocess.run(["make", "-n", "-B", "-C", str(tmp_path / "out"), f"{prefix_of(fe.model.spec.name)}.o"],
                          capture_output=True, text=True, check=True)
    assert all(f in done.stdout.split() for f in facts.strict_cflags()), done.stdout


# --- which --set values a param takes -----------------------------------------------------------

PARAMS_SPEC = """controller p
period 1 ms
param b = false
param i = 0
param ir : int [0 .. 10] = 0
param x = 0.5
param xr : real [0 .. 1] = 0.5
effector e
receptor r : real
task t until time > 1 { main reaction m { repeat { e = r } } }
"""
VALUES = ["0", "1", "2", "-3", "0.5", "1e3", "9000000000000000000", "-9000000000000000000",
          "9000000000000000001", "9100000000000000000", "1e300", "-1e300", "nan", "inf", "-inf", "true"]


@pytest.mark.parametrize("real", ["double", "float"])
def test_a_param_takes_the_same_values_in_c_and_the_interpreter(runtime_build: Path, tmp_path: Path, real: str):
    spec = tmp_path / "p.react"
    spec.write_text(PARAMS_SPEC)
    fe = front_end(str(spec))
    assert fe.model is not None
    binary = Compilation(fe, Options(real=real)).build(tmp_path / "out")
    (tmp_path / "in.csv").write_text("t,r\n0,1\n")
    controller = lower(fe.model, str(spec), fe.source.text, real=real)
    differ = []
    for name in ("b", "i", "ir", "x", "xr"):
        for text in VALUES:
            done = subprocess.run([str(binary), "--backend", "replay", "--input", str(tmp_path / "in.csv"),
                                   "--set", f"{name}={text}"], capture_output=True, text=True)
            c_takes = done.returncode != facts.EXIT["USAGE"]
            try:
                Interpreter(controller).set_param(name, text)
                py_takes = True
            except ParamError:
                py_takes = False
            if c_takes != py_takes:
                differ.append(f"{name}={text}: C {'takes' if c_takes else 'refuses'} it, "
                              f"the interpreter {'takes' if py_takes else 'refuses'} it")
    assert not differ, "\n".join(differ)
