"""Get-up motions from the front (prone) and from the back (supine), as keyframe motions
(`naokit.motion.keyframes`) on the `Robot` port.

The key postures are naokit's own, written for this robot's joint ranges and torques after
the sequence the teams' published get-up motions follow (B-Human/NaoTH: arms take the weight,
legs are pulled under the body, the robot rocks back onto its feet into a deep squat, then
stands up); from the back the robot first sits up on its arms behind it and then moves into
the same squat.

`lying_side(imu) -> "front" | "back" | None` tells the side from the IMU angles;
`getup_frames(side) -> list[KeyFrame]`; `GetUp(robot)` chooses the side from the IMU and
plays the motion (`cycle()` True while it runs, `side`, `player`).
"""

from __future__ import annotations

import math

from naokit.motion.keyframes import KeyFrame, KeyframePlayer, pose, stiffness
from naokit.robot.port import Robot
from naokit.robot.postures import posture

SIDES = ("front", "back")
LYING_TILT = math.radians(50.0)  # pitch beyond this (IMU angleY) = lying on the front/back


def lying_side(imu) -> str | None:
    if imu.angle_y > LYING_TILT:
        return "front"
    if imu.angle_y < -LYING_TILT:
        return "back"
    return None


def _stand_frames(after_squat: float = 0.8) -> list[KeyFrame]:
    stand = posture("walkingStand")
    return [KeyFrame(after_squat, stand.angles, stiffness(1.0, 0.8), "stand")]


def _front() -> list[KeyFrame]:
    s = stiffness(1.0, 1.0)
    return [
        KeyFrame(0.3, pose((0, -30), (90, 75, -90, -5, 0, 0), (0, 0, 0, 0, 0, 0)), s, "free arms"),
        KeyFrame(0.3, pose((0, -30), (70, 70, -120, -5, 0, 0), (0, 0, -20, 50, -30, 0)), s, "arms to the side"),
        KeyFrame(0.3, pose((0, -30), (-15, 70, -120, -10, 0, 0), (-5, 0, -85, 121, -50, 0)), s, "knees in"),
        KeyFrame(0.35, pose((0, -30), (-15, 70, -120, -70, 0, 0), (0, 0, -58, 45, -68, 0)), s, "plank"),
        KeyFrame(0.3, pose((0, -30), (-40, -5, -90, -88, 0, 0), (-30, -18, -88, -5, -10, -20)), s, "push up"),
        KeyFrame(0.4, pose((0, -30), (0, 0, -120, -2, 0, 0), (-55, -20, -88, 100, -20, 5),
                        right_leg=(-55, -20, -88, 85, 8, 7)), s, "hands off"),
        KeyFrame(0.5, pose((0, -30), (100, 20, 0, -5, 0, 0), (-50, 0, -70, 100, -15, -5)), s, "squat, arms push",
                 pitch_below=math.radians(35.0), max_hold=0.8),
        KeyFrame(0.4, pose((0, 0), (90, 30, 0, -2, 0, 0), (-40, 0, -60, 121, -41, 0)), s, "sit wide"),
        KeyFrame(0.5, pose((0, 0), (90, 7, 0, -2, 0, 0), (0, 0, -55, 121, -67, 0)), s, "squat closed"),
    ] + _stand_frames(0.6)


def _back() -> list[KeyFrame]:
    s = stiffness(1.0, 1.0)
    return [
        KeyFrame(0.4, pose((0, 30), (119, 8, 17, -88, 0, 0), (0, 0, 27, 90, 0, 0)), s, "hips up"),
        KeyFrame(0.35, pose((0, 30), (119, 8, 17, -88, 0, 0), (0, 0, 15, 20, 52, 0)), s, "legs out"),
        KeyFrame(0.2, pose((0, 30), (119, 8, 17, -88, 0, 0), (0, 0, -20, 20, 52, 0)), s, "legs out 2"),
        KeyFrame(0.5, pose((0, 22), (119, 8, 17, -60, 0, 0), (0, 0, -65, 60, 50, 0)), s, "sit up"),
        KeyFrame(0.4, pose((0, 22), (119, 8, 17, -60, 0, 0), (-40, 10, -65, 121, 0, 0)), s, "feet in"),
        KeyFrame(0.5, pose((0, 0), (119, 8, 17, -20, 0, 0), (-65, 20, -88, 121, -60, 0)), s, "lean forward"),
        KeyFrame(0.4, pose((0, 0), (90, 30, 0, -2, 0, 0), (-40, 0, -60, 121, -41, 0)), s, "sit wide"),
        KeyFrame(0.4, pose((0, 0), (90, 7, 0, -2, 0, 0), (0, 0, -55, 121, -67, 0)), s, "squat closed"),
    ] + _stand_frames(0.6)


def getup_frames(side: str) -> list[KeyFrame]:
    if side == "front":
        return _front()
    if side == "back":
        return _back()
    raise ValueError(f"side: expected front or back, got {side!r}")


class GetUp:
    """Stand up from lying: the side from the IMU, then the key frames of that side. When a
    motion ends with the robot still lying (the IMU pitch beyond `LYING_TILT`), it tries again
    from the side it now lies on, up to `attempts` motions in all."""

    def __init__(self, robot: Robot, side: str | None = None, attempts: int = 3) -> None:
        self.robot = robot
        self.side = side or lying_side(robot.imu())
        self.attempts = 0
        self.max_attempts = int(attempts)
        self.player = None
        if self.side:
            self._begin(self.side)

    def _begin(self, side: str) -> None:
        self.side = side
        self.attempts += 1
        self.player = KeyframePlayer(self.robot, getup_frames(side))

    def cycle(self) -> bool:
        """One control cycle; False once the last motion has ended (standing or given up)."""
        if self.player is None:
            return False
        if self.player.cycle():
            return True
        again = lying_side(self.robot.imu())
        if again is not None and self.attempts < self.max_attempts:
            self._begin(again)
            return self.player.cycle()
        return False

    @property
    def done(self) -> bool:
        return self.player is None or (self.player.done and not self._retry_pending())

    def _retry_pending(self) -> bool:
        return lying_side(self.robot.imu()) is not None and self.attempts < self.max_attempts
