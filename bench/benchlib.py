"""What several benches share (not a bench itself): the --quick grid of a sweep's options."""

from __future__ import annotations


def coarse(args: list[str], points: int = 2) -> list[str]:
    """A sweep's options with every `--vary KEY=LO:HI:N` grid cut to `points` points between
    the same ends (a --quick run sweeps the same keys and ranges, on fewer points)."""
    out = list(args)
    for i, prev in enumerate(args[:-1]):
        if prev == "--vary":
            key, _, grid = args[i + 1].partition("=")
            parts = grid.split(":")
            if len(parts) == 3 and int(parts[2]) > points:
                out[i + 1] = f"{key}={parts[0]}:{parts[1]}:{points}"
    return out
