"""A long mutation campaign through the front end: N mutants of the seed specs (the mutator
of tests/fuzz/test_fuzz_frontend.py), counted by outcome; every failure is saved with its
traceback. Seeded: mutant k of a campaign is always the same text.

    python -m tests.fuzz.campaign [-n 100000] [-j 2] [--seed 0] [--out out/fuzz/campaign]
"""

from __future__ import annotations

import argparse
import multiprocessing
import random
import signal
import sys
import time
import traceback
from collections import Counter
from pathlib import Path

from tests.fuzz.frontend import run_front_end, seed_specs
from tests.fuzz.test_fuzz_frontend import mutate

SLOW_SECONDS = 20  # one mutant taking longer than this is reported, as a hang would be

_SEEDS: list[str] = []


def _init() -> None:
    _SEEDS.extend(p.read_text(errors="replace") for p in seed_specs())
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 1000))


def _alarm(signo, frame):
    raise TimeoutError(f"over {SLOW_SECONDS} s")


def mutant(seed: int, k: int) -> str:
    rng = random.Random(f"campaign-{seed}-{k}")
    return mutate(rng.choice(_SEEDS), rng)


def one(job: tuple[int, int]) -> tuple[int, str, str]:
    """(k, outcome, detail): outcome is valid, diagnosed, bug or slow."""
    seed, k = job
    text = mutant(seed, k)
    signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(SLOW_SECONDS)
    try:
        return k, ("valid" if run_front_end(text, f"mutant_{k}.react") else "diagnosed"), ""
    except TimeoutError:
        return k, "slow", text
    except (Exception, RecursionError) as e:  # noqa: BLE001 - every escape is a bug
        return k, "bug", f"{text}\n\x00{traceback.format_exc(limit=-6)}"
    finally:
        signal.alarm(0)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=100_000)
    ap.add_argument("-j", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="out/fuzz/campaign")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    counts: Counter[str] = Counter()
    start = time.time()
    with multiprocessing.Pool(a.j, initializer=_init) as pool:
        for k, outcome, detail in pool.imap_unordered(one, ((a.seed, k) for k in range(a.n)), chunksize=50):
            counts[outcome] += 1
            if detail:
                text, _, tb = detail.partition("\n\x00")
                (out / f"{outcome}_{k}.react").write_text(text, errors="surrogatepass")
                if tb:
                    (out / f"{outcome}_{k}.txt").write_text(tb)
            done = sum(counts.values())
            if done % 5000 == 0:
                print(f"{done} mutants, {dict(counts)}, {time.time() - start:.0f} s", flush=True)
    total = sum(counts.values())
    print(f"campaign seed {a.seed}: {total} mutants in {time.time() - start:.0f} s: "
          f"{counts['valid']} valid, {counts['diagnosed']} diagnosed, "
          f"{counts['bug']} internal errors, {counts['slow']} over {SLOW_SECONDS} s; failures in {out}")
    return 1 if counts["bug"] or counts["slow"] else 0


if __name__ == "__main__":
    sys.exit(main())
