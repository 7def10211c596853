"""The numba function types of the pieces a rollout takes: observation, policy, reward and pass test.

The batch rollout is compiled once for these first-class function types (not once per function), so its
on-disk numba cache is reused whatever controller or reward is passed in. Every such function must be
declared with exactly the signature below, e.g. `@njit(REWARD_SIG, cache=True)`.

- observe(frame, obs_out) -> None: writes the learner's inputs for the current feature frame.
- policy(obs, params, action_out) -> None: writes action_out[0] = heading (radians) and
  action_out[1] = speed (fraction of delta_s, in [0, 1]); params is one row of the population's weights.
  The rollout's action_out has ACTION_SIZE entries: those past the first two are scratch the policy may use.
- reward(prev, cur) -> float: the per-step reward from the previous and the current feature frame.
- passes(frame) -> bool: the assessment's pass criterion on the current frame.
"""

from numba import types

_vec = types.float64[::1]

ACTION_SCRATCH = 64  # scratch past the action, for a policy's work (curricdsl.learn.network: its units)
ACTION_SIZE = 2 + ACTION_SCRATCH

OBSERVE_SIG = types.void(_vec, _vec)
POLICY_SIG = types.void(_vec, _vec, _vec)
REWARD_SIG = types.float64(_vec, _vec)
PASSES_SIG = types.boolean(_vec)

ObserveFn = types.FunctionType(OBSERVE_SIG)
PolicyFn = types.FunctionType(POLICY_SIG)
RewardFn = types.FunctionType(REWARD_SIG)
PassesFn = types.FunctionType(PASSES_SIG)
