"""`evaluate`: plan a curriculum's formative and summative evaluation, run it resumably, write summary.json."""

from __future__ import annotations

import json
from pathlib import Path

from curricdsl import locks
from curricdsl.errors import UsageError
from curricdsl.evaluate import plan
from curricdsl.evaluate.eta import Remaining
from curricdsl.evaluate.executor import run_all, workers_for
from curricdsl.evaluate.inputs import check_inputs
from curricdsl.evaluate.passed_at_start import check_not_passed_at_start
from curricdsl.evaluate.presets import PRESETS
from curricdsl.evaluate.summary import summarise
from curricdsl.evaluate.unfinished import is_unfinished, resume_args
from curricdsl.files import write_atomic
from curricdsl.learn.runstore import read_json_file
from curricdsl.schema import last_seed_beyond

BUSY = ("wait for it to end, then run this command again (the runs it finished are kept), or give this "
        "evaluation another --out")


def evaluate(path: Path, out: Path, preset: str = "quick", runs: int | None = None, formative: bool = True,
             summative: bool = True, workers: int | None = None, log=print, reuse: tuple[Path, ...] = (),
             executor: str = "local", scheduler: str | None = None) -> dict:
    """Plan and run the evaluation of the curriculum at `path` into `out`, resuming what is there; runs of the
    evaluation directories in `reuse` stand in for jobs with the same fingerprint (evaluate/reuse.py). Without
    `workers`, a local pool takes executor.workers_for its runs' work (a Dask cluster: 1 local worker)."""
    from curricdsl import __version__
    from curricdsl.evaluate.runs import compiled_for

    if preset not in PRESETS:
        raise UsageError(f"unknown preset {preset!r}", hint=f"choose one of {', '.join(PRESETS)}")
    p = PRESETS[preset]
    compiled = compiled_for(str(path))
    given = f"--runs {runs}" if runs else f"the {preset} preset's {p.runs} runs" if p.runs else "the strategy"
    runs = runs or p.runs or int(compiled.strategy.get("runs", 1))
    seed0 = int(compiled.strategy.get("seed", 0))
    problem = last_seed_beyond(seed0, runs)
    if problem:
        raise UsageError(f"{given}: {problem}", hint="ask for fewer runs (--runs R), or lower the strategy's `seed`")
    seeds = list(range(seed0, seed0 + runs))
    reuse = _reuse_dirs(reuse, out)
    for d in filter(is_unfinished, reuse):
        log(f"--reuse {d}: an unfinished evaluation (no summary.json): its finished runs stand in all the same")
    rows, train_jobs, summative_jobs = plan.jobs(compiled, path, out, seeds, p.train_overrides(), p.held_out,
                                                 formative, summative, tuple(str(d) for d in reuse))
    if not rows:
        what = "summative section" if summative and not formative else "formative plan or summative section"
        raise UsageError(f"nothing to evaluate: {path} has no {what}",
                         hint="add a `formative:` or `summative on ...:` section (docs/language.md)")
    _check_same_curriculum(out, compiled.source_hash, p.model_dump())  # refused before `out` is made
    check_inputs(compiled, [r.assessment for r in rows if r.assessment], seed0, path)
    for warning in check_not_passed_at_start(compiled, [r.assessment for r in rows if r.assessment], seed0, path):
        log(warning)
    remaining = Remaining.of(compiled, train_jobs)  # every run's work: the pool's default size and queue order
    asked_workers = workers
    if workers is None:
        workers = workers_for(list(remaining.left.values())) if executor == "local" else 1
    meta = {"curriculum": {"name": compiled.curriculum.name, "path": str(path), "hash": compiled.source_hash},
            "preset": p.model_dump(), "workers": workers, "curricdsl": __version__,
            "reuse": [str(d) for d in reuse],
            "rows_planned": [r.__dict__ for r in rows]}
    # one evaluation at a time in `out` (curricdsl/locks.py); what was there is read again under the lock
    with locks.writing(out, "curricc evaluate", hint=BUSY):
        previous = _check_same_curriculum(out, compiled.source_hash, p.model_dump())
        # the arguments that resume it: an interrupted evaluation's readers give them (evaluate/unfinished.py)
        again = resume_args(path, out, preset, runs, formative, summative, reuse, executor, scheduler,
                            asked_workers)
        _drop_stale_summary(out, previous, meta | {"resume": again})
        write_atomic(out / "evaluation.json",
                     json.dumps(meta | {"resume": again}, indent=2, sort_keys=True) + "\n")
        write_atomic(out / "curriculum.curric", path.read_text(encoding="utf-8"))
        log(f"evaluating {path} ({preset} preset): {len(rows)} rows, {len(train_jobs)} training runs, "
            f"{len(summative_jobs)} summative comparisons -> {out}")
        outcomes = []
        for wave in sorted({j.wave for j in train_jobs}):  # a stage after the runs it starts from
            jobs = [j for j in train_jobs if j.wave == wave]
            outcomes += run_all(jobs, workers, "training" if wave == 0 else f"training, wave {wave + 1}", log,
                                executor, scheduler, remaining, counted=(len(outcomes), len(train_jobs)))
        outcomes += run_all(summative_jobs, workers, "summative", log, executor, scheduler)
        summary = summarise(out, rows, seeds, meta | {"outcomes": outcomes},
                            _diagnoses(out, compiled, rows, seeds, log))
        write_atomic(out / "summary.json", json.dumps(summary, indent=2, sort_keys=True) + "\n")
        return summary


