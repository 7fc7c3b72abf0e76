"""The binary's output files and its --set, hardened (docs/generated-code.md, "Output files"):
temp files that no planted symlink can redirect, one file never named twice, and --set errors
that say what is wrong with the value."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

PERIOD = 0.25  # the echo controller's


def write_input(tmp_path: Path, rows: list[str]) -> Path:
    """A replay input of the echo controller's receptors, each row at its period's t."""
    path = tmp_path / "in.csv"
    path.write_text("t,SPD,CMD\n" + "".join(f"{k * PERIOD!r},{row}\n" for k, row in enumerate(rows)))
    return path


def test_a_symlink_planted_at_the_temp_name_is_not_followed(echo_bin: Path, tmp_path: Path):
    """The temp file was PATH.tmp<PID>, opened with fopen("w"): a symlink planted at that name
    made the binary overwrite its target. The child plants one at exactly that name for its
    own PID (preexec_fn runs in it before exec), at every output's."""
    victim = tmp_path / "victim"
    victim.write_text("precious\n")
    src = write_input(tmp_path, ["1,0", "2,0"])
    trace, report = tmp_path / "trace.csv", tmp_path / "report.json"

    def plant() -> None:
        for out in (trace, report):
            os.symlink(victim, f"{out}.tmp{os.getpid()}")

    done = subprocess.run([str(echo_bin), "--input", str(src), "--trace", str(trace), "--report", str(report)],
                          capture_output=True, text=True, preexec_fn=plant, timeout=30)
    assert done.returncode in (0, 4), done.stderr
    assert victim.read_text() == "precious\n"
    assert trace.read_text().startswith("t,task,") and report.read_text().startswith("{")


@pytest.mark.parametrize("how", ["same", "dot", "symlink", "existing-symlink"])
def test_one_file_for_trace_and_report_is_refused_before_the_run(echo_bin: Path, tmp_path: Path, how: str):
    """--trace F --report F: the trace was lost, F held the report. Now exit 2 before the run."""
    src = write_input(tmp_path, ["1,0"])
    f = tmp_path / "out"
    other = {"same": str(f), "dot": str(tmp_path / "." / "out"), "symlink": str(tmp_path / "link"),
             "existing-symlink": str(tmp_path / "link")}[how]
    if how == "existing-symlink":
        f.write_text("before\n")
    if "symlink" in how:
        os.symlink(f, tmp_path / "link")
    done = subprocess.run([str(echo_bin), "--input", str(src), "--trace", str(f), "--report", other],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 2 and "name the same file" in done.stderr, done.stderr
    assert (f.read_text() if f.exists() else None) == ("before\n" if how == "existing-symlink" else None)


def test_settings_refuses_a_param_value_out_of_its_range(echo_bin: Path, tmp_path: Path):
    """--settings --set limit=99 listed the value and exited 0; a run refuses it."""
    done = subprocess.run([str(echo_bin), "--settings", "--set", "limit=-5"], capture_output=True, text=True,
                          timeout=30)
    assert done.returncode == 2 and "rejects limit=-5" in done.stderr, done.stderr
