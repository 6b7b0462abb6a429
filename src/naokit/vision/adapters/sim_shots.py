"""Honest shot sets: field-line images rendered by MuJoCo from the simulated robot as it stands.

`shoot_lines(out_dir, seed, config)` builds a `SimRobot` with hidden faults drawn like real
robots (`draw_real_faults`), places it at the stated pose, lets the physics settle, sweeps the
head (`SWEEPS`; each pose approached from the same side, `approach_rad`, so the joints' play is
taken up the same way) and at every head pose buffers `imu_window_s` of joint readings and raw
IMU samples, takes both images at the window's middle and records what a real robot would: the
measured HeadYaw / HeadPitch (mean over the window; encoder offsets, noise and play of the
simulator's sensor model), the torso roll / pitch at the image time from the buffered IMU
(`naokit.vision.matrix.attitude`; noise, mounting error), the torso height and offset from the feet from the leg
forward kinematics of the measured joint angles, and both camera images (MuJoCo render through
the cameras' true, mis-mounted poses; Gaussian blur and sensor noise added). The truth
(`ground_truth.json`: offsets, and per image the true camera / torso poses and head angles) is
written beside the set for reporting only.

Faults drawn like real robots (`draw_real_faults`): per camera |roll|, |pitch| (tilt), |yaw|
(pan) log-normal with medians 1.8 / 1.1 / 0.8 deg (HULKs' shipped per-head corrections: median
|roll| ~ 1.8 deg, |pitch| ~ 1.1 deg, a tail up to 7-14 deg), log-sigma 0.9, capped at 14 / 12 /
7 deg, random signs; IMU mounting roll/tilt median 0.5 deg (cap 3 deg); encoder offsets of all
joints N(0, 1 deg) (the simulator's factory-calibration fault).

Sweeps (head poses; both cameras are captured at each):
* `planned` (default) - `naokit.vision.matrix.sweep.plan_sweep`: 4 rows of head pitch (-0.45,
  -0.15, 0.15, 0.45 rad) x 5 yaws spread over the range in which the field model shows lines at
  the stated pose (the wide pitch range separates the camera pans from the robot's yaw; see
  that module); 1 s IMU window per pose.
* `planned-flat` - the planned rows flattened where the head's shell stops them: every yaw at the
  nearest reachable pitch (the rows' pitch spread is lost at large yaw; kept for comparison,
  `benchmarks/camera_lines_rows.py`).
* `bhuman5` - B-Human's automatic camera calibrator: head pans 2.1, 1.0, 0.1, -1.0, -2.1 rad
  (clamped to the NAO's +-2.0857), once at head tilt -0.25 rad (for the lower camera) and once
  at 0.38 rad (for the upper camera); head speed 0.5 rad/s, 0.5 s wait after each motion.
* `serpentine` - NaoTH-style serpentine sweep: 9 pans from -1.8 to 1.8 rad in 4 rows of head
  pitch (-0.3, 0.0, 0.25, 0.45 rad), direction alternating per row (36 poses).
Every sweep's pitches are kept inside the head's anti-collision range at their yaw
(`naokit.robot.head_limits`; e.g. B-Human's 0.38 rad becomes 0.31 rad at the 2.08 rad pans),
as a real NAO's shell forces and the teams' head-limit tables do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from naokit.errors import InputError
from naokit.field import DEFAULT_FIELD, load_field
from naokit.fileio import atomic_write_bytes, atomic_write_json
from naokit.robot.kinematics import pose_sole_to_torso
from naokit.robot.port import JOINT_INDEX
from naokit.vision.matrix.attitude import attitude_at
from naokit.vision.matrix.camera_matrix import PARAMS
from naokit.vision.matrix.camera_model import CameraIntrinsics
from naokit.vision.matrix.shots import Shot, ShotSet, save_shot_set

HEAD_YAW_LIMIT = 2.08  # [rad] just inside the NAO HeadYaw range (+-2.0857)
SWEEPS = ("planned", "bhuman5", "serpentine", "planned-flat")
DEFAULT_SWEEP = "planned"


def sweep_poses(name: str, field_name: str | None = None, robot_pose: tuple[float, float, float] | None = None,
                intrinsics: CameraIntrinsics | None = None) -> list[tuple[float, float]]:
    """(head_yaw, head_pitch) [rad] in the order the head visits them; `planned` needs the
    field, the stated pose and the camera intrinsics (`naokit.vision.matrix.sweep.plan_sweep`)."""
    if name in ("planned", "planned-flat"):
        from naokit.vision.matrix.sweep import MAX_PITCH_SHIFT, plan_sweep

        fname = field_name or DEFAULT_FIELD
        pose = robot_pose if robot_pose is not None else standard_pose(fname)
        poses = plan_sweep(load_field(fname), pose, intrinsics or intrinsics_of_render(640, 480),
                           max_shift=MAX_PITCH_SHIFT if name == "planned" else math.inf)
        if not poses:
            raise InputError(f"--sweep {name}: no head pose shows field lines from the stated pose "
                             f"({pose[0]:.2f}, {pose[1]:.2f}) m on {fname} (the robot stands off the field?)")
        return poses
    from naokit.vision.matrix.sweep import reachable_pitch  # the head's anti-collision range

    if name == "bhuman5":
        pans = [max(-HEAD_YAW_LIMIT, min(HEAD_YAW_LIMIT, p)) for p in (2.1, 1.0, 0.1, -1.0, -2.1)]
        return [(p, reachable_pitch(p, -0.25)) for p in pans] + [(p, reachable_pitch(p, 0.38)) for p in reversed(pans)]
    if name == "serpentine":
        out = []
        for k, pitch in enumerate((-0.3, 0.0, 0.25, 0.45)):
            yaws = np.linspace(-1.8, 1.8, 9)
            out += [(float(y), reachable_pitch(float(y), pitch)) for y in (yaws if k % 2 == 0 else yaws[::-1])]
        return out
    raise InputError(f"--sweep: {name!r} (use {', '.join(SWEEPS)})")


def standard_pose(field_name: str = DEFAULT_FIELD, distance: float = 1.5) -> tuple[float, float, float]:
    """The stated calibration pose: `distance` out from the opponent goal area's left corner,
    away from the goal centre, facing the goal centre. (x, y, yaw) [m, rad]."""
    f = load_field(field_name)
    corner = np.array([f.half_length - f.goal_area_length, f.goal_area_width / 2])
    goal = np.array([f.half_length, 0.0])
    d = (corner - goal) / np.linalg.norm(corner - goal)
    p = corner + distance * d
    yaw = math.atan2(goal[1] - p[1], goal[0] - p[0])
    return float(p[0]), float(p[1]), yaw


def _lognormal_signed(rng: np.random.Generator, median_deg: float, cap_deg: float, sigma: float = 0.9) -> float:
    mag = min(cap_deg, float(median_deg * math.exp(sigma * rng.standard_normal())))
    return math.radians(mag if rng.random() < 0.5 else -mag)


def draw_real_faults(rng: np.random.Generator):
    """Faults of a robot as they come (see the module docstring)."""
    from naokit.sim.faults import Faults

    base = Faults.draw(rng, sigma_encoder=math.radians(1.0))
    cams = {c: (_lognormal_signed(rng, 1.8, 14.0), _lognormal_signed(rng, 1.1, 12.0), _lognormal_signed(rng, 0.8, 7.0))
            for c in ("top", "bottom")}
    return Faults(base.encoder_offsets, cams, _lognormal_signed(rng, 0.5, 3.0), _lognormal_signed(rng, 0.5, 3.0))


def true_offsets(faults) -> dict[str, float]:
    """The faults in the camera-matrix chain's parameters (`naokit.vision.matrix.camera_matrix`):
    the chain adds HeadPan / HeadTilt to the MEASURED head angles, and the encoder reads true +
    offset, so HeadPan = -offset(HeadYaw), HeadTilt = -offset(HeadPitch)."""
    out = {"BodyRoll": faults.body_roll, "BodyTilt": faults.body_tilt,
           "HeadPan": -float(faults.encoder_offsets[JOINT_INDEX["HeadYaw"]]),
           "HeadTilt": -float(faults.encoder_offsets[JOINT_INDEX["HeadPitch"]])}
    for c in ("top", "bottom"):
        r, t, p = faults.camera_offsets[c]
        out[f"CameraRoll_{c}"], out[f"CameraTilt_{c}"], out[f"CameraPan_{c}"] = r, t, p
    return {k: float(out[k]) for k in PARAMS}


@dataclass(frozen=True)
class LineShootConfig:
    field: str = DEFAULT_FIELD
    pose: tuple[float, float, float] | None = None  # stated pose; None = standard_pose(field)
    pose_error: tuple[float, float, float] = (0.0, 0.0, 0.0)  # true pose - stated pose (bad-input tests)
    sweep: str = DEFAULT_SWEEP
    width: int = 640
    height: int = 480
    noise_dn: float = 2.0
    blur_px: float = 0.7
    posture: str = "walkingStand"
    head_speed: float = 0.5  # [rad/s]
    approach_rad: float = 0.05  # each head pose is approached from this far above in yaw and pitch
    wait_s: float = 0.5  # after each head motion (B-Human: 0.5 s)
    imu_window_s: float = 1.0  # joints averaged and IMU buffered over this window, images at its centre


def intrinsics_of_render(width: int, height: int) -> CameraIntrinsics:
    """The rendered camera: square pixels from the 47.6 deg vertical FOV, principal point in
    the image centre (OpenCV pixel convention)."""
    from naokit.sim.model import CAMERA_VFOV_DEG

    f = (height / 2.0) / math.tan(math.radians(CAMERA_VFOV_DEG) / 2.0)
    return CameraIntrinsics(width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0)


def _noisy(img: np.ndarray, cfg: LineShootConfig, rng: np.random.Generator) -> np.ndarray:
    out = img.astype(np.float32)
    if cfg.blur_px > 0:
        out = cv2.GaussianBlur(out, (0, 0), cfg.blur_px)
    if cfg.noise_dn > 0:
        out = out + rng.normal(0.0, cfg.noise_dn, out.shape).astype(np.float32)
    return np.clip(np.round(out), 0, 255).astype(np.uint8)


def move_head(robot, target: np.ndarray, yaw: float, pitch: float, approach: tuple[float, float],
              head_speed: float, wait_s: float) -> None:
    """Move the head to (yaw, pitch) [rad] at `head_speed` [rad/s] through (yaw, pitch) +
    `approach` - every pose reached from the same side, so the gear play is taken up the same way
    each time - then wait `wait_s`. `target` (26,) is the commanded posture, updated in place."""
    ih, ip = JOINT_INDEX["HeadYaw"], JOINT_INDEX["HeadPitch"]
    for goal in (np.array([yaw + approach[0], pitch + approach[1]]), np.array([yaw, pitch])):
        start = np.array([target[ih], target[ip]])
        n = max(1, int(math.ceil(np.max(np.abs(goal - start)) / head_speed / robot.dt)))
        for i in range(1, n + 1):
            target[ih], target[ip] = start + (goal - start) * i / n
            robot.command(target)
            robot.step(1)
    robot.step(max(1, int(round(wait_s / robot.dt))))


def record_window(robot, window_s: float, at_centre):
    """Step the standing robot through an IMU window of `window_s` (at least 3 cycles), buffering
    its joint readings and raw IMU samples, and call `at_centre()` at the window's centre cycle
    (where the images are taken). Returns (mean joint readings, gyro samples, accelerometer
    samples, centre index, what `at_centre` returned) - what a real robot records per shot."""
    n_win = max(3, int(round(window_s / robot.dt)))
    centre = n_win // 2
    qs, gyros, accs, at = [], [], [], None
    for i in range(n_win):
        robot.step(1)
        qs.append(robot.joint_angles())
        imu = robot.imu()
        gyros.append(imu.gyro)
        accs.append(imu.accel)
        if i == centre:
            at = at_centre()
    return np.mean(qs, axis=0), np.array(gyros), np.array(accs), centre, at


def _torso_from_feet(q: np.ndarray, roll: float, pitch: float) -> tuple[float, float, float]:
    """Torso height above the floor and its floor point relative to the feet midpoint (yaw-
    aligned frame) from the leg FK of measured joint angles and the IMU's roll/pitch."""
    c, s = math.cos(pitch), math.sin(pitch)
    ry = np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])
    c, s = math.cos(roll), math.sin(roll)
    rx = np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])
    lv = ry @ rx
    soles = [lv @ pose_sole_to_torso(side, q)[:3, 3] for side in ("left", "right")]
    mid = 0.5 * (soles[0] + soles[1])
    return float(-mid[2]), float(-mid[0]), float(-mid[1])


