"""The odometry's rotation from the gyroscope: the torso's yaw rate about the world vertical,
integrated, with the gyro's zero-rate bias estimated while the robot stands before the walk.

Why: the kinematic odometry (`naokit.walk.odometry`) takes the rotation from the measured
joint angles and assumes the support foot does not turn on the floor, so it never sees the
turn the robot really makes (foot rotation on the floor, backlash, wrong joint offsets): the
run-to-run scatter the correction table cannot remove (docs/walk.md, the table's `terms`).
The gyro measures the turn itself. It has its own errors: a zero-rate bias (for the NAO V6's
MEMS part about 1 deg/s per axis and run, which over a 5-10 s walk would be 5-10 deg: worse
than the leg odometry), white noise, quantisation and a slow drift of the bias. So, as NAO
frameworks do at standstill, the bias is estimated from the gyro's own readings while the
robot stands still (`standstill(gyro)` per control cycle, `calibrate()`), and subtracted.

Heading rate (ZYX Euler yaw of the IMU frame, exact for any tilt):
    dpsi/dt = (sin(roll) w_y + cos(roll) w_z) / cos(pitch),  w = gyro - bias,
with roll/pitch the IMU's filtered angles (angleX, angleY); over a cycle of `dt` the heading
changes by dpsi/dt x dt (rectangle rule; the IMU averages its samples over the cycle).

Errors of the estimate over a walk of T seconds after n standstill samples (white noise sigma
per reading): the bias estimate is off by ~ sigma / sqrt(n) per axis (a heading error growing
as T sigma / sqrt(n)), the integrated noise adds ~ sigma dt sqrt(T / dt); the bias drift
(random walk) adds ~ q T^1.5 / sqrt(3). `expected_heading_sigma` gives the first two.

Standstill check (`calibrate`): at least `min_samples` finite readings, their standard
deviation at most `max_std` on the yaw axis and `TILT_AXES_STD_FACTOR` x `max_std` on the
roll/pitch axes, which the heading rate uses only through sin(roll) (a robot still swaying
after the transition to its stance is not at standstill). Otherwise - and for a reading that is not finite during the
walk - the rotation falls back to the leg odometry's (`Odometry`, see there): `fallback`
says why, `rejected` counts the cycles; the pose never becomes NaN. No simulator import.
"""

from __future__ import annotations

import math

import numpy as np

MIN_STANDSTILL_SAMPLES = 20  # 0.2 s at 100 Hz: the bias to ~0.006 deg/s with the NAO's gyro noise
STANDSTILL_MAX_STD = math.radians(2.0)  # [rad/s] on the yaw (z) axis: above it the robot is not at standstill
# (the simulated NAO still sways ~0.5 deg/s on its roll/pitch axes in the 0.5 s after its transition to the
# stance; walking is tens of deg/s; the mean of a sway that returns is the bias)
TILT_AXES_STD_FACTOR = 2.0  # the roll/pitch (x/y) axes may spread this many times more: the heading rate uses
# w_y only through sin(roll) (< 0.1 for a robot on its feet) and w_x not at all, so a sway there barely moves
# the heading's bias, while a robot that is walking or carried spreads tens of deg/s
STANDSTILL_KEEP = 200  # the last 2 s of standstill readings are averaged (the bias drifts slowly)


class GyroYaw:
    """Bias-corrected gyro heading [rad] of the torso; see the module docstring."""

    def __init__(self, dt: float, min_samples: int = MIN_STANDSTILL_SAMPLES, max_std: float = STANDSTILL_MAX_STD,
                 keep: int = STANDSTILL_KEEP):
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"GyroYaw: dt must be a positive time, got {dt}")
        self.dt = float(dt)
        self.min_samples, self.max_std, self.keep = int(min_samples), float(max_std), int(keep)
        self._samples: list[np.ndarray] = []
        self.bias: np.ndarray | None = None  # estimated zero-rate bias (3,) [rad/s]
        self.bias_std: np.ndarray | None = None  # the standstill readings' spread per axis [rad/s]
        self.samples_used = 0
        self.fallback: str | None = "no standstill readings before the walk"
        self.rejected = 0  # walk cycles whose reading was not finite (leg rotation used)

    # ---- standstill -------------------------------------------------------------------------
    def standstill(self, gyro) -> None:
        """One reading [rad/s] (3,) taken while the robot stands still (non-finite ones are skipped)."""
        g = np.asarray(gyro, dtype=float).reshape(-1)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            return
        self._samples.append(g.copy())
        if len(self._samples) > self.keep:
            del self._samples[0]

    def calibrate(self) -> bool:
        """Estimate the bias from the standstill readings; False (and `fallback` says why) when
        there are too few or the robot was moving."""
        n = len(self._samples)
        if n < self.min_samples:
            self.bias = None
            self.fallback = (f"{n} finite standstill gyro readings before the walk (at least {self.min_samples} "
                             "needed): rotation from the leg odometry")
            return False
        s = np.array(self._samples)
        std = s.std(axis=0, ddof=1)
        limit = self.max_std * np.array([TILT_AXES_STD_FACTOR, TILT_AXES_STD_FACTOR, 1.0])
        if np.any(std > limit):
            self.bias = None
            i = int(np.argmax(std / limit))
            self.fallback = (f"the robot was not standing still before the walk (gyro spread "
                             f"{math.degrees(float(std[i])):.2f} deg/s on its {'xyz'[i]} axis > "
                             f"{math.degrees(float(limit[i])):.2f}): rotation from the leg odometry")
            return False
        self.bias, self.bias_std, self.samples_used = s.mean(axis=0), std, n
        self.fallback = None
        return True

    @property
    def ready(self) -> bool:
        return self.bias is not None

    # ---- the walk -----------------------------------------------------------------------------
    def heading_rate(self, gyro, roll: float, pitch: float) -> float | None:
        """Bias-corrected yaw rate about the world vertical [rad/s], or None (not calibrated, or
        the reading or the angles not finite)."""
        if self.bias is None:
            return None
        g = np.asarray(gyro, dtype=float).reshape(-1)
        if g.shape != (3,) or not np.all(np.isfinite(g)) or not (math.isfinite(roll) and math.isfinite(pitch)):
            self.rejected += 1
            return None
        w = g - self.bias
        cp = math.cos(pitch)
        if abs(cp) < 1e-3:  # lying on its front or back: no heading
            self.rejected += 1
            return None
        return (math.sin(roll) * w[1] + math.cos(roll) * w[2]) / cp

    def heading_change(self, gyro, roll: float, pitch: float) -> float | None:
        """The heading change [rad] over one cycle, or None (see `heading_rate`)."""
        r = self.heading_rate(gyro, roll, pitch)
        return None if r is None else r * self.dt

    def restarted(self) -> GyroYaw:
        """A new integrator with the same standstill readings (a new walk from the same stance)."""
        out = GyroYaw(self.dt, self.min_samples, self.max_std, self.keep)
        out._samples = list(self._samples)
        return out


def expected_heading_sigma(noise_sigma: float, n_standstill: int, walk_s: float, dt: float) -> float:
    """Standard deviation [rad] of the gyro heading after `walk_s` seconds from white noise
    alone (sigma per reading): the bias estimate's error (sigma / sqrt(n), integrated over the
    walk) and the integrated noise of the walk's own readings (sigma dt sqrt(walk_s / dt))."""
    bias = noise_sigma / math.sqrt(n_standstill) * walk_s
    walk = noise_sigma * dt * math.sqrt(walk_s / dt)
    return math.hypot(bias, walk)
