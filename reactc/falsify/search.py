"""The search loop: each method in turn asks for a population, the population's episodes run
as one set of --batch jobs through the sweep's pool (every core, or every Dask worker), and
the method is told each point's aggregated robustness, until a counterexample is found, the
method gives up (CMA-ES out of restarts) or its --budget of episodes is spent.

The world seed of run r at history point i is the sweep's episode_seed(--seed, i, r): fixed
by the point's index in the history, never by timing, so the same command runs the same
episodes whatever --jobs or the scheduler. A search resumed from its history replays the
optimisers' asks and tells from the kept points (checking each point is the one asked) and
runs only what is new."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from typing import Callable

from ..errors import UsageError
from ..sweep.plan import SEED_KEY, episode_seed
from ..sweep.runner import Job, run_jobs
from . import methods
from .box import Box
from .objective import Aggregate, Requirement


@dataclass
class Point:
    """One point of the history: where, who asked, its episodes' rows and its robustness."""
    index: int
    method: str
    restart: int
    generation: int
    texts: list[str]               # the key values as --set texts
    robustness: float              # aggregated over its runs
    runs: list[float]              # each run's robustness
    outcomes: list[str]            # each run's outcome
    spent: int                     # the method's episodes up to and including this point
    phase: str = "search"          # search, or distance (--minimise-distance)

    @property
    def worst_run(self) -> int:
        return min(range(len(self.runs)), key=lambda r: (self.runs[r], r))


@dataclass
class Settings:
    seed: int
    budget: int
    runs: int
    population: int
    restarts: int
    batch_size: int
    max_pending: int


