"""Get-up motions from the front (prone) and from the back (supine), as keyframe motions
(`naokit.motion.keyframes`) on the `Robot` port.

The key postures are naokit's own, written for this robot's joint ranges and torques after
the sequence the teams' published get-up motions follow (B-Human/NaoTH: arms take the weight,
legs are pulled under the body, the robot rocks back onto its feet into a deep squat, then
stands up); from the back the robot first sits up on its arms behind it, spreads its legs like
a frog and tips forwards over them onto its front, and the front get-up follows (the teams'
other route from the back, rolling onto the front first; the sit-up is B-Human's: hips bridged
so the arms get under the back, then elbows and hips together).

Closed loop: the key frames after the rock back carry an abort gate (`KeyFrame.abort_tilt`):
when the IMU says the body is falling instead of rising (tilt beyond `ABORT_TILT`, or beyond
`FACE_DOWN_TILT` while rocking back), the motion stops, the fall guard's safe fall
(`naokit.motion.fall.FallGuard`) takes over until the robot lies still, and the next attempt
starts from the side it now lies on with the next rock-back variant (`ROCK_BACK`). While the
squat closes and the robot stands, the hips get sagittal feedback from the IMU pitch
(`KeyFrame.balance`, `BALANCE`): a torso pitching forwards is righted before it tips the robot
over. The back motion's tip onto the front is gated on the IMU pitch (`pitch_above`).

`lying_side(imu) -> "front" | "back" | None` tells the side from the IMU angles;
`getup_frames(side, variant=0) -> list[KeyFrame]`; `GetUp(robot)` chooses the side from the IMU
and plays the motion (`cycle()` True while it runs, `side`, `first_side`, `player`, `attempts`,
`aborts`, `rolls`, `done`).
"""

from __future__ import annotations

import math

import numpy as np

from naokit.motion.fall import STILL_RATE, STILL_S, FallGuard
from naokit.motion.keyframes import KeyFrame, KeyframePlayer, pose, stiffness
from naokit.robot.port import Robot
from naokit.robot.postures import posture

SIDES = ("front", "back")
LYING_TILT = math.radians(50.0)  # pitch beyond this (IMU angleY) = lying on the front/back
SAFE_FALL_MAX_S = 1.5  # [s] at most this long in the safe fall after an aborted motion
SETTLE_MAX_S = 1.0  # [s] at most this long waiting for the body to be still between two motions
# the back motion ends with the robot tipped onto its front: chest down at least this far (IMU pitch)
ROLLED_TILT = math.radians(25.0)


def lying_side(imu) -> str | None:
    if imu.angle_y > LYING_TILT:
        return "front"
    if imu.angle_y < -LYING_TILT:
        return "back"
    return None


# sagittal feedback (naokit.motion.keyframes.KeyFrame.balance) while closing the squat and standing up
# (P [rad/rad], D [rad s/rad]; chosen on tuning seeds 1-30: front 29/30, against 28/30 without it - the
# failures had been robots falling forwards out of the squat)
BALANCE = (0.5, 0.05)


def _stand_frames(after_squat: float = 0.8) -> list[KeyFrame]:
    stand = posture("walkingStand")
    return [KeyFrame(after_squat, stand.angles, stiffness(1.0, 0.8), "stand", balance=BALANCE)]


# the rock back from the crouch (hands and feet on the floor) onto the feet, in three variants:
# it is a throw whose outcome depends on the robot's torque (battery, motor temperature, gear
# friction: with those three realism sources off the original (last) variant alone stands up
# far more often), and no one variant suits every robot; attempt k plays ROCK_BACK[k % 3]
# (naokit's own figures: the first two found by random search on tuning seeds 101-114, the order
# chosen on the same seeds - see docs/getup-world.md)
ROCK_BACK = (
    # (hands off: duration, shoulder pitch, HipYawPitch, knee, ankle pitch;
    #  squat: duration, shoulder pitch, hip pitch, ankle pitch) [s, deg]
    (0.32, -10.5, -52.0, 104.0, -39.0, 0.54, 64.5, -73.0, -21.0),
    (0.32, -19.5, -55.5, 101.5, -35.0, 0.56, 60.0, -75.0, -23.5),
    (0.4, 0.0, -55.0, 100.0, -20.0, 0.5, 100.0, -70.0, -15.0),  # the original rock back
)
# after the rock back the torso must be on its way up: a tilt beyond this means the body is
# falling (forwards on the face or backwards), and the motion is aborted for a safe fall
ABORT_TILT = math.radians(60.0)
# while rocking back from the crouch (torso about horizontal, tilt ~90 deg), a tilt beyond this
# means the head is going down: the rock back failed and the robot falls on its face
FACE_DOWN_TILT = math.radians(105.0)


