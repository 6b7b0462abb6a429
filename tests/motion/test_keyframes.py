"""Keyframe motions (naokit.motion.keyframes) on the simulated robot: the commanded targets
follow the smooth step between key postures exactly (start from the measured angles, half-way
at half the segment time, the key posture at its end), and the simulated joints follow."""

import numpy as np
import pytest

from naokit.motion.keyframes import KeyFrame, KeyframePlayer, pose, stiffness, total_duration
from naokit.robot.port import JOINT_INDEX
from naokit.sim import Faults, SimRobot


def test_targets_follow_the_smooth_step_and_the_robot_follows_them():
    r = SimRobot(faults=Faults.none(), seed=2)
    q0 = r.joint_angles()
    a = pose((30, 0), (60, 20, -90, -40, 0, 0), (0, 0, -30, 60, -30, 0))
    b = pose((-30, 10), (90, 10, -90, -10, 0, 0), (0, 0, -20, 40, -20, 0))
    frames = [KeyFrame(0.4, a, stiffness(1.0, 0.8)), KeyFrame(0.6, b, stiffness(1.0, 0.8))]
    player = KeyframePlayer(r, frames)
    cmds = []
    while player.cycle():
        cmds.append(r._command.copy())
        r.step()
    assert total_duration(frames) == pytest.approx(1.0)
    assert len(cmds) == 100  # 1.0 s at 10 ms
    hy = JOINT_INDEX["HeadYaw"]
    assert cmds[19][hy] == pytest.approx(0.5 * (q0[hy] + a[hy]), abs=1e-9)  # half-way at 0.2 s
    assert cmds[39][hy] == pytest.approx(a[hy], abs=1e-9)
    assert cmds[69][hy] == pytest.approx(0.5 * (a[hy] + b[hy]), abs=1e-9)
    assert np.allclose(cmds[-1], np.clip(b, *r._desc.limits()), atol=1e-9)
    r.step(50)
    assert abs(r.true_joint_angles()[hy] - b[hy]) < np.radians(2.0)


def test_pose_mirrors_roll_and_yaw_joints():
    q = pose((0, 0), (80, 20, -90, -30, 10, 0), (-10, 5, -30, 60, -30, 4))
    for left, right, sign in (("LShoulderRoll", "RShoulderRoll", -1), ("LElbowYaw", "RElbowYaw", -1),
                              ("LHipRoll", "RHipRoll", -1), ("LKneePitch", "RKneePitch", 1),
                              ("LAnkleRoll", "RAnkleRoll", -1), ("LHipYawPitch", "RHipYawPitch", 1)):
        assert q[JOINT_INDEX[right]] == pytest.approx(sign * q[JOINT_INDEX[left]])


def test_a_start_measured_beyond_a_joint_limit_is_clipped_and_nothing_beyond_is_commanded():
    # the hand rests at 0 (its lower limit); an encoder offset of -0.6 deg makes it read just below
    off = np.zeros(len(JOINT_INDEX))
    off[JOINT_INDEX["LHand"]] = np.radians(-0.6)
    r = SimRobot(faults=Faults(encoder_offsets=off), seed=2)
    lo, hi = r._desc.limits()
    qpos = r.data.qpos.copy()
    qpos[r._qadr[JOINT_INDEX["LHand"]]] = lo[JOINT_INDEX["LHand"]]
    hold = r._command.copy()
    hold[JOINT_INDEX["LHand"]] = lo[JOINT_INDEX["LHand"]]
    r.set_state(qpos, hold)
    r.step(2)
    assert r.joint_angles()[JOINT_INDEX["LHand"]] < lo[JOINT_INDEX["LHand"]]  # the reading is out of range
    a = pose((0, 0), (90, 10, -90, -10, 0, 0.5), (0, 0, -20, 40, -20, 0))
    before = r.clamp_warnings
    player = KeyframePlayer(r, [KeyFrame(0.3, a, stiffness(1.0, 0.8))])
    first = None
    while player.cycle():
        first = r._command.copy() if first is None else first
        r.step()
    assert r.clamp_warnings == before  # no target beyond the limits was sent
    assert first[JOINT_INDEX["LHand"]] == pytest.approx(lo[JOINT_INDEX["LHand"]], abs=1e-3)
