"""The controller on a microcontroller (docs/embedded.md): cross-compile the step for a
Cortex-M target, size it (text, rodata, RAM, stack), and replay a trace through it on
QEMU with the bare-metal harness of runtime/embedded, counting instructions per step."""

from __future__ import annotations

import os
import re
import shutil
import statistics
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from .errors import UsageError
from .facts import RAN, strict_cflags
from .resources import runtime_dir
from .targets import Target


def strict() -> list[str]:
    """The strict flags (runtime/strict.mk), and -Wdouble-promotion: on an M4F a double is
    soft-float, so a float silently promoted to one would be a cost worth a warning."""
    return [*strict_cflags(), "-Wdouble-promotion"]


SIZE_FLAGS = ["-Os", "-ffunction-sections", "-fdata-sections", "-fstack-usage",
              "-fcallgraph-info=su"]
HARNESS = ["startup.c", "semihost.c", "syscalls.c", "harness.c"]
# The runtime's platform-free core that the harness is a platform of (runtime/src): the
# number format, the buffered writer and line reader, the trace writer and the trace reader.
RUNTIME_CORE = ["rt_value.c", "rt_io.c", "rt_trace_write.c", "rt_trace_read.c"]
# QEMU's -icount shift: each instruction takes 2^shift ns of virtual time, so that the
# SysTick (25 MHz on the MPS2 boards) advances 25.6 ticks per instruction: every step is
# counted to the instruction (the harness calibrates the ratio on a loop of known length).
ICOUNT_SHIFT = 10


def missing_tools(t: Target, run: bool = False) -> list[str]:
    tools = [t.cc] + ([f"{t.prefix}nm", f"{t.prefix}size"] if t.prefix else ["nm", "size"])
    if run and t.machine:
        tools.append("qemu-system-arm")
    return [x for x in tools if shutil.which(x) is None]


def need_tools(t: Target, run: bool = False) -> None:
    """UsageError naming the tools the target needs that are not installed."""
    missing = missing_tools(t, run)
    if missing:
        raise UsageError(f"target {t.name} needs {', '.join(missing)} (on Debian: apt-get install "
                         "gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm)")


def _run(cmd: list[str], what: str, cwd: Path | None = None) -> str:
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
    if done.returncode != 0:
        raise UsageError(f"{what} failed:\n$ {' '.join(cmd)}\n{(done.stdout + done.stderr).strip()}")
    return done.stdout + done.stderr


def compile_object(t: Target, c_file: Path, out_dir: Path, extra: tuple[str, ...] = ()) -> Path:
    """c_file at -Os with the strict flags, for sizing: out_dir/<stem>.o, .su and .ci."""
    obj = out_dir / (c_file.stem + ".o")
    _run([t.cc, *t.flags, *strict(), *SIZE_FLAGS, *extra, "-c", str(c_file), "-o", str(obj)],
         f"compiling {c_file.name} for {t.name}", cwd=out_dir)
    return obj


def build_target(t: Target, out_dir: Path, name: str) -> dict[str, Path]:
    """Cross-compile the step of the controller compiled in out_dir (its <name>.c and
    <name>_embedded.c) for target t: the object <name>.o (strict, -Os) and, for a target QEMU
    runs, the harness image <name>.elf."""
    out = {"object": compile_object(t, out_dir / f"{name}.c", out_dir)}
    if t.machine is not None:
        out["elf"] = link_harness(t, out_dir, name)
    return out


def link_harness(t: Target, d: Path, name: str) -> Path:
    return link_image(t, d / f"{name}.elf", [d / f"{name}_embedded.c", d / f"{name}.c"], [d])


def link_image(t: Target, elf: Path, sources: list[Path], includes: list[Path]) -> Path:
    """The harness image: the harness, linked with a controller's sources (the generated
    <name>.c and its <name>_embedded.c, or another controller bound to hx.h)."""
    hx = runtime_dir() / "embedded"
    rt = runtime_dir()
    srcs = [str(hx / s) for s in HARNESS] + [str(rt / "src" / f) for f in RUNTIME_CORE] + [str(s) for s in sources]
    _run([t.cc, *t.flags, *strict(), "-Os", "-ffunction-sections", "-fdata-sections", f"-I{hx}",
          f"-I{rt / 'include'}", *(f"-I{i}" for i in includes),
          *t.hx_limits, "--specs=nano.specs", "-nostartfiles", "-T", str(hx / t.ld), "-Wl,--gc-sections",
          "-u", "_printf_float", *srcs, "-lm", "-o", str(elf)], f"linking the {t.name} harness", cwd=elf.parent)
    return elf


