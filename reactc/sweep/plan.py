"""What a sweep runs: the points (a grid of --vary values, or --sample draws), the episodes
of each point (--runs, each with its world seed and --jitter draws), and the rows of the
batch files. Everything here is a pure function of the options and --seed, so the same
command gives the same episodes whatever runs them.

Random draws come from BLAKE2b of (seed, purpose, indices): a uniform in [0, 1) from 53 of
its bits, a Gaussian through the inverse normal CDF of the standard library (pure Python,
the same on every machine and version), so no random generator's stream can change under
a sweep."""

from __future__ import annotations

import hashlib
import itertools
import math
import re
from dataclasses import dataclass, field
from statistics import NormalDist

from ..errors import UsageError

SEED_KEY = "sim.seed"
SEED_LIMIT = 2 ** 53  # sim.seed takes integers up to 2^53: every one is exact as a double
_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_KEY = r"[A-Za-z_][A-Za-z0-9_.\-]*"
_VARY = re.compile(rf"({_KEY})=({_NUMBER}):({_NUMBER})(?::(\d+))?")
_JITTER = re.compile(rf"({_KEY})=({_NUMBER})")


@dataclass(frozen=True)
class Key:
    """A name --set takes, as a sweep needs it: its kind and the range its values must lie in."""
    name: str
    kind: str                  # real, int or bool
    base: float                # its value when the sweep does not move it
    low: float = -math.inf
    high: float = math.inf
    is_param: bool = False

    def text(self, value: float) -> str:
        """value as the --set text the binary reads (shortest round trip; an integer kind
        as an integer)."""
        if self.kind in ("int", "bool"):
            return str(int(value))
        return repr(float(value)) if value != 0 else "0"


@dataclass(frozen=True)
class Vary:
    key: str
    low: float
    high: float
    n: int | None  # points of the grid; None: drawn uniformly by --sample

    def grid(self) -> list[float]:
        """N evenly spaced values from LO to HI, each rounded to 15 significant digits so
        that -0.02:0.02:21 gives 0.002, not 0.0020000000000000018 (both ends exact)."""
        assert self.n is not None
        if self.n == 1:
            return [self.low]
        step = (self.high - self.low) / (self.n - 1)
        inner = [float(f"{self.low + step * i:.15g}") for i in range(1, self.n - 1)]
        return [self.low, *inner, self.high]


@dataclass(frozen=True)
class Jitter:
    key: str
    sigma: float


@dataclass
class Plan:
    keys: dict[str, Key]
    varies: list[Vary]
    jitters: list[Jitter]
    sample: int | None
    runs: int
    seed: int
    points: list[dict[str, float]] = field(default_factory=list)

    @property
    def columns(self) -> list[str]:
        """The value columns of every episode: the varied keys, then the jittered ones."""
        out = [v.key for v in self.varies]
        out += [j.key for j in self.jitters if j.key not in out]
        return out

    @property
    def episodes(self) -> int:
        return len(self.points) * self.runs


def parse_vary(text: str) -> Vary:
    m = _VARY.fullmatch(text)
    if m is None:
        raise UsageError(f"--vary {text}: expected KEY=LO:HI:N (a grid of N points) or KEY=LO:HI "
                         "(with --sample N), e.g. calib.dx=-0.02:0.02:21")
    key, low, high, n = m.group(1), float(m.group(2)), float(m.group(3)), m.group(4)
    if not (math.isfinite(low) and math.isfinite(high)):
        raise UsageError(f"--vary {text}: LO and HI must be finite numbers")
    if low > high:
        raise UsageError(f"--vary {text}: LO {m.group(2)} is above HI {m.group(3)}")
    if n is None:
        return Vary(key, low, high, None)
    if int(n) < 1:
        raise UsageError(f"--vary {text}: N must be at least 1 (the number of grid points)")
    if int(n) == 1 and low != high:
        raise UsageError(f"--vary {text}: a grid of 1 point takes one value; write LO:LO:1, or N >= 2")
    return Vary(key, low, high, int(n))


def parse_jitter(text: str) -> Jitter:
    m = _JITTER.fullmatch(text)
    if m is None:
        raise UsageError(f"--jitter {text}: expected KEY=SIGMA, e.g. cylinder.y=0.002")
    sigma = float(m.group(2))
    if not (math.isfinite(sigma) and sigma > 0):
        raise UsageError(f"--jitter {text}: SIGMA must be a positive number")
    return Jitter(m.group(1), sigma)


def _hash_int(*parts: object) -> int:
    h = hashlib.blake2b(digest_size=8, person=b"reactc-sweep")
    h.update("\x1f".join(str(p) for p in parts).encode())
    return int.from_bytes(h.digest(), "big")


def uniform(*parts: object) -> float:
    """A uniform draw in (0, 1), fixed by parts."""
    return ((_hash_int(*parts) >> 11) + 0.5) / SEED_LIMIT


def episode_seed(seed: int, point: int, run: int) -> int:
    """The world seed of run `run` at point `point`: the same for every spec of the sweep."""
    return _hash_int(seed, "world", point, run) % SEED_LIMIT


_NORMAL = NormalDist()


