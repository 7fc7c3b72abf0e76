"""bench/fmt_scale.py --quick still runs: it formats and checks its specs and prints its table."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_fmt_scale_quick() -> None:
    done = subprocess.run([sys.executable, str(ROOT / "bench" / "fmt_scale.py"), "--quick"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[1].split() == ["layout", "n", "fmt", "s", "check", "s", "fmt/check", "fmt", "us/stmt"]
    assert sum(line.startswith("one line: time per statement") for line in lines) == 1
    assert sum(line.startswith("lines: time per statement") for line in lines) == 1
