"""The evolutionary loop of SPANN-R: evaluate a population in one batch rollout, PDE, log, checkpoint, resume.

Fitness of a network = its summed reward averaged over the training episodes (REFERENCE §2); objectives
(minimised) = (-fitness, active hidden units). By default the training starts are drawn once per run and
reused every generation (common random numbers; REFERENCE §4), `resample` draws fresh ones each generation.
With fixed starts a network's fitness is a function of the genes its policy reads alone, so a network met
before (a survivor, which comes back unchanged in the next generation, or a child whose changes fell only on
switched-off units) is not rolled out again (Memo).

Each generation's row is appended to history.jsonl; the whole state (PDE state, the Generator, the recorded
best networks) is checkpointed atomically every CHECKPOINT_EVERY generations or CHECKPOINT_SECONDS seconds,
and when the run is interrupted (Ctrl-C), so a resumed run ends exactly where an uninterrupted one would; a
killed run loses at most the generations since its last checkpoint.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from curricdsl.errors import WorkError
from curricdsl.interrupts import interrupted
from curricdsl.learn import pde
from curricdsl.learn.network import NetworkLayout, active_hidden, init_population, policy_key, spann_policy
from curricdsl.learn.problem import HELD_OUT_OFFSET, SEED_STRIDE, Problem, TrainSettings
from curricdsl.learn.runstore import DamagedRun, RunStore
from sim.kernel_types import ACTION_SIZE
from sim.rollout import rollout

WORST = -1e300  # the fitness of a network whose reward was not finite, with nonfinite = "worst"
# history fields that measure the machine, not the run: left out when two runs are compared
TIMING_FIELDS = ("seconds", "rollout_seconds", "select_seconds", "io_seconds")
CHECKPOINT_EVERY = 10  # generations
CHECKPOINT_SECONDS = 30.0


@dataclass(frozen=True)
class RunResult:
    """What a finished (or resumed-and-finished) run gives back."""

    best: np.ndarray  # params row of the final best network
    best_fitness: float
    history: list[dict]
    front_fitness: np.ndarray
    front_hidden: np.ndarray
    layout: NetworkLayout


def training_seeds(settings: TrainSettings, generation: int) -> np.ndarray:
    """Episode seeds of a generation's training starts: fixed per run unless resampling."""
    block = generation if settings.resample else 0
    base = settings.seed * SEED_STRIDE + block * settings.episodes
    return np.arange(base, base + settings.episodes)


def held_out_seeds(seed: int, episodes: int) -> np.ndarray:
    """Seeds of held-out evaluation episodes, disjoint from every training seed of run `seed`."""
    base = seed * SEED_STRIDE + HELD_OUT_OFFSET
    return np.arange(base, base + episodes)


def pde_settings(settings: TrainSettings) -> pde.PDESettings:
    return pde.PDESettings(population=settings.population, parents=settings.parents,
                           duplicate_removal=settings.duplicate_removal, rate_restart=settings.rate_restart,
                           rate_repair=settings.repair)


@dataclass(frozen=True)
class Outcome:
    """Per (network, episode) results of a generation: fitness (P, E) (WORST where not finite, with
    nonfinite = worst), passed (P, E)."""

    fitness: np.ndarray
    passed: np.ndarray


class Memo:
    """The outcomes of the survivors rolled out on this run's fixed training starts, by the genes their policy
    reads (policy_key: not the two self-adapted rates, which rate_restart may re-draw, nor the weights of
    switched-off units). A survivor comes back unchanged, and a child whose crossover and mutation changed no
    gene the policy reads is its parent's policy again: their episodes would replay bit for bit (about one
    child in ten measured on the shipped curriculum's rows)."""

    def __init__(self, layout: NetworkLayout):
        self.layout = layout
        self.rows: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def key(self, row: np.ndarray) -> bytes:
        return policy_key(row, self.layout)

    def keep(self, population: np.ndarray, outcome: Outcome, survivors: np.ndarray) -> None:
        """Keep the outcomes of the survivors only: they are the rows the next generation brings back, and the
        parents its children are made from."""
        wanted = {self.key(r) for r in survivors}
        self.rows = {k: (outcome.fitness[i], outcome.passed[i]) for i, r in enumerate(population)
                     if (k := self.key(r)) in wanted}


