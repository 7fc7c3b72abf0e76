"""Starting a controller binary and reading back what it says: the one builder of its
command line (every flag the binary takes, in one order), the run to its end with Ctrl-C
passed on once, the batch results and the report read back, and the outcome line that
every run ends with, whichever backend or command ran it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path

from .errors import EXIT_USAGE, UsageError
from .facts import EXIT, RESULT_COLUMNS, ROBUSTNESS_PREFIX, VERDICT_PREFIX

# After the world's flags: the episodes come as CSV rows on stdin, one result row each on stdout.
BATCH_FLAGS = ("--batch", "-", "--results", "-")


@dataclass(frozen=True)
class Invocation:
    """What a controller binary is run with (docs/exit-codes.md lists what it answers): the
    backend and its world (model, scenario or replay input), the files it writes, and the
    --set values, in the order given (a later one of a key wins)."""

    backend: str = "sim"
    model: str | None = None  # the mujoco backend's MJCF model
    scenario: str | None = None  # the sim's (or mujoco's) scenario file
    input: str | None = None  # the replay backend's trace
    trace: str | None = None
    report: str | None = None
    world: str | None = None  # the sim's world trace (sim.world_trace)
    sets: tuple[str, ...] = ()

    def check(self) -> None:
        """A flag the backend would ignore, or that says another backend was meant, is a
        usage error that says so, before anything is built or run."""
        if self.input is not None and self.backend == "sim":
            raise UsageError(f"--input {self.input} is a trace to replay, which the sim backend does not read; "
                             "did you mean --backend replay?")
        if self.scenario is not None and self.backend == "replay":
            raise UsageError(f"--scenario {self.scenario} sets up the sim's world, which the replay backend does "
                             "not have; replay reads --input F.csv (did you mean --backend sim?)")
        if self.backend == "replay" and self.input is None:
            raise UsageError("--backend replay needs --input F.csv, a trace to replay (or - for stdin)")
        if self.world is not None and self.backend != "sim":
            raise UsageError("--world writes the sim's world trace; it needs --backend sim")
        self.check_model()

    def check_model(self) -> None:
        """--model goes with the mujoco backend, and the mujoco backend needs one."""
        if self.model is not None and self.backend != "mujoco":
            raise UsageError("--model is the mujoco backend's MJCF model; it needs --backend mujoco")
        if self.backend == "mujoco" and self.model is None:
            raise UsageError("--backend mujoco needs --model F.xml, the MJCF model of the world")

    def argv(self, binary: Path | str, *extra: str) -> list[str]:
        """The binary's command line; extra flags (--batch, --settings) go last."""
        cmd = [str(binary), "--backend", self.backend]
        for flag, value in (("--model", self.model), ("--scenario", self.scenario), ("--input", self.input),
                            ("--trace", self.trace)):
            if value is not None:
                cmd += [flag, value]
        for kv in self.sets:
            cmd += ["--set", kv]
        if self.world is not None:  # after the --set flags: it wins over one of the same key
            cmd += ["--set", f"sim.world_trace={self.world}"]
        if self.report is not None:
            cmd += ["--report", self.report]
        return cmd + list(extra)


def run_binary(cmd: list[str]) -> int:
    """Run a controller binary to its end; its exit code. SIGINT and SIGTERM that reach
    reactc (a Ctrl-C included) are passed on to it exactly once, so it stops as it would
    alone: between two periods, no temp file left, exit 5. It runs in a process group of its
    own, else the terminal's Ctrl-C would reach it a second time and kill it."""
    proc = subprocess.Popen(cmd, process_group=0)

    def forward(signo: int, frame: object) -> None:
        proc.send_signal(signo)

    old = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        return proc.wait()
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


def run_and_say(binary: Path, inv: Invocation) -> int:
    """`reactc run`: run the binary with inv, then print how it ended (the outcome line, and
    where the trace, world trace and report are); its exit code. Without --report the
    report is written to a private file, read for the outcome line, and removed."""
    private = None
    if inv.report is None:
        fd, private = tempfile.mkstemp(prefix="reactc-report-", suffix=".json")
        os.close(fd)
    report = inv.report or private
    try:
        for path in (inv.trace, inv.report, inv.world):
            if path and os.path.dirname(path):
                os.makedirs(os.path.dirname(path), exist_ok=True)
        code = run_binary(replace(inv, report=report).argv(binary))
        data = read_report(report) if code != EXIT_USAGE else None
        if data is not None:
            print(outcome_line(data))
            for what, path in (("trace", inv.trace), ("world trace", inv.world), ("report", inv.report)):
                if path:
                    print(f"{what}: {path}")
    finally:
        if private is not None:
            os.unlink(private)
    return code


