"""`reactc sweep SPEC... -o DIR`: many simulated episodes, rates with intervals (docs/sweep.md);
`--list-keys`: what --vary and --jitter can name."""

from __future__ import annotations

import argparse
import os

from .. import sweep
from ..compilation import Compilation, Options
from ..errors import EXIT_OK, EXIT_SPEC, UsageError
from ..run import Invocation


def main(args: argparse.Namespace) -> int:
    if args.list_keys:
        return list_keys(args)
    if args.output is None:
        raise UsageError("sweep needs -o DIR, the directory for episodes.csv, summary.json and sweep.png")
    o = sweep.Options(specs=args.specs, scenario=args.scenario, sets=args.set or [], vary=args.vary or [],
                      jitter=args.jitter or [], sample=args.sample, runs=args.runs, seed=args.seed,
                      jobs=args.jobs if args.jobs is not None else (os.cpu_count() or 1),
                      scheduler=args.scheduler, output=args.output, resume=args.resume, json=args.json,
                      success=args.success.split(","), plot=not args.no_plot, batch_size=args.batch_size,
                      backend=args.backend, model=args.model, real=args.real)
    return sweep.run(o)


def list_keys(args: argparse.Namespace) -> int:
    """What --vary and --jitter can name: the first spec's params and the world's keys (the
    sim's, or the mujoco backend's for its --model)."""
    comp = Compilation.of(args.specs[0], Options(real=args.real))
    if not comp.ok:
        return EXIT_SPEC
    inv = Invocation(backend=args.backend, model=args.model, scenario=args.scenario, sets=tuple(args.set or ()))
    inv.check_model()
    keys = sweep.collect_keys(comp, inv)
    width = max([24, *(len(k.name) for k in keys.values())])
    for k in keys.values():
        if k.kind == "string":
            continue
        where = "param" if k.is_param else args.backend
        print(f"{k.name:<{width}} {where:<6} {k.kind:<4} {k.base:<10g} [{k.low:g}, {k.high:g}]")
    return EXIT_OK
