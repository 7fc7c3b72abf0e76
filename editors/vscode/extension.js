// The .react extension: the grammar and language configuration come from package.json;
// this starts reactc's language server, `reactc lsp` over stdio, for .react files.
'use strict';
const path = require('path');
const vscode = require('vscode');
const { LanguageClient } = require('vscode-languageclient/node');

let client = null;

// reactc.path: a command looked up on PATH, an absolute path, or a path relative to the
// first workspace folder (such as the project's .venv/bin/reactc).
function serverCommand() {
  const configured = vscode.workspace.getConfiguration('reactc').get('path') || 'reactc';
  if (path.isAbsolute(configured) || !/[\\/]/.test(configured)) {
    return configured;
  }
  const folders = vscode.workspace.workspaceFolders;
  return folders && folders.length > 0 ? path.join(folders[0].uri.fsPath, configured) : configured;
}

async function start() {
  const command = serverCommand();
  // No transport: the client talks over the child's stdin and stdout and adds no flag.
  const serverOptions = { command, args: ['lsp'] };
  const clientOptions = {
    documentSelector: [{ scheme: 'file', language: 'react' }, { scheme: 'untitled', language: 'react' }],
  };
  client = new LanguageClient('reactc', 'reactc', serverOptions, clientOptions);
  try {
    await client.start();
  } catch (err) {
    client = null;
    vscode.window.showErrorMessage(
      `reactc: could not start '${command} lsp' (${err && err.message ? err.message : err}). ` +
      'Set reactc.path to the reactc executable.');
  }
}

async function stop() {
  if (client !== null) {
    const running = client;
    client = null;
    await running.stop();
  }
}

async function activate(context) {
  context.subscriptions.push(vscode.workspace.onDidChangeConfiguration(async (event) => {
    if (event.affectsConfiguration('reactc.path')) {
      await stop();
      await start();
    }
  }));
  await start();
}

function deactivate() {
  return stop();
}

module.exports = { activate, deactivate };
