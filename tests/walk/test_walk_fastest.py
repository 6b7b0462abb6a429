"""Fastest Walk test (HSL 2026): field distance, clipping, bad input, and one full run (slow)."""

import json

import pytest

from naokit.cli import main
from naokit.errors import InputError
from naokit.walk.fastest import FASTEST_SPEED, IDEAL_SPEED, fastest_walk, field_crossing
from naokit.walk.params import WalkParams


def test_hsl2026_small_is_6_m_between_the_touchlines_outer_edges():
    width, finish = field_crossing("hsl2026-small")  # HSL Laws 2026, Law 1: S-Field width 6 m
    assert width == pytest.approx(6.0)
    assert finish == pytest.approx(3.0)


def test_unknown_field_is_an_input_error():
    with pytest.raises(InputError):
        field_crossing("no-such-field")


def test_speed_beyond_the_limit_is_clipped_and_reported_and_an_unfinished_run_has_no_time():
    r = fastest_walk(speed=1.0, seed=3, timeout_s=0.5)
    assert r.clipped and r.requested_mm_s == pytest.approx(WalkParams().limits.maxSpeedX * 1000)
    assert not r.finished and r.time_s is None and r.mean_speed_mm_s is None and not r.fell


def test_cli_rejects_a_bad_timeout(capsys):
    assert main(["walk", "fastest", "--timeout", "-1", "--json"]) == 2  # the option's validator
    assert main(["walk", "fastest", "--field", "no-such-field", "--json"]) == 2


@pytest.mark.slow
def test_fastest_walk_crosses_the_field_without_falling_at_its_request(capsys):
    """The default request (350 mm/s) crosses without a fall, not faster than the request (ground
    truth; the start ramp included; seed 7, not a benchmark seed). Walking the request within 5 %
    is the next test."""
    assert main(["walk", "fastest", "--seed", "7", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert not out["fell"] and out["distance_m"] == pytest.approx(6.0)
    assert out["requested_mm_s"] == pytest.approx(FASTEST_SPEED * 1000)
    assert out["mean_speed_mm_s"] == pytest.approx(6000.0 / out["time_s"])
    assert out["ideal_time_s"] == pytest.approx(6.0 / IDEAL_SPEED)
    assert out["mean_speed_mm_s"] < 1.05 * FASTEST_SPEED * 1000


@pytest.mark.slow
def test_fastest_walk_ideal_robot_walks_its_request(capsys):
    """The default request (350 mm/s) walked within 5 % on the ideal robot (seed 7; the start ramp
    included). An xfail from the swing timing until the speed requests' stride scale was re-fitted
    on the ideal robot (`gait.strideScaleSpeeds` / `strideScaleValues`) and the start ramp shortened
    (`gait.startRampTime` 0.3 s): it crossed at ~321 mm/s before."""
    assert main(["walk", "fastest", "--seed", "7", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert 0.95 * FASTEST_SPEED * 1000 < out["mean_speed_mm_s"] < 1.05 * FASTEST_SPEED * 1000
