"""The trace's number format: the runtime's fast "%.17g" (rt_value_format_real) prints every
double as C's printf does, byte for byte (the interpreter prints Python's "%.17g", which is
printf's): tests/interp and tests/semantics then compare whole traces of the two."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from reactc.facts import strict_cflags

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def probe(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    exe = tmp_path_factory.mktemp("printer") / "printer_probe"
    subprocess.run(["cc", *strict_cflags(), "-O2", f"-I{ROOT / 'runtime' / 'include'}",
                    str(HERE / "c" / "printer_probe.c"), f"-L{runtime_build}", "-lreactc_rt", "-lm", "-o", str(exe)],
                   check=True)
    return exe


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_fast_printer_prints_as_printf(probe: Path, seed: int):
    done = subprocess.run([str(probe), "300000", str(seed)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.endswith("differ 0\n"), done.stdout
