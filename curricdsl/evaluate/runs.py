"""What one job of an evaluation does: train a row's run and evaluate it on held-out episodes, or run the
summative comparison for one seed. Each job reads and writes only its own files, so jobs run in any order
and in parallel, and a finished job is never redone."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from curricdsl.evaluate import reuse
from curricdsl.evaluate.fingerprint import run_fingerprint
from curricdsl.evaluate.plan import Job, hierarchy_rows, rows
from curricdsl.learn.loop import held_out_rollout, held_out_seeds, train
from curricdsl.learn.network import spann_policy
from curricdsl.learn.runstore import RunStore
from sim.rollout import rollout
from sim.starts import draw_episodes
from sim.vocabulary import S_FURTHEST, S_GCM

_COMPILED: dict[str, object] = {}


def compiled_for(path: str):
    """The compiled curriculum, built once per process (warm builds come from the content-hash cache)."""
    from curricdsl.compiler import build

    if path not in _COMPILED:
        _COMPILED[path] = build(path)
    return _COMPILED[path]


def run_dir(job: Job, row=None) -> Path:
    row = row or job.row
    return Path(job.out) / row.key / f"seed-{job.seed}"


def run_job(job: Job) -> dict:
    """Do one job; returns {"job", "status": finished|skipped|failed, ...}. Never raises for the job's own errors."""
    try:
        if job.kind == "train":
            return _train(job)
        return _summative(job)
    except KeyboardInterrupt:
        raise
    except Exception as err:  # reported, and the other jobs go on
        from curricdsl.errors import CurricError

        message = err.message if isinstance(err, CurricError) else f"{type(err).__name__}: {err}"
        target = run_dir(job) if job.row is not None else Path(job.out) / "summative"
        target.mkdir(parents=True, exist_ok=True)
        (target / "failed.json").write_text(json.dumps({"job": job.name, "error": message}) + "\n")
        return {"job": job.name, "status": "failed", "error": message}


def _problem(compiled, row):
    from curricdsl.learn.curriculum import problem

    reward = compiled.concurrent_reward if row.kind == "concurrent" else None
    instruction = row.instruction
    return problem(compiled, row.skill or row.kind, instruction, row.assessment, reward=reward)


def job_settings(compiled, job: Job):
    """The TrainSettings of a training job: the strategy, its formative line's own settings, the preset, its seed."""
    from curricdsl.learn.curriculum import line_settings, strategy_settings

    row = job.row
    line = line_settings(compiled, row.skill, row.instruction, row.assessment) if row.kind == "formative" else {}
    return strategy_settings(compiled, line, **dict(job.overrides), seed=job.seed)


def job_fingerprint(compiled, job: Job) -> str:
    return run_fingerprint(compiled, job.row, job_settings(compiled, job), job.held_out, job.record)


def _train(job: Job) -> dict:
    compiled = compiled_for(job.curriculum)
    store = RunStore(run_dir(job))
    if store.exists() and store.read_json("run.json").get("status") == "finished" and \
            "held_out" in store.read_json("run.json"):
        return {"job": job.name, "status": "skipped"}
    (store.path / "failed.json").unlink(missing_ok=True)
    row = job.row
    settings = job_settings(compiled, job)
    fingerprint = run_fingerprint(compiled, row, settings, job.held_out, job.record)
    source = reuse.find(job.reuse, fingerprint)
    if source is not None:
        labels = rule_labels(compiled, row.instruction) if row.kind != "concurrent" else None
        reuse.adopt(source, store.path, fingerprint, labels)
        return {"job": job.name, "status": "reused", "from": str(source),
                "pass_rate": store.read_json("run.json")["held_out"]["pass_rate"]}
    prob = _problem(compiled, row)
    result = train(prob, settings, out=store.path, resume=True)
    report, episodes = _held_out(prob, prob.observe, spann_policy, result.best.reshape(1, -1), job.seed,
                                 job.held_out)
    store.write_npz("episodes.npz", episodes)
    if job.record:
        _record_generations(store, prob, job)
        if job.row.kind != "concurrent":
            _attribution(store, compiled, job.row.instruction, episodes)
    store.write_json("run.json", store.read_json("run.json") | {"held_out": report, "fingerprint": fingerprint})
    return {"job": job.name, "status": "finished", "pass_rate": report["pass_rate"]}


def _held_out(prob, observe, policy, params, seed: int, episodes: int | None, n_obs: int | None = None):
    """Pass rate of one policy on held-out episodes, and their recorded trajectories (compact)."""
    report, res, batch = held_out_rollout(prob, params, seed, episodes, observe=observe, policy=policy,
                                          n_obs=n_obs, record=True)
    episodes_npz = {
        "seeds": batch.seeds, "steps": res.steps[0], "passed": res.passed[0], "fitness": res.fitness[0],
        "shepherd": res.shepherd.astype(np.float32),
        "gcm": res.frames[:, :, S_GCM:S_GCM + 2].astype(np.float32),
        "furthest": res.frames[:, :, S_FURTHEST:S_FURTHEST + 2].astype(np.float32),
        "sheep_first": res.sheep[0].astype(np.float32),
        "frames_first": res.frames[0],
    }
    return report, episodes_npz


