"""The second calibration posture (naokit.sim.bent_template): the torso-clamped template with the
knees bent, where an encoder error along a leg's knee-bend pattern (hip -a, knee +2a, ankle -a)
strains the chain - in the straight template it does not (the straight leg's singularity).

Truth: injected encoder offsets along that pattern; the MuJoCo motor torques must respond to them
in the bent template and (nearly) not in the straight one."""

from __future__ import annotations

import math

import numpy as np
import pytest

from naokit.calibrate.procedures import LEG_MOTOR_IDX, LEG_MOTORS, rms_error
from naokit.errors import InputError
from naokit.robot.port import JOINT_INDEX, JOINT_NAMES
from naokit.sim import Faults
from naokit.sim.bent_template import bent_posture, bent_template_robot

KNEE = math.radians(60.0)


def _knee_bend(a: float) -> Faults:
    off = np.zeros(len(JOINT_NAMES))
    for j, w in (("LHipPitch", -1.0), ("LKneePitch", 2.0), ("LAnklePitch", -1.0)):
        off[JOINT_INDEX[j]] = w * a
    return Faults(off)


def _leg_torques(robot, posture) -> np.ndarray:
    robot.command(posture.angles, posture.stiffness)
    robot.step(80)
    acc = np.zeros(len(JOINT_NAMES))
    for _ in range(20):
        robot.step(1)
        acc += robot.motor_torques()
    return (acc / 20)[LEG_MOTOR_IDX]


def test_the_bent_template_holds_the_bent_posture_with_loaded_feet():
    robot = bent_template_robot(Faults.none(), 0, KNEE)
    p = bent_posture(KNEE)
    robot.command(p.angles, p.stiffness)
    robot.step(100)
    q = robot.joint_angles()
    for j in ("LHipPitch", "LKneePitch", "LAnklePitch", "RKneePitch"):
        assert q[JOINT_INDEX[j]] == pytest.approx(p.angles[JOINT_INDEX[j]], abs=math.radians(0.3))
    assert q[JOINT_INDEX["LKneePitch"]] == pytest.approx(KNEE, abs=math.radians(0.3))
    f = robot.fsr()
    assert min(float(np.sum(f.left)), float(np.sum(f.right))) > 1.0  # soles rest on the floor


def test_a_knee_bend_error_strains_the_bent_template_but_not_the_straight_one():
    from naokit.calibrate.run import make_template_robot, template_posture

    a = math.radians(0.5)
    straight, bent = template_posture(), bent_posture(KNEE)
    d_straight = _leg_torques(make_template_robot(_knee_bend(a), 0, "torso"), straight) - \
        _leg_torques(make_template_robot(Faults.none(), 0, "torso"), straight)
    d_bent = _leg_torques(bent_template_robot(_knee_bend(a), 0, KNEE), bent) - \
        _leg_torques(bent_template_robot(Faults.none(), 0, KNEE), bent)
    # the same injected error: the bent chain answers with several times the torque
    assert np.linalg.norm(d_bent) > 5.0 * np.linalg.norm(d_straight)
    assert np.linalg.norm(d_bent) > 0.05  # [N m] far above the measurement noise of the averaged torque


def test_knee_bend_out_of_range_is_refused():
    with pytest.raises(InputError, match="knee bend"):
        bent_template_robot(Faults.none(), 0, math.radians(120.0))


def test_set_state_restarts_the_encoders_at_the_new_true_angles():
    """SimRobot.set_state (the public hook the bent template uses): after moving the robot to a
    new true configuration, the encoders read true angle + injected offset and the servos hold
    the given targets."""
    from naokit.sim import SimRobot
    from naokit.sim.robot import SimConfig
    from naokit.sim.sensors import SensorParams

    offsets = np.zeros(len(JOINT_NAMES))
    offsets[JOINT_INDEX["LKneePitch"]] = math.radians(1.5)
    offsets[JOINT_INDEX["HeadYaw"]] = math.radians(-0.7)
    robot = SimRobot(SimConfig(sensors=SensorParams.ideal()), faults=Faults(offsets), fixture="template_torso")
    qpos = robot.data.qpos.copy()
    adr = robot.model.jnt_qposadr[robot.model.joint("LKneePitch").id]
    qpos[adr] = 0.3
    hold = bent_posture(KNEE).angles
    robot.set_state(qpos, hold)
    assert robot.true_joint_angles()[JOINT_INDEX["LKneePitch"]] == pytest.approx(0.3)
    assert robot.joint_angles() - robot.true_joint_angles() == pytest.approx(offsets, abs=1e-6)
    assert robot._command == pytest.approx(hold)
    with pytest.raises(InputError, match="set_state"):
        robot.set_state(qpos[:-1], hold)


def _common_knee_bend(a: float) -> Faults:
    off = np.zeros(len(JOINT_NAMES))
    for s in "LR":
        for j, w in (("HipPitch", -1.0), ("KneePitch", 2.0), ("AnklePitch", -1.0)):
            off[JOINT_INDEX[s + j]] = w * a
    return Faults(off)


