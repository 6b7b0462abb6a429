"""Step-timing push recovery (`Gait.touch_down_now`, the engine's early touch-down on a
frontal push), without a robot: analytic footstep geometry, and on the MuJoCo NAO."""

from __future__ import annotations

import math

import numpy as np
import pytest

from naokit.walk.bench import EARLY_TOUCHDOWN_ACCEL
from naokit.walk.footsteps import LEFT, RIGHT, Pose2D
from naokit.walk.gait import Gait
from naokit.walk.params import WalkParams

DT = 0.01


def _gait(p: WalkParams) -> Gait:
    half = p.report.footYDistance / 2
    return Gait(p, DT, {LEFT: Pose2D(0, half, 0), RIGHT: Pose2D(0, -half, 0)}, np.zeros(2))


def _mid_swing(g: Gait, support: str):
    for _ in range(400):
        fr = g.tick()
        if fr.support == support and 0.2 < fr.swing_fraction < 0.4:
            return fr
    raise AssertionError("no single support found")


def test_touch_down_now_lands_the_swing_foot_where_it_is_then_steps_back_and_walks_on():
    p = WalkParams()
    b = p.balance
    g = _gait(p)
    g.set_speed(0.3, 0.0, 0.0)
    fr = _mid_swing(g, RIGHT)  # the left foot is in the air
    where = fr.feet[LEFT].copy()
    assert where[2] > 0.005
    assert g.touch_down_now(b.earlyTouchdownTime)
    assert not g.touch_down_now(b.earlyTouchdownTime)  # once per step
    n = int(round(b.earlyTouchdownTime / DT))
    frames = [g.tick() for _ in range(n + 1)]
    for f in frames:  # straight down: x, y and yaw stay
        np.testing.assert_allclose(f.feet[LEFT][[0, 1, 3]], where[[0, 1, 3]], atol=1e-12)
    assert all(f.feet[LEFT][2] <= where[2] + 1e-12 for f in frames)
    assert frames[-1].support is None and frames[-1].feet[LEFT][2] == 0.0  # on the floor, double support
    # the next `earlyTouchdownHoldSteps` steps go backward: swing foot earlyTouchdownBackSpeed x
    # stepDuration behind its stance foot (no forward stride scaling backwards), then forward again
    back = -b.earlyTouchdownBackSpeed * p.report.stepDuration
    steps = g.steps[1:b.earlyTouchdownHoldSteps + 2]
    rel = [s.target.relative_to(s.support) for s in steps]
    assert [r.x for r in rel[:-1]] == pytest.approx([back] * b.earlyTouchdownHoldSteps, abs=1e-9)
    assert rel[-1].x > 0.0
    assert all(abs(abs(r.y) - p.report.footYDistance) < 1e-9 for r in rel)
    assert g.speed.vx == 0.0


def test_touch_down_now_needs_a_swing_with_time_left():
    g = _gait(WalkParams())
    assert not g.touch_down_now(0.04)  # standing
    g.set_speed(0.3, 0.0, 0.0)
    for _ in range(400):
        fr = g.tick()
        if fr.support is not None and fr.swing_fraction > 0.9:
            break
    assert not g.touch_down_now(0.04)  # lands within 0.04 s anyway


@pytest.mark.slow
def test_frontal_push_survived_with_the_early_touch_down_and_not_without():
    """A 20 N / 0.1 s push on the chest of the MuJoCo NAO walking 300 mm/s (realistic, robot
    seed 301, one of the tuning seeds 301-312), 3.2 s into the walk, with the early touch-down
    of the walk_push variant (off by default; the default impulse recovery is switched off here).
    The push was at 3.4 s before the swing timing and the 0.3 s start ramp, where that scenario no
    longer fell without the variant; 3.2 s was re-found on the same seed (push times 3.1-3.4 s)."""
    from naokit.sim.realism import parse, use
    from naokit.walk.engine import WalkingEngine
    from naokit.walk.simio import make_robot

    def walk(params: WalkParams, push: bool, speed: float = 0.3, seed: int = 301):
        with use(parse("realistic")):
            robot = make_robot(None, (-4.0, 2.0, 0.0), seed=seed)
            eng = WalkingEngine(robot, params)
            eng.start()
            t0 = robot.time()
            eng.set_speed(speed, 0.0, 0.0)
            pushed = not push
            while robot.time() - t0 < 6.0:
                if not pushed and robot.time() - t0 >= 3.2:
                    t = robot.true_pose_torso_to_world()
                    yaw = math.atan2(t[1, 0], t[0, 0]) + math.pi  # from the front
                    robot.push((20.0 * math.cos(yaw), 20.0 * math.sin(yaw), 0.0), 0.1)
                    pushed = True
                info = eng.cycle()
                robot.step()
                if info.fallen or robot.fallen():
                    return True, eng.touchdowns
            return False, eng.touchdowns

    # the engine before the impulse recovery (naokit.walk.push_recovery, default since), with
    # and without this variant
    off = WalkParams()
    off.balance.impulseRecovery = False
    on = off.copy()
    on.balance.earlyTouchdownAccel = EARLY_TOUCHDOWN_ACCEL
    fell, touchdowns = walk(on, push=True)
    assert not fell and touchdowns == 1
    assert walk(off, push=True) == (True, 0)  # without it (and without the impulse recovery) it falls
    assert walk(on, push=False, speed=0.35) == (False, 0)  # no touch-down when undisturbed
