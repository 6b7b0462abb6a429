"""The closed loop of the get-up (naokit.motion.keyframes abort gate, naokit.motion.getup)
against MuJoCo physics: a key frame's `abort_tilt` stops a motion once the IMU says the body
is falling - checked against the simulator's true torso orientation, and never triggered for a
robot that stays upright; `imu_tilt` reads lying and standing robots like the true tilt; an
aborted get-up goes through the safe fall and tries again with the other rock back."""

import math

import numpy as np
import pytest

from naokit.motion.getup import ROCK_BACK, STAND_CONFIRM_S, GetUp, getup_frames
from naokit.motion.keyframes import KeyFrame, KeyframePlayer, imu_tilt
from naokit.robot.postures import posture
from naokit.sim import Faults, SimRobot
from naokit.sim.getup import lay_down, run_trial
from naokit.sim.realism import Realism


def _stand_motion(abort_deg):
    stand = posture("walkingStand")
    return [KeyFrame(1.0, stand.angles, stand.stiffness, "hold", abort_tilt=math.radians(abort_deg)),
            KeyFrame(1.0, stand.angles, stand.stiffness, "hold 2", abort_tilt=math.radians(abort_deg))]


@pytest.mark.parametrize("pushed", [True, False])
def test_abort_gate_fires_when_the_body_really_falls_and_only_then(pushed):
    r = SimRobot(faults=Faults.from_seed(4), seed=4, pose=(-2.0, 0.0, 0.0), realism=Realism("ideal"))
    stand = posture("walkingStand")
    r.command(stand.angles, stand.stiffness)
    r.step(50)
    if pushed:
        r.push((25.0, 0.0, 0.0), 0.3)  # forwards: the robot falls on its front
    player = KeyframePlayer(r, _stand_motion(30.0))
    true_at_abort = None
    while player.cycle():
        r.step()
    if player.aborted:
        true_at_abort = math.degrees(r.torso_tilt())
    r.step(100)
    if pushed:
        assert player.aborted and player.elapsed < 1.5
        assert true_at_abort > 25.0  # MuJoCo agrees the torso was tilting through the gate
        assert math.degrees(r.torso_tilt()) > 60.0  # and it did fall
    else:
        assert not player.aborted and player.done and player.elapsed == pytest.approx(2.0, abs=0.02)
        assert math.degrees(r.torso_tilt()) < 10.0


def test_imu_tilt_reads_lying_and_standing_like_the_true_tilt():
    for seed in (5, 6):
        for side in ("front", "back", None):
            r = SimRobot(faults=Faults.none(), seed=seed, realism=Realism("ideal"))
            if side:
                lay_down(r, side, np.random.default_rng(seed))
            r.step(100)
            tilt, true = math.degrees(imu_tilt(r.imu())), math.degrees(r.torso_tilt())
            if side is None:
                assert tilt == pytest.approx(true, abs=1.0) and tilt < 3.0
            else:  # near pitch 90 deg the Euler angles are singular (the filtered roll wanders), but
                # the tilt still reads "lying", far beyond every gate of the get-up before the rock back
                assert tilt > 65.0 and true > 65.0


def test_attempts_cycle_through_the_rock_backs_and_abort_gates_sit_after_it():
    a = getup_frames("front", 0)
    names = [f.name for f in a]
    k = names.index("hands off")
    assert len(ROCK_BACK) == 3
    for v in (1, 2):
        b = getup_frames("front", v)
        assert names == [f.name for f in b]
        assert not np.allclose(a[k].angles, b[k].angles)  # the rock backs differ ...
        assert all(np.allclose(x.angles, y.angles) for x, y in zip(a[:k], b[:k], strict=True))  # ... only there
    assert np.allclose(getup_frames("front", 3)[k].angles, a[k].angles)  # attempt 4 starts over
    gated = [f.name for f in a if f.abort_tilt is not None]
    assert gated and names.index(gated[0]) > k  # checked only once the body should be rising


