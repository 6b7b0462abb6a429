"""Heading hold (naokit.walk.heading_hold): the law against hand-computed rates, and on the
MuJoCo NAO (slow) the walked heading against the simulator's ground truth."""

import math

import pytest

from naokit.walk.footsteps import SpeedRequest
from naokit.walk.heading_hold import HeadingHold

STRAIGHT = SpeedRequest(0.35, 0.0, 0.0)


def test_a_straight_request_holds_the_heading_it_began_with():
    h = HeadingHold(gain=1.5, max_rate=0.3)
    assert h.rate(STRAIGHT, 0.2) == 0.0 and h.ref == 0.2  # the reference is the heading at the start
    assert h.rate(STRAIGHT, 0.25) == pytest.approx(-1.5 * 0.05)
    assert h.rate(STRAIGHT, 0.1) == pytest.approx(1.5 * 0.1)
    assert h.rate(STRAIGHT, 0.2 + 0.5) == pytest.approx(-0.3)  # clipped
    assert h.rate(SpeedRequest(0.0, 0.1, 0.0), 0.2 - 0.5) == pytest.approx(0.3)  # sideways is straight too


def test_the_error_is_wrapped_across_pi():
    h = HeadingHold(gain=1.0, max_rate=1.0)
    h.rate(STRAIGHT, math.pi - 0.05)
    assert h.rate(STRAIGHT, -math.pi + 0.05) == pytest.approx(-0.1)  # 0.1 rad past the reference, not -6.18


def test_turns_stops_and_queued_footsteps_end_the_hold_and_the_next_straight_request_starts_anew():
    h = HeadingHold()
    h.rate(STRAIGHT, 0.3)
    assert h.rate(SpeedRequest(0.3, 0.0, 0.2), 0.4) is None and h.ref is None
    h.rate(STRAIGHT, 0.5)
    assert h.rate(SpeedRequest(0.0, 0.0, 0.0), 0.5) is None and h.ref is None
    h.rate(STRAIGHT, 0.6)
    assert h.rate(STRAIGHT, 0.7, queued=True) is None
    assert h.rate(None, 0.7) is None
    assert h.rate(STRAIGHT, 0.9) == 0.0 and h.ref == 0.9


@pytest.mark.slow
def test_on_the_simulator_the_hold_keeps_a_turning_robot_straight():
    """Tuning seed 3001 (realistic) turns ~1 deg/s on a straight 350 mm/s request (ground truth);
    with the hold its true heading stays within a few degrees of where it started."""
    from naokit.sim.realism import Realism, use
    from naokit.walk import simio
    from naokit.walk.engine import WalkingEngine
    from naokit.walk.params import WalkParams
    from naokit.walk.run import CLEAR_LANE_START

    def turned(hold: bool) -> float:
        p = WalkParams()
        p.balance.headingHold = hold
        with use(Realism.realistic()):
            robot = simio.make_robot(simio.faults_for("zero", 3001), CLEAR_LANE_START, seed=3001)
            eng = WalkingEngine(robot, p)
            eng.start()
            th0 = simio.true_torso_pose(robot)[2]
            eng.set_speed(0.35, 0.0, 0.0)
            for _ in range(int(20.0 / eng.dt)):
                assert not eng.cycle().fallen
                robot.step()
            return math.degrees(math.remainder(simio.true_torso_pose(robot)[2] - th0, 2 * math.pi))

    without, held = turned(False), turned(True)
    assert abs(without) > 8.0
    assert abs(held) < 4.0
