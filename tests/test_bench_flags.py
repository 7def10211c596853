"""A benchmark's counts are refused where argparse reads them, by flag and bound, with exit 2: before, `--steps 0`
or `--repeat 0` ended as an internal error, `--sizes 0` or `--parents 1` in pydantic's text, and `train --runs 0`
projected 0 minutes. In process: argparse refuses before any benchmark runs."""

from __future__ import annotations

import pytest

from curricdsl.bench import BENCHES
from curricdsl.commands.counts import count, max_runs, max_seed, max_sheep
from curricdsl.cli import main

REFUSED = [
    ("sim", "--sizes", "0", "from 1 to 1000"), ("sim", "--sizes", "1001", "from 1 to 1000"),
    ("sim", "--steps", "0", "at least 1"), ("sim", "--episodes", "0", "at least 1"),
    ("pde", "--seeds", "0", "at least 1"), ("pde", "--generations", "0", "at least 1"),
    ("pde", "--parents", "2", "from 3 to 49"), ("pde", "--parents", "50", "from 3 to 49"),
    ("train", "--generations", "0", "at least 1"), ("train", "--runs", "0", "from 1 to 1000"),
    ("train", "--seed", "-3", "from 0 to 2147483648"),
    ("rollout", "--rounds", "0", "at least 1"), ("rollout", "--repeat", "0", "at least 1"),
    ("parse", "--lines", "0", "at least 1"), ("parse", "--repeat", "0", "at least 1"),
    ("reward", "--sheep", "0", "from 1 to 1000"), ("reward", "--steps", "0", "at least 1"),
    ("reward", "--episodes", "0", "at least 1"), ("reward", "--repeat", "0", "at least 1"),
    ("compile", "--repeat", "0", "at least 1"),
    ("gym", "--episodes", "0", "at least 1"), ("gym", "--steps", "0", "at least 1"), ("gym", "--repeat", "0", "at least 1"),
    ("report", "--workers", "0", "at least 1"),
]


def _exit_status(argv) -> int:
    try:
        return main(argv)
    except SystemExit as stop:  # argparse's refusal leaves main by SystemExit
        return stop.code


@pytest.mark.parametrize("bench, flag, value, bound", REFUSED)
def test_a_count_out_of_range_is_refused_by_its_flag(capsys, bench, flag, value, bound):
    extra = ["DIR"] if bench == "report" else []
    assert _exit_status(["bench", bench, *extra, flag, value]) == 2
    err = capsys.readouterr().err
    assert f"argument {flag}" in err and f": must be {bound}, got {value}" in err, err
    assert "Traceback" not in err and "internal error" not in err


def test_every_benchmark_has_its_counts_checked():
    assert {bench for bench, *_ in REFUSED} == set(BENCHES)


def test_a_word_for_a_count_is_refused_in_words(capsys):
    assert _exit_status(["bench", "sim", "--steps", "many"]) == 2
    assert "argument --steps: expected a whole number, got 'many'" in capsys.readouterr().err


def test_the_bounds_are_the_models_own():
    from curricdsl.schema import MAX_RUNS, MAX_SEED
    from sim.settings import WorldSettings

    assert (max_runs(), max_seed()) == (MAX_RUNS, MAX_SEED)
    with pytest.raises(ValueError):
        WorldSettings(N=max_sheep() + 1, n=1)
    assert WorldSettings(N=max_sheep(), n=1).N == max_sheep()


@pytest.mark.parametrize("text, low, high, value", [("1", 1, None, 1), ("7", 0, 7, 7), ("0", 0, lambda: 3, 0)])
def test_a_count_within_its_bounds_is_read(text, low, high, value):
    assert count(low, high)(text) == value
