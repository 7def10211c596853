"""Raw lark failures -> friendly diagnostics: missing colon, unclosed bracket, misspelt keyword, bad indentation."""

from __future__ import annotations

from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedToken

from curricdsl.diagnostics import Diagnostic, did_you_mean, error
from curricdsl.schema import Strategy, example
from curricdsl.span import source_lines
from curricdsl.syntax.ast import Span
from curricdsl.syntax.parser import BadDedent, GluedKeyword, keyword_of, parser

SECTION_KEYWORDS = ("goal", "analysis", "entry", "objective", "assessment", "strategy", "const", "def",
                    "instruction", "formative", "revise", "summative")
_OPERATOR_TERMINALS = {"ADD_OP", "MUL_OP", "COMP_OP", "POW_OP", "AND", "OR"}
_CLOSERS = {"RPAR": ")", "RSQB": "]"}
_TOKEN_WORDS = {"_NL": "the end of the line", "$END": "the end of the file", "_INDENT": "an indented line",
                "_DEDENT": "the end of the block", "NAME": "a name", "NUMBER": "a number", "INT": "a whole number",
                "STRING": "a quoted string", "COMP_OP": "a comparison", "ADD_OP": "`+` or `-`",
                "MUL_OP": "`*` or `/`", "POW_OP": "`**`"}


def describe(terminal: str) -> str:
    """A terminal in words: `:` for COLON, `goal` for GOAL, 'a name' for NAME."""
    if terminal in _TOKEN_WORDS:
        return _TOKEN_WORDS[terminal]
    text = keyword_of(terminal)
    return f"`{text}`" if text else terminal.lower()


def expected_list(expected) -> str:
    words = sorted({describe(t) for t in expected if t not in ("_DEDENT",)})
    if len(words) > 8:
        words = words[:8] + ["..."]
    return ", ".join(words)


def _span_at(file: str, line: int, column: int, width: int = 1) -> Span:
    return Span(file=file, line=line, column=column, end_line=line, end_column=column + max(width, 1))


def _token_span(file: str, tok) -> Span:
    line = getattr(tok, "line", None) or 1
    column = getattr(tok, "column", None) or 1
    end_col = getattr(tok, "end_column", None)
    width = (end_col - column) if (end_col and getattr(tok, "end_line", line) == line) else 1
    return _span_at(file, line, column, width)


def _unclosed_bracket(source_lines: list[str], line: int) -> tuple[int, str] | None:
    """The column (1-based) and character of the last unmatched opening bracket on a line, if any."""
    if not 1 <= line <= len(source_lines):
        return None
    stack, in_string = [], False
    text = source_lines[line - 1]
    for i, ch in enumerate(text):
        if in_string:
            in_string = ch != '"' or text[i - 1] == "\\"
        elif ch == '"':
            in_string = True
        elif ch == "#":
            break
        elif ch in "([":
            stack.append((i + 1, ch))
        elif ch in ")]" and stack:
            stack.pop()
    return stack[-1] if stack else None


def from_lark(exc: Exception, file: str, source: str) -> Diagnostic:
    """One friendly diagnostic for a lark parse failure."""
    lines = source_lines(source)
    if isinstance(exc, BadDedent):
        return error("E006", "this line's indentation matches no enclosing block",
                     _span_at(file, exc.line, 1, max(exc.column - 1, 1)),
                     "indent it exactly as far as the statements of the block it belongs to")
    if isinstance(exc, GluedKeyword):
        return _glued(exc, file)
    if isinstance(exc, UnexpectedCharacters):
        return _unexpected_character(exc, file, lines)
    if isinstance(exc, (UnexpectedEOF, UnexpectedToken)) and getattr(exc.token if isinstance(exc, UnexpectedToken)
                                                                    else None, "type", "") != "_INDENT":
        line = exc.token.line if isinstance(exc, UnexpectedToken) and exc.token.type != "$END" else len(lines) + 1
        empty = _empty_block(file, lines, line, isinstance(exc, UnexpectedEOF) or exc.token.type == "$END")
        if empty is not None:
            return empty
    if isinstance(exc, UnexpectedEOF):
        last = max(len(lines), 1)
        return error("E013", "the file ends in the middle of a statement", _span_at(file, last, 1),
                     f"expected {expected_list(exc.expected)}")
    if isinstance(exc, UnexpectedToken):
        return _unexpected_token(exc, file, lines)
    return error("E001", f"cannot parse this file: {exc}", _span_at(file, 1, 1))


