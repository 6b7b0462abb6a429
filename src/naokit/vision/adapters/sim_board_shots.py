"""Honest chessboard shot sets: boards rendered by MuJoCo in front of the simulated robot as it stands.

`shoot_boards(out_dir, seed, config)` is the report's procedure (3.2.3) done on the simulated NAO:
1. The robot (`SimRobot` with hidden faults drawn like real robots,
   `sim_shots.draw_real_faults`: camera mounting offsets, IMU mounting error, encoder offsets
   of every joint N(0, 1 deg)) is put down on the T-junction of the side line and the centre
   line, facing into the field, by a person: its true pose is off the T-junction by N(0,
   `robot_error_m`) in x and y and N(0, `robot_error_deg`) in yaw (hidden). The physics
   settles it in `posture`.
2. For each planned shot (`placements`: head turned to 3 directions; per direction A4 boards of
   6 x 4 squares of 45 mm lying on the floor and standing, for both cameras at two head pitches
   each) the head moves there
   (at `head_speed`, each pose approached from the same side so the joints' play is taken up
   the same way, then `wait_s`), the person lays the board at the planned place relative to
   the T-junction - actually off by N(0, `board_error_m`) and turned by N(0,
   `board_error_deg`) (hidden) - and, if the live image does not show the whole board, moves
   it towards the image centre and writes down the new place (the planned board is never
   placed by the truth of the camera chain: the live image is what a person sees).
3. The robot buffers `imu_window_s` of joint readings and raw IMU samples and takes the image
   at the window's middle; the shot records what the robot measures: HeadYaw / HeadPitch (mean
   of the encoder readings: offsets, noise and play of the simulator's sensor model), the torso
   roll / pitch at the image time from the buffered IMU (`naokit.vision.matrix.attitude`), the
   torso height and its offset from the feet from the leg FK of the measured joints
   (`sim_shots.torso_from_feet`), and the board as the person wrote it down (relative to the
   T-junction = the feet midpoint, "on the floor" = z 0 although the card is 0.6 mm thick).
4. The image is MuJoCo's render through the camera's true (mis-mounted) pose with the board in
   the scene (`naokit.sim.board_scene`), then optical blur (Gaussian `blur_px`) and sensor
   noise (`noise_dn` read noise + shot noise) - never a projection through the calibration's
   chain.
`ground_truth.json` beside the set has the truth (offsets, placement errors, true camera poses)
for reporting only; the calibration never reads it to fit.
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
from naokit.robot.port import JOINT_INDEX
from naokit.vision.adapters.board_render import SIM_DIRECTIONS_DEG, Placement, board_at, reachable
from naokit.vision.adapters.sim_shots import (
    _sensor_truth,
    draw_real_faults,
    intrinsics_of_render,
    move_head,
    record_window,
    torso_from_feet,
    true_offsets,
)
from naokit.vision.matrix.attitude import attitude_at
from naokit.vision.matrix.camera_model import in_image, project_world
from naokit.vision.matrix.shots import Board, Shot, ShotSet, save_shot_set

MAX_MOVES = 60  # how often the person moves a board that is not fully in the image
VIEW_MARGIN_PX = 12.0


@dataclass(frozen=True)
class BoardShootConfig:
    field: str = DEFAULT_FIELD
    width: int = 1280  # NAO V5 camera
    height: int = 960
    noise_dn: float = 2.0  # sensor read noise [8-bit levels]
    blur_px: float = 0.7  # optical blur sigma [px]
    far: bool = True  # standing boards 1.3-1.8 m away for the far errors
    posture: str = "walkingStand"
    robot_error_m: float = 0.003  # sigma of the robot's placement on the T-junction, x and y [m]
    robot_error_deg: float = 0.3  # sigma of its yaw [deg]
    board_error_m: float = 0.002  # sigma of each board's placement, x and y [m]
    board_error_deg: float = 0.3  # sigma of each board's rotation about the vertical [deg]
    head_speed: float = 0.5  # [rad/s]
    approach_rad: float = 0.05
    wait_s: float = 0.5
    imu_window_s: float = 2.0

    def exact(self) -> BoardShootConfig:
        """The same shots with the robot and the boards placed exactly (the physics' floor)."""
        import dataclasses

        return dataclasses.replace(self, robot_error_m=0.0, robot_error_deg=0.0, board_error_m=0.0,
                                   board_error_deg=0.0)


def placements(rng: np.random.Generator, far: bool = True) -> list[Placement]:
    """The shot plan: head turned to 3 directions (`board_render.SIM_DIRECTIONS_DEG` +- 5 deg);
    per direction the report's two A4 boards lying on the floor (top camera 0.65-0.9 m away at
    head pitch 24-29 deg, bottom camera 0.45-0.6 m at -3..3 deg), a bottom-camera board close to
    the feet (0.34-0.4 m, head pitch 14-18 deg: the bottom camera at a second head pitch), and
    with `far` two standing boards (top camera 1.3-1.8 m at 4-9 deg, bottom camera 1.2-1.5 m at
    -22..-18 deg). The second head pitch of each camera is what separates a camera's pan and roll
    from the head's yaw (their rotation axes differ by the head pitch). At +-45 deg yaw the top
    camera's floor board needs more pitch than the head's shell allows (~21 deg): it is taken at
    the reachable pitch and lies farther out (`board_render.reachable`)."""
    out = []
    for yaw_deg in SIM_DIRECTIONS_DEG:
        yaw = math.radians(yaw_deg + rng.uniform(-5, 5))

        def floor(camera, pitch_deg, dist, yaw=yaw):
            return Placement(camera, yaw, math.radians(rng.uniform(*pitch_deg)), "floor", rng.uniform(*dist),
                             yaw + math.radians(rng.uniform(-6, 6)), rng.uniform(-math.pi, math.pi))

        def standing(camera, pitch_deg, dist, yaw=yaw):
            return Placement(camera, yaw, math.radians(rng.uniform(*pitch_deg)), "standing", rng.uniform(*dist),
                             yaw + math.radians(rng.uniform(-5, 5)),
                             yaw + math.pi / 2 + math.radians(rng.uniform(-20, 20)))

        out += [floor("top", (24, 29), (0.65, 0.9)), floor("bottom", (-3, 3), (0.45, 0.6)),
                floor("bottom", (14, 18), (0.34, 0.4))]
        if far:
            out += [standing("top", (4, 9), (1.3, 1.8)), standing("bottom", (-22, -18), (1.2, 1.5))]
    return [reachable(p) for p in out]


def t_junction_pose(field_name: str) -> tuple[float, float, float]:
    """Field pose (x, y, yaw) of the T-junction of the right side line and the centre line,
    facing into the field."""
    f = load_field(field_name)
    return 0.0, -float(f.half_width), math.pi / 2


def _se2(pose) -> np.ndarray:
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:2, 3] = (x, y)
    return T