def _drop_stale_summary(out: Path, previous: dict | None, meta: dict) -> None:
    """An evaluation asked for again with another plan (more runs, --formative only...) makes its summary.json
    stale: interrupted before the new summary was written, the old one was read as this evaluation's result.
    Without it, readers say the evaluation is unfinished and how to resume it; the runs themselves are kept.
    The same plan asked again keeps it: its runs are the summary's. previous: the evaluation.json there (or None)."""
    summary = out / "summary.json"
    if previous is None or not summary.exists():
        return
    now = json.loads(json.dumps(meta))  # as evaluation.json holds it: a row's `needs` tuple is a list there
    if any(previous.get(k) != now.get(k) for k in ("rows_planned", "resume")):
        summary.unlink()


def _diagnoses(out: Path, compiled, rows, seeds: list[int], log) -> list[dict]:
    """The formative diagnoses of the finished runs (curricdsl.diagnose), as summary.json lists them."""
    from curricdsl.diagnose import diagnose
    from curricdsl.evaluate.evidence import gather
    from curricdsl.evaluate.replay import Replay

    try:
        gathered = gather(Replay(out, compiled, seeds), [{"key": r.key} for r in rows])
    except Exception as err:  # a diagnosis must not cost the summary of a finished evaluation
        log(f"diagnoses skipped: {type(err).__name__}: {err}")
        return []
    findings = diagnose(gathered.rows)
    faults = [f for f in findings if f.fault]
    log(f"diagnosed: {len(findings)} checks, {len(faults)} found a fault" + "".join(
        f"\n  {f.row}: {f.name}: {f.finding}" for f in faults))
    return [f.as_json() for f in findings]


def _check_same_curriculum(out: Path, source_hash: str, preset: dict) -> dict | None:
    """A results directory belongs to one curriculum text and preset: resuming with an edited file or another
    budget would mix results. Returns the evaluation.json there, if any."""
    meta = out / "evaluation.json"
    # the user's own files, not an evaluation's (its lock file alone is what an evaluation killed at once leaves)
    if not meta.exists() and out.is_dir() and any(f.name != locks.LOCK for f in out.iterdir()):
        raise UsageError(f"{out} is not empty and holds no evaluation: writing the evaluation there would replace "
                         "files of the same names", hint="name a new or empty --out (an evaluation writes "
                         "evaluation.json, summary.json, curriculum.curric, formative/, summative/ and report/)")
    if meta.exists():
        old = read_json_file(meta, hint=f"choose another --out, or delete {out} to start afresh")
        if old.get("curriculum", {}).get("hash") not in (None, source_hash):
            raise UsageError(f"{out} holds results of a different version of the curriculum",
                             hint="choose another --out, or delete the directory to start afresh")
        if old.get("preset") not in (None, preset):
            raise UsageError(f"{out} holds results of the {old['preset'].get('name')!r} preset, not "
                             f"{preset.get('name')!r}", hint="choose another --out for another preset")
        return old
    return None


def _reuse_dirs(reuse, out: Path) -> list[Path]:
    dirs = []
    for d in map(Path, reuse):
        if not d.is_dir():
            raise UsageError(f"--reuse {d}: no such directory", hint="name an evaluation directory (--out of an "
                             "earlier `curricc evaluate`)")
        if d.resolve() == out.resolve():
            raise UsageError(f"--reuse {d} is the --out directory itself",
                             hint="finished runs there are kept anyway; --reuse names another evaluation")
        if not (d / "evaluation.json").is_file() and not (d / "summary.json").is_file():
            raise UsageError(f"--reuse {d}: not an evaluation directory (no evaluation.json or summary.json)",
                             hint="name the --out of an earlier `curricc evaluate` or `run`")
        dirs.append(d)
    return dirs
