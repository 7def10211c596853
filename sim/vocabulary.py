"""The vocabulary: the named quantities of a feature frame, their types, slots and meanings.

A feature frame is a flat float64 vector written by the world after every step. Curricula talk about the
world only through these names; the checker validates names against this table and the compiler emits
`frame[slot]` reads from it, so a second world can be added by publishing a second vocabulary.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Kind = Literal["vector", "scalar", "boolean"]


@dataclass(frozen=True)
class Quantity:
    """One name a curriculum may use: its type, the frame slots holding it, and what it means."""

    name: str
    kind: Kind
    slots: tuple[int, ...]
    meaning: str
    heading: str | None = None  # for an entity: the scalar quantity that is its heading, if the world has one


def _build() -> tuple[Quantity, ...]:
    rows: list[tuple[str, Kind, int, str, str | None]] = [
        ("shepherd", "vector", 2, "shepherd position Psi", "shepherd_heading"),
        ("shepherd_heading", "scalar", 1, "heading the shepherd was commanded this step, radians in [0, 2pi)", None),
        ("shepherd_speed", "scalar", 1, "speed the shepherd was commanded this step, a fraction of delta_s in [0, 1]", None),
        ("gcm", "vector", 2, "global centre of mass Phi of all sheep", None),
        ("furthest", "vector", 2, "position of the sheep farthest from the GCM (sigma)", None),
        ("furthest_dist", "scalar", 1, "distance of the furthest sheep from the GCM", None),
        ("collect_point", "vector", 2, "collecting point P_c: r_a behind the furthest sheep, on the line from the GCM", None),
        ("drive_point", "vector", 2, "driving point P_d: r_a*sqrt(N) behind the GCM, on the side away from the goal", None),
        ("goal", "vector", 2, "goal position P_G", None),
        ("f_N", "scalar", 1, "flock radius r_a*N^(2/3): collected when every sheep is within f_N of the GCM", None),
        ("force", "boolean", 1, "the shepherd exerts force on some sheep: at least one sheep within r_s of it", None),
        ("nearest_sheep_dist", "scalar", 1, "distance from the shepherd to its nearest sheep", None),
        ("spread", "scalar", 1, "mean distance of the sheep from the GCM", None),
        ("t", "scalar", 1, "step index: 0 at the start, t after t steps", None),
        ("T", "scalar", 1, "step limit of the episode", None),
        ("N", "scalar", 1, "number of sheep", None),
        ("n", "scalar", 1, "nearest neighbours in a sheep's LCM", None),
        ("L", "scalar", 1, "side of the field", None),
        ("r_a", "scalar", 1, "sheep-sheep interaction distance", None),
        ("r_s", "scalar", 1, "shepherd detection distance", None),
        ("delta_s", "scalar", 1, "shepherd step length at full speed", None),
        ("goal_radius", "scalar", 1, "the flock is at the goal when its GCM is this close to it", None),
    ]
    out, next_slot = [], 0
    for name, kind, width, meaning, heading in rows:
        out.append(Quantity(name, kind, tuple(range(next_slot, next_slot + width)), meaning, heading))
        next_slot += width
    return tuple(out)


VOCABULARY: tuple[Quantity, ...] = _build()
BY_NAME: dict[str, Quantity] = {q.name: q for q in VOCABULARY}
# After the quantities, the frame holds an episode's memory: slots the world never writes and the rollout
# carries from each frame to the next (zero at the start), so that a kernel can remember what happened
# earlier in the episode: a rule paid once, the skill a hierarchy chose last (the compiler assigns them).
S_MEMORY: int = VOCABULARY[-1].slots[-1] + 1
MEMORY_SLOTS = 16
FRAME_SIZE: int = S_MEMORY + MEMORY_SLOTS


def slot(name: str) -> int:
    """The first frame slot of a quantity (x for a vector)."""
    return BY_NAME[name].slots[0]


# Slot constants for the kernels, which cannot look names up at run time.
S_SHEPHERD = slot("shepherd")
S_HEADING = slot("shepherd_heading")
S_SPEED = slot("shepherd_speed")
S_GCM = slot("gcm")
S_FURTHEST = slot("furthest")
S_FURTHEST_DIST = slot("furthest_dist")
S_COLLECT = slot("collect_point")
S_DRIVE = slot("drive_point")
S_GOAL = slot("goal")
S_FN = slot("f_N")
S_FORCE = slot("force")
S_NEAREST = slot("nearest_sheep_dist")
S_SPREAD = slot("spread")
S_T = slot("t")
S_TMAX = slot("T")
S_N = slot("N")
S_NN = slot("n")
S_L = slot("L")
S_RA = slot("r_a")
S_RS = slot("r_s")
S_DELTA_S = slot("delta_s")
S_GOAL_RADIUS = slot("goal_radius")


def markdown_table() -> str:
    """The vocabulary as a Markdown table (docs/vocabulary.md is generated from this)."""
    lines = ["| name | type | frame slots | meaning |", "|---|---|---|---|"]
    for q in VOCABULARY:
        slots = ", ".join(str(s) for s in q.slots)
        lines.append(f"| `{q.name}` | {q.kind} | {slots} | {q.meaning} |")
    return "\n".join(lines)
