"""The VS Code extension under editors/vscode: its manifest names files that exist, its TextMate grammar
compiles and knows the same words as the Pygments lexer and the checker, its script is valid JavaScript."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from curricdsl import highlight

VSCODE = Path(__file__).resolve().parents[1] / "editors" / "vscode"


def load(name: str) -> dict:
    return json.loads((VSCODE / name).read_text(encoding="utf-8"))


def test_the_manifest_names_files_that_exist():
    manifest = load("package.json")
    (language,) = manifest["contributes"]["languages"]
    (grammar,) = manifest["contributes"]["grammars"]
    assert language["id"] == grammar["language"] == "curric" and ".curric" in language["extensions"]
    assert "onLanguage:curric" in manifest["activationEvents"]
    for path in (language["configuration"], grammar["path"], manifest["main"]):
        assert (VSCODE / path).is_file(), path
    assert load(grammar["path"])["scopeName"] == grammar["scopeName"]
    default = manifest["contributes"]["configuration"]["properties"]["curricdsl.server.command"]["default"]
    assert default == ["curricc", "lsp"]


def test_the_language_configuration_knows_comments_brackets_and_indentation():
    config = load("language-configuration.json")
    assert config["comments"]["lineComment"] == "#"
    assert ["(", ")"] in config["brackets"] and ["[", "]"] in config["brackets"]
    increase = re.compile(config["indentationRules"]["increaseIndentPattern"])
    assert increase.match("goal:") and increase.match("    skill collecting:  # a comment")
    assert increase.match('instruction drive teaches driving "Push it home.":')
    assert not increase.match("    done: award 1 when force") and not increase.match("# a note:")


def _patterns(node):
    if isinstance(node, dict):
        for key in ("match", "begin", "end"):
            if key in node:
                yield node[key]
        for value in node.values():
            yield from _patterns(value)
    elif isinstance(node, list):
        for value in node:
            yield from _patterns(value)


def test_every_grammar_pattern_compiles():
    patterns = list(_patterns(load("syntaxes/curric.tmLanguage.json")))
    assert len(patterns) > 10
    for pattern in patterns:
        re.compile(pattern)


def _alternatives(pattern: str) -> set[str]:
    return set(re.search(r"\(([a-z_A-Z0-9|]+)\)", pattern).group(1).split("|"))


@pytest.mark.parametrize("rule, words", [("section", highlight.SECTIONS), ("keyword", highlight.STATEMENTS),
                                         ("operator-word", highlight.OPERATOR_WORDS),
                                         ("function", highlight.FUNCTIONS), ("constant", highlight.CONSTANT_NAMES),
                                         ("quantity", highlight.QUANTITIES)])
def test_the_grammar_knows_the_lexers_words(rule, words):
    grammar = load("syntaxes/curric.tmLanguage.json")
    assert _alternatives(grammar["repository"][rule]["match"]) == set(words)


def test_the_grammar_colours_a_line_as_the_lexer_does():
    repository = load("syntaxes/curric.tmLanguage.json")["repository"]
    line = "    done: award bonus * (T - t) when dist(gcm, goal) <= goal_radius  # delivered"
    assert re.search(repository["comment"]["match"], line).group() == "# delivered"
    assert re.search(repository["label"]["match"], line).group(1) == "done"
    assert re.search(repository["function"]["match"], line).group() == "dist"
    assert {m.group() for m in re.finditer(repository["quantity"]["match"], line)} >= {"T", "t", "gcm", "goal"}


@pytest.mark.skipif(shutil.which("node") is None, reason="needs node")
def test_the_extension_script_is_valid_javascript():
    result = subprocess.run(["node", "--check", str(VSCODE / "extension.js")], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
