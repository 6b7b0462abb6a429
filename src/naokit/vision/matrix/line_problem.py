"""The field-line problem of `naokit.vision.matrix.lines`: pixel residuals of detected line
points against the field model projected through the kinematic chain, and their Jacobian.

`LineProblem` holds the observations (`LineObservation`: one image's line points), the field's
drawn segments placed in the robot frame by the stated pose (`pose_robot_to_field`), and maps a
parameter vector - the chosen chain offsets, the nuisance pose terms (`POSE`) and, with
per-pose readings, the four readings of every head pose (`READINGS`, prior `READING_SIGMA_DEG`)
- to residuals: a point's distance along its scan line to the nearest projected line (the middle
between the line's two edges), with the distance beyond a line's end included
(`point_segment_distances`). The solver, the start search, observability and refusals are in
`naokit.vision.matrix.lines`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from naokit.errors import InputError
from naokit.field import Field
from naokit.vision.matrix.camera_matrix import check_offsets, pose_camera_to_robot
from naokit.vision.matrix.camera_model import OPTICAL_FROM_CAMERA, CameraIntrinsics
from naokit.vision.matrix.shots import Shot

OWN_BODY_M = 0.25
CIRCLE_SEGMENTS = 64
# nuisance: actual - stated robot pose [m, m, rad], camera height error [m], yaw drift [rad/s]
POSE = ("PoseX", "PoseY", "PoseYaw", "PoseZ", "PoseYawRate")
MIN_DRIFT_SPAN_S = 5.0  # the yaw drift is fitted when the capture times span at least this
# per head pose, the readings the chain uses (HeadYaw, HeadPitch, torso roll, torso pitch) are fitted
# with a prior of READING_SIGMA_DEG each (see `LineProblem`): the NAO's encoder quantum (0.088 deg)
# and 0.1 deg of gear play, both uniform, give sqrt((0.088^2 + 0.1^2) / 12) = 0.04 deg per joint; the
# IMU's attitude averaged over the pose's window taken as uncertain as that
READINGS = ("HeadYaw", "HeadPitch", "TorsoRoll", "TorsoPitch")
READING_FIELDS = ("head_yaw", "head_pitch", "torso_roll", "torso_pitch")
READING_SIGMA_DEG = 0.04
CULL_PX = 100.0  # lines whose image stays farther than this from the image are left out of the residual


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
