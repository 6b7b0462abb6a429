"""The back get-up and the closed-loop additions of the key frame player, against MuJoCo physics:
the hip balance feedback rights a forward-leaning torso by the factor 1 / (1 + P) that the
feedback law predicts for legs held still; the pitch gate holds a key posture until the body
has tipped; the back motion really sits the robot up on its arms (the true torso upright, the
hands on the floor) and tips it onto its front; the whole back get-up stands up on a tuning seed."""

import math

import mujoco
import numpy as np
import pytest

from naokit.motion.getup import TIPS, GetUp, getup_frames
from naokit.motion.keyframes import KeyFrame, KeyframePlayer, imu_tilt, pose, stiffness
from naokit.robot.port import JOINT_INDEX
from naokit.sim import Faults, SimRobot
from naokit.sim.getup import lay_down, run_trial
from naokit.sim.realism import Realism

LEAN = pose((0, 0), (90, 10, -90, -10, 0, 0), (0, 0, -70, 100, -45, 0))  # a squat, torso leaning forwards


def _true_pitch_deg(r) -> float:
    t = r.true_pose_torso_to_world()
    return math.degrees(math.atan2(t[0, 2], t[2, 2]))  # robot placed heading along world x


def _lean(balance):
    r = SimRobot(faults=Faults.none(), seed=3, realism=Realism("ideal"))
    s = stiffness(1.0, 1.0)
    p = KeyframePlayer(r, [KeyFrame(1.0, LEAN, s, "lean", balance=balance), KeyFrame(1.0, LEAN, s, "hold", balance=balance)])
    while p.cycle():
        r.step()
    return _true_pitch_deg(r)


def test_balance_feedback_rights_the_torso_as_the_feedback_law_predicts():
    free = _lean(None)
    assert free > 10.0  # the posture leans the torso forwards (MuJoCo's true pose)
    for gain in (0.5, 1.0):
        # hips extended by P * pitch with the legs still: pitch = free / (1 + P)
        assert _lean((gain, 0.0)) == pytest.approx(free / (1.0 + gain), abs=1.5)


def test_pitch_above_gate_holds_until_the_body_has_tipped():
    stand = pose((0, 0), (90, 10, -90, -10, 0, 0), (0, 0, -25, 50, -25, 0))
    frames = [KeyFrame(0.2, stand, stiffness(1.0, 1.0), "gated", pitch_above=math.radians(30.0), max_hold=0.5)]
    for lying, expect in ((False, 0.7), (True, 0.2)):
        r = SimRobot(faults=Faults.none(), seed=4, realism=Realism("ideal"))
        if lying:  # lying on the front: the IMU pitch is far above the gate
            lay_down(r, "front", np.random.default_rng(4))
            r.step(100)
        p = KeyframePlayer(r, frames)
        while p.cycle():
            r.step()
        assert p.elapsed == pytest.approx(expect, abs=0.015)


def _wrist_on_floor(r) -> bool:
    m, d = r.model, r.data
    wrists = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n) for n in ("l_wrist", "r_wrist", "LForeArm", "RForeArm")}
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    return any({d.contact[i].geom1, d.contact[i].geom2} & wrists and floor in (d.contact[i].geom1, d.contact[i].geom2)
               for i in range(d.ncon))


def test_back_motion_sits_up_on_the_arms_and_tips_onto_the_front():
    r = SimRobot(faults=Faults.from_seed(3), seed=3, realism=Realism("realistic"), ball=(3.0, 2.5))
    lay_down(r, "back", np.random.default_rng([3, 17]))
    r.step(100)
    assert math.degrees(r.torso_tilt()) > 70.0
    frames = getup_frames("back")
    names = [f.name for f in frames]
    p = KeyframePlayer(r, frames)
    sat = tipped = None
    while p.cycle():
        r.step()
        if p.current == "frog legs" and sat is None:  # the sit key frame has just been reached
            sat = (math.degrees(r.torso_tilt()), float(r.true_pose_torso_to_world()[2, 3]), _wrist_on_floor(r))
        if p.current == "lie flat" and tipped is None:
            tipped = -float(r.true_pose_torso_to_world()[2, 0])  # chest facing the floor: 1
    assert names.index("sit") < names.index("frog legs") < names.index("tip forwards")
    tilt, height, hands = sat
    assert tilt < 30.0 and height > 0.09 and hands  # sitting upright, the hands on the floor behind
    assert tipped > 0.8
    r.step(50)
    assert -float(r.true_pose_torso_to_world()[2, 0]) > 0.9  # lying on its front, for the front get-up


