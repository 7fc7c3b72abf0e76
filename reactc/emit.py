"""Emission: render the IR through the Jinja2 templates into the files of a controller."""

from __future__ import annotations

import os
import shutil
import tempfile
from functools import cache
from pathlib import Path

import jinja2

from . import ir
from .facts import INT_VALUE_MAX_C, KIND_C
from .cnames import make_value
from .resources import eigen_include, mujoco_paths, runtime_dir, templates_dir


@cache  # compiling the templates costs ~0.4 s; they do not change while reactc runs
def _env() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir())),
        undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
        keep_trailing_newline=True, autoescape=False)


def _restore_lines(text: str, filename: str) -> str:
    """After spec code, point #line back at the generated file itself."""
    out = []
    for n, line in enumerate(text.split("\n"), start=1):
        out.append(f'#line {n + 1} "{filename}"' if line == "#line RC_HERE" else line)
    return "\n".join(out)


def render(c: ir.Controller, runtime_build: str | None = None, standalone: bool = False) -> dict[str, str]:
    """Every file of the controller, by file name, as text. Pure and reproducible.
    standalone: the Makefile finds the runtime in a copy beside it (vendor_trees), so the
    directory can be moved or shipped; otherwise it names this installation's runtime."""
    env = _env()
    rt = runtime_dir()
    mujoco = mujoco_paths()
    ctx = dict(c=c, kinds=KIND_C, int_value_max=INT_VALUE_MAX_C, standalone=standalone,
               runtime_dir=make_value(str(rt)),
               runtime_build=make_value(runtime_build or str(rt / "build")),
               runtime_build_default=(runtime_build is None or Path(runtime_build) == rt / "build"),
               eigen_inc=make_value(str(eigen_include() or "")),
               mujoco_inc=make_value(str(mujoco[0]) if mujoco and not standalone else ""),
               mujoco_lib=make_value(str(mujoco[1]) if mujoco and not standalone else ""))
    files = {}
    for template, name in (("controller.h", f"{c.prefix}.h"), ("controller.c", f"{c.prefix}.c"),
                           ("main.c", "main.c"), ("Makefile", "Makefile")):
        text = env.get_template(template).render(file=name, **ctx)
        files[name] = _restore_lines(text, name) if c.line_directives else text
    return files


def render_embedded(c: ir.Controller) -> tuple[str, str]:
    """The binding of the controller to the bare-metal harness (runtime/embedded/hx.h), which
    `reactc build --target` writes beside the controller's files: (file name, text)."""
    name = f"{c.prefix}_embedded.c"
    text = _env().get_template("embedded.c").render(file=name, c=c, kinds=KIND_C)
    return name, text


# What a standalone build directory carries of the runtime: its sources (not its builds)
# and Eigen's headers, which the simulator needs.
_RUNTIME_SKIP = shutil.ignore_patterns("build", "build-*", "__pycache__", "*.o", "*.a", "*.d")


def vendor_trees() -> dict[str, tuple[Path, object]]:
    """The directories a standalone controller copies in, by their name in it: the source
    directory and the copytree ignore function."""
    trees: dict[str, tuple[Path, object]] = {"runtime": (runtime_dir(), _RUNTIME_SKIP)}
    eigen = eigen_include()
    if eigen is not None:
        trees["runtime-eigen3"] = (Path(eigen), shutil.ignore_patterns("unsupported"))
    return trees


def write_atomically(files: dict[str, str], out_dir: Path,
                     trees: dict[str, tuple[Path, object]] | None = None) -> None:
    """Write every file or none: all are staged in a sibling directory, then renamed in.
    trees: directories copied in whole (by name in out_dir: source, ignore), each replacing
    any older copy in one rename. Copies get fresh mtimes, so make rebuilds from them."""
    out_dir = Path(out_dir)
    parent = out_dir.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=parent))
    except OSError as e:
        raise OSError(f"cannot write to {parent}: {e.strerror or e}") from None
    try:
        for name, text in files.items():
            (stage / name).write_text(text)
        for name, (src, ignore) in (trees or {}).items():
            shutil.copytree(src, stage / name, ignore=ignore, copy_function=shutil.copy)  # type: ignore[arg-type]
        out_dir.mkdir(parents=True, exist_ok=True)
        for name in trees or {}:
            old = out_dir / name
            if old.exists():
                os.replace(old, stage / f"{name}.old")
            os.replace(stage / name, old)
        for name in files:
            os.replace(stage / name, out_dir / name)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
