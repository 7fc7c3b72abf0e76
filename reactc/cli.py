"""The `reactc` command: check, format, compile, build, run and interpret specs.
Exit 0 ok, 1 the spec has errors, 2 usage or environment error (driver.EXIT_*)."""

from __future__ import annotations

import argparse
import io
import json
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from . import __version__
from .driver import EXIT_OK, EXIT_SPEC, EXIT_USAGE, FrontEnd, UsageError, front_end, read_source


def prefix_of(name: str) -> str:
    """The controller's C prefix (cnames, imported only by the commands that build)."""
    from .cnames import prefix_of as prefix

    return prefix(name)


def _compile_flags(p: argparse.ArgumentParser) -> None:
    """What compile and build both take: the spec, the directory and how to write the C."""
    p.add_argument("spec", metavar="SPEC")
    p.add_argument("-o", "--output", required=True, metavar="DIR")
    p.add_argument("--no-line", action="store_true", help="emit no #line directives")
    p.add_argument("--standalone", action="store_true",
                   help="copy the runtime (and Eigen's headers) into DIR, so that it builds wherever it is moved")
    _real_flag(p)


def _real_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument("--real", choices=["double", "float"], default="double",
                   help="the C type of the language's real, and the arithmetic the partitions are proven in "
                   "(default double; float suits a single-precision FPU such as a Cortex-M4F's, and gives up "
                   "what docs/embedded.md says)")


def _checked(path: str, real: str = "double") -> FrontEnd:
    """The front end of one spec, its partitions proven in `real`, its diagnostics printed."""
    fe = front_end(path, real)
    fe.report()
    return fe


def cmd_check(args: argparse.Namespace) -> int:
    status = EXIT_OK
    for path in args.specs:
        fe = _checked(path, args.real)
        if fe.model is None:
            status = EXIT_SPEC
        elif not args.quiet:
            n_tasks, n_warn = len(fe.model.spec.tasks), len(fe.diags.warnings)
            parts = [f"{n_tasks} task{'s' if n_tasks != 1 else ''}"]
            if n_warn:
                parts.append(f"{n_warn} warning{'s' if n_warn != 1 else ''}")
            print(f"{path}: ok ({', '.join(parts)})")
    return status


def _fmt_input(path: str):
    """The spec to format as a Source (`-`: stdin), or its one diagnostic when it is not
    UTF-8: what Source.read replaces would be written back replaced."""
    from .diagnostics import Diagnostics
    from .source import MAX_BYTES, Source, Span

    if path == "-":
        data = sys.stdin.buffer.read(MAX_BYTES + 1)
        if len(data) > MAX_BYTES:
            raise UsageError(f"cannot read stdin: it is larger than {MAX_BYTES >> 20} MiB; is it a .react spec?")
        source = Source("<stdin>", data.decode("utf-8", errors="replace"))
    else:
        source = read_source(path)
        if "\ufffd" not in source.text:
            return source, None
        try:
            with open(path, "rb") as f:
                data = f.read(MAX_BYTES + 1)
        except OSError as e:
            raise UsageError(f"cannot read {path}: {e.strerror or e}") from None
    try:
        data.decode("utf-8")
        return source, None
    except UnicodeDecodeError as e:
        before = data[:e.start].decode("utf-8")
        line, col = before.count("\n") + 1, len(before) - before.rfind("\n")
        diags = Diagnostics()
        diags.error(Span(line, col, line, col + 1), "this file is not valid UTF-8: an undecodable byte here")
        return source, diags


def _diff(old: str, new: str, name: str) -> str:
    """A unified diff from old to new, that patch takes (its lines without a newline marked)."""
    import difflib

    out = []
    for line in difflib.unified_diff(old.splitlines(keepends=True), new.splitlines(keepends=True),
                                     name, name, "(as it is)", "(formatted)"):
        out.append(line if line.endswith("\n") else line + "\n\\ No newline at end of file\n")
    return "".join(out)


