"""Every lying state of the get-up engine (naokit.motion.getup), against MuJoCo physics: the IMU
reading of how the robot lies (front, back, left, right) matches MuJoCo's true torso pose; a robot
laid on its side that stays there when left alone is read as side-lying and the side roll turns it
chest down; a robot that sits on the floor (the back motion's sit-up) reads as sitting, a standing one
as on its feet; a gate that never opens ends the motion when `end_below` says so."""

import math

import numpy as np
import pytest

from naokit.motion.getup import GetUp, getup_frames, lying_pose
from naokit.motion.keyframes import KeyFrame, KeyframePlayer, pose, stiffness
from naokit.sim import Faults, SimRobot
from naokit.sim.getup import lay_down
from naokit.sim.realism import Realism


def _true_lying(r) -> str | None:
    """How the robot lies by MuJoCo's true torso pose: the torso axis that points most nearly down."""
    x_up, y_up, z_up = r.true_pose_torso_to_world()[2, :3]
    if z_up > math.cos(math.radians(50.0)):
        return None
    if abs(x_up) >= abs(y_up):
        return "front" if x_up < 0 else "back"
    return "right" if y_up > 0 else "left"  # the left (y) axis up: lying on the right side


def _laid(side, seed, realism="realistic", settle=10):
    r = SimRobot(faults=Faults.from_seed(seed), seed=seed, realism=Realism(realism), ball=(3.0, 2.5))
    lay_down(r, side, np.random.default_rng([seed, 17]))
    r.step(settle)
    return r


@pytest.mark.parametrize("side", ["front", "back", "left", "right"])
def test_lying_pose_from_the_imu_matches_the_true_torso_pose(side):
    for seed in (1, 2):
        r = _laid(side, seed)
        assert _true_lying(r) == side
        assert lying_pose(r.imu()) == side


def test_a_robot_left_on_its_side_stays_there_and_the_side_roll_turns_it_chest_down():
    for side in ("left", "right"):  # tuning seed 2: stays on its side when nobody moves
        alone = _laid(side, 2, settle=300)
        assert _true_lying(alone) == side
        r = _laid(side, 2, settle=100)
        g = GetUp(r)
        assert g.first_side == side and g.history == [side] and g.side_rolls == 1 and g.attempts == 0
        while g.side == side and g.cycle():  # until the side roll has ended and the next motion begins
            r.step()
        assert _true_lying(r) == "front"  # chest down, by MuJoCo's pose
        assert g.history == [side, "front"] and g.attempts == 1  # the front get-up follows


def test_sitting_on_the_floor_reads_as_sitting_and_standing_as_on_its_feet():
    stand = SimRobot(faults=Faults.from_seed(5), seed=5, realism=Realism("realistic"))
    stand.step(50)
    assert GetUp(stand).read_state() is None and GetUp(stand).done  # on its feet: nothing to do
    r = _laid("back", 3, settle=100)
    frames = getup_frames("back")
    p = KeyframePlayer(r, frames[:[f.name for f in frames].index("sit") + 1])  # sit up, then hold
    while p.cycle():
        r.step()
    r.step(30)
    assert r.torso_tilt() < math.radians(30.0) and r.true_pose_torso_to_world()[2, 3] < 0.2  # sitting: upright, low
    g = GetUp(r)
    assert g.first_side == "sitting" and g.sit_ups == 1 and g.player.current == "sit"


def test_a_gate_that_never_opens_ends_the_motion_below_end_below_and_goes_on_above_it():
    knees = pose((0, 0), (90, 10, -90, -10, 0, 0), (0, 0, -25, 50, -25, 0))
    after = pose((0, 0), (90, 10, -90, -10, 0, 0), (0, 0, -40, 80, -40, 0))
    s = stiffness(1.0, 1.0)
    for end_below, ended in ((math.radians(25.0), True), (math.radians(-60.0), False)):
        r = SimRobot(faults=Faults.none(), seed=4, realism=Realism("ideal"))  # standing: pitch about 0
        p = KeyframePlayer(r, [KeyFrame(0.2, knees, s, "gated", pitch_above=math.radians(60.0), max_hold=0.3,
                                        end_below=end_below), KeyFrame(0.3, after, s, "after")])
        while p.cycle():
            r.step()
        assert p.gate_failed is ended
        assert p.elapsed == pytest.approx(0.5 if ended else 0.8, abs=0.015)
        assert p.current == ("gated" if ended else "after")


def test_stop_below_ends_a_motion_while_the_body_pitch_is_below_it_and_never_above():
    knees = pose((0, 0), (90, 10, -90, -10, 0, 0), (0, 0, -25, 50, -25, 0))
    s = stiffness(1.0, 1.0)
    for stop_deg, ended in ((20.0, True), (-20.0, False)):  # a standing robot: the IMU pitch is about 0
        r = SimRobot(faults=Faults.none(), seed=4, realism=Realism("ideal"))
        p = KeyframePlayer(r, [KeyFrame(0.3, knees, s, "a", stop_below=math.radians(stop_deg)), KeyFrame(0.2, knees, s, "b")])
        while p.cycle():
            r.step()
        assert p.gate_failed is ended and p.done and not p.aborted
        assert p.elapsed == pytest.approx(0.01 if ended else 0.5, abs=0.005)


@pytest.mark.slow
def test_full_trials_from_a_side_roll_over_and_stand_on_tuning_seeds():
    from naokit.sim.getup import run_trial

    for side in ("left", "right"):
        t = run_trial(side, 2, Realism("realistic"))  # tuning seed 2: still on its side when the get-up begins
        assert t.detected == side and t.side_rolls == 1 and t.motions[:2] == [side, "front"]
        assert t.success and t.final_tilt_deg < 10.0
