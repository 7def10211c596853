"""Stages, hand-overs, holds, once and potential in the checker (codes and spans), and the plan the compiler
reads from them (no kernels built): chains of formative lines drawn at random against a plain reference of
cycles, unknown lines and network shapes; chains of hand-over sources likewise."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from curricdsl.check import analyse
from curricdsl.compiler.api import generate, summary
from curricdsl.compiler.settings import assessment_spec, spec_data
from curricdsl.syntax import parse

ROOT = Path(__file__).resolve().parents[1]
CHAIN = (ROOT / "tests" / "data" / "chain.curric").read_text(encoding="utf-8")
LINES = """formative:
    train collecting with collect on collect_env
    train driving with drive on drive_env as drive_behind
    train driving with drive on drive_handover as drive_after after drive_behind until 0.9
"""


def diagnose(text: str):
    return [d for d in analyse(parse(text, "x.curric")).diagnostics if d.is_error]


def codes(text: str) -> list[tuple[str, int, int]]:
    return [(d.code, d.span.line, d.span.column) for d in diagnose(text)]


def line_of(text: str, needle: str) -> int:
    return next(k for k, line in enumerate(text.split("\n"), 1) if needle in line)


def with_lines(lines: list[str], text: str = CHAIN) -> str:
    """The chain example with these formative lines (and its collector first, unless they train collecting)."""
    assert LINES in text
    if not any(line.startswith("train collecting") for line in lines):
        lines = ["train collecting with collect on collect_env"] + lines
    return text.replace(LINES, "formative:\n" + "".join(f"    {line}\n" for line in lines))


def test_the_chain_example_is_accepted_and_planned():
    assert diagnose(CHAIN) == []
    g = generate(CHAIN.encode(), "chain.curric")
    data = summary(g)
    assert [(x["name"], x["after"]) for x in data["formative_lines"]] == [
        ("collect", None), ("drive_behind", None), ("drive_after", "drive_behind")]
    assert data["formative_lines"][2]["settings"] == {"until": 0.9}
    assert data["hierarchy_lines"] == {"collecting": "collect", "driving": "drive_after"}
    assert data["summative"]["assessments"] == ["shepherd_env"]
    assert {"hands_over_collecting", "hands_over_driving"} <= set(data["kernels"])
    json.dumps(data)  # JSON-ready


# ---------------------------------------------------------------- stages


def test_two_lines_of_one_instruction_need_a_name():
    text = with_lines(["train driving with drive on drive_env", "train driving with drive on drive_handover"])
    (d,) = diagnose(text)
    assert (d.code, d.span.line, d.span.column) == ("E024", line_of(text, "on drive_handover"), 24)
    assert d.related[0][1].line == line_of(text, "on drive_env")


def test_an_unknown_line_is_named_with_a_suggestion():
    text = with_lines(["train driving with drive on drive_env as behind", "train driving with drive on drive_env "
                       "as later after behnd"])
    (d,) = diagnose(text)
    assert d.code == "E070" and d.span.column == text.split("\n")[d.span.line - 1].index("behnd") + 1
    assert "did you mean `behind`?" in d.hints[0]


def test_a_stage_keeps_the_population_of_the_line_before():
    text = with_lines(["train driving with drive on drive_env as behind population 30",
                       "train driving with drive on drive_env as later after behind"])
    assert [c for c, _, _ in codes(text)] == ["E072"]
    same = text.replace("as later after behind", "as later after behind population 30")
    assert diagnose(same) == []


def test_hidden_units_default_to_the_entry_limit_on_both_sides():
    """The strategy says hidden 10 and the entry allows 10: a line saying hidden 10 matches one saying nothing."""
    text = with_lines(["train driving with drive on drive_env as behind", "train driving with drive on drive_env "
                       "as later after behind hidden 10"])
    assert diagnose(text) == []


def test_branches_are_allowed_and_the_hierarchy_follows_the_first():
    text = with_lines(["train collecting with collect on collect_env",
                       "train driving with drive on drive_env as behind",
                       "train driving with drive on drive_env as other after behind",
                       "train driving with drive on drive_env as first_after after behind",
                       "train driving with drive on drive_env as last after other"])
    assert diagnose(text) == []
    assert summary(generate(text.encode(), "x.curric"))["hierarchy_lines"]["driving"] == "last"


def test_a_hand_over_line_needs_the_other_skills_hierarchy_lines():
    ctx = generate(CHAIN.encode(), "chain.curric").ctx
    from curricdsl.compiler.settings import line_needs

    assert line_needs(ctx) == {"collect": (), "drive_behind": (), "drive_after": ("drive_behind", "collect")}


def train_lines(draw):
    """Lines l0..ln-1 training driving; each may continue another (itself, a later one), an unknown one, or none,
    and may set its own hidden units."""
    n = draw(st.integers(2, 6))
    lines = []
    for k in range(n):
        after = draw(st.sampled_from([None, "unknown"] + [f"l{j}" for j in range(n)]))
        hidden = draw(st.sampled_from([None, 10, 6]))
        lines.append((f"l{k}", after, hidden))
    return lines


def reference(lines):
    """(unknown afters, cycles as sets, lines whose hidden units differ from those of the line they continue,
    the hierarchy's line for driving) computed by following pointers."""
    names = [name for name, _, _ in lines]
    after = {name: a for name, a, _ in lines}
    hidden = {name: h or 10 for name, _, h in lines}
    unknown = [name for name in names if after[name] is not None and after[name] not in after]
    cycles = set()
    for name in names:
        path, cur = [], name
        while cur in after and cur not in path:
            path.append(cur)
            cur = after[cur]
        if cur == name:
            cycles.add(frozenset(path))
    on_cycle = set().union(*cycles) if cycles else set()
    shape = [name for name in names if after[name] in after and name not in on_cycle
             and hidden[name] != hidden[after[name]]]
    line, seen = names[0], {names[0]}
    while True:
        nxt = next((n for n in names if after[n] == line and n != line), None)
        if nxt is None or nxt in seen:
            break
        line = nxt
        seen.add(line)
    return unknown, cycles, shape, line


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_chains_of_lines_against_a_reference(data):
    lines = train_lines(data.draw)
    written = ["train collecting with collect on collect_env"] + [
        f"train driving with drive on drive_env as {name}" + (f" after {a}" if a else "")
        + (f" hidden {h}" if h else "") for name, a, h in lines]
    text = with_lines(written)
    found = diagnose(text)
    unknown, cycles, shape, line = reference(lines)
    line_no = {name: line_of(text, f"as {name}") for name, _, _ in lines}
    assert sorted(d.span.line for d in found if d.code == "E070") == sorted(line_no[n] for n in unknown)
    assert sorted(d.span.line for d in found if d.code == "E071") == sorted(
        min(line_no[n] for n in cycle) for cycle in cycles)
    assert sorted(d.span.line for d in found if d.code == "E072") == sorted(line_no[n] for n in shape)
    assert {d.code for d in found} <= {"E070", "E071", "E072"}
    if not found:
        assert summary(generate(text.encode(), "x.curric"))["hierarchy_lines"]["driving"] == line


# ---------------------------------------------------------------- hand-over sources


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_chains_of_hand_over_sources_against_a_reference(data):
    """Assessments h0..hn-1, each a hand-over to a skill from another (itself included) or from placed starts:
    refused (E075) exactly when following the sources meets a cycle, or the direct source hands over to the
    same skill."""
    n = data.draw(st.integers(1, 5))
    handed = {f"h{k}": (data.draw(st.sampled_from(["collecting", "driving"])),
                        data.draw(st.sampled_from(["shepherd_env"] + [f"h{j}" for j in range(n)])))
              for k in range(n)}
    blocks = "".join(f"assessment {name}:\n    start at hand-over to {skill} from {source}\n    steps 10\n"
                     f"    pass when force\n\n" for name, (skill, source) in handed.items())
    text = CHAIN.replace("strategy:\n", blocks + "strategy:\n")
    found = [d for d in diagnose(text) if d.code == "E075"]

    def refused(name: str) -> bool:
        chain, cur = [name], name
        while handed[cur][1] in handed:
            source = handed[cur][1]
            if source in chain:
                return True
            if cur == name and handed[source][0] == handed[name][0]:
                return True
            chain.append(source)
            cur = source
        return False

    want = sorted(line_of(text, f"assessment {name}:") + 1 for name in handed if refused(name))
    assert sorted(d.span.line for d in found) == want


def test_a_hand_over_spec_takes_its_sources_layouts():
    text = CHAIN.replace("hand-over to driving from shepherd_env", "hand-over to driving from collect_env")
    g = generate(text.encode(), "x.curric")
    a = next(x for x in g.curriculum.assessments if x.name == "drive_handover")
    spec = assessment_spec(g.ctx, a)
    source = assessment_spec(g.ctx, next(x for x in g.curriculum.assessments if x.name == "collect_env"))
    assert spec.layouts == source.layouts and len(spec.layouts) == 2 and spec.sheep == source.sheep
    assert (spec.steps, spec.hand_over.skill, spec.hand_over.source) == (400, "driving", "collect_env")
    data = spec_data(spec)
    assert data["hand_over"] == {"skill": "driving", "source": "collect_env"} and len(data["layouts"]) == 2


@pytest.mark.parametrize("name", ["shepherding", "tutorial"])
def test_spec_data_of_a_single_layout_is_what_it_was(name):
    """Run fingerprints hash spec_data: an assessment of one layout and no hand-over gives the dict it gave
    before layouts existed."""
    text = (ROOT / "curricula" / f"{name}.curric").read_bytes()
    g = generate(text, f"{name}.curric")
    plain = [a for a in g.curriculum.assessments if len(a.starts) == 1 and a.starts[0].hand_over is None]
    assert plain
    for a in plain:
        spec = assessment_spec(g.ctx, a)
        assert spec_data(spec) == {"sheep": spec.sheep.model_dump(), "shepherd": spec.shepherd.model_dump(),
                                   "steps": spec.steps, "episodes": spec.episodes, "pass_rate": spec.pass_rate}
        assert spec.layouts == ((spec.sheep, spec.shepherd),) and spec.hand_over is None


# ---------------------------------------------------------------- holds, once, potential, several summatives


def test_a_hold_needs_the_hierarchy():
    text = CHAIN.replace("    hierarchy: collecting when furthest_dist > f_N else driving\n", "")
    assert ("E082", line_of(text, "hold driving"), 5) in codes(text)


@pytest.mark.parametrize("where, old, new", [
    ("in a def", "const bonus = 10\n", "const bonus = 10\ndef shaped(x) = potential(x)\n"),
    ("scaled", "award potential(-furthest_dist)", "award 2 * potential(-furthest_dist)"),
    ("paid once", "award potential(-furthest_dist)", "award once potential(-furthest_dist)"),
    ("in a pass test", "pass when furthest_dist <= f_N", "pass when potential(furthest_dist) <= 0"),
    ("in a guard", "award once 1 when force", "award once 1 when potential(spread) > 0"),
    ("in an else", "award once 1 when force else punish once 2", "award once 1 when force else punish potential(spread)"),
])
def test_potential_is_refused_outside_the_whole_amount_of_an_unguarded_rule(where, old, new):
    text = CHAIN.replace(old, new, 1)
    assert text != CHAIN
    found = diagnose(text)
    assert [d.code for d in found] == ["E079"], (where, found)
    assert text.split("\n")[found[0].span.line - 1][found[0].span.column - 1:].startswith("potential"), where


def test_a_revision_that_adds_potential_is_told_at_its_edit():
    text = CHAIN.replace("formative:\n", "revise drive as drive_v2:\n    add award potential(spread) when force\n\n"
                                         "formative:\n")
    (d,) = diagnose(text)
    assert (d.code, d.span.line) == ("E079", line_of(text, "add award potential"))


def test_a_revision_inheriting_once_rules_past_the_limit_is_told_at_its_name():
    many = "".join(f"    m{k}: award once 1 when t == {k}\n" for k in range(11))  # 15 with collect's and drive's
    text = CHAIN.replace("    settle: award once 1 when force else punish once 2\n",
                         "    settle: award once 1 when force else punish once 2\n" + many)
    assert diagnose(text) == []  # 15 clauses: the last slot is the hierarchy's
    text = text.replace("formative:\n", "revise drive as drive_v2:\n    remove approach\n\nformative:\n")
    (d,) = diagnose(text)
    assert (d.code, d.span.line) == ("E078", line_of(text, "revise drive as drive_v2"))


def test_until_is_a_setting_of_the_strategy_and_of_a_line():
    text = CHAIN.replace("    hidden 10 episodes 4\n", "    hidden 10 episodes 4 until 0.75\n")
    assert diagnose(text) == []
    g = generate(text.encode(), "x.curric")
    assert summary(g)["strategy"]["until"] == 0.75
    assert [c for c, _, _ in codes(text.replace("until 0.9", "until 0"))] == ["E060"]


def test_a_paper_rate_names_a_line():
    text = CHAIN.replace("    expert strombom\n", '    expert strombom\n    reproduces "P" success drive_after = 0.5\n',
                         1)
    assert diagnose(text) == []
    assert [c for c, _, _ in codes(text.replace("drive_after = 0.5", "drive = 0.5"))] == ["E080"]


def test_a_summative_on_several_assessments():
    text = CHAIN.replace("summative on shepherd_env:", "summative on shepherd_env, collect_env:")
    g = generate(text.encode(), "x.curric")
    spec = summary(g)["summative"]
    assert spec["assessments"] == ["shepherd_env", "collect_env"] and spec["assessment"] == "shepherd_env"
    assert [c for c, _, _ in codes(text.replace("collect_env:", "collect_enw:"))] == ["E023"]


# ---------------------------------------------------------------- hints built from lists that may be empty

def _hints(text: str, code: str) -> list[tuple[str, list[str]]]:
    return [(" ".join(d.hints), [what for what, _ in d.related]) for d in diagnose(text) if d.code == code]


def test_a_hand_over_or_a_hold_when_the_hierarchy_names_no_skill_says_what_to_mend():
    """The hierarchy's skills all misspelt (each an E021): E074 said `hand over to one of: ` and E082 listed
    the misspelt names (`hold one of: colecting, drivng`), which would be refused too. Now they say the
    hierarchy names no skill yet and point at it."""
    text = CHAIN.replace("hierarchy: collecting when furthest_dist > f_N else driving",
                         "hierarchy: colecting when furthest_dist > f_N else drivng")
    for code, verb in (("E074", "hand over to"), ("E082", "hold")):
        ((hint, related),) = _hints(text, code)
        assert hint.startswith("the hierarchy names no skill of the analysis yet")
        assert f"then {verb} one of them" in hint
        assert "one of: " not in hint and related == ["the hierarchy"]
    partly = CHAIN.replace("else driving", "else drivng")  # one skill left: listed, and only it
    assert _hints(partly, "E074") == [("hand over to one of: collecting", [])]
    assert _hints(partly, "E082") == [("hold one of: collecting", [])]


def test_a_paper_rate_with_no_rows_to_name_says_what_to_do():
    text = CHAIN.replace("    expert strombom\n", '    expert strombom\n    reproduces "P" success drive = 0.5\n', 1)
    text = text[:text.index("formative:\n")]  # no formative lines, no summative: no rows at all
    ((hint, _),) = _hints(text, "E080")
    assert "rows here: (none)" not in hint and "this curriculum has no rows yet" in hint
    assert "drop the rates" in hint


def test_a_hand_over_to_the_hierarchy_s_only_skill_is_refused():
    """`hierarchy: driving` alone: no other skill acts before driving, so evaluate failed the line at run time
    ('no skill of the hierarchy acts before driving: there is nothing to hand over') after check accepted it."""
    for selector in ("driving", "driving when furthest_dist > f_N else driving"):
        text = CHAIN.replace("hierarchy: collecting when furthest_dist > f_N else driving", f"hierarchy: {selector}")
        found = [d for d in diagnose(text) if d.code == "E074"]
        assert [(d.span.line, d.span.column) for d in found] == [(line_of(text, "start at hand-over"), 27)]
        assert "the only skill the hierarchy composes" in found[0].message
        assert "starts of its own" in found[0].hints[0]
        assert [what for what, _ in found[0].related] == ["the hierarchy"]


def test_a_concurrent_combination_of_one_instruction_named_twice_is_refused():
    """`drive + drive` and `collect when c else collect` combine one instruction: check accepted them."""
    for written, message in (("collect + collect", "the concurrent sum names `collect` twice"),
                             ("collect when force else collect", "the concurrent switch names only `collect`")):
        text = CHAIN.replace("concurrent collect + drive", f"concurrent {written}")
        found = [d for d in diagnose(text) if d.code == "E054"]
        line = line_of(text, "concurrent ")
        assert [(d.span.line, d.span.column) for d in found] == [(line, 16 + written.rindex("collect"))]
        assert found[0].message.startswith(message) and found[0].hints
        assert [what for what, _ in found[0].related] == ["the first one"]
    for fine in ("collect + drive", "collect when force else drive when furthest_dist > f_N else collect"):
        assert [d for d in diagnose(CHAIN.replace("concurrent collect + drive", f"concurrent {fine}"))
                if d.code == "E054"] == []
