"""Render calibration shots: a NAO camera image of the field with a chessboard on it.

Why OpenCV and not MuJoCo: for a pinhole camera every plane maps to the image through an
exact homography, H = K R_oc [u  v  o - c] (K intrinsics, R_oc world -> optical rotation, c the
camera centre, o/u/v the plane's origin and axes). A lying or standing chessboard and the
floor are planes, so `cv2.warpPerspective` of a texture renders them exactly - corners land
where the pinhole model says, to the sub-pixel level the calibration must resolve. (MuJoCo's
rasteriser would add its own texture-filtering and pixel-centre conventions on top.) The robot's
own body (feet, shoulders) is not drawn.

How a shot is rendered (`render_shot`):
1. Floor: a texture of the SPL field around the robot (green carpet with a slight brightness
   texture, 50 mm white lines: the side line along y through the robot's feet, the centre line
   along +x, the centre circle of radius 0.75 m at x = 3 m) at 5 mm per texel, warped at the
   camera's resolution; pixels whose viewing ray does not hit the floor in front of the camera
   get a grey-blue "hall" background.
2. Board: a black/white chessboard texture (with a white paper margin of 0.3 squares) warped
   at `supersample` times the resolution (default 3) in the board's bounding box, with the
   texture's resolution chosen so that one texel is about one supersampled pixel (no
   aliasing), then averaged down by exact ss x ss blocks (`CameraIntrinsics.scaled` keeps the
   pixel centres consistent) and alpha-composited.
3. Camera effects, in this order: exposure gain (random +-10 % per shot), vignetting
   (brightness falls to `vignetting` at the image corners, radial r^2 law), optical blur
   (Gaussian, sigma `blur_px`), sensor noise (Gaussian, variance `noise_dn`^2 + 0.02 * level,
   i.e. read noise plus shot noise; drawn by OpenCV's generator seeded from the shot's numpy
   Generator, so a seed reproduces the image), rounding to 8 bit.

Ground truth of where the corners are comes from the same pinhole model, so the residual of
a perfect detector on a noise-free render is ~0 (tested); noise and blur give the corner noise
the calibration has to live with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import cv2
import numpy as np

from naokit.vision.matrix.camera_model import OPTICAL_FROM_CAMERA, CameraIntrinsics
from naokit.vision.matrix.shots import Board
from naokit.vision.matrix.sweep import CAMERA_TILT_RAD, reachable_pitch

FIELD_GREEN = (45, 135, 55)  # BGR
LINE_WHITE = (235, 235, 235)
HALL = (150, 135, 120)
BLACK_INK = 35
WHITE_PAPER = 225
FLOOR_RES = 0.005  # [m / texel]
FLOOR_X = (-1.0, 7.0)
FLOOR_Y = (-5.0, 5.0)
LINE_WIDTH = 0.05  # [m]
CENTRE_CIRCLE = ((3.0, 0.0), 0.75)


@dataclass(frozen=True)
class RenderOptions:
    supersample: int = 3
    noise_dn: float = 2.0  # read noise, standard deviation [8-bit levels]
    blur_px: float = 0.7  # optical blur, Gaussian sigma [px]
    vignetting: float = 0.75  # relative brightness in the image corners
    gain_jitter: float = 0.1  # exposure gain varies uniformly in 1 +- this
    clean: bool = False  # True: no gain/vignetting/blur/noise (for tests of the geometry)


def plane_homography(intrinsics: CameraIntrinsics, pose_camera_to_world: np.ndarray,
                     origin: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """3x3 homography plane coordinates (a, b, 1) -> homogeneous pixels for the plane points
    origin + a*u + b*v (world frame, metres)."""
    R_oc = OPTICAL_FROM_CAMERA @ pose_camera_to_world[:3, :3].T
    c = pose_camera_to_world[:3, 3]
    M = np.column_stack([u, v, np.asarray(origin, float) - c])
    return intrinsics.matrix @ R_oc @ M


def front_mask(intrinsics: CameraIntrinsics, pose_camera_to_world: np.ndarray, origin: np.ndarray,
               normal: np.ndarray, x0: int, y0: int, w: int, h: int) -> np.ndarray:
    """Boolean (h, w) mask of pixels (x0.., y0..) whose viewing ray meets the plane in front."""
    R_oc = OPTICAL_FROM_CAMERA @ pose_camera_to_world[:3, :3].T
    c = pose_camera_to_world[:3, 3]
    side = float(np.dot(normal, np.asarray(origin, float) - c))
    g = np.linalg.inv(intrinsics.matrix).T @ (R_oc @ normal)  # n . ray(x, y) = g . (x, y, 1)
    xs = np.arange(x0, x0 + w, dtype=np.float64)
    ys = np.arange(y0, y0 + h, dtype=np.float64)
    dot = g[0] * xs[None, :] + g[1] * ys[:, None] + g[2]
    return dot * side > 0


@lru_cache(maxsize=2)
def floor_texture(seed: int = 0) -> np.ndarray:
    """The field around the robot as a BGR texture; texel (col, row) centre is at
    x = FLOOR_X[0] + col * FLOOR_RES, y = FLOOR_Y[0] + row * FLOOR_RES."""
    w = int(round((FLOOR_X[1] - FLOOR_X[0]) / FLOOR_RES)) + 1
    h = int(round((FLOOR_Y[1] - FLOOR_Y[0]) / FLOOR_RES)) + 1
    rng = np.random.default_rng(seed)
    small = rng.normal(0.0, 1.0, (h // 40 + 2, w // 40 + 2)).astype(np.float32)
    shade = cv2.resize(small, (w, h), interpolation=cv2.INTER_CUBIC)
    fine = cv2.GaussianBlur(rng.normal(0.0, 1.0, (h, w)).astype(np.float32), (0, 0), 1.5)
    tex = np.empty((h, w, 3), np.float32)
    for k in range(3):
        tex[..., k] = FIELD_GREEN[k] * (1.0 + 0.06 * shade + 0.05 * fine)

    def px(x: float, y: float) -> tuple[int, int]:
        return (int(round((x - FLOOR_X[0]) / FLOOR_RES * 16)), int(round((y - FLOOR_Y[0]) / FLOOR_RES * 16)))

    lw = int(round(LINE_WIDTH / FLOOR_RES))
    tex8 = np.clip(tex, 0, 255).astype(np.uint8)
    cv2.line(tex8, px(0.0, FLOOR_Y[0]), px(0.0, FLOOR_Y[1]), LINE_WHITE, lw, cv2.LINE_AA, shift=4)
    cv2.line(tex8, px(0.0, 0.0), px(FLOOR_X[1], 0.0), LINE_WHITE, lw, cv2.LINE_AA, shift=4)
    (cx, cy), r = CENTRE_CIRCLE
    cv2.circle(tex8, px(cx, cy), int(round(r / FLOOR_RES * 16)), LINE_WHITE, lw, cv2.LINE_AA, shift=4)
    return tex8


def board_texture(board: Board, texels_per_square: int) -> tuple[np.ndarray, np.ndarray]:
    """Chessboard texture (grey uint8) and the 3x3 map texel (col, row, 1) -> board-plane
    (a, b, 1) [m], where (a, b) = (0, 0) is inner corner (0, 0), a along rows, b along columns."""
    T = int(texels_per_square)
    margin = int(math.ceil(0.3 * T))
    nx, ny = board.cols + 1, board.rows + 1
    sq = (np.add.outer(np.arange(ny), np.arange(nx)) % 2 == 0)
    cells = np.where(sq, BLACK_INK, WHITE_PAPER).astype(np.uint8)
    tex = np.full((ny * T + 2 * margin, nx * T + 2 * margin), WHITE_PAPER, np.uint8)
    tex[margin:margin + ny * T, margin:margin + nx * T] = np.kron(cells, np.ones((T, T), np.uint8))
    s = board.square / T
    off = -(margin - 0.5) * s - board.square
    H = np.array([[s, 0.0, off], [0.0, s, off], [0.0, 0.0, 1.0]])
    return tex, H


def _paper_corners(board: Board) -> np.ndarray:
    u, v = board.axes()
    m = 1.3 * board.square
    a = np.array([-m, board.cols * board.square - board.square + m])
    b = np.array([-m, board.rows * board.square - board.square + m])
    return np.array([board.first_corner + ai * u + bi * v for ai in a for bi in b])


def render_shot(intrinsics: CameraIntrinsics, pose_camera_to_world: np.ndarray, board: Board | None,
                rng: np.random.Generator, options: RenderOptions | None = None) -> np.ndarray:
    """A BGR uint8 image of the field (and `board`) seen by the camera at the given pose
    (camera frame, NAO convention -> robot frame)."""
    opt = options or RenderOptions()
    W, Hh = intrinsics.width, intrinsics.height
    # 1. floor and hall
    ftex = floor_texture(0)
    Hf = plane_homography(intrinsics, pose_camera_to_world, np.zeros(3), np.array([1.0, 0, 0]),
                          np.array([0, 1.0, 0]))
    Hf_tex = Hf @ np.array([[FLOOR_RES, 0, FLOOR_X[0]], [0, FLOOR_RES, FLOOR_Y[0]], [0, 0, 1.0]])
    img = cv2.warpPerspective(ftex, Hf_tex, (W, Hh), flags=cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_CONSTANT, borderValue=FIELD_GREEN).astype(np.float32)
    fm = front_mask(intrinsics, pose_camera_to_world, np.zeros(3), np.array([0, 0, 1.0]), 0, 0, W, Hh)
    img = np.where(fm[..., None], img, np.array(HALL, np.float32))
    # 2. board, supersampled in its bounding box
    if board is not None:
        img = _composite_board(img, intrinsics, pose_camera_to_world, board, opt)
    # 3. camera effects
    if not opt.clean:
        gain = 1.0 + opt.gain_jitter * (2.0 * rng.random() - 1.0)
        img *= (gain * _vignette(W, Hh, intrinsics.cx, intrinsics.cy, opt.vignetting))[..., None]
        if opt.blur_px > 0:
            img = cv2.GaussianBlur(img, (0, 0), opt.blur_px)
        sigma = np.sqrt(np.float32(opt.noise_dn ** 2) + np.float32(0.02) * np.maximum(img, 0))
        img += sigma * _gaussian_noise(img.shape, rng)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def _gaussian_noise(shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
    """Standard normal float32 noise. OpenCV's generator (10x faster than numpy's for a full
    image) seeded from `rng`, so a seeded run stays reproducible."""
    out = np.empty(shape, np.float32)
    cv2.setRNGSeed(int(rng.integers(0, 2**31 - 1)))
    flat = out.reshape(shape[0], -1)  # one channel: randn's mean/stddev apply to every value
    cv2.randn(flat, 0.0, 1.0)
    return out


@lru_cache(maxsize=4)
def _vignette(w: int, h: int, cx: float, cy: float, corner: float) -> np.ndarray:
    """Relative brightness (h, w): 1 at the principal point, `corner` in the image corners (r^2 law)."""
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    r2 = ((xx - cx) ** 2 + (yy - cy) ** 2) / (cx ** 2 + cy ** 2)
    return (1.0 - (1.0 - corner) * r2).astype(np.float32)


def _composite_board(img: np.ndarray, intr: CameraIntrinsics, pose: np.ndarray, board: Board,
                     opt: RenderOptions) -> np.ndarray:
    from naokit.vision.matrix.camera_model import in_image, project_world

    W, Hh = intr.width, intr.height
    ss = max(1, int(opt.supersample))
    paper = project_world(intr, pose, _paper_corners(board))
    if not np.isfinite(paper).all():
        x0, y0, x1, y1 = 0, 0, W, Hh
    else:
        x0 = int(max(0, math.floor(paper[:, 0].min()) - 2))
        y0 = int(max(0, math.floor(paper[:, 1].min()) - 2))
        x1 = int(min(W, math.ceil(paper[:, 0].max()) + 3))
        y1 = int(min(Hh, math.ceil(paper[:, 1].max()) + 3))
        if x1 <= x0 or y1 <= y0:
            return img  # board outside the image
    # texture resolution: a square's smallest image side in supersampled pixels
    grid = project_world(intr, pose, board.grid_points()).reshape(board.rows, board.cols, 2)
    vis = in_image(intr, grid.reshape(-1, 2)).reshape(board.rows, board.cols)
    side = np.inf
    if vis.any() and board.cols > 1 and board.rows > 1:
        d1 = np.linalg.norm(np.diff(grid, axis=1), axis=2)
        d2 = np.linalg.norm(np.diff(grid, axis=0), axis=2)
        side = float(min(np.nanmin(d1), np.nanmin(d2)))
    T = int(np.clip(round(side * ss) if math.isfinite(side) else 60, 6, 300))
    tex, H_plane_tex = board_texture(board, T)
    u, v = board.axes()
    hi = intr.scaled(ss)
    Hb = plane_homography(hi, pose, board.first_corner, u, v) @ H_plane_tex
    shift = np.array([[1.0, 0, -ss * x0], [0, 1.0, -ss * y0], [0, 0, 1.0]])
    size = (ss * (x1 - x0), ss * (y1 - y0))
    warped = cv2.warpPerspective(tex, shift @ Hb, size, flags=cv2.INTER_LINEAR,
                                 borderMode=cv2.BORDER_CONSTANT, borderValue=0).astype(np.float32)
    alpha = cv2.warpPerspective(np.full(tex.shape, 255, np.uint8), shift @ Hb, size, flags=cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_CONSTANT, borderValue=0).astype(np.float32) / 255.0
    fm = front_mask(hi, pose, board.first_corner, board.normal(), ss * x0, ss * y0, size[0], size[1])
    alpha[~fm] = 0.0
    warped[~fm] = 0.0
    small = (x1 - x0, y1 - y0)
    grey = cv2.resize(warped, small, interpolation=cv2.INTER_AREA)  # premultiplied by alpha
    a = cv2.resize(alpha, small, interpolation=cv2.INTER_AREA)
    roi = img[y0:y1, x0:x1]
    img[y0:y1, x0:x1] = roi * (1.0 - a[..., None]) + grey[..., None]
    return img


# ----------------------------------------------------------------------------- simulated shot sets

A4_BOARD = (5, 3, 0.045)  # 6x4 squares of 45 mm on A4 (270 x 180 mm): inner corners 5x3
SIM_DIRECTIONS_DEG = (45.0, 0.0, -45.0)  # head turned left, straight ahead, right


@dataclass(frozen=True)
class Placement:
    """One planned shot of the standard simulated set (angles [rad], distances [m])."""

    camera: str
    head_yaw: float
    head_pitch: float
    placement: str  # floor | standing
    distance: float  # board centre from the robot, horizontally
    bearing: float  # direction of the board centre (robot frame, rad)
    board_yaw: float  # direction of the board's rows


def reachable(p: Placement) -> Placement:
    """`p` with its head pitch inside the head's anti-collision range at its yaw
    (`naokit.vision.matrix.sweep.reachable_pitch`); a board on the floor then moves out to where
    the camera now looks (distance x tan(planned view angle) / tan(reachable view angle)), as the
    person placing it would put it into the image."""
    pitch = reachable_pitch(p.head_yaw, p.head_pitch)
    if pitch == p.head_pitch:
        return p
    d = p.distance
    if p.placement == "floor":
        tilt = CAMERA_TILT_RAD[p.camera]
        d = p.distance * math.tan(p.head_pitch + tilt) / math.tan(pitch + tilt)
    return replace(p, head_pitch=pitch, distance=d)


def standard_placements(rng: np.random.Generator, far: bool = True) -> list[Placement]:
    """The standard simulated set: head turned to 3 directions; per direction an A4 board
    lying 0.65-0.9 m away for the top camera and 0.45-0.6 m away for the bottom camera (the
    report's recommendation: <= 1 m), and with `far` an A4 board standing 1.3-1.8 m away for
    the top camera (far points, so the error beyond 1 m can be measured). Head pitches beyond
    the head's range at the yaw are brought inside it (`reachable`)."""
    out = []
    for yaw_deg in SIM_DIRECTIONS_DEG:
        yaw = math.radians(yaw_deg + rng.uniform(-5, 5))
        out.append(Placement("top", yaw, math.radians(rng.uniform(24, 29)), "floor",
                             rng.uniform(0.65, 0.9), yaw + math.radians(rng.uniform(-6, 6)),
                             rng.uniform(-math.pi, math.pi)))
        out.append(Placement("bottom", yaw, math.radians(rng.uniform(-3, 3)), "floor",
                             rng.uniform(0.45, 0.6), yaw + math.radians(rng.uniform(-6, 6)),
                             rng.uniform(-math.pi, math.pi)))
        if far:
            d = rng.uniform(1.3, 1.8)
            out.append(Placement("top", yaw, math.radians(rng.uniform(4, 9)), "standing", d,
                                 yaw + math.radians(rng.uniform(-5, 5)),
                                 yaw + math.pi / 2 + math.radians(rng.uniform(-20, 20))))
    return [reachable(p) for p in out]


def board_at(p: Placement, cols: int = A4_BOARD[0], rows: int = A4_BOARD[1],
             square: float = A4_BOARD[2]) -> Board:
    """The board of a placement: centred at (distance, bearing), rows along board_yaw."""
    c = np.array([p.distance * math.cos(p.bearing), p.distance * math.sin(p.bearing), 0.0])
    u = np.array([math.cos(p.board_yaw), math.sin(p.board_yaw), 0.0])
    half_u = (cols - 1) / 2.0 * square
    if p.placement == "floor":
        v = np.array([-u[1], u[0], 0.0])
        first = c - half_u * u - (rows - 1) / 2.0 * square * v
    else:  # standing on the floor: paper edge on the floor, first inner row 1.3 squares up
        first = c - half_u * u + np.array([0.0, 0.0, 1.3 * square])
    return Board(cols, rows, square, p.placement, first, first + (cols - 1) * square * u)


def _fully_visible(intr: CameraIntrinsics, pose: np.ndarray, board: Board, margin: float) -> bool:
    from naokit.vision.matrix.camera_model import in_image, project_world

    px = project_world(intr, pose, _paper_corners(board))
    return bool(in_image(intr, px, margin).all())


def shoot_sim(out_dir, rng: np.random.Generator, true_offsets: dict[str, float],
              intrinsics: CameraIntrinsics | None = None, options: RenderOptions | None = None,
              far: bool = True, robot: str = "sim", readings=None):
    """Render the standard shot set through the cameras' TRUE (offset) poses into `out_dir`:
    images, `shots.yaml` (what a robot would record: commanded head angles, IMU torso angles,
    torso height from the leg FK) and `ground_truth.json` (the true offsets [deg], read by the
    calibration only for reporting). Returns the `ShotSet`. `readings(shot) -> Shot`, if given,
    turns a shot's true head and torso angles into what the robot's sensors report (the
    simulator's sensor model, `naokit.sim.sensors.StaticReadings`); the image keeps the truth."""
    from pathlib import Path

    from naokit.fileio import atomic_write_bytes, atomic_write_json
    from naokit.vision.matrix.camera_matrix import (
        check_offsets,
        pose_camera_to_robot,
        standing_torso_height,
    )
    from naokit.vision.matrix.camera_model import nao_v5_intrinsics
    from naokit.vision.matrix.shots import Shot, ShotSet, save_shot_set

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    intr = intrinsics or nao_v5_intrinsics()
    truth = check_offsets(true_offsets, "true offsets")
    height = standing_torso_height()
    shots = []
    for k, p in enumerate(standard_placements(rng, far)):
        roll, pitch = math.radians(rng.uniform(-0.5, 0.5)), math.radians(rng.uniform(-0.5, 0.5))
        for _ in range(200):
            board = board_at(p)
            shot = Shot(f"shot_{k:02d}_{p.camera}.png", p.camera, p.head_yaw, p.head_pitch, roll, pitch,
                        height, board)
            pose = pose_camera_to_robot(shot, truth)
            if _fully_visible(intr, pose, board, 12.0):
                break
            # move the board 20 % towards the point the optical axis meets the floor, retry
            axis, c = pose[:3, 0], pose[:3, 3]
            foot = c + axis * (-c[2] / min(axis[2], -1e-3))
            d_axis, b_axis = float(np.hypot(foot[0], foot[1])), math.atan2(foot[1], foot[0])
            p = Placement(p.camera, p.head_yaw, p.head_pitch, p.placement,
                          p.distance + 0.2 * (min(d_axis, 2.0) - p.distance),
                          p.bearing + 0.2 * (b_axis - p.bearing), p.board_yaw + rng.uniform(-0.3, 0.3))
        else:
            raise RuntimeError(f"simulated shot {k}: could not place the board in view")
        img = render_shot(intr, pose, board, rng, options)
        ok, png = cv2.imencode(".png", img)
        atomic_write_bytes(out / shot.image, png.tobytes())
        shots.append(shot if readings is None else readings(shot))
    gt = {"offsets_deg": {n: round(math.degrees(v), 6) for n, v in truth.items()},
          "note": "simulator ground truth; the calibration reads it only to report errors",
          "render": dict(vars(options or RenderOptions()))}
    atomic_write_json(out / "ground_truth.json", gt)
    shot_set = ShotSet(out, {"top": intr, "bottom": intr}, shots, robot, "ground_truth.json")
    save_shot_set(shot_set)
    return shot_set


def random_offsets(rng: np.random.Generator, max_deg: float = 3.0, names=None) -> dict[str, float]:
    """Random true offsets, uniform in +-max_deg per parameter [rad]."""
    from naokit.vision.matrix.camera_matrix import PARAMS

    return {n: math.radians(rng.uniform(-max_deg, max_deg)) for n in (names or PARAMS)}
