"""Head sweeps for the field-line calibration, planned from the field model and the stated pose.

Why the head pitch must vary widely: a camera pan is a rotation about the camera's own up axis,
which leans forward with the head pitch and the camera's mounting tilt (theta: 1.2 deg top,
39.7 deg bottom, plus HeadPitch). Split into the world's vertical and the optical axis, a pan
alpha is a turn of the view by alpha / cos(theta) plus an image roll of alpha * tan(theta). The
robot's yaw on the field (fitted, HULKs' "robot yaw") turns every view by the same angle and
the camera roll rolls every image of that camera the same way, so alpha is told apart from both
only by how the image roll changes with theta across the images: the wider the head-pitch range
of the images that show lines, the better (B-Human's sweep has two pitches, one per camera).

`plan_sweep` (the `planned` sweep, the default): rows of head pitch `PLAN_ROWS` (each row
serving the cameras that see the floor at that pitch: top -0.15 .. 0.45 rad, bottom -0.45 ..
0.15 rad), in each row `per_row` head yaws spread evenly over the yaw range in which the field
model, projected through the nominal head chain at the stated pose, shows at least
`MIN_VISIBLE_M` of line to one of the row's cameras (farther than the robot's own feet, nearer
than `MAX_RANGE_M`, inside field + border), rows visited in a serpentine. Poses are within the NAO's head limits:
where a row's pitch is outside the range the shell allows at that yaw
(`naokit.robot.head_limits`, Aldebaran's anti-collision table), the pose takes the nearest
allowed pitch (`LIMIT_MARGIN` inside), but only where that moves it by at most `MAX_PITCH_SHIFT`:
a row keeps its pitch and narrows in yaw where the head cannot go (the top row 0.45 rad is only
reachable for |HeadYaw| < 19 deg, within 0.1 rad of it for < 43 deg; the bottom row -0.45 rad
for < 57 deg, within 0.1 rad except between 78 and 98 deg). Flattening the rows instead (every
yaw, the nearest reachable pitch) lost the pitch spread at large yaw (the top row came down to
0.2 rad there) and with it much of what tells a pose's own HeadYaw reading error apart from its
other readings (the fit's per-pose readings, `lines.py` step 5). On the rendered sets of seeds 1-7
the fitted per-pose HeadYaw errors followed the truth with a correlation of 0.70 on average
with the shift limit against 0.60 without (seed 7: 0.78 against 0.53). Nothing here looks at an
image: the plan only says where lines should be.
"""

from __future__ import annotations

import math

import numpy as np

from naokit.field import Field
from naokit.robot.head_limits import clamp_head_pitch
from naokit.robot.kinematics import transform_camera_to_torso
from naokit.vision.matrix.camera_model import OPTICAL_FROM_CAMERA, CameraIntrinsics

HEAD_YAW_MAX = 2.03  # [rad] the approach (+0.05 rad) stays inside the NAO's +-2.0857
LIMIT_MARGIN = 0.02  # [rad] poses stay this far inside the head's anti-collision range
MAX_PITCH_SHIFT = 0.10  # [rad] a row's pose may move this far from the row's pitch into the head's range
PLAN_ROWS: tuple[tuple[float, tuple[str, ...]], ...] = (
    (-0.45, ("bottom",)), (-0.15, ("top", "bottom")), (0.15, ("top", "bottom")), (0.45, ("top",)))
PER_ROW = 5
MIN_VISIBLE_M = 1.0
OWN_BODY_M = 0.25
MAX_RANGE_M = 5.0  # farther lines are a few pixels thin: not counted
SAMPLE_M = 0.05
STAND_HEIGHT_M = 0.33  # nominal torso height for the plan (the plan tolerates cm)
CAMERA_TILT_RAD = {"top": math.radians(1.2), "bottom": math.radians(39.7)}  # mounting tilts (robot model)


