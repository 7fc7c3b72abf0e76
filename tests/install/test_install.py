"""The wheel carries the grammar, templates and runtime, and works outside the checkout."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# The wheel is built by one module fixture: under xdist the module stays on one worker.
pytestmark = pytest.mark.xdist_group("test_install")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(ROOT)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    (whl,) = out.glob("reactc-*.whl")
    return whl


def test_wheel_ships_data(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    for needed in ("reactc/_data/grammar/react.lark", "reactc/_data/templates/controller.c",
                   "reactc/_data/templates/main.c", "reactc/_data/runtime/include/rt.h",
                   "reactc/_data/runtime/Makefile", "reactc/cli.py"):
        assert needed in names, needed
    built = [n for n in names if "/build/" in n or "/build-san/" in n or n.endswith((".a", ".o", ".pyc"))]
    assert built == [], f"build outputs in the wheel: {built[:5]}"


def test_installed_package_checks_from_elsewhere(wheel: Path, tmp_path: Path) -> None:
    target = tmp_path / "site"
    done = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                           str(target), str(wheel)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    elsewhere = tmp_path / "work"
    elsewhere.mkdir()
    spec = elsewhere / "conveyor.react"
    spec.write_text((ROOT / "examples/conveyor/conveyor.react").read_text())
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import reactc, reactc.resources as r; "
            "print(reactc.__file__); print(r.grammar_path()); "
            "from reactc.cli import main; sys.exit(main(['check', 'conveyor.react']))")
    run = subprocess.run([sys.executable, "-c", code, str(target)], cwd=elsewhere,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[0].startswith(str(target)), "imported the checkout, not the installed wheel"
    assert "_data" in lines[1]
    assert "conveyor.react: ok (3 tasks)" in run.stdout


def test_a_compiler_bug_is_reported_without_a_traceback(monkeypatch, capsys) -> None:
    """An internal failure says it is a bug in reactc, in a paragraph, not a traceback."""
    from reactc import cli
    from reactc.commands import check

    def broken(*_args):
        raise AssertionError("lowering lost a reaction")

    monkeypatch.setattr(check, "checked", broken)
    monkeypatch.delenv("REACTC_TRACEBACK", raising=False)
    assert cli.main(["check", str(ROOT / "examples/conveyor/conveyor.react")]) == 2
    err = capsys.readouterr().err
    assert "internal error: AssertionError: lowering lost a reaction" in err
    assert "bug in reactc" in err and "Traceback" not in err
