"""The one compilation driver: a spec through the pipeline, each step computed once, on
first use, and kept: the front end (driver.front_end: read, parse, check), the IR
(lower), the rendered files (emit), the host binary (build: make, or the build cache) and
a target's object and image (embedded). Every command past `check` goes through a
Compilation, so no stage is run twice for one spec and one set of options."""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

from .ir import Controller
from .build import cache_key, cached_build, make, runtime_build_dir
from .driver import FrontEnd, front_end
from .errors import UsageError
from .embedded import Sizes, build_target, measure, need_tools
from .emit import render, render_embedded, vendor_trees, write_atomically
from .lower import lower
from .targets import target


@dataclass(frozen=True)
class Options:
    """How a spec is compiled: what compile, build, run, size and interp take."""

    real: str = "double"  # the C type of the language's real: double, or float (--real float)
    line_directives: bool = True  # #line directives back to the spec (--no-line: off)
    standalone: bool = False  # the directory carries the runtime (--standalone)
    target: str = "host"  # host, or a Cortex-M target (--target, docs/embedded.md)

    def words(self) -> list[str]:
        """The options that differ from the defaults, as `name=value` words (the build cache
        keys a binary on them; the defaults add none, so a default build keeps its key)."""
        default = Options()
        return [f"{k}={v}" for k, v in vars(self).items() if v != getattr(default, k)]


class Compilation:
    """One spec and its options. `front` is the front end's result; the later steps are
    properties computed when first asked for: ir, files, glue, binary. Without options, the
    real type is the one the front end proved the partitions in (the model's)."""

    def __init__(self, front: FrontEnd, options: Options | None = None):
        if options is None:
            options = Options(real=front.model.real) if front.model is not None else Options()
        self.front = front
        self.options = options

    @classmethod
    def of(cls, path: str, options: Options = Options(), report: bool = True) -> Compilation:
        """The compilation of the spec at path, proven in the arithmetic of options.real; its
        diagnostics printed to stderr (report)."""
        front = front_end(path, options.real)
        if report:
            front.report()
        return cls(front, options)

    @property
    def path(self) -> str:
        return self.front.path

    @property
    def ok(self) -> bool:
        """The spec checked without errors: the later steps can run."""
        return self.front.model is not None

    @cached_property
    def ir(self) -> Controller:
        model = self.front.model
        assert model is not None, "a Compilation goes past the front end only for a spec without errors"
        return lower(model, self.front.path, self.front.source.text, self.options.line_directives,
                     self.options.real)

    @property
    def prefix(self) -> str:
        """The controller's C prefix: its files are <prefix>.c and .h, its binary <prefix>."""
        return self.ir.prefix

    @cached_property
    def files(self) -> dict[str, str]:
        """The controller's files as text, by name: <prefix>.h, <prefix>.c, main.c, Makefile."""
        try:
            return render(self.ir, str(runtime_build_dir()), self.options.standalone)
        except ValueError as e:  # a path that cannot be written into a Makefile
            raise UsageError(str(e)) from None

    @cached_property
    def glue(self) -> tuple[str, str]:
        """The binding to the bare-metal harness (runtime/embedded/hx.h): (file name, text)."""
        return render_embedded(self.ir)

    def write(self, out_dir: Path) -> None:
        """Write the files into out_dir, all or none; standalone: with a copy of the runtime."""
        try:
            write_atomically(self.files, out_dir, vendor_trees() if self.options.standalone else None)
        except OSError as e:
            raise UsageError(str(e)) from None

    def build(self, out_dir: Path) -> Path:
        """Write the files into out_dir and make the host binary there; its path."""
        self.write(out_dir)
        return make(out_dir, self.prefix)

    @property
    def cache_key(self) -> str:
        return cache_key(self.front.path, self.front.source.text, self.options.words())

    @cached_property
    def binary(self) -> tuple[Path, bool]:
        """The host binary from the build cache, built there first if it is not: (path,
        whether it was built now)."""
        return cached_build(self.cache_key, self.prefix, self.build)

    def build_target(self, out_dir: Path) -> dict[str, Path]:
        """The files and the harness binding in out_dir, and the step cross-compiled for the
        target: its object and, for a board QEMU runs, the harness image (by what they are)."""
        t = target(self.options.target)
        need_tools(t)
        name, text = self.glue
        try:
            write_atomically({**self.files, name: text}, out_dir)
        except OSError as e:
            raise UsageError(str(e)) from None
        return build_target(t, out_dir, self.prefix)

    def sizes(self, work: Path) -> Sizes:
        """Text, rodata, RAM and stack of the controller compiled for the target, in work;
        with requirements, what their monitors cost: the difference from the same spec
        compiled without them."""
        t = target(self.options.target)
        need_tools(t)
        self.write(work)
        sizes = measure(t, work, self.prefix)
        model = self.front.model
        if model is not None and model.requirements:
            bare = copy.copy(model)
            bare.requirements = []
            plain = Compilation(dataclasses.replace(self.front, model=bare), self.options)
            plain.write(work.with_name(work.name + "-bare"))
            without = measure(t, work.with_name(work.name + "-bare"), self.prefix)
            sizes.requirements = len(model.requirements)
            sizes.monitor_state = sizes.state - without.state
            sizes.monitor_text = sizes.text - without.text
            sizes.monitor_step_text = sizes.step_text - without.step_text
        return sizes