@pytest.mark.slow
def test_back_getup_rolls_over_and_stands_without_spending_an_attempt():
    seen = {"rolls": 0, "attempts": 0}

    def watch(robot, getup: GetUp):
        seen["rolls"] = max(seen["rolls"], getup.rolls)
        seen["attempts"] = max(seen["attempts"], getup.attempts)

    t = run_trial("back", 3, Realism("realistic"), on_cycle=watch)  # a tuning seed
    assert t.success and t.detected == "back"
    assert seen == {"rolls": 1, "attempts": 1}


def test_front_getup_after_a_second_back_attempt_plays_the_first_rock_back():
    """A back motion (the second attempt) has rolled the robot onto its front - MuJoCo's true torso
    lies chest down: the front get-up that follows starts with the first rock back, not the
    attempt's (ROCK_BACK's order is for front retries), and spends no attempt."""
    r = SimRobot(faults=Faults.none(), seed=5, realism=Realism("ideal"))
    lay_down(r, "front", np.random.default_rng([5, 17]))
    r.step(int(round(1.0 / r.dt)))
    assert -float(r.true_pose_torso_to_world()[2, 0]) > 0.7  # truly chest down (torso x pointing down)
    getup = GetUp(r, side="back")
    getup.attempts = 2  # the back motion playing is the second attempt; it has ended where the robot lies
    assert getup._next()  # the state read now: front
    assert getup.side == "front" and getup.attempts == 2 and getup.rolls == 1
    first, second = getup_frames("front", 0), getup_frames("front", 1)
    k = [f.name for f in first].index("hands off")
    lo, hi = r._desc.limits()  # the player clips its key postures to the joint ranges
    assert np.allclose(getup.player.frames[k].angles, np.clip(first[k].angles, lo, hi))
    assert not np.allclose(getup.player.frames[k].angles, np.clip(second[k].angles, lo, hi))


def test_advance_above_goes_on_the_moment_the_imu_pitch_passes_it():
    """A key frame with `advance_above` hands over to the next one as soon as the IMU pitch (MuJoCo's
    accelerometer through the NAO angle filter) is above it: at once for a robot lying on its front, never
    for one standing upright (which plays the frame's full duration); the next frame then starts from the
    posture commanded at that moment."""
    stand = pose((0, 0), (90, 10, -90, -10, 0, 0), (0, 0, -25, 50, -25, 0))
    s = stiffness(1.0, 1.0)
    for lying, expect in ((False, 0.6), (True, 0.3)):
        r = SimRobot(faults=Faults.none(), seed=4, realism=Realism("ideal"))
        if lying:
            lay_down(r, "front", np.random.default_rng(4))
            r.step(100)
            assert math.degrees(r.imu().angle_y) > 60.0
        p = KeyframePlayer(r, [KeyFrame(0.3, stand, s, "first", advance_above=math.radians(30.0)),
                               KeyFrame(0.3, stand, s, "second")])
        start = p._from.copy()
        switched = None
        while p.cycle():
            if switched is None and p.current == "second":
                switched = p.elapsed
                # the second frame interpolates from what was commanded: after one cycle barely off the start
                # (lying), after the whole frame the key posture (standing)
                assert np.allclose(p._from, start if lying else p.frames[0].angles, atol=0.02)
            r.step()
        assert switched == pytest.approx(0.3 if not lying else r.dt, abs=0.015)
        assert p.elapsed == pytest.approx(expect if not lying else 0.3 + r.dt, abs=0.015)


