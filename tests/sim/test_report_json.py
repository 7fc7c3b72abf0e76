"""The sim's --report is valid JSON whatever the scenario holds: any bytes, non-finite numbers."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

START = "1 0 0.3 -0.05 0.1 0 0 0 0.06\n"


def _no_constant(name: str) -> None:
    raise ValueError(f"bare {name} is not JSON")


def strict_json(data: bytes) -> dict:
    """Parse as RFC 8259 JSON: UTF-8, and no NaN/Infinity literals."""
    return json.loads(data.decode("utf-8"), parse_constant=_no_constant)


def probe_report(sim_probe: Path, tmp_path: Path, script: str, *sets: bytes) -> dict:
    report = tmp_path / "probe.json"
    done = subprocess.run([str(sim_probe), "--report", str(report), *sets], input=script.encode(),
                          capture_output=True, timeout=60)
    assert done.returncode == 0, done.stderr
    return strict_json(report.read_bytes())


@pytest.mark.parametrize("name, expected", [
    (b'q"uo\\te', 'q"uo\\te'),
    (b"tab\tnl\nbell\x07del\x7f", "tab\tnl\nbell\x07del\x7f"),
    ("caf\u00e9 \u2713 \U0001f600".encode(), "caf\u00e9 \u2713 \U0001f600"),
    (b"bad\xff\xfeend", "bad\ufffd\ufffdend"),
    (b"cut\xe2\x9c", "cut\ufffd\ufffd"),            # a sequence cut short
    (b"over\xc0\xaflong", "over\ufffd\ufffdlong"),  # an overlong '/'
    (b"surr\xed\xa0\x80", "surr\ufffd\ufffd\ufffd"),  # an encoded surrogate
])
def test_scenario_name_is_valid_json_for_any_bytes(sim_probe: Path, tmp_path: Path,
                                                   name: bytes, expected: str) -> None:
    rep = probe_report(sim_probe, tmp_path, START, b"sim.name=" + name)
    assert rep["scenario"]["sim.name"] == expected


def test_non_finite_numbers_are_strings(sim_probe: Path, tmp_path: Path) -> None:
    rep = probe_report(sim_probe, tmp_path, START + "1 inf 0.3 -0.05 0.1 0 0 0 nan\n")
    assert rep["final"]["belt"] == "inf"
    assert rep["final"]["cylinder"][0] == "inf"


def test_infinite_max_time_is_a_string_and_no_limit(sim_probe: Path, tmp_path: Path) -> None:
    rep = probe_report(sim_probe, tmp_path, "500 0 0.3 -0.05 0.1 0 0 0 0.06\n",
                       b"sim.max_time=inf", b"calib.dx=-inf")
    assert rep["scenario"]["sim.max_time"] == "inf" and rep["scenario"]["calib.dx"] == "-inf"
    assert rep["cycles"] == 500
