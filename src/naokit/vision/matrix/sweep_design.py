"""Predicted observability of a head sweep before the robot moves: how well would the field-line
fit separate each camera's pan from the robot's yaw on the field?

Physics. A camera pan alpha turns the camera about its own up axis; a robot yaw beta turns it
about the world's vertical. In the camera frame (tilted down by theta = the camera's mounting
tilt + HeadPitch + torso pitch) the yaw is a pan of beta cos(theta) plus a roll of -beta
sin(theta). Per camera the fit has a constant pan and a constant roll, so beta is told apart
from both only by how (cos theta, -sin theta) turns across the camera's images: the spread of
theta over the images that show lines decides it. The residual noise that matters is per head
pose, not per point: where the head comes to rest inside the gears' play and the encoder's
quantum (HeadYaw / HeadPitch, `PoseNoise`) and the IMU's attitude after averaging moves
every point of both images of a pose together - a HeadYaw error is a robot-yaw error of that
pose. The point count does not average it away.

`predict(...)` builds the sweep's images from the field model (line points projected through
the nominal chain at the stated pose, thinned as the solver thins them), the solver's Jacobian
at zero offsets (`naokit.vision.matrix.lines.LineProblem`: the same residuals, parameters and
nuisance pose as `calibrate_lines`), and the per-pose reading Jacobians; the least-squares
estimate's covariance under per-pose noise is the sandwich A (J' S J) A with A = (J' J)^-1 and
S = pixel noise + sum over poses of J_h Sigma_h J_h'. Reported: the predicted standard
deviation of every parameter and the correlation of each camera pan with the robot yaw (the
estimator's own `observability` definition: from J' J). A plan, not evidence: the sweeps are
judged on rendered images (`benchmarks/camera_lines_day.py`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from naokit.field import Field
from naokit.vision.matrix.camera_matrix import (
    check_offsets,
    pose_camera_to_robot,
    standing_torso_height,
)
from naokit.vision.matrix.camera_model import OPTICAL_FROM_CAMERA, CameraIntrinsics
from naokit.vision.matrix.lines import (
    MAX_FIT_POINTS_PER_SHOT,
    OWN_BODY_M,
    LineObservation,
    LineProblem,
    parameter_set,
    pose_robot_to_field,
)
from naokit.vision.matrix.shots import Shot
from naokit.vision.matrix.sweep import CAMERA_TILT_RAD, MAX_RANGE_M, _ground_samples

MIN_DESIGN_POINTS = 20  # an image with fewer model points is taken as one without lines


@dataclass(frozen=True)
class PoseNoise:
    """Per-head-pose reading errors [deg] (1 sigma) and per-point pixel noise [px]. Defaults: the
    NAO's encoder quantum (4096 steps per turn, 0.088 deg) and 0.1 deg of gear play, both uniform:
    sqrt((0.088^2 + 0.1^2) / 12) = 0.04 deg per head joint; the IMU's averaged pitch about as
    much, its roll (the stance is wide sideways) a quarter of it; 0.5 px per detected point."""

    head_yaw_deg: float = 0.04
    head_pitch_deg: float = 0.04
    torso_roll_deg: float = 0.01
    torso_pitch_deg: float = 0.04
    pixel_px: float = 0.5


@dataclass
class SweepPrediction:
    names: tuple[str, ...]  # fitted parameters + the nuisance pose
    std_deg: dict[str, float]  # predicted (sandwich) standard deviation [deg; m for PoseX/Y/Z]
    std_modelled_deg: dict[str, float]  # the same when the fit models the per-pose readings (prior sigma)
    pan_yaw_correlation: dict[str, float]  # camera -> corr(CameraPan_c, PoseYaw) from J'J
    images_with_lines: dict[str, int]
    theta_span_deg: dict[str, float]  # camera -> spread of its viewing tilt over the images with lines

    def worst_pan_std_deg(self) -> float:
        return max(self.std_deg[n] for n in self.names if n.startswith("CameraPan"))


def _design_shots(fld: Field, robot_pose, poses, intrinsics: CameraIntrinsics, seconds_per_pose: float,
                  torso_pitch: float) -> list[LineObservation]:
    g = _ground_samples(fld)
    G = np.column_stack([g, np.zeros(len(g)), np.ones(len(g))])
    zero = check_offsets({})
    h = standing_torso_height()
    obs: list[LineObservation] = []
    for p, (yaw, pitch) in enumerate(poses):
        for cam in ("top", "bottom"):
            shot = Shot(f"design_{p:02d}_{cam}", cam, float(yaw), float(pitch), 0.0, torso_pitch, h, None,
                        (0.0, 0.0), p * seconds_per_pose)
            T = pose_robot_to_field(shot, robot_pose) @ pose_camera_to_robot(shot, zero)
            P = (G @ np.linalg.inv(T).T)[:, :3] @ OPTICAL_FROM_CAMERA.T
            z = P[:, 2]
            with np.errstate(divide="ignore", invalid="ignore"):
                u = intrinsics.fx * P[:, 0] / z + intrinsics.cx
                v = intrinsics.fy * P[:, 1] / z + intrinsics.cy
            r = np.hypot(g[:, 0] - T[0, 3], g[:, 1] - T[1, 3])
            ok = ((z > 0.05) & (u >= 0) & (u <= intrinsics.width - 1) & (v >= 0) & (v <= intrinsics.height - 1)
                  & (r > OWN_BODY_M) & (r < MAX_RANGE_M) & fld.inside(g, margin=fld.border))
            if ok.sum() >= MIN_DESIGN_POINTS:
                o = LineObservation(len(obs), shot, intrinsics, np.column_stack([u[ok], v[ok]]), None)
                obs.append(o.thinned(MAX_FIT_POINTS_PER_SHOT))
    return obs


def _jac(f, x: np.ndarray, step: float = 1e-6) -> np.ndarray:
    cols = []
    for i in range(len(x)):
        d = np.zeros_like(x)
        d[i] = step
        cols.append((f(x + d) - f(x - d)) / (2 * step))
    return np.column_stack(cols)


READINGS = ("head_yaw", "head_pitch", "torso_roll", "torso_pitch")


def predict(fld: Field, robot_pose: tuple[float, float, float], poses: Sequence[tuple[float, float]],
            intrinsics: CameraIntrinsics, params: str | Sequence[str] = "hulks9", noise: PoseNoise | None = None,
            seconds_per_pose: float = 3.3, torso_pitch: float = 0.0) -> SweepPrediction:
    """Predicted observability of the head poses `poses` [(yaw, pitch) rad] (see the module
    docstring). `torso_pitch` [rad]: the stance's forward lean."""
    noise = noise or PoseNoise()
    names = parameter_set(params)
    obs = _design_shots(fld, robot_pose, poses, intrinsics, seconds_per_pose, torso_pitch)
    seen = {o.shot.camera for o in obs}  # a camera without images has no parameters to predict
    names = tuple(n for n in names if not n.startswith("Camera") or n.rsplit("_", 1)[1] in seen)
    prob = LineProblem(obs, fld, robot_pose, names)
    x0 = np.zeros(prob.n_params)
    J = _jac(prob.residuals, x0)
    rows = np.cumsum([0] + [len(o.pixels) for o in prob.observations])
    sig = np.radians([noise.head_yaw_deg, noise.head_pitch_deg, noise.torso_roll_deg, noise.torso_pitch_deg])
    middle = noise.pixel_px**2 * (J.T @ J)
    off = prob.offsets(x0)
    n_th = J.shape[1]
    info_blocks = []  # per pose: (J_p' J_h, J_h' J_h) for the estimate that models the per-pose readings
    for p in sorted({o.shot.image.split("_")[1] for o in prob.observations}):
        ks = [k for k, o in enumerate(prob.observations) if o.shot.image.split("_")[1] == p]
        base = [prob.observations[k].shot for k in ks]

        def res(dr: np.ndarray, ks=ks, base=base) -> np.ndarray:
            for k, s in zip(ks, base, strict=True):
                prob.observations[k].shot = dataclasses.replace(
                    s, **{f: getattr(s, f) + float(d) for f, d in zip(READINGS, dr, strict=True)})
            out = np.concatenate([prob.distances(k, off) for k in ks])
            for k, s in zip(ks, base, strict=True):
                prob.observations[k].shot = s
            return out

        Jh = _jac(res, np.zeros(4))  # rows of this pose's images only
        Jp = np.concatenate([J[rows[k]:rows[k + 1]] for k in ks])
        B = Jp.T @ Jh * sig
        middle += B @ B.T
        info_blocks.append((Jp.T @ Jh, Jh.T @ Jh))
    A = np.linalg.pinv(J.T @ J, rcond=1e-12)
    cov = A @ middle @ A
    # modelled readings (random effects, prior sigma): Schur complement of the per-pose blocks
    info = (J.T @ J) / noise.pixel_px**2
    for C, H in info_blocks:
        Hp = H / noise.pixel_px**2 + np.diag(1.0 / sig**2)
        info -= (C / noise.pixel_px**2) @ np.linalg.solve(Hp, C.T / noise.pixel_px**2)
    cov_re = np.linalg.pinv(info, rcond=1e-12)
    del n_th
    all_names = prob.names + prob.pose_names
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    std_re = np.sqrt(np.maximum(np.diag(cov_re), 0.0))
    formal = A / np.maximum(np.sqrt(np.outer(np.diag(A), np.diag(A))), 1e-300)
    iy = all_names.index("PoseYaw")
    corr = {n.rsplit("_", 1)[1]: float(formal[i, iy]) for i, n in enumerate(all_names) if n.startswith("CameraPan")}
    counts: dict[str, int] = {}
    thetas: dict[str, list[float]] = {}

    for o in prob.observations:
        c = o.shot.camera
        counts[c] = counts.get(c, 0) + 1
        thetas.setdefault(c, []).append(CAMERA_TILT_RAD[c] + o.shot.head_pitch + torso_pitch)
    return SweepPrediction(all_names, {n: float(s if n in ("PoseX", "PoseY", "PoseZ") else math.degrees(s))
                                       for n, s in zip(all_names, std, strict=True)},
                           {n: float(s if n in ("PoseX", "PoseY", "PoseZ") else math.degrees(s))
                            for n, s in zip(all_names, std_re, strict=True)},
                           corr, counts, {c: math.degrees(float(np.ptp(v))) for c, v in thetas.items()})
