"""Fixtures for the runtime tests: the echo test controller built against libreactc_rt."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from reactc.facts import strict_cflags

HERE = Path(__file__).resolve().parent
STRICT_C = [*strict_cflags(), "-O2"]


def build_echo(root: Path, lib_dir: Path, out: Path, extra: list[str] = (),
               compiler: str = "cc") -> Path:
    """Compile tests/runtime/c (echo controller + clock backend) and link it with lib_dir."""
    sources = [str(HERE / "c" / "echo.c"), str(HERE / "c" / "clock.c")]
    cmd = [compiler, *STRICT_C, *extra, f"-I{root / 'runtime' / 'include'}", *sources,
           f"-L{lib_dir}", "-lreactc_rt", "-lm", "-o", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.stderr.write(done.stdout + done.stderr)
        pytest.fail("building the echo test controller failed")
    return out


@pytest.fixture(scope="session")
def strict_c() -> list[str]:
    """The flags every C file of these tests compiles under."""
    return list(STRICT_C)


@pytest.fixture(scope="session")
def echo_builder():
    """build_echo itself, for tests that link against another runtime build."""
    return build_echo


@pytest.fixture(scope="session")
def echo_bin(repo_root: Path, runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The echo controller binary, linked against the default runtime build."""
    return build_echo(repo_root, runtime_build, tmp_path_factory.mktemp("echo") / "echo")
