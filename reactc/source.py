"""Source text of one spec file and the spans that point into it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Span:
    """A region of a source file: 1-based line and column, end exclusive."""

    line: int
    col: int
    end_line: int
    end_col: int

    def to(self, other: "Span") -> "Span":
        """The span from the start of self to the end of other."""
        return Span(self.line, self.col, other.end_line, other.end_col)


NO_SPAN = Span(1, 1, 1, 1)
MAX_BYTES = 64 << 20  # a spec this large is not one a person wrote


class TooLarge(Exception):
    """A file too large to be a spec."""


@dataclass(frozen=True)
class Source:
    """A spec file's name and text."""

    path: str
    text: str

    @staticmethod
    def read(path: str | Path) -> "Source":
        """Read a file as UTF-8 (undecodable bytes become U+FFFD, never an exception).
        A file larger than MAX_BYTES (or endless, like /dev/zero) raises TooLarge."""
        with open(path, "rb") as f:
            data = f.read(MAX_BYTES + 1)
        if len(data) > MAX_BYTES:
            raise TooLarge(f"{path} is larger than {MAX_BYTES >> 20} MiB")
        return Source(str(path), data.decode("utf-8", errors="replace"))

    def line_text(self, line: int) -> str:
        lines = self.text.split("\n")
        if 1 <= line <= len(lines):
            return lines[line - 1].rstrip("\r")
        return ""
