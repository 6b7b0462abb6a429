"""Swing timing (naokit.walk.swing_timing): the feasibility law against analytic cases, the
engine's commands against the URDF joint velocity limits on the MuJoCo NAO, and (slow) the
Fastest Walk trip it removes on a tuning seed."""

import numpy as np
import pytest

from naokit.walk.swing_timing import feasible_fraction


def test_feasible_fraction_analytic_cases():
    lim = np.array([1.0, 1.0])
    assert feasible_fraction([0.1, -0.2], [0.3, 0.4], lim) == 1.0  # within the limits: the plan's pace
    assert feasible_fraction([0.0, 0.0], [2.0, 0.5], lim) == pytest.approx(0.5)  # joint 0 at twice its limit
    assert feasible_fraction([0.5, 0.0], [1.0, -4.0], lim) == pytest.approx(0.25)  # joint 1 binds first
    # the body's own motion beyond the limit, the swing brings it back: the largest feasible a
    assert feasible_fraction([1.5], [-1.0], [1.0]) == pytest.approx(1.0)
    assert feasible_fraction([1.5], [-4.0], [1.0]) == pytest.approx(0.625)
    # nothing feasible: the smallest excess (here: not moving the swing at all)
    assert feasible_fraction([2.0], [1.0], [1.0]) == 0.0
    assert feasible_fraction([2.0, 0.0], [-1.0, 0.0], [1.0, 1.0]) == pytest.approx(1.0)


def _walk_commands(limit: float, v: float = 0.35, seconds: float = 3.0):
    """Walk the simulated NAO (ideal profile) and return the engine plus the worst commanded
    swing-leg joint velocity over its URDF limit per joint (single support, after the start)."""
    from naokit.robot.description import load_description
    from naokit.robot.port import JOINT_INDEX
    from naokit.walk import simio
    from naokit.walk.engine import WalkingEngine
    from naokit.walk.params import WalkParams

    p = WalkParams()
    p.gait.swingSpeedLimit = limit
    robot = simio.make_robot(simio.faults_for("zero", 1), (0.0, 0.0, 0.0), seed=1, noise=False)
    eng = WalkingEngine(robot, p)
    eng.start()
    eng.set_speed(v, 0.0, 0.0)
    vmax = load_description().velocities()  # the independent truth: the URDF limits
    prev, worst = eng._q_cmd.copy(), {}
    for k in range(int(seconds / eng.dt)):
        info = eng.cycle()
        assert not info.fallen
        q = eng._q_cmd.copy()
        if info.support is not None and k > 150:
            pre = "R" if info.support == "left" else "L"
            for j in ("HipPitch", "KneePitch", "AnklePitch"):
                i = JOINT_INDEX[pre + j]
                worst[j] = max(worst.get(j, 0.0), abs(q[i] - prev[i]) / eng.dt / vmax[i])
        prev = q
        robot.step()
    return eng, worst


def test_the_swing_legs_commands_stay_within_the_joint_velocity_limits():
    eng, worst = _walk_commands(1.0)
    assert max(worst.values()) <= 1.0 + 1e-9, worst
    assert eng.swing.slowed > 0
    # the foot lands within the double support (0.3 x 0.22 s) on every step
    assert eng.swing.overrun and max(eng.swing.overrun) < 0.3 * eng.params.report.stepDuration
    _, plain = _walk_commands(0.0)  # the plan's swing asks for far more (the cause of the trips)
    assert plain["KneePitch"] > 1.5 and plain["HipPitch"] > 1.3, plain


@pytest.mark.slow
def test_fastest_walk_tuning_seed_6001_trips_without_the_swing_timing_and_not_with_it():
    """Tuning seed 6001 (realistic robot): with the plan's swing the robot trips ~0.6 s after
    reaching 350 mm/s (swing foot toe-down on the floor, then forward over it); with the swing
    timed to the joint limits it crosses the field."""
    from naokit.sim.realism import Realism, use
    from naokit.walk.fastest import fastest_walk
    from naokit.walk.params import WalkParams

    off = WalkParams()
    off.gait.swingSpeedLimit = 0.0
    with use(Realism.realistic()):
        plain = fastest_walk(seed=6001, params=off)
        timed = fastest_walk(seed=6001)
    assert plain.fell
    assert not timed.fell and timed.finished
