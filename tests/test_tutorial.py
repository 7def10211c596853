"""docs/tutorial.md is real: its curriculum grows into docs/tutorial/herd.curric, and every `curricc` command
of its ```sh blocks runs (in the tutorial's order, in a fresh directory) with the exit status and the output the
page shows (numbers aside)."""

from __future__ import annotations

import difflib
import json
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass, field

import pytest

from conftest import ROOT

DOC = ROOT / "docs" / "tutorial.md"
HERD = ROOT / "docs" / "tutorial" / "herd.curric"
TYPO = ("gcm", "gmc")  # section 7 misspells gcm in the sense line


pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)


@dataclass
class Block:
    lang: str
    text: str
    marker: str  # the HTML comment on the line before the fence ("fragment", "the whole file", "broken"), or ""
    output: str | None = None  # for a ```sh block: the ```text block right after it


def blocks() -> list[Block]:
    lines = DOC.read_text(encoding="utf-8").splitlines()
    out: list[Block] = []
    i = 0
    last = ""  # the last non-blank line outside a fence
    between_only_blank = False  # nothing but blank lines since the last block closed
    while i < len(lines):
        line = lines[i]
        if line.startswith("```"):
            lang = line[3:].strip()
            j = i + 1
            while not lines[j].startswith("```"):
                j += 1
            text = "\n".join(lines[i + 1 : j]) + "\n"
            m = re.fullmatch(r"<!--\s*(.*?)\s*-->", last.strip())
            if lang == "text" and between_only_blank and out and out[-1].lang == "sh":
                out[-1].output = text
            else:
                out.append(Block(lang, text, m.group(1) if m else ""))
            i, last, between_only_blank = j + 1, "", True
            continue
        if line.strip():
            last, between_only_blank = line, False
        i += 1
    return out


def doc_commands() -> list[str]:
    return [b.text.strip() for b in blocks() if b.lang == "sh" and b.text.startswith("curricc")]


def curric(marker: str) -> list[str]:
    return [b.text for b in blocks() if b.lang == "curric" and b.marker == marker]


def whole_file() -> str:
    (text,) = curric("the whole file")
    return text


@dataclass
class Step:
    command: str
    state: str  # which herd.curric the command sees: goal | whole | typo | final
    rc: int
    expect: list[str] = field(default_factory=list)  # regexes, each must match a line of stdout + stderr
    needs: str = ""  # a subcommand that may not exist yet


# The tutorial's commands in order; test_steps_are_the_tutorials checks this list against the page.
STEPS = [
    Step("curricc --version", "whole", 0, [r"^curricc \d+\.\d+"]),
    Step("curricc check herd.curric", "goal", 1,
         [r"^herd\.curric:3:1: error\[E049\]: the curriculum has no `analysis` section",
          r"^herd\.curric:3:1: error\[E049\]: the curriculum has no assessment", r"^1 file checked: 6 errors"]),
    Step("curricc check herd.curric", "whole", 0, [r"^1 file checked: 0 errors, 0 warnings$"]),
    Step("curricc check herd.curric", "typo", 1,
         [r"^herd\.curric:13:34: error\[E020\]: unknown name `gmc`", r"hint: did you mean `gcm`\?",
          r"^1 file checked: 1 error, 0 warnings$"]),
    Step("curricc check herd.curric", "whole", 0, [r"^1 file checked: 0 errors, 0 warnings$"]),
    Step("curricc compile herd.curric", "whole", 0,
         [r"^# source: herd\.curric$", r"^def reward_drive\(prev, cur\):$",
          r"^    # rule 3 \(done\), line \d+: done: award bonus when dist\(gcm, goal\) <= goal_radius$",
          r"^        total \+= 10\.0$", r"^def passes_near_goal\(frame\):$", r"^def observe\(frame, obs\):$"]),
    Step("curricc train herd.curric --skill driving --generations 5", "whole", 0,
         [r"^driving with drive, run 1/2 gen 5/5: fitness min ", r"^driving with drive, run 2/2 gen 5/5: ",
          r"^run 1/2 \(seed 1\): best fitness \S+, held-out pass rate \S+ \((passed|failed), needs 0\.50\) -> "
          r"curricc-runs/herd/driving-drive/seed-1$",
          r"^run 2/2 \(seed 2\): .* -> curricc-runs/herd/driving-drive/seed-2$"]),
    Step("curricc evaluate herd.curric --preset smoke --out results", "whole", 0,
         [r"^evaluating herd\.curric \(smoke preset\): 1 rows, 1 training runs, 0 summative comparisons "
          r"-> results$",
          r"^\[1/1\] formative/drive seed 1: finished, held-out pass rate ",
          r"│ driving \(drive\) +│ near_goal +│ +1/1 │",
          r"^wrote results/summary\.json$"]),
    Step("curricc report results", "whole", 0,
         [r"^wrote results/report/report\.html$", r"^wrote results/report/report\.md and \d+ figures beside it$"],
         needs="report"),
    Step("curricc check herd.curric", "final", 0, [r"^1 file checked: 0 errors, 0 warnings$"]),
    Step("curricc train herd.curric --skill driving --instruction drive_early --generations 5", "final", 0,
         [r"^driving with drive_early, run 2/2 gen 5/5: ",
          r"^run 1/2 \(seed 1\): .* -> curricc-runs/herd/driving-drive_early/seed-1$",
          r"^run 2/2 \(seed 2\): .* -> curricc-runs/herd/driving-drive_early/seed-2$"]),
    Step("curricc evaluate herd.curric --preset smoke --runs 2 --out results-revised --reuse results", "final", 0,
         [r"2 rows, 4 training runs, 0 summative comparisons -> results-revised$",
          r"^\[1/4\] formative/drive seed 1: reused results/formative/drive/seed-1 \(same fingerprint\)",
          r"│ driving \(drive\) +│ near_goal +│ +2/2 │",
          r"│ driving \(drive_early, revises drive\) │ near_goal +│ +2/2 │",
          r"^wrote results-revised/summary\.json$"]),
    Step("curricc report results-revised", "final", 0,
         [r"^report: row formative/drive_early$", r"^wrote results-revised/report/report\.html$"], needs="report"),
]


