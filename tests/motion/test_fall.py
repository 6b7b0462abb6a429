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
