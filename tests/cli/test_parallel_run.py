"""Eight `reactc run` of one spec at once, on a cold cache and then a warm one: all succeed,
one builds, the others wait for it and then only read, and nothing is left half-made."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SPEC = "examples/conveyor/conveyor.react"
SCENARIO = "examples/conveyor/scenarios/nominal.toml"
N = 8


def run_all(tmp: Path, cache: Path, tag: str) -> list[tuple[int, str, dict]]:
    env = dict(os.environ, REACTC_CACHE=str(cache))
    procs = []
    for i in range(N):
        report = tmp / f"{tag}_{i}.json"
        procs.append((report, subprocess.Popen(
            [sys.executable, "-m", "reactc", "run", SPEC, "--scenario", SCENARIO, "--report", str(report)],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
    results = []
    for report, p in procs:
        _, err = p.communicate(timeout=300)
        data = json.loads(report.read_text()) if report.exists() else {}
        results.append((p.returncode, err, data))
    return results


def cache_files(cache: Path) -> list[Path]:
    return sorted(p for p in cache.rglob("*"))


def test_eight_parallel_runs_build_once_then_only_read(runtime_build: Path, tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    cold = run_all(tmp_path, cache, "cold")
    for code, err, data in cold:
        assert code == 0, err
        assert data.get("outcome") == "grasped", err
    assert sum("reactc: compiled" in err for _, err, _ in cold) == 1, [e for _, e, _ in cold]
    leftovers = [p for p in cache_files(cache)
                 if ".tmp" in p.name or p.name.startswith(".") or p.name.startswith("reactc-report")]
    assert not leftovers, leftovers
    binaries = [p for p in cache_files(cache) if p.name == "conveyor_grasp"]
    assert len(binaries) == 1, binaries
    mtime = binaries[0].stat().st_mtime_ns

    warm = run_all(tmp_path, cache, "warm")
    for code, err, data in warm:
        assert code == 0, err
        assert data.get("outcome") == "grasped", err
        assert "compiled" not in err, err
    assert binaries[0].stat().st_mtime_ns == mtime
    assert [p for p in cache_files(cache) if p.name == "conveyor_grasp"] == binaries