def _record_generations(store: RunStore, prob, job: Job) -> None:
    """The best network of each recorded generation on the first held-out episode, with every sheep."""
    kept = store.read_npz("best_networks.npz")
    a = prob.assessment
    batch = draw_episodes(prob.world, a.sheep, a.shepherd, held_out_seeds(job.seed, 1), a.steps)
    names = sorted(k for k in kept if k.startswith("gen_"))
    params = np.vstack([kept[k] for k in names])
    res = rollout(prob.world, batch, prob.observe, spann_policy, params, prob.reward, prob.passes,
                  n_obs=prob.n_obs, stop_on_pass=True, record=True)
    store.write_npz("generations.npz", {
        "generations": np.array([int(k[4:]) for k in names]), "steps": res.steps[:, 0],
        "passed": res.passed[:, 0], "fitness": res.fitness[:, 0],
        "sheep": res.sheep.astype(np.float32), "shepherd": res.shepherd.astype(np.float32),
    })


def _attribution(store: RunStore, compiled, instruction: str, episodes: dict) -> None:
    """Each rule's reward at every step of the first held-out episode (reward attribution)."""
    frames = episodes["frames_first"]
    steps = int(episodes["steps"][0])
    rules_kernel = compiled.reward_rules(instruction)
    info = compiled.rules(instruction)
    out = np.zeros((steps, len(info)))
    for t in range(1, steps + 1):
        rules_kernel(np.ascontiguousarray(frames[t - 1]), np.ascontiguousarray(frames[t]), out[t - 1])
    store.write_npz("attribution.npz", {"per_rule": out} | rule_labels(compiled, instruction))


def rule_labels(compiled, instruction: str) -> dict[str, np.ndarray]:
    """The arrays of attribution.npz that name an instruction's rules: index, line, label and text."""
    info = compiled.rules(instruction)
    return {"index": np.array([r.index for r in info]), "line": np.array([r.line for r in info]),
            "label": np.array([r.label or f"rule {r.index}" for r in info]),
            "text": np.array([r.text for r in info])}


def _summative(job: Job) -> dict:
    from sim.controllers import expert_params, observe_frame, strombom_policy
    from sim.vocabulary import FRAME_SIZE

    from curricdsl.learn.hierarchy import hierarchy_policy, pack_hierarchy

    compiled = compiled_for(job.curriculum)
    out = Path(job.out) / "summative" / f"seed-{job.seed}.json"
    if out.exists():
        return {"job": job.name, "status": "skipped"}
    spec = compiled.summative
    all_rows = rows(compiled)
    prob = _summative_problem(compiled, spec.assessment)
    results, store_dir = {}, Path(job.out) / "summative"
    variants = []
    if spec.hierarchy_skills:
        nets = [_final_network(job, r) for r in hierarchy_rows(compiled, all_rows)]
        variants.append(("hierarchy", compiled.observe_hierarchy, hierarchy_policy, pack_hierarchy(nets),
                         compiled.n_obs + 1))
    for kind in ("concurrent", "baseline"):
        row = next((r for r in all_rows if r.kind == kind), None)
        if row is not None:
            variants.append((kind, compiled.observe, spann_policy, _final_network(job, row), compiled.n_obs))
    if spec.expert:
        variants.append(("expert", observe_frame, strombom_policy, expert_params(compiled.world)[0], FRAME_SIZE))
    for name, observe, policy, params, n_obs in variants:
        report, episodes = _held_out(prob, observe, policy, params.reshape(1, -1), job.seed, job.held_out, n_obs)
        results[name] = report
        # a trained variant's run store holds its own held-out episodes, scored with its reward: the summative
        # ones (scored with none) go beside them instead of over them
        file = "summative_episodes.npz" if name in ("concurrent", "baseline") else "episodes.npz"
        RunStore(store_dir / name / f"seed-{job.seed}").write_npz(file, episodes)
    from curricdsl.files import write_atomic

    write_atomic(out, json.dumps({"seed": job.seed, "assessment": spec.assessment, "variants": results},
                                 indent=2, sort_keys=True) + "\n")
    return {"job": job.name, "status": "finished"}


def _summative_problem(compiled, assessment: str):
    """The summative assessment as a Problem that only measures: no reward, the assessment's pass test."""
    from curricdsl.learn.curriculum import assessment_of
    from curricdsl.learn.problem import Problem
    from sim.criteria import zero_reward

    return Problem(skill="summative", instruction="", world=compiled.world, observe=compiled.observe,
                   n_obs=compiled.n_obs, reward=zero_reward, passes=compiled.passes(assessment),
                   assessment=assessment_of(compiled, assessment))


def _final_network(job: Job, row) -> np.ndarray:
    store = RunStore(Path(job.out) / row.key / f"seed-{job.seed}")
    if not store.file("best_networks.npz").exists():
        raise RuntimeError(f"{row.key} seed {job.seed} has no trained network (its training failed or is missing)")
    return store.read_npz("best_networks.npz")["final"]