def cmd_fmt(args: argparse.Namespace) -> int:
    """Each spec in the canonical layout (docs/fmt.md), rewritten in place when it is not;
    --check rewrites nothing and prints the diff. Exit 1 when a spec has syntax errors (it
    is left as it was) or, with --check, when one is not formatted."""
    from .diagnostics import DiagnosticError, render_all
    from .files import STDIO, rewritable, rewrite
    from .fmt import format_source

    status = EXIT_OK
    for path in args.specs:
        if not args.check and path != STDIO:
            rewritable(path)  # before it is read: a FIFO or a device is refused, not drained
        source, bad = _fmt_input(path)
        try:
            if bad is not None:
                raise DiagnosticError(source, bad)
            text = format_source(source.text, source.path)
        except DiagnosticError as e:
            print(render_all(e.source, e.diags), file=sys.stderr)
            status = EXIT_SPEC
            continue
        if args.check:
            if text != source.text:
                sys.stdout.write(_diff(source.text, text, source.path))
                status = EXIT_SPEC
        elif path == "-":
            sys.stdout.write(text)
        elif text != source.text:  # a formatted file is not touched
            rewrite(path, source.text, text)
    return status


def _compiled(args: argparse.Namespace) -> FrontEnd:
    """Check the spec and, when it has no errors, write its files to args.output."""
    from .build import compile_to  # what goes past checking is imported only when needed

    fe = _checked(args.spec, args.real)
    if fe.model is not None:
        compile_to(fe, Path(args.output), not args.no_line, args.standalone, args.real)
    return fe


def cmd_compile(args: argparse.Namespace) -> int:
    return EXIT_OK if _compiled(args).model is not None else EXIT_SPEC


def cmd_build(args: argparse.Namespace) -> int:
    from .build import make

    fe = _compiled(args)
    if fe.model is None:
        return EXIT_SPEC
    binary = make(Path(args.output), prefix_of(fe.model.spec.name))
    if not args.quiet:
        print(f"built {binary}")
    return EXIT_OK


def _check_run_flags(args: argparse.Namespace) -> None:
    """Flags that the chosen backend would ignore, or that say another backend was meant."""
    if args.input is not None and args.backend == "sim":
        raise UsageError(f"--input {args.input} is a trace to replay, which the sim backend does not read; "
                         "did you mean --backend replay?")
    if args.scenario is not None and args.backend == "replay":
        raise UsageError(f"--scenario {args.scenario} sets up the sim's world, which the replay backend does not "
                         "have; replay reads --input F.csv (did you mean --backend sim?)")
    if args.backend == "replay" and args.input is None:
        raise UsageError("--backend replay needs --input F.csv, a trace to replay (or - for stdin)")


def cmd_run(args: argparse.Namespace) -> int:
    from .build import cached_binary

    _check_run_flags(args)
    if args.world is not None and args.backend != "sim":
        raise UsageError("--world writes the sim's world trace; it needs --backend sim")
    fe = _checked(args.spec, args.real)
    if fe.model is None:
        return EXIT_SPEC
    binary, built = cached_binary(fe, prefix_of(fe.model.spec.name), args.real)
    if built:
        print(f"reactc: compiled {args.spec} and built {binary}", file=sys.stderr)
    cmd = [str(binary), "--backend", args.backend]
    if args.model is not None and args.backend != "mujoco":
        raise UsageError("--model is the mujoco backend's MJCF model; it needs --backend mujoco")
    for flag in ("model", "scenario", "input", "trace"):
        value = getattr(args, flag)
        if value is not None:
            cmd += [f"--{flag}", value]
    for kv in args.set or []:
        cmd += ["--set", kv]
    if args.world is not None:  # after the --set flags: it wins over one of the same key
        cmd += ["--set", f"sim.world_trace={args.world}"]
    report, private = args.report, None
    if report is None:  # read back for the outcome line, then dropped
        fd, private = tempfile.mkstemp(prefix="reactc-report-", suffix=".json")
        os.close(fd)
        report = private
    try:
        for path in (args.trace, args.report, args.world):
            if path and os.path.dirname(path):
                os.makedirs(os.path.dirname(path), exist_ok=True)
        if report is not None:
            cmd += ["--report", report]
        code = _run_binary(cmd)
        if report is not None and code != EXIT_USAGE:
            _summarise(report, args.trace, args.world, shown=args.report is not None)
    finally:
        if private is not None:
            os.unlink(private)
    return code


