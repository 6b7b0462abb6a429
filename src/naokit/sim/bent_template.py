"""A second calibration template: the torso-clamped template with the knees bent.

The standard templates (`fixture="template"` / `"template_torso"`) hold the legs straight. At
that kinematic singularity each leg's knee-bend pattern (hip pitch -a, knee +2a, ankle pitch -a)
does not change the leg's length to first order, so an encoder error along it strains nothing
and the current method cannot see it (`naokit.calibrate.observability`). With the knees bent the
same pattern shortens the leg: the clamped chain is strained and the motors draw current.

`bent_template_robot(faults, seed, knee)` builds the MuJoCo robot in `template_torso` and then
moves the template: the three welds (both ankles, the torso) are re-anchored at the bent
posture (`bent_posture(knee)`: hip pitch -knee/2, knee +knee, ankle pitch -knee/2, so the soles
stay flat) with the torso lowered so the soles rest on the floor. The robot starts there, joints at their true
bent angles. Everything else (servos, sensors, faults, noise) is the simulator's as usual.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from naokit.robot.port import JOINT_INDEX, JOINT_NAMES

DEFAULT_KNEE = math.radians(40.0)
WELDS = ("template_left", "template_right", "template_torso")
# MuJoCo solimp (dmin, dmax, width) of the three clamps. MuJoCo's default (0.9, 0.95, 0.001)
# lets the clamped chain yield under the servos' own forces; a metal template does not. Not the
# default (`solimp=None` keeps MuJoCo's): with rigid clamps a sole can lose its floor contact
# (benchmarks/legs_fresh.py, clamp "rigid").
CLAMP_SOLIMP = (0.99, 0.999, 0.001)


def bent_posture(knee: float = DEFAULT_KNEE, base=None):
    """The template posture (standLC: arms limp) with both knees bent by `knee` [rad]."""
    from naokit.robot.postures import Posture, posture

    p = base or posture("standLC")
    q = p.angles.copy()
    for s in "LR":
        q[JOINT_INDEX[f"{s}HipPitch"]] += -knee / 2.0
        q[JOINT_INDEX[f"{s}KneePitch"]] += knee
        q[JOINT_INDEX[f"{s}AnklePitch"]] += -knee / 2.0
    return Posture(f"{p.name}-knee{math.degrees(knee):.0f}", q, p.stiffness.copy())


def _lowest_sole(m, qpos: np.ndarray) -> float:
    """Height of the lower sole site (l_sole / r_sole of the model) in configuration `qpos`."""
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_kinematics(m, d)
    return min(float(d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s)][2]) for s in ("l_sole", "r_sole"))


def _qpos_address(m, joint: str) -> int:
    return int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint)])


def bent_template_robot(faults, seed: int, knee: float = DEFAULT_KNEE, solimp=None, **kw):
    """A `SimRobot` clamped (feet and torso) in the bent-knee template (module docstring)."""
    from naokit.sim import SimRobot

    if not (math.radians(5.0) <= knee <= math.radians(90.0)):
        from naokit.errors import InputError

        raise InputError(f"bent template: knee bend {math.degrees(knee):.1f} deg outside 5..90 deg")
    robot = SimRobot(faults=faults, seed=seed, fixture="template_torso", **kw)
    m = robot.model
    z_straight = _lowest_sole(m, m.qpos0)  # the straight template (its reference configuration)
    legs = [JOINT_INDEX[n] for n in JOINT_NAMES if n[1:4] in ("Hip", "Kne", "Ank")]
    adr = np.array([_qpos_address(m, JOINT_NAMES[j]) for j in legs])
    cmd = bent_posture(knee).angles
    qpos = m.qpos0.copy()
    qpos[adr] = cmd[legs]  # the template's geometry: the nominal bent posture (true angles)
    # lower the torso until the lower sole rests on the floor as in the straight template
    qpos[2] -= _lowest_sole(m, qpos) - z_straight
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_kinematics(m, d)
    for name in WELDS:
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, name)
        b = m.eq_obj1id[i]  # welded to the world (body 0): data = anchor, pose of the world in body b
        r = d.xmat[b].reshape(3, 3)
        m.eq_data[i, 3:6] = r.T @ (-d.xpos[b])
        q = np.zeros(4)
        mujoco.mju_negQuat(q, d.xquat[b])
        m.eq_data[i, 6:10] = q
        if solimp is not None:
            m.eq_solimp[i, :3] = solimp
    # the robot as `place` left it (arms, head at the posture minus their encoder errors), legs
    # and torso moved into the bent template; the servos hold the bent posture from the first cycle
    state = robot.data.qpos.copy()
    state[:7] = qpos[:7]
    state[adr] = qpos[adr]
    robot.set_state(state, cmd)
    robot.fixture = "template_torso_bent"
    return robot
