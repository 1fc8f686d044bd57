// The TextMate grammar on fixtures, with the tokenizer VS Code uses (vscode-textmate +
// vscode-oniguruma): each fixture `test/fixtures/NAME.sdl` is tokenized line by line and
// compared with `NAME.sdl.tokens` (one token per line: `line:start-end text <- scopes`).
// `UPDATE=1 node test/grammar.test.js` rewrites the expectations. Exit status 1 on a
// difference. Run by .ci/run after `npm ci`.
const fs = require("fs");
const path = require("path");
const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const root = path.join(__dirname, "..");
const wasm = fs.readFileSync(path.join(root, "node_modules/vscode-oniguruma/release/onig.wasm")).buffer;

async function main() {
  await oniguruma.loadWASM(wasm);
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (p) => new oniguruma.OnigScanner(p),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async (scopeName) => {
      if (scopeName !== "source.sdl") return null;
      const file = path.join(root, "syntaxes/sdl.tmLanguage.json");
      return vsctm.parseRawGrammar(fs.readFileSync(file, "utf8"), file);
    },
  });
  const grammar = await registry.loadGrammar("source.sdl");
  const dir = path.join(__dirname, "fixtures");
  let failed = 0;
  const fixtures = fs.readdirSync(dir).filter((f) => f.endsWith(".sdl")).sort();
  if (fixtures.length === 0) throw new Error("no fixtures");
  for (const name of fixtures) {
    const lines = fs.readFileSync(path.join(dir, name), "utf8").split("\n");
    let state = vsctm.INITIAL;
    let out = "";
    lines.forEach((line, i) => {
      const r = grammar.tokenizeLine(line, state);
      for (const t of r.tokens) {
        const text = line.slice(t.startIndex, t.endIndex);
        const scopes = t.scopes.filter((s) => s !== "source.sdl");
        if (text.trim() === "" && scopes.length === 0) continue;
        out += `${i + 1}:${t.startIndex}-${t.endIndex} ${JSON.stringify(text)} <- ${scopes.join(" ") || "-"}\n`;
      }
      state = r.ruleStack;
    });
    const expected = path.join(dir, name + ".tokens");
    if (process.env.UPDATE === "1") fs.writeFileSync(expected, out);
    const want = fs.existsSync(expected) ? fs.readFileSync(expected, "utf8") : "";
    if (want !== out) {
      failed++;
      console.error(`${name}: tokens differ from ${name}.tokens (UPDATE=1 to rewrite):\n${out}`);
    } else {
      console.log(`${name}: ok`);
    }
  }
  process.exit(failed ? 1 : 0);
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