def _run_binary(cmd: list[str]) -> int:
    """Run the controller binary to its end. SIGINT and SIGTERM that reach reactc (a Ctrl-C
    included) are passed on to it exactly once, so it stops as it would alone: between two
    periods, no temp file left, exit 5. It runs in a process group of its own, else the
    terminal's Ctrl-C would reach it a second time and kill it."""
    proc = subprocess.Popen(cmd, process_group=0)

    def forward(signo: int, frame: object) -> None:
        proc.send_signal(signo)

    old = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        return proc.wait()
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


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


def _summarise(report: str, trace: str | None, world: str | None, shown: bool) -> None:
    try:
        data = json.loads(Path(report).read_text())
    except (OSError, ValueError):
        return
    print(outcome_line(data))
    if trace:
        print(f"trace: {trace}")
    if world:
        print(f"world trace: {world}")
    if shown:
        print(f"report: {report}")


def _parse_sets(pairs: list[str] | None) -> dict[str, float | str]:
    """--set NAME=VALUE: a param's value as its text (the interpreter reads it by the param's
    kind, as the binary does), an init.COLUMN's as a number."""
    out: dict[str, float | str] = {}
    for kv in pairs or []:
        name, sep, value = kv.partition("=")
        try:
            if not sep or not name:
                raise ValueError
            out[name] = float(value) if name.startswith("init.") else value
        except ValueError:
            raise UsageError(f"--set {kv}: expected NAME=NUMBER") from None
    return out


def cmd_interp(args: argparse.Namespace) -> int:
    from . import interp
    from .files import write_whole
    from .lower import lower

    fe = _checked(args.spec, args.real)
    if fe.model is None:
        return EXIT_SPEC
    controller = lower(fe.model, args.spec, fe.source.text, real=args.real)
    params = _parse_sets(args.set)
    out = io.StringIO() if args.trace else None
    ended: dict = {}
    try:
        code = interp.run(controller, args.input, out, params, summary=sys.stderr, report=ended)
    except (interp.InputError, interp.ParamError) as e:
        raise UsageError(str(e)) from None
    except OSError as e:
        raise UsageError(f"cannot read {args.input}: {e.strerror or e}") from None
    if out is not None:  # like the binary: the trace appears whole, or not at all
        write_whole(args.trace, out.getvalue())
    print(outcome_line(ended))  # as `reactc run` says it
    if args.trace:
        print(f"trace: {args.trace}")
    return code


def cmd_plot(args: argparse.Namespace) -> int:
    from .plot import plot

    plot(args.trace, args.output, report=args.report, world=args.world, spec=args.spec, only=args.only,
         window=args.time, real=args.real)
    if not args.quiet:
        print(f"plot: {args.output}")
    return EXIT_OK


def cmd_refine(args: argparse.Namespace) -> int:
    """Exit 0 when NEW refines OLD, 1 when it does not, 2 for usage (a spec with errors)."""
    from .build import render_files
    from .checks.refine import mapping_text, refine
    from .diagnostics import Diagnostics, render_all
    from .refinement import c_changes, structure_changes

    old, new = _checked(args.old, args.real), _checked(args.new, args.real)
    if old.model is None or new.model is None:
        raise UsageError("refine compares two specs that check; fix the errors above first")
    diags = Diagnostics()
    verdicts = refine(old.model, new.model, args.old, diags)
    if not verdicts:
        raise UsageError(f"{args.old} and {args.new} have no task with a partition in common")
    if diags.items:
        print(render_all(new.source, diags), file=sys.stderr)
    for v in verdicts:
        print(mapping_text(v) if v.refines else f"{v.task}: does not refine")
    for line in structure_changes(old.model, new.model, old.source.text, new.source.text):
        print(f"changed: {line}")
    if args.c:
        old_c = next(t for n, t in render_files(old, line_directives=False, real=args.real).items()
                     if n.endswith(".c") and n != "main.c")
        new_c = next(t for n, t in render_files(new, line_directives=False, real=args.real).items()
                     if n.endswith(".c") and n != "main.c")
        other = c_changes(old_c, new_c)
        if not other:
            print("C: the new controller differs from the old only by new case labels, new reaction "
                  "functions and their enum entries")
        else:
            print("C: the new controller also changes:")
            for line in other:
                print(f"  {line}")
    return EXIT_OK if all(v.refines for v in verdicts) else EXIT_SPEC