@pytest.mark.slow
def test_back_getup_on_a_tuning_seed_tips_without_rolling_over_and_stands_on_both_feet():
    """Tuning seed 408 (realistic): held in the tip posture for its full second this robot rolled on over
    its head onto its back (MuJoCo's true torso tilt 150 deg). With the early advance the tip ends before
    that second is over, the true torso never goes head down, and the robot stands: torso upright by the
    IMU and both soles loaded (FSRs from MuJoCo's sole contacts)."""
    seen = {"tip_s": None, "max_tilt": 0.0, "t": 0.0}

    def watch(robot, getup: GetUp):
        p = getup.player
        if p is None:
            return
        if getup.side == "back" and p.current == "tip forwards":
            seen["max_tilt"] = max(seen["max_tilt"], math.degrees(robot.torso_tilt()))
            seen["t"] = p.t
        elif getup.side == "back" and p.current == "legs back" and seen["tip_s"] is None:
            seen["tip_s"] = seen["t"]
        seen["imu"], seen["fsr"] = robot.imu(), robot.fsr()

    t = run_trial("back", 408, Realism("realistic"), on_cycle=watch)
    assert t.success and t.detected == "back" and t.attempts == 1
    assert seen["tip_s"] is not None and seen["tip_s"] < TIPS[0][0] - 0.05  # went on before the frame's duration
    assert seen["max_tilt"] < 110.0  # never head down over the shoulders
    assert math.degrees(imu_tilt(seen["imu"])) < 15.0
    assert float(np.sum(seen["fsr"].left)) > 10.0 and float(np.sum(seen["fsr"].right)) > 10.0


def _tip(frames) -> KeyFrame:
    return next(f for f in frames if f.name == "tip forwards")


def test_each_back_attempt_plays_the_next_tip_and_the_sitting_recovery_the_following_one():
    """Back attempt k tips with TIPS[k % 3] (duration, knee of the tip posture); a robot that sits after a
    failed tip (here: upright, MuJoCo's true torso vertical, the soles unloaded) gets the next attempt's tip,
    not the one that has just failed."""
    knee = JOINT_INDEX["LKneePitch"]
    for k in range(4):
        tip = _tip(getup_frames("back", k))
        assert tip.duration == pytest.approx(TIPS[k % 3][0])
        assert math.degrees(tip.angles[knee]) == pytest.approx(TIPS[k % 3][1])
        assert [f.name for f in getup_frames("sitting", k)][0] == "sit"
        assert _tip(getup_frames("sitting", k)).duration == pytest.approx(TIPS[k % 3][0])
    assert len({t for t in TIPS}) == len(TIPS)  # three different tips
    r = SimRobot(faults=Faults.none(), seed=6, realism=Realism("ideal"))
    r.place(0.0, 0.0, 0.0, "walkingStand")
    getup = GetUp(r, side="back")  # the first attempt, tip 0
    assert getup.attempts == 1 and _tip(getup.player.frames).duration == pytest.approx(TIPS[0][0])
    getup.attempts = 2  # two attempts spent: the sitting recovery plays the third tip
    assert getup._dispatch("sitting") and getup.side == "sitting" and getup.sit_ups == 1
    lo, hi = r._desc.limits()
    assert np.allclose(_tip(getup.player.frames).angles, np.clip(_tip(getup_frames("back", 2)).angles, lo, hi))
    assert not np.allclose(_tip(getup.player.frames).angles, np.clip(_tip(getup_frames("back", 1)).angles, lo, hi))


@pytest.mark.slow
def test_back_getup_on_a_tuning_seed_that_stalled_in_a_seated_fold_now_stands():
    """Tuning seed 423 (realistic) ended every back attempt on its back with the 1 s tip: the pelvis stayed on
    the floor, the torso stopped at about 50 deg in a seated forward fold and the legs' return levered it back up.
    With the first attempt's faster tip (TIPS[0]) it rolls onto its front at once and stands: torso upright by
    the IMU and both soles loaded (FSRs from MuJoCo's sole contacts)."""
    seen = {}

    def watch(robot, getup: GetUp):
        seen["imu"], seen["fsr"] = robot.imu(), robot.fsr()

    t = run_trial("back", 423, Realism("realistic"), on_cycle=watch)
    assert t.success and t.detected == "back" and t.attempts == 1 and t.motions == ["back", "front"]
    assert math.degrees(imu_tilt(seen["imu"])) < 15.0
    assert float(np.sum(seen["fsr"].left)) > 10.0 and float(np.sum(seen["fsr"].right)) > 10.0
