"""The canonical printer: idempotent, meaning-preserving (parse(fmt(x)) == parse(x), spans aside), keeps comments;
the shipped curricula are in canonical form."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from curricdsl.syntax import parse
from curricdsl.syntax.ast import to_data
from curricdsl.syntax.formatter import expr, format_source, print_curriculum, scan_comments

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "curricula").glob("*.curric"))


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_curricula_are_canonical(path):
    text = path.read_text(encoding="utf-8")
    assert format_source(text, path.name) == text


def test_messy_text_becomes_canonical_and_keeps_comments():
    messy = """curriculum   x   "t"
# before the goal
goal   :
\tworld strombom( N=10 ,n=9 )   # the world
\texpert strombom
const a=((1+2))*3**(-(4))
instruction i teaches s:
\taward  a when (a>0) and (not force) else punish (a)
\tpunish 1
\t\twhen force
"""
    out = format_source(messy)
    assert out == """curriculum x "t"
# before the goal
goal:
    world strombom(N = 10, n = 9)  # the world
    expert strombom
const a = (1 + 2) * 3 ** -4
instruction i teaches s:
    award a when a > 0 and not force else punish a
    punish 1 when force
"""
    assert format_source(out) == out
    assert to_data(parse(out)) == to_data(parse(messy))


def test_a_switched_concurrent_prints_as_written():
    text = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8").replace(
        "    concurrent collect_once + drive_once\n", "    concurrent collect when (furthest_dist > f_N) else  drive\n")
    out = format_source(text, "x.curric")
    assert "    concurrent collect when furthest_dist > f_N else drive\n" in out
    assert to_data(parse(out)) == to_data(parse(text)) and format_source(out, "x.curric") == out


def test_long_rules_break_before_when_and_else():
    long_name = "a_really_long_name_for_a_quantity"
    text = (f"curriculum x\ninstruction i teaches s:\n    award {long_name} + {long_name} when {long_name} > 1 "
            f"else punish {long_name} * 2\n")
    out = format_source(text)
    assert out.splitlines()[2:] == [f"    award {long_name} + {long_name}", f"        when {long_name} > 1",
                                    f"        else punish {long_name} * 2"]
    assert format_source(out) == out


def test_printing_without_source_separates_sections():
    c = parse((ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8"))
    bare = print_curriculum(c)
    assert "#" not in bare and "\n\ngoal:\n" in bare
    assert to_data(parse(bare)) == to_data(c)


def test_comments_are_all_kept():
    text = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")
    assert [t for _, _, t in scan_comments(format_source(text))[0]] == [t for _, _, t in scan_comments(text)[0]]


# ---------------------------------------------------------------- generated curricula

NAMES = st.sampled_from(["a", "b", "gcm", "shepherd", "x1", "rate", "start", "t"])
NUMBERS = st.one_of(st.integers(0, 10_000).map(str), st.sampled_from(["0.5", ".25", "1e-3", "2.50", "1E3"]))


def _compound(children):
    def paren(x):
        return "(" + x + ")"
    binop = st.tuples(children, st.sampled_from(["+", "-", "*", "/", "**", "<", ">=", "==", "and", "or"]),
                      children).map(lambda t: f"{paren(t[0])} {t[1]} {paren(t[2])}")
    return st.one_of(
        binop,
        children.map(lambda x: f"-{paren(x)}"),
        children.map(lambda x: f"not {paren(x)}"),
        st.tuples(st.sampled_from(["dist", "prev", "max", "f"]), st.lists(children, min_size=1, max_size=3)).map(
            lambda t: f"{t[0]}({', '.join(t[1])})"),
        st.tuples(children, children).map(lambda t: f"({t[0]}, {t[1]})"),
        children.map(paren),
    )


EXPR = st.recursive(st.one_of(NAMES, NUMBERS), _compound, max_leaves=8)


@st.composite
def rule(draw, depth=0, inline=False):
    verb = draw(st.sampled_from(["award", "punish", "award once", "punish once"]))
    amount = draw(EXPR)
    if not draw(st.booleans()):
        return f"{verb} {amount}", []
    cond = draw(EXPR)
    other = None
    if depth < 2 and draw(st.booleans()):
        other, _ = draw(rule(depth + 1, inline=True))
    if inline or draw(st.booleans()):
        return f"{verb} {amount} when {cond}" + (f" else {other}" if other else ""), []
    return f"{verb} {amount}", [f"when {cond}"] + ([f"else {other}"] if other else [])


@st.composite
def instruction(draw, index):
    lines = [f"instruction i{index} teaches s{index} \"t\":" if draw(st.booleans()) else
             f"instruction i{index} teaches p.s{index}:"]
    for k in range(draw(st.integers(1, 4))):
        if draw(st.booleans()):
            lines.append(f"    let v{k} = {draw(EXPR)}")
        head, cont = draw(rule())
        label = f"r{k}: " if draw(st.booleans()) else ""
        lines.append(f"    {label}{head}" + ("  # note" if draw(st.booleans()) and not cont else ""))
        lines += [f"        {c}" for c in cont]
    return lines


@st.composite
def skill(draw, depth=0):
    name = draw(st.sampled_from(["s0", "s1", "s2", "reach", "drive"]))
    measure = f" measure {draw(EXPR)}" if draw(st.booleans()) else ""
    if depth < 2 and draw(st.booleans()):
        subs = draw(st.lists(skill(depth + 1), min_size=1, max_size=2))
        return [f"skill {name}{measure}:"] + ["    " + line for sub in subs for line in sub]
    return [f"skill {name}{measure}"]


@st.composite
def curriculum_text(draw):
    sections = []
    if draw(st.booleans()):
        params = ", ".join(f"{p} = {draw(EXPR)}" for p in draw(st.lists(NAMES, max_size=2)))
        sections.append(["goal:", f"    world strombom({params})" if params else "    world strombom",
                         "    expert strombom"])
    if draw(st.booleans()):
        skills = draw(st.lists(skill(), min_size=1, max_size=2))
        sections.append(["analysis:"] + ["    " + line for s in skills for line in s])
    if draw(st.booleans()):
        sections.append(["entry:", f"    sense {draw(EXPR)}, bias", f"    act heading in [0, {draw(EXPR)}]",
                         "    network hidden <= 20"])
    if draw(st.booleans()):
        sections.append([f'objective a.b: "text {draw(st.integers(0, 9))} \\"quoted\\""'])
    if draw(st.booleans()):
        layouts = [f"    start sheep scattered in box(0, 0, {draw(EXPR)}, 1); shepherd at (0, 0)"]
        layouts += ["    start sheep clustered in disc(1, 2, 3); shepherd in box(0, 0, 1, 1)"] * draw(st.integers(0, 2))
        sections.append(["assessment e:", *draw(st.permutations(layouts)), f"    steps {draw(NUMBERS)}",
                         f"    pass when {draw(EXPR)}", "    episodes 3", "    pass rate 0.5"])
    if draw(st.booleans()):
        sections.append(["assessment h:", "    start at hand-over to a.b from e", "    steps 5", "    pass when force"])
    if draw(st.booleans()):
        sections.append(["strategy:", f"    learner spann_r population {draw(NUMBERS)} runs 2",
                         f"    hidden {draw(NUMBERS)} resample fixed"])
    for k in range(draw(st.integers(0, 2))):
        sections.append([f"const c{k} = {draw(EXPR)}"])
        sections.append([f"def f{k}(x, y) = {draw(EXPR)}"])
    for k in range(draw(st.integers(0, 2))):
        sections.append(draw(instruction(k)))
    if draw(st.booleans()):
        named = draw(st.sampled_from(["", " as first", " as rate"]))
        after = draw(st.sampled_from(["", f" after {named.split()[-1] if named else 'i0'}", " after start"]))
        sections.append(["formative:", f"    train s0 with i0 on e{named}", f"    train a.b with i1 on e{after} episodes 2",
                         f"    train a.b with i1 on h as later after i1 until {draw(NUMBERS)}"])
    if draw(st.booleans()):
        head, cont = draw(rule())
        sections.append(["revise i0 as i9 \"v2\":", f"    add {head}"] + [f"        {c}" for c in cont]
                        + [f"    replace r0 with {draw(rule(inline=True))[0]}", "    remove 2"])
    if draw(st.booleans()):
        holds = [f"    hold {skill} while {draw(EXPR)}" for skill in draw(st.lists(st.sampled_from(["s0", "a.b"]),
                                                                                max_size=2))]
        on = draw(st.sampled_from(["e", "e, f", "e,f, g"]))
        statements = [f"    hierarchy: s0 when {draw(EXPR)} else a.b", *holds, "    concurrent i0 + i1",
                      "    baseline i0 on e", "    expert"]
        sections.append([f"summative on {on}:", *draw(st.permutations(statements))])
    order = draw(st.permutations(sections))
    out = ["curriculum generated \"A generated curriculum.\""]
    for sec in order:
        if draw(st.booleans()):
            out.append("")
        if draw(st.booleans()):
            out.append("# a comment")
        out.extend(sec)
    return "\n".join(out) + "\n"


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(curriculum_text())
def test_round_trip_on_generated_curricula(text):
    original = parse(text)
    once = format_source(text)
    assert to_data(parse(once)) == to_data(original)
    assert format_source(once) == once


@settings(max_examples=150, deadline=None)
@given(EXPR)
def test_expressions_print_with_the_fewest_brackets_that_keep_them(text):
    tree = parse(f"curriculum x\nconst c = {text}\n").consts[0].value
    printed = expr(tree)
    again = parse(f"curriculum x\nconst c = {printed}\n").consts[0].value
    assert to_data(again) == to_data(tree)
    assert "((" not in printed or "((" in text.replace(" ", "")  # no doubled brackets the input lacked


def test_a_negative_base_is_printed_in_brackets():
    """A built negative number binds as a negation: `(-8) ** 0.5` prints so, and parses back to the same."""
    from curricdsl.syntax import ast as A

    node = A.Binary(op="**", left=A.Number(value=-8.0), right=A.Number(value=0.5))
    assert expr(node) == "(-8) ** 0.5"
    back = parse(f"curriculum x\nconst c = {expr(node)}\n").consts[0].value
    assert back.op == "**" and isinstance(back.left, A.Unary)  # not -(8 ** 0.5)


def test_a_rule_text_falls_back_to_the_printer_for_every_node():
    """The compiler quotes a rule's source, or prints the node when its span's text is not balanced: a
    switched concurrent line too (it once raised `the printer has no rule for Concurrent`)."""
    from curricdsl.compiler.plan import source_text
    from curricdsl.syntax import ast as A

    text = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8").replace(
        "    concurrent collect_once + drive_once\n", "    concurrent collect when (furthest_dist > f_N) else drive\n")
    node = parse(text).summative.concurrent
    unbalanced = node.span.model_copy(update={"end_column": node.span.column + 30})
    assert source_text(text.split("\n"), unbalanced, node) == "collect when furthest_dist > f_N else drive"
    assert isinstance(node, A.Concurrent)


def test_the_new_statements_print_canonically():
    """Named and chained lines, layouts, hand-over starts, once clauses, holds, a summative on two assessments."""
    messy = """curriculum x
