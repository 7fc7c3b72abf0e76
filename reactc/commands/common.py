"""What the commands that compile share: the compilation options from their flags."""

from __future__ import annotations

import argparse

from ..compilation import Compilation, Options


def options(args: argparse.Namespace, **fixed: object) -> Options:
    """The Options the flags give (--real, --no-line, --standalone, --target), those a
    command does not take at their defaults; `fixed` sets some outright."""
    given = {"real": getattr(args, "real", "double"), "line_directives": not getattr(args, "no_line", False),
             "standalone": getattr(args, "standalone", False), "target": getattr(args, "target", "host")}
    return Options(**{**given, **fixed})  # type: ignore[arg-type]


def compilation(args: argparse.Namespace, path: str | None = None, **fixed: object) -> Compilation:
    """The spec (args.spec, or path) compiled with the flags' options, its diagnostics printed."""
    return Compilation.of(path if path is not None else args.spec, options(args, **fixed))
