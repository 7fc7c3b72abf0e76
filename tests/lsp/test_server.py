"""`reactc lsp` driven over stdio as an editor drives it: JSON-RPC messages with
Content-Length headers, one server for the module (the lsp extra, pygls, must be there)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

pytest.importorskip("pygls", reason="the lsp extra (pip install 'reactc[lsp]') is not installed")

from lsp_client import Client  # noqa: E402
from lsp_texts import KINDS, at  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
# One server for all the tests here, so they stay on one pytest-xdist worker.
pytestmark = pytest.mark.xdist_group("lsp")

DISTANCE = (ROOT / "examples/distance/distance.react").read_text()
GAP = DISTANCE.replace('    no_wall:   otherwise                    -> halt error "wall out of reach"\n', "")


@pytest.fixture(scope="module")
def docs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("docs")


@pytest.fixture(scope="module")
def lsp(docs: Path):
    c = Client([sys.executable, "-m", "reactc", "lsp"], cwd=str(docs))
    try:
        result = c.request("initialize", {"processId": None, "rootUri": docs.as_uri(), "capabilities": {}})
        caps = result["capabilities"]
        assert caps["textDocumentSync"]["change"] == 1  # full
        assert caps["hoverProvider"] and caps["definitionProvider"] and caps["documentFormattingProvider"]
        assert caps["completionProvider"]["triggerCharacters"] == ["."]
        assert result["serverInfo"]["name"] == "reactc"
        c.notify("initialized", {})
        yield c
    finally:
        c.kill()


def lsp_pos(text: str, needle: str, nth: int = 0, into: int = 0) -> dict:
    line, col = at(text, needle, nth, into)
    return {"line": line - 1, "character": col - 1}


def diagnostics_of(lsp: Client, uri: str, version: int) -> list[dict]:
    return lsp.wait_for("textDocument/publishDiagnostics",
                        lambda p: p["uri"] == uri and p.get("version") == version)["diagnostics"]


def open_doc(lsp: Client, uri: str, text: str, version: int = 1) -> list[dict]:
    lsp.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "react",
                                                         "version": version, "text": text}})
    return diagnostics_of(lsp, uri, version)


def change(lsp: Client, uri: str, version: int, text: str) -> list[dict]:
    lsp.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": version},
                                          "contentChanges": [{"text": text}]})
    return diagnostics_of(lsp, uri, version)


def test_a_gap_then_its_fix(lsp: Client, docs: Path) -> None:
    uri = (docs / "distance.react").as_uri()
    (d,) = open_doc(lsp, uri, GAP)
    start = lsp_pos(GAP, "partition {")
    close = GAP.index("}", GAP.index("fault ->"))  # the partition's closing brace
    assert d["range"] == {"start": start, "end": {"line": GAP.count("\n", 0, close), "character": 3}}
    assert d["severity"] == 1 and d["source"] == "reactc"
    lines = d["message"].split("\n")
    assert lines[0] == "the partition of task 'keep' does not cover every reading"
    assert lines[1] == "note: witness: dist = 4 lies in no subspace"
    too_far = lsp_pos(GAP, "too_far:")
    assert lines[2] == f"note: nearest subspace: too_far (line {too_far['line'] + 1}, column 5)"
    related = d["relatedInformation"]
    assert [r["message"] for r in related] == ["nearest subspace: too_far", "nearest subspace: in_band"]
    assert related[0]["location"]["uri"] == uri and related[0]["location"]["range"]["start"] == too_far
    assert change(lsp, uri, 2, DISTANCE) == []
    assert list(docs.iterdir()) == []  # the check wrote nothing beside the spec


def test_a_syntax_error_while_typing_is_a_diagnostic(lsp: Client, docs: Path) -> None:
    uri = (docs / "typing.react").as_uri()
    assert open_doc(lsp, uri, KINDS) == []
    typing = KINDS.replace("seen = 0 }", "seen = }")
    (d,) = change(lsp, uri, 2, typing)
    assert d["message"].startswith("unexpected '}'")
    assert d["range"]["start"] == lsp_pos(typing, "}", typing.count("}", 0, typing.index("seen = }") + 7))
    hovered = lsp.request("textDocument/hover", {"textDocument": {"uri": uri}, "position": lsp_pos(typing, "dist < near")})
    assert hovered["contents"]["value"].startswith("**receptor** `dist` : `real [0 .. 4]`")
    lsp.notify("textDocument/didClose", {"textDocument": {"uri": uri}})
    assert lsp.wait_for("textDocument/publishDiagnostics", lambda p: p["uri"] == uri)["diagnostics"] == []


def test_hover_and_definition(lsp: Client, docs: Path) -> None:
    uri = (docs / "kinds.react").as_uri()
    assert open_doc(lsp, uri, KINDS) == []
    doc = {"uri": uri}
    h = lsp.request("textDocument/hover", {"textDocument": doc, "position": lsp_pos(KINDS, "near_by")})
    assert h["contents"]["kind"] == "markdown"
    assert "predicate: `otherwise`" in h["contents"]["value"] and "target: reaction `slow`" in h["contents"]["value"]
    assert h["range"] == {"start": lsp_pos(KINDS, "near_by"), "end": lsp_pos(KINDS, "near_by", into=7)}
    for use, decl, into in [("hold\n", "hold {", 0), ("slow\n", "slow {", 0), ("x +=", "x y }", 0),
                            ("robot.y", "robot {", 0), ("i }", "as i", 3), ("close -> continue", "close =", 0)]:
        loc = lsp.request("textDocument/definition", {"textDocument": doc, "position": lsp_pos(KINDS, use, into=1)})
        name_len = len(use.split()[0].split(".")[0].strip())
        assert loc == {"uri": uri, "range": {"start": lsp_pos(KINDS, decl, into=into),
                                             "end": lsp_pos(KINDS, decl, into=into + name_len)}}, use
    assert lsp.request("textDocument/definition", {"textDocument": doc, "position": lsp_pos(KINDS, "dt;")}) is None
    assert lsp.request("textDocument/hover", {"textDocument": doc, "position": lsp_pos(KINDS, "{ x")}) is None


def test_positions_count_utf16_units(lsp: Client, docs: Path) -> None:
    """A character outside the BMP is two UTF-16 units: the columns after it on its line
    are counted so, both ways."""
    uri = (docs / "wide.react").as_uri()
    text = KINDS.replace("on dist > 3.5", "/* \U0001f916 */ on dist > 3.5")
    assert open_doc(lsp, uri, text) == []
    line, col = at(text, "dist > 3.5")
    units = {"line": line - 1, "character": col - 1 + 1}  # one more unit than code points
    h = lsp.request("textDocument/hover", {"textDocument": {"uri": uri}, "position": units})
    assert h["contents"]["value"].startswith("**receptor** `dist`")
    assert h["range"]["start"] == units and h["range"]["end"]["character"] == units["character"] + 4


def test_completion(lsp: Client, docs: Path) -> None:
    uri = (docs / "complete.react").as_uri()
    assert open_doc(lsp, uri, KINDS) == []
    text = KINDS.replace("robot.y -= 0.1", "robot.")  # typing: the task does not parse
    (d,) = change(lsp, uri, 2, text)
    assert d["message"].startswith("unexpected")
    end = lsp_pos(text, "robot.", 1, len("robot."))
    got = lsp.request("textDocument/completion", {"textDocument": {"uri": uri}, "position": end,
                                                  "context": {"triggerKind": 2, "triggerCharacter": "."}})
    assert [(i["label"], i["detail"], i["kind"]) for i in got["items"]] == [
        ("x", "component of robot", 5), ("y", "component of robot", 5)]
    got = lsp.request("textDocument/completion", {"textDocument": {"uri": uri}, "position": lsp_pos(text, "belt = 0")})
    items = {i["label"]: i for i in got["items"]}
    assert items["partition"]["kind"] == 14 and items["otherwise"]["detail"] == "keyword"
    assert items["dist"]["detail"] == "receptor : real [0 .. 4]" and items["dist"]["kind"] == 6
    assert items["stay"]["detail"] == "reaction of hold"
    assert items["go"]["detail"] == "reaction of approach"  # from the last version that parsed


def test_formatting(lsp: Client, docs: Path) -> None:
    fmt = pytest.importorskip("reactc.fmt", reason="reactc fmt is not there")
    uri = (docs / "fmt.react").as_uri()
    messy = KINDS.replace("const near = 0.4", "const   near=0.4").replace("  partition {", "      partition   {")
    open_doc(lsp, uri, messy)
    edits = lsp.request("textDocument/formatting", {"textDocument": {"uri": uri},
                                                    "options": {"tabSize": 2, "insertSpaces": True}})
    expected = fmt.format_source(messy, str(docs / "fmt.react"))
    if expected == messy:
        assert edits == []
    else:
        (edit,) = edits
        assert edit["newText"] == expected
        assert edit["range"] == {"start": {"line": 0, "character": 0},
                                 "end": {"line": messy.count("\n"), "character": 0}}
    broken = messy.replace("seen = 0 }", "seen = }")
    change(lsp, uri, 2, broken)
    assert lsp.request("textDocument/formatting", {"textDocument": {"uri": uri},
                                                   "options": {"tabSize": 2, "insertSpaces": True}}) == []


def test_shutdown_then_exit_ends_the_server_with_0(lsp: Client) -> None:
    assert lsp.close() == 0
