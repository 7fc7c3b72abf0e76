"""`reactc falsify`: search the box of --vary keys for the world that breaks a requirement,
by minimising its robustness with an optimiser (docs/falsify.md).

While it runs, OUT/history.csv holds every point tried so far (rewritten whole after each
population) and OUT/.falsify the signature of the search; an interrupted search is finished
by the same command with --resume, which replays the optimisers from the history and ends
where an uninterrupted one would. At the end OUT gets summary.json, falsified.toml (the worst
world as a complete scenario), replay.sh, its trace and picture, and convergence.png."""

from __future__ import annotations

import json
import shutil
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..compilation import Compilation, Options as CompileOptions
from ..errors import EXIT_OK, EXIT_SPEC, UsageError
from ..files import write_whole
from ..run import Invocation
from ..sweep import collect_keys, progress, resume_command
from ..sweep.plan import SEED_LIMIT
from ..sweep.runner import DaskPool, LocalPool, SpecBuild
from . import methods, outputs
from .box import make_box
from .objective import parse_aggregate, parse_requirement
from .search import Search, Settings

WORK = ".falsify"


@dataclass
class Options:
    spec: str
    scenario: str | None
    sets: list[str]
    vary: list[str]
    require: str
    method: str = "cmaes"
    budget: int = 1000
    runs: int = 1
    aggregate: str = "min"
    restarts: int = 9
    population: int | None = None
    seed: int = 1
    jobs: int = 1
    scheduler: str | None = None
    output: str = "falsify"
    resume: bool = False
    minimise_distance: bool = False
    success: tuple[str, ...] = ("grasped",)
    batch_size: int = 250
    backend: str = "sim"
    model: str | None = None
    real: str = "double"
    plot: bool = True


def _read(path: str | None) -> str | None:
    if path is None:
        return None
    try:
        return Path(path).read_text()
    except OSError as e:
        raise UsageError(f"cannot read {path}: {e.strerror or e}") from None


def _check(o: Options) -> None:
    if o.budget < 1:
        raise UsageError(f"--budget {o.budget}: must be at least 1 episode")
    if o.runs < 1:
        raise UsageError(f"--runs-per-point {o.runs}: must be at least 1")
    if o.runs > o.budget:
        raise UsageError(f"--runs-per-point {o.runs} is more than --budget {o.budget}: not one point would run")
    if o.restarts < 0:
        raise UsageError(f"--restarts {o.restarts}: must be 0 or more")
    if o.population is not None and o.population < 1:
        raise UsageError(f"--population {o.population}: must be at least 1")
    if o.jobs < 1:
        raise UsageError(f"--jobs {o.jobs}: must be at least 1")
    if o.batch_size < 1:
        raise UsageError(f"--batch-size {o.batch_size}: must be at least 1")
    if not 0 <= o.seed < SEED_LIMIT:
        raise UsageError(f"--seed {o.seed}: must be an integer in [0, 2^53)")
    if o.backend not in ("sim", "mujoco"):
        raise UsageError(f"--backend {o.backend}: a falsification runs the sim or mujoco backend")


def _signature(o: Options, spec_text: str, scenario_text: str | None, model_text: str | None) -> dict:
    """What decides the search's episodes and answer: a resumed search must match it."""
    return {"reactc": __version__, "spec": o.spec, "spec_text": spec_text, "scenario": o.scenario,
            "scenario_text": scenario_text, "sets": o.sets, "vary": o.vary, "require": o.require,
            "method": o.method, "budget": o.budget, "runs": o.runs, "aggregate": o.aggregate,
            "restarts": o.restarts, "population": o.population, "seed": o.seed,
            "minimise_distance": o.minimise_distance, "success": list(o.success), "backend": o.backend,
            "model": o.model, "model_text": model_text, "real": o.real}


def _prepare(o: Options, out: Path, signature: dict) -> Path:
    work = out / WORK
    if work.exists():
        if not o.resume:
            raise UsageError(f"{out} holds an unfinished falsification ({work}); add --resume to finish it, "
                             f"or remove {work} to start again")
        try:
            old = json.loads((work / "search.json").read_text())
        except (OSError, ValueError):
            raise UsageError(f"{work / 'search.json'} is unreadable; remove {work} to start again") from None
        changed = [k for k in signature if old.get(k) != signature[k]]
        if changed:
            raise UsageError(f"--resume: the falsification in {out} was started with other "
                             f"{', '.join(changed)}; run it with the same options, or remove {work}")
        return work
    if o.resume:
        raise UsageError(f"--resume: {out} holds no unfinished falsification")
    work.mkdir(parents=True)
    write_whole(work / "search.json", json.dumps(signature, indent=1) + "\n")
    return work


