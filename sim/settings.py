"""The world's parameters: one validated record, defaults from Strömbom et al. 2014 (REFERENCE §1)."""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

# Order of the packed parameter vector the kernels read (`WorldSettings.packed`). The last, f_N, is derived: the
# frame of every step reads it, and its pow was a library call a step.
PACKED_FIELDS = (
    "N", "n", "L", "r_s", "r_a", "rho_a", "c", "rho_s", "h", "e", "delta", "p", "delta_s",
    "goal_x", "goal_y", "goal_radius", "expert_stop_factor", "expert_slowdown", "f_N",
)
P = {name: i for i, name in enumerate(PACKED_FIELDS)}


class WorldSettings(BaseModel):
    """Parameters of the Strömbom shepherding world."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    N: int = Field(40, ge=1, le=1000, description="number of sheep")
    n: int = Field(20, ge=0, description="nearest neighbours whose local centre of mass (LCM) attracts a sheep; < N")
    L: float = Field(150.0, gt=0, description="side of the square field (starts and figures use it; no walls)")
    r_s: float = Field(65.0, ge=0, description="shepherd detection distance: sheep farther than this only graze")
    r_a: float = Field(2.0, ge=0, description="sheep-sheep interaction (repulsion) distance")
    rho_a: float = Field(2.0, ge=0, description="weight of repulsion from sheep closer than r_a")
    c: float = Field(1.05, ge=0, description="weight of attraction to the LCM of the n nearest neighbours")
    rho_s: float = Field(1.0, ge=0, description="weight of repulsion from the shepherd")
    h: float = Field(0.5, ge=0, description="inertia: weight of the sheep's previous heading")
    e: float = Field(0.3, ge=0, description="noise weight, for sheep and shepherd alike")
    delta: float = Field(1.0, ge=0, description="sheep step length per time step")
    p: float = Field(0.05, ge=0, le=1, description="probability per step that a grazing sheep takes a random step")
    delta_s: float = Field(1.5, ge=0, description="shepherd step length per time step at full speed")
    goal_x: float = Field(0.0, description="goal position, x")
    goal_y: float = Field(0.0, description="goal position, y")
    goal_radius: float = Field(10.0, ge=0, description="the flock is at the goal when its GCM is this close to it")
    expert_stop_factor: float = Field(
        3.0, ge=0, description="the expert stops (or slows) within this many r_a of any sheep"
    )
    expert_slowdown: bool = Field(
        False, description="near sheep the expert moves 0.3 r_a per step instead of stopping"
    )

    @model_validator(mode="after")
    def _neighbours_fewer_than_sheep(self):
        if self.n >= self.N and not (self.N == 1 and self.n == 0):
            raise ValueError(f"n (nearest neighbours) must be < N (sheep): got n = {self.n}, N = {self.N}")
        return self

    @property
    def f_N(self) -> float:
        """Flock radius of Strömbom's model: a flock is collected when every sheep is within f_N of the GCM."""
        return self.r_a * self.N ** (2.0 / 3.0)

    def packed(self) -> np.ndarray:
        """The parameters as the float64 vector the kernels take (order: PACKED_FIELDS)."""
        return np.array([float(getattr(self, name)) for name in PACKED_FIELDS], dtype=np.float64)


def describe_fields() -> list[tuple[str, str, str]]:
    """(name, default, description) for every field: the settings table of docs and reports."""
    return [
        (name, repr(field.default), field.description or "")
        for name, field in WorldSettings.model_fields.items()
    ]
