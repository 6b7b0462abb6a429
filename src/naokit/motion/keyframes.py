"""Keyframe motions: joint-space interpolation through key postures, driven through the
`Robot` port (position targets + stiffness), one target per control cycle.

A `KeyFrame` is a full posture (26,) [rad], a stiffness vector (26,) in [0, 1] and the time
[s] to move there from the previous frame. `KeyframePlayer(robot, frames)` starts from the
robot's *measured* joint angles (so a motion can begin from whatever pose the robot is in), clips that
start and the key postures to the joint ranges and interpolates each joint with a smooth step (zero velocity at every key posture); the
stiffness is interpolated linearly. A key frame may carry a gate (`pitch_below` or
`pitch_above`, with `max_hold`): its posture is held until |IMU pitch| is below `pitch_below`
(or the signed pitch is above `pitch_above`), at most `max_hold` seconds longer (closed-loop timing, as the teams' keyframe engines wait for the body angle;
with `end_below` a gate still closed then ends the motion if the pitch is below it, `gate_failed`). `cycle()` commands one control cycle and returns True
while the motion runs; the caller steps the robot (as for the walking engine). A key frame's
`accel_gate` makes its gate read the pitch from the accelerometer's gravity direction (`GravityPitch`) instead of
the filtered IMU angle. A key frame's
`abort_tilt` ends the motion early (`aborted`) when the IMU tilt (`imu_tilt`) passes it while
that frame plays: the closed-loop check that a phase has brought the body where it should be.
A key frame's `balance` (P, D) adds sagittal feedback while it plays: both hip pitches get
P * angleY + D * gyroY [rad] on top of the interpolated posture (the torso pitching forwards
extends the hips, which rights it; as the stabilisation gains of the teams' keyframe engines).

`pose(...)` builds a symmetric posture from left-side values in degrees (the right side is
mirrored: roll and yaw joints change sign), which is how key postures are written here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from naokit.robot.description import load_description
from naokit.robot.port import JOINT_INDEX, JOINT_NAMES, Robot

N = len(JOINT_NAMES)
_MIRROR_SIGN = {"ShoulderPitch": 1, "ShoulderRoll": -1, "ElbowYaw": -1, "ElbowRoll": -1, "WristYaw": -1,
                "Hand": 1, "HipYawPitch": 1, "HipRoll": -1, "HipPitch": 1, "KneePitch": 1,
                "AnklePitch": 1, "AnkleRoll": -1}
ARM = ("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw", "Hand")
LEG = ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")


def pose(head=(0.0, 0.0), arm=(90.0, 10.0, -90.0, -10.0, 0.0, 0.0), leg=(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
         right_arm=None, right_leg=None) -> np.ndarray:
    """Posture (26,) [rad] from degrees: head (yaw, pitch); arm/leg as the LEFT side's values
    in `ARM`/`LEG` order, mirrored to the right unless `right_arm`/`right_leg` (also given
    as left-side values, mirrored) say otherwise."""
    q = np.zeros(N)
    q[JOINT_INDEX["HeadYaw"]], q[JOINT_INDEX["HeadPitch"]] = math.radians(head[0]), math.radians(head[1])
    for names, left, right in ((ARM, arm, right_arm or arm), (LEG, leg, right_leg or leg)):
        if len(left) != 6 or len(right) != 6:
            raise ValueError("pose: arm and leg take 6 values each")
        for suf, lv, rv in zip(names, left, right, strict=True):
            q[JOINT_INDEX["L" + suf]] = math.radians(lv)
            q[JOINT_INDEX["R" + suf]] = _MIRROR_SIGN[suf] * math.radians(rv)
    return q


def stiffness(legs: float = 1.0, arms: float = 1.0, head: float = 0.6) -> np.ndarray:
    s = np.empty(N)
    for i, n in enumerate(JOINT_NAMES):
        s[i] = head if n.startswith("Head") else legs if n[1:] in LEG else arms
    return s


@dataclass(frozen=True)
class KeyFrame:
    duration: float  # [s] from the previous key posture to this one
    angles: np.ndarray  # (26,) [rad]
    stiffness: np.ndarray  # (26,) in [0, 1]
    name: str = ""
    # a gate: hold this key posture until the IMU pitch |angleY| is below `pitch_below` [rad]
    # (the body has rocked far enough), at most `max_hold` seconds
    pitch_below: float | None = None
    max_hold: float = 0.0
    # the other gate: hold until the IMU pitch angleY (signed, forwards > 0) is above `pitch_above` [rad]
    pitch_above: float | None = None
    # closed loop: abort the motion when the IMU torso tilt exceeds `abort_tilt` [rad] while this
    # key frame plays (the body is falling; the caller takes over, e.g. with a safe fall)
    abort_tilt: float | None = None
    # sagittal feedback (P [rad/rad], D [rad s/rad]) on both hip pitches from the IMU pitch
    balance: tuple[float, float] | None = None
    # when the gate is still closed after `max_hold` and the signed IMU pitch is below this [rad]: end the
    # motion there (`gate_failed`; the caller reads where the body is and chooses what to do) instead
    # of going on with the next key frame
    end_below: float | None = None
    # end the motion (`gate_failed`) as soon as the signed IMU pitch falls below this [rad] while this
    # key frame plays (e.g. a body lying chest down that rocks back up)
    stop_below: float | None = None
    # go on with the next key frame as soon as the signed IMU pitch is above this [rad] while this key frame
    # plays (before its duration is over): the next phase starts the moment the IMU confirms this one worked
    advance_above: float | None = None
    # the gates (`pitch_below`, `pitch_above`) read the body pitch from the accelerometer's gravity direction
    # (`GravityPitch`: averaged over a few cycles, trusted only near 1 g) instead of the filtered IMU angle, which
    # lags far behind during fast whole-body rotations; while the accelerometer is not trusted the gate stays shut
    accel_gate: bool = False


_HIP_PITCH = (JOINT_INDEX["LHipPitch"], JOINT_INDEX["RHipPitch"])


def imu_tilt(imu) -> float:
    """Torso tilt [rad] from the vertical by the IMU angles (0 upright, pi/2 lying, > pi/2 head
    down): the angle whose cosine is the torso z axis' vertical component cos(angleX) cos(angleY)."""
    return math.acos(max(-1.0, min(1.0, math.cos(float(imu.angle_x)) * math.cos(float(imu.angle_y)))))