def _ground_samples(fld: Field) -> np.ndarray:
    pts = []
    for x0, y0, x1, y1 in fld.drawn_segments(64):
        n = max(2, int(math.ceil(math.hypot(x1 - x0, y1 - y0) / SAMPLE_M)) + 1)
        t = np.linspace(0.0, 1.0, n)
        pts.append(np.column_stack([x0 + t * (x1 - x0), y0 + t * (y1 - y0)]))
    return np.concatenate(pts)


def visible_line_m(fld: Field, robot_pose: tuple[float, float, float], camera: str, head_yaw: float,
                   head_pitch: float, intrinsics: CameraIntrinsics, samples: np.ndarray | None = None) -> float:
    """Metres of field line the model puts into `camera`'s image at these head angles (nominal
    chain, upright torso at `STAND_HEIGHT_M`), nearer lines than `OWN_BODY_M` and lines outside
    field + border or beyond `MAX_RANGE_M` not counted."""
    g = _ground_samples(fld) if samples is None else samples
    x, y, yaw = robot_pose
    c, s = math.cos(yaw), math.sin(yaw)
    d = g - np.array([x, y])
    rob = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], np.zeros(len(d))])
    r = np.hypot(rob[:, 0], rob[:, 1])
    keep = (r > OWN_BODY_M) & (r < MAX_RANGE_M) & fld.inside(g, margin=fld.border)
    T = transform_camera_to_torso(camera, head_yaw, head_pitch)
    R = OPTICAL_FROM_CAMERA @ T[:3, :3].T
    cam = T[:3, 3] + np.array([0.0, 0.0, STAND_HEIGHT_M])
    P = (rob - cam) @ R.T
    z = P[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = intrinsics.fx * P[:, 0] / z + intrinsics.cx
        v = intrinsics.fy * P[:, 1] / z + intrinsics.cy
    inside = keep & (z > 0.05) & (u >= 0) & (u <= intrinsics.width - 1) & (v >= 0) & (v <= intrinsics.height - 1)
    return float(inside.sum()) * SAMPLE_M


def reachable_pitch(head_yaw: float, head_pitch: float) -> float:
    """The row pitch `head_pitch` [rad] moved into the range the head allows at `head_yaw`."""
    return clamp_head_pitch(head_yaw, head_pitch, margin=LIMIT_MARGIN)


def plan_sweep(fld: Field, robot_pose: tuple[float, float, float], intrinsics: CameraIntrinsics,
               rows=PLAN_ROWS, per_row: int = PER_ROW, min_visible_m: float = MIN_VISIBLE_M,
               max_shift: float = MAX_PITCH_SHIFT) -> list[tuple[float, float]]:
    """(head_yaw, head_pitch) [rad] in visiting order (see the module docstring); rows in which
    no camera would see lines are left out, so the list may be short or empty (the caller
    refuses a plan without lines). `max_shift` [rad]: how far a pose may leave its row's pitch
    to be reachable (`math.inf`: every yaw, at the nearest reachable pitch)."""
    samples = _ground_samples(fld)
    cands = np.linspace(-HEAD_YAW_MAX, HEAD_YAW_MAX, 59)
    out: list[tuple[float, float]] = []
    n_rows = 0
    for pitch, cams in rows:
        at = {float(y): reachable_pitch(float(y), pitch) for y in cands}
        at = {y: p for y, p in at.items() if abs(p - pitch) <= max_shift}
        ok = [y for y, p in at.items()
              if max(visible_line_m(fld, robot_pose, c, y, p, intrinsics, samples) for c in cams) >= min_visible_m]
        if not ok:
            continue
        lo, hi = min(ok), max(ok)
        want = np.linspace(lo, hi, per_row) if per_row > 1 else np.array([(lo + hi) / 2])
        chosen: list[float] = []
        for w in want:
            y = min(ok, key=lambda v, w=w: abs(v - w))
            if y not in chosen:
                chosen.append(y)
        if n_rows % 2 == 1:  # serpentine: every second row runs backwards
            chosen = chosen[::-1]
        out += [(y, at[y]) for y in chosen]
        n_rows += 1
    return out