torso_from_feet = _torso_from_feet  # public: the real robot's shot recorder (naokit.day.real_robot) uses it too


def _sensor_truth(robot, shot_truth: list[dict], acc_means: list[np.ndarray]) -> dict:
    """What the estimator's chain absorbs besides the mounting faults (simulator truth, for
    reporting): the torso's mean true roll/pitch during the sweep and the constant error the
    accelerometer's bias adds to the measured torso roll/pitch (tilt of the mean reading minus
    the tilt of the same reading without the bias)."""
    from naokit.vision.matrix.attitude import tilt_from_accel

    R = [np.array(t["torso_to_field"])[:3, :3] for t in shot_truth]
    pitch = float(np.mean([-math.asin(max(-1.0, min(1.0, r[2, 0]))) for r in R]))
    roll = float(np.mean([math.atan2(r[2, 1], r[2, 2]) for r in R]))
    bias = robot.true_imu_bias()[1] if hasattr(robot, "true_imu_bias") else np.zeros(3)
    f = np.mean(acc_means, axis=0)
    with_bias, without = tilt_from_accel(f), tilt_from_accel(f - bias)
    return {"torso_attitude_deg": {"roll": math.degrees(roll), "pitch": math.degrees(pitch)},
            "accel_bias_m_s2": [float(v) for v in bias],
            "imu_tilt_error_deg": {"roll": math.degrees(with_bias[0] - without[0]),
                                   "pitch": math.degrees(with_bias[1] - without[1])}}


