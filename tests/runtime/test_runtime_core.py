"""The runtime's platform-free core (runtime/README.md, "Layers"): the line
reader over a callback reads the same lines however its source splits the bytes, and the
bare-metal harness is a platform of the runtime: it reads and writes traces through the
runtime's one reader and writer, not copies of them."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from reactc import embedded
from reactc.facts import strict_cflags

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def lines_probe(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    exe = tmp_path_factory.mktemp("probe") / "lines_probe"
    subprocess.run(["cc", *strict_cflags(), "-O2", f"-I{ROOT / 'runtime' / 'include'}", str(HERE / "c" / "lines_probe.c"),
                    f"-L{runtime_build}", "-lreactc_rt", "-lm", "-o", str(exe)], check=True)
    return exe


CASES = {
    "plain": (b"a,b\n1,2\n3,4\n", 64, ["1:a,b", "2:1,2", "3:3,4", "end"]),
    "crlf and no last newline": (b"a\r\nb\r\nc", 64, ["1:a", "2:b", "3:c", "end"]),
    "blank lines": (b"a\n\n\nb\n", 64, ["1:a", "2:", "3:", "4:b", "end"]),
    "a lone cr stays": (b"a\rb\n\r", 64, ["1:a\rb", "2:\r", "end"]),
    "longest line": (b"x" * 8 + b"\n" + b"y" * 8 + b"\r\n", 8, ["1:" + "x" * 8, "2:" + "y" * 8, "end"]),
    "too long": (b"ok\n" + b"x" * 9 + b"\n", 8, ["1:ok", "error: in:2: line longer than 8 bytes"]),
    "too long with cr": (b"x" * 9 + b"\r\n", 8, ["error: in:1: line longer than 8 bytes"]),
    "nul byte": (b"a\nb\0c\n", 64, ["1:a", "error: in:2: NUL byte in the line"]),
    "empty": (b"", 64, ["end"]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_line_reader_reads_the_same_lines_in_any_chunks(lines_probe: Path, tmp_path: Path, case: str):
    data, line_max, expected = CASES[case]
    src = tmp_path / "in"
    src.write_bytes(data)
    for chunk in (1, 2, 3, 7, 65536):
        done = subprocess.run([str(lines_probe), str(src), str(chunk), str(line_max)], capture_output=True,
                              check=True)
        assert done.stdout.decode().split("\n")[:-1] == expected, f"chunks of {chunk}"


def test_the_harness_runs_the_runtime_s_reader_and_writer():
    """No second trace writer or reader in the harness: it links the runtime's core and calls it."""
    harness = (ROOT / "runtime" / "embedded" / "harness.c").read_text()
    for call in ("rt_trace_in_read_header", "rt_trace_in_row", "rt_trace_in_number", "rt_trace_put_header",
                 "rt_trace_put_row", "rt_out_flush"):
        assert re.search(rf"\b{call}\(", harness), f"the harness does not call {call}"
    assert not re.search(r"static\s+\w+\s+\*?(split|next_line|write_row|write_header)\(", harness)
    assert {"rt_io.c", "rt_trace_write.c", "rt_trace_read.c", "rt_value.c"} <= set(embedded.RUNTIME_CORE)
    for f in embedded.RUNTIME_CORE:  # the core is platform-free: no file system, no heap, no POSIX
        text = (ROOT / "runtime" / "src" / f).read_text()
        assert not re.search(r"\b(fopen|malloc|free|getpid|unistd\.h|FILE \*)", text), f


def test_the_host_replay_reads_through_the_core():
    replay = (ROOT / "runtime" / "replay" / "replay.c").read_text()
    assert "rt_trace_in_row(" in replay and "rt_trace_in_number(" in replay
    assert not re.search(r"static\s+\w+\s+\*?(split|next_line|show_field|check_time)\(", replay)