# ---- sizes ---------------------------------------------------------------------------------

@dataclass
class Sizes:
    target: str
    functions: dict[str, int] = field(default_factory=dict)  # text bytes per function
    text: int = 0  # the controller's own code
    rodata: int = 0
    rodata_objects: dict[str, int] = field(default_factory=dict)  # the named const objects, by name
    data: int = 0  # initialised globals (none: the controller has no globals)
    bss: int = 0
    state: int = 0
    inputs: int = 0
    outputs: int = 0
    step_text: int = 0  # the functions the step can call (the call graph), the step included
    api_text: int = 0  # what reset, set_param and step can call: what a board's loop links
    stack: int = 0  # the worst path from <name>_step, its own frames
    stack_calls: list[str] = field(default_factory=list)  # callees without a frame size (libm, libgcc)
    linked_text: int | None = None  # with what it pulls from libm, libc and libgcc
    linked_rodata: int | None = None
    # what the requirements' monitors cost: the differences from the same spec without them
    requirements: int = 0
    monitor_state: int = 0
    monitor_text: int = 0
    monitor_step_text: int = 0


def _sections(t: Target, obj: Path) -> list[tuple[str, int]]:
    out = _run([f"{t.prefix}size", "-A", str(obj)], "size")
    rows = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[1].isdigit():
            rows.append((parts[0], int(parts[1])))
    return rows


def _symbols(t: Target, obj: Path) -> list[tuple[str, str, int]]:
    out = _run([f"{t.prefix}nm", "-S", "--size-sort", "-t", "d", str(obj)], "nm")
    rows = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4:
            rows.append((parts[3], parts[2], int(parts[1])))
    return rows


def _graph(ci: Path) -> tuple[dict[str, int], dict[str, list[str]]]:
    """Frame sizes and call edges from gcc's -fcallgraph-info=su file (VCG)."""
    text = ci.read_text()
    frames, edges = {}, {}
    for m in re.finditer(r'node:\s*\{\s*title:\s*"([^"]+)"\s*label:\s*"([^"]*)"', text):
        sm = re.search(r"(\d+) bytes \((static|dynamic|bounded)", m.group(2).replace("\\n", " "))
        if sm:
            frames[m.group(1)] = int(sm.group(1))
    for m in re.finditer(r'edge:\s*\{\s*sourcename:\s*"([^"]+)"\s*targetname:\s*"([^"]+)"', text):
        edges.setdefault(m.group(1), []).append(m.group(2))
    return frames, edges


def _reachable(ci: Path, root: str) -> set[str]:
    """The functions (by name) that root can call, root included."""
    frames, edges = _graph(ci)
    start = [n for n in frames if n == root or n.endswith(f":{root}")]
    seen, todo = set(start), list(start)
    while todo:
        for n in edges.get(todo.pop(), []):
            if n not in seen:
                seen.add(n)
                todo.append(n)
    return {n.split(":")[-1] for n in seen}


def _stack(ci: Path, root: str) -> tuple[int, list[str]]:
    """The deepest stack from root through the call graph gcc wrote (-fcallgraph-info=su):
    the sum of the frames along the worst path, and the callees whose frames are unknown."""
    frames, edges = _graph(ci)
    unknown: set[str] = set()

    def worst(node: str, seen: frozenset) -> int:
        if node not in frames:
            unknown.add(node.split(":")[-1])
            return 0
        below = [worst(n, seen | {node}) for n in edges.get(node, []) if n not in seen]
        return frames[node] + max(below, default=0)

    roots = [n for n in frames if n == root or n.endswith(f":{root}")]
    if not roots:
        return 0, []
    return worst(roots[0], frozenset()), sorted(unknown)