def evaluate(problem: Problem, population: np.ndarray, batch, settings: TrainSettings, memo: Memo | None = None):
    """Fitness (P,) of every network on every episode of `batch`, and the per-episode Outcome; networks found
    in `memo` are not rolled out again."""
    known = [memo.rows.get(memo.key(r)) if memo is not None else None for r in population]
    todo = np.array([i for i, k in enumerate(known) if k is None], dtype=np.int64)
    P, E = len(population), batch.episodes
    fitness, passed = np.zeros((P, E)), np.zeros((P, E), dtype=np.bool_)
    for i, k in enumerate(known):
        if k is not None:
            fitness[i], passed[i] = k
    if todo.size:
        res = rollout(problem.world, batch, problem.observe, spann_policy, population[todo], problem.reward,
                      problem.passes, n_obs=problem.n_obs, stop_on_pass=True)
        bad = res.nonfinite >= 0
        if bad.any():
            if settings.nonfinite == "error":
                raise WorkError(_nonfinite_message(problem, population[todo], batch, res))
            res.fitness[bad] = WORST
        fitness[todo], passed[todo] = res.fitness, res.passed
    return fitness.mean(axis=1), Outcome(fitness, passed)


def _nonfinite_message(problem: Problem, population, batch, res) -> str:
    p, e = map(int, np.argwhere(res.nonfinite >= 0)[0])
    t = int(res.nonfinite[p, e])
    replay = rollout(problem.world, batch.subset(slice(e, e + 1)), problem.observe, spann_policy, population[p:p + 1],
                     problem.reward, problem.passes, n_obs=problem.n_obs, record=True)
    inputs = _nan_action_inputs(problem, population[p], replay.frames[0, t - 1])
    if inputs is not None:
        text = f"the network's action is NaN at step {t} of a training episode (instruction {problem.instruction!r})"
        text += f": {inputs}"
    else:
        text = f"instruction {problem.instruction!r} gave a non-finite reward at step {t} of a training episode"
        if problem.explain_nonfinite is not None:
            text += ": " + problem.explain_nonfinite(replay.frames[0, t - 1], replay.frames[0, t])
    return text + " (or set the strategy option `nonfinite worst` to score such networks as the worst)"


def _nan_action_inputs(problem: Problem, row: np.ndarray, frame: np.ndarray) -> str | None:
    """What the network saw when its action was NaN on `frame` (the state its step acts from), or None when its
    action there is a number (the episode stopped at its reward)."""
    obs, action = np.zeros(problem.n_obs + 1), np.zeros(ACTION_SIZE)
    problem.observe(frame.copy(), obs)
    spann_policy(obs, row, action)
    if not np.isnan(action[:2]).any():
        return None
    bad = [f"input {k + 1} of {problem.n_obs} is {obs[k]}" for k in range(problem.n_obs) if not np.isfinite(obs[k])]
    if not np.isfinite(obs[problem.n_obs]):
        bad.insert(0, f"the frame's angle is {obs[problem.n_obs]}")
    if bad:
        return "; ".join(bad) + " there: look for a sense or frame that can be NaN or inf (the log of 0 or less, a " \
            "division by 0, an exp that overflows)"
    largest = float(np.max(np.abs(obs[:problem.n_obs])))
    return f"its inputs are finite (the largest is {largest:g}), but the network's sums overflow: scale the senses"


