"""Gait generator (footsteps, phases, ZMP reference, CoM) without a robot."""

import math

import numpy as np
import pytest
from scipy.spatial import Delaunay

from naokit.walk.footsteps import (
    LEFT,
    RIGHT,
    Footstep,
    InfeasibleFootstep,
    Pose2D,
    check_footstep,
    stride_scale_x,
)
from naokit.walk.gait import Gait, run_gait
from naokit.walk.lipm import GRAVITY
from naokit.walk.params import WalkParams

DT = 0.01
# conservative sole rectangle of the left foot in its ankle frame [m] (inside the FSRs)
FOOT_LEFT = np.array([[-0.030, -0.023], [0.070, -0.023], [0.070, 0.030], [-0.030, 0.030]])


def foot_corners(side, pose):
    rect = FOOT_LEFT.copy()
    if side == RIGHT:
        rect[:, 1] *= -1
    c, s = math.cos(pose[3]), math.sin(pose[3])
    return np.column_stack([pose[0] + c * rect[:, 0] - s * rect[:, 1], pose[1] + s * rect[:, 0] + c * rect[:, 1]])


def standing_gait(params=None):
    p = params or WalkParams()
    half = p.report.footYDistance / 2
    return Gait(p, DT, {LEFT: Pose2D(0, half, 0), RIGHT: Pose2D(0, -half, 0)}, np.zeros(2))


def test_walk_forward_speed_phases_and_stop():
    g = standing_gait()
    run_gait(g, 20)
    assert g.standing
    g.set_speed(0.2, 0.0, 0.0)
    log = run_gait(g, 600)
    phases = [ph for i, ph in enumerate(log.phase) if i == 0 or ph != log.phase[i - 1]]
    # start ramp onto the right foot, then the report's phase cycle
    assert phases[0] == "doubleSupportRight"
    cycle = ["singleSupportRight", "doubleSupportLeft", "singleSupportLeft", "doubleSupportRight"]
    for i, ph in enumerate(phases[1:13]):
        assert ph == cycle[i % 4]
    com = np.array(log.com)
    # steady state: the body advances 0.2 m/s
    speed = (com[-1, 0] - com[-201, 0]) / 2.0
    assert speed == pytest.approx(0.2 * stride_scale_x(WalkParams(), 0.2), rel=0.03)
    g.set_speed(0, 0, 0)
    log2 = run_gait(g, 300)
    assert log2.phase[-1] == "unlimitedDoubleSupport"
    rel = g.feet[LEFT].relative_to(g.feet[RIGHT])
    assert rel.x == pytest.approx(0.0, abs=1e-9) and rel.y == pytest.approx(0.1, abs=1e-9)
    mid = (g.feet[LEFT].xy() + g.feet[RIGHT].xy()) / 2
    np.testing.assert_allclose(log2.com[-1], mid, atol=2e-3)


def test_zmp_of_generated_com_stays_in_the_support_polygon():
    g = standing_gait()
    g.set_speed(0.25, 0.0, 0.0)
    log = run_gait(g, 500)
    com = np.array(log.com)
    acc = np.diff(com, 2, axis=0) / DT**2
    zmp = com[1:-1] - 0.26 / GRAVITY * acc  # LIPM ZMP from the CoM path itself
    for i in range(80, len(zmp)):
        k = i + 1
        feet = log.feet[k]
        sup = log.support[k]
        if sup is not None:
            hull = foot_corners(sup, feet[sup])
        else:
            hull = np.vstack([foot_corners(LEFT, feet[LEFT]), foot_corners(RIGHT, feet[RIGHT])])
        assert Delaunay(hull).find_simplex(zmp[i]) >= 0, f"ZMP {zmp[i]} outside support at t={log.t[k]:.2f} ({log.phase[k]})"


def test_start_ramp_begins_at_the_com():
    g = standing_gait()
    g.controller.reset(np.array([0.01, 0.004]))
    g.set_speed(0.1, 0, 0)
    log = run_gait(g, 5)
    np.testing.assert_allclose(log.zmp_ref[0], [0.01, 0.004], atol=1e-4)


def test_every_planned_step_is_feasible_and_turning_reaches_the_requested_rate():
    p = WalkParams()
    g = standing_gait(p)
    rate = math.radians(60)
    g.set_speed(0.05, 0.0, rate)
    heading, last = 0.0, g.body_pose().theta
    for _ in range(800):
        g.tick()
        if g.steps:
            s = g.steps[0]
            assert check_footstep(Footstep(s.swing, s.target), s.support, p) is None
        th = g.body_pose().theta
        heading += (th - last + math.pi) % (2 * math.pi) - math.pi
        last = th
    assert not g.request.clipped
    # 8 s requested; start ramp 0.6 s, acceleration ~0.35 s, one step of latency
    expected = rate * (8.0 - 0.6 - 0.35 - 0.25)
    assert heading == pytest.approx(expected, rel=0.1)


