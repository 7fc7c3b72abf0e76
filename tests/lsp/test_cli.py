"""`reactc lsp` without the lsp extra: it says how to install it, and exits 2."""

from __future__ import annotations

import sys

import pytest

from reactc.cli import main


@pytest.mark.parametrize("missing", [["pygls"], ["lsprotocol"], ["pygls", "lsprotocol"]])
def test_without_the_extra_it_names_it(missing: list[str], monkeypatch: pytest.MonkeyPatch,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    for name in list(sys.modules):  # import the server afresh, with these packages gone
        if name == "reactc.lsp.server" or name.split(".")[0] in missing:
            monkeypatch.delitem(sys.modules, name)
    for name in missing:
        monkeypatch.setitem(sys.modules, name, None)
    assert main(["lsp"]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err == "reactc: error: the language server needs pygls: pip install 'reactc[lsp]'\n"


def test_lsp_is_a_command(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["lsp", "--help"]) == 0
    assert "pip install 'reactc[lsp]'" in capsys.readouterr().out
