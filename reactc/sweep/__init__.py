"""`reactc sweep`: run a controller (or several, on identical worlds) over many simulated
episodes and say how often it succeeds, with what confidence, against the varied keys.

A sweep's output directory holds episodes.csv, summary.json and sweep.png, each written
whole. While it runs, finished batches are kept in OUT/.sweep (with the plan that made
them); an interrupted sweep is finished by the same command with --resume."""

from __future__ import annotations

import csv
import io
import json
import math
import shlex
import shutil
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..compilation import Compilation, Options as CompileOptions
from ..errors import EXIT_OK, EXIT_SPEC, UsageError
from ..emit import write_atomically
from ..facts import RESULT_COLUMNS
from ..files import write_whole
from ..run import Invocation, settings as run_settings
from .plan import SEED_KEY, Key, Plan, episode_values, make_plan
from .plot import sweep_png
from .runner import DaskPool, Job, LocalPool, SpecBuild, run_jobs
from .stats import requirement_columns, summarize_point

WORK = ".sweep"


@dataclass
class Options:
    specs: list[str]
    scenario: str | None
    sets: list[str]
    vary: list[str]
    jitter: list[str]
    sample: int | None
    runs: int
    seed: int
    jobs: int
    scheduler: str | None
    output: str
    resume: bool
    json: bool
    success: list[str]
    plot: bool = True
    batch_size: int = 250
    backend: str = "sim"          # the world: sim, or mujoco with --model
    model: str | None = None      # the mujoco backend's MJCF model
    real: str = "double"          # the controllers' real type (--real float), proven in its arithmetic


def _labels(paths: list[str]) -> list[str]:
    """The spec column of episodes.csv: the file's stem, or its path where stems repeat."""
    stems = [Path(p).stem for p in paths]
    labels = [s if stems.count(s) == 1 else p for s, p in zip(stems, paths)]
    if len(set(labels)) != len(labels):
        raise UsageError("the same spec is given twice")
    return labels


def _number(v: object) -> float:
    if isinstance(v, str):
        return float(v)  # "inf", "-inf", as the binary spells them in JSON
    return float(v)


def collect_keys(comp: Compilation, inv: Invocation) -> dict[str, Key]:
    """Every name a sweep may move: the spec's params (kind, declared range) and the world's
    scenario keys (kind, range), each with the value the scenario and --set give it, as the
    binary's --settings lists them for inv's backend (and the mujoco backend's model)."""
    binary, _ = comp.binary
    listed = run_settings(binary, inv, "the scenario or a --set value is refused")
    keys: dict[str, Key] = {}
    for s in listed["settings"]:
        if s["kind"] == "string":
            keys[s["key"]] = Key(s["key"], "string", 0.0)
            continue
        value = s["value"]
        base = 1.0 if value is True else 0.0 if value is False else _number(value)
        keys[s["key"]] = Key(s["key"], s["kind"], base, _number(s["min"]), _number(s["max"]))
    values = {p["key"]: _number(p["value"]) for p in listed["params"]}
    for p in comp.ir.params:
        low = p.lo_value if p.lo_value is not None else -math.inf
        high = p.hi_value if p.hi_value is not None else math.inf
        if p.ty == "bool":
            low, high = 0.0, 1.0
        keys[p.name] = Key(p.name, p.ty, values[p.name], low, high, is_param=True)
    return keys


def _check_params_everywhere(plan: Plan, comps: list[Compilation], paths: list[str]) -> None:
    """A param the sweep moves must be a param of every spec, or the worlds would differ."""
    for name in plan.columns:
        if not plan.keys[name].is_param:
            continue
        for comp, path in zip(comps[1:], paths[1:]):
            if name not in {p.name for p in comp.ir.params}:
                raise UsageError(f"{name} is a param of {paths[0]} but not of {path}: every spec of a "
                                 "sweep must take the keys it varies")


def _signature(o: Options, plan: Plan, texts: list[str], scenario_text: str | None, batch: int,
               model_text: str | None = None) -> dict:
    """What decides a sweep's episodes and results: a resumed sweep must match it."""
    return {"reactc": __version__, "specs": o.specs, "spec_texts": texts, "scenario": o.scenario,
            "scenario_text": scenario_text, "sets": o.sets, "vary": o.vary, "jitter": o.jitter,
            "sample": o.sample, "runs": o.runs, "seed": o.seed, "batch_size": batch,
            "backend": o.backend, "model": o.model, "model_text": model_text, "real": o.real}


def _jobs(plan: Plan, n_specs: int, batch_size: int) -> list[tuple[Job, list[tuple[int, int, dict]]]]:
    """The batches of every spec, each with its episodes as (point, run, --set texts); the
    specs share the episodes (and their batch texts), so their worlds are the same."""
    names = [*plan.columns, SEED_KEY]
    header = ",".join(names)
    episodes = [(p, r, episode_values(plan, p, r)) for p in range(len(plan.points)) for r in range(plan.runs)]
    chunks = [episodes[i:i + batch_size] for i in range(0, len(episodes), batch_size)]
    texts = ["\n".join([header, *(",".join(v[c] for c in names) for _, _, v in chunk)]) + "\n" for chunk in chunks]
    return [(Job(s, i, texts[i], len(chunk)), chunk) for s in range(n_specs) for i, chunk in enumerate(chunks)]


