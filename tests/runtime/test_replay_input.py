"""The two replay readers accept exactly the same rows: one table of inputs, each run on the
controller binary (runtime/replay/replay.c) and on reactc.replay (the interpreter's reader),
with the same values, or the same error text at the same file:line (docs/replay-input.md)."""

from __future__ import annotations

import io
import math
import subprocess
from pathlib import Path

import pytest

from reactc import interp, replay
from reactc.cli import main
from reactc.driver import front_end
from reactc.lower import lower

# The module's fixtures build and run once: under xdist the module stays on one worker.
pytestmark = pytest.mark.xdist_group("test_replay_input")

ROOT = Path(__file__).resolve().parents[2]
SPEC = """\
controller rin
period 1 s
effector e
receptor b : bool
receptor x : real
task go until time >= 1000000 {
  main reaction M { repeat { e = x } }
}
"""
H = b"t,b,x\n"
LONG = 65536  # RT_REPLAY_LINE_MAX
NAN = float("nan")
INF = float("inf")


def ok(*xs: float) -> list[tuple[float, float]]:
    """Accepted: one row per value of x (b = 0)."""
    return [(0.0, x) for x in xs]


def bad(line: int, what: str) -> str:
    """Refused: the error text at <in>:line (<in> stands for the input's path)."""
    return f"<in>:{line}: {what}"


def nan_x(line: int, text: str) -> str:
    return bad(line, f"column 'x': '{text}' is not a number")


# (id, file body, expected: the rows read, or the error text)
CASES = [
    ("plain", H + b"0,0,1\n0,1,2.5\n", [(0.0, 1.0), (1.0, 2.5)]),
    ("header-only", H, []),
    ("trailing-space", H + b"0,0,1 \n", nan_x(2, "1 ")),
    ("leading-space", H + b"0,0, 1\n", nan_x(2, " 1")),
    ("quoted", H + b'0,0,"1"\n', nan_x(2, '"1"')),
    ("quoted-comma", H + b'0,0,"1,5"\n', bad(2, "row has 4 fields, the header has 3")),
    ("underscore", H + b"0,0,1_0\n", nan_x(2, "1_0")),
    ("hex", H + b"0,0,0x10\n", nan_x(2, "0x10")),
    ("infinity", H + b"0,0,infinity\n", nan_x(2, "infinity")),
    ("Inf", H + b"0,0,Inf\n", nan_x(2, "Inf")),
    ("NaN", H + b"0,0,NaN\n", nan_x(2, "NaN")),
    ("nan(1)", H + b"0,0,nan(1)\n", nan_x(2, "nan(1)")),
    ("+-nan", H + b"0,0,+-nan\n", nan_x(2, "+-nan")),
    ("nan", H + b"0,0,nan\n", ok(NAN)),
    ("-nan", H + b"0,0,-nan\n", ok(NAN)),  # glibc's printf of a negative NaN
    ("+nan", H + b"0,0,+nan\n", ok(NAN)),
    ("inf", H + b"0,0,inf\n0,0,+inf\n0,0,-inf\n", ok(INF, INF, -INF)),
    ("+1", H + b"0,0,+1\n", ok(1.0)),
    (".5", H + b"0,0,.5\n0,0,-.5\n", ok(0.5, -0.5)),
    ("5.", H + b"0,0,5.\n", nan_x(2, "5.")),
    ("dot", H + b"0,0,.\n", nan_x(2, ".")),
    ("1e5", H + b"0,0,1e5\n", ok(1e5)),
    ("1E-3", H + b"0,0,1E-3\n0,0,2.5e+2\n", ok(1e-3, 250.0)),
    ("1e", H + b"0,0,1e\n", nan_x(2, "1e")),
    ("e5", H + b"0,0,e5\n", nan_x(2, "e5")),
    ("-0", H + b"0,0,-0\n", ok(-0.0)),
    ("sign-only", H + b"0,0,-\n", nan_x(2, "-")),
    ("overflow", H + b"0,0,1e999\n0,0,-1e999\n0,0,1e-999\n", ok(INF, -INF, 0.0)),
    ("trace-digits", H + b"0,0,0.10000000000000001\n0,0,1.0000000000000001e-05\n",
     ok(0.1, 1e-05)),
    ("empty-field", H + b"0,0,\n", nan_x(2, "")),
    ("bool-column-first", H + b"0,x,y\n", bad(2, "column 'b': 'x' is not a number")),
    ("t-not-checked", H + b"zz,0,1\n", ok(1.0)),
    ("too-few", H + b"0,0,1\n0,0\n", bad(3, "row has 2 fields, the header has 3")),
    ("too-many", H + b"0,0,1,2\n", bad(2, "row has 4 fields, the header has 3")),
    ("spaces-only", H + b"  \n", bad(2, "row has 1 fields, the header has 3")),
    ("crlf", b"t,b,x\r\n0,0,1\r\n0,0,2\r\n", ok(1.0, 2.0)),
    ("lone-cr", H + b"0,0,1\r", nan_x(2, "1\\x0d")),
    ("cr-inside", H + b"0,0,1\r2\n", nan_x(2, "1\\x0d2")),
    ("no-final-newline", H + b"0,0,1\n0,0,2", ok(1.0, 2.0)),
    ("blank-in-middle", H + b"0,0,1\n\n0,0,2\n", bad(3, "blank line inside the trace")),
    ("blank-crlf-in-middle", b"t,b,x\r\n0,0,1\r\n\r\n0,0,2\r\n",
     bad(3, "blank line inside the trace")),
    ("blank-after-header", H + b"\n0,0,1\n", bad(2, "blank line inside the trace")),
    ("blank-at-end", H + b"0,0,1\n\n\n", ok(1.0)),
    ("empty-file", b"", bad(1, "no header line; expected a trace CSV")),
    ("blank-header", b"\nt,b,x\n", bad(1, "no header line; expected a trace CSV")),
    ("header-without-t", b"time,b,x\n0,0,1\n",
     bad(1, "the header has no 't' column; expected a trace CSV")),
    ("header-space-after-comma", b"t, b,x\n0,0,1\n",
     "replay input <in> has no column 'b' (its header has ' b': the columns are split at commas only, "
     "so no space may follow one)"),
    ("missing-column", b"t,b\n0,0\n", "replay input <in> has no column 'x'"),
    ("other-columns", b"t,note,x,b\n0,hi,3,1\n", [(1.0, 3.0)]),
    ("long-line-fits", H + b"0,0," + b"1" * (LONG - 4) + b"\n", ok(INF)),
    ("long-line-fits-crlf", H + b"0,0," + b"1" * (LONG - 4) + b"\r\n", ok(INF)),
    ("long-line-at-eof", H + b"0,0," + b"1" * (LONG - 4), ok(INF)),
    ("over-long-line", H + b"0,0," + b"1" * (LONG - 3) + b"\n",
     bad(2, "line longer than 65536 bytes")),
    ("over-long-line-cr", H + b"0,0," + b"1" * (LONG - 3) + b"\r\n",
     bad(2, "line longer than 65536 bytes")),
    ("over-long-line-at-eof", H + b"0,0," + b"1" * (LONG - 3),
     bad(2, "line longer than 65536 bytes")),
    ("very-long-line", H + b"0,0,1\n" + b"9" * (3 * LONG) + b"\n",
     bad(3, "line longer than 65536 bytes")),
    ("over-long-header", b"t,b,x," + b"y" * LONG + b"\n", bad(1, "line longer than 65536 bytes")),
    ("long-bad-field", H + b"0,0," + b"a" * 50 + b"\n", nan_x(2, "a" * 40 + "...")),
    ("non-utf8", H + b"0,0,\xff1\n", nan_x(2, "\\xff1")),
    ("utf8", H + "0,0,\u00bd\n".encode(), nan_x(2, "\\xc2\\xbd")),
    ("backslash", H + b"0,0,1\\n\n", nan_x(2, "1\\\\n")),
    ("nul-byte", H + b"0,0,1\x002\n", bad(2, "NUL byte in the line")),
    ("non-utf8-header", b"t,b,x,\xff\n0,0,1,0\n", ok(1.0)),
]