def _sizeof_file(name: str, d: Path) -> Path:
    f = d / "rc_sizeof.c"
    f.write_text(f'#include "{name}.h"\n'
                 f"char rc_sizeof_state[sizeof({name}_state)];\n"
                 f"char rc_sizeof_inputs[sizeof({name}_inputs)];\n"
                 f"char rc_sizeof_outputs[sizeof({name}_outputs)];\n")
    return f


def _linked_file(name: str, d: Path) -> Path:
    f = d / "rc_linked.c"
    f.write_text(f'#include "{name}.h"\n'
                 "void rc_entry(void);\n"
                 "void rc_entry(void)\n{\n"
                 f"    static {name}_state s;\n    static {name}_inputs in;\n"
                 f"    static {name}_outputs out;\n    {name}_reset(&s, &out);\n"
                 f"    for (;;)\n        (void){name}_step(&s, (const {name}_inputs *)&in, &out);\n}}\n")
    return f


def measure(t: Target, d: Path, name: str, c_file: Path | None = None, step: str | None = None,
            api: tuple[str, ...] = ()) -> Sizes:
    """Sizes of the controller compiled in d (or of another C file, c_file, such as the
    handwritten baseline: then `step` names its step function and `api` its reset,
    set_param and step)."""
    need_tools(t)
    s = Sizes(t.name)
    src = c_file or d / f"{name}.c"
    obj = compile_object(t, src, d, (f"-I{runtime_dir() / 'include'}",) if c_file else ())
    for sym, kind, size in _symbols(t, obj):
        if kind in "tT" and sym != "main":
            s.functions[sym] = size
        elif kind in "rR":  # gcc's switch tables (CSWTCH.n) together, as one entry
            key = "switch tables (CSWTCH)" if sym.startswith("CSWTCH.") else sym
            s.rodata_objects[key] = s.rodata_objects.get(key, 0) + size
    s.text = sum(s.functions.values())
    for sec, size in _sections(t, obj):
        # .data.rel.ro holds const tables with pointers in them (the param names), which a
        # position-independent host build relocates once at load time: read-only, so rodata.
        if sec.startswith((".rodata", ".data.rel.ro")):
            s.rodata += size
        elif sec.startswith(".data"):
            s.data += size
        elif sec.startswith(".bss"):
            s.bss += size
    ci = d / (src.stem + ".ci")
    if ci.exists():
        s.stack, s.stack_calls = _stack(ci, step or f"{name}_step")
        reach = _reachable(ci, step or f"{name}_step")
        s.step_text = sum(v for k, v in s.functions.items() if k in reach)
        roots = api or (f"{name}_reset", f"{name}_set_param", f"{name}_step")
        linked = set().union(*(_reachable(ci, r) for r in roots))
        s.api_text = sum(v for k, v in s.functions.items() if k in linked)
    if c_file is None:
        sizes = {sym: size for sym, _, size in _symbols(t, compile_object(t, _sizeof_file(name, d), d))}
        s.state, s.inputs, s.outputs = (sizes.get(f"rc_sizeof_{k}", 0) for k in ("state", "inputs", "outputs"))
        if t.prefix:  # the step as an image links it: with libm, libc and libgcc
            lobj = compile_object(t, _linked_file(name, d), d)
            elf = d / "rc_linked.elf"
            _run([t.cc, *t.flags, "-Os", "--specs=nano.specs", "-nostartfiles", "-Wl,--gc-sections",
                  "-Wl,-e,rc_entry", str(lobj), str(obj), "-lm", "-o", str(elf)], "linking the step alone")
            secs = dict(_sections(t, elf))
            s.linked_text = secs.get(".text", 0)
            s.linked_rodata = sum(v for k, v in secs.items() if k.startswith(".rodata"))
    return s