def _paper_corners(board: Board) -> np.ndarray:
    u, v = board.axes()
    m = 1.3 * board.square
    a = (-m, (board.cols - 1) * board.square + m)
    b = (-m, (board.rows - 1) * board.square + m)
    return np.array([board.first_corner + ai * u + bi * v for ai in a for bi in b])


def _perturbed(board: Board, rng: np.random.Generator, err_m: float, err_deg: float) -> Board:
    """The board as it really lies: turned about its centre and shifted (robot frame)."""
    if err_m <= 0 and err_deg <= 0:
        return board
    centre = board.grid_points().mean(axis=0)
    a = math.radians(err_deg) * rng.standard_normal()
    shift = np.array([*(err_m * rng.standard_normal(2)), 0.0])
    c, s = math.cos(a), math.sin(a)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    first = centre + R @ (board.first_corner - centre) + shift
    last = centre + R @ (board.last_corner - centre) + shift
    return Board(board.cols, board.rows, board.square, board.placement, first, last)


def _scene_board(board: Board, T_world_robot: np.ndarray, facing_world: np.ndarray):
    from naokit.sim.board_scene import floor_board, standing_board

    u, _ = board.axes()
    p0 = T_world_robot[:3, :3] @ board.first_corner + T_world_robot[:3, 3]
    uw = T_world_robot[:3, :3] @ u
    if board.placement == "floor":
        return floor_board(board.cols, board.rows, board.square, p0[:2], uw[:2])
    return standing_board(board.cols, board.rows, board.square, p0, uw[:2], facing_world)