def _row(g, fitness, state, pop, layout, outcome: Outcome) -> dict:
    hidden = active_hidden(pop, layout)
    div = pde.survivor_diversity(state)
    best = int(np.argmax(fitness))
    return {
        "generation": g,
        "fitness_min": float(fitness.min()),
        "fitness_mean": float(fitness.mean()),
        "fitness_max": float(fitness.max()),
        "best_hidden": int(hidden[best]),
        "hidden_mean": float(hidden.mean()),
        "front_size": int((state.ranks == 0).sum()),
        "survivors": div.survivors,
        "distinct_survivors": div.distinct,
        "crossover_mean": div.mean_crossover,
        "mutation_mean": div.mean_mutation,
        "best_train_pass_rate": float(outcome.passed[best].mean()),
    }


def train(problem: Problem, settings: TrainSettings, out: Path | None = None, resume: bool = False,
          on_generation: Callable[[dict], None] | None = None, start: np.ndarray | None = None) -> RunResult:
    """Evolve networks for `problem`; with `out`, keep the run store there (and resume from it).

    start: the first population (rates included), (population, K): a stage of a chain goes on from the
    final population of the stage before (curriculum learning: Bengio et al. 2009); else it is drawn.
    """
    store = RunStore(out) if out is not None else None
    layout = NetworkLayout(n_in=problem.n_obs, hidden=settings.hidden)
    genome = layout.genome()
    rng = np.random.default_rng(settings.seed)
    state = pde.init(rng, genome, pde_settings(settings), _first_population(rng, layout, settings, start))
    history: list[dict] = []
    kept: dict[str, np.ndarray] = {}
    if store is not None:
        if resume and store.committed():
            state, history, kept = _load_checkpoint(store, rng, genome, pde_settings(settings), settings)
        else:
            _start_store(store, problem, settings, layout)
    saver = _Checkpointer(store, state, rng)
    memo = None if settings.resample else Memo(layout)
    batch = None
    recorded = set(settings.recorded_generations())
    first = settings.generations if _learnt(settings, history) else state.generation  # a resumed finished stage
    try:
        for g in range(first, settings.generations):
            t0 = time.perf_counter()
            if batch is None or settings.resample:
                batch = problem.assessment.draw(problem.world, training_seeds(settings, g))
            pop = pde.ask(rng, state)
            t1 = time.perf_counter()
            fitness, outcome = evaluate(problem, pop, batch, settings, memo)
            t2 = time.perf_counter()
            state = pde.tell(state, pop, pde.spann_objectives(fitness, active_hidden(pop, layout)))
            if memo is not None:
                memo.keep(pop, outcome, state.survivors)
            row = _row(g, fitness, state, pop, layout, outcome)
            if g in recorded:
                kept[f"gen_{g:05d}"] = pop[int(np.argmax(fitness))].copy()
            row |= {"rollout_seconds": t2 - t1, "select_seconds": time.perf_counter() - t0 - (t2 - t1),
                    "io_seconds": saver.io_seconds}
            row["seconds"] = row["select_seconds"] + row["rollout_seconds"] + saver.io_seconds
            history.append(row)
            saver.done(state, rng, history, kept)
            if on_generation is not None:
                on_generation(row)
            if _learnt(settings, history):
                break
    except KeyboardInterrupt:
        saver.checkpoint(whole_history=True)  # the last finished generation: a resume goes on from there exactly
        raise
    except Exception as err:
        if not interrupted():
            raise
        saver.checkpoint(whole_history=True)  # a Ctrl-C that numba's dispatch turned into another error
        raise KeyboardInterrupt from err
    saver.checkpoint()
    return _finish(store, state, history, kept, layout, settings)


def _learnt(settings: TrainSettings, history: list[dict]) -> bool:
    """The completion criterion (`until`) holds: the last generation's best network passed its share."""
    return settings.until is not None and bool(history) and history[-1]["best_train_pass_rate"] >= settings.until


def _first_population(rng, layout: NetworkLayout, settings: TrainSettings, start) -> np.ndarray:
    if start is None:
        return init_population(rng, layout, settings.population)
    start = np.asarray(start, dtype=np.float64)
    if start.shape != (settings.population, layout.size):
        raise WorkError(f"the stage before left {start.shape[0]} networks of {start.shape[1]} numbers; this stage "
                        f"trains {settings.population} of {layout.size} (population {settings.population}, "
                        f"{layout.n_in} inputs, hidden {layout.hidden})")
    return start


