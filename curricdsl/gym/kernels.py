"""The numba kernels of the Gymnasium environments: begin episodes and advance a batch of them by one step.

These are the only call sites of the world's step functions (sim.world.sheep_step_called, shepherd_step,
write_frame) in curricdsl.gym, in the order of sim.rollout.run_episode: sheep step, shepherd step, frame,
reward, pass test. So an episode stepped here with the actions a rollout's policy would choose is that
rollout's episode, bit for bit.

State of E episodes, each double-buffered (index [e, parity[e]] holds the current half):
sheep, headings (E, 2, N, 2); shepherd (E, 2, 2); frames (E, 2, FRAME_SIZE); parity, t (E,) int64 (t = steps
taken). Scratch of the sheep step (sim.world.SheepScratch): D2 (E, N, W), R (E, TERMS, W) (the step's terms
of each sheep; W = sim.world.terms_width(N)), buf (E, N) and near (E, N, W) int64. Noise (drawn by
sim.starts, never here), as the steps take it: sheep_eps (E, T, N, 3), shepherd_eps (E, T, 2).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange, types

from curricdsl.learn.network import turned
from sim.kernel_types import OBSERVE_SIG, PASSES_SIG, REWARD_SIG, ObserveFn, PassesFn, RewardFn
from sim.world import SheepScratch, carry_memory, sheep_step_called, shepherd_step, write_frame

_f1, _f2, _f3, _f4 = types.float64[::1], types.float64[:, ::1], types.float64[:, :, ::1], types.float64[:, :, :, ::1]
_i1, _i3, _b1 = types.int64[::1], types.int64[:, :, ::1], types.boolean[::1]

# rules_<instruction>(prev, cur, out): out[k] = the contribution of rule k + 1 (curricdsl.compiler.api)
RULES_SIG = types.void(_f1, _f1, _f1)
RulesFn = types.FunctionType(RULES_SIG)


def first_class(kernels) -> tuple:
    """(observe, reward, rules, passes) as first-class function values whose addresses are looked up once:
    numba's own lookup of a jitted function passed as an argument costs tens of microseconds a call, more than
    a step of a small flock."""
    signatures = (OBSERVE_SIG, REWARD_SIG, RULES_SIG, PASSES_SIG)
    return tuple(types.CompileResultWAP(k.get_compile_result(sig)) for k, sig in zip(kernels, signatures))


@njit(cache=True)
def _advance(observe, reward, rules, passes, w, steps, e, sheep, headings, shepherd, frames, parity, t, D2, R, buf,
             near, sheep_eps, shepherd_eps, heading, speed, with_rules, obs_out, rules_out):
    """Episode e takes one step with the action (heading, speed): returns (reward, passed)."""
    p = parity[e]
    q = 1 - p
    k = t[e]  # steps taken so far: this is step k + 1, moved by the noise drawn for it
    work = SheepScratch(D2[e], D2[e].view(np.int64), buf[e], near[e], R[e])
    sheep_step_called(sheep[e, p], headings[e, p], shepherd[e, p], w, sheep_eps[e], k, sheep[e, q], headings[e, q],
                      work)
    shepherd_step(shepherd[e, p], heading, speed, shepherd_eps[e], k, w, shepherd[e, q])
    write_frame(sheep[e, q], shepherd[e, q], heading, min(max(speed, 0.0), 1.0), k + 1, steps, w, frames[e, q])
    carry_memory(frames[e, p], frames[e, q])
    r = reward(frames[e, p], frames[e, q])
    if with_rules:
        rules(frames[e, p], frames[e, q], rules_out[e])
    parity[e] = q
    t[e] = k + 1
    observe(frames[e, q], obs_out[e])
    return r, passes(frames[e, q])


_STEP_SIG = types.void(
    ObserveFn, RewardFn, RulesFn, PassesFn, _f1, types.int64, _f4, _f4, _f3, _f3, _i1, _i1, _f3, _f3, _f2, _i3,
    _f4, _f3, _f2, _b1, types.boolean, _f2, _f1, _b1, _f2,
)


def _step_body(observe, reward, rules, passes, w, steps, sheep, headings, shepherd, frames, parity, t, D2, R, buf,
               near, sheep_eps, shepherd_eps, actions, active, with_rules, obs_out, rewards_out, passed_out,
               rules_out):
    """Every active episode takes one step: actions (E, 2) of [heading, speed]; obs_out (E, n_obs + 1) holds the
    observation the actions were chosen on and is overwritten by the next one (its last column: the learner's
    frame, by which the heading is turned, as the rollout's policy does); rewards_out (E,), passed_out (E,),
    rules_out (E, K) are written for the active ones only."""
    n_obs = obs_out.shape[1] - 1
    for ee in prange(sheep.shape[0]):
        e = np.int64(ee)  # the parfor index may be unsigned; keep index arithmetic in int64
        if active[e]:
            heading = actions[e, 0]
            if obs_out[e, n_obs] != 0.0:
                heading = turned(heading, obs_out[e, n_obs])
            r, ok = _advance(observe, reward, rules, passes, w, steps, e, sheep, headings, shepherd, frames, parity,
                             t, D2, R, buf, near, sheep_eps, shepherd_eps, heading, actions[e, 1],
                             with_rules, obs_out, rules_out)
            rewards_out[e] = r
            passed_out[e] = ok


# The same step, parallel over episodes (the vector environment) and on one thread (the single one).
step_parallel = njit(_STEP_SIG, cache=True, parallel=True)(_step_body)
step_serial = njit(_STEP_SIG, cache=True)(_step_body)


@njit(types.void(ObserveFn, PassesFn, _f1, types.int64, _f3, _f2, _f4, _f4, _f3, _f3, _i1, _i1, _i3, _b1, _f2,
                 _b1), cache=True)
def begin(observe, passes, w, steps, sheep0, shepherd0, sheep, headings, shepherd, frames, parity, t, near,
          which, obs_out, passed_out):
    """Start the episodes marked in `which` from sheep0 (E, N, 2) and shepherd0 (E, 2): frame 0, its
    observation, and whether the criterion already holds."""
    for e in range(sheep.shape[0]):
        if not which[e]:
            continue
        parity[e] = 0
        t[e] = 0
        sheep[e, 0] = sheep0[e]
        headings[e, 0] = 0.0
        shepherd[e, 0] = shepherd0[e]
        near[e] = 0
        frames[e, 0] = 0.0  # the episode's memory starts at zero
        write_frame(sheep[e, 0], shepherd[e, 0], 0.0, 0.0, 0, steps, w, frames[e, 0])
        observe(frames[e, 0], obs_out[e])
        passed_out[e] = passes(frames[e, 0])
