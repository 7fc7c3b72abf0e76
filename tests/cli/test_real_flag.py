"""`--real float` on every command that reads a spec: the proof is made in the arithmetic of
the C the option compiles (docs/language.md, "Machine arithmetic")."""

from __future__ import annotations

import argparse

import pytest

from reactc.cli import parser
from reactc.driver import front_end

SPEC_COMMANDS = {  # each command that reads a spec, with the other arguments it needs
    "check": ["s.react"], "compile": ["s.react", "-o", "d"], "build": ["s.react", "-o", "d"],
    "run": ["s.react"], "interp": ["s.react", "--input", "i.csv"], "refine": ["a.react", "b.react"],
    "graph": ["s.react", "-o", "g.svg"], "sweep": ["s.react"], "lsp": [], "size": ["s.react"],
    "plot": ["t.csv", "--spec", "s.react", "-o", "p.png"], "report": ["s.react", "-o", "r.html"],
}
UNPROVEN = {"fmt"}  # reads a spec's text only: no proof, no arithmetic


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    p = parser()
    action = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("command", sorted(SPEC_COMMANDS))
def test_every_command_that_reads_a_spec_takes_real_float(command: str) -> None:
    args = parser().parse_args([command, *SPEC_COMMANDS[command], "--real", "float"])
    assert args.real == "float"
    assert parser().parse_args([command, *SPEC_COMMANDS[command]]).real == "double"


def test_no_command_with_a_spec_argument_lacks_the_flag() -> None:
    """A command added later that reads a spec must take --real too."""
    for name, sub in _subcommands().items():
        dests = {a.dest for a in sub._actions}
        if dests & {"spec", "specs", "old"} and name not in UNPROVEN:
            assert "real" in dests, f"reactc {name} reads a spec but takes no --real"


def test_the_model_records_the_arithmetic_of_its_proof(tmp_path) -> None:
    spec = tmp_path / "s.react"
    spec.write_text("controller s\nperiod 1 ms\neffector m\nreceptor a : real\n"
                    "task t {\n  partition {\n    P: a > 0 -> continue\n    N: a <= 0 -> C\n  }\n"
                    "  main reaction R { step { m = 1 } }\n  reaction C { step { m = 2 } }\n}\n")
    assert front_end(str(spec)).model.real == "double"
    assert front_end(str(spec), "float").model.real == "float"