def _noisy(img: np.ndarray, cfg: BoardShootConfig, rng: np.random.Generator) -> np.ndarray:
    out = img.astype(np.float32)
    if cfg.blur_px > 0:
        out = cv2.GaussianBlur(out, (0, 0), cfg.blur_px)
    if cfg.noise_dn > 0:
        sigma = np.sqrt(np.float32(cfg.noise_dn ** 2) + np.float32(0.02) * np.maximum(out, 0))
        out = out + sigma * rng.standard_normal(out.shape, dtype=np.float32)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def _move_head(robot, target: np.ndarray, yaw: float, pitch: float, cfg: BoardShootConfig) -> None:
    move_head(robot, target, yaw, pitch, (cfg.approach_rad, -cfg.approach_rad), cfg.head_speed, cfg.wait_s)


def shoot_boards(out_dir: str | Path, seed: int, config: BoardShootConfig | None = None,
                 faults=None, robot_name: str | None = None) -> tuple[ShotSet, dict]:
    """Render a chessboard shot set with MuJoCo (see the module docstring); returns the set and
    the true offsets [rad] in the chain's parameters."""
    from naokit.robot.postures import posture as get_posture
    from naokit.sim.board_scene import render_with_boards
    from naokit.sim.model import ModelParams
    from naokit.sim.robot import SimConfig, SimRobot

    cfg = config or BoardShootConfig()
    if not (320 <= cfg.width <= 1280 and cfg.width * 3 == cfg.height * 4):
        raise InputError(f"resolution {cfg.width}x{cfg.height}: use 4:3 up to 1280x960")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    faults = faults if faults is not None else draw_real_faults(np.random.default_rng([seed, 31]))
    rng_place = np.random.default_rng([seed, 43])
    stated = t_junction_pose(cfg.field)
    err = (cfg.robot_error_m * rng_place.standard_normal(), cfg.robot_error_m * rng_place.standard_normal(),
           math.radians(cfg.robot_error_deg) * rng_place.standard_normal())
    true_pose = tuple(a + b for a, b in zip(stated, err, strict=True))
    robot = SimRobot(SimConfig(model=ModelParams(field=cfg.field)), faults=faults, seed=seed, pose=true_pose,
                     posture=cfg.posture, ball=(-3.0, 1.5))
    robot.step(100)  # settle 1 s
    t0 = robot.time()
    T_world_robot = _se2(stated)  # the board positions are measured from the T-junction
    intr = intrinsics_of_render(cfg.width, cfg.height)
    target = get_posture(cfg.posture).angles.copy()
    ih, ip = JOINT_INDEX["HeadYaw"], JOINT_INDEX["HeadPitch"]
    img_rng = np.random.default_rng([seed, 42])
    shots, shot_truth, acc_means = [], [], []
    for k, p in enumerate(placements(np.random.default_rng([seed, 41]), cfg.far)):
        _move_head(robot, target, p.head_yaw, p.head_pitch, cfg)
        cam_world = robot.true_pose_camera_to_world(p.camera)
        T_robot_cam = np.linalg.inv(T_world_robot) @ cam_world  # what the live image shows
        for _ in range(MAX_MOVES):
            written = board_at(p)
            actual = _perturbed(written, rng_place, cfg.board_error_m, cfg.board_error_deg)
            px = project_world(intr, T_robot_cam, _paper_corners(actual))
            if bool(in_image(intr, px, VIEW_MARGIN_PX).all()):
                break
            axis, c = T_robot_cam[:3, 0], T_robot_cam[:3, 3]
            foot = c + axis * (-c[2] / min(axis[2], -1e-3))
            d_axis, b_axis = float(np.hypot(foot[0], foot[1])), math.atan2(foot[1], foot[0])
            p = Placement(p.camera, p.head_yaw, p.head_pitch, p.placement,
                          p.distance + 0.2 * (min(d_axis, 2.0) - p.distance),
                          p.bearing + 0.2 * (b_axis - p.bearing), p.board_yaw + rng_place.uniform(-0.3, 0.3))
        else:
            raise RuntimeError(f"simulated shot {k}: could not place the board in view")
        board = _scene_board(actual, T_world_robot, robot.true_pose_torso_to_world()[:3, 3])
        def at_centre(camera=p.camera, board=board):
            image = _noisy(render_with_boards(robot, camera, cfg.width, cfg.height, [board]), cfg, img_rng)
            truth_now = {"camera_to_world": robot.true_pose_camera_to_world(camera).tolist(),
                         "torso_to_world": robot.true_pose_torso_to_world().tolist(),
                         "board_inner_corners_world": board.inner_corners().tolist(),
                         "head_true_rad": [float(robot.true_joint_angles()[ih]),
                                           float(robot.true_joint_angles()[ip])]}
            return robot.time() - t0, image, truth_now

        q, gyros, accs, centre, (capture_time, image, truth_now) = record_window(robot, cfg.imu_window_s, at_centre)
        roll, pitch = attitude_at(gyros, accs, robot.dt, centre)
        acc_means.append(np.mean(accs, axis=0))
        height, tx, ty = torso_from_feet(q, roll, pitch)
        name = f"shot_{k:02d}_{p.camera}.png"
        ok, png = cv2.imencode(".png", image[..., ::-1])
        atomic_write_bytes(out / name, png.tobytes())
        shots.append(Shot(name, p.camera, float(q[ih]), float(q[ip]), roll, pitch, height, written, (tx, ty),
                          capture_time))
        shot_truth.append({"image": name, **truth_now})
    truth = true_offsets(faults)
    gt = {"offsets_deg": {n: math.degrees(v) for n, v in truth.items()},
          "note": "simulator ground truth; the calibration reads it only to report errors",
          "renderer": "mujoco", "seed": int(seed),
          "stated_pose": {"x_m": stated[0], "y_m": stated[1], "yaw_deg": math.degrees(stated[2])},
          "true_pose": {"x_m": true_pose[0], "y_m": true_pose[1], "yaw_deg": math.degrees(true_pose[2])},
          "config": {k: v for k, v in vars(cfg).items()}, "shots": shot_truth,
          **_sensor_truth(robot, [{"torso_to_field": t["torso_to_world"]} for t in shot_truth], acc_means)}
    atomic_write_json(out / "ground_truth.json", gt)
    ss = ShotSet(out, {"top": intr, "bottom": intr}, shots, robot_name or f"sim-seed-{seed}", "ground_truth.json",
                 robot_seconds=robot.time() - t0)
    save_shot_set(ss)
    return ss, truth