_ENDINGS = ("s", "es", "d", "ed", "ing")  # English endings people put on a keyword: `measures`, `awards`


def _glued(exc: GluedKeyword, file: str) -> Diagnostic:
    tok, word = exc.token, exc.word
    if exc.after and word in _ENDINGS:  # `measures`, `awarded`: more likely the keyword misspelt than a name
        return error("E015", f"`{tok}{word}` is the keyword `{tok}` with `{word}` run into it",
                     _span_at(file, tok.line, tok.column, len(tok) + len(word)),
                     f"write `{tok}` (a keyword takes no ending), or `{tok} {word}` if `{word}` is a name")
    if exc.after:
        return error("E015", f"the keyword `{tok}` runs into `{word}`", _token_span(file, tok),
                     f"put a space after `{tok}`: `{tok} {word}`")
    column = tok.column - len(word)
    return error("E015", f"`{word}` runs into the keyword `{tok}`", _span_at(file, tok.line, column, len(word) + len(tok)),
                 f"put a space before `{tok}`: `{word} {tok}`")


def _unexpected_character(exc: UnexpectedCharacters, file: str, lines: list[str]) -> Diagnostic:
    char = exc.char
    span = _span_at(file, exc.line, exc.column)
    if char == '"':
        return error("E008", "this string is not closed before the end of the line", span,
                     'close it with `"` on the same line; strings cannot span lines')
    shown = repr(char)[1:-1] if not char.isprintable() else char
    return error("E001", f"unexpected character `{shown}`", span,
                 "names are ASCII letters (a-z, A-Z), digits and `_`; operators are + - * / ** < <= > >= == != and, or, not")


def _unexpected_token(exc: UnexpectedToken, file: str, lines: list[str]) -> Diagnostic:
    tok, expected = exc.token, set(exc.expected)
    kind = tok.type
    history = [t for t in (getattr(exc, "token_history", None) or []) if t is not None]
    prev = history[-1] if history else parser().options.postlex.previous_of(tok)
    at_end_of_line = kind in ("_NL", "$END")
    if kind == "_INDENT":
        header = _header_without_colon(lines, tok.line)
        if header is not None:
            line, column = header
            return error("E002", "missing `:` at the end of this line", _span_at(file, line, column),
                         "a line that opens an indented block ends with `:`")
        return error("E006", "unexpected indentation", _span_at(file, tok.line, 1, max(tok.column - 1, 1)),
                     "only the statements of a block (after a line ending in `:`) and the `when`/`else` lines "
                     "of a rule are indented; line this up with the previous statement")
    if "COLON" in expected and (at_end_of_line or kind == "_INDENT"):
        where = _after(file, prev) if prev is not None else _token_span(file, tok)
        return error("E002", "missing `:` at the end of this line", where,
                     "a section or block header ends with `:` and its statements follow, indented")
    if at_end_of_line and expected & set(_CLOSERS):
        line = prev.line if prev is not None else tok.line
        found = _unclosed_bracket(lines, line)
        if found:
            column, char = found
            return error("E003", f"this `{char}` is never closed", _span_at(file, line, column),
                         f"add `{')' if char == '(' else ']'}`; an expression ends at the end of its line")
    if kind == "EQUAL" and prev is not None and prev.type == "NAME" and str(prev) in Strategy.model_fields:
        after = lines[tok.line - 1][tok.end_column - 1:].split() if tok.line <= len(lines) else []
        value = after[0] if after and after[0][0] not in "#=" else example(str(prev))
        return error("E001", f"a setting is written `{prev} VALUE`, without `=`", _token_span(file, tok),
                     f"write `{prev} {value}`")
    if kind == "NAME" and _all_keywords(expected):
        return _unknown_keyword(tok, expected, file)
    if "CURRICULUM" in expected:
        return error("E010", "a curriculum file starts with `curriculum NAME \"title\"`", _token_span(file, tok),
                     "write for example: curriculum shepherding \"Collect, then drive.\"")
    ends_operand = prev is not None and prev.type in ("NAME", "NUMBER", "RPAR", "RSQB", "INT")
    if kind in ("NAME", "NUMBER", "LPAR", "STRING", "INT") and (
            expected & _OPERATOR_TERMINALS or (ends_operand and "NAME" not in expected)):
        return error("E007", f"unexpected {_shown(tok)} after a complete expression", _token_span(file, tok),
                     "an operator (+ - * / ** < > and or ...) or a `,` may be missing, or this text is left over")
    if kind == "$END":
        last = max(len(lines), 1)
        return error("E013", "the file ends in the middle of a statement", _span_at(file, last, 1),
                     f"expected {expected_list(expected)}")
    if kind == "_NL":
        return error("E001", f"the line ends too early: expected {expected_list(expected)}", _token_span(file, tok),
                     "complete the statement on this line (a `\\` at a line's end continues it on the next); "
                     "docs/language.md gives each statement's form")
    return error("E001", f"unexpected {_shown(tok)}; expected {expected_list(expected)}", _token_span(file, tok),
                 _unexpected_hint(str(tok), expected))


