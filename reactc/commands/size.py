"""`reactc size SPEC [--target T]`: text, rodata, RAM and stack of the controller's step."""

from __future__ import annotations

import argparse
import json
import tempfile
from dataclasses import asdict
from pathlib import Path

from ..errors import EXIT_OK, EXIT_SPEC
from ..embedded import size_table
from .common import compilation


def main(args: argparse.Namespace) -> int:
    comp = compilation(args, line_directives=False)
    if not comp.ok:
        return EXIT_SPEC
    with tempfile.TemporaryDirectory(prefix="reactc-size-") as tmp:
        sizes = comp.sizes(Path(tmp) / "c")
    print(json.dumps(asdict(sizes), indent=2) if args.json else size_table(sizes))
    return EXIT_OK