def available(subcommand: str) -> bool:
    from curricdsl.cli import COMMANDS

    return subcommand in COMMANDS


def state_text(state: str) -> str:
    whole = whole_file()
    if state == "goal":
        return curric("fragment")[0]
    if state == "whole":
        return whole
    if state == "typo":
        (broken,) = curric("broken")
        right = broken.replace(TYPO[1], TYPO[0])
        assert right != broken and right in whole, "the broken line is not a misspelt line of the whole file"
        return whole.replace(right, broken)
    if state == "final":
        return HERD.read_text(encoding="utf-8")
    raise ValueError(state)


# --- the page and the shipped file agree --------------------------------------------------------------------


def test_steps_are_the_tutorials():
    assert [s.command for s in STEPS] == doc_commands()


def test_the_fragments_grow_into_the_whole_file():
    """The fragments before the whole listing, one blank line apart, are exactly the whole listing."""
    fragments = []
    for b in blocks():
        if b.marker == "the whole file":
            break
        if b.marker == "fragment":
            fragments.append(b.text)
    assert len(fragments) == 6
    assert "\n".join(fragments) == whole_file()


def test_the_revision_is_what_herd_curric_adds():
    """docs/tutorial/herd.curric is the whole listing plus the lines of the revision's fragments, nothing less."""
    whole, final = whole_file().splitlines(), HERD.read_text(encoding="utf-8").splitlines()
    later = "".join(b.text for b in blocks()[[b.marker for b in blocks()].index("the whole file") + 1 :]
                    if b.lang == "curric" and b.marker == "fragment")
    diff = list(difflib.ndiff(whole, final))
    removed = [d[2:] for d in diff if d.startswith("- ")]
    added = [d[2:] for d in diff if d.startswith("+ ") and d[2:].strip()]
    assert not removed
    assert added, "herd.curric has no revision"
    assert all(line in later.splitlines() for line in added), added
    assert any(line.startswith("revise drive as drive_early") for line in added)
    for fragment in curric("fragment")[6:]:
        assert fragment in "\n".join(final) + "\n", fragment


def test_herd_curric_is_canonical(cli):
    result = cli("fmt", "--check", str(HERD))
    assert result.returncode == 0, result.stdout + result.stderr


# --- the walk-through ---------------------------------------------------------------------------------------


def shape(text: str) -> str:
    """Text with numbers as '#', table rules dropped and whitespace collapsed: what must not drift."""
    text = re.sub(r"[┏┓┗┛┳┻┡┩╇━┃│└┘┴┬─┼├┤]", " ", text)
    text = re.sub(r"(?<![\w.])-?\d+(\.\d+)?(e[+-]?\d+)?", "#", text)
    return " ".join(text.split())


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    """Every step run in order in one fresh directory; None for a step whose subcommand does not exist yet."""
    work = tmp_path_factory.mktemp("tutorial")
    results: list[subprocess.CompletedProcess | None] = []
    for step in STEPS:
        (work / "herd.curric").write_text(state_text(step.state), encoding="utf-8")
        if step.needs and not available(step.needs):
            results.append(None)
            continue
        argv = shlex.split(step.command)[1:]
        results.append(subprocess.run([sys.executable, "-m", "curricdsl", *argv], cwd=work, capture_output=True,
                                      text=True, timeout=300))
    return work, results


def _output(result: subprocess.CompletedProcess) -> str:
    return result.stdout + result.stderr


