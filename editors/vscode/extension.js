// Starts `curricc lsp` (the command in the setting curricdsl.server.command) for .curric files.
"use strict";

const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const [command, ...args] = vscode.workspace.getConfiguration("curricdsl").get("server.command", ["curricc", "lsp"]);
  const server = { command, args, transport: TransportKind.stdio };
  client = new LanguageClient(
    "curricdsl",
    "curricdsl language server",
    { run: server, debug: server },
    { documentSelector: [{ scheme: "file", language: "curric" }, { scheme: "untitled", language: "curric" }] },
  );
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
