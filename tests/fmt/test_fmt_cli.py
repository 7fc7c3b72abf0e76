"""The `reactc fmt` command: files rewritten whole and only when not formatted (through a
symlink, their mode kept), --check's diff and exit, stdin to stdout, and the exits of
syntax errors, files that are not UTF-8 and usage errors."""

from __future__ import annotations

import io
import os
import sys
from pathlib import Path

import pytest

from reactc import cli

UGLY = "controller   t\nperiod 2 ms\neffector e // e\n"
NICE = "controller t\nperiod 2 ms\neffector e  // e\n"


def test_fmt_rewrites_a_file_and_leaves_a_formatted_one_alone(tmp_path: Path) -> None:
    ugly, nice = tmp_path / "ugly.react", tmp_path / "nice.react"
    ugly.write_text(UGLY)
    nice.write_text(NICE)
    os.chmod(ugly, 0o640)
    old = 1_000_000_000
    for p in (ugly, nice):
        os.utime(p, ns=(old, old))
    assert cli.main(["fmt", str(ugly), str(nice)]) == 0
    assert ugly.read_text() == NICE and nice.read_text() == NICE
    assert ugly.stat().st_mtime_ns != old and nice.stat().st_mtime_ns == old
    assert ugly.stat().st_mode & 0o777 == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["nice.react", "ugly.react"]  # no temp file left


def test_fmt_writes_through_a_symlink(tmp_path: Path) -> None:
    real, link = tmp_path / "real.react", tmp_path / "link.react"
    real.write_text(UGLY)
    link.symlink_to(real.name)
    assert cli.main(["fmt", str(link)]) == 0
    assert link.is_symlink() and real.read_text() == NICE


def test_fmt_check_prints_a_diff_and_changes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    ugly, nice = tmp_path / "ugly.react", tmp_path / "nice.react"
    ugly.write_text(UGLY)
    nice.write_text(NICE)
    assert cli.main(["fmt", "--check", str(nice)]) == 0
    assert capsys.readouterr().out == ""
    assert cli.main(["fmt", "--check", str(nice), str(ugly)]) == 1
    out = capsys.readouterr().out
    assert out == (f"--- {ugly}\t(as it is)\n+++ {ugly}\t(formatted)\n@@ -1,3 +1,3 @@\n"
                   "-controller   t\n+controller t\n period 2 ms\n-effector e // e\n+effector e  // e\n")
    assert ugly.read_text() == UGLY


def test_fmt_check_diff_marks_a_missing_newline(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "s.react"
    spec.write_text(NICE.rstrip("\n"))
    assert cli.main(["fmt", "--check", str(spec)]) == 1
    assert capsys.readouterr().out.endswith("-effector e  // e\n\\ No newline at end of file\n+effector e  // e\n")


def _stdin(monkeypatch: pytest.MonkeyPatch, data: bytes) -> None:
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data)))


def test_fmt_stdin_to_stdout(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    _stdin(monkeypatch, UGLY.encode())
    assert cli.main(["fmt", "-"]) == 0
    assert capsys.readouterr().out == NICE
    _stdin(monkeypatch, UGLY.encode())
    assert cli.main(["fmt", "--check", "-"]) == 1
    assert capsys.readouterr().out.startswith("--- <stdin>\t(as it is)\n")


def test_fmt_syntax_error_exit_1_with_location_and_file_unchanged(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    bad, ugly = tmp_path / "bad.react", tmp_path / "ugly.react"
    bad.write_text("controller   t\nperiod 2 ms\neffector e {\n")
    ugly.write_text(UGLY)
    assert cli.main(["fmt", str(bad), str(ugly)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{bad}:3:13: error: unexpected end of file")
    assert bad.read_text() == "controller   t\nperiod 2 ms\neffector e {\n"
    assert ugly.read_text() == NICE  # the other files are still formatted
    assert cli.main(["check", str(bad)]) == 1
    assert capsys.readouterr().err == err  # what check says of it


def test_fmt_refuses_a_file_that_is_not_utf8(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "s.react"
    data = b"controller   t\nperiod 2 ms\n// caf\xe9\n"
    spec.write_bytes(data)
    assert cli.main(["fmt", str(spec)]) == 1
    assert capsys.readouterr().err.startswith(f"{spec}:3:7: error: this file is not valid UTF-8")
    assert spec.read_bytes() == data


def test_fmt_usage_errors_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["fmt"]) == 2
    assert cli.main(["fmt", str(tmp_path / "missing.react")]) == 2
    assert "cannot read" in capsys.readouterr().err
