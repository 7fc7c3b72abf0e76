"""`reactc report SPEC -o F.html`: one self-contained page of the spec and a sim run of it."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..driver import checked
from ..pictures.report import write_report


def main(args: argparse.Namespace) -> int:
    code = write_report(checked(args.spec, args.real), Path(args.output), args.scenario, args.set or [])
    print(f"wrote {args.output}")
    return code
