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


def mujoco_paths() -> tuple[Path, Path] | None:
    """MuJoCo's C headers and shared library, from the `reactc[mujoco]` extra (the
    mujoco-core wheel: mujoco/include/mujoco/mujoco.h and mujoco/libmujoco.so.*): (include
    dir, lib dir), or None when it is not installed. The package is located, never imported
    (its Python bindings are not needed to build or run the C backend)."""
    import importlib.util

    try:
        spec = importlib.util.find_spec("mujoco")
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    for location in spec.submodule_search_locations:
        pkg = Path(location)
        inc = pkg / "include"
        if (inc / "mujoco" / "mujoco.h").is_file() and any(pkg.glob("libmujoco.so*")):
            return inc, pkg
    return None


def mujoco_library(lib_dir: Path) -> Path | None:
    """The shared library in lib_dir to link (the wheel ships only the versioned file)."""
    found = sorted(lib_dir.glob("libmujoco.so*"))
    return found[0] if found else None


if __name__ == "__main__":  # `python -m reactc.resources eigen|mujoco`: how the Makefiles find them
    import sys

    if sys.argv[1:] == ["eigen"]:
        found = eigen_include()
        if found is not None:
            print(found)
    elif sys.argv[1:] == ["mujoco"]:  # two lines, include dir then lib dir, or nothing
        paths = mujoco_paths()
        if paths is not None:
            print(paths[0])
            print(paths[1])
    else:
        sys.exit("usage: python -m reactc.resources eigen|mujoco")
