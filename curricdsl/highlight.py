"""A Pygments lexer for .curric files (entry point `curric`), for the docs, the report and editors.

Words come from the grammar and the tables the checker uses (the built-in functions, the world's vocabulary),
so a new built-in or quantity is highlighted without touching this file. Anything the grammar cannot hold
(a stray character outside a string or comment) is an Error token.
"""

from __future__ import annotations

import re

from pygments.lexer import RegexLexer, bygroups, words
from pygments.token import (Comment, Error, Keyword, Name, Number, Operator, Punctuation, String, Text,
                            Whitespace)

from curricdsl.prelude import BIAS, CONSTANTS
from curricdsl.prelude import FUNCTIONS as _BUILTINS
from sim.vocabulary import BY_NAME

# The ten steps' section keywords, and the words statements are made of (grammars/curric.lark).
SECTIONS = ("curriculum", "goal", "analysis", "entry", "objective", "assessment", "strategy", "const", "def",
            "instruction", "formative", "revise", "summative")
STATEMENTS = ("world", "expert", "skill", "measure", "sense", "frame", "act", "network", "start", "steps", "pass",
              "when", "else", "episodes", "rate", "learner", "let", "award", "punish", "teaches", "train",
              "with", "on", "add", "replace", "remove", "as", "hierarchy", "concurrent", "baseline", "in", "at",
              "scattered", "clustered", "box", "disc", "once", "after", "hold", "while", "hand", "over", "to", "from")
OPERATOR_WORDS = ("and", "or", "not")
FUNCTIONS = tuple(sorted(_BUILTINS))
QUANTITIES = tuple(sorted(BY_NAME))
CONSTANT_NAMES = tuple(sorted(set(CONSTANTS) | {BIAS}))

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"


class CurricLexer(RegexLexer):
    """Highlights the .curric language of curricdsl: sections, statements, built-ins, the world's quantities."""

    name = "Curric"
    aliases = ["curric", "curricdsl"]
    filenames = ["*.curric"]
    mimetypes = ["text/x-curric"]
    url = "https://github.com/curricdsl/curricdsl"
    flags = re.MULTILINE

    tokens = {
        "root": [
            (r"[ \t]+", Whitespace),
            (r"\r?\n", Whitespace),
            (r"\\[ \t]*\r?\n", Text),  # a continued line
            (r"#.*?$", Comment.Single),
            (r'"', String.Double, "string"),
            # a declaration: the keyword, then the name it declares
            (r"(def)([ \t]+)(" + _NAME + ")", bygroups(Keyword.Declaration, Whitespace, Name.Function)),
            (r"(const|let)([ \t]+)(" + _NAME + ")", bygroups(Keyword.Declaration, Whitespace, Name.Constant)),
            (r"(curriculum|instruction|assessment|skill)([ \t]+)(" + _NAME + ")",
             bygroups(Keyword.Declaration, Whitespace, Name.Class)),
            (r"(revise)([ \t]+)(" + _NAME + r")([ \t]+)(as)([ \t]+)(" + _NAME + ")",
             bygroups(Keyword.Declaration, Whitespace, Name.Class, Whitespace, Keyword, Whitespace, Name.Class)),
            (r"(" + _NAME + r")([ \t]*)(:)(?=[ \t]*(award|punish)\b)",  # a rule's label
             bygroups(Name.Label, Whitespace, Punctuation)),
            (words(SECTIONS, prefix="^", suffix=r"\b"), Keyword.Declaration),  # `goal` is also a quantity
            (words(STATEMENTS, suffix=r"\b"), Keyword),
            (words(OPERATOR_WORDS, suffix=r"\b"), Operator.Word),
            (words(FUNCTIONS, suffix=r"(?=[ \t]*\()"), Name.Builtin),
            (words(CONSTANT_NAMES, suffix=r"\b"), Name.Builtin.Pseudo),
            (words(QUANTITIES, suffix=r"\b"), Name.Variable.Magic),
            (_NAME, Name),
            (r"(\d+\.\d*|\.\d+|\d+)[eE][+-]?\d+|\d+\.\d*|\.\d+", Number.Float),
            (r"\d+", Number.Integer),
            (r"\*\*|<=|>=|==|!=|[<>+\-*/=]", Operator),
            (r"[()\[\],:;.]", Punctuation),
            (r".", Error),
        ],
        "string": [
            (r'\\.', String.Escape),
            (r'[^"\\\n]+', String.Double),
            (r'"', String.Double, "#pop"),
            (r"\n", Error, "#pop"),  # strings end on their line
        ],
    }


def highlight_html(text: str, **options) -> str:
    """`text` as highlighted HTML (Pygments' HtmlFormatter; options go to it, e.g. linenos=True, cssclass)."""
    from pygments import highlight
    from pygments.formatters import HtmlFormatter

    return highlight(text, CurricLexer(), HtmlFormatter(**options))
