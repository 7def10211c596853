"""What the diagnoses read: plain arrays per run and per row, gathered from a run store and its replays
(curricdsl.evaluate.evidence builds them), so every diagnosis is a pure function of arrays."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Recorded:
    """The best network of each recorded generation of a run. Shapes (G,)."""

    generations: np.ndarray
    train_fitness: np.ndarray  # its fitness on the training episodes (history's fitness_max)
    train_pass_rate: np.ndarray  # its pass rate on the training episodes
    held_out_pass_rate: np.ndarray  # its pass rate on the run's held-out episodes (replayed)
    travel: np.ndarray  # its share of full-speed travel on held-out episode 0


@dataclass(frozen=True)
class HandOver:
    """Where a composed policy hands over from its first skill to the next, per held-out episode (E,).
    Distances in world units; angles in degrees from straight behind the flock (0: the flock between the
    shepherd and the goal, 180: the shepherd between the flock and the goal)."""

    next_skill: str
    handed: np.ndarray  # bool: the selector switched in this episode
    distance: np.ndarray  # shepherd to GCM at the switch (NaN where it never switched)
    angle: np.ndarray
    relative: np.ndarray  # (E, 2): the shepherd at the switch in the flock's frame (x: away from the goal)


@dataclass(frozen=True)
class RunEvidence:
    """One run's held-out episodes, E of them, and its training record."""

    seed: int
    passed: np.ndarray  # (E,) bool
    steps: np.ndarray  # (E,) steps taken
    limit: int  # the assessment's step limit
    travel: np.ndarray  # (E,) path length of the shepherd over delta_s * steps (1: full speed throughout)
    engaged: np.ndarray  # (E,) share of steps with the shepherd exerting force on some sheep
    gap: np.ndarray  # (E,) how far the last state is from passing, relative to the criterion's bounds (NaN: unknown)
    rule_paid: np.ndarray  # (E, R) steps at which each rule paid a non-zero reward
    rule_total: np.ndarray  # (E, R) each rule's reward summed over the episode
    history: list[dict] = field(default_factory=list)
    recorded: Recorded | None = None
    hand_over: HandOver | None = None


@dataclass(frozen=True)
class Starts:
    """Where a skill's training episodes start, in the terms of HandOver. Shapes (M,), (M, 2)."""

    skill: str
    distance: np.ndarray
    angle: np.ndarray
    relative: np.ndarray


@dataclass(frozen=True)
class RowEvidence:
    """A row of the evaluation and its runs, as the diagnoses see it."""

    key: str
    kind: str  # formative | hierarchy | concurrent | baseline | expert
    label: str
    required_pass_rate: float
    rules: tuple[str, ...] = ()  # the rules whose rewards rule_paid and rule_total hold
    completion: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))  # (R,): completion rewards
    runs: tuple[RunEvidence, ...] = ()
    diversity_limits: tuple[float, float] = (0.001, 0.99)  # the PDE's collapse limits: mutation min, crossover max
    starts: Starts | None = None  # the next skill's training starts (a hierarchy row)
    trained: bool = True


def pooled(row: RowEvidence, name: str) -> np.ndarray:
    """A per-episode array of every run of the row, stacked in seed order."""
    parts = [np.asarray(getattr(run, name)) for run in row.runs]
    return np.concatenate(parts) if parts else np.zeros(0)


def positive_share(rule_total: np.ndarray) -> np.ndarray:
    """(R,): each rule's share of the reward earned, counting per episode only what a rule earned net (its
    positive total); zeros when no rule earned anything."""
    earned = np.clip(np.asarray(rule_total, dtype=float), 0.0, None).sum(axis=0)
    total = earned.sum()
    return earned / total if total > 0 else np.zeros_like(earned)
