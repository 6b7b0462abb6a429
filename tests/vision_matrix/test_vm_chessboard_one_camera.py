"""A chessboard set that shows one camera only: the robot-pose fit calibrates that camera and
says plainly that the other one is not calibrated (it keeps zero offsets) - never silently."""

import dataclasses
import math

import numpy as np

from naokit.vision.adapters.board_render import shoot_sim
from naokit.vision.matrix.chessboard import calibrate_chessboard

TRUTH = {"BodyRoll": math.radians(0.4), "CameraRoll_top": math.radians(-1.0), "CameraTilt_top": math.radians(1.5),
         "CameraPan_top": math.radians(0.8), "CameraRoll_bottom": math.radians(0.7),
         "CameraTilt_bottom": math.radians(-1.2), "CameraPan_bottom": math.radians(-0.6)}


def test_a_set_without_top_camera_shots_says_the_top_camera_is_not_calibrated(tmp_path):
    ss = shoot_sim(tmp_path / "set", np.random.default_rng(3), TRUTH, robot="sim-one-camera")
    bottom = dataclasses.replace(ss, shots=[s for s in ss.shots if s.camera == "bottom"])
    assert len(bottom.shots) < len(ss.shots)
    res = calibrate_chessboard(bottom, ("lsq",), np.random.default_rng(0), robot_pose="fit")
    assert not any(n.endswith("_top") for n in res.names)
    assert any("top camera" in n and "not calibrated" in n for n in res.notes)
    off = res.reports[0].offsets
    # the bottom camera's own offsets are recovered (exact homography shots: tight)
    for n in ("CameraRoll_bottom", "CameraTilt_bottom"):
        assert abs(off[n] - TRUTH[n]) < math.radians(0.05), n
