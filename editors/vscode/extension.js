// Starts `appraise lsp` for `.motive` files and the profile's TOML tables:
// diagnostics as you type (the same as `appraise check`), hover,
// completion, go to definition, references, rename, outline, formatting.
"use strict";
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("appraise").get("path") || "appraise";
  client = new LanguageClient(
    "appraise",
    "appraise",
    { command, args: ["lsp"] },
    {
      documentSelector: [
        { scheme: "file", language: "motive" },
        { scheme: "file", pattern: "**/{emotions,behaviours}/*.toml" },
      ],
    },
  );
  context.subscriptions.push(client);
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