def shoot_lines(out_dir: str | Path, seed: int, config: LineShootConfig | None = None,
                faults=None, robot_name: str | None = None) -> tuple[ShotSet, dict]:
    """Render a field-line shot set (see the module docstring). Returns the set and the truth."""
    from naokit.sim.model import ModelParams
    from naokit.sim.robot import SimConfig, SimRobot

    cfg = config or LineShootConfig()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng([seed, 31])
    faults = faults if faults is not None else draw_real_faults(rng)
    stated = cfg.pose if cfg.pose is not None else standard_pose(cfg.field)
    true_pose = tuple(a + b for a, b in zip(stated, cfg.pose_error, strict=True))
    sim = SimConfig(model=ModelParams(field=cfg.field))
    robot = SimRobot(sim, faults=faults, seed=seed, pose=true_pose, posture=cfg.posture, ball=(0.0, 0.0))
    robot.step(100)  # settle 1 s
    t0 = robot.time()
    ih, ip = JOINT_INDEX["HeadYaw"], JOINT_INDEX["HeadPitch"]
    from naokit.robot.postures import posture as get_posture

    target = get_posture(cfg.posture).angles.copy()
    shots: list[Shot] = []
    shot_truth: list[dict] = []
    intr = intrinsics_of_render(cfg.width, cfg.height)
    img_rng = np.random.default_rng([seed, 32])
    k = 0
    acc_means: list[np.ndarray] = []
    for yaw, pitch in sweep_poses(cfg.sweep, cfg.field, stated, intr):
        # every pose approached from the same side (play taken up the same way each time)
        move_head(robot, target, yaw, pitch, (cfg.approach_rad, cfg.approach_rad), cfg.head_speed, cfg.wait_s)
        # buffer joints and raw IMU over a window; the images are taken at its centre
        def at_centre():
            images, truth_now = {}, {}
            for cam in ("top", "bottom"):
                images[cam] = _noisy(robot.render(cam, cfg.width, cfg.height), cfg, img_rng)
                truth_now[cam] = {"camera_to_field": robot.true_pose_camera_to_world(cam).tolist(),
                                  "torso_to_field": robot.true_pose_torso_to_world().tolist(),
                                  "feet_pose": list(robot.robot_pose_2d()),
                                  "head_true_rad": [float(robot.true_joint_angles()[ih]),
                                                    float(robot.true_joint_angles()[ip])]}
            return robot.time() - t0, images, truth_now

        q, gyros, accs, centre, (capture_time, images, truth_now) = record_window(robot, cfg.imu_window_s, at_centre)
        acc_means.append(np.mean(accs, axis=0))
        roll, tpitch = attitude_at(gyros, accs, robot.dt, centre)
        height, tx, ty = _torso_from_feet(q, roll, tpitch)
        for cam in ("top", "bottom"):
            ok, png = cv2.imencode(".png", images[cam][..., ::-1])
            name = f"shot_{k:02d}_{cam}.png"
            atomic_write_bytes(out / name, png.tobytes())
            shots.append(Shot(name, cam, float(q[ih]), float(q[ip]), roll, tpitch, height, None, (tx, ty),
                              capture_time))
            shot_truth.append({"image": name, **truth_now[cam]})
        k += 1
    seconds = robot.time() - t0
    truth = true_offsets(faults)
    gt = {"offsets_deg": {n: math.degrees(v) for n, v in truth.items()},
          **_sensor_truth(robot, shot_truth, acc_means),
          "true_pose": {"x_m": true_pose[0], "y_m": true_pose[1], "yaw_deg": math.degrees(true_pose[2])},
          "encoder_offsets_deg": {"HeadYaw": math.degrees(faults.encoder_offsets[ih]),
                                  "HeadPitch": math.degrees(faults.encoder_offsets[ip])},
          "seed": int(seed), "shots": shot_truth}
    atomic_write_json(out / "ground_truth.json", gt)
    ss = ShotSet(out, {"top": intr, "bottom": intr}, shots, robot_name or f"sim-seed-{seed}", "ground_truth.json",
                 kind="lines", field_name=cfg.field, robot_pose=tuple(stated), sweep=cfg.sweep, robot_seconds=seconds)
    save_shot_set(ss)
    return ss, truth
