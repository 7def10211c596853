"""The learner's frame (`frame ANGLE` in the entry): vectors sensed in a turned frame, the heading turned back.

Checked against plain numpy (the observation), against the unturned policy (the heading), and as the property
the frame is for: a framed learner's episode turned about the goal is the same episode turned, where an
unframed learner's is not.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from curricdsl.check import check
from curricdsl.compiler import build
from curricdsl.learn.curriculum import problem
from curricdsl.learn.hierarchy import hierarchy_policy, pack_hierarchy
from curricdsl.learn.network import NetworkLayout, init_population, spann_policy, turned
from curricdsl.syntax import parse
from curricdsl.syntax.formatter import format_source
from sim.rollout import rollout
from sim.settings import WorldSettings
from sim.starts import EpisodeBatch
from sim.vocabulary import FRAME_SIZE
from sim.world import write_frame

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
SENSE = "    sense (shepherd - gcm) / L, (gcm - goal) / L, bias\n"
FRAMED = TUTORIAL.replace(SENSE, SENSE + "    frame bearing(goal, gcm)\n")


@pytest.fixture(scope="module")
def tutorials(tmp_path_factory):
    d = tmp_path_factory.mktemp("frame")
    (d / "framed.curric").write_text(FRAMED, encoding="utf-8")
    (d / "world.curric").write_text(TUTORIAL, encoding="utf-8")
    return build(d / "framed.curric"), build(d / "world.curric")


def _frames(world: WorldSettings, count: int, seed: int) -> list[np.ndarray]:
    rng, w, out = np.random.default_rng(seed), world.packed(), []
    for _ in range(count):
        A = rng.uniform(-150, 150, (world.N, 2))
        S = rng.uniform(-150, 150, 2)
        f = np.zeros(FRAME_SIZE)
        write_frame(A, S, 0.0, 0.0, 1, 400, w, f)
        out.append(f)
    return out


def test_vectors_are_sensed_in_the_turned_frame_and_its_angle_follows(tutorials):
    framed, plain = tutorials
    assert framed.n_obs == plain.n_obs == 5
    for f in _frames(framed.world, 50, 1):
        a, b = np.zeros(framed.n_obs + 1), np.zeros(plain.n_obs + 1)
        framed.observe(f, a)
        plain.observe(f, b)
        gcm = b[2:4] * framed.world.L  # (gcm - goal) / L, the goal at the origin
        theta = math.atan2(gcm[1], gcm[0]) % (2 * math.pi)
        c, s = math.cos(theta), math.sin(theta)
        for k in (0, 2):  # the two vectors, turned by -theta
            np.testing.assert_allclose(a[k:k + 2], [c * b[k] + s * b[k + 1], -s * b[k] + c * b[k + 1]], atol=1e-14)
        assert a[4] == b[4] == 1.0  # a scalar (bias) is not turned
        assert a[5] == pytest.approx(theta, abs=1e-12) and b[5] == 0.0  # the slot past the inputs


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 2 * math.pi, exclude_max=True), st.integers(0, 2**31))
def test_the_policy_turns_its_heading_by_the_frame(turn, seed):
    layout = NetworkLayout(n_in=3, hidden=4)
    net = init_population(np.random.default_rng(seed), layout, 1)[0]
    obs = np.random.default_rng(seed + 1).normal(size=3)
    plain, framed, exact = np.zeros(2), np.zeros(2), np.zeros(2)
    spann_policy(obs.copy(), net, plain)  # no slot past the inputs: no turn
    spann_policy(np.append(obs, 0.0), net, exact)  # a zero slot: the same heading, bit for bit
    spann_policy(np.append(obs, turn), net, framed)
    assert exact[0] == plain[0] and exact[1] == plain[1] == framed[1]
    assert 0.0 <= framed[0] < 2 * math.pi
    diff = (framed[0] - plain[0] - turn) % (2 * math.pi)
    assert min(diff, 2 * math.pi - diff) < 1e-12


@settings(max_examples=200, deadline=None)
@given(st.floats(0.0, 2 * math.pi, exclude_max=True), st.floats(-10.0, 10.0))
def test_turned_stays_in_range(heading, turn):
    assert 0.0 <= turned(heading, turn) < 2 * math.pi


def _turned_by_fmod(heading, turn):
    """turned as it was first written: Python's float % (fmod, then the sign of 2 pi), which numba's % follows."""
    h = (heading + turn) % (2 * math.pi)
    return 0.0 if h >= 2 * math.pi else h


TWO_PI = 2 * math.pi
EDGES = [0.0, -0.0, TWO_PI, -TWO_PI, 2 * TWO_PI, -2 * TWO_PI, math.pi, -math.pi, 5e-324, -5e-324, 1e-17, -1e-17,
         1e300, -1e300, math.inf, -math.inf, math.nan] + [
    math.nextafter(x, to) for x in (TWO_PI, 2 * TWO_PI, -TWO_PI, -2 * TWO_PI) for to in (-math.inf, math.inf)]


@settings(max_examples=500, deadline=None)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-20.0, 20.0), st.sampled_from(EDGES)),
       st.one_of(st.floats(-4.0, 4.0), st.sampled_from(EDGES)))
def test_turned_is_the_fmod_formula_bit_for_bit(heading, turn):
    # turned skips the fmod within a turn of [0, 2 pi): the same bits as the % everywhere, signed zeros included
    want = _turned_by_fmod(heading, turn)
    assert np.float64(turned(heading, turn)).tobytes() == np.float64(want).tobytes()


def test_turned_is_the_fmod_formula_at_every_pair_of_edges():
    for heading in EDGES:
        for turn in EDGES:
            got, want = turned(heading, turn), _turned_by_fmod(heading, turn)
            assert np.float64(got).tobytes() == np.float64(want).tobytes(), (heading, turn, got, want)


def test_turned_values():
    assert turned(6.0, 1.0) == pytest.approx(7.0 - 2 * math.pi)
    assert turned(1.0, -2.0) == pytest.approx(2 * math.pi - 1.0)
    assert turned(0.0, -1e-17) == 0.0  # 2 pi - 1e-17 rounds to 2 pi: that is 0


def _turned_batch(batch: EpisodeBatch, phi: float) -> EpisodeBatch:
    """The same episodes turned by phi about the origin (the goal): starts, and every drawn direction."""
    c, s = math.cos(phi), math.sin(phi)
    R = np.array([[c, -s], [s, c]])
    noise = batch.sheep_noise.copy()
    noise[..., 0] += phi
    return EpisodeBatch(sheep0=batch.sheep0 @ R.T, shepherd0=batch.shepherd0 @ R.T, sheep_noise=noise,
                        shepherd_noise=batch.shepherd_noise + phi, seeds=batch.seeds)


def _deviation(compiled, phi: float) -> float:
    """Largest distance between the episode turned by phi and the turned episode, over shepherd and sheep."""
    prob = problem(compiled, "driving", "drive", "drive_env")
    batch = prob.assessment.draw(prob.world, np.arange(3) + 77)
    nets = init_population(np.random.default_rng(5), NetworkLayout(n_in=compiled.n_obs, hidden=10), 4)
    runs = [rollout(prob.world, b, compiled.observe, spann_policy, nets, prob.reward, prob.passes,
                    n_obs=compiled.n_obs, stop_on_pass=False, record=True, parallel=False)
            for b in (batch, _turned_batch(batch, phi))]
    c, s = math.cos(phi), math.sin(phi)
    R = np.array([[c, -s], [s, c]])
    steps = 20  # rounding grows in the flock (close sheep repel along their tiny difference): 1e-10 by step 20
    dog = np.abs(runs[0].shepherd[:, :steps] @ R.T - runs[1].shepherd[:, :steps]).max()
    flock = np.abs(runs[0].sheep[:, :steps] @ R.T - runs[1].sheep[:, :steps]).max()
    return float(max(dog, flock))


@pytest.mark.parametrize("phi", [0.7, 2.0, -1.3])
def test_a_framed_learner_does_the_same_at_every_bearing(tutorials, phi):
    framed, plain = tutorials
    assert _deviation(framed, phi) < 1e-8
    # the property can fail: the same networks sensing and steering in the world's frame do other things
    assert _deviation(plain, phi) > 1.0


def test_the_hierarchy_turns_the_chosen_network_by_the_frame():
    compiled = build(ROOT / "curricula" / "shepherding.curric")
    n = compiled.n_obs
    nets = init_population(np.random.default_rng(3), NetworkLayout(n_in=n, hidden=20), 2)
    packed = pack_hierarchy(list(nets))
    for f in _frames(compiled.world, 20, 2):
        obs = np.zeros(n + 2)  # the choice, the inputs, the frame's slot (the rollout's n_obs + 1)
        compiled.observe_hierarchy(f, obs)
        assert obs[1 + n] != 0.0
        got, want = np.zeros(2), np.zeros(2)
        hierarchy_policy(obs, packed, got)
        spann_policy(obs[1:].copy(), nets[int(obs[0])], want)
        assert got[0] == want[0] and got[1] == want[1]
        unturned = np.zeros(2)
        spann_policy(obs[1:1 + n].copy(), nets[int(obs[0])], unturned)
        assert got[0] == pytest.approx(turned(unturned[0], obs[1 + n]), abs=1e-12)


def test_the_checker_takes_one_scalar_frame():
    def codes(text):
        return [d.code for d in check(parse(text, "t.curric"))]

    assert codes(FRAMED) == []
    assert "E033" in codes(FRAMED.replace("frame bearing(goal, gcm)", "frame gcm - goal"))  # a vector
    assert "E050" in codes(FRAMED.replace("frame bearing(goal, gcm)", "frame 0\n    frame bearing(goal, gcm)"))
    assert codes(FRAMED.replace("frame bearing(goal, gcm)", "frame bearing(goal, gcm) + bogus")) != []


def test_fmt_keeps_the_frame():
    text = FRAMED.replace("frame bearing(goal, gcm)", "frame   bearing( goal,gcm )")
    out = format_source(text)
    assert "    frame bearing(goal, gcm)\n" in out and format_source(out) == out
    assert parse(out).entry.frames[0].span.line == out.splitlines().index("    frame bearing(goal, gcm)") + 1


def test_a_framed_rollout_without_the_frame_slot_would_not_turn(tutorials):
    """The frame reaches the policy only through the slot past the inputs: zero it and the heading is the
    network's own (so a caller that allocates n_obs numbers gets the unframed learner, never garbage)."""
    framed, _ = tutorials
    net = init_population(np.random.default_rng(9), NetworkLayout(n_in=framed.n_obs, hidden=10), 1)[0]
    f = _frames(framed.world, 1, 4)[0]
    obs = np.zeros(framed.n_obs + 1)
    framed.observe(f, obs)
    a, b = np.zeros(2), np.zeros(2)
    spann_policy(obs, net, a)
    spann_policy(obs[:framed.n_obs].copy(), net, b)
    assert a[0] == pytest.approx(turned(b[0], obs[-1]), abs=1e-12) and obs[-1] != 0.0