assessment h:
    start   at hand - over to  driving   from   e
    start sheep scattered in box(0,0,1,1);shepherd at (0,0)
instruction i teaches s:
    done:award   once 1 when force else   punish once  2
    shape : award potential( - dist(gcm,goal) , 0.99 )
formative:
    train driving with i on h   as  later   after   first until .9
summative on e ,f:
    hold   driving while furthest_dist<=2*f_N
    hierarchy: collecting when furthest_dist > f_N else driving
"""
    out = format_source(messy)
    assert out == """curriculum x
assessment h:
    start at hand-over to driving from e
    start sheep scattered in box(0, 0, 1, 1); shepherd at (0, 0)
instruction i teaches s:
    done: award once 1 when force else punish once 2
    shape: award potential(-dist(gcm, goal), 0.99)
formative:
    train driving with i on h as later after first until 0.9
summative on e, f:
    hold driving while furthest_dist <= 2 * f_N
    hierarchy: collecting when furthest_dist > f_N else driving
"""
    assert format_source(out) == out and to_data(parse(out)) == to_data(parse(messy))


def test_a_repeated_statement_is_printed_where_it_was_not_dropped():
    """A statement given twice is an error the checker reports (E050); the printer keeps it, so the file
    formatted is refused as before, and the second learner line keeps its own learner."""
    from curricdsl.check import check

    messy = """curriculum x "t"
