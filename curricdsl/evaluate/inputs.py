"""The learner's inputs at the start of its episodes, checked finite before any training.

A sense such as `1 / dist(shepherd, shepherd)` or a frame such as `log(dist(shepherd, shepherd))` gives the
network inf or NaN. Nothing stopped it: the run trained to the end, exit 0, and in the second case, with the
shepherd never moving, reported a held-out pass rate of 0.67. The reward has its `nonfinite` setting; the
inputs had no such guard. The starts of every assessment a run trains or is judged on are observed once, as the
rollout observes its first frame, and a non-finite input is refused with its place in the entry.
A hand-over assessment's starts are made by the networks under training, so they are not seen here.
"""

from __future__ import annotations

import numpy as np

from curricdsl.errors import WorkError
from curricdsl.learn.problem import SEED_STRIDE

EPISODES = 8  # the first training episodes of the first run: the starts a run sees from its first generation


def check_inputs(compiled, assessments, seed: int, path) -> None:
    """WorkError when the learner's inputs are not finite at the start of an episode of one of `assessments`."""
    for name in dict.fromkeys(assessments):
        for episode_seed, frame in start_frames(compiled, name, seed):
            obs = np.zeros(compiled.n_obs + 2)
            compiled.observe(frame, obs)
            # the frame's angle (after the inputs) first: the inputs are turned by it, so it spoils them all
            order = ([compiled.n_obs] if _frame(compiled) is not None else []) + list(range(compiled.n_obs))
            bad = [k for k in order if not np.isfinite(obs[k])]
            if bad:
                raise _refused(compiled, path, name, episode_seed, obs, bad[0])


def start_frames(compiled, name: str, seed: int):
    """(episode seed, frame at step 0) of the first EPISODES training episodes of run `seed` on assessment
    `name`, as the rollout writes its first frame; none for a hand-over assessment (its starts are made by the
    networks under training)."""
    from sim.starts import draw_episodes
    from sim.vocabulary import FRAME_SIZE
    from sim.world import write_frame

    spec = compiled.assessment(name)
    if spec.hand_over is not None:
        return
    w = compiled.world.packed()
    seeds = seed * SEED_STRIDE + np.arange(EPISODES)
    sheep, shepherd = zip(*spec.layouts) if len(spec.layouts) > 1 else spec.layouts[0]
    batch = draw_episodes(compiled.world, sheep, shepherd, seeds, 1)
    for e in range(batch.episodes):
        frame = np.zeros(FRAME_SIZE)
        write_frame(batch.sheep0[e], batch.shepherd0[e], 0.0, 0.0, 0, int(spec.steps), w, frame)
        yield int(batch.seeds[e]), frame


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
