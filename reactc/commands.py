"""compile, build and run: the commands that go past checking (filled in by the code generator)."""

from __future__ import annotations

import argparse


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Register the commands beyond `check`."""
    return None