assessment a:
    start sheep clustered in disc(100, 100, 5); shepherd at (115, 115)
    steps  400  # the first
    pass when t>1
    episodes 3
    steps 300  # the second
    pass rate 0.5
    pass when t>2
    episodes 4
    pass rate 0.6
strategy:
    learner spann_r runs 2
    learner other  population 10
"""
    out = format_source(messy)
    assert out == """curriculum x "t"
assessment a:
    start sheep clustered in disc(100, 100, 5); shepherd at (115, 115)
    steps 400  # the first
    pass when t > 1
    episodes 3
    steps 300  # the second
    pass rate 0.5
    pass when t > 2
    episodes 4
    pass rate 0.6
strategy:
    learner spann_r runs 2
    learner other population 10
"""
    assert format_source(out) == out and to_data(parse(out)) == to_data(parse(messy))
    refused = [(d.code, d.span.line) for d in check(parse(out)) if d.code == "E050"]
    assert refused == [
        ("E050", 7), ("E050", 9), ("E050", 10), ("E050", 11), ("E050", 14)]


def test_entry_lines_are_printed_as_written_not_merged():
    """Two sense, act or network lines stay two, in their order, each with its own comment."""
    messy = """curriculum x "t"
entry:
    network hidden <= 10  # a
    network hidden<=9  # b
    sense gcm-goal, bias  # c
    act heading in [0, 2*pi]
    sense t
    act speed in [0, 1]  # d