def test_sideways_walk_moves_left_without_crossing():
    p = WalkParams()
    g = standing_gait(p)
    g.set_speed(0.0, 0.1, 0.0)
    for _ in range(600):
        g.tick()
        rel = g.feet[LEFT].relative_to(g.feet[RIGHT])
        assert rel.y >= p.limits.minFootSeparation - 1e-9
    y = g.body_pose().y
    assert 0.4 < y < 0.6  # ~6 s at 0.1 m/s minus start-up


def test_sideways_trailing_step_is_planned_to_its_inward_scale():
    """A sideways walk's trailing (inward) step from feet S apart lands footYDistance +
    (1 - strideScaleYInward) (S - footYDistance) from the stance foot (analytic); the leading step
    is the request's (2 vy T wider than footYDistance), and 1.0 closes to footYDistance exactly."""
    from naokit.walk.footsteps import SpeedState, next_step_from_speed

    for s_in in (1.0, 0.89, 0.7):
        p = WalkParams()
        p.gait.strideScaleYInward = s_in
        fy, t, vy = p.report.footYDistance, p.report.stepDuration, 0.133
        feet = {RIGHT: Pose2D(0.0, 0.0, 0.0), LEFT: Pose2D(0.0, fy, 0.0)}
        lead = next_step_from_speed(LEFT, feet, SpeedState(vy=vy), p)  # moving left: the left foot leads
        assert lead.pose.relative_to(feet[RIGHT]).y == pytest.approx(fy + 2 * vy * t, abs=1e-12)
        feet[LEFT] = lead.pose
        trail = next_step_from_speed(RIGHT, feet, SpeedState(vy=vy), p)
        sep = feet[LEFT].relative_to(trail.pose).y
        assert sep == pytest.approx(fy + (1.0 - s_in) * 2 * vy * t, abs=1e-12)
        assert trail.pose.relative_to(feet[LEFT]).x == pytest.approx(0.0, abs=1e-12)


def test_speed_request_is_clipped_and_reported():
    g = standing_gait()
    r = g.set_speed(1.0, 0.0, 5.0)
    assert r.clipped
    assert r.vx == pytest.approx(WalkParams().limits.maxSpeedX)
    assert r.vtheta == pytest.approx(WalkParams().limits.maxSpeedTheta)
    assert not g.set_speed(0.1, 0.0, 0.0).clipped


def test_queued_footsteps_are_walked_and_infeasible_ones_rejected():
    g = standing_gait()
    with pytest.raises(InfeasibleFootstep, match="forward of the stance foot"):
        g.enqueue([Footstep(LEFT, Pose2D(0.30, 0.05, 0.0))])
    with pytest.raises(InfeasibleFootstep, match="collide or cross"):
        g.enqueue([Footstep(LEFT, Pose2D(0.05, -0.02, 0.0))])
    with pytest.raises(InfeasibleFootstep, match="alternate"):
        g.enqueue([Footstep(LEFT, Pose2D(0.05, 0.05, 0)), Footstep(LEFT, Pose2D(0.1, 0.05, 0))])
    assert not g.queue
    steps = [Footstep(LEFT, Pose2D(0.05, 0.05, 0)), Footstep(RIGHT, Pose2D(0.10, -0.05, 0)),
             Footstep(LEFT, Pose2D(0.15, 0.05, 0.1))]
    steps.append(Footstep(RIGHT, steps[-1].pose.compose(Pose2D(0.0, -0.1, 0.0))))
    g.enqueue(steps)
    run_gait(g, 400)
    assert g.standing
    for s in steps[-2:]:  # the commanded poses, in the command frame
        c = g.command_feet[s.side]
        assert (c.x, c.y, c.theta) == pytest.approx((s.pose.x, s.pose.y, s.pose.theta), abs=1e-12)
    # the legs were told shorter forward steps (stride compensation): three 5 cm forward steps
    # (each from the stance foot) planned as strideScaleX x (0.05 - offset) / gain, the sideways
    # parts and the closing step unchanged
    gp = g.params.gait
    k = gp.strideScaleX
    assert k < 1.0
    planned = k * (0.05 - gp.queuedStrideOffsetX) / gp.queuedStrideGainX
    assert planned < 0.05
    assert g.feet[LEFT].x == pytest.approx(0.15 - 3 * (0.05 - planned), abs=1e-12)
    assert g.feet[LEFT].y == pytest.approx(0.05, abs=1e-12)
    rel = g.feet[RIGHT].relative_to(g.feet[LEFT])
    assert (rel.x, rel.y, rel.theta) == pytest.approx((0.0, -0.1, 0.0), abs=1e-12)
    assert g.steps_taken == 4