class _Checkpointer:
    """Appends each generation's row to the history and checkpoints every CHECKPOINT_EVERY generations or
    CHECKPOINT_SECONDS seconds; io_seconds is the time the last generation's writing took."""

    def __init__(self, store: RunStore | None, state, rng):
        self.store, self.state, self.history, self.kept = store, state, [], {}
        self.rng_state = rng.bit_generator.state
        self.saved_generation, self.saved_at, self.io_seconds = state.generation, time.perf_counter(), 0.0

    def done(self, state, rng, history, kept) -> None:
        """Generation state.generation - 1 is finished: keep its state, append its row, checkpoint if due."""
        t = time.perf_counter()
        self.state, self.history, self.kept = state, history, kept
        self.rng_state = rng.bit_generator.state  # before the next ask draws from it
        if self.store is not None:
            self.store.append_history(history[-1])
            if state.generation - self.saved_generation >= CHECKPOINT_EVERY or \
                    t - self.saved_at >= CHECKPOINT_SECONDS:
                self.checkpoint()
        self.io_seconds = time.perf_counter() - t

    def checkpoint(self, whole_history: bool = False) -> None:
        """whole_history: rewrite the history whole (atomically) instead of trusting the appended file: an
        interruption may have torn the line it was appending."""
        if self.store is None or self.saved_generation == self.state.generation and \
                self.store.file("checkpoint.npz").exists() and not whole_history:
            return
        if whole_history:
            self.store.write_history(self.history[: self.state.generation])
        _checkpoint(self.store, self.state, self.rng_state, self.kept)
        self.saved_generation, self.saved_at = self.state.generation, time.perf_counter()


def _start_store(store: RunStore, problem: Problem, settings: TrainSettings, layout: NetworkLayout) -> None:
    import numba

    from curricdsl import __version__

    store.path.mkdir(parents=True, exist_ok=True)
    from curricdsl.files import write_atomic

    write_atomic(store.file("curriculum.curric"), problem.source_text)
    a = problem.assessment
    store.write_json("settings.json", {
        "skill": problem.skill,
        "instruction": problem.instruction,
        "strategy": settings.model_dump(),
        "world": problem.world.model_dump(),
        "assessment": _assessment_record(a),
        "network": {"n_in": layout.n_in, "hidden": layout.hidden, "params": layout.size},
        "source_hash": problem.source_hash,
        "source_path": problem.source_path,
        "versions": {"curricdsl": __version__, "numpy": np.__version__, "numba": numba.__version__},
    })
    store.write_history([])
    store.write_json("run.json", {"status": "running", "generations_done": 0, "skill": problem.skill,
                                  "instruction": problem.instruction, "seed": settings.seed})


def _assessment_record(a) -> dict:
    """The assessment as settings.json records it: its one layout's starts, or each layout's (sim.starts makes
    several layouts tuples); a hand-over assessment's starts are made by the evaluation (run.json counts them)."""
    record = {"name": a.name}
    if isinstance(a.sheep, tuple):
        record["layouts"] = [[flock.model_dump(), dog.model_dump()] for flock, dog in zip(a.sheep, a.shepherd)]
    else:
        record |= {"sheep": a.sheep.model_dump(), "shepherd": a.shepherd.model_dump()}
    record |= {"steps": a.steps, "episodes": a.episodes, "pass_rate": a.pass_rate}
    return record | ({"hand_over": True} if a.starts is not None else {})


