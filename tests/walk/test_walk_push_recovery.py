"""Impulse push recovery (`naokit.walk.push_recovery`): the capture-point laws against a
numerically integrated linear inverted pendulum (independent of the closed forms), the
accelerometer push detector against synthetic traces with a known impulse, the gait's capture
step and lift-off delay without a robot, and a frontal push on the MuJoCo NAO (slow)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from naokit.walk.footsteps import LEFT, RIGHT, Pose2D
from naokit.walk.gait import Gait
from naokit.walk.params import WalkParams
from naokit.walk.push_recovery import (
    ImpulseDetector,
    capture_point,
    capture_step,
    omega,
    predict_capture_point,
    steady_offset,
)

H = 0.26
W = omega(H)


def _lipm(x0: float, v0: float, zmp: float, t: float) -> tuple[float, float]:
    """CoM (x, v) after `t` with x'' = omega^2 (x - zmp), integrated numerically (RK45)."""
    sol = solve_ivp(lambda _t, y: [y[1], W * W * (y[0] - zmp)], (0.0, t), [x0, v0], rtol=1e-10, atol=1e-12)
    return float(sol.y[0, -1]), float(sol.y[1, -1])


@pytest.mark.parametrize("x0, v0, zmp, t", [(0.0, 0.3, 0.0, 0.15), (-0.02, -0.1, 0.03, 0.2), (0.05, 0.0, 0.05, 0.3)])
def test_predicted_capture_point_matches_the_integrated_pendulum(x0, v0, zmp, t):
    x, v = _lipm(x0, v0, zmp, t)
    assert predict_capture_point(capture_point(x0, v0, W), zmp, W, t) == pytest.approx(capture_point(x, v, W), abs=1e-7)


def test_a_step_onto_the_capture_point_brings_the_pendulum_to_rest_over_the_foot():
    # pushed backwards mid-swing: CoM 1 cm behind the stance ankle, moving back at 0.1 m/s, 0.12 s to touch-down
    x0, v0, t_rem = -0.01, -0.1, 0.12
    foot = capture_step(capture_point(x0, v0, W), 0.0, t_rem, W, 0.0, 0.22, -0.2, 0.2)
    x, v = _lipm(x0, v0, 0.0, t_rem)  # ZMP at the stance ankle (no sole margins given) until touch-down
    assert foot == pytest.approx(capture_point(x, v, W), abs=1e-7)
    x2, v2 = _lipm(x, v, foot, 3.0)  # then on the new foot: the CoM converges onto it
    assert abs(x2 - foot) < 1e-4 and abs(v2) < 1e-3


def test_steady_offset_gives_periodic_walking_at_the_step_length():
    length, tstep = 0.06, 0.22
    x, v, stance = 0.0, 0.2, 0.0  # any start: the placement law converges onto the periodic gait
    steps = []
    for _ in range(12):
        foot = capture_step(capture_point(x, v, W), stance, tstep, W, length, tstep, -1.0, 1.0)
        x, v = _lipm(x, v, stance, tstep)
        steps.append(foot - stance)
        stance = foot
    assert steps[-1] == pytest.approx(length, abs=1e-4)
    assert steady_offset(0.0, tstep, W) == 0.0


def test_capture_step_uses_the_sole_before_it_steps_and_clips_to_the_reach():
    # a capture point over the sole does not diverge (the ankle holds the ZMP under it)
    assert capture_step(-0.02, 0.0, 0.2, W, 0.0, 0.22, -0.08, 0.1, zmp_back=0.04, zmp_front=0.07) == pytest.approx(-0.02)
    # 1 cm beyond the heel: it grows from the heel as e^(omega t)
    got = capture_step(-0.05, 0.0, 0.2, W, 0.0, 0.22, -0.5, 0.5, zmp_back=0.04, zmp_front=0.07)
    assert got == pytest.approx(-0.04 - 0.01 * math.exp(W * 0.2))
    assert capture_step(-0.3, 0.0, 0.2, W, 0.0, 0.22, -0.08, 0.1) == -0.08
    assert capture_step(0.3, 0.0, 0.2, W, 0.0, 0.22, -0.08, 0.1) == 0.1


def _walking_acc(t: np.ndarray, amp: float = 1.4) -> np.ndarray:
    """The torso's own acceleration against its mean while walking: one swing per step (0.22 s)."""
    return amp * np.sin(2 * math.pi * t / 0.22)


def test_detector_measures_the_impulse_of_a_push_and_ignores_walking():
    dt = 0.01
    t = np.arange(0.0, 3.0, dt)
    acc = _walking_acc(t)
    det = ImpulseDetector(start=2.5, end=1.0, min_dv=0.15)
    assert sum(det.update(a, dt) for a in acc) == 0.0 and det.pushes == 0
    # a 20 N / 0.1 s push on 5.3 kg from the front, on top of the walking: dv = -2 N s / 5.3 kg
    push = np.where((t >= 1.5) & (t < 1.6), -20.0 / 5.3, 0.0)
    det = ImpulseDetector(start=2.5, end=1.0, min_dv=0.15)
    total = sum(det.update(a, dt) for a in acc + push)
    assert det.pushes == 1
    assert total == pytest.approx(-2.0 / 5.3, rel=0.25)  # the walking's own part inside the window
    # from behind: not a backward push, nor is its rebound (an equal deceleration right after it)
    rebound = np.where((t >= 1.5) & (t < 1.6), 3.8, 0.0) + np.where((t >= 1.65) & (t < 1.75), -3.8, 0.0)
    det = ImpulseDetector(start=2.5, end=1.0, min_dv=0.15)
    assert sum(det.update(a, dt) for a in rebound) == 0.0 and det.pushes == 0
    assert det.update(float("nan"), dt) == 0.0


