"""Benchmark of the ball-approach decision (report 7.2) over seeded random scenes.

Scene: SPL field (9 m x 6 m), a ball, 2-5 own field players with random poses, 0-4 opponent
robots as obstacles (radius 0.15 m). Ground truth: every robot walks to each of its four kick
poses with the walk-time model (`naokit.plan.walkmodel`: the walking engine's speed and
acceleration limits, a visibility-graph path around the inflated obstacles and around the
ball); its true time is the fastest of them (a sideways kick counts `side_kick_penalty`
seconds extra, the same preference the weight uses); the true fastest robot has the smallest
true time. A decision is correct if its robot's true time is within `tie_tolerance` (one
integration step) of the smallest.

Decisions compared, both from the same noisy perception:
- weight: lowest `approach_weight` (report 7.2, the 4 components);
- distance-only: smallest robot-ball distance (the old decision).

Localisation noise (the report's observed weakness): each robot's own pose estimate is off by
N(0, sigma_xy) per axis and N(0, sigma_theta) in heading; ball and obstacles are perceived
relative to the robot (with 5 % range noise when noise is on) and placed on the field through
the wrong pose estimate. The distance-only decision uses the relative ball distance, so it
does not depend on localisation - exactly why the report found the new decision more
sensitive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from naokit.behavior.approach import approach_weight, kick_poses
from naokit.behavior.config import ApproachConfig
from naokit.plan.walkmodel import ControllerParams, WalkLimits, simulate_walk
from naokit.units import wrap_angle as wrap

FIELD_X, FIELD_Y = 4.5, 3.0
OBSTACLE_RADIUS = 0.15
ROBOT_RADIUS = 0.15
BALL_CLEARANCE = 0.12  # robot centre must stay this far from the ball centre while walking
NOISE_LEVELS = ((0.0, 0.0), (0.1, 5.0), (0.25, 10.0), (0.5, 20.0), (1.0, 30.0))  # (sigma_xy [m], sigma_theta [deg])


@dataclass
class Scene:
    ball: tuple[float, float]
    robots: list[tuple[float, float, float]]
    obstacles: list[tuple[float, float]]


@dataclass
class NoiseResult:
    sigma_xy: float
    sigma_theta_deg: float
    weight_pick_rate: float
    distance_pick_rate: float
    weight_mean_loss: float  # mean extra true time of the picked robot vs the fastest [s]
    distance_mean_loss: float


@dataclass
class DecideBenchResult:
    scenes: int
    seed: int
    weight_pick_rate: float  # without noise
    distance_pick_rate: float
    by_noise: list[NoiseResult] = field(default_factory=list)
    limits: dict = field(default_factory=dict)
    mean_true_time: float = 0.0
    target_met: bool = False


def _free_point(rng: np.random.Generator, taken: list, d: float = 0.5) -> tuple[float, float]:
    """A uniform point of the field at least `d` from every point of `taken` (appended to it)."""
    while True:
        x, y = float(rng.uniform(-FIELD_X, FIELD_X)), float(rng.uniform(-FIELD_Y, FIELD_Y))
        if all(math.hypot(x - a, y - b) >= d for a, b in taken):
            taken.append((x, y))
            return x, y


def random_scene(rng: np.random.Generator) -> Scene:
    ball = (float(rng.uniform(-3.5, 3.5)), float(rng.uniform(-2.5, 2.5)))
    taken = [ball]
    robots = []
    for _ in range(int(rng.integers(2, 6))):
        x, y = _free_point(rng, taken)
        robots.append((x, y, float(rng.uniform(-math.pi, math.pi))))
    obstacles = [_free_point(rng, taken) for _ in range(int(rng.integers(0, 5)))]
    return Scene(ball, robots, obstacles)


def true_times(scene: Scene, cfg: ApproachConfig, lim: WalkLimits, ctl: ControllerParams) -> list[float]:
    circles = [(x, y, OBSTACLE_RADIUS + ROBOT_RADIUS) for x, y in scene.obstacles]
    circles.append((scene.ball[0], scene.ball[1], BALL_CLEARANCE))
    out = []
    for r in scene.robots:
        best = math.inf
        for k in kick_poses(scene.ball, cfg):
            t = simulate_walk(r, (k.x, k.y, k.theta), circles, lim, ctl)
            if k.kind.startswith("side"):
                t += cfg.side_kick_penalty
            best = min(best, t)
        out.append(best)
    return out


def _perceive(scene: Scene, i: int, sigma_xy: float, sigma_th: float, rng: np.random.Generator):
    """Robot i's estimate of its pose, of the ball and of the obstacles (field frame)."""
    x, y, th = scene.robots[i]
    ex, ey, eth = x + rng.normal(0, sigma_xy) if sigma_xy else x, y + rng.normal(0, sigma_xy) if sigma_xy else y, th
    if sigma_th:
        eth = wrap(th + rng.normal(0, sigma_th))
    noisy = sigma_xy > 0 or sigma_th > 0

    def seen(px, py):
        # true relative observation (robot frame), optional range noise, mapped through the estimate
        dx, dy = px - x, py - y
        c, s = math.cos(th), math.sin(th)
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        if noisy:
            f = 1.0 + rng.normal(0, 0.05)
            lx, ly = lx * f, ly * f
        ce, se = math.cos(eth), math.sin(eth)
        return (ex + ce * lx - se * ly, ey + se * lx + ce * ly), math.hypot(lx, ly)

    ball, ball_dist = seen(*scene.ball)
    obstacles = [seen(ox, oy)[0] for ox, oy in scene.obstacles]
    return (ex, ey, eth), ball, ball_dist, obstacles


