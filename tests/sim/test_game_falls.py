"""game-falls bench (naokit.sim.game_falls): variants, a tiny real run, the CLI's refusals."""

import pytest

from naokit.cli import main
from naokit.errors import InputError
from naokit.sim.game_falls import CAUSES, bench_game_falls, parse_variant


def test_variants_parse_into_walk_parameters():
    assert parse_variant("smooth") == ("smooth", {})
    assert parse_variant("full/gait.startRampTime=0.6/limits.maxSpeedX=0.35") == (
        "full", {"gait": {"startRampTime": 0.6}, "limits": {"maxSpeedX": 0.35}})


@pytest.mark.parametrize("bad", ["fast", "smooth/gait", "smooth/gait.startRampTime", "smooth/gait.nope=1",
                                 "smooth/gait.startRampTime=x", "smooth/gait.startRampTime=-1"])
def test_bad_variants_are_input_errors(bad):
    with pytest.raises(InputError):
        parse_variant(bad)


def _check(res, variants):
    falls = next(t for t in res["tables"] if t["name"] == "falls")
    assert [r[0] for r in falls["rows"]] == variants and all(r[1] == 1 for r in falls["rows"])
    for g in res["games"]:
        assert sum(g["causes"].values()) == g["falls"] == len(g["falls_at"])
        assert set(g["causes"]) == set(CAUSES) and g["distance_m"] > 0  # the robots walked


def test_two_short_games_one_after_the_other():
    """Two real 1 v 1 games (2 s): tables per variant, every fall attributed."""
    _check(bench_game_falls(["smooth", "full"], [4], players=1, opponents=1, seconds=2.0), ["smooth", "full"])


@pytest.mark.slow
def test_two_short_games_side_by_side_on_their_own_ports():
    """The same on two worker processes at once: each game on its own UDP ports."""
    from naokit.executor import ProcessExecutor

    ex = ProcessExecutor(2)
    try:
        res = bench_game_falls(["smooth", "full"], [4], players=1, opponents=1, seconds=3.0, executor=ex)
    finally:
        ex.close()
    _check(res, ["smooth", "full"])


def test_world_game_options_need_opponents(capsys):
    assert main(["game", "--speed-control", "full"]) == 2
    assert "--speed-control needs --opponents" in capsys.readouterr().err
    assert main(["game", "--opponents", "1", "--speed-control", "bogus"]) == 2
