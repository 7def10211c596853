"""The compiler: a checked curriculum -> typed IR -> a Python module of numba kernels, built and imported.

The interface the learner and the evaluator use
===============================================

``build(path) -> CompiledCurriculum`` parses and checks the file (raising ``curricdsl.errors.WorkError`` with
the rendered diagnostics when it has errors; ``UsageError`` when it cannot be read), generates the module,
writes it to the build directory keyed by content hash and imports it. ``CompiledCurriculum`` has:

- ``source_path``, ``source_hash`` (sha256 hex of the file's bytes), ``module``, ``module_path``;
  ``curriculum`` (the AST); ``world`` (sim.settings.WorldSettings from ``world strombom(...)``).
- ``observe``: OBSERVE_SIG kernel writing the entry's sensed quantities in order, exactly as written (a vector
  takes two inputs; ``bias`` is 1.0; scaling such as ``(shepherd - gcm) / L`` is the curriculum's, the shipped
  ones divide by the field size L); ``n_obs``: how many inputs. With a ``frame`` line in the entry, vectors are
  turned by minus its angle and the angle is written in obs[n_obs], past the inputs, where spann_policy reads it
  to turn its heading back: give it n_obs + 1 numbers (sim.rollout does; it is 0 without a frame).
- ``observe_hierarchy``: OBSERVE_SIG kernel, obs[0] = the summative hierarchy's choice as a float index into
  ``hierarchy_skills``, obs[1:] = the observation (so it needs n_obs + 2 numbers); ``select_hierarchy``:
  int64(frame) kernel of the index itself. None / () without a hierarchy. With holds, select_hierarchy reads
  the choice of the step before from the frame's memory and observe_hierarchy writes it there.
- ``reward(name)``: REWARD_SIG kernel of an instruction or a revision; ``concurrent_reward``: the summative's
  ``concurrent a + b`` (the sum of their rewards), or ``concurrent a when c else b`` (the first whose condition
  holds), or None; ``reward_rules(name)``: kernel void(prev, cur, out)
  with out[k] = rule k + 1's contribution; ``rules(name)``: [RuleInfo(index, label, line, text)].
- ``passes(name)``: PASSES_SIG kernel of an assessment; ``assessment(name)``: AssessmentSpec(name, sheep,
  shepherd, steps, episodes, pass_rate, layouts, hand_over) with sim.starts models (defaults: 20 episodes, pass
  rate 0.5); ``layouts``: (sheep, shepherd) per start line (sheep, shepherd: the first); ``hand_over``:
  HandOverSpec(skill, source) for a hand-over start (its layouts: the source's), else None.
- ``hands_over(skill)``: PASSES_SIG kernel, the hierarchy (its holds reading the frame's memory) picks the skill.
- ``strategy``: resolved settings over api.STRATEGY_DEFAULTS (population 50, generations 250, parents 8,
  runs 10, hidden 20 or the entry's limit, episodes 8, resample fixed, nonfinite error, ...).
- ``formative``: [(skill, instruction, assessment)] (skills as full dotted paths), ``formative_settings``:
  per-line overrides; ``formative_lines``: [FormativeLine(name, skill, instruction, assessment, settings, after,
  line)] in the same order; ``hierarchy_line(skill)``: the line whose networks the hierarchy uses for a skill;
  ``needs[line]``: the lines to train before it; ``summative``: SummativeSpec(assessment, hierarchy_skills,
  concurrent, concurrent_assessment, baseline, baseline_assessment, expert, concurrent_switch, assessments)
  or None.
- ``actions``: {"heading": (lo, hi), "speed": (lo, hi)}.

``explain_nonfinite(compiled, name, prev, cur) -> str`` names the instruction, the rule and its line that made
a step's reward non-finite (the rollout reports the step in RolloutResult.nonfinite).
"""

from curricdsl.compiler.api import (AssessmentSpec, CompiledCurriculum, RuleInfo, SummativeSpec, build,
                                    explain_nonfinite, generate)
from curricdsl.compiler.ir import CompileError

__all__ = ["build", "generate", "explain_nonfinite", "CompiledCurriculum", "AssessmentSpec", "RuleInfo",
           "SummativeSpec", "CompileError"]
