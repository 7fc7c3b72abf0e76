"""docs/architecture.md stays true as the tree moves: every file or directory it names in
backticks exists, and it names every module and subpackage of reactc/, so a stage added
or renamed without its paragraph fails here."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "architecture.md"
# A path in the page is written from the root, or inside reactc/ or runtime/ where the
# paragraph is about one of them (`checks/refine.py`, `sim/`).
BASES = (ROOT, ROOT / "reactc", ROOT / "runtime")


def named_paths(text: str) -> set[str]:
    """The backticked words of `text` that are paths: with a slash, no placeholder."""
    return {w for w in re.findall(r"`([A-Za-z0-9_./-]+)`", text) if "/" in w and not w.startswith("-")}


def exists(path: str) -> bool:
    return any((base / path).exists() or (base / f"{path}.py").exists() for base in BASES)


def test_every_path_the_page_names_exists() -> None:
    missing = sorted(p for p in named_paths(DOC.read_text()) if not exists(p))
    assert missing == [], f"docs/architecture.md names what is not in the tree: {missing}"


def test_the_page_names_every_module_of_reactc() -> None:
    text = DOC.read_text()
    parts = [p for p in sorted((ROOT / "reactc").iterdir())
             if (p.suffix == ".py" and p.name not in ("__init__.py", "__main__.py"))
             or (p.is_dir() and (p / "__init__.py").exists())]
    unnamed = [p.name for p in parts if (f"{p.name}/" if p.is_dir() else p.name) not in text]
    assert unnamed == [], f"docs/architecture.md has no word of reactc/{unnamed}"


def test_the_checks_see_a_wrong_path() -> None:
    assert named_paths("`reactc/nosuch.py` and `a b` and `--set`") == {"reactc/nosuch.py"}
    assert not exists("reactc/nosuch.py") and exists("reactc/run.py") and exists("checks/refine.py")