"""
    out = format_source(messy)
    assert out == """curriculum x "t"
entry:
    network hidden <= 10    # a
    network hidden <= 9     # b
    sense gcm - goal, bias  # c
    act heading in [0, 2 * pi]
    sense t
    act speed in [0, 1]  # d
"""
    assert format_source(out) == out and to_data(parse(out)) == to_data(parse(messy))


# ---------------------------------------------------------------- comments anywhere, continuation lines too

TEXTS = [p.read_text(encoding="utf-8") for p in SHIPPED]
COMMENT = st.tuples(st.integers(0, 16),  # (indentation, text)
                    st.sampled_from(["# c", "#", "# why we punish", "#x  y", "# award 1 when"]))
_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|\w+|\*\*|[<>=!]=|[^\s\\]')


def _code_and_comment(line: str) -> tuple[str, str | None]:
    """A line split where its comment starts (a `#` outside a string)."""
    in_string = False
    for i, ch in enumerate(line):
        if ch == '"' and (i == 0 or line[i - 1] != "\\"):
            in_string = not in_string
        elif ch == "#" and not in_string:
            return line[:i], line[i:]
    return line, None


def _anchors(text: str) -> list[tuple[str, int]]:
    """Each comment with where it is attached: an own-line comment to the number of code tokens before it, a
    trailing one to the number before the end of its statement (a rule's `when` / `else` lines are its
    statement too, so a rule folded onto one line keeps its one trailing comment)."""
    lines = text.split("\n")
    counts, anchors, before = [], [], 0
    for line in lines:
        code, _ = _code_and_comment(line)
        before += len(_TOKEN.findall(code))
        counts.append(before)
    for i, line in enumerate(lines):
        code, comment = _code_and_comment(line)
        if comment is None:
            continue
        if not code.strip():
            anchors.append((comment, counts[i]))
            continue
        end = i  # the statement goes on while the next line of code is a `when` or `else` line
        for j in range(i + 1, len(lines)):
            word = _code_and_comment(lines[j])[0].split()
            if word and word[0] not in ("when", "else"):
                break
            if word:
                end = j
        anchors.append((comment, counts[end]))
    return anchors


def _split_rule(line: str, breaks: list[int]) -> list[str]:
    """A one-line rule `R when C else E ...` written over lines, as the grammar allows: at each link of the
    else-chain, `when` and `else` on lines indented one more (1), `else` alone on the next line (2), or the
    rest left on the line (0)."""
    code = line.split("#")[0]
    if "#" in line or " when " not in code or not (" award " in code or " punish " in code):
        return [line]
    out, pad, rest, prefix = [], line[:len(line) - len(line.lstrip())], line.strip(), ""
    for how in breaks:
        head, has_when, tail = rest.partition(" when ")
        if how == 0 or not has_when:
            break
        cond, has_else, other = tail.partition(" else ")
        if how == 1:
            out += [pad + prefix + head, f"{pad}    when {cond}"]
        else:
            out.append(f"{pad}{prefix}{head} when {cond}")
        if not has_else:
            return out
        pad, rest, prefix = pad + "    ", other, "else "
    return out + [pad + prefix + rest]


@st.composite
def commented(draw, texts):
    """A canonical curriculum with some rules over several lines, comment lines put between random lines at
    random indentations, and trailing comments at the ends of random lines of code."""
    lines = draw(texts).split("\n")[:-1]
    lines = [part for line in lines for part in _split_rule(line, draw(st.lists(st.integers(0, 2), max_size=3)))]
    for _ in range(draw(st.integers(1, 12))):
        indent, text = draw(COMMENT)
        lines.insert(draw(st.integers(0, len(lines))), " " * indent + text)
    for _ in range(draw(st.integers(0, 6))):
        at = draw(st.integers(0, len(lines) - 1))
        if lines[at].strip() and "#" not in lines[at]:
            lines[at] += "  " + draw(COMMENT)[1]
    return "\n".join(lines) + "\n"


def _indents(text: str) -> list[tuple[int, bool]]:
    return [(len(line) - len(line.lstrip()), line.lstrip().startswith("#")) for line in text.split("\n")
            if line.strip()]


def _assert_fmt_keeps(text: str) -> None:
    once = format_source(text)
    assert [c for c, _ in _anchors(once)] == [c for c, _ in _anchors(text)]  # every comment, none merged
    assert _anchors(once) == _anchors(text)  # each where it was: between the same code
    assert to_data(parse(once)) == to_data(parse(text))
    assert format_source(once) == once
    rows = _indents(once)  # an own-line comment is indented as the code after it, or as that before it
    for k, (indent, is_comment) in enumerate(rows):
        if is_comment:
            before = [i for i, c in rows[:k] if not c][-1:] or [0]
            after = [i for i, c in rows[k + 1:] if not c][:1] or [0]
            assert after[0] <= indent <= max(before[0], after[0])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(commented(st.sampled_from(TEXTS)))
def test_comments_anywhere_in_the_shipped_curricula_stay_where_they_were(text):
    _assert_fmt_keeps(text)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(commented(curriculum_text().map(format_source)))
def test_comments_anywhere_in_generated_curricula_stay_where_they_were(text):
    _assert_fmt_keeps(text)


def test_a_comment_between_the_lines_of_a_rule_stays_between_them():
    """A rule that would fit on one line stays on its lines when a comment sits between them: folded, the
    comment went after the rule, at column 0 when the rule was the last of its instruction."""
    text = """curriculum x