def test_a_forward_push_below_the_start_threshold_still_blocks_its_rebound():
    """A push from behind that the legs partly resist (2.3 m/s^2 for 0.1 s: below the 2.5 m/s^2
    start, 0.23 m/s of forward velocity change), then the body's catch on the next step (an equal
    deceleration 0.05 s later, as traced on the MuJoCo NAO): with `forward_dv` the forward window
    starts the refractory time and the catch is not taken for a frontal push; without it it is."""
    dt = 0.01
    t = np.arange(0.0, 3.0, dt)
    acc = np.where((t >= 1.5) & (t < 1.6), 2.3, 0.0) + np.where((t >= 1.65) & (t < 1.75), -3.2, 0.0)
    old = ImpulseDetector(start=2.5, end=1.0, min_dv=0.15)
    assert sum(old.update(a, dt) for a in acc) < 0 and old.pushes == 1
    new = ImpulseDetector(start=2.5, end=1.0, min_dv=0.15, forward_dv=0.15)
    assert sum(new.update(a, dt) for a in acc) == 0.0 and new.pushes == 0
    # the walking's own forward half-swings never reach it: a real frontal push is still measured
    push = np.where((t >= 1.5) & (t < 1.6), -20.0 / 5.3, 0.0)
    det = ImpulseDetector(start=2.5, end=1.0, min_dv=0.15, forward_dv=0.15)
    assert sum(det.update(a, dt) for a in _walking_acc(t) + push) == pytest.approx(-2.0 / 5.3, rel=0.25)
    assert det.pushes == 1


DT = 0.01


def _gait(p: WalkParams) -> Gait:
    half = p.report.footYDistance / 2
    return Gait(p, DT, {LEFT: Pose2D(0, half, 0), RIGHT: Pose2D(0, -half, 0)}, np.zeros(2))


def test_redirected_swing_is_continuous_and_lands_on_the_new_target_behind_the_stance_foot():
    p = WalkParams()
    g = _gait(p)
    g.set_speed(0.3, 0.0, 0.0)
    for _ in range(400):
        fr = g.tick()
        if fr.support == RIGHT and 0.25 < fr.swing_fraction < 0.35 and g.steps_taken > 3:
            break
    cur = g.steps[0]
    target = Pose2D(cur.support.x - 0.07, cur.target.y, cur.target.theta)  # beyond maxStepXBack (6 cm)
    assert g.redirect_swing(target, 0.04)
    nxt = g.tick()
    step = np.linalg.norm(nxt.feet[LEFT][:2] - fr.feet[LEFT][:2])
    assert step < 0.3 * DT + 0.002  # no jump: at most the swing's own speed
    while g.steps[0] is cur and g.t < cur.t_touch:
        last = g.tick()
    assert last.feet[LEFT][:2] == pytest.approx([target.x, target.y], abs=1e-3)


def test_lift_off_delay_moves_the_following_steps_and_the_held_speed():
    p = WalkParams()
    g = _gait(p)
    g.set_speed(0.3, 0.0, 0.0)
    assert not g.delay_lift_off(0.1)  # standing
    for _ in range(400):
        fr = g.tick()
        if fr.support is None and g.steps and g.t >= g.steps[0].t_touch and g.steps_taken > 3:
            break
    times = [x for s in g.steps[1:4] for x in (s.t_lift, s.t_touch, s.t_end)]
    end = g.steps[0].t_end
    assert g.delay_lift_off(0.1)
    assert g.steps[0].t_end == pytest.approx(end + 0.1)
    assert [x for s in g.steps[1:4] for x in (s.t_lift, s.t_touch, s.t_end)] == pytest.approx([x + 0.1 for x in times])
    v = g.speed.vx
    g.reduce_speed(0.2)
    assert g.speed.vx == pytest.approx(max(0.0, v - 0.2))


@pytest.mark.slow
def test_frontal_push_at_300_is_survived_with_the_impulse_recovery_and_not_without():
    """20 N / 0.1 s from the front on the MuJoCo NAO walking 300 mm/s (realistic, tuning robot
    seed 2005 of 2000-2019, push 3.135 s after the request: just before a touch-down)."""
    from naokit.sim.realism import parse, use
    from naokit.walk.run import walk_with_request

    def fell(params):
        with use(parse("realistic")):
            return walk_with_request(0.3, 0.0, 0.0, 6.0, params=params, push_n=20.0, push_at_s=3.135,
                                     push_duration_s=0.1, push_direction=math.pi, seed=2005).fell

    off = WalkParams()
    off.balance.impulseRecovery = False
    assert fell(off)
    assert not fell(WalkParams())
