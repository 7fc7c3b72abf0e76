"""The language server over stdio, on pygls: the checker's diagnostics as the document
changes, hover, go to definition, completion and formatting (reactc.fmt).

Every document is checked in one worker thread, in the order of its versions; a version
that a newer one has replaced before its turn is not checked, and the diagnostics of one
that a newer one replaced while it was checked are not published. Hover, definition and
completion answer from the analysis of the newest version, waiting for it if need be."""

from __future__ import annotations

import asyncio
import re
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

from lsprotocol import types as T
from pygls.lsp.server import LanguageServer
from pygls.uris import to_fs_path

from .. import __version__
from ..source import Span
from .analysis import Analysis, analyse, completions, definition, hover

_SEVERITY = {"error": T.DiagnosticSeverity.Error, "warning": T.DiagnosticSeverity.Warning}
_ITEM_KIND = {
    "keyword": T.CompletionItemKind.Keyword, "const": T.CompletionItemKind.Constant,
    "param": T.CompletionItemKind.Variable, "receptor": T.CompletionItemKind.Variable,
    "memory": T.CompletionItemKind.Variable, "virtual": T.CompletionItemKind.Variable,
    "effector": T.CompletionItemKind.Variable, "component": T.CompletionItemKind.Field,
    "task": T.CompletionItemKind.Module, "reaction": T.CompletionItemKind.Function,
    "subspace": T.CompletionItemKind.EnumMember, "step variable": T.CompletionItemKind.Variable,
    "built-in value": T.CompletionItemKind.Constant, "built-in function": T.CompletionItemKind.Function,
}


@dataclass
class _Version:
    """One version of a document and its analysis (None while pending, or if skipped)."""

    number: int | None
    text: str
    future: asyncio.Future


class ReactServer(LanguageServer):
    def __init__(self) -> None:
        super().__init__("reactc", __version__, text_document_sync_kind=T.TextDocumentSyncKind.Full)
        self.docs: dict[str, _Version] = {}
        self.last_parsed: dict[str, Analysis] = {}  # the newest version without syntax errors
        self.checker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="reactc-check")
        self.shut_down = False
        self.real = "double"  # the arithmetic of the proofs: --real, or initializationOptions.real

    # ---- documents ------------------------------------------------------------------
    async def update(self, uri: str, number: int | None, text: str) -> None:
        """Check a new version of a document and publish its diagnostics, unless a newer
        version came meanwhile."""
        loop = asyncio.get_running_loop()
        path = to_fs_path(uri) or uri
        version = _Version(number, text, loop.create_future())
        self.docs[uri] = version

        def job() -> Analysis | None:
            return analyse(text, path, self.real) if self.docs.get(uri) is version else None

        an = None
        try:
            an = await loop.run_in_executor(self.checker, job)
        except Exception as e:  # noqa: BLE001 - analyse does not raise; the executor might
            self.window_log_message(T.LogMessageParams(type=T.MessageType.Error, message=f"reactc: {e}"))
        finally:
            version.future.set_result(an)  # cancelled too: no one waits for it forever
        if an is None or self.docs.get(uri) is not version:
            return
        if an.parsed:
            self.last_parsed[uri] = an
        self.text_document_publish_diagnostics(T.PublishDiagnosticsParams(
            uri=uri, version=number, diagnostics=[_diagnostic(uri, an, d) for d in an.diagnostics]))

    async def current(self, uri: str) -> Analysis | None:
        """The analysis of the newest version of a document (None if it is not open)."""
        while (version := self.docs.get(uri)) is not None:
            an = await version.future
            if an is not None:
                return an
            if self.docs.get(uri) is version:
                return None
        return None

    def close(self, uri: str) -> None:
        self.docs.pop(uri, None)
        self.last_parsed.pop(uri, None)
        self.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=uri, diagnostics=[]))

    # ---- positions --------------------------------------------------------------------
    def position(self, text: str, line: int, col: int) -> T.Position:
        """reactc's line and column (1-based, code points) as an LSP position (0-based, in
        the encoding agreed with the client, UTF-16 unless it said otherwise)."""
        lines = text.split("\n")
        i = min(max(line - 1, 0), len(lines) - 1)
        s = lines[i]
        units = self.workspace.position_codec.client_num_units(s[:min(max(col - 1, 0), len(s))])
        return T.Position(line=i, character=units)

    def range(self, text: str, span: Span) -> T.Range:
        start = self.position(text, span.line, span.col)
        end = self.position(text, span.end_line, span.end_col)
        if end == start:  # a point: mark the character there, where there is one
            end = self.position(text, span.line, span.col + 1)
        return T.Range(start=start, end=end)

    def cursor(self, text: str, pos: T.Position) -> tuple[int, int]:
        """An LSP position as reactc's 1-based line and column."""
        lines = text.split("\n")
        if pos.line >= len(lines):
            return len(lines), len(lines[-1]) + 1
        s, units, col = lines[pos.line], 0, 0
        codec = self.workspace.position_codec
        while col < len(s) and units < pos.character:
            units += codec.client_num_units(s[col])
            col += 1
        return pos.line + 1, col + 1


server = ReactServer()


def _diagnostic(uri: str, an: Analysis, d) -> T.Diagnostic:
    """A reactc diagnostic as LSP's: its notes are lines of the message (as `reactc check`
    prints them) and, where they point somewhere, related information too."""
    text = an.source.text
    lines, related = [d.message], []
    for note in d.notes:
        if note.span is None:
            lines.append(f"note: {note.message}")
        else:
            lines.append(f"note: {note.message} (line {note.span.line}, column {note.span.col})")
            related.append(T.DiagnosticRelatedInformation(location=T.Location(uri=uri, range=server.range(text, note.span)),
                                                          message=note.message))
    return T.Diagnostic(range=server.range(text, d.span), message="\n".join(lines),
                        severity=_SEVERITY.get(d.severity, T.DiagnosticSeverity.Error), source="reactc",
                        related_information=related or None)


