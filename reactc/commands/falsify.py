"""`reactc falsify SPEC --vary K=LO:HI ... --require NAME -o DIR`: the world in the box that
breaks the requirement, found by an optimiser (docs/falsify.md)."""

from __future__ import annotations

import argparse
import os

from .. import falsify


def main(args: argparse.Namespace) -> int:
    o = falsify.Options(spec=args.spec, scenario=args.scenario, sets=args.set or [], vary=args.vary or [],
                        require=args.require, method=args.method, budget=args.budget, runs=args.runs_per_point,
                        aggregate=args.aggregate, restarts=args.restarts, population=args.population,
                        seed=args.seed, jobs=args.jobs if args.jobs is not None else (os.cpu_count() or 1),
                        scheduler=args.scheduler, output=args.output, resume=args.resume,
                        minimise_distance=args.minimise_distance, success=tuple(args.success.split(",")),
                        batch_size=args.batch_size, backend=args.backend, model=args.model, real=args.real,
                        plot=not args.no_plot)
    return falsify.run(o)
