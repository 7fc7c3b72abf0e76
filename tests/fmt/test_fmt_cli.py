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


def test_fmt_keeps_a_hard_link(tmp_path: Path) -> None:
    """A file with another hard link is written in place: both names see the new text, and
    they are still one file (a rename would have split them)."""
    one, two = tmp_path / "one.react", tmp_path / "two.react"
    one.write_text(UGLY)
    os.link(one, two)
    os.chmod(one, 0o640)
    assert cli.main(["fmt", str(one)]) == 0
    assert one.read_text() == NICE and two.read_text() == NICE
    assert one.stat().st_ino == two.stat().st_ino and one.stat().st_nlink == 2
    assert one.stat().st_mode & 0o777 == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["one.react", "two.react"]  # the backup is gone


def test_fmt_puts_a_hard_linked_file_back_when_its_write_fails(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    import errno

    from reactc import files

    one, two = tmp_path / "one.react", tmp_path / "two.react"
    one.write_text(UGLY)
    os.link(one, two)
    real = files._write_all

    def full(fd: int, data: bytes) -> None:
        if data == NICE.encode():  # the new text: the disk fills half way
            real(fd, data[:5])
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(fd, data)

    monkeypatch.setattr(files, "_write_all", full)
    assert cli.main(["fmt", str(one)]) == 2
    assert capsys.readouterr().err == f"reactc: error: cannot write {one}: No space left on device; it is left as it was\n"
    assert two.read_text() == UGLY
    assert sorted(p.name for p in tmp_path.iterdir()) == ["one.react", "two.react"]


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_fmt_refuses_a_fifo_or_a_device_without_reading_it(kind: str, tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    if kind == "fifo":
        path = tmp_path / "pipe.react"
        os.mkfifo(path)  # nobody writes to it: a read would wait for ever
        what = "a FIFO (named pipe)"
    else:
        path, what = Path("/dev/null"), "a character device"
    assert cli.main(["fmt", str(path)]) == 2
    assert capsys.readouterr().err == (f"reactc: error: {path} is {what}, not a file that can be rewritten in "
                                       f"place; `reactc fmt - < {path}` writes the formatted text to stdout\n")


def test_fmt_syncs_the_new_text_before_the_rename(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = tmp_path / "s.react"
    spec.write_text(UGLY)
    said: list[str] = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd: int) -> None:
        said.append("fsync " + ("file" if os.path.isfile(f"/proc/self/fd/{fd}") else "dir"))
        real_fsync(fd)

    def replace(a, b) -> None:
        said.append("rename")
        real_replace(a, b)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    assert cli.main(["fmt", str(spec)]) == 0
    assert said == ["fsync file", "rename", "fsync dir"]
    assert spec.read_text() == NICE


def test_fmt_to_a_full_disk_is_an_error_not_a_bug(tmp_path: Path) -> None:
    """`reactc fmt - > /dev/full`: exit 2 with the OS's words, no internal error."""
    import subprocess

    if not os.path.exists("/dev/full"):
        pytest.skip("this system has no /dev/full")
    with open("/dev/full", "wb") as full:
        done = subprocess.run([sys.executable, "-m", "reactc", "fmt", "-"], input=UGLY.encode(), stdout=full,
                              stderr=subprocess.PIPE)
    assert done.returncode == 2
    assert done.stderr.decode() == "reactc: error: cannot write to stdout: No space left on device\n"
