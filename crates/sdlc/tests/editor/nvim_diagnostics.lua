-- Headless Neovim (0.7+) as the language server's client: open $SCENE, start `$SDLC lsp`
-- with vim.lsp.start_client, attach it, wait for the diagnostics and write them to $OUT,
-- one per line: code|severity|lnum|col|message (0-based line, 0-based byte column).
local sdlc, scene, out = os.getenv("SDLC"), os.getenv("SCENE"), os.getenv("OUT")
vim.cmd("edit " .. vim.fn.fnameescape(scene))
local bufnr = vim.api.nvim_get_current_buf()
local client = vim.lsp.start_client({
  name = "sdlc",
  cmd = { sdlc, "lsp" },
  root_dir = vim.fn.fnamemodify(scene, ":p:h"),
})
vim.lsp.buf_attach_client(bufnr, client)
vim.wait(20000, function() return #vim.diagnostic.get(bufnr) > 0 end, 20)
local f = assert(io.open(out, "w"))
for _, d in ipairs(vim.diagnostic.get(bufnr)) do
  local code = d.code or (d.user_data and d.user_data.lsp and d.user_data.lsp.code) or ""
  f:write(string.format("%s|%d|%d|%d|%s\n", code, d.severity, d.lnum, d.col, d.message))
end
f:close()
vim.lsp.stop_client(client)
vim.cmd("qa!")
