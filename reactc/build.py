"""From a controller's files to its binary: make it (the runtime first, under a lock), and
the build cache that `reactc run` uses, keyed on everything that goes into a binary and
safe when several runs of the same spec start at once."""

from __future__ import annotations

import fcntl
import functools
import hashlib
import os
import shutil
import subprocess
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator, Sequence

from . import __version__
from .errors import UsageError
from .resources import cache_root, eigen_include, grammar_path, mujoco_paths, runtime_dir, templates_dir


def runtime_build_dir() -> Path:
    """Where the runtime libraries are built: beside the sources if writable, else the cache."""
    rt = runtime_dir()
    if os.access(rt, os.W_OK):
        return rt / "build"
    return cache_root() / "runtime"


@contextmanager
def locked(path: Path) -> Iterator[None]:
    """Hold an exclusive lock on the file `path` (created if missing) while in the block."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def make(out_dir: Path, name: str, make_args: tuple[str, ...] = ()) -> Path:
    """Build a compiled controller's binary: the runtime first, then the generated C. A
    failure in the first is the environment's; in the second, a bug of reactc's."""
    with locked(runtime_build_dir() / ".lock"):  # one runtime build at a time
        rt = subprocess.run(["make", "-s", "-C", str(out_dir), *make_args, "runtime"],
                            capture_output=True, text=True)
    if rt.returncode != 0:
        raise UsageError(f"building the runtime failed:\n{(rt.stdout + rt.stderr).strip()}")
    done = subprocess.run(["make", "-s", "-C", str(out_dir), *make_args, name], capture_output=True, text=True)
    if done.returncode != 0:
        raise UsageError("the generated C did not compile: this is a bug in reactc, please report it "
                         f"with the spec and this output\n{(done.stdout + done.stderr).strip()}")
    return out_dir / name


def cache_key(path: str, text: str, options: Sequence[str] = ()) -> str:
    """The build cache's name for the binary of the spec at path with this text, compiled
    with these options (`name=value` words, none for the defaults): it changes with
    anything that goes into the binary, reactc's own code and the runtime included."""
    h = hashlib.sha256()
    parts = [__version__, os.path.abspath(path), text, *options]
    for part in parts:
        h.update(part.encode("utf-8", errors="surrogatepass"))
        h.update(b"\0")
    for t in sorted(p for p in templates_dir().rglob("*") if p.is_file()):
        h.update(str(t.relative_to(templates_dir())).encode())
        h.update(t.read_bytes())
    h.update(_runtime_digest().encode())
    h.update(_compiler_digest().encode())
    # Where Eigen and MuJoCo are is in the generated Makefile: installing the reactc[mujoco]
    # extra (or removing it) is a new build, with the backend linked in (or left out).
    h.update(repr((eigen_include(), mujoco_paths())).encode())
    return h.hexdigest()[:16]


@functools.cache
def _compiler_digest() -> str:
    """reactc's own Python sources and its grammar, which parse and lower the spec and print
    the C: a change to either is a new build too, even at the same version (a checkout being
    worked on)."""
    pkg = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted(pkg.rglob("*.py")):
        h.update(str(f.relative_to(pkg)).encode())
        h.update(f.read_bytes())
    h.update(b"grammar\0")
    h.update(grammar_path().read_bytes())
    return h.hexdigest()


def _runtime_digest() -> str:
    """The runtime's sources, which a cached binary links: a change to them is a new build
    (else a binary built before would run with the old runtime)."""
    rt = runtime_dir()
    h = hashlib.sha256()
    for f in sorted(p for p in rt.rglob("*") if p.is_file() and p.suffix in (".c", ".h", ".cpp", ".hpp")
                    and not p.relative_to(rt).parts[0].startswith("build")):
        h.update(str(f.relative_to(rt)).encode())
        h.update(b"\0")
        h.update(f.read_bytes())
    h.update((rt / "Makefile").read_bytes())
    return h.hexdigest()


def cached_build(key: str, name: str, build_into: Callable[[Path], Path]) -> tuple[Path, bool]:
    """The binary `name` of the cache entry `key`, built there first by build_into(dir) if it
    is not: (path, whether it was built now). A warm cache is only read. A cold one is built
    in a private directory and renamed into place whole, under a lock, so parallel runs
    never see a half-built binary nor rebuild one that another has just finished."""
    root = cache_root() / "build"
    final = root / key
    if (final / name).is_file():
        return final / name, False
    with locked(root / f"{final.name}.lock"):
        if (final / name).is_file():
            return final / name, False
        stage = Path(tempfile.mkdtemp(prefix=f".{final.name}.", dir=root))
        try:
            build_into(stage)
            if final.exists():  # left by a build that died before this lock existed
                shutil.rmtree(final)
            os.replace(stage, final)
        finally:
            shutil.rmtree(stage, ignore_errors=True)
    return final / name, True
