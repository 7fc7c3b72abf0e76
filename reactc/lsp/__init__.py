"""`reactc lsp`: the language server. analysis.py knows the spec (diagnostics, names,
hover, definitions, completion) and needs nothing beyond reactc; server.py speaks the
Language Server Protocol through pygls (the `lsp` extra)."""