@pytest.fixture(scope="module")
def spec(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("rin") / "rin.react"
    path.write_text(SPEC)
    return path


@pytest.fixture(scope="module")
def binary(spec: Path, runtime_build: Path) -> Path:
    out = spec.parent / "build"
    assert main(["build", str(spec), "-o", str(out), "-q"]) == 0  # errors: in the setup's captured output
    return out / "rin"


@pytest.fixture(scope="module")
def controller(spec: Path):
    fe = front_end(str(spec))
    return lower(fe.model, str(spec), fe.source.text)


def same(a: float, b: float) -> bool:
    """Equal as the trace would print them: nan is nan, and -0 is not 0."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1, a) == math.copysign(1, b)


@pytest.mark.parametrize("body, expected", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_both_readers_agree(binary: Path, controller, tmp_path: Path, body: bytes,
                            expected: list[tuple[float, float]] | str) -> None:
    src = tmp_path / "in.csv"
    src.write_bytes(body)
    trace = tmp_path / "trace.csv"
    ran = subprocess.run([str(binary), "--backend", "replay", "--input", str(src),
                          "--trace", str(trace)], capture_output=True, timeout=30)
    stderr = ran.stderr.decode("ascii")  # error texts are plain ASCII whatever the input
    if isinstance(expected, str):
        message = expected.replace("<in>", str(src))
        with pytest.raises(replay.InputError) as caught:
            list(replay.read_replay(src, ["b", "x"]))
        assert str(caught.value) == message
        assert ran.returncode == 2
        assert stderr.startswith("rin: error: ") and stderr.endswith(f"{message}\n"), stderr
        assert not trace.exists()
        with pytest.raises(interp.InputError):  # the interpreter reads through it
            interp.run(controller, src, io.StringIO())
        return
    rows = list(replay.read_replay(src, ["b", "x"]))
    assert len(rows) == len(expected)
    for row, (b, x) in zip(rows, expected):
        assert same(row["b"], b) and same(row["x"], x), (row, b, x)
    assert ran.returncode != 2, stderr
    out = io.StringIO()
    assert interp.run(controller, src, out) == ran.returncode
    assert out.getvalue().encode() == trace.read_bytes()


def test_the_table_covers_every_number_form_the_docs_name() -> None:
    """docs/replay-input.md's examples of accepted and refused fields agree with reactc.replay."""
    doc = (ROOT / "docs" / "replay-input.md").read_text()
    accepted = doc.split("<!-- accepted -->")[1].split("<!-- /accepted -->")[0]
    refused = doc.split("<!-- refused -->")[1].split("<!-- /refused -->")[0]
    take = [w.strip("`") for w in accepted.split() if w.startswith("`")]
    refuse = [w.strip("`") for w in refused.split() if w.startswith("`")]
    assert len(take) > 8 and len(refuse) > 8
    assert all(replay.is_replay_number(w) for w in take), take
    assert not any(replay.is_replay_number(w.replace("␠", " ")) for w in refuse), refuse
