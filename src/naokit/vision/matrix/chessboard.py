"""Phase I and the corner-order part of Phase II of the camera-matrix calibration (report 3.2.3).

Phase I: OpenCV `findChessboardCorners` on the image, then `cornerSubPix` on the grey image
(window 5x5 px, or smaller when the squares are small in the image; termination after 50
iterations or 0.001 px). OpenCV returns the inner corners row by row for the given pattern size
(inner corners per row, rows), but *which* end it starts from depends on how the board lies
in the image: a board lying lengthwise or crosswise to the robot, or seen from the other side,
comes back reversed along either axis (and transposed for square patterns).

`match_order` therefore tries every ordering the detector can produce (4 flips, plus 4
transposed ones when cols == rows) of the expected corners and keeps the one closest to the
detection (the report's `sortingEstimatedPoints`). With the uncalibrated model the expected
corners may be off by a few squares' worth, but a wrong ordering mirrors the grid and costs far
more than a rigid shift, so the choice is robust (tested with shifted and rotated grids).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

FIND_FLAGS = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_FAST_CHECK
SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 0.001)


@dataclass
class Detection:
    """Corners found in one image, (N, 2) pixels in OpenCV's row-by-row order."""

    corners: np.ndarray
    pattern_size: tuple[int, int]
    subpix_window: int


def to_grey(image: np.ndarray) -> np.ndarray:
    if image.ndim == 2:
        return image
    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)


def detect_corners(image: np.ndarray, pattern_size: tuple[int, int]) -> Detection | None:
    """Find the inner corners of a chessboard with `pattern_size` = (per row, rows); None if
    OpenCV does not find the complete pattern."""
    grey = to_grey(image)
    found, corners = cv2.findChessboardCorners(grey, pattern_size, flags=FIND_FLAGS)
    if not found or corners is None or len(corners) != pattern_size[0] * pattern_size[1]:
        return None
    pts = corners.reshape(-1, 2).astype(np.float32)
    # the refinement window must stay inside one square: half the smallest corner spacing
    grid = pts.reshape(pattern_size[1], pattern_size[0], 2)
    spacing = min(np.linalg.norm(np.diff(grid, axis=1), axis=2).min(),
                  np.linalg.norm(np.diff(grid, axis=0), axis=2).min())
    win = int(max(2, min(5, np.floor(spacing / 2.0 - 1.0))))
    refined = cv2.cornerSubPix(grey, pts.reshape(-1, 1, 2).copy(), (win, win), (-1, -1), SUBPIX_CRITERIA)
    return Detection(refined.reshape(-1, 2).astype(float), pattern_size, win)


def orderings(cols: int, rows: int) -> list[np.ndarray]:
    """Index arrays: each maps detection position k to the expected-corner index it may be.

    Expected corners are row by row (index j*cols + i). The 4 flips are always possible; for
    square patterns (cols == rows) the detector may also return the transposed grid."""
    idx = np.arange(cols * rows).reshape(rows, cols)
    out = [idx, idx[:, ::-1], idx[::-1, :], idx[::-1, ::-1]]
    if cols == rows:
        out += [g.T for g in out]
    return [g.ravel().copy() for g in out]


def match_order(detected: np.ndarray, expected: np.ndarray, cols: int, rows: int) -> tuple[np.ndarray, float]:
    """Choose the ordering of `expected` (N, 2) that best matches `detected` (N, 2).

    Returns (perm, rms) with expected[perm][k] corresponding to detected[k]; NaN expected
    corners (behind the camera) count as far away."""
    best_perm, best = None, np.inf
    for perm in orderings(cols, rows):
        d = detected - expected[perm]
        e2 = np.nansum(d * d, axis=1)
        e2[~np.isfinite(d).all(axis=1)] = 1e12
        score = float(np.mean(e2))
        if score < best:
            best_perm, best = perm, score
    return best_perm, float(np.sqrt(best))


