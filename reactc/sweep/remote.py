"""What a Dask worker runs for one batch: build the spec from its text (once per worker
process and spec, into the worker machine's reactc cache), then run the batch through it.
Only the standard library and reactc are imported, so any worker with reactc installed
can run it."""

from __future__ import annotations

import hashlib
import subprocess
import tempfile
import threading
from pathlib import Path

from ..compilation import Compilation, Options
from ..errors import UsageError
from ..resources import cache_root
from ..run import BATCH_FLAGS, Invocation, batch_results

_built: dict[str, Path] = {}
_lock = threading.Lock()


def _binary(name: str, text: str, real: str = "double") -> Path:
    """The spec's binary on this worker: the spec text is written under the cache (by its
    hash, so every batch of it shares one build), then built as `reactc run` would."""
    digest = hashlib.sha256((real + "\n" + text).encode()).hexdigest()[:16]
    with _lock:
        if digest in _built:
            return _built[digest]
        where = cache_root() / "sweep-specs" / digest
        where.mkdir(parents=True, exist_ok=True)
        path = where / name
        if not path.exists() or path.read_text() != text:
            tmp = path.with_suffix(".tmp")
            tmp.write_text(text)
            tmp.replace(path)
        comp = Compilation.of(str(path), Options(real=real), report=False)
        if not comp.ok:
            raise UsageError(f"{name} has errors on the worker (another reactc version?)")
        binary, _ = comp.binary
        _built[digest] = binary
        return binary


def run_batch(spec_name: str, spec_text: str, scenario: tuple[str, str] | None, sets: list[str],
              batch: str, n_rows: int, what: str, backend: str = "sim",
              model: tuple[str, str] | None = None, real: str = "double") -> str:
    binary = _binary(spec_name, spec_text, real)
    with tempfile.TemporaryDirectory(prefix="reactc-sweep-") as tmp:
        scenario_path = None
        if scenario is not None:
            scenario_path = str(Path(tmp) / scenario[0])
            Path(scenario_path).write_text(scenario[1])
        model_path = None
        if model is not None:
            (Path(tmp) / "model").mkdir()  # apart from the scenario, whatever their names
            model_path = str(Path(tmp) / "model" / model[0])
            Path(model_path).write_text(model[1])
        world = Invocation(backend=backend, model=model_path, scenario=scenario_path, sets=tuple(sets))
        done = subprocess.run(world.argv(binary, *BATCH_FLAGS), input=batch, capture_output=True, text=True)
    return batch_results(done.stdout, n_rows, done.stderr, done.returncode, what)
