"""reactc falsify's methods against psy-taliro's, side by side, on the same objective, box,
budget and batch runner (docs/falsify.md, docs/results.md "Worst worlds").

    python bench/falsify.py [--problems corner,a,b] [--seeds N] [--budget N] [--jobs J] [--quick]

For each problem and method, over --seeds seeds (default 20), the episodes each search
needed to its first counterexample, their median (a search that found none counts as
more than the budget) and the success rate within the budget. reactc's methods are
`reactc falsify`'s own search (reactc.falsify: CMA-ES, TPE, uniform random, each asking
for a population at a time); psy-taliro's optimisers (UniformRandom and DualAnnealing, with
min_cost 0: they stop at the first negative robustness) evaluate one point at a time
through the same Search.evaluate, so the same episodes (world seeds from the seed and the
point's index) and the same robustness. psy-taliro is a bench dependency
(pip install psy-taliro); without it its rows say so and are skipped.

The problems (issue 22):
- corner: conveyor.react, nominal, calib.dx +-20 mm x calib.dy 0 .. 12.5 mm, no_impact: the
  known answer (it breaks only near dx = +-20 mm with dy >= 10 mm, a few per cent of the box);
- a: conveyor.react, nominal, dx +-40 mm, dy -15 .. +40 mm, calib.yaw +-0.1 rad,
  conveyor.ripple 0 .. 0.15, no_impact;
- b: refine/v3.react on noisy.toml, the same box, no_impact.
(c) the MuJoCo cell and (d) a requirement on the controller's own signals are not run:
--require takes world rules only in this version (see the last lines it prints).

--quick: 2 seeds, a budget of 40, problems corner and a (the suite's check that it runs).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reactc import falsify  # noqa: E402
from reactc.errors import UsageError  # noqa: E402

EX = ROOT / "examples" / "conveyor"
NOMINAL, NOISY = EX / "scenarios" / "nominal.toml", EX / "scenarios" / "noisy.toml"
BOX_A = ["calib.dx=-0.04:0.04", "calib.dy=-0.015:0.04", "calib.yaw=-0.1:0.1", "conveyor.ripple=0:0.15"]
PROBLEMS = {
    "corner": (EX / "conveyor.react", NOMINAL, ["calib.dx=-0.02:0.02", "calib.dy=0:0.0125"]),
    "a": (EX / "conveyor.react", NOMINAL, BOX_A),
    "b": (EX / "refine" / "v3.react", NOISY, BOX_A),
}
REACTC = ("cmaes", "tpe", "random")
TALIRO = ("psy-taliro UniformRandom", "psy-taliro DualAnnealing")


class _Spent(Exception):
    """The budget is spent: psy-taliro's optimiser is stopped here."""


def taliro_search(problem, options, pool, which: str) -> int | None:
    """psy-taliro's optimiser on the problem's objective: each sample one point of the unit
    cube, run through reactc's Search; the episodes to the first counterexample, or None."""
    from staliro.optimizers import DualAnnealing, Optimizer, UniformRandom
    from staliro.signals import Interval

    search = problem.search(options, pool)
    state = {"spent": 0, "found": None}

    class Objective:
        def eval_sample(self, sample) -> float:
            if state["found"] is not None or state["spent"] + options.runs > options.budget:
                raise _Spent
            point = search.evaluate(which, 0, 0, [[float(x) for x in sample[:]]], state["spent"])[0]
            state["spent"] = point.spent
            if point.robustness < 0:
                state["found"] = point.spent
            return point.robustness

        def eval_samples(self, samples):
            return [self.eval_sample(s) for s in samples]

    opt = UniformRandom(min_cost=0.0) if which.endswith("UniformRandom") else DualAnnealing(min_cost=0.0)
    params = Optimizer.Params(seed=options.seed, budget=options.budget // options.runs,
                              input_bounds=[Interval(0.0, 1.0)] * problem.box.dim)
    try:
        opt.optimize(Objective(), params)
    except _Spent:
        pass
    return state["found"]


def reactc_search(problem, options, pool, method: str) -> int | None:
    points = problem.search(options, pool).run_method(method)
    bad = [p for p in points if p.robustness < 0]
    return bad[0].spent if bad else None


def summarise(found: list[int | None], budget: int) -> tuple[str, str, float]:
    ok = [f for f in found if f is not None]
    key = sorted(f if f is not None else math.inf for f in found)
    med = statistics.median(key) if key else math.inf
    text = f"{med:g}" if math.isfinite(med) else f"> {budget}"
    return f"{len(ok)}/{len(found)}", text, med


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problems", default="corner,a,b")
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--budget", type=int, default=1000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    if args.quick:
        args.problems, args.seeds, args.budget = "corner,a", 2, 40
    try:
        import staliro  # noqa: F401
        taliro = True
    except ImportError:
        taliro = False
    print(f"falsify: episodes to the first counterexample, over {args.seeds} seeds, budget {args.budget} episodes")
    print(f"{'problem':<8} {'method':<26} {'found':>7} {'median':>8} {'mean':>8} {'s':>6}")
    medians: dict[tuple[str, str], float] = {}
    for name in args.problems.split(","):
        spec, scenario, box = PROBLEMS[name]
        base = falsify.Options(spec=str(spec), scenario=str(scenario), sets=[], vary=box, require="no_impact",
                               method=",".join(REACTC), budget=args.budget, jobs=args.jobs, output="-", plot=False)
        problem = falsify.problem(base)
        if problem is None:
            print(f"{name}: {spec} has errors")
            return 1
        pool = problem.pool(base)
        try:
            for method in (*REACTC, *TALIRO):
                if method in TALIRO and not taliro:
                    print(f"{name:<8} {method:<26} skipped: psy-taliro is not installed (pip install psy-taliro)")
                    continue
                started = time.perf_counter()
                found = []
                for seed in range(1, args.seeds + 1):
                    o = falsify.Options(**{**base.__dict__, "seed": seed})
                    run = taliro_search if method in TALIRO else reactc_search
                    found.append(run(problem, o, pool, method))
                rate, med, value = summarise(found, args.budget)
                medians[(name, method)] = value
                ok = [f for f in found if f is not None]
                mean = f"{statistics.fmean(ok):.1f}" if ok else "-"
                print(f"{name:<8} {method:<26} {rate:>7} {med:>8} {mean:>8} {time.perf_counter() - started:6.1f}",
                      flush=True)
        finally:
            pool.close()
    if "a" in args.problems.split(","):
        best = min(REACTC, key=lambda m: medians[("a", m)])
        b, r = medians[("a", best)], medians[("a", "random")]
        lines = [f"target (a): reactc's best method ({best}) median {b:g} <= 300: {'met' if b <= 300 else 'not met'}",
                 f"target (a): <= a third of uniform random's ({r:g}): {'met' if b <= r / 3 else 'not met'}"]
        tal = [medians[("a", m)] for m in TALIRO if ("a", m) in medians]
        if tal:
            lines.append(f"target (a): <= psy-taliro's best ({min(tal):g}): {'met' if b <= min(tal) else 'not met'}")
        else:
            lines.append("target (a): psy-taliro not run")
        print("\n".join(lines))
    print("(c) the MuJoCo cell and (d) a requirement on the controller's own signals: not run "
          "(--require takes the world rules no_impact and success only in this version)")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except UsageError as e:
        print(f"bench/falsify.py: {e}", file=sys.stderr)
        sys.exit(2)
