"""`reactc graph SPEC -o F`: the task graph and a map of each partition (docs/pictures.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..driver import checked
from ..errors import EXIT_OK, EXIT_SPEC
from ..pictures.render import graph_files


def main(args: argparse.Namespace) -> int:
    """The task graph (DOT, or SVG/PNG through Graphviz's dot) and a map of each partition
    beside it. A spec whose partition is broken is still drawn, its gaps and overlaps in
    red, and the exit is 1 as for `check`."""
    fe = checked(args.spec, args.real)
    written, notes = graph_files(fe, Path(args.output), maps=not args.no_maps)
    for note in notes:
        print(note, file=sys.stderr)
    for path in written:
        print(f"wrote {path}")
    return EXIT_OK if fe.model is not None else EXIT_SPEC
