"""The VS Code extension (editors/vscode): its manifest contributes the language, the grammar
and the settings; its language configuration speaks the lexer's comments and brackets;
extension.js starts `reactc lsp` with the configured executable (run under node with stand-ins
for VS Code and vscode-languageclient); and `vsce package` packs it with the grammar itself
(mark editors: it fetches vsce and the client from npm)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import zipfile

import pytest

from .npm import cached_packages, need_node, npm_install
from .scopes import ROOT, load

cs = load()
EXT = ROOT / "editors" / "vscode"


def manifest() -> dict:
    return json.loads((EXT / "package.json").read_text())


def test_the_manifest_contributes_the_language_grammar_and_settings():
    m = manifest()
    (lang,) = m["contributes"]["languages"]
    assert lang["id"] == "react" and lang["extensions"] == [".react"]
    (grammar,) = m["contributes"]["grammars"]
    assert grammar["language"] == "react"
    path = (EXT / grammar["path"]).resolve()
    assert path == cs.GRAMMAR  # the one grammar, not a copy of it
    assert grammar["scopeName"] == json.loads(path.read_text())["scopeName"]
    assert (EXT / lang["configuration"]).is_file() and (EXT / m["main"]).is_file()
    assert "onLanguage:react" in m["activationEvents"]
    setting = m["contributes"]["configuration"]["properties"]["reactc.path"]
    assert setting["type"] == "string" and setting["default"] == "reactc"
    assert "vscode-languageclient" in m["dependencies"]
    assert m["engines"]["vscode"].startswith("^1.")


def test_the_language_configuration_speaks_the_lexers_comments_and_brackets():
    conf = json.loads((EXT / "language-configuration.json").read_text())
    terminals = {t.name: t for t in cs.lark_lexer().terminals}
    line, (open_, close) = conf["comments"]["lineComment"], conf["comments"]["blockComment"]
    assert re.fullmatch(terminals["COMMENT"].pattern.to_regexp(), line + " x")
    assert re.fullmatch(terminals["BLOCK_COMMENT"].pattern.to_regexp(), f"{open_} x {close}")
    strings = {t.pattern.value for t in terminals.values() if t.pattern.type == "str"}
    assert conf["brackets"] and all(a in strings and b in strings for a, b in conf["brackets"])
    closing = {p["open"]: p["close"] for p in conf["autoClosingPairs"]}
    assert all(closing[a] == b for a, b in conf["brackets"])
    assert re.fullmatch(terminals["STRING"].pattern.to_regexp(), closing['"'] * 2)
    word = re.compile(conf["wordPattern"])
    assert word.fullmatch("conveyor_grasp") and word.fullmatch("t_k1") and word.fullmatch("1.5e-3")


# Stand-ins: a VS Code whose settings the harness changes, and a LanguageClient that records
# what it was given and asked.
_VSCODE = """
const state = require('./state');
module.exports = {
  workspace: {
    getConfiguration: (section) => ({ get: (key) => state.settings[section + '.' + key] }),
    workspaceFolders: [{ uri: { fsPath: '/work/space' } }],
    onDidChangeConfiguration: (listener) => { state.listeners.push(listener); return { dispose() {} }; },
  },
  window: { showErrorMessage: (message) => { state.log.push(['error', message]); } },
};
"""
_CLIENT = """
const state = require('../state');
class LanguageClient {
  constructor(id, name, server, client) { this.server = server; state.log.push(['new', id, name, server, client]); }
  start() {
    state.log.push(['start', this.server.command]);
    return this.server.command === 'missing' ? Promise.reject(new Error('spawn missing ENOENT')) : Promise.resolve();
  }
  stop() { state.log.push(['stop', this.server.command]); return Promise.resolve(); }
}
module.exports = { LanguageClient, TransportKind: { stdio: 0, ipc: 1, pipe: 2, socket: 3 } };
"""
_HARNESS = """
const state = require('./node_modules/state');
const ext = require('./extension.js');
async function change(value) {
  state.settings['reactc.path'] = value;
  for (const l of state.listeners) await l({ affectsConfiguration: (s) => s === 'reactc.path' });
}
(async () => {
  const context = { subscriptions: [] };
  await ext.activate(context);
  await change('.venv/bin/reactc');
  await change('/opt/reactc/bin/reactc');
  await change('missing');
  await ext.deactivate();
  await change(undefined);
  await ext.deactivate();
  state.log.push(['subscriptions', context.subscriptions.length]);
  process.stdout.write(JSON.stringify(state.log));
})().catch((e) => { console.error(e.stack); process.exit(1); });
"""


def test_the_extension_starts_reactc_lsp_with_the_configured_executable(tmp_path):
    need_node("to run extension.js")
    modules = tmp_path / "node_modules"
    (modules / "vscode").mkdir(parents=True)
    (modules / "vscode-languageclient").mkdir()
    (modules / "state.js").write_text("module.exports = { settings: {}, listeners: [], log: [] };\n")
    (modules / "vscode" / "index.js").write_text(_VSCODE.replace("'./state'", "'../state'"))
    (modules / "vscode-languageclient" / "node.js").write_text(_CLIENT)
    shutil.copy(EXT / "extension.js", tmp_path / "extension.js")
    (tmp_path / "harness.js").write_text(_HARNESS)
    r = subprocess.run(["node", "harness.js"], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    log = json.loads(r.stdout)

    def started(command):
        return ["new", "reactc", "reactc", {"command": command, "args": ["lsp"]},
                {"documentSelector": [{"scheme": "file", "language": "react"},
                                      {"scheme": "untitled", "language": "react"}]}]

    assert log[:2] == [started("reactc"), ["start", "reactc"]]  # the default: reactc on PATH
    assert log[2:5] == [["stop", "reactc"], started("/work/space/.venv/bin/reactc"),
                        ["start", "/work/space/.venv/bin/reactc"]]  # relative to the workspace
    assert log[5:8] == [["stop", "/work/space/.venv/bin/reactc"], started("/opt/reactc/bin/reactc"),
                        ["start", "/opt/reactc/bin/reactc"]]
    assert log[8:10] == [["stop", "/opt/reactc/bin/reactc"], started("missing")]
    assert log[10][0] == "start" and log[11][0] == "error"
    assert "could not start 'missing lsp' (spawn missing ENOENT)" in log[11][1]
    assert "reactc.path" in log[11][1]
    # deactivate with no server running stops nothing; a new setting starts one, deactivate stops it
    assert log[12:] == [started("reactc"), ["start", "reactc"], ["stop", "reactc"], ["subscriptions", 1]]


VSCE = {"@vscode/vsce": "3.9.2"}


@pytest.mark.editors
def test_vsce_packs_the_extension_with_the_grammar(tmp_path):
    vsce = cached_packages("editors-vsce", VSCE) / ".bin" / "vsce"
    copy = tmp_path / "editors"
    shutil.copytree(ROOT / "editors", copy, symlinks=True,
                    ignore=shutil.ignore_patterns("node_modules", "*.vsix"))
    ext = copy / "vscode"
    npm_install(ext, "the extension's dependencies")
    r = subprocess.run([str(vsce), "package", "--skip-license", "--allow-missing-repository",
                        "-o", str(tmp_path / "react.vsix")], cwd=ext, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    with zipfile.ZipFile(tmp_path / "react.vsix") as z:
        names = set(z.namelist())
        assert z.read("extension/syntaxes/react.tmLanguage.json") == cs.GRAMMAR.read_bytes()
        assert json.loads(z.read("extension/package.json")) == manifest()
        assert z.read("extension/extension.js") == (EXT / "extension.js").read_bytes()
    assert "extension/language-configuration.json" in names
    assert "extension/node_modules/vscode-languageclient/package.json" in names