def _front(variant: int = 0) -> list[KeyFrame]:
    s = stiffness(1.0, 1.0)
    d_ho, a_ho, hyp_ho, k_ho, ap_ho, d_sq, a_sq, hp_sq, ap_sq = ROCK_BACK[variant % len(ROCK_BACK)]
    return [
        KeyFrame(0.3, pose((0, -30), (90, 75, -90, -5, 0, 0), (0, 0, 0, 0, 0, 0)), s, "free arms"),
        KeyFrame(0.3, pose((0, -30), (70, 70, -120, -5, 0, 0), (0, 0, -20, 50, -30, 0)), s, "arms to the side"),
        KeyFrame(0.3, pose((0, -30), (-15, 70, -120, -10, 0, 0), (-5, 0, -85, 121, -50, 0)), s, "knees in"),
        KeyFrame(0.35, pose((0, -30), (-15, 70, -120, -70, 0, 0), (0, 0, -58, 45, -68, 0)), s, "plank"),
        KeyFrame(0.3, pose((0, -30), (-40, -5, -90, -88, 0, 0), (-30, -18, -88, -5, -10, -20)), s, "push up"),
        KeyFrame(d_ho, pose((0, -30), (a_ho, 0, -120, -2, 0, 0), (hyp_ho, -20, -88, k_ho, ap_ho, 5),
                            right_leg=(hyp_ho, -20, -88, k_ho - 15, ap_ho + 28, 7)), s, "hands off"),
        KeyFrame(d_sq, pose((0, -30), (a_sq, 20, 0, -5, 0, 0), (-50, 0, hp_sq, 100, ap_sq, -5)), s, "squat, arms push",
                 pitch_below=math.radians(35.0), max_hold=0.8, abort_tilt=FACE_DOWN_TILT),
        KeyFrame(0.4, pose((0, 0), (90, 30, 0, -2, 0, 0), (-40, 0, -60, 121, -41, 0)), s, "sit wide",
                 abort_tilt=ABORT_TILT),
        KeyFrame(0.5, pose((0, 0), (90, 7, 0, -2, 0, 0), (0, 0, -55, 121, -67, 0)), s, "squat closed",
                 abort_tilt=ABORT_TILT, balance=BALANCE),
    ] + _stand_frames(0.6)


# lying down flat after the tip: (legs back: duration, shoulder pitch, shoulder roll, elbow roll, HipYawPitch,
# hip roll, hip pitch, knee, ankle pitch, leg stiffness, arm stiffness; lie flat: duration, arm stiffness)
LIE = (0.6, 30.0, 20.0, -23.0, -65.0, 45.0, 0.0, 0.0, 0.0, 0.8, 0.3, 0.5, 0.3)


def _back() -> list[KeyFrame]:
    """From the back: sit up on the arms behind the body, then tip forwards over frog-spread
    legs onto the front (the front get-up follows, see `GetUp`). The arms cannot sit the robot
    up alone (shoulder pitch 1.33 N m) and hip flexion alone lifts the lighter legs: the hips
    first bridge so the arms get under the back, then elbows and hips work together."""
    s = stiffness(1.0, 1.0)
    soft_legs = stiffness(0.94, 1.0)  # the hips must not lift the legs while the arms push
    tucked = (119, 8.48, -22.46, -88, 0, 0)
    # figures from random searches (see docs/getup-world.md); the motion is sensitive to them
    return [
        KeyFrame(0.4, pose((0, 29), tucked, (0, 0, 27, 90, 0, 0)), s, "bridge"),
        KeyFrame(0.45, pose((0, 29), tucked, (0, 0, -30, 4.03, 0, 0)), s, "arms under"),
        KeyFrame(0.63, pose((0, 29), (115.77, 8, 90, -32.37, 0, 0), (0, 0, -65.34, 0, -60, 0)), soft_legs, "push up"),
        KeyFrame(0.47, pose((0, 29), (119, 8, 90, -2, 0, 0), (0, 0, -85.09, 0, -60, 0)), soft_legs, "sit"),
        KeyFrame(0.35, pose((0, 29), (-51.83, 2.17, 90, -2, 0, 0), (-65, 19.98, -78.68, 80.42, -9.49, 40.66)), s,
                 "frog legs"),
        KeyFrame(1.0, pose((0, -6.18), (-60, -15, 90, -23.59, 0, 0), (-65, 45, -83.75, 0, -67.85, -2.72)), s,
                 "tip forwards", pitch_above=math.radians(65.0), max_hold=1.0),
        # legs back first, keeping them spread, arms relaxed (pressed overhead they would lever the body back over)
        KeyFrame(LIE[0], pose((0, -20), (LIE[1], LIE[2], 90, LIE[3], 0, 0), (LIE[4], LIE[5], LIE[6], LIE[7], LIE[8], 0)),
                 stiffness(LIE[9], LIE[10]), "legs back"),
        KeyFrame(LIE[11], pose((0, -20), (90, 40, -90, -30, 0, 0), (0, 0, 0, 0, 0, 0)), stiffness(0.8, LIE[12]), "lie flat"),
    ]


