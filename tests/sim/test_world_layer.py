"""The world layer the sim and MuJoCo share (runtime/world/): the --settings writer, the one
TOML reader's errors for a file that cannot be read, and the sim's side of it."""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def settings(binary: Path, *sets: str) -> dict[str, dict]:
    args = [a for kv in sets for a in ("--set", kv)]
    done = subprocess.run([str(binary), "--backend", "sim", "--settings", *args], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    return {row["key"]: row for row in json.loads(done.stdout)["settings"]}


def test_every_string_key_shows_its_own_value(handwritten: Path, tmp_path: Path):
    """--settings wrote sim.name's value as the value of every string key (sim.world_trace too)."""
    rows = settings(handwritten, "sim.name=run-7", f"sim.world_trace={tmp_path / 'w.csv'}")
    strings = {k: r["value"] for k, r in rows.items() if r["kind"] == "string"}
    assert strings["sim.name"] == "run-7"
    assert strings["sim.world_trace"] == str(tmp_path / "w.csv")
    assert settings(handwritten)["sim.world_trace"]["value"] == ""


@pytest.mark.parametrize("path, reason", [("/proc/self/mem", "Input/output error"), ("DIR", "Is a directory"),
                                          ("MISSING", "No such file or directory")])
def test_a_scenario_that_cannot_be_read_is_an_error(handwritten: Path, tmp_path: Path, path: str, reason: str):
    """The reader's getline loop never checked for a read error: /proc/self/mem read as empty."""
    path = {"DIR": str(tmp_path), "MISSING": str(tmp_path / "none.toml")}.get(path, path)
    done = subprocess.run([str(handwritten), "--backend", "sim", "--scenario", path], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 2, done.stderr
    assert f"{path}: cannot read scenario: {reason}" in done.stderr


def test_the_worlds_share_one_reader_and_writer():
    """Neither world has a TOML reader, a --settings writer, a Gaussian draw or a number printer
    of its own: they include runtime/world/."""
    for world in ("sim", "mujoco"):
        text = "\n".join(p.read_text() for p in sorted((ROOT / "runtime" / world).glob("*.[ch]pp")))
        assert '#include "../world/toml.hpp"' in text and '#include "../world/settings.hpp"' in text, world
        assert '"../world/rng.hpp"' in text, world
        for copy in (r"std::getline\(", r"\"%\.15g\"", r"\"%\.17g\"", r"std::log\(1\.0 - u1\)", r"\{\"key\": "):
            assert not re.search(copy, text), f"runtime/{world} has its own {copy}"


def test_the_mujoco_backend_is_split_by_concern():
    files = sorted((ROOT / "runtime" / "mujoco").glob("*.[ch]pp"))
    assert {p.stem for p in files} >= {"scenario", "binding", "stepping", "judging"}
    for p in files:
        assert len(p.read_text().splitlines()) <= 450, f"{p.name} is over 450 lines"


@pytest.mark.parametrize("kv, says", [
    ("sim.settle=2", "bad --set sim.settle=2: sim.settle = 2 is out of range [0, 1]"),
    ("sim.seed=9007199254740993", "sim.seed: '9007199254740993' is not exact as a double"),
    ("sim.seed=1.5", "sim.seed needs an integer"),
])
def test_a_known_key_with_a_bad_value_says_what_is_wrong(handwritten: Path, kv: str, says: str):
    """It was described as "not a param ... nor a setting of backend 'sim'"; 2^53 + 1 was
    silently taken as 2^53."""
    done = subprocess.run([str(handwritten), "--backend", "sim", "--set", kv], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 2 and says in done.stderr and "not a param" not in done.stderr, done.stderr


def test_an_unknown_key_is_named_as_unknown(handwritten: Path):
    done = subprocess.run([str(handwritten), "--backend", "sim", "--set", "sim.nosuch=1"], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2 and "'sim.nosuch' is not a param of" in done.stderr, done.stderr
