"""Batch rollouts: every (policy row, episode) pair run to its end inside numba, in parallel over pairs.

The rollout kernels are compiled once for the first-class function types of sim.kernel_types, so any
observation, policy, reward and pass kernel with those signatures plugs in without a recompile, and numba's
on-disk cache holds across processes. Python per step: none. While no sheep is within r_s of a shepherd
the sheep do not depend on it, so a rollout of several networks on one batch follows the flock's own
trajectory (the grazing flock, worked out once per episode) until each shepherd first comes within reach.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange, types

from sim.kernel_types import ACTION_SIZE, ObserveFn, PassesFn, PolicyFn, RewardFn
from sim.settings import WorldSettings
from sim.starts import EpisodeBatch
from sim.vocabulary import FRAME_SIZE, S_FORCE
from sim.world import carry_memory, sheep_scratch, sheep_step, shepherd_step, write_frame, write_frame_flock

_f1, _f2, _f3, _f4 = types.float64[::1], types.float64[:, ::1], types.float64[:, :, ::1], types.float64[:, :, :, ::1]
_i2, _b2 = types.int64[:, ::1], types.boolean[:, ::1]


@njit(cache=True)
def run_episode(observe, policy, reward, passes, params, w, sheep0, shepherd0, sheep_eps, shepherd_eps,
                steps, stop_on_pass, n_obs, rec_sheep, rec_shepherd, rec_frames, record, graze_A, graze_H, graze_F,
                grazing):
    """One episode: returns (summed reward, steps taken, passed, first step with a non-finite reward or a NaN
    action, or -1).

    sheep0: (N, 2); shepherd0: (2,); sheep_eps: (T, N, 3); shepherd_eps: (T, 2) (EpisodeBatch); rec_*: (T+1,
    ...) views written only when `record`; graze_A, graze_H: (T+1, N, 2) the flock's own trajectory
    (sim.world.grazing_flock) and graze_F (T+1, FLOCK) its frames' flock part, read only when `grazing`.
    Allocates the episode's state, then runs its steps (_steps). The observation has a slot past its n_obs
    inputs, zero unless the observe kernel writes the learner's frame there (a framed entry: the policy turns
    its heading by it).
    """
    N = sheep0.shape[0]
    return _steps(observe, policy, reward, passes, params, w, sheep_eps, shepherd_eps, steps, stop_on_pass,
                  rec_sheep, rec_shepherd, rec_frames, record, graze_A, graze_H, graze_F, grazing, sheep0.copy(),
                  np.zeros((N, 2)), np.empty((N, 2)), np.empty((N, 2)), shepherd0.copy(), np.empty(2), sheep_scratch(N),
                  np.zeros(FRAME_SIZE), np.zeros(FRAME_SIZE), np.zeros(n_obs + 1), np.zeros(ACTION_SIZE))


@njit(cache=True, _nrt=False)
def _copy_flock(graze_A, graze_H, t, A, H):
    """A, H = the grazing flock after step t (element by element: a slice assignment would allocate)."""
    for i in range(A.shape[0]):
        A[i, 0] = graze_A[t, i, 0]
        A[i, 1] = graze_A[t, i, 1]
        H[i, 0] = graze_H[t, i, 0]
        H[i, 1] = graze_H[t, i, 1]


@njit(cache=True, _nrt=False)
def _record(rec_sheep, rec_shepherd, rec_frames, t, A, S, frame):
    """Keep the state after step t (element by element: a slice assignment would allocate)."""
    for i in range(A.shape[0]):
        rec_sheep[t, i, 0] = A[i, 0]
        rec_sheep[t, i, 1] = A[i, 1]
    rec_shepherd[t, 0] = S[0]
    rec_shepherd[t, 1] = S[1]
    for k in range(frame.shape[0]):
        rec_frames[t, k] = frame[k]


# No reference counting in the step loop (numba's internal _nrt=False: it allocates nothing, its arrays are
# the caller's): counting the references of the arrays handed to every kernel call took a fifth of a step.
@njit(cache=True, _nrt=False)
def _steps(observe, policy, reward, passes, params, w, sheep_eps, shepherd_eps, steps, stop_on_pass, rec_sheep,
           rec_shepherd, rec_frames, record, graze_A, graze_H, graze_F, grazing, A, H, A2, H2, S, S2, work, prev, cur,
           obs, action):
    """The steps of one episode from its start in A, H = 0, S. Step t moves the sheep from the state at t-1
    (the shepherd where it was), then the shepherd by the action chosen from the frame at t-1, then writes
    the frame at t (carrying the episode's memory slots over) and scores it. prev and cur, the frames of t-1
    and t, swap by name each step. With `grazing`, the sheep follow the flock's own trajectory (graze_A,
    graze_H) until the shepherd first comes within reach of one: the same steps, worked out once per episode.
    Meanwhile the frames are written from that trajectory and its flock part (graze_F), and A, H are filled
    from it at the first contact."""
    write_frame(A, S, 0.0, 0.0, 0, steps, w, cur)
    if record:
        _record(rec_sheep, rec_shepherd, rec_frames, 0, A, S, cur)
    total, bad = 0.0, -1
    if stop_on_pass and passes(cur):
        return total, 0, True, bad
    for t in range(1, steps + 1):
        observe(cur, obs)
        policy(obs, params, action)
        # an action of NaN (an input of NaN, or a network's sum of +inf and -inf) stood the shepherd still with
        # no word while the run trained on: the episode stops there, before step t, as at a non-finite reward
        if action[0] != action[0] or action[1] != action[1]:
            return total, t - 1, False, t
        # the frame's force (a sheep within r_s: sqrt of the least squared distance, as exact as sheep_step's
        # test of each sheep) is of the state the sheep step starts from
        if not (grazing and cur[S_FORCE] == 0.0):
            if grazing:  # the first contact: from here on the shepherd's past moves the sheep, step them
                _copy_flock(graze_A, graze_H, t - 1, A, H)
                grazing = False
            sheep_step(A, H, S, w, sheep_eps, t - 1, A2, H2, work)
            A, A2 = A2, A
            H, H2 = H2, H
        shepherd_step(S, action[0], action[1], shepherd_eps, t - 1, w, S2)
        S, S2 = S2, S
        prev, cur = cur, prev
        speed = min(max(action[1], 0.0), 1.0)
        if grazing:
            write_frame_flock(graze_A[t], S, action[0], speed, t, steps, w, cur, graze_F[t])
        else:
            write_frame(A, S, action[0], speed, t, steps, w, cur)
        carry_memory(prev, cur)
        r = reward(prev, cur)
        if record:
            _record(rec_sheep, rec_shepherd, rec_frames, t, graze_A[t] if grazing else A, S, cur)
        if not math.isfinite(r):
            return total, t, False, t
        total += r
        if passes(cur):
            if stop_on_pass:
                return total, t, True, bad
            if t == steps:
                return total, t, True, bad
    return total, steps, False, bad


_ROLLOUT_SIG = types.void(
    ObserveFn, PolicyFn, RewardFn, PassesFn, _f2, _f1, _f3, _f2, _f4, _f3, types.int64, types.boolean,
    types.int64, types.boolean, _f4, _f3, _f3, _f4, _f4, _f3, types.boolean, _f2, _i2, _b2, _i2,
)


def _rollout_body(observe, policy, reward, passes, params, w, sheep0, shepherd0, sheep_eps,
                  shepherd_eps, steps, stop_on_pass, n_obs, record, rec_sheep, rec_shepherd, rec_frames,
                  graze_A, graze_H, graze_F, grazing, fitness, steps_out, passed, nonfinite):
    P, E = params.shape[0], sheep0.shape[0]
    for kk in prange(P * E):
        k = np.int64(kk)  # the parfor index may be unsigned; keep index arithmetic in int64
        p = k // E
        e = k - p * E
        r = k if record else np.int64(0)
        g = e if grazing else np.int64(0)
        total, used, ok, bad = run_episode(
            observe, policy, reward, passes, params[p], w, sheep0[e], shepherd0[e], sheep_eps[e],
            shepherd_eps[e], steps, stop_on_pass, n_obs, rec_sheep[r], rec_shepherd[r], rec_frames[r], record,
            graze_A[g], graze_H[g], graze_F[g], grazing,
        )
        fitness[p, e] = total
        steps_out[p, e] = used
        passed[p, e] = ok
        nonfinite[p, e] = bad


# The same loop, parallel over pairs and on one thread (the latter for single-episode timing).
rollout_parallel = njit(_ROLLOUT_SIG, cache=True, parallel=True)(_rollout_body)
rollout_serial = njit(_ROLLOUT_SIG, cache=True)(_rollout_body)


# The grazing flock of a batch costs one network's sheep steps and is kept with the batch (E x (T+1) x N x 4
# floats). It pays when more than one network shares it: a training run rolls out every generation on one batch.
GRAZING_NETWORKS = 2
GRAZING_BYTES = 1 << 28


def use_grazing(networks: int, episodes: int, steps: int, N: int) -> bool:
    """Whether a rollout of this size should follow the batch's grazing flock: shared by two networks or more,
    and at most GRAZING_BYTES to keep."""
    return networks >= GRAZING_NETWORKS and episodes * (steps + 1) * N * 4 * 8 <= GRAZING_BYTES


@dataclass(frozen=True)
class RolloutResult:
    """Outcome of P x E episodes: fitness (P, E) summed reward, steps (P, E), passed (P, E), nonfinite (P, E)
    (the step of the first non-finite reward or NaN action, -1 if none), and when recorded sheep (P*E, T+1, N, 2),
    shepherd (P*E, T+1, 2) and frames (P*E, T+1, FRAME_SIZE), row p*E + e, valid up to steps[p, e]."""

    fitness: np.ndarray
    steps: np.ndarray
    passed: np.ndarray
    nonfinite: np.ndarray
    sheep: np.ndarray | None = None
    shepherd: np.ndarray | None = None
    frames: np.ndarray | None = None


def rollout(
    world: WorldSettings,
    batch: EpisodeBatch,
    observe,
    policy,
    params: np.ndarray,
    reward,
    passes,
    *,
    n_obs: int = FRAME_SIZE,
    stop_on_pass: bool = True,
    record: bool = False,
    parallel: bool = True,
    grazing: bool | None = None,
) -> RolloutResult:
    """Run every row of `params` (a policy's parameters) on every episode of `batch`.

    observe, policy, reward, passes: jitted kernels with the signatures of sim.kernel_types. grazing: follow
    the flock's own trajectory (batch.grazing_flock) until each shepherd first comes within reach of a sheep;
    the results are the same bits either way, so None chooses by cost (use_grazing).
    """
    params = np.ascontiguousarray(params, dtype=np.float64)
    if params.ndim != 2:
        raise ValueError(f"params must be (P, K), got shape {params.shape}")
    if batch.sheep0.shape[1] != world.N:
        raise ValueError(f"episodes hold {batch.sheep0.shape[1]} sheep, the world has N = {world.N}")
    P, E, T, N = params.shape[0], batch.episodes, batch.steps, world.N
    R = P * E if record else 1
    Tr = T + 1 if record else 1
    rec_sheep = np.zeros((R, Tr, N if record else 1, 2))
    rec_shepherd = np.zeros((R, Tr, 2))
    rec_frames = np.zeros((R, Tr, FRAME_SIZE if record else 1))
    fitness = np.zeros((P, E))
    steps_out = np.zeros((P, E), dtype=np.int64)
    passed = np.zeros((P, E), dtype=np.bool_)
    nonfinite = np.full((P, E), -1, dtype=np.int64)
    if grazing is None:
        grazing = use_grazing(P, E, T, N)
    if grazing:
        graze_A, graze_H, graze_F = batch.grazing_flock(world)
    else:
        graze_A = graze_H = np.zeros((1, 1, 1, 2))
        graze_F = np.zeros((1, 1, 1))
    kernel = rollout_parallel if parallel else rollout_serial
    kernel(
        observe, policy, reward, passes, params, world.packed(), batch.sheep0, batch.shepherd0,
        batch.sheep_eps, batch.shepherd_eps, T, stop_on_pass, int(n_obs), record,
        rec_sheep, rec_shepherd, rec_frames, graze_A, graze_H, graze_F, bool(grazing), fitness, steps_out, passed,
        nonfinite,
    )
    if not record:
        return RolloutResult(fitness, steps_out, passed, nonfinite)
    return RolloutResult(fitness, steps_out, passed, nonfinite, rec_sheep, rec_shepherd, rec_frames)