def draw_overlay(image: np.ndarray, detected: np.ndarray, before: np.ndarray | None = None,
                 after: np.ndarray | None = None, text: str | None = None) -> np.ndarray:
    """A copy of `image` with the detected corners (green circles), the corners expected before
    calibration (red crosses) and after (blue plus signs), drawn with sub-pixel precision."""
    out = image.copy() if image.ndim == 3 else cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    sh = 4  # fractional bits

    def p(q) -> tuple[int, int]:
        return (int(round(q[0] * (1 << sh))), int(round(q[1] * (1 << sh))))

    for q in detected:
        cv2.circle(out, p(q), 6 << sh, (0, 220, 0), 2, cv2.LINE_AA, sh)
    for pts, colour, diag in ((before, (0, 0, 255), True), (after, (255, 80, 0), False)):
        if pts is None:
            continue
        for q in pts:
            if not np.all(np.isfinite(q)):
                continue
            r = 6
            a, b = ((r, r), (r, -r)) if diag else ((r, 0), (0, r))
            for dx, dy in (a, b):
                cv2.line(out, p((q[0] - dx, q[1] - dy)), p((q[0] + dx, q[1] + dy)), colour, 2, cv2.LINE_AA, sh)
    if text:
        for k, line in enumerate(text.splitlines()):
            cv2.putText(out, line, (12, 32 + 30 * k), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (0, 0, 0), 4, cv2.LINE_AA)
            cv2.putText(out, line, (12, 32 + 30 * k), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (255, 255, 255), 2, cv2.LINE_AA)
    return out


# ----------------------------------------------------------------------------- the robot's pose as a nuisance

ROBOT_POSE = ("RobotX", "RobotY", "RobotZ", "RobotYaw", "RobotYawRate")  # [m], [m], [m], [rad], [rad/s]
ROBOT_POSE_MODES = ("fit", "fixed")
DEFAULT_ROBOT_POSE = "fit"
MIN_DRIFT_SPAN_S = 10.0  # fit the yaw drift only when the capture times span this much
MAX_ROBOT_SHIFT_M = 0.05  # a fitted torso shift beyond this: the robot did not stand where the set says


def _pose_problem_class():
    from naokit.vision.matrix.camera_matrix import (
        CalibrationProblem,
        pose_camera_to_robot,
        project_world,
    )

    class PoseProblem(CalibrationProblem):
        """The chessboard problem with the robot's pose on the floor fitted besides the offsets:
        the torso is never exactly where the shot file says (placement on the T-junction, leg
        encoder offsets in the leg FK, the robot turning slowly on its feet while the head moves).
        The camera pose in the board frame is Trans(RobotX, RobotY, 0) Rz(RobotYaw + RobotYawRate
        (t - t_mean)) times the chain's; the yaw also carries a HeadYaw encoder offset, so HeadPan
        is not fitted with it."""

        def __init__(self, observations, names, nuisance) -> None:
            super().__init__(observations, names)
            self.names = tuple(names) + tuple(nuisance)
            times = [o.shot.time for o in self.observations if o.shot.time is not None]
            self.t_mean = float(np.mean(times)) if times else 0.0

        def offsets(self, x):
            out = dict(self.fixed)
            out.update(dict.fromkeys(ROBOT_POSE, 0.0))
            for n, v in zip(self.names, np.asarray(x, dtype=float), strict=True):
                out[n] = float(v)
            return out

        def predict(self, offsets):
            out = []
            for o in self.observations:
                t = (o.shot.time if o.shot.time is not None else self.t_mean) - self.t_mean
                a = offsets.get("RobotYaw", 0.0) + offsets.get("RobotYawRate", 0.0) * t
                c, s = math.cos(a), math.sin(a)
                T = np.eye(4)
                T[:2, :2] = [[c, -s], [s, c]]
                T[:3, 3] = (offsets.get("RobotX", 0.0), offsets.get("RobotY", 0.0), offsets.get("RobotZ", 0.0))
                out.append(project_world(o.intrinsics, T @ pose_camera_to_robot(o.shot, offsets), o.points))
            return out

    return PoseProblem


