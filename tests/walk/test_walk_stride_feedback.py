"""Stride feedback (naokit.walk.stride_feedback): the law against analytic truth, and on the
MuJoCo NAO (slow) the walked speed against the simulator's ground truth."""

import math

import numpy as np
import pytest

from naokit.walk.footsteps import Pose2D
from naokit.walk.params import WalkParams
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
    """Tuning seed 3001 (realistic robot), the plan's swing (`swingSpeedLimit = 0`, where the
    overshoot was found): the fixed stride scale alone walks ~+15 % too fast (ground truth); with
    the feedback the error is a few per cent (what is left is mostly the leg odometry's own
    under-reading). The default engine (swing timing + feedback) stays within the same bound (its
    legs overshoot less: without the feedback it walked only ~+4 % fast on this seed)."""
    from naokit.sim.realism import Realism, use
    from naokit.walk.params import WalkParams
    from naokit.walk.run import walk_with_request

    plan_swing = WalkParams()
    plan_swing.gait.swingSpeedLimit = 0.0
    off = WalkParams()
    off.gait.swingSpeedLimit = 0.0
    off.gait.strideFeedback = False
    with use(Realism.realistic()):
        without = walk_with_request(0.35, 0.0, 0.0, 20.0, seed=3001, params=off, settle_s=6.0)
        with_fb = walk_with_request(0.35, 0.0, 0.0, 20.0, seed=3001, params=plan_swing, settle_s=6.0)
        default = walk_with_request(0.35, 0.0, 0.0, 20.0, seed=3001, settle_s=6.0)
    assert not without.fell and not with_fb.fell and not default.fell
    assert without.speed_error_pct > 10.0
    assert abs(with_fb.speed_error_pct) < 6.0
    assert abs(default.speed_error_pct) < 6.0


# ---- the stride gain in the gait's two frames (command frame = where the feet should land) --

def _standing_gait():
    from naokit.walk.footsteps import LEFT, RIGHT, Pose2D
    from naokit.walk.gait import Gait

    p = WalkParams()
    half = p.report.footYDistance / 2
    return Gait(p, 0.01, {LEFT: Pose2D(0, half, 0), RIGHT: Pose2D(0, -half, 0)}, np.zeros(2))


def _speed_walk_then_stop(gain):
    from naokit.walk.gait import run_gait

    g = _standing_gait()
    g.stride_gain = gain  # as the engine's stride feedback leaves it after a speed walk
    g.set_speed(0.2, 0.0, 0.0)
    run_gait(g, 300)
    g.set_speed(0.0, 0.0, 0.0)
    run_gait(g, 300)
    assert g.standing
    return g


def test_speed_steps_land_in_the_command_frame_whatever_the_stride_gain():
    """The stride gain shortens what the legs are told (plan frame) so that the feet land where
    the speed asks; the command frame (where they are meant to land) must not move with it."""
    from naokit.walk.footsteps import LEFT, RIGHT

    g1, g9 = _speed_walk_then_stop(1.0), _speed_walk_then_stop(0.9)
    for side in (LEFT, RIGHT):
        c1, c9 = g1.command_feet[side], g9.command_feet[side]
        assert (c9.x, c9.y, c9.theta) == pytest.approx((c1.x, c1.y, c1.theta), abs=1e-9)
    # the plan frame walked 0.9 x as far forward (every forward step 0.9 x as long)
    assert g9.feet[LEFT].x == pytest.approx(0.9 * g1.feet[LEFT].x, rel=1e-9)
    assert g1.feet[LEFT].x > 0.2


def test_queued_footsteps_after_a_speed_walk_take_the_stride_gain():
    """Queued forward steps of d from the stance foot after a speed walk that left the stride gain
    at k: the legs are told k x strideScaleX x (d - queuedStrideOffsetX) / queuedStrideGainX per
    step (analytic), and the command frame ends exactly on the commanded poses, also when the gain
    changes while the queue is walked (the queued steps keep the gain they were queued with)."""
    from naokit.walk.footsteps import LEFT, RIGHT, Footstep, Pose2D

    k, d = 0.85, 0.06
    g = _speed_walk_then_stop(k)
    gp, fy = g.params.gait, g.params.report.footYDistance
    b = g.body_pose()
    assert b.theta == pytest.approx(0.0, abs=1e-12)
    steps = [Footstep(LEFT if i % 2 == 0 else RIGHT, b.compose(Pose2D((i + 1) * d, fy / 2 if i % 2 == 0 else -fy / 2, 0.0)))
             for i in range(6)]  # each d ahead of its stance foot (the feet start side by side)
    steps.append(Footstep(LEFT, steps[-1].pose.compose(Pose2D(0.0, fy, 0.0))))  # close the feet
    right_plan0, right_cmd0 = g.feet[RIGHT].x, g.command_feet[RIGHT].x
    g.enqueue(steps)
    changed, n0 = False, g.steps_taken
    for _ in range(600):
        g.tick()
        if g.steps_taken == n0 + 2 and not changed:
            g.stride_gain, changed = 1.0, True  # the gain changes while the queue is walked
        if g.standing:
            break
    assert changed and g.standing and not g.queue
    for s in steps[-2:]:
        c = g.command_feet[s.side]
        assert (c.x, c.y, c.theta) == pytest.approx((s.pose.x, s.pose.y, s.pose.theta), abs=1e-9)
    planned = k * gp.strideScaleX * (d - gp.queuedStrideOffsetX) / gp.queuedStrideGainX
    assert g.command_feet[RIGHT].x - right_cmd0 == pytest.approx(6 * d, abs=1e-9)
    assert g.feet[RIGHT].x - right_plan0 == pytest.approx(6 * planned, abs=1e-9)
    assert g.feet[LEFT].x == pytest.approx(g.feet[RIGHT].x, abs=1e-12)
