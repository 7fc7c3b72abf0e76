"""compile, build and run: the commands that go past checking."""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path

from . import __version__
from .emit import render, write_atomically
from .lower import lower
from .resources import runtime_dir, templates_dir

EXIT_OK, EXIT_SPEC, EXIT_USAGE = 0, 1, 2


def _usage_error(msg: str) -> Exception:
    from .cli import UsageError

    return UsageError(msg)


def cache_root() -> Path:
    base = os.environ.get("REACTC_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "reactc")
    return Path(base) / __version__


def runtime_build_dir() -> Path:
    """Where the runtime libraries are built: beside the sources if writable, else the cache."""
    rt = runtime_dir()
    if os.access(rt, os.W_OK):
        return rt / "build"
    return cache_root() / "runtime"


def compile_spec(spec: str, out_dir: Path, line_directives: bool = True) -> int:
    from .cli import front_end, report

    source, diags, model = front_end(spec)
    report(source, diags)
    if model is None:
        return EXIT_SPEC
    files = render(lower(model, spec, source.text, line_directives), str(runtime_build_dir()))
    try:
        write_atomically(files, out_dir)
    except OSError as e:
        raise _usage_error(str(e)) from None
    return EXIT_OK


def make(out_dir: Path, name: str) -> Path:
    """Run make in a compiled controller's directory; C errors are a compiler bug."""
    done = subprocess.run(["make", "-s", "-C", str(out_dir)], capture_output=True, text=True)
    if done.returncode != 0:
        text = (done.stdout + done.stderr).strip()
        generated = "runtime" not in text or f"{name}.c" in text or "main.c" in text
        what = ("the generated C did not compile: this is a bug in reactc, please report it "
                "with the spec and this output" if generated else "building the runtime failed")
        raise _usage_error(f"{what}\n{text}")
    return out_dir / name


def _prefix(spec: str) -> str | None:
    from .cli import front_end

    _, _, model = front_end(spec)
    if model is None:
        return None
    from .lower import mangle

    return mangle(model.spec.name)


def cmd_compile(args: argparse.Namespace) -> int:
    return compile_spec(args.spec, Path(args.output), not args.no_line)


def cmd_build(args: argparse.Namespace) -> int:
    status = compile_spec(args.spec, Path(args.output), not args.no_line)
    if status != EXIT_OK:
        return status
    binary = make(Path(args.output), _prefix(args.spec) or "")
    if not args.quiet:
        print(f"built {binary}")
    return EXIT_OK


def _cache_key(spec: str) -> str:
    h = hashlib.sha256()
    h.update(__version__.encode())
    h.update(os.path.abspath(spec).encode())
    try:
        h.update(Path(spec).read_bytes())
    except OSError as e:
        raise _usage_error(f"cannot read {spec}: {e.strerror or e}") from None
    for t in sorted(templates_dir().iterdir()):
        h.update(t.name.encode())
        h.update(t.read_bytes())
    return h.hexdigest()[:16]


def cmd_run(args: argparse.Namespace) -> int:
    from .cli import front_end

    _, _, model = front_end(args.spec)
    if model is None:
        return compile_spec(args.spec, Path(os.devnull))  # reports the diagnostics, exits 1
    out_dir = cache_root() / "build" / _cache_key(args.spec)
    if compile_spec(args.spec, out_dir) != EXIT_OK:
        return EXIT_SPEC
    from .lower import mangle

    binary = make(out_dir, mangle(model.spec.name))
    print(f"reactc: compiled {args.spec} and built {binary}", file=sys.stderr)
    report = args.report
    if report is None and args.backend == "sim":
        report = str(out_dir / "last-report.json")
    cmd = [str(binary), "--backend", args.backend]
    for flag in ("scenario", "input", "trace"):
        value = getattr(args, flag)
        if value is not None:
            cmd += [f"--{flag}", value]
    if report is not None:
        for d in {os.path.dirname(report)} | ({os.path.dirname(args.trace)} if args.trace else set()):
            if d:
                os.makedirs(d, exist_ok=True)
        cmd += ["--report", report]
    for kv in args.set or []:
        cmd += ["--set", kv]
    code = subprocess.run(cmd).returncode
    if report is not None and os.path.exists(report) and code != EXIT_USAGE:
        _summarise(report, args.trace)
    return code


def _summarise(report: str, trace: str | None) -> None:
    try:
        data = json.loads(Path(report).read_text())
    except (OSError, ValueError):
        return
    parts = [f"outcome: {data.get('outcome')}"]
    if "impact" in data:
        parts.append("impact" if data["impact"] else "no impact")
    if "cycles" in data:
        parts.append(f"{data['cycles']} periods")
    print(", ".join(parts))
    if trace:
        print(f"trace: {trace}")
    print(f"report: {report}")


def _parse_sets(pairs: list[str] | None) -> dict[str, float]:
    out = {}
    for kv in pairs or []:
        name, sep, value = kv.partition("=")
        try:
            if not sep:
                raise ValueError
            out[name] = {"true": 1.0, "false": 0.0}.get(value, None) if value in ("true", "false") else float(value)
        except ValueError:
            raise _usage_error(f"--set {kv}: expected NAME=NUMBER") from None
    return out


def cmd_interp(args: argparse.Namespace) -> int:
    from . import interp
    from .cli import front_end, report

    source, diags, model = front_end(args.spec)
    report(source, diags)
    if model is None:
        return EXIT_SPEC
    controller = lower(model, args.spec, source.text)
    params = _parse_sets(args.set)
    out = io.StringIO() if args.trace else None
    try:
        code = interp.run(controller, args.input, out, params)
    except interp.InputError as e:
        raise _usage_error(str(e)) from None
    except (KeyError, ValueError) as e:
        raise _usage_error(f"--set: {e}") from None
    except OSError as e:
        raise _usage_error(f"cannot read {args.input}: {e.strerror or e}") from None
    if out is not None:  # like the binary: the trace appears whole, or not at all
        try:
            write_atomically({Path(args.trace).name: out.getvalue()}, Path(args.trace).parent)
        except OSError as e:
            raise _usage_error(f"cannot write {args.trace}: {e}") from None
    return code


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Register the commands beyond `check`."""
    c = sub.add_parser("compile", help="write DIR/<name>.h, <name>.c, main.c and Makefile")
    c.add_argument("spec", metavar="SPEC")
    c.add_argument("-o", "--output", required=True, metavar="DIR")
    c.add_argument("--no-line", action="store_true", help="emit no #line directives")
    c.set_defaults(func=cmd_compile)

    b = sub.add_parser("build", help="compile, then make: the binary is DIR/<name>")
    b.add_argument("spec", metavar="SPEC")
    b.add_argument("-o", "--output", required=True, metavar="DIR")
    b.add_argument("--no-line", action="store_true", help="emit no #line directives")
    b.add_argument("-q", "--quiet", action="store_true")
    b.set_defaults(func=cmd_build)

    r = sub.add_parser("run", help="build into a cache and run against a backend")
    r.add_argument("spec", metavar="SPEC")
    r.add_argument("--backend", default="sim", choices=["sim", "replay"])
    r.add_argument("--scenario", metavar="F")
    r.add_argument("--input", metavar="F")
    r.add_argument("--trace", metavar="F")
    r.add_argument("--report", metavar="F")
    r.add_argument("--set", action="append", metavar="NAME=VALUE")
    r.set_defaults(func=cmd_run)

    i = sub.add_parser("interp", help="run the reference interpreter on a replay input")
    i.add_argument("spec", metavar="SPEC")
    i.add_argument("--input", required=True, metavar="F")
    i.add_argument("--trace", metavar="F")
    i.add_argument("--set", action="append", metavar="NAME=VALUE")
    i.set_defaults(func=cmd_interp)