def _checkpoint(store: RunStore, state, rng_state: dict, kept) -> None:
    """Write the run's state; checkpoint.npz, written last and atomically, is the commit point.

    It carries the PDE state and the Generator's state together, so an interruption at any moment leaves
    either the old or the new checkpoint, never a mix. The history (flushed to disk first) and the best
    networks may run ahead of it; a resume truncates them to the checkpoint.
    """
    store.sync_history()
    store.write_npz("best_networks.npz", kept)
    store.write_npz("checkpoint.npz", pde.state_arrays(state) | {"rng_state": np.array(json.dumps(rng_state))})
    store.write_json("run.json", store.read_json("run.json") | {"generations_done": state.generation})


def _load_checkpoint(store: RunStore, rng, genome, pde_cfg, settings: TrainSettings):
    arrays = store.read_npz("checkpoint.npz")
    try:
        state = pde.state_from_arrays(arrays, genome, pde_cfg)
        rng.bit_generator.state = json.loads(str(arrays["rng_state"]))
    except (KeyError, ValueError, TypeError) as err:
        raise DamagedRun(store.file("checkpoint.npz"), f"not a checkpoint of this run ({type(err).__name__}: "
                         f"{err})") from None
    history = store.read_history()[: state.generation]
    kept = store.read_npz("best_networks.npz")  # written before every checkpoint
    kept = {k: v for k, v in kept.items() if k.startswith("gen_") and int(k[4:]) < state.generation}
    if len(history) != state.generation:
        raise DamagedRun(store.file("history.jsonl"), f"holds {len(history)} rows, but the checkpoint is at "
                         f"generation {state.generation}; nothing was trained, history.jsonl is kept as it is")
    store.write_history(history)  # drop the rows a killed run wrote after its last checkpoint
    return state, history, kept


def _finish(store, state, history, kept, layout, settings) -> RunResult:
    obj = state.objectives
    best_i = int(np.argmin(obj[:, 0]))
    best = state.population[best_i].copy()
    front = np.flatnonzero(state.ranks == 0)
    result = RunResult(best=best, best_fitness=float(-obj[best_i, 0]), history=history,
                       front_fitness=-obj[front, 0], front_hidden=obj[front, 1].astype(np.int64), layout=layout)
    if store is not None:
        kept = dict(kept) | {"final": best}
        store.write_npz("best_networks.npz", kept)
        store.write_npz("front.npz", {"params": state.population[front], "fitness": result.front_fitness,
                                      "hidden": result.front_hidden})
        store.write_npz("population.npz", {"params": state.population})  # what a next stage starts from
        store.write_json("run.json", store.read_json("run.json") | {
            "status": "finished", "generations_done": state.generation, "best_fitness": result.best_fitness,
            "best_hidden": int(obj[best_i, 1]), "front_size": int(front.size),
        })
    return result


def held_out_rollout(problem: Problem, params_row: np.ndarray, seed: int, episodes: int | None = None, *,
                     observe=None, policy=None, n_obs: int | None = None, record: bool = False):
    """One policy on held-out episodes of the problem's assessment (seeds disjoint from training).

    Returns (report, rollout result, episode batch). observe/policy/n_obs default to the problem's network;
    the summative evaluation passes the hierarchy's or the expert's instead.
    """
    a = problem.assessment
    episodes = episodes or a.episodes
    batch = a.draw(problem.world, held_out_seeds(seed, episodes))
    res = rollout(problem.world, batch, observe or problem.observe, policy or spann_policy,
                  params_row.reshape(1, -1), problem.reward, problem.passes, n_obs=n_obs or problem.n_obs,
                  stop_on_pass=True, record=record)
    rate = float(res.passed.mean())
    report = {"episodes": episodes, "passed": int(res.passed.sum()), "pass_rate": rate,
              "success": rate >= a.pass_rate, "required_pass_rate": a.pass_rate,
              "mean_steps": float(res.steps.mean()), "fitness": float(res.fitness.mean())}
    return report, res, batch


def held_out(problem: Problem, params_row: np.ndarray, seed: int, episodes: int | None = None) -> dict:
    """Pass rate (and steps, fitness) of one network on held-out episodes of its assessment."""
    return held_out_rollout(problem, params_row, seed, episodes)[0]