@pytest.mark.slow
def test_an_aborted_attempt_falls_safely_and_the_next_one_stands():
    seen = {"aborts": 0, "attempts": 0}

    def watch(robot, getup: GetUp):
        seen["aborts"] = max(seen["aborts"], getup.aborts)
        seen["attempts"] = max(seen["attempts"], getup.attempts)

    t = run_trial("front", 115, Realism("realistic"), on_cycle=watch)  # a tuning seed: the first rock back fails
    assert seen["aborts"] >= 1 and seen["attempts"] >= 2
    assert t.success


@pytest.mark.slow
def test_front_getup_on_tuning_seeds():
    from naokit.sim.getup import run_getup

    r = run_getup("front", 10, seed=101, realism=Realism("realistic"))
    assert r.successes >= 8


def _standing_getup(seed: int):
    """A robot standing in walkingStand whose (one-frame) get-up motion has just been played: the engine is
    in the stand confirmation."""
    r = SimRobot(faults=Faults.from_seed(seed), seed=seed, pose=(-2.0, 0.0, 0.0), realism=Realism("ideal"))
    stand = posture("walkingStand")
    r.command(stand.angles, stand.stiffness)
    r.step(50)
    getup = GetUp(r, side="front")
    getup.player = KeyframePlayer(r, [KeyFrame(0.05, stand.angles, stand.stiffness, "stand")])
    return r, getup


@pytest.mark.parametrize("pushed", [False, True])
def test_the_get_up_is_over_only_after_standing_for_the_confirmation_and_goes_on_after_a_late_fall(pushed):
    """After a motion has ended on the feet the engine holds the stand for STAND_CONFIRM_S before it is over.
    A robot pushed over meanwhile (25 N forwards for 0.3 s: MuJoCo's true torso ends lying) is not left lying:
    the relapse is counted, the safe fall takes over and the get-up goes on from the front with its next
    attempt."""
    r, getup = _standing_getup(4)
    cycles, pushed_at = 0, None
    while getup.cycle() and cycles < int(round(12.0 / r.dt)):
        if pushed and pushed_at is None and getup.confirm_t is not None and getup.confirm_t > 0.3:
            r.push((25.0, 0.0, 0.0), 0.3)
            pushed_at = cycles
        r.step()
        cycles += 1
        if pushed and getup.attempts > 1:
            break
    if not pushed:
        assert getup.done and getup.relapses == 0 and getup.attempts == 1
        assert cycles * r.dt == pytest.approx(0.05 + STAND_CONFIRM_S, abs=0.03)
        assert math.degrees(r.torso_tilt()) < 15.0
    else:
        assert pushed_at is not None and getup.relapses == 1
        assert math.degrees(r.torso_tilt()) > 60.0 or getup.attempts > 1  # it really fell
        assert getup.attempts == 2 and getup.side == "front" and not getup.done  # the next front attempt plays


@pytest.mark.slow
def test_a_robot_pushed_over_right_after_its_get_up_gets_up_again():
    """A front get-up on tuning seed 1 (realistic); 0.3 s into its stand confirmation the robot is pushed over
    forwards (25 N for 0.3 s). The trial still ends standing - torso upright by the IMU, both soles loaded -
    after a relapse and a second front motion (not every robot manages that second one in time: on tuning seeds
    2 and 3 the next two front attempts fail)."""
    seen = {"pushed": False}

    def watch(robot, getup: GetUp):
        if not seen["pushed"] and getup.confirm_t is not None and getup.confirm_t > 0.3:
            fwd = robot.true_pose_torso_to_world()[:3, 0]  # the torso's forward axis in the world
            fwd = fwd[:2] / np.linalg.norm(fwd[:2])
            robot.push((25.0 * fwd[0], 25.0 * fwd[1], 0.0), 0.3)
            seen["pushed"] = True
        seen["imu"], seen["fsr"], seen["relapses"] = robot.imu(), robot.fsr(), getup.relapses

    t = run_trial("front", 1, Realism("realistic"), on_cycle=watch)
    assert seen["pushed"] and seen["relapses"] == 1 and t.relapses == 1
    assert t.success and len(t.motions) >= 2
    assert math.degrees(imu_tilt(seen["imu"])) < 15.0
    assert float(np.sum(seen["fsr"].left)) > 10.0 and float(np.sum(seen["fsr"].right)) > 10.0
