"""The box a falsification searches: the --vary KEY=LO:HI ranges, checked against the keys
the binary's --settings lists (as a sweep checks them), and the map between the box and the
unit cube [0, 1]^d the optimisers work in."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import UsageError
from ..sweep.plan import Key, check_key, check_range, parse_vary


@dataclass(frozen=True)
class Box:
    keys: tuple[Key, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]

    @property
    def names(self) -> list[str]:
        return [k.name for k in self.keys]

    @property
    def dim(self) -> int:
        return len(self.keys)

    def values(self, u: list[float]) -> list[float]:
        """The point of the box at u in the unit cube (clipped into it); an int or bool key
        rounded to an integer."""
        out = []
        for key, lo, hi, x in zip(self.keys, self.low, self.high, u):
            x = min(max(float(x), 0.0), 1.0)
            v = lo + (hi - lo) * x
            if key.kind in ("int", "bool"):
                v = float(min(max(round(v), math.ceil(lo)), math.floor(hi)))
            out.append(min(max(v, lo), hi))
        return out

    def texts(self, values: list[float]) -> list[str]:
        """The --set texts of a point: each value's shortest round trip."""
        return [k.text(v) for k, v in zip(self.keys, values)]

    def nominal(self) -> list[float]:
        """The world the scenario and --set give, clipped into the box: what a breaking
        error is measured from."""
        return [min(max(k.base, lo), hi) for k, lo, hi in zip(self.keys, self.low, self.high)]

    def distance(self, values: list[float]) -> float:
        """How far a point is from the nominal world: the largest, over the keys, of the
        error |v - nominal| as a fraction of the key's range (HI - LO), so that keys of
        different units weigh alike (docs/falsify.md)."""
        return max((abs(v - n) / (hi - lo) for v, n, lo, hi in zip(values, self.nominal(), self.low, self.high)),
                   default=0.0)


def _listing(keys: dict[str, Key]) -> str:
    names = [k.name for k in keys.values() if k.kind in ("real", "int", "bool")]
    return "the keys there are: " + ", ".join(names)


def make_box(keys: dict[str, Key], vary: list[str], world: str) -> Box:
    """The box of the --vary options; exit 2 (a UsageError) for a missing, empty or reversed
    range or an unknown key, with the keys there are."""
    if not vary:
        raise UsageError("falsify needs at least one --vary KEY=LO:HI, the box to search; " + _listing(keys))
    chosen: list[Key] = []
    lows, highs = [], []
    for text in vary:
        try:
            key, low, high = _side(keys, text, world, chosen)
        except UsageError as e:
            raise UsageError(f"{e}\n{_listing(keys)}") from None
        chosen.append(key)
        lows.append(low)
        highs.append(high)
    return Box(tuple(chosen), tuple(lows), tuple(highs))


def _side(keys: dict[str, Key], text: str, world: str, chosen: list[Key]) -> tuple[Key, float, float]:
    v = parse_vary(text)
    if v.n is not None:
        raise UsageError(f"--vary {text}: falsify searches a range KEY=LO:HI, not a grid of N points")
    key = check_key(v.key, keys, "--vary", world, command="the falsification")
    if v.key in (k.name for k in chosen):
        raise UsageError(f"--vary {v.key}: given twice")
    if not v.low < v.high:
        raise UsageError(f"--vary {text}: an empty box (LO equals HI); give LO < HI, or fix the key with --set")
    for end in (v.low, v.high):
        check_range(key, end, f"--vary {v.key}")
    return key, v.low, v.high
