"""npm packages for the editor tests, installed once into .cache/ (outside git); a test that
needs them is skipped when node or npm is missing or the registry cannot be reached."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest
from filelock import FileLock

from .scopes import ROOT

CACHE = ROOT / ".cache"


def need_node(why: str) -> str:
    """npm's path; skips the test where node or npm is missing."""
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip(f"node and npm are needed {why} (`make test` installs them with apt where it may)")
    return npm


def npm_install(where: Path, what: str, timeout: float = 300) -> None:
    """`npm install` in `where` (which has its package.json); skips the test if it fails."""
    npm = need_node(f"to install {what}")
    try:
        r = subprocess.run([npm, "install", "--no-audit", "--no-fund", "--no-package-lock",
                            "--fetch-retries=1", "--fetch-timeout=30000"],
                           cwd=where, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        pytest.skip(f"npm install of {what} timed out (offline?)")
    if r.returncode != 0:
        said = [ln for ln in r.stderr.splitlines() if ln.strip() and "complete log" not in ln]
        pytest.skip(f"npm could not install {what} (offline?): "
                    f"{' / '.join(said[:2]) or 'exit ' + str(r.returncode)}")


def _version(where: Path, name: str) -> str | None:
    try:
        return json.loads((where / "node_modules" / name / "package.json").read_text())["version"]
    except (OSError, ValueError, KeyError):
        return None


def cached_packages(name: str, packages: dict[str, str]) -> Path:
    """.cache/NAME/node_modules holding `packages` ({name: exact version}), installed there
    the first time (one test process at a time)."""
    where = CACHE / name
    wanted = " ".join(f"{n}@{v}" for n, v in packages.items())
    need_node(f"for {wanted}")
    where.mkdir(parents=True, exist_ok=True)
    with FileLock(str(where / ".install.lock")):
        if any(_version(where, n) != v for n, v in packages.items()):
            (where / "package.json").write_text(json.dumps(
                {"private": True, "description": "for tests/editors", "dependencies": packages},
                indent=2) + "\n")
            npm_install(where, wanted)
            if any(_version(where, n) != v for n, v in packages.items()):
                pytest.skip(f"npm install did not leave {wanted} in {where}")
    return where / "node_modules"
