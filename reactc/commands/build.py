"""`reactc build SPEC -o DIR [--target T]`: compile, then make the host binary, or
cross-compile the step for a target (its object, and the harness image QEMU runs)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import EXIT_OK, EXIT_SPEC, UsageError
from .common import compilation


def main(args: argparse.Namespace) -> int:
    if args.target != "host" and args.standalone:
        raise UsageError(f"--standalone is for host builds: a {args.target} build is the controller's object "
                         "and the harness image, which need no runtime to move with them")
    comp = compilation(args)
    if not comp.ok:
        return EXIT_SPEC
    if args.target == "host":
        built = {"": comp.build(Path(args.output))}
    else:
        built = {f" ({args.target} {what})": path for what, path in comp.build_target(Path(args.output)).items()}
    if not args.quiet:
        for what, path in built.items():
            print(f"built {path}{what}")
    return EXIT_OK
