"""Episode starts and their noise: where the sheep and the shepherd begin, and every random draw of an episode.

Each episode has its own seed. From `numpy.random.default_rng(seed)` it draws, in this order, the sheep
positions, the shepherd position, then the noise of every step (sheep direction angles, sheep grazing
uniforms, shepherd direction angles). So an episode depends on its seed alone, never on which batch it is in.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from sim.settings import WorldSettings
from sim.world import FLOCK, flock_features, grazing_flock, noise_terms

Box = tuple[float, float, float, float]


class _Start(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


def _check_box(box: Box) -> None:
    x0, y0, x1, y1 = box
    if not (x0 <= x1 and y0 <= y1):
        raise ValueError(f"box(x0, y0, x1, y1) needs x0 <= x1 and y0 <= y1, got {box}")


class Scattered(_Start):
    """Sheep uniformly at random in an axis-aligned box."""

    kind: Literal["scattered"] = "scattered"
    box: Box = Field((75.0, 75.0, 150.0, 150.0), description="x0, y0, x1, y1 of the box")

    @model_validator(mode="after")
    def _valid(self):
        _check_box(self.box)
        return self

    def draw(self, rng: np.random.Generator, N: int) -> np.ndarray:
        x0, y0, x1, y1 = self.box
        return np.column_stack([rng.uniform(x0, x1, N), rng.uniform(y0, y1, N)])


class Clustered(_Start):
    """Sheep uniformly at random in a disc (a flock already collected)."""

    kind: Literal["clustered"] = "clustered"
    centre: tuple[float, float] = Field((100.0, 100.0), description="centre of the disc")
    radius: float = Field(10.0, ge=0, description="radius of the disc")

    def draw(self, rng: np.random.Generator, N: int) -> np.ndarray:
        r = self.radius * np.sqrt(rng.uniform(0.0, 1.0, N))
        a = rng.uniform(0.0, 2.0 * np.pi, N)
        return np.column_stack([self.centre[0] + r * np.cos(a), self.centre[1] + r * np.sin(a)])


class Given(_Start):
    """Sheep at given positions (the same in every episode)."""

    kind: Literal["given"] = "given"
    positions: tuple[tuple[float, float], ...] = Field(description="one (x, y) per sheep")

    def draw(self, rng: np.random.Generator, N: int) -> np.ndarray:
        if len(self.positions) != N:
            raise ValueError(f"given positions hold {len(self.positions)} sheep, the world has N = {N}")
        return np.array(self.positions, dtype=np.float64).reshape(N, 2)


class ShepherdAt(_Start):
    """The shepherd starts at a fixed point."""

    kind: Literal["at"] = "at"
    point: tuple[float, float] = Field((0.0, 0.0), description="start position")

    def draw(self, rng: np.random.Generator) -> np.ndarray:
        return np.array(self.point, dtype=np.float64)


class ShepherdInBox(_Start):
    """The shepherd starts uniformly at random in a box."""

    kind: Literal["in_box"] = "in_box"
    box: Box = Field(description="x0, y0, x1, y1 of the box")

    @model_validator(mode="after")
    def _valid(self):
        _check_box(self.box)
        return self

    def draw(self, rng: np.random.Generator) -> np.ndarray:
        x0, y0, x1, y1 = self.box
        return np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])


class ShepherdInDisc(_Start):
    """The shepherd starts uniformly at random in a disc: on any side of a flock clustered at its centre."""

    kind: Literal["in_disc"] = "in_disc"
    centre: tuple[float, float] = Field(description="centre of the disc")
    radius: float = Field(ge=0, description="radius of the disc")

    def draw(self, rng: np.random.Generator) -> np.ndarray:
        r = self.radius * np.sqrt(rng.uniform(0.0, 1.0))  # the sqrt makes it uniform over the area
        a = rng.uniform(0.0, 2.0 * np.pi)
        return np.array([self.centre[0] + r * np.cos(a), self.centre[1] + r * np.sin(a)])


SheepStart = Union[Scattered, Clustered, Given]
ShepherdStart = Union[ShepherdAt, ShepherdInBox, ShepherdInDisc]


@dataclass(frozen=True)
class EpisodeBatch:
    """The starts and all random draws of E episodes of T steps with N sheep.

    sheep0: (E, N, 2); shepherd0: (E, 2); sheep_noise: (E, T, N, 2) of [angle, grazing uniform];
    shepherd_noise: (E, T) angles; seeds: (E,).
    """

    sheep0: np.ndarray
    shepherd0: np.ndarray
    sheep_noise: np.ndarray
    shepherd_noise: np.ndarray
    seeds: np.ndarray

    @property
    def episodes(self) -> int:
        return self.sheep0.shape[0]

    @property
    def steps(self) -> int:
        return self.sheep_noise.shape[1]

    @cached_property
    def sheep_eps(self) -> np.ndarray:
        """(E, T, N, 3): each sheep's noise as the step uses it, [cos, sin] of its angle and its grazing uniform.

        Computed once per batch instead of once per (network, episode, step): with fixed training starts a
        run rolls out the same batch for every network of every generation."""
        return self._terms[0]

    @cached_property
    def shepherd_eps(self) -> np.ndarray:
        """(E, T, 2): [cos, sin] of the shepherd's noise angle of every step."""
        return self._terms[1]

    @cached_property
    def _terms(self) -> tuple[np.ndarray, np.ndarray]:
        E, T, N = self.sheep_noise.shape[:3]
        sheep, shepherd = np.empty((E, T, N, 3)), np.empty((E, T, 2))
        noise_terms(np.ascontiguousarray(self.sheep_noise), np.ascontiguousarray(self.shepherd_noise), sheep,
                    shepherd)
        return sheep, shepherd

    def grazing_flock(self, world: WorldSettings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, H, F): A and H (E, T+1, N, 2), the sheep and their headings after every step of each episode with
        the shepherd out of reach (sim.world.grazing_flock), and F (E, T+1, FLOCK) the flock's part of each of
        those states' frames (sim.world.flock_features). Worked out once per batch and world, since a training
        run rolls out the same batch for every network of every generation."""
        w = world.packed()
        key = w.tobytes()
        if key not in self._grazing:
            E, T, N = self.sheep_noise.shape[:3]
            A, H = np.empty((E, T + 1, N, 2)), np.empty((E, T + 1, N, 2))
            grazing_flock(np.ascontiguousarray(self.sheep0), w, self.sheep_eps, A, H)
            F = np.empty((E, T + 1, FLOCK))
            flock_features(A, w, F)
            self._grazing[key] = (A, H, F)
        return self._grazing[key]

    @cached_property
    def _grazing(self) -> dict:
        return {}

    def subset(self, episodes) -> "EpisodeBatch":
        """The batch of some of its episodes (a slice or an index array)."""
        return EpisodeBatch(self.sheep0[episodes], self.shepherd0[episodes], self.sheep_noise[episodes],
                            self.shepherd_noise[episodes], self.seeds[episodes])


def draw_episodes(
    world: WorldSettings,
    sheep: SheepStart | tuple[SheepStart, ...],
    shepherd: ShepherdStart | tuple[ShepherdStart, ...],
    seeds,
    steps: int,
) -> EpisodeBatch:
    """Draw the starts and noise of one episode per seed (see the module docstring for the order).

    sheep and shepherd may be tuples of one length: the layouts of an assessment, (sheep[k], shepherd[k]) the
    k-th. Each episode then takes one of them, uniformly, by the first draw of its seed; an episode of a
    single layout draws no such number, so its episode is what it was before layouts existed.
    """
    seeds = np.asarray(seeds, dtype=np.int64).reshape(-1)
    E, N, T = seeds.size, world.N, int(steps)
    if T < 1:
        raise ValueError(f"steps must be >= 1, got {T}")
    layouts = list(zip(sheep, shepherd)) if isinstance(sheep, tuple) else [(sheep, shepherd)]
    if isinstance(sheep, tuple) != isinstance(shepherd, tuple) or not layouts or \
            (isinstance(sheep, tuple) and len(sheep) != len(shepherd)):
        raise ValueError("sheep and shepherd starts must be one of each, or tuples of one length (the layouts)")
    sheep0 = np.empty((E, N, 2))
    shepherd0 = np.empty((E, 2))
    sheep_noise = np.empty((E, T, N, 2))
    shepherd_noise = np.empty((E, T))
    for k, seed in enumerate(seeds):
        rng = np.random.default_rng(int(seed))
        flock, dog = layouts[int(rng.integers(len(layouts)))] if len(layouts) > 1 else layouts[0]
        sheep0[k] = flock.draw(rng, N)
        shepherd0[k] = dog.draw(rng)
        _draw_noise(rng, T, N, sheep_noise[k], shepherd_noise[k])
    return EpisodeBatch(sheep0, shepherd0, sheep_noise, shepherd_noise, seeds)


def _draw_noise(rng: np.random.Generator, T: int, N: int, sheep_noise: np.ndarray, shepherd_noise: np.ndarray):
    sheep_noise[:, :, 0] = rng.uniform(0.0, 2.0 * np.pi, (T, N))
    sheep_noise[:, :, 1] = rng.uniform(0.0, 1.0, (T, N))
    shepherd_noise[:] = rng.uniform(0.0, 2.0 * np.pi, T)


def episodes_from_states(sheep0: np.ndarray, shepherd0: np.ndarray, seeds, steps: int) -> EpisodeBatch:
    """Episodes that start from given states (sheep0 (E, N, 2), shepherd0 (E, 2); sheep headings zero), with the
    noise of each drawn from its seed: from numpy.random.default_rng([seed, 1]), a stream apart from the one of
    draw_episodes, so that an episode continued from where another one of the same seed stood does not
    replay its noise."""
    seeds = np.asarray(seeds, dtype=np.int64).reshape(-1)
    sheep0, shepherd0 = np.array(sheep0, dtype=np.float64), np.array(shepherd0, dtype=np.float64)
    E, N, T = seeds.size, sheep0.shape[1], int(steps)
    if sheep0.shape != (E, N, 2) or shepherd0.shape != (E, 2):
        raise ValueError(f"states of {E} episodes need sheep0 ({E}, N, 2) and shepherd0 ({E}, 2), got "
                         f"{sheep0.shape} and {shepherd0.shape}")
    sheep_noise, shepherd_noise = np.empty((E, T, N, 2)), np.empty((E, T))
    for k, seed in enumerate(seeds):
        _draw_noise(np.random.default_rng([int(seed), 1]), T, N, sheep_noise[k], shepherd_noise[k])
    return EpisodeBatch(sheep0, shepherd0, sheep_noise, shepherd_noise, seeds)


def default_starts(world: WorldSettings) -> tuple[SheepStart, ShepherdStart]:
    """The conventional validation start: sheep scattered in the upper-right quarter, shepherd at the origin corner.

    The goal is at (goal_x, goal_y), the origin by default, so the flock must be carried across the field.
    """
    half = world.L / 2.0
    return Scattered(box=(half, half, world.L, world.L)), ShepherdAt(point=(0.0, 0.0))