def robot_pose_mode(shot_set, mode: str = "auto") -> str:
    """`auto`: "fit" for a set a standing robot recorded (every shot has a capture time and the
    torso's offset from the feet), "fixed" for sets in the report's form (torso over the origin)."""
    if mode != "auto":
        return mode
    recorded = all(s.time is not None for s in shot_set.shots) and any(any(s.torso_xy) for s in shot_set.shots)
    return "fit" if recorded else "fixed"


def make_problem(observations, names):
    """The problem for a fitted name list: with robot-pose names a pose-nuisance problem."""
    from naokit.vision.matrix.camera_matrix import CalibrationProblem

    nuisance = [n for n in names if n in ROBOT_POSE]
    offsets = [n for n in names if n not in ROBOT_POSE]
    if not nuisance:
        return CalibrationProblem(observations, offsets)
    return _pose_problem_class()(observations, offsets, nuisance)


def robot_pose_json(offsets: dict) -> dict | None:
    """The fitted robot-pose correction for a JSON report (None if it was not fitted)."""
    if not any(k in offsets for k in ROBOT_POSE):
        return None
    return {"x_m": round(offsets.get("RobotX", 0.0), 5), "y_m": round(offsets.get("RobotY", 0.0), 5),
            "z_m": round(offsets.get("RobotZ", 0.0), 5),
            "yaw_deg": round(math.degrees(offsets.get("RobotYaw", 0.0)), 4),
            "yaw_drift_deg_per_s": round(math.degrees(offsets.get("RobotYawRate", 0.0)), 5)}


