"""Semantics suite: hand-written cases in tests/semantics/*.case, each a spec, replay input
rows and the expected trace per period, written from docs/semantics.md ("One control period").
Every case runs on the C binary and on the reference interpreter; both must meet the
expectation, and their traces must be identical byte for byte.

A case file (clox style: input and expected output side by side):

    # what the case proves                      <- free comment lines
    == spec
    controller c ...                            <- the .react spec, verbatim
    == run
    exit 1                                      <- expected exit code of binary and interpreter
    stderr halt error: too far                  <- (optional) the binary's stderr contains this
    set n=2                                     <- (optional, repeatable) --set NAME=VALUE
    == periods
    a   b  | task subspace reaction step  e     <- receptor columns | expected trace columns
    0   1  | t1   C        R        1     50    # one row per period; `#` starts a comment
    0   0  | ~                                  <- this input row is never read (halted)

In the expected part `*` is "any value" and `-` the empty field. Numbers compare as
numbers (the trace prints %.17g), anything else as text. The input's `t` column is the
row index; it is not read by the controller.
"""

from __future__ import annotations

import io
import json
import math
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from reactc import interp
from reactc.build import make
from reactc.compilation import Compilation, Options
from reactc.driver import front_end
from reactc.lower import lower
from reactc.facts import strict_cflags

CASES = Path(__file__).parent
# Every case is built by one module fixture: under xdist the module stays on one worker.
pytestmark = pytest.mark.xdist_group("test_semantics")
NOT_READ = "~"
# The generated Makefile's flags at -O0, as the differential tests build: quicker to compile,
# and the strict-C tests prove -O2 warning-free; linked by gold where binutils has it (in two
# thirds of ld.bfd's time; every other build links with the default).
CFLAGS = " ".join([*strict_cflags(), "-O0"] + (["-fuse-ld=gold"] if shutil.which("ld.gold") else []))


@dataclass
class Case:
    name: str
    spec: str
    inputs: list[str]  # receptor column names
    columns: list[str]  # expected trace column names
    rows: list[tuple[list[str], list[str] | None]]  # (input tokens, expected tokens or None)
    exit: int
    stderr: list[str] = field(default_factory=list)
    sets: list[str] = field(default_factory=list)


def _strip(line: str) -> str:
    return line.split("#", 1)[0].strip()


def parse_case(path: Path) -> Case:
    sections: dict[str, list[str]] = {}
    current = None
    for line in path.read_text().splitlines():
        if line.startswith("== "):
            current = line[3:].strip()
            assert current not in sections, f"{path}: section '{current}' twice"
            sections[current] = []
        elif current is not None:
            sections[current].append(line)
    assert {"spec", "run", "periods"} <= sections.keys(), f"{path}: needs == spec, == run, == periods"
    exit_code, stderr, sets = None, [], []
    for line in sections["run"]:
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        key, _, value = line.partition(" ")
        if key == "exit":
            exit_code = int(value)
        elif key == "stderr":
            stderr.append(value.strip())
        elif key == "set":
            sets.append(value.strip())
        else:
            raise AssertionError(f"{path}: unknown run line '{line}'")
    assert exit_code is not None, f"{path}: no 'exit' line"
    lines = [_strip(x) for x in sections["periods"]]
    lines = [x for x in lines if x]
    head_in, _, head_out = lines[0].partition("|")
    inputs, columns = head_in.split(), head_out.split()
    rows = []
    for x in lines[1:]:
        left, bar, right = x.partition("|")
        assert bar, f"{path}: row without '|': {x}"
        got_in, got_out = left.split(), right.split()
        assert len(got_in) == len(inputs), f"{path}: row {x!r}: {len(got_in)} inputs"
        if got_out == [NOT_READ]:
            rows.append((got_in, None))
        else:
            assert len(got_out) == len(columns), f"{path}: row {x!r}: {len(got_out)} expected fields"
            rows.append((got_in, got_out))
    ran = [exp is not None for _, exp in rows]
    assert ran == sorted(ran, reverse=True), f"{path}: a row after a '~' row is expected to run"
    return Case(path.stem, "\n".join(sections["spec"]).strip() + "\n", inputs, columns, rows,
                exit_code, stderr, sets)


def case_paths() -> list[Path]:
    return sorted(CASES.glob("*.case"))


def _same(expected: str, got: str) -> bool:
    if expected == "*":
        return True
    if expected == "-":
        return got == ""
    try:
        e, g = float(expected), float(got)
    except ValueError:
        return expected == got
    return (math.isnan(e) and math.isnan(g)) or e == g


@dataclass
class Built:
    spec: Path
    binary: Path
    input: Path


def _build(case: Case, root: Path, real: str = "double") -> Built:
    d = root / case.name
    d.mkdir()
    spec = d / f"{case.name}.react"
    spec.write_text(case.spec)
    fe = front_end(str(spec))
    diags, model = fe.diags, fe.model
    assert model is not None, f"{case.name}: the spec does not check:\n{[str(x) for x in diags.items]}"
    comp = Compilation(fe, Options(real=real))
    comp.write(d / "out")
    binary = make(d / "out", comp.prefix, (f"CFLAGS={CFLAGS}",))
    inp = d / "input.csv"
    with inp.open("w") as f:
        f.write(",".join(["t"] + case.inputs) + "\n")
        for i, (values, _) in enumerate(case.rows):
            f.write(",".join([str(i)] + values) + "\n")
    return Built(spec, binary, inp)