def test_pose_after_step_preview_is_ahead_while_walking():
    g = standing_gait()
    g.set_speed(0.2, 0, 0)
    run_gait(g, 200)
    assert g.pose_after_step_preview().x > g.body_pose().x + 0.02


def _tick_until_single_support(g, support):
    for _ in range(400):
        fr = g.tick()
        if fr.support == support and 0.2 < fr.swing_fraction < 0.4:
            return fr
    raise AssertionError("no single support found")


def test_step_adjustment_moves_the_swing_foot_smoothly_on_the_falling_side():
    g = standing_gait()
    g.set_speed(0.15, 0.0, 0.0)
    fr = _tick_until_single_support(g, RIGHT)  # left foot swinging
    before = fr.feet[LEFT].copy()
    target_y = g.steps[0].target.y
    applied = g.adjust_steps(np.array([0.0, 0.03]))  # body falls to the left: step out left
    np.testing.assert_allclose(applied, [0.0, 0.03])
    assert g.steps[0].target.y == pytest.approx(target_y + 0.03)
    after = g.tick().feet[LEFT]
    assert np.linalg.norm(after[:2] - before[:2]) < 0.01  # no jump, it blends in
    for _ in range(60):
        g.tick()
    assert g.feet[LEFT].y == pytest.approx(target_y + 0.03)


def test_step_adjustment_on_the_stance_side_moves_the_next_step():
    g = standing_gait()
    g.set_speed(0.15, 0.0, 0.0)
    _tick_until_single_support(g, LEFT)  # right foot swinging, body falls to the left
    right_target = g.steps[0].target
    g.adjust_steps(np.array([0.0, 0.03]))
    assert g.steps[0].target.y == pytest.approx(right_target.y)  # cannot cross over
    g.tick()
    nxt = g.steps[1]
    assert nxt.swing == LEFT
    rel = nxt.target.relative_to(g.steps[0].target)
    assert rel.y == pytest.approx(WalkParams().report.footYDistance + 0.03, abs=1e-6)


def test_halt_stops_within_the_current_step_and_the_feet_come_together():
    p = WalkParams()
    g, ramp = standing_gait(p), standing_gait(p)
    for gg in (g, ramp):
        run_gait(gg, 20)
        gg.set_speed(0.3, 0.0, 0.0)
        run_gait(gg, 300)
    g.halt()
    ramp.set_speed(0.0, 0.0, 0.0)  # the ordinary stop decelerates at maxAccX
    assert g.speed.is_zero() and not g.queue
    def plan_x(gg):  # the body in the plan frame (what the legs are told)
        return 0.5 * (gg.feet[LEFT].x + gg.feet[RIGHT].x)

    x0 = plan_x(g)
    run_gait(g, 300)
    run_gait(ramp, 300)
    assert g.standing and ramp.standing
    # after the current step (<= 0.066 m advance) only closing steps: the body moves at most
    # one step (as planned at 0.3 m/s: stride_scale_x) plus half a closing step; the ramped stop walks further
    halt_dist = plan_x(g) - x0
    assert halt_dist < 0.3 * p.report.stepDuration * stride_scale_x(p, 0.3) * 1.5 + 1e-9
    assert plan_x(ramp) - x0 > halt_dist


def test_stride_scale_is_piecewise_linear_in_the_walked_speed_and_constant_beyond_the_table():
    """`stride_scale_x` against the table by hand: the value at each knot, the mean of two knots
    half way between them, the end values beyond the ends, `strideScaleX` without a table."""
    p = WalkParams()
    p.gait.strideScaleSpeeds, p.gait.strideScaleValues = [0.1, 0.2, 0.4], [0.8, 0.9, 1.2]
    assert [stride_scale_x(p, v) for v in (0.1, 0.2, 0.4)] == pytest.approx([0.8, 0.9, 1.2])
    assert stride_scale_x(p, 0.15) == pytest.approx(0.85) and stride_scale_x(p, 0.3) == pytest.approx(1.05)
    assert stride_scale_x(p, 0.0) == pytest.approx(0.8) and stride_scale_x(p, 0.5) == pytest.approx(1.2)
    p.gait.strideScaleSpeeds, p.gait.strideScaleValues = [], []
    assert stride_scale_x(p, 0.3) == p.gait.strideScaleX
