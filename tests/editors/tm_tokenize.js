// Tokenise spec files with a TextMate grammar the way VS Code does (vscode-textmate over
// vscode-oniguruma), for tests/editors/test_textmate_engine.py.
//   node tm_tokenize.js GRAMMAR FILE...
// prints {"FILE": [[[start, end, [scope...]], ...], ...]} : each line's tokens, in order.
'use strict';
const fs = require('fs');
const path = require('path');
const vsctm = require('vscode-textmate');
const oniguruma = require('vscode-oniguruma');

async function main() {
  const [grammarPath, ...files] = process.argv.slice(2);
  const wasm = fs.readFileSync(path.join(path.dirname(require.resolve('vscode-oniguruma')), 'onig.wasm'));
  await oniguruma.loadWASM(wasm.buffer.slice(wasm.byteOffset, wasm.byteOffset + wasm.byteLength));
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async () => vsctm.parseRawGrammar(fs.readFileSync(grammarPath, 'utf8'), grammarPath),
  });
  const scopeName = JSON.parse(fs.readFileSync(grammarPath, 'utf8')).scopeName;
  const grammar = await registry.loadGrammar(scopeName);
  const out = {};
  for (const file of files) {
    // Lines as char_scopes in check_scopes.py splits them: at '\n', without a trailing '\r'.
    const lines = fs.readFileSync(file, 'utf8').split('\n').map((l) => l.replace(/\r$/, ''));
    let state = vsctm.INITIAL;
    out[file] = lines.map((line) => {
      const r = grammar.tokenizeLine(line, state, 0);
      state = r.ruleStack;
      return r.tokens.map((t) => [t.startIndex, Math.min(t.endIndex, line.length), t.scopes]);
    });
  }
  process.stdout.write(JSON.stringify(out));
}

main().catch((e) => { console.error(e && e.stack ? e.stack : String(e)); process.exit(1); });