instruction i teaches s:
    award 1
    heading: award dtheta - aim
        # why we punish
        when aim <= dtheta
        # and why
        else punish aim
const k = 1
"""
    assert format_source(text) == text


def test_trailing_comments_on_the_lines_of_a_rule_stay_on_their_lines():
    """Two trailing comments of one rule ran together at the end of the folded line (`# one # two # three`)."""
    text = """curriculum x
instruction i teaches s:
    heading: award dtheta - aim  # one
        when aim <= dtheta  # two
        else punish aim  # three
    award 1  # four
        when force
"""
    assert format_source(text).splitlines()[2:] == [
        "    heading: award dtheta - aim  # one",
        "        when aim <= dtheta       # two",
        "        else punish aim          # three",
        "    award 1 when force           # four"]  # one comment: the rule folds, the comment at its end


def test_a_comment_under_the_last_line_of_a_block_stays_in_the_block():
    """An own-line comment indented as the lines before it, at the end of a block or of the file, keeps that
    depth (it went to the next line's depth, column 0 at the end of the file)."""
    n = "a_really_long_name_for_a_quantity"
    text = f"""curriculum x
instruction i teaches s:
    award {n}
        when {n} > 1
        else punish {n}
            when {n} < 1
            else award 2
            # under the inner else
        # under the outer else
    # the end of i
# the next section
const k = 1
instruction j teaches s:
    award 1
    # the end of the file
"""
    assert format_source(text) == text


def test_a_long_else_chain_breaks_link_by_link():
    """Every line fits: the else rule, too long for its line, breaks as its rule did (it ran past 100)."""
    n = "a_really_long_name_for_a_quantity"
    text = (f"curriculum x\ninstruction i teaches s:\n"
            f"    award {n} when {n} > 1 else punish {n} when {n} < 1 else award 2\n")
    out = format_source(text)
    assert out.splitlines()[2:] == [f"    award {n}", f"        when {n} > 1", f"        else punish {n}",
                                    f"            when {n} < 1", "            else award 2"]
    assert format_source(out) == out and to_data(parse(out)) == to_data(parse(text))


def test_lines_joined_by_a_backslash_keep_their_comments():
    """A backslash continuation of any statement is joined; the comment at its end stays on the line, and a
    comment under it stays in its block."""
    text = """curriculum x
entry:
    sense a, \\
        b  # the sense list
        # under sense
    act heading in [0, 1]
assessment e:
    start sheep in box(0, 0, 1, 1); \\
        shepherd at (0, 0)  # the start
    steps 5
strategy:
    learner spann_r \\
        runs 2  # the learner
instruction i teaches s:
    let a = 1 + \\
        2  # the let
    award a \\
        when a > 1  # the rule
        # the end of i
summative on e:
    hierarchy: a when c \\
        else b  # the hierarchy
    hold a \\
        while c  # the hold
"""
    out = format_source(text)
    assert out == """curriculum x
entry:
    sense a, b  # the sense list
    # under sense
    act heading in [0, 1]
assessment e:
    start sheep in box(0, 0, 1, 1); shepherd at (0, 0)  # the start
    steps 5
strategy:
    learner spann_r runs 2  # the learner
instruction i teaches s:
    let a = 1 + 2       # the let
    award a when a > 1  # the rule
    # the end of i
summative on e:
    hierarchy: a when c else b  # the hierarchy
    hold a while c              # the hold
"""
    assert format_source(out) == out and to_data(parse(out)) == to_data(parse(text))
