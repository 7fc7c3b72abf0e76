"""The embedded commands of `reactc` (docs/embedded.md): `build --target`, `size` and
`run --target`. They hook into cli.py's parser from here, so that cli.py itself only calls
add_commands: `build` and `run` keep their own code for the host."""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from dataclasses import asdict
from pathlib import Path

from .driver import EXIT_OK, EXIT_SPEC, UsageError
from .facts import BY_EXIT, RAN

# embedded.TARGETS' keys (not imported here: the parser is built on every reactc command)
TARGET_NAMES = ["host", "cortex-m4", "cortex-m3", "cortex-m0"]
TARGET_HELP = "host (default), cortex-m4, cortex-m3 or cortex-m0: cross-compile the step (docs/embedded.md)"


def add_commands(sub: argparse._SubParsersAction) -> None:
    """--target on build and run, and the size command."""
    from .cli import _real_flag

    build, run = sub.choices["build"], sub.choices["run"]
    build.add_argument("--target", default="host", choices=TARGET_NAMES, help=TARGET_HELP)
    build.set_defaults(func=_build_or_target(build.get_default("func")))
    run.add_argument("--target", default="host", choices=TARGET_NAMES,
                     help="run the step on a target under QEMU (cortex-m4, cortex-m3; --backend replay)")
    run.set_defaults(func=_run_or_target(run.get_default("func")))

    s = sub.add_parser("size", help="text, rodata, RAM and stack of the controller's step, per function",
                       description="Compile the controller at -Os for a target and print, per function "
                       "and in total, text and rodata; the RAM of the state, inputs and outputs; the "
                       "stack on the step's worst path (-fstack-usage, -fcallgraph-info).")
    s.add_argument("spec", metavar="SPEC")
    s.add_argument("--target", default="host", choices=TARGET_NAMES, help=TARGET_HELP)
    s.add_argument("--json", action="store_true", help="print the figures as JSON")
    _real_flag(s)
    s.set_defaults(func=cmd_size)


def _build_or_target(host):
    def cmd(args: argparse.Namespace) -> int:
        if args.target == "host":
            return host(args)
        return cmd_build_target(args)
    return cmd


def _run_or_target(host):
    def cmd(args: argparse.Namespace) -> int:
        if args.target == "host":
            return host(args)
        return cmd_run_target(args)
    return cmd


def _front_end(path: str, real: str):
    from .cli import _checked

    return _checked(path, real)


def cmd_build_target(args: argparse.Namespace) -> int:
    from .embedded import build_target

    if args.standalone:
        raise UsageError(f"--standalone is for host builds: a {args.target} build is the controller's object "
                         "and the harness image, which need no runtime to move with them")
    fe = _front_end(args.spec, args.real)
    if fe.model is None:
        return EXIT_SPEC
    built = build_target(fe, Path(args.output), args.target, not args.no_line, args.real)
    if not args.quiet:
        for what, path in built.items():
            print(f"built {path} ({args.target} {what})")
    return EXIT_OK


def cmd_size(args: argparse.Namespace) -> int:
    from .embedded import size_spec, size_table

    fe = _front_end(args.spec, args.real)
    if fe.model is None:
        return EXIT_SPEC
    with tempfile.TemporaryDirectory(prefix="reactc-size-") as tmp:
        sizes = size_spec(fe, args.target, Path(tmp) / "c", args.real)
    print(json.dumps(asdict(sizes), indent=2) if args.json else size_table(sizes))
    return EXIT_OK


def target_sets(sets: list[str] | None) -> list[str]:
    """--set flags as the harness takes them: init.EFFECTOR=V as is, a param as set.NAME=V."""
    out = []
    for kv in sets or []:
        name, sep, value = kv.partition("=")
        if not sep or not name:
            raise UsageError(f"--set {kv}: expected NAME=VALUE")
        value = {"true": "1", "false": "0"}.get(value, value)
        out.append(f"{name}={value}" if name.startswith("init.") else f"set.{name}={value}")
    return out


def cmd_run_target(args: argparse.Namespace) -> int:
    from .embedded import build_target, run_qemu, target

    if args.backend != "replay" or args.input is None:
        raise UsageError(f"--target {args.target} runs the replay backend: give --backend replay --input F.csv")
    for flag in ("scenario", "world", "report"):
        if getattr(args, flag) is not None:
            raise UsageError(f"--{flag} is not taken with --target (the target replays a trace)")
    if args.trace == "-":
        raise UsageError("--trace - is not taken with --target; name a file")
    fe = _front_end(args.spec, args.real)
    if fe.model is None:
        return EXIT_SPEC
    t = target(args.target)
    with tempfile.TemporaryDirectory(prefix="reactc-target-") as tmp:
        built = build_target(fe, Path(tmp) / "c", t.name, False, args.real)
        if "elf" not in built:
            raise UsageError(f"no QEMU board is set up for {t.name}; run cortex-m4 or cortex-m3")
        run = run_qemu(t, built["elf"], Path(args.input), Path(args.trace) if args.trace else None,
                       target_sets(args.set))
    if run.stderr.strip():  # the harness's summary, as the host binary's on stderr
        print(run.stderr.strip(), file=sys.stderr)
    if run.code in RAN:  # in the host report's words
        n = len(run.instructions)
        print(f"outcome: {BY_EXIT[run.code].outcome}, {n} period{'' if n == 1 else 's'} on {t.name} "
              f"({t.machine}, QEMU)")
        if run.instructions:
            worst, at = run.worst
            print(f"instructions per step: max {worst} (at period {at}), median {run.median:g}")
        if args.trace:
            print(f"trace: {args.trace}")
    return run.code