def shoot_boards_cli(args) -> int:
    """`naokit camera shoot --sim --kind chessboard` (MuJoCo renderer): one line of text or JSON."""
    from naokit.cli import emit

    if args.inject_offsets:
        raise InputError("--inject-offsets: only with --renderer homography (the MuJoCo robot's faults come from --seed)")
    w, h = (int(v) for v in (args.resolution or "1280x960").split("x"))
    cfg = BoardShootConfig(field=args.field, width=w, height=h, noise_dn=args.noise_dn, blur_px=args.blur_px,
                           far=not args.no_far)
    if args.placement == "exact":
        cfg = cfg.exact()
    ss, truth = shoot_boards(args.out, args.seed, cfg)
    result = {"out": str(Path(args.out)), "kind": "chessboard", "renderer": "mujoco", "placement": args.placement,
              "shots": len(ss.shots), "images": [s.image for s in ss.shots],
              "robot_seconds": round(ss.robot_seconds, 2),
              "true_offsets_deg": {k: round(math.degrees(v), 4) for k, v in truth.items()},
              "ground_truth": str(Path(args.out) / "ground_truth.json")}
    text = (f"{len(ss.shots)} chessboard shots ({ss.robot_seconds:.1f} s robot time) rendered by MuJoCo into "
            f"{args.out}/ (shots.yaml, ground truth in ground_truth.json)\n"
            + "true offsets [deg]: " + ", ".join(f"{k} {math.degrees(v):+.2f}" for k, v in truth.items()))
    emit(result, args.json, text)
    return 0
