"""Shared fixtures: the repository, the built C runtime, `reactc` run in this process, and
the --update-golden flag."""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import Callable, Mapping

import pytest
from filelock import FileLock
from hypothesis import settings

ROOT = Path(__file__).resolve().parent.parent

# Hypothesis draws the same examples on every run, so a CI failure reproduces as it is; explore
# with fresh random seeds by `pytest --hypothesis-profile=explore` (or REACTC_HYPOTHESIS=explore).
settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
settings.register_profile("explore", derandomize=False, print_blob=True)
settings.load_profile(os.environ.get("REACTC_HYPOTHESIS", "ci"))


@contextmanager
def shared_build(*build_dirs: Path):
    """Hold a file lock on each build directory of the checkout that several xdist workers
    may build at once: the first builds, the others wait and find it up to date. Locks are
    taken in sorted order, so two builds needing the same directories cannot deadlock."""
    with ExitStack() as stack:
        for d in sorted(set(build_dirs)):
            d.mkdir(parents=True, exist_ok=True)
            stack.enter_context(FileLock(d / ".pytest.lock"))
        yield


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--update-golden", action="store_true",
                     help="rewrite golden files from the current compiler output")
    parser.addoption("--many", action="store_true",
                     help="run the larger randomized suites (differential, fuzz), and ten times the "
                          "examples of the property tests that take hypothesis's default count")


# What a property test that leaves max_examples to the profile draws: hypothesis's default
# (100) in a plain run, ten times that with --many.
MANY_EXAMPLES = 1000


@pytest.hookimpl(trylast=True)  # after --hypothesis-profile has loaded its profile
def pytest_configure(config: pytest.Config) -> None:
    """With --many, the loaded profile with MANY_EXAMPLES, before the test modules (and their
    @settings) are imported."""
    if config.getoption("--many"):
        name = f"{settings.get_current_profile_name()}-many"
        settings.register_profile(name, parent=settings.default, max_examples=MANY_EXAMPLES)
        settings.load_profile(name)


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
def build_lock():
    """shared_build itself, for fixtures that build into the checkout (runtime, examples)."""
    return shared_build


@pytest.fixture(scope="session")
def runtime_build() -> Path:
    """Build the C runtime (idempotent, one xdist worker at a time) and return its build directory."""
    from reactc.resources import eigen_include

    eigen = eigen_include()
    build = ROOT / "runtime" / "build"
    cmd = ["make", "-s", "-C", str(ROOT / "runtime"), f"EIGEN_INC={eigen or ''}"]
    with shared_build(build):
        done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.stderr.write(done.stdout + done.stderr)
        pytest.fail("building the C runtime failed")
    return build


@pytest.fixture
def reactc(capfd: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
           ) -> Callable[..., subprocess.CompletedProcess]:
    """`reactc ARGS` as `python -m reactc ARGS` would run it, but in this process (no
    interpreter start-up, the imports already made): reactc(*args, cwd=, env=, input=) gives
    a CompletedProcess with the exit code and what went to stdout and stderr, the C
    binaries' output that `reactc run` starts included (file descriptors 1 and 2 are
    captured). env sets variables for the call only (a None value unsets one); input is
    the text on stdin. A test about the process itself (signals, the exit of the
    interpreter, what it imports, stdin read by a child) starts `python -m reactc`."""
    from reactc.cli import main

    def run(*args: object, cwd: Path | str | None = None, env: Mapping[str, str | None] | None = None,
            input: str | bytes | None = None) -> subprocess.CompletedProcess:
        argv = [str(a) for a in args]
        capfd.readouterr()  # what came before is not this call's
        with monkeypatch.context() as m:
            if cwd is not None:
                m.chdir(cwd)
            for name, value in (env or {}).items():
                if value is None:
                    m.delenv(name, raising=False)
                else:
                    m.setenv(name, value)
            if input is not None:
                data = input.encode() if isinstance(input, str) else input
                m.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"))
            kept = (os.getcwd(), signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM))
            code = main(argv)
            # what in-process running relies on: the command leaves the process as it found it
            assert (os.getcwd(), signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == kept, \
                f"reactc {' '.join(argv)} changed the working directory or a signal handler"
        out, err = capfd.readouterr()
        return subprocess.CompletedProcess(["reactc", *argv], code, out, err)

    return run


@pytest.fixture(scope="session")
def example_binary(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Callable[[Path], Path]:
    """example_binary(spec): the binary of a spec of the checkout, as `reactc build` makes
    it, built once per test session (per xdist worker) and shared by the modules that only
    run it; a test of `reactc build` itself, or one that makes in the directory, builds its
    own. Not reactc's build cache: a session's binaries are made fresh from this checkout,
    whatever a cache outside the test session holds."""
    from reactc.compilation import Compilation
    from reactc.diagnostics import render_all
    from reactc.driver import front_end

    built: dict[Path, Path] = {}

    def get(spec: Path) -> Path:
        if spec not in built:
            fe = front_end(str(spec))
            assert fe.model is not None, render_all(fe.source, fe.diags)
            out = tmp_path_factory.mktemp(spec.stem)
            built[spec] = Compilation(fe).build(out)
        return built[spec]

    return get
