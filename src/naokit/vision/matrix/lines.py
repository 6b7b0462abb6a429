"""(Over 500 lines on purpose: the field-line problem, its solver, observability and refusals are one
unit; the residual model and the checks share the problem's state.)

Camera-matrix calibration from field lines (no chessboard): the robot stands at a known pose,
sweeps its head, and the offsets of the kinematic chain (`naokit.vision.matrix.camera_matrix`)
are fitted so that the detected line points fall on the field model's lines.

Pipeline:
1. Detection (`line_detection.detect_line_points`): line centre points per image.
2. Model: the field's white lines (`naokit.field`, the circle as a 64-gon, the marks' bars),
   placed in the robot frame by the stated pose (feet midpoint + the torso's offset from the
   feet from the shot's leg FK). For a candidate offset vector each camera pose follows from
   the measured head angles and IMU (`pose_camera_to_robot`); the model segments are clipped
   in front of the camera and projected.
3. Residual of a point: its pixel distance to the nearest model line (association recomputed at
   every evaluation, so it follows the estimate) - pixel residuals, as HULKs'. A line's image
   position is the middle between its two projected edges along the point's scan line (the
   detector reports run centres; on near lines they lie below the projected centre line), and
   a point beyond a line's end counts that distance too; the minimum over the lines keeps the
   residual continuous.
4. Start: per camera a coarse grid over roll x tilt (2 deg, +-14 deg) and then pan, scored
   with a truncated cost (15 px), so offsets of 7-14 deg are found; then
   `scipy.optimize.least_squares` (trust-region reflective, soft-L1 loss, scale 1 px) over the
   chosen parameter set; points farther than max(3 px, 4 sigma) are dropped and the fit repeated.
   A fit left above `RESTART_RMS_PX` (1 px; a good one is 0.3-0.4 px) has traded the body's
   roll/tilt against both cameras' (a wrong basin: robot 23 of the day set at 2.2 px, offsets
   1.7 deg off): it is restarted with the body rolled or tilted by 2 deg (`RESTART_BODY_DEG`)
   and the best fit is kept. Points projecting within 0.25 m of the robot (its own feet) or
   outside field + border are not used.
5. Per-pose readings (`readings="modelled"`, the default; `"fixed"` is the previous model): the
   head's recorded angles and the IMU's attitude are wrong by a different amount at every head
   pose (where the head comes to rest inside the gears' play and the encoder quantum, ~0.04 deg;
   the averaged IMU), and such an error moves every point of both images of the pose together -
   thousands of points do not average it away. A HeadYaw error of a pose is a robot-yaw error of
   that pose, and a camera pan is told from the robot's yaw only through the spread of the view
   tilts (`naokit.vision.matrix.sweep_design`), so fixed readings let 0.04 deg per pose reach the
   pans as 0.1-0.16 deg (day robots 1 and 21). From the first refit on, the four readings of every
   pose (HeadYaw, HeadPitch, torso roll, torso pitch) are fitted as well, each with a prior
   residual reading / `READING_SIGMA_DEG` x point noise (one sigma weighs as one pixel-noise
   measurement); the Jacobian steps the readings of all poses together (`LineProblem.jacobian`).
6. Observability: the Jacobian at the solution gives every parameter's standard deviation at
   the measured point noise and its strongest correlation; a parameter set that the data do
   not determine (std > `MAX_STD_DEG`) is refused, naming the parameters.

Parameter sets: `bhuman6` (B-Human: top/bottom camera roll + tilt, body roll + tilt), `hulks9`
(HULKs: robot roll/pitch/yaw and top/bottom camera roll/pitch/yaw - BodyRoll, BodyTilt, the
robot's yaw and CameraRoll/Tilt/Pan per camera; the default) and `all` (the ten offsets of the
chain; HeadPan is a second robot yaw and HeadTilt only the cameras' parallax separates from the
camera tilts, so the observability check refuses it from one pose).
Always fitted besides (nuisance): the robot's actual pose on the field relative to the stated
one (dx, dy [m], dyaw [rad]) - a robot is never placed or settled exactly; its yaw is HULKs'
"robot yaw" and absorbs a HeadYaw encoder offset as well -, the cameras' height error (dz [m]:
turf, sinking feet, leg encoder offsets, the shift of the cameras by a HeadPitch encoder offset
that the camera tilts cannot carry) and, when the capture times span `MIN_DRIFT_SPAN_S`, the
robot's yaw drift (rad/s, linear in the capture time: head motions turn a standing robot slowly
on its feet). A correction beyond `MAX_POSE_M` /
`MAX_POSE_DEG` means the robot did not stand where the set says: refused.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from naokit.errors import InputError
from naokit.field import Field, load_field
from naokit.rotations import rot_x, rot_y, rot_z
from naokit.vision.matrix.camera_matrix import (
    PARAMS,
    camera_mount_rotation,
    check_offsets,
    pose_camera_to_robot,
)
from naokit.vision.matrix.camera_model import OPTICAL_FROM_CAMERA, CameraIntrinsics
from naokit.vision.matrix.line_detection import LineDetectorParams, detect_line_scans
from naokit.vision.matrix.shots import Shot

PARAM_SETS: dict[str, tuple[str, ...]] = {
    "bhuman6": ("BodyRoll", "BodyTilt", "CameraRoll_top", "CameraTilt_top", "CameraRoll_bottom", "CameraTilt_bottom"),
    "hulks9": ("BodyRoll", "BodyTilt", "CameraRoll_top", "CameraTilt_top", "CameraPan_top",
               "CameraRoll_bottom", "CameraTilt_bottom", "CameraPan_bottom"),  # + the robot yaw (pose)
    "all": PARAMS,
}
DEFAULT_PARAM_SET = "hulks9"
BOUND_DEG = 16.0
# a parameter whose standard deviation - a lower bound (independent points) - exceeds the
# worst-offset target (0.25 deg) is not determined: with the planned sweep's wide pitch range
# HeadPan, a second robot yaw, comes out at 0.43 deg on robot 7 (a tuning seed) and 0.5 let it pass
MAX_STD_DEG = 0.25
MIN_POINTS_PER_CAMERA = 150
MIN_SHOTS_PER_CAMERA = 3
NEAR_M = 1.0
OWN_BODY_M = 0.25
CIRCLE_SEGMENTS = 64
GRID_DEG = 2.0
GRID_LIMIT_DEG = 14.0
TRUNCATE_PX = 15.0
MAX_POINTS_PER_SHOT = 60  # in the grid search
MAX_FIT_POINTS_PER_SHOT = 300  # in the least squares (evenly thinned)
MAX_POSE_M = 0.25
MAX_POSE_DEG = 8.0
YAW_TWIN_CORRELATION = 0.99  # |corr| with the robot yaw beyond which a parameter is its twin
# nuisance: actual - stated robot pose [m, m, rad], camera height error [m], yaw drift [rad/s]
POSE = ("PoseX", "PoseY", "PoseYaw", "PoseZ", "PoseYawRate")
MAX_HEIGHT_M = 0.02
MIN_DRIFT_SPAN_S = 5.0  # the yaw drift is fitted when the capture times span at least this
MAX_RMS_PX = 4.0  # after the fit; more = the lines do not match the field at the stated pose
RESTART_RMS_PX = 1.0  # a fit left above this (a good one: 0.3-0.4 px at the simulated detector's noise) ...
RESTART_BODY_DEG = ((2.0, 0.0), (0.0, -2.0), (-2.0, 0.0), (0.0, 2.0))  # ... restarts from these BodyRoll/Tilt
# per head pose, the readings the chain uses (HeadYaw, HeadPitch, torso roll, torso pitch) are fitted
# with a prior of READING_SIGMA_DEG each (see `LineProblem`): the NAO's encoder quantum (0.088 deg)
# and 0.1 deg of gear play, both uniform, give sqrt((0.088^2 + 0.1^2) / 12) = 0.04 deg per joint; the
# IMU's attitude averaged over the pose's window taken as uncertain as that
READINGS = ("HeadYaw", "HeadPitch", "TorsoRoll", "TorsoPitch")
READING_FIELDS = ("head_yaw", "head_pitch", "torso_roll", "torso_pitch")
READING_SIGMA_DEG = 0.04
READING_LIMIT_DEG = 1.0  # bound of a fitted reading error (25 sigma)
READING_MODELS = ("modelled", "fixed")
DEFAULT_READING_MODEL = "modelled"
CULL_PX = 100.0  # lines whose image stays farther than this from the image are left out of the residual


def parameter_set(name_or_list: str | Sequence[str]) -> tuple[str, ...]:
    if isinstance(name_or_list, str):
        key = name_or_list.strip()
        if key in PARAM_SETS:
            return PARAM_SETS[key]
        names = tuple(n.strip() for n in key.split(",") if n.strip())
    else:
        names = tuple(name_or_list)
    unknown = [n for n in names if n not in PARAMS]
    if unknown or not names:
        raise InputError(f"--params: unknown {', '.join(unknown) or '(empty)'} "
                         f"(use {', '.join(PARAM_SETS)} or names from {', '.join(PARAMS)})")
    return names


@dataclass
class LineObservation:
    index: int
    shot: Shot
    intrinsics: CameraIntrinsics
    pixels: np.ndarray  # (N, 2) detected line points [px]
    vertical: np.ndarray | None = None  # (N,) bool: point from a vertical scan (None: perpendicular residuals)

    def thinned(self, n: int) -> LineObservation:
        """At most n points, evenly spread over the detection order."""
        if len(self.pixels) <= n:
            return self
        idx = np.linspace(0, len(self.pixels) - 1, n).astype(int)
        return LineObservation(self.index, self.shot, self.intrinsics, self.pixels[idx],
                               None if self.vertical is None else self.vertical[idx])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def pose_robot_to_field(shot: Shot, robot_pose: tuple[float, float, float]) -> np.ndarray:
    """4x4 robot frame (floor below the torso, torso heading) in the field frame."""
    x, y, yaw = robot_pose
    T = np.eye(4)
    T[:3, :3] = _rz(yaw)
    T[:3, 3] = [x, y, 0.0]
    T[:3, 3] += T[:3, :3] @ np.array([shot.torso_xy[0], shot.torso_xy[1], 0.0])
    return T


def point_segment_distances(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, S) distances of 2-D points p (N, 2) to segments a-b (S, 2)."""
    ab = b - a
    ap = p[:, None, :] - a[None]
    t = np.clip(np.einsum("nsk,sk->ns", ap, ab) / np.maximum(np.einsum("sk,sk->s", ab, ab), 1e-12), 0.0, 1.0)
    q = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(p[:, None, :] - q, axis=2)


