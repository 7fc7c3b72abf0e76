"""Every command the parser knows runs through a module of reactc/commands/ with a main, and
every such module is a command: cli.py parses, the commands do."""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

from reactc.cli import parser

COMMANDS = Path(__file__).resolve().parents[2] / "reactc" / "commands"
SHARED = {"__init__", "common"}  # what the commands share, not a command


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    (sub,) = [a for a in parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(sub.choices)


def test_each_command_has_its_module() -> None:
    for name, p in _subcommands().items():
        module = importlib.import_module(f"reactc.commands.{p.get_default('command')}")
        assert callable(module.main), name


def test_each_command_module_is_a_command() -> None:
    modules = {p.stem for p in COMMANDS.glob("*.py")} - SHARED
    assert modules == {p.get_default("command") for p in _subcommands().values()}