def test_the_rigid_clamp_strains_the_chain_along_both_legs_common_knee_bend():
    """Truth: the same knee-bend error injected in both legs. A perfectly rigid template would
    answer with the servos' full torque kp x offset (position servo: torque = kp x position
    error); MuJoCo's default weld softness lets the clamped chain yield to about a tenth of that,
    the rigid clamp (CLAMP_SOLIMP, an option) holds it at least twice as well."""
    from naokit.sim.model import ModelParams

    a = math.radians(0.5)
    p = bent_posture(KNEE)
    full = ModelParams().kp_leg * a * math.sqrt(12.0)  # |kp x offset| over the 6 pitch joints
    resp = {}
    from naokit.sim.bent_template import CLAMP_SOLIMP

    for clamp, kw in (("rigid", {"solimp": CLAMP_SOLIMP}), ("soft", {})):
        d = _leg_torques(bent_template_robot(_common_knee_bend(a), 0, KNEE, **kw), p) - \
            _leg_torques(bent_template_robot(Faults.none(), 0, KNEE, **kw), p)
        resp[clamp] = float(np.linalg.norm(d)) / full
    assert resp["rigid"] > 0.15
    assert resp["rigid"] > 2.0 * resp["soft"]


def test_second_posture_options_are_checked():
    from naokit.calibrate.config import load_config
    from naokit.calibrate.run import second_posture

    with pytest.raises(InputError, match="clamp"):
        second_posture(Faults.none(), 0, {}, load_config(), KNEE, clamp="steel")
    with pytest.raises(InputError, match="reference"):
        second_posture(Faults.none(), 0, {}, load_config(), KNEE, reference="guess")
    with pytest.raises(InputError, match="mode"):
        second_posture(Faults.none(), 0, {}, load_config(), KNEE, mode="guess")


def _second_posture_error(signs: dict[str, float], **kw) -> dict[str, float]:  # kw: second_posture's options
    """Truth: injected encoder offsets (seed 5) on a realistic robot (battery, motor temperatures,
    gear play and friction, sensor noise). The second posture starts from the truth moved by
    1 deg x `signs[leg]` along each leg's knee-bend pattern (what the straight template cannot
    see); returns the per-leg error left along the pattern [deg] and the RMS over all 11."""
    from naokit.calibrate.config import load_config
    from naokit.calibrate.procedures import LEG_MOTORS, knee_bend_patterns
    from naokit.calibrate.run import second_posture, true_calibration
    from naokit.sim.realism import Realism

    faults = Faults.from_seed(5)
    truth = true_calibration(faults)
    start = dict(truth)
    for name, u in knee_bend_patterns().items():
        for j, w in u.items():
            start[j] += signs[name[0]] * w * math.radians(1.0)
    res = second_posture(faults, 5, start, load_config(), math.radians(60.0), realism=Realism("realistic"), **kw)
    err = {j: math.degrees(res.offsets[j] - truth[j]) for j in LEG_MOTORS}
    out = {s: (-err[f"{s}HipPitch"] + 2 * err[f"{s}KneePitch"] - err[f"{s}AnklePitch"]) / math.sqrt(6.0) for s in "LR"}
    out["rms"] = math.sqrt(np.mean(np.square(list(err.values()))))
    return out


@pytest.mark.slow
def test_the_days_second_posture_finds_an_opposite_knee_bend_error_on_a_realistic_robot():
    """One leg 1 deg too long, the other 1 deg too short along the knee-bend pattern (what makes a
    robot walk a curve): the day's second posture (the soles' loads, naokit.calibrate.loads) must
    remove that opposite part (1.41 deg along the unit opposite pattern) to below 0.25 deg and
    leave no more than that along the common one."""
    e = _second_posture_error({"L": 1.0, "R": -1.0})
    assert abs(e["L"] - e["R"]) / math.sqrt(2.0) < 0.25, e
    assert abs(e["L"] + e["R"]) / math.sqrt(2.0) < 0.25, e


@pytest.mark.slow
def test_rigid_clamps_and_the_model_reference_find_a_common_knee_bend_error_on_a_realistic_robot():
    """Both legs 1 deg too long along the knee-bend pattern: rigid clamps with model-predicted
    currents swept along the patterns (the variant kept by name) must at least halve it and meet
    the target."""
    e = _second_posture_error({"L": -1.0, "R": -1.0}, clamp="rigid", reference="model", mode="pattern")
    assert max(abs(e["L"]), abs(e["R"])) < 0.5, e
    assert e["rms"] <= 0.25, e


@pytest.mark.slow
def test_robot_35_stands_in_the_adapted_bent_posture_and_its_estimate_improves():
    """Day robot 35 (found by the day bench): from the straight template's result its left leg is
    about 2.6 deg short along the knee-bend pattern, so in the bent template as given its left sole
    carries no load (the second posture used to refuse). Truth: its injected encoder offsets. The
    second posture now adapts the posture until both soles carry load, and the estimate must be
    better than the straight template's alone, within the target."""
    from naokit.calibrate.config import load_config
    from naokit.calibrate.loads import LOADED_N, UNLOADED_N
    from naokit.calibrate.run import calibrate_sim, second_posture
    from naokit.day.robots import SimDayRobot
    from naokit.day.stages import LEGS_FIXTURE, LEGS_INIT, LEGS_METHOD, LEGS_SECOND_KNEE_DEG
    from naokit.sim.realism import Realism, use

    with use(Realism("realistic")):  # as the day
        faults = SimDayRobot(35).template_faults()
        straight = calibrate_sim(LEGS_METHOD, faults, seed=35, fixture=LEGS_FIXTURE, init=LEGS_INIT)
        res = second_posture(faults, 35, dict(straight.estimated), load_config(),
                             math.radians(LEGS_SECOND_KNEE_DEG))
    edges = res.details["robot"]
    assert min(edges["loads_unadapted_N"]) < UNLOADED_N  # the case: one sole unloaded as given
    assert min(edges["loads_adapted_N"]) >= LOADED_N and edges["shift_deg"] != 0.0
    rms = math.degrees(rms_error(res.offsets, straight.true, LEG_MOTORS))
    assert rms < 0.5 * straight.rms_all_deg and rms <= 0.25, (rms, straight.rms_all_deg)