def cmd_graph(args: argparse.Namespace) -> int:
    """The task graph (DOT, or SVG/PNG through Graphviz's dot) and a map of each partition
    beside it. A spec whose partition is broken is still drawn, its gaps and overlaps in
    red, and the exit is 1 as for `check`."""
    from .pictures.render import graph_files

    fe = _checked(args.spec, args.real)
    written, notes = graph_files(fe, Path(args.output), maps=not args.no_maps)
    for note in notes:
        print(note, file=sys.stderr)
    for path in written:
        print(f"wrote {path}")
    return EXIT_OK if fe.model is not None else EXIT_SPEC


def cmd_report(args: argparse.Namespace) -> int:
    from .pictures.report import write_report

    fe = _checked(args.spec, args.real)
    code = write_report(fe, Path(args.output), args.scenario, args.set or [])
    print(f"wrote {args.output}")
    return code


def cmd_sweep(args: argparse.Namespace) -> int:
    from . import sweep

    if args.list_keys:
        return _list_keys(args)
    if args.output is None:
        raise UsageError("sweep needs -o DIR, the directory for episodes.csv, summary.json and sweep.png")
    o = sweep.Options(specs=args.specs, scenario=args.scenario, sets=args.set or [], vary=args.vary or [],
                      jitter=args.jitter or [], sample=args.sample, runs=args.runs, seed=args.seed,
                      jobs=args.jobs if args.jobs is not None else (os.cpu_count() or 1),
                      scheduler=args.scheduler, output=args.output, resume=args.resume, json=args.json,
                      success=args.success.split(","), plot=not args.no_plot, batch_size=args.batch_size,
                      backend=args.backend, model=args.model, real=args.real)
    return sweep.run(o)


def _list_keys(args: argparse.Namespace) -> int:
    """What --vary and --jitter can name: the first spec's params and the world's keys (the
    sim's, or the mujoco backend's for its --model)."""
    from .build import cached_binary
    from .sweep import collect_keys

    fe = _checked(args.specs[0], args.real)
    if fe.model is None:
        return EXIT_SPEC
    if args.model is not None and args.backend != "mujoco":
        raise UsageError("--model is the mujoco backend's MJCF model; it needs --backend mujoco")
    if args.backend == "mujoco" and args.model is None:
        raise UsageError("--backend mujoco needs --model F.xml, the MJCF model of the world")
    binary, _ = cached_binary(fe, prefix_of(fe.model.spec.name), args.real)
    keys = collect_keys(fe, binary, args.scenario, args.set or [], args.backend, args.model)
    width = max([24, *(len(k.name) for k in keys.values())])
    for k in keys.values():
        if k.kind == "string":
            continue
        where = "param" if k.is_param else args.backend
        print(f"{k.name:<{width}} {where:<6} {k.kind:<4} {k.base:<10g} [{k.low:g}, {k.high:g}]")
    return EXIT_OK


