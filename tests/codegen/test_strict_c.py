"""The generated C is strict C99: every golden case and every example compiles warning-free
with gcc and clang at the strictest flags docs/generated-code.md promises, with and without #line; and
the controller uses no heap and defines no global data."""

from __future__ import annotations

import hashlib
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from reactc.compilation import Compilation, Options
from reactc.driver import front_end
from reactc.facts import strict_cflags

ROOT = Path(__file__).resolve().parents[2]
# Every spec is compiled by one module fixture: under xdist the module stays on one worker.
pytestmark = pytest.mark.xdist_group("test_strict_c")
GOLDEN = ROOT / "tests" / "golden"
SPECS = {f"golden/{p.parent.name}": p for p in sorted(GOLDEN.glob("*/spec.react"))}
SPECS.update({f"example/{p.parent.name}/{p.stem}": p for p in sorted((ROOT / "examples").glob("*/*.react"))})
STRICT = strict_cflags()
COMPILERS = ["gcc", "clang"]


@pytest.fixture(scope="module")
def compiled(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, bool], Path]:
    """Every spec checked once and compiled with #line and without."""
    base = tmp_path_factory.mktemp("strict")
    out = {}
    for i, (key, spec) in enumerate(SPECS.items()):
        fe = front_end(str(spec))
        assert fe.model is not None, key
        for line in (True, False):
            d = base / f"{i}-{'line' if line else 'noline'}"
            Compilation(fe, Options(line_directives=line)).write(d)
            out[(key, line)] = d
    return out


class Objects:
    """One C file compiled to an object at the strict flags, once per compiler, level and
    content: main.c and the header are the same with #line and without, so each is
    compiled once per compiler; and test_no_globals reads the -O2 gcc object of the
    controller that test_compiles_strictly made (if it has, else it makes it)."""

    def __init__(self, root: Path):
        self.root = root
        self.done: dict[tuple[str, str, str], tuple[subprocess.CompletedProcess, Path]] = {}

    def get(self, cc: str, opt: str, c: Path) -> tuple[subprocess.CompletedProcess, Path]:
        """(the compiler's run, the object) for c, which includes only headers beside it and
        the runtime's."""
        h = hashlib.sha256(c.read_bytes())
        for header in sorted(c.parent.glob("*.h")):
            h.update(header.name.encode() + b"\0" + header.read_bytes())
        key = (cc, opt, f"{c.name}:{h.hexdigest()}")
        if key not in self.done:
            d = self.root / str(len(self.done))
            d.mkdir()
            obj = d / c.with_suffix(".o").name
            cmd = [cc, *STRICT, opt, f"-I{ROOT / 'runtime' / 'include'}", "-c", str(c), "-o", str(obj)]
            self.done[key] = (subprocess.run(cmd, capture_output=True, text=True, cwd=d), obj)
        return self.done[key]


@pytest.fixture(scope="module")
def objects(tmp_path_factory: pytest.TempPathFactory) -> Objects:
    return Objects(tmp_path_factory.mktemp("objects"))


def controller_c(d: Path) -> Path:
    (c,) = [p for p in d.glob("*.c") if p.name != "main.c"]
    return c


def test_there_is_something_to_check() -> None:
    assert len([k for k in SPECS if k.startswith("golden/")]) >= 8
    assert any(k.startswith("example/") for k in SPECS)


@pytest.mark.parametrize("cc", COMPILERS)
@pytest.mark.parametrize("line", [True, False], ids=["line", "no-line"])
@pytest.mark.parametrize("key", list(SPECS))
def test_compiles_strictly(key: str, line: bool, cc: str, compiled: dict, objects: Objects) -> None:
    if shutil.which(cc) is None:
        if cc == "clang":
            pytest.skip("clang is not installed")
        pytest.fail(f"{cc} is not installed")
    d = compiled[(key, line)]
    c = controller_c(d)
    assert ("#line" in c.read_text()) == line
    for src in (c, d / "main.c"):
        done, obj = objects.get(cc, "-O2", src)
        assert done.returncode == 0 and done.stderr == "", f"{key} with {cc}, {src.name}:\n{done.stderr}"
        assert obj.is_file(), f"{key} with {cc}: no {obj.name}"


@pytest.mark.parametrize("key", list(SPECS))
def test_no_heap(key: str, compiled: dict) -> None:
    text = controller_c(compiled[(key, True)]).read_text()
    used = re.findall(r"\b(malloc|calloc|realloc|free|alloca)\s*\(", text)
    assert used == [], f"{key} calls {used}"


@pytest.mark.parametrize("key", list(SPECS))
def test_no_globals(key: str, compiled: dict, objects: Objects) -> None:
    """The controller object defines code and read-only data only: no D/B/C symbols."""
    c = controller_c(compiled[(key, True)])
    for opt in ("-O0", "-O2"):
        done, obj = objects.get("gcc", opt, c)
        assert done.returncode == 0, f"{key} {opt}:\n{done.stderr}"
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
