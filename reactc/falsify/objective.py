"""What a falsification minimises: the robustness of one requirement on an episode, read from
the episode's --batch result row (or a run's report), and its aggregate over the episodes of
one point (--runs-per-point, --aggregate).

Robustness is positive where the requirement holds, negative where it is violated. A world
rule (`no_impact`, `success`) is judged by the world as a yes or no, with no margin, so its
robustness is Boolean: +1 where it holds, -1 where it does not (docs/falsify.md says what
that means for the optimiser). A requirement of the spec (`require NAME: ...`) is measured by
its compiled monitor, whose rob.NAME column of the results is its quantitative robustness."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Callable

from ..errors import UsageError


def _impact(row: dict) -> bool:
    v = row.get("impact")
    return v is True or v == "true"


@dataclass(frozen=True)
class WorldRule:
    name: str
    says: str                       # what it requires, in words
    holds: Callable[[dict, frozenset], bool]   # (result row or report, success outcomes)


# The world's own outcome rules, by the name --require takes.
WORLD_RULES = {
    "no_impact": WorldRule("no_impact", "no jaw touches the object before it closes (the report's impact)",
                           lambda row, success: not _impact(row)),
    "success": WorldRule("success", "the episode ends in a success outcome (--success, default grasped)",
                         lambda row, success: row.get("outcome") in success),
}


@dataclass(frozen=True)
class Requirement:
    """The objective's requirement: a world rule (Boolean robustness) or a requirement of the
    spec, measured by its monitor (the rob.NAME column)."""
    name: str
    rule: WorldRule | None
    success: frozenset = frozenset({"grasped"})

    @property
    def boolean(self) -> bool:
        return self.rule is not None

    def robustness(self, row: dict) -> float:
        """One episode's robustness, from its result row (strings) or its report (JSON)."""
        if self.rule is not None:
            return 1.0 if self.rule.holds(row, self.success) else -1.0
        raise UsageError(f"--require {self.name}: the spec's requirements are not measured by this version")

    def verdict(self, row: dict) -> str:
        if self.rule is not None:
            return "satisfied" if self.rule.holds(row, self.success) else "violated"
        return "violated" if self.robustness(row) < 0 else "satisfied"


def parse_requirement(text: str, spec_requirements: list[str], success: frozenset) -> Requirement:
    """--require NAME (a world rule, or a requirement of the spec) or 'NAME: FORMULA'."""
    name = text.strip()
    if ":" in name:
        raise UsageError(f"--require {text}: a requirement given as 'NAME: FORMULA' needs reactc's requirements "
                         "on world signals, which this version does not have; name a world rule ("
                         + ", ".join(WORLD_RULES) + ") or a `require` of the spec")
    if name in WORLD_RULES:
        return Requirement(name, WORLD_RULES[name], success)
    if name in spec_requirements:
        return Requirement(name, None, success)
    known = [*WORLD_RULES, *spec_requirements]
    raise UsageError(f"--require {name}: not a world rule nor a requirement of the spec; the requirements "
                     f"there are: {', '.join(known)}")


_QUANTILE = re.compile(r"quantile:(0(?:\.\d+)?|1(?:\.0*)?|\.\d+)")


@dataclass(frozen=True)
class Aggregate:
    """How the R episodes of one point make its robustness: their min, their mean, or the
    q-quantile (nearest rank, so that no value is made up between two episodes)."""
    text: str

    def __call__(self, values: list[float]) -> float:
        xs = sorted(values)
        if self.text == "min":
            return xs[0]
        if self.text == "mean":
            return math.fsum(xs) / len(xs)
        q = float(self.text.split(":", 1)[1])
        return xs[min(len(xs) - 1, max(0, math.ceil(q * len(xs)) - 1))]


def parse_aggregate(text: str) -> Aggregate:
    if text in ("min", "mean") or _QUANTILE.fullmatch(text):
        return Aggregate(text)
    raise UsageError(f"--aggregate {text}: expected min, mean or quantile:Q with Q in [0, 1] (e.g. quantile:0.1)")
