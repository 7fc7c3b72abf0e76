"""The templates print; lowering decides (docs/architecture.md). No template computes a set, a
maximum or a selection of the IR (the only filter is `length`), tests the real type, filters
a loop, or keeps a branch that is deliberately empty; a `set` only names a part of the IR."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

TEMPLATES = sorted((Path(__file__).resolve().parents[2] / "templates").rglob("*.*"))
EMPTY_BRANCH = re.compile(r"\{%-?\s*(?:else|elif[^%]*)-?%\}\s*\{%-?\s*(?:else|elif[^%]*|endif)\s*-?%\}")


def problems(text: str) -> list[str]:
    """What in a template's text decides rather than prints."""
    tags = re.findall(r"\{[{%](.*?)[}%]\}", text, flags=re.S)
    found = [f"the filter '{f}'" for t in tags for f in re.findall(r"\|\s*(\w+)", t) if f != "length"]
    found += [f"a test of the real type: {t.strip()}" for t in tags if re.search(r"\bc\.real\s*(==|!=)", t)]
    found += [f"a filtered loop: {t.strip()}" for t in tags if re.match(r"\s*for\b.*\bif\b", t)]
    found += [f"a computed set: {t.strip()}" for t in tags
              if re.match(r"\s*set\b", t) and not re.fullmatch(r"\s*set \w+ = [\w.\[\]]+\s*", t)]
    found += ["a branch left empty" for _ in EMPTY_BRANCH.finditer(text)]
    return found


@pytest.mark.parametrize("template", TEMPLATES, ids=lambda p: p.name)
def test_the_template_only_prints(template: Path) -> None:
    assert problems(template.read_text()) == []


def test_each_kind_of_decision_is_found() -> None:
    bad = ('{% if c.real == "float" %}x{% elif y %}{% else %}z{% endif %}{{ xs | max }}'
           '{% for a in b if a.c %}{% endfor %}{% set k = b | unique | list %}{% set p = t.partition %}')
    assert problems(bad) == ["the filter 'max'", "the filter 'unique'", "the filter 'list'",
                             'a test of the real type: if c.real == "float"', "a filtered loop: for a in b if a.c",
                             "a computed set: set k = b | unique | list", "a branch left empty"]


HELPERS = sorted((Path(__file__).resolve().parents[2] / "templates" / "helpers").glob("*.c"))


@pytest.mark.parametrize("helper", HELPERS, ids=lambda p: p.name)
def test_a_fixed_helper_is_plain_c_that_a_template_includes(helper: Path) -> None:
    """templates/helpers/NAME.c is included as it is, where lowering puts NAME among the
    controller's helpers: no Jinja in it, it defines NAME, and a template names it."""
    text = helper.read_text()
    assert not any(tag in text for tag in ("{{", "{%", "{#")), "a fixed helper is plain C"
    assert re.search(rf"^static .*\b{helper.stem}\(", text, flags=re.M), "the file defines the helper it is named for"
    assert any(f'"{helper.stem}"' in t.read_text() for t in TEMPLATES), "no template includes it"