def load_report(path: str | Path) -> dict:
    """The report a run wrote (--report, docs/exit-codes.md), read whole: the one reader of
    reports. UsageError saying where and what when it cannot be read or is not a report."""
    try:
        report = json.loads(Path(path).read_bytes())
    except OSError as e:
        raise UsageError(f"cannot read {path}: {e.strerror or e}") from None
    except json.JSONDecodeError as e:
        raise UsageError(f"{path}:{e.lineno}: not a JSON report: {e.msg}") from None
    except UnicodeDecodeError:
        raise UsageError(f"{path}: not a JSON report: not UTF-8 text") from None
    if not isinstance(report, dict):
        raise UsageError(f"{path}: not a JSON report: expected an object of fields")
    return report


def read_report(path: str | Path) -> dict | None:
    """The report a run wrote, or None when there is none to read (the run failed before
    writing it)."""
    try:
        return load_report(path)
    except UsageError:
        return None


def results_header(line: str) -> bool:
    """A --results header: the fixed columns, then each requirement's req.NAME and rob.NAME."""
    fixed = ("row", *RESULT_COLUMNS)
    names = line.split(",")
    extra = names[len(fixed):]
    return (tuple(names[:len(fixed)]) == fixed and len(extra) % 2 == 0
            and all(a.startswith(VERDICT_PREFIX) and b == ROBUSTNESS_PREFIX + a[len(VERDICT_PREFIX):]
                    for a, b in zip(extra[::2], extra[1::2])))


def settings(binary: Path | str, inv: Invocation, what: str) -> dict:
    """What the binary's --settings lists for inv's world: its params and the world's keys,
    each with its value once the scenario and --set are applied. UsageError naming `what`
    (with the binary's stderr) when it refuses them."""
    done = subprocess.run(inv.argv(binary, "--settings"), capture_output=True, text=True)
    if done.returncode not in (EXIT["HALT_OK"], EXIT["END"]):
        raise UsageError(f"{what}:\n{done.stderr.strip()}")
    try:
        return json.loads(done.stdout)
    except ValueError:
        raise UsageError(f"{what}: the controller wrote no JSON:\n{done.stderr.strip()}") from None


def batch_results(text: str, rows: int, stderr: str, code: int, what: str) -> str:
    """The --results CSV of a batch of `rows` episodes, checked whole: a batch that exited
    with an error or wrote fewer rows raises UsageError naming `what` and the binary's
    stderr."""
    if code != EXIT["HALT_OK"]:  # a --batch run exits 0 whatever its episodes did
        raise UsageError(f"{what}: the controller exited {code}:\n{stderr.strip()}")
    lines = text.splitlines()
    if not lines or not results_header(lines[0]) or len(lines) - 1 < rows:
        raise UsageError(f"{what}: the controller wrote {max(len(lines) - 1, 0)} result rows "
                         f"for {rows} episodes:\n{stderr.strip()}")
    return text


def outcome_line(report: dict) -> str:
    """How a run ended, the same way for every backend: `outcome: grasped, no impact, 2938
    periods`; an impact says when (`outcome: impact at 9.86 s, 4930 periods`) rather than
    twice; a halt error or fault gives its message. A line run of the sim says its picks,
    drops, impacts and picks per minute (`outcome: all_picked, 10/10 picked, 0 drops, no
    impact, 8.7 picks/min, 34492 periods`)."""
    outcome = report.get("outcome")
    parts = [f"outcome: {outcome}"]
    line = isinstance(report.get("picks"), int)  # the sim's line run: picks at the place
    if line:
        of = f"/{report['cylinders']}" if isinstance(report.get("cylinders"), int) else ""
        parts.append(f"{report['picks']}{of} picked")
        if isinstance(report.get("drops"), int):
            parts.append(f"{report['drops']} drop{'' if report['drops'] == 1 else 's'}")
    if outcome == "impact" and isinstance(report.get("impact_time"), (int, float)):
        parts[0] += f" at {report['impact_time']:g} s"
    elif "impact" in report and not (line and isinstance(report.get("impacts"), int)):
        parts.append("impact" if report["impact"] else "no impact")
    if line and isinstance(report.get("impacts"), int):
        n = report["impacts"]
        parts.append("no impact" if n == 0 else f"{n} impact{'' if n == 1 else 's'}")
    if line and isinstance(report.get("picks_per_minute"), (int, float)):
        parts.append(f"{report['picks_per_minute']:.3g} picks/min")
    if "cycles" in report:
        n = report["cycles"]
        parts.append(f"{n} period{'' if n == 1 else 's'}")
    if report.get("message"):
        parts.append(str(report["message"]))
    return ", ".join(parts)
