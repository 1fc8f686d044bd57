// The SDL extension: starts `sdlc lsp` (the path, dialect and allow-missing come from the
// `sdlc.*` settings) through vscode-languageclient. Everything else is the server's.
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const config = vscode.workspace.getConfiguration("sdlc");
  const command = config.get("path", "sdlc");
  const dialect = config.get("dialect", "hill");
  const allowMissing = config.get("allowMissing", false);
  const args = ["lsp", "--dialect", dialect];
  if (allowMissing) args.push("--allow-missing");
  const serverOptions = { command, args };
  const clientOptions = {
    documentSelector: [{ scheme: "file", language: "sdl" }, { scheme: "untitled", language: "sdl" }],
    initializationOptions: { dialect, allowMissing },
  };
  client = new LanguageClient("sdlc", "sdlc", serverOptions, clientOptions);
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration((e) => {
      if (e.affectsConfiguration("sdlc")) {
        vscode.window.showInformationMessage("sdlc settings changed: reload the window to apply them.");
      }
    })
  );
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