@server.feature(T.TEXT_DOCUMENT_DID_OPEN)
async def did_open(ls: ReactServer, params: T.DidOpenTextDocumentParams) -> None:
    doc = params.text_document
    await ls.update(doc.uri, doc.version, doc.text)


@server.feature(T.TEXT_DOCUMENT_DID_CHANGE)
async def did_change(ls: ReactServer, params: T.DidChangeTextDocumentParams) -> None:
    doc = params.text_document
    await ls.update(doc.uri, doc.version, ls.workspace.get_text_document(doc.uri).source)


@server.feature(T.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: ReactServer, params: T.DidCloseTextDocumentParams) -> None:
    ls.close(params.text_document.uri)


@server.feature(T.TEXT_DOCUMENT_HOVER)
async def on_hover(ls: ReactServer, params: T.HoverParams) -> T.Hover | None:
    an = await ls.current(params.text_document.uri)
    if an is None:
        return None
    found = hover(an, *ls.cursor(an.source.text, params.position))
    if found is None:
        return None
    text, span = found
    return T.Hover(contents=T.MarkupContent(kind=T.MarkupKind.Markdown, value=text),
                   range=ls.range(an.source.text, span))


@server.feature(T.TEXT_DOCUMENT_DEFINITION)
async def on_definition(ls: ReactServer, params: T.DefinitionParams) -> T.Location | None:
    uri = params.text_document.uri
    an = await ls.current(uri)
    if an is None:
        return None
    span = definition(an, *ls.cursor(an.source.text, params.position))
    return T.Location(uri=uri, range=ls.range(an.source.text, span)) if span is not None else None


@server.feature(T.TEXT_DOCUMENT_COMPLETION, T.CompletionOptions(trigger_characters=["."]))
async def on_completion(ls: ReactServer, params: T.CompletionParams) -> T.CompletionList | None:
    uri = params.text_document.uri
    an = await ls.current(uri)
    if an is None:
        return None
    line, col = ls.cursor(an.source.text, params.position)
    before = an.source.line_text(line)[:col - 1]
    last = ls.last_parsed.get(uri)
    extra = last.entities if last is not None and not an.parsed else []
    items = [T.CompletionItem(label=c.label, kind=_ITEM_KIND.get(c.kind), detail=c.detail)
             for c in completions(an, before, extra)]
    return T.CompletionList(is_incomplete=False, items=items)


def _formatted(text: str, path: str) -> tuple[str | None, str | None]:
    """`reactc fmt`'s text of the document, or None and why not."""
    try:
        from ..fmt import format_source
    except ImportError as e:
        return None, f"reactc fmt is not available: {e}"
    try:
        return format_source(text, path), None
    except Exception as e:  # noqa: BLE001 - a syntax error (or a bug): leave the text as it is
        return None, f"not formatted: {e}"


@server.feature(T.TEXT_DOCUMENT_FORMATTING)
async def on_formatting(ls: ReactServer, params: T.DocumentFormattingParams) -> list[T.TextEdit]:
    """One edit that replaces the whole document with its formatted text; none when it is
    formatted already, or cannot be (a syntax error)."""
    uri = params.text_document.uri
    version = ls.docs.get(uri)
    if version is None:
        return []
    text = version.text
    new, why = await asyncio.get_running_loop().run_in_executor(ls.checker, _formatted, text, to_fs_path(uri) or uri)
    if new is None:
        ls.window_log_message(T.LogMessageParams(type=T.MessageType.Info, message=f"reactc: {uri}: {why}"))
        return []
    if new == text:
        return []
    return [T.TextEdit(range=T.Range(start=T.Position(line=0, character=0), end=_end(ls, text)), new_text=new)]


def _end(ls: ReactServer, text: str) -> T.Position:
    """The position after the last character, with lines as LSP counts them (\\n, \\r\\n, \\r)."""
    lines = re.split(r"\r\n|\r|\n", text)
    return T.Position(line=len(lines) - 1, character=ls.workspace.position_codec.client_num_units(lines[-1]))


@server.feature(T.INITIALIZE)
def on_initialize(ls: ReactServer, params: T.InitializeParams) -> None:
    """initializationOptions {"real": "float"} proves in single precision, as --real float."""
    options = params.initialization_options
    if isinstance(options, dict) and options.get("real") in ("double", "float"):
        ls.real = options["real"]


@server.feature(T.SHUTDOWN)
def on_shutdown(ls: ReactServer, params: None) -> None:
    ls.shut_down = True


def run(real: str = "double") -> int:
    """Serve on stdin and stdout until the client says exit (or closes stdin). Anything
    printed by accident goes to stderr, never into the protocol stream. Exit 0 after
    shutdown and exit, as the protocol asks; 1 otherwise. `real` is the arithmetic the
    partitions are proven in, unless the client's initializationOptions say otherwise."""
    server.real = real
    out = sys.stdout.buffer
    sys.stdout = sys.stderr
    from ..parser import lark_parser

    lark_parser()  # the grammar's tables now, not in the first check
    try:
        server.start_io(sys.stdin.buffer, out)
    finally:
        server.checker.shutdown(wait=False, cancel_futures=True)
    return 0 if server.shut_down else 1