@dataclass
class Search:
    box: Box
    requirement: Requirement
    aggregate: Aggregate
    settings: Settings
    pool: object
    kept: dict[int, Point] = field(default_factory=dict)      # from a resumed history
    history: list[Point] = field(default_factory=list)
    on_population: Callable[[list[Point]], None] = lambda pts: None
    on_episodes: Callable[[int], None] = lambda n: None

    # ---- running points ---------------------------------------------------------------------

    def seeds(self, index: int) -> list[int]:
        return [episode_seed(self.settings.seed, index, r) for r in range(self.settings.runs)]

    def _run(self, first: int, points: list[list[str]]) -> list[list[dict]]:
        """The result rows of each point's runs (points numbered from `first`)."""
        names = [*self.box.names, SEED_KEY]
        episodes = [(p, r, [*texts, str(seed)]) for p, texts in enumerate(points)
                    for r, seed in enumerate(self.seeds(first + p))]
        size = self.settings.batch_size
        chunks = [episodes[i:i + size] for i in range(0, len(episodes), size)]
        jobs = [Job(0, b, "\n".join([",".join(names), *(",".join(v) for _, _, v in chunk)]) + "\n",
                    len(chunk)) for b, chunk in enumerate(chunks)]
        rows: list[list[dict]] = [[{} for _ in range(self.settings.runs)] for _ in points]
        where = {job.index: chunk for job, chunk in zip(jobs, chunks)}

        def done(job: Job, text: str) -> None:
            for (p, r, _), row in zip(where[job.index], csv.DictReader(io.StringIO(text))):
                rows[p][r] = row
            self.on_episodes(job.n_rows)

        run_jobs(self.pool, jobs, done, self.settings.max_pending)
        return rows

    def evaluate(self, method: str, restart: int, generation: int, unit: list[list[float]], spent: int,
                 phase: str = "search") -> list[Point]:
        """The points at `unit` (in the unit cube): kept ones read back, the others run. Each
        point's robustness aggregates its runs'."""
        texts = [self.box.texts(self.box.values(u)) for u in unit]
        first = len(self.history)
        new = [i for i in range(len(texts)) if first + i not in self.kept]
        for i in range(len(texts)):
            old = self.kept.get(first + i)
            if old is not None and (old.texts != texts[i] or old.method != method or old.phase != phase):
                raise UsageError(f"--resume: point {first + i} of the history is not the one this search asks "
                                 f"for ({', '.join(old.texts)} by {old.method}, now {', '.join(texts[i])} by "
                                 f"{method}); remove the output directory's .falsify to start again")
        ran = {}
        if new:
            # the kept points of a population always come before its new ones
            rows = self._run(first + new[0], [texts[i] for i in new])
            ran = dict(zip(new, rows))
        out = []
        for i, t in enumerate(texts):
            if i in ran:
                runs = [self.requirement.robustness(row) for row in ran[i]]
                outcomes = [row["outcome"] for row in ran[i]]
                point = Point(first + i, method, restart, generation, t, self.aggregate(runs), runs, outcomes,
                              spent + (i + 1) * self.settings.runs, phase)
            else:
                point = self.kept[first + i]
            self.history.append(point)
            out.append(point)
        self.on_population(out)
        return out

    # ---- one method's search -----------------------------------------------------------------

    def run_method(self, name: str) -> list[Point]:
        """Ask, run and tell until a point breaks the requirement, the method stops or its
        budget is spent; the method's points."""
        s = self.settings
        opt = methods.make(name, self.box.dim, s.seed, s.population, s.restarts)
        mine: list[Point] = []
        spent = 0
        while spent + s.runs <= s.budget:
            try:
                unit = opt.ask()
            except UsageError:
                raise
            except Exception as e:  # the library's own failure: a reactc error naming the method
                raise UsageError(f"--method {name}: the optimiser failed: {type(e).__name__}: {e}") from None
            if unit is None:
                break
            fits = (s.budget - spent) // s.runs
            whole = len(unit) <= fits
            pts = self.evaluate(name, opt.restart, opt.generation, unit[:fits], spent)
            mine += pts
            spent = pts[-1].spent
            if any(p.robustness < 0 for p in pts) or not whole:
                break
            try:
                opt.tell(unit, [_finite(p.robustness) for p in pts])
            except Exception as e:
                raise UsageError(f"--method {name}: the optimiser failed: {type(e).__name__}: {e}") from None
        return mine

    # ---- the closest counterexample ----------------------------------------------------------

    def closest(self, start: Point, rounds: int = 3) -> Point:
        """From a counterexample, the closest one to the nominal world this finds: a
        bracketing search along the segment from the nominal world to it (the whole error
        scaled down), then along each key in turn towards its nominal value (the others
        kept). Each round tries `population` points of the bracket at once and keeps the
        smallest breaking one, so a key's error is known to within (1/(population+1))^rounds
        of where that round started."""
        box = self.box
        nominal = box.nominal()
        best = [float(t) for t in box_values_of(box, start)]
        best_point = start
        n = self.settings.population
        spent = 0
        lines = [None, *range(box.dim)]  # None: all keys together
        for key in lines:
            lo, hi = 0.0, 1.0  # t = 0 at nominal (on this line), 1 at best
            origin = list(best)
            for _ in range(rounds):
                ts = [lo + (hi - lo) * (j + 1) / (n + 1) for j in range(n)]
                unit = []
                for t in ts:
                    v = [nominal[k] + t * (origin[k] - nominal[k]) if key is None or k == key else origin[k]
                         for k in range(box.dim)]
                    unit.append(to_unit(box, v))
                if spent + len(unit) * self.settings.runs > self.settings.budget:
                    return best_point
                pts = self.evaluate("distance", 0, 0, unit, spent, phase="distance")
                spent = pts[-1].spent
                breaking = [(t, p) for t, p in zip(ts, pts) if p.robustness < 0]
                if breaking:
                    t, p = breaking[0]
                    hi = t
                    lo = max([lo, *(u for u in ts if u < t)])
                    if box.distance(box_values_of(box, p)) <= box.distance(box_values_of(box, best_point)):
                        best_point = p
                else:
                    lo = ts[-1]
            best = box_values_of(box, best_point)
        return best_point


def _finite(x: float) -> float:
    """What an optimiser is told: an infinite robustness (a requirement never judged, a
    fault) as the largest finite double of its sign."""
    return x if math.isfinite(x) else math.copysign(1.7976931348623157e308, x)


def box_values_of(box: Box, point: Point) -> list[float]:
    return [float(t) for t in point.texts]


def to_unit(box: Box, values: list[float]) -> list[float]:
    return [(v - lo) / (hi - lo) for v, lo, hi in zip(values, box.low, box.high)]