def noisy_picks(sc: Scene, sigma_xy: float, sigma_th_deg: float, rng: np.random.Generator,
                cfg: ApproachConfig) -> tuple[int, int]:
    """The robot each rule sends to the ball under perception noise (`_perceive`, robot by robot):
    (lowest approach weight, shortest distance)."""
    weights, dists = [], []
    for i in range(len(sc.robots)):
        pose, ball, bdist, obs = _perceive(sc, i, sigma_xy, math.radians(sigma_th_deg), rng)
        weights.append(approach_weight(pose, ball, obs, cfg).weight)
        dists.append(bdist)
    return int(np.argmin(weights)), int(np.argmin(dists))


def run_decide_bench(scenes: int = 1000, seed: int = 1, cfg: ApproachConfig | None = None,
                     noise_levels=NOISE_LEVELS, tie_tolerance: float = 0.1,
                     progress=None, limits: WalkLimits | None = None) -> DecideBenchResult:
    """`limits`: speeds of the truth's walk-time model (default: the walking engine's request
    limits; `naokit.behavior.walkfit.fit_walk().limits()` gives the measured ones)."""
    cfg = cfg or ApproachConfig()
    lim = limits or WalkLimits.from_walking_engine()
    ctl = ControllerParams()
    rng = np.random.default_rng(seed)
    scene_list = [random_scene(rng) for _ in range(scenes)]
    truths = []
    for k, sc in enumerate(scene_list):
        truths.append(true_times(sc, cfg, lim, ctl))
        if progress and k % 100 == 0:
            progress(k, scenes)
    by_noise = []
    for sxy, sth_deg in noise_levels:
        nrng = np.random.default_rng([seed, int(sxy * 1000), int(sth_deg * 10)])
        w_ok = d_ok = 0
        w_loss = d_loss = 0.0
        for sc, tt in zip(scene_list, truths, strict=True):
            best = min(tt)
            wi, di = noisy_picks(sc, sxy, sth_deg, nrng, cfg)
            w_ok += tt[wi] <= best + tie_tolerance
            d_ok += tt[di] <= best + tie_tolerance
            w_loss += tt[wi] - best
            d_loss += tt[di] - best
        by_noise.append(NoiseResult(sxy, sth_deg, w_ok / scenes, d_ok / scenes, w_loss / scenes, d_loss / scenes))
    res = DecideBenchResult(scenes, seed, by_noise[0].weight_pick_rate, by_noise[0].distance_pick_rate, by_noise,
                            limits=dict(vars(lim)), mean_true_time=float(np.mean([min(t) for t in truths])))
    res.target_met = res.weight_pick_rate >= 0.95 and all(n.weight_pick_rate > n.distance_pick_rate for n in by_noise)
    return res


@dataclass
class FitResult:
    scenes: int
    seed: int
    samples: int
    w_distance: float
    w_rotation_to_pose: float
    w_rotation_at_pose: float
    obstacle_cost: float  # with w_obstacles = 1
    offset: float  # constant term of the fit [s] (ignored by the decision)
    rmse: float  # of the fitted model [s]
    rmse_unit_weights: float  # of the model with all weights 1 [s]


def fit_weights(scenes: int = 150, seed: int = 5, cfg: ApproachConfig | None = None) -> FitResult:
    """Least-squares fit of the component weights to the walk-time model: over every robot and
    every kick-pose candidate of `scenes` seeded scenes, regress the simulated walking time on
    the four normalised components (+ a constant). Use a different seed than the benchmark."""
    from naokit.behavior.approach import components

    cfg = cfg or ApproachConfig()
    unit = ApproachConfig(**{**vars(cfg), "obstacle_cost": 1.0})
    lim, ctl = WalkLimits.from_walking_engine(), ControllerParams()
    rng = np.random.default_rng(seed)
    X, Y = [], []
    for _ in range(scenes):
        sc = random_scene(rng)
        circles = [(x, y, OBSTACLE_RADIUS + ROBOT_RADIUS) for x, y in sc.obstacles]
        circles.append((sc.ball[0], sc.ball[1], BALL_CLEARANCE))
        for r in sc.robots:
            for k in kick_poses(sc.ball, cfg):
                Y.append(simulate_walk(r, (k.x, k.y, k.theta), circles, lim, ctl))
                X.append(components(r, k, sc.ball, sc.obstacles, unit))
    Xa, Ya = np.array(X), np.array(Y)
    A = np.c_[Xa, np.ones(len(Xa))]
    coef, *_ = np.linalg.lstsq(A, Ya, rcond=None)
    rmse = float(np.sqrt(np.mean((A @ coef - Ya) ** 2)))
    rmse1 = float(np.sqrt(np.mean((Xa[:, :3].sum(1) + Xa[:, 3] * cfg.obstacle_cost - Ya) ** 2)))
    return FitResult(scenes, seed, len(Ya), *[float(c) for c in coef], rmse, rmse1)
