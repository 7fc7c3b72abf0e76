"""What the build cache keys a binary on: the spec, the templates, reactc's own Python, its
grammar and the runtime's sources (a binary built by an older generator or against an older runtime
must not be reused); and the grammar
table cache, which a parser run writes whole under a name of its own."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_cache_key_follows_the_runtime_sources(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from reactc import build
    from reactc.compilation import Compilation
    from reactc.driver import front_end

    fe = front_end(str(ROOT / "examples" / "conveyor" / "conveyor.react"))
    rt = tmp_path / "runtime"
    shutil.copytree(ROOT / "runtime", rt, ignore=shutil.ignore_patterns("build*"))
    monkeypatch.setattr(build, "runtime_dir", lambda: rt)
    before = Compilation(fe).cache_key
    assert Compilation(fe).cache_key == before
    (rt / "build").mkdir()
    (rt / "build" / "x.o.d").write_text("a build output")  # build outputs are not sources
    assert Compilation(fe).cache_key == before
    main = rt / "src" / "rt_main.c"
    main.write_text(main.read_text() + "\n/* changed */\n")
    assert Compilation(fe).cache_key != before


def test_cache_key_follows_the_code_generator(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A change to reactc's own Python (the lowering, the printing of C) is a new build, even
    at the same version: else a checkout being worked on would run a binary of the old code."""
    from reactc import build
    from reactc.compilation import Compilation
    from reactc.driver import front_end

    fe = front_end(str(ROOT / "examples" / "conveyor" / "conveyor.react"))
    before = Compilation(fe).cache_key
    pkg = tmp_path / "reactc"
    shutil.copytree(ROOT / "reactc", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(build, "__file__", str(pkg / "build.py"))
    build._compiler_digest.cache_clear()
    try:
        assert Compilation(fe).cache_key == before  # the same sources elsewhere: the same key
        lower = pkg / "lower.py"
        lower.write_text(lower.read_text() + "\n# changed\n")
        build._compiler_digest.cache_clear()
        assert Compilation(fe).cache_key != before
    finally:
        build._compiler_digest.cache_clear()


def test_cache_key_follows_the_grammar(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The grammar parses the spec: a change to it is a new build too."""
    from reactc import build
    from reactc.compilation import Compilation
    from reactc.driver import front_end

    fe = front_end(str(ROOT / "examples" / "conveyor" / "conveyor.react"))
    before = Compilation(fe).cache_key
    grammar = tmp_path / "react.lark"
    shutil.copyfile(ROOT / "grammar" / "react.lark", grammar)
    monkeypatch.setattr(build, "grammar_path", lambda: grammar)
    build._compiler_digest.cache_clear()
    try:
        assert Compilation(fe).cache_key == before
        grammar.write_text(grammar.read_text() + "\n// changed\n")
        build._compiler_digest.cache_clear()
        assert Compilation(fe).cache_key != before
    finally:
        build._compiler_digest.cache_clear()


def test_grammar_tables_are_cached_whole(tmp_path: Path) -> None:
    env = {"REACTC_CACHE": str(tmp_path), "PATH": "/usr/bin:/bin"}
    spec = str(ROOT / "examples" / "conveyor" / "conveyor.react")
    for _ in range(2):
        done = subprocess.run([sys.executable, "-m", "reactc", "check", spec], capture_output=True, text=True,
                              env=env, cwd=ROOT)
        assert done.returncode == 0 and done.stderr == "", done.stderr
    (cached,) = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert cached.name.startswith("grammar-") and cached.name.endswith(".lark-cache")
    # a damaged table file is not trusted: Lark rebuilds the tables and the check is the same
    cached.write_bytes(cached.read_bytes()[:100])
    done = subprocess.run([sys.executable, "-m", "reactc", "check", spec], capture_output=True, text=True,
                          env=env, cwd=ROOT)
    assert done.returncode == 0 and done.stdout.endswith("ok (3 tasks)\n") and done.stderr == ""