def cmd_lsp(args: argparse.Namespace) -> int:
    """The language server on stdin and stdout (reactc/lsp/, the `lsp` extra)."""
    try:
        from .lsp.server import run
    except ImportError as e:
        if (e.name or "").split(".")[0] not in ("pygls", "lsprotocol"):
            raise
        raise UsageError("the language server needs pygls: pip install 'reactc[lsp]'") from None
    return run(args.real)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="reactc", description="Compile reaction specs to C controllers.")
    p.add_argument("--version", action="version", version=f"reactc {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    c = sub.add_parser("check", help="check specs and print diagnostics")
    c.add_argument("specs", nargs="+", metavar="SPEC")
    c.add_argument("-q", "--quiet", action="store_true", help="print only diagnostics")
    _real_flag(c)
    c.set_defaults(func=cmd_check)

    c = sub.add_parser("fmt", help="rewrite specs in the canonical layout (--check: only say which are not)",
                       description="Rewrite each SPEC in place in the one canonical layout of a spec "
                       "(docs/fmt.md); a spec already in it is not touched. - reads stdin and writes the "
                       "formatted text to stdout. Exit 1 when a spec has syntax errors (it is left as it was) "
                       "or, with --check, when one is not formatted.")
    c.add_argument("specs", nargs="+", metavar="SPEC")
    c.add_argument("--check", action="store_true",
                   help="change nothing; print a diff of each spec that is not formatted and exit 1")
    c.set_defaults(func=cmd_fmt)

    c = sub.add_parser("compile", help="write DIR/<name>.h, <name>.c, main.c and Makefile")
    _compile_flags(c)
    c.set_defaults(func=cmd_compile)

    b = sub.add_parser("build", help="compile, then make: the binary is DIR/<name>")
    _compile_flags(b)
    b.add_argument("-q", "--quiet", action="store_true")
    b.set_defaults(func=cmd_build)

    r = sub.add_parser("run", help="build into a cache and run against a backend")
    r.add_argument("spec", metavar="SPEC")
    r.add_argument("--backend", default="sim", choices=["sim", "replay", "mujoco"])
    r.add_argument("--model", metavar="F.xml", help="the mujoco backend's MJCF model (docs/mujoco.md)")
    r.add_argument("--scenario", metavar="F")
    r.add_argument("--input", metavar="F")
    r.add_argument("--trace", metavar="F")
    r.add_argument("--report", metavar="F")
    r.add_argument("--set", action="append", metavar="NAME=VALUE")
    r.add_argument("--world", metavar="F", help="the sim's world trace: one row of ground truth per period")
    _real_flag(r)
    r.set_defaults(func=cmd_run)

    g = sub.add_parser("plot", help="draw a run's trace: panels against time, halts, the impact, the world",
                       description="Draw TRACE as stacked panels against time: the task, subspace and "
                       "reaction of each period as bands, bool columns as 0/1 bands, the others as "
                       "curves; the halt and impact from --report; the gripper against the cylinder "
                       "from the sim's --world trace. docs/plot.md says how columns are told apart.")
    g.add_argument("trace", metavar="TRACE.csv")
    g.add_argument("--report", metavar="R.json", help="the run's report: its halt, outcome and impact")
    g.add_argument("--world", metavar="W.csv", help="the run's world trace (--set sim.world_trace=W.csv)")
    g.add_argument("--spec", metavar="SPEC", help="the spec the trace is of: the exact kind of each column")
    g.add_argument("--only", metavar="NAME[,NAME...]",
                   help="these panels, in this order: columns, task, subspace, reaction, world:x, "
                   "world:y, world:top")
    g.add_argument("--time", metavar="T0:T1", help="only the periods from T0 to T1 s (either may be left out)")
    g.add_argument("-o", "--output", required=True, metavar="F.png|F.svg")
    g.add_argument("-q", "--quiet", action="store_true")
    _real_flag(g)
    g.set_defaults(func=cmd_plot)

    f = sub.add_parser("refine", help="prove that NEW's partitions refine OLD's (exit 0 yes, 1 no)")
    f.add_argument("old", metavar="OLD")
    f.add_argument("new", metavar="NEW")
    f.add_argument("--c", action="store_true", help="also compare the two generated controllers")
    _real_flag(f)
    f.set_defaults(func=cmd_refine)

    g = sub.add_parser("graph", help="draw the task graph and the partitions (F.dot, F.svg or F.png)")
    g.add_argument("spec", metavar="SPEC")
    g.add_argument("-o", "--output", required=True, metavar="F",
                   help="F.dot (DOT text), F.svg or F.png (rendered by Graphviz's dot); each partition's "
                        "map goes beside it as F.TASK.partition.svg (.png)")
    g.add_argument("--no-maps", action="store_true", help="draw the task graph only")
    _real_flag(g)
    g.set_defaults(func=cmd_graph)

    h = sub.add_parser("report", help="one self-contained HTML page: the spec, its graph, a sim run and its plots")
    h.add_argument("spec", metavar="SPEC")
    h.add_argument("--scenario", metavar="F")
    h.add_argument("--set", action="append", metavar="KEY=VALUE")
    h.add_argument("-o", "--output", required=True, metavar="F.html")
    _real_flag(h)
    h.set_defaults(func=cmd_report)

    w = sub.add_parser("sweep", help="run many simulated episodes; success and impact rates with intervals",
                       description="Run each SPEC over the same simulated episodes: a grid (--vary KEY=LO:HI:N) "
                       "or random sample (--vary KEY=LO:HI --sample N) of scenario keys or params, --runs "
                       "episodes per point, each with its own world seed from --seed. Writes DIR/episodes.csv, "
                       "summary.json and sweep.png.")
    w.add_argument("specs", nargs="+", metavar="SPEC")
    w.add_argument("--scenario", metavar="F", help="the base world (sim scenario file)")
    w.add_argument("--backend", default="sim", choices=["sim", "mujoco"],
                   help="the world every episode runs in (default sim; mujoco needs --model)")
    w.add_argument("--model", metavar="F.xml", help="the mujoco backend's MJCF model (docs/mujoco.md)")
    w.add_argument("--set", action="append", metavar="KEY=VALUE", help="a param or scenario key for every episode")
    w.add_argument("--vary", action="append", metavar="KEY=LO:HI[:N]",
                   help="a grid of N values from LO to HI (several make the product), or a range for --sample")
    w.add_argument("--sample", type=int, metavar="N", help="draw N points uniformly from the LO:HI ranges")
    w.add_argument("--jitter", action="append", metavar="KEY=SIGMA",
                   help="Gaussian noise on a key, drawn per episode (truncated to the key's range)")
    w.add_argument("--runs", type=int, default=100, metavar="N", help="episodes per point (default 100)")
    w.add_argument("--seed", type=int, default=1, metavar="S", help="fixes every world seed and draw (default 1)")
    w.add_argument("--jobs", type=int, metavar="N", help="controller processes at once (default: the cores)")
    w.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the batches on a Dask cluster")
    w.add_argument("--success", default="grasped", metavar="OUTCOME[,...]",
                   help="outcomes that count as success (default grasped)")
    w.add_argument("-o", "--output", metavar="DIR")
    w.add_argument("--resume", action="store_true", help="finish an interrupted sweep in DIR")
    w.add_argument("--json", action="store_true", help="print summary.json to stdout")
    w.add_argument("--no-plot", action="store_true", help="do not draw sweep.png")
    w.add_argument("--batch-size", type=int, default=250, metavar="N",
                   help="episodes per controller process (default 250; a resumed sweep keeps its own)")
    w.add_argument("--list-keys", action="store_true", help="list the keys --vary and --jitter take, and exit")
    _real_flag(w)
    w.set_defaults(func=cmd_sweep)

    i = sub.add_parser("interp", help="run the reference interpreter on a replay input")
    i.add_argument("spec", metavar="SPEC")
    i.add_argument("--input", required=True, metavar="F")
    i.add_argument("--trace", metavar="F")
    i.add_argument("--set", action="append", metavar="NAME=VALUE")
    _real_flag(i)
    i.set_defaults(func=cmd_interp)

    s = sub.add_parser("lsp", help="the language server, on stdin and stdout (docs/lsp.md)",
                       description="Serve the Language Server Protocol on stdin and stdout: the checker's "
                       "diagnostics as you type, hover, go to definition, completion and formatting. "
                       "Needs the lsp extra: pip install 'reactc[lsp]'. --real float proves the partitions "
                       "in single precision (so does the initialization option {\"real\": \"float\"}).")
    _real_flag(s)
    s.set_defaults(func=cmd_lsp)

    # The embedded targets: build --target, run --target, size (reactc/cli_embedded.py).
    from .cli_embedded import add_commands
    add_commands(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    from .files import quiet_stdio

    with quiet_stdio():  # a closed pipe (`reactc check ... | head`) ends no command early
        return _dispatch(argv)


def _dispatch(argv: list[str] | None) -> int:
    from .files import StdioError

    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse already printed the usage message
        return EXIT_OK if e.code == 0 else EXIT_USAGE
    if getattr(args, "func", None) is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        code = args.func(args)
        sys.stdout.flush()
        return code
    except StdioError as e:  # not a closed pipe: a full disk, an I/O error
        print(f"reactc: error: {e.strerror}", file=sys.stderr)
        return EXIT_USAGE
    except UsageError as e:
        print(f"reactc: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130
    except Exception as e:  # noqa: BLE001 - a compiler bug: say so, in one paragraph
        if os.environ.get("REACTC_TRACEBACK"):
            raise
        print(f"reactc: internal error: {type(e).__name__}: {e}\n"
              "This is a bug in reactc, not in your spec. Please report it with the spec; "
              "REACTC_TRACEBACK=1 shows where it happened.", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
