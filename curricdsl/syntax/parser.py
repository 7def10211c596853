"""The one cached parser of grammars/curric.lark: lark builds the grammar's LALR table and its tree callbacks
once; a lexer and a table-driven loop of our own run them (building the AST as rules reduce), with the
indentation postlexer.

Why not `Lark.parse`: lark's contextual lexer and parser loop cost most of a parse (half a second for 5,000
lines). Here one master regular expression reads every token, and the loop gives an ambiguous token the
meaning the parser's state accepts - a word is a keyword where that keyword may stand, else a name; `<=` a
comparison or a network limit's bound; `+` an operator or the `concurrent a + b` joiner - which is what
lark's contextual lexer does. Failures raise lark's own exceptions (UnexpectedToken, UnexpectedCharacters),
so curricdsl.syntax.errors words them the same way. `lark_parse` is the plain lark path, kept to test the
two against each other.
"""

from __future__ import annotations

import functools
import re
import threading
from importlib import resources

from lark import Lark, Token
from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedToken
from lark.indenter import DedentError, Indenter
from lark.parse_tree_builder import ChildFilterLALR, ChildFilterLALR_NoPlaceholders
from lark.parsers.lalr_analysis import Shift

_WORD = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_")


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


class GluedKeyword(LarkError):
    """A keyword written against a name or a number, with no space between them (`constbonus`, `10when`)."""

    def __init__(self, token: Token, word: str, after: bool):
        super().__init__(f"the keyword `{token}` runs into `{word}`")
        self.token, self.word, self.after = token, word, after


@functools.lru_cache(maxsize=1)
def parser() -> Lark:
    """The lark parser, built once per process from the grammar shipped in the `grammars` package."""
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
    run = driver()
    with _LOCK:
        run.transformer.begin(file, source)
        return run.parse(source)


def lark_parse(source: str, file: str) -> list:
    """The same through Lark.parse (slower; the driver is tested against it)."""
    lark = parser()
    with _LOCK:
        lark.options.transformer.begin(file, source)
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


# ---------------------------------------------------------------- the lexer

# One alternative per kind of token, after the spaces, tabs and `\` line continuations before it; longest
# first where two share a start (`**` before `*`, `==` before `=`, `.5` before `.`). A comment is read with the
# line end that follows it (as the grammar's _NL terminal does).
_TOKENS = re.compile(r"""
    (?:[\t ]+|\\[\t ]*\r?\n)*
    (?:
        (?P<_NL>(?:\r?\n[\t ]*|\#[^\n]*)+)
      | (?P<STRING>"(?:[^"\\\n]|\\.)*")
      | (?P<NUMBER>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)
      | (?P<NAME>[A-Za-z_][A-Za-z0-9_]*)
      | (?P<OP>\*\*|<=|>=|==|!=|[<>:,()=\[\].;+\-*/])
    )""", re.VERBOSE)
_SKIP = re.compile(r"(?:[\t ]+|\\[\t ]*\r?\n)*")


