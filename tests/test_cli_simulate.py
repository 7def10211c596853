"""`curricc simulate` refuses, before any episode, what it would otherwise ignore or crash on: a flag of the other
mode (one run or a sweep), a seed past the last one, a fraction outside (0, 1], a world setting out of range."""

from __future__ import annotations

import json
from types import SimpleNamespace

import pytest

from curricdsl.cli import main


@pytest.fixture
def cli(capsys):
    """`curricc ARGS` in this process (what is refused is refused before any episode): status, stdout, stderr."""
    def run(*args):
        try:
            status = main(list(args))
        except SystemExit as stop:
            status = stop.code
        out, err = capsys.readouterr()
        return SimpleNamespace(returncode=status, stdout=out, stderr=err)
    return run


def _refused(res, *words):
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr and "internal error" not in res.stderr
    for word in words:
        assert word in res.stderr, res.stderr


@pytest.mark.parametrize("flag", [["--sheep", "10"], ["--neighbours", "3"], ["--controller", "random"],
                                  ["--slowdown"], ["--json"]])
def test_a_flag_of_one_run_is_refused_in_a_sweep(tmp_path, cli, flag):
    _refused(cli("simulate", "--sweep", str(tmp_path / "sweep"), *flag), f"{flag[0]} does not apply to a sweep")
    assert not (tmp_path / "sweep").exists()


@pytest.mark.parametrize("flag", [["--grid-sheep", "5"], ["--grid-fractions", "0.5"]])
def test_a_flag_of_the_sweep_is_refused_without_one(cli, flag):
    _refused(cli("simulate", *flag), f"{flag[0]} does not apply without --sweep DIR", "hint: add --sweep DIR")


@pytest.mark.parametrize("fraction", ["0", "-0.5", "1.5"])
def test_a_neighbour_fraction_outside_zero_to_one_is_refused(tmp_path, cli, fraction):
    _refused(cli("simulate", "--sweep", str(tmp_path / "sweep"), "--grid-fractions", "0.5", fraction),
             f"--grid-fractions {fraction}: each must be above 0 and at most 1")


@pytest.mark.parametrize("seed, episodes", [("99999999999999999999", "1"), ("2147483648", "2")])
def test_a_seed_whose_last_episode_is_past_the_limit_is_refused(cli, seed, episodes):
    _refused(cli("simulate", "--seed", seed, "--episodes", episodes), "the last episode would have seed",
             "hint: episode k uses seed + k")


def test_the_last_seed_within_the_limit_runs(cli):
    res = cli("simulate", "--seed", "2147483647", "--episodes", "2", "--sheep", "3", "--steps", "5", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["seed"] == 2147483647


@pytest.mark.parametrize("flags, words", [
    (["--sheep", "1001"], "--sheep 1001: must be at most 1000"),
    (["--sheep", "3", "--neighbours", "-1"], "--neighbours -1: must be at least 0"),
    (["--sheep", "3", "--neighbours", "5"], "--neighbours 5 must be below --sheep 3"),
])
def test_a_world_setting_is_refused_in_the_terms_of_its_flag(cli, flags, words):
    res = cli("simulate", *flags)
    _refused(res, words)
    assert "Input should" not in res.stderr and "Value error" not in res.stderr