def _parse_results(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def _prepare_work(o: Options, out: Path, signature: dict) -> Path:
    work = out / WORK
    plan_file = work / "plan.json"
    if work.exists():
        if not o.resume:
            raise UsageError(f"{out} holds an unfinished sweep ({work}); add --resume to finish it, "
                             f"or remove {work} to start again")
        try:
            old = json.loads(plan_file.read_text())
        except (OSError, ValueError):
            raise UsageError(f"{plan_file} is unreadable; remove {work} to start again") from None
        changed = [k for k in signature if k != "batch_size" and old.get(k) != signature[k]]
        if changed:
            raise UsageError(f"--resume: the sweep in {out} was started with other "
                             f"{', '.join(changed)}; run it with the same options, or remove {work}")
        return work
    if o.resume:
        raise UsageError(f"--resume: {out} holds no unfinished sweep")
    (work / "done").mkdir(parents=True)
    write_whole(plan_file, json.dumps(signature, indent=1) + "\n")
    return work


def _episodes_csv(plan: Plan, labels: list[str], results: dict[tuple[int, int], list[dict]],
                  jobs: list[tuple[Job, list[tuple[int, int, dict]]]]) -> tuple[str, dict]:
    """episodes.csv in (spec, point, run) order, and the rows of each (spec, point)."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    judged = requirement_columns([row for rows in results.values() for row in rows[:1]])
    w.writerow(["spec", "point", "run", "seed", *plan.columns, *RESULT_COLUMNS, *judged])
    per_point: dict[tuple[int, int], list[dict]] = {}
    for job, chunk in jobs:
        rows = results[(job.spec, job.index)]
        for (p, r, values), row in zip(chunk, rows):
            w.writerow([labels[job.spec], p, r, values[SEED_KEY], *(values[c] for c in plan.columns),
                        *(row[c] for c in RESULT_COLUMNS), *(row.get(c, "") for c in judged)])
            per_point.setdefault((job.spec, p), []).append(row)
    return out.getvalue(), per_point


def _summary(o: Options, plan: Plan, labels: list[str], per_point: dict, elapsed: float) -> dict:
    success = frozenset(o.success)
    points = []
    for (s, p), rows in sorted(per_point.items()):
        entry = {"spec": labels[s], "point": p, "values": plan.points[p]}
        entry.update(summarize_point(rows, success))
        points.append(entry)
    return {
        "reactc": __version__,
        "specs": labels,
        "backend": o.backend,
        "model": o.model,
        "scenario": o.scenario,
        "sets": o.sets,
        "vary": o.vary,
        "jitter": o.jitter,
        "sample": o.sample,
        "runs": o.runs,
        "seed": o.seed,
        "success_outcomes": sorted(success),
        "episodes": plan.episodes * len(labels),
        "seconds": round(elapsed, 3),
        "points": points,
    }


def progress(total: int, initial: int):
    """A progress bar in episodes on stderr, drawn only on a terminal (None without tqdm)."""
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, initial=initial, unit="ep", file=sys.stderr, disable=not sys.stderr.isatty(),
                dynamic_ncols=True, smoothing=0.1)


def resume_command() -> str:
    """This command line again, with --resume."""
    argv = [a for a in sys.argv[1:] if a != "--resume"]
    return "reactc " + " ".join(shlex.quote(a) for a in argv) + " --resume"


def _short(v) -> str:
    return v if isinstance(v, str) else f"{v:.4g}" if v is not None else "-"


def _table(summary: dict, columns: list[str]) -> str:
    lines = []
    for pt in summary["points"]:
        where = ", ".join(f"{k}={v:g}" for k, v in pt["values"].items()) or "(no key varied)"
        s, i = pt["success"], pt["impact"]
        lines.append(f"{pt['spec']:<12} {where:<28} success {s['rate']:.3f} [{s['low']:.3f}, {s['high']:.3f}]"
                     f"  impact {i['rate']:.3f}  ({pt['episodes']} episodes)")
        for name, req in pt.get("requirements", {}).items():
            sat, rob = req["satisfied"], req["robustness"]
            lines.append(f"{'':<12} {'require ' + name:<28} satisfied {sat['rate']:.3f} [{sat['low']:.3f}, "
                         f"{sat['high']:.3f}]  robustness median {_short(rob['median'])}, "
                         f"least {_short(rob['min'])}")
    return "\n".join(lines)


def run(o: Options) -> int:
    if o.jobs < 1:
        raise UsageError(f"--jobs {o.jobs}: must be at least 1")
    if o.batch_size < 1:
        raise UsageError(f"--batch-size {o.batch_size}: must be at least 1")
    if o.backend not in ("sim", "mujoco"):
        raise UsageError(f"--backend {o.backend}: a sweep runs the sim or mujoco backend")
    world_of = Invocation(backend=o.backend, model=o.model, scenario=o.scenario, sets=tuple(o.sets))
    world_of.check_model()
    comps = [Compilation.of(path, CompileOptions(real=o.real)) for path in o.specs]
    if not all(comp.ok for comp in comps):
        return EXIT_SPEC
    labels = _labels(o.specs)
    scenario_text = None
    if o.scenario is not None:
        try:
            scenario_text = Path(o.scenario).read_text()
        except OSError as e:
            raise UsageError(f"cannot read {o.scenario}: {e.strerror or e}") from None
    model_text = None
    if o.model is not None:
        try:
            model_text = Path(o.model).read_text()
        except OSError as e:
            raise UsageError(f"cannot read {o.model}: {e.strerror or e}") from None
    builds = []
    for comp, path in zip(comps, o.specs):
        binary, built = comp.binary
        if built:
            print(f"reactc: compiled {path} and built {binary}", file=sys.stderr)
        builds.append(SpecBuild(path, comp.front.source.text, binary, o.real))
    keys = collect_keys(comps[0], world_of)
    world = "the sim" if o.backend == "sim" else f"the {o.backend} backend with {o.model}"
    plan = make_plan(keys, o.vary, o.jitter, o.sample, o.runs, o.seed, world)
    _check_params_everywhere(plan, comps, o.specs)

    out = Path(o.output)
    signature = _signature(o, plan, [b.text for b in builds], scenario_text, o.batch_size, model_text)
    work = _prepare_work(o, out, signature)
    batch_size = json.loads((work / "plan.json").read_text())["batch_size"]
    jobs = _jobs(plan, len(builds), batch_size)

    results: dict[tuple[int, int], list[dict]] = {}
    for job, chunk in jobs:  # batches a previous run finished
        f = work / "done" / f"s{job.spec}-b{job.index}.csv"
        if f.exists():
            text = f.read_text()
            rows = _parse_results(text)
            whole = text.endswith("\n") and all(None not in r and None not in r.values() for r in rows)
            if whole and len(rows) == len(chunk):
                results[(job.spec, job.index)] = rows
    total = sum(len(chunk) for _, chunk in jobs)
    initial = sum(len(rows) for rows in results.values())
    todo = [job for job, _ in jobs if (job.spec, job.index) not in results]

    pool = DaskPool(builds, world_of, o.scheduler) if o.scheduler else LocalPool(builds, world_of, o.jobs)
    bar = progress(total, initial)
    started = time.perf_counter()

    def done(job: Job, text: str) -> None:
        # Not synced: a sync per batch cost more than the rest of the sweep's Python side
        # (0.64 s of 4,200 episodes' on a busy disk); a killed sweep keeps every renamed
        # batch, and one a system crash left short is run again on --resume (see above).
        write_whole(work / "done" / f"s{job.spec}-b{job.index}.csv", text, sync=False)
        results[(job.spec, job.index)] = _parse_results(text)
        if bar is not None:
            bar.update(job.n_rows)

    def interrupted(signo: int, frame: object) -> None:
        raise KeyboardInterrupt

    old_term = signal.signal(signal.SIGTERM, interrupted)  # a SIGTERM stops it as Ctrl-C does
    try:
        run_jobs(pool, todo, done, max_pending=2 * o.jobs if not o.scheduler else 64)
    except KeyboardInterrupt:
        pool.stop()
        if bar is not None:
            bar.close()
        finished = sum(len(rows) for rows in results.values())
        print(f"reactc: sweep interrupted: {finished} of {total} episodes done, kept in {work}\n"
              f"resume with: {resume_command()}", file=sys.stderr)
        return 130
    except BaseException:
        pool.stop()
        raise
    finally:
        signal.signal(signal.SIGTERM, old_term)
        if bar is not None:
            bar.close()
    pool.close()
    elapsed = time.perf_counter() - started

    text, per_point = _episodes_csv(plan, labels, results, jobs)
    summary = _summary(o, plan, labels, per_point, elapsed)
    files = {"episodes.csv": text, "summary.json": json.dumps(summary, indent=1) + "\n"}
    png = None
    if o.plot:
        png = sweep_png(summary, plan)
    try:
        write_atomically(files, out)
        if png is not None:
            write_whole(out / "sweep.png", png)
    except OSError as e:
        raise UsageError(f"cannot write {out}: {e}") from None
    shutil.rmtree(work, ignore_errors=True)

    if o.json:
        print(json.dumps(summary, indent=1))
    else:
        ran = total - initial
        rate = f", {ran / elapsed:.0f} episodes/s" if elapsed > 0 and ran else ""
        print(f"sweep: {len(plan.points)} point{'s' if len(plan.points) != 1 else ''} x {o.runs} runs x "
              f"{len(labels)} spec{'s' if len(labels) != 1 else ''} = {total} episodes "
              f"({ran} run now in {elapsed:.1f} s{rate})")
        print(_table(summary, plan.columns))
        print(f"wrote {out / 'episodes.csv'}, {out / 'summary.json'}" + (f", {out / 'sweep.png'}" if png else ""))
    return EXIT_OK
