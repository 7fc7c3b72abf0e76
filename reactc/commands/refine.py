"""`reactc refine OLD NEW [--c]`: prove that NEW's partitions refine OLD's (docs/refinement.md)."""

from __future__ import annotations

import argparse
import sys

from ..checks.refine import mapping_text, refine
from ..compilation import Compilation, Options
from ..diagnostics import Diagnostics, render_all
from ..driver import checked
from ..errors import EXIT_OK, EXIT_SPEC, UsageError
from ..refinement import ir_changes, structure_changes


def main(args: argparse.Namespace) -> int:
    """Exit 0 when NEW refines OLD, 1 when it does not, 2 for usage (a spec with errors)."""
    old, new = checked(args.old, args.real), checked(args.new, args.real)
    if old.model is None or new.model is None:
        raise UsageError("refine compares two specs that check; fix the errors above first")
    diags = Diagnostics()
    verdicts = refine(old.model, new.model, args.old, diags)
    if not verdicts:
        raise UsageError(f"{args.old} and {args.new} have no task with a partition in common")
    if diags.items:
        print(render_all(new.source, diags), file=sys.stderr)
    for v in verdicts:
        print(mapping_text(v) if v.refines else f"{v.task}: does not refine")
    for line in structure_changes(old.model, new.model, old.source.text, new.source.text):
        print(f"changed: {line}")
    if args.c:
        options = Options(real=args.real)
        other = ir_changes(Compilation(old, options).ir, Compilation(new, options).ir)
        if not other:
            print("C: the new controller differs from the old only by new case labels, new reaction "
                  "functions and their enum entries")
        else:
            print("C: the new controller also changes:")
            for line in other:
                print(f"  {line}")
    return EXIT_OK if all(v.refines for v in verdicts) else EXIT_SPEC