class LineProblem:
    """Pixel residuals of line points against the projected field model, as a function of the
    offsets `names` (the others fixed)."""

    def __init__(self, observations: Sequence[LineObservation], fld: Field, robot_pose: tuple[float, float, float],
                 names: Sequence[str], fixed: Mapping[str, float] | None = None) -> None:
        self.observations = [o for o in observations if len(o.pixels)]
        if not self.observations:
            raise InputError("field-line calibration: no line points in any image (no field lines visible)")
        self.field = fld
        self.robot_pose = robot_pose
        self.names = tuple(names)
        self.fixed = check_offsets(fixed or {})
        segs = np.array(fld.drawn_segments(CIRCLE_SEGMENTS))
        self.seg_a = np.column_stack([segs[:, :2], np.zeros(len(segs))])
        self.seg_b = np.column_stack([segs[:, 2:], np.zeros(len(segs))])
        d = self.seg_b - self.seg_a
        self.seg_n = np.column_stack([-d[:, 1], d[:, 0], np.zeros(len(d))]) / np.maximum(
            np.linalg.norm(d, axis=1), 1e-12)[:, None] * (fld.line_width / 2)  # half-width normal, floor
        times = [o.shot.time for o in self.observations]
        self.fit_drift = all(t is not None for t in times) and (max(times) - min(times) >= MIN_DRIFT_SPAN_S)
        t = np.array([float(t) if t is not None else 0.0 for t in times])
        self.times = t - t.mean() if self.fit_drift else np.zeros(len(t))
        self.n_pose = 5 if self.fit_drift else 4
        # head poses: the images captured with the same readings (both cameras of one head pose)
        keys: dict[tuple, int] = {}
        self.group_of = np.array([keys.setdefault((o.shot.head_yaw, o.shot.head_pitch, o.shot.torso_roll,
                                                   o.shot.torso_pitch, o.shot.time), len(keys))
                                  for o in self.observations])
        self.n_groups = len(keys)
        self.model_readings = False  # `enable_readings` turns the per-pose reading errors on
        self.reading_prior_px = 1.0
        self.reading_sigma = math.radians(READING_SIGMA_DEG)
        self.readings = np.zeros((self.n_groups, len(READINGS)))
        self._shots = [o.shot for o in self.observations]
        self.pose_correction = np.zeros(5)
        self._set_pose(self.pose_correction)
        self.masks = [np.ones(len(o.pixels), dtype=bool) for o in self.observations]
        self.evaluations = 0

    @property
    def time_span(self) -> float:
        """The capture times' span [s] the yaw drift is scaled by (1 when the drift is not fitted)."""
        return float(np.ptp(self.times)) if self.fit_drift else 1.0

    @property
    def n_params(self) -> int:
        return len(self.names) + self.n_pose + (self.readings.size if self.model_readings else 0)

    @property
    def n_global(self) -> int:
        """Offsets + nuisance pose: the parameters every image depends on."""
        return len(self.names) + self.n_pose

    def enable_readings(self, prior_px: float, sigma_deg: float = READING_SIGMA_DEG) -> None:
        """Fit the per-pose reading errors (HeadYaw, HeadPitch, torso roll, torso pitch) as well,
        each with a prior of `sigma_deg`: a residual reading / sigma * `prior_px` per reading (the
        point noise in pixels, so that the prior weighs as a measurement of that sigma)."""
        self.model_readings = True
        self.reading_prior_px = float(prior_px)
        self.reading_sigma = math.radians(sigma_deg)

    def _apply_readings(self, r: np.ndarray) -> None:
        r = np.asarray(r, dtype=float).reshape(self.n_groups, len(READINGS))
        if np.array_equal(r, self.readings):
            return
        self.readings = r.copy()
        for k, o in enumerate(self.observations):
            s, d = self._shots[k], self.readings[self.group_of[k]]
            o.shot = s if not d.any() else dataclasses.replace(
                s, **{f: getattr(s, f) + float(v) for f, v in zip(READING_FIELDS, d, strict=True)})

    @property
    def pose_names(self) -> tuple[str, ...]:
        return POSE[:self.n_pose]

    def pose(self, correction: np.ndarray | None = None) -> tuple[float, float, float]:
        """The robot's mean pose on the field (stated + correction)."""
        c = self.pose_correction if correction is None else correction
        return (self.robot_pose[0] + float(c[0]), self.robot_pose[1] + float(c[1]), self.robot_pose[2] + float(c[2]))

    def pose_of(self, k: int) -> tuple[float, float, float]:
        """The robot's pose at image k's capture (the mean pose plus the yaw drift)."""
        x, y, yaw = self.pose()
        return x, y, yaw + float(self.pose_correction[4]) * float(self.times[k])

    def _set_pose(self, correction: np.ndarray) -> None:
        c = np.zeros(5)
        c[:len(correction)] = np.asarray(correction, dtype=float)
        self.pose_correction = c
        self.field_to_robot = [np.linalg.inv(pose_robot_to_field(o.shot, self.pose_of(k)))
                               for k, o in enumerate(self.observations)]

    def offsets(self, x: np.ndarray) -> dict[str, float]:
        """The chain offsets of a parameter vector (names..., PoseX, PoseY, PoseYaw[, PoseYawRate]);
        sets the pose."""
        x = np.asarray(x, dtype=float)
        out = dict(self.fixed)
        for n, v in zip(self.names, x[:len(self.names)], strict=True):
            out[n] = float(v)
        g = self.n_global
        if x.size >= g and np.any(x[len(self.names):g] != self.pose_correction[:self.n_pose]):
            self._set_pose(x[len(self.names):g])
        if self.model_readings and x.size == self.n_params:
            self._apply_readings(x[g:])
        return out

    def _camera(self, k: int, offsets: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray]:
        """Rotation optical<-robot and camera position in the robot frame."""
        T = pose_camera_to_robot(self.observations[k].shot, offsets)
        return OPTICAL_FROM_CAMERA @ T[:3, :3].T, T[:3, 3] + np.array([0.0, 0.0, self.pose_correction[3]])

    def projected_segments(self, k: int, offsets: Mapping[str, float], near: float = 0.05, edges: bool = False,
                           cull_px: float | None = None):
        """The model's line centres in image k: (a, b) pixel endpoints of their visible parts;
        with `edges`, also the images (a, b) of the two edges' lines (w/2 either side), and with
        `cull_px` only the lines whose image comes within that many pixels of the image."""
        o = self.observations[k]
        R, c = self._camera(k, offsets)
        F = self.field_to_robot[k]
        M = R @ F[:3, :3]  # optical <- field
        m = (F[:3, 3] - c) @ R.T
        A = self.seg_a @ M.T + m
        B = self.seg_b @ M.T + m
        za, zb = A[:, 2], B[:, 2]
        keep = (za > near) | (zb > near)
        A, B, za, zb = A[keep], B[keep], za[keep], zb[keep]
        dz = zb - za
        t = np.clip((near - za) / np.where(np.abs(dz) < 1e-12, 1e-12, dz), 0.0, 1.0)
        A = np.where((za < near)[:, None], A + t[:, None] * (B - A), A)
        dz = B[:, 2] - A[:, 2]
        B = np.where((zb < near)[:, None], A + ((near - A[:, 2]) / np.where(np.abs(dz) < 1e-12, 1e-12, dz))[:, None]
                     * (B - A), B)
        K = o.intrinsics

        def proj(P: np.ndarray) -> np.ndarray:
            z = np.maximum(P[:, 2], 1e-6)
            return np.column_stack([K.fx * P[:, 0] / z + K.cx, K.fy * P[:, 1] / z + K.cy])

        n = len(A)
        uv = proj(np.concatenate([A, B]))
        pa, pb = uv[:n], uv[n:]
        if not edges:
            return pa, pb
        N = self.seg_n[keep] @ M.T
        if cull_px is not None:  # only lines whose image comes within cull_px of the image
            m_lo, m_hi = cull_px + 1.0, cull_px + 1.0  # + the edges' offset from the centre line
            near_image = ~(((pa[:, 0] < -m_lo) & (pb[:, 0] < -m_lo)) | ((pa[:, 0] > K.width - 1 + m_hi) & (pb[:, 0] > K.width - 1 + m_hi))
                           | ((pa[:, 1] < -m_lo) & (pb[:, 1] < -m_lo)) | ((pa[:, 1] > K.height - 1 + m_hi) & (pb[:, 1] > K.height - 1 + m_hi)))
            A, B, N, pa, pb = A[near_image], B[near_image], N[near_image], pa[near_image], pb[near_image]
            n = len(A)
        e = proj(np.concatenate([A + N, B + N, A - N, B - N]))
        return pa, pb, (e[:n], e[n:2 * n]), (e[2 * n:3 * n], e[3 * n:])

    def distances(self, k: int, offsets: Mapping[str, float], pixels: np.ndarray | None = None,
                  vertical: np.ndarray | None = None) -> np.ndarray:
        """Pixel residual of each line point: its distance to the nearest model line, where a
        line's position is the middle between its two projected edges (a detected point is the
        centre of a white run; on near lines that lies below the projected centre line -
        perspective) and a point beyond a line's ends counts that distance as well. With the
        scan direction of each point (column / row) the middle is taken along the scan line,
        as the detector measures it, and scaled to a perpendicular distance; without, it is the
        mean of the perpendicular distances to the two edges. The minimum over the lines keeps
        the residual continuous when the nearest line changes. (Dot products of every point
        with every line as matrix products: the residuals are most of the solver's time.)"""
        o = self.observations[k]
        if pixels is None:
            px = o.pixels[self.masks[k]]
            vertical = None if o.vertical is None else o.vertical[self.masks[k]]
        else:
            px = pixels
        # a line far outside the image is never the nearest one of a point that matters (>= CULL_PX away)
        pa, pb, (e1a, e1b), (e2a, e2b) = self.projected_segments(k, offsets, edges=True,
                                                                 cull_px=CULL_PX)
        if len(pa) == 0:
            return np.full(len(px), 1e3)
        ab = pb - pa
        L2 = np.maximum(np.einsum("sk,sk->s", ab, ab), 1e-12)
        t = (px @ ab.T - np.einsum("sk,sk->s", pa, ab)) / L2
        beyond = np.maximum(np.maximum(-t, t - 1.0), 0.0) * np.sqrt(L2)

        def unit_normal(ea: np.ndarray, eb: np.ndarray) -> np.ndarray:
            d = eb - ea
            return np.column_stack([-d[:, 1], d[:, 0]]) / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)[:, None]

        n1, n2 = unit_normal(e1a, e1b), unit_normal(e2a, e2b)
        s1 = px @ n1.T - np.einsum("sk,sk->s", e1a, n1)  # signed distances to the edges' lines (N, S)
        s2 = px @ n2.T - np.einsum("sk,sk->s", e2a, n2)
        # the middle of the two edges: 0.5 (s1 + s2) across the line; along a point's scan line
        # (column: the normals' v components, row: their u) 0.25 (s1 / c1 + s2 / c2) (c1 + c2)
        if vertical is None:
            mid = 0.5 * (s1 + s2)
        else:
            w1, w2 = [], []
            for axis in (1, 0):  # vertical scans (columns), horizontal scans (rows)
                c1, c2 = n1[:, axis], n2[:, axis]
                ok = (np.abs(c1) > 0.2) & (np.abs(c2) > 0.2) & (c1 * c2 > 0)
                c1, c2 = np.where(ok, c1, 1.0), np.where(ok, c2, 1.0)
                w1.append(np.where(ok, 0.25 * (c1 + c2) / c1, 0.5))
                w2.append(np.where(ok, 0.25 * (c1 + c2) / c2, 0.5))
            nv = int(np.count_nonzero(vertical))
            if vertical[:nv].all():  # the detector's order: column scans first - blocks, no gathers
                mid = np.concatenate([s1[:nv] * w1[0] + s2[:nv] * w2[0], s1[nv:] * w1[1] + s2[nv:] * w2[1]])
            else:
                t1, t2 = np.where(vertical[:, None], w1[0], w1[1]), np.where(vertical[:, None], w2[0], w2[1])
                mid = s1 * t1 + s2 * t2
        return np.sqrt(mid * mid + beyond * beyond).min(axis=1)

    def residuals(self, x: np.ndarray) -> np.ndarray:
        self.evaluations += 1
        off = self.offsets(x)
        r = [self.distances(k, off) for k in range(len(self.observations))]
        if self.model_readings:
            r.append(self.readings.ravel() / self.reading_sigma * self.reading_prior_px)
        return np.concatenate(r)

    def jacobian(self, x: np.ndarray, step: float = 1e-6, central: bool = False) -> np.ndarray:
        """Finite-difference Jacobian of `residuals`; the per-pose readings of all poses are
        stepped together (a pose's readings move only its own images and its prior), so the
        readings cost 4 evaluations, not 4 per pose."""
        x = np.asarray(x, dtype=float)
        r0 = None if central else self.residuals(x)
        n, g = len(x), self.n_global
        J = None

        def diff(idx: np.ndarray, h: float) -> np.ndarray:
            xp = x.copy()
            xp[idx] += h
            rp = self.residuals(xp)
            if central:
                xm = x.copy()
                xm[idx] -= h
                return (rp - self.residuals(xm)) / (2 * h)
            return (rp - r0) / h

        for i in range(g):
            h = step * max(1.0, abs(float(x[i])))
            col = diff(np.array([i]), h)
            if J is None:
                J = np.zeros((len(col), n))
            J[:, i] = col
        if n > g:
            rows = np.cumsum([0] + [int(m.sum()) for m in self.masks])
            nr = len(READINGS)
            prior0 = rows[-1]
            for j in range(nr):
                idx = g + np.arange(self.n_groups) * nr + j
                col = diff(idx, step)
                for k in range(len(self.observations)):
                    c = g + self.group_of[k] * nr + j
                    J[rows[k]:rows[k + 1], c] = col[rows[k]:rows[k + 1]]
                J[prior0 + idx - g, idx] = col[prior0 + idx - g]
            self.offsets(x)
        return J

    def ground_points(self, k: int, offsets: Mapping[str, float], pixels: np.ndarray | None = None) -> np.ndarray:
        """Line points projected onto the floor, robot frame (N, 2); NaN above the horizon."""
        o = self.observations[k]
        px = o.pixels if pixels is None else pixels
        R, c = self._camera(k, offsets)
        K = o.intrinsics
        rays = np.column_stack([(px[:, 0] - K.cx) / K.fx, (px[:, 1] - K.cy) / K.fy, np.ones(len(px))]) @ R
        with np.errstate(divide="ignore", invalid="ignore"):
            s = -c[2] / rays[:, 2]
        g = c[None, :2] + s[:, None] * rays[:, :2]
        g[~(s > 0)] = np.nan
        return g

    def select_points(self, offsets: Mapping[str, float]) -> None:
        """Keep points that land on the floor near the field, away from the robot's own body."""
        f = self.field
        for k, o in enumerate(self.observations):
            g = self.ground_points(k, offsets)
            ok = np.isfinite(g[:, 0])
            d = np.hypot(g[:, 0], g[:, 1])
            ok &= d > OWN_BODY_M
            G = np.column_stack([g, np.zeros(len(g)), np.ones(len(g))]) @ pose_robot_to_field(o.shot, self.pose_of(k)).T
            ok &= f.inside(G[:, :2], margin=f.border)
            self.masks[k] = ok

    def points_per_camera(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for o, m in zip(self.observations, self.masks, strict=True):
            out[o.shot.camera] = out.get(o.shot.camera, 0) + int(m.sum())
        return out


# ----------------------------------------------------------------------------- result types

@dataclass
class Observability:
    std_deg: dict[str, float]  # standard deviation at the measured point noise [deg] (PoseX/PoseY: [m])
    correlated_with: dict[str, tuple[str, float]]
    noise_px: float
    condition: float = float("nan")  # of the Jacobian with unit-norm columns (scale-free; 1 = orthogonal)
    corr: np.ndarray | None = None  # full correlation matrix, rows/columns in std_deg's order

    def correlation(self, a: str, b: str) -> float:
        names = list(self.std_deg)
        return float(self.corr[names.index(a), names.index(b)]) if self.corr is not None else float("nan")

    def to_dict(self) -> dict:
        return {n: {"std_deg": round(self.std_deg[n], 5), "correlated_with": self.correlated_with[n][0],
                    "correlation": round(self.correlated_with[n][1], 4)} for n in self.std_deg}


@dataclass
class LineCalibration:
    names: tuple[str, ...]
    offsets: dict[str, float]  # all PARAMS [rad]
    observability: Observability
    near_px_before: float | None
    near_px_after: float | None
    far_px_before: float | None
    far_px_after: float | None
    rms_px_before: float
    rms_px_after: float
    points_used: int
    shots_used: int
    pose_correction: tuple[float, float, float] = (0.0, 0.0, 0.0)  # fitted actual - stated mean pose [m, m, rad]
    yaw_drift: float | None = None  # fitted yaw drift of the robot during the collection [rad/s]
    height_error: float = 0.0  # fitted camera height error (actual - modelled) [m]
    shots_without_lines: list[str] = field(default_factory=list)
    readings: str = "fixed"  # `modelled`: per-pose reading errors fitted (prior READING_SIGMA_DEG)
    reading_rms_deg: dict[str, float] | None = None  # RMS of the fitted per-pose reading errors [deg]
    # per head pose: its images and the fitted reading errors (true - recorded) [deg] in READINGS order
    pose_readings: list[tuple[list[str], list[float]]] = field(default_factory=list)
    pan_yaw_correlation: dict[str, float] = field(default_factory=dict)  # camera -> corr(CameraPan_c, PoseYaw)
    evaluations: int = 0


def _rms(v: np.ndarray) -> float | None:
    return None if v.size == 0 else float(np.sqrt(np.mean(v**2)))


def _split(problem: LineProblem, offsets: Mapping[str, float], judge: Mapping[str, float]) -> tuple:
    """RMS pixel distance of all used points, of those nearer than 1 m and those farther (the
    distances from the ground projection through `judge` offsets, the same for before/after)."""
    d_all, near, far = [], [], []
    for k, o in enumerate(problem.observations):
        px = o.pixels[problem.masks[k]]
        d = problem.distances(k, offsets, px, None if o.vertical is None else o.vertical[problem.masks[k]])
        g = problem.ground_points(k, judge, px)
        r = np.hypot(g[:, 0], g[:, 1])
        d_all.append(d)
        near.append(d[r < NEAR_M])
        far.append(d[~(r < NEAR_M)])
    return (_rms(np.concatenate(d_all)), _rms(np.concatenate(near)), _rms(np.concatenate(far)))


def observability(problem: LineProblem, x: np.ndarray, noise_px: float) -> Observability:
    """Standard deviations and strongest correlations of the offsets and the nuisance pose (with
    modelled readings: marginal over the per-pose readings, whose priors are in the Jacobian)."""
    J = problem.jacobian(x, step=1e-5, central=True)
    g = problem.n_global
    JtJ = J.T @ J
    try:
        cov = np.linalg.pinv(JtJ, rcond=1e-12) * noise_px**2
    except np.linalg.LinAlgError:
        cov = np.full((len(x), len(x)), np.inf)
    cov = cov[:g, :g]
    J = J[:, :g]
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    corr = cov / np.maximum(np.outer(std, std), 1e-300)
    names = problem.names + problem.pose_names
    partner = {}
    for i, n in enumerate(names):
        c = np.abs(corr[i].copy())
        c[i] = -1
        j = int(np.argmax(c)) if len(names) > 1 else i
        partner[n] = (names[j], float(corr[i, j]) if len(names) > 1 else 0.0)
    sv = np.linalg.svd(J, compute_uv=False)
    if sv.size and sv[-1] < 1e-9 * max(sv[0], 1e-12):
        std = np.where(std < 1e-6, np.inf, std)
    svn = np.linalg.svd(J / np.maximum(np.linalg.norm(J, axis=0), 1e-300), compute_uv=False)
    cond = float(svn[0] / svn[-1]) if svn.size and svn[-1] > 0 else math.inf
    return Observability({n: float(s if n in ("PoseX", "PoseY", "PoseZ") else math.degrees(s))
                          for n, s in zip(names, std, strict=True)}, partner, noise_px, cond, corr)


def _grid_init(problem: LineProblem, start: dict[str, float]) -> dict[str, float]:
    """Per camera: coarse grid over roll x tilt, then pan, with a truncated cost."""
    est = dict(start)
    grid = np.radians(np.arange(-GRID_LIMIT_DEG, GRID_LIMIT_DEG + 1e-9, GRID_DEG))
    rng = np.random.default_rng(0)
    for cam in ("top", "bottom"):
        ks = [k for k, o in enumerate(problem.observations) if o.shot.camera == cam]
        if not ks:
            continue
        sub = {k: problem.observations[k].pixels[rng.permutation(len(problem.observations[k].pixels))[:MAX_POINTS_PER_SHOT]]
               for k in ks}

        def cost(off: dict[str, float], ks=ks, sub=sub) -> float:
            return float(sum(np.sum(np.minimum(problem.distances(k, off, sub[k]), TRUNCATE_PX)) for k in ks))

        best = (math.inf, est)
        for r in grid:
            for t in grid:
                off = {**est, f"CameraRoll_{cam}": r, f"CameraTilt_{cam}": t}
                c = cost(off)
                if c < best[0]:
                    best = (c, off)
        est = best[1]
        for p in np.radians(np.arange(-8.0, 8.0 + 1e-9, 1.0)):
            off = {**est, f"CameraPan_{cam}": p}
            c = cost(off)
            if c < best[0]:
                best = (c, off)
        est = best[1]
    return est


def build_line_observations(shot_set, detector: LineDetectorParams | None = None,
                            images: Mapping[int, np.ndarray] | None = None) -> tuple[list[LineObservation], list[str]]:
    """Detect line points in every image of a field-line set; images without any are listed."""
    import cv2

    obs, empty = [], []
    for k, shot in enumerate(shot_set.shots):
        intr = shot_set.cameras[shot.camera]
        if images is not None and k in images:
            rgb = images[k]
        else:
            path = shot_set.image_path(shot)
            img = cv2.imread(str(path), cv2.IMREAD_COLOR)
            if img is None:
                raise InputError(f"{path}: image missing or unreadable")
            rgb = img[..., ::-1]
        if rgb.shape[:2] != (intr.height, intr.width):
            raise InputError(f"{shot.image}: image is {rgb.shape[1]}x{rgb.shape[0]}, the set says {intr.width}x{intr.height}")
        px, vertical = detect_line_scans(rgb, detector)
        if len(px) == 0:
            empty.append(shot.image)
        obs.append(LineObservation(k, shot, intr, px, vertical))
    return obs, empty


def _fit(observations, fld: Field, robot_pose, names, cams_needed, readings: str,
         start: dict[str, float]) -> tuple[LineProblem, np.ndarray, float]:
    """One fit from `start` (the camera grid search, the robust least squares, two rounds of
    outlier removal, the readings from the second round): (problem, x, RMS px). The problem
    works on copies of the observations (it replaces their shots by the fitted readings)."""
    problem = LineProblem([dataclasses.replace(o) for o in observations], fld, robot_pose, names)
    for cam in sorted(cams_needed):
        shots_with = sum(1 for o in problem.observations if o.shot.camera == cam)
        if shots_with < MIN_SHOTS_PER_CAMERA:
            raise InputError(f"field-line calibration: only {shots_with} {cam}-camera image(s) show field lines "
                             f"(at least {MIN_SHOTS_PER_CAMERA} needed: too few samples)")
    init = _grid_init(problem, start)
    problem.select_points(init)
    counts = problem.points_per_camera()
    for cam in sorted(cams_needed):
        if counts.get(cam, 0) < MIN_POINTS_PER_CAMERA:
            raise InputError(f"field-line calibration: {counts.get(cam, 0)} usable line points in the {cam} camera "
                             f"(at least {MIN_POINTS_PER_CAMERA}: too few samples, or no lines visible)")
    npose = problem.n_pose
    x0 = np.array([init[n] for n in names] + [0.0] * npose)
    bound = math.radians(BOUND_DEG)
    span = problem.time_span
    pb = np.array([2 * MAX_POSE_M, 2 * MAX_POSE_M, math.radians(2 * MAX_POSE_DEG), MAX_HEIGHT_M,
                   math.radians(2 * MAX_POSE_DEG) / span])[:npose]
    lo = np.concatenate([np.full(len(names), -bound), -pb])
    hi = np.concatenate([np.full(len(names), bound), pb])
    x0 = np.clip(x0, lo + 1e-9, hi - 1e-9)
    xs = np.concatenate([np.full(len(names), 0.01), [0.01, 0.01, 0.01, 0.001, 0.01 / span][:npose]])
    res = least_squares(problem.residuals, x0, bounds=(lo, hi), loss="soft_l1", f_scale=1.0, x_scale=xs,
                        diff_step=1e-6, max_nfev=200)
    x = res.x
    for rnd in range(2):  # drop outliers, refit
        off = problem.offsets(x)
        problem.select_points(off)
        d = [problem.distances(k, off) for k in range(len(problem.observations))]
        allr = np.concatenate(d)
        sigma = 1.4826 * float(np.median(np.abs(allr))) if allr.size else 1.0
        cut = max(3.0, 4.0 * sigma)
        for k in range(len(problem.observations)):
            idx = np.flatnonzero(problem.masks[k])
            problem.masks[k][idx[d[k] > cut]] = False
        if rnd == 0 and readings == "modelled":  # from here on the per-pose readings are fitted too
            problem.enable_readings(prior_px=max(sigma, 0.05))
            rb = math.radians(READING_LIMIT_DEG)
            nr = problem.readings.size
            x = np.concatenate([x, np.zeros(nr)])
            lo, hi = np.concatenate([lo, np.full(nr, -rb)]), np.concatenate([hi, np.full(nr, rb)])
            xs = np.concatenate([xs, np.full(nr, problem.reading_sigma)])
        jac = problem.jacobian if problem.model_readings else "2-point"
        res = least_squares(problem.residuals, x, jac=jac, bounds=(lo, hi), loss="soft_l1", f_scale=1.0,
                            x_scale=xs, diff_step=1e-6, max_nfev=200)
        x = res.x
    off = problem.offsets(x)
    r = np.concatenate([problem.distances(k, off) for k in range(len(problem.observations))])
    noise = max(float(np.sqrt(np.mean(r**2))) if r.size else 1.0, 0.05)
    if problem.model_readings:  # the prior's weight and the covariance's noise: the same figure
        problem.reading_prior_px = noise
    return problem, x, noise


def calibrate_lines(shot_set, params: str | Sequence[str] = DEFAULT_PARAM_SET,
                    observations: Sequence[LineObservation] | None = None,
                    readings: str = DEFAULT_READING_MODEL) -> LineCalibration:
    """Fit the chosen offsets to a field-line shot set (see the module docstring). `readings`:
    `modelled` (default) fits every head pose's reading errors with their prior, `fixed` takes the
    recorded readings as exact (the previous model: per-pose errors then reach the offsets)."""
    if readings not in READING_MODELS:
        raise InputError(f"--readings: {readings!r} (use {', '.join(READING_MODELS)})")
    if shot_set.kind != "lines":
        raise InputError(f"{shot_set.source}: not a field-line shot set (kind {shot_set.kind!r}); use --method chessboard")
    names = parameter_set(params)
    fld = load_field(shot_set.field_name)
    if observations is None:
        observations, empty = build_line_observations(shot_set)
    else:
        empty = [o.shot.image for o in observations if len(o.pixels) == 0]
    observations = [o.thinned(MAX_FIT_POINTS_PER_SHOT) for o in observations]
    cams_needed = {n.rsplit("_", 1)[1] for n in names if n.startswith("Camera")}
    problem, x, noise = _fit(observations, fld, shot_set.robot_pose, names, cams_needed, readings, check_offsets({}))
    if noise > RESTART_RMS_PX and {"BodyRoll", "BodyTilt"} <= set(names):
        # a wrong basin (the body's roll/tilt traded against both cameras'): restart with the body tilted
        for roll, tilt in RESTART_BODY_DEG:
            start = check_offsets({"BodyRoll": math.radians(roll), "BodyTilt": math.radians(tilt)})
            cand = _fit(observations, fld, shot_set.robot_pose, names, cams_needed, readings, start)
            if cand[2] < noise:
                problem, x, noise = cand
            if noise <= RESTART_RMS_PX:
                break
    span = problem.time_span
    zero = check_offsets({})
    ob = observability(problem, x, noise)
    # points are not independent along a line (neighbouring scan lines see the same edge):
    # the standard deviations are a lower bound; judged against MAX_STD_DEG
    bad = [n for n, s in ob.std_deg.items() if n not in POSE and not (s <= MAX_STD_DEG)]
    dx, dy, dyaw, dz = (float(v) for v in x[len(names):len(names) + 4])
    drift = float(x[len(names) + 4]) if problem.fit_drift else None
    turned = 0.0 if drift is None else abs(math.degrees(drift)) * span  # over the collection
    moved = math.hypot(dx, dy) > MAX_POSE_M or turned > MAX_POSE_DEG
    if not bad and not moved and noise <= MAX_RMS_PX:
        # a parameter that nearly duplicates the robot's yaw (HeadPan: a turn about the torso's
        # vertical, the yaw's twin up to the torso's lean) trades off against it, however far the
        # fit turned the robot - its lower-bound std hides what the correlation shows (a 0.21 deg
        # std on a HeadPan 6 deg off, the robot turned 5.8 deg with it)
        bad = [n for n in names if abs(ob.correlation(n, "PoseYaw")) > YAW_TWIN_CORRELATION]
    if bad and not moved and noise <= MAX_RMS_PX:  # fits well, but does not determine some parameters
        raise InputError("field-line calibration: the shots do not determine " + ", ".join(
            f"{n} (std {ob.std_deg[n]:.2f} deg, correlated {ob.correlated_with[n][1]:+.2f} with {ob.correlated_with[n][0]})"
            for n in bad) + " - a degenerate parameter set; choose fewer parameters (--params bhuman6 or hulks9)")
    if moved or abs(math.degrees(dyaw)) > MAX_POSE_DEG or noise > MAX_RMS_PX or bad:
        raise InputError(f"field-line calibration: the lines do not fit the field {fld.name} at the stated pose "
                         f"(best fit moves the robot by {math.hypot(dx, dy):.2f} m and {math.degrees(dyaw):+.1f} deg"
                         + (f", turning {turned:.1f} deg during the collection" if drift is not None else "") + ", "
                         f"RMS {noise:.1f} px): the robot is not at the stated pose (robot_pose in the shot set), or the "
                         f"parameter set cannot represent this robot's offsets (try --params hulks9)")
    final = problem.offsets(x)
    fitted_pose, fitted_readings = problem.pose_correction.copy(), problem.readings.copy()
    problem._set_pose(np.zeros(5))  # before: stated pose, recorded readings, no offsets
    problem._apply_readings(np.zeros_like(fitted_readings))
    before = _split(problem, zero, final)
    problem._set_pose(fitted_pose)
    problem._apply_readings(fitted_readings)
    after = _split(problem, final, final)
    reading_rms = ({n: math.degrees(float(np.sqrt(np.mean(fitted_readings[:, i] ** 2))))
                    for i, n in enumerate(READINGS)} if problem.model_readings else None)
    return LineCalibration(names, {n: final[n] for n in PARAMS}, ob, before[1], after[1], before[2], after[2],
                           float(before[0]), float(after[0]), int(sum(m.sum() for m in problem.masks)),
                           len(problem.observations), pose_correction=(dx, dy, dyaw), yaw_drift=drift, height_error=dz,
                           shots_without_lines=empty, readings=readings, reading_rms_deg=reading_rms,
                           pose_readings=[([o.shot.image for k, o in enumerate(problem.observations) if problem.group_of[k] == g],
                                           [math.degrees(float(v)) for v in fitted_readings[g]])
                                          for g in range(problem.n_groups)] if problem.model_readings else [],
                           pan_yaw_correlation={n.rsplit("_", 1)[1]: ob.correlation(n, "PoseYaw")
                                                for n in names if n.startswith("CameraPan")},
                           evaluations=problem.evaluations)


def _zyx(R: np.ndarray) -> tuple[float, float, float]:
    """Angles (z, y, x) [rad] of R = Rz(z) Ry(y) Rx(x)."""
    return (math.atan2(R[1, 0], R[0, 0]), -math.asin(max(-1.0, min(1.0, R[2, 0]))), math.atan2(R[2, 1], R[2, 2]))


def equivalent_line_truth(true_offsets: Mapping[str, float], names: Sequence[str],
                          torso_attitude: tuple[float, float] | None = None,
                          imu_tilt_error: tuple[float, float] | None = None) -> dict[str, float]:
    """The truth in the fitted parameterisation: the values of `names` with which the chain
    reproduces the true camera orientations from the robot's own readings.

    * Without HeadTilt the camera tilts carry it: Ry(HeadTilt) Rz(pan) Ry(tilt) Rx(roll)
      re-decomposed per camera (exact for the rotation; the cameras' parallax - the pitch joint
      moves them by a few mm - is not representable).
    * Without HeadPan, a HeadYaw encoder offset is a rotation about the TORSO's vertical axis:
      Ry(p) Rx(r) Rz(HeadPan) = Rz(a) Ry(p') Rx(r') at the torso's true mean roll r / pitch p
      (`torso_attitude`), i.e. the fitted robot yaw takes a and BodyTilt / BodyRoll take
      p' - p and r' - r (HeadPan * sin(pitch) of roll: 0.1 deg for 2 deg at 3 deg of lean).
      From one stance this is the same image; it stays exact as long as the torso leans the same.
    * `imu_tilt_error` (roll, pitch) - a constant error of the measured torso attitude, such as
      the accelerometer's zero-g bias - is what BodyRoll / BodyTilt correct besides the IMU's
      mounting: the chain adds them to the measured attitude, so they carry minus that error.
    Without `torso_attitude` the HeadPan term is left out (an upright torso)."""
    t = check_offsets(true_offsets, "ground truth")
    out = dict(t)
    if imu_tilt_error is not None:
        out["BodyRoll"] -= float(imu_tilt_error[0])
        out["BodyTilt"] -= float(imu_tilt_error[1])
    if "HeadPan" not in names and torso_attitude is not None:
        r, p = (float(v) for v in torso_attitude)
        M = rot_y(p) @ rot_x(r) @ rot_z(t["HeadPan"])
        _, p2, r2 = _zyx(M)
        out["BodyTilt"] += p2 - p
        out["BodyRoll"] += r2 - r
    if "HeadTilt" not in names:
        for c in ("top", "bottom"):
            M = rot_y(t["HeadTilt"]) @ camera_mount_rotation(c, t)
            out[f"CameraPan_{c}"], out[f"CameraTilt_{c}"], out[f"CameraRoll_{c}"] = _zyx(M)
    return {n: out[n] for n in names}


def line_truth(ground_truth: Mapping) -> dict:
    """A field-line set's simulator truth (its ground_truth.json, reporting only) as the
    arguments of `equivalent_line_truth`: {"offsets": {name: rad}, "torso_attitude": (roll,
    pitch) or None, "imu_tilt_error": (roll, pitch) or None} [rad]."""
    if "offsets_deg" not in ground_truth:
        raise InputError("ground truth: no offsets_deg (simulator sets only)")
    offsets = check_offsets({n: math.radians(v) for n, v in ground_truth["offsets_deg"].items()}, "ground truth")

    def pair(key: str):
        v = ground_truth.get(key)
        return None if v is None else (math.radians(float(v["roll"])), math.radians(float(v["pitch"])))

    return {"offsets": offsets, "torso_attitude": pair("torso_attitude_deg"), "imu_tilt_error": pair("imu_tilt_error_deg")}
