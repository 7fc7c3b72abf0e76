"""`reactc compile SPEC -o DIR`: the controller's files, written whole or not at all."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import EXIT_OK, EXIT_SPEC
from .common import compilation


def main(args: argparse.Namespace) -> int:
    comp = compilation(args)
    if not comp.ok:
        return EXIT_SPEC
    comp.write(Path(args.output))
    return EXIT_OK