G = 9.81  # [m/s^2]
GRAVITY_WINDOW = 5  # control cycles the accelerometer is averaged over (50 ms at 100 Hz)
GRAVITY_TOLERANCE = 0.15  # the averaged specific force must be within this fraction of 1 g to be trusted


class GravityPitch:
    """The torso pitch [rad] (forwards > 0, as angleY) from the direction of gravity the accelerometer measures:
    atan2(-a_x, hypot(a_y, a_z)) of the accelerometer averaged over the last `window` cycles. Only trusted
    (`pitch()` not None) while the averaged specific force is within `tolerance` of 1 g, i.e. the torso is not
    being accelerated hard (a throw, an impact), when the reading is gravity alone. Unlike an integrating angle
    filter it has no memory beyond the window, so it cannot drift during fast rotations."""

    def __init__(self, window: int = GRAVITY_WINDOW, tolerance: float = GRAVITY_TOLERANCE) -> None:
        self.window, self.tolerance = int(window), float(tolerance)
        self._buf: list[np.ndarray] = []

    def update(self, accel) -> None:
        self._buf.append(np.asarray(accel, dtype=float).copy())
        if len(self._buf) > self.window:
            self._buf.pop(0)

    def pitch(self) -> float | None:
        if len(self._buf) < self.window:
            return None
        a = np.mean(self._buf, axis=0)
        if abs(float(np.linalg.norm(a)) - G) > self.tolerance * G:
            return None
        return math.atan2(-float(a[0]), math.hypot(float(a[1]), float(a[2])))


def total_duration(frames: list[KeyFrame]) -> float:
    return float(sum(f.duration for f in frames))


