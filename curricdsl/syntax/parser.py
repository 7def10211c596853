"""The one cached lark parser for grammars/curric.lark (it builds the AST as it parses), and its postlexer."""

from __future__ import annotations

import functools
import threading
from importlib import resources

from lark import Lark, Token
from lark.exceptions import LarkError
from lark.indenter import DedentError, Indenter

_WORD = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_")


class CurricIndenter(Indenter):
    """Turns leading whitespace after a newline into _INDENT/_DEDENT tokens placed where the line's text starts."""

    NL_type = "_NL"
    OPEN_PAREN_types: list = []
    CLOSE_PAREN_types: list = []
    INDENT_type = "_INDENT"
    DEDENT_type = "_DEDENT"
    tab_len = 8

    keywords: frozenset = frozenset()  # terminal names of the grammar's keywords (set when the parser is built)
    source = ""  # the text being parsed (set before each parse)

    def process(self, stream):
        """Indenter.process in one generator, remembering the last two tokens handed on (for error messages),
        and refusing a keyword glued to a name (`constbonus`: the contextual lexer finds `const` where no
        name may stand)."""
        self.paren_level, self.indent_level = 0, [0]
        self.before = self.last = None
        keywords, source = self.keywords, self.source
        for token in stream:
            if token.type in keywords:
                self.apart(token, source)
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

    @staticmethod
    def apart(token: Token, source: str) -> None:
        """Raise GluedKeyword when a name character touches the keyword on either side."""
        after, before = token.end_pos, token.start_pos - 1
        if after < len(source) and source[after] in _WORD:
            end = after
            while end < len(source) and source[end] in _WORD:
                end += 1
            raise GluedKeyword(token, source[after:end], after=True)
        if before >= 0 and source[before] in _WORD:
            start = before
            while start > 0 and source[start - 1] in _WORD:
                start -= 1
            raise GluedKeyword(token, source[start:before + 1], after=False)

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


class GluedKeyword(LarkError):
    """A keyword written against a name or a number, with no space between them (`constbonus`, `10when`)."""

    def __init__(self, token: Token, word: str, after: bool):
        super().__init__(f"the keyword `{token}` runs into `{word}`")
        self.token, self.word, self.after = token, word, after


@functools.lru_cache(maxsize=1)
def parser() -> Lark:
    """The LALR parser, built once per process from the grammar shipped in the `grammars` package."""
    from curricdsl.syntax.transform import ToAst

    lark = Lark(
        grammar_text(),
        parser="lalr",
        lexer="contextual",
        postlex=CurricIndenter(),
        transformer=ToAst(),  # nodes are built as rules reduce: no parse tree
        propagate_positions=False,  # spans come from the tokens (keywords are kept)
        maybe_placeholders=True,
        start="start",
    )
    lark.options.postlex.keywords = frozenset(
        t.name for t in lark.terminals if t.pattern.type == "str" and t.pattern.value.isidentifier())
    return lark


_LOCK = threading.Lock()  # the one parser keeps per-parse state (file, source, indentation): one parse at a time


def parse_tokens(source: str, file: str) -> list:
    """[header item, *section nodes] of a source text; lark exceptions propagate."""
    lark = parser()
    with _LOCK:
        lark.options.transformer.begin(file, source)
        lark.options.postlex.source = source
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