def _unexpected_hint(text: str, expected: set) -> str:
    """What to write instead of a token the grammar does not allow here."""
    if text == "else":
        return "`else` comes after a `when`: `award x when c else punish y`"
    if text == "," and "SEMICOLON" in expected:
        return "a start line separates the sheep and the shepherd with `;`: `start sheep ...; shepherd ...`"
    return "write one of those here, or remove this text; docs/language.md gives each statement's form"


_BLOCK_WORDS = {"goal", "analysis", "entry", "assessment", "strategy", "instruction", "formative", "revise",
                "summative", "skill"}


_FILLINGS = {"goal": "world strombom(N = 20, n = 10)", "analysis": "skill driving measure dist(gcm, goal)",
             "entry": "sense shepherd - gcm, bias", "assessment": "steps 500", "strategy": "learner spann_r",
             "instruction": "award 1 when dist(gcm, goal) <= goal_radius",
             "formative": "train SKILL with INSTRUCTION on ASSESSMENT", "revise": "add award 1 when force",
             "summative": "expert strombom", "skill": "skill part measure dist(gcm, goal)"}


def _empty_block(file: str, lines: list[str], line: int, at_end: bool) -> Diagnostic | None:
    """A block header (`goal:`, `skill top:`, ...) whose next statement is not indented under it: the block is
    empty (the parser only sees the next section where it wanted an indented line)."""
    for number in range(min(line, len(lines) + 1) - 1, 0, -1):
        text = lines[number - 1].split("#", 1)[0].rstrip()
        if not text.strip():
            continue
        word = text.split()[0].rstrip(":")
        if word not in _BLOCK_WORDS or not text.endswith(":"):
            return None
        indent = len(text) - len(text.lstrip())
        below = lines[line - 1] if line <= len(lines) else ""
        if not at_end and len(below) - len(below.lstrip()) > indent:
            return None
        header = text.strip()
        hint = f"indent its statements under it, e.g. `    {_FILLINGS[word]}`" + (
            ", or drop the `:` and give the skill a `measure`" if word == "skill" else
            "" if word in ("goal", "analysis", "entry", "strategy") else ", or delete the header")
        message = f"the file ends after `{header}`: the block is empty" if at_end else f"the block `{header}` is empty"
        return error("E013" if at_end else "E001", message, _span_at(
            file, number, indent + 1, len(header)), hint)
    return None


def _header_without_colon(lines: list[str], line: int) -> tuple[int, int] | None:
    """(line, column after its text) of the line before `line` when it starts a block but lacks its colon."""
    for number in range(line - 1, 0, -1):
        text = lines[number - 1].split("#", 1)[0].rstrip() if number <= len(lines) else ""
        if not text.strip():
            continue
        words = text.split()
        if words[0] in _BLOCK_WORDS and not text.endswith(":"):
            return number, len(text) + 1
        return None
    return None


def _after(file: str, tok) -> Span:
    line = getattr(tok, "end_line", None) or tok.line
    column = getattr(tok, "end_column", None) or tok.column
    return _span_at(file, line, column)


def _shown(tok) -> str:
    if tok.type in _TOKEN_WORDS and tok.type not in ("NAME", "NUMBER", "INT", "STRING"):
        return _TOKEN_WORDS[tok.type]
    text = str(tok)
    return f"`{text[:40]}`"


def _all_keywords(expected) -> bool:
    words = [keyword_of(t) for t in expected if t not in ("_DEDENT", "$END", "_NL")]
    return bool(words) and all(w and w.isalpha() for w in words)


def _unknown_keyword(tok, expected, file: str) -> Diagnostic:
    words = sorted({keyword_of(t) for t in expected if keyword_of(t)})
    hint = did_you_mean(str(tok), words)
    is_section = "goal" in words or "summative" in words
    what = "section" if is_section else "statement"
    shown = ", ".join(f"`{w}`" for w in words)
    return error("E004", f"unknown {what} keyword `{tok}`", _token_span(file, tok),
                 hint or "", f"expected one of {shown}")
