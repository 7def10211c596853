"""Writes tests/data/contract/*.curric: inputs that once broke the contract between check and compile or
training (issue 12's list, and what the fuzzing of tests/contract.py found), each with the `# expect:` line
the contract test holds it to. Run it to rewrite them: python tests/data/contract/make_corpus.py
(fuzz_*.curric are kept as the fuzzing found them, with the failure they caused, and not rewritten)."""
import pathlib

root = pathlib.Path(__file__).resolve().parents[3]
base = (root / "curricula/tutorial.curric").read_text()
out = pathlib.Path(__file__).resolve().parent


def sub(old, new, text=None):
    text = base if text is None else text
    assert old in text, old
    return text.replace(old, new, 1)


DELIVER = "deliver: award -2 * change(dist(gcm, goal))"
FAR = base.replace("    " + DELIVER + "\n", "    let far = dist(gcm, goal)\n    deliver: award -2 * change(far)\n")
cases = {
    # nested prev, directly and through a def (compile refused them without a code)
    "nested_prev": ("E036", sub(DELIVER, "deliver: award prev(prev(spread))")),
    "nested_prev_through_a_def": ("E036", sub("const bonus = 10", "const bonus = 10\ndef moved(x) = x - prev(x)").replace(
        DELIVER, "deliver: award moved(moved(spread))")),
    "nested_prev_through_a_let": ("E036", sub(DELIVER, "deliver: award change(approach)")),
    "heading_of_prev_under_prev": ("E036", sub(DELIVER, "deliver: award prev(heading(prev(shepherd)))")),
    # revisions: a removed or retyped let another rule reads; a label added twice
    "revision_removes_a_used_let": ("E020", FAR + "\nrevise drive as d2:\n    remove far\n"),
    "revision_makes_a_let_a_vector": ("E033", FAR + "\nrevise drive as d2:\n    replace far with let far = gcm - goal\n"),
    "revision_adds_an_existing_label": ("E024", base + "\nrevise drive as d2:\n    add done: award 1\n"),
    "revision_of_a_broken_revision": ("E020", FAR + "\nrevise drive as d2:\n    remove far\nrevise d2 as d3:\n"
                                               "    add award 1\n"),
    # names, inlining, const chains
    "name_over_80_characters": ("E014", sub("instruction drive", "instruction " + "d" * 81).replace(
        "with drive on", "with " + "d" * 81 + " on")),
    "inlining_grows_exponentially": ("E012", sub("const bonus = 10", "const bonus = 10\ndef f0(x) = x + x\n" + "\n".join(
        f"def f{i}(x) = f{i - 1}(f{i - 1}(x))" for i in range(1, 20))).replace(DELIVER, "deliver: award f19(t)")),
    "const_cycle_of_400": ("E034", sub("const bonus = 10", "const bonus = c0\n" + "\n".join(
        f"const c{i} = c{i + 1} + 1" for i in range(400)) + "\nconst c400 = c0")),
    "const_chain_of_400": ("accepted", sub("const bonus = 10", "const bonus = c0\n" + "\n".join(
        f"const c{i} = c{i + 1} + 1" for i in range(400)) + "\nconst c400 = 1")),
    "def_chain_of_90": ("accepted", sub("const bonus = 10", "const bonus = 10\ndef g0(x) = x + 1\n" + "\n".join(
        f"def g{i}(x) = g{i - 1}(x)" for i in range(1, 90))).replace(DELIVER, "deliver: award g89(t) / 1000")),
    "def_chain_of_400": ("E012", sub("const bonus = 10", "const bonus = 10\ndef g0(x) = x + 1\n" + "\n".join(
        f"def g{i}(x) = g{i - 1}(x)" for i in range(1, 400))).replace(DELIVER, "deliver: award g399(t) / 1000")),
    # lines: a vertical tab, a form feed, U+2028 inside a comment and a string; lone CRs end lines, as \n does
    "line_separators_in_comments_and_strings": ("accepted", sub("# progress against", "# progress\x0b\x0c\u2028 against").replace(
        '"Get behind the flock', '"Get\u2028 behind the flock').replace(
        "approach: award approach", "approach: award approach  # tail\x0bcomment")),
    "old_mac_line_ends": ("accepted", base.replace("\n", "\r")),
    "a_lone_cr_ends_a_string": ("E008", sub('"Get behind the flock', '"Get\r behind the flock')),
    # keywords glued to names
    "keyword_glued_to_a_name": ("E015", sub("const bonus = 10", "constbonus = 10")),
    "keywords_glued_in_a_train_line": ("E015", sub("train driving with drive on drive_env",
                                                   "traindriving withdrive ondrive_env")),
    # brackets over continuation lines
    "brackets_over_continuations": ("E012", sub("const bonus = 10", "const bonus = " + "(\\\n" * 70 + "1" + ")" * 70)),
    # starts and strategy that training refused at its start
    "fewer_given_positions_than_sheep": ("E051", sub("sheep clustered in disc(100, 100, 5)", "sheep at [(1, 2), (3, 4)]")),
    "parents_equal_to_population": ("E060", sub("parents 6", "parents 20")),
    "seed_beyond_training": ("E060", sub("hidden 10 episodes 4", "hidden 10 episodes 4 seed 3000000000")),
    "act_ranges_training_ignores": ("E045", sub("act heading in [0, 2 * pi], speed in [0, 1]",
                                                "act heading in [0, 1], speed in [0, 0.1]")),
    # values beyond the float range, and a negative base
    "const_overflow": ("E062", sub("const bonus = 10", "const bonus = 1e308 * 10")),
    "literal_overflow": ("E062", sub("const bonus = 10", "const bonus = 1e309")),
    "negative_base_to_a_fraction": ("E062", sub("const bonus = 10", "const bonus = (-8) ** (1/3)")),
    "rule_divides_by_zero_before_the_run": ("E062", sub(DELIVER, "deliver: award 1 / 0 + t")),
    "const_through_a_def_that_reads_time": ("E038", sub("const bonus = 10", "def late(x) = x * t\nconst bonus = late(2)")),
    "world_parameter_from_the_world": ("E038", sub("N = 10, n = 9", "N = 10, n = N - 1")),
    # a shepherd disc start is accepted (docs once said refused)
    "shepherd_in_a_disc": ("accepted", sub("shepherd at (115, 115)", "shepherd in disc(100, 100, 30)")),
    # reserved names for lets and parameters
    "let_named_pi": ("E024", sub("let approach", "let pi = 3\n    let approach")),
}
for name, (expect, text) in cases.items():
    (out / f"{name}.curric").write_bytes(f"# expect: {expect}\n{text}".encode("utf-8"))  # a lone CR kept as it is
print(len(cases), "cases")