@pytest.fixture(scope="module")
def built(tmp_path_factory, runtime_build) -> dict[str, Built]:
    """Every case's spec built once, two at a time (gcc is the slow part)."""
    root = tmp_path_factory.mktemp("semantics")
    cases = [parse_case(p) for p in case_paths()]
    with ThreadPoolExecutor(2) as pool:
        return dict(zip([c.name for c in cases], pool.map(lambda c: _build(c, root), cases)))


@pytest.fixture(scope="module")
def built_float(tmp_path_factory, runtime_build) -> dict[str, Built]:
    """Every case's spec built with --real float."""
    root = tmp_path_factory.mktemp("semantics-float")
    cases = [parse_case(p) for p in case_paths()]
    with ThreadPoolExecutor(2) as pool:
        return dict(zip([c.name for c in cases], pool.map(lambda c: _build(c, root, "float"), cases)))


def check_trace(case: Case, who: str, text: str) -> list[str]:
    """What is wrong with one trace, as messages naming the period and column."""
    lines = text.splitlines()
    if not lines:
        return [f"{who}: no trace written"]
    header = lines[0].split(",")
    missing = [c for c in case.columns if c not in header]
    if missing:
        return [f"{who}: trace has no column {missing}; header {header}"]
    index = [header.index(c) for c in case.columns]
    expected = [exp for _, exp in case.rows if exp is not None]
    got_rows = [x.split(",") for x in lines[1:]]
    problems = []
    for period, (exp, got) in enumerate(zip(expected, got_rows)):
        got_sel = [got[i] for i in index]
        bad = [f"{c}: expected {e!r}, got {g!r}" for c, e, g in zip(case.columns, exp, got_sel)
               if not _same(e, g)]
        if bad:
            problems.append(f"{who}: period {period}: " + "; ".join(bad))
    if len(got_rows) != len(expected):
        problems.append(f"{who}: {len(got_rows)} trace rows, expected {len(expected)}")
    return problems


@pytest.mark.parametrize("path", case_paths(), ids=lambda p: p.stem)
def test_case(path: Path, built: dict[str, Built]) -> None:
    case = parse_case(path)
    b = built[case.name]
    sets = [x for kv in case.sets for x in ("--set", kv)]
    trace_c = b.binary.parent / "trace.csv"
    report_c = b.binary.parent / "report.json"
    done = subprocess.run([str(b.binary), "--backend", "replay", "--input", str(b.input),
                           "--trace", str(trace_c), "--report", str(report_c), *sets],
                          capture_output=True, text=True, timeout=30)
    fe = front_end(str(b.spec))
    src, _, model = fe.source, fe.diags, fe.model
    controller = lower(model, str(b.spec), src.text)
    params = {}
    for kv in case.sets:
        name, _, value = kv.partition("=")
        params[name] = float(value)
    out = io.StringIO()
    ended: dict = {}
    code_py = interp.run(controller, b.input, out, params, report=ended)
    text_c = trace_c.read_text() if trace_c.exists() else ""

    failures = []
    for who, code, text in (("C binary", done.returncode, text_c), ("interpreter", code_py, out.getvalue())):
        failures += check_trace(case, who, text)
        if code != case.exit:
            failures.append(f"{who}: exit {code}, expected {case.exit}")
    for msg in case.stderr:
        if msg not in done.stderr:
            failures.append(f"C binary: stderr lacks {msg!r}: {done.stderr!r}")
    if report_c.exists():  # how it ended, as `reactc interp` and `reactc run` say it
        rep = json.loads(report_c.read_text())
        for key in ("outcome", "halt", "cycles", "message"):
            if rep.get(key) != ended.get(key):
                failures.append(f"report {key}: C binary {rep.get(key)!r}, interpreter {ended.get(key)!r}")
    else:
        failures.append("C binary: no report written")
    if text_c != out.getvalue():
        failures.append("the C and interpreter traces differ:\n--- C\n" + text_c + "--- interp\n" + out.getvalue())
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("path", case_paths(), ids=lambda p: p.stem)
def test_case_in_float(path: Path, built_float: dict[str, Built]) -> None:
    """--real float: the C controller computes in singles, and so does the interpreter; the
    two traces and exit codes are the same (the expected values are double's, so not
    compared here: a case of doubles beyond a float's range ends otherwise in float)."""
    case = parse_case(path)
    b = built_float[case.name]
    sets = [x for kv in case.sets for x in ("--set", kv)]
    trace_c = b.binary.parent / "trace.csv"
    done = subprocess.run([str(b.binary), "--backend", "replay", "--input", str(b.input),
                           "--trace", str(trace_c), *sets], capture_output=True, text=True, timeout=30)
    fe = front_end(str(b.spec))
    controller = lower(fe.model, str(b.spec), fe.source.text, real="float")
    params = {kv.partition("=")[0]: float(kv.partition("=")[2]) for kv in case.sets}
    out = io.StringIO()
    code_py = interp.run(controller, b.input, out, params)
    text_c = trace_c.read_text() if trace_c.exists() else ""
    assert (done.returncode, text_c) == (code_py, out.getvalue()), done.stderr


def test_cases_exist() -> None:
    assert len(case_paths()) >= 20
