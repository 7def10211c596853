"""The learner's inputs at the start of its episodes, checked finite before any training.

A sense such as `1 / dist(shepherd, shepherd)` or a frame such as `log(dist(shepherd, shepherd))` gives the
network inf or NaN. Nothing stopped it: the run trained to the end, exit 0, and in the second case, with the
shepherd never moving, reported a held-out pass rate of 0.67. The reward has its `nonfinite` setting; the
inputs had no such guard. The starts of every assessment a run trains or is judged on are observed once, as the
rollout observes its first frame, and a non-finite input is refused with its place in the entry.
A hand-over assessment's starts are made by the networks under training, so they are not seen here.
The same starts are tested against the assessment's `pass when`: a start that passes ends its episode at step 0,
before the learner acts, and an assessment passed at every start (`goal_radius = 500`) trained to a pass rate of
1.00 with a fitness of 0 and no word; it is warned of.
"""

from __future__ import annotations

import numpy as np

from curricdsl.errors import WorkError
from curricdsl.learn.problem import SEED_STRIDE

EPISODES = 8  # the first training episodes of the first run: the starts a run sees from its first generation


def check_inputs(compiled, assessments, seed: int, path) -> list[str]:
    """WorkError when the learner's inputs are not finite at the start of an episode of one of `assessments`;
    else the warnings about those starts (passed_at_start)."""
    warnings = []
    for name, starts in _starts(compiled, assessments, seed):
        for episode_seed, frame, obs in starts:
            # the frame's angle (after the inputs) first: the inputs are turned by it, so it spoils them all
            order = ([compiled.n_obs] if _frame(compiled) is not None else []) + list(range(compiled.n_obs))
            bad = [k for k in order if not np.isfinite(obs[k])]
            if bad:
                raise _refused(compiled, path, name, episode_seed, obs, bad[0])
        warnings += passed_at_start(compiled, path, name, starts)
    return warnings


def passed_at_start(compiled, path, name: str, starts) -> list[str]:
    """A warning when an assessment is passed at the start of some of its episodes: such an episode ends at step 0
    (training and judging stop at a pass), with a pass and a reward of 0, before the learner acts. When every
    start passes, the run learns nothing and its pass rate is 1.00 all the same."""
    passes = compiled.passes(name)
    passed = [episode_seed for episode_seed, frame, _ in starts if passes(frame)]
    if not passed:
        return []
    written = [a for a in compiled.curriculum.assessments if a.name == name]
    where = written[0].passes.span if written and written[0].passes is not None else None
    place = f"{path}:{where.line}:{where.column}: " if where is not None else f"{path}: "
    what = "every one" if len(passed) == len(starts) else f"{len(passed)}"
    consequence = ("the learner is never judged on what it does, and its pass rate reads 1.00" if
                   len(passed) == len(starts) else "those episodes teach nothing")
    return [f"{place}warning: `{name}` is passed at the start of {what} of its first {len(starts)} episodes "
            f"(episode seed {passed[0]}{', ...' if len(passed) > 1 else ''}): an episode that starts passed ends at "
            f"step 0 with a reward of 0, so {consequence}\n  hint: start the flock or the shepherd farther from what "
            "`pass when` asks for, or ask for more in it"]


def _starts(compiled, assessments, seed: int):
    """(assessment, [(episode seed, frame at step 0, observation)]) for the first EPISODES starts of each
    assessment a run trains or is judged on, except a hand-over's, whose starts the networks make."""
    from sim.starts import draw_episodes
    from sim.vocabulary import FRAME_SIZE
    from sim.world import write_frame

    w = compiled.world.packed()
    seeds = seed * SEED_STRIDE + np.arange(EPISODES)
    for name in dict.fromkeys(assessments):
        spec = compiled.assessment(name)
        if spec.hand_over is not None:
            continue
        sheep, shepherd = zip(*spec.layouts) if len(spec.layouts) > 1 else spec.layouts[0]
        batch = draw_episodes(compiled.world, sheep, shepherd, seeds, 1)
        starts = []
        for e in range(batch.episodes):
            frame, obs = np.zeros(FRAME_SIZE), np.zeros(compiled.n_obs + 2)
            write_frame(batch.sheep0[e], batch.shepherd0[e], 0.0, 0.0, 0, int(spec.steps), w, frame)
            compiled.observe(frame, obs)
            starts.append((int(batch.seeds[e]), frame, obs))
        yield name, starts


def _frame(compiled):
    entry = compiled.curriculum.entry
    return entry.frames[0] if entry is not None and entry.frames else None


def _refused(compiled, path, assessment: str, episode_seed: int, obs, k: int) -> WorkError:
    entry = compiled.curriculum.entry
    if k == compiled.n_obs:
        where, what = _frame(compiled).span, f"the frame's angle is {obs[k]}"
    else:
        where, what = entry.senses[0].span, f"input {k + 1} of {compiled.n_obs} is {obs[k]}"
    return WorkError(f"{path}:{where.line}:{where.column}: the learner's inputs are not finite at the start of "
                     f"the episodes of `{assessment}`: {what} (episode seed {episode_seed})",
                     hint="an input of inf or NaN trains nothing: the network's outputs turn NaN; look for a division "
                     "by a distance that can be 0 (dist(shepherd, shepherd)) or the log of 0 in the entry's "
                     f"{'frame' if k == compiled.n_obs else 'senses'}")
