"""What a sweep's episodes add up to: per point and spec, the counts of each outcome, the
success and impact rates with 95 % Wilson score intervals, the mean periods, and each
requirement's satisfaction rate (with its interval) and the quantiles of its robustness."""

from __future__ import annotations

import math
from collections import Counter
from statistics import NormalDist

from ..facts import ROBUSTNESS_PREFIX, VERDICT_PREFIX, VERDICTS

Z95 = NormalDist().inv_cdf(0.975)  # 1.959963984540054


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float] | None:
    """The Wilson score interval of a binomial proportion: (low, high), or None for n = 0.
    It stays inside [0, 1] and is not empty at 0 or n successes, where the normal
    approximation's is."""
    if n == 0:
        return None
    p = successes / n
    z2 = z * z
    denom = 1 + z2 / n
    center = (p + z2 / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return max(0.0, center - half), min(1.0, center + half)


def rate(count: int, n: int) -> dict:
    interval = wilson(count, n)
    return {"count": count, "rate": count / n if n else None,
            "low": interval[0] if interval else None, "high": interval[1] if interval else None}


def requirement_columns(rows: list[dict[str, str]]) -> list[str]:
    """The req.NAME, rob.NAME columns of result rows (of several specs: each once, in the
    order met)."""
    out: list[str] = []
    for row in rows:
        out += [c for c in row if c.startswith((VERDICT_PREFIX, ROBUSTNESS_PREFIX)) and c not in out]
    return out


# The robustness quantiles a summary gives, by name: the nearest rank (no interpolation, so
# that an inf or a tie stays what it was).
QUANTILES = {"min": 0.0, "p05": 0.05, "p25": 0.25, "median": 0.5, "p75": 0.75, "p95": 0.95, "max": 1.0}


def quantiles(values: list[float]) -> dict:
    """The QUANTILES of finite and infinite values (the JSON spelling of an infinity: "inf")."""
    xs = sorted(values)
    out: dict[str, object] = {}
    for name, q in QUANTILES.items():
        if not xs:
            out[name] = None
            continue
        v = xs[min(len(xs) - 1, max(0, math.ceil(q * len(xs)) - 1))]
        out[name] = v if math.isfinite(v) else ("inf" if v > 0 else "-inf")
    return out


def summarize_requirements(rows: list[dict[str, str]]) -> dict:
    """Each requirement's verdicts over the episodes (satisfied as a rate with its Wilson
    interval), and the quantiles of the runs' robustness (a fault's NaN left out)."""
    satisfied, violated, fault = VERDICTS
    out = {}
    for column in requirement_columns(rows):
        if not column.startswith(VERDICT_PREFIX):
            continue
        name = column[len(VERDICT_PREFIX):]
        mine = [r for r in rows if r.get(column)]
        verdicts = Counter(r[column] for r in mine)
        robust = [float(r[ROBUSTNESS_PREFIX + name]) for r in mine]
        out[name] = {"episodes": len(mine), "satisfied": rate(verdicts[satisfied], len(mine)),
                     "violated": verdicts[violated], "fault": verdicts[fault],
                     "robustness": quantiles([x for x in robust if not math.isnan(x)])}
    return out


def summarize_point(rows: list[dict[str, str]], success: frozenset[str]) -> dict:
    """One point of one spec, from its episodes.csv rows."""
    n = len(rows)
    outcomes = Counter(r["outcome"] for r in rows)
    ok = sum(outcomes[o] for o in success)
    impacts = sum(r["impact"] == "true" for r in rows)
    cycles = [int(r["cycles"]) for r in rows]
    out = {
        "episodes": n,
        "outcomes": dict(sorted(outcomes.items())),
        "success": rate(ok, n),
        "impact": rate(impacts, n),
        "mean_cycles": sum(cycles) / n if n else None,
    }
    requirements = summarize_requirements(rows)
    if requirements:
        out["requirements"] = requirements
    return out
