"""Shared fixtures: the repository, the built C runtime, and the --update-golden flag."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--update-golden", action="store_true",
                     help="rewrite golden files from the current compiler output")
    parser.addoption("--many", action="store_true",
                     help="run the larger randomized suites (differential, fuzz)")


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def update_golden(request: pytest.FixtureRequest) -> bool:
    return bool(request.config.getoption("--update-golden"))


@pytest.fixture(scope="session")
def many(request: pytest.FixtureRequest) -> bool:
    return bool(request.config.getoption("--many"))


@pytest.fixture(scope="session")
def runtime_build() -> Path:
    """Build the C runtime (idempotent) and return its build directory."""
    from reactc.resources import eigen_include

    eigen = eigen_include()
    cmd = ["make", "-s", "-C", str(ROOT / "runtime"), f"EIGEN_INC={eigen or ''}"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.stderr.write(done.stdout + done.stderr)
        pytest.fail("building the C runtime failed")
    return ROOT / "runtime" / "build"
