"""`reactc refine OLD NEW`: the paper's incremental design method, proven. NEW refines
OLD when every NEW subspace lies inside exactly one OLD subspace over the readings they
share; `--c` checks the paper's claim that the C then only gains case labels, reaction
functions and their enum entries, on the two controllers' IRs (what the templates print)."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
REFINE = ROOT / "examples" / "conveyor" / "refine"


@pytest.fixture
def refine(reactc):
    """`reactc refine ARGS`."""
    return lambda *args: reactc("refine", *args)


def spec(tmp_path: Path, name: str, receptor: str, rules: list[str], reactions: list[str]) -> Path:
    p = tmp_path / f"{name}.react"
    p.write_text("\n".join([
        f"controller {name}", "period 10 ms", "effector m", receptor, "task go {", "  partition {",
        *[f"    {r}" for r in rules], "  }", "  main reaction r { step { m += 1 } }",
        *[f"  reaction {x} {{ step {{ m -= 1 }} }}" for x in reactions], "}", ""]))
    return p


def test_the_conveyor_v2_refines_v1_and_its_c_only_gains_cases_and_reactions(refine) -> None:
    done = refine(REFINE / "v1.react", REFINE / "v2.react", "--c")
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [
        "grasp: V00 refines V00; V01, V10, V11 refine V1",
        "changed: task grasp: reactions B01, B10 added",
        "C: the new controller differs from the old only by new case labels, new reaction "
        "functions and their enum entries"]


def test_v1_does_not_refine_v2_and_the_error_gives_a_witness_per_old_subspace(refine) -> None:
    done = refine(REFINE / "v2.react", REFINE / "v1.react")
    assert done.returncode == 1
    err = done.stderr.splitlines()
    assert err[0].startswith(f"{REFINE / 'v1.react'}:80:5: error: subspace V1 of task 'grasp' meets more "
                             "than one subspace of the old partition")
    witnesses = [line for line in err if line.startswith("note: witness:")]
    assert witnesses == [
        f"note: witness: G3 = 0, G4 = 1 lies in V1 and in OLD's V01 ({REFINE / 'v2.react'}:78:5)",
        f"note: witness: G3 = 1, G4 = 0 lies in V1 and in OLD's V10 ({REFINE / 'v2.react'}:79:5)",
        f"note: witness: G3 = 1, G4 = 1 lies in V1 and in OLD's V11 ({REFINE / 'v2.react'}:80:5)"]
    assert done.stdout.splitlines()[0] == "grasp: does not refine"


def test_real_intervals_refine(tmp_path: Path, refine) -> None:
    old = spec(tmp_path, "old", "receptor d : real [0 .. 4]",
               ["near: d < 1 -> A", "far: d >= 1 -> continue"], ["A"])
    new = spec(tmp_path, "new", "receptor d : real [0 .. 4]",
               ["n1: d < 0.5 -> A", "n2: d >= 0.5 and d < 1 -> B", "far: d >= 1 -> continue"], ["A", "B"])
    done = refine(old, new)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[0] == "go: n1, n2 refine near; far refines far"


def test_a_straddling_subspace_has_a_witness_on_each_side(tmp_path: Path, refine) -> None:
    old = spec(tmp_path, "old", "receptor d : real [0 .. 4]",
               ["near: d < 1 -> A", "far: d >= 1 -> continue"], ["A"])
    new = spec(tmp_path, "new", "receptor d : real [0 .. 4]",
               ["n1: d < 0.5 -> A", "mid: d >= 0.5 and d < 2 -> A", "far: d >= 2 -> continue"], ["A"])
    done = refine(old, new)
    assert done.returncode == 1
    assert f"{new}:8:5: error: subspace mid of task 'go' meets more than one subspace" in done.stderr
    notes = [line for line in done.stderr.splitlines() if "witness" in line]
    assert len(notes) == 2 and "in OLD's near" in notes[0] and "in OLD's far" in notes[1]
    for note in notes:  # each witness really lies in mid and in the OLD subspace it names
        d = float(note.split("d = ")[1].split(" ")[0])
        assert 0.5 <= d < 2 and ((d < 1) if "near" in note else (d >= 1))


def test_a_subspace_outside_every_old_one(tmp_path: Path, refine) -> None:
    """A reading OLD calls a fault (its virtual leaves its declared range) but NEW
    classifies lies in no OLD subspace."""
    old = tmp_path / "old.react"
    old.write_text(spec(tmp_path, "old", "receptor d : real [0 .. 8]",
                        ["a: v < 2 -> A", "b: v >= 2 -> continue"], ["A"]).read_text().replace(
        "receptor d : real [0 .. 8]", "receptor d : real [0 .. 8]\nvirtual v : real [0 .. 4] = d"))
    new = spec(tmp_path, "new", "receptor d : real [0 .. 8]", ["x: d < 2 -> A", "y: d >= 2 -> continue"], ["A"])
    done = refine(old, new)
    assert done.returncode == 1
    assert f"{new}:8:5: error: subspace y of task 'go' is not inside a subspace of the old" in done.stderr
    assert "lies in y and in no subspace of OLD" in done.stderr


@pytest.mark.parametrize("old_type, new_type", [
    ("real [0 .. 4]", "real [0 .. 8]"), ("bool", "int [0 .. 3]"), ("bool", "real"), ("int [0 .. 3]", "real")])
def test_a_changed_type_or_domain_does_not_refine_and_says_what_changed(
        tmp_path: Path, refine, old_type: str, new_type: str) -> None:
    rules = {"bool": ["a: d -> A", "b: not d -> continue"],
             "int [0 .. 3]": ["a: d < 2 -> A", "b: d >= 2 -> continue"],
             "real": ["a: d < 2 -> A", "b: d >= 2 -> continue"]}
    old = spec(tmp_path, "old", f"receptor d : {old_type}", rules[old_type.split(" [")[0] if "real" in old_type
                                                                  else old_type], ["A"])
    new = spec(tmp_path, "new", f"receptor d : {new_type}", rules[new_type.split(" [")[0] if "real" in new_type
                                                                  else new_type], ["A"])
    done = refine(old, new)
    assert done.returncode == 1, done.stderr
    assert "internal error" not in done.stderr
    first = done.stderr.splitlines()[0]
    assert first.startswith(f"{new}:4:10: error: task 'go' cannot refine OLD's: receptor d is "), first
    assert new_type in first and old_type in first
    assert f"note: OLD declares it at {old}:4:1" in done.stderr
    assert done.stdout.splitlines()[0] == "go: does not refine"


@pytest.mark.parametrize("ty", ["real", "int [-3 .. 3]", "int"])
def test_division_by_a_reading_that_can_be_zero_has_one_verdict_by_every_method(
        tmp_path: Path, refine, ty: str) -> None:
    """1 / x at x = 0 is +inf in machine arithmetic (1 / -0 is -inf), and an int division by
    zero is a fault reading: the enumerated int range and the solver's unbounded int agree
    (1 / x > 0 only at x = 1, so A1 can never hold), and so does the real's proof."""
    old = spec(tmp_path, "old", f"receptor x : {ty}", ["A: 1 / x > 0 -> continue", "B: otherwise -> R"], ["R"])
    new = spec(tmp_path, "new", f"receptor x : {ty}",
               ["A1: 1 / x > 0 and x > 1 -> continue", "A2: 1 / x > 0 and x <= 1 -> R",
                "B: otherwise -> R"], ["R"])
    done = refine(old, new)
    assert done.returncode == 0, done.stderr
    mapping = "A1, A2 refine A" if ty == "real" else "A2 refines A"
    assert done.stdout.splitlines()[0] == f"go: {mapping}; B refines B"
    split = spec(tmp_path, "split", f"receptor x : {ty}",
                 ["A: 1 / x > 0 -> continue", "B: 1 / x < 0 -> R", "Z: otherwise -> R"], ["R"])
    assert refine(split, old).returncode == 1  # OLD's B holds where split's A does not reach


