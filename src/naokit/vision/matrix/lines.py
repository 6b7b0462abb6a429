"""Camera-matrix calibration from field lines (no chessboard): the robot stands at a known pose,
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
   residual continuous. The residuals and their Jacobian are
   `naokit.vision.matrix.line_problem.LineProblem`.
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
)
from naokit.vision.matrix.line_detection import LineDetectorParams, detect_line_scans
from naokit.vision.matrix.line_problem import (  # noqa: F401 (re-exported: the problem's public names)
    CIRCLE_SEGMENTS,
    CULL_PX,
    MIN_DRIFT_SPAN_S,
    OWN_BODY_M,
    POSE,
    READING_FIELDS,
    READING_SIGMA_DEG,
    READINGS,
    LineObservation,
    LineProblem,
    point_segment_distances,
    pose_robot_to_field,
)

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
GRID_DEG = 2.0
GRID_LIMIT_DEG = 14.0
TRUNCATE_PX = 15.0
MAX_POINTS_PER_SHOT = 60  # in the grid search
MAX_FIT_POINTS_PER_SHOT = 300  # in the least squares (evenly thinned)
MAX_POSE_M = 0.25
MAX_POSE_DEG = 8.0
YAW_TWIN_CORRELATION = 0.99  # |corr| with the robot yaw beyond which a parameter is its twin
MAX_HEIGHT_M = 0.02
MAX_RMS_PX = 4.0  # after the fit; more = the lines do not match the field at the stated pose
RESTART_RMS_PX = 1.0  # a fit left above this (a good one: 0.3-0.4 px at the simulated detector's noise) ...
RESTART_BODY_DEG = ((2.0, 0.0), (0.0, -2.0), (-2.0, 0.0), (0.0, 2.0))  # ... restarts from these BodyRoll/Tilt
READING_LIMIT_DEG = 1.0  # bound of a fitted reading error (25 sigma)
READING_MODELS = ("modelled", "fixed")
DEFAULT_READING_MODEL = "modelled"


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
