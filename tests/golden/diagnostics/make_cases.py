"""Writes tests/golden/diagnostics/*.curric: the tutorial with one mistake each (run it, then CURRICDSL_REGEN=1 pytest)."""
import pathlib, sys
root = pathlib.Path(__file__).resolve().parents[3]  # the repository
base = (root / "curricula/tutorial.curric").read_text()
out = root / "tests/golden/diagnostics"

def sub(old, new, text=None, count=1):
    text = base if text is None else text
    assert old in text, old
    return text.replace(old, new, count)

T = "    train driving with drive on drive_env\n"
cases = {
 "E001_unexpected_character": sub("steps 400", "steps 400 @"),
 "E001_line_ends_early": sub("const bonus = 10", "const bonus = 10 +"),
 "E002_missing_colon_goal": sub("goal:\n", "goal\n"),
 "E002_missing_colon_instruction": sub('push it home.":', 'push it home."'),
 "E003_unclosed_paren": sub("let approach = dist(prev(shepherd), drive_point)", "let approach = dist(prev(shepherd), drive_point"),
 "E003_unclosed_bracket": sub("speed in [0, 1]", "speed in [0, 1"),
 "E004_misspelt_section": sub("analysis:", "analysys:"),
 "E004_misspelt_statement": sub("    sense ", "    sens "),
 "E005_tab_space_mix": sub("    steps 400", "\t steps 400"),
 "E005_tabs_then_spaces": sub("    world strombom", "\tworld strombom").replace("    expert strombom", "\texpert strombom"),
 "E006_unexpected_indent": sub("const bonus = 10", "  const bonus = 10"),
 "E006_bad_dedent": sub("    deliver: award", "  deliver: award"),
 "E007_text_after_expression": sub("steps 400", "steps 400 500"),
 "E007_missing_comma": sub("(gcm - goal) / L, bias", "(gcm - goal) / L bias"),
 "E008_unterminated_string": sub('"The shepherd guides the flock\'s centre of mass to the goal."', '"The shepherd guides the flock'),
 "E010_no_header": sub('curriculum tutorial "Drive a clustered flock to the goal."\n', ""),
 "E011_second_formative": base + "\nformative:\n" + T,
 "E012_nested_too_deep": sub("const bonus = 10", "const bonus = " + "(" * 70 + "10" + ")" * 70),
 "E013_ends_mid_block": base + "\nanalysis:\n",
 "E020_unknown_name": sub("(gcm - goal) / L, bias", "(gmc - goal) / L, bias"),
 "E020_let_used_before": sub("    let approach = dist(prev(shepherd), drive_point) - dist(shepherd, drive_point)\n    approach: award approach\n", "    approach: award approach\n    let approach = dist(prev(shepherd), drive_point) - dist(shepherd, drive_point)\n"),
 "E020_def_without_call": base + "\ndef twice(x) = 2 * x\nconst four = twice\n",
 "E020_bias_outside_entry": sub("award -2 * change(dist(gcm, goal))", "award bias"),
 "E021_objective_unknown_skill": sub("objective driving:", "objective drivng:"),
 "E021_train_unknown_skill": sub(T, "    train collecting with drive on drive_env\n"),
 "E022_train_unknown_instruction": sub(T, "    train driving with driv on drive_env\n"),
 "E022_revise_unknown_instruction": base + "\nrevise dirve as drive_v2:\n    remove 1\n",
 "E023_unknown_assessment": sub(T, "    train driving with drive on driving_env\n"),
 "E024_duplicate_const": sub("const bonus = 10", "const bonus = 10\nconst bonus = 12"),
 "E024_duplicate_instruction": base + '\ninstruction drive teaches driving:\n    award 1\n',
 "E024_const_takes_vocabulary_name": sub("const bonus = 10", "const gcm = 10"),
 "E024_duplicate_label": sub("deliver: award", "approach: award"),
 "E025_unknown_world": sub("world strombom(", "world strombomm("),
 "E026_unknown_world_parameter": sub("N = 10, n = 9", "N = 10, n = 9, sheep = 3"),
 "E027_unknown_expert": sub("    expert strombom", "    expert stromboom"),
 "E028_unknown_learner": sub("learner spann_r", "learner spanr"),
 "E029_ambiguous_skill": sub("    skill driving measure dist(gcm, goal)", "    skill driving:\n        skill reach measure dist(shepherd, drive_point)\n    skill collecting:\n        skill reach measure dist(shepherd, collect_point)").replace("objective driving:", "objective reach:"),
 "E030_vector_plus_scalar": sub("award approach\n", "award approach + gcm\n"),
 "E030_compare_vectors": sub("when dist(gcm, goal) <= goal_radius\n", "when gcm <= goal\n"),
 "E030_boolean_arithmetic": sub("award approach\n", "award approach * force\n"),
 "E031_builtin_arity": sub("change(dist(gcm, goal))", "change(dist(gcm))"),
 "E031_def_arity": sub("const bonus = 10", "const bonus = 10\ndef gain(x, y) = x * y").replace("award approach\n", "award gain(approach)\n"),
 "E032_when_not_boolean": sub("(T - t) when dist(gcm, goal) <= goal_radius", "(T - t) when dist(gcm, goal)"),
 "E032_pass_not_boolean": sub("pass when dist(gcm, goal) <= goal_radius", "pass when dist(gcm, goal)"),
 "E033_amount_is_vector": sub("award approach\n", "award shepherd - gcm\n"),
 "E034_recursive_def": sub("const bonus = 10", "const bonus = 10\ndef f(x) = g(x) + 1\ndef g(x) = f(x) * 2").replace("award approach\n", "award f(approach)\n"),
 "E035_unknown_function": sub("change(dist(gcm, goal))", "chnage(dist(gcm, goal))"),
 "E035_value_called": sub("change(dist(gcm, goal))", "change(gcm(1))"),
 "E037_argument_type": sub("change(dist(gcm, goal))", "change(dist(1, goal))"),
 "E037_change_of_boolean": sub("change(dist(gcm, goal))", "change(force)"),
 "E038_runtime_name_in_const": sub("const bonus = 10", "const bonus = 10 * t"),
 "E038_runtime_name_in_steps": sub("steps 400", "steps T"),
 "E039_heading_of_gcm": sub("award approach\n", "award angle(heading(gcm), 0)\n"),
 "E040_leaf_not_measurable": sub("skill driving measure dist(gcm, goal)", "skill driving"),
 "E043_hierarchy_untrained": sub("    skill driving measure dist(gcm, goal)", "    skill driving measure dist(gcm, goal)\n    skill collecting measure furthest_dist") + "\nsummative on drive_env:\n    hierarchy: collecting when furthest_dist > f_N else driving\n",
 "E047_unknown_action": sub("speed in [0, 1]", "sped in [0, 1]"),
 "E047_sense_boolean": sub("(gcm - goal) / L, bias", "(gcm - goal) / L, force, bias"),
 "E047_unknown_network_limit": sub("network hidden <= 10", "network layers <= 2"),
 "E048_instruction_for_other_skill": sub("    skill driving measure dist(gcm, goal)", "    skill driving measure dist(gcm, goal)\n    skill collecting measure furthest_dist").replace(T, T + "    train collecting with drive on drive_env\n"),
 "E049_no_strategy": sub("strategy:\n    learner spann_r population 20 generations 30 parents 6 runs 2\n    hidden 10 episodes 4\n", ""),
 "E050_assessment_without_pass": sub("    pass when dist(gcm, goal) <= goal_radius\n", ""),
 "E050_steps_twice": sub("    steps 400\n", "    steps 400\n    steps 500\n"),
 "E051_unknown_entity": sub("shepherd at (115, 115)", "dog at (115, 115)"),
 "E051_shepherd_scattered": sub("shepherd at (115, 115)", "shepherd scattered in box(0, 0, 10, 10)"),
 "E052_unknown_setting": sub("hidden 10 episodes 4", "hidden 10 episode 4"),
 "E053_revise_unknown_rule": base + '\nrevise drive as drive_v2 "no bonus":\n    remove bonus\n    add award 1 when force\n',
 "E054_concurrent_single": base + "\nsummative on drive_env:\n    concurrent drive\n",
 "E056_bad_resample_word": sub("hidden 10 episodes 4", "hidden 10 episodes 4 resample sometimes"),
 "E060_population_too_small": sub("population 20", "population 2"),
 "E060_parents_above_population": sub("parents 6", "parents 30"),
 "E060_world_parameter": sub("N = 10, n = 9", "N = 10, n = 10"),
 "E060_pass_rate_above_one": sub("pass rate 0.5", "pass rate 50"),
 "E060_heading_range": sub("heading in [0, 2 * pi]", "heading in [0, 4 * pi]"),
 "E060_hidden_above_entry_limit": sub("hidden 10 episodes 4", "hidden 30 episodes 4"),
 "E060_empty_box": sub("disc(100, 100, 5)", "box(100, 100, 50, 150)"),
 "E061_steps_not_whole": sub("steps 400", "steps 400.5"),
 "E062_division_by_zero": sub("const bonus = 10", "const bonus = 10 / (1 - 1)"),
 "W001_unused_const": sub("const bonus = 10", "const bonus = 10\nconst spare = 3"),
 "W002_unused_def": sub("const bonus = 10", "const bonus = 10\ndef twice(x) = 2 * x"),
 "W003_unused_instruction": base + '\ninstruction idle teaches driving:\n    award 1 when force\n',
 "W004_skill_without_objective": sub('objective driving: "The shepherd guides the flock\'s centre of mass to the goal."\n', ""),
 "W005_objective_never_assessed": sub("    skill driving measure dist(gcm, goal)", "    skill driving measure dist(gcm, goal)\n    skill collecting measure furthest_dist") + '\nobjective collecting: "Gathers the flock."\n',
 "W006_unused_let": sub("    let approach", "    let spare = dist(gcm, goal)\n    let approach"),
}
for name, text in cases.items():
    (out / f"{name}.curric").write_text(text, encoding="utf-8")
(out / "E009_binary_file.curric").write_bytes(b'curriculum x\n\x00\x01\x02garbage\xff\n')
(out / "E009_not_utf8.curric").write_bytes(base.replace("centre", "centr\xe9").encode("latin-1"))
(out / "E010_empty_file.curric").write_text("# only a comment\n\n", encoding="utf-8")
print(len(cases) + 3, "cases")
