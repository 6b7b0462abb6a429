"""SpeedShaping (naokit.plan.walkmodel): the world game's speed requests, against closed forms."""

import math

import pytest

from naokit.errors import InputError
from naokit.plan.walkmodel import SpeedShaping, WalkLimits

LIM = WalkLimits(v_forward=0.40, v_backward=0.15, v_side=0.20, v_turn=1.4)


def test_forward_cap_and_unshaped_default():
    assert SpeedShaping(forward=0.35).limits(LIM).v_forward == 0.35
    assert SpeedShaping(forward=0.5).limits(LIM).v_forward == 0.40  # never above the engine's limit
    full = SpeedShaping()
    assert full.limits(LIM) is LIM
    assert full.shape(0.4, 0.1, -1.2, 0.7, LIM) == (0.4, 0.1, -1.2)  # unshaped: the controller's request


@pytest.mark.parametrize("frac", [0.0, 0.3, 0.6, 0.8, 1.0])
def test_turn_coupling_keeps_the_request_on_the_ellipse(frac):
    sh = SpeedShaping(forward=0.35, turn_coupling=True)
    lim = sh.limits(LIM)
    vth = frac * lim.v_turn
    vx, vy, out_th = sh.shape(0.35, 0.0, vth, vth, lim)
    assert out_th == pytest.approx(vth)
    assert vx == pytest.approx(0.35 * math.sqrt(1.0 - frac ** 2), abs=1e-12)  # (vx/0.35)^2 + (vth/1.4)^2 = 1
    slow, *_ = sh.shape(0.1, 0.0, vth, vth, lim)  # inside the ellipse: unchanged
    assert slow == pytest.approx(min(0.1, 0.35 * math.sqrt(1.0 - frac ** 2)))
    back, *_ = sh.shape(-0.1, 0.0, lim.v_turn, lim.v_turn, lim)
    assert back == -0.1  # walking backwards is left alone


def test_turn_filter_is_a_first_order_lag():
    sh = SpeedShaping(turn_filter=0.3)
    prev = 0.0
    for k in range(1, 6):  # a step from 0 to 1 rad/s: 1 - 0.7^k after k frames
        *_, prev = sh.shape(0.2, 0.0, 1.0, prev, LIM)
        assert prev == pytest.approx(1.0 - 0.7 ** k)
    *_, flip = SpeedShaping(turn_filter=0.3).shape(0.3, 0.0, -0.3, 0.3, LIM)  # a swing +0.3 -> -0.3
    assert flip == pytest.approx(0.12)


@pytest.mark.parametrize("kw", [{"forward": 0.0}, {"forward": -0.1}, {"forward": float("nan")},
                                {"turn_filter": 0.0}, {"turn_filter": 1.5}, {"turn_filter": float("inf")}])
def test_bad_shaping_is_an_input_error(kw):
    with pytest.raises(InputError):
        SpeedShaping(**kw)
