"""Torso roll / pitch at an image's capture time from a window of raw IMU samples.

A standing NAO is never quite still: its torso sways by a few tenths of a degree at a couple of
hertz (servo play, the head's reaction). The IMU's complementary filter (NAO "angleX/angleY")
follows that sway late, because its accelerometer term sees the sway's linear acceleration of
the IMU as tilt (the IMU sits 0.3 m above the ankles: at 2 Hz that acceleration is several
times the tilt itself), and an average of the filter over a short window is the attitude of the
window, not of the image. For a calibration shot the robot buffers its IMU samples around the
image time (as the robot's frame timestamps allow) and estimates offline, per axis:

    angle(t) = c + G(t),    tilt_acc(t) - G(t) = c + k * dw/dt(t) + noise,

where G is the integral of the gyro's roll / pitch rate over the window, tilt_acc the tilt of
each accelerometer sample and dw/dt the gyro rate's derivative: the sway's linear acceleration
of the IMU is its lever arm above the pivot times the angular acceleration, so it enters the
accelerometer's tilt as k * dw/dt (k = lever / g, fitted). Least squares over the window gives
the constant c; the gyro integral adds the deviation at the capture time without lag. A
constant gyro bias adds a linear ramp to G that cancels (mostly) at the window centre, so the
capture should sit in the middle of the window.
"""

from __future__ import annotations

import math

import numpy as np

from naokit.errors import InputError


def tilt_from_accel(accel: np.ndarray) -> tuple[float, float]:
    """Roll, pitch [rad] of the gravity direction in a specific-force reading (x fwd, y left, z up)."""
    ax, ay, az = (float(v) for v in accel)
    return math.atan2(ay, az), math.atan2(-ax, math.hypot(ay, az))


def attitude_at(gyro: np.ndarray, accel: np.ndarray, dt: float, at: int) -> tuple[float, float]:
    """Torso roll, pitch [rad] at sample `at` of a window of IMU samples (see the module text).

    gyro (N, 3) [rad/s] and accel (N, 3) [m/s^2] in the IMU frame, one row per control cycle
    of `dt` seconds; sample k's rate is taken to act over the cycle ending at sample k."""
    g = np.asarray(gyro, dtype=float)
    a = np.asarray(accel, dtype=float)
    if g.ndim != 2 or g.shape[1] != 3 or a.shape != g.shape or len(g) < 2:
        raise InputError(f"IMU window: expected matching (N, 3) gyro and accelerometer samples, N >= 2, "
                         f"got {g.shape} and {a.shape}")
    if not (0 <= at < len(g)) or not (dt > 0):
        raise InputError(f"IMU window: sample {at} outside 0..{len(g) - 1} or dt {dt} not positive")
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(a))):
        raise InputError("IMU window: non-finite samples")
    roll0, pitch0 = tilt_from_accel(a.mean(axis=0))
    # Euler-angle rates from body rates at the window's mean attitude (roll-pitch kinematics)
    cr, sr, tp = math.cos(roll0), math.sin(roll0), math.tan(pitch0)
    rates = np.column_stack([g[:, 0] + (g[:, 1] * sr + g[:, 2] * cr) * tp, g[:, 1] * cr - g[:, 2] * sr])
    G = np.cumsum(rates * dt, axis=0)
    tilt = np.column_stack([np.arctan2(a[:, 1], a[:, 2]), np.arctan2(-a[:, 0], np.hypot(a[:, 1], a[:, 2]))])
    out = []
    for j in range(2):
        A = np.column_stack([np.ones(len(g)), np.gradient(rates[:, j], dt)])
        coef, *_ = np.linalg.lstsq(A, tilt[:, j] - G[:, j], rcond=None)
        out.append(float(coef[0] + G[at, j]))
    return out[0], out[1]
