"""Locate the grammar, templates and C runtime, installed in the wheel or in a checkout."""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

from . import __version__

_PACKAGE = Path(__file__).resolve().parent


@cache
def data_dir(name: str) -> Path:
    """The directory `name` (grammar, templates, runtime): wheel layout first, then checkout."""
    for candidate in (_PACKAGE / "_data" / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise AssertionError(f"reactc installation is broken: no '{name}' directory near {_PACKAGE}")


def cache_root() -> Path:
    """Where reactc keeps what it builds: $REACTC_CACHE, else $XDG_CACHE_HOME/reactc or
    ~/.cache/reactc, one directory per reactc version."""
    base = os.environ.get("REACTC_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "reactc")
    return Path(base) / __version__


def grammar_path() -> Path:
    return data_dir("grammar") / "react.lark"


def templates_dir() -> Path:
    return data_dir("templates")


def runtime_dir() -> Path:
    return data_dir("runtime")


def eigen_include() -> Path | None:
    """Eigen's include directory: the cmeel-eigen wheel, else a system Eigen, else None."""
    try:
        import cmeel  # type: ignore[import-not-found]

        prefix = Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix"
    except ImportError:
        prefix = None
    candidates = []
    if prefix is not None:
        candidates.append(prefix / "include" / "eigen3")
    import sysconfig

    candidates.append(Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "include" / "eigen3")
    candidates += [Path("/usr/include/eigen3"), Path("/usr/local/include/eigen3")]
    for c in candidates:
        if (c / "Eigen" / "Core").is_file():
            return c
    return None


if __name__ == "__main__":  # `python -m reactc.resources eigen`: how the Makefiles find Eigen
    import sys

    if sys.argv[1:] != ["eigen"]:
        sys.exit("usage: python -m reactc.resources eigen")
    found = eigen_include()
    if found is not None:
        print(found)
