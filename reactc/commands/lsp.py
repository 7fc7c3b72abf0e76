"""`reactc lsp`: the language server on stdin and stdout (reactc/lsp/, the `lsp` extra)."""

from __future__ import annotations

import argparse

from ..errors import UsageError


def main(args: argparse.Namespace) -> int:
    try:  # pygls is an optional extra: imported only by this command
        from ..lsp.server import run
    except ImportError as e:
        if (e.name or "").split(".")[0] not in ("pygls", "lsprotocol"):
            raise
        raise UsageError("the language server needs pygls: pip install 'reactc[lsp]'") from None
    return run(args.real)