def size_table(s: Sizes) -> str:
    lines = [f"target {s.target} (-Os)", f"{'function':<40} {'text':>7}"]
    for fn, size in sorted(s.functions.items(), key=lambda kv: -kv[1]):
        lines.append(f"{fn:<40} {size:>7}")
    lines.append(f"{'total':<40} {s.text:>7}")
    lines.append(f"{'the step and what it calls':<40} {s.step_text:>7}")
    lines.append(f"{'reset, set_param, step and their calls':<40} {s.api_text:>7}")
    lines.append(f"rodata {s.rodata} B, data {s.data} B, bss {s.bss} B")
    named = sorted(s.rodata_objects.items(), key=lambda kv: -kv[1])
    unnamed = s.rodata - sum(v for _, v in named)
    if named or unnamed > 0:
        parts = [f"{k} {v}" for k, v in named] + ([f"strings and other unnamed {unnamed}"] if unnamed > 0 else [])
        lines.append("rodata by object: " + ", ".join(parts))
    lines.append(f"RAM: state {s.state} B, inputs {s.inputs} B, outputs {s.outputs} B")
    if s.requirements:
        lines.append(f"requirements ({s.requirements}): state {s.monitor_state} B, text {s.monitor_text} B "
                     f"({s.monitor_step_text} B of it in the step and what it calls)")
    calls = f" (plus {', '.join(s.stack_calls)})" if s.stack_calls else ""
    lines.append(f"stack: {s.stack} B on the worst path from the step{calls}")
    if s.linked_text is not None:
        lines.append(f"linked with libm, libc and libgcc: text {s.linked_text} B, rodata {s.linked_rodata} B")
    return "\n".join(lines)


# ---- running under QEMU -----------------------------------------------------------------------

@dataclass
class Run:
    code: int
    instructions: list[int]
    stderr: str

    @property
    def worst(self) -> tuple[int, int]:
        """(max instructions, the 0-based step index where it was)."""
        m = max(self.instructions)
        return m, self.instructions.index(m)

    @property
    def median(self) -> float:
        return statistics.median(self.instructions)


def target_sets(sets: list[str] | tuple[str, ...]) -> list[str]:
    """--set flags as the harness takes them: init.EFFECTOR=V as is, a param as set.NAME=V."""
    out = []
    for kv in sets:
        name, sep, value = kv.partition("=")
        if not sep or not name:
            raise UsageError(f"--set {kv}: expected NAME=VALUE")
        value = {"true": "1", "false": "0"}.get(value, value)
        out.append(f"{name}={value}" if name.startswith("init.") else f"set.{name}={value}")
    return out


def _qemu_arg(text: str) -> str:
    return text.replace(",", ",,")


def run_qemu(t: Target, elf: Path, input_csv: Path, trace: Path | None, inits: list[str],
             timeout: float = 600) -> Run:
    """Replay input_csv through the harness image on QEMU; the trace to `trace` (written
    whole, or not at all), and the instructions of every step."""
    need_tools(t, run=True)
    if t.machine is None:
        raise UsageError(f"no QEMU board is set up for {t.name}; run cortex-m4, cortex-m3 or cortex-m0")
    with tempfile.TemporaryDirectory(prefix="reactc-qemu-") as tmp:
        w = Path(tmp)
        shutil.copyfile(input_csv, w / "in.csv")
        args = ["hx", "in=in.csv", "steps=steps.txt"] + (["trace=trace.csv"] if trace else [])
        for kv in inits:
            if " " in kv:
                raise UsageError(f"--set {kv}: no spaces in a value on the target's command line")
            args.append(kv)
        cfg = "enable=on,target=native," + ",".join(f"arg={_qemu_arg(a)}" for a in args)
        cmd = ["qemu-system-arm", "-M", t.machine, "-nographic", "-monitor", "none", "-serial", "none",
               "-icount", f"shift={ICOUNT_SHIFT}", "-semihosting-config", cfg, "-kernel", str(elf.resolve())]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, cwd=w, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise UsageError(f"QEMU did not finish in {timeout:g} s") from None
        instructions = _instructions((w / "steps.txt").read_text() if (w / "steps.txt").exists() else "")
        if trace is not None and (w / "trace.csv").exists() and done.returncode in RAN:
            trace.parent.mkdir(parents=True, exist_ok=True)
            tmp_trace = trace.with_name(f".{trace.name}.tmp{os.getpid()}")
            shutil.copyfile(w / "trace.csv", tmp_trace)
            os.replace(tmp_trace, trace)
        return Run(done.returncode, instructions, done.stdout + done.stderr)


def _instructions(text: str) -> list[int]:
    lines = text.splitlines()
    if not lines or not lines[0].startswith("# empty"):
        return []
    _, _, empty, _, n, loop = lines[0].split()
    per = (int(loop) - int(empty)) / int(n)
    return [round((int(x) - int(empty)) / per) for x in lines[1:] if x]
