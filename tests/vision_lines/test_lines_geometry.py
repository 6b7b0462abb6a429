"""Torso attitude from a window of raw IMU samples, and the line residual's perspective model.

Independent truth: an analytic swaying torso (rigid rotation about the ankles, so the IMU's
specific force carries the sway's linear acceleration) for the attitude; a ground band drawn by
OpenCV's rasteriser from its exactly projected corners for the residual."""

import math

import cv2
import numpy as np
import pytest

from naokit.errors import InputError
from naokit.field import load_field
from naokit.vision.matrix.attitude import attitude_at
from naokit.vision.matrix.camera_model import CameraIntrinsics
from naokit.vision.matrix.line_detection import detect_line_scans

G = 9.80665


def _swaying_imu(n=200, dt=0.01, mean_pitch=0.01, amp=0.3 * math.pi / 180, hz=2.2, lever=0.3, bias=0.01, seed=0):
    """IMU samples of a torso pitching about the ankles: pitch(t) = mean + amp sin(w t)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    w = 2 * math.pi * hz
    pitch = mean_pitch + amp * np.sin(w * t)
    rate = amp * w * np.cos(w * t)
    acc_t = -lever * amp * w * w * np.sin(w * t)  # tangential acceleration of the IMU (forward)
    # specific force in the torso frame: gravity rotated by the pitch plus the sway acceleration
    ax = G * np.sin(pitch) * -1.0 + acc_t
    az = G * np.cos(pitch)
    accel = np.column_stack([ax, np.zeros(n), az]) + rng.normal(0, 0.01, (n, 3))
    # the rate acts over the cycle ending at each sample: use the cycle's mean rate
    mean_rate = np.concatenate([[rate[0]], 0.5 * (rate[1:] + rate[:-1])])
    gyro = np.column_stack([np.zeros(n), mean_rate + bias, np.zeros(n)])
    return gyro, accel, pitch


def test_attitude_at_the_window_centre_follows_the_sway():
    gyro, accel, pitch = _swaying_imu()
    c = len(pitch) // 2
    roll, est = attitude_at(gyro, accel, 0.01, c)
    assert abs(roll) < math.radians(0.01)
    assert abs(est - pitch[c]) < math.radians(0.03), math.degrees(est - pitch[c])
    # the accelerometer alone (what a filter's slow term sees) is far off at the same instant
    acc_only = math.atan2(-accel[c, 0], accel[c, 2])
    assert abs(acc_only - pitch[c]) > math.radians(0.5)


def test_attitude_gyro_bias_cancels_at_the_centre_only():
    gyro, accel, pitch = _swaying_imu(bias=math.radians(2.0))  # 2 deg/s, far beyond a real bias
    c = len(pitch) // 2
    assert abs(attitude_at(gyro, accel, 0.01, c)[1] - pitch[c]) < math.radians(0.03)
    assert abs(attitude_at(gyro, accel, 0.01, 20)[1] - pitch[20]) > math.radians(0.5)


def test_attitude_rejects_bad_windows():
    gyro, accel, _ = _swaying_imu(n=10)
    with pytest.raises(InputError):
        attitude_at(gyro[:, :2], accel, 0.01, 5)
    with pytest.raises(InputError):
        attitude_at(gyro, accel, 0.01, 10)
    bad = accel.copy()
    bad[3, 0] = np.nan
    with pytest.raises(InputError):
        attitude_at(gyro, bad, 0.01, 5)


def _band_image(K: CameraIntrinsics, R_oc: np.ndarray, c: np.ndarray, x0: float, x1: float, y: float, w: float):
    """A white ground band y +- w/2 from x0 to x1 on green, drawn by OpenCV from its projected corners."""
    corners = np.array([[x0, y - w / 2, 0], [x1, y - w / 2, 0], [x1, y + w / 2, 0], [x0, y + w / 2, 0]])
    p = (corners - c) @ R_oc.T
    uv = np.column_stack([K.fx * p[:, 0] / p[:, 2] + K.cx, K.fy * p[:, 1] / p[:, 2] + K.cy])
    img = np.zeros((K.height, K.width, 3), np.uint8)
    img[:] = (40, 150, 50)
    # pixel centres at integers: OpenCV's fixed-point polygon with 8 fractional bits
    cv2.fillPoly(img, [np.round(uv * 256).astype(np.int32)], (255, 255, 255), cv2.LINE_AA, shift=8)
    return cv2.GaussianBlur(img, (0, 0), 0.7)


def test_residual_models_the_band_centre_of_near_lines():
    """A 5 cm line 0.6 m in front of a camera 0.45 m up: the detected run centres lie off the
    projected centre line (perspective), on the model's band middle."""
    from naokit.vision.matrix.lines import LineObservation, LineProblem, point_segment_distances
    from naokit.vision.matrix.shots import Shot

    K = CameraIntrinsics(640, 480, 544.0, 544.0, 319.5, 239.5)
    fld = load_field("hsl2026-small")
    shot = Shot("x.png", "bottom", 0.0, 0.0, 0.0, 0.0, None, None)
    problem_probe = LineProblem([LineObservation(0, shot, K, np.zeros((1, 2)))], fld, (0.0, 0.0, 0.0), ("BodyRoll",))
    off = problem_probe.offsets(np.zeros(problem_probe.n_params))
    R_oc, cam = problem_probe._camera(0, off)
    F = problem_probe.field_to_robot[0]
    # a field line in robot coordinates: put the robot so that the halfway line (x = 0) is 0.6 m ahead
    robot_pose = (-0.6 - F[0, 3], 0.0, 0.0)
    problem = LineProblem([LineObservation(0, shot, K, np.zeros((1, 2)))], fld, robot_pose, ("BodyRoll",))
    T = problem.field_to_robot[0]
    R_of = R_oc @ T[:3, :3]
    c_field = np.linalg.solve(T[:3, :3], cam - T[:3, 3])
    # the line across the view: x = 0 in the field, |y| < 0.4 m (inside the image), 5 cm wide
    R_swap = R_of @ np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # band along field y
    img = _band_image(K, R_swap, c_field[[1, 0, 2]], -0.4, 0.4, 0.0, fld.line_width)
    pts, vertical = detect_line_scans(img[..., ::-1].copy())
    assert len(pts) > 50
    obs = LineObservation(0, shot, K, pts, vertical)
    problem = LineProblem([obs], fld, robot_pose, ("BodyRoll",))
    d_model = problem.distances(0, off)
    pa, pb = problem.projected_segments(0, off)
    d_centre = point_segment_distances(pts, pa, pb).min(axis=1)
    near = d_centre < 3
    assert near.sum() > 50
    assert np.median(d_model[near]) < 0.08, np.median(d_model[near])
    assert np.median(d_centre[near]) > 0.15, np.median(d_centre[near])
