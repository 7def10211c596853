"""An assessment whose pass criterion already holds where its episodes start, refused before any training.

A rollout that passes at step 0 ends there, scored 0 and passed (sim.rollout). When every start passes, every
network of every generation scores 0 and passes every held-out episode: with the flock started in the goal
(`start sheep clustered in disc(0, 0, 3)`, goal_radius 10) a run trained nothing, exited 0, and the report
said the row passed, 100% of its runs. The starts vary with the seed, so check cannot tell; the first training
starts are judged here, as the learner's inputs are (curricdsl.evaluate.inputs), and an assessment none of
whose starts needs a step is refused at its `pass when` line. Some starts passing is allowed: a layout near the
goal among others is a curriculum's choice, and warned of, since those episodes teach nothing.
"""

from __future__ import annotations

from curricdsl.errors import WorkError
from curricdsl.evaluate.inputs import EPISODES, start_frames


def check_not_passed_at_start(compiled, assessments, seed: int, path) -> list[str]:
    """WorkError when each of the first training episodes of one of `assessments` passes at its start; else a
    warning for each assessment some of whose first starts pass (those episodes teach nothing)."""
    warnings = []
    for name in dict.fromkeys(assessments):
        passes = compiled.passes(name)
        frames = list(start_frames(compiled, name, seed))
        passed = [episode_seed for episode_seed, frame in frames if passes(frame)]
        if frames and len(passed) == len(frames):
            raise _refused(compiled, path, name, len(frames))
        if passed:
            warnings.append(_warning(compiled, path, name, passed, len(frames)))
    return warnings


def _pass_line(compiled, name: str):
    a = next(a for a in compiled.curriculum.assessments if a.name == name)
    return (a.passes or a).span


def _warning(compiled, path, name: str, passed: list[int], episodes: int) -> str:
    where = _pass_line(compiled, name)
    return (f"{path}:{where.line}:{where.column}: warning: `{name}` is passed at the start of {len(passed)} of its "
            f"first {episodes} training episodes (episode seed {passed[0]}{', ...' if len(passed) > 1 else ''}): "
            "such an episode ends at step 0, scored 0 and passed, before the learner acts, so it teaches nothing\n"
            "  hint: start the flock or the shepherd farther from what `pass when` asks for")


def _refused(compiled, path, name: str, episodes: int) -> WorkError:
    where = _pass_line(compiled, name)
    return WorkError(f"{path}:{where.line}:{where.column}: assessment `{name}` is passed before its first step: "
                     f"its pass criterion holds at the start of all {episodes} of the first training episodes, so "
                     "every network scores 0 and passes, and a run would learn nothing",
                     hint="start the flock (or the shepherd) where the criterion does not yet hold, e.g. away from "
                     "the goal, or make the criterion ask for more than the start already gives")
