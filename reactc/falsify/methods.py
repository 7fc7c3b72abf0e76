"""The optimisers a falsification asks for points: CMA-ES (the `cma` package), TPE (optuna's
ask-and-tell interface) and uniform random draws (numpy's seeded Generator). Each works in
the unit cube [0, 1]^d of the box, asks for a population at a time and is told the
population's robustness (lower is better: the search minimises it).

Each is a pure function of its seed and of what it is told: no clock, no global random
state (CMA-ES draws its Gaussians from its own Generator, its `randn` option), so a search
replayed from its history asks for the same points bit for bit. That is how a resumed
search gets the optimiser's state back."""

from __future__ import annotations

import math
import warnings

from ..errors import UsageError
from ..sweep.plan import uniform

METHODS = ("cmaes", "tpe", "random")


def method_seed(seed: int, method: str, restart: int = 0) -> int:
    """The seed of one method's generator (and of each CMA-ES restart), fixed by --seed."""
    return int(uniform(seed, "falsify", method, restart) * 2 ** 32)


def default_population(dim: int) -> int:
    """CMA-ES's own default population, 4 + floor(3 ln d), used by every method so that
    their batches are alike."""
    return 4 + int(3 * math.log(dim))


def _numpy():
    try:
        import numpy
    except ImportError:
        raise UsageError("falsify needs numpy: pip install 'reactc[falsify]'") from None
    return numpy


class Random:
    """Uniform draws from the box: the baseline every search is measured against."""
    name = "random"

    def __init__(self, dim: int, seed: int, population: int, restarts: int):
        self.dim, self.population = dim, population
        self.rng = _numpy().random.default_rng(method_seed(seed, self.name))
        self.restart = 0
        self.generation = 0

    def ask(self) -> list[list[float]] | None:
        return [list(map(float, row)) for row in self.rng.random((self.population, self.dim))]

    def tell(self, xs: list[list[float]], ys: list[float]) -> None:
        self.generation += 1


class CmaEs:
    """CMA-ES from the box's centre with step 0.3 (of the unit cube), bounded to the cube by
    cma's own boundary handling; when it stops (cma's termination criteria, a flat fitness
    among them) it restarts from a uniform random point with twice the population (IPOP),
    at most `restarts` times. cma refuses a 1-D problem, so a box of one key gets a second,
    unused coordinate."""
    name = "cmaes"
    SIGMA0 = 0.3

    def __init__(self, dim: int, seed: int, population: int, restarts: int):
        try:
            import cma
        except ImportError:
            raise UsageError("--method cmaes needs the cma package: pip install 'reactc[falsify]'") from None
        self.cma = cma
        self.np = _numpy()
        self.dim, self.seed, self.population, self.restarts = dim, seed, population, restarts
        self.restart = -1
        self.generation = 0
        self.es = None
        self.pending = None

    def _start(self) -> None:
        np = self.np
        self.restart += 1
        rng = np.random.default_rng(method_seed(self.seed, self.name, self.restart))
        n = max(self.dim, 2)
        x0 = [0.5] * n if self.restart == 0 else list(map(float, rng.random(n)))
        opts = {"bounds": [0.0, 1.0], "popsize": self.population * 2 ** self.restart, "seed": math.nan,
                "randn": lambda lam, dim: rng.standard_normal((lam, dim)), "verbose": -9, "verb_log": 0,
                "verb_disp": 0, "CMA_mirrors": 0}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es = self.cma.CMAEvolutionStrategy(x0, self.SIGMA0, opts)
        self.generation = 0

    def ask(self) -> list[list[float]] | None:
        if self.es is None or self.es.stop():
            if self.restart >= self.restarts:
                return None
            self._start()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.pending = self.es.ask()
        return [list(map(float, x[:self.dim])) for x in self.pending]

    def tell(self, xs: list[list[float]], ys: list[float]) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es.tell(self.pending, [float(y) for y in ys])
        self.generation += 1


class Tpe:
    """optuna's Tree-structured Parzen Estimator over the unit cube (multivariate, with the
    constant liar so that the points of one population differ), asked a population at a
    time. optuna draws from its own RandomState, seeded here."""
    name = "tpe"

    def __init__(self, dim: int, seed: int, population: int, restarts: int):
        try:
            import optuna
        except ImportError:
            raise UsageError("--method tpe needs optuna: pip install 'reactc[falsify]'") from None
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # multivariate and constant_liar are 'experimental'
            sampler = optuna.samplers.TPESampler(seed=method_seed(seed, self.name), multivariate=True,
                                                 constant_liar=True)
        self.study = optuna.create_study(direction="minimize", sampler=sampler)
        self.dist = {f"x{i}": optuna.distributions.FloatDistribution(0.0, 1.0) for i in range(dim)}
        self.dim, self.population = dim, population
        self.restart = 0
        self.generation = 0
        self.trials = []

    def ask(self) -> list[list[float]] | None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.trials = [self.study.ask(self.dist) for _ in range(self.population)]
        return [[float(t.params[f"x{i}"]) for i in range(self.dim)] for t in self.trials]

    def tell(self, xs: list[list[float]], ys: list[float]) -> None:
        for t, y in zip(self.trials, ys):
            self.study.tell(t, float(y))
        self.generation += 1


_CLASSES = {c.name: c for c in (CmaEs, Tpe, Random)}


def parse_methods(text: str) -> list[str]:
    names = [m.strip() for m in text.split(",") if m.strip()]
    if not names:
        raise UsageError(f"--method {text}: name one or more of {', '.join(METHODS)}")
    for m in names:
        if m not in METHODS:
            raise UsageError(f"--method {m}: not a method; the methods are {', '.join(METHODS)}")
    if len(set(names)) != len(names):
        raise UsageError(f"--method {text}: a method given twice")
    return names


def make(name: str, dim: int, seed: int, population: int, restarts: int):
    return _CLASSES[name](dim, seed, population, restarts)
