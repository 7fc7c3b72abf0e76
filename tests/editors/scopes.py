"""editors/textmate/check_scopes.py, imported by path (editors/ is no package), for the
editor tests."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "editors" / "textmate" / "check_scopes.py"


def load(script: Path = SCRIPT):
    """The script under editors/textmate as a module (check_scopes.py unless told)."""
    name = "react_" + script.stem
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, script)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module  # dataclasses look their module up while it loads
        spec.loader.exec_module(module)
    return sys.modules[name]


def spec_files() -> list[Path]:
    """Every example and test spec, the files the grammar is checked on."""
    return load().default_files()


def valid_specs() -> list[Path]:
    """The specs that check clean: the examples and the golden specs."""
    return sorted(ROOT.glob("examples/**/*.react")) + sorted(ROOT.glob("tests/golden/*/spec.react"))