def calibrate_chessboard(shot_set, solvers=("lsq",), rng=None, params=None, plausible_px: float = 3.0,
                         budget=None, warn=None, robot_pose: str = DEFAULT_ROBOT_POSE):
    """The chessboard calibration. `robot_pose="fixed"`: the report's (and
    `camera_matrix.calibrate`'s) model - the torso stands exactly where the shot file says.
    `"fit"` (default): the robot's pose on the floor (x, y, yaw and, over >= MIN_DRIFT_SPAN_S of
    capture times, its yaw drift) is fitted besides the offsets, HeadPan left out (a HeadYaw
    encoder offset is the same rotation as a robot yaw), HeadTilt too when the shots do not
    separate it from the camera tilts; the steps otherwise as `camera_matrix.calibrate` (robust
    pre-fit, implausible shots flagged and excluded, every solver from zero). A fitted torso shift
    beyond MAX_ROBOT_SHIFT_M means the robot did not stand where the set says: InputError."""
    from naokit.errors import InputError
    from naokit.vision.matrix import camera_matrix as cm
    from naokit.vision.matrix.lines import equivalent_line_truth

    if robot_pose not in ROBOT_POSE_MODES:
        raise InputError(f"--robot-pose: {robot_pose!r} (use {' or '.join(ROBOT_POSE_MODES)})")
    if robot_pose == "fixed":
        return cm.calibrate(shot_set, solvers, rng, params, plausible_px, budget, warn)
    rng = rng if rng is not None else np.random.default_rng(0)
    for s in solvers:
        if s not in cm.SOLVERS:
            raise InputError(f"solver: {s!r} unknown (use {', '.join(cm.SOLVERS)} or all)")
    obs, skipped = cm.build_observations(shot_set, warn=warn)
    _need_shots(obs, len(shot_set.shots), cm.MIN_SHOTS)

    def nuisance(observations) -> list[str]:
        times = [o.shot.time for o in observations if o.shot.time is not None]
        span = (max(times) - min(times)) if times else 0.0
        return ["RobotX", "RobotY", "RobotZ"] + (["RobotYawRate"] if span >= MIN_DRIFT_SPAN_S else [])

    def candidates(observations) -> list[str]:
        return list(cm.candidate_parameters(observations, params))

    flagged: list[dict] = []
    for _ in range(3):
        names = candidates(obs) + nuisance(obs)
        problem = make_problem(obs, names)
        pre = cm.solve(problem, "lsq", rng)
        errs = cm.split_errors(problem, problem.offsets(pre.x)).per_shot
        bad = [k for k, e in enumerate(errs) if e > plausible_px]
        if not bad:
            break
        for k in bad:
            flagged.append({"image": obs[k].shot.image, "rms_px": round(errs[k], 3)})
            skipped.append({"image": obs[k].shot.image,
                            "reason": f"implausible: {errs[k]:.1f} px RMS after calibration (limit {plausible_px} px)"})
            if warn:
                warn(f"{shot_set.image_path(obs[k].shot)}: implausible residuals of {errs[k]:.1f} px RMS after "
                     f"calibration (limit {plausible_px} px) - shot excluded")
        obs = [o for k, o in enumerate(obs) if k not in bad]
        _need_shots(obs, len(shot_set.shots), cm.MIN_SHOTS)
    pre_names = problem.names
    res = problem.residuals(pre.x)
    noise = max(float(np.sqrt(np.sum(res * res) / max(res.size - len(names), 1))), cm.NOISE_FLOOR_PX)
    limit = cm.IDENTIFIABLE_DEG / noise
    idf = cm.identifiability(make_problem(obs, names))
    notes = ["the robot's pose on the floor is fitted besides the offsets (HeadPan is carried by its yaw)"]
    notes += [f"no usable shot of the {c} camera: its offsets are not calibrated"
              for c in ("top", "bottom") if c not in {o.shot.camera for o in obs}]
    if params is None and "HeadTilt" in names and idf.std_deg_per_px["HeadTilt"] > limit:
        names.remove("HeadTilt")
        notes.append(f"HeadTilt is not separable from the camera tilts with these shots ({idf.reason('HeadTilt')}); "
                     "the camera tilts carry it")
        idf = cm.identifiability(make_problem(obs, names))
    bad = [n for n in idf.not_identifiable(limit) if n not in ROBOT_POSE]
    if bad:
        raise InputError(f"the {len(obs)} usable shots do not determine " + "; ".join(idf.reason(n) for n in bad)
                         + f" (need <= {cm.IDENTIFIABLE_DEG} deg at {noise:.2f} px corner noise)"
                         + " - add shots (other head directions, near and far boards, both cameras)")
    shift = pre.x[[k for k, n in enumerate(problem.names) if n in ("RobotX", "RobotY", "RobotZ")]]
    if np.max(np.abs(shift)) > MAX_ROBOT_SHIFT_M:
        raise InputError(f"{shot_set.source}: the boards fit only with the robot moved by "
                         + ", ".join(f"{v * 1000:+.0f} mm" for v in shift) + " (x, y, z): the robot did not stand "
                         f"where the set says or the board positions are wrong (more than {MAX_ROBOT_SHIFT_M * 1000:.0f} mm)")
    fitted = tuple(n for n in names if n not in ROBOT_POSE)
    problem = make_problem(obs, names)
    before = cm.split_errors(problem, problem.offsets(np.zeros(len(names))))
    reports = []
    for s in solvers:
        r = pre if (s == "lsq" and problem.names == pre_names and budget is None) else cm.solve(problem, s, rng, budget)
        off = problem.offsets(r.x)
        reports.append(cm.SolverReport(r, off, before, cm.split_errors(problem, off)))
    truth = None
    gt = shot_set.read_ground_truth()
    if isinstance(gt, dict) and isinstance(gt.get("offsets_deg"), dict):
        truth = equivalent_line_truth(cm.check_offsets({k: math.radians(float(v)) for k, v in gt["offsets_deg"].items()}),
                                      fitted)
    idf_fitted = cm.Identifiability(fitted, {n: idf.std_deg_per_px[n] for n in fitted},
                                    {n: v for n, v in idf.correlated_with.items() if n in fitted}, idf.singular_values)
    return cm.CalibrationResult(fitted, obs, skipped, flagged, idf_fitted, reports, notes, truth, noise)


def _need_shots(obs, total: int, minimum: int) -> None:
    from naokit.errors import InputError

    if len(obs) < minimum:
        raise InputError(f"only {len(obs)} of {total} shots are usable; the calibration needs at least "
                         f"{minimum} (head turned to 3 directions, board fully visible in each)")
