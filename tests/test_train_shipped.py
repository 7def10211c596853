"""The learner on the shipped curriculum's driving skill: it learns, and the diversity guard keeps survivors distinct."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import ROOT


pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)


@pytest.fixture(scope="module")
def driving(tmp_path_factory):
    """The shipped driving skill as the paper's learner senses it, in the world's frame: in the learner's frame
    (the shipped entry's `frame` line) a network of the first generation already drives these few starts, so
    there is nothing left to see learnt in 15 generations."""
    from curricdsl.compiler import build
    from curricdsl.learn.curriculum import formative_line, problem

    text = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")
    assert "    frame bearing(goal, gcm)\n" in text
    path = tmp_path_factory.mktemp("world") / "shepherding.curric"
    path.write_text(text.replace("    frame bearing(goal, gcm)\n", ""), encoding="utf-8")
    compiled = build(path)
    return compiled, problem(compiled, *formative_line(compiled, "driving"))


def _settings(compiled, **kw):
    from curricdsl.learn.curriculum import strategy_settings

    return strategy_settings(compiled, **({"population": 20, "parents": 6, "episodes": 3, "seed": 5} | kw))


def test_best_fitness_rises_well_above_random_networks(driving):
    from curricdsl.learn.loop import evaluate, train, training_seeds
    from curricdsl.learn.network import NetworkLayout, init_population
    from sim.starts import draw_episodes

    compiled, prob = driving
    settings = _settings(compiled, generations=15)
    result = train(prob, settings)
    a = prob.assessment
    batch = draw_episodes(prob.world, a.sheep, a.shepherd, training_seeds(settings, 0), a.steps)
    random_pop = init_population(np.random.default_rng(99), NetworkLayout(prob.n_obs, settings.hidden), 200)
    random_fitness, _ = evaluate(prob, random_pop, batch, settings)
    spread = np.percentile(random_fitness, 90) - np.median(random_fitness)
    # "well above": beyond the 90th percentile of 200 random networks by more than its distance from the median
    assert result.best_fitness > np.percentile(random_fitness, 90) + spread
    assert result.history[-1]["fitness_max"] > result.history[0]["fitness_max"]


def test_survivors_stay_distinct_after_100_generations_with_the_guard(driving):
    """REFERENCE §4: without a guard the survivors became clones; with it they stay distinct."""
    from curricdsl.learn.loop import train

    compiled, prob = driving
    guarded = train(prob, _settings(compiled, generations=100, episodes=2))
    assert guarded.history[-1]["distinct_survivors"] >= 3
    assert min(r["distinct_survivors"] for r in guarded.history[50:]) >= 3
    assert guarded.history[-1]["mutation_mean"] > 0.001


def test_without_the_guard_the_survivors_collapse(driving):
    """The control: the same run with the guard switched off ends with clones and no mutation."""
    from curricdsl.learn.loop import train

    compiled, prob = driving
    bare = train(prob, _settings(compiled, generations=100, episodes=2, duplicate_removal=False,
                                 rate_restart=False))
    assert bare.history[-1]["distinct_survivors"] <= 2
    assert bare.history[-1]["mutation_mean"] < 0.01
