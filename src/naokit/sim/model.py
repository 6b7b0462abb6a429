"""MuJoCo model (MJCF text) of the NAO on a soccer field (`naokit.field`), generated from the robot description.

`build_mjcf(params: ModelParams, fixture: str, ...) -> str` and `camera_intrinsics(...)`.

Robot
    Bodies, joint origins/axes/limits, link masses, COMs and full inertia tensors come from
    `naokit.robot.description` (no meshes). Collision geometry is primitive: box torso, sphere
    head, capsule limbs, and box feet 0.16 m x 0.09 m (sole plane 45.11 mm under the ankle
    axis, from 55 mm behind to 105 mm in front of the ankle, 5 mm offset outwards) with sole
    friction `ModelParams.sole_friction`. The robot does not collide with itself; it collides
    with the floor, the goal posts and the ball.
    HipYawPitch coupling: one position servo drives LHipYawPitch; RHipYawPitch is tied to it by
    a stiff joint equality constraint (RHipYawPitch = LHipYawPitch).
Servos
    25 MuJoCo position actuators (kp [N m/rad], kv [N m s/rad] per joint group, `forcerange` =
    the URDF effort limit), plus joint damping and armature (reflected rotor inertia).
    `SimRobot` sets their setpoints; see `naokit.sim.robot` for the calibration semantics,
    stiffness and velocity limits.
Cameras
    `CameraTop` / `CameraBottom` on the head at the URDF camera frames. Nominal NAO V5 camera
    (MT9M114): 1280 x 960 px, horizontal FOV 60.9 deg, vertical FOV 47.6 deg. MuJoCo renders
    square pixels from the vertical FOV, so the rendered horizontal FOV at 4:3 is
    2 atan(4/3 tan(23.8 deg)) = 60.9 deg as well. Any smaller render size with the same 4:3
    aspect keeps the FOV (e.g. 320 x 240); `camera_intrinsics(width, height)` returns the
    matching pinhole matrix K (OpenCV optical frame).
World
    `fixture="field"`: floor plane with the field `ModelParams.field` (default hsl2026-small:
    9 m x 6 m outer, 5 cm white lines, 1 m border, goals; `naokit.field`) and a ball (free body, r = 0.05 m, 44 g).
    `fixture="template"`: the calibration template of the report - both soles welded to the
    floor at the standStraight geometry (the model's reference configuration has all leg
    joints at zero and the torso at `torso_pos`, and the welds hold that relative pose).
    `fixture="template_torso"`: the template with the torso clamped as well (a stricter
    fixture: every leg chain is then fully constrained).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from naokit.robot.description import RobotDescription, load_description
from naokit.robot.port import JOINT_NAMES
from naokit.sim import field as F

CAMERA_WIDTH = 1280  # [px] NAO V5 native
CAMERA_HEIGHT = 960
CAMERA_HFOV_DEG = 60.9
CAMERA_VFOV_DEG = 47.6
CAMERA_NAMES = {"top": "CameraTop", "bottom": "CameraBottom"}
FIXTURES = ("field", "template", "template_torso")

FOOT_LENGTH = 0.16
FOOT_WIDTH = 0.09
FOOT_BACK = 0.055  # sole extends this far behind the ankle axis [m]
FOOT_OUTWARD = 0.005  # sole centre shifted outwards [m]
SOLE_THICKNESS = 0.02
LINE_HALF_HEIGHT = 0.0001  # painted lines: 0.2 mm boxes on the floor (their top is where the field model has them)
BUMPER_DEPTH = 0.008  # bumper strip in front of the sole, 4..38 mm above the floor [m]


@dataclass(frozen=True)
class ModelParams:
    timestep: float = 0.002  # physics step [s]
    kp_leg: float = 150.0  # [N m/rad]
    kv_leg: float = 3.0  # [N m s/rad] (2 % of kp)
    kp_arm: float = 40.0
    kv_arm: float = 0.8
    kp_head: float = 40.0
    kv_head: float = 0.8
    damping_leg: float = 0.05  # passive joint damping [N m s/rad]
    damping_arm: float = 0.03
    armature_leg: float = 0.005  # reflected rotor inertia [kg m^2]
    armature_arm: float = 0.002
    frictionloss: float = 0.0  # [N m]
    sole_friction: float = 1.0  # sliding friction coefficient sole/carpet
    ball: bool = True
    solver_iterations: int = 30
    field: str = F.DEFAULT_FIELD  # field model whose lines the scene draws (naokit.field)


def _group(joint: str) -> str:
    if joint.startswith("Head"):
        return "head"
    if joint[1:4] in ("Hip", "Kne", "Ank"):
        return "leg"
    return "arm"


def actuated_joints() -> tuple[str, ...]:
    """The 25 motors (RHipYawPitch is driven by LHipYawPitch)."""
    return tuple(n for n in JOINT_NAMES if n != "RHipYawPitch")


def _v(a) -> str:
    return " ".join(f"{float(x):.9g}" for x in a)


def _quat(rot: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(rot, dtype=float).reshape(9))
    return q


def camera_rotation_mujoco(rot_camera_in_parent: np.ndarray) -> np.ndarray:
    """Orientation of a MuJoCo camera (x right, y up, looking along -z) for a NAO camera
    frame (x forward, y left, z up) with rotation `rot_camera_in_parent`."""
    m = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    return rot_camera_in_parent @ m


def camera_intrinsics(width: int = CAMERA_WIDTH, height: int = CAMERA_HEIGHT) -> np.ndarray:
    """3x3 pinhole matrix K of a rendered image (square pixels, vertical FOV 47.6 deg over the
    full image height; principal point at the image centre in OpenCV's pixel convention, pixel
    (0, 0) the centre of the top-left pixel: ((w - 1) / 2, (h - 1) / 2), as MuJoCo renders)."""
    f = (height / 2.0) / math.tan(math.radians(CAMERA_VFOV_DEG) / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def _geoms(link: str, side_y: float) -> list[str]:
    """Primitive geoms of a link (link frame)."""
    rob = 'contype="2" conaffinity="1" group="1"'
    vis = 'contype="0" conaffinity="0" group="1"'
    name = link.lstrip("LR") if link[:1] in "LR" and link[1:2].isupper() else link
    s = side_y
    if link == "torso":
        return [f'<geom name="torso" type="box" size="0.045 0.065 0.085" pos="-0.005 0 0.03" rgba="0.9 0.9 0.92 1" {rob}/>',
                '<geom name="chest" type="sphere" size="0.012" pos="0.05 0 0.055" rgba="0.2 0.2 0.2 1" contype="0" conaffinity="0" group="1"/>']
    if link == "Head":
        return [f'<geom name="head" type="sphere" size="0.055" pos="-0.005 0 0.055" rgba="0.9 0.9 0.92 1" {rob}/>',
                f'<geom name="eye_left" type="sphere" size="0.011" pos="0.046 0.027 0.06" rgba="0.2 0.2 1 1" {vis}/>',
                f'<geom name="eye_right" type="sphere" size="0.011" pos="0.046 -0.027 0.06" rgba="0.2 0.2 1 1" {vis}/>']
    if name == "Thigh":
        return [f'<geom name="{link}" type="capsule" fromto="0 0 -0.012 0 0 -0.088" size="0.03" rgba="0.9 0.9 0.92 1" {rob}/>']
    if name == "Tibia":
        return [f'<geom name="{link}" type="capsule" fromto="0 0 -0.012 0 0 -0.09" size="0.028" rgba="0.9 0.9 0.92 1" {rob}/>']
    if link in ("l_ankle", "r_ankle"):
        sole_z = -load_description().foot_height
        cx = -FOOT_BACK + FOOT_LENGTH / 2
        cy = s * FOOT_OUTWARD
        side = "left" if s > 0 else "right"
        return [
            f'<geom name="{side}_sole" type="box" size="{FOOT_LENGTH / 2} {FOOT_WIDTH / 2} {SOLE_THICKNESS / 2}" '
            f'pos="{cx} {cy} {sole_z + SOLE_THICKNESS / 2}" rgba="0.85 0.85 0.88 1" friction="__SOLE__ 0.02 0.0005" '
            f'contype="2" conaffinity="1" group="1"/>',
            f'<geom name="{side}_foot_top" type="box" size="0.055 0.038 0.014" pos="0.015 {cy} -0.012" '
            f'rgba="0.9 0.9 0.92 1" {vis}/>',
            f'<geom name="{side}_bumper" type="box" size="{BUMPER_DEPTH / 2} 0.04 0.017" '
            f'pos="{-FOOT_BACK + FOOT_LENGTH + BUMPER_DEPTH / 2} {cy} {sole_z + 0.021}" rgba="0.5 0.5 0.55 1" '
            f'contype="4" conaffinity="4" group="1"/>',
        ]
    if name == "Bicep":
        return [f'<geom name="{link}" type="capsule" fromto="0.015 0 0 0.09 {0.015 * s} 0" size="0.026" rgba="0.9 0.9 0.92 1" {rob}/>']
    if name == "ForeArm":
        return [f'<geom name="{link}" type="capsule" fromto="0 0 0 0.05 0 0" size="0.022" rgba="0.9 0.9 0.92 1" {rob}/>']
    if link in ("l_wrist", "r_wrist"):
        return [f'<geom name="{link}" type="capsule" fromto="0.005 0 0 0.06 0 -0.01" size="0.02" rgba="0.9 0.9 0.92 1" {rob}/>']
    return []


def _inertial(desc: RobotDescription, link: str) -> str:
    lk = desc.links[link]
    i = lk.inertia
    mass = max(lk.mass, 1e-4)
    if lk.mass < 1e-4:  # placeholder links (grippers): small but well-conditioned
        i = np.eye(3) * 1e-7
    full = [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]
    return f'<inertial pos="{_v(lk.com)}" mass="{mass:.9g}" fullinertia="{_v(full)}"/>'


def _body_xml(desc: RobotDescription, link: str, p: ModelParams, indent: str) -> list[str]:
    out: list[str] = []
    children = [n for n in JOINT_NAMES if desc.joints[n].parent == link]
    for jn in children:
        j = desc.joints[jn]
        child = j.child
        g = _group(jn)
        damping = p.damping_leg if g == "leg" else p.damping_arm
        armature = p.armature_leg if g == "leg" else p.armature_arm
        if jn.endswith("Hand"):
            armature = 0.0005
        side_y = 1.0 if jn.startswith("L") else -1.0
        out.append(f'{indent}<body name="{child}" pos="{_v(j.origin[:3, 3])}" quat="{_v(_quat(j.origin[:3, :3]))}">')
        out.append(f"{indent}  {_inertial(desc, child)}")
        out.append(
            f'{indent}  <joint name="{jn}" type="hinge" axis="{_v(j.axis)}" range="{j.lower:.9g} {j.upper:.9g}" '
            f'damping="{damping}" armature="{armature}" frictionloss="{p.frictionloss}" limited="true"/>'
        )
        for gx in _geoms(child, side_y):
            out.append(f"{indent}  {gx.replace('__SOLE__', str(p.sole_friction))}")
        out.extend(_frame_sites(desc, child, indent + "  "))
        out.extend(_body_xml(desc, child, p, indent + "  "))
        out.append(f"{indent}</body>")
    return out


def _frame_sites(desc: RobotDescription, link: str, indent: str) -> list[str]:
    out = []
    for name, f in desc.frames.items():
        if f.parent_link != link:
            continue
        t = f.transform_to_parent
        if name in ("CameraTop_frame", "CameraBottom_frame"):
            cam = "CameraTop" if "Top" in name else "CameraBottom"
            q = _quat(camera_rotation_mujoco(t[:3, :3]))
            out.append(f'{indent}<camera name="{cam}" pos="{_v(t[:3, 3])}" quat="{_v(q)}" fovy="{CAMERA_VFOV_DEG}"/>')
        if name in ("ImuTorsoAccelerometer_frame",):
            out.append(f'{indent}<site name="imu" pos="{_v(t[:3, 3])}" quat="{_v(_quat(t[:3, :3]))}" size="0.005"/>')
        if name in ("l_sole", "r_sole"):
            out.append(f'{indent}<site name="{name}" pos="{_v(t[:3, 3])}" size="0.005"/>')
    return out


def _field_xml(name: str | None = None) -> list[str]:
    fld = F.field_model(name)
    out = []
    hx = fld.half_length + fld.border
    hy = fld.half_width + fld.border
    out.append(f'<geom name="floor" type="plane" size="{hx} {hy} 0.05" material="carpet" contype="1" conaffinity="2" condim="3"/>')
    for k, (x0, y0, x1, y1) in enumerate(F.field_line_segments(fld)):
        length = math.hypot(x1 - x0, y1 - y0) + fld.line_width
        yaw = math.atan2(y1 - y0, x1 - x0)
        out.append(
            f'<geom name="line{k}" type="box" size="{length / 2:.6g} {fld.line_width / 2} {LINE_HALF_HEIGHT}" '
            f'pos="{(x0 + x1) / 2:.6g} {(y0 + y1) / 2:.6g} {LINE_HALF_HEIGHT}" euler="0 0 {yaw:.6g}" rgba="1 1 1 1" '
            f'contype="0" conaffinity="0" group="2"/>'
        )
    r = fld.goal_post_diameter / 2
    for s in (-1.0, 1.0):
        gx = s * (fld.half_length + r)
        for py in (-1.0, 1.0):
            y = py * (fld.goal_inner_width / 2 + r)
            out.append(f'<geom name="post{int(s)}{int(py)}" type="cylinder" size="{r} {fld.goal_height / 2}" '
                       f'pos="{gx} {y} {fld.goal_height / 2}" rgba="1 1 1 1" contype="5" conaffinity="2"/>')
        out.append(f'<geom name="bar{int(s)}" type="cylinder" size="{r} {fld.goal_inner_width / 2 + 2 * r}" '
                   f'pos="{gx} 0 {fld.goal_height}" euler="1.5707963 0 0" rgba="1 1 1 1" contype="5" conaffinity="2"/>')
    return out


def build_mjcf(
    params: ModelParams | None = None,
    fixture: str = "field",
    torso_pos: tuple[float, float, float] = (0.0, 0.0, 0.35),
    ball_pos: tuple[float, float] = (0.0, 0.0),
    desc: RobotDescription | None = None,
) -> str:
    """MJCF of the robot in `fixture` (see `FIXTURES`). `torso_pos` is the torso's
    reference position (qpos0; for the template: where the template holds it)."""
    p = params or ModelParams()
    d = desc or load_description()
    if fixture not in FIXTURES:
        from naokit.errors import InputError

        raise InputError(f"fixture: expected one of {', '.join(FIXTURES)}, got {fixture!r}")
    lines = [
        '<mujoco model="nao_h25_v5">',
        '  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>',
        f'  <option timestep="{p.timestep}" integrator="implicitfast" iterations="{p.solver_iterations}" ls_iterations="10"/>',
        '  <size memory="2M"/>',
        '  <statistic extent="4" center="0 0 0.3"/>',
        f'  <visual><global offwidth="{CAMERA_WIDTH}" offheight="{CAMERA_HEIGHT}"/>'
        '<map znear="0.0025" zfar="6"/><quality shadowsize="0"/>'
        '<headlight ambient="0.45 0.45 0.45" diffuse="0.4 0.4 0.4" specular="0 0 0"/></visual>',
        "  <asset>",
        '    <texture name="hall" type="skybox" builtin="gradient" rgb1="0.75 0.75 0.78" rgb2="0.35 0.35 0.4" width="64" height="64"/>',
        '    <material name="carpet" rgba="0.13 0.5 0.17 1" specular="0" shininess="0"/>',
        "  </asset>",
        "  <worldbody>",
        '    <light name="sun" directional="true" pos="0 0 6" dir="0 0 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>',
    ]
    lines += ["    " + s for s in _field_xml(p.field)]
    lines.append(f'    <body name="torso" pos="{_v(torso_pos)}">')
    lines.append('      <freejoint name="root"/>')
    lines.append(f"      {_inertial(d, 'torso')}")
    lines += ["      " + g for g in _geoms("torso", 0.0)]
    lines += _frame_sites(d, "torso", "      ")
    lines += _body_xml(d, "torso", p, "      ")
    lines.append("    </body>")
    if p.ball and fixture == "field":
        lines.append(f'    <body name="ball" pos="{ball_pos[0]} {ball_pos[1]} {F.BALL_RADIUS}">')
        lines.append('      <freejoint name="ball"/>')
        i = 2.0 / 3.0 * F.BALL_MASS * F.BALL_RADIUS**2  # thin-shell sphere
        lines.append(f'      <inertial pos="0 0 0" mass="{F.BALL_MASS}" diaginertia="{i} {i} {i}"/>')
        lines.append(f'      <geom name="ball" type="sphere" size="{F.BALL_RADIUS}" rgba="0.95 0.95 0.95 1" '
                     'contype="7" conaffinity="7" condim="6" friction="0.7 0.005 0.0015"/>')
        lines.append("    </body>")
    lines.append("  </worldbody>")
    lines.append("  <equality>")
    lines.append('    <joint name="hip_yaw_pitch_coupling" joint1="RHipYawPitch" joint2="LHipYawPitch" '
                 'polycoef="0 1 0 0 0" solref="0.004 1"/>')
    if fixture in ("template", "template_torso"):
        lines.append('    <weld name="template_left" body1="l_ankle" solref="0.004 1"/>')
        lines.append('    <weld name="template_right" body1="r_ankle" solref="0.004 1"/>')
    if fixture == "template_torso":
        lines.append('    <weld name="template_torso" body1="torso" solref="0.004 1"/>')
    lines.append("  </equality>")
    lines.append("  <actuator>")
    for n in actuated_joints():
        g = _group(n)
        kp, kv = {"leg": (p.kp_leg, p.kv_leg), "arm": (p.kp_arm, p.kv_arm), "head": (p.kp_head, p.kv_head)}[g]
        eff = d.joints[n].effort
        lines.append(f'    <position name="{n}" joint="{n}" kp="{kp}" kv="{kv}" forcerange="{-eff} {eff}"/>')
    lines.append("  </actuator>")
    lines.append("  <sensor>")
    lines.append('    <gyro name="gyro" site="imu"/>')
    lines.append('    <accelerometer name="accel" site="imu"/>')
    lines.append("  </sensor>")
    lines.append("</mujoco>")
    return "\n".join(lines)
