"""Stride feedback (naokit.walk.stride_feedback): the law against analytic truth, and on the
MuJoCo NAO (slow) the walked speed against the simulator's ground truth."""

import math

import pytest

from naokit.walk.footsteps import Pose2D
from naokit.walk.stride_feedback import StrideFeedback

T = 0.22  # step duration [s]


def _walk(fb: StrideFeedback, overshoot: float, steps: int, v: float = 0.35, theta: float = 0.4,
          disturbed=lambda i: False) -> list[float]:
    """A robot whose legs walk `overshoot` x the planned step (planned = k x v x T) along a
    heading `theta` of the odometry frame; returns k after every step."""
    x = y = 0.0
    ks = []
    for i in range(steps):
        k = fb.on_step(Pose2D(x, y, theta), v, T, disturbed(i))
        d = overshoot * k * v * T
        x, y = x + d * math.cos(theta), y + d * math.sin(theta)
        ks.append(k)
    return ks


def test_gain_one_removes_a_constant_overshoot_in_one_window():
    fb = StrideFeedback(window=6, gain=1.0)
    ks = _walk(fb, 1.15, 7)
    assert ks[:6] == [1.0] * 6  # no update before the first full window
    assert ks[6] == pytest.approx(1 / 1.15)
    assert fb.history == [pytest.approx(1.15)]


@pytest.mark.parametrize("overshoot", [1.08, 1.19, 0.93])
def test_half_gain_converges_geometrically_to_the_inverse_overshoot(overshoot):
    fb = StrideFeedback(window=6, gain=0.5, k_max=1.15)
    ks = _walk(fb, overshoot, 6 * 12 + 1)
    # in log space the error halves every window: after 12 windows |log(k r)| = |log r| / 2**12
    assert math.log(ks[-1] * overshoot) == pytest.approx(0.0, abs=abs(math.log(overshoot)) / 2 ** 11)
    assert fb.updates == 12


def test_the_gain_is_clipped_and_by_default_never_lengthens_the_steps():
    fb = StrideFeedback(window=2, gain=1.0, k_min=0.7)
    ks = _walk(fb, 2.0, 20)
    assert min(ks) == pytest.approx(0.7)
    fb = StrideFeedback(window=2, gain=1.0)  # legs that under-step: k would be 1 / 0.9
    assert max(_walk(fb, 0.9, 20)) == 1.0 and fb.updates > 0


def test_disturbed_steps_speed_changes_and_slow_walking_do_not_count():
    fb = StrideFeedback(window=6, gain=1.0)
    _walk(fb, 1.2, 40, disturbed=lambda i: i % 5 == 0)  # never 6 undisturbed steps in a row
    assert fb.updates == 0 and fb.k == 1.0
    fb = StrideFeedback(window=6, gain=1.0)
    _walk(fb, 1.2, 40, v=0.05)  # below min_speed
    assert fb.updates == 0
    fb = StrideFeedback(window=6, gain=1.0)
    x, v = 0.0, 0.1
    for _ in range(30):  # accelerating: the speed of every step differs
        fb.on_step(Pose2D(x, 0.0, 0.0), v, T, False)
        x += 1.2 * v * T
        v += 0.01
    assert fb.updates == 0


@pytest.mark.slow
def test_on_the_simulator_the_feedback_removes_most_of_the_overshoot_at_350_mm_s():
    """Tuning seed 3001 (realistic robot): the fixed stride scale alone walks ~+15 % too fast
    (ground truth); with the feedback the error is a few per cent (what is left is mostly the
    leg odometry's own under-reading)."""
    from naokit.sim.realism import Realism, use
    from naokit.walk.params import WalkParams
    from naokit.walk.run import walk_with_request

    off = WalkParams()
    off.gait.strideFeedback = False
    with use(Realism.realistic()):
        without = walk_with_request(0.35, 0.0, 0.0, 20.0, seed=3001, params=off, settle_s=6.0)
        with_fb = walk_with_request(0.35, 0.0, 0.0, 20.0, seed=3001, settle_s=6.0)
    assert not without.fell and not with_fb.fell
    assert without.speed_error_pct > 10.0
    assert abs(with_fb.speed_error_pct) < 6.0
