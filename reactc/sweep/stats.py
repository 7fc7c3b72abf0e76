"""What a sweep's episodes add up to: per point and spec, the counts of each outcome, the
success and impact rates with 95 % Wilson score intervals, and the mean periods."""

from __future__ import annotations

import math
from collections import Counter
from statistics import NormalDist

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


def summarize_point(rows: list[dict[str, str]], success: frozenset[str]) -> dict:
    """One point of one spec, from its episodes.csv rows."""
    n = len(rows)
    outcomes = Counter(r["outcome"] for r in rows)
    ok = sum(outcomes[o] for o in success)
    impacts = sum(r["impact"] == "true" for r in rows)
    cycles = [int(r["cycles"]) for r in rows]
    return {
        "episodes": n,
        "outcomes": dict(sorted(outcomes.items())),
        "success": rate(ok, n),
        "impact": rate(impacts, n),
        "mean_cycles": sum(cycles) / n if n else None,
    }
