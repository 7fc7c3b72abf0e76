"""The `reactc` command line: the flags of every command (argparse), and the run of the one
given, by its module in reactc/commands/, with the errors every command shares turned into
exit codes: 0 ok, 1 the spec has errors, 2 usage or environment error (docs/exit-codes.md)."""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from . import __version__
from .errors import EXIT_OK, EXIT_USAGE, UsageError
from .facts import BACKENDS
from .files import StdioError, quiet_stdio
from .targets import TARGETS

TARGET_HELP = "host (default), cortex-m4, cortex-m3 or cortex-m0: cross-compile the step (docs/embedded.md)"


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


def _target_flag(p: argparse.ArgumentParser, help: str) -> None:
    p.add_argument("--target", default="host", choices=list(TARGETS), help=help)


def parser() -> argparse.ArgumentParser:
    """The command line of every command."""
    p = argparse.ArgumentParser(prog="reactc", description="Compile reaction specs to C controllers.")
    p.add_argument("--version", action="version", version=f"reactc {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    c = sub.add_parser("check", help="check specs and print diagnostics")
    c.add_argument("specs", nargs="+", metavar="SPEC")
    c.add_argument("-q", "--quiet", action="store_true", help="print only diagnostics")
    _real_flag(c)
    c.set_defaults(command="check")

    c = sub.add_parser("fmt", help="rewrite specs in the canonical layout (--check: only say which are not)",
                       description="Rewrite each SPEC in place in the one canonical layout of a spec "
                       "(docs/fmt.md); a spec already in it is not touched. - reads stdin and writes the "
                       "formatted text to stdout. Exit 1 when a spec has syntax errors (it is left as it was) "
                       "or, with --check, when one is not formatted.")
    c.add_argument("specs", nargs="+", metavar="SPEC")
    c.add_argument("--check", action="store_true",
                   help="change nothing; print a diff of each spec that is not formatted and exit 1")
    c.set_defaults(command="fmt")

    c = sub.add_parser("compile", help="write DIR/<name>.h, <name>.c, main.c and Makefile")
    _compile_flags(c)
    c.set_defaults(command="compile")

    b = sub.add_parser("build", help="compile, then make: the binary is DIR/<name>")
    _compile_flags(b)
    b.add_argument("-q", "--quiet", action="store_true")
    _target_flag(b, TARGET_HELP)
    b.set_defaults(command="build")

    r = sub.add_parser("run", help="build into a cache and run against a backend")
    r.add_argument("spec", metavar="SPEC")
    r.add_argument("--backend", default="sim", choices=BACKENDS)
    r.add_argument("--model", metavar="F.xml", help="the mujoco backend's MJCF model (docs/mujoco.md)")
    r.add_argument("--scenario", metavar="F")
    r.add_argument("--input", metavar="F")
    r.add_argument("--trace", metavar="F")
    r.add_argument("--report", metavar="F")
    r.add_argument("--set", action="append", metavar="NAME=VALUE")
    r.add_argument("--world", metavar="F", help="the sim's world trace: one row of ground truth per period")
    _real_flag(r)
    _target_flag(r, "run the step on a target under QEMU (cortex-m4, cortex-m3; --backend replay)")
    r.set_defaults(command="run")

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
    g.set_defaults(command="plot")

    f = sub.add_parser("refine", help="prove that NEW's partitions refine OLD's (exit 0 yes, 1 no)")
    f.add_argument("old", metavar="OLD")
    f.add_argument("new", metavar="NEW")
    f.add_argument("--c", action="store_true", help="also compare the two generated controllers")
    _real_flag(f)
    f.set_defaults(command="refine")

    g = sub.add_parser("graph", help="draw the task graph and the partitions (F.dot, F.svg or F.png)")
    g.add_argument("spec", metavar="SPEC")
    g.add_argument("-o", "--output", required=True, metavar="F",
                   help="F.dot (DOT text), F.svg or F.png (rendered by Graphviz's dot); each partition's "
                        "map goes beside it as F.TASK.partition.svg (.png)")
    g.add_argument("--no-maps", action="store_true", help="draw the task graph only")
    _real_flag(g)
    g.set_defaults(command="graph")

    h = sub.add_parser("report", help="one self-contained HTML page: the spec, its graph, a sim run and its plots")
    h.add_argument("spec", metavar="SPEC")
    h.add_argument("--scenario", metavar="F")
    h.add_argument("--set", action="append", metavar="KEY=VALUE")
    h.add_argument("-o", "--output", required=True, metavar="F.html")
    _real_flag(h)
    h.set_defaults(command="report")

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
    w.set_defaults(command="sweep")

    z = sub.add_parser("falsify", help="search the --vary box for the world that breaks a requirement",
                       description="Minimise a requirement's robustness over the box of --vary KEY=LO:HI keys "
                       "with an optimiser (CMA-ES, TPE or uniform random), each population run as batches "
                       "like a sweep's. Writes DIR/history.csv, summary.json, falsified.toml (the worst world, "
                       "a complete scenario), replay.sh, its trace and picture, and convergence.png "
                       "(docs/falsify.md).")
    z.add_argument("spec", metavar="SPEC")
    z.add_argument("--scenario", metavar="F", help="the base world (sim scenario file)")
    z.add_argument("--backend", default="sim", choices=["sim", "mujoco"],
                   help="the world every episode runs in (default sim; mujoco needs --model)")
    z.add_argument("--model", metavar="F.xml", help="the mujoco backend's MJCF model (docs/mujoco.md)")
    z.add_argument("--set", action="append", metavar="KEY=VALUE", help="a param or scenario key for every episode")
    z.add_argument("--vary", action="append", metavar="KEY=LO:HI", help="a side of the box to search")
    z.add_argument("--require", required=True, metavar="NAME",
                   help="the requirement to break: a world rule (no_impact, success)")
    z.add_argument("--method", default="cmaes", metavar="M[,M...]",
                   help="cmaes (default), tpe or random; several run in turn, each with the whole budget")
    z.add_argument("--budget", type=int, default=1000, metavar="N",
                   help="episodes per method, every run of every point counted (default 1000)")
    z.add_argument("--runs-per-point", type=int, default=1, metavar="R",
                   help="episodes of each point, each on its own fixed world seed (default 1)")
    z.add_argument("--aggregate", default="min", metavar="min|mean|quantile:Q",
                   help="a point's robustness from its runs' (default min)")
    z.add_argument("--restarts", type=int, default=9, metavar="N",
                   help="CMA-ES restarts at most, each with twice the population (IPOP; default 9)")
    z.add_argument("--population", type=int, metavar="N",
                   help="points asked for at a time (default CMA-ES's, 4 + 3 ln d)")
    z.add_argument("--minimise-distance", "--minimize-distance", action="store_true",
                   help="once falsified, search for the counterexample closest to the nominal world")
    z.add_argument("--success", default="grasped", metavar="OUTCOME[,...]",
                   help="outcomes the success rule counts (default grasped)")
    z.add_argument("--seed", type=int, default=1, metavar="S", help="fixes every world seed and draw (default 1)")
    z.add_argument("--jobs", type=int, metavar="N", help="controller processes at once (default: the cores)")
    z.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the batches on a Dask cluster")
    z.add_argument("--batch-size", type=int, default=250, metavar="N", help="episodes per controller process")
    z.add_argument("-o", "--output", required=True, metavar="DIR")
    z.add_argument("--resume", action="store_true", help="finish an interrupted falsification in DIR")
    z.add_argument("--no-plot", action="store_true", help="draw neither falsified.png nor convergence.png")
    _real_flag(z)
    z.set_defaults(command="falsify")

    i = sub.add_parser("interp", help="run the reference interpreter on a replay input")
    i.add_argument("spec", metavar="SPEC")
    i.add_argument("--input", required=True, metavar="F")
    i.add_argument("--trace", metavar="F")
    i.add_argument("--set", action="append", metavar="NAME=VALUE")
    _real_flag(i)
    i.set_defaults(command="interp")

    s = sub.add_parser("lsp", help="the language server, on stdin and stdout (docs/lsp.md)",
                       description="Serve the Language Server Protocol on stdin and stdout: the checker's "
                       "diagnostics as you type, hover, go to definition, completion and formatting. "
                       "Needs the lsp extra: pip install 'reactc[lsp]'. --real float proves the partitions "
                       "in single precision (so does the initialization option {\"real\": \"float\"}).")
    _real_flag(s)
    s.set_defaults(command="lsp")

    z = sub.add_parser("size", help="text, rodata, RAM and stack of the controller's step, per function",
                       description="Compile the controller at -Os for a target and print, per function "
                       "and in total, text and rodata; the RAM of the state, inputs and outputs; the "
                       "stack on the step's worst path (-fstack-usage, -fcallgraph-info).")
    z.add_argument("spec", metavar="SPEC")
    _target_flag(z, TARGET_HELP)
    z.add_argument("--json", action="store_true", help="print the figures as JSON")
    _real_flag(z)
    z.set_defaults(command="size")
    return p


def main(argv: list[str] | None = None) -> int:
    with quiet_stdio():  # a closed pipe (`reactc check ... | head`) ends no command early
        return _dispatch(argv)


def _dispatch(argv: list[str] | None) -> int:
    p = parser()
    try:
        args = p.parse_args(argv)
    except SystemExit as e:  # argparse already printed the usage message
        return EXIT_OK if e.code == 0 else EXIT_USAGE
    if getattr(args, "command", None) is None:
        p.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        # The command's module only: what another command needs is not imported (start-up).
        code = importlib.import_module(f".commands.{args.command}", __package__).main(args)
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