class KeyframePlayer:
    """Plays `frames` on `robot`, one command per control cycle (see the module docstring)."""

    def __init__(self, robot: Robot, frames: list[KeyFrame], start: np.ndarray | None = None) -> None:
        if not frames:
            raise ValueError("KeyframePlayer: no key frames")
        for f in frames:
            if f.duration < 0 or f.angles.shape != (N,) or f.stiffness.shape != (N,):
                raise ValueError(f"KeyframePlayer: bad key frame {f.name!r}")
        self.robot = robot
        lo, hi = load_description().limits()
        # key postures are written in round degrees: keep them inside this body's joint ranges
        self.frames = [replace(f, angles=np.clip(f.angles, lo, hi)) for f in frames]
        self._lo, self._hi = lo, hi
        self.dt = float(robot.dt)
        q0 = np.asarray(robot.joint_angles(), dtype=float).copy() if start is None else np.asarray(start, float)
        # the measured start (encoder noise and offsets) can lie just outside a joint's range, e.g. a hand
        # at -0.01: start from the nearest reachable posture so no target beyond the limits is ever sent
        self._from = np.clip(q0, lo, hi)
        self._s_from = self.frames[0].stiffness
        self.index = 0
        self.t = 0.0  # time in the current segment [s]
        self.elapsed = 0.0
        self.done = False
        self.aborted = False  # a key frame's `abort_tilt` was exceeded
        self.gate_failed = False  # a key frame with `end_if_gate_fails` ended the motion
        self.gravity = GravityPitch()  # fed every cycle, read by key frames with `accel_gate`

    @property
    def current(self) -> str:
        return self.frames[min(self.index, len(self.frames) - 1)].name

    def target(self) -> tuple[np.ndarray, np.ndarray]:
        f = self.frames[self.index]
        u = 1.0 if f.duration <= 0 else min(1.0, self.t / f.duration)
        w = u * u * (3.0 - 2.0 * u)
        return self._from + w * (f.angles - self._from), self._s_from + u * (f.stiffness - self._s_from)

    def _gated(self, f: KeyFrame) -> bool:
        if f.accel_gate:
            pitch = self.gravity.pitch()
            if pitch is None:
                return True  # the accelerometer does not show gravity alone: hold
        else:
            pitch = float(self.robot.imu().angle_y)
        return (f.pitch_below is not None and abs(pitch) > f.pitch_below) or \
            (f.pitch_above is not None and pitch < f.pitch_above)

    def cycle(self) -> bool:
        """Command one control cycle; False once the last key posture has been reached."""
        if self.done:
            if not self.aborted:  # hold the last key posture (an aborted motion commands nothing)
                f = self.frames[-1]
                self.robot.command(f.angles, f.stiffness)
            return False
        self.t += self.dt
        self.elapsed += self.dt
        self.gravity.update(self.robot.imu().accel)
        q, s = self.target()
        f = self.frames[self.index]
        if f.balance is not None:
            imu = self.robot.imu()
            dq = f.balance[0] * float(imu.angle_y) + f.balance[1] * float(imu.gyro[1])
            q = q.copy()
            for i in _HIP_PITCH:
                q[i] = min(self._hi[i], max(self._lo[i], q[i] + dq))
        self.robot.command(q, s)
        if f.abort_tilt is not None and imu_tilt(self.robot.imu()) > f.abort_tilt:
            self.aborted = self.done = True
            return False
        if f.stop_below is not None and float(self.robot.imu().angle_y) < f.stop_below:
            self.gate_failed = True  # ended here, holding the posture commanded now
            self.frames = self.frames[:self.index] + [replace(f, angles=q, stiffness=s)]
            self.done = True
            return True
        if f.advance_above is not None and self.t < f.duration - 1e-9 and float(self.robot.imu().angle_y) > f.advance_above:
            self._next_frame(q, s)  # the next key frame starts from the posture commanded now
            return True
        if self.t >= f.duration - 1e-9:
            if self._gated(f):
                if self.t < f.duration + f.max_hold - 1e-9:
                    return True  # gated: hold the key posture a little longer
                if f.end_below is not None and float(self.robot.imu().angle_y) < f.end_below:
                    # the body never got there: end here, holding this posture
                    self.gate_failed = True
                    self.frames = self.frames[:self.index + 1]
                    self.done = True
                    return True
            self._next_frame(f.angles, f.stiffness)
        return True

    def _next_frame(self, q: np.ndarray, s: np.ndarray) -> None:
        """Go on to the next key frame, interpolating from posture `q` / stiffness `s`."""
        self._from, self._s_from = q, s
        self.index += 1
        self.t = 0.0
        if self.index >= len(self.frames):
            self.done = True
            self.index = len(self.frames) - 1
