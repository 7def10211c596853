"""A curriculum's skill as a Gymnasium environment: `make(FILE, skill=..., instruction=..., assessment=...)`.

Needs the `gym` extra (`pip install 'curricdsl[gym]'`). Importing this package registers ENV_ID with
Gymnasium, so `gymnasium.make("curricdsl.gym:curricdsl/Curriculum-v0", curriculum=FILE, skill=...)` and
`gymnasium.make_vec(..., vectorization_mode="vector_entry_point")` work too. docs/gym.md has the details.
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError as err:  # the core install does not carry Gymnasium
    raise ImportError("curricdsl.gym needs Gymnasium: pip install 'curricdsl[gym]'") from err

ENV_ID = "curricdsl/Curriculum-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="curricdsl.gym.env:CurriculumEnv",
                       vector_entry_point="curricdsl.gym.vector:CurriculumVectorEnv")


def make(curriculum, skill: str | None = None, instruction: str | None = None, assessment: str | None = None,
         **kwargs) -> gymnasium.Env:
    """The environment of one formative line (default: the first; see CurriculumEnv), made by gymnasium.make."""
    return gymnasium.make(ENV_ID, curriculum=str(curriculum), skill=skill, instruction=instruction,
                          assessment=assessment, **kwargs)


def make_vec(curriculum, num_envs: int = 8, skill: str | None = None, instruction: str | None = None,
             assessment: str | None = None, **kwargs):
    """`num_envs` episodes of that line stepped together in one numba call (CurriculumVectorEnv)."""
    return gymnasium.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point",
                              curriculum=str(curriculum), skill=skill, instruction=instruction,
                              assessment=assessment, **kwargs)


__all__ = ["ENV_ID", "make", "make_vec"]