class Driver:
    """Runs lark's LALR table for the grammar over our tokens, calling lark's callbacks (ours, wrapped)."""

    def __init__(self, lark: Lark):
        inner = lark.parser.parser.parser  # ParsingFrontend -> LALR_Parser -> _Parser: the table and callbacks
        table, callbacks = inner.parse_table, inner.callbacks
        self.transformer, self.indenter = lark.options.transformer, lark.options.postlex
        self.start, self.end = table.start_states["start"], table.end_states["start"]
        self.states = {  # symbols as plain strings: lark keeps some as Tokens, whose __eq__ is slow
            state: {str(symbol): (True, arg) if action is Shift else
                    (False, (-1 if _passes_through(arg) else len(arg.expansion), str(arg.origin.name),
                             _direct(callbacks[arg])))
                    for symbol, (action, arg) in actions.items()}
            for state, actions in table.states.items()}
        self.lark = lark
        terminals = {t.name: t for t in lark.terminals}
        self.keywords = {t.pattern.value: t.name for t in terminals.values()
                         if t.pattern.type == "str" and t.pattern.value.isidentifier()}
        self.keyword_types = frozenset(self.keywords.values())
        self.operators = {}  # text -> the terminals it can be, in lark's order of preference
        for text in ("**", "<=", ">=", "==", "!=", "<", ">", ":", ",", "(", ")", "=", "[", "]", ".", ";", "+", "-",
                     "*", "/"):
            self.operators[text] = [t.name for t in terminals.values()
                                    if t.name not in ("NAME", "NUMBER", "INT") and re.fullmatch(t.pattern.to_regexp(), text)]

    # ------------------------------------------------------------ tokens

    def tokens(self, source: str):
        """The source's tokens, with positions as lark gives them (1-based lines and columns). A word is
        typed as its keyword when it is one (the parse may take it as a name instead, see _meaning);
        `self.lexed`, `self.lexed_before`: the last two tokens read (for error messages)."""
        new, match, end, keywords, operators = Token._future_new, _TOKENS.match, len(source), self.keywords, \
            self.operators
        pos, line, line_start = 0, 1, 0
        self.lexed = self.lexed_before = None
        while pos < end:
            m = match(source, pos)
            if m is None:
                pos = _SKIP.match(source, pos).end()
                if pos == end:
                    return
                raise UnexpectedCharacters(source, pos, line, pos - line_start + 1)
            kind = m.lastgroup
            start, stop = m.span(kind)
            if start != pos and source.find("\n", pos, start) != -1:  # a `\` continuation before the token
                line, line_start = line + source.count("\n", pos, start), source.rindex("\n", pos, start) + 1
            text = m.group(kind)
            column = start - line_start + 1
            if kind == "_NL":
                newlines = text.count("\n")
                end_line, end_column = line + newlines, stop - (start + text.rindex("\n"))
                token = new(kind, text, start, line, column, end_line, end_column, stop)
                line, line_start = end_line, start + text.rindex("\n") + 1
            else:
                if kind == "NAME":
                    kind = keywords.get(text, "NAME")
                elif kind == "OP":
                    kind = operators[text][0]
                token = new(kind, text, start, line, column, line, column + len(text), stop)
                if start and kind != "NAME" and text[0] in _WORD and source[start - 1] in _WORD:
                    _glued_after_number(token, source)
            self.lexed_before, self.lexed = self.lexed, token
            yield token
            pos = stop

    # ------------------------------------------------------------ the table

    def parse(self, source: str):
        states, state_stack, values, indenter = self.states, [self.start], [], self.indenter
        indenter.paren_level, indenter.indent_level = 0, [0]
        indenter.before = indenter.last = token = None
        for lexed in self.tokens(source):
            for token in (indenter.handle_NL(lexed) if lexed.type == "_NL" else (lexed,)):
                indenter.before, indenter.last = indenter.last, token
                entry = states[state_stack[-1]].get(token.type)
                if entry is None:  # what the token means is decided where it is read, before any reduction
                    entry = self._meaning(token, state_stack[-1], source)
                while True:  # reduce as the table says, then shift the token (as _feed does; inlined: the hot loop)
                    if entry[0]:
                        state_stack.append(entry[1])
                        values.append(token)
                        break
                    size, origin, callback = entry[1]
                    if size < 0:
                        del state_stack[-1]
                    else:
                        if size:
                            children = values[-size:]
                            del state_stack[-size:]
                            del values[-size:]
                        else:
                            children = []
                        values.append(callback(children))
                    state_stack.append(states[state_stack[-1]][origin][1])
                    entry = states[state_stack[-1]].get(token.type)
                    if entry is None:  # the parser refuses it after reducing: lark's parser error
                        raise UnexpectedToken(token, _expected(states[state_stack[-1]]))
        while len(indenter.indent_level) > 1:  # the blocks still open at the end of the file
            indenter.indent_level.pop()
            token = Token("_DEDENT", "")
            indenter.before, indenter.last = indenter.last, token
            self._feed(token, states, state_stack, values, source)
        end = Token.new_borrow_pos("$END", "", token) if token is not None else Token("$END", "", 0, 1, 1)
        while True:
            entry = states[state_stack[-1]].get("$END")
            if entry is None:
                raise UnexpectedToken(end, _expected(states[state_stack[-1]]))
            size, origin, callback = entry[1]
            if size < 0:
                del state_stack[-1]
            else:
                children = values[-size:] if size else []
                if size:
                    del state_stack[-size:]
                    del values[-size:]
                values.append(callback(children))
            state_stack.append(states[state_stack[-1]][origin][1])
            if state_stack[-1] == self.end:
                return values[-1]

    def _feed(self, token: Token, states: dict, state_stack: list, values: list, source: str) -> None:
        """Reduce as the table says, then shift the token (what the loop in `parse` does, inlined)."""
        entry = states[state_stack[-1]].get(token.type)
        if entry is None:
            entry = self._meaning(token, state_stack[-1], source)
        while not entry[0]:
            size, origin, callback = entry[1]
            if size < 0:
                del state_stack[-1]
            else:
                children = values[-size:] if size else []
                if size:
                    del state_stack[-size:]
                    del values[-size:]
                values.append(callback(children))
            state_stack.append(states[state_stack[-1]][origin][1])
            entry = states[state_stack[-1]].get(token.type)
            if entry is None:
                raise UnexpectedToken(token, _expected(states[state_stack[-1]]))
        state_stack.append(entry[1])
        values.append(token)

    def _meaning(self, token: Token, state: int, source: str):
        """The action for a token another terminal may stand for: a keyword as a name, digits as a rule's
        position, `<=` as a limit's bound, `+` as the concurrent joiner - whichever this state accepts."""
        text, kind, accepted = str(token), token.type, self.states[state]
        if kind in self.keyword_types:
            options = ["NAME"]
        elif kind == "NUMBER":
            after = source[token.end_pos:token.end_pos + 1]
            options = ["INT"] if text.isdigit() and after not in ("e", "E") else []
        else:
            options = self.operators.get(text, [])[1:]
        for option in options:
            entry = accepted.get(option)
            if entry is not None:
                token.type = option
                return entry
        if kind == "NAME":
            self._glued(token, accepted)
        if token is self.lexed and kind != "_NL":
            # lark's contextual lexer refuses this token: it words the error with what that lexer accepts and
            # the token read before (a line end is always lexed; the parser refuses it, as it does an indent)
            raise UnexpectedToken(token, _lexable(self.lark, state), token_history=[self.lexed_before])
        raise UnexpectedToken(token, _expected(accepted))

    def _glued(self, token: Token, accepted: dict) -> None:
        """A name that starts with a keyword this state accepts is that keyword run into a name (`constbonus`)."""
        text = str(token)
        for word, terminal in self.keywords.items():
            if terminal in accepted and len(text) > len(word) and text.startswith(word):
                keyword = Token(terminal, word, token.start_pos, token.line, token.column, token.line,
                                token.column + len(word), token.start_pos + len(word))
                raise GluedKeyword(keyword, text[len(word):], after=True)


