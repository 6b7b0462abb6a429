"""Fall detection and the safe fall, on the `Robot` port (callable from any run loop).

`FallGuard(robot)`: call `cycle()` once per control cycle *instead of* the current motion
while `active` (or, when it is not active, after the motion's own command - it only reads the
IMU then). States:

* ``upright`` - nothing to do; `cycle()` returns False and commands nothing.
* ``falling`` - the torso tilt (IMU angleX/angleY) is beyond `FALLING_TILT`, or beyond
  `EARLY_TILT` while still tipping further at more than `EARLY_RATE` (gyro), or - the gyro
  look-ahead - tipping further at more than `PREDICT_RATE` so fast that tilt + rate x `PREDICT_S`
  passes `FALLING_TILT`: the guard takes over. (In a fast fall the filtered IMU angle lags far
  behind the true tilt - the accelerometer does not see gravity alone then - while the gyro does
  not lag; `benchmarks/sim_safe_fall.py` measures both variants. ``FallGuard(robot, predict_s=0)``
  is the previous guard.) It commands the protective posture for the direction of the fall - falling forwards:
  arms forwards and bent (the forearms take the impact), head back (the face away from the
  floor); backwards: arms back at the sides, head forwards (chin to the chest); sideways: the
  arms in, head forwards; the legs bend, so a backward fall becomes sitting down - at
  `PROTECT_STIFFNESS` for `PROTECT_S` (the arms and head move into place), then, or as soon as
  the tilt `PREDICT_S` ahead (tilt + rate x `PREDICT_S`; the tilt itself with ``predict_s=0``)
  passes `IMPACT_TILT`, every joint goes down to `IMPACT_STIFFNESS` so the motors do not fight
  the impact.
* ``lying`` - the tilt is beyond `LYING_TILT` and the gyro has stayed below `STILL_RATE` for
  `STILL_S`: the fall is over; the caller starts a get-up (`naokit.motion.getup.GetUp`), and
  `reset()` re-arms the guard once the robot stands again.

`falls` counts fall events (one per fall, however long it lasts); `fell_at` is the robot time
[s] of the last detection. `FallGuard.check(imu)` is the pure detector (no commands).
"""

from __future__ import annotations

import math

import numpy as np

from naokit.motion.keyframes import pose, stiffness
from naokit.robot.port import Robot

FALLING_TILT = math.radians(40.0)
EARLY_TILT = math.radians(25.0)
EARLY_RATE = 1.0  # [rad/s] tipping further at this rate (about the tilted axis)
IMPACT_TILT = math.radians(60.0)
LYING_TILT = math.radians(60.0)
STILL_RATE = 0.3  # [rad/s]
STILL_S = 0.3  # [s]
PROTECT_STIFFNESS = 0.6
PROTECT_S = 0.1  # [s] at PROTECT_STIFFNESS before going soft (at the latest)
IMPACT_STIFFNESS = 0.15
# gyro look-ahead (chosen on the pushed falls and walks of seeds 900-909, benchmarks/sim_safe_fall.py)
PREDICT_S = 0.1  # [s] falling once tilt + rate * PREDICT_S passes FALLING_TILT; soft once it passes IMPACT_TILT (0 = off)
PREDICT_RATE = 2.0  # [rad/s] ... while tipping further at least this fast (binds only for PREDICT_S > 0.13 s)

# protective postures (degrees, `naokit.motion.keyframes.pose`)
PROTECT = {
    "front": pose((0, -38), (10, 25, -90, -70, 0, 0), (0, 0, -20, 40, -20, 0)),
    "back": pose((0, 29), (100, 20, 0, -40, 0, 0), (0, 0, -50, 80, -30, 0)),
    "left": pose((0, -10), (90, 30, -90, -30, 0, 0), (0, 0, -30, 60, -30, 0)),
    "right": pose((0, -10), (90, 30, -90, -30, 0, 0), (0, 0, -30, 60, -30, 0)),
}


def fall_direction(angle_x: float, angle_y: float) -> str:
    """front / back / left / right from the IMU angles (pitch forwards > 0, roll right > 0)."""
    if abs(angle_y) >= abs(angle_x):
        return "front" if angle_y > 0 else "back"
    return "right" if angle_x > 0 else "left"


class FallGuard:
    """Fall detection + safe fall for one robot (see the module docstring)."""

    def __init__(self, robot: Robot, predict_s: float = PREDICT_S) -> None:
        self.robot = robot
        self.predict_s = float(predict_s)
        self.dt = float(robot.dt)
        self.state = "upright"
        self.direction: str | None = None
        self.falls = 0
        self.fell_at: float | None = None
        self.impact_stiffness_at: float | None = None
        self._still = 0.0

    @property
    def active(self) -> bool:
        return self.state != "upright"

    @staticmethod
    def tilt_and_rate(imu) -> tuple[float, float]:
        """The IMU tilt [rad] and how fast it grows [rad/s] (gyro x drives angleX, gyro y angleY)."""
        ax, ay = float(imu.angle_x), float(imu.angle_y)
        tilt = math.hypot(ax, ay)
        g = np.asarray(imu.gyro, dtype=float)
        return tilt, (ax * g[0] + ay * g[1]) / max(tilt, 1e-9)

    @staticmethod
    def check(imu, predict_s: float = PREDICT_S) -> bool:
        """True if the IMU says the robot is falling (`predict_s` = 0: the tilt thresholds only)."""
        tilt, rate = FallGuard.tilt_and_rate(imu)
        if tilt > FALLING_TILT:
            return True
        if tilt > EARLY_TILT and rate > EARLY_RATE:
            return True
        return predict_s > 0 and rate > PREDICT_RATE and tilt + rate * predict_s > FALLING_TILT

    def reset(self) -> None:
        """Re-arm after the robot has stood up again."""
        self.state = "upright"
        self.direction = None
        self._still = 0.0

    def cycle(self) -> bool:
        """One control cycle; True while the guard is in charge (falling or lying)."""
        imu = self.robot.imu()
        tilt, tipping = self.tilt_and_rate(imu)
        if self.state == "upright":
            if not self.check(imu, self.predict_s):
                return False
            self.state = "falling"
            self.falls += 1
            self.fell_at = float(self.robot.time())
            self.impact_stiffness_at = None
            self.direction = fall_direction(imu.angle_x, imu.angle_y)
        target = PROTECT[self.direction]
        if self.state == "falling":
            ahead = tilt + max(tipping, 0.0) * self.predict_s  # the tilt predict_s from now
            if ahead > IMPACT_TILT or self.robot.time() - self.fell_at >= PROTECT_S - 1e-9:
                if self.impact_stiffness_at is None:
                    self.impact_stiffness_at = float(self.robot.time())
                self.robot.command(target, np.full(len(target), IMPACT_STIFFNESS))
            else:
                self.robot.command(target, stiffness(PROTECT_STIFFNESS, PROTECT_STIFFNESS, PROTECT_STIFFNESS))
            rate = float(np.linalg.norm(np.asarray(imu.gyro, dtype=float)))
            self._still = self._still + self.dt if (tilt > LYING_TILT and rate < STILL_RATE) else 0.0
            if self._still >= STILL_S:
                self.state = "lying"
            return True
        self.robot.command(target, np.full(len(target), IMPACT_STIFFNESS))  # lying: stay soft
        return True
