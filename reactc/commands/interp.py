"""`reactc interp SPEC --input F`: the reference interpreter on a replay input, its trace
written whole (or not at all) and its outcome said as `reactc run` says it."""

from __future__ import annotations

import argparse
import io
import sys
from .. import interp
from ..errors import EXIT_SPEC, UsageError
from ..files import write_whole
from ..run import outcome_line
from .common import compilation


def parse_sets(pairs: list[str] | None) -> dict[str, float | str]:
    """--set NAME=VALUE: a param's value as its text (the interpreter reads it by the param's
    kind, as the binary does), an init.COLUMN's as a number."""
    out: dict[str, float | str] = {}
    for kv in pairs or []:
        name, sep, value = kv.partition("=")
        try:
            if not sep or not name:
                raise ValueError
            out[name] = float(value) if name.startswith("init.") else value
        except ValueError:
            raise UsageError(f"--set {kv}: expected NAME=NUMBER") from None
    return out


def main(args: argparse.Namespace) -> int:
    comp = compilation(args)
    if not comp.ok:
        return EXIT_SPEC
    params = parse_sets(args.set)
    out = io.StringIO() if args.trace else None
    ended: dict = {}
    try:
        code = interp.run(comp.ir, args.input, out, params, summary=sys.stderr, report=ended)
    except (interp.InputError, interp.ParamError) as e:
        raise UsageError(str(e)) from None
    except OSError as e:
        raise UsageError(f"cannot read {args.input}: {e.strerror or e}") from None
    if out is not None:  # like the binary: the trace appears whole, or not at all
        write_whole(args.trace, out.getvalue())
    print(outcome_line(ended))  # as `reactc run` says it
    if args.trace:
        print(f"trace: {args.trace}")
    return code
