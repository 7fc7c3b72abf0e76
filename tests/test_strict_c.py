"""The generated C is strict C99: every golden case and every example compiles warning-free
with gcc and clang at the strictest flags docs/generated-code.md promises, with and without #line; and
the controller uses no heap and defines no global data."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from reactc.build import compile_file

ROOT = Path(__file__).resolve().parent.parent
# Every spec is compiled by one module fixture: under xdist the module stays on one worker.
pytestmark = pytest.mark.xdist_group("test_strict_c")
GOLDEN = ROOT / "tests" / "golden"
SPECS = {f"golden/{p.parent.name}": p for p in sorted(GOLDEN.glob("*/spec.react"))}
SPECS.update({f"example/{p.parent.name}/{p.stem}": p for p in sorted((ROOT / "examples").glob("*/*.react"))})
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Wshadow", "-Werror"]
COMPILERS = ["gcc", "clang"]


@pytest.fixture(scope="module")
def compiled(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, bool], Path]:
    """Every spec compiled once with #line and once without."""
    base = tmp_path_factory.mktemp("strict")
    out = {}
    for i, (key, spec) in enumerate(SPECS.items()):
        for line in (True, False):
            d = base / f"{i}-{'line' if line else 'noline'}"
            assert compile_file(str(spec), d, line).model is not None, key
            out[(key, line)] = d
    return out


def controller_c(d: Path) -> Path:
    (c,) = [p for p in d.glob("*.c") if p.name != "main.c"]
    return c


def test_there_is_something_to_check() -> None:
    assert len([k for k in SPECS if k.startswith("golden/")]) >= 8
    assert any(k.startswith("example/") for k in SPECS)


@pytest.mark.parametrize("cc", COMPILERS)
@pytest.mark.parametrize("line", [True, False], ids=["line", "no-line"])
@pytest.mark.parametrize("key", list(SPECS))
def test_compiles_strictly(key: str, line: bool, cc: str, compiled: dict, tmp_path: Path) -> None:
    if shutil.which(cc) is None:
        if cc == "clang":
            pytest.skip("clang is not installed")
        pytest.fail(f"{cc} is not installed")
    d = compiled[(key, line)]
    c = controller_c(d)
    assert ("#line" in c.read_text()) == line
    cmd = [cc, *STRICT, "-O2", f"-I{ROOT / 'runtime' / 'include'}", "-c", str(c), str(d / "main.c")]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0 and done.stderr == "", f"{key} with {cc}:\n{done.stderr}"
    assert sorted(p.name for p in tmp_path.glob("*.o")) == sorted(["main.o", c.with_suffix(".o").name])


@pytest.mark.parametrize("key", list(SPECS))
def test_no_heap(key: str, compiled: dict) -> None:
    text = controller_c(compiled[(key, True)]).read_text()
    used = re.findall(r"\b(malloc|calloc|realloc|free|alloca)\s*\(", text)
    assert used == [], f"{key} calls {used}"


@pytest.mark.parametrize("key", list(SPECS))
def test_no_globals(key: str, compiled: dict, tmp_path: Path) -> None:
    """The controller object defines code and read-only data only: no D/B/C symbols."""
    c = controller_c(compiled[(key, True)])
    obj = tmp_path / "ctl.o"
    for opt in ("-O0", "-O2"):
        subprocess.run(["gcc", *STRICT, opt, "-c", str(c), "-o", str(obj)], check=True)
        nm = subprocess.run(["nm", "--defined-only", str(obj)], capture_output=True, text=True, check=True)
        symbols = [line.split() for line in nm.stdout.splitlines() if line.strip()]
        kinds = {parts[-2]: parts[-1] for parts in symbols}
        bad = {name: kind for name, kind in ((p[-1], p[-2]) for p in symbols) if kind not in "TtRr"}
        assert bad == {}, f"{key} {opt}: data symbols {bad}"
        assert "T" in kinds, f"{key}: no public functions at all?"
        public = {p[-1] for p in symbols if p[-2] == "T"}
        prefix = c.stem
        assert {f"{prefix}_step", f"{prefix}_reset", f"{prefix}_set_param"} <= public
        assert all(name.startswith(prefix + "_") for name in public), public


@pytest.mark.parametrize("key", list(SPECS))
def test_header_compiles_as_cxx(key: str, compiled: dict, tmp_path: Path) -> None:
    """The header is usable from C++ (extern "C"; no spec name is a C++ keyword there)."""
    if shutil.which("g++") is None:
        pytest.skip("g++ is not installed")
    h = controller_c(compiled[(key, True)]).with_suffix(".h")
    cpp = tmp_path / "use.cpp"
    cpp.write_text(f'#include "{h}"\nint main() {{ {h.stem}_state s; {h.stem}_reset(&s, &s.e); return 0; }}\n')
    done = subprocess.run(["g++", "-std=c++17", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", str(cpp)],
                          capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "", f"{key}:\n{done.stderr}"