def test_the_c_comparison_names_what_else_changed(tmp_path: Path, refine) -> None:
    v2 = (REFINE / "v2.react").read_text()
    changed = tmp_path / "v2b.react"
    b00 = "robot.x += w * dt\n      robot.y += d / (i_T - 2)"
    assert v2.count(b00) == 1
    changed.write_text(v2.replace(b00, "robot.x += 2 * w * dt\n      robot.y += d / (i_T - 2)"))
    done = refine(REFINE / "v2.react", changed, "--c")
    assert done.returncode == 0, done.stderr  # the partition is the same: it refines
    out = done.stdout.splitlines()
    assert "changed: task grasp: reaction B00 changed" in out
    assert "C: the new controller also changes:" in out
    assert "  reaction B00 of task grasp, item 1: steps i_T - 2 { conveyor += w * dt; robot.x += w * dt; " \
        "robot.y += d / (i_T - 2) } became steps i_T - 2 { conveyor += w * dt; robot.x += 2 * w * dt; " \
        "robot.y += d / (i_T - 2) }" in out
    assert len([line for line in out if line.startswith("  ")]) == 1  # nothing else changed


def test_the_c_comparison_names_a_changed_virtual_memory_and_handler(tmp_path: Path, refine) -> None:
    v2 = (REFINE / "v2.react").read_text()
    edits = [("virtual x_t : real = x_G1 + w * (time - t_p1) - d / 2",
              "virtual x_t : real = x_G1 + w * (time - t_p1) - d / 3"),
             ("memory y : real = 0 ", "memory y : real = 1 ")]
    for old, new in edits:
        assert v2.count(old) == 1, old
        v2 = v2.replace(old, new)
    changed = tmp_path / "v2c.react"
    changed.write_text(v2)
    done = refine(REFINE / "v2.react", changed, "--c")
    assert done.returncode == 0, done.stderr
    out = done.stdout.splitlines()
    assert "  virtual x_t: x_G1 + w * (time - t_p1) - d / 2 became x_G1 + w * (time - t_p1) - d / 3" in out
    assert "  memory y: its declaration changed" in out
    assert not any("reaction" in line for line in out if line.startswith("  "))


def test_a_spec_against_itself_changes_nothing_in_the_c(refine) -> None:
    done = refine(REFINE / "v2.react", REFINE / "v2.react", "--c")
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1].startswith("C: the new controller differs from the old only by")


def test_usage_errors_exit_2(tmp_path: Path, refine) -> None:
    bad = tmp_path / "bad.react"
    bad.write_text("controller bad\nperiod 1 s\n")
    done = refine(bad, REFINE / "v2.react")
    assert done.returncode == 2 and "bad.react:1:12: error:" in done.stderr
    other = spec(tmp_path, "other", "receptor d : real", ["a: d < 2 -> continue", "b: d >= 2 -> A"], ["A"])
    done = refine(other, REFINE / "v2.react")
    assert done.returncode == 2 and "no task with a partition in common" in done.stderr
    assert refine(tmp_path / "missing.react", REFINE / "v2.react").returncode == 2
