"""Every way of running says how it ended, the same way: `reactc run` prints one outcome
line for the replay backend as for the sim, and an impact says when, once."""

from __future__ import annotations

from pathlib import Path

from reactc.run import outcome_line

ROOT = Path(__file__).resolve().parents[2]


def test_the_line_for_each_kind_of_report() -> None:
    assert outcome_line({"outcome": "grasped", "impact": False, "cycles": 2938}) == \
        "outcome: grasped, no impact, 2938 periods"
    assert outcome_line({"outcome": "impact", "impact": True, "impact_time": 10.206, "cycles": 15000}) == \
        "outcome: impact at 10.206 s, 15000 periods"
    assert outcome_line({"outcome": "halted_error", "halt": "error", "cycles": 1,
                         "message": "too far"}) == "outcome: halted_error, 1 period, too far"
    assert outcome_line({"outcome": "input_end", "halt": "none", "cycles": 40, "message": None}) == \
        "outcome: input_end, 40 periods"


def test_a_replay_run_prints_its_outcome_without_report(tmp_path: Path, reactc) -> None:
    done = reactc("run", str(ROOT / "examples/distance/distance.react"), "--backend", "replay", "--input",
                  str(ROOT / "examples/distance/approach.csv"), env={"REACTC_CACHE": str(tmp_path / "cache")})
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["outcome: halted_ok, 61 periods"]
    assert not list(Path(tmp_path).glob("reactc-report-*"))


def test_the_line_of_a_production_line() -> None:
    rep = {"outcome": "all_picked", "impact": False, "cycles": 34492, "cylinders": 10, "picks": 10,
           "drops": 0, "impacts": 0, "picks_per_minute": 8.69766902470138}
    assert outcome_line(rep) == "outcome: all_picked, 10/10 picked, 0 drops, no impact, 8.7 picks/min, 34492 periods"
    rep = {"outcome": "impact", "impact": True, "impact_time": 12.5, "cycles": 9000, "cylinders": 4, "picks": 1,
           "drops": 1, "impacts": 2, "picks_per_minute": 3.333}
    assert outcome_line(rep) == "outcome: impact at 12.5 s, 1/4 picked, 1 drop, 2 impacts, 3.33 picks/min, 9000 periods"


def test_interp_says_how_it_ended_as_run_does(tmp_path: Path, capsys) -> None:
    from reactc.cli import main

    spec, inp = ROOT / "examples/distance/distance.react", ROOT / "examples/distance/approach.csv"
    assert main(["interp", str(spec), "--input", str(inp)]) == 0
    out, err = capsys.readouterr()
    assert out.splitlines() == ["outcome: halted_ok, 61 periods"]  # the line of the replay run above
    assert "keep_distance: halt ok after 61 periods" in err  # the binary's stderr line
    trace = tmp_path / "t.csv"
    assert main(["interp", str(spec), "--input", str(inp), "--trace", str(trace)]) == 0
    assert capsys.readouterr().out.splitlines() == ["outcome: halted_ok, 61 periods", f"trace: {trace}"]
    short = tmp_path / "short.csv"
    short.write_text("\n".join(inp.read_text().splitlines()[:11]) + "\n")
    assert main(["interp", str(spec), "--input", str(short)]) == 4
    assert capsys.readouterr().out.splitlines() == ["outcome: input_end, 10 periods"]
