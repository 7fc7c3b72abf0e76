"""`reactc check SPEC...`: the diagnostics of each spec, and `ok` for each without errors."""

from __future__ import annotations

import argparse

from ..driver import checked
from ..errors import EXIT_OK, EXIT_SPEC


def main(args: argparse.Namespace) -> int:
    status = EXIT_OK
    for path in args.specs:
        fe = checked(path, args.real)
        if fe.model is None:
            status = EXIT_SPEC
        elif not args.quiet:
            n_tasks, n_warn = len(fe.model.spec.tasks), len(fe.diags.warnings)
            parts = [f"{n_tasks} task{'s' if n_tasks != 1 else ''}"]
            if n_warn:
                parts.append(f"{n_warn} warning{'s' if n_warn != 1 else ''}")
            print(f"{path}: ok ({', '.join(parts)})")
    return status
