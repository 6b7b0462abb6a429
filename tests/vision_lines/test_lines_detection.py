"""Field-line detection and the geometry of the rendered camera (independent truth: lines drawn at known
places; the simulator's true camera pose and the field model)."""

import math

import cv2
import numpy as np
import pytest

from naokit.errors import InputError
from naokit.vision.matrix.line_detection import detect_line_points
from naokit.vision.matrix.lines import PARAM_SETS, parameter_set, point_segment_distances


def _field_image(w=320, h=240):
    img = np.zeros((h, w, 3), np.uint8)
    img[:] = (40, 150, 50)  # RGB green
    return img


def test_points_lie_on_drawn_lines():
    img = _field_image()
    # a 7 px wide horizontal line centred on v = 100.5 and a slanted one, drawn with sub-pixel accuracy
    img[97:104, 20:300] = 255
    cv2.line(img, (40 * 16, 200 * 16), (260 * 16, 130 * 16), (255, 255, 255), 6, cv2.LINE_AA, shift=4)
    img = cv2.GaussianBlur(img, (0, 0), 0.7)
    pts = detect_line_points(img)
    horiz = pts[(np.abs(pts[:, 1] - 100) < 6)]
    assert len(horiz) > 40
    assert np.median(np.abs(horiz[:, 1] - 100.0)) < 0.1  # rows 97..103: centre 100 (pixel centres)
    d = point_segment_distances(pts, np.array([[40.0, 200.0]]), np.array([[260.0, 130.0]]))[:, 0]
    near = d[d < 5]
    assert len(near) > 40 and np.median(near) < 0.35


def test_no_lines_no_points_and_sky_is_not_a_line():
    img = _field_image()
    assert len(detect_line_points(img)) == 0
    img[:60] = (200, 200, 205)  # bright grey sky above the field: not bounded by green on both sides
    assert len(detect_line_points(img)) == 0
    with pytest.raises(InputError):
        detect_line_points(np.zeros((10, 10)))


def test_parameter_sets():
    assert parameter_set("bhuman6") == PARAM_SETS["bhuman6"] and len(PARAM_SETS["bhuman6"]) == 6
    assert len(PARAM_SETS["hulks9"]) == 8  # + the robot's yaw, always fitted with the pose
    assert parameter_set("BodyRoll,CameraTilt_top") == ("BodyRoll", "CameraTilt_top")
    with pytest.raises(InputError, match="unknown"):
        parameter_set("BodyYaw")


def test_rendered_lines_land_on_the_model_through_the_true_camera():
    """MuJoCo render of the simulated robot: detected points lie on the field model's lines projected
    through the simulator's true camera pose and the documented intrinsics (principal point (w-1)/2)."""
    from naokit.field import load_field
    from naokit.sim.faults import Faults
    from naokit.sim.robot import SimRobot
    from naokit.vision.adapters.sim_shots import intrinsics_of_render, standard_pose
    from naokit.vision.matrix.camera_model import OPTICAL_FROM_CAMERA

    robot = SimRobot(faults=Faults.none(), seed=1, pose=standard_pose())
    robot.step(30)
    img = robot.render("top", 320, 240)
    pts = detect_line_points(img)
    assert len(pts) > 50
    K = intrinsics_of_render(320, 240)
    segs = np.array(load_field().drawn_segments(64))
    A = np.column_stack([segs[:, :2], np.zeros(len(segs))])
    B = np.column_stack([segs[:, 2:], np.zeros(len(segs))])
    P = robot.true_pose_camera_to_world("top")
    R = OPTICAL_FROM_CAMERA @ P[:3, :3].T
    a, b = (A - P[:3, 3]) @ R.T, (B - P[:3, 3]) @ R.T
    keep = (a[:, 2] > 0.1) & (b[:, 2] > 0.1)
    a, b = a[keep], b[keep]
    pa = np.column_stack([K.fx * a[:, 0] / a[:, 2] + K.cx, K.fy * a[:, 1] / a[:, 2] + K.cy])
    pb = np.column_stack([K.fx * b[:, 0] / b[:, 2] + K.cx, K.fy * b[:, 1] / b[:, 2] + K.cy])
    d = point_segment_distances(pts, pa, pb).min(axis=1)
    assert np.median(d) < 0.3, np.median(d)
    assert math.isfinite(float(np.mean(d[d < 3])))
    # half a pixel off (the w/2 convention) is clearly worse: the test sees the principal point
    d_half = point_segment_distances(pts, pa + 0.5, pb + 0.5).min(axis=1)
    assert np.median(d_half) > np.median(d) + 0.15, (np.median(d), np.median(d_half))
    # the simulator's own K is the same camera
    from naokit.sim.model import camera_intrinsics

    assert np.allclose(camera_intrinsics(320, 240), K.matrix)
