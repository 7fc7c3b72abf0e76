"""The `reactc` command: check, compile, build and run specs (exit 0 ok, 1 spec errors, 2 usage)."""

from __future__ import annotations

import argparse
import os
import sys

from . import __version__
from .checks import check
from .checks.model import Model
from .diagnostics import Diagnostics, render_all
from .parser import parse
from .source import Source

EXIT_OK, EXIT_SPEC, EXIT_USAGE = 0, 1, 2


class UsageError(Exception):
    """A problem with how reactc was called or with its environment (exit 2)."""


def front_end(path: str) -> tuple[Source, Diagnostics, Model | None]:
    """Read, parse and check one spec. Raises UsageError if the file cannot be read."""
    try:
        source = Source.read(path)
    except OSError as e:
        raise UsageError(f"cannot read {path}: {e.strerror or e}") from None
    diags = Diagnostics()
    spec = parse(source, diags)
    model = check(spec, diags) if spec is not None else None
    return source, diags, model


def report(source: Source, diags: Diagnostics) -> None:
    if diags.items:
        print(render_all(source, diags), file=sys.stderr)


def cmd_check(args: argparse.Namespace) -> int:
    status = EXIT_OK
    for path in args.specs:
        source, diags, model = front_end(path)
        report(source, diags)
        if model is None:
            status = EXIT_SPEC
        elif not args.quiet:
            n_tasks, n_warn = len(model.spec.tasks), len(diags.warnings)
            parts = [f"{n_tasks} task{'s' if n_tasks != 1 else ''}"]
            if n_warn:
                parts.append(f"{n_warn} warning{'s' if n_warn != 1 else ''}")
            print(f"{path}: ok ({', '.join(parts)})")
    return status


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="reactc", description="Compile reaction specs to C controllers.")
    p.add_argument("--version", action="version", version=f"reactc {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    c = sub.add_parser("check", help="check specs and print diagnostics")
    c.add_argument("specs", nargs="+", metavar="SPEC")
    c.add_argument("-q", "--quiet", action="store_true", help="print only diagnostics")
    c.set_defaults(func=cmd_check)
    from . import commands  # the compile/build/run commands live beside the emitter

    commands.add_commands(sub)
    return p




def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse already printed the usage message
        return EXIT_OK if e.code == 0 else EXIT_USAGE
    if getattr(args, "func", None) is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        return args.func(args)
    except UsageError as e:
        print(f"reactc: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130
    except Exception as e:  # noqa: BLE001 - a compiler bug: say so, in one paragraph
        if os.environ.get("REACTC_TRACEBACK"):
            raise
        print(f"reactc: internal error: {type(e).__name__}: {e}\n"
              "This is a bug in reactc, not in your spec. Please report it with the spec; "
              "REACTC_TRACEBACK=1 shows where it happened.", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
