"""An evaluation directory without summary.json: an evaluation interrupted (Ctrl-C) or still running, whose
readers (`report`, `verify`, `bench report`, `evaluate --reuse`) say so and give the command that resumes it,
rather than calling it no evaluation at all.

`evaluate` writes evaluation.json before any run and summary.json after the last, so evaluation.json without
summary.json is an evaluation that has not finished. evaluation.json records the arguments that continue it
(`resume`); a directory of an older version, without them, gets the same command from its curriculum and preset.
"""

from __future__ import annotations

import json
import shlex
from pathlib import Path

from curricdsl.errors import UsageError


def resume_args(path: Path, out: Path, preset: str, runs: int, formative: bool, summative: bool,
                reuse, executor: str, scheduler: str | None, workers: int | None) -> list[str]:
    """The `curricc` arguments that run this evaluation again, so resume it: as asked, with the runs it
    resolved (the same seeds whatever the preset's default becomes)."""
    args = ["evaluate", str(path), "--preset", preset, "--runs", str(runs)]
    if formative != summative:
        args.append("--formative" if formative else "--summative")
    for d in reuse:
        args += ["--reuse", str(d)]
    if executor != "local":
        args += ["--executor", executor] + (["--scheduler", scheduler] if scheduler else [])
    if workers is not None:
        args += ["--workers", str(workers)]
    return args + ["--out", str(out)]


def is_unfinished(directory: Path) -> bool:
    directory = Path(directory)
    return (directory / "evaluation.json").is_file() and not (directory / "summary.json").exists()


def resume_command(directory: Path) -> str:
    """The command that resumes the evaluation in `directory`, its --out as the reader was given it."""
    return "curricc " + " ".join(shlex.quote(a) for a in _resume(Path(directory)))


def _resume(directory: Path) -> list[str]:
    meta = _meta(directory)
    args = meta.get("resume")
    if not (isinstance(args, list) and all(isinstance(a, str) for a in args) and "--out" in args[:-1]):
        curriculum = (meta.get("curriculum") or {}).get("path") or "FILE"
        preset = (meta.get("preset") or {}).get("name") or "quick"
        args = ["evaluate", str(curriculum), "--preset", str(preset), "--out", str(directory)]
    args = list(args)
    args[args.index("--out") + 1] = str(directory)
    return args


def finished_runs(directory: Path) -> int:
    """How many runs of the directory have finished (their run.json says so)."""
    count = 0
    for info in Path(directory).glob("*/*/seed-*/run.json"):
        try:
            count += json.loads(info.read_text(encoding="utf-8")).get("status") == "finished"
        except (OSError, ValueError, AttributeError):
            pass  # a damaged run: the resumed evaluation reports it
    return count


def unfinished(directory: Path, command: str) -> UsageError:
    """The error of `curricc COMMAND DIR` for an unfinished evaluation: what it is, and how to resume it."""
    directory = Path(directory)
    curriculum = _resume(directory)[1]
    # a relative path is the one given where the evaluation was started
    where = f"; run it where the evaluation was started: {curriculum} is not here" if curriculum != "FILE" and \
        not Path(curriculum).is_file() else ""
    return UsageError(f"{directory} holds an unfinished evaluation: no summary.json yet, {finished_runs(directory)} "
                      "run(s) finished (it was interrupted, or is still running)",
                      hint=f"resume it with `{resume_command(directory)}` (it trains only the runs not finished"
                      f"{where}), then `curricc {command} {shlex.quote(str(directory))}`")


def _meta(directory: Path) -> dict:
    try:
        meta = json.loads((directory / "evaluation.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return meta if isinstance(meta, dict) else {}
