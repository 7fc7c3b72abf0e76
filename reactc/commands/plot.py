"""`reactc plot TRACE -o F.png|F.svg`: a run drawn against time (docs/plot.md)."""

from __future__ import annotations

import argparse

from .. import plot
from ..errors import EXIT_OK


def main(args: argparse.Namespace) -> int:
    plot.plot(args.trace, args.output, report=args.report, world=args.world, spec=args.spec, only=args.only,
              window=args.time, real=args.real)
    if not args.quiet:
        print(f"plot: {args.output}")
    return EXIT_OK
