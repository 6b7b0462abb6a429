"""Fall detection and the safe fall (naokit.motion.fall) against MuJoCo physics: a pushed robot
is detected while it is still falling, its stiffness is lowered before the impact, the fall is
counted once, the robot ends lying; the protective posture keeps the head off the floor when
falling forwards (the unprotected robot hits the floor with its head); a standing robot never
triggers the guard."""

import math

import mujoco
import numpy as np
import pytest

from naokit.motion.fall import IMPACT_STIFFNESS, FallGuard, fall_direction
from naokit.robot.postures import posture
from naokit.sim import Faults, SimRobot


def _push_and_watch(direction: str, guarded: bool, seed: int = 3, seconds: float = 3.0):
    r = SimRobot(faults=Faults.from_seed(seed), seed=seed, pose=(-2.0, 0.0, 0.0))
    stand = posture("walkingStand")
    r.command(stand.angles, stand.stiffness)
    r.step(50)
    ang = {"front": 0.0, "back": math.pi, "left": math.pi / 2, "right": -math.pi / 2}[direction]
    r.push((25.0 * math.cos(ang), 25.0 * math.sin(ang), 0.0), 0.3)
    guard = FallGuard(r)
    m, d = r.model, r.data
    head = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "head")
    out = {"guard": guard, "head_force": 0.0, "ground_at": None, "stiffness_at_ground": None}
    f6 = np.zeros(6)
    for _ in range(int(seconds / r.dt)):
        if guarded:
            guard.cycle()
        r.step()
        if out["ground_at"] is None and r.true_pose_torso_to_world()[2, 3] < 0.12:
            out["ground_at"] = r.time()  # the torso is down: the impact is over
            out["stiffness_at_ground"] = float(r._stiffness.max())
        for i in range(d.ncon):
            c = d.contact[i]
            if head in (c.geom1, c.geom2):
                mujoco.mj_contactForce(m, d, i, f6)
                out["head_force"] = max(out["head_force"], abs(f6[0]))
    return r, out


@pytest.mark.parametrize("direction", ["front", "back", "left"])
def test_a_pushed_robot_is_caught_falling_and_made_soft_before_the_impact(direction):
    r, out = _push_and_watch(direction, guarded=True)
    g = out["guard"]
    assert g.falls == 1  # counted once, although the fall lasts many cycles
    assert g.direction == direction
    assert g.state == "lying"
    assert g.fell_at is not None and out["ground_at"] is not None
    assert g.fell_at < out["ground_at"] - 0.05  # detected while still falling
    assert g.impact_stiffness_at is not None and g.impact_stiffness_at < out["ground_at"]
    assert out["stiffness_at_ground"] == pytest.approx(IMPACT_STIFFNESS)


def test_falling_forwards_the_protected_head_stays_off_the_floor():
    _, bare = _push_and_watch("front", guarded=False)
    _, safe = _push_and_watch("front", guarded=True)
    assert bare["head_force"] > 100.0  # unprotected: the head hits the floor
    assert safe["head_force"] < 0.25 * bare["head_force"]


def test_standing_and_walking_stance_never_trigger_the_guard():
    r = SimRobot(faults=Faults.from_seed(5), seed=5)
    stand = posture("walkingStand")
    guard = FallGuard(r)
    for _ in range(300):
        r.command(stand.angles, stand.stiffness)
        assert not guard.cycle()
        r.step()
    assert guard.falls == 0 and guard.state == "upright"


def test_fall_direction_from_the_imu_angles():
    assert fall_direction(0.0, 0.8) == "front" and fall_direction(0.0, -0.8) == "back"
    assert fall_direction(0.8, 0.1) == "right" and fall_direction(-0.8, 0.1) == "left"


def test_the_gyro_look_ahead_fires_on_a_fast_tip_only():
    from types import SimpleNamespace

    from naokit.motion.fall import FALLING_TILT, PREDICT_RATE, PREDICT_S

    tilt = math.radians(20.0)  # below EARLY_TILT: the previous guard waits
    fast = 4.0  # [rad/s]
    assert fast > PREDICT_RATE and tilt + fast * PREDICT_S > FALLING_TILT  # really beyond the look-ahead threshold
    tipping_back = SimpleNamespace(angle_x=0.0, angle_y=-tilt, gyro=(0.0, -fast, 0.0))
    assert FallGuard.check(tipping_back)
    assert not FallGuard.check(tipping_back, predict_s=0.0)  # the previous guard: tilt thresholds only
    returning = SimpleNamespace(angle_x=0.0, angle_y=-tilt, gyro=(0.0, fast, 0.0))  # swinging back upright
    assert not FallGuard.check(returning)
    # below PREDICT_RATE no look-ahead fires, even with a look-ahead long enough to pass FALLING_TILT
    slow = SimpleNamespace(angle_x=0.0, angle_y=-tilt, gyro=(0.0, -(PREDICT_RATE - 0.1), 0.0))
    assert tilt + (PREDICT_RATE - 0.1) * 0.3 > FALLING_TILT
    assert not FallGuard.check(slow, predict_s=0.3)


def test_a_backward_fall_is_soft_earlier_before_the_first_body_contact_than_with_the_previous_guard():
    # MuJoCo's contacts are the truth: the first floor contact of anything but the feet
    from naokit.sim.getup import fall_trial
    from naokit.sim.realism import Realism

    new = fall_trial("back", True, 3, realism=Realism("realistic"))
    old = fall_trial("back", True, 3, realism=Realism("realistic"), predict_s=0.0)
    assert new.falls_counted == 1 and old.falls_counted == 1
    assert new.detected_before_contact_s > old.detected_before_contact_s
    assert new.soft_before_contact_s > 0.0 and new.soft_before_ground


@pytest.mark.slow
@pytest.mark.parametrize("push_n", [0.0, 15.0])
def test_walking_never_triggers_the_look_ahead(push_n):
    # a normal walk (and one with a push it survives) on the realistic profile: MuJoCo says it did not fall,
    # so any detection would be false
    from naokit.sim.fall_trials import walk_watch_job

    w = walk_watch_job(0.3, 6.0, 7, "realistic", push_n=push_n, push_at_s=3.2, push_dir=math.pi / 2)
    assert not w["fell"]
    assert w["detected_at_s"] is None
