"""No module of reactc/ is over about 450 lines without a reason written here: a module
that grows past it usually holds two concerns, and one of them wants a file of its own."""

from __future__ import annotations

from .imports import PACKAGE, modules

LIMIT = 450

# Modules allowed past LIMIT, each with its reason. An entry of a module that is back under
# the limit, or gone, fails too: the list holds only what is true.
ALLOWED = {
    "reactc/expr/builtins.py": "the one table of the language's built-ins and operators (issue 20 item 4): "
                               "each entry holds every form of its built-in (value, Python, C, SMT) side "
                               "by side, so that a missing part shows; split by part it would be the five "
                               "walks the table replaced",
    "reactc/fmt.py": "the formatter is one printer over the token tree, its comment placement and the "
                     "alignment of a partition's arrows, which read the same state; it is being reworked "
                     "this round (issue 27), and split then if two concerns show",
}


def _lines(path) -> int:
    return len(path.read_text().splitlines())


def test_no_module_is_over_the_limit_without_a_reason() -> None:
    sizes = {str(p.relative_to(PACKAGE.parent)): _lines(p) for p in modules().values()}
    over = {name: n for name, n in sizes.items() if n > LIMIT and name not in ALLOWED}
    assert over == {}, f"over {LIMIT} lines: split them, or give the reason in ALLOWED"
    stale = sorted(name for name in ALLOWED if sizes.get(name, 0) <= LIMIT)
    assert stale == [], "under the limit (or gone): take them out of ALLOWED"
