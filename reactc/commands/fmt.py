"""`reactc fmt [--check] SPEC...`: each spec in the canonical layout (docs/fmt.md)."""

from __future__ import annotations

import argparse
import difflib
import sys

from ..diagnostics import DiagnosticError, Diagnostics, render_all
from ..driver import read_source
from ..errors import EXIT_OK, EXIT_SPEC, UsageError
from ..files import STDIO, rewritable, rewrite
from ..fmt import format_source
from ..source import MAX_BYTES, Source, Span


def _fmt_input(path: str) -> tuple[Source, Diagnostics | None]:
    """The spec to format as a Source (`-`: stdin), or its one diagnostic when it is not
    UTF-8: what Source.read replaces would be written back replaced."""
    if path == "-":
        data = sys.stdin.buffer.read(MAX_BYTES + 1)
        if len(data) > MAX_BYTES:
            raise UsageError(f"cannot read stdin: it is larger than {MAX_BYTES >> 20} MiB; is it a .react spec?")
        source = Source("<stdin>", data.decode("utf-8", errors="replace"))
    else:
        source = read_source(path)
        if "\ufffd" not in source.text:
            return source, None
        try:
            with open(path, "rb") as f:
                data = f.read(MAX_BYTES + 1)
        except OSError as e:
            raise UsageError(f"cannot read {path}: {e.strerror or e}") from None
    try:
        data.decode("utf-8")
        return source, None
    except UnicodeDecodeError as e:
        before = data[:e.start].decode("utf-8")
        line, col = before.count("\n") + 1, len(before) - before.rfind("\n")
        diags = Diagnostics()
        diags.error(Span(line, col, line, col + 1), "this file is not valid UTF-8: an undecodable byte here")
        return source, diags


def _diff(old: str, new: str, name: str) -> str:
    """A unified diff from old to new, that patch takes (its lines without a newline marked)."""
    out = []
    for line in difflib.unified_diff(old.splitlines(keepends=True), new.splitlines(keepends=True),
                                     name, name, "(as it is)", "(formatted)"):
        out.append(line if line.endswith("\n") else line + "\n\\ No newline at end of file\n")
    return "".join(out)


def main(args: argparse.Namespace) -> int:
    """Each spec in the canonical layout (docs/fmt.md), rewritten in place when it is not;
    --check rewrites nothing and prints the diff. Exit 1 when a spec has syntax errors (it
    is left as it was) or, with --check, when one is not formatted."""
    status = EXIT_OK
    for path in args.specs:
        if not args.check and path != STDIO:
            rewritable(path)  # before it is read: a FIFO or a device is refused, not drained
        source, bad = _fmt_input(path)
        try:
            if bad is not None:
                raise DiagnosticError(source, bad)
            text = format_source(source.text, source.path)
        except DiagnosticError as e:
            print(render_all(e.source, e.diags), file=sys.stderr)
            status = EXIT_SPEC
            continue
        if args.check:
            if text != source.text:
                sys.stdout.write(_diff(source.text, text, source.path))
                status = EXIT_SPEC
        elif path == "-":
            sys.stdout.write(text)
        elif text != source.text:  # a formatted file is not touched
            rewrite(path, source.text, text)
    return status
