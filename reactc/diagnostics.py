"""Diagnostics: located errors and warnings with notes, rendered as FILE:LINE:COL lines."""

from __future__ import annotations

from dataclasses import dataclass, field

from .source import Source, Span


@dataclass(frozen=True)
class Note:
    message: str
    span: Span | None = None


@dataclass(frozen=True)
class Diagnostic:
    severity: str  # "error" | "warning"
    span: Span
    message: str
    notes: tuple[Note, ...] = ()

    @property
    def is_error(self) -> bool:
        return self.severity == "error"


@dataclass
class Diagnostics:
    """What a phase found. Passes add to it; they never print and never raise."""

    items: list[Diagnostic] = field(default_factory=list)
    _seen: set[Diagnostic] = field(default_factory=set, repr=False)

    def _add(self, d: Diagnostic) -> None:
        if d not in self._seen:  # two passes that meet the same fault say it once
            self._seen.add(d)
            self.items.append(d)

    def error(self, span: Span, message: str, *notes: Note) -> None:
        self._add(Diagnostic("error", span, message, tuple(notes)))

    def warning(self, span: Span, message: str, *notes: Note) -> None:
        self._add(Diagnostic("warning", span, message, tuple(notes)))

    @property
    def has_errors(self) -> bool:
        return any(d.is_error for d in self.items)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.items if d.is_error]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.items if not d.is_error]


def _caret_line(src_line: str, span: Span) -> str:
    start = max(span.col - 1, 0)
    if span.end_line == span.line:
        width = max(span.end_col - span.col, 1)
    else:
        width = max(len(src_line) - start, 1)
    width = max(min(width, len(src_line) - start), 1)  # never past the shown line
    # keep tabs so the caret lines up under tab-indented source
    pad = "".join("\t" if ch == "\t" else " " for ch in src_line[:start])
    return pad + "^" + "~" * (width - 1)


def render(source: Source, diag: Diagnostic) -> str:
    """One diagnostic as text: the headline, the source line, a caret, then the notes."""
    sp = diag.span
    out = [f"{source.path}:{sp.line}:{sp.col}: {diag.severity}: {diag.message}"]
    line = source.line_text(sp.line)
    if line.strip():
        shown = line if len(line) <= 200 else line[:200]
        out.append("  " + shown + (" ..." if len(line) > 200 else ""))
        if sp.col - 1 < len(shown):
            out.append("  " + _caret_line(shown, sp))
    for note in diag.notes:
        if note.span is not None:
            out.append(f"{source.path}:{note.span.line}:{note.span.col}: note: {note.message}")
        else:
            out.append(f"note: {note.message}")
    return "\n".join(out)


def render_all(source: Source, diags: Diagnostics) -> str:
    ordered = sorted(diags.items, key=lambda d: (d.span.line, d.span.col))
    return "\n".join(render(source, d) for d in ordered)


class DiagnosticError(Exception):
    """A spec's errors, raised by the functions that return a result rather than fill a
    Diagnostics (reactc.fmt.format_source). str() is what `reactc check` prints for them."""

    def __init__(self, source: Source, diags: Diagnostics):
        self.source, self.diags = source, diags
        super().__init__(render_all(source, diags))
