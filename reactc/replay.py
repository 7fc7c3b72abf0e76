"""Replay input: the receptor rows of a trace CSV, read exactly as the replay backend reads them.

The format is docs/replay-input.md; runtime/replay/replay.c is the other reader of it, and
tests/runtime/test_replay_input.py holds both to the same values and the same error texts.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Iterable, Iterator

LINE_MAX = 65536  # RT_REPLAY_LINE_MAX: the longest line, in bytes without its line end
SHOWN_MAX = 40  # RT_REPLAY_SHOWN_MAX: bytes of a refused field quoted in the error

_NUMBER = re.compile(r"[+-]?(([0-9]+(\.[0-9]+)?|\.[0-9]+)([eE][+-]?[0-9]+)?|nan|inf)")


class InputError(Exception):
    """A malformed replay input: the message names the file and line."""


def is_replay_number(text: str) -> bool:
    """The replay number syntax: a sign or none, then a plain decimal, nan or inf."""
    return _NUMBER.fullmatch(text) is not None


def show_field(text: str) -> str:
    """A refused field as its error quotes it (replay.c show_field): plain ASCII, short."""
    out = []
    for ch in text[:SHOWN_MAX]:
        if ch == "\\":
            out.append("\\\\")
        elif 0x20 <= ord(ch) < 0x7F:
            out.append(ch)
        else:
            out.append(f"\\x{ord(ch):02x}")
    return "".join(out) + ("..." if len(text) > SHOWN_MAX else "")


def read_lines(f, path: str) -> Iterator[tuple[int, str]]:
    """(line number, text) without "\n" or "\r\n"; bytes as latin-1, one char per byte."""
    number = 0
    while True:
        raw = f.readline(LINE_MAX + 2)  # the longest line, a '\r' and its '\n'
        if not raw:
            return
        number += 1
        line = raw[:-1] if raw.endswith(b"\n") else raw
        if raw.endswith(b"\r\n"):
            line = line[:-1]
        if len(line) > LINE_MAX:
            raise InputError(f"{path}:{number}: line longer than {LINE_MAX} bytes")
        if b"\0" in line:
            raise InputError(f"{path}:{number}: NUL byte in the line")
        yield number, line.decode("latin-1")


def shortest(v: float) -> str:
    """v as the shortest of %.15g and %.17g that reads back as v (replay.c, the report)."""
    text = f"{v:.15g}"
    return text if float(text) == v else f"{v:.17g}"


def _no_column(where: str, ch: str, header: list[str]) -> InputError:
    spaced = next((h for h in header if h.strip(" \t") == ch), None)
    if spaced is not None:
        return InputError(f"replay input {where} has no column '{ch}' (its header has '{spaced}': the columns "
                          "are split at commas only, so no space may follow one)")
    return InputError(f"replay input {where} has no column '{ch}'")


def _time_warning(where: str, number: int, text: str, cycle: int, period: float) -> str | None:
    """The warning for a row whose t is not its period's within half a period, or None
    (replay.c check_time, which says it once on stderr and replays on)."""
    t = cycle * period
    if is_replay_number(text) and abs(float(text) - t) <= period / 2:  # a t that is no number is off too
        return None
    return (f"replay: warning: {where}:{number}: t = {show_field(text)}, but this row is period {cycle}, at "
            f"t = {shortest(t)} (the controller's period is {shortest(period)} s): was the log recorded at "
            "another rate, or are rows missing? Replaying one row per period.")


def read_replay(path: str | Path, channels: Iterable[str], period: float | None = None) -> Iterator[dict[str, float]]:
    """Rows of a trace CSV as {channel: value}, one per period, checked as the replay backend
    checks them: lazily, so a run that halts early never sees the rows after its halt. With
    the controller's period, each row's t is checked against it. "-" is stdin."""
    import sys

    channels = list(channels)
    where = str(path)
    with (open(sys.stdin.fileno(), "rb", closefd=False) if where == "-" else open(path, "rb")) as f:
        lines = read_lines(f, where)
        first = next(lines, None)
        if first is None or first[1] == "":
            raise InputError(f"{where}:1: no header line; expected a trace CSV")
        header = first[1].split(",")
        if "t" not in header:
            raise InputError(f"{where}:1: the header has no 't' column; expected a trace CSV")
        for ch in channels:
            if ch not in header:
                raise _no_column(where, ch, header)
        index = {ch: header.index(ch) for ch in channels}
        t_index = header.index("t")
        blank, cycle, warned = 0, 0, False
        for number, line in lines:
            if line == "":
                blank = blank or number
                continue
            if blank:
                raise InputError(f"{where}:{blank}: blank line inside the trace")
            fields = line.split(",")
            if len(fields) != len(header):
                raise InputError(f"{where}:{number}: row has {len(fields)} fields, "
                                 f"the header has {len(header)}")
            if period is not None and not warned:
                warning = _time_warning(where, number, fields[t_index], cycle, period)
                if warning is not None:
                    print(warning, file=sys.stderr)
                    warned = True
            cycle += 1
            values = {}
            for ch, i in index.items():
                if not is_replay_number(fields[i]):
                    raise InputError(f"{where}:{number}: column '{ch}': "
                                     f"'{show_field(fields[i])}' is not a number")
                values[ch] = float(fields[i])
            yield values