@dataclass
class Problem:
    """A falsification ready to search: the spec built, the world, the box, the objective."""
    comp: Compilation
    binary: Path
    world: Invocation
    box: object
    requirement: object
    aggregate: object
    population: int
    methods: list[str]

    def pool(self, o: Options):
        """The sweep's pool for the batches: --jobs processes here, or a Dask --scheduler."""
        build = SpecBuild(o.spec, self.comp.front.source.text, self.binary, o.real)
        return DaskPool([build], self.world, o.scheduler) if o.scheduler else LocalPool([build], self.world, o.jobs)

    def search(self, o: Options, pool, kept: dict | None = None) -> Search:
        settings = Settings(o.seed, o.budget, o.runs, self.population, o.restarts, o.batch_size,
                            2 * o.jobs if not o.scheduler else 64)
        return Search(self.box, self.requirement, self.aggregate, settings, pool, kept or {})


def problem(o: Options) -> Problem | None:
    """The options checked and the spec built (None when the spec has errors, printed)."""
    _check(o)
    names = methods.parse_methods(o.method)
    aggregate = parse_aggregate(o.aggregate)
    world = Invocation(backend=o.backend, model=o.model, scenario=o.scenario, sets=tuple(o.sets))
    world.check_model()
    comp = Compilation.of(o.spec, CompileOptions(real=o.real))
    if not comp.ok:
        return None
    requirement = parse_requirement(o.require, [], frozenset(o.success))
    binary, built = comp.binary
    if built:
        print(f"reactc: compiled {o.spec} and built {binary}", file=sys.stderr)
    keys = collect_keys(comp, world)
    where = "the sim" if o.backend == "sim" else f"the {o.backend} backend with {o.model}"
    box = make_box(keys, o.vary, where)
    population = o.population or methods.default_population(box.dim)
    return Problem(comp, binary, world, box, requirement, aggregate, population, names)


def run(o: Options) -> int:
    p = problem(o)
    if p is None:
        return EXIT_SPEC
    comp, binary, world, box, requirement, names = p.comp, p.binary, p.world, p.box, p.requirement, p.methods
    population = p.population
    scenario_text, model_text = _read(o.scenario), _read(o.model)

    out = Path(o.output)
    signature = _signature(o, comp.front.source.text, scenario_text, model_text)
    work = _prepare(o, out, signature)
    kept = outputs.read_history(out / "history.csv", box) if o.resume else {}

    pool = p.pool(o)
    total = o.budget * (len(names) + (1 if o.minimise_distance else 0))
    bar = progress(total, sum(o.runs for p in kept.values()))
    search = p.search(o, pool, kept)

    # history.csv grows by each population's rows (a resumed one first rewritten from what it kept)
    write_whole(out / "history.csv", outputs.history_csv(list(kept.values()), box, search.seeds))
    try:
        log = open(out / "history.csv", "a")
    except OSError as e:
        raise UsageError(f"cannot write {out / 'history.csv'}: {e.strerror or e}") from None

    def saved(points: list) -> None:
        new = [p for p in points if p.index not in kept]
        if new:
            log.write(outputs.history_csv(new, box, search.seeds, header=False))
            log.flush()

    search.on_population = saved
    if bar is not None:
        search.on_episodes = bar.update

    def interrupted(signo: int, frame: object) -> None:
        raise KeyboardInterrupt

    started = time.perf_counter()
    old_term = signal.signal(signal.SIGTERM, interrupted)
    found = {}
    closest = None
    try:
        for name in names:
            found[name] = search.run_method(name)
        worst = outputs.worst(search.history)
        if o.minimise_distance and worst is not None and worst.robustness < 0:
            closest = search.closest(worst)
    except KeyboardInterrupt:
        pool.stop()
        if bar is not None:
            bar.close()
        print(f"reactc: falsification interrupted: {len(search.history)} points kept in {out / 'history.csv'}\n"
              f"resume with: {resume_command()}", file=sys.stderr)
        return 130
    except UsageError as e:
        pool.stop()
        if search.history:
            raise UsageError(f"{e}\nthe points tried so far are kept in {out / 'history.csv'}; "
                             f"resume with: {resume_command()}") from None
        raise
    except BaseException:
        pool.stop()
        raise
    finally:
        signal.signal(signal.SIGTERM, old_term)
        log.close()
        if bar is not None:
            bar.close()
    pool.close()
    elapsed = time.perf_counter() - started

    result = outputs.finish(o, out, comp, binary, world, box, requirement, search, found, closest, names,
                            population, elapsed)
    shutil.rmtree(work, ignore_errors=True)
    for line in result:
        print(line)
    return EXIT_OK