def _direct(callback):
    """lark's callback, or the same as one closure: a child filter that only picks children (and puts None
    where an optional part is missing) calls our builder with them directly, without lark's loop."""
    include = getattr(callback, "to_include", None)
    if include is None or type(callback) not in (ChildFilterLALR, ChildFilterLALR_NoPlaceholders):
        return callback
    if any(entry[1] for entry in include):  # children to expand (inlined `_rule`s): lark's own loop
        return callback
    build = callback.node_builder
    template: list[int] = []  # child index, or -1 for a None placeholder
    for entry in include:
        template += [-1] * (entry[2] if len(entry) > 2 else 0) + [entry[0]]
    template += [-1] * getattr(callback, "append_none", 0)
    if -1 not in template:
        return lambda children: build([children[i] for i in template])
    return lambda children: build([children[i] if i >= 0 else None for i in template])


def _passes_through(rule) -> bool:
    """`?rule: other_rule`: lark's callback hands the one child on unchanged (ExpandSingleChild)."""
    (symbol,) = rule.expansion if len(rule.expansion) == 1 else (None,)
    return (symbol is not None and not symbol.is_term and not symbol.name.startswith("_")
            and bool(rule.options.expand1) and rule.alias is None)


def _glued_after_number(token: Token, source: str) -> None:
    """A keyword right after a number (`10when`): the number read up to the keyword, then the keyword."""
    start = token.start_pos - 1
    while start > 0 and source[start - 1] in _WORD:
        start -= 1
    raise GluedKeyword(token, source[start:token.start_pos], after=False)


def _lexable(lark: Lark, state: int) -> set[str]:
    """The terminals lark's contextual lexer reads in a parser state (what its errors say it expected)."""
    lexer = lark.parser.lexer.lexer.lexers[state]  # PostLexConnector -> ContextualLexer -> the state's lexer
    return set(lexer.scanner.allowed_types - lexer.ignore_types) or {"<END-OF-FILE>"}


def _expected(accepted: dict) -> set[str]:
    return {symbol for symbol in accepted if symbol.isupper()}


@functools.lru_cache(maxsize=1)
def driver() -> Driver:
    return Driver(parser())