def getup_frames(side: str, variant: int = 0) -> list[KeyFrame]:
    """The key frames from `side`; `variant` picks the rock back (`ROCK_BACK`) of the front."""
    if side == "front":
        return _front(variant)
    if side == "back":
        return _back()
    raise ValueError(f"side: expected front or back, got {side!r}")


class GetUp:
    """Stand up from lying: the side from the IMU, then the key frames of that side. From the
    back the get-up has two motions: the back motion sits up and tips the robot onto its front,
    then (once it lies still, `SETTLE_MAX_S`) the front motion stands it up - one attempt.
    When a motion is aborted (safe fall, see the module docstring) or ends with the robot still
    lying (the IMU pitch beyond `LYING_TILT`), it tries again from the side it now lies on with
    the next variant, up to `attempts` attempts in all. `first_side` is the side read at the
    start, `side` the side of the motion playing now."""

    def __init__(self, robot: Robot, side: str | None = None, attempts: int = 3) -> None:
        self.robot = robot
        self.side = side or lying_side(robot.imu())
        self.first_side = self.side
        self.attempts = 0
        self.max_attempts = int(attempts)
        self.player = None
        self.falling: FallGuard | None = None  # the safe fall after an aborted motion
        self.falling_t = 0.0
        self.settle_t: float | None = None  # waiting for the body to be still between two motions
        self._still = 0.0
        self.aborts = 0
        self.rolls = 0  # back motions that ended with the robot on its front
        self.finished = False  # the last motion has ended (standing, or given up after `attempts`)
        if self.side:
            self._begin(self.side)

    def _begin(self, side: str, new_attempt: bool = True) -> None:
        self.side = side
        self.player = KeyframePlayer(self.robot, getup_frames(side, self.attempts - (0 if new_attempt else 1)))
        if new_attempt:
            self.attempts += 1
        self.falling = None
        self.settle_t = None

    def _settled(self) -> bool:
        """Hold the last posture until the gyro is quiet for `STILL_S` (at most `SETTLE_MAX_S`)."""
        self.player.cycle()  # a finished motion holds its last key posture
        rate = float(np.linalg.norm(np.asarray(self.robot.imu().gyro, dtype=float)))
        self._still = self._still + self.robot.dt if rate < STILL_RATE else 0.0
        self.settle_t += self.robot.dt
        return self._still >= STILL_S or self.settle_t >= SETTLE_MAX_S

    def cycle(self) -> bool:
        """One control cycle; False once the last motion has ended (standing or given up)."""
        if self.player is None or self.finished:
            return False
        if self.falling is not None:  # an aborted motion: safe fall, then try again once still
            self.falling.cycle()
            if self.falling.state != "lying" and self.falling_t < SAFE_FALL_MAX_S:
                self.falling_t += self.robot.dt
                return True
            self.falling = None
        elif self.settle_t is not None:
            if not self._settled():
                return True
            self.settle_t = None
            self.rolls += 1
            self._begin("front", new_attempt=False)  # the back get-up goes on from the front
            return self.player.cycle()
        elif self.player.cycle():
            return True
        elif self.player.aborted:
            self.aborts += 1
            self.falling, self.falling_t = FallGuard(self.robot), 0.0
            self.falling.cycle()
            return True
        elif self.side == "back" and float(self.robot.imu().angle_y) > ROLLED_TILT:
            self.settle_t, self._still = 0.0, 0.0  # tipped onto the front: settle, then the front motion
            return True
        again = lying_side(self.robot.imu())
        if again is not None and self.attempts < self.max_attempts:
            self._begin(again)
            return self.player.cycle()
        self.finished = True
        return False

    @property
    def done(self) -> bool:
        """True once the get-up has ended (standing, or given up after `attempts`)."""
        return self.player is None or self.finished
