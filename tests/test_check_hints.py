"""Every diagnostic says how to mend what it reports: the ones a probe found without a hint, or with one that
misled (`measures` told to become `measure s`), each on the input that reaches it."""

from __future__ import annotations

from pathlib import Path

import pytest

from curricdsl.check import check
from curricdsl.syntax import CurricSyntaxError, parse

TUTORIAL = (Path(__file__).resolve().parents[1] / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
ACT = "act heading in [0, 2 * pi], speed in [0, 1]"


def diagnostics(old: str, new: str):
    assert old in TUTORIAL, old
    text = TUTORIAL.replace(old, new, 1)
    try:
        return [d for d in check(parse(text, "x.curric")) if d.is_error]
    except CurricSyntaxError as exc:
        return list(exc.diagnostics)


@pytest.mark.parametrize("old, new, code, hint", [
    ("world strombom(N = 10", "world strombom(N = 10, N = 10", "E024", "keep one of them"),
    (ACT, ACT + ", speed in [0, 1]", "E024", "keep one of them: `act heading in [0, 2 * pi], speed in [0, 1]`"),
    ("hidden 10", "hidden 10 hidden 8", "E024", "keep one of them"),
    ("clustered in disc(100, 100, 5)", "clustered in disc(100, 100, 0)", "E060", "with r > 0"),
    ("award approach\n", "award norm(((1, 2), 3))\n", "E030", "two numbers or scalar expressions"),
    ("steps 400", "steps", "E001", "complete the statement on this line"),
    ("train driving with drive on drive_env", "train driving with drive at drive_env", "E001",
     "write one of those here"),
    ("award approach\n", "award approach else punish 1\n", "E001", "`else` comes after a `when`"),
    ("disc(100, 100, 5); shepherd", "disc(100, 100, 5), shepherd", "E001", "separates the sheep and the shepherd with `;`"),
])
def test_the_diagnostic_has_a_hint(old, new, code, hint):
    found = [d for d in diagnostics(old, new) if d.code == code]
    assert found, diagnostics(old, new)
    assert hint in " ".join(found[0].hints)


@pytest.mark.parametrize("word, keyword, ending", [("measures", "measure", "s"), ("awards", "award", "s"),
                                                    ("trained", "train", "ed")])
def test_a_keyword_with_an_ending_is_called_misspelt_not_a_missing_space(word, keyword, ending):
    old = {"measure": "measure dist(gcm, goal)", "award": "award approach\n",
           "train": "train driving with"}[keyword]
    (d,) = diagnostics(old, old.replace(keyword, word, 1))
    assert d.code == "E015" and d.message == f"`{word}` is the keyword `{keyword}` with `{ending}` run into it"
    assert d.span.end_column - d.span.column == len(word)
    assert d.hints[0].startswith(f"write `{keyword}` (a keyword takes no ending)")


def test_a_keyword_run_into_a_name_still_asks_for_a_space():
    (d,) = diagnostics("train driving with", "traindriving with")
    assert d.message == "the keyword `train` runs into `driving`" and d.hints == ("put a space after `train`: `train driving`",)
