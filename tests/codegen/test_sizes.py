"""The state's index and counter types are sized from what they count, so that every spec the
checker accepts builds: a 4,500-virtual chain (each virtual a fault cause, so more causes
than a uint8_t holds; gcc refused its `case RC_FAULT_VIRTUAL_255:` with
-Werror=switch-outside-range) builds and runs, and the types step up exactly at the
boundaries of uint8_t and int8_t, where the generated C still compiles strictly."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from reactc.compilation import Compilation
from reactc.driver import front_end
from reactc.facts import strict_cflags

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.xdist_group("test_sizes")


def chain(n: int) -> str:
    """A chain of n virtuals, each one read by the next (`virtual vK = d * K.5 + vK-1`)."""
    lines = ["controller chain", "period 10 ms", "effector out", "receptor d : real [0 .. 1]", "virtual v0 = d"]
    lines += [f"virtual v{k} = d * {k}.5 + v{k - 1}" for k in range(1, n + 1)]
    lines.append(f"task t until time > 1 {{ main reaction r {{ repeat {{ out = v{n} }} }} }}")
    return "\n".join(lines) + "\n"


def halts(n: int) -> str:
    """A partition of n + 1 subspaces, n of them starting a reaction of their own that halts
    with its own message: n + 1 subspaces and reactions, n halt messages."""
    rules = "\n".join(f"    S{k}: x == {k} -> R{k}" for k in range(n))
    reactions = "\n".join(f'  reaction R{k} {{ step {{ e = {k} }} }} then halt error "m{k}"' for k in range(n))
    return (f"controller many\nperiod 1 ms\neffector e\nreceptor x : int [0 .. {n}]\n"
            f"task t {{\n  partition {{\n{rules}\n    N: x == {n} -> continue\n  }}\n"
            f"  main reaction m {{ step {{ e = 0 }} }}\n{reactions}\n}}\n")


def steps(n: int) -> str:
    """A main reaction of n step items."""
    body = "; ".join(f"step {{ e = {k} }}" for k in range(n))
    return f"controller long\nperiod 1 ms\neffector e\ntask t {{ main reaction m {{ {body} }} }}\n"


def _compiled(text: str, tmp_path: Path) -> Compilation:
    spec = tmp_path / "s.react"
    spec.write_text(text)
    fe = front_end(str(spec))
    assert fe.model is not None, [d.message for d in fe.diags.items]
    return Compilation(fe)


def _compiles_strictly(comp: Compilation, out: Path) -> None:
    comp.write(out)
    for cc in ("gcc", "clang"):
        if shutil.which(cc) is None:
            continue
        done = subprocess.run([cc, *strict_cflags(), "-fsyntax-only", f"-I{ROOT / 'runtime' / 'include'}",
                               str(out / f"{comp.prefix}.c"), str(out / "main.c")], capture_output=True, text=True)
        assert done.returncode == 0, f"{cc}:\n{done.stderr[-3000:]}"


@pytest.mark.parametrize("n, cause", [(249, "uint8_t"), (250, "uint16_t")])
def test_fault_causes_step_up_past_a_byte(n: int, cause: str, tmp_path: Path) -> None:
    comp = _compiled(chain(n), tmp_path)
    # a cause per receptor, per virtual, the three run-time faults and the effector
    assert len(comp.ir.fault_causes) == 1 + (n + 1) + 3 + 1 == (255 if cause == "uint8_t" else 256)
    assert comp.ir.cause_ctype == cause
    _compiles_strictly(comp, tmp_path / "c")


@pytest.mark.parametrize("n, index, halt", [(126, "int8_t", "uint8_t"), (127, "int16_t", "uint8_t"),
                                            (256, "int16_t", "uint16_t")])
def test_ids_and_halt_messages_step_up_at_the_boundary(n: int, index: str, halt: str, tmp_path: Path) -> None:
    comp = _compiled(halts(n), tmp_path)
    assert (len(comp.ir.reactions), len(comp.ir.messages)) == (n + 1, n)
    assert (comp.ir.index_ctype, comp.ir.halt_ctype) == (index, halt)
    _compiles_strictly(comp, tmp_path / "c")


@pytest.mark.parametrize("n, item", [(255, "uint8_t"), (256, "uint16_t")])
def test_step_items_step_up_past_a_byte(n: int, item: str, tmp_path: Path) -> None:
    comp = _compiled(steps(n), tmp_path)
    assert comp.ir.item_ctype == item
    _compiles_strictly(comp, tmp_path / "c")


def test_a_chain_of_4500_virtuals_builds_and_runs(runtime_build: Path, tmp_path: Path) -> None:
    comp = _compiled(chain(4500), tmp_path)
    assert comp.ir.cause_ctype == "uint16_t"
    out = tmp_path / "c"
    comp.write(out)
    done = subprocess.run(["make", "-s", "-C", str(out), "CFLAGS=" + " ".join([*strict_cflags(), "-O0"]),
                           comp.prefix], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    (tmp_path / "in.csv").write_text("t,d\n0,0.5\n0.01,1\n0.02,7\n")
    ran = subprocess.run([str(out / comp.prefix), "--backend", "replay", "--input", str(tmp_path / "in.csv"),
                          "--trace", str(tmp_path / "t.csv")], capture_output=True, text=True)
    assert ran.returncode == 3, ran.stderr  # the third reading is outside d's domain: a fault
    assert "receptor d read a value outside its declared domain" in ran.stderr
    rows = (tmp_path / "t.csv").read_text().splitlines()
    header, first = rows[0].split(","), rows[1].split(",")
    assert len(header) == 5 + 1 + 4501 + 1
    # v4500 = d * (1.5 + 2.5 + ... + 4500.5) + d, at d = 0.5, summed as the C sums it
    expected = 0.5
    for k in range(1, 4501):
        expected = 0.5 * (k + 0.5) + expected
    assert float(first[header.index("v4500")]) == expected
