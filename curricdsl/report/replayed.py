"""What the report replays: the runs' held-out episodes for the diagnoses, and the files a run store may lack
(episodes.npz, generations.npz, attribution.npz are recomputed from its networks and seeds, bit for bit)."""

from __future__ import annotations

from dataclasses import dataclass, field

from curricdsl.errors import said
from curricdsl.learn.runstore import DamagedRun
from curricdsl.report.load import Evaluation


@dataclass
class Replayed:
    findings: list  # curricdsl.diagnose.Finding, in DIAGNOSES order
    filled: int = 0  # files the run stores lacked, replayed
    problems: list[str] = field(default_factory=list)  # what could not be replayed, and why
    error: str = ""  # why nothing could be replayed


def replay(evaluation: Evaluation, log=lambda message: None) -> Replayed:
    """Replay the evaluation's runs: diagnose them, and fill in the episodes, generations and attributions its
    run stores lack (in the records of `evaluation`; nothing is written)."""
    from curricdsl.diagnose import diagnose
    from curricdsl.errors import CurricError
    from curricdsl.evaluate.evidence import gather
    from curricdsl.evaluate.replay import Replay

    runs = Replay(evaluation.path, seeds=evaluation.seeds)
    try:
        gathered = gather(runs, [r.summary for r in evaluation.rows], log)
    except DamagedRun as err:
        return Replayed([], error=f"the runs could not be replayed: {err.message} ({err.hint})")
    except CurricError as err:
        return Replayed([], error=f"the stored curriculum cannot be compiled: {err.message.splitlines()[0]}")
    except Exception as err:  # a compiler or kernels that changed since: the report shows what is stored
        return Replayed([], error=f"the runs could not be replayed: {type(err).__name__}: {err}")
    done = Replayed(diagnose(gathered.rows), problems=list(gathered.problems))
    for row in evaluation.rows:
        for run in row.runs:
            episodes = gathered.episodes.get((row.key, run.seed))
            if run.episodes is None and episodes is not None:
                run.episodes = episodes
                run.status = "episodes" if run.status == "missing" and not row.trained else run.status
                done.filled += 1
        done.filled += _first_run(runs, row, done.problems)
    return done


def _first_run(runs, row, problems: list[str]) -> int:
    """The recorded generations and the attribution of a trained row's first run, when its store lacks them."""
    run = row.first
    if run is None or not row.trained or run.status != "finished" or not runs.recorded(run.seed):
        return 0
    filled = 0
    try:
        if run.generations is None:
            run.generations = runs.generations(row.key, run.seed)
            filled += run.generations is not None
        if run.attribution is None and row.kind != "concurrent":
            run.attribution = runs.attribution(row.key, run.seed, run.episodes)
            filled += run.attribution is not None
    except DamagedRun as err:
        problems.append(f"{row.key} seed {run.seed}: {err.message} ({err.hint})")
    except (OSError, KeyError, ValueError, RuntimeError) as err:
        problems.append(f"{row.key} seed {run.seed}: {said(err)}")
    return filled
