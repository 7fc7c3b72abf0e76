"""docs/exit-codes.md is the one table of exit codes: it must agree with the codes the
runtime, the reference interpreter and the CLI really use, so that it cannot drift."""

from __future__ import annotations

import re
from pathlib import Path

from reactc import errors, interp
from reactc.cli import main

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "exit-codes.md").read_text()
RT_H = (ROOT / "runtime" / "include" / "rt_facts.h").read_text()  # generated from reactc/facts.py


def _rows() -> dict[int, list[str]]:
    rows = {}
    for line in DOC.split("## Telling")[0].splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells and cells[0].isdigit() and len(cells) == 5:
            rows[int(cells[0])] = cells[1:]
    return rows


def test_every_binary_exit_code_is_in_the_table() -> None:
    codes = {name: int(v) for name, v in re.findall(r"#define RT_EXIT_(\w+) (\d+)", RT_H)}
    assert len(codes) >= 7
    rows = _rows()
    words = {"HALT_OK": "halt ok", "HALT_ERROR": "halt error", "USAGE": "usage", "FAULT": "fault",
             "END": "ran out of input", "STOPPED": "SIGTERM", "OVERRUN": "same", "BACKEND_FAULT": "backend fault"}
    for name, code in codes.items():
        assert code in rows, f"RT_EXIT_{name} = {code} is not in docs/exit-codes.md"
        assert words[name] in rows[code][2], (name, rows[code][2])


def test_the_cli_and_interpreter_codes_are_the_table_s() -> None:
    rows = _rows()
    assert (errors.EXIT_OK, errors.EXIT_SPEC, errors.EXIT_USAGE) == (0, 1, 2)
    assert "spec has errors" in rows[errors.EXIT_SPEC][0] and "usage" in rows[errors.EXIT_USAGE][0]
    assert "halt error" in rows[interp.EXIT[interp.HALT_ERROR]][3]
    assert "fault" in rows[interp.EXIT[interp.FAULT]][3]
    assert "end of input" in rows[interp.EXIT_END][3]


def test_run_with_spec_errors_writes_nothing_and_prints_no_outcome(tmp_path: Path, capsys) -> None:
    spec = tmp_path / "bad.react"
    spec.write_text("controller x\nperiod 1 ms\neffector e\ntask t {\n  main reaction m { step { e = q } }\n}\n")
    report = tmp_path / "r.json"
    assert main(["run", str(spec), "--report", str(report)]) == 1
    out, err = capsys.readouterr()
    assert "bad.react:5:32: error: undefined name 'q'" in err
    assert "outcome:" not in out + err and not report.exists()
