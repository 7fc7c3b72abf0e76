"""Running a sweep's batches: each batch is one controller process in --batch mode, fed its
rows on stdin, its --results read from stdout. Locally a pool of `--jobs` such processes
runs at once; with --scheduler, Dask distributed runs them on its workers, which build the
spec from its text into their own cache (remote.py)."""

from __future__ import annotations

import os
import signal
import subprocess
import threading
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from ..errors import UsageError
from ..run import BATCH_FLAGS, Invocation, batch_results
from .remote import run_batch


@dataclass(frozen=True)
class Job:
    """One batch: which spec, which of its batches, and the CSV rows to feed it."""
    spec: int
    index: int
    batch: str        # the --batch CSV text
    n_rows: int


@dataclass(frozen=True)
class SpecBuild:
    """A spec as a batch needs it: where its binary is here, and its text for remote workers."""
    path: str
    text: str
    binary: Path
    real: str = "double"  # the C's real type it was built with (--real float)


class LocalPool:
    """--jobs controller processes at once, each in a process group of its own so that a
    terminal's Ctrl-C reaches reactc only; reactc then stops them (stop())."""

    def __init__(self, specs: list[SpecBuild], world: Invocation, jobs: int):
        self.specs, self.world = specs, world
        self.pool = ThreadPoolExecutor(max_workers=jobs)
        self.live: set[subprocess.Popen] = set()
        self.lock = threading.Lock()
        self.stopping = False

    def _run(self, job: Job) -> str:
        spec = self.specs[job.spec]
        cmd = self.world.argv(spec.binary, *BATCH_FLAGS)
        with self.lock:
            if self.stopping:
                raise UsageError("stopped")
            proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True, process_group=0)
            self.live.add(proc)
        try:
            out, err = proc.communicate(job.batch)
        finally:
            with self.lock:
                self.live.discard(proc)
        return batch_results(out, job.n_rows, err, proc.returncode, f"{spec.path}, batch {job.index + 1}")

    def submit(self, job: Job) -> Future:
        return self.pool.submit(self._run, job)

    @staticmethod
    def wait_any(futures: list) -> set:
        return wait(futures, return_when=FIRST_COMPLETED)[0]

    def stop(self) -> None:
        with self.lock:
            self.stopping = True
            for proc in self.live:
                try:
                    proc.send_signal(signal.SIGTERM)
                except ProcessLookupError:
                    pass
        self.pool.shutdown(wait=True, cancel_futures=True)

    def close(self) -> None:
        self.pool.shutdown(wait=True)


class DaskPool:
    """The batches as tasks of a Dask distributed cluster at `address`. The scenario and the
    model travel as their text: a model that includes other files (meshes, <include>) needs
    them on the workers at the same relative place, which this does not arrange."""

    def __init__(self, specs: list[SpecBuild], world: Invocation, address: str):
        try:  # Dask is an optional extra, imported only when a sweep uses a cluster
            from distributed import Client
        except ImportError:
            raise UsageError("--scheduler needs Dask distributed: pip install 'reactc[cluster]'") from None
        try:
            self.client = Client(address, timeout="10s")
        except (OSError, TimeoutError) as e:
            raise UsageError(f"--scheduler {address}: cannot connect: {e}") from None
        self.specs = specs
        self.world = world
        self.scenario = None if world.scenario is None else \
            (os.path.basename(world.scenario), Path(world.scenario).read_text())
        self.model = None if world.model is None else (os.path.basename(world.model), Path(world.model).read_text())

    def submit(self, job: Job) -> Future:
        spec = self.specs[job.spec]
        return self.client.submit(run_batch, os.path.basename(spec.path), spec.text, self.scenario,
                                  list(self.world.sets), job.batch, job.n_rows, f"{spec.path}, batch {job.index + 1}",
                                  self.world.backend, self.model, spec.real, pure=False)

    @staticmethod
    def wait_any(futures: list) -> set:
        from distributed import wait as dask_wait

        return set(dask_wait(futures, return_when="FIRST_COMPLETED").done)

    def stop(self) -> None:
        self.client.close()

    def close(self) -> None:
        self.client.close()


def run_jobs(pool, jobs: Iterable[Job], on_done: Callable[[Job, str], None], max_pending: int) -> None:
    """Submit jobs, at most max_pending at a time, calling on_done(job, results) in the order
    they finish. A failed batch stops the sweep (its error raised); so does Ctrl-C."""
    pending: dict[Future, Job] = {}
    todo = iter(jobs)
    exhausted = False
    while True:
        while not exhausted and len(pending) < max_pending:
            job = next(todo, None)
            if job is None:
                exhausted = True
                break
            pending[pool.submit(job)] = job
        if not pending:
            return
        for f in pool.wait_any(list(pending)):
            job = pending.pop(f)
            on_done(job, f.result())
