"""Scenario files are TOML: every shipped one reads the same with tomllib as with the sim, and
the sim's reader takes a line exactly when tomllib does, but for the subset it documents."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

from .conftest import ROOT, SCENARIOS, run_probe

EXAMPLE_SCENARIOS = sorted(ROOT.glob("examples/*/scenarios/*.toml"))


def flatten(table: dict, prefix: str = "") -> dict[str, object]:
    """tomllib's nested tables as the sim's dotted keys."""
    out: dict[str, object] = {}
    for key, value in table.items():
        if isinstance(value, dict):
            out.update(flatten(value, f"{prefix}{key}."))
        else:
            out[prefix + key] = value
    return out


def documented_keys() -> set[str]:
    readme = (ROOT / "runtime" / "sim" / "README.md").read_text()
    table = readme.split("| key | default | unit | meaning |")[1]
    return {line.split("`")[1] for line in table.splitlines() if line.startswith("| `")}


def sim_scenario(sim_probe: Path, tmp_path: Path, path: Path):
    """The sim's reading of a scenario file: its report's "scenario", or its error text."""
    probe = run_probe(sim_probe, tmp_path, "", extra=("--scenario", str(path)))
    if probe.code != 0:
        return probe.stderr
    return probe.report["scenario"]


def same_value(sim: object, toml: object) -> bool:
    if isinstance(toml, float) and math.isinf(toml):
        return sim == ("inf" if toml > 0 else "-inf")
    return sim == toml and type(sim) is type(toml) or (
        not isinstance(toml, (bool, str)) and not isinstance(sim, (bool, str)) and sim == toml)


def test_every_example_scenario_is_found() -> None:
    assert len(EXAMPLE_SCENARIOS) >= 4 and SCENARIOS / "nominal.toml" in EXAMPLE_SCENARIOS


@pytest.mark.parametrize("path", EXAMPLE_SCENARIOS,
                         ids=lambda p: f"{p.parent.parent.name}/{p.stem}")
def test_shipped_scenario_reads_the_same_with_tomllib(sim_probe: Path, tmp_path: Path,
                                                      path: Path) -> None:
    values = flatten(tomllib.loads(path.read_text()))
    assert set(values) <= documented_keys(), set(values) - documented_keys()
    scenario = sim_scenario(sim_probe, tmp_path, path)
    assert isinstance(scenario, dict), scenario
    for key, value in values.items():
        assert same_value(scenario[key], value), (key, scenario[key], value)


# (scenario line, None if the sim takes it as tomllib does, else a part of the sim's error):
# a line the sim refuses is one tomllib refuses too, or TOML the sim's error says it leaves out
SUBSET = "the sim's TOML subset"
LINES = [
    ("sim.max_time = 2", None),
    ("sim.max_time = +2.5", None),
    ("sim.max_time = 1_000", None),
    ("sim.max_time = 1e3", None),
    ("sim.max_time = 1E+3", None),
    ("sim.max_time = 2.5e-1", None),
    ("sim.max_time = 0.5", None),
    ("sim.max_time = 1e400", None),  # rounds to inf in both
    ("sim.max_time = inf", None),
    ("sim.max_time = +inf", None),
    ("sim.max_time=3", None),
    ("sim.max_time = 3   # a comment", None),
    ("sim.max_time\t=\t3", None),
    ("sim . max_time = 3", None),
    ("sim.seed = 7", None),
    ("sim.seed = 7.0", None),
    ("sim.settle = false", None),
    ('sim.name = "plain"', None),
    ('sim.name = "q\\"uote \\\\ # not a comment"', None),
    ('sim.name = "tab\\tnl\\n\\u00e9\\U0001F600"', None),
    ("sim.name = 'literal \\n # as written'", None),
    ('sim.name = ""', None),
    ("sim.max_time = .5", "needs a number, not '.5'"),
    ("sim.max_time = 5.", "needs a number, not '5.'"),
    ("sim.max_time = 05", "needs a number, not '05'"),
    ("sim.max_time = 1__0", "needs a number, not '1__0'"),
    ("sim.max_time = 1_", "needs a number, not '1_'"),
    ("sim.max_time = _1", "needs a number, not '_1'"),
    ("sim.max_time = infinity", "needs a number, not 'infinity'"),
    ("sim.max_time = Inf", "needs a number, not 'Inf'"),
    ("sim.max_time = 0x10", SUBSET),  # TOML takes hex integers; the sim does not
    ("sim.max_time = 0o10", SUBSET),
    ("sim.max_time = 0b10", SUBSET),
    ("sim.max_time = 1 2", "needs a number, not '1 2'"),
    ("sim.max_time = ", "missing value for sim.max_time"),
    ("sim.max_time", "expected KEY = VALUE"),
    ("sim.name = plain", "needs a quoted string, not 'plain'"),
    ('sim.name = "open', "bad string for sim.name"),
    ('sim.name = "bad \\q escape"', "bad string for sim.name"),
    ('sim.name = "\\uD800"', "bad string for sim.name"),
    ('sim.name = "a" "b"', "bad string for sim.name"),
    ('sim.name = """multi"""', "bad string for sim.name"),
    ("[sim]", SUBSET),
    ('"sim.max_time" = 3', SUBSET),
    ("sim..max_time = 3", SUBSET),
    ("sim.max_time = [1]", "needs a number, not '[1]'"),    # an array: TOML, not a number
]


def refused_by_tomllib(text: str) -> bool:
    try:
        tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return True
    return False


@pytest.mark.parametrize("line, error", LINES, ids=[l for l, _ in LINES])
def test_scenario_line_reads_as_tomllib_reads_it(sim_probe: Path, tmp_path: Path, line: str,
                                                 error: str | None) -> None:
    f = tmp_path / "s.toml"
    f.write_text(line + "\n")
    sim = sim_scenario(sim_probe, tmp_path, f)
    if error is None:
        assert isinstance(sim, dict), sim
        ((key, value),) = flatten(tomllib.loads(line)).items()
        assert same_value(sim[key], value), (sim[key], value)
        return
    assert isinstance(sim, str) and f"{f}:1: " in sim and error in sim, sim
    if not refused_by_tomllib(line) and not line.endswith("[1]"):  # an array: a type error
        assert SUBSET in sim, f"tomllib takes {line!r}; the sim must say it is not its subset"


def test_readme_states_the_subset() -> None:
    readme = (ROOT / "runtime" / "sim" / "README.md").read_text()
    assert "TOML subset" in readme
