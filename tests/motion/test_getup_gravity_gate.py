"""The squat's gate on the accelerometer's gravity direction (`naokit.motion.keyframes.GravityPitch`,
`KeyFrame.accel_gate`) against MuJoCo's true torso pitch: during a real front get-up (tuning seed 515, on
which the filtered IMU angle lags the rock back by tens of degrees) the gravity pitch follows the true pitch
closely whenever it is trusted, far closer than the IMU angle, and the squat goes on only once the torso
really is up; a standing robot reads its true pitch; a hard shove is not trusted."""

import math

import numpy as np
import pytest

from naokit.motion.getup import SQUAT_PITCH
from naokit.motion.keyframes import GravityPitch
from naokit.robot.postures import posture
from naokit.sim import Faults, SimRobot
from naokit.sim.getup import run_trial
from naokit.sim.realism import Realism


def _true_pitch(robot) -> float:
    up = robot.true_pose_torso_to_world()[:3, :3].T @ np.array([0.0, 0.0, 1.0])
    return math.atan2(-up[0], math.hypot(up[1], up[2]))


def test_gravity_pitch_follows_the_true_pitch_in_the_rock_back_where_the_imu_angle_lags():
    rows, ends, squat = [], [], {}

    def watch(robot, getup):
        p = getup.player
        if p is None or getup.side != "front":
            return
        if p.current == "squat, arms push":
            g = p.gravity.pitch()
            rows.append((g, _true_pitch(robot), float(robot.imu().angle_y)))
            squat[p] = squat.get(p, 0) + 1
        elif p.current == "sit wide" and p in squat and p not in [e[0] for e in ends]:
            f = p.frames[p.index - 1]
            opened = squat[p] * robot.dt < f.duration + f.max_hold - 0.05  # the gate opened before its hold ran out
            ends.append((p, math.degrees(_true_pitch(robot)), opened))

    run_trial("front", 515, Realism("realistic"), on_cycle=watch)
    trusted = [(g, t) for g, t, _ in rows if g is not None]
    assert len(trusted) > 0.4 * len(rows) > 10
    grav_err = np.degrees([abs(g - t) for g, t in trusted])
    imu_err = np.degrees([abs(a - t) for _, t, a in rows])
    assert np.median(grav_err) < 12.0 and grav_err.max() < 30.0
    assert imu_err.max() > 30.0 and np.median(grav_err) < 0.5 * np.median(imu_err)
    # every squat whose gate opened went on with the torso within 10 deg of the gate's pitch (MuJoCo's truth)
    assert any(o for _, _, o in ends)
    assert all(t < math.degrees(SQUAT_PITCH) + 10.0 for _, t, o in ends if o)


def test_gravity_pitch_reads_a_still_robots_pitch_and_distrusts_a_shove():
    r = SimRobot(faults=Faults.none(), seed=3, pose=(-2.0, 0.0, 0.0), realism=Realism("ideal"))
    stand = posture("walkingStand")
    q = stand.angles.copy()
    r.command(q, stand.stiffness)
    r.step(100)
    g = GravityPitch()
    for _ in range(10):
        r.step()
        g.update(r.imu().accel)
    assert math.degrees(g.pitch()) == pytest.approx(math.degrees(_true_pitch(r)), abs=1.5)
    # the same robot's readings with the torso shoved forwards at 0.8 g: not gravity alone, so not trusted
    shoved = GravityPitch()
    for _ in range(5):
        shoved.update(np.asarray(r.imu().accel) + np.array([0.8 * 9.81, 0.0, 0.0]))
    assert shoved.pitch() is None


@pytest.mark.slow
def test_front_getup_on_a_tuning_seed_that_fell_forwards_out_of_the_squat_stands_on_both_feet():
    """Tuning seed 501 (realistic): with the IMU-angle gate and knees at 100 deg this robot fell forwards out of
    the squat on all three attempts (torso stuck at ~60 deg, hips and ankles at their torque limits). Now it
    stands: torso upright by MuJoCo's truth and by the IMU, both soles loaded (FSRs from MuJoCo's sole contacts),
    and in a squat the true torso pitch came below 45 deg (up over the feet)."""
    seen, squat_true = {}, []

    def watch(robot, getup):
        p = getup.player
        if p is not None and p.current == "squat, arms push":
            squat_true.append(math.degrees(_true_pitch(robot)))
        seen["imu"], seen["fsr"], seen["tilt"] = robot.imu(), robot.fsr(), math.degrees(robot.torso_tilt())

    t = run_trial("front", 501, Realism("realistic"), on_cycle=watch)
    assert t.success and t.detected == "front" and t.attempts <= 3
    assert seen["tilt"] < 15.0 and abs(math.degrees(seen["imu"].angle_y)) < 15.0
    assert float(np.sum(seen["fsr"].left)) > 10.0 and float(np.sum(seen["fsr"].right)) > 10.0
    assert squat_true and min(squat_true) < math.degrees(SQUAT_PITCH) + 10.0  # the torso did come up in a squat
