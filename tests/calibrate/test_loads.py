"""The knee-bend patterns from the soles' loads (naokit.calibrate.loads).

Fast: the observation model of the pattern against analytic kinematics - what a knee-bend
encoder error changes (the leg's length, by the law of cosines over the published NAO thigh and
tibia lengths) and what it cannot change (the foot's orientation under the torso, hence the
torso pitch the IMU measures over flat soles). Slow: injected encoder offsets on MuJoCo robots
in the bent template, the soles read by the simulated FSRs (noise, gain errors).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from naokit.calibrate.loads import LoadEdges, corrected, directions
from naokit.calibrate.procedures import LEG_MOTORS, knee_bend_patterns
from naokit.robot.port import JOINT_INDEX
from naokit.sim import Faults

THIGH_MM, TIBIA_MM = 100.0, 102.9  # published NAO leg dimensions (Aldebaran's NAO documentation)


def _leg_geometry(m, knee: float, a: float, side: str = "L"):
    """Hip-pitch-to-ankle-pitch distance [mm] and the sole's rotation in the torso frame with the
    knee bent `knee` [rad] (soles flat: hip -knee/2, ankle -knee/2) and the pattern `a` [rad]
    (hip -a, knee +2a, ankle -a) added."""
    d = mujoco.MjData(m)
    d.qpos[:] = m.qpos0
    q = {"HipPitch": -knee / 2 - a, "KneePitch": knee + 2 * a, "AnklePitch": -knee / 2 - a}
    for j, v in q.items():
        d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, side + j)]] = v
    mujoco.mj_kinematics(m, d)
    jid = {j: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, side + j) for j in ("HipPitch", "AnklePitch")}
    dist = 1000.0 * float(np.linalg.norm(d.xanchor[jid["HipPitch"]] - d.xanchor[jid["AnklePitch"]]))
    torso = d.xmat[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")].reshape(3, 3)
    sole = d.site_xmat[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, side.lower() + "_sole")].reshape(3, 3)
    return dist, torso.T @ sole


def _law_of_cosines(knee: float) -> float:
    return math.sqrt(THIGH_MM**2 + TIBIA_MM**2 + 2 * THIGH_MM * TIBIA_MM * math.cos(knee))


def test_the_knee_bend_pattern_changes_the_leg_length_analytically_and_never_the_torso_pitch():
    """Truth: the law of cosines over the published thigh/tibia lengths. The pattern of 1 deg at
    the bent template's 60 deg shortens the leg by L(62 deg) - L(60 deg) (about 1.8 mm), its first
    order vanishes at straight legs (the straight template's blind spot), and the sole's orientation
    under the torso is exactly unchanged in both (so the IMU's torso pitch cannot observe it)."""
    from naokit.sim import SimRobot

    m = SimRobot(faults=Faults.none(), seed=0, fixture="template_torso").model
    a = math.radians(1.0)
    for knee in (math.radians(60.0), math.radians(30.0)):
        d0, r0 = _leg_geometry(m, knee, 0.0)
        d1, r1 = _leg_geometry(m, knee, a)
        assert d0 == pytest.approx(_law_of_cosines(knee), abs=0.05)
        assert d1 - d0 == pytest.approx(_law_of_cosines(knee + 2 * a) - _law_of_cosines(knee), rel=0.03)
        assert np.abs(r1 - r0).max() < 1e-9
    d0, r0 = _leg_geometry(m, 0.0, 0.0)
    d1, r1 = _leg_geometry(m, 0.0, math.radians(0.1))
    assert abs(d1 - d0) < 1e-3  # second order only: 0.1 deg of pattern at straight legs, < 1 um
    assert np.abs(r1 - r0).max() < 1e-9
    assert _law_of_cosines(math.radians(60.2)) - _law_of_cosines(math.radians(60)) < -0.15  # bent: first order


def test_the_opposite_and_common_directions_are_orthonormal_knee_bend_combinations():
    u = directions()
    kb = knee_bend_patterns()
    vec = {n: np.array([d.get(j, 0.0) for j in LEG_MOTORS]) for n, d in {**u, **kb}.items()}
    assert np.linalg.norm(vec["opposite"]) == pytest.approx(1.0)
    assert np.linalg.norm(vec["common"]) == pytest.approx(1.0)
    assert vec["opposite"] @ vec["common"] == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(vec["common"] + vec["opposite"], math.sqrt(2.0) * vec["LKneeBend"])


def test_edges_shifted_by_an_injected_pattern_give_back_the_pattern():
    """Algebra: a robot whose edges sit x (opposite) and y (common) further than the reference's
    is corrected by exactly x and y along the two directions (sign: offset = encoder error)."""
    u = directions()
    ref = LoadEdges({}, opposite=(0.02, -0.021), common=0.14)
    rob = LoadEdges({}, opposite=(0.02 + 0.01, -0.021 + 0.01), common=0.14 - 0.005)
    start = dict.fromkeys(LEG_MOTORS, 0.001)
    out = corrected(start, rob, ref)
    for j in LEG_MOTORS:
        want = 0.001 + 0.01 * u["opposite"].get(j, 0.0) - 0.005 * u["common"].get(j, 0.0)
        assert out[j] == pytest.approx(want, abs=1e-12)
    assert out["RHipYawPitch"] == out["LHipYawPitch"]


def _pattern_faults(opp_deg: float, com_deg: float, seed: int = 5) -> Faults:
    f = Faults.from_seed(seed)
    off = f.encoder_offsets.copy()
    for name, s in (("opposite", opp_deg), ("common", com_deg)):
        for j, w in directions()[name].items():
            off[JOINT_INDEX[j]] += w * math.radians(s)
    return Faults(off)


@pytest.mark.slow
def test_loads_find_injected_opposite_and_common_errors_on_a_realistic_robot():
    """Truth: encoder offsets of robot seed 5 plus 1.5 deg along the opposite and -1.5 deg along
    the common pattern (both legs too long); the second posture starts from the offsets WITHOUT the
    patterns (what the straight template cannot see). The loads method must find both to within
    0.25 deg, and the RMS over all 11 must meet the target."""
    from naokit.calibrate.config import load_config
    from naokit.calibrate.run import second_posture, true_calibration
    from naokit.sim.realism import Realism

    faults = _pattern_faults(1.5, -1.5)
    truth = true_calibration(faults)
    start = true_calibration(Faults.from_seed(5))
    res = second_posture(faults, 5, start, load_config(), math.radians(60.0), realism=Realism("realistic"))
    err = np.array([res.offsets[j] - truth[j] for j in LEG_MOTORS])
    u = directions()
    for name in ("opposite", "common"):
        along = math.degrees(sum(err[LEG_MOTORS.index(j)] * w for j, w in u[name].items()))
        assert abs(along) < 0.25, (name, along, res.details)
    assert math.degrees(np.sqrt(np.mean(err**2))) <= 0.25


@pytest.mark.slow
def test_a_robot_no_shift_can_load_is_refused_before_anything_is_swept():
    """Truth: 10 deg along the opposite pattern - beyond the posture adaptation's reach (4 deg);
    the loads method must refuse with the reason (NotInTemplate), not return a guess."""
    from naokit.calibrate.config import load_config
    from naokit.calibrate.procedures import NotInTemplate
    from naokit.calibrate.run import second_posture, true_calibration

    start = true_calibration(Faults.from_seed(5))
    with pytest.raises(NotInTemplate, match="loads both soles"):
        second_posture(_pattern_faults(10.0, 0.0), 5, start, load_config(), math.radians(60.0))


def test_edges_not_measured_are_null_in_json_not_nan():
    """The day writes its stage files with allow_nan=False: an averaged reference's loads (never
    measured) and an edge not found must come out as null (this crashed the day's legs stage)."""
    import json

    e = LoadEdges({}, shift=math.radians(0.5), opposite=(math.radians(-1.0), math.radians(2.0)))
    j = e.to_json()
    json.dumps(j, allow_nan=False)
    assert j["loads_unadapted_N"] == [None, None] and j["common_edge_deg"] is None
    assert j["opposite_middle_deg"] == pytest.approx(0.5)
