"""Reentrancy: two instances of a generated controller, stepped interleaved on different
inputs, each behave exactly as when run alone (tests/codegen/c/two_instances.c)."""

from __future__ import annotations

import subprocess
from pathlib import Path

from reactc.compilation import Compilation
from reactc.facts import strict_cflags

HERE = Path(__file__).resolve().parent


def test_two_instances_do_not_interfere(tmp_path: Path) -> None:
    out = tmp_path / "reent"
    comp = Compilation.of(str(HERE / "reent.react"), report=False)
    assert comp.ok
    comp.write(out)
    exe = tmp_path / "two_instances"
    subprocess.run(["gcc", *strict_cflags(), "-O2",
                    f"-I{out}", str(HERE / "c" / "two_instances.c"), str(out / "reent.c"),
                    "-lm", "-o", str(exe)], check=True)
    done = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr
    # both runs reach `then halt ok` (status 1) after using the corrective reaction
    assert done.stdout.startswith("ok: 600 periods each")
    assert done.stdout.rstrip().endswith("final A status 1 B status 1")
