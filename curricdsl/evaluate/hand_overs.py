"""Hand-overs: where a composed policy's selector first switches skill, and where the next skill's training
episodes start, both measured from the flock (distance, angle from straight behind it, position in its frame)."""

from __future__ import annotations

import math

import numpy as np

from curricdsl.diagnose.evidence import HandOver, Starts
from curricdsl.evaluate.replay import HeldOut, Replay, problem
from sim.vocabulary import S_GCM, S_GOAL, S_SHEPHERD


def flock_frame(shepherd: np.ndarray, gcm: np.ndarray, goal: np.ndarray) -> tuple[float, float, np.ndarray]:
    """(distance, degrees from straight behind the flock, (x, y) in the flock's frame: x away from the goal)."""
    away, behind = shepherd - gcm, gcm - goal
    distance, length = float(np.hypot(*away)), float(np.hypot(*behind))
    if distance == 0 or length == 0:
        return distance, 0.0, np.array([distance, 0.0])
    u = behind / length
    x, y = float(away @ u), float(away[0] * -u[1] + away[1] * u[0])
    return distance, math.degrees(math.acos(max(-1.0, min(1.0, x / distance)))), np.array([x, y])


def hand_over(compiled, held: HeldOut) -> HandOver:
    """Where each held-out episode of the hierarchy first switches skill, and to which skill (the commonest)."""
    select, skills = compiled.select_hierarchy, compiled.hierarchy_skills
    frames, steps = held.result.frames, held.result.steps[0]
    E = len(steps)
    handed, distance, angle = np.zeros(E, dtype=bool), np.full(E, np.nan), np.full(E, np.nan)
    relative, nexts = np.full((E, 2), np.nan), []
    for e, t in enumerate(steps):
        first = select(frames[e, 0])
        at = next((k for k in range(1, int(t) + 1) if select(frames[e, k]) != first), None)
        if at is None:
            continue
        f = frames[e, at]
        handed[e] = True
        nexts.append(int(select(f)))
        distance[e], angle[e], relative[e] = flock_frame(f[S_SHEPHERD:S_SHEPHERD + 2], f[S_GCM:S_GCM + 2],
                                                         f[S_GOAL:S_GOAL + 2])
    chosen = max(set(nexts), key=nexts.count) if nexts else (1 if len(skills) > 1 else 0)
    return HandOver(skills[chosen], handed, distance, angle, relative)


def training_starts(replay: Replay, skill: str, seeds: list[int]) -> Starts:
    """The first generation's training starts of every run of the formative row that trains `skill`."""
    from curricdsl.evaluate.plan import hierarchy_rows
    from curricdsl.learn.loop import training_seeds
    from curricdsl.learn.problem import TrainSettings
    from curricdsl.learn.runstore import DamagedRun

    compiled = replay.compiled
    row = next(r for r in hierarchy_rows(compiled, list(replay.rows.values())) if r.skill == skill)
    goal = np.array([compiled.world.goal_x, compiled.world.goal_y])
    found = []
    for seed in seeds:
        store = replay.store(row.key, seed)
        if not store.file("settings.json").exists():
            continue
        try:
            settings = TrainSettings(**store.read_json("settings.json")["strategy"])
        except DamagedRun:  # a figure's starts, not a result: that run's are left out
            continue
        a = problem(compiled, row, replay.directory, seed).assessment
        batch = a.draw(compiled.world, training_seeds(settings, 0))
        found += [flock_frame(batch.shepherd0[k], batch.sheep0[k].mean(axis=0), goal) for k in range(len(batch.seeds))]
    return Starts(skill, np.array([f[0] for f in found]), np.array([f[1] for f in found]),
                  np.array([f[2] for f in found]).reshape(-1, 2))
