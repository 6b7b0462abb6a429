"""Walking odometry from the measured joint angles and the support foot (as on the NAO).

Each cycle the forward kinematics of the *measured* (calibrated) joint angles gives the
support sole in the torso frame; the torso is levelled with the IMU's filtered body angles
(angleX, angleY), as on the NAO (`level="foot"` instead assumes the support sole lies flat;
in the simulator the soles rock on their edges and that was worse: -11 % vs -5 % distance).
The support foot is the one the foot pressure sensors say carries clearly more weight
(chosen by the engine). The support foot is assumed not to move on the floor: the torso's
odometry pose is the support foot's odometry pose composed with the inverse of the
support foot's (levelled, ground-projected) pose in the torso frame. When the support
changes, the new support foot's odometry pose is fixed from the current torso pose.

So everything the kinematics does not know makes the odometry wrong, as the report
explains (4.1): joint offsets (the encoders report angles the joints do not have) and foot
slip or rotation on the floor.

Rotation (`rotation`, default "gyro"): the pose `torso` takes its translation from the legs
as above and its rotation from the gyro (`naokit.walk.odometry_gyro`: the yaw rate about the
world vertical, the zero-rate bias estimated from readings at standstill before the walk,
`standstill(imu)`): each cycle the legs' torso displacement, in the previous torso frame, is
laid out along the gyro heading. The gyro sees the turn the robot really makes, the legs do
not. `rotation="legs"` is the report's odometry (rotation from the legs too). Both are always
computed: `legs` is the kinematic pose, `gyro_pose` the gyro-rotation pose; without a gyro
bias (no standstill, the robot moving while it should stand, non-finite readings) the gyro
pose falls back to the legs' rotation for those cycles (`gyro.fallback` says why,
`gyro.rejected` counts the cycles) - never a NaN pose.
"""

from __future__ import annotations

import math

import numpy as np

from naokit.robot.kinematics import pose_sole_to_torso
from naokit.rotations import rot_x, rot_y, rot_z
from naokit.walk.footsteps import LEFT, RIGHT, Pose2D
from naokit.walk.odometry_gyro import GyroYaw

ROTATIONS = ("gyro", "legs")


def _rot_xy(roll: float, pitch: float) -> np.ndarray:
    return rot_y(pitch) @ rot_x(roll)


def sole_on_ground(side: str, q: np.ndarray, roll: float | None = None, pitch: float | None = None,
                   desc=None) -> Pose2D:
    """The sole's planar pose relative to the torso's ground projection. The torso is levelled
    with (roll, pitch) [rad] if given, else by assuming this sole is flat on the floor."""
    t = pose_sole_to_torso(side, q, desc)
    if roll is None or pitch is None:
        # world (yaw-free) <- torso: undo the sole's tilt; keep the yaw about the sole normal
        r_ts = t[:3, :3]
        yaw = math.atan2(r_ts[1, 0], r_ts[0, 0])
        r = rot_z(yaw) @ r_ts.T
    else:
        r = _rot_xy(roll, pitch)
    p = r @ t[:3, 3]
    x_axis = r @ t[:3, 0]
    return Pose2D(float(p[0]), float(p[1]), math.atan2(x_axis[1], x_axis[0]))


class Odometry:
    """Torso pose [m, rad] in the odometry frame, integrated over support-foot changes."""

    def __init__(self, start: Pose2D | None = None, desc=None, level: str = "imu", rotation: str = "gyro",
                 dt: float = 0.01, gyro: GyroYaw | None = None):
        if rotation not in ROTATIONS:
            raise ValueError(f"Odometry: rotation must be one of {', '.join(ROTATIONS)}, got {rotation!r}")
        self.desc = desc
        self.level = level
        self.rotation = rotation
        self.legs = start or Pose2D()  # rotation and translation from the legs (the report's)
        self.gyro_pose = self.legs  # translation from the legs, rotation from the gyro
        self.gyro = gyro or GyroYaw(dt)
        self._calibrated = False
        self.support: str | None = None
        self._support_pose: Pose2D | None = None
        self.distance = 0.0  # summed translation [m]

    @property
    def torso(self) -> Pose2D:
        """The odometry pose (`rotation` chooses the gyro's or the legs' rotation)."""
        return self.gyro_pose if self.rotation == "gyro" else self.legs

    def standstill(self, imu) -> None:
        """One IMU reading while the robot stands still before the walk (the gyro bias)."""
        self.gyro.standstill(imu.gyro)

    def restarted(self, start: Pose2D | None = None) -> Odometry:
        """A new odometry from `start` that keeps the standstill readings (and the settings)."""
        return Odometry(start, self.desc, self.level, self.rotation, self.gyro.dt, self.gyro.restarted())

    def update(self, q_measured: np.ndarray, roll: float, pitch: float, support: str, gyro=None) -> Pose2D:
        """One cycle: measured joints (26,), IMU roll/pitch [rad], current support foot, and the
        gyro reading [rad/s] (3,) (None: rotation from the legs)."""
        if not self._calibrated:
            self._calibrated = True
            self.gyro.calibrate()
        prev = self.legs
        if support not in (LEFT, RIGHT):
            support = self.support or LEFT
        if self._support_pose is not None and self.support in (LEFT, RIGHT):
            # move the torso with the foot that carried it until now
            old = self._sole(self.support, q_measured, roll, pitch)
            new = self._support_pose.compose(old.inverse())
            self.distance += math.hypot(new.x - self.legs.x, new.y - self.legs.y)
            self.legs = new
        if support != self.support or self._support_pose is None:
            # the new support foot stays where the kinematics put it now
            self._support_pose = self.legs.compose(self._sole(support, q_measured, roll, pitch))
            self.support = support
        d = self.legs.relative_to(prev)
        dth = self.gyro.heading_change(gyro, roll, pitch) if gyro is not None else None
        self.gyro_pose = self.gyro_pose.compose(Pose2D(d.x, d.y, d.theta if dth is None else dth))
        return self.torso

    def _sole(self, side: str, q: np.ndarray, roll: float, pitch: float) -> Pose2D:
        if self.level == "imu":
            return sole_on_ground(side, q, roll, pitch, self.desc)
        return sole_on_ground(side, q, desc=self.desc)
