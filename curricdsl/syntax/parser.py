"""The one cached lark parser for grammars/curric.lark (it builds the AST as it parses), and its postlexer."""

from __future__ import annotations

import functools
import threading
from importlib import resources

from lark import Lark, Token
from lark.indenter import DedentError, Indenter


class CurricIndenter(Indenter):
    """Turns leading whitespace after a newline into _INDENT/_DEDENT tokens placed where the line's text starts."""

    NL_type = "_NL"
    OPEN_PAREN_types: list = []
    CLOSE_PAREN_types: list = []
    INDENT_type = "_INDENT"
    DEDENT_type = "_DEDENT"
    tab_len = 8

    def process(self, stream):
        """Indenter.process in one generator, remembering the last two tokens handed on (for error messages)."""
        self.paren_level, self.indent_level = 0, [0]
        self.before = self.last = None
        for token in stream:
            if token.type == "_NL":
                for produced in self.handle_NL(token):
                    self.before, self.last = self.last, produced
                    yield produced
            else:
                self.before, self.last = self.last, token
                yield token
        while len(self.indent_level) > 1:
            self.indent_level.pop()
            yield Token(self.DEDENT_type, "")

    def previous_of(self, token) -> Token | None:
        """The token handed to the parser before `token` (None at the start of the file)."""
        last = getattr(self, "last", None)
        return getattr(self, "before", None) if last is token else last

    def handle_NL(self, token: Token):
        yield token
        indent_str = token.rsplit("\n", 1)[1]
        indent = indent_str.count(" ") + indent_str.count("\t") * self.tab_len
        where = dict(start_pos=token.end_pos, line=token.end_line, column=token.end_column,
                     end_line=token.end_line, end_column=token.end_column, end_pos=token.end_pos)
        if indent > self.indent_level[-1]:
            self.indent_level.append(indent)
            yield Token(self.INDENT_type, indent_str, **where)
            return
        while indent < self.indent_level[-1]:
            self.indent_level.pop()
            yield Token(self.DEDENT_type, indent_str, **where)
        if indent != self.indent_level[-1]:
            raise BadDedent(token.end_line, token.end_column, indent, self.indent_level[-1])


class BadDedent(DedentError):
    """A line is indented less than its block but not as little as any enclosing block."""

    def __init__(self, line: int, column: int, indent: int, expected: int):
        super().__init__(f"unindent to {indent} does not match the enclosing block ({expected})")
        self.line, self.column, self.indent, self.expected = line, column, indent, expected


@functools.lru_cache(maxsize=1)
def parser() -> Lark:
    """The LALR parser, built once per process from the grammar shipped in the `grammars` package."""
    from curricdsl.syntax.transform import ToAst

    return Lark(
        grammar_text(),
        parser="lalr",
        lexer="contextual",
        postlex=CurricIndenter(),
        transformer=ToAst(),  # nodes are built as rules reduce: no parse tree
        propagate_positions=False,  # spans come from the tokens (keywords are kept)
        maybe_placeholders=True,
        start="start",
    )


_LOCK = threading.Lock()  # the one parser keeps per-parse state (file, source, indentation): one parse at a time


def parse_tokens(source: str, file: str) -> list:
    """[header item, *section nodes] of a source text; lark exceptions propagate."""
    lark = parser()
    with _LOCK:
        lark.options.transformer.file = file
        lark.options.transformer.source = source
        lark.options.transformer._starts = None
        return lark.parse(source)


def grammar_text() -> str:
    """grammars/curric.lark, read as a package resource (so it works from a wheel)."""
    try:
        return (resources.files("grammars") / "curric.lark").read_text(encoding="utf-8")
    except (NotADirectoryError, TypeError):
        # Python 3.11 cannot multiplex a namespace package whose path holds an editable-install hook entry
        import os

        import grammars

        for folder in grammars.__path__:
            candidate = os.path.join(folder, "curric.lark")
            if os.path.isfile(candidate):
                with open(candidate, encoding="utf-8") as handle:
                    return handle.read()
        raise


def keyword_of(terminal: str) -> str | None:
    """The literal text of a keyword or punctuation terminal (e.g. GOAL -> 'goal', COLON -> ':'), else None."""
    try:
        term = parser().get_terminal(terminal)
    except KeyError:
        return None
    pattern = term.pattern
    return pattern.value if pattern.type == "str" else None