def gaussian_in(key: Key, mean: float, sigma: float, *parts: object) -> float:
    """A Gaussian draw about mean, truncated to the key's range by drawing again (a value
    outside it would be refused by the binary); after 64 draws out of range, clamped."""
    for attempt in range(64):
        x = mean + sigma * _NORMAL.inv_cdf(uniform(*parts, attempt))
        if key.kind == "int":
            x = float(round(x))
        if key.low <= x <= key.high:
            return x
    return min(max(mean, key.low), key.high)


def check_key(name: str, keys: dict[str, Key], option: str, world: str = "the sim",
              command: str = "the sweep") -> Key:
    """The key --vary or --jitter names, checked: one the binary's --settings lists (else a
    did-you-mean and where the list is), and of a kind that can be varied. `command` names
    what sets the seed (the sweep, the falsification) in the error about sim.seed."""
    import difflib

    if name == SEED_KEY:
        raise UsageError(f"{option} {name}: {command} sets {SEED_KEY} of every episode from --seed")
    if name not in keys:
        near = difflib.get_close_matches(name, list(keys), n=3)
        hint = f" (did you mean {', '.join(near)}?)" if near else ""
        raise UsageError(f"{option} {name}: not a param of the spec nor a setting of {world}{hint}; "
                         "`reactc sweep --list-keys SPEC` lists them")
    key = keys[name]
    if key.kind not in ("real", "int", "bool"):
        raise UsageError(f"{option} {name}: a {key.kind} setting cannot be varied")
    return key


def check_range(key: Key, value: float, where: str) -> None:
    if not key.low <= value <= key.high:
        raise UsageError(f"{where}: {value:g} is outside {key.name}'s range [{key.low:g}, {key.high:g}]")
    if key.kind in ("int", "bool") and value != int(value):
        raise UsageError(f"{where}: {key.name} is {key.kind}; {value:g} is not an integer")


def make_plan(keys: dict[str, Key], vary: list[str], jitter: list[str], sample: int | None,
              runs: int, seed: int, world: str = "the sim") -> Plan:
    """Parse and check the options against the keys the specs and the world (`world` names it
    in errors) take."""
    if runs < 1:
        raise UsageError(f"--runs {runs}: must be at least 1")
    if not 0 <= seed < SEED_LIMIT:
        raise UsageError(f"--seed {seed}: must be an integer in [0, 2^53)")
    varies = [parse_vary(v) for v in vary]
    jitters = [parse_jitter(j) for j in jitter]
    seen: set[str] = set()
    for v in varies:
        key = check_key(v.key, keys, "--vary", world)
        if v.key in seen:
            raise UsageError(f"--vary {v.key}: given twice")
        seen.add(v.key)
        for end in (v.low, v.high):
            check_range(key, end, f"--vary {v.key}")
        if v.n is not None and key.kind in ("int", "bool"):
            for x in v.grid():
                check_range(key, x, f"--vary {v.key} (grid point)")
    jittered: set[str] = set()
    for j in jitters:
        check_key(j.key, keys, "--jitter", world)
        if j.key in jittered:
            raise UsageError(f"--jitter {j.key}: given twice")
        jittered.add(j.key)
    sampled = [v for v in varies if v.n is None]
    if sampled and sample is None:
        raise UsageError(f"--vary {sampled[0].key}={sampled[0].low:g}:{sampled[0].high:g} has no N: "
                         "give --sample N to draw N points uniformly, or KEY=LO:HI:N for a grid")
    if sample is not None:
        if sample < 1:
            raise UsageError(f"--sample {sample}: must be at least 1")
        if not sampled:
            raise UsageError("--sample N draws the --vary KEY=LO:HI ranges (without :N); none was given")
    plan = Plan(keys, varies, jitters, sample, runs, seed)
    plan.points = _points(plan)
    return plan


def _points(plan: Plan) -> list[dict[str, float]]:
    """Grid varies make a product, in the order given (the last varies fastest); each grid
    point takes --sample draws of the sampled ranges."""
    grid = [v for v in plan.varies if v.n is not None]
    points = []
    for combo in itertools.product(*(v.grid() for v in grid)):
        fixed = dict(zip((v.key for v in grid), combo))
        for _ in range(plan.sample or 1):
            point = {}
            for v in plan.varies:
                if v.n is not None:
                    point[v.key] = fixed[v.key]
                else:
                    x = v.low + (v.high - v.low) * uniform(plan.seed, "sample", len(points), v.key)
                    if plan.keys[v.key].kind in ("int", "bool"):
                        x = float(round(x))
                    point[v.key] = x
            points.append(point)
    return points


def episode_values(plan: Plan, point: int, run: int) -> dict[str, str]:
    """The --set texts of one episode: its point's values, the jitter draws, its seed."""
    values = dict(plan.points[point])
    out = {}
    for j in plan.jitters:
        key = plan.keys[j.key]
        mean = values.get(j.key, key.base)
        values[j.key] = gaussian_in(key, mean, j.sigma, plan.seed, "jitter", point, run, j.key)
    for name in plan.columns:
        out[name] = plan.keys[name].text(values[name])
    out[SEED_KEY] = str(episode_seed(plan.seed, point, run))
    return out
