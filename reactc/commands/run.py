"""`reactc run SPEC`: build into the cache and run against a backend, then say how the run
ended; with --target, replay a trace through the step on the target under QEMU."""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from ..errors import EXIT_SPEC, UsageError
from ..embedded import run_qemu, target_sets
from ..facts import BY_EXIT, RAN
from ..run import Invocation, outcome_line, run_and_say
from ..targets import target
from .common import compilation

def main(args: argparse.Namespace) -> int:
    if args.target != "host":
        return on_target(args)
    inv = Invocation(backend=args.backend, model=args.model, scenario=args.scenario, input=args.input,
                     trace=args.trace, report=args.report, world=args.world, sets=tuple(args.set or ()))
    inv.check()
    comp = compilation(args)
    if not comp.ok:
        return EXIT_SPEC
    binary, built = comp.binary
    if built:
        print(f"reactc: compiled {args.spec} and built {binary}", file=sys.stderr)
    return run_and_say(binary, inv)


def on_target(args: argparse.Namespace) -> int:
    """The replay backend on the target's board under QEMU: the trace, and the instructions
    each step took."""
    if args.backend != "replay" or args.input is None:
        raise UsageError(f"--target {args.target} runs the replay backend: give --backend replay --input F.csv")
    for flag in ("scenario", "world", "report"):
        if getattr(args, flag) is not None:
            raise UsageError(f"--{flag} is not taken with --target (the target replays a trace)")
    if args.trace == "-":
        raise UsageError("--trace - is not taken with --target; name a file")
    comp = compilation(args, line_directives=False)
    if not comp.ok:
        return EXIT_SPEC
    t = target(args.target)
    with tempfile.TemporaryDirectory(prefix="reactc-target-") as tmp:
        built = comp.build_target(Path(tmp) / "c")
        if "elf" not in built:
            raise UsageError(f"no QEMU board is set up for {t.name}; run cortex-m4 or cortex-m3")
        run = run_qemu(t, built["elf"], Path(args.input), Path(args.trace) if args.trace else None,
                       target_sets(args.set or []))
    if run.stderr.strip():  # the harness's summary, as the host binary's on stderr
        print(run.stderr.strip(), file=sys.stderr)
    if run.code in RAN:  # in the host report's words
        print(f"{outcome_line({'outcome': BY_EXIT[run.code].outcome, 'cycles': len(run.instructions)})} "
              f"on {t.name} ({t.machine}, QEMU)")
        if run.instructions:
            worst, at = run.worst
            print(f"instructions per step: max {worst} (at period {at}), median {run.median:g}")
        if args.trace:
            print(f"trace: {args.trace}")
    return run.code
