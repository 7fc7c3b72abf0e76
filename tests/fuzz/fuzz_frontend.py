"""Coverage-guided fuzzing of the front end with atheris (libFuzzer): every input is a
spec's bytes, read as UTF-8 (invalid bytes become U+FFFD, as reactc reads files), and run
through read, parse, check, lower and render (tests/fuzz/frontend.py). Any exception that
escapes is a bug; libFuzzer saves the input that raised it.

    python tests/fuzz/fuzz_frontend.py [CORPUS_DIR...] [libFuzzer flags, e.g. -max_total_time=60]

`make fuzz` runs it unbounded from tests/fuzz/corpus (FUZZ_TIME=seconds bounds it).
"""

from __future__ import annotations

import sys
from pathlib import Path

import atheris

sys.path.insert(0, str(Path(__file__).resolve().parent.parent.parent))
sys.setrecursionlimit(max(sys.getrecursionlimit(), 1000))

with atheris.instrument_imports(include=["reactc", "lark", "tests.fuzz"]):
    from tests.fuzz.frontend import run_front_end


def test_one_input(data: bytes) -> None:
    run_front_end(data.decode("utf-8", errors="replace"))


def main() -> None:
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