@pytest.mark.parametrize("i", range(len(STEPS)), ids=[f"{i}:{s.command}" for i, s in enumerate(STEPS)])
def test_step(walk, i):
    step = STEPS[i]
    _, results = walk
    result = results[i]
    if result is None:
        pytest.skip(f"`curricc {step.needs}` is not registered in curricdsl.cli yet (another engineer is writing "
                    "it); the tutorial shows the command as it will be")
    out = _output(result)
    assert result.returncode == step.rc, out
    lines = out.splitlines()
    for pattern in step.expect:
        assert any(re.search(pattern, line) for line in lines), f"no line matches {pattern!r} in:\n{out}"
    # what the page shows is what the command printed, numbers aside
    sh = [b for b in blocks() if b.lang == "sh" and b.text.startswith("curricc")][i]
    if sh.output is not None:
        real = shape(out)
        for line in sh.output.splitlines():
            if line.strip() in ("", "..."):
                continue
            assert shape(line) in real, f"the tutorial shows {line!r}, which `{step.command}` did not print:\n{out}"


def test_train_writes_the_run_store_the_tutorial_lists(walk):
    work, results = walk
    (train,) = [r for s, r in zip(STEPS, results)
                if s.command == "curricc train herd.curric --skill driving --generations 5"]
    assert train.returncode == 0, _output(train)
    listing = next(b for b in blocks() if b.lang == "sh" and b.text.startswith("ls curricc-runs"))
    run = work / listing.text.split()[1]
    # as `ls` lists it: not the hidden lock file a train holds while it writes (curricdsl/locks.py)
    assert sorted(p.name for p in run.iterdir() if not p.name.startswith(".")) == listing.output.split()
    status = json.loads((run / "run.json").read_text())
    assert status["status"] == "finished" and status["generations_done"] == 5
    assert status["held_out"]["episodes"] == 10 and status["held_out"]["required_pass_rate"] == 0.5


def test_evaluations_summarise_the_rows_the_tutorial_compares(walk):
    work, results = walk
    first = json.loads((work / "results" / "summary.json").read_text())
    assert [r["key"] for r in first["rows"]] == ["formative/drive"]
    assert first["rows"][0]["runs"] == 1 and first["preset"]["name"] == "smoke"
    revised = json.loads((work / "results-revised" / "summary.json").read_text())
    rows = {r["instruction"]: r for r in revised["rows"]}
    assert set(rows) == {"drive", "drive_early"}
    assert rows["drive_early"]["revises"] == "drive" and rows["drive"]["revises"] == ""
    for row in rows.values():
        assert row["runs"] == 2 and row["evaluated_runs"] == 2
        assert 0 <= row["successful_runs"] <= 2 and row["ci95"][0] <= row["success_rate"] <= row["ci95"][1]
    assert revised["curriculum"]["hash"] != first["curriculum"]["hash"]
    # --reuse copied the unchanged instruction's run: the same held-out result, and it says where it came from
    assert rows["drive"]["pass_rates"][0] == first["rows"][0]["pass_rates"][0]
    info = json.loads((work / "results-revised" / "formative" / "drive" / "seed-1" / "run.json").read_text())
    assert info["reused_from"] == "results/formative/drive/seed-1"


@pytest.mark.parametrize("directory", ["results", "results-revised"])
def test_report_files(walk, directory):
    if not available("report"):
        pytest.skip("`curricc report` is not registered in curricdsl.cli yet (another engineer is writing it)")
    work, _ = walk
    page = work / directory / "report" / "report.html"
    assert page.is_file() and (work / directory / "report" / "report.md").is_file()
    html = page.read_text(encoding="utf-8")
    assert "driving (drive)" in html
    if directory == "results-revised":
        assert "drive_early beside drive" in html  # the revision beside its original


# --- docs/cli.md covers the command line ---------------------------------------------------------------------


def _subparsers(parser):
    import argparse

    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices
    return {}


def test_cli_md_documents_every_command_and_flag():
    """Every subcommand (and bench's benchmarks) has a section or row in docs/cli.md, and every long flag of
    every parser is mentioned there."""
    from curricdsl.cli import COMMANDS, build_parser

    text = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    commands = {name: _subparsers(build_parser(name))[name] for name in COMMANDS}  # each one built whole
    missing = []
    for name, parser in commands.items():
        if f"## curricc {name}\n" not in text:
            missing.append(f"section `## curricc {name}`")
        parsers = {name: parser, **{f"{name} {b}": p for b, p in _subparsers(parser).items()}}
        for label, p in parsers.items():
            if label != name and f"| `{label.split()[1]}` |" not in text:
                missing.append(f"row for `curricc {label}`")
            for action in p._actions:
                for flag in action.option_strings:
                    if flag.startswith("--") and flag != "--help" and flag not in text:
                        missing.append(f"`{flag}` of `curricc {label}`")
    assert not missing, "docs/cli.md lacks: " + ", ".join(missing)
